# Sourced by the shell tests of the ROS lab (bag_to_csv.sh, run_test_exit.sh, loopback_lab.sh) after `set -u`,
# with the test's arguments: BUILD_DIR ($1), the source tree ($src), the built package's environment, no
# master or address of the caller's (ROS_HOSTNAME=localhost), a scratch folder $out removed on exit, fail=0.
build=${1:?usage: $(basename "$0") BUILD_DIR}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
set +u; source "$build/devel/setup.bash"; set -u
export ROS_HOSTNAME=localhost
unset ROS_MASTER_URI ROS_IP
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail=0
