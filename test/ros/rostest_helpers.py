"""Shared helpers of the pcc_lab rostests (test/ros/*.py). Not a test itself.

Every test uses the small sample (SMALL_OVERRIDES, ~750 disks, a full test in a few seconds) and one
thread; the .test files give pcc_sim_node the same settings (~threads 1, ~seed 1, ~overrides).
"""
import os
import signal
import socket
import subprocess
import tempfile
import threading
import time

import rosgraph
import rospkg
import rospy

from pcc_lab.msg import LabStatus

SMALL_OVERRIDES = "sample.width=0.02 sample.height=0.04 sample.rmin=0.0004 test.axial_strain_rate=5"
SEED = 1

from pcc_lab.compat import Trigger  # noqa: E402  (std_srvs/Trigger or the built-in fallback)

def package_path():
    return rospkg.RosPack().get_path("pcc_lab")


def find_cli():
    """The pcc_lab CLI of this build (pcc_lab.paths.find_cli: $PCC_LAB_CLI, the workspaces, the devel space)."""
    from pcc_lab.paths import find_cli as f
    return f()


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def tmpdir(name):
    return tempfile.mkdtemp(prefix="pcc_rostest_%s_" % name)


# ------------------------------------------------------------------------------------ processes
class Proc(object):
    """A child process in its own process group (rosrun ... or rosbag ...), its output in a log file."""

    def __init__(self, cmd, log_path, env=None):
        self.cmd = cmd
        self.log_path = log_path
        self.log = open(log_path, "w")
        self.p = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, env=env, start_new_session=True)

    @property
    def pid(self):
        return self.p.pid

    def alive(self):
        return self.p.poll() is None

    def signal(self, sig, group=True):
        if self.p.poll() is not None:
            return
        try:
            if group:
                os.killpg(self.p.pid, sig)
            else:
                os.kill(self.p.pid, sig)
        except ProcessLookupError:
            pass

    def stop(self, timeout=15.0):
        """SIGINT to the group, then SIGKILL after timeout; returns the exit status."""
        if self.p.poll() is None:
            self.signal(signal.SIGINT)
            try:
                self.p.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.signal(signal.SIGKILL)
                self.p.wait(timeout=5.0)
        if not self.log.closed:
            self.log.close()
        return self.p.returncode

    def wait(self, timeout):
        try:
            return self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def output(self):
        if not self.log.closed:
            self.log.flush()
        try:
            with open(self.log_path) as f:
                return f.read()
        except OSError:
            return ""


def rosrun(node_type, name, params, log_path, env=None):
    """rosrun pcc_lab <node_type> __name:=<name> _key:=value ... (rosrun execs: pid is the node's)."""
    cmd = ["rosrun", "pcc_lab", node_type, "__name:=" + name]
    for k, v in params.items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        cmd.append("_%s:=%s" % (k, v))
    return Proc(cmd, log_path, env=env)


def master_state(master_uri=None):
    m = rosgraph.Master("/pcc_rostest", master_uri=master_uri)
    pubs, subs, srvs = m.getSystemState()
    return {t: set(n) for t, n in pubs}, {t: set(n) for t, n in subs}, {s: set(n) for s, n in srvs}


def wait_subscribed(node, topics, timeout=20.0, master_uri=None):
    """Wait until `node` (e.g. '/data_logger') is registered as a subscriber of every topic."""
    topics = [rosgraph.names.resolve_name(t, "/") for t in topics]
    deadline = time.monotonic() + timeout
    missing = topics
    while time.monotonic() < deadline:
        try:
            _, subs, _ = master_state(master_uri)
            missing = [t for t in topics if node not in subs.get(t, set())]
            if not missing:
                return
        except Exception:  # master not up yet
            pass
        time.sleep(0.1)
    raise AssertionError("%s did not subscribe to %s within %.0f s" % (node, missing, timeout))


def wait_connected(sub, timeout=10.0, n=1):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if sub.get_num_connections() >= n:
            return
        time.sleep(0.05)
    raise AssertionError("subscriber of %s not connected within %.0f s" % (sub.name, timeout))


def call(name, typ, *args, **kwargs):
    rospy.wait_for_service(name, timeout=30.0)
    return rospy.ServiceProxy(name, typ)(*args, **kwargs)


# ------------------------------------------------------------------------------------ lab status
class StatusWatch(object):
    """Latest lab_status, every phase change, and waits on them."""

    def __init__(self):
        self.cv = threading.Condition()
        self.last = None
        self.history = []   # (phase, test_id, message) at each change
        self.count = 0      # messages received
        self.loading = []   # (test_id, progress, elapsed, eta) of every loading / post_peak message
        self.sub = rospy.Subscriber("lab_status", LabStatus, self.cb, queue_size=100)

    def cb(self, m):
        with self.cv:
            if self.last is None or (m.phase, m.test_id) != (self.last.phase, self.last.test_id):
                self.history.append((m.phase, m.test_id, m.message))
            self.last = m
            self.count += 1
            if m.phase in (LabStatus.LOADING, LabStatus.POST_PEAK):
                self.loading.append((m.test_id, m.progress, m.elapsed, m.eta))
            self.cv.notify_all()

    def wait(self, pred, timeout, what):
        with self.cv:
            ok = self.cv.wait_for(lambda: self.last is not None and pred(self.last), timeout=timeout)
            last = self.last
        if not ok:
            raise AssertionError("timeout (%.0f s) waiting for %s; last lab_status: %s" % (
                timeout, what, None if last is None else (last.phase, last.test_id, last.message)))
        return last

    def wait_phase(self, phases, timeout=60.0, test_id=None):
        if isinstance(phases, str):
            phases = (phases,)
        return self.wait(lambda m: m.phase in phases and (test_id is None or m.test_id == test_id), timeout,
                         "phase %s (test_id %s)" % ("/".join(phases), test_id))


def run_small_test(status, pressure=10e6, strain_rate=0.0, timeout=120.0, seed=SEED, generate=True):
    """generate_sample (small sample of the node's overrides) -> set_confinement -> start_loading -> done.

    Returns (generate response or None, test_id, final lab_status)."""
    from pcc_lab.srv import GenerateSample, GenerateSampleRequest, SetConfinement, StartLoading, StartLoadingRequest
    gen = None
    if generate:
        gen = call("generate_sample", GenerateSample, GenerateSampleRequest(seed=seed))
        if not gen.success:
            raise AssertionError("generate_sample: " + gen.message)
    prev = status.wait(lambda m: True, 10.0, "a lab_status").test_id
    rs = call("set_confinement", SetConfinement, pressure)
    if not rs.success:
        raise AssertionError("set_confinement: " + rs.message)
    rs = call("start_loading", StartLoading, StartLoadingRequest(strain_rate=strain_rate))
    if not rs.success:
        raise AssertionError("start_loading: " + rs.message)
    st = status.wait(lambda m: m.test_id > prev and m.phase in (LabStatus.DONE, LabStatus.ERROR), timeout,
                     "the end of the test")
    if st.phase != LabStatus.DONE:
        raise AssertionError("test ended in phase %s: %s" % (st.phase, st.message))
    return gen, st.test_id, st
