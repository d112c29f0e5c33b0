#!/usr/bin/python3
"""Figures of the characterisation campaign (`pcc_lab campaign --matrix characterisation`, issue 27), from its
characterisation.csv and characterisation_points.csv:
- characterisation_mohr.png: per condition, the Mohr circles of the mean failure states (the ucs at 0 and the
  triaxial series) with both fitted envelopes in the tau-sigma plane: Mohr-Coulomb tau = c + sigma tan(phi),
  and Hoek-Brown intact, mapped from sigma_1(sigma_3) by Balmer's (1952) tangent construction:
  sigma_n = sigma_3 + (sigma_1 - sigma_3)/(1 + k), tau = (sigma_n - sigma_3) sqrt(k), k = d sigma_1/d sigma_3;
- characterisation_vs_dp.png: UCS, tensile strengths (Brazilian, direct), cohesion c and friction angle phi
  against the bond damage D_p of each condition (error bars: seed std, or the 95 % interval of the fits).
Usage:
  /usr/bin/python3 scripts/characterisation_figures.py CAMPAIGN_DIR [--out DIR]
"""
import argparse
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

try:
    from pcc_lab.figures import save_figure
except ImportError:  # run from the source tree without the workspace sourced
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src"))
    from pcc_lab.figures import save_figure

COL = {"air": "k", "pH3": "tab:red", "pH5": "tab:orange", "pH7": "tab:green", "distilled_water": "tab:blue"}


def num(row, key):
    try:
        return float(row.get(key, ""))
    except ValueError:
        return float("nan")


def err(rows, key):
    """Error bars of a column (0 where unknown: one seed)."""
    return [v if math.isfinite(v) else 0.0 for v in (num(r, key) for r in rows)]


def label(row):
    return "%s %g d" % (row["solution"], float(row["days"])) if row["solution"] != "air" else "air (intact)"


def hoek_brown_tau_sigma(sigci, mi, s3_max, n=60):
    """The Hoek-Brown intact envelope in the tau-sigma plane (Balmer 1952), sigma_3 from its tensile cut-off."""
    s3 = np.linspace(-sigci / mi * 0.999, s3_max, n)  # sigma_1 = sigma_3 at sigma_3 = -sigma_ci/m_i
    root = np.sqrt(np.maximum(mi * s3 / sigci + 1, 1e-12))
    s1 = s3 + sigci * root
    k = 1 + mi / (2 * root)  # d sigma_1 / d sigma_3
    sn = s3 + (s1 - s3) / (1 + k)
    return sn, (sn - s3) * np.sqrt(k)


def mohr_figure(rows, pts, path):
    n = len(rows)
    cols = min(4, n)
    nr = int(math.ceil(n / cols))
    fig, axes = plt.subplots(nr, cols, figsize=(4.2 * cols, 3.8 * nr), squeeze=False)
    for ax, r in zip(axes.flat, rows):
        mine = [p for p in pts if p["solution"] == r["solution"] and float(p["days"]) == float(r["days"])
                and p["test_type"] in ("ucs", "biaxial")]
        by = {}
        for p in mine:
            by.setdefault(float(p["sigma3_mpa"]), []).append(float(p["sigma1_mpa"]))
        col = COL.get(r["solution"], "tab:gray")
        smax = 0
        for s3, s1s in sorted(by.items()):
            s1 = float(np.mean(s1s))
            th = np.linspace(0, np.pi, 90)
            c, rad = 0.5 * (s1 + s3), 0.5 * (s1 - s3)
            ax.plot(c + rad * np.cos(th), rad * np.sin(th), color=col, lw=1)
            smax = max(smax, s1)
        c, phi = num(r, "cohesion_mpa"), math.radians(num(r, "friction_angle_deg"))
        if math.isfinite(c) and math.isfinite(phi):
            s = np.linspace(0, smax, 50)
            ax.plot(s, c + s * math.tan(phi), "k--", lw=1.2, label="Mohr-Coulomb c %.0f MPa, phi %.1f deg" % (c, math.degrees(phi)))
        sci, mi = num(r, "hoek_brown_sigci_mpa"), num(r, "hoek_brown_mi")
        if math.isfinite(sci) and math.isfinite(mi) and mi > 0:
            sn, tau = hoek_brown_tau_sigma(sci, mi, max(by) if by else 30.0)
            keep = sn <= smax
            ax.plot(sn[keep], tau[keep], ":", color="tab:purple", lw=1.6, label="Hoek-Brown sigma_ci %.0f MPa, m_i %.1f" % (sci, mi))
        ax.set_title(label(r))
        ax.set_xlabel("normal stress sigma [MPa]")
        ax.set_ylabel("shear stress tau [MPa]")
        ax.set_xlim(left=min(0, -num(r, "tensile_strength_mpa") if math.isfinite(num(r, "tensile_strength_mpa")) else 0))
        ax.set_ylim(bottom=0)
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7, loc="upper left")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def dp_figure(rows, path):
    rows = sorted(rows, key=lambda r: num(r, "d_p"))
    dp = [num(r, "d_p") for r in rows]
    fig, ax = plt.subplots(1, 4, figsize=(17, 3.9))
    ax[0].errorbar(dp, [num(r, "ucs_mpa") for r in rows], yerr=err(rows, "ucs_std_mpa"), fmt="o-", color="k")
    ax[0].set_title("uniaxial compressive strength")
    ax[0].set_ylabel("UCS [MPa]")
    ax[1].errorbar(dp, [num(r, "tensile_strength_mpa") for r in rows], yerr=err(rows, "tensile_strength_std_mpa"),
                   fmt="s-", color="tab:blue", label="Brazilian 2P/(pi D t)")
    ax[1].errorbar(dp, [num(r, "direct_tension_mpa") for r in rows], yerr=err(rows, "direct_tension_std_mpa"),
                   fmt="^-", color="tab:red", label="direct tension F/A")
    ax[1].set_title("tensile strength")
    ax[1].set_ylabel("sigma_t [MPa]")
    ax[1].legend(fontsize=8)
    ax[2].errorbar(dp, [num(r, "cohesion_mpa") for r in rows], yerr=err(rows, "cohesion_ci95_mpa"), fmt="o-", color="tab:green")
    ax[2].set_title("Mohr-Coulomb cohesion")
    ax[2].set_ylabel("c [MPa]")
    ax[3].errorbar(dp, [num(r, "friction_angle_deg") for r in rows], yerr=err(rows, "friction_angle_ci95_deg"),
                   fmt="o-", color="tab:purple")
    ax[3].set_title("Mohr-Coulomb friction angle")
    ax[3].set_ylabel("phi [deg]")
    for a in ax:
        a.set_xlabel("bond damage D_p [-]")
        a.grid(alpha=0.3)
    for r, x in zip(rows, dp):
        ax[0].annotate(label(r), (x, num(r, "ucs_mpa")), fontsize=6, xytext=(3, 3), textcoords="offset points")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out = a.out or a.dir
    os.makedirs(out, exist_ok=True)
    try:
        rows = list(csv.DictReader(open(os.path.join(a.dir, "characterisation.csv"))))
        pts = list(csv.DictReader(open(os.path.join(a.dir, "characterisation_points.csv"))))
    except OSError as e:
        sys.exit("characterisation_figures: %s" % e)
    rows = [r for r in rows if math.isfinite(num(r, "ucs_mpa"))]
    if not rows:
        sys.exit("characterisation_figures: no condition with results in %s" % a.dir)
    mohr_figure(rows, pts, os.path.join(out, "characterisation_mohr.png"))
    dp_figure(rows, os.path.join(out, "characterisation_vs_dp.png"))
    print("characterisation_figures: %s, %s" % (os.path.join(out, "characterisation_mohr.png"),
                                                 os.path.join(out, "characterisation_vs_dp.png")))


if __name__ == "__main__":
    main()
