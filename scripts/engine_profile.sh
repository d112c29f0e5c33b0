#!/usr/bin/env bash
# engine_profile.sh: the engine measures of issue 29 in one run, on an otherwise idle machine: the peer case
# (shared/bench/peer-2d-bonded) on every backend, 1 and 2 threads, tiled to 1 M disks, the bytes per disk by
# structure, and where the time goes (perf, when installed) in the peer case and in a 0.15 mm campaign run.
#
#   scripts/engine_profile.sh [--out FILE.md] [--steps N] [--sample SAMPLE.h5]
#
# --out: the markdown summary (default /tmp/engine_profile.md); --steps: cycles per bench (default 4000);
# --sample: a 0.15 mm sample for the campaign-run profile (default studies/campaign_time_r015/samples/seed_1.h5;
# skipped when absent). PCC_BIN: the pcc_lab binary (default <repo>/../<repo>_build/devel/lib/pcc_lab/pcc_lab).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=/tmp/engine_profile.md
steps=4000
sample=$repo/studies/campaign_time_r015/samples/seed_1.h5
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --sample) sample=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/{/^#/p}' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "engine_profile.sh: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
[[ "$steps" =~ ^[0-9]+$ ]] || { echo "engine_profile.sh: --steps must be a whole number" >&2; exit 2; }
bin=${PCC_BIN:-$repo/../$(basename "$repo")_build/devel/lib/pcc_lab/pcc_lab}
[ -x "$bin" ] || { echo "engine_profile.sh: no pcc_lab at $bin (set PCC_BIN)" >&2; exit 2; }
case_dir=$repo/../shared/bench/peer-2d-bonded/lammps
[ -d "$case_dir" ] || { echo "engine_profile.sh: no peer case at $case_dir" >&2; exit 2; }
work=$(mktemp -d /tmp/engine_profile.XXXXXX)
trap 'rm -rf "$work"' EXIT

bench() {  # backend threads tile -> one JSON line
  "$bin" bench --case "$case_dir" --backend "$1" --threads "$2" --tile "$3" --steps "$4" 2>/dev/null | tail -n 1
}
{
  echo "# Engine profile ($(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -n 1), load $(cut -d' ' -f1-3 /proc/loadavg))"
  echo
  echo "Command: \`scripts/engine_profile.sh --steps $steps\` (fastest of 2 repeats per row)."
  echo
  echo "| backend | threads | disks | ns/particle-step | engine_total bytes/disk | peak RSS bytes/disk |"
  echo "|---|---|---|---|---|---|"
  for row in "avx512 1 1 $steps" "avx512 2 1 $steps" "avx2 1 1 $steps" "scalar 1 1 $steps" \
             "avx512 1 10 $((steps / 20))" "avx512 2 10 $((steps / 20))"; do
    set -- $row
    best=""
    for rep in 1 2; do
      j=$(bench "$1" "$2" "$3" "$4") || continue
      best=$(/usr/bin/python3 - "$j" "$best" <<'EOF'
import json, sys
d = json.loads(sys.argv[1])
old = json.loads(sys.argv[2]) if sys.argv[2] else None
print(json.dumps(d if old is None or d["ns_per_particle_step"] < old["ns_per_particle_step"] else old))
EOF
)
    done
    [ -n "$best" ] || { echo "| $1 | $2 | tile $3 | FAILED | |"; continue; }
    /usr/bin/python3 - "$best" "$1" "$2" <<'EOF'
import json, sys
d = json.loads(sys.argv[1])
print("| %s | %s | %d | %.1f | %.0f | %.0f |" % (sys.argv[2], sys.argv[3], d["particles"], d["ns_per_particle_step"],
      d.get("bytes_per_particle_by_structure", {}).get("engine_total", float("nan")), d["bytes_per_particle"]))
EOF
  done
  echo
  if command -v perf >/dev/null; then
    echo "## Where the time goes: the peer case, avx512, 1 thread (perf, self time)"
    echo
    perf record -q -F 999 -o "$work/bench.data" "$bin" bench --case "$case_dir" --threads 1 --steps "$steps" >/dev/null 2>&1 || true
    echo '```'
    perf report -q -i "$work/bench.data" --no-children --sort symbol 2>/dev/null | grep '%' | sed 's/ *- *- *$//' | head -n 8 || true
    echo '```'
    if [ -f "$sample" ]; then
      echo
      echo "## Where the time goes: a 0.15 mm campaign run (air, two_flaw_beta45, 1 thread, its first 60 s)"
      echo
      timeout -s INT 60 perf record -q -F 499 -o "$work/run.data" "$bin" biaxial --config "$repo/config/limestone_r015.yaml" \
        --sample "$sample" --flaws two_flaw_beta45 --set test.confining_stress=0 --threads 1 --quiet \
        --out "$work/run.h5" >/dev/null 2>&1 || true
      echo '```'
      perf report -q -i "$work/run.data" --no-children --sort symbol 2>/dev/null | grep '%' | sed 's/ *- *- *$//' | head -n 8 || true
      echo '```'
    fi
  fi
} | tee "$out"
