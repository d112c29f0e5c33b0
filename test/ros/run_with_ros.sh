#!/usr/bin/env bash
# Run a command in pcc_lab's catkin environment:  test/ros/run_with_ros.sh BUILD_DIR CMD [ARGS...]
# (sources BUILD_DIR/devel/setup.bash, keeps ROS on loopback, unsets ROS_MASTER_URI so that the command
# starts its own masters). Exit status: the command's.
set -u
build=${1:?usage: run_with_ros.sh BUILD_DIR CMD [ARGS...]}
shift
if [ ! -f "$build/devel/setup.bash" ]; then
    echo "run_with_ros.sh: no $build/devel/setup.bash (build the package first)" >&2
    exit 2
fi
set +u  # setup.bash reads unset variables
# shellcheck disable=SC1091
source "$build/devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost
unset ROS_MASTER_URI ROS_IP
exec "$@"
