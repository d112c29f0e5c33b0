#!/usr/bin/env bash
# The main job: install, build, then run the default corroded-limestone lab test and plot it.
# Results go to $PCC_RESULTS (default <repo>/results): HDF5, JSON summary and PNG plots.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$("$repo/scripts/setup.sh" | tail -n 1)
out=${PCC_RESULTS:-$repo/results}
mkdir -p "$out"
bin="$build/devel/lib/pcc_lab/pcc_lab"
echo "[main] default biaxial test (Table 3 material, 10 MPa confinement) -> $out" >&2
"$bin" biaxial --out "$out/air_default.h5" | tee "$out/air_default.json"
/usr/bin/python3 "$repo/scripts/plot_result.py" "$out/air_default.h5" -o "$out/air_default.png" --label "air (Table 3)"
echo "[main] results: $out/air_default.h5 $out/air_default.json $out/air_default.png" >&2
