#!/usr/bin/env bash
# Run one rostest of pcc_lab:  test/ros/run_rostest.sh NAME BUILD_DIR
# (CTest: rostest_NAME). The catkin environment comes from run_with_ros.sh (sources
# BUILD_DIR/devel/setup.bash, ROS on loopback, ROS_MASTER_URI unset so rostest starts its own master on a
# free port). Exit status: rostest's (non-zero on failure).
set -u
name=${1:?usage: run_rostest.sh NAME BUILD_DIR}
build=${2:?usage: run_rostest.sh NAME BUILD_DIR}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# a pyenv python3 on PATH has no rospy: the nodes and tests run with /usr/bin/python3 (their shebang)
rm -f "$build/test_results/pcc_lab/rosunit-$name.xml"
bash "$here/run_with_ros.sh" "$build" rostest --results-base-dir "$build/test_results" pcc_lab "$name.test"
rc=$?
# a test node that never reported (the launch ended first: a required node died) leaves no result file, and
# rostest then says SUCCESS with TESTS: 0: that is a failure
if [ "$rc" = 0 ] && ! grep -q '<testcase' "$build/test_results/pcc_lab/rosunit-$name.xml" 2>/dev/null; then
    echo "run_rostest.sh: $name.test: the test node reported no test case (the launch ended before it ran): FAIL"
    rc=1
fi
if [ "$rc" != 0 ] && [ -f "$build/test_results/pcc_lab/rosunit-$name.xml" ]; then
    echo "---- $build/test_results/pcc_lab/rosunit-$name.xml (the test node's result and output)"
    cat "$build/test_results/pcc_lab/rosunit-$name.xml"
    echo
fi
echo "run_rostest.sh: rostest $name.test: exit $rc"
exit $rc
