"""The paper's NMR law through the core, so that Python never re-implements it: Eq. 1 (damage from
porosity), the Table 2 reader and the Eq. 2 fit D = a1*t^2 + a2*t + c (t in days, the untouched state
t = 0, D = 0 included) are pcc::load_table2, pcc::porosity_damage and pcc::fit_damage_law, called through
`pcc_lab nmr --targets CSV` (src/core/pcc/nmr.cpp)."""
import json
import os
import subprocess
import tempfile

from pcc_lab.paths import find_cli, package_dir

HEADER = "solution,days,initial_porosity_pct,corroded_porosity_pct"


def table2_path():
    return os.path.join(package_dir(), "data", "table2_nmr_porosity.csv")


def run_core(csv_path, cli=None, timeout=60):
    """The JSON of `pcc_lab nmr --targets csv_path` (rows with Eq. 1 damage, Eq. 2 fits per solution)."""
    out = subprocess.run([cli or find_cli(), "nmr", "--targets", csv_path], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, universal_newlines=True, timeout=timeout)
    if out.returncode != 0:
        raise RuntimeError("pcc_lab nmr --targets %s: exit %d: %s" % (csv_path, out.returncode, out.stderr.strip()))
    return json.loads(out.stdout)


def table2_rows(path=None, cli=None):
    """[(solution, days, n0, n, damage_eq1)] of a Table 2 CSV (porosities as fractions), read by the core."""
    j = run_core(path or table2_path(), cli)
    return [(r["solution"], float(r["days"]), float(r["n0"]), float(r["n"]), float(r["damage_eq1"])) for r in j["rows"]]


def fit_eq2(points, solution="series", cli=None):
    """Eq. 2 fit of a series [(days, n0, n)] (porosity fractions; t = 0, D = 0 added by the core), with
    D of Eq. 1; None below 3 distinct times (counting t = 0). Keys a1 [1/d^2], a2 [1/d], c [-],
    rms_residual, max_abs_residual, n, t, D, fitted."""
    pts = [(float(t), float(n0), float(n)) for t, n0, n in points]
    if len({0.0} | {p[0] for p in pts}) < 3:
        return None
    fd, path = tempfile.mkstemp(prefix="pcc_nmr_", suffix=".csv")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(HEADER + "\n")
            for t, n0, n in pts:
                f.write("%s,%r,%r,%r\n" % (solution, t, 100.0 * n0, 100.0 * n))
        j = run_core(path, cli)
    finally:
        os.unlink(path)
    fit = next(f for f in j["fits"] if f["solution"] == solution and f["measure"] == "damage_eq1")
    return {"a1": fit["a1"], "a2": fit["a2"], "c": fit["c"], "rms_residual": fit["rms_residual"],
            "max_abs_residual": max(abs(v) for v in fit["residuals"]), "n": fit["n"],
            "t": fit["t"], "D": fit["D"], "fitted": fit["fitted"]}
