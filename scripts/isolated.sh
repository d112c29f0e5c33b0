#!/usr/bin/env bash
# isolated.sh CMD [ARGS...]: run CMD in a private network namespace that has only the loopback interface,
# so no node of the lab can be reached from another machine, whatever address it binds.
#
# Why: ROS 1 has no authentication. The lab listens on loopback already (ROS_HOSTNAME=localhost for the
# master and rospy, libpcc_loopback.so for roscpp: scripts/loopback, docs/ros.md "Who can reach the lab");
# a network namespace also keeps a lab told to listen everywhere, or a third-party node, local.
# Needs root (or unprivileged user namespaces: `unshare --user --map-root-user`) and iproute2.
#
#   scripts/isolated.sh roslaunch pcc_lab triaxial_test.launch solution:=pH3 days:=60
#   scripts/isolated.sh bash scripts/run_main.sh
#
# The arguments are passed as a list ("$@"), never pasted into a shell line.
set -euo pipefail
[ $# -ge 1 ] || { sed -n '2,14p' "$0"; exit 2; }
command -v unshare >/dev/null || { echo "isolated.sh: unshare (util-linux) is missing" >&2; exit 2; }
command -v ip >/dev/null || { echo "isolated.sh: ip (iproute2) is missing" >&2; exit 2; }
opts=(--net)
[ "$(id -u)" = 0 ] || opts=(--user --map-root-user --net)
export ROS_HOSTNAME=localhost
unset ROS_IP
exec unshare "${opts[@]}" -- sh -c 'ip link set lo up && exec "$@"' isolated "$@"
