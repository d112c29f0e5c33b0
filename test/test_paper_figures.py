#!/usr/bin/python3
"""Tests for scripts/paper_figures.py (no pytest needed).

  /usr/bin/python3 test/test_paper_figures.py BIN [KEEP_DIR]

BIN is the pcc_lab binary. Runs the script on a tiny sample (16 x 32 mm, Rmin 0.4 mm,
~480 disks, one seed, --jobs 2 --threads 1) into a temp dir (or KEEP_DIR, kept for
inspection), checks every PNG/CSV/JSON it writes, that a second invocation reuses the
cached runs without simulating, that a cache made with another configuration is rerun,
and that a bad --bin or a bad override exits non-zero. About 30-60 s on 2 cores.
Last line printed: "N passed, M failed"; exit status 0 only if nothing failed.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pychecks import check, run_checks  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "scripts", "paper_figures.py")
PY = "/usr/bin/python3"
TINY = "sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5"
SOLUTIONS = ["pH3", "pH5", "pH7", "distilled_water"]
EXPECTED_CONDS = [("air", 0)] + [(s, d) for s in SOLUTIONS for d in (20, 40, 60)]



# every figure script writes <png>.json beside each PNG: what it draws (src/pcc_lab/figures.py), checked below
os.environ["PCC_FIGURE_DESCRIBE"] = "1"

def run(args, timeout=300):
    t0 = time.time()
    p = subprocess.run([PY, SCRIPT] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, timeout=timeout)
    return p, time.time() - t0


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def is_png(path, min_bytes=20000):
    try:
        with open(path, "rb") as f:
            head = f.read(8)
        return head == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) >= min_bytes
    except OSError:
        return False


def snapshot(d):
    return {n: os.stat(os.path.join(d, n)).st_mtime_ns for n in sorted(os.listdir(d))}


def main():
    if len(sys.argv) < 2:
        print("usage: test_paper_figures.py BIN [KEEP_DIR]", file=sys.stderr)
        return 2
    binary = os.path.abspath(sys.argv[1])
    keep = sys.argv[2] if len(sys.argv) > 2 else None
    if keep:
        shutil.rmtree(keep, ignore_errors=True)
        os.makedirs(keep)
        tmp = keep
    else:
        tmp = tempfile.mkdtemp(prefix="paper_figures_test_")
    out = os.path.join(tmp, "results")
    base = ["--out", out, "--bin", binary, "--seeds", "1", "--jobs", "2", "--threads", "1",
            "--overrides", TINY]
    try:
        # --- errors first (fast)
        p, _ = run(["--out", os.path.join(tmp, "bad"), "--bin", os.path.join(tmp, "no_such_bin")])
        check("bad --bin exits non-zero", p.returncode != 0, "rc %d" % p.returncode)
        check("bad --bin says so", "binary not found" in p.stderr, p.stderr[-300:])
        check("bad --bin runs nothing", not os.path.isdir(os.path.join(tmp, "bad", "runs")))
        p, _ = run(base[:2] + ["--bin", binary, "--overrides", "no.such_key=1"])
        check("unknown override exits 2", p.returncode == 2, "rc %d %s" % (p.returncode, p.stderr[-300:]))

        # --- first full invocation
        p, t1 = run(base)
        check("first run exits 0", p.returncode == 0, "rc %d: %s" % (p.returncode, p.stderr[-800:]))
        lines = p.stdout.strip().splitlines()
        last = lines[-1] if lines else ""
        check("summary line last", last.startswith("strength order at 60 days")
              and ("PASS" in last or "FAIL" in last), last)
        check("first run simulated 13", "reused 0 runs, ran 13 new" in p.stdout, p.stdout[-300:])
        for png in ("fig2_nmr_damage.png", "fig6_peak_vs_days.png", "fig7_damage_vs_days.png"):
            check(png + " is a non-trivial PNG", is_png(os.path.join(out, png)))
        # what the figures draw (<png>.json, src/pcc_lab/figures.py), not only that a PNG exists
        def panels(png):
            path = os.path.join(out, png + ".json")
            return json.load(open(path))["panels"] if os.path.isfile(path) else []
        f2, f6, f7 = panels("fig2_nmr_damage.png"), panels("fig6_peak_vs_days.png"), panels("fig7_damage_vs_days.png")
        check("Fig. 2: two panels, each 4 solutions' Eq. 2 fit (121 points) and 3 Table 2 points",
              len(f2) == 2 and all(p["lines"].count(121) == 4 and p["lines"].count(3) == 4 for p in f2), str(f2)[:400])
        check("Fig. 6: two panels (peak, E), each 4 solutions over 0 + 3 periods with error bars",
              len(f6) == 2 and all(p["lines"].count(4) >= 4 and
                                   sum(1 for c in p["collections"] if c["items"] == 4) == 4 for p in f6), str(f6)[:400])
        check("Fig. 7: D_p(t) of the 4 solutions (91 points each)",
              len(f7) >= 1 and f7[0]["lines"].count(91) >= 4, str(f7)[:400])
        for name in ("fig2_nmr_damage.csv", "fig6_peak_vs_days.csv", "fig7_damage_vs_days.csv",
                     "table4_comparison.csv", "table4_comparison.md", "figures.json"):
            path = os.path.join(out, name)
            check(name + " exists, non-trivial",
                  os.path.isfile(path) and os.path.getsize(path) > 200)

        # Fig. 2: 4 solutions x (t = 0 + 3 periods), both measures
        rows = read_csv(os.path.join(out, "fig2_nmr_damage.csv"))
        check("fig2 csv has 16 rows", len(rows) == 16, len(rows))
        r = [x for x in rows if x["solution"] == "pH3" and float(x["days"]) == 60]
        check("fig2 pH3 60 d measured change rate 39.56 %",
              len(r) == 1 and abs(float(r[0]["change_rate_measured_pct"]) - 39.5604) < 1e-3, r)
        check("fig2 fitted columns filled",
              all(x["change_rate_fitted_pct"] and x["damage_eq1_fitted"] for x in rows))

        # Fig. 6: air + 4 solutions x 3 periods = 13 rows
        rows = read_csv(os.path.join(out, "fig6_peak_vs_days.csv"))
        check("fig6 csv has 13 rows", len(rows) == 13, len(rows))
        conds = [(x["solution"], int(float(x["days"]))) for x in rows]
        check("fig6 rows are air 0 d + solutions x 20/40/60 d", conds == EXPECTED_CONDS, conds)
        need = ["solution", "days", "runs", "peak_mean_mpa", "peak_std_mpa", "E_mean_gpa",
                "nu_mean", "bond_damage"]
        check("fig6 columns", rows and all(k in rows[0] for k in need), rows[:1])
        check("fig6 one run each, positive peaks",
              all(x["runs"] == "1" and float(x["peak_mean_mpa"]) > 0 for x in rows))
        check("fig6 std empty with one seed", all(x["peak_std_mpa"] == "" for x in rows))
        dp = {(x["solution"], int(float(x["days"]))): float(x["bond_damage"]) for x in rows}
        check("fig6 D_p: air 0, pH3 60 d 0.465",
              dp[("air", 0)] == 0 and abs(dp[("pH3", 60)] - 0.465) < 1e-9, dp)

        # Fig. 7: 4 solutions x 91 days
        rows = read_csv(os.path.join(out, "fig7_damage_vs_days.csv"))
        check("fig7 csv has 4 x 91 rows", len(rows) == 364, len(rows))
        ph5 = [float(x["bond_damage"]) for x in rows if x["solution"] == "pH5"]
        check("fig7 D_p never decreases (clamped past the vertex)",
              all(b >= a for a, b in zip(ph5, ph5[1:])))

        # Table 4
        rows = read_csv(os.path.join(out, "table4_comparison.csv"))
        check("table4 has lab, PFC2D, engine rows", len(rows) == 3, [x["source"] for x in rows])
        check("table4 lab values", rows and float(rows[0]["peak_mpa"]) == 230.32
              and float(rows[0]["E_gpa"]) == 55.45 and float(rows[0]["nu"]) == 0.23)
        check("table4 PFC2D values", len(rows) > 1 and float(rows[1]["peak_mpa"]) == 238.47)
        with open(os.path.join(out, "table4_comparison.md")) as f:
            md = f.read()
        check("table4 md is a table", md.count("\n|") >= 5, md[:300])

        with open(os.path.join(out, "figures.json")) as f:
            fj = json.load(f)
        check("figures.json has everything",
              all(k in fj for k in ("fig2", "fig6", "fig7", "table4", "order_60d", "runs")))
        check("figures.json order check consistent with stdout",
              ("PASS" in last) == bool(fj["order_60d"]["pass"]))
        check("figures.json counts 13 new runs", fj["runs"] == {"reused": 0, "new": 13}, fj["runs"])

        run_dir = os.path.join(out, "runs")
        names = sorted(n for n in os.listdir(run_dir) if n.endswith(".json"))
        want = sorted("%s_%dd_seed1.json" % c for c in EXPECTED_CONDS)
        check("runs/ holds one JSON per run", names == want, names)
        with open(os.path.join(run_dir, "pH3_60d_seed1.json")) as f:
            rj = json.load(f)
        check("cached run is the engine's JSON",
              "peak_axial_stress_mpa" in rj and rj.get("solution") == "pH3")

        # --- second invocation: everything reused, nothing simulated
        before = snapshot(run_dir)
        p, t2 = run(base)
        check("second run exits 0", p.returncode == 0, p.stderr[-500:])
        check("second run reuses 13, runs 0", "reused 13 runs, ran 0 new" in p.stdout,
              p.stdout[-300:])
        check("second run leaves runs/ untouched", snapshot(run_dir) == before)
        check("second run much faster (%.1f s vs %.1f s)" % (t2, t1), t2 < 0.5 * t1)
        print("  first run %.1f s, second %.1f s" % (t1, t2))

        # --- a cache made with another configuration is rerun (only that one)
        path = os.path.join(run_dir, "pH7_40d_seed1.json")
        with open(path) as f:
            rj = json.load(f)
        rj["paper_figures"]["fingerprint"]["effective_config_sha256"] = "0" * 64
        with open(path, "w") as f:
            json.dump(rj, f)
        p, _ = run(base)
        check("stale cache rerun", p.returncode == 0 and "reused 12 runs, ran 1 new" in p.stdout,
              p.stdout[-300:] + p.stderr[-300:])
        with open(path) as f:
            rj = json.load(f)
        check("stale cache replaced",
              rj["paper_figures"]["fingerprint"]["effective_config_sha256"] != "0" * 64)
    except subprocess.TimeoutExpired as e:
        check("script finished in time", False, str(e))
    finally:
        if not keep:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(run_checks(main))
