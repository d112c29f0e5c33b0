#!/usr/bin/env bash
# Launch files and rosservice as ROS users meet them (issue 31):
#  - `roslaunch --ros-args` of every user launch file lists no "Required Arguments" (roslaunch counts an empty
#    default as required) and no internal or computed argument;
#  - rosservice's YAML 1.1 numbers: `pressure: 1.0e+7` and `10000000.0` are numbers, `10e6` and `2.0e9` are
#    strings that rosservice refuses before calling (docs/ros.md, "Example session with rosservice").
#   test/ros/launch_ergonomics.sh BUILD_DIR      (CTest: ros_launch_ergonomics)
set -u
build=${1:?usage: launch_ergonomics.sh BUILD_DIR}
set +u; source "$build/devel/setup.bash"; set -u
export ROS_HOSTNAME=localhost
unset ROS_IP
out=$(mktemp -d)
trap 'kill $lab 2>/dev/null; wait $lab 2>/dev/null; rm -rf "$out"' EXIT
fail=0
for f in triaxial_test lab lab_pool characterisation; do
  roslaunch --ros-args pcc_lab "$f.launch" >"$out/$f.args" 2>&1
  if grep -q "Required Arguments" "$out/$f.args" || grep -qi "(internal)\|(computed)" "$out/$f.args"; then
    echo "FAIL roslaunch --ros-args $f.launch lists required or internal arguments:"; sed -n 1,12p "$out/$f.args"; fail=1
  elif ! grep -q "Optional Arguments" "$out/$f.args"; then
    echo "FAIL roslaunch --ros-args $f.launch: no arguments listed"; cat "$out/$f.args"; fail=1
  else echo "PASS roslaunch --ros-args $f.launch: every argument optional, none internal"; fi
done
export ROS_MASTER_URI=http://localhost:11564
roslaunch -p 11564 pcc_lab lab.launch load_frame:=false logger:=false nmr:=false threads:=1 output_dir:="$out" \
  >"$out/lab.log" 2>&1 &
lab=$!
for _ in $(seq 1 200); do rosservice list 2>/dev/null | grep -q "^/set_confinement$" && break; sleep 0.1; done
for v in 1.0e+7 10000000.0; do
  r=$(rosservice call /set_confinement "pressure: $v" 2>&1); rc=$?
  # no sample yet: the call goes through and the lab answers success: False naming it
  if [ $rc = 0 ] && grep -q "no sample" <<<"$r"; then echo "PASS rosservice pressure: $v is a number"
  else echo "FAIL rosservice pressure: $v: exit $rc: $r"; fail=1; fi
done
for v in 10e6 2.0e9; do
  r=$(rosservice call /set_confinement "pressure: $v" 2>&1); rc=$?
  if [ $rc != 0 ] && ! grep -q "no sample" <<<"$r"; then echo "PASS rosservice pressure: $v is refused by rosservice (a YAML string)"
  else echo "FAIL rosservice pressure: $v: exit $rc: $r"; fail=1; fi
done
exit $fail
