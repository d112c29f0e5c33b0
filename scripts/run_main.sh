#!/usr/bin/env bash
# The main job: install, build, then run the default lab test on uncorroded (air) limestone and on the
# same sample (same seed) after 60 days in the pH 3 solution; write HDF5 + JSON results and PNG plots.
# Results go to $PCC_RESULTS (default <repo>/results).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$("$repo/scripts/setup.sh" | tail -n 1)
out=${PCC_RESULTS:-$repo/results}
mkdir -p "$out"
bin="$build/devel/lib/pcc_lab/pcc_lab"
seed=${PCC_SEED:-1}
echo "[main] air (Table 3 material, 10 MPa confinement), seed $seed -> $out" >&2
"$bin" biaxial --seed "$seed" --out "$out/air_default.h5" | tail -n 1 > "$out/air_default.json"
echo "[main] pH3, 60 days of corrosion, same sample" >&2
"$bin" biaxial --seed "$seed" --solution pH3 --days 60 --out "$out/pH3_60d.h5" | tail -n 1 > "$out/pH3_60d.json"
/usr/bin/python3 "$repo/scripts/plot_result.py" "$out/air_default.h5" -o "$out/air_default.png" --label "air (Table 3)"
/usr/bin/python3 "$repo/scripts/plot_result.py" "$out/air_default.h5" "$out/pH3_60d.h5" -o "$out/pH3_vs_air.png" \
  --label "air" --label "pH3, 60 d"
/usr/bin/python3 - "$out/air_default.json" "$out/pH3_60d.json" <<'PY'
import json, sys
a, c = (json.load(open(p)) for p in sys.argv[1:3])
print("%-28s %12s %12s" % ("", "air", "pH3 60 d"))
for k in ["bond_damage", "peak_axial_stress_mpa", "peak_deviatoric_stress_mpa", "youngs_modulus_gpa",
          "poisson_ratio", "crack_initiation_stress_mpa", "tensile_cracks", "shear_cracks", "wall_seconds"]:
    fa, fc = a.get(k), c.get(k)
    f = (lambda v: "%12.3f" % v if isinstance(v, float) else "%12s" % v)
    print("%-28s %s %s" % (k, f(fa), f(fc)))
PY
echo "[main] results in $out: air_default.{h5,json,png} pH3_60d.{h5,json} pH3_vs_air.png" >&2
