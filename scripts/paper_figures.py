#!/usr/bin/python3
"""Reproduce the seed paper's figures and Table 4 with the pcc_lab engine (PNG + CSV).

Usage:
  /usr/bin/python3 scripts/paper_figures.py [--out DIR] [--seeds N] [--first-seed K]
        [--config FILE] [--overrides "key=value key=value"] [--threads T] [--jobs J]
        [--compare-config FILE] [--bin PATH] [--force] [--runs RUNS]

Writes into DIR (default docs/results):
  fig2_nmr_damage.png/.csv      NMR damage vs time per solution, Table 2 points and Eq. 2 fits
                                ((a) porosity change rate (n - n0)/n0 in %, (b) D of Eq. 1)
  fig6_peak_vs_days.png/.csv    peak axial stress, E and nu vs corrosion days (mean +- std over seeds)
  fig7_damage_vs_days.png/.csv  bond damage ratio D_p(t) of Eq. 9 (Table 6, clamped at the vertex)
  table4_comparison.csv/.md     lab / paper PFC2D / this engine (air, mean +- std over seeds)
  figures.json                  everything above plus the order check at 60 days
  RUNS/<solution>_<days>d_seed<K>.json   one biaxial run each (the engine's JSON, cached)
  RUNS_compare/...              the air runs of --compare-config (if given)
RUNS is --runs (default DIR/runs; for DIR = the repository's docs/results, the study folder
studies/runs, where the committed runs of docs/results live).

Runs already cached in RUNS are reused (resumable); a cached run made with another
configuration (config file contents or overrides differ) is rerun. --force reruns all.
Progress goes to stderr; the last stdout line is the strength-order check at 60 days.
Exit codes: 0 ok (the order check may still FAIL: it is a result, not an error),
2 bad arguments or missing binary, 3 a simulation or engine command failed.
Needs only numpy and matplotlib (Debian python3-numpy/-matplotlib, run with /usr/bin/python3).
"""
import argparse
import concurrent.futures
import csv
import hashlib
import json
import math
import os
import shlex
import subprocess
import sys
import time

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
try:
    from pcc_lab.figures import save_figure
except ImportError:  # run from the source tree without the workspace sourced
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src"))
    from pcc_lab.figures import save_figure

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

SOLUTIONS = ["pH3", "pH5", "pH7", "distilled_water"]
PERIODS = [20, 40, 60]
LABEL = {"air": "air (intact)", "pH3": "pH 3 Na$_2$SO$_4$", "pH5": "pH 5 Na$_2$SO$_4$",
         "pH7": "pH 7 Na$_2$SO$_4$", "distilled_water": "distilled water"}
COLOR = {"air": "black", "pH3": "#d62728", "pH5": "#ff7f0e", "pH7": "#2ca02c",
         "distilled_water": "#1f77b4"}
MARKER = {"air": "*", "pH3": "o", "pH5": "s", "pH7": "^", "distilled_water": "D"}
# Table 4 of the paper (10 MPa confinement)
LAB = {"peak": 230.32, "E": 55.45, "nu": 0.23}
PFC2D = {"peak": 238.47, "E": 56.60, "nu": 0.24}
ORDER = ["pH3", "pH5", "pH7", "distilled_water", "air"]   # expected weakest -> strongest


class Failure(Exception):
    def __init__(self, msg, code):
        super().__init__(msg)
        self.code = code


def log(msg):
    print("paper_figures: " + msg, file=sys.stderr, flush=True)


# ----------------------------------------------------------------------------- engine calls
def find_binary(arg):
    if arg:
        cands = [arg]
    else:
        cands = []
        if os.environ.get("PCC_BIN"):
            cands.append(os.environ["PCC_BIN"])
        name = os.path.basename(REPO)
        cands.append(os.path.join(os.path.dirname(REPO), name + "_build", "devel", "lib",
                                  "pcc_lab", "pcc_lab"))
    for c in cands:
        if os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    raise Failure("pcc_lab binary not found or not executable (tried: %s); build it or pass "
                  "--bin PATH / set PCC_BIN" % ", ".join(cands), 2)


def last_json_line(text):
    for line in reversed(text.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            return json.loads(line)
    raise ValueError("no JSON line in the output")


def engine_json(cmd, what):
    """Run an engine command that prints JSON on stdout; Failure(code 3) if it fails."""
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except OSError as e:
        raise Failure("%s: cannot run %s: %s" % (what, cmd[0], e), 3)
    if p.returncode != 0:
        tail = "\n  ".join(p.stderr.strip().splitlines()[-8:])
        raise Failure("%s failed (exit %d): %s\n  %s" % (what, p.returncode, shlex.join(cmd), tail), 3)
    try:
        return last_json_line(p.stdout)
    except ValueError as e:
        raise Failure("%s: unreadable output of %s: %s" % (what, shlex.join(cmd), e), 3)


# ----------------------------------------------------------------------------- biaxial runs
def fingerprint(binary, config, overrides):
    """What makes two runs the same experiment: the effective configuration as the engine
    prints it (`pcc_lab config`, comments stripped: default values, config file and overrides
    all count). The thread count does not count: it only changes the rounding."""
    cmd = [binary, "config"] + (["--config", config] if config else [])
    for kv in overrides:
        cmd += ["--set", kv]
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except OSError as e:
        raise Failure("cannot run %s: %s" % (binary, e), 3)
    if p.returncode != 0:
        tail = "\n  ".join(p.stderr.strip().splitlines()[-4:])
        raise Failure("bad configuration (exit %d): %s\n  %s" % (p.returncode, shlex.join(cmd), tail),
                      2 if p.returncode == 2 else 3)
    lines = [ln.split("#", 1)[0].rstrip() for ln in p.stdout.splitlines()]
    text = "\n".join(ln for ln in lines if ln.strip())
    return {"effective_config_sha256": hashlib.sha256(text.encode()).hexdigest(),
            "overrides": list(overrides)}


def run_name(solution, days, seed):
    return "%s_%gd_seed%d.json" % (solution, days, seed)


class Runner:
    def __init__(self, binary, config, overrides, threads, jobs, force):
        self.binary, self.config, self.overrides = binary, config, overrides
        self.threads, self.jobs, self.force = threads, jobs, force
        self.fp = fingerprint(binary, config, overrides)
        self.reused = 0
        self.new = 0

    def command(self, solution, days, seed):
        cmd = [self.binary, "biaxial", "--solution", solution, "--days", "%g" % days,
               "--seed", str(seed), "--quiet", "--threads", str(self.threads)]
        if self.config:
            cmd += ["--config", self.config]
        for kv in self.overrides:
            cmd += ["--set", kv]
        return cmd

    def cached(self, path):
        if self.force or not os.path.isfile(path):
            return None
        try:
            with open(path) as f:
                data = json.load(f)
        except (OSError, ValueError):
            log("unreadable cache %s: rerunning" % path)
            return None
        meta = data.get("paper_figures", {})
        if meta.get("fingerprint") != self.fp:
            log("cache %s was made with another configuration: rerunning" % os.path.basename(path))
            return None
        return data

    def run_one(self, solution, days, seed, path):
        cmd = self.command(solution, days, seed)
        t0 = time.time()
        data = engine_json(cmd, "biaxial run %s %g d seed %d" % (solution, days, seed))
        for key in ("peak_axial_stress_mpa", "youngs_modulus_gpa", "poisson_ratio"):
            if key not in data:
                raise Failure("biaxial run %s %g d seed %d: no '%s' in its JSON"
                              % (solution, days, seed, key), 3)
        data["paper_figures"] = {"fingerprint": self.fp, "config": self.config,
                                 "command": shlex.join(cmd),
                                 "elapsed_s": round(time.time() - t0, 3)}
        tmp = path + ".tmp%d" % os.getpid()
        with open(tmp, "w") as f:
            json.dump(data, f, indent=1)
        os.replace(tmp, path)              # atomic: an interrupted run leaves no half file
        return data

    def run_all(self, cases, run_dir, tag):
        """cases: list of (solution, days, seed). Returns {(solution, days, seed): json}."""
        os.makedirs(run_dir, exist_ok=True)
        out, todo = {}, []
        for case in cases:
            path = os.path.join(run_dir, run_name(*case))
            data = self.cached(path)
            if data is not None:
                out[case] = data
            else:
                todo.append((case, path))
        reused = len(cases) - len(todo)
        self.reused += reused
        log("%s: %d runs needed, %d reused from %s, %d to run (%d at a time, %d threads each)"
            % (tag, len(cases), reused, run_dir, len(todo), self.jobs, self.threads))
        if not todo:
            return out
        t0 = time.time()
        done = 0
        with concurrent.futures.ThreadPoolExecutor(max_workers=self.jobs) as pool:
            futs = {pool.submit(self.run_one, case[0], case[1], case[2], path): case
                    for case, path in todo}
            try:
                for fut in concurrent.futures.as_completed(futs):
                    case = futs[fut]
                    data = fut.result()          # raises Failure
                    out[case] = data
                    done += 1
                    self.new += 1
                    log("[%d/%d] %s %g d seed %d: peak %.1f MPa, E %s GPa, D_p %.3f (%.1f s)"
                        % (done, len(todo), case[0], case[1], case[2],
                           data["peak_axial_stress_mpa"], fmt(data.get("youngs_modulus_gpa"), 1),
                           data.get("bond_damage") or 0.0, data["paper_figures"]["elapsed_s"]))
            except BaseException:
                for f in futs:
                    f.cancel()
                raise
        log("%s: %d runs in %.0f s" % (tag, len(todo), time.time() - t0))
        return out


# ----------------------------------------------------------------------------- helpers
def num(v):
    return float("nan") if v is None else float(v)


def fmt(v, digits=2):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    return "%.*f" % (digits, v)


def stats(values):
    """mean, sample std (None with fewer than 2 finite values), count of finite values."""
    a = np.array([num(v) for v in values], dtype=float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return None, None, 0
    return float(a.mean()), (float(a.std(ddof=1)) if a.size > 1 else None), int(a.size)


def clean_json(o):
    """NaN/inf -> None (strict JSON)."""
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: clean_json(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [clean_json(v) for v in o]
    return o


def csv_val(v, digits=6):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, float):
        return "%.*g" % (digits, v)
    return v


def write_csv(path, header, rows, comments=()):
    with open(path, "w", newline="") as f:
        for c in comments:
            f.write("# " + c + "\n")
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([csv_val(v) for v in r])


def style_axes(ax):
    ax.grid(True, color="0.88", lw=0.6)
    ax.tick_params(direction="in", top=True, right=True)


def setup_matplotlib():
    plt.rcParams.update({"font.family": "serif", "font.size": 10, "axes.titlesize": 10,
                         "legend.fontsize": 8.5, "legend.frameon": False,
                         "savefig.dpi": 150, "figure.dpi": 100})


def quad(fit, t):
    return fit["a1"] * t ** 2 + fit["a2"] * t + fit["c"]


# ----------------------------------------------------------------------------- Fig. 2
def figure2(binary, out):
    log("Fig. 2: pcc_lab nmr")
    nmr = engine_json([binary, "nmr"], "pcc_lab nmr")
    fits = {(f["solution"], f["measure"]): f for f in nmr["fits"]}
    rows = {}
    for r in nmr["rows"]:
        rows.setdefault(r["solution"], []).append(r)
    sols = [s for s in SOLUTIONS if s in rows] + [s for s in rows if s not in SOLUTIONS]
    csv_rows = []
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4.2))
    tt = np.linspace(0.0, 60.0, 121)
    handles = []
    panels = [("change_rate", "porosity change rate $(n-n_0)/n_0$ (%)",
               "(a) damage rate (Table 2 'porosity change', as in Fig. 2)"),
              ("damage_eq1", "damage $D=(n-n_0)/(1-n_0)$ (%)",
               "(b) damage of Eq. 1")]
    for ax, (measure, ylabel, title) in zip(axes, panels):
        for s in sols:
            rr = sorted(rows[s], key=lambda r: r["days"])
            d = np.array([0.0] + [r["days"] for r in rr])
            y = np.array([0.0] + [r[measure] for r in rr])
            f = fits.get((s, measure))
            ax.plot(d[1:], 100 * y[1:], MARKER[s], color=COLOR[s], ms=6, mfc="white", mew=1.4,
                    zorder=3)
            ax.plot([0], [0], MARKER[s], color=COLOR[s], ms=4, alpha=0.5)
            if f:
                ax.plot(tt, 100 * quad(f, tt), "-", color=COLOR[s], lw=1.3)
            if ax is axes[0]:
                handles.append((plt.Line2D([], [], color=COLOR[s], lw=1.3, marker=MARKER[s],
                                           ms=6, mfc="white", mew=1.4), LABEL[s]))
        ax.set_xlabel("corrosion time $t$ (days)")
        ax.set_ylabel(ylabel)
        ax.set_title(title, loc="left")
        ax.set_xlim(-2, 64)
        ax.set_xticks([0, 10, 20, 30, 40, 50, 60])
        ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
        style_axes(ax)
    fig.legend([h for h, _ in handles], [lab for _, lab in handles], loc="upper center",
               ncol=len(handles), bbox_to_anchor=(0.5, 1.0))
    fig.text(0.5, 0.005, "points: NMR porosity, Table 2; small points: the intact state t = 0, "
             "D = 0, a fit point; curves: Eq. 2, $D_r = a_1t^2 + a_2t + c$, least squares per "
             "solution", ha="center", fontsize=8, color="0.3")
    fig.tight_layout(rect=(0, 0.04, 1, 0.93))
    png = os.path.join(out, "fig2_nmr_damage.png")
    save_figure(fig, png)
    plt.close(fig)
    for s in sols:
        fa, fb = fits.get((s, "change_rate")), fits.get((s, "damage_eq1"))
        pts = [(0.0, 0.0, 0.0)] + [(r["days"], r["change_rate"], r["damage_eq1"])
                                   for r in sorted(rows[s], key=lambda r: r["days"])]
        for d, cr, de in pts:
            csv_rows.append([s, d, 100 * cr, 100 * quad(fa, d) if fa else None,
                             de, quad(fb, d) if fb else None])
    path = os.path.join(out, "fig2_nmr_damage.csv")
    write_csv(path, ["solution", "days", "change_rate_measured_pct", "change_rate_fitted_pct",
                     "damage_eq1_measured", "damage_eq1_fitted"], csv_rows,
              ["Fig. 2: NMR damage vs corrosion time (Table 2), Eq. 2 fits from pcc_lab nmr",
               "change_rate = (n - n0)/n0 in percent (Table 2 last column); damage_eq1 = "
               "(n - n0)/(1 - n0) as a fraction; days = 0 is the intact state (a fit point)"])
    return {"png": png, "csv": path, "data_file": nmr.get("data_file"), "fits": nmr["fits"],
            "rows": nmr["rows"]}


# ----------------------------------------------------------------------------- Fig. 7
def figure7(binary, out, fig6=None):
    log("Fig. 7: pcc_lab damage")
    curves = {}
    for s in SOLUTIONS:
        curves[s] = engine_json([binary, "damage", "--solution", s, "--days", "90"],
                                "pcc_lab damage --solution " + s)
    fig, ax = plt.subplots(figsize=(6.4, 4.3))
    ax.axvspan(60, 90, color="0.93", lw=0)
    ax.text(61.5, 0.005, "beyond the 60-day data\n(extrapolated)", fontsize=7.5, color="0.35",
            va="bottom")
    csv_rows = []
    summary = {}
    for s in SOLUTIONS:
        c = curves[s]
        d = np.array(c["days"], dtype=float)
        dp = np.array(c["bond_damage"], dtype=float)
        raw = c["b1"] * d ** 2 + c["b2"] * d + c["c"]
        ax.plot(d, raw, ":", color=COLOR[s], lw=1.0)
        ax.plot(d, dp, "-", color=COLOR[s], lw=1.6, label=LABEL[s])
        marks = {p: float(np.interp(p, d, dp)) for p in PERIODS}
        ax.plot(PERIODS, [marks[p] for p in PERIODS], MARKER[s], color=COLOR[s], ms=6,
                mfc="white", mew=1.4)
        v = c.get("vertex_days")
        if v is not None and 0 < v <= 90:
            vd = float(np.interp(v, d, dp))
            ax.plot([v], [vd], "x", color=COLOR[s], ms=8, mew=1.8)
            ax.annotate("%.0f d" % v, (v, vd), textcoords="offset points", xytext=(3, 4),
                        fontsize=7.5, color=COLOR[s])
        for di, a, b in zip(d, dp, raw):
            csv_rows.append([s, di, a, b])
        summary[s] = {"b1": c["b1"], "b2": c["b2"], "c": c["c"], "vertex_days": v,
                      "bond_damage_at": {str(p): marks[p] for p in PERIODS},
                      "max_bond_damage": float(dp.max())}
    ax.plot([], [], "k:", lw=1.0, label="Eq. 9 unclamped (past the vertex)")
    ax.plot([], [], "kx", ms=7, label="vertex (D$_p$ held at its maximum after)")
    ax.plot([], [], "ko", mfc="white", label="20 / 40 / 60 days (Fig. 6 runs)")
    ax.set_xlabel("corrosion time $t$ (days)")
    ax.set_ylabel("bond damage ratio $D_p = (R - R_c)/R$ (-)")
    ax.set_title("Fig. 7: PCC bond damage vs time, Eq. 9 with Table 6 (corrected)", loc="left")
    ax.set_xlim(0, 90)
    ax.set_xticks(range(0, 91, 10))
    ax.set_ylim(0, max(0.5, ax.get_ylim()[1]))
    style_axes(ax)
    ax.legend(loc="upper left")
    fig.tight_layout()
    png = os.path.join(out, "fig7_damage_vs_days.png")
    save_figure(fig, png)
    plt.close(fig)
    path = os.path.join(out, "fig7_damage_vs_days.csv")
    write_csv(path, ["solution", "days", "bond_damage", "eq9_unclamped"], csv_rows,
              ["Fig. 7: D_p(t) from pcc_lab damage --days 90 (Eq. 9, Table 6 as corrected in "
               "docs/model.md section 0; held at its maximum past the vertex)",
               "eq9_unclamped = b1*t^2 + b2*t + c as printed (falls past the vertex); "
               "air is D_p = 0 at any time"])
    return {"png": png, "csv": path, "curves": summary}


# ----------------------------------------------------------------------------- Fig. 6
def aggregate(results, cases_by_cond):
    """{(solution, days): dict of means/stds} over seeds."""
    agg = {}
    for cond, cases in cases_by_cond.items():
        runs = [results[c] for c in cases]
        pk, pks, n = stats([r["peak_axial_stress_mpa"] for r in runs])
        e, es, _ = stats([r.get("youngs_modulus_gpa") for r in runs])
        nu, nus, _ = stats([r.get("poisson_ratio") for r in runs])
        ci, _, _ = stats([r.get("crack_initiation_stress_mpa") for r in runs])
        tc, _, _ = stats([r.get("tensile_cracks") for r in runs])
        sc, _, _ = stats([r.get("shear_cracks") for r in runs])
        bd, _, _ = stats([r.get("bond_damage", 0.0) for r in runs])
        agg[cond] = {"solution": cond[0], "days": cond[1], "runs": len(runs),
                     "seeds": [c[2] for c in cases],
                     "peak_mean_mpa": pk, "peak_std_mpa": pks, "E_mean_gpa": e, "E_std_gpa": es,
                     "nu_mean": nu, "nu_std": nus, "bond_damage": bd,
                     "crack_initiation_mean_mpa": ci, "tensile_cracks_mean": tc,
                     "shear_cracks_mean": sc,
                     "peaks_mpa": [r["peak_axial_stress_mpa"] for r in runs],
                     "particles": [r.get("particles") for r in runs]}
    return agg


def figure6(agg, out, seeds_text, res_text):
    conds = [("air", 0)] + [(s, p) for s in SOLUTIONS for p in PERIODS]
    cols = ["solution", "days", "runs", "peak_mean_mpa", "peak_std_mpa", "E_mean_gpa", "nu_mean",
            "bond_damage", "E_std_gpa", "nu_std", "crack_initiation_mean_mpa",
            "tensile_cracks_mean", "shear_cracks_mean"]
    path = os.path.join(out, "fig6_peak_vs_days.csv")
    write_csv(path, cols, [[agg[c][k] for k in cols] for c in conds],
              ["Fig. 6: biaxial tests at 10 MPa confinement after corrosion (pcc_lab biaxial); "
               "means over seeds " + seeds_text + "; std = sample std (empty with one seed)",
               "days = 0 is the air (intact) sample, shared by all solutions; bond_damage = D_p "
               "applied (Eq. 9); " + res_text])
    air = agg[("air", 0)]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.1), layout="constrained")
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    panels = [("peak_mean_mpa", "peak_std_mpa", "peak axial stress $\\sigma_p$ (MPa)",
               "(a) peak strength", "peak"),
              ("E_mean_gpa", "E_std_gpa", "Young's modulus $E$ (GPa)", "(b) elastic modulus", "E")]
    offs = {s: (i - 1.5) * 0.8 for i, s in enumerate(SOLUTIONS)}   # small x offsets, days
    for ax, (mk, sk, ylabel, title, labkey) in zip(axes, panels):
        for s in SOLUTIONS:
            xs = np.array([0.0] + [p + offs[s] for p in PERIODS], dtype=float)
            cs = [("air", 0)] + [(s, p) for p in PERIODS]
            ys = np.array([num(agg[c][mk]) for c in cs])
            es = np.array([num(agg[c][sk]) if agg[c][sk] is not None else 0.0 for c in cs])
            ax.errorbar(xs, ys, yerr=es, fmt="-" + MARKER[s], color=COLOR[s], ms=5.5,
                        mfc="white", mew=1.3, lw=1.3, capsize=3, label=LABEL[s])
        ax.errorbar([0], [num(air[mk])], yerr=[num(air[sk]) if air[sk] is not None else 0.0],
                    fmt="*", color="black", ms=11, capsize=3, zorder=5,
                    label="air (0 d, shared)")
        ax.axhline(LAB[labkey], color="0.4", ls="--", lw=0.9)
        ax.text(64, LAB[labkey], "lab, air (Table 4): %g " % LAB[labkey]
                + ("MPa" if labkey == "peak" else "GPa"), fontsize=7.5, color="0.3", ha="right",
                va="top", bbox=dict(fc="white", ec="none", pad=1.0), zorder=4)
        ax.set_xlabel("corrosion time (days)")
        ax.set_ylabel(ylabel)
        ax.set_title(title, loc="left")
        ax.set_xticks([0] + PERIODS)
        ax.set_xlim(-5, 65)
        lo, hi = ax.get_ylim()
        ax.set_ylim(0, max(hi, 1.1 * LAB[labkey]))
        style_axes(ax)
    axes[0].legend(loc="lower left", ncol=2)
    nrun = air["runs"]
    fig.suptitle("Fig. 6: biaxial tests (10 MPa confinement) after chemical corrosion, "
                 + ("mean $\\pm$ std over seeds " + seeds_text if nrun > 1
                    else "one run per point (seed %s, no error bars)" % seeds_text),
                 fontsize=10)
    fig.text(0.5, 0.005, res_text + "; corroded points offset by up to 1.2 d for legibility",
             ha="center", fontsize=7.5, color="0.35")
    png = os.path.join(out, "fig6_peak_vs_days.png")
    save_figure(fig, png)
    plt.close(fig)
    return {"png": png, "csv": path}


# ----------------------------------------------------------------------------- Table 4
def table4(out, air, compare, args):
    def pct(v, ref):
        return None if v is None else 100.0 * (v - ref) / ref

    rows = [("lab (paper Table 4)", LAB["peak"], None, LAB["E"], None, LAB["nu"], None, None, ""),
            ("paper PFC2D (Table 4)", PFC2D["peak"], None, PFC2D["E"], None, PFC2D["nu"], None,
             None, "")]

    def engine_row(name, a, cfg):
        return (name, a["peak_mean_mpa"], a["peak_std_mpa"], a["E_mean_gpa"], a["E_std_gpa"],
                a["nu_mean"], a["nu_std"], a["runs"],
                "config %s; seeds %s" % (os.path.relpath(cfg, REPO) if cfg and os.path.isabs(cfg) and
                                         os.path.abspath(cfg).startswith(REPO + os.sep) else
                                         (cfg or "default (config/default.yaml, the calibrated limestone)"),
                                         " ".join(map(str, a["seeds"]))))
    rows.append(engine_row("pcc_lab, " + os.path.basename(args.config or "default.yaml"), air,
                           args.config))
    if compare is not None:
        rows.append(engine_row("pcc_lab, " + os.path.basename(args.compare_config), compare,
                               args.compare_config))
    header = ["source", "peak_mpa", "peak_std_mpa", "E_gpa", "E_std_gpa", "nu", "nu_std", "runs",
              "peak_err_pct", "E_err_pct", "nu_err_pct", "notes"]
    full = []
    for r in rows:
        full.append(list(r[:8]) + [pct(r[1], LAB["peak"]), pct(r[3], LAB["E"]),
                                   pct(r[5], LAB["nu"]), r[8]])
    over = " ".join(args.overrides_list) or "none"
    path = os.path.join(out, "table4_comparison.csv")
    write_csv(path, header, full,
              ["Table 4: macro properties of limestone in air at 10 MPa confinement; err = "
               "relative difference from the lab value; overrides: " + over])

    def pm(m, s, d):
        if m is None:
            return "n/a"
        return ("%.*f" % (d, m)) + ("" if s is None else " ± %.*f" % (d, s))

    def sg(v):
        return "" if v is None else "%+.1f %%" % v
    md = ["# Table 4: macro properties in air (10 MPa confinement)", "",
          "| source | peak strength (MPa) | E (GPa) | Poisson's ratio | runs | peak vs lab | "
          "E vs lab | nu vs lab |", "|---|---|---|---|---|---|---|---|"]
    for r in full:
        md.append("| %s | %s | %s | %s | %s | %s | %s | %s |"
                  % (r[0], pm(r[1], r[2], 2), pm(r[3], r[4], 2), pm(r[5], r[6], 3),
                     "" if r[7] is None else r[7], sg(r[8]), sg(r[9]), sg(r[10])))
    md += ["", "Engine rows: mean ± sample std over the seeds (no ± with one seed); "
           "E and nu read at 50 % of the peak deviatoric stress.",
           "Overrides (--set) on every engine run: `%s`." % over]
    for r in full[2:]:
        md.append("- %s: %s" % (r[0], r[11]))
    mdpath = os.path.join(out, "table4_comparison.md")
    with open(mdpath, "w") as f:
        f.write("\n".join(md) + "\n")
    return {"csv": path, "md": mdpath,
            "rows": [dict(zip(header, r)) for r in full]}


# ----------------------------------------------------------------------------- main
def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(REPO, "docs", "results"),
                    help="output directory (default <repo>/docs/results)")
    ap.add_argument("--seeds", type=int, default=3, help="seeds per condition (default 3)")
    ap.add_argument("--first-seed", type=int, default=1, help="first seed (default 1)")
    ap.add_argument("--config", help="engine config file (default: the engine's default.yaml)")
    ap.add_argument("--overrides", default="",
                    help='"key=value key=value", each passed as --set (e.g. the resolution)')
    ap.add_argument("--threads", type=int, default=2, help="threads per run (default 2)")
    ap.add_argument("--jobs", type=int, default=1, help="runs in parallel (default 1)")
    ap.add_argument("--compare-config",
                    help="second config for Table 4 (air runs cached in DIR/runs_compare)")
    ap.add_argument("--bin", help="pcc_lab binary (default: $PCC_BIN, then "
                    "<repo>/../<reponame>_build/devel/lib/pcc_lab/pcc_lab)")
    ap.add_argument("--force", action="store_true", help="rerun every simulation (ignore cache)")
    ap.add_argument("--runs", help="folder of the cached runs (default OUT/runs; studies/runs for docs/results)")
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.threads < 1 or args.jobs < 1:
        raise Failure("--seeds, --threads and --jobs must be >= 1", 2)
    args.overrides_list = shlex.split(args.overrides)
    for kv in args.overrides_list:
        if "=" not in kv or kv.startswith("="):
            raise Failure("bad override '%s' (expected key=value)" % kv, 2)
    for opt in ("config", "compare_config"):
        v = getattr(args, opt)
        if v is not None:
            if not os.path.isfile(v):
                raise Failure("--%s: no such file: %s" % (opt.replace("_", "-"), v), 2)
            setattr(args, opt, os.path.abspath(v))
    return args


def default_runs_dir(out, given, name):
    """The run cache: `given`, else OUT/<name>; the repository's docs/results keeps its runs in studies/<name>
    (study outputs live outside docs/)."""
    if given:
        return os.path.abspath(given)
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if os.path.abspath(out) == os.path.join(repo, "docs", "results"):
        return os.path.join(repo, "studies", name)
    return os.path.join(out, name)


def main(argv):
    t_start = time.time()
    args = parse_args(argv)
    binary = find_binary(args.bin)
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    setup_matplotlib()
    log("binary %s; output %s" % (binary, out))
    # the configurations first: a bad key or file fails here, before anything runs
    runner = Runner(binary, args.config, args.overrides_list, args.threads, args.jobs, args.force)
    cmp_runner = None
    if args.compare_config:
        cmp_runner = Runner(binary, args.compare_config, args.overrides_list, args.threads,
                            args.jobs, args.force)

    fig2 = figure2(binary, out)
    fig7 = figure7(binary, out)

    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    seeds_text = "%d-%d" % (seeds[0], seeds[-1]) if len(seeds) > 1 else str(seeds[0])
    conds = [("air", 0)] + [(s, p) for s in SOLUTIONS for p in PERIODS]
    by_cond = {c: [(c[0], c[1], k) for k in seeds] for c in conds}
    runs_dir = default_runs_dir(out, args.runs, "runs")
    results = runner.run_all([x for c in conds for x in by_cond[c]], runs_dir, "Fig. 6")
    agg = aggregate(results, by_cond)
    npart = [p for a in agg.values() for p in a["particles"] if p]
    res_text = ("config %s; overrides: %s; %s particles"
                % (os.path.basename(args.config) if args.config else "default",
                   " ".join(args.overrides_list) or "none",
                   ("%d-%d" % (min(npart), max(npart))) if npart else "?"))
    fig6 = figure6(agg, out, seeds_text, res_text)

    compare = None
    if cmp_runner:
        cases = [("air", 0, k) for k in seeds]
        cres = cmp_runner.run_all(cases, runs_dir + "_compare", "Table 4 compare")
        compare = aggregate(cres, {("air", 0): cases})[("air", 0)]
    t4 = table4(out, agg[("air", 0)], compare, args)

    # consistency: the D_p applied in the runs is the Eq. 9 curve of Fig. 7
    mismatch = []
    for s in SOLUTIONS:
        for p in PERIODS:
            want = fig7["curves"][s]["bond_damage_at"][str(p)]
            got = agg[(s, p)]["bond_damage"]
            if got is None or abs(got - want) > 1e-6:
                mismatch.append("%s %d d: runs %s, curve %.4f" % (s, p, got, want))
    if mismatch:
        log("warning: D_p of the runs differs from the Fig. 7 curve: " + "; ".join(mismatch))

    at60 = {s: agg[(s, 60)]["peak_mean_mpa"] for s in SOLUTIONS}
    at60["air"] = agg[("air", 0)]["peak_mean_mpa"]
    ok = all(at60[a] < at60[b] for a, b in zip(ORDER, ORDER[1:]))
    order_line = ("strength order at 60 days (pH3 < pH5 < pH7 < distilled_water < air): %s  "
                  % ("PASS" if ok else "FAIL")
                  + " < ".join("%s %.1f" % (s, at60[s]) for s in ORDER) + " MPa")

    reused = runner.reused + (cmp_runner.reused if cmp_runner else 0)
    new = runner.new + (cmp_runner.new if cmp_runner else 0)
    summary = {
        "binary": binary, "version": next(iter(results.values())).get("version"),
        "args": {"out": out, "seeds": seeds, "config": args.config,
                 "overrides": args.overrides_list, "threads": args.threads, "jobs": args.jobs,
                 "compare_config": args.compare_config},
        "fig2": fig2, "fig7": fig7,
        "fig6": dict(fig6, conditions=[agg[c] for c in conds]),
        "table4": t4, "compare_air": compare,
        "dp_consistency_mismatches": mismatch,
        "order_60d": {"expected": ORDER, "peak_mean_mpa": at60, "pass": ok},
        "runs": {"reused": reused, "new": new}, "wall_seconds": round(time.time() - t_start, 1),
    }
    with open(os.path.join(out, "figures.json"), "w") as f:
        json.dump(clean_json(summary), f, indent=1, allow_nan=False)
    log("runs: %d reused, %d new; %.0f s" % (reused, new, time.time() - t_start))
    for name in ("fig2_nmr_damage.png", "fig6_peak_vs_days.png", "fig7_damage_vs_days.png",
                 "table4_comparison.md", "figures.json"):
        print("wrote " + os.path.join(out, name))
    print("reused %d runs, ran %d new" % (reused, new))
    print(order_line)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Failure as e:
        print("paper_figures: error: %s" % e, file=sys.stderr)
        sys.exit(e.code)
    except KeyboardInterrupt:
        print("paper_figures: interrupted (finished runs are cached)", file=sys.stderr)
        sys.exit(130)
