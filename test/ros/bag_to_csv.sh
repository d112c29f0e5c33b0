#!/usr/bin/env bash
# scripts/bag_to_csv on a recorded test (issue 31): a small pH3 test recorded as the main job records it
# (run_test record:=true), turned into flat CSVs: the peak of stress_strain.csv equals the summary's, cracks.csv
# has one row per crack event (the summary's tensile + shear + corrosion + before-loading counts), the typed
# summary is in the bag; a bad bag exits 2.
#   test/ros/bag_to_csv.sh BUILD_DIR      (CTest: ros_bag_to_csv)
set -u
source "$(dirname "${BASH_SOURCE[0]}")/shell_test_env.sh" "$@"
"$src/scripts/run_test" -p 11562 solution:=pH3 days:=20 \
  "overrides:=sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5" \
  threads:=1 nmr:=false plot:=false logger:=false record:=true output_dir:="$out" test_name:=rec >"$out/run.log" 2>&1 \
  || { echo "FAIL run_test record:=true"; tail -20 "$out/run.log"; exit 1; }
rosrun pcc_lab bag_to_csv "$out/rec.bag" >"$out/b2c.log" 2>&1 || { echo "FAIL bag_to_csv"; cat "$out/b2c.log"; exit 1; }
/usr/bin/python3 - "$out" <<'PY' || fail=1
import csv, json, sys
d = sys.argv[1]
j = json.load(open(d + "/rec.json"))
ss = list(csv.DictReader(open(d + "/rec_csv/stress_strain.csv")))
cr = list(csv.DictReader(open(d + "/rec_csv/cracks.csv")))
ts = list(csv.DictReader(open(d + "/rec_csv/test_summary.csv")))
ok = True
def check(name, cond, detail=""):
    global ok
    print(("PASS " if cond else "FAIL ") + name + ("" if cond else "  [%s]" % detail))
    ok = ok and cond
peak = max(float(r["axial_stress"]) for r in ss)
check("stress_strain.csv: the peak equals the summary's", peak == j["peak_axial_stress_mpa"] * 1e6, (peak, j["peak_axial_stress_mpa"]))
n = j["tensile_cracks"] + j["shear_cracks"] + j["corrosion_cracks"] + j["cracks_before_loading"]
check("cracks.csv: one row per crack event (%d)" % n, len(cr) == n, len(cr))
check("cracks.csv: flat (the same columns on every row)", all(len(r) == len(cr[0]) and None not in r for r in cr))
check("cracks.csv: seq_no runs 0, 1, 2, ...", [int(r["seq_no"]) for r in cr] == list(range(len(cr))))
check("every row has its frame_id", all(r["frame_id"] for r in ss + cr))
check("test_summary.csv: the typed summary, peak in Pa", len(ts) == 1 and float(ts[0]["peak_axial_stress"]) == peak, ts[:1])
sys.exit(0 if ok else 1)
PY
echo "not a bag" >"$out/bad.bag"
rosrun pcc_lab bag_to_csv "$out/bad.bag" >/dev/null 2>&1
[ $? = 2 ] && echo "PASS a file that is not a bag: exit 2" || { echo "FAIL a bad bag: not exit 2"; fail=1; }
exit $fail
