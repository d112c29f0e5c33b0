#!/bin/bash
# The 1 M-disk scale run (issue 10, docs/benchmark.md "A full biaxial test at 1 M disks"): genesis of the
# calibrated limestone at Rmin 0.0272 mm, then a 10 MPa biaxial test on it, checkpointed; rerun the same
# command after an interruption and it resumes from the last checkpoint (the genesis is kept once done).
#   scripts/bench_1m.sh [OUT_DIR] [--rate R] [--threads N] [--stop-fraction F]
# OUT_DIR (default /tmp/pcc_1m) gets sample_1m.h5 (225 MB), ckpt_1m.h5, result_1m.h5 and the logs; it
# needs about 1 GB. --rate: platen strain rate [1/s] (default 37.5, 30x the calibrated one, so the test
# fits a session; 1.25 is quasi-static and takes about 17 h). --stop-fraction: end the test when the axial
# stress falls below F x peak (test.stop_at_fraction_of_peak, default 0.5; with 0.8 the whole run took
# 88 min on 2 cores, 2026-12-20; at 0.5 it was still at 0.74 x peak after 98 min of loading).
# PCC_BIN: the pcc_lab binary.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(dirname "$here")"
out=/tmp/pcc_1m
rate=37.5
threads=2
stopf=0.5
while [ $# -gt 0 ]; do
  case "$1" in
    --rate) rate="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --stop-fraction) stopf="$2"; shift 2 ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    -*) echo "bench_1m.sh: unknown option $1" >&2; exit 2 ;;
    *) out="$1"; shift ;;
  esac
done
bin="${PCC_BIN:-${PCC_BUILD_DIR:-$repo/../$(basename "$repo")_build}/devel/lib/pcc_lab/pcc_lab}"
[ -x "$bin" ] || { echo "bench_1m.sh: no pcc_lab binary at $bin (set PCC_BIN)" >&2; exit 2; }
mkdir -p "$out"
export OMP_WAIT_POLICY=PASSIVE
timed() { /usr/bin/time -v "$@"; }
if [ ! -s "$out/sample_1m.h5" ]; then
  timed "$bin" genesis --set sample.rmin=2.72e-5 --threads "$threads" --force --out "$out/sample_1m.h5.tmp" \
    > "$out/genesis.json" 2> "$out/genesis.log"
  mv "$out/sample_1m.h5.tmp" "$out/sample_1m.h5"
fi
if [ -s "$out/ckpt_1m.h5" ]; then
  timed "$bin" biaxial --resume "$out/ckpt_1m.h5" --threads "$threads" --out "$out/result_1m.h5" \
    > "$out/biaxial.json" 2>> "$out/biaxial.log"
else
  timed "$bin" biaxial --sample "$out/sample_1m.h5" --set sample.rmin=2.72e-5 --set test.axial_strain_rate="$rate" \
    --set test.stop_at_fraction_of_peak="$stopf" \
    --threads "$threads" --force --checkpoint "$out/ckpt_1m.h5" --checkpoint-every 10000 --out "$out/result_1m.h5" \
    > "$out/biaxial.json" 2> "$out/biaxial.log"
fi
tail -n 1 "$out/biaxial.json"
