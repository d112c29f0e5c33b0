#!/usr/bin/python3
"""Calibrate the virtual NMR probe as an instrument and validate it against Table 2.

Usage:
  /usr/bin/python3 scripts/nmr_probe_calibration.py [--out DIR] [--seeds 3] [--config FILE] [--jobs 2]
        [--bin PATH] [--table2 data/table2_nmr_porosity.csv]

For each seed: one virgin sample (`pcc_lab genesis`), then every corroded case of Table 1 (pH3, pH5, pH7,
distilled water at 20, 40, 60 d; `pcc_lab corrode` of that sample) and the probe's DEM void fraction
before and after (`pcc_lab probe --sample CORRODED --targets VIRGIN`). The instrument map
    n_NMR = nmr_offset + nmr_gain * n_DEM
is fitted on two cases only: the intact samples (n_NMR = the mean initial NMR porosity of Table 2) and
pH3 at 60 d (its Eq. 1 damage of Table 2). Every other case is a validation, measured, not fitted.
Writes DIR/nmr_probe_vs_table2.csv (one row per case, mean over seeds) and DIR/nmr_probe_calibration.json
(the map, the config keys to set, the per-seed values). Cached per seed under DIR/runs_probe (resumable).
"""
import argparse
import concurrent.futures
import csv
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from paper_figures import Failure, engine_json, find_binary, log  # noqa: E402

REPO = os.path.dirname(HERE)
CASES = [(s, d) for s in ("pH3", "pH5", "pH7", "distilled_water") for d in (20, 40, 60)]
FIT_CASE = ("pH3", 60)


def read_table2(path):
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(line for line in f if not line.startswith("#")):
            rows[(r["solution"], int(float(r["days"])))] = (float(r["initial_porosity_pct"]) / 100,
                                                            float(r["corroded_porosity_pct"]) / 100)
    return rows


def seed_runs(binary, config, seed, run_dir):
    path = os.path.join(run_dir, "seed%d.json" % seed)
    if os.path.isfile(path):
        with open(path) as f:
            data = json.load(f)
        if data.get("config") == config:
            return data
    base = ["--quiet", "--seed", str(seed), "--threads", "1"] + (["--config", config] if config else [])
    virgin = os.path.join(run_dir, "seed%d_virgin.h5" % seed)
    engine_json([binary, "genesis", "--out", virgin] + base, "genesis seed %d" % seed)
    out = {"config": config, "seed": seed, "cases": {}}
    for sol, days in CASES:
        corr = os.path.join(run_dir, "seed%d_%s_%dd.h5" % (seed, sol, days))
        engine_json([binary, "corrode", "--sample", virgin, "--solution", sol, "--days", str(days), "--out", corr]
                    + base, "corrode seed %d %s %d d" % (seed, sol, days))
        p = engine_json([binary, "probe", "--sample", corr, "--targets", virgin], "probe %s %d d" % (sol, days))
        out["cases"]["%s_%d" % (sol, days)] = {"before": p["reference_porosity"], "after": p["porosity"]}
        os.remove(corr)
        log("seed %d %s %d d: DEM void fraction %.4f -> %.4f" % (seed, sol, days, p["reference_porosity"],
                                                               p["porosity"]))
    os.remove(virgin)
    with open(path + ".tmp", "w") as f:
        json.dump(out, f, indent=1)
    os.replace(path + ".tmp", path)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(REPO, "docs", "results"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--config", default="")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--bin", default="")
    ap.add_argument("--table2", default=os.path.join(REPO, "data", "table2_nmr_porosity.csv"))
    a = ap.parse_args()
    if a.seeds < 1 or a.jobs < 1:
        print("nmr_probe_calibration: --seeds and --jobs must be >= 1", file=sys.stderr)
        return 2
    try:
        binary = find_binary(a.bin)
        t2 = read_table2(a.table2)
        run_dir = os.path.join(a.out, "runs_probe")
        os.makedirs(run_dir, exist_ok=True)
        with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
            per_seed = list(pool.map(lambda s: seed_runs(binary, a.config, s, run_dir), range(1, a.seeds + 1)))
    except Failure as e:
        print("nmr_probe_calibration: %s" % e, file=sys.stderr)
        return e.code

    def mean(key, which):
        return float(np.mean([r["cases"]["%s_%d" % key][which] for r in per_seed]))

    dem0 = float(np.mean([mean(k, "before") for k in CASES]))  # the virgin samples (same for every case)
    nmr0 = float(np.mean([v[0] for v in t2.values()]))         # mean initial NMR porosity of Table 2
    fi, fc = t2[FIT_CASE]
    d_fit = (fc - fi) / (1 - fi)                               # Table 2's Eq. 1 damage of the fit case
    dem_fit = mean(FIT_CASE, "after")
    gain = d_fit * (1 - nmr0) / (dem_fit - dem0)
    offset = nmr0 - gain * dem0
    rows = []
    for key in CASES:
        ti, tc = t2[key]
        before, after = mean(key, "before"), mean(key, "after")
        n0, n1 = offset + gain * before, offset + gain * after
        rows.append({"solution": key[0], "days": key[1], "role": "fit" if key == FIT_CASE else "validation",
                     "dem_porosity_before": before, "dem_porosity_after": after,
                     "dem_damage_eq1": (after - before) / (1 - before),
                     "probe_nmr_porosity_before_pct": 100 * n0, "probe_nmr_porosity_after_pct": 100 * n1,
                     "table2_initial_porosity_pct": 100 * ti, "table2_corroded_porosity_pct": 100 * tc,
                     "probe_damage_eq1": (n1 - n0) / (1 - n0), "table2_damage_eq1": (tc - ti) / (1 - ti)})
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "nmr_probe_vs_table2.csv")
    cols = list(rows[0].keys())
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([("%.6g" % r[c]) if isinstance(r[c], float) else r[c] for c in cols])
    val = [r for r in rows if r["role"] == "validation"]
    rms = float(np.sqrt(np.mean([(r["probe_damage_eq1"] - r["table2_damage_eq1"]) ** 2 for r in val])))
    rms_n = float(np.sqrt(np.mean([(r["probe_nmr_porosity_after_pct"] - r["table2_corroded_porosity_pct"]) ** 2
                                   for r in val])))
    summary = {"nmr_offset": offset, "nmr_gain": gain, "fit": {"intact_dem": dem0, "intact_nmr": nmr0,
               "case": "%s %d d" % FIT_CASE, "case_dem": dem_fit, "case_damage_eq1": d_fit},
               "validation_rms_damage_eq1": rms, "validation_rms_porosity_pct": rms_n, "seeds": a.seeds,
               "config": a.config or "default", "csv": path, "per_seed": per_seed}
    with open(os.path.join(a.out, "nmr_probe_calibration.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps({k: v for k, v in summary.items() if k != "per_seed"}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
