#!/usr/bin/env bash
# The lab listens on loopback unless told otherwise (src/ros/loopback_bind.cpp, scripts/loopback):
#  1. plain roslaunch: every listening socket of pcc_sim_node is on 127.0.0.1 (it links libpcc_loopback);
#  2. scripts/loopback roslaunch: every listening socket of every process of the launch (rosmaster, rosout,
#     pcc_sim_node, the Python nodes) is on loopback;
#  3. PCC_LAB_LISTEN=all: pcc_sim_node listens on 0.0.0.0 again (so 1 and 2 are the library's doing).
#   test/ros/loopback_lab.sh BUILD_DIR      (CTest: ros_loopback_lab)
set -u
command -v ss >/dev/null || { echo "SKIP: ss (iproute2) is missing; nothing to check"; exit 0; }
source "$(dirname "${BASH_SOURCE[0]}")/shell_test_env.sh" "$@"
unset PCC_LAB_LISTEN

descendants() {  # PIDs of $1 and all its descendants
  local p=$1 c
  echo "$p"
  for c in $(pgrep -P "$p"); do descendants "$c"; done
}

# listening sockets ("ADDR:PORT COMM") of the launch tree of $1, once pcc_sim_node and rosout listen
sockets_of() {
  local root=$1 pids s i
  for i in $(seq 1 60); do
    sleep 0.5
    pids=$(descendants "$root" | sort -u)
    s=$(ss -ltnpH 2>/dev/null | while read -r _ _ _ local _ users; do
          for p in $pids; do
            case "$users" in *"pid=$p,"*) echo "$local $(sed 's/.*(("\([^"]*\)".*/\1/' <<<"$users")";; esac
          done
        done)
    if grep -q pcc_sim_node <<<"$s" && grep -q rosout <<<"$s" && grep -q rosmaster <<<"$s"; then
      sleep 2  # the Python nodes' servers
      pids=$(descendants "$root" | sort -u)
      ss -ltnpH 2>/dev/null | while read -r _ _ _ local _ users; do
          for p in $pids; do
            case "$users" in *"pid=$p,"*) echo "$local $(sed 's/.*(("\([^"]*\)".*/\1/' <<<"$users")";; esac
          done
        done
      return 0
    fi
  done
  echo "TIMEOUT"
}

run_case() {  # name, port, prefix command..., then roslaunch runs
  local name=$1 port=$2; shift 2
  "$@" roslaunch -p "$port" pcc_lab lab.launch load_frame:=false threads:=1 output_dir:="$out/$name" \
      >"$out/$name.log" 2>&1 &
  local lp=$!
  sockets_of "$lp" >"$out/$name.sockets"
  kill -INT "$lp" 2>/dev/null; wait "$lp" 2>/dev/null
  echo "--- $name: listening sockets"; cat "$out/$name.sockets"
}

not_loopback() { grep -v -E '^(127\.[0-9.]+|\[::1\]|\[::ffff:127\.[0-9.]+\]):[0-9]+ ' "$1"; }

run_case plain 11531 env
if grep -q TIMEOUT "$out/plain.sockets"; then echo "FAIL plain: the lab did not come up"; tail -20 "$out/plain.log"; fail=1
elif grep pcc_sim_node "$out/plain.sockets" | not_loopback /dev/stdin >/dev/null; then
  echo "FAIL plain: pcc_sim_node listens beyond loopback"; fail=1
else echo "PASS plain roslaunch: pcc_sim_node listens on loopback only"; fi

run_case wrapped 11532 "$src/scripts/loopback"
if grep -q TIMEOUT "$out/wrapped.sockets"; then echo "FAIL wrapped: the lab did not come up"; tail -20 "$out/wrapped.log"; fail=1
elif not_loopback "$out/wrapped.sockets" >/dev/null; then
  echo "FAIL scripts/loopback: a process listens beyond loopback:"; not_loopback "$out/wrapped.sockets"; fail=1
else echo "PASS scripts/loopback roslaunch: every process of the lab listens on loopback only"; fi

run_case all 11533 env PCC_LAB_LISTEN=all
if grep pcc_sim_node "$out/all.sockets" | grep -q '^0\.0\.0\.0:'; then
  echo "PASS PCC_LAB_LISTEN=all: pcc_sim_node listens on 0.0.0.0 (the rewrite is off)"
else echo "FAIL PCC_LAB_LISTEN=all: pcc_sim_node does not listen on 0.0.0.0"; fail=1; fi
exit $fail
