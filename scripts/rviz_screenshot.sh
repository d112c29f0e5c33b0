#!/usr/bin/env bash
# rviz_screenshot.sh: run one biaxial test in pcc_sim_node and take an rviz screenshot of the failed
# sample, without a screen (Xvfb + software OpenGL). Everything it starts is private to it (its own
# roscore on a free port, its own X display) and is stopped again on exit, success or not.
#
#   scripts/rviz_screenshot.sh [--port N] OUT.png [extra pcc_sim_node args, e.g. _color_field:=damage]
#
# --port N: the port of its roscore (default: a free one, picked at start).
#
# Extra args go to `rosrun pcc_lab pcc_sim_node` after the defaults below, so they override them
# (later `_name:=value` wins). Environment knobs (defaults in brackets):
#   PCC_SHOT_NODE_ARGS  default node args   [_overrides:="sample.width=0.05 sample.height=0.1 sample.rmin=0.0005" _threads:=2]
#   PCC_SHOT_SEED       generate_sample seed [1]
#   PCC_SHOT_PRESSURE   confining pressure [Pa] [10000000.0]
#   PCC_SHOT_UNTIL      phase to wait for: done | post_peak [done]
#   PCC_SHOT_TIMEOUT    seconds allowed for the test [900]
#   PCC_SHOT_SETTLE     seconds rviz renders before the grab (at least; counted from rviz start) [15]
#   PCC_SHOT_SCREEN     virtual screen WxH (rviz runs full screen on it) [600x1000]
#   PCC_SHOT_RVIZ       rviz config [<repo>/rviz/pcc_lab.rviz]; the script runs a copy with the side
#                       docks hidden, the window the size of the screen and the scale PCC_SHOT_SCALE
#   PCC_SHOT_SCALE      TopDownOrtho scale [pixels per metre] [9000: the 100 mm sample is 900 px tall]
#   PCC_SHOT_KEEP_LOGS  1: keep the temp folder with all logs [0; kept anyway on failure]
#   PCC_SHOT_DOCKS      1: keep rviz's Displays panel (Global Status: a missing transform shows as Warn) [0]
# Needs: rviz xvfb imagemagick x11-utils (apt), and the built package sourced
# (source <build>/devel/setup.bash) so that `rosrun pcc_lab pcc_sim_node` works.
set -uo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
prog=$(basename "$0")
die() { echo "[$prog] ERROR: $*" >&2; exit 1; }
log() { echo "[$prog] $(date +%H:%M:%S) $*" >&2; }

usage() { sed -n '2,/^set -uo/{/^#/p}' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
port=""
if [ "${1:-}" = --port ]; then
  [ $# -ge 2 ] || usage
  port=$2
  [[ "$port" =~ ^[0-9]+$ ]] && [ "$port" -ge 1024 ] && [ "$port" -le 65535 ] || die "--port must be 1024..65535 (got '$port')"
  shift 2
fi
[ $# -ge 1 ] || usage
out=$1
shift
case "$out" in *.png) ;; *) die "OUT must end in .png (got '$out')" ;; esac
out_dir=$(dirname "$out")
[ -d "$out_dir" ] || die "output folder '$out_dir' does not exist"

default_node_args=(_overrides:="sample.width=0.05 sample.height=0.1 sample.rmin=0.0005" _threads:=2)
if [ -n "${PCC_SHOT_NODE_ARGS:-}" ]; then
  # shell-like words (quotes allowed), split by shlex: never evaluated by a shell
  mapfile -t default_node_args < <(python3 -c 'import shlex, sys; print("\n".join(shlex.split(sys.argv[1])))' \
                                    "$PCC_SHOT_NODE_ARGS") || die "PCC_SHOT_NODE_ARGS: cannot split '$PCC_SHOT_NODE_ARGS'"
fi
seed=${PCC_SHOT_SEED:-1}
pressure=${PCC_SHOT_PRESSURE:-10000000.0}
until_phase=${PCC_SHOT_UNTIL:-done}
test_timeout=${PCC_SHOT_TIMEOUT:-900}
settle=${PCC_SHOT_SETTLE:-15}
screen=${PCC_SHOT_SCREEN:-600x1000}
rviz_cfg=${PCC_SHOT_RVIZ:-$repo/rviz/pcc_lab.rviz}
scale=${PCC_SHOT_SCALE:-9000}
[[ "$scale" =~ ^[0-9]+([.][0-9]+)?$ ]] || die "PCC_SHOT_SCALE must be a number (got '$scale')"
case "$until_phase" in done | post_peak) ;; *) die "PCC_SHOT_UNTIL must be done or post_peak (got '$until_phase')" ;; esac
[[ "$screen" =~ ^[0-9]+x[0-9]+$ ]] || die "PCC_SHOT_SCREEN must look like 600x1000 (got '$screen')"
[ -f "$rviz_cfg" ] || die "rviz config not found: $rviz_cfg"

# ------------------------------------------------------------------ preflight
missing=()
for tool in roscore rosrun rosservice rostopic rviz Xvfb import convert xdpyinfo python3; do
  command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
[ ${#missing[@]} -eq 0 ] || die "missing tools: ${missing[*]} (apt-get install -y --no-install-recommends rviz xvfb imagemagick x11-utils; ROS: see scripts/setup.sh)"
rospack find pcc_lab >/dev/null 2>&1 || die "ROS package pcc_lab not found: source <build>/devel/setup.bash first"

# ------------------------------------------------------------------ private temp folder, cleanup
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pcc_rviz_shot.XXXXXX") || die "mktemp failed"
pids=()
ok=0
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  # stop in reverse start order (rviz before the X server it draws on, the node before its master),
  # each by its process group (started with setsid, so its pid is the group id): SIGINT, then SIGKILL
  local k p
  for ((k = ${#pids[@]} - 1; k >= 0; k--)); do
    p=${pids[k]}
    kill -INT -- "-$p" 2>/dev/null || continue
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$p" 2>/dev/null
  done
  if [ $ok = 1 ] && [ "${PCC_SHOT_KEEP_LOGS:-0}" != 1 ]; then
    rm -rf "$tmp"
  else
    echo "[$prog] logs kept in $tmp" >&2
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

start() {  # start NAME CMD...: run in its own session/process group, log to $tmp/NAME.log
  local name=$1
  shift
  # (a small bash wrapper keeps the exit status in NAME.rc, for the error message)
  # shellcheck disable=SC2016
  setsid bash -c '"$@"; echo $? >"$0"' "$tmp/$name.rc" "$@" >"$tmp/$name.log" 2>&1 </dev/null &
  pids+=($!)
  eval "pid_$name=$!"
  disown $!  # no "Aborted"/"Killed" job notices from bash when we stop it
}
alive_or_die() {  # alive_or_die NAME
  local v="pid_$1"
  kill -0 "${!v}" 2>/dev/null && return 0
  sleep 0.2
  local rc
  rc=$(cat "$tmp/$1.rc" 2>/dev/null) || rc="? (killed by a signal?)"
  tail -n 30 "$tmp/$1.log" >&2
  die "$1 exited early (exit status $rc; log above, $tmp/$1.log)"
}
wait_for() {  # wait_for SECONDS WHAT NAME|- CMD...: poll CMD every 0.5 s until it succeeds (NAME must stay alive)
  local secs=$1 what=$2 name=$3
  shift 3
  local end=$((SECONDS + secs))
  until "$@" >/dev/null 2>&1; do
    [ "$name" = - ] || alive_or_die "$name"
    [ $SECONDS -lt $end ] || die "timed out after ${secs}s waiting for $what"
    sleep 0.5
  done
}

export ROS_HOME=$tmp/ros_home ROS_LOG_DIR=$tmp/ros_log
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
export ROS_HOSTNAME=localhost
unset ROS_IP
[ -n "$port" ] || port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])') || die "no free port"
export ROS_MASTER_URI=http://localhost:$port

t0=$SECONDS
# ------------------------------------------------------------------ X display (Xvfb picks a free one)
exec 3>"$tmp/display"
start xvfb Xvfb -displayfd 3 -screen 0 "${screen}x24" -nolisten tcp +extension GLX -noreset
exec 3>&-
wait_for 20 "Xvfb to start" xvfb test -s "$tmp/display"
alive_or_die xvfb
DISPLAY=:$(tr -d '[:space:]' <"$tmp/display")
export DISPLAY
wait_for 20 "X display $DISPLAY" xvfb xdpyinfo
log "Xvfb on $DISPLAY ($screen), roscore on port $port"

# ------------------------------------------------------------------ roscore + sim node
start roscore roscore -p "$port"
wait_for 30 "roscore on $ROS_MASTER_URI" roscore rostopic list
alive_or_die roscore

start pcc_sim_node rosrun pcc_lab pcc_sim_node "${default_node_args[@]}" "$@"
wait_for 30 "pcc_sim_node services" pcc_sim_node rosservice info /start_loading
alive_or_die pcc_sim_node

call() {  # call SERVICE ARGS: rosservice call, fail unless it answers success: True
  local ans
  ans=$(timeout 600 rosservice call "$1" "$2" 2>&1) || die "rosservice call $1 '$2' failed: $ans"
  grep -q '^success: True' <<<"$ans" || die "$1 said no: $ans"
  log "$1: $(grep '^message:' <<<"$ans" | head -n 1)"
}
phase() { timeout 10 rostopic echo -n 1 /lab_status 2>/dev/null | sed -n 's/^phase: *"\{0,1\}\([a-z_]*\)"\{0,1\}.*/\1/p' | head -n 1; }

call /generate_sample "{seed: $seed}"

# ------------------------------------------------------------------ rviz (subscribed before the test ends)
# a copy of the config for a bare picture: full screen (no menu/tool bar), docks hidden, screenshot scale
# (the window geometry must match the screen: without a window manager it is not resized to it)
hide_left=true
[ "${PCC_SHOT_DOCKS:-0}" = 1 ] && hide_left=false  # keep the Displays panel: its Global Status shows TF trouble
sed -e "s/^\(  Hide Left Dock:\).*/\1 $hide_left/" -e 's/^\(  Hide Right Dock:\).*/\1 true/' -e "s/^\(      Scale:\).*/\1 $scale/" \
  -e "s/^\(  Width:\).*/\1 ${screen%x*}/" -e "s/^\(  Height:\).*/\1 ${screen#*x}/" \
  -e 's/^\(  [XY]:\).*/\1 0/' "$rviz_cfg" >"$tmp/shot.rviz" || die "cannot copy $rviz_cfg"
rviz_args=(-d "$tmp/shot.rviz" --fullscreen)
[ "$hide_left" = false ] && rviz_args=(-d "$tmp/shot.rviz")  # full screen hides the docks
start rviz env LIBGL_ALWAYS_SOFTWARE=1 rviz "${rviz_args[@]}"
t_rviz=$SECONDS
subscribed() { rostopic info /markers 2>/dev/null | sed -n '/^Subscribers:/,$p' | grep -q '\*'; }
wait_for 60 "rviz to subscribe to /markers" rviz subscribed
alive_or_die rviz
log "rviz subscribed to /markers"

call /set_confinement "{pressure: $pressure}"
call /start_loading "{}"

# ------------------------------------------------------------------ wait for the sample to fail
end=$((SECONDS + test_timeout))
last=""
while :; do
  alive_or_die pcc_sim_node
  alive_or_die rviz
  p=$(phase)
  if [ "$p" != "$last" ]; then log "phase: ${p:-?}"; last=$p; fi
  case "$p" in
    done) break ;;
    post_peak) [ "$until_phase" = post_peak ] && break ;;
    error) die "simulation error: $(timeout 10 rostopic echo -n 1 /lab_status 2>/dev/null | grep '^message:')" ;;
  esac
  [ $SECONDS -lt $end ] || die "test did not reach '$until_phase' within ${test_timeout}s (last phase '${p:-?}'); raise PCC_SHOT_TIMEOUT"
  sleep 2
done
t_test=$((SECONDS - t0))

# let rviz draw the last marker array (and at least $settle s since it started)
sleep 3
rest=$((settle - (SECONDS - t_rviz)))
[ $rest -gt 0 ] && sleep $rest
alive_or_die rviz

# ------------------------------------------------------------------ grab, trim, check
import -window root "$tmp/raw.png" || die "import -window root failed on $DISPLAY"
# trim the white around the sample, keep a small margin, and store as a 256-colour PNG (a third of the
# size of the RGB one, no visible difference: the picture has few distinct colours)
trim=(-fuzz 2% -trim +repage -bordercolor white -border 12)
[ "$hide_left" = false ] && trim=()  # the whole window: the Displays panel beside the sample
convert "$tmp/raw.png" "${trim[@]}" -strip -dither None -colors 256 \
  "PNG8:$out" || die "convert failed"
colors=$(convert "$out" -format '%k' info:) || die "cannot read $out"
[ "${colors:-0}" -gt 50 ] || die "screenshot looks blank ($colors colours): rviz drew nothing? see $tmp/rviz.log"
ok=1
kb=$(du -k "$out" | cut -f1)
[ "$kb" -le 500 ] || log "warning: $out is ${kb} KB (over 500 KB)"
log "wrote $out ($(convert "$out" -format '%wx%h' info:), $(du -k "$out" | cut -f1) KB, $colors colours); test took ${t_test}s, total $((SECONDS - t0))s"
