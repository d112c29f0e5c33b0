#!/usr/bin/env bash
# env_loader.sh: the environment of a remote host of a lab pool (roslaunch <machine env-loader="...">).
# roslaunch runs it over ssh with the node's command as arguments; it sources the pcc_lab workspace of that
# host and execs the command (an argument list, never a shell line):
#   <machine name="lab_2" address="host-b" user="lab" env-loader="/opt/pcc_lab/share/pcc_lab/scripts/env_loader.sh"/>
# The workspace: $PCC_LAB_SETUP if set (a setup.bash), else the install or devel space this script lies in
# (<prefix>/share/pcc_lab/scripts/env_loader.sh -> <prefix>/setup.bash).
# Listening: a remote lab must be reachable, so set ROS_IP (or ROS_HOSTNAME) of the host in
# ~/.pcc_lab_host.env on it (sourced here when present), e.g.  export ROS_IP=192.168.1.12
set -e
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
setup=${PCC_LAB_SETUP:-}
if [ -z "$setup" ]; then
  for c in "$here/../../../setup.bash" "$here/../../../devel/setup.bash"; do
    [ -f "$c" ] && { setup=$c; break; }
  done
fi
[ -n "$setup" ] || { echo "env_loader.sh: no pcc_lab setup.bash near $here (set PCC_LAB_SETUP)" >&2; exit 1; }
set +u
# shellcheck disable=SC1090
source "$setup"
# shellcheck disable=SC1090
[ -f "$HOME/.pcc_lab_host.env" ] && source "$HOME/.pcc_lab_host.env"
exec "$@"
