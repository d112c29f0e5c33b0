#!/usr/bin/env python3
"""Run variants x seeds of `pcc_lab biaxial` (a study, not a test), resumable, and summarise them.

Each variant is a name and the biaxial arguments it adds; every (variant, seed) run writes its JSON line to
OUT/runs/<variant>_seed<N>.json (a run already there is skipped, so an interrupted study resumes), and
OUT/summary.csv gets one row per run plus OUT/means.csv the mean and sample std per variant.

  python3 scripts/seed_study.py --pcc-lab BUILD/devel/lib/pcc_lab/pcc_lab --out studies/issue25/table4 \\
      --seeds 1-5 --workers 2 --variant "air=" --variant "half_rate=--set test.axial_strain_rate=0.625"

A variant's arguments are split on spaces (no shell is involved). Runs are niced (nice 19) and use one thread
each; --workers runs that many at a time.
"""
import argparse
import concurrent.futures as cf
import csv
import json
import math
import os
import subprocess
import sys

COLUMNS = ["peak_axial_stress_mpa", "youngs_modulus_gpa", "poisson_ratio", "crack_initiation_stress_mpa",
           "first_bond_break_stress_mpa", "n1", "n1_first_break", "tensile_cracks", "shear_cracks",
           "corrosion_cracks", "bond_damage", "axial_strain_at_peak", "stop_reason", "particles", "wall_seconds"]


def seeds_of(text):
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def run_one(pcc_lab, out, name, args, seed):
    path = os.path.join(out, "runs", "%s_seed%d.json" % (name, seed))
    if os.path.exists(path):
        return name, seed, json.load(open(path))
    cmd = ["nice", "-n", "19", pcc_lab, "biaxial", "--seed", str(seed), "--threads", "1", "--quiet"] + args
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return name, seed, {"error": "exit %d: %s" % (p.returncode, p.stderr.strip()[-400:])}
    j = json.loads(p.stdout.strip().splitlines()[-1])
    j["command_line"] = " ".join(cmd[3:])
    with open(path + ".part", "w") as f:
        json.dump(j, f)
    os.replace(path + ".part", path)
    return name, seed, j


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pcc-lab", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--variant", action="append", required=True, help="NAME=ARGS (biaxial arguments)")
    a = ap.parse_args()
    os.makedirs(os.path.join(a.out, "runs"), exist_ok=True)
    variants = []
    for v in a.variant:
        name, _, args = v.partition("=")
        variants.append((name, args.split()))
    jobs = [(n, args, s) for n, args in variants for s in seeds_of(a.seeds)]
    results = {}
    with cf.ThreadPoolExecutor(max_workers=max(1, a.workers)) as ex:
        futs = [ex.submit(run_one, a.pcc_lab, a.out, n, args, s) for n, args, s in jobs]
        for f in cf.as_completed(futs):
            n, s, j = f.result()
            results[(n, s)] = j
            print("%s seed %d: %s" % (n, s, j.get("error") or "peak %.2f MPa" % j["peak_axial_stress_mpa"]),
                  file=sys.stderr, flush=True)
    with open(os.path.join(a.out, "summary.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["variant", "seed"] + COLUMNS)
        for n, args, s in jobs:
            j = results[(n, s)]
            w.writerow([n, s] + [j.get(c, "") if "error" not in j else "" for c in COLUMNS])
    with open(os.path.join(a.out, "means.csv"), "w", newline="") as f:
        w = csv.writer(f)
        num = [c for c in COLUMNS if c != "stop_reason"]
        w.writerow(["variant", "runs"] + sum([[c + "_mean", c + "_std"] for c in num], []))
        for n, _ in variants:
            rows = [results[(n, s)] for s in seeds_of(a.seeds) if "error" not in results[(n, s)]]
            line = [n, len(rows)]
            for c in num:
                v = [float(r[c]) for r in rows if isinstance(r.get(c), (int, float))]
                m = sum(v) / len(v) if v else float("nan")
                sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
                line += ["%.6g" % m, "%.4g" % sd]
            w.writerow(line)
    failed = [k for k, j in results.items() if "error" in j]
    print("seed_study: %d runs, %d failed; %s" % (len(results), len(failed), os.path.join(a.out, "means.csv")))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
