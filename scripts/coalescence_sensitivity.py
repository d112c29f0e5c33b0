#!/usr/bin/python3
"""How the rock-bridge coalescence count of a Table 7 campaign depends on the crack-analysis distances.

Re-analyses every stored run (CAMPAIGN_DIR/runs/*.h5) with `pcc_lab cracks` for a few parameter sets
(touch distance, bridge half-width, link distance, in mean particle diameters d) and tabulates, per bridge
angle, the runs whose bridge coalesced (all / before the peak) and the mean first-tip-crack ratio.
No simulation is rerun. Usage:
  /usr/bin/python3 scripts/coalescence_sensitivity.py CAMPAIGN_DIR [--bin PCC_LAB] [--out FILE.md]
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

# (label, touch [d], bridge half-width [fraction of the bridge length; 0 = default 0.5], link [d])
SETS = [("default: touch 1 d + aperture/2, half-width 0.5 B, link 1.5 d", None, None, None),
        ("touch 0.8 d + aperture/2", 0.8, None, None),
        ("touch 1.5 d + aperture/2", 1.5, None, None),
        ("half-width 0.25 B (narrow bridge band)", None, 0.25, None),
        ("half-width 0.75 B (wide bridge band)", None, 0.75, None),
        ("link 1.2 d", None, None, 1.2),
        ("link 2 d", None, None, 2.0)]


def find_bin(given):
    if given:
        return given
    here = os.path.dirname(os.path.abspath(__file__))
    for c in [os.path.join(here, "..", "..", os.path.basename(os.path.dirname(here)) + "_build", "devel", "lib", "pcc_lab",
                           "pcc_lab"), shutil.which("pcc_lab") or ""]:
        if c and os.path.exists(c):
            return os.path.abspath(c)
    sys.exit("coalescence_sensitivity: pcc_lab binary not found (--bin)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--bin", default="")
    ap.add_argument("--out", default="")
    ap.add_argument("--bridge", type=float, default=4e-3, help="bridge length B of the layouts [m] (default 4 mm)")
    a = ap.parse_args()
    binary = find_bin(a.bin)
    runs = sorted(glob.glob(os.path.join(a.dir, "runs", "*.h5")))
    if not runs:
        sys.exit("coalescence_sensitivity: no runs/*.h5 in %s" % a.dir)
    first = json.loads(subprocess.run([binary, "cracks", "--result", runs[0]], capture_output=True, text=True,
                                      check=True).stdout)
    d = first["mean_diameter"]
    lines = ["Rock-bridge coalescence vs the crack-analysis distances (`pcc_lab cracks` on the %d stored runs of %s; "
             "mean particle diameter d = %.3f mm, bridge B = %.1f mm). Per bridge angle: runs coalesced (before the "
             "peak)." % (len(runs), a.dir, d * 1e3, a.bridge * 1e3), ""]
    betas = sorted({int(m.group(1)) for r in runs for m in [re.search(r"_beta(\d+)_", os.path.basename(r))] if m})
    lines.append("| parameters | " + " | ".join("beta %d" % b for b in betas) + " |")
    lines.append("|---|" + "---|" * len(betas))
    for label, touch, hw, link in SETS:
        args = []
        if touch is not None:
            args += ["--touch-distance", repr(touch * d)]
        if hw is not None:
            args += ["--bridge-halfwidth", repr(hw * a.bridge)]
        if link is not None:
            args += ["--link-distance", repr(link * d)]

        def one(r):
            p = subprocess.run([binary, "cracks", "--result", r] + args, capture_output=True, text=True)
            if p.returncode != 0:
                sys.exit("coalescence_sensitivity: %s: %s" % (r, p.stderr.strip()))
            return r, json.loads(p.stdout)
        with ThreadPoolExecutor(max_workers=2) as ex:
            res = list(ex.map(one, runs))
        cells = []
        for b in betas:
            sel = [j for r, j in res if "_beta%d_" % b in os.path.basename(r)]
            co = sum(1 for j in sel if j["coalescence"])
            pre = sum(1 for j in sel if j["coalescence"] and j["coalescence_pre_peak"])
            cells.append("%d/%d (%d)" % (co, len(sel), pre))
        lines.append("| %s | %s |" % (label, " | ".join(cells)))
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
        print("wrote", a.out)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
