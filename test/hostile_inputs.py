#!/usr/bin/python3
"""Hostile inputs (issue 30, scope 7): about 450 bad inputs and faults thrown at pcc_lab as a hostile user
would, each classified, and the table of counts printed:

    tried | clear error | wrong code | crash | hang | plausible nonsense | data lost

  cli     every numeric config key set to text, NaN and infinity; bad YAML files and special files as
          --config; bad command-line arguments (through `pcc_lab check` and the commands: fast, no run)
  files   a real sample, result and checkpoint edited dataset by dataset (deleted, cut short, turned into
          strings, filled with NaN; with and without the content digest) and damaged byte by byte
          (truncated, zeroed blocks, flipped bytes); FIFOs, devices, folders and links as input files
  ros     every numeric field of every service request of pcc_sim_node set to NaN and infinities, paths
          outside the lab, calls out of order; after each the node must answer and keep its phase
  launch  scripts/run_test with bad launch arguments: exit 2 before genesis
  faults  SIGKILL and SIGTERM mid-write, a read-only folder, a full disk (root: a small tmpfs)
  load    100 parallel service calls during a test: all answered

Classification: a bad input must be refused (CLI: exit 2, a message on stderr, no JSON on stdout; ROS:
success false with a message) -> "clear error"; another non-zero exit -> "wrong code"; a signal -> "crash";
past the time limit -> "hang"; accepted -> "plausible nonsense"; a fault that loses what was recorded or
leaves a broken output -> "data lost". The goal is 0 in the last five columns.

    test/ros/run_with_ros.sh BUILD /usr/bin/python3 test/hostile_inputs.py BUILD [--only cli,files] [--out DIR]

Writes DIR/hostile_cases.csv (every case) and DIR/hostile_table.md; exit 1 if any case is not a clear error
(or, for the faults and the load, not what it must be). Runs in about 5 minutes on 2 cores.
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

COLUMNS = ("clear error", "wrong code", "crash", "hang", "plausible nonsense", "data lost")
SMALL = ["--set", "sample.width=0.02", "--set", "sample.height=0.04", "--set", "sample.rmin=0.4e-3",
         "--set", "test.axial_strain_rate=5", "--threads", "1", "--quiet"]
PY = "/usr/bin/python3"


class Cases:
    def __init__(self):
        self.rows = []  # (category, name, verdict, detail)

    def add(self, cat, name, verdict, detail=""):
        assert verdict in COLUMNS, verdict
        self.rows.append((cat, name, verdict, detail[:100].replace("\n", " ")))
        if verdict != "clear error":
            print("  %-7s %-60s %s: %s" % (cat, name[:60], verdict.upper(), detail[:200].replace("\n", " ")), flush=True)

    def table(self):
        cats = []
        for r in self.rows:
            if r[0] not in cats:
                cats.append(r[0])
        lines = ["| category | tried | " + " | ".join(COLUMNS) + " |", "|---" * (len(COLUMNS) + 2) + "|"]
        for c in cats + ["all"]:
            rs = [r for r in self.rows if c in ("all", r[0])]
            lines.append("| %s | %d | " % (c, len(rs)) + " | ".join(str(sum(r[2] == k for r in rs)) for k in COLUMNS) + " |")
        return "\n".join(lines)


def run_cli(binary, args, timeout=30, env=None, stdin=None):
    """(rc, stdout, stderr); rc None on a timeout (the process group is killed)."""
    e = dict(os.environ, **(env or {}))
    p = subprocess.Popen([binary] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=e,
                         stdin=subprocess.DEVNULL, universal_newlines=True, start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
        return p.returncode, out, err
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        return None, out, err


def verdict_refused(rc, out, err, needle=None):
    """A bad input through the CLI: exit 2 with a message (naming `needle` when given) and no JSON."""
    if rc is None:
        return "hang", "no answer within the limit"
    if rc < 0 or rc >= 128:
        return "crash", "signal %d: %s" % (-rc if rc < 0 else rc - 128, err[-200:])
    if rc == 0:
        return "plausible nonsense", "exit 0: " + out[-200:]
    if rc != 2:
        return "wrong code", "exit %d: %s" % (rc, err[-200:])
    if '{"' in out:
        return "wrong code", "exit 2 but JSON on stdout"
    if not err.strip() or (needle and needle.lower() not in err.lower()):
        return "wrong code", "exit 2 without naming %r: %s" % (needle, err[-200:])
    return "clear error", err.strip().splitlines()[-1][:200]


# ------------------------------------------------------------------------------------------------ cli
def numeric_keys(binary):
    """(key, value) of every numeric key of the shipped config (`pcc_lab config`)."""
    rc, out, err = run_cli(binary, ["config"])
    keys, section = [], None
    for line in out.splitlines():
        m = re.match(r"^([a-z_]+):\s*(#.*)?$", line)
        if m:
            section = m.group(1)
            continue
        m = re.match(r"^(\s*)([a-z_0-9]+):\s*([^#]*?)\s*(#.*)?$", line)
        if not m:
            continue
        key = ("%s.%s" % (section, m.group(2))) if m.group(1) and section else m.group(2)
        if not m.group(1):
            section = None
        try:
            float(m.group(3))
        except ValueError:
            continue
        keys.append((key, m.group(3)))
    return keys


def cli_cases(binary, tmp, cases):
    for key, _ in numeric_keys(binary):
        for bad in ("abc", "nan", "inf", "-inf"):
            rc, out, err = run_cli(binary, ["check", "--set", "%s=%s" % (key, bad)])
            cases.add("cli", "check --set %s=%s" % (key, bad), *verdict_refused(rc, out, err, key))
    files = {
        "malformed.yaml": "sample: {width: 0.02\nmaterial: [unclosed\n",
        "list.yaml": "- 1\n- 2\n",
        "duplicate.yaml": "sample:\n  width: 0.02\n  width: 0.03\n",
        "unknown.yaml": "sample:\n  widht: 0.02\n",
        "unknown_section.yaml": "samples:\n  width: 0.02\n",
        "tabs.yaml": "sample:\n\twidth: 0.02\n",
        "scalar.yaml": "42\n",
        "binary.yaml": "\x00\x01\x02\xff\xfe",
        "huge_number.yaml": "sample:\n  width: 1e999\n",
        "typed.yaml": "sample:\n  width: [0.02]\n",
        "nested.yaml": "sample:\n  width:\n    value: 0.02\n",
        "anchors.yaml": "a: &x [*x]\n",
    }
    for name, text in files.items():
        p = os.path.join(tmp, name)
        with open(p, "w", errors="surrogateescape") as f:
            f.write(text)
        rc, out, err = run_cli(binary, ["check", "--config", p])
        cases.add("cli", "--config " + name, *verdict_refused(rc, out, err))
    fifo = os.path.join(tmp, "config_fifo.yaml")
    os.mkfifo(fifo)
    for name, p in (("a FIFO", fifo), ("/dev/zero", "/dev/zero"), ("a folder", tmp), ("missing", tmp + "/none.yaml"),
                    ("/etc/passwd", "/etc/passwd")):
        rc, out, err = run_cli(binary, ["check", "--config", p], timeout=10)
        cases.add("cli", "--config " + name, *verdict_refused(rc, out, err))
    bad_args = [
        (["nosuchcommand"], None), (["biaxial", "--nosuchflag"], "nosuchflag"), (["biaxial", "--seed"], "seed"),
        (["biaxial", "--seed", "abc"], "seed"), (["biaxial", "--seed", "1e30"], "seed"), (["biaxial", "--seed", "-3"], "seed"),
        (["biaxial", "--threads", "-5"], "threads"), (["biaxial", "--threads", "abc"], "threads"),
        (["biaxial", "--days", "nan", "--solution", "pH3"], "days"), (["biaxial", "--days", "-1", "--solution", "pH3"], "days"),
        (["biaxial", "--days", "1e9", "--solution", "pH3"], "days"), (["biaxial", "--solution", "pH9", "--days", "3"], "pH9"),
        (["biaxial", "--flaws", "bogus"], "bogus"), (["biaxial", "--flaws", "two_flaw_beta4x"], "flaw"),
        (["biaxial", "--set", "noequals"], "noequals"), (["biaxial", "--set", "=1"], None),
        (["biaxial", "--set", "sample.width="], "sample.width"), (["biaxial", "--set", "sample.rmin=1e-300"], "sample.rmin"),
        (["biaxial", "--set", "sample.width=1e308"], "sample.width"), (["biaxial", "--set", "seed=1.5"], "seed"),
        (["genesis"], "--out"), (["genesis", "--out", tmp], None), (["genesis", "--out", tmp + "/no/dir/s.h5"], None),
        (["corrode", "--out", tmp + "/c.h5"], None), (["creep", "--stress-ratio", "2"], "stress"),
        (["creep", "--stress-ratio", "nan"], "stress"), (["creep", "--stress-ratio", "0.8", "--max-days", "-1"], "days"),
        (["campaign", "--matrix", "bogus", "--out", tmp + "/camp"], "bogus"),
        (["campaign", "--matrix", "table7", "--seeds", "0", "--out", tmp + "/camp"], "seeds"),
        (["campaign", "--matrix", "table7", "--workers", "-1", "--out", tmp + "/camp"], "workers"),
        (["campaign", "--matrix", "table7"], "--out"), (["inverse"], None),
        (["envelope", "--confinements", "5,abc", "--out", tmp + "/env"], "confinements"),
        (["envelope", "--confinements", "-5", "--out", tmp + "/env"], None),
        (["bench", "--case", tmp, "--tile", "0"], "tile"), (["bench", "--backend", "nosuch"], "--case"),
        (["biaxial", "--checkpoint-every", "-3"], "checkpoint"), (["biaxial", "--resume", tmp + "/none.h5"], "none.h5"),
        (["probe"], "--sample"), (["cracks"], None), (["cracks", "--result", "/dev/null"], None),
        (["front-fit", "--solution", "pH9"], "pH9"), (["calibrate", "--max-iter", "-1"], None),
        (["calibrate", "--tolerance", "nan"], "tolerance"), (["ucs", "--set", "test.type=brazilian"], None),
        (["brazilian", "--flaws", "two_flaw_beta45"], "flaw"),
    ]
    for args, needle in bad_args:
        runs = args[0] in ("biaxial", "genesis", "corrode", "creep", "ucs", "brazilian", "campaign", "envelope", "calibrate")
        rc, out, err = run_cli(binary, args + (["--quiet"] if runs else []), timeout=20)
        cases.add("cli", " ".join(args), *verdict_refused(rc, out, err, needle))
    inv = {"letters.csv": "solution,days,peak_mpa\npH3,60abc,1e308xyz\n", "inf.csv": "solution,days,peak_mpa\npH3,inf,100\n",
           "fourth.csv": "solution,days,peak_mpa\npH3,60,100,7\n", "dup.csv": "solution,days,peak_mpa\npH3,60,100\npH3,60,101\n",
           "empty.csv": "", "header.csv": "solution,days,peak_mpa\n", "negative.csv": "solution,days,peak_mpa\npH3,60,-5\n"}
    for name, text in inv.items():
        p = os.path.join(tmp, name)
        with open(p, "w") as f:
            f.write(text)
        rc, out, err = run_cli(binary, ["inverse", "--targets", p, "--seeds", "1", "--quiet"], timeout=20)
        cases.add("cli", "inverse --targets " + name, *verdict_refused(rc, out, err))


# ------------------------------------------------------------------------------------------------ files
EDIT = """import h5py, numpy as np, sys
f = h5py.File(sys.argv[1], 'a')
name, how, keep = sys.argv[2], sys.argv[3], sys.argv[4] == '1'
def put(data):
    a = dict(f[name].attrs); del f[name]; f[name] = data
    for k, v in a.items(): f[name].attrs[k] = v
d = f[name][()]
if how == 'delete': del f[name]
elif how == 'short': put(d[: len(d) // 2])
elif how == 'strings': put(np.array([b'x'] * len(d)))
elif how == 'nan': put(np.full(len(d), np.nan))
elif how == 'negate': put(-d - 1)
elif how == 'huge': put(np.full(len(d), 1e300) if d.dtype.kind == 'f' else np.full(len(d), 2**31 - 1, dtype=d.dtype))
if not keep:
    for k in ('content_digest', 'content_digest_objects'): f.attrs.pop(k, None)
f.close()
"""


def datasets(path):
    """The datasets of `path` that hold rows (an edit of an empty one changes nothing)."""
    out = subprocess.run([PY, "-c", "import h5py,sys\nf=h5py.File(sys.argv[1],'r')\nf.visititems(lambda n,o: print(n) "
                          "if isinstance(o,h5py.Dataset) and o.size > 0 else None)", path], stdout=subprocess.PIPE,
                         universal_newlines=True)
    return out.stdout.split()


# What each reader reads: an edit elsewhere in a file without its digest is not an input of that reader.
# /walls/stiffness may be absent (samples saved before 2026-12-22: the servo's default), so its deletion is
# accepted by design.
READS = {"probe": r"^(particles|bonds|contacts|cracks|walls)/", "cracks": r"^(stress_strain|cracks|flaws)/|^particles/radius$"}
LEGACY_ABSENT = ("walls/stiffness",)


def file_cases(binary, tmp, cases):
    s, r, ck = (os.path.join(tmp, n) for n in ("s.h5", "r.h5", "ck.h5"))
    for args in (["genesis"] + SMALL + ["--out", s], ["biaxial", "--sample", s] + SMALL + ["--out", r],
                 ["biaxial", "--sample", s] + SMALL + ["--checkpoint", ck, "--checkpoint-every", "20000", "--out", tmp + "/r2.h5"]):
        rc, out, err = run_cli(binary, args, timeout=300)
        if rc != 0:
            raise SystemExit("hostile_inputs: could not make the files: %s: %s" % (" ".join(args), err[-300:]))
    readers = {s: ["probe", "--sample"], r: ["cracks", "--result"], ck: ["biaxial", "--resume"]}
    n = 0
    for src, reader in readers.items():
        names = [d for d in datasets(src) if src == ck or re.search(READS[reader[0]], d)]
        hows = ("delete", "short", "strings", "nan") if src != ck else ("short", "nan")
        for name in names:
            for how in hows:
                for keep in ((False, True) if how == "nan" else (False,)):
                    if how == "delete" and name in LEGACY_ABSENT and not keep:
                        continue
                    n += 1
                    dst = os.path.join(tmp, "edit_%d.h5" % n)
                    shutil.copy(src, dst)
                    subprocess.run([PY, "-c", EDIT, dst, name, how, "1" if keep or src == ck else "0"], check=True)
                    rc, out, err = run_cli(binary, reader + [dst] + (["--quiet"] if src == ck else []), timeout=60,
                                           env={"PCC_LAB_READ_TIMEOUT_S": "5"})
                    label = "%s %s of %s%s" % (how, name, os.path.basename(src), " (digest kept)" if keep else "")
                    cases.add("files", label, *verdict_refused(rc, out, err))
                    os.remove(dst)
    size = os.path.getsize(s)
    for frac in (0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99):
        dst = os.path.join(tmp, "trunc.h5")
        with open(s, "rb") as f, open(dst, "wb") as g:
            g.write(f.read(int(size * frac)))
        rc, out, err = run_cli(binary, ["probe", "--sample", dst], timeout=60, env={"PCC_LAB_READ_TIMEOUT_S": "5"})
        cases.add("files", "sample truncated to %.0f %%" % (100 * frac), *verdict_refused(rc, out, err))
    for k, off in enumerate([0, 512, 2048, 4096, 8192] + [int(size * q) for q in (0.2, 0.4, 0.6, 0.8, 0.95)]):
        for how in ("zero", "flip"):
            dst = os.path.join(tmp, "block.h5")
            data = bytearray(open(s, "rb").read())
            if how == "zero":
                data[off:off + 4096] = bytes(len(data[off:off + 4096]))
            else:
                for i in range(off, min(off + 4096, len(data)), 97):
                    data[i] ^= 0x5A
            open(dst, "wb").write(data)
            rc, out, err = run_cli(binary, ["probe", "--sample", dst], timeout=60, env={"PCC_LAB_READ_TIMEOUT_S": "5"})
            cases.add("files", "sample: 4 KB %s at byte %d" % ("zeroed" if how == "zero" else "flipped", off),
                      *verdict_refused(rc, out, err))
    fifo = os.path.join(tmp, "fifo.h5")
    os.mkfifo(fifo)
    link_loop = os.path.join(tmp, "loop.h5")
    os.symlink(link_loop, link_loop)
    text = os.path.join(tmp, "text.h5")
    open(text, "w").write("not hdf5\n")
    for name, p in (("a FIFO", fifo), ("/dev/zero", "/dev/zero"), ("/dev/null", "/dev/null"), ("a folder", tmp),
                    ("a link loop", link_loop), ("a text file", text)):
        for reader in (["probe", "--sample"], ["cracks", "--result"], ["biaxial", "--resume"], ["biaxial", "--sample"]):
            rc, out, err = run_cli(binary, reader + [p, "--quiet"], timeout=10)
            cases.add("files", "%s %s" % (" ".join(reader), name), *verdict_refused(rc, out, err))


# ------------------------------------------------------------------------------------------------ faults
def fault_cases(binary, tmp, cases):
    s = os.path.join(tmp, "s.h5")
    if not os.path.exists(s):
        run_cli(binary, ["genesis"] + SMALL + ["--out", s], timeout=300)
    for sig, name in ((signal.SIGKILL, "SIGKILL"), (signal.SIGTERM, "SIGTERM"), (signal.SIGINT, "SIGINT")):
        out = os.path.join(tmp, "killed_%s.h5" % name)
        prev = os.path.join(tmp, "prev.h5")
        shutil.copy(os.path.join(tmp, "r.h5") if os.path.exists(os.path.join(tmp, "r.h5")) else s, out)
        shutil.copy(out, prev)
        p = subprocess.Popen([binary, "biaxial", "--sample", s] + SMALL + ["--set", "test.axial_strain_rate=1", "--out", out],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        time.sleep(1.0)
        p.send_signal(sig)
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            cases.add("faults", "biaxial --out, %s mid-test" % name, "hang", "did not end 20 s after the signal")
            continue
        same = open(out, "rb").read() == open(prev, "rb").read()
        part = os.path.exists(out + ".part")
        v = "clear error" if same and not part and p.returncode != 0 else "data lost"
        cases.add("faults", "biaxial --out, %s mid-test: the earlier result kept, no .part" % name, v,
                  "exit %s, earlier file %s, .part %s" % (p.returncode, "kept" if same else "CHANGED", part))
    ro = os.path.join(tmp, "readonly")
    os.makedirs(ro)
    os.chmod(ro, 0o555)
    if os.geteuid() != 0:
        for args, label in ((["genesis"] + SMALL + ["--out", ro + "/s.h5"], "genesis --out in a read-only folder"),
                            (["campaign", "--matrix", "table7", "--out", ro + "/camp"], "campaign --out in a read-only folder")):
            rc, out, err = run_cli(binary, args, timeout=30)
            cases.add("faults", label, *verdict_refused(rc, out, err))
    full = os.path.join(tmp, "full")
    os.makedirs(full)
    if os.geteuid() == 0 and subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", full]).returncode == 0:
        try:
            rc, out, err = run_cli(binary, ["genesis"] + SMALL + ["--out", full + "/s.h5"], timeout=120)
            ok = rc == 1 and "space" in err.lower() and not os.path.exists(full + "/s.h5") and not os.path.exists(full + "/s.h5.part")
            cases.add("faults", "genesis --out on a full disk: exit 1 naming it, nothing left", "clear error" if ok else "data lost",
                      "exit %s: %s" % (rc, err[-150:]))
            rc, out, err = run_cli(binary, ["campaign", "--matrix", "table7", "--seeds", "1", "--out", full + "/camp"] + SMALL,
                                   timeout=120)
            ok = rc in (1, 2) and "internal error" not in err
            cases.add("faults", "campaign --out on a full disk: a clear exit", "clear error" if ok else "wrong code",
                      "exit %s: %s" % (rc, err[-150:]))
        finally:
            subprocess.run(["umount", full])
    rc, out, err = run_cli(binary, ["genesis"] + SMALL + ["--out", "/proc/self/s.h5"], timeout=30)
    cases.add("faults", "genesis --out under /proc", *verdict_refused(rc, out, err))


# ------------------------------------------------------------------------------------------------ ros
def ros_cases(build, tmp, cases, with_load):
    import rospy  # noqa: F401  (the catkin environment: test/ros/run_with_ros.sh)
    port = 11571
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOSTNAME="localhost")
    os.environ.update(ROS_MASTER_URI=env["ROS_MASTER_URI"])
    lab = subprocess.Popen(["roslaunch", "-p", str(port), "pcc_lab", "lab.launch", "load_frame:=false", "logger:=false",
                            "nmr:=false", "threads:=1", "output_dir:=" + tmp,
                            "overrides:=sample.width=0.02 sample.height=0.04 sample.rmin=0.0004 test.axial_strain_rate=5"],
                           env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        _ros_calls(tmp, cases, with_load)
    finally:
        os.killpg(lab.pid, signal.SIGINT)
        try:
            lab.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(lab.pid, signal.SIGKILL)


def _ros_calls(tmp, cases, with_load):
    import rospy
    from pcc_lab.msg import LabStatus
    from pcc_lab.srv import (Corrode, CorrodeRequest, CreateFlaws, CreateFlawsRequest, CreepTest, CreepTestRequest,
                             GenerateSample, GenerateSampleRequest, GetSummary, MeasurePorosity, MeasurePorosityRequest,
                             SampleFile, SetConfinement, SetConfinementRequest, StartLoading, StartLoadingRequest)
    from pcc_lab.compat import Trigger
    rospy.init_node("hostile_inputs", anonymous=True, disable_signals=True)
    rospy.wait_for_service("generate_sample", timeout=60)
    last = {}
    rospy.Subscriber("lab_status", LabStatus, lambda m: last.__setitem__("s", m))

    def call(service, typ, req, timeout=30.0):
        rospy.wait_for_service(service, timeout=timeout)
        return rospy.ServiceProxy(service, typ)(req)

    def alive():
        try:
            call("get_summary", GetSummary, None if False else GetSummary._request_class(), timeout=5)
            return True
        except Exception:
            return False

    def bad(label, service, typ, req):
        phase0 = last["s"].phase if "s" in last else None
        t = time.monotonic()
        try:
            rs = call(service, typ, req)
        except Exception as e:
            cases.add("ros", label, "crash" if not alive() else "wrong code", "call failed: %s" % e)
            return
        if time.monotonic() - t > 20:
            cases.add("ros", label, "hang", "answered after %.0f s" % (time.monotonic() - t))
        elif rs.success:
            cases.add("ros", label, "plausible nonsense", "success: " + rs.message)
        elif not rs.message.strip():
            cases.add("ros", label, "wrong code", "success false without a message")
        elif not alive():
            cases.add("ros", label, "crash", "the node stopped answering")
        else:
            time.sleep(0.05)
            now = last["s"].phase
            natural = {("genesis", "sample_ready"), ("confining", "confined"), ("loading", "done")}  # the lab went on
            moved = phase0 is not None and now != phase0 and (phase0, now) not in natural
            cases.add("ros", label, "wrong code" if moved else "clear error",
                      ("phase %s -> %s; " % (phase0, last["s"].phase) if moved else "") + rs.message)

    def fields(req_class, skip=()):
        r = req_class()
        return [(n, t) for n, t in zip(r.__slots__, r._slot_types) if n not in skip and t in ("float64", "float64[]")]

    def sweep(service, typ, req_class, base=None, skip=()):
        for name, t in fields(req_class, skip):
            for v in (float("nan"), float("inf"), float("-inf")):
                req = req_class(**(base or {}))
                setattr(req, name, [v] if t.endswith("[]") else v)
                if t.endswith("[]"):  # the other coordinates of the one segment are good
                    for other in ("x0", "y0", "x1", "y1"):
                        if other != name:
                            setattr(req, other, [0.01])
                bad("%s %s=%s" % (service, name, v), service, typ, req)

    sweep("generate_sample", GenerateSample, GenerateSampleRequest)
    for p in ("/etc/passwd", "../../etc/passwd", "x\x00y.h5", "", "no_such.h5", "a\nb.h5", "/dev/zero"):
        bad("load_sample %r" % p, "load_sample", SampleFile, p)
    for label, svc, typ, req in (("start_loading idle", "start_loading", StartLoading, StartLoadingRequest()),
                                 ("set_confinement idle", "set_confinement", SetConfinement, SetConfinementRequest(10e6)),
                                 ("corrode idle", "corrode", Corrode, CorrodeRequest(solution="pH3", days=10)),
                                 ("save_sample idle", "save_sample", SampleFile, "x.h5"),
                                 ("get_summary idle", "get_summary", GetSummary, GetSummary._request_class()),
                                 ("stop_loading idle", "stop_loading", Trigger, Trigger._request_class())):
        bad(label, svc, typ, req)
    rs = call("generate_sample", GenerateSample, GenerateSampleRequest(seed=1), timeout=60)
    if not rs.success:
        raise SystemExit("hostile_inputs: generate_sample failed: " + rs.message)
    time.sleep(0.5)  # lab_status reaches us
    sweep("corrode", Corrode, CorrodeRequest, base={"solution": "pH3", "days": 10.0})
    sweep("corrode", Corrode, CorrodeRequest, base={"solution": "custom", "days": 10.0, "b1": 1e-5, "b2": 1e-3}, skip=("days", "stress", "axial_stress"))
    for label, req in (("corrode increments 2e9", CorrodeRequest(solution="pH3", days=10, increments=2000000000)),
                       ("corrode solution with a newline", CorrodeRequest(solution="pH3\n", days=10)),
                       ("corrode model bogus", CorrodeRequest(solution="pH3", days=10, model="bogus")),
                       ("corrode stress 1e300 under load", CorrodeRequest(solution="pH3", days=10, under_load=True, stress=1e300)),
                       ("corrode axial_stress 1e300", CorrodeRequest(solution="pH3", days=10, axial_stress=1e300))):
        bad(label, "corrode", Corrode, req)
    sweep("create_flaws", CreateFlaws, CreateFlawsRequest)
    sweep("measure_porosity", MeasurePorosity, MeasurePorosityRequest)
    sweep("creep_test", CreepTest, CreepTestRequest, base={"stress_ratio": 0.8})
    bad("creep_test stress_ratio 2", "creep_test", CreepTest, CreepTestRequest(stress_ratio=2.0))
    for p in ("/etc/x.h5", "../x.h5", "x\x00y.h5", "lab\tx.h5", "/proc/self/x.h5"):
        bad("save_sample %r" % p, "save_sample", SampleFile, p)
    for v in (float("nan"), float("inf"), -1e6, 1e300):
        bad("set_confinement %r" % v, "set_confinement", SetConfinement, SetConfinementRequest(v))
    rs = call("set_confinement", SetConfinement, SetConfinementRequest(10e6))
    t0 = time.monotonic()
    while time.monotonic() - t0 < 10 and last["s"].phase not in ("confining", "confined"):
        time.sleep(0.05)
    sweep("start_loading", StartLoading, StartLoadingRequest)
    for label, req in (("start_loading max_axial_strain 1e-9", StartLoadingRequest(max_axial_strain=1e-9)),
                       ("start_loading strain_rate 1e9", StartLoadingRequest(strain_rate=1e9)),
                       ("start_loading stop_peak_fraction -0.5", StartLoadingRequest(stop_peak_fraction=-0.5))):
        bad(label, "start_loading", StartLoading, req)
    rs = call("start_loading", StartLoading, StartLoadingRequest())
    if with_load:  # 100 parallel calls while the test runs: all answered
        import threading
        answered, failed = [], []

        def one(k):
            try:
                if k % 2:
                    call("get_summary", GetSummary, GetSummary._request_class(), timeout=20)
                else:
                    call("measure_porosity", MeasurePorosity, MeasurePorosityRequest(), timeout=20)
                answered.append(k)
            except Exception as e:
                failed.append(str(e))
        ts = [threading.Thread(target=one, args=(k,)) for k in range(100)]
        t0 = time.monotonic()
        for t in ts:
            t.start()
        for t in ts:
            t.join(timeout=60)
        cases.add("load", "100 parallel service calls during loading", "clear error" if len(answered) == 100 else "hang",
                  "%d answered in %.1f s, %d failed %s" % (len(answered), time.monotonic() - t0, len(failed), failed[:1]))
    call("stop_loading", Trigger, Trigger._request_class())
    t0 = time.monotonic()
    while time.monotonic() - t0 < 60 and last["s"].phase not in ("done", "error"):
        time.sleep(0.2)
    cases.add("ros", "the node after every bad call: a test ends and its summary is there",
              "clear error" if last["s"].phase == "done" and
              call("get_summary", GetSummary, GetSummary._request_class()).success else "wrong code", last["s"].phase)


# ------------------------------------------------------------------------------------------------ launch
def launch_cases(src, tmp, cases):
    small = "overrides:=sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5"
    bad = ["solution:=acid", "days:=-5", "days:=nan", "days:=abc", "resolution:=nan", "resolution:=-1",
           "resolution:=1e-7", "strain_rate:=nan", "strain_rate:=inf", "strain_rate:=-1", "flaws:=bogus",
           "test_type:=bogus", "confining_stress:=nan", "confining_stress:=2e9", "config:=/etc/passwd",
           "seed:=abc", "corrosion_model:=bogus", "creep_stress_ratio:=2", "test_name:=../escape",
           "diameter:=-1"]
    for k, arg in enumerate(bad):
        args = [arg] + ([small] if not arg.startswith("overrides") else []) + \
            ["threads:=1", "nmr:=false", "plot:=false", "logger:=false", "output_dir:=" + tmp, "test_name:=launch_%d" % k] \
            if not arg.startswith("test_name") else [arg, small, "threads:=1", "nmr:=false", "plot:=false", "logger:=false",
                                                     "output_dir:=" + tmp]
        p = subprocess.run([os.path.join(src, "scripts", "run_test"), "-p", "11581"] + args, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, universal_newlines=True, timeout=120)
        genesis = "sample ready" in p.stdout
        if p.returncode == 2 and not genesis:
            v, d = "clear error", ""
        elif p.returncode == 0:
            v, d = "plausible nonsense", "exit 0"
        else:
            v, d = "wrong code", "exit %d%s" % (p.returncode, ", after genesis" if genesis else "")
        cases.add("launch", "run_test " + arg, v, d + " " + p.stdout[-150:])
    p = subprocess.run([os.path.join(src, "scripts", "run_test"), "-p", "11581", "noequals"], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
    cases.add("launch", "run_test noequals", "clear error" if p.returncode == 2 else "wrong code", "exit %d" % p.returncode)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build", help="the catkin build folder (devel/lib/pcc_lab/pcc_lab)")
    ap.add_argument("--only", default="cli,files,ros,launch,faults,load")
    ap.add_argument("--out", default=None, help="folder for hostile_cases.csv and hostile_table.md")
    a = ap.parse_args(argv)
    binary = os.path.join(os.path.abspath(a.build), "devel", "lib", "pcc_lab", "pcc_lab")
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    only = set(a.only.split(","))
    tmp = tempfile.mkdtemp(prefix="hostile_")
    cases = Cases()
    t0 = time.monotonic()
    try:
        for part, fn in (("cli", lambda: cli_cases(binary, tmp, cases)), ("files", lambda: file_cases(binary, tmp, cases)),
                         ("faults", lambda: fault_cases(binary, tmp, cases)),
                         ("ros", lambda: ros_cases(a.build, tmp, cases, "load" in only)),
                         ("launch", lambda: launch_cases(src, tmp, cases))):
            if part in only or (part == "ros" and "load" in only):
                t = time.monotonic()
                fn()
                print("hostile_inputs: %s done in %.0f s" % (part, time.monotonic() - t), flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    table = cases.table()
    print("\n" + table + "\n\nhostile_inputs: %d cases in %.0f s" % (len(cases.rows), time.monotonic() - t0))
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        with open(os.path.join(a.out, "hostile_cases.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["category", "case", "verdict", "detail"])
            w.writerows(cases.rows)
        with open(os.path.join(a.out, "hostile_table.md"), "w") as f:
            f.write(table + "\n")
    return 0 if all(r[2] == "clear error" for r in cases.rows) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
