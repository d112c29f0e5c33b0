#!/usr/bin/env bash
# The main job: install, build, then run the virtual lab (roslaunch pcc_lab triaxial_test.launch) on
# uncorroded limestone (air) and on the same sample (same seed) after 60 days in the pH 3 solution.
# Each test leaves <name>.h5 (data logger), <name>.json (summary), <name>.png (plot), and the pH 3 test a
# rosbag; at the end a comparison plot and table. Results go to $PCC_RESULTS (default <repo>/results).
# Every process of the lab listens on loopback only (scripts/loopback, docs/ros.md); scripts/run_test runs
# triaxial_test.launch through roslaunch and exits with the test's status, so a failed test stops this script.
# Extra roslaunch args can follow, e.g.  bash scripts/run_main.sh resolution:=0.0004
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$("$repo/scripts/setup.sh" | tail -n 1)
out=${PCC_RESULTS:-$repo/results}
mkdir -p "$out"
set +u
source "$build/devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost
unset ROS_MASTER_URI
seed=${PCC_SEED:-1}
echo "[main] air reference (the calibrated limestone, 10 MPa confinement), seed $seed -> $out" >&2
"$repo/scripts/loopback" "$repo/scripts/run_test" solution:=air days:=0 seed:="$seed" output_dir:="$out" test_name:=air_seed"$seed" "$@"
echo "[main] pH3, 60 days of corrosion, same sample, recorded with rosbag" >&2
"$repo/scripts/loopback" "$repo/scripts/run_test" solution:=pH3 days:=60 seed:="$seed" output_dir:="$out" test_name:=pH3_60d_seed"$seed" record:=true "$@"
/usr/bin/python3 "$repo/scripts/bag_to_csv" "$out/pH3_60d_seed$seed.bag"   # flat CSVs of the recorded test
/usr/bin/python3 - "$out/pH3_60d_seed${seed}_csv/stress_strain.csv" "$out/pH3_60d_seed$seed.json" <<'PY'
import csv, json, sys
peak = max(float(r["axial_stress"]) for r in csv.DictReader(open(sys.argv[1])))
want = json.load(open(sys.argv[2]))["peak_axial_stress_mpa"] * 1e6  # MPa in the JSON: rounding of the * 1e6
if abs(peak - want) > 1e-12 * abs(want):
    sys.exit("[main] the bag's stress_strain.csv peaks at %r Pa, the summary at %r Pa" % (peak, want))
print("[main] the bag's CSV peak equals the summary's: %.6g Pa" % peak, file=sys.stderr)
PY
/usr/bin/python3 "$repo/scripts/plot_result.py" "$out/air_seed$seed.h5" "$out/pH3_60d_seed$seed.h5" -o "$out/pH3_vs_air.png" \
  --label "air" --label "pH3, 60 d"
/usr/bin/python3 - "$out/air_seed$seed.json" "$out/pH3_60d_seed$seed.json" <<'PY' | tee "$out/pH3_vs_air.txt"
import json, sys
a, c = (json.load(open(p)) for p in sys.argv[1:3])
for j, p in ((a, sys.argv[1]), (c, sys.argv[2])):
    if j.get("result", "done") != "done":
        sys.exit("[main] test failed: %s: %s" % (p, j.get("message")))
print("%-28s %12s %12s" % ("", "air", "pH3 60 d"))
for k in ["bond_damage", "peak_axial_stress_mpa", "peak_deviatoric_stress_mpa", "youngs_modulus_gpa",
          "poisson_ratio", "crack_initiation_stress_mpa", "tensile_cracks", "shear_cracks", "residual_stress_mpa",
          "confinement_error_max_mpa", "wall_seconds"]:
    f = lambda v: "%12.3f" % v if isinstance(v, float) else "%12s" % v
    print("%-28s %s %s" % (k, f(a.get(k)), f(c.get(k))))
print("Table 4 (lab, air): peak 230.32 MPa, E 55.45 GPa, nu 0.23")
PY
echo "[main] results in $out: air_seed$seed.{h5,json,png}, pH3_60d_seed$seed.{h5,json,png,bag}, pH3_60d_seed${seed}_csv/, pH3_vs_air.{png,txt}" >&2
