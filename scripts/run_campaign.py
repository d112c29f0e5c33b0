#!/usr/bin/python3
"""Run the paper's Table 1 or Table 7 test matrix in the virtual lab, one roslaunch per case, and tabulate it.

--matrix table1 (default): air (no corrosion) plus pH3, pH5, pH7 and distilled_water after 20, 40 and 60
days of immersion, each for seeds 1..N.
--matrix table7: the flawed-sample study (paper Section 4): air, pH3, pH5, pH7, distilled_water (60 days;
--days sets it) x bridge angle beta 45, 75, 105 deg (--betas), flaw layout two_flaw_beta<beta>, seeds 1..N;
test names <solution>_<days>d_seed<seed>_two_flaw_beta<beta> (triaxial_test.launch's default with flaws).
Besides summary.csv/md it writes <output-dir>/table8.csv, table8.md and table8_details.csv through
`pcc_lab campaign --summary-only --runs <output-dir>` (the one Table 8 writer; the CLI campaign's columns), from the same
get_summary crack analysis as the CLI's. Every case is `roslaunch pcc_lab triaxial_test.launch solution:=.. days:=.. seed:=..
test_name:=<solution>_<days>d_seed<seed> output_dir:=..`, run one after the other, each with its own
ROS master on a free loopback port (ROS_MASTER_URI=http://localhost:PORT, roslaunch -p PORT), so a
campaign never touches a master that is already running. The launch ends by itself when the test is done.

Resumable: a case is skipped when its result already exists: <test_name>.json with "result": "done"
and, when the data logger runs (the default when the package has data_logger_node.py), <test_name>.h5.
--force reruns everything.

At the end it writes <output-dir>/summary.csv and summary.md from every load-frame <test_name>.json in
<output-dir> (the get_summary JSON of each test, this run's and earlier ones'), with means over seeds
when there is more than one.

Examples:
  scripts/run_campaign.py --dry-run
  scripts/run_campaign.py --matrix table7 --seeds 5 --output-dir ~/pcc_lab_results/table7
      (the default config is the calibrated limestone; --config FILE for another material)
  scripts/run_campaign.py --output-dir /tmp/campaign --only air,pH3 --seeds 1 \\
      --overrides "sample.width=0.02 sample.height=0.04 sample.rmin=0.0004" --threads 1
Needs the catkin environment (source <build>/devel/setup.bash) and /usr/bin/python3.
"""
import argparse
import csv
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time

try:
    from pcc_lab.schema import matrices
except ImportError:  # run from the source tree without the workspace sourced
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src"))
    from pcc_lab.schema import matrices

MATRICES = matrices()  # the campaign matrices of the data schema (config/schema.yaml), as `pcc_lab campaign`
SOLUTIONS = [s for s in MATRICES["table1"]["solutions"] if s != "air"]
DAYS = [int(d) if float(d).is_integer() else float(d) for d in MATRICES["table1"]["days"]]
COLUMNS = ["solution", "days", "seed", "result", "applied_confining_stress_mpa", "peak_axial_stress_mpa",
           "peak_deviatoric_stress_mpa", "youngs_modulus_gpa", "poisson_ratio", "bond_damage",
           "crack_initiation_stress_mpa", "tensile_cracks", "shear_cracks", "corrosion_cracks", "particles",
           "stop_reason", "wall_seconds", "test_name"]
MEAN_COLUMNS = ["peak_axial_stress_mpa", "youngs_modulus_gpa", "poisson_ratio", "bond_damage", "tensile_cracks",
                "shear_cracks"]


def package_dir():
    try:
        import rospkg
        return rospkg.RosPack().get_path("pcc_lab")
    except Exception:  # noqa: BLE001
        return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def have_node(name):
    """Whether the package has the node `name`, in a source tree (nodes/) or an install or devel space
    (lib/pcc_lab/, where catkin installs them; issue 31: from the install the logger was taken as absent)."""
    try:
        import roslib.packages
        if roslib.packages.find_node("pcc_lab", name):
            return True
    except Exception:  # noqa: BLE001  (no ROS environment: the source tree's layout)
        pass
    return os.path.exists(os.path.join(package_dir(), "nodes", name))


def fmt_days(d):
    return "%g" % d


def test_name(solution, days, seed, flaws=""):
    # the same as triaxial_test.launch's default test_name
    return "%s_%sd_seed%d" % (solution, fmt_days(days), seed) + ("_" + flaws if flaws else "")


def table7_cases(only, seeds, first_seed, days, betas):
    """(solution, days, seed, flaw layout) of the Table 7 matrix."""
    sols = ["air"] + SOLUTIONS
    unknown = [s for s in only if s not in sols]
    if unknown:
        raise SystemExit("run_campaign: unknown solution(s) %s (choose from %s)" % (", ".join(unknown), ", ".join(sols)))
    out = []
    for s in sols:
        if only and s not in only:
            continue
        for b in betas:
            for seed in range(first_seed, first_seed + seeds):
                out.append((s, 0 if s == "air" else days, seed, "%s%d" % (MATRICES["table7"]["flaw_layout"], b)))
    return out


def cases(only, seeds, first_seed, days_list):
    out = []
    sols = ["air"] + SOLUTIONS
    if only:
        unknown = [s for s in only if s not in sols]
        if unknown:
            raise SystemExit("run_campaign: unknown solution(s) %s (choose from %s)" % (", ".join(unknown),
                                                                                     ", ".join(sols)))
        sols = [s for s in sols if s in only]
    for seed in range(first_seed, first_seed + seeds):
        for s in sols:
            for d in ([0] if s == "air" else days_list):
                out.append((s, d, seed))
    return out


def free_port():
    while True:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        if port != 11311 and port != 11411:
            return port


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def is_done(outdir, name, logger):
    """The case's result exists: its JSON says done, and with the logger its HDF5 exists too."""
    j = read_json(os.path.join(outdir, name + ".json"))
    if not (isinstance(j, dict) and j.get("result") == "done"):
        return False
    return not logger or os.path.exists(os.path.join(outdir, name + ".h5"))


def launch_command(a, solution, days, seed, name, port, logger, nmr, flaws=""):
    # every process of the case listens on loopback only (scripts/loopback preloads libpcc_loopback.so)
    loopback = os.path.join(os.path.dirname(os.path.abspath(__file__)), "loopback")
    cmd = ([loopback] if os.path.exists(loopback) else []) + ["roslaunch", "-p", str(port), "pcc_lab", "triaxial_test.launch",
           "solution:=%s" % solution, "days:=%s" % fmt_days(days), "seed:=%d" % seed, "test_name:=%s" % name,
           "output_dir:=%s" % a.output_dir, "logger:=%s" % str(logger).lower(), "nmr:=%s" % str(nmr).lower(),
           "threads:=%d" % a.threads, "confining_stress:=%r" % a.confinement]
    if a.resolution:
        cmd.append("resolution:=%r" % a.resolution)
    if a.overrides:
        cmd.append("overrides:=%s" % a.overrides)
    if a.record:
        cmd.append("record:=true")
    if flaws or a.flaws:
        cmd.append("flaws:=%s" % (flaws or a.flaws))
    if a.config:
        cmd.append("config:=%s" % os.path.abspath(a.config))
    cmd += a.launch_arg or []
    return cmd


def stop_group(p, grace=30):
    """Stop a case's process group for good: SIGINT (roslaunch shuts its nodes down), then SIGKILL after
    `grace` seconds; reaped either way."""
    os.killpg(p.pid, signal.SIGINT)
    try:
        p.wait(timeout=grace)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()


def run_case(cmd, port, log_path, timeout):
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = "http://localhost:%d" % port
    env["ROS_HOSTNAME"] = "localhost"
    env.pop("ROS_IP", None)
    with open(log_path, "w") as log:
        log.write("$ ROS_MASTER_URI=%s %s\n" % (env["ROS_MASTER_URI"], " ".join(shell_quote(c) for c in cmd)))
        log.flush()
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        try:
            return p.wait(timeout=timeout if timeout > 0 else None)
        except subprocess.TimeoutExpired:
            log.write("\nrun_campaign: timeout after %.0f s: SIGINT\n" % timeout)
            log.flush()
            stop_group(p)
            return 124
        except KeyboardInterrupt:
            stop_group(p)
            raise


# ------------------------------------------------------------------ a pool of labs (launch/lab_pool.launch)
def pool_command(a, ns, solution, days, seed, name, flaws):
    """One case on one lab of the pool: a load frame in the lab's namespace runs the protocol through that
    lab's services and writes <output_dir>/<name>.json here (an argument list, no shell)."""
    cmd = ["rosrun", "pcc_lab", "load_frame_node.py", "__ns:=/" + ns, "__name:=load_frame",
           "_solution:=%s" % solution, "_days:=%r" % float(days), "_seed:=%d" % seed, "_test_name:=%s" % name,
           "_output_dir:=%s" % a.output_dir, "_confining_stress:=%r" % float(a.confinement),
           "_shutdown_on_done:=true", "_plot:=false", "_wait_for_logger:=false", "_wait_for_nmr:=false",
           "_max_test_seconds:=%r" % float(a.timeout), "_frame_id:=%s/sample" % ns.strip("/")]
    if flaws or a.flaws:
        cmd.append("_flaws_layout:=%s" % (flaws or a.flaws))
    if a.resolution:
        cmd.append("_rmin:=%r" % float(a.resolution))
    return cmd


def lab_alive(ns):
    """The lab answers: its sim node's generate_sample service is registered with the master and its
    server accepts a connection (a node killed with SIGKILL leaves its registration behind)."""
    import rosgraph
    try:
        uri = rosgraph.Master("/run_campaign").lookupService("/%s/generate_sample" % ns)
        host, port = uri[len("rosrpc://"):].rstrip("/").rsplit(":", 1)
        socket.create_connection((host, int(port)), timeout=2.0).close()
        return True
    except Exception:  # noqa: BLE001 (not registered, no master, or nobody listening)
        return False


def plot_case(h5, png, host):
    """<output_dir>/<case>.png from the case's HDF5 when this host can read it (a local lab, or a shared file
    system; issue 31: a pool wrote no plots). The path, or None (the file is on another host). A local lab's
    logger closes its file a moment after the test (its close grace): waited for, up to 30 s."""
    local = host in ("localhost", "127.0.0.1", "::1", socket.gethostname(), socket.getfqdn())
    deadline = time.monotonic() + (30.0 if local else 0.0)
    while not os.path.isfile(h5) and time.monotonic() < deadline:
        time.sleep(0.5)
    if not os.path.isfile(h5):
        return None
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "plot_result.py")
    while True:  # the logger may still hold the file open (HDF5 locks it): tried again until the deadline
        try:
            r = subprocess.run([sys.executable, script, h5, "-o", png], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, universal_newlines=True, timeout=120)
        except (OSError, subprocess.TimeoutExpired) as e:
            print("run_campaign: no plot of %s: %s" % (h5, e), flush=True)
            return None
        if r.returncode == 0:
            return png
        if time.monotonic() >= deadline:
            print("run_campaign: no plot of %s: %s" % (h5, r.stderr.strip()[-200:]), flush=True)
            return None
        time.sleep(1.0)


def lab_files(ns):
    """Where the lab's data logger writes (its host and folder): the HDF5 files stay there."""
    import rosgraph
    m = rosgraph.Master("/run_campaign")
    out = {}
    try:
        uri = m.lookupNode("/%s/data_logger" % ns)
        out["h5_host"] = uri.split("//", 1)[1].rsplit(":", 1)[0]
        out["h5_dir"] = m.getParam("/%s/data_logger/output_dir" % ns)
    except Exception:  # noqa: BLE001 (the lab runs no logger)
        pass
    return out


def clear_load_frame_params(ns):
    """The private parameters of the previous case's load frame (`_flaws_layout:=` and the like stay on the
    parameter server after the node exits): removed, so a case never inherits another's."""
    import rosgraph
    try:
        rosgraph.Master("/run_campaign").deleteParam("/%s/load_frame" % ns)
    except Exception:  # noqa: BLE001 (none set)
        pass


def run_pool(a, todo, labs, attempts=3):
    """Hand the cases to the idle labs of a running pool, one case per lab at a time (one thread per lab).
    A case whose lab failed (exit 1: its sim node died, stopped answering, or the case ran out of time) is
    requeued for another lab, at most `attempts` times; a bad argument (exit 2) is not. A lab that failed
    is used again once it answers (its sim node respawns). Returns the names of the cases that failed."""
    import queue
    import threading
    q = queue.Queue()
    for item in todo:
        q.put((item, 0))
    lock = threading.Lock()
    state = {"done": 0, "failed": [], "running": {}, "left": len(todo), "t0": time.monotonic()}
    fails = {}  # failed cases in a row, per lab
    # the progress also on ROS: /campaign_progress (pcc_lab/CampaignProgress, latched; issue 31), and the last
    # state as the parameter /campaign_progress (it outlives the dispatcher, which a latched topic does not)
    pub = None
    try:
        import rospy
        from pcc_lab.msg import CampaignProgress
        rospy.init_node("campaign_dispatcher", anonymous=True, disable_signals=True)
        pub = rospy.Publisher("/campaign_progress", CampaignProgress, queue_size=10, latch=True)
    except Exception as e:  # noqa: BLE001 (no rospy: the lines on stdout only)
        print("run_campaign: no /campaign_progress topic (%s)" % e, flush=True)

    def publish(msg, final=None):
        done, left = state["done"], state["left"]
        el = time.monotonic() - state["t0"]
        eta = el / done * left if done else -1.0
        d = {"cases": len(todo), "done": done, "left": left, "failed": list(state["failed"]),
             "running": dict(state["running"]), "elapsed_s": round(el, 1), "eta_s": round(eta, 1) if done else None,
             "event": msg, "state": final or "running"}
        if pub is not None:
            m = CampaignProgress(state=final or "running", total=len(todo), done=done, failed=len(state["failed"]),
                                 skipped=0, elapsed=el, eta=eta if final is None else 0.0,
                                 current=", ".join("%s=%s" % kv for kv in sorted(state["running"].items())),
                                 output_dir=a.output_dir, json=json.dumps(d))
            m.header.stamp = rospy.Time.now()
            m.header.frame_id = "map"  # the campaign is no place in one sample: the labs' common fixed frame
            pub.publish(m)
            try:
                rospy.set_param("/campaign_progress", d)
            except Exception:  # noqa: BLE001 (best effort)
                pass
        return done, left, el, eta

    def progress(msg):
        with lock:
            done, left, el, eta = publish(msg)
            print("run_campaign: pool %s (%d done, %d left, elapsed %.0f s, ETA %s s; running: %s)" % (
                msg, done, left, el, "%.0f" % eta if done else "?",
                ", ".join("%s=%s" % kv for kv in sorted(state["running"].items())) or "-"), flush=True)

    def worker(ns):
        while True:
            with lock:
                if state["left"] == 0:
                    return
            try:
                (s, d, seed, fl), tries = q.get(timeout=0.5)
            except queue.Empty:
                continue
            name = test_name(s, d, seed, fl or a.flaws)
            deadline = time.monotonic() + 120.0
            while not lab_alive(ns) and time.monotonic() < deadline:  # a lab coming back after a failure
                time.sleep(1.0)
            if not lab_alive(ns):
                q.put(((s, d, seed, fl), tries))
                progress("%s does not answer: %s back in the queue; this lab stops" % (ns, name))
                return
            cmd = pool_command(a, ns, s, d, seed, name, fl)
            clear_load_frame_params(ns)
            log_path = os.path.join(a.output_dir, "logs", name + ".log")
            with lock:
                state["running"][ns] = name
            env = dict(os.environ)
            with open(log_path, "w") as log:
                log.write("$ %s\n" % " ".join(shell_quote(c) for c in cmd))
                log.flush()
                p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
                try:
                    rc = p.wait(timeout=a.timeout + 120 if a.timeout > 0 else None)
                except subprocess.TimeoutExpired:  # stopped for good before the case goes elsewhere
                    stop_group(p)
                    rc = 124
            j = read_json(os.path.join(a.output_dir, name + ".json"))
            with lock:
                state["running"].pop(ns, None)
            if rc == 0 and j and j.get("result") == "done":
                fails[ns] = 0
                j["lab"] = ns
                j["lab_attempt"] = tries + 1
                where = lab_files(ns)  # the logger's file: <h5_dir>/<case>.h5 on h5_host (the load frame names it)
                if where:
                    j.update(where)
                    j["h5_file"] = os.path.join(where["h5_dir"], name + ".h5")
                    j["h5_pattern"] = name + ".h5"
                    png = plot_case(j["h5_file"], os.path.join(a.output_dir, name + ".png"), where.get("h5_host", ""))
                    if png:
                        j["png_file"] = png
                with open(os.path.join(a.output_dir, name + ".json"), "w") as f:
                    json.dump(j, f, indent=1)
                with lock:
                    state["done"] += 1
                    state["left"] -= 1
                progress("%s done on %s: peak %.1f MPa" % (name, ns, j.get("peak_axial_stress_mpa") or float("nan")))
            elif rc != 2 and tries + 1 < attempts:
                q.put(((s, d, seed, fl), tries + 1))
                progress("%s FAILED on %s (exit %s: %s): requeued" % (name, ns, rc, (j or {}).get("message")))
                fails[ns] = fails.get(ns, 0) + 1
                if fails[ns] >= 3:  # this lab, not the cases, is the trouble
                    progress("%s failed 3 cases in a row: this lab stops" % ns)
                    return
                time.sleep(2.0)  # the lab's sim node respawns
                continue
            else:
                with lock:
                    state["failed"].append(name)
                    state["left"] -= 1
                progress("%s FAILED on %s (exit %s: %s): given up" % (name, ns, rc, (j or {}).get("message")))

    threads = [threading.Thread(target=worker, args=(ns,), daemon=True) for ns in labs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    with lock:
        lost = state["left"]
    if lost:  # every lab stopped answering
        print("run_campaign: pool: %d case(s) not run: no lab answers" % lost, file=sys.stderr)
        state["failed"].append("%d case(s) not run" % lost)
    with lock:
        publish("campaign over", final="failed" if state["failed"] else "done")
    return state["failed"]


def shell_quote(s):
    return s if s and all(c.isalnum() or c in "-_./:=,+@%" for c in s) else "'" + s.replace("'", "'\\''") + "'"


def num(v):
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def fmt(v, col):
    if v is None:
        return ""
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return "%.4f" % v if col in ("poisson_ratio", "bond_damage") else "%.3f" % v
    return str(v)


def collect(outdir):
    """Every load-frame result JSON in outdir (all campaigns run there, not only this invocation's cases)."""
    order = {s: k for k, s in enumerate(["air"] + SOLUTIONS)}
    rows = []
    for fn in sorted(os.listdir(outdir)):
        if not fn.endswith(".json"):
            continue
        j = read_json(os.path.join(outdir, fn))
        if not isinstance(j, dict) or "test_name" not in j or "result" not in j:
            continue
        proto = j.get("protocol") or {}
        row = {c: j.get(c) for c in COLUMNS}
        if row["solution"] is None:
            row["solution"] = proto.get("solution", "?")
        if row["days"] is None:
            row["days"] = proto.get("days")
        if row["seed"] is None:
            row["seed"] = proto.get("seed")
        if isinstance(row["days"], float) and row["days"] == int(row["days"]):
            row["days"] = int(row["days"])
        if row["bond_damage"] is None:
            row["bond_damage"] = (j.get("corrosion") or {}).get("bond_damage",
                                                                0.0 if row["solution"] == "air" else None)
        rows.append(row)
    rows.sort(key=lambda r: (order.get(r["solution"], 99), str(r["solution"]), r["days"] or 0, r["seed"] or 0,
                             r["test_name"]))
    return rows


def write_summary(outdir):
    rows = collect(outdir)
    csv_path = os.path.join(outdir, "summary.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow(["" if r[c] is None else r[c] for c in COLUMNS])
    md_cols = ["solution", "days", "seed", "result", "peak_axial_stress_mpa", "youngs_modulus_gpa", "poisson_ratio",
               "bond_damage", "tensile_cracks", "shear_cracks"]
    heads = ["solution", "days [d]", "seed", "result", "peak axial stress [MPa]", "E [GPa]", "Poisson's ratio",
             "bond damage D_p", "tensile cracks", "shear cracks"]
    lines = ["# pcc_lab campaign summary", "",
             "Paper Table 1 matrix in the virtual lab (scripts/run_campaign.py); one row per test, from the load "
             "frame's `<test_name>.json` (pcc_sim_node get_summary).", "",
             "| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r[c], c) for c in md_cols) + " |")
    seeds = sorted({r["seed"] for r in rows})
    if len(seeds) > 1:
        lines += ["", "## Means over seeds (done tests only; +- sample standard deviation)", "",
                  "| solution | days [d] | n | " + " | ".join(MEAN_COLUMNS) + " |",
                  "|" + "---|" * (3 + len(MEAN_COLUMNS))]
        groups = {}
        for r in rows:
            if r["result"] == "done":
                groups.setdefault((r["solution"], r["days"]), []).append(r)
        for (s, d), g in groups.items():
            cells = []
            for c in MEAN_COLUMNS:
                v = [num(r[c]) for r in g if num(r[c]) is not None]
                if not v:
                    cells.append("")
                    continue
                m = sum(v) / len(v)
                sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
                cells.append("%.3f +- %.3f" % (m, sd))
            lines.append("| %s | %s | %d | %s |" % (s, fmt_days(d), len(g), " | ".join(cells)))
    bad = [r["test_name"] for r in rows if r["result"] != "done"]
    if bad:
        lines += ["", "Not done (see logs/<test_name>.log and the JSON's message): " + ", ".join(bad)]
    md_path = os.path.join(outdir, "summary.md")
    with open(md_path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return csv_path, md_path, rows


def write_table8(outdir):
    """table8.csv / table8.md / table8_details.csv from every flawed test in outdir, written by the one Table 8
    writer, `pcc_lab campaign --summary-only --runs OUTDIR` (the columns of the CLI campaign). Returns the
    number of runs summarised."""
    try:
        from pcc_lab.paths import find_cli
    except ImportError:
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src"))
        from pcc_lab.paths import find_cli
    out = subprocess.run([find_cli(), "campaign", "--summary-only", "--runs", outdir, "--out", outdir],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if out.returncode != 0:
        raise RuntimeError("pcc_lab campaign --summary-only: " + out.stderr.strip())
    return json.loads(out.stdout.strip().splitlines()[-1])["runs"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.split("\n")[1:]))
    ap.add_argument("--output-dir", default=os.path.join(os.path.expanduser("~"), "pcc_lab_results", "campaign"),
                    help="result folder (default ~/pcc_lab_results/campaign)")
    ap.add_argument("--matrix", choices=["table1", "table7"], default="table1",
                    help="table1: intact samples, solutions x 20/40/60 d (default); table7: flawed samples, "
                         "solutions x beta 45/75/105, 60 d")
    ap.add_argument("--betas", default=",".join("%g" % b for b in MATRICES["table7"]["betas_deg"]),
                    help="bridge angles [deg] of --matrix table7 (default from config/schema.yaml: 45,75,105)")
    ap.add_argument("--config", default="", help="pcc_sim_node config YAML (default: the package's config/default.yaml)")
    ap.add_argument("--seeds", type=int, default=1, help="seeds per case: first-seed .. first-seed+N-1 (default 1)")
    ap.add_argument("--first-seed", type=int, default=1, help="first seed (default 1)")
    ap.add_argument("--days", default=None,
                    help="immersion times [d] of the corroded cases (default 20,40,60; table7: 60)")
    ap.add_argument("--only", default="", help="solutions to run, comma-separated (air,pH3,pH5,pH7,distilled_water)")
    ap.add_argument("--resolution", type=float, default=0.0, help="rmin [m] (0 = config, 0.27 mm)")
    ap.add_argument("--overrides", default="", help="pcc_sim_node config overrides 'key=value key=value'")
    ap.add_argument("--threads", type=int, default=0, help="OpenMP threads per test (0 = all cores)")
    ap.add_argument("--confining-stress", "--confinement", dest="confinement", type=float, default=None,
                    help="confining stress [Pa] (default: 0, uniaxial, for --matrix table7 as `pcc_lab campaign`; "
                         "10e6 for table1; --confinement: deprecated alias)")
    ap.add_argument("--flaws", default="", help="flaw layout for every case (e.g. two_flaw_beta45; default none)")
    ap.add_argument("--record", action="store_true", help="rosbag record every test (<test_name>.bag)")
    lg = ap.add_mutually_exclusive_group()
    lg.add_argument("--logger", dest="logger", action="store_true", default=None,
                    help="run the data logger (HDF5 per test); default: if the package has data_logger_node.py")
    lg.add_argument("--no-logger", dest="logger", action="store_false")
    ng = ap.add_mutually_exclusive_group()
    ng.add_argument("--nmr", dest="nmr", action="store_true", default=None,
                    help="run the NMR probe node; default: if the package has nmr_probe_node.py")
    ng.add_argument("--no-nmr", dest="nmr", action="store_false")
    ap.add_argument("--timeout", type=float, default=7200.0, help="wall-clock limit per case [s] (default 7200)")
    ap.add_argument("--launch-arg", action="append", metavar="NAME:=VALUE",
                    help="extra triaxial_test.launch argument (repeatable)")
    ap.add_argument("--force", action="store_true", help="rerun cases whose result exists")
    ap.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    ap.add_argument("--pool", type=int, default=0, metavar="N",
                    help="hand the cases to the N labs of a running launch/lab_pool.launch (namespaces "
                         "<pool-prefix>0 .. N-1 on ROS_MASTER_URI) instead of one roslaunch per case")
    ap.add_argument("--pool-prefix", default="lab_", help="namespace prefix of the pool's labs (default lab_)")
    a = ap.parse_args()

    a.output_dir = os.path.abspath(os.path.expanduser(a.output_dir))
    if a.seeds < 1:
        ap.error("--seeds must be >= 1")
    if a.days is None:
        a.days = ",".join("%g" % d for d in MATRICES["table7"]["days"]) if a.matrix == "table7" else \
            ",".join(str(d) for d in DAYS)
    if a.confinement is None:
        a.confinement = float(MATRICES[a.matrix]["default_confinement"])
    if not (0 <= a.confinement <= 1e9):
        ap.error("--confinement: a confining pressure in Pa in [0, 1e9]")
    try:
        days_list = [float(d) if "." in d else int(d) for d in a.days.split(",") if d.strip()]
        betas = [int(b) for b in a.betas.split(",") if b.strip()]
    except ValueError:
        ap.error("--days / --betas: comma-separated numbers")
    if any(d < 0 for d in days_list):
        ap.error("--days: immersion times must be >= 0")
    if a.matrix == "table7" and len(days_list) != 1:
        ap.error("--days: --matrix table7 takes one immersion time (the paper's is 60)")
    if a.matrix == "table7" and a.flaws:
        ap.error("--flaws: --matrix table7 sets the layout of each case (use --betas)")
    if any(not 0 < b < 180 for b in betas):
        ap.error("--betas: bridge angles must be in (0, 180) deg")
    if a.config and not os.path.isfile(a.config):
        ap.error("--config: no such file: %s" % a.config)
    if a.logger is None:
        a.logger = have_node("data_logger_node.py")
    if a.nmr is None:
        a.nmr = have_node("nmr_probe_node.py")
    only = [s.strip() for s in a.only.split(",") if s.strip()]
    if a.matrix == "table7":
        todo = table7_cases(only, a.seeds, a.first_seed, days_list[0], betas)
    else:
        todo = [(s, d, seed, "") for s, d, seed in cases(only, a.seeds, a.first_seed, days_list)]

    print("run_campaign: %d case(s) -> %s (logger %s, nmr %s)" % (len(todo), a.output_dir, a.logger, a.nmr),
          flush=True)
    if not a.dry_run:
        os.makedirs(os.path.join(a.output_dir, "logs"), exist_ok=True)
    failed = []
    t_all = time.monotonic()
    if a.pool > 0:
        labs = ["%s%d" % (a.pool_prefix, k) for k in range(a.pool)]
        if not a.force:
            todo = [c for c in todo if not is_done(a.output_dir, test_name(c[0], c[1], c[2], c[3] or a.flaws), False)]
        print("run_campaign: pool of %d labs (%s): %d case(s) to run" % (len(labs), ", ".join(labs), len(todo)),
              flush=True)
        if a.dry_run:
            for c in todo:
                print(" ".join(shell_quote(x) for x in pool_command(a, labs[0], c[0], c[1], c[2],
                                                                    test_name(c[0], c[1], c[2], c[3] or a.flaws), c[3])))
            return 0
        missing = [ns for ns in labs if not lab_alive(ns)]
        if len(missing) == len(labs):
            print("run_campaign: --pool: no lab answers on %s (start roslaunch pcc_lab lab_pool.launch workers:=%d)"
                  % (os.environ.get("ROS_MASTER_URI", "?"), a.pool), file=sys.stderr)
            return 2
        failed = run_pool(a, todo, labs)
        todo = []
    for k, (s, d, seed, fl) in enumerate(todo, 1):
        name = test_name(s, d, seed, fl or a.flaws)
        port = free_port()
        cmd = launch_command(a, s, d, seed, name, port, a.logger, a.nmr, fl)
        tag = "[%d/%d] %s" % (k, len(todo), name)
        if not a.force and is_done(a.output_dir, name, a.logger):
            print("%s: result exists, skipped" % tag, flush=True)
            continue
        if a.dry_run:
            print("%s: ROS_MASTER_URI=http://localhost:%d %s" % (tag, port, " ".join(shell_quote(c) for c in cmd)))
            continue
        log_path = os.path.join(a.output_dir, "logs", name + ".log")
        t0 = time.monotonic()
        print("%s: running (port %d, log %s)" % (tag, port, log_path), flush=True)
        rc = run_case(cmd, port, log_path, a.timeout)
        j = read_json(os.path.join(a.output_dir, name + ".json"))
        dt = time.monotonic() - t0
        if rc == 0 and j and j.get("result") == "done":
            print("%s: done in %.1f s: peak axial %.1f MPa, E %.2f GPa, nu %.3f, D_p %.3f" % (
                tag, dt, j.get("peak_axial_stress_mpa") or float("nan"), j.get("youngs_modulus_gpa") or float("nan"),
                j.get("poisson_ratio") or float("nan"), j.get("bond_damage") or 0.0), flush=True)
            if a.logger and not os.path.exists(os.path.join(a.output_dir, name + ".h5")):
                print("%s: warning: the data logger wrote no %s.h5" % (tag, name), flush=True)
        else:
            why = (j or {}).get("message") or ("roslaunch exit %d" % rc)
            print("%s: FAILED after %.1f s: %s (see %s)" % (tag, dt, why, log_path), flush=True)
            failed.append(name)
    if a.dry_run:
        return 0
    csv_path, md_path, rows = write_summary(a.output_dir)
    print("run_campaign: %d result(s) in %s and %s; %.1f s" % (len(rows), csv_path, md_path,
                                                              time.monotonic() - t_all))
    if a.matrix == "table7":
        t8 = write_table8(a.output_dir)
        print("run_campaign: Table 8 summary of %d flawed test(s) in %s" % (t8, os.path.join(a.output_dir, "table8.csv")))
    if failed:
        print("run_campaign: %d case(s) failed: %s" % (len(failed), ", ".join(failed)), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
