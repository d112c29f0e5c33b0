#!/usr/bin/env bash
# Issue 25 studies (benchmarks, not tests; resumable: finished runs are skipped). From the repository root:
#   bash studies/issue25/run.sh [PCC_LAB]
# 1. the calibrated limestone, seeds 1-5: Table 4 check, crack onset and its rate-halving change;
# 2. pH3 60 d with the bond force scaled (the default) and kept, seeds 1-5;
# 3. the soft rock of config/materials, uniaxial, seeds 1-10.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
bin=${1:-$(dirname "$repo")/$(basename "$repo")_build/devel/lib/pcc_lab/pcc_lab}
out=$repo/studies/issue25
python3 "$repo/scripts/seed_study.py" --pcc-lab "$bin" --out "$out/limestone" --seeds 1-5 --workers 2 \
  --variant "rate1.25=" --variant "rate0.625=--set test.axial_strain_rate=0.625" \
  --variant "pH3_60d_scale=--solution pH3 --days 60" \
  --variant "pH3_60d_keep=--solution pH3 --days 60 --set corrosion.bond_force=keep"
python3 "$repo/scripts/seed_study.py" --pcc-lab "$bin" --out "$out/soft_rock" --seeds 1-10 --workers 2 \
  --variant "uniaxial=--config $repo/config/materials/soft_rock.yaml --set test.confining_stress=0"
