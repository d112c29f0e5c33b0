#!/usr/bin/python3
"""A pool of two labs (launch/lab_pool.launch workers:=2, both local) and the campaign dispatcher
(scripts/run_campaign.py --pool 2) on a 6-case small-sample Table 7 matrix (air, beta 45/75/105, seeds 1-2):
  - every case's result equals `pcc_lab biaxial` of the same case, bit for bit (peak, E, n1);
  - killing lab_0's pcc_sim_node mid-case requeues that case (the lab respawns and is used again), and no
    case is lost or counted twice;
  - a dispatcher killed (SIGKILL) after some cases and restarted runs only the cases left;
  - the labs write their HDF5 on another file system (/dev/shm) than the dispatcher's output, which still
    names each file (h5_file) and plots it.
  test/ros/run_with_ros.sh BUILD_DIR /usr/bin/python3 test/ros/lab_pool.py PCC_LAB_BINARY   (CTest: ros_lab_pool)
Every check is a unittest subTest (test/pychecks.py); exit 0 only if every check passed."""
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xmlrpc.client

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path[:0] = [HERE, os.path.dirname(HERE)]
from pychecks import check, run_checks  # noqa: E402
from rostest_helpers import free_port  # noqa: E402

SCRIPT = os.path.join(HERE, "..", "..", "scripts", "run_campaign.py")
TINY = "sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5"
BETAS = (45, 75, 105)
SEEDS = (1, 2)


def node_pid(master, name):
    uri = xmlrpc.client.ServerProxy(master).lookupNode("/pool_test", name)[2]
    return xmlrpc.client.ServerProxy(uri).getPid("/pool_test")[2]


def dispatcher(out, env, log):
    return subprocess.Popen(["/usr/bin/python3", SCRIPT, "--pool", "2", "--matrix", "table7", "--only", "air",
                             "--betas", ",".join(map(str, BETAS)), "--seeds", str(len(SEEDS)), "--timeout", "200",
                             "--output-dir", out], stdout=log, stderr=subprocess.STDOUT, env=env,
                            start_new_session=True)


def jsons(out):
    return {os.path.basename(p)[:-5]: json.load(open(p)) for p in glob.glob(os.path.join(out, "air_*.json"))}


def labs_dir(tmp):
    """The labs' output_dir: on another file system than tmp where one can be had (the tmpfs /dev/shm), so
    that "the HDF5 stays on the lab's host" is tried across file systems (issue 31); else tmp/labs."""
    try:
        d = tempfile.mkdtemp(prefix="ros_lab_pool_labs_", dir="/dev/shm")
        if os.stat(d).st_dev != os.stat(tmp).st_dev:
            return d
        os.rmdir(d)
    except OSError:
        pass
    return os.path.join(tmp, "labs")


def main(cli):
    tmp = tempfile.mkdtemp(prefix="ros_lab_pool_")
    labs = labs_dir(tmp)
    port = free_port()
    master = "http://localhost:%d" % port
    env = dict(os.environ, ROS_MASTER_URI=master, ROS_HOSTNAME="localhost")
    pool = subprocess.Popen(["roslaunch", "-p", str(port), "pcc_lab", "lab_pool.launch", "workers:=2",
                             "overrides:=" + TINY, "logger:=true", "output_dir:=" + labs],
                            stdout=open(os.path.join(tmp, "pool.log"), "w"), stderr=subprocess.STDOUT, env=env,
                            start_new_session=True)
    try:
        # the CLI's numbers for each case (uniaxial: the table7 default)
        ref = {}
        for seed in SEEDS:
            for b in BETAS:
                cmd = [cli, "biaxial", "--quiet", "--threads", "1", "--seed", str(seed), "--flaws", "two_flaw_beta%d" % b,
                       "--set", "test.confining_stress=0"] + sum((["--set", s] for s in TINY.split()), [])
                c = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
                ref["air_0d_seed%d_two_flaw_beta%d" % (seed, b)] = json.loads(c.stdout.strip().splitlines()[-1])
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                xmlrpc.client.ServerProxy(master).lookupService("/t", "/lab_1/generate_sample")[0] == 1 or None
                if all(xmlrpc.client.ServerProxy(master).lookupService("/t", "/lab_%d/generate_sample" % k)[0] == 1
                       for k in (0, 1)):
                    break
            except OSError:
                pass
            time.sleep(0.5)

        # 1. a run in which lab_0's sim node is killed mid-case (while lab_0 is loading a sample)
        os.environ["ROS_MASTER_URI"] = master
        os.environ["ROS_HOSTNAME"] = "localhost"
        import rospy
        from pcc_lab.msg import LabStatus
        rospy.init_node("pool_test", anonymous=True, disable_signals=True)
        from pcc_lab.msg import CampaignProgress
        phase = {"p": None}
        rospy.Subscriber("/lab_0/lab_status", LabStatus, lambda m: phase.__setitem__("p", m.phase), queue_size=10)
        prog = []
        typed = []
        rospy.Subscriber("/campaign_progress", CampaignProgress,
                         lambda m: (prog.append(json.loads(m.json)), typed.append(m)), queue_size=100)
        out = os.path.join(tmp, "out")
        log1 = open(os.path.join(tmp, "dispatch1.log"), "w")
        t0 = time.monotonic()
        d = dispatcher(out, env, log1)
        killed = False
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed and d.poll() is None:
            time.sleep(0.2)
            if phase["p"] == LabStatus.LOADING:
                try:
                    os.kill(node_pid(master, "/lab_0/pcc_sim_node"), signal.SIGKILL)
                    killed = True
                except (OSError, xmlrpc.client.Error, IndexError, TypeError):
                    pass
        rc = d.wait(timeout=400)
        t1 = time.monotonic() - t0
        txt = open(os.path.join(tmp, "dispatch1.log")).read()
        check("lab_0's sim node killed mid-campaign", killed)
        check("the dispatcher exits 0 after the kill", rc == 0, "rc %s; %s" % (rc, txt[-1500:]))
        check("the killed lab's case was requeued", "requeued" in txt, txt[-1500:])
        got = jsons(out)
        check("every case has one result (none lost, none twice)", sorted(got) == sorted(ref),
              "%s vs %s" % (sorted(got), sorted(ref)))
        same = [k for k in ref if k in got and all(got[k].get(f) == ref[k].get(f) for f in
                                                     ("peak_axial_stress_mpa", "youngs_modulus_gpa", "n1", "steps"))]
        check("every pool result equals pcc_lab biaxial bit for bit", len(same) == len(ref),
              [(k, got.get(k, {}).get("peak_axial_stress_mpa"), ref[k]["peak_axial_stress_mpa"]) for k in ref if k not in same])
        check("both labs ran cases", set(j.get("lab") for j in got.values()) == {"lab_0", "lab_1"},
              [j.get("lab") for j in got.values()])
        check("table8.csv written", os.path.exists(os.path.join(out, "table8.csv")))
        # issue 31: each case's HDF5 is named after the case on its lab's host, and its JSON says where
        files = [(n, j.get("h5_file")) for n, j in got.items()]
        check("every case's HDF5 is <output_dir>/<lab>/<case>.h5, named in its JSON (h5_file), and exists",
              all(f and os.path.basename(f) == n + ".h5" and os.path.exists(f) for n, f in files), files)
        check("every case ran its long phases as actions, with feedback (the load frame's via, action_feedback)",
              all(j.get("via", {}).get("generate_sample") == "action" and j.get("via", {}).get("run_test") == "action"
                  and j.get("action_feedback", {}).get("run_test", 0) > 0 for j in got.values()),
              str({n: (j.get("via"), j.get("action_feedback")) for n, j in got.items()}))
        check("the labs' HDF5 files lie on another file system than the dispatcher's output (tmpfs /dev/shm)",
              labs == os.path.join(tmp, "labs") or os.stat(labs).st_dev != os.stat(out).st_dev, "%s, %s" % (labs, out))
        check("every case has its plot <output-dir>/<case>.png (the labs are local)",
              all(os.path.exists(os.path.join(out, n + ".png")) and j.get("png_file") for n, j in got.items()),
              [n for n, j in got.items() if not os.path.exists(os.path.join(out, n + ".png"))])
        time.sleep(0.5)
        check("/campaign_progress: cases done, running per lab, ETA; the last says 6 done, 0 left",
              bool(prog) and prog[-1]["done"] == len(ref) and prog[-1]["left"] == 0
              and any(p["running"] for p in prog) and any(p["eta_s"] is not None for p in prog),
              prog[-1:] if prog else "no message")
        check("/campaign_progress is typed (pcc_lab/CampaignProgress): the last says state done, %d of %d" % (len(ref), len(ref)),
              bool(typed) and typed[-1].state == "done" and typed[-1].done == typed[-1].total == len(ref),
              typed[-1:] if typed else "no message")
        check("the last progress outlives the dispatcher: the parameter /campaign_progress says done",
              rospy.get_param("/campaign_progress", {}).get("state") == "done", rospy.get_param("/campaign_progress", None))

        # 2. a dispatcher killed after some cases, then restarted: only the cases left run
        out2 = os.path.join(tmp, "out2")
        log2 = open(os.path.join(tmp, "dispatch2.log"), "w")
        d2 = dispatcher(out2, env, log2)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(jsons(out2)) < 2 and d2.poll() is None:
            time.sleep(0.1)
        os.killpg(d2.pid, signal.SIGKILL)
        d2.wait()
        n_before = len(jsons(out2))
        log3 = open(os.path.join(tmp, "dispatch3.log"), "w")
        t2 = time.monotonic()
        rc3 = dispatcher(out2, env, log3).wait(timeout=400)
        t3 = time.monotonic() - t2
        txt3 = open(os.path.join(tmp, "dispatch3.log")).read()
        want = "%d case(s) to run" % (len(ref) - n_before)
        check("the restarted dispatcher runs only the cases left (%s)" % want, want in txt3, txt3[:600])
        check("the restarted dispatcher exits 0 with every case done once", rc3 == 0 and sorted(jsons(out2)) == sorted(ref),
              "rc %s, %s" % (rc3, sorted(jsons(out2))))
        # 3. the same cases through a clean pool run and through the serial local campaign (one roslaunch per
        # case): the same table, and the times side by side
        out3 = os.path.join(tmp, "out3")
        t4 = time.monotonic()
        rc4 = dispatcher(out3, env, open(os.path.join(tmp, "dispatch4.log"), "w")).wait(timeout=400)
        t_pool = time.monotonic() - t4
        serial = os.path.join(tmp, "serial")
        t5 = time.monotonic()
        s = subprocess.run(["/usr/bin/python3", SCRIPT, "--matrix", "table7", "--only", "air", "--betas",
                            ",".join(map(str, BETAS)), "--seeds", str(len(SEEDS)), "--threads", "1", "--no-logger",
                            "--no-nmr", "--overrides", TINY, "--launch-arg", "plot:=false", "--timeout", "240",
                            "--output-dir", serial], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           universal_newlines=True, env=dict(os.environ))
        t_serial = time.monotonic() - t5
        t8p = open(os.path.join(out3, "table8.csv")).read() if rc4 == 0 else "pool failed"
        t8s = open(os.path.join(serial, "table8.csv")).read() if s.returncode == 0 else "serial failed: " + s.stdout[-800:]
        check("the pool's table8.csv equals the serial local campaign's", t8p == t8s, "%s\n---\n%s" % (t8p, t8s))
        print("lab_pool: 6 cases: pool of 2 labs %.1f s, serial (one roslaunch per case) %.1f s; with a lab killed "
              "%.1f s; restart ran %d case(s) in %.1f s" % (t_pool, t_serial, t1, len(ref) - n_before, t3), flush=True)
    finally:
        os.killpg(pool.pid, signal.SIGINT)
        try:
            pool.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(pool.pid, signal.SIGKILL)
        if not os.environ.get("PCC_ROSTEST_KEEP"):
            shutil.rmtree(tmp, ignore_errors=True)
            shutil.rmtree(labs, ignore_errors=True)


if __name__ == "__main__":
    cli_path = os.path.abspath(sys.argv[1])
    sys.exit(run_checks(lambda: main(cli_path), "lab_pool"))
