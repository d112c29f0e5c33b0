#!/usr/bin/python3
"""Where a campaign's time went, from its run JSONs (issue 29): the runs done, their wall time and its split
(phase_seconds: sample loading, flaws, corrosion, test; the test's cycles split into the release ramp and the
loading) per solution, the geneses (wall_seconds of samples/seed_N.json), and the matrix time they imply at
one run at a time (the runs and geneses of `--workers 1` add up).

    scripts/campaign_time_summary.py DIR [--cases 75]    -> DIR/time_summary.json (and printed)
"""
import argparse
import glob
import json
import os
import statistics
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", help="the campaign's --out folder")
    ap.add_argument("--cases", type=int, default=75, help="runs in the whole matrix (default 75: Table 7, 5 seeds)")
    a = ap.parse_args()
    runs = []
    for p in sorted(glob.glob(os.path.join(a.dir, "runs", "*.json"))):
        if p.endswith(".failed.json"):
            continue
        with open(p) as f:
            runs.append(json.load(f))
    if not runs:
        sys.exit("campaign_time_summary: no run JSONs in %s/runs" % a.dir)
    by = {}
    for r in runs:
        by.setdefault(r.get("solution", "?"), []).append(r)
    split = {k: round(sum((r.get("phase_seconds") or {}).get(k, 0.0) for r in runs), 1)
             for k in ("sample", "flaws", "corrosion", "test")}
    geneses = []
    for p in sorted(glob.glob(os.path.join(a.dir, "samples", "seed_*.json"))):
        with open(p) as f:
            g = json.load(f)
        w = (g.get("genesis") or {}).get("wall_seconds")
        if w is not None:
            geneses.append(w)
    walls = [r["wall_seconds"] for r in runs]
    mean = statistics.mean(walls)
    out = {
        "runs_done": len(runs), "cases": a.cases, "threads": sorted({r.get("threads") for r in runs}),
        "wall_seconds_sum": round(sum(walls), 1), "wall_seconds_mean": round(mean, 1),
        "wall_seconds_min": round(min(walls), 1), "wall_seconds_max": round(max(walls), 1),
        "phase_seconds_sum": split,
        "test_cycles_sum": {"release_ramp": sum(r.get("confining_steps", 0) for r in runs),
                            "loading": sum(r.get("loading_steps", 0) for r in runs)},
        "geneses": len(geneses), "genesis_seconds_sum": round(sum(geneses), 1),
        "per_solution": {s: {"runs": len(v), "mean_wall_seconds": round(statistics.mean(r["wall_seconds"] for r in v), 1),
                             "mean_steps": round(statistics.mean(r["steps"] for r in v))} for s, v in sorted(by.items())},
        "matrix_hours_at_this_mean": round((a.cases * mean + sum(geneses)) / 3600.0, 2),
    }
    with open(os.path.join(a.dir, "time_summary.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
