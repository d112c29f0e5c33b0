#!/usr/bin/python3
"""Test of the Table 7 campaign outputs and scripts/table8_figures.py (no pytest needed).

  /usr/bin/python3 test/test_table8_figures.py BIN

BIN is the pcc_lab binary. Runs `pcc_lab campaign --matrix table7 --seeds 2` on a tiny sample (16 x 32 mm,
Rmin 0.4 mm, ~480 disks, 30 runs, both cores) into a temp dir, checks table8.csv (the issue's exact columns),
table8.md and table8_details.csv (the crack-analysis columns: rock-bridge coalescence, wing cracks per tip),
then runs the figure script and checks the PNGs and the paired beta-effect table. About 30 s on 2 cores.
Last line printed: "N passed, M failed"; exit status 0 only if nothing failed.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pychecks import check, run_checks  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "scripts", "table8_figures.py")
TINY = ["sample.width=0.016", "sample.height=0.032", "sample.rmin=0.0004", "test.axial_strain_rate=5"]



# every figure script writes <png>.json beside each PNG: what it draws (src/pcc_lab/figures.py), checked below
os.environ["PCC_FIGURE_DESCRIBE"] = "1"

def is_png(path, min_bytes=20000):
    try:
        with open(path, "rb") as f:
            head = f.read(8)
        return head == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) >= min_bytes
    except OSError:
        return False


def main():
    if len(sys.argv) < 2:
        print("usage: test_table8_figures.py BIN", file=sys.stderr)
        return 2
    binary = os.path.abspath(sys.argv[1])
    tmp = tempfile.mkdtemp(prefix="table8_figures_test_")
    out = os.path.join(tmp, "campaign")
    try:
        cmd = [binary, "campaign", "--matrix", "table7", "--out", out, "--seeds", "2", "--quiet"]
        for s in TINY:
            cmd += ["--set", s]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=400)
        check("campaign exits 0", p.returncode == 0, p.stderr[-2000:])
        lines = [ln for ln in p.stdout.splitlines() if ln.strip()]
        rep = json.loads(lines[-1]) if lines else {}
        check("campaign JSON: 30 cases ran", rep.get("cases") == 30 and rep.get("ran") == 30, str(rep))

        with open(os.path.join(out, "table8.csv")) as f:
            header = f.readline().strip()
            rows = list(csv.DictReader([header] + f.read().splitlines()))
        # the columns first (a contract), then the first-break columns of issue 25
        check("table8.csv columns are the issue's",
              header == "solution,beta_deg,runs,peak_mean_mpa,peak_std_mpa,sigma_i_mean_mpa,n1_mean,confinement_mpa,"
                        "sigma_first_mean_mpa,n1_first_mean", header)
        check("table8.csv: the default loading condition of table7 is uniaxial (confinement_mpa 0)",
              all(float(r["confinement_mpa"]) == 0.0 for r in rows), str([r["confinement_mpa"] for r in rows][:3]))
        check("campaign JSON: confinement_mpa 0, two samples generated",
              rep.get("confinement_mpa") == 0.0 and rep.get("samples_generated") == 2, str(rep))
        check("one virgin sample per seed: samples/seed_1.h5, seed_2.h5 and their key records",
              all(os.path.isfile(os.path.join(out, "samples", "seed_%d.%s" % (k, e))) for k in (1, 2) for e in ("h5", "json")))
        j1 = json.load(open(os.path.join(out, "runs", "pH3_beta75_seed2.json")))
        check("run JSON: sample_file names the seed's sample, cracks_before_loading reported",
              j1.get("sample_file") == "samples/seed_2.h5" and "cracks_before_loading" in j1, str(j1.get("sample_file")))
        check("uniaxial: the genesis stress released without breaking bonds (<= 3 cracks before loading, every run)",
              all(json.load(open(os.path.join(out, "runs", f))).get("cracks_before_loading", 99) <= 3
                  for f in os.listdir(os.path.join(out, "runs")) if f.endswith(".json")))
        check("table8.csv has 15 rows of 2 runs", len(rows) == 15 and all(r["runs"] == "2" for r in rows), str(len(rows)))
        check("table8.csv solutions", sorted({r["solution"] for r in rows}) ==
              sorted(["air", "pH3", "pH5", "pH7", "distilled_water"]))
        check("n1 = sigma_i/sigma_p in (0, 1]", all(0 < float(r["n1_mean"]) <= 1 for r in rows))
        md = open(os.path.join(out, "table8.md")).read()
        check("table8.md has the coalescence and wing-crack columns",
              "bridge coalesced (pre-peak)" in md and "first tip cracks tensile" in md, md[:400])
        det = list(csv.DictReader(open(os.path.join(out, "table8_details.csv"))))
        check("table8_details.csv: one row per run", len(det) == 30, str(len(det)))
        need = ["coalescence", "coalescence_ratio", "coalescence_pre_peak", "coalescence_stage", "bridge_cracks",
                "flaws_linked", "first_tip_crack_mode", "tips_first_tensile", "first_crack_mode"]
        check("table8_details.csv crack-analysis columns", all(k in det[0] for k in need), str(list(det[0].keys())))
        check("coalescence_stage values",
              all(d["coalescence_stage"] in ("none", "initiation", "secondary", "failure") for d in det))
        check("a coalesced run has a ratio, an uncoalesced one none",
              all((d["coalescence"] == "1") == (d["coalescence_ratio"] not in ("nan", "-nan", "")) for d in det))
        j = json.load(open(os.path.join(out, "runs", "air_beta45_seed1.json")))
        check("run JSON: four tips, two inner", len(j["tips"]) == 4 and sum(t["inner"] for t in j["tips"]) == 2,
              json.dumps(j.get("tips")))

        fig = os.path.join(tmp, "figs")
        p = subprocess.run(["/usr/bin/python3", SCRIPT, out, "--out", fig, "--case", "air_beta45_seed1",
                            "--case", "pH3_beta105_seed2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           timeout=300)
        check("table8_figures.py exits 0", p.returncode == 0, p.stderr[-2000:])
        for n in ("fig11_peak_n1_vs_beta.png", "fig12_stages_air_beta45_seed1.png", "fig12_stages_pH3_beta105_seed2.png",
                  "fig10_first_cracks.png"):
            check(n, is_png(os.path.join(fig, n)))
        # what the figures draw (<png>.json, src/pcc_lab/figures.py)
        if os.environ.get("PCC_KEEP_DESCRIBE"):
            shutil.copytree(fig, os.environ["PCC_KEEP_DESCRIBE"], dirs_exist_ok=True)
        d11 = json.load(open(os.path.join(fig, "fig11_peak_n1_vs_beta.png.json")))["panels"]
        check("Fig. 11: peak and n1 panels, each 5 solutions over the 3 bridge angles",
              len(d11) >= 2 and all(p["lines"].count(3) >= 5 for p in d11[:2]), str(d11)[:500])
        d12 = json.load(open(os.path.join(fig, "fig12_stages_air_beta45_seed1.png.json")))["panels"]
        stage_ok = []
        for p in d12:  # "initiation: 0 T / 3 S": at least that many cracks (2-point segments) drawn in the panel
            t = p["title"].split(":")
            if len(t) == 2 and t[0] in ("initiation", "secondary", "failure"):
                nt, ns = int(t[1].split("T")[0]), int(t[1].split("/")[1].split("S")[0])
                stage_ok.append(p["lines"].count(2) >= nt + ns)
        check("Fig. 12: three stage panels, each drawing its T + S cracks", len(stage_ok) == 3 and all(stage_ok),
              str([(p["title"], p["lines"].count(2)) for p in d12]))
        cd = list(csv.DictReader(open(os.path.join(fig, "table8_details.csv"))))
        check("table8_details.csv (per case): 15 cases with 95 % confidence intervals",
              len(cd) == 15 and all(k in cd[0] for k in ("peak_ci95_mpa", "n1_ci95", "first_tip_crack_mean_mpa",
                                                         "coalescence_fraction", "confinement_mpa")), str(cd[0] if cd else ""))
        # the interval of two runs: t(0.975, 1) * sd / sqrt(2)
        pk = [float(d["peak_axial_stress_mpa"]) for d in det if d["solution"] == "air" and d["beta_deg"] == "45"]
        want = 12.706 * (abs(pk[0] - pk[1]) / 2 ** 0.5) / 2 ** 0.5
        got = [float(r["peak_ci95_mpa"]) for r in cd if r["solution"] == "air" and r["beta_deg"] == "45"]
        check("table8_details.csv: the air/45 interval is t * sd / sqrt(n)", got and abs(got[0] - want) < 0.01, "%r vs %r" % (got, want))
        p = subprocess.run(["/usr/bin/python3", SCRIPT, out, "--out", fig, "--tag", "0mpa", "--case", "air_beta45_seed1"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
        check("--tag 0mpa: outputs named *_0mpa", p.returncode == 0 and all(os.path.exists(os.path.join(fig, n)) for n in (
            "fig11_peak_n1_vs_beta_0mpa.png", "table8_details_0mpa.csv", "beta_effect_0mpa.csv",
            "fig12_stages_air_beta45_seed1_0mpa.png", "fig10_first_cracks_0mpa.png")), p.stderr[-800:])
        be = list(csv.DictReader(open(os.path.join(fig, "beta_effect.csv"))))
        check("beta_effect.csv: 3 pairs x (5 solutions + all)", len(be) == 18, str(len(be)))
        allrow = [r for r in be if r["solution"] == "all" and r["beta_low"] == "45" and r["beta_high"] == "105"]
        ok = False
        if allrow:
            # recompute the pooled paired difference from the details
            P = {(d["solution"], d["beta_deg"], d["seed"]): float(d["peak_axial_stress_mpa"]) for d in det}
            diffs = [P[(s, "105", k)] - P[(s, "45", k)] for (s, b, k) in P if b == "45"]
            ok = abs(sum(diffs) / len(diffs) - float(allrow[0]["peak_diff_mean_mpa"])) < 2e-3
        check("beta_effect pooled 45 -> 105 difference matches the details", ok)
        # --summary-only rebuilds the tables from the run JSONs, running nothing
        os.remove(os.path.join(out, "table8.csv"))
        p = subprocess.run([binary, "campaign", "--matrix", "table7", "--out", out, "--seeds", "2", "--summary-only"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
        rows2 = list(csv.DictReader(open(os.path.join(out, "table8.csv"))))
        check("--summary-only: exit 0, the same 15 rows, nothing run", p.returncode == 0 and len(rows2) == 15 and
              rows2[0]["peak_mean_mpa"] == rows[0]["peak_mean_mpa"] and "campaign done" not in p.stderr, p.stderr[-300:])
        # a truncated run JSON is rerun on resume (not skipped, not silently dropped from the table)
        jp = os.path.join(out, "runs", "pH5_beta75_seed1.json")
        with open(jp, "w") as f:
            f.write('{"particles": 12, "peak_ax')
        cmd_r = [binary, "campaign", "--matrix", "table7", "--out", out, "--seeds", "2"]
        for s in TINY:
            cmd_r += ["--set", s]
        p = subprocess.run(cmd_r, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=200)
        lines = [ln for ln in p.stdout.splitlines() if ln.strip()]
        rep_r = json.loads(lines[-1]) if lines else {}
        check("resume: a truncated run JSON is rerun (ran 1, skipped 29) and says so",
              rep_r.get("ran") == 1 and rep_r.get("skipped") == 29 and "rerun pH5_beta75_seed1" in p.stderr,
              str(rep_r) + p.stderr[-300:])
        check("resume: the rerun JSON is whole again", "peak_axial_stress_mpa" in json.load(open(jp)))
        # each run records the hash of its effective config; a run made with another config is rerun
        jh = os.path.join(out, "runs", "air_beta45_seed2.json")
        jd = json.load(open(jh))
        check("run JSON: config_hash of the effective config", len(jd.get("config_hash", "")) == 16, str(jd.get("config_hash")))
        jd["config_hash"] = "0" * 16
        json.dump(jd, open(jh, "w"))
        p = subprocess.run(cmd_r, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=200)
        lines = [ln for ln in p.stdout.splitlines() if ln.strip()]
        rep_h = json.loads(lines[-1]) if lines else {}
        check("resume: a run whose config hash differs is rerun (ran 1, skipped 29) and says so",
              rep_h.get("ran") == 1 and rep_h.get("skipped") == 29 and "made with another config" in p.stderr,
              str(rep_h) + p.stderr[-300:])
        # resuming with another loading condition is refused; nothing recorded is touched
        cmd2 = [binary, "campaign", "--matrix", "table7", "--out", out, "--seeds", "2", "--quiet", "--confinement", "10e6"]
        for s in TINY:
            cmd2 += ["--set", s]
        p = subprocess.run(cmd2, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=100)
        check("resume with another --confinement: exit 2, names test.confining_stress",
              p.returncode == 2 and "test.confining_stress" in p.stderr, p.stderr[-500:])
        # a run that fails is reported, never averaged in: a broken sample file for seed 1
        out2 = os.path.join(tmp, "broken")
        os.makedirs(os.path.join(out2, "samples"))
        with open(os.path.join(out2, "samples", "seed_1.h5"), "w") as f:
            f.write("not an HDF5 file")
        shutil.copy(os.path.join(out, "samples", "seed_1.json"), os.path.join(out2, "samples", "seed_1.json"))
        cmd3 = [binary, "campaign", "--matrix", "table7", "--out", out2, "--seeds", "1", "--quiet"]
        for s in TINY:
            cmd3 += ["--set", s]
        p = subprocess.run(cmd3, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=100)
        lines = [ln for ln in p.stdout.splitlines() if ln.strip()]
        rep3 = json.loads(lines[-1]) if lines else {}
        check("broken sample: 15 runs failed, none ran", rep3.get("failed") == 15 and rep3.get("ran") == 0, str(rep3))
        md3 = open(os.path.join(out2, "table8.md")).read()
        check("broken sample: table8.md lists the failed runs with their reason",
              "Failed runs (not averaged in)" in md3 and "air_beta45_seed1" in md3, md3[-600:])
        check("broken sample: runs/<case>.failed.json with the reason",
              "reason" in json.load(open(os.path.join(out2, "runs", "air_beta45_seed1.failed.json"))))
        p = subprocess.run(["/usr/bin/python3", SCRIPT, os.path.join(tmp, "nothing_here")], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, timeout=60)
        check("table8_figures.py on a missing folder exits non-zero", p.returncode != 0)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(run_checks(main))
