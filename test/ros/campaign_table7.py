#!/usr/bin/python3
"""ROS integration test of scripts/run_campaign.py --matrix table7 (the flawed-sample campaign through the
virtual lab): two cases (air, beta 45 and 105, seed 1, tiny sample, one thread) each through a real
roslaunch of triaxial_test.launch (pcc_sim_node + load_frame_node, their own master), then checks
  - table8.csv has the columns of `pcc_lab campaign` and one row per case;
  - each lab JSON carries the crack analysis (n1, tips, coalescence) and its peak equals
    `pcc_lab biaxial --flaws two_flaw_beta<beta>` with the same config, seed and thread count (bit for bit);
  - a second invocation skips both cases (resumable).
  /usr/bin/python3 test/ros/campaign_table7.py PCC_LAB_BINARY   (inside the catkin environment:
  test/ros/run_with_ros.sh BUILD_DIR /usr/bin/python3 test/ros/campaign_table7.py BIN; CTest: ros_campaign_table7)
Last line: "N passed, M failed"; exit 0 only if nothing failed."""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "run_campaign.py")
TINY = "sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5"
results = {"passed": 0, "failed": 0}


def check(name, cond, detail=""):
    results["passed" if cond else "failed"] += 1
    print(("PASS " if cond else "FAIL ") + name + ("" if cond else "  [%s]" % detail), flush=True)


def main():
    if len(sys.argv) < 2:
        print("usage: campaign_table7.py PCC_LAB_BINARY", file=sys.stderr)
        return 2
    cli = os.path.abspath(sys.argv[1])
    tmp = tempfile.mkdtemp(prefix="ros_campaign_table7_")
    out = os.path.join(tmp, "lab")
    args = ["/usr/bin/python3", SCRIPT, "--matrix", "table7", "--only", "air", "--betas", "45,105", "--seeds", "1",
            "--threads", "1", "--no-logger", "--no-nmr", "--overrides", TINY, "--launch-arg", "plot:=false",
            "--timeout", "240", "--output-dir", out]
    try:
        p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
        print(p.stdout[-3000:])
        check("run_campaign.py --matrix table7 exits 0", p.returncode == 0, "rc %d" % p.returncode)
        with open(os.path.join(out, "table8.csv")) as f:
            lines = f.read().splitlines()
        # the contract columns first (the CLI campaign's table, written by the same writer: pcc_lab campaign
        # --summary-only --runs), then the columns added since (first-break measures)
        check("table8.csv header",
              lines[0].startswith("solution,beta_deg,runs,peak_mean_mpa,peak_std_mpa,sigma_i_mean_mpa,n1_mean,confinement_mpa,"),
              lines[0])
        check("table8_details.csv written by the same writer", os.path.exists(os.path.join(out, "table8_details.csv")))
        rows = list(csv.DictReader(lines))
        check("table8.csv rows: air 45 and air 105",
              [(r["solution"], r["beta_deg"], r["runs"]) for r in rows] == [("air", "45", "1"), ("air", "105", "1")], str(rows))
        for beta in (45, 105):
            name = "air_0d_seed1_two_flaw_beta%d" % beta
            with open(os.path.join(out, name + ".json")) as f:
                lab = json.load(f)
            check(name + ": done", lab.get("result") == "done", lab.get("message"))
            check(name + ": crack analysis in the lab summary",
                  all(k in lab for k in ("n1", "tips", "coalescence", "coalescence_stage", "bridge_cracks")) and
                  len(lab["tips"]) == 4, str(sorted(lab.keys())))
            # table7's default loading condition is uniaxial (confinement 0), as `pcc_lab campaign`
            cmd = [cli, "biaxial", "--quiet", "--seed", "1", "--threads", "1", "--flaws", "two_flaw_beta%d" % beta,
                   "--set", "test.confining_stress=0"]
            for s in TINY.split():
                cmd += ["--set", s]
            c = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
            ref = json.loads([ln for ln in c.stdout.splitlines() if ln.strip()][-1])
            for k in ("peak_axial_stress_mpa", "crack_initiation_stress_mpa", "n1", "coalescence", "tips", "tensile_cracks"):
                check("%s: %s lab == CLI" % (name, k), lab.get(k) == ref.get(k), "%r vs %r" % (lab.get(k), ref.get(k)))
            r = [x for x in rows if x["beta_deg"] == str(beta)]
            check(name + ": table8 peak is the run's", r and abs(float(r[0]["peak_mean_mpa"]) - lab["peak_axial_stress_mpa"]) < 0.006)
            check(name + ": uniaxial (confinement_mpa 0)", r and float(r[0]["confinement_mpa"]) == 0.0, str(r))
        p2 = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
        check("second invocation skips both cases", p2.returncode == 0 and p2.stdout.count("skipped") == 2, p2.stdout[-1500:])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("%d passed, %d failed" % (results["passed"], results["failed"]))
    return 0 if results["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
