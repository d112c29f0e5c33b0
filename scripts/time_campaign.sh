#!/bin/bash
# Time the whole 0.15 mm Table 7 matrix in one `pcc_lab campaign` (issue 29, scope item 3), from nothing, with
# the idle peer bench before and after it (the host's speed varies; see docs/benchmark.md):
#   bash scripts/time_campaign.sh OUT [BUILD]     (OUT must not hold runs yet; BUILD: ../main_build)
#   PCC_MAX_BENCH_NS=15 bash scripts/time_campaign.sh OUT   only on an idle host (the bench at most 15 ns; else exit 3)
# writes OUT/{bench_before,bench_after}.txt, start.txt, end.txt, time.txt (/usr/bin/time -v), rc.txt,
# campaign_stdout.json and the campaign's own files; then scripts/campaign_time_summary.py OUT.
set -eu
out=${1:?usage: time_campaign.sh OUT [BUILD]}
bin=${2:-../main_build}/devel/lib/pcc_lab/pcc_lab
case_dir=../shared/bench/peer-2d-bonded/lammps
if [ -n "${PCC_MAX_BENCH_NS:-}" ]; then
  /usr/bin/python3 -c "import math, sys; v = float(sys.argv[1]); sys.exit(0 if math.isfinite(v) and v > 0 else 1)" \
    "$PCC_MAX_BENCH_NS" 2>/dev/null || { echo "time_campaign: PCC_MAX_BENCH_NS must be a positive number of ns, got '$PCC_MAX_BENCH_NS'" >&2; exit 2; }
fi
mkdir -p "$out"
bench() { date -u +%FT%TZ; "$bin" bench --case "$case_dir" --threads 1 --steps 4000 | tail -1; }
[ -d "$case_dir" ] && bench > "$out/bench_before.txt" 2>&1 || echo "no peer case: no bench" > "$out/bench_before.txt"
# PCC_MAX_BENCH_NS=X: start only on a host whose bench reads at most X ns per particle-step (exit 3 otherwise)
if [ -n "${PCC_MAX_BENCH_NS:-}" ]; then
  ns=$(grep -o '"ns_per_particle_step":[0-9.]*' "$out/bench_before.txt" | cut -d: -f2)
  if [ -z "$ns" ] || ! /usr/bin/python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) else 1)" "$ns" "$PCC_MAX_BENCH_NS"; then
    echo "time_campaign: the bench reads ${ns:-nothing} ns per particle-step, above PCC_MAX_BENCH_NS=$PCC_MAX_BENCH_NS: not started" >&2
    exit 3
  fi
fi
date -u +%FT%TZ > "$out/start.txt"
set +e
/usr/bin/time -v -o "$out/time.txt" "$bin" campaign --matrix table7 --config config/limestone_r015.yaml --seeds 5 \
  --out "$out" --workers 1 --threads 2 > "$out/campaign_stdout.json"
echo $? > "$out/rc.txt"
set -e
date -u +%FT%TZ > "$out/end.txt"
[ -d "$case_dir" ] && bench > "$out/bench_after.txt" 2>&1 || true
/usr/bin/python3 scripts/campaign_time_summary.py "$out" > /dev/null
