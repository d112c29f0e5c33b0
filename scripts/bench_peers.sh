#!/usr/bin/env bash
# bench_peers.sh -- time peer DEM engines (LAMMPS, ESyS-Particle, optionally Yade) and pcc_lab on the
# same machine, one right after the other, on the shared 2D bonded-compression case
# (<workspace>/shared/bench/peer-2d-bonded, see its README.md and docs/benchmark.md).
#
# usage: scripts/bench_peers.sh [--steps N] [--repeats N] [--out FILE] [--with-yade]
#                               [--only LIST] [--no-install] [--keep] [--case DIR] [--timeout S]
#   --steps N     steps per run (default 20000 = 1 % strain; LAMMPS -var nsteps, ESyS/Yade NSTEPS, pcc --steps)
#   --repeats N   repeats for LAMMPS and pcc_lab (default 3); the figure is the fastest repeat.
#                 ESyS and Yade always do 2 repeats (fixed in their shared run scripts).
#   --out FILE    markdown summary (default /tmp/bench_peers_summary.md)
#   --with-yade   also install and run Yade (slow: ~2 min a run at 20000 steps)
#   --only LIST   run only these engines, comma-separated from lammps,esys,pcc,yade (default: all asked for)
#   --no-install  do not apt-get anything (fail if a peer is missing)
#   --keep        keep the temporary work folder (logs); it is always kept when a run failed
#   --case DIR    case folder (default $PCC_BENCH_CASE or <repo>/../shared/bench/peer-2d-bonded)
#   --timeout S   wall-clock limit per run in seconds (per shared script for ESyS/Yade; default 3600)
# env: PCC_BIN  pcc_lab binary (default: first existing of $PCC_BUILD_DIR/devel/lib/pcc_lab/pcc_lab and
#               <repo>/../<repo-name>_build/devel/lib/pcc_lab/pcc_lab); skipped with a message if missing.
# Exit status: 0 when every peer that was asked for ran (a missing pcc_lab binary is only a skip), 1 otherwise.
set -uo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
STEPS=20000
REPEATS=3
OUT=/tmp/bench_peers_summary.md
WITH_YADE=0
INSTALL=1
KEEP=0
TIMEOUT=3600
CASE=${PCC_BENCH_CASE:-}
ONLY=""

usage() { sed -n '2,21p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
die() { echo "[bench] error: $*" >&2; exit 1; }
posint() { [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "$1 needs a positive integer, got '$2'"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --steps)     [ $# -ge 2 ] || die "--steps needs a value"; posint "$1" "$2"; STEPS=$2; shift 2;;
    --repeats)   [ $# -ge 2 ] || die "--repeats needs a value"; posint "$1" "$2"; REPEATS=$2; shift 2;;
    --out)       [ $# -ge 2 ] || die "--out needs a value"; OUT=$2; shift 2;;
    --case)      [ $# -ge 2 ] || die "--case needs a value"; CASE=$2; shift 2;;
    --timeout)   [ $# -ge 2 ] || die "--timeout needs a value"; posint "$1" "$2"; TIMEOUT=$2; shift 2;;
    --only)      [ $# -ge 2 ] || die "--only needs a value"; ONLY=$2; shift 2;;
    --with-yade) WITH_YADE=1; shift;;
    --no-install) INSTALL=0; shift;;
    --keep)      KEEP=1; shift;;
    -h|--help)   usage; exit 0;;
    *) usage >&2; die "unknown argument '$1'";;
  esac
done

for e in ${ONLY//,/ }; do case $e in lammps|esys|pcc|yade) ;; *) die "--only: unknown engine '$e'";; esac; done
[[ ",$ONLY," == *,yade,* ]] && WITH_YADE=1
want() { [ -z "$ONLY" ] || [[ ",$ONLY," == *",$1,"* ]]; }   # engine selected?
# nproc before OMP_NUM_THREADS=1 is exported below: GNU nproc honours OMP_NUM_THREADS.
NPROC=$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)
NPROC_ALL=$(nproc --all)

log() { echo "[bench $(date +%T)] $*" >&2; }
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }

# ---------------------------------------------------------------- case folder
if [ -z "$CASE" ]; then
  for c in "$(dirname "$repo")/shared/bench/peer-2d-bonded" /work/shared/bench/peer-2d-bonded; do
    [ -d "$c" ] && { CASE=$c; break; }
  done
fi
[ -n "$CASE" ] && [ -f "$CASE/lammps/bench.in" ] && [ -f "$CASE/esys/run_esys.sh" ] ||
  die "shared case folder not found (looked for peer-2d-bonded with lammps/bench.in); use --case DIR"
CASE=$(cd "$CASE" && pwd)
case "$OUT" in /*) ;; *) OUT="$PWD/$OUT";; esac

# ---------------------------------------------------------------- pcc_lab binary
PCC_BIN=${PCC_BIN:-}
if [ -z "$PCC_BIN" ]; then
  for c in ${PCC_BUILD_DIR:+"$PCC_BUILD_DIR/devel/lib/pcc_lab/pcc_lab"} \
           "$(dirname "$repo")/$(basename "$repo")_build/devel/lib/pcc_lab/pcc_lab"; do
    [ -x "$c" ] && { PCC_BIN=$c; break; }
  done
  PCC_BIN=${PCC_BIN:-"$(dirname "$repo")/$(basename "$repo")_build/devel/lib/pcc_lab/pcc_lab"}
fi

# ---------------------------------------------------------------- install peers (idempotent)
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
pkgs=()
want lammps && pkgs+=(lammps)
want esys && pkgs+=(esys-particle)
[ $WITH_YADE = 1 ] && want yade && pkgs+=(yade python3-yade)
missing=()
for p in "${pkgs[@]}"; do installed "$p" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  [ $INSTALL = 1 ] || die "missing packages (and --no-install given): ${missing[*]}"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  log "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq || die "apt-get update failed"
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 || die "apt-get install failed"
else
  log "peer packages present: ${pkgs[*]:-none needed}"
fi
need=(/usr/bin/python3)   # Debian python on purpose: a pyenv/venv python3 on PATH lacks the esys module
want lammps && need+=(lmp mpirun)
want esys && need+=(esysparticle mpirun)
[ $WITH_YADE = 1 ] && want yade && need+=(yade)
for b in "${need[@]}"; do command -v "$b" >/dev/null || die "'$b' not on PATH after install"; done
pkgver() { dpkg-query -W -f='${Version}' "$1" 2>/dev/null | sed 's/+.*//'; }

# mpirun as root (containers): Open MPI refuses without these; one thread per rank for LAMMPS.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1

# ---------------------------------------------------------------- writable copy of the case
work=$(mktemp -d /tmp/bench_peers.XXXXXX) || die "mktemp failed"
cp -r "$CASE"/. "$work"/ || die "copy of $CASE failed"
chmod -R u+w "$work"
FAILED=0
cleanup() {
  if [ $KEEP = 1 ] || [ $FAILED != 0 ]; then log "work folder kept: $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
mkdir -p "$work/lammps/logs" "$work/pcc_logs"
log "case $CASE copied to $work; steps=$STEPS repeats=$REPEATS; pcc_lab binary: $PCC_BIN"
LOAD_START=$(loadavg)
rows=()     # "engine|model|threads|ns_p|ns_b"
notes=()
rowfmt() { printf '%s|%s|%s|%s|%s' "$@"; }

# ---------------------------------------------------------------- one LAMMPS run (as lammps/run_lammps.sh)
# run_lammps.sh itself is not called: it hard-codes 3 repeats and also runs the all-atom wall variant.
lammps_run() {  # np rep
  local np=$1 rep=$2 tag=np$1_band5_rep$2
  pushd "$work/lammps" >/dev/null || return 1
  echo "$(date +%T) load=$(loadavg) start $tag" >> logs/loadavg.txt
  if [ "$np" = 1 ]; then
    timeout "$TIMEOUT" lmp -in bench.in -var nsteps "$STEPS" -var band 5 -log logs/$tag.log -screen none
  else
    timeout "$TIMEOUT" mpirun -np "$np" --bind-to core lmp -in bench.in -var nsteps "$STEPS" -var band 5 \
      -log logs/$tag.log -screen none
  fi
  local rc=$?
  echo "$(date +%T) load=$(loadavg) end   $tag rc=$rc" >> logs/loadavg.txt
  popd >/dev/null
  [ $rc = 0 ] || log "LAMMPS $tag failed (rc=$rc), see $work/lammps/logs/$tag.log"
  return $rc
}

# ---------------------------------------------------------------- one pcc_lab run
PCC_OK=0; [ -x "$PCC_BIN" ] && PCC_OK=1
want pcc || PCC_OK=0
want pcc && [ $PCC_OK = 0 ] && log "pcc_lab binary not found or not executable: $PCC_BIN -- skipping our engine (set PCC_BIN)"
pcc_run() {  # threads rep
  local t=$1 rep=$2 f="$work/pcc_logs/t$1_rep$2"
  echo "$(date +%T) load=$(loadavg) start pcc t$t rep$rep" >> "$work/pcc_logs/loadavg.txt"
  timeout "$TIMEOUT" "$PCC_BIN" bench --case "$work/lammps" --threads "$t" --steps "$STEPS" >"$f.out" 2>"$f.err"
  local rc=$?
  echo "$(date +%T) load=$(loadavg) end   pcc t$t rep$rep rc=$rc" >> "$work/pcc_logs/loadavg.txt"
  [ $rc = 0 ] || { log "pcc_lab --threads $t failed (rc=$rc): $(tail -n 3 "$f.err" | tr '\n' ' ')"; return $rc; }
  grep -v '^[[:space:]]*$' "$f.out" | tail -n 1 > "$f.json"
}

# LAMMPS and pcc_lab interleaved repeat by repeat, so that a load change hits both alike.
LAMMPS_FAIL=0; PCC_FAIL=0
for rep in $(seq 1 "$REPEATS"); do
  for np in 1 2; do
    want lammps || continue
    log "LAMMPS band 5, $np rank(s), repeat $rep/$REPEATS"
    lammps_run "$np" "$rep" || LAMMPS_FAIL=1
  done
  if [ $PCC_OK = 1 ]; then
    for t in 1 2; do
      log "pcc_lab, $t thread(s), repeat $rep/$REPEATS"
      pcc_run "$t" "$rep" || PCC_FAIL=1
    done
  fi
done

plural() { [ "$1" = 1 ] && echo "1 $2" || echo "$1 ${2}s"; }
# LAMMPS summary via the shared summarize_lammps.py (fastest repeat = loop_min)
if want lammps; then
LV=$(sed -n '1s/^LAMMPS (\(.*\))$/\1/p' "$work/lammps/logs/np1_band5_rep1.log" 2>/dev/null)
LV=${LV:-$(pkgver lammps)}
LMODEL="central harmonic bonds (no shear/moment) + Hookean friction contacts; walls act on atoms within 5 (band 5)"
if ( cd "$work/lammps" && /usr/bin/python3 summarize_lammps.py logs/np*_band5_rep*.log > summary.txt ); then
  cat "$work/lammps/summary.txt" >&2
  # columns: np walls atoms bonds steps loop_min loop_med ns/p-st ns/b-st ...
  for np in 1 2; do
    line=$(awk -v np=$np '$1==np && $2=="band5" {print $8, $9; exit}' "$work/lammps/summary.txt")
    if [ -n "$line" ]; then
      rows+=("$(rowfmt "LAMMPS $LV" "$LMODEL" "$(plural $np rank)" ${line% *} ${line#* })")
    else
      rows+=("$(rowfmt "LAMMPS $LV" "$LMODEL" "$(plural $np rank)" "FAILED" "-")"); LAMMPS_FAIL=1
    fi
  done
else
  LAMMPS_FAIL=1; rows+=("$(rowfmt "LAMMPS $LV" "$LMODEL" "1, 2 ranks" "FAILED" "-")")
fi
[ $LAMMPS_FAIL = 0 ] || FAILED=1
fi

# pcc_lab summary from the JSON last lines (fastest repeat)
PMODEL="pcc_lab full parallel bond model"
PV="pcc_lab $(git -C "$repo" describe --always --dirty 2>/dev/null || echo '(no commit yet)')"
if ! want pcc; then :
elif [ $PCC_OK = 1 ]; then
  for t in 1 2; do
    r=$(/usr/bin/python3 - "$work/pcc_logs" "$t" "$STEPS" <<'EOF'
import json, glob, sys
d, t, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
best = None; warn = []
for fn in sorted(glob.glob('%s/t%d_rep*.json' % (d, t))):
    try:
        j = json.loads(open(fn).read())
        p, b = float(j['ns_per_particle_step']), float(j['ns_per_bond_step'])
    except Exception as e:
        warn.append('%s: bad JSON last line (%s)' % (fn.rsplit('/', 1)[-1], e)); continue
    if int(j.get('threads', t)) != t: warn.append('threads=%s, asked %d' % (j.get('threads'), t))
    if int(j.get('steps', steps)) != steps: warn.append('steps=%s, asked %d' % (j.get('steps'), steps))
    if int(j.get('particles', 10000)) != 10000 or int(j.get('bonds', 20786)) != 20786:
        warn.append('particles=%s bonds=%s (case has 10000 / 20786)' % (j.get('particles'), j.get('bonds')))
    if best is None or p < best[0]: best = (p, b)
print('%.1f|%.1f|%s' % (best + ('; '.join(sorted(set(warn))),)) if best else 'FAILED|-|' + '; '.join(warn))
EOF
)
    IFS='|' read -r np_ nb_ w_ <<<"$r"
    [ -n "$w_" ] && notes+=("pcc_lab $t thread(s): $w_")
    [ "$np_" = FAILED ] && PCC_FAIL=1
    rows+=("$(rowfmt "$PV" "$PMODEL" "$(plural $t thread)" "$np_" "$nb_")")
  done
  [ $PCC_FAIL = 0 ] || FAILED=1
else
  rows+=("$(rowfmt "$PV" "$PMODEL (skipped: binary not built)" "1, 2 threads" "-" "-")")
  notes+=("pcc_lab skipped: no executable at $PCC_BIN (build it, or set PCC_BIN).")
fi

# ---------------------------------------------------------------- ESyS-Particle via the shared script
if want esys; then
EV=$(pkgver esys-particle)
EMODEL="rotational bonds (normal, shear, twist, bending) + linear frictional contacts, local damping 0.2"
log "ESyS-Particle: shared esys/run_esys.sh, NSTEPS=$STEPS, 1 and 2 workers x 2 repeats"
( cd "$work/esys" && NSTEPS=$STEPS timeout "$TIMEOUT" ./run_esys.sh ) >&2
for w in 1 2; do
  r=$(grep -h "ESYSBENCH mode=.* workers=$w " "$work"/esys/logs/w${w}_rep*.out 2>/dev/null |
      sed -n 's/.*ns\/particle-step=\([0-9.]*\) *ns\/bond-step=\([0-9.]*\).*/\1 \2/p' | sort -g | head -n 1)
  if [ -n "$r" ]; then
    rows+=("$(rowfmt "ESyS-Particle $EV" "$EMODEL" "$(plural $w worker)" ${r% *} ${r#* })")
  else
    FAILED=1; rows+=("$(rowfmt "ESyS-Particle $EV" "$EMODEL" "$(plural $w worker)" "FAILED" "-")")
    log "ESyS $w worker(s) failed: $(tail -n 5 "$work"/esys/logs/w${w}_rep1.out 2>/dev/null | tr '\n' ' ')"
  fi
done
notes+=("ESyS runs 1 master + W worker MPI processes (mpirun -np W+1 --oversubscribe, the master polls, so even 1 worker keeps 2 cores busy); its time is the Python step loop (moveWallBy + runTimeStep).")
fi

# ---------------------------------------------------------------- Yade (optional)
if [ $WITH_YADE = 1 ] && want yade; then
  YV=$(pkgver yade)
  YMODEL="CohFrictMat cohesive contacts with moments (3D monolayer, 2D DOFs), damping 0.2"
  # yade_bench.py reads lammps/make_bonds.out (radius shrink factor), which the shared folder lacks:
  # regenerate it from packed.data in a scratch folder, leaving the case files untouched.
  if [ ! -f "$work/lammps/make_bonds.out" ]; then
    mkdir -p "$work/regen" && cp "$work/lammps/packed.data" "$work/regen/"
    ( cd "$work/regen" && /usr/bin/python3 "$work/lammps/make_bonds.py" 0.01 1000 5e4 > make_bonds.out ) &&
      cp "$work/regen/make_bonds.out" "$work/lammps/make_bonds.out"
    for f in packing.txt bonds.txt; do
      cmp -s "$work/regen/$f" "$work/lammps/$f" || notes+=("Yade: regenerated $f differs from the shared one.")
    done
  fi
  log "Yade: shared yade/run_yade.sh, NSTEPS=$STEPS, 1 and 2 threads x 2 repeats"
  ( cd "$work/yade" && NSTEPS=$STEPS timeout "$TIMEOUT" ./run_yade.sh ) >&2
  for j in 1 2; do
    r=$(grep -h "YADEBENCH steps=.* threads=$j\$" "$work"/yade/logs/j${j}_rep*.out 2>/dev/null |
        sed -n 's/.*ns\/particle-step=\([0-9.]*\) *ns\/bond-step=\([0-9.]*\).*/\1 \2/p' | sort -g | head -n 1)
    if [ -n "$r" ]; then
      rows+=("$(rowfmt "Yade $YV" "$YMODEL" "$(plural $j thread)" ${r% *} ${r#* })")
    else
      FAILED=1; rows+=("$(rowfmt "Yade $YV" "$YMODEL" "$(plural $j thread)" "FAILED" "-")")
    fi
  done
fi

# ---------------------------------------------------------------- summary table
LOAD_END=$(loadavg)
[ $FAILED = 0 ] || notes+=("Some runs FAILED: logs kept in $work (lammps/logs, esys/logs, yade/logs, pcc_logs).")
cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)
mkdir -p "$(dirname "$OUT")"
{
  echo "# Peer benchmark: 2D bonded-particle compression (peer-2d-bonded: 10000 disks, 20786 bonds)"
  echo
  echo "- date: $(date '+%Y-%m-%d %H:%M:%S %Z')"
  echo "- host: $(hostname), nproc: $NPROC$([ "$NPROC" = "$NPROC_ALL" ] || echo " (of $NPROC_ALL)"), CPU: ${cpu:-unknown}"
  echo "- steps per run: $STEPS; repeats: $REPEATS for LAMMPS and pcc_lab$(want esys || { [ $WITH_YADE = 1 ] && want yade; } && echo ", 2 for ESyS/Yade (fixed by their shared scripts)"); figure = fastest repeat"
  echo "- load average (1/5/15 min): start $LOAD_START, end $LOAD_END"
  echo
  echo "| engine | model | threads / ranks | ns per particle-step | ns per bond-step |"
  echo "|---|---|---|---|---|"
  for r in "${rows[@]}"; do echo "| ${r//|/ | } |"; done
  echo
  if [ ${#notes[@]} -gt 0 ]; then
    for n in "${notes[@]}"; do echo "- $n"; done
  fi
  echo "- ns per particle-step = loop wall time / (particles x steps), wall clock with all threads/ranks together."
} > "$OUT.tmp.$$" && mv "$OUT.tmp.$$" "$OUT"
echo
cat "$OUT"
log "summary written to $OUT"
[ $FAILED = 0 ] || log "some runs FAILED (logs in $work)"
exit $FAILED
