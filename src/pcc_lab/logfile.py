"""The data logger's HDF5 file, ROS-free: one file per test of the virtual lab, laid out like the CLI's
biaxial result file (src/core/io/hdf5_io.cpp: root attributes, /stress_strain, /cracks, /summary) plus
/porosity, /status, /crack_counts, /load_frame and /gaps (docs/ros.md, "Data logger"). The stress_strain and
cracks columns come from the data schema (config/schema.yaml), the file the C++ writer reads.

Rows are appended to resizable chunked datasets (fixed-length strings only) and the file is flushed on
every flush(), so a killed writer leaves a readable file holding everything up to its last flush. The
node (nodes/data_logger_node.py) decides when a test starts and ends; this module only writes."""
import datetime
import json
import os
import socket
import sys

import h5py
import numpy as np

from pcc_lab.schema import load_schema as _load
from pcc_lab.schema import schema_path

LOGGER_VERSION = "1.0.0"

# ------------------------------------------------------------------------------------------ layout
# group -> (chunk rows, [(dataset, dtype, units, description)]); rows are tuples in this column order.
S = "S"  # fixed-length byte strings (never variable length: kill-safe, SWMR-friendly)
LAYOUT = {
    # stress_strain and cracks: the columns of the data schema (config/schema.yaml), set by load_schema()
    "stress_strain": (1024, []),
    "cracks": (4096, []),
    # the strain-time rows of a held load (creep_test, corrosion under load): the schema's `creep` table
    "creep": (256, []),
    "crack_counts": (1024, [
        ("stamp", "f8", "s", "ROS header stamp, seconds since the Unix epoch"),
        ("tensile", "i8", "-", "load-induced tensile cracks in the current test"),
        ("shear", "i8", "-", "load-induced shear cracks in the current test"),
        ("corrosion", "i8", "-", "bonds broken during corrosion"),
        ("total", "i8", "-", "all broken bonds"),
        ("bonds", "i8", "-", "bonds in the sample"),
        ("intact_bonds", "i8", "-", "intact bonds"),
    ]),
    "porosity": (64, [
        ("stamp", "f8", "s", "ROS header stamp, seconds since the Unix epoch"),
        ("source", S + "16", "-", "dem (virtual NMR probe) or lab_table2 (replayed Table 2 data)"),
        ("solution", S + "32", "-", "corrosive solution"),
        ("days", "f8", "d", "immersion time (days: the paper's unit; 1 d = 86400 s)"),
        ("porosity", "f8", "-", "pore area fraction n"),
        ("reference_porosity", "f8", "-", "uncorroded porosity n0 (NaN if unknown)"),
        ("damage", "f8", "-", "Eq. 1 damage (n - n0)/(1 - n0) (NaN if no reference)"),
        ("bond_damage", "f8", "-", "bond damage D_p applied to the bonds (NaN if unknown)"),
    ]),
    "status": (256, [
        ("stamp", "f8", "s", "ROS header stamp, seconds since the Unix epoch"),
        ("phase", S + "16", "-", "lab phase (pcc_lab/LabStatus constants)"),
        ("message", S + "256", "-", "status message (UTF-8, truncated to 256 bytes)"),
        ("progress", "f8", "-", "0..1 within the phase"),
        ("step", "i8", "-", "DEM cycle"),
        ("test_id", "i8", "-", "test id of the simulation node"),
        ("axial_strain", "f8", "-", "axial strain"),
        ("axial_stress", "f8", "Pa", "axial stress"),
        ("lateral_stress", "f8", "Pa", "lateral stress"),
    ]),
    "load_frame": (64, [
        ("stamp", "f8", "s", "ROS time of arrival (std_msgs/String has no header)"),
        ("status", S + "1024", "-", "load_frame/status text (UTF-8, truncated to 1024 bytes)"),
    ]),
    "gaps": (64, [
        ("stamp", "f8", "s", "header stamp of the message that revealed the gap"),
        ("topic", S + "32", "-", "topic whose seq_no jumped"),
        ("expected", "i8", "-", "seq_no expected next"),
        ("got", "i8", "-", "seq_no received"),
    ]),
}


def load_schema(path=None):
    """Fill LAYOUT's stress_strain and cracks columns from the data schema, the file the C++ writer reads
    (config/schema.yaml, or $PCC_LAB_SCHEMA): one description of the HDF5 tables for both writers."""
    path = path or schema_path()
    schema = _load(path)
    # the order in which this logger builds its rows (on_ss, on_crack): the schema must list the same columns
    order = {"stress_strain": ["step", "time", "axial_strain", "lateral_strain", "volumetric_strain", "axial_stress",
                               "lateral_stress", "deviatoric_stress", "tensile_cracks", "shear_cracks", "seq_no", "stamp"],
             "cracks": ["step", "time", "axial_strain", "axial_stress", "x", "y", "orientation", "size", "mode",
                        "bond_id", "cause", "seq_no", "stamp"],
             "creep": ["step", "days", "axial_strain", "creep_strain", "lateral_strain", "axial_stress", "lateral_stress",
                       "mean_damage", "broken_bonds", "chemical_step", "equilibrium_cycles", "seq_no", "stamp"]}
    for table in ("stress_strain", "cracks", "creep"):
        names = [c["name"] for c in schema["tables"][table]]
        if names != order[table]:
            raise RuntimeError("logfile: %s columns of %s are %s, the logger writes %s" % (table, path, names, order[table]))
        chunk = LAYOUT[table][0]
        LAYOUT[table] = (chunk, [(c["name"], c["dtype"], str(c["units"]), c["description"]) for c in schema["tables"][table]])
    return schema


load_schema()
GROUP_ATTRS = {
    "cracks": {"mode_names": "1: tensile, 2: shear", "cause_names": "0: load, 1: corrosion"},
    "gaps": {"description": "sequence-number discontinuities: got > expected means got - expected "
                            "messages were lost; got < expected (not 0) means a repeat or reordering"},
}
SAMPLE_GROUPS = ("cracks", "crack_counts", "porosity", "status", "load_frame", "gaps", "creep")


def fixed(text, n):
    """UTF-8 bytes of `text`, truncated to n bytes without splitting a character."""
    b = (text or "").encode("utf-8")
    if len(b) <= n:
        return b
    return b[:n].decode("utf-8", "ignore").encode("utf-8")


def fnum(v):
    """A float, NaN for None/non-numbers."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


class Table(object):
    """One group of equal-length 1-D datasets, appended in blocks."""

    def __init__(self, f, name):
        chunk, cols = LAYOUT[name]
        g = f.require_group(name)
        for k, v in GROUP_ATTRS.get(name, {}).items():
            g.attrs[k] = v
        self.cols = cols
        self.ds = []
        for cname, dt, units, desc in cols:
            # gzip level 4 with the byte shuffle, as the C++ writer compresses its larger datasets
            d = g.create_dataset(cname, shape=(0,), maxshape=(None,), dtype=dt, chunks=(chunk,),
                                 compression="gzip", compression_opts=4, shuffle=True)
            d.attrs["units"] = units
            d.attrs["description"] = desc
            self.ds.append(d)
        self.rows = []
        self.count = 0

    def write(self):
        """Append the buffered rows (resize, then write: all datasets stay equally long)."""
        if not self.rows:
            return
        n0, n = self.count, len(self.rows)
        cols = list(zip(*self.rows))
        for (cname, dt, _, _), d, col in zip(self.cols, self.ds, cols):
            d.resize((n0 + n,))
            d[n0:n0 + n] = np.asarray(col, dtype=dt)
        self.count = n0 + n
        self.rows = []


def _build_commit():
    """The git commit of the pcc_lab build (`pcc_lab --version`), "unknown" without one."""
    global _COMMIT
    if _COMMIT is None:
        _COMMIT = "unknown"
        try:
            import re
            import subprocess
            from pcc_lab.paths import find_cli
            out = subprocess.run([find_cli(), "--version"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                 universal_newlines=True, timeout=10).stdout
            m = re.search(r"\(git ([^)]+)\)", out)
            if m:
                _COMMIT = m.group(1)
        except Exception:  # noqa: BLE001 (no CLI here: the file still says where and when)
            pass
    return _COMMIT


_COMMIT = None


class LogWriteError(Exception):
    """Writing the file failed (e.g. the disk is full); the rows flushed before stay in it."""


class LogFile(object):
    """One open test file: `add(group, row)` buffers a row (a tuple in LAYOUT's column order), `flush()`
    appends the buffered rows and flushes the file, `close(reason)` marks it complete (a summary was
    written) or not and releases it."""

    def __init__(self, path, test_id=None, info=None, protocol=""):
        self.path = path
        self.f = h5py.File(path, "w")
        self.tables = {name: Table(self.f, name) for name in LAYOUT}
        self.f.require_group("summary")
        a = self.f.attrs
        a["program"] = "pcc_lab"
        a["kind"] = "ros_test_log"
        a["units"] = "SI (m, kg, s, N, Pa, rad); disk thickness t in m; porosity days in d"
        a["logger_version"] = LOGGER_VERSION
        a["protocol"] = protocol
        a["complete"] = np.int64(0)
        a["closed_reason"] = ""
        # provenance, as the CLI's files (root attributes git_commit, created_utc, command_line, host)
        a["git_commit"] = _build_commit()
        a["created_utc"] = datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ")
        a["command_line"] = " ".join(sys.argv)
        a["host"] = socket.gethostname()
        self.test_id = None
        self.has_info = False
        self.set_test_id(test_id)
        if info is not None:
            self.write_info(info)

    def set_test_id(self, tid):
        self.test_id = tid
        if tid is not None:
            self.f.attrs["test_id"] = np.int64(tid)

    def set_protocol(self, text):
        self.f.attrs["protocol"] = text

    def rows(self, group):
        """Rows of `group` written or buffered so far."""
        t = self.tables[group]
        return t.count + len(t.rows)

    def add(self, group, row):
        self.tables[group].rows.append(row)

    def extend(self, group, rows):
        self.tables[group].rows.extend(rows)

    # free space kept on the file system: HDF5 does not survive running out of it mid-write (h5py crashed
    # in our full-disk test), so the writer stops before, with the room left to mark the file and close it
    FREE_MARGIN = 256 * 1024

    def _room_for_pending(self):
        need = 64 * 1024  # chunk and metadata headroom
        for t in self.tables.values():
            if t.rows:
                need += len(t.rows) * sum(np.dtype(dt).itemsize for _, dt, _, _ in t.cols)
        try:
            st = os.statvfs(os.path.dirname(os.path.abspath(self.path)))
            free = st.f_bavail * st.f_frsize
        except OSError:
            return
        if free < need + self.FREE_MARGIN:
            raise LogWriteError("the disk is full: %d bytes free on the file system of %s, %d needed for the "
                                "next rows (a margin of %d kept to close the file)" % (free, self.path, need,
                                                                                         self.FREE_MARGIN))

    def flush(self):
        self._room_for_pending()
        try:
            for t in self.tables.values():
                t.write()
            self.f.flush()
        except (OSError, RuntimeError, ValueError) as e:
            raise LogWriteError("writing %s failed: %s" % (self.path, e))

    def abandon(self, reason):
        """After a write error: mark the file incomplete (complete 0, closed_reason) if the file still takes
        it, and release it; never raises. The rows flushed before the error stay readable."""
        try:
            for t in self.tables.values():
                t.rows = []  # what did not fit is lost; what was flushed is kept
            self.f.attrs["complete"] = np.int64(0)
            self.f.attrs["closed_reason"] = reason[:200]
        except Exception:  # noqa: BLE001 (a full disk may refuse even the attributes)
            pass
        try:
            self.f.close()
        except Exception:  # noqa: BLE001
            pass
        self.f = None

    def write_info(self, info):
        """Root attributes from the lab's test_info (seed, config, treatment, sample size)."""
        a = self.f.attrs
        for k in ("program", "version", "config", "solution"):
            if k in info and info[k] is not None:
                a[k] = str(info[k])
        if "seed" in info:
            a["seed"] = np.int64(info["seed"])
        for k in ("days", "bond_damage", "confining_stress"):
            if k in info:
                a[k] = np.float64(fnum(info[k]))
        for k in ("particles", "bonds", "flaws"):
            if k in info:
                a[k] = np.int64(info[k])
        sol = str(info.get("solution", "air"))
        days = fnum(info.get("days", 0.0))
        a["label"] = sol + ("" if sol == "air" else ", %g d" % days)
        a["test_info_json"] = json.dumps(info)
        self.has_info = True

    def add_state(self, sample_path, summary):
        """The sample's final state (/particles, /bonds, /walls, /flaws, ... of a pcc_lab sample file that the
        sim node saved at the end of the test), copied in, so the file has the groups of a CLI result
        (`pcc_lab cracks --result`, `pcc_lab probe` and plot_result read it). Returns '' or why not."""
        import h5py
        with h5py.File(sample_path, "r") as s:
            if "particles" not in s or "bonds" not in s:
                return "the saved sample has no /particles or /bonds"
            n = int(s["particles"]["radius"].shape[0])
            if summary.get("particles") is not None and n != int(summary["particles"]):
                return "the saved sample has %d particles, the test %s (another sample?)" % (n, summary["particles"])
            intact = summary.get("intact_bonds")
            if intact is not None and "intact" in s["bonds"]:
                got = int((s["bonds"]["intact"][...] != 0).sum())
                if got != int(intact):
                    return "the saved sample has %d intact bonds, the test ended with %s (another sample?)" % (
                        got, intact)
            for name in s:
                if name not in self.f:
                    s.copy(s[name], self.f, name=name)
            self._rename_crack_bonds(s)
        self.f["particles"].attrs["source"] = "pcc_sim_node save_sample at the end of the test (final state)"
        return ""

    def _rename_crack_bonds(self, s):
        """/cracks/bond_id as indices into the copied /bonds. A test re-sorts the bonds and renames them in the
        sim's crack log, while each crack message carried the index at its break: every logged crack is found
        in the saved sample's log by (step, x, y), exact floats from the same numbers, and takes its final index."""
        if "cracks" not in s or "cracks" not in self.f or "bond_id" not in s["cracks"]:
            return
        src, dst = s["cracks"], self.f["cracks"]
        if any(k not in src or k not in dst for k in ("step", "x", "y")) or "bond_id" not in dst:
            return
        final = {}
        for st, x, y, b in zip(src["step"][...], src["x"][...], src["y"][...], src["bond_id"][...]):
            final[(int(st), float(x), float(y))] = int(b)
        ids = dst["bond_id"][...]
        for r, (st, x, y) in enumerate(zip(dst["step"][...], dst["x"][...], dst["y"][...])):
            ids[r] = final.get((int(st), float(x), float(y)), ids[r])
        dst["bond_id"][...] = ids

    def write_summary(self, j, text):
        """/summary attributes, as the CLI's result file (numbers, strings, JSON of lists), plus summary_json."""
        g = self.f.require_group("summary")
        for k, v in j.items():
            if isinstance(v, bool):
                g.attrs[k] = np.int64(v)
            elif isinstance(v, int):
                g.attrs[k] = np.int64(v)
            elif isinstance(v, float):
                g.attrs[k] = np.float64(v)
            elif v is None:
                g.attrs[k] = np.float64(float("nan"))
            elif isinstance(v, str):
                g.attrs[k] = v
            else:
                g.attrs[k] = json.dumps(v)
        g.attrs["summary_json"] = text

    def close(self, reason, protocol=None):
        """Write the buffered rows, mark the file (complete = a summary was written; closed_reason) and
        release it. Returns the row count of every group."""
        for t in self.tables.values():
            t.write()
        a = self.f.attrs
        if protocol is not None:
            a["protocol"] = protocol
        a["complete"] = np.int64(1 if "summary_json" in self.f["summary"].attrs else 0)
        a["closed_reason"] = reason
        counts = {k: t.count for k, t in self.tables.items()}
        self.f.close()
        self.f = None
        return counts


# ------------------------------------------------------------------ message checks (what the logger accepts)
def _finite(*vals):
    import math
    try:
        return all(math.isfinite(float(v)) for v in vals)
    except (TypeError, ValueError):
        return False


def ss_problem(m):
    """Why a pcc_lab/StressStrain message is not one the lab sent ('' if it is): the sim node stamps every
    message, counts steps from 0 and publishes finite numbers. A malformed message never opens a file."""
    if m.header.stamp.secs == 0 and m.header.stamp.nsecs == 0:
        return "no header stamp"
    if int(m.step) < 0 or int(m.seq_no) < 0:
        return "negative step or seq_no"
    if not _finite(m.time, m.axial_strain, m.lateral_strain, m.volumetric_strain, m.axial_stress, m.lateral_stress,
                   m.deviatoric_stress):
        return "a value is not finite"
    return ""


def crack_problem(m):
    """As ss_problem for a pcc_lab/CrackEvent (mode 1 or 2, cause 0 or 1, finite position and stress)."""
    if m.header.stamp.secs == 0 and m.header.stamp.nsecs == 0:
        return "no header stamp"
    if int(m.mode) not in (1, 2) or int(m.cause) not in (0, 1):
        return "mode %d / cause %d unknown" % (int(m.mode), int(m.cause))
    if not _finite(m.x, m.y, m.orientation, m.size, m.axial_stress, m.axial_strain):
        return "a value is not finite"
    return ""


def info_problem(j):
    """As ss_problem for the JSON of test_info or summary: an object from pcc_lab with an integer test_id."""
    if not isinstance(j, dict) or not j:
        return "not a JSON object"
    tid = j.get("test_id")
    if isinstance(tid, bool) or not isinstance(tid, int) or tid < 0:
        return "no integer test_id"
    return ""
