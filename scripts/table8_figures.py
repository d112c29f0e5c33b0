#!/usr/bin/python3
"""Figures and per-case tables of the Table 7 campaign (paper Section 4):
- fig11_peak_n1_vs_beta: peak strength, n1 = sigma_i/sigma_p (Eq. 11) and rock-bridge coalescence vs bridge
  angle beta per solution (paper Fig. 11; panel (a) is the peak vs beta per solution);
- fig10_first_cracks: the first cracks around the flaws per beta, air and pH3, one seed (paper Fig. 10);
- fig12_stages_<case>: crack maps at the three stages of crack development (initiation, secondary cracking,
  failure; tensile red, shear black, flaws blue, rock-bridge region dashed) with the stress-strain curve
  marked, plus a close-up of the flaws at the end (paper Fig. 12);
- table8_details: per case (solution, beta) the 5-seed means with 95 % confidence intervals (Student t) of
  the peak, sigma_i, n1, the first tip crack, and the fractions of tensile first cracks, bridge coalescence
  and its stage; beta_effect.csv/md: bridge angles compared seed by seed.
With --tag T every output name ends in _T (e.g. --tag 0mpa: table8_details_0mpa.csv).
Usage:
  /usr/bin/python3 scripts/table8_figures.py CAMPAIGN_DIR [--case air_beta45_seed1 ...] [--out DIR] [--tag T]
                                            [--first-crack-seed N]
"""
import argparse, csv, json, os, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
try:
    from pcc_lab.figures import save_figure
except ImportError:  # run from the source tree without the workspace sourced
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src"))
    from pcc_lab.figures import save_figure
import h5py

SOL = ["air", "pH3", "pH5", "pH7", "distilled_water"]
COL = {"air": "k", "pH3": "tab:red", "pH5": "tab:orange", "pH7": "tab:green", "distilled_water": "tab:blue"}

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--out", default=None)
    ap.add_argument("--case", action="append", default=[])
    ap.add_argument("--tag", default="")
    ap.add_argument("--first-crack-seed", type=int, default=1)
    a = ap.parse_args()
    out = a.out or a.dir
    os.makedirs(out, exist_ok=True)
    sfx = ("_" + a.tag) if a.tag else ""
    if not os.path.exists(os.path.join(a.dir, "table8.csv")):
        sys.exit("table8_figures: no table8.csv in %s" % a.dir)
    rows = list(csv.DictReader(open(os.path.join(a.dir, "table8.csv"))))
    if not rows:
        sys.exit("table8_figures: no rows in table8.csv")
    det_path = os.path.join(a.dir, "table8_details.csv")
    det = list(csv.DictReader(open(det_path))) if os.path.exists(det_path) else []
    fig, ax = plt.subplots(1, 3, figsize=(15.5, 4.2))
    for s in SOL:
        r = sorted([x for x in rows if x["solution"] == s], key=lambda x: float(x["beta_deg"]))
        if not r:
            continue
        b = [float(x["beta_deg"]) for x in r]
        ax[0].errorbar(b, [float(x["peak_mean_mpa"]) for x in r], yerr=[float(x["peak_std_mpa"]) for x in r],
                       marker="o", capsize=3, color=COL[s], label=s)
        ax[1].plot(b, [float(x["n1_mean"]) for x in r], marker="s", color=COL[s], label=s)
        if det and "coalescence" in det[0]:
            off = (SOL.index(s) - 2) * 1.6
            frac = [np.mean([int(d["coalescence"]) for d in det if d["solution"] == s and float(d["beta_deg"]) == bb] or [0]) for bb in b]
            pre = [np.mean([int(d["coalescence"]) * int(d.get("coalescence_pre_peak", 0) or 0) for d in det
                            if d["solution"] == s and float(d["beta_deg"]) == bb] or [0]) for bb in b]
            ax[2].bar([bb + off for bb in b], frac, width=1.5, color=COL[s], alpha=0.45, label=s)
            ax[2].bar([bb + off for bb in b], pre, width=1.5, color=COL[s], alpha=1.0)
    ax[0].set(xlabel="bridge angle beta (deg)", ylabel="peak axial stress (MPa)", title="(a) peak strength, 60 d")
    ax[1].set(xlabel="bridge angle beta (deg)", ylabel="n1 = sigma_i / sigma_p (-)", title="(b) first-crack ratio (Eq. 11)")
    ax[2].set(xlabel="bridge angle beta (deg)", ylabel="fraction of runs (-)", ylim=(0, 1.05),
              title="(c) rock-bridge coalescence (solid: before the peak)")
    for x in ax:
        x.set_xticks([45, 75, 105]); x.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    conf = sorted({x.get("confinement_mpa", "") for x in rows})
    if conf and conf != [""]:
        fig.suptitle("confinement %s MPa" % ", ".join(conf), fontsize=9)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "fig11_peak_n1_vs_beta%s.png" % sfx), dpi=130)
    plt.close(fig)
    print("wrote", os.path.join(out, "fig11_peak_n1_vs_beta%s.png" % sfx))
    if det:
        write_beta_effect(det, out, sfx)
        write_case_details(det, os.path.join(out, "table8_details%s.csv" % sfx))
    first_crack_figure(a.dir, os.path.join(out, "fig10_first_cracks%s.png" % sfx), a.first_crack_seed)
    cases = a.case or ["air_beta45_seed1", "air_beta75_seed1", "air_beta105_seed1", "pH3_beta45_seed1"]
    for c in cases:
        h5p, jp = os.path.join(a.dir, "runs", c + ".h5"), os.path.join(a.dir, "runs", c + ".json")
        if not (os.path.exists(h5p) and os.path.exists(jp)):
            print("table8_figures: skip", c, "(not run)", file=sys.stderr)
            continue
        j = json.load(open(jp))
        with h5py.File(h5p, "r") as f:
            cr = {k: f["cracks/" + k][:] for k in ("x", "y", "orientation", "size", "mode", "axial_strain", "cause")}
            ss = {k: f["stress_strain/" + k][:] for k in ("axial_strain", "axial_stress")}
            fl = [(f["flaws/x0"][k], f["flaws/y0"][k], f["flaws/x1"][k], f["flaws/y1"][k]) for k in range(len(f["flaws/x0"]))] if "flaws" in f else []
            W = f["walls/position"][3] - f["walls/position"][2]; H = f["walls/position"][1] - f["walls/position"][0]
            x0w, y0w = f["walls/position"][2], f["walls/position"][0]
        st = j.get("stages", [])
        fig, ax = plt.subplots(1, 5, figsize=(19, 5), gridspec_kw={"width_ratios": [1.6, 1, 1, 1, 1.6]})
        ax[0].plot(100 * ss["axial_strain"], ss["axial_stress"] / 1e6, "k-")
        ce = j.get("coalescence_strain")
        if j.get("coalescence") and isinstance(ce, (int, float)):
            ax[0].axvline(100 * ce, color="tab:purple", ls=":")
            ax[0].text(100 * ce, 0.5 * max(ss["axial_stress"]) / 1e6, "bridge coalescence", rotation=90, fontsize=7, color="tab:purple")
        bridges = []  # facing tips of consecutive flaws (as in the crack analysis) and the region's half-width
        for k in range(len(fl) - 1):
            p = [(fl[k][0], fl[k][1]), (fl[k][2], fl[k][3])]; q = [(fl[k + 1][0], fl[k + 1][1]), (fl[k + 1][2], fl[k + 1][3])]
            A, B = min(((u, v) for u in p for v in q), key=lambda uv: np.hypot(uv[0][0] - uv[1][0], uv[0][1] - uv[1][1]))
            bridges.append((A, B, 0.5 * np.hypot(A[0] - B[0], A[1] - B[1])))
        def draw_bridges(axk):
            for A, B, hw in bridges:
                t = np.linspace(0, 2 * np.pi, 100); L = np.hypot(B[0] - A[0], B[1] - A[1]); u = ((B[0] - A[0]) / L, (B[1] - A[1]) / L)
                # stadium: points within hw of segment AB
                xs, ys = [], []
                for tt in t:
                    c = (A if np.cos(tt) * u[0] + np.sin(tt) * u[1] < 0 else B)
                    xs.append(c[0] + hw * np.cos(tt)); ys.append(c[1] + hw * np.sin(tt))
                axk.plot(np.array(xs + xs[:1]) * 1e3, np.array(ys + ys[:1]) * 1e3, color="tab:purple", ls="--", lw=0.8)
        for k, s in enumerate(st):
            e = s["end_strain"]
            ax[0].axvline(100 * e, color="gray", ls="--")
            ax[0].text(100 * e, 5, "end of " + s["name"], rotation=90, fontsize=7, va="bottom")
        ax[0].set(xlabel="axial strain (%)", ylabel="axial stress (MPa)", title=c)
        load = cr["cause"] == 0
        panels = [(s["end_strain"], "%s: %d T / %d S" % (s["name"], s["tensile"], s["shear"]), False) for s in st[:3]]
        if fl:
            if j.get("coalescence"):
                tag = "bridge coalesced at %.0f %% of peak%s" % (100 * j["coalescence_ratio"], "" if j.get("coalescence_pre_peak") else ", post-peak")
            else:
                tag = "bridge not linked"
            panels.append((ss["axial_strain"][-1], "flaws, end of test: " + tag, True))
        for k, (end_strain, title, zoom) in enumerate(panels):
            m = load & (cr["axial_strain"] <= end_strain + 1e-12)
            axk = ax[k + 1]
            for mode, colr in ((1, "red"), (2, "black")):
                q = m & (cr["mode"] == mode)
                dx = 0.5 * cr["size"][q] * np.cos(cr["orientation"][q]); dy = 0.5 * cr["size"][q] * np.sin(cr["orientation"][q])
                axk.plot(np.vstack([cr["x"][q] - dx, cr["x"][q] + dx]) * 1e3, np.vstack([cr["y"][q] - dy, cr["y"][q] + dy]) * 1e3, color=colr, lw=0.8)
            for (a0, b0, a1, b1) in fl:
                axk.plot([a0 * 1e3, a1 * 1e3], [b0 * 1e3, b1 * 1e3], color="blue", lw=2.5)
            draw_bridges(axk)
            axk.add_patch(plt.Rectangle((x0w * 1e3, y0w * 1e3), W * 1e3, H * 1e3, fill=False, color="0.3"))
            axk.set_aspect("equal")
            if zoom:
                xs = [v for f_ in fl for v in (f_[0], f_[2])]; ys = [v for f_ in fl for v in (f_[1], f_[3])]
                cx, cy = 0.5 * (min(xs) + max(xs)), 0.5 * (min(ys) + max(ys)); h = 0.5 * max(max(xs) - min(xs), max(ys) - min(ys)) + 4e-3
                axk.set_xlim((cx - h) * 1e3, (cx + h) * 1e3); axk.set_ylim((cy - h) * 1e3, (cy + h) * 1e3)
            else:
                axk.set_xlim(x0w * 1e3 - 1, (x0w + W) * 1e3 + 1); axk.set_ylim(y0w * 1e3 - 1, (y0w + H) * 1e3 + 1)
            axk.set_title(title, fontsize=9)
            axk.set_xlabel("x (mm)")
        fig.tight_layout()
        p = os.path.join(out, "fig12_stages_%s%s.png" % (c, sfx))
        save_figure(fig, p, dpi=110)
        plt.close(fig)
        print("wrote", p)

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}


def mean_ci(v):
    """Mean and half-width of the 95 % confidence interval (Student t) of the finite values of v."""
    v = np.array([x for x in v if np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return float("nan"), float("nan")
    if len(v) == 1:
        return float(v[0]), float("nan")
    t = T975.get(len(v) - 1, 1.96)
    return float(v.mean()), float(t * v.std(ddof=1) / np.sqrt(len(v)))


def fnum(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def write_case_details(det, path):
    """Per case (solution, beta): means with 95 % confidence intervals over the seeds."""
    keys = []
    for d in det:
        k = (d["solution"], int(float(d["beta_deg"])))
        if k not in keys:
            keys.append(k)
    keys.sort(key=lambda k: (SOL.index(k[0]) if k[0] in SOL else 99, k[1]))
    cols = ["solution", "beta_deg", "runs", "confinement_mpa", "peak_mean_mpa", "peak_ci95_mpa", "sigma_i_mean_mpa",
            "sigma_i_ci95_mpa", "n1_mean", "n1_ci95", "first_tip_crack_mean_mpa", "first_tip_crack_ci95_mpa",
            "first_tip_crack_ratio_mean", "first_tip_crack_tensile_fraction", "tips_first_tensile_mean",
            "first_crack_tensile_fraction", "coalescence_fraction", "coalescence_pre_peak_fraction",
            "coalescence_ratio_mean", "coalescence_stage_initiation", "coalescence_stage_secondary",
            "coalescence_stage_failure", "flaws_linked_fraction", "cracks_before_loading_mean"]
    with open(path, "w") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for k in keys:
            g = [d for d in det if d["solution"] == k[0] and int(float(d["beta_deg"])) == k[1]]
            n = len(g)
            pk = [fnum(d["peak_axial_stress_mpa"]) for d in g]
            si = [fnum(d["crack_initiation_stress_mpa"]) for d in g]
            n1 = [fnum(d["n1"]) for d in g]
            ft = [fnum(d.get("first_tip_crack_stress_mpa")) for d in g]
            fr = [a / b for a, b in zip(ft, pk) if np.isfinite(a) and np.isfinite(b) and b > 0]
            co = [int(d["coalescence"]) for d in g]
            stg = [d["coalescence_stage"] for d in g if int(d["coalescence"])]
            row = [k[0], k[1], n, "%.2f" % np.nanmean([fnum(d.get("confinement_mpa")) for d in g] or [np.nan])]
            for v in (pk, si):
                m, c = mean_ci(v)
                row += ["%.2f" % m, "%.2f" % c]
            m, c = mean_ci(n1)
            row += ["%.3f" % m, "%.3f" % c]
            m, c = mean_ci(ft)
            row += ["%.2f" % m, "%.2f" % c, "%.3f" % (np.mean(fr) if fr else np.nan)]
            row += ["%.2f" % np.mean([d.get("first_tip_crack_mode") == "tensile" for d in g]),
                    "%.2f" % np.mean([fnum(d.get("tips_first_tensile")) for d in g]),
                    "%.2f" % np.mean([d["first_crack_mode"] == "tensile" for d in g]),
                    "%.2f" % np.mean(co),
                    "%.2f" % np.mean([int(d["coalescence"]) * int(d.get("coalescence_pre_peak") or 0) for d in g]),
                    "%.3f" % mean_ci([fnum(d["coalescence_ratio"]) for d in g if int(d["coalescence"])])[0],
                    stg.count("initiation"), stg.count("secondary"), stg.count("failure"),
                    "%.2f" % np.mean([int(d.get("flaws_linked") or 0) for d in g]),
                    "%.1f" % np.mean([fnum(d.get("cracks_before_loading", 0)) for d in g])]
            w.writerow(row)
    print("wrote", path)


def first_crack_figure(dirn, path, seed, ncracks=20):
    """Paper Fig. 10: the first load cracks (up to ncracks) around the flaws, air and pH3, per beta, one seed."""
    sols, betas = ["air", "pH3"], [45, 75, 105]
    fig, ax = plt.subplots(len(sols), len(betas), figsize=(12, 8.2))
    drawn = 0
    for i, s in enumerate(sols):
        for k, b in enumerate(betas):
            axk = ax[i][k]
            c = "%s_beta%d_seed%d" % (s, b, seed)
            h5p, jp = os.path.join(dirn, "runs", c + ".h5"), os.path.join(dirn, "runs", c + ".json")
            axk.set_title(c, fontsize=9)
            axk.set_aspect("equal")
            if not (os.path.exists(h5p) and os.path.exists(jp)):
                axk.text(0.5, 0.5, "not run", ha="center", transform=axk.transAxes)
                continue
            j = json.load(open(jp))
            with h5py.File(h5p, "r") as f:
                cr = {q: f["cracks/" + q][:] for q in ("x", "y", "orientation", "size", "mode", "cause", "step", "axial_stress")}
                fl = [(f["flaws/x0"][q], f["flaws/y0"][q], f["flaws/x1"][q], f["flaws/y1"][q]) for q in range(len(f["flaws/x0"]))]
            load = np.where(cr["cause"] == 0)[0]
            first = load[np.argsort(cr["step"][load], kind="stable")][:ncracks]
            for mode, colr in ((1, "red"), (2, "black")):
                q = first[cr["mode"][first] == mode]
                dx = 0.5 * cr["size"][q] * np.cos(cr["orientation"][q]); dy = 0.5 * cr["size"][q] * np.sin(cr["orientation"][q])
                axk.plot(np.vstack([cr["x"][q] - dx, cr["x"][q] + dx]) * 1e3, np.vstack([cr["y"][q] - dy, cr["y"][q] + dy]) * 1e3,
                         color=colr, lw=1.4)
            for (a0, b0, a1, b1) in fl:
                axk.plot([a0 * 1e3, a1 * 1e3], [b0 * 1e3, b1 * 1e3], color="blue", lw=2.5)
            xs = [v for f_ in fl for v in (f_[0], f_[2])]; ys = [v for f_ in fl for v in (f_[1], f_[3])]
            cx, cy = 0.5 * (min(xs) + max(xs)), 0.5 * (min(ys) + max(ys)); h = 0.5 * max(max(xs) - min(xs), max(ys) - min(ys)) + 5e-3
            axk.set_xlim((cx - h) * 1e3, (cx + h) * 1e3); axk.set_ylim((cy - h) * 1e3, (cy + h) * 1e3)
            ft = j.get("first_tip_crack_stress_mpa")
            axk.set_xlabel("first tip crack %s MPa (%s); sigma_i %.1f MPa" % (
                "%.0f" % ft if isinstance(ft, (int, float)) else "-", j.get("first_tip_crack_mode", "-"),
                j.get("crack_initiation_stress_mpa") or float("nan")), fontsize=8)
            drawn += 1
    fig.suptitle("first %d load cracks near the flaws (tensile red, shear black, flaws blue), seed %d" % (ncracks, seed), fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    print("wrote", path, "(%d of 6 panels)" % drawn)


def write_beta_effect(det, out, sfx=""):
    """Paired comparison of bridge angles: the same seed gives the same packing and bond strengths, so
    peak(beta_a) - peak(beta_b) per seed removes most of the seed scatter. Writes beta_effect.csv/.md."""
    P, S = {}, {}
    for d in det:
        k = (d["solution"], int(float(d["beta_deg"])), int(d["seed"]))
        P[k] = float(d["peak_axial_stress_mpa"])
        S[k] = float(d["crack_initiation_stress_mpa"])
    betas = sorted({k[1] for k in P})
    rows = []
    for s in SOL + ["all"]:
        sols = SOL if s == "all" else [s]
        for i, b0 in enumerate(betas):
            for b1 in betas[i + 1:]:
                keys = [(x, seed) for x in sols for seed in sorted({k[2] for k in P}) if (x, b0, seed) in P and (x, b1, seed) in P]
                if not keys:
                    continue
                dp = np.array([P[(x, b1, seed)] - P[(x, b0, seed)] for x, seed in keys])
                ds = np.array([S[(x, b1, seed)] - S[(x, b0, seed)] for x, seed in keys])
                se = lambda v: v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")
                rows.append(dict(solution=s, beta_low=b0, beta_high=b1, pairs=len(keys),
                                 peak_diff_mean_mpa=dp.mean(), peak_diff_se_mpa=se(dp), lower_beta_weaker=int((dp > 0).sum()),
                                 sigma_i_diff_mean_mpa=ds.mean(), sigma_i_diff_se_mpa=se(ds), lower_beta_later_first_crack=int((ds < 0).sum())))
    cols = list(rows[0].keys()) if rows else []
    with open(os.path.join(out, "beta_effect%s.csv" % sfx), "w") as f:
        w = csv.DictWriter(f, cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("%.3f" % v if isinstance(v, float) else v) for k, v in r.items()})
    with open(os.path.join(out, "beta_effect%s.md" % sfx), "w") as f:
        f.write("Paired by seed (same packing and strengths): peak(beta_high) - peak(beta_low) and the same for sigma_i; "
                "positive peak difference = the lower bridge angle is weaker. 'all' pools the solutions, whose runs of "
                "one seed share the packing, so its pairs are not independent.\n\n")
        f.write("| solution | beta low | beta high | pairs | peak diff (MPa) | se | lower beta weaker | sigma_i diff (MPa) | se | lower beta later first crack |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write("| %s | %d | %d | %d | %+.2f | %.2f | %d/%d | %+.2f | %.2f | %d/%d |\n" % (
                r["solution"], r["beta_low"], r["beta_high"], r["pairs"], r["peak_diff_mean_mpa"], r["peak_diff_se_mpa"],
                r["lower_beta_weaker"], r["pairs"], r["sigma_i_diff_mean_mpa"], r["sigma_i_diff_se_mpa"],
                r["lower_beta_later_first_crack"], r["pairs"]))
    print("wrote", os.path.join(out, "beta_effect%s.md" % sfx))


if __name__ == "__main__":
    main()
