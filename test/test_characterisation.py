#!/usr/bin/python3
"""Test of the characterisation campaign and scripts/characterisation_figures.py (issue 27).

  /usr/bin/python3 test/test_characterisation.py BIN

Runs `pcc_lab campaign --matrix characterisation --seeds 1` on the small samples (20 x 40 mm rectangles and
30 mm discs, Rmin 0.4 mm, 49 runs on both cores, about 25 s), checks characterisation.csv (the issue's columns,
one row per condition, strengths falling with the bond damage, the UCS of the campaign equal to `pcc_lab ucs`),
the resumed run and the one-condition summary, then the figures' content (circles and envelopes per panel).
Last line printed: "N passed, M failed" (unittest); exit status 0 only if nothing failed.
"""
import csv
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pychecks import check, run_checks  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "scripts", "characterisation_figures.py")
SMALL = ["sample.width=0.02", "sample.height=0.04", "sample.rmin=0.0004", "sample.diameter=0.03",
         "test.axial_strain_rate=5"]
COLUMNS = ("solution,days,d_p,ucs_mpa,ucs_std_mpa,tensile_strength_mpa,direct_tension_mpa,ucs_to_tensile,"
           "cohesion_mpa,friction_angle_deg,hoek_brown_sigci_mpa,hoek_brown_mi,seeds")
os.environ["PCC_FIGURE_DESCRIBE"] = "1"


def last_json(text):
    lines = [ln for ln in text.splitlines() if ln.strip()]
    return json.loads(lines[-1]) if lines else {}


def body():
    binary = os.path.abspath(sys.argv[1])
    tmp = tempfile.mkdtemp(prefix="characterisation_test_")
    out = os.path.join(tmp, "c")
    sets = [x for s in SMALL for x in ("--set", s)]
    try:
        cmd = [binary, "campaign", "--matrix", "characterisation", "--out", out, "--seeds", "1", "--quiet"] + sets
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=400)
        check("campaign exits 0", p.returncode == 0, p.stderr[-2000:])
        rep = last_json(p.stdout)
        check("49 cases (7 conditions x 7 tests) ran, 2 samples (a rectangle, a disc)",
              rep.get("cases") == 49 and rep.get("ran") == 49 and rep.get("samples_generated") == 2, str(rep))
        # where each run's time went (issue 29): phase_seconds, its parts >= 0 and within the run's wall time
        runs = [json.load(open(q)) for q in glob.glob(os.path.join(out, "runs", "*.json")) if not q.endswith(".failed.json")]
        ps = [r.get("phase_seconds") or {} for r in runs]
        check("every run JSON has phase_seconds (sample, flaws, corrosion, test), each >= 0, summing to about wall_seconds (the lab's own clock, 0.1 s)",
              runs and all(set(p) == {"sample", "flaws", "corrosion", "test"} and min(p.values()) >= 0 and
                           sum(p.values()) <= r["wall_seconds"] + 0.1 for p, r in zip(ps, runs)) and
              any(p.get("corrosion", 0) > 0 for p in ps), str(ps[:2]))
        with open(os.path.join(out, "characterisation.csv")) as f:
            header = f.readline().strip()
            rows = list(csv.DictReader([header] + f.read().splitlines()))
        check("characterisation.csv starts with the issue's columns", header.startswith(COLUMNS), header)
        check("one row per condition", [(r["solution"], float(r["days"])) for r in rows] ==
              [("air", 0), ("pH3", 60), ("pH5", 60), ("pH7", 60), ("distilled_water", 60), ("pH3", 20), ("pH3", 40)])
        by = {(r["solution"], float(r["days"])): r for r in rows}
        air, ph3 = by[("air", 0)], by[("pH3", 60)]
        check("air: no damage; pH3 60 d the most", float(air["d_p"]) == 0 and
              float(ph3["d_p"]) == max(float(r["d_p"]) for r in rows))
        for k in ("ucs_mpa", "tensile_strength_mpa", "direct_tension_mpa", "cohesion_mpa"):
            check("%s falls from air to pH3 60 d" % k, float(ph3[k]) < float(air[k]), "%s %s" % (air[k], ph3[k]))
        check("ucs_to_tensile = ucs / Brazilian", abs(float(air["ucs_to_tensile"]) - float(air["ucs_mpa"]) /
                                                     float(air["tensile_strength_mpa"])) < 1e-4 * float(air["ucs_to_tensile"]))
        check("friction angles and m_i positive", all(float(r["friction_angle_deg"]) > 0 and float(r["hoek_brown_mi"]) > 0 for r in rows))
        u = subprocess.run([binary, "ucs", "--quiet", "--seed", "1"] + sets, stdout=subprocess.PIPE, text=True, timeout=60)
        check("the campaign's intact UCS is `pcc_lab ucs` of the same seed (6 digits)",
              abs(float(air["ucs_mpa"]) - last_json(u.stdout)["ucs_mpa"]) < 1e-5 * float(air["ucs_mpa"]))
        p2 = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        check("resumed: every case skipped", last_json(p2.stdout).get("skipped") == 49, p2.stdout[-300:])
        one = os.path.join(tmp, "one")
        os.makedirs(os.path.join(one, "runs"))
        for f in os.listdir(os.path.join(out, "runs")):
            if f.startswith("pH3_60d_") and f.endswith(".json"):
                shutil.copy(os.path.join(out, "runs", f), os.path.join(one, "runs", f))
        p3 = subprocess.run([binary, "campaign", "--matrix", "characterisation", "--summary-only", "--out", one,
                             "--seeds", "1", "--solution", "pH3", "--days", "60"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, timeout=60)
        rows1 = list(csv.DictReader(open(os.path.join(one, "characterisation.csv"))))
        check("the one-condition summary (the ROS pipeline's) equals the campaign's row",
              p3.returncode == 0 and len(rows1) == 1 and rows1[0]["cohesion_mpa"] == ph3["cohesion_mpa"], p3.stderr[-500:])
        f = subprocess.run([sys.executable, SCRIPT, out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        check("characterisation_figures.py exits 0", f.returncode == 0, f.stderr[-1500:])
        d = json.load(open(os.path.join(out, "characterisation_mohr.png.json")))
        check("Mohr figure: 7 conditions, each 5 circles + Mohr-Coulomb + Hoek-Brown",
              sum(1 for p in d["panels"] if p["lines"]) == 7 and all(len(p["lines"]) == 7 for p in d["panels"] if p["lines"]),
              str([p["lines"] for p in d["panels"]]))
        v = json.load(open(os.path.join(out, "characterisation_vs_dp.png.json")))
        check("D_p figure: UCS, tensile (2 series), c, phi of 7 conditions",
              [p["lines"] for p in v["panels"]] == [[7], [7, 7], [7], [7]], str([p["lines"] for p in v["panels"]]))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print("usage: test_characterisation.py BIN", file=sys.stderr)
        sys.exit(2)
    sys.exit(run_checks(body, "characterisation"))
