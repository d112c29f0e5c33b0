#!/usr/bin/python3
"""Issue 29, "fewer cycles for the same answer": PFC-style density scaling (simulation.density_scaling with
simulation.density_scaling_factor F: the time step F x the critical one, the masses raised to suit) against the
constant-rate test of today, at the same platen strain rate, on the same saved samples (seeds 1-5, 0.27 mm,
10 MPa), intact and flawed (two_flaw_beta45). Accepted only if the 5-seed means of the peak, E, nu, the crack
initiation stress and the cracks at the peak move less than 1 % (the halving tolerance). Resumable (runs/*.json).
A second way (--safeties): a larger time step at the same masses (simulation.timestep_safety S instead of 0.8).
--rates 0.625 adds the constant rate halved: how far the reference itself moves each measure.
Usage: /usr/bin/python3 scripts/cycle_saving_study.py --cli PCC_LAB --out studies/cycle_saving [--workers 2]
       [--factors 1.5,2] [--safeties 1.0] [--rates 0.625] -> OUT/cycle_saving.csv, OUT/summary.md (and --docs DIR: a copy of both)
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import h5py
import numpy as np


def run(cmd, out_json):
    if os.path.exists(out_json):
        with open(out_json) as f:
            return json.load(f)
    p = subprocess.run(["nice", "-n", "10"] + cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.stderr.write("failed: %s\n%s\n" % (" ".join(cmd), p.stderr[-1500:]))
        return None
    j = json.loads(p.stdout.strip().splitlines()[-1])
    with open(out_json + ".part", "w") as f:
        json.dump(j, f)
    os.replace(out_json + ".part", out_json)
    return j


def cracks_at_peak(h5):
    with h5py.File(h5, "r") as f:
        ss = f["stress_strain"]
        k = int(np.argmax(ss["axial_stress"][()]))
        return int(ss["tensile_cracks"][k] + ss["shear_cracks"][k])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--factors", default="1.5,2")
    ap.add_argument("--safeties", default="", help="also simulation.timestep_safety S (mode tsS: the time step S x "
                    "the critical estimate, the masses unchanged; the constant runs use 0.8), e.g. 1.0")
    ap.add_argument("--rates", default="", help="also the constant rate R [1/s] (mode rateR), e.g. 0.625: the "
                    "halving, to show how far the reference itself moves each measure")
    ap.add_argument("--docs", default="")
    a = ap.parse_args()
    runs, samples = os.path.join(a.out, "runs"), os.path.join(a.out, "samples")
    os.makedirs(runs, exist_ok=True)
    os.makedirs(samples, exist_ok=True)
    common = ["--threads", "1", "--quiet"]
    seeds = list(range(1, a.seeds + 1))

    def sample(s):
        p = os.path.join(samples, "seed_%d.h5" % s)
        if not os.path.exists(p):
            run([a.cli, "genesis", "--seed", str(s), "--out", p] + common, os.path.join(samples, "seed_%d.json" % s))
        return p
    with ThreadPoolExecutor(a.workers) as ex:
        paths = dict(zip(seeds, ex.map(sample, seeds)))
    modes = [("constant", [])] + [("ds%s" % f, ["--set", "simulation.density_scaling=true", "--set",
                                                "simulation.density_scaling_factor=" + f]) for f in a.factors.split(",")]
    modes += [("ts%s" % f, ["--set", "simulation.timestep_safety=" + f]) for f in a.safeties.split(",") if f]
    # the reference's own resolution: the constant rate halved (what the protocol's 1 % halving test accepts)
    modes += [("rate%s" % f, ["--set", "test.axial_strain_rate=" + f]) for f in a.rates.split(",") if f]
    jobs = []
    for s in seeds:
        for kind, extra_k in (("intact", []), ("flawed", ["--flaws", "two_flaw_beta45"])):
            for mode, extra_m in modes:
                name = "%s_%s_seed%d" % (kind, mode, s)
                h5 = os.path.join(samples, name + ".h5")  # the result (large): not committed
                jobs.append((name, h5, [a.cli, "biaxial", "--sample", paths[s], "--out", h5] + extra_k + extra_m + common))
    with ThreadPoolExecutor(a.workers) as ex:
        list(ex.map(lambda j: run(j[2], os.path.join(runs, j[0] + ".json")), jobs))
    rows = []
    for name, h5, _ in jobs:
        p = os.path.join(runs, name + ".json")
        if not os.path.exists(p):
            continue
        with open(p) as f:
            j = json.load(f)
        kind, mode, seed = name.split("_")
        cap = j.get("cracks_at_peak")
        if cap is None and os.path.exists(h5):
            cap = cracks_at_peak(h5)
            j["cracks_at_peak"] = cap
            with open(p, "w") as f:
                json.dump(j, f)
        rows.append({"kind": kind, "mode": mode, "seed": int(seed[4:]), "peak_mpa": j["peak_axial_stress_mpa"],
                     "e_gpa": j["youngs_modulus_gpa"], "nu": j["poisson_ratio"], "ci_mpa": j["crack_initiation_stress_mpa"],
                     "cracks_at_peak": cap, "loading_steps": j["loading_steps"], "confining_steps": j["confining_steps"],
                     "timestep_s": j["timestep_s"], "wall_seconds": j["wall_seconds"]})
    with open(os.path.join(a.out, "cycle_saving.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    keys = ["peak_mpa", "e_gpa", "nu", "ci_mpa", "cracks_at_peak", "loading_steps", "wall_seconds"]
    lines = ["| sample | mode | " + " | ".join(keys) + " | accepted (all of the first five < 1 %) |",
             "|---|---|" + "---|" * (len(keys) + 1)]
    for kind in ("intact", "flawed"):
        base = {r["seed"]: r for r in rows if r["kind"] == kind and r["mode"] == "constant"}
        for mode, _ in modes:
            sel = [r for r in rows if r["kind"] == kind and r["mode"] == mode and r["seed"] in base]
            if not sel:
                continue
            cells, ok = [], True
            for k in keys:
                m = np.mean([r[k] for r in sel])
                m0 = np.mean([base[r["seed"]][k] for r in sel])
                d = 100 * (m - m0) / m0
                if mode != "constant" and k in keys[:5] and abs(d) >= 1.0:
                    ok = False
                cells.append("%.4g" % m if mode == "constant" else "%.4g (%+.2f %%)" % (m, d))
            lines.append("| %s | %s | %s | %s |" % (kind, mode, " | ".join(cells), "-" if mode == "constant" else ("yes" if ok else "no")))
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    if a.docs:
        shutil.copy(os.path.join(a.out, "cycle_saving.csv"), os.path.join(a.docs, "cycle_saving.csv"))
        shutil.copy(os.path.join(a.out, "summary.md"), os.path.join(a.docs, "cycle_saving.md"))


if __name__ == "__main__":
    main()
