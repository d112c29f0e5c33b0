#!/usr/bin/env bash
# Run one rostest of pcc_lab:  test/ros/run_rostest.sh NAME BUILD_DIR
# (CTest: rostest_NAME). Sources BUILD_DIR/devel/setup.bash, keeps ROS on loopback, and lets rostest
# start its own master on a free port (ROS_MASTER_URI unset). Exit status: rostest's (non-zero on failure).
set -u
name=${1:?usage: run_rostest.sh NAME BUILD_DIR}
build=${2:?usage: run_rostest.sh NAME BUILD_DIR}
if [ ! -f "$build/devel/setup.bash" ]; then
    echo "run_rostest.sh: no $build/devel/setup.bash (build the package first)" >&2
    exit 2
fi
set +u  # setup.bash reads unset variables
# shellcheck disable=SC1091
source "$build/devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost
unset ROS_MASTER_URI ROS_IP
# a pyenv python3 on PATH has no rospy: the nodes and tests run with /usr/bin/python3 (their shebang)
rm -f "$build/test_results/pcc_lab/rosunit-$name.xml"
rostest --results-base-dir "$build/test_results" pcc_lab "$name.test"
rc=$?
if [ "$rc" != 0 ] && [ -f "$build/test_results/pcc_lab/rosunit-$name.xml" ]; then
    echo "---- $build/test_results/pcc_lab/rosunit-$name.xml (the test node's result and output)"
    cat "$build/test_results/pcc_lab/rosunit-$name.xml"
    echo
fi
echo "run_rostest.sh: rostest $name.test: exit $rc"
exit $rc
