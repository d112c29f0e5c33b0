#!/usr/bin/python3
"""Figures of the Table 7 campaign (paper Section 4): peak strength and n1 = sigma_i/sigma_p (Eq. 11) vs
bridge angle beta per solution (Fig. 11 style), and crack maps at the three stages of crack development
(initiation, secondary cracking, failure; Fig. 10/12 style: tensile red, shear black, flaws blue) with the
stress-strain curve marked. Usage:
  /usr/bin/python3 scripts/table8_figures.py CAMPAIGN_DIR [--case air_beta45_seed1 ...] [--out DIR]
"""
import argparse, csv, json, os, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import h5py

SOL = ["air", "pH3", "pH5", "pH7", "distilled_water"]
COL = {"air": "k", "pH3": "tab:red", "pH5": "tab:orange", "pH7": "tab:green", "distilled_water": "tab:blue"}

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--out", default=None)
    ap.add_argument("--case", action="append", default=[])
    a = ap.parse_args()
    out = a.out or a.dir
    os.makedirs(out, exist_ok=True)
    rows = list(csv.DictReader(open(os.path.join(a.dir, "table8.csv"))))
    if not rows:
        sys.exit("table8_figures: no rows in table8.csv")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for s in SOL:
        r = sorted([x for x in rows if x["solution"] == s], key=lambda x: float(x["beta_deg"]))
        if not r:
            continue
        b = [float(x["beta_deg"]) for x in r]
        ax[0].errorbar(b, [float(x["peak_mean_mpa"]) for x in r], yerr=[float(x["peak_std_mpa"]) for x in r],
                       marker="o", capsize=3, color=COL[s], label=s)
        ax[1].plot(b, [float(x["n1_mean"]) for x in r], marker="s", color=COL[s], label=s)
    ax[0].set(xlabel="bridge angle beta (deg)", ylabel="peak axial stress (MPa)", title="(a) peak strength, 60 d")
    ax[1].set(xlabel="bridge angle beta (deg)", ylabel="n1 = sigma_i / sigma_p (-)", title="(b) first-crack ratio (Eq. 11)")
    for x in ax:
        x.set_xticks([45, 75, 105]); x.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig11_peak_n1_vs_beta.png"), dpi=130)
    print("wrote", os.path.join(out, "fig11_peak_n1_vs_beta.png"))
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
        fig, ax = plt.subplots(1, 4, figsize=(15, 5), gridspec_kw={"width_ratios": [1.6, 1, 1, 1]})
        ax[0].plot(100 * ss["axial_strain"], ss["axial_stress"] / 1e6, "k-")
        for k, s in enumerate(st):
            e = s["end_strain"]
            ax[0].axvline(100 * e, color="gray", ls="--")
            ax[0].text(100 * e, 5, "end of " + s["name"], rotation=90, fontsize=7, va="bottom")
        ax[0].set(xlabel="axial strain (%)", ylabel="axial stress (MPa)", title=c)
        load = cr["cause"] == 0
        for k, s in enumerate(st[:3]):
            m = load & (cr["axial_strain"] <= s["end_strain"] + 1e-12)
            axk = ax[k + 1]
            for mode, colr in ((1, "red"), (2, "black")):
                q = m & (cr["mode"] == mode)
                dx = 0.5 * cr["size"][q] * np.cos(cr["orientation"][q]); dy = 0.5 * cr["size"][q] * np.sin(cr["orientation"][q])
                axk.plot(np.vstack([cr["x"][q] - dx, cr["x"][q] + dx]) * 1e3, np.vstack([cr["y"][q] - dy, cr["y"][q] + dy]) * 1e3, color=colr, lw=0.8)
            for (a0, b0, a1, b1) in fl:
                axk.plot([a0 * 1e3, a1 * 1e3], [b0 * 1e3, b1 * 1e3], color="blue", lw=2.5)
            axk.add_patch(plt.Rectangle((x0w * 1e3, y0w * 1e3), W * 1e3, H * 1e3, fill=False, color="0.3"))
            axk.set_aspect("equal"); axk.set_xlim(x0w * 1e3 - 1, (x0w + W) * 1e3 + 1); axk.set_ylim(y0w * 1e3 - 1, (y0w + H) * 1e3 + 1)
            axk.set_title("%s: %d T / %d S" % (s["name"], s["tensile"], s["shear"]), fontsize=9)
            axk.set_xlabel("x (mm)")
        fig.tight_layout()
        p = os.path.join(out, "fig10_stages_%s.png" % c)
        fig.savefig(p, dpi=110)
        plt.close(fig)
        print("wrote", p)

if __name__ == "__main__":
    main()
