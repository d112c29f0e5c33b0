#!/usr/bin/python3
"""Tests for scripts/plot_result.py (no pytest needed).

  /usr/bin/python3 test/test_plot_result.py [KEEP_DIR]

Builds small synthetic result files with the engine's HDF5 layout in a temp dir (or in
KEEP_DIR, which is then kept so the PNGs can be inspected), runs the script on them via
subprocess and checks exit codes, PNG output and the stdout summary. Last line printed:
"N passed, N failed"; exit status 0 only if nothing failed.
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pychecks import check, run_checks  # noqa: E402

import numpy as np
import h5py

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "scripts", "plot_result.py")
PY = "/usr/bin/python3"



def ds(g, name, data, units):
    g.create_dataset(name, data=data).attrs["units"] = units


def make_result(path, seed=1, peak_mpa=60.0, n_cracks=(14, 8), label=None,
                summary=True, flaws=True, groups=("stress_strain", "cracks", "particles")):
    """Synthetic result: 200 particles in a 40 x 80 mm sample, a q curve with a peak."""
    rng = np.random.default_rng(seed)
    with h5py.File(path, "w") as f:
        f.attrs.update(program="pcc_lab", version="0.0.test", seed=seed, days=0.0,
                       config="sample: {width: 0.04, height: 0.08}\n")
        if label:
            f.attrs["label"] = label
        if "stress_strain" in groups:
            g = f.create_group("stress_strain")
            n = 120
            ea = np.linspace(0, 0.006, n)                     # to 0.6 % axial strain
            lat_s = np.full(n, 2e6)                           # 2 MPa confinement
            x = ea / 0.004                                    # peak at 0.4 %
            q = peak_mpa * 1e6 * x * np.exp(1 - x)            # rises, peaks, softens
            dil = 24.0 * 60.0 / peak_mpa                      # weaker sample dilates more
            el = -0.25 * ea - dil * np.clip(ea - 0.003, 0, None) ** 1.2
            ev = ea + 2 * el                                  # compaction then dilation
            tc = np.round(n_cracks[0] * (ea / ea[-1]) ** 3).astype(np.int64)
            sc = np.round(n_cracks[1] * (ea / ea[-1]) ** 4).astype(np.int64)
            ds(g, "step", np.arange(n, dtype=np.int64) * 100, "-")
            ds(g, "time", np.arange(n) * 1e-6, "s")
            ds(g, "axial_strain", ea, "-")
            ds(g, "lateral_strain", el, "-")
            ds(g, "volumetric_strain", ev, "-")
            ds(g, "axial_stress", q + lat_s, "Pa")
            ds(g, "lateral_stress", lat_s, "Pa")
            ds(g, "deviatoric_stress", q, "Pa")
            ds(g, "tensile_cracks", tc, "-")
            ds(g, "shear_cracks", sc, "-")
        if "particles" in groups:
            g = f.create_group("particles")
            nx, ny = 10, 20                                   # 200 particles, 4 mm pitch
            gx, gy = np.meshgrid((np.arange(nx) + 0.5) * 0.004, (np.arange(ny) + 0.5) * 0.004)
            r = rng.uniform(0.0014, 0.002, nx * ny)
            ds(g, "x", gx.ravel() + rng.uniform(-3e-4, 3e-4, nx * ny), "m")
            ds(g, "y", gy.ravel() + rng.uniform(-3e-4, 3e-4, nx * ny), "m")
            ds(g, "radius", r, "m")
            ds(g, "mass", 2650 * np.pi * r ** 2, "kg")
        if "cracks" in groups:
            g = f.create_group("cracks")
            nt, ns = n_cracks
            m = nt + ns
            mode = np.array([1] * nt + [2] * ns, dtype=np.int32)
            ds(g, "step", np.sort(rng.integers(0, 12000, m)).astype(np.int64), "-")
            ds(g, "axial_strain", rng.uniform(0.002, 0.006, m), "-")
            ds(g, "axial_stress", rng.uniform(30e6, 60e6, m), "Pa")
            ds(g, "x", rng.uniform(0.005, 0.035, m), "m")
            ds(g, "y", rng.uniform(0.005, 0.075, m), "m")
            # tensile cracks roughly axial (vertical), shear ones inclined
            ori = np.where(mode == 1, np.pi / 2 + rng.normal(0, 0.2, m),
                           np.pi / 3 + rng.normal(0, 0.2, m))
            ds(g, "orientation", ori, "rad")
            ds(g, "size", rng.uniform(0.003, 0.004, m), "m")
            ds(g, "mode", mode, "-")
            ds(g, "bond_id", np.arange(m, dtype=np.int64), "-")
            ds(g, "cause", (np.arange(m) % 5 == 0).astype(np.int32), "-")
        if flaws:
            g = f.create_group("flaws")
            ds(g, "x0", [0.014], "m"), ds(g, "y0", [0.034], "m")
            ds(g, "x1", [0.026], "m"), ds(g, "y1", [0.046], "m")
        if summary:
            s = f.create_group("summary")
            s.attrs.update(peak_axial_stress_mpa=peak_mpa + 2.0,
                           peak_deviatoric_stress_mpa=peak_mpa,
                           youngs_modulus_gpa=28.5, poisson_ratio=0.21)


def run(*args):
    p = subprocess.run([PY, SCRIPT, *args], capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def png_ok(path, min_bytes=20000):
    if not os.path.isfile(path):
        return False, "missing"
    with open(path, "rb") as fh:
        magic = fh.read(8)
    size = os.path.getsize(path)
    return magic == b"\x89PNG\r\n\x1a\n" and size >= min_bytes, f"{size} bytes, magic {magic!r}"


def tests(d):
    full = os.path.join(d, "full.h5")
    make_result(full, label="intact limestone")
    out = os.path.join(d, "full.png")
    rc, so, se = run(full, "-o", out, "--title", "synthetic biaxial test")
    check("full file: exit 0", rc == 0, se)
    check("full file: PNG written, non-trivial", *png_ok(out))
    lines = so.strip().splitlines()
    check("full file: one summary line", len(lines) == 1, so)
    check("summary has peak and counts",
          "60.00 MPa" in so and "14 tensile" in so and "8 shear" in so, so)
    check("summary uses root label", so.startswith("intact limestone:"), so)
    # what the figure draws, not only that a PNG exists: the curves have the 120 rows, the map the 200 disks,
    # the 14 tensile (red) and 8 shear (black) cracks and the flaw
    desc = os.path.join(d, "full.json")
    rc, so, se = run(full, "-o", out, "--describe", desc)
    check("--describe: exit 0", rc == 0, se)
    panels = json.load(open(desc))["panels"] if rc == 0 else []
    curves = [p for p in panels if p["title"] == "(a) stress-strain"]
    check("stress-strain panel: deviatoric and axial curves of 120 points and the peak marker",
          bool(curves) and curves[0]["lines"][:3] == [120, 120, 1], str(curves))
    maps = [p for p in panels if p["title"].startswith("(b)")]
    cols = {(c["type"], c["color"]): c["items"] for c in maps[0]["collections"]} if maps else {}
    check("crack map: 200 disks", cols.get(("EllipseCollection", "#e0e0e0")) == 200, str(cols))
    check("crack map: 14 tensile cracks in red", cols.get(("LineCollection", "#ff0000")) == 14, str(cols))
    check("crack map: 8 shear cracks in black", cols.get(("LineCollection", "#000000")) == 8, str(cols))
    check("crack map: the flaw in blue", cols.get(("LineCollection", "#1f77b4")) == 1, str(cols))

    # two files, --label, second without /summary, with empty /cracks, no flaws
    second = os.path.join(d, "corroded.h5")
    make_result(second, seed=2, peak_mpa=42.0, n_cracks=(0, 0), summary=False, flaws=False)
    out2 = os.path.join(d, "two.png")
    rc, so, se = run(full, second, "-o", out2, "--label", "0 days", "--label", "90 days")
    check("two files: exit 0", rc == 0, se)
    check("two files: PNG written", *png_ok(out2))
    check("two files: --label used, 2 lines",
          so.count("\n") == 2 and "0 days:" in so and "90 days:" in so, so)
    check("no /summary: peak from curve", "42.00 MPa" in so, so)
    check("empty /cracks: zero counts", "0 tensile, 0 shear" in so, so)

    # missing groups: skipped with a warning, not a crash
    part = os.path.join(d, "partial.h5")
    make_result(part, groups=("stress_strain",), flaws=False)
    out3 = os.path.join(d, "partial.png")
    rc, so, se = run(part, "-o", out3)
    check("no /particles,/cracks: exit 0", rc == 0, se)
    check("no /particles,/cracks: PNG written", *png_ok(out3, 10000))
    rc, so, se = run(part, full, "-o", os.path.join(d, "mixed.png"))
    check("mixed partial + full file: exit 0", rc == 0 and "skipping" in se, se)
    nss = os.path.join(d, "no_ss.h5")
    make_result(nss, groups=("cracks", "particles"), summary=False)
    rc, so, se = run(nss, "-o", os.path.join(d, "no_ss.png"))
    check("no /stress_strain: exit 0 with warning", rc == 0 and "warning" in se, se)
    check("no /stress_strain: PNG written", *png_ok(os.path.join(d, "no_ss.png"), 10000))

    # bad inputs: exit code 2 and a clear message
    rc, so, se = run(os.path.join(d, "does_not_exist.h5"), "-o", os.path.join(d, "x.png"))
    check("missing file: exit 2", rc == 2 and "no such file" in se, f"rc={rc} {se}")
    txt = os.path.join(d, "not_hdf5.h5")
    with open(txt, "w") as fh:
        fh.write("this is not HDF5\n")
    rc, so, se = run(full, txt, "-o", os.path.join(d, "y.png"))
    check("non-HDF5 file: exit 2", rc == 2 and "not an HDF5" in se, f"rc={rc} {se}")
    check("bad input: no PNG written", not os.path.exists(os.path.join(d, "y.png")))


def main():
    if len(sys.argv) > 1:
        os.makedirs(sys.argv[1], exist_ok=True)
        tests(sys.argv[1])
        print(f"outputs kept in {sys.argv[1]}")
    else:
        with tempfile.TemporaryDirectory() as d:
            tests(d)
    return 0


if __name__ == "__main__":
    sys.exit(run_checks(main))
