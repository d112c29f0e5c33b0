#!/usr/bin/env bash
# env_loader.sh: the environment of a remote host of a lab pool (roslaunch <machine env-loader="...">).
# roslaunch runs it over ssh with the node's command as arguments; it sources the pcc_lab workspace of that
# host and execs the command (an argument list, never a shell line):
#   <machine name="lab_2" address="host-b" user="lab" env-loader="/opt/pcc_lab/share/pcc_lab/scripts/env_loader.sh"/>
# First ~/.pcc_lab_host.env of that host is sourced when present: the host's own settings, e.g.
#   export ROS_IP=192.168.1.12            (a remote lab must be reachable: its address, and no ROS_HOSTNAME)
#   export PCC_LAB_SETUP=/opt/pcc_lab/setup.bash
# The workspace: $PCC_LAB_SETUP if set (a setup.bash), else the install or devel space this script lies in:
#   <prefix>/share/pcc_lab/scripts/env_loader.sh -> <prefix>/setup.bash  (install space)
#   <repo>/scripts/env_loader.sh -> <repo>_build/devel/setup.bash        (a checkout built by scripts/setup.sh)
set -e
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
set +u
# shellcheck disable=SC1090
[ -f "$HOME/.pcc_lab_host.env" ] && source "$HOME/.pcc_lab_host.env"
setup=${PCC_LAB_SETUP:-}
if [ -z "$setup" ]; then
  repo=$(cd "$here/.." && pwd)
  for c in "$here/../../../setup.bash" "$here/../../../devel/setup.bash" "${repo}_build/devel/setup.bash" \
           "$repo/devel/setup.bash"; do
    [ -f "$c" ] && { setup=$c; break; }
  done
fi
[ -n "$setup" ] || { echo "env_loader.sh: no pcc_lab setup.bash near $here (set PCC_LAB_SETUP, e.g. in ~/.pcc_lab_host.env)" >&2; exit 1; }
# shellcheck disable=SC1090
source "$setup"
exec "$@"
