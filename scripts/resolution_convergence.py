#!/usr/bin/python3
"""Resolution convergence of the calibrated limestone (intact, 10 MPa): peak, E and nu per resolution.

Usage:
  /usr/bin/python3 scripts/resolution_convergence.py [--out DIR] [--rmin-mm 0.27,0.19,0.15] [--seeds 5]
        [--config FILE] [--jobs J] [--threads T] [--bin PATH] [--force]

Runs `pcc_lab biaxial --set sample.rmin=R --seed S` for every resolution and seed (the default config is the
calibrated limestone), caches each run's JSON in DIR/runs_resolution/rmin_<R>mm_seed<S>.json (studies/runs_resolution for docs/results) (resumable: a cached
run made with another command or config file is rerun), then writes
  DIR/resolution_convergence.csv  columns rmin_mm,particles_mean,seeds,peak_mean_mpa,peak_std_mpa,
                                  e_mean_gpa,e_std_gpa,nu_mean,nu_std (+ confinement_error_max_mpa,
                                  wall_seconds_mean, threads: the result depends on it, issue 10)
  DIR/resolution_convergence.png  peak, E, nu (mean +- sd) against the sample width over the mean
                                  particle diameter, Table 4's lab values as lines
A benchmark, not a test: ~1.5 / 4 / 8 min per run at 0.27 / 0.19 / 0.15 mm on one core.
"""
import argparse
import concurrent.futures
import csv
import hashlib
import json
import os
import shlex
import sys
import time

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from paper_figures import Failure, LAB, engine_json, find_binary, log  # noqa: E402

REPO = os.path.dirname(HERE)
COLUMNS = ["rmin_mm", "particles_mean", "seeds", "peak_mean_mpa", "peak_std_mpa", "e_mean_gpa", "e_std_gpa",
           "nu_mean", "nu_std"]


def fingerprint(cmd, config):
    h = hashlib.sha256(" ".join(cmd).encode())
    if config:
        with open(config, "rb") as f:
            h.update(f.read())
    return h.hexdigest()[:16]


def run_case(binary, config, rmin_mm, seed, threads, path, force):
    cmd = [binary, "biaxial", "--quiet", "--seed", str(seed), "--threads", str(threads),
           "--set", "sample.rmin=%g" % (rmin_mm * 1e-3)]
    if config:
        cmd += ["--config", config]
    fp = fingerprint(cmd[1:], config)  # the binary's path does not change the result
    if not force and os.path.isfile(path):
        try:
            with open(path) as f:
                data = json.load(f)
            if data.get("resolution_study", {}).get("fingerprint") == fp:
                return data, True
            log("cache %s was made with another command or config: rerunning" % os.path.basename(path))
        except (OSError, ValueError):
            log("unreadable cache %s: rerunning" % path)
    t0 = time.time()
    data = engine_json(cmd, "biaxial rmin %g mm seed %d" % (rmin_mm, seed))
    data["resolution_study"] = {"fingerprint": fp, "command": shlex.join(cmd[1:]),
                                "elapsed_s": round(time.time() - t0, 3)}
    tmp = path + ".tmp%d" % os.getpid()
    with open(tmp, "w") as f:
        json.dump(data, f, indent=1)
    os.replace(tmp, path)
    return data, False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(REPO, "docs", "results"))
    ap.add_argument("--rmin-mm", default="0.27,0.19,0.15")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--config", default="")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--bin", default="")
    ap.add_argument("--force", action="store_true")
    a = ap.parse_args()
    try:
        rmins = [float(x) for x in a.rmin_mm.split(",") if x.strip()]
        if not rmins or any(r <= 0 for r in rmins) or a.seeds < 1 or a.jobs < 1 or a.threads < 1:
            raise ValueError
    except ValueError:
        print("resolution_convergence: --rmin-mm needs positive numbers, --seeds/--jobs/--threads >= 1",
              file=sys.stderr)
        return 2
    try:
        binary = find_binary(a.bin)
        repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        # study outputs live outside docs/: the repository's docs/results keeps these runs in studies/
        run_dir = (os.path.join(repo, "studies", "runs_resolution")
                   if os.path.abspath(a.out) == os.path.join(repo, "docs", "results")
                   else os.path.join(a.out, "runs_resolution"))
        os.makedirs(run_dir, exist_ok=True)
        cases = [(r, s) for r in rmins for s in range(1, a.seeds + 1)]
        results = {}
        t0 = time.time()
        with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
            futs = {pool.submit(run_case, binary, a.config, r, s, a.threads,
                                os.path.join(run_dir, "rmin_%gmm_seed%d.json" % (r, s)), a.force): (r, s)
                    for r, s in cases}
            for k, fut in enumerate(concurrent.futures.as_completed(futs), 1):
                r, s = futs[fut]
                data, cached = fut.result()
                results[(r, s)] = data
                el = time.time() - t0
                log("[%d/%d] rmin %g mm seed %d: %d disks, peak %.2f MPa, E %.2f GPa, nu %.3f%s; elapsed %.0f s, "
                    "ETA %.0f s" % (k, len(cases), r, s, data["particles"], data["peak_axial_stress_mpa"],
                                    data["youngs_modulus_gpa"], data["poisson_ratio"], " (cached)" if cached else "",
                                    el, el / k * (len(cases) - k)))
    except Failure as e:
        print("resolution_convergence: %s" % e, file=sys.stderr)
        return e.code

    rows = []
    for r in rmins:
        runs = [results[(r, s)] for s in range(1, a.seeds + 1)]
        col = lambda k: np.array([float(x[k]) for x in runs])  # noqa: E731
        sd = lambda v: float(np.std(v, ddof=1)) if len(v) > 1 else 0.0  # noqa: E731
        p, e, n = col("peak_axial_stress_mpa"), col("youngs_modulus_gpa"), col("poisson_ratio")
        rows.append({"rmin_mm": r, "particles_mean": float(col("particles").mean()), "seeds": len(runs),
                     "peak_mean_mpa": float(p.mean()), "peak_std_mpa": sd(p), "e_mean_gpa": float(e.mean()),
                     "e_std_gpa": sd(e), "nu_mean": float(n.mean()), "nu_std": sd(n),
                     "confinement_error_max_mpa": float(max(x.get("confinement_error_max_mpa", float("nan"))
                                                            for x in runs)),
                     "wall_seconds_mean": float(col("wall_seconds").mean()),
                     "threads": int(runs[0]["threads"]),
                     "mean_diameter_mm": float(np.mean([2 * x["genesis"]["radius_min_m"] * 1e3 *
                                                        (1 + x["genesis"]["radius_ratio"]) / 2 for x in runs]))})
    os.makedirs(a.out, exist_ok=True)
    csv_path = os.path.join(a.out, "resolution_convergence.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        extra = ["confinement_error_max_mpa", "wall_seconds_mean", "threads"]
        w.writerow(COLUMNS + extra)
        for row in rows:
            w.writerow([("%.6g" % row[c]) if isinstance(row[c], float) else row[c] for c in COLUMNS + extra])

    width_mm = 50.0
    x = [width_mm / row["mean_diameter_mm"] for row in rows]
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
    for k, (key, sdk, lab, unit) in enumerate([("peak_mean_mpa", "peak_std_mpa", "peak", "MPa"),
                                               ("e_mean_gpa", "e_std_gpa", "E", "GPa"),
                                               ("nu_mean", "nu_std", "nu", "-")]):
        ax[k].errorbar(x, [r[key] for r in rows], yerr=[r[sdk] for r in rows], marker="o", capsize=3,
                       label="pcc_lab (mean +- sd, %d seeds)" % a.seeds)
        ax[k].axhline(LAB[lab], color="k", ls="--", lw=1, label="lab (Table 4)")
        for xi, r in zip(x, rows):
            ax[k].annotate("%g mm" % r["rmin_mm"], (xi, r[key]), textcoords="offset points", xytext=(4, 4),
                           fontsize=7)
        ax[k].set_xlabel("sample width / mean particle diameter")
        ax[k].set_ylabel("%s [%s]" % ({"nu": "Poisson ratio"}.get(lab, lab), unit))
        ax[k].grid(alpha=0.3)
    ax[0].legend(fontsize=7)
    fig.suptitle("Resolution convergence, calibrated limestone, intact, 10 MPa")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "resolution_convergence.png"), dpi=120)
    print(json.dumps({"csv": csv_path, "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
