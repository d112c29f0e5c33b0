#!/usr/bin/env bash
# scripts/run_test: the exit status says how the test went, bad arguments are refused before genesis, and a
# normal finish prints no "REQUIRED process ... has died" (roslaunch itself always exits 0).
#   test/ros/run_test_exit.sh BUILD_DIR      (CTest: ros_run_test_exit)
set -u
source "$(dirname "${BASH_SOURCE[0]}")/shell_test_env.sh" "$@"
small='overrides:=sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5'
common=(threads:=1 nmr:=false plot:=false logger:=false output_dir:="$out")
rt() { local name=$1; shift; "$src/scripts/run_test" -p 11541 "$@" "${sample:-$small}" "${common[@]}" test_name:="$name" \
         >"$out/$name.log" 2>&1; echo $? >"$out/$name.rc"; }
res() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get(sys.argv[2]))" "$out/$1.json" "$2" 2>/dev/null; }
check() { if eval "$2"; then echo "PASS $1"; else echo "FAIL $1"; tail -15 "$out/$3.log"; fail=1; fi; }

rt ok solution:=pH3 days:=20
check "a test that runs to its summary: exit 0" '[ "$(cat $out/ok.rc)" = 0 ] && [ "$(res ok result)" = done ]' ok
check "a normal finish: no REQUIRED-process-died line" '! grep -q "REQUIRED process" "$out/ok.log"' ok

for bad in "solution:=acid days:=3|unknown solution" "solution:=pH3 days:=-5|days must be >= 0" \
           "flaws:=two_flaw_beta4x|bridge angle" "resolution:=nan|rmin must be a finite number" \
           "strain_rate:=inf|axial_strain_rate must be a finite number" "strain_rate:=nan|axial_strain_rate must be a finite" \
           "config:=/etc/passwd|top level must be a mapping" "resolution:=1e-7|sample.rmin"; do
  args=${bad%%|*}; word=${bad#*|}; name=bad_$(echo "$args" | tr -c 'a-zA-Z0-9' _)
  # shellcheck disable=SC2086
  rt "$name" $args
  check "bad argument ($args): exit 2" '[ "$(cat $out/$name.rc)" = 2 ]' "$name"
  check "bad argument ($args): the JSON names it ('$word')" 'res "$name" message | grep -qF -- "$word"' "$name"
  check "bad argument ($args): refused before genesis" '! grep -q "sample ready" "$out/$name.log"' "$name"
done

# an override the sim node would refuse (issue 30: run_test said "not available after 60 s", exit 1)
sample='overrides:=nosuch.key=1' rt bad_override solution:=air
check "bad override (nosuch.key): exit 2, named, before genesis" \
  '[ "$(cat $out/bad_override.rc)" = 2 ] && res bad_override message | grep -qF nosuch.key && ! grep -q "sample ready" "$out/bad_override.log"' bad_override
# a sim node that refused its config does not end the launch (run_test passes sim_required:=false): the load frame
# writes the refusal into the JSON even when its start is slow (a loaded machine lost it: the launch ended first)
for name in bad_override bad_config___etc_passwd_; do
  check "the sim node's refusal ($name) leaves the load frame its verdict: no REQUIRED-process line" \
    '[ -f "$out/$name.log" ] && grep -q "pcc_sim_node.*process has died" "$out/$name.log" && ! grep -q "REQUIRED process" "$out/$name.log"' "$name"
done

# stale parameters (issue 31): what an earlier launch left under /load_frame on the same master does not reach
# the next test (clear_params on every node): the protocol's default strain rate (0: the config's) is used
roscore -p 11543 >"$out/roscore.log" 2>&1 &
core=$!
for _ in $(seq 1 100); do ROS_MASTER_URI=http://localhost:11543 rosparam list >/dev/null 2>&1 && break; sleep 0.1; done
ROS_MASTER_URI=http://localhost:11543 rosparam set /load_frame/axial_strain_rate 0.5
ROS_MASTER_URI=http://localhost:11543 rosparam set /load_frame/start_delay 2.0
ROS_MASTER_URI=http://localhost:11543 rosparam set /pcc_sim_node/seed 99
ROS_MASTER_URI=http://localhost:11543 "$src/scripts/run_test" -p 11543 --launch "$src/launch/lab.launch" "$small" \
  "${common[@]}" test_name:=stale end_on_done:=true >"$out/stale.log" 2>&1; echo $? >"$out/stale.rc"
kill "$core" 2>/dev/null; wait "$core" 2>/dev/null
check "stale parameters of an earlier launch are cleared (lab.launch: strain rate 0 = the config's, seed 1)" \
  '[ "$(cat $out/stale.rc)" = 0 ] && /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if d[\"protocol\"][\"axial_strain_rate\"] == 0 and d[\"seed\"] == 1 else 1)" "$out/stale.json"' stale

# the 50 x 100 mm sample at Rmin 0.4 mm (~4 700 disks): its loading takes seconds on any machine, far past
# the 0.2 s limit (the 749-disk sample finished inside it on an idle machine: a flaky check)
sample='overrides:=sample.rmin=0.0004 test.axial_strain_rate=5' rt slow solution:=air max_test_seconds:=0.2
check "a test past max_test_seconds: exit 3 (timeout)" '[ "$(cat $out/slow.rc)" = 3 ] && [ "$(res slow result)" = timeout ]' slow
# the logger's verdict in the result (issue 30): a test logged in full says logger_complete true; on a full
# disk (a 64 KB tmpfs: the log cannot be written, the small JSON can) the result says done_with_warnings
common=(threads:=1 nmr:=false plot:=false logger:=true output_dir:="$out")
rt logged solution:=air
check "a logged test: logger_complete true in the result" \
  '[ "$(cat $out/logged.rc)" = 0 ] && [ "$(res logged logger_complete)" = True ] && [ "$(res logged result)" = done ]' logged
if [ "$(id -u)" = 0 ] && mkdir -p "$out/full" && mount -t tmpfs -o size=64k tmpfs "$out/full" 2>/dev/null; then
  common=(threads:=1 nmr:=false plot:=false logger:=true output_dir:="$out/full")
  rt fulllog solution:=air
  cp "$out/full/fulllog.json" "$out/fulllog.json" 2>/dev/null
  ls -la "$out/full" > "$out/fulllog.ls" 2>&1
  umount "$out/full"
  check "the log lost on a full disk: the result says done_with_warnings, logger_complete false" \
    '[ "$(res fulllog result)" = done_with_warnings ] && [ "$(res fulllog logger_complete)" = False ]' fulllog
  [ "$fail" = 0 ] || { cat "$out/fulllog.ls"; cat "$out/fulllog.json" 2>/dev/null | head -c 600; grep -i "logger\|data_logger" "$out/fulllog.log" | tail -8; }
fi
exit $fail
