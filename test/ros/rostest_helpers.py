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

try:
    from std_srvs.srv import Trigger
except ImportError:  # Debian's python3-std-srvs missing: a minimal std_srvs/Trigger client type
    import struct

    import genpy

    class _TriggerRequest(genpy.Message):
        _md5sum = "d41d8cd98f00b204e9800998ecf8427e"
        _type = "std_srvs/TriggerRequest"
        _has_header = False
        _full_text = ""
        __slots__ = []
        _slot_types = []

        def serialize(self, buff):
            pass

        def deserialize(self, data):
            return self

    class _TriggerResponse(genpy.Message):
        _md5sum = "937c9679a518e3a18d831e57125ea522"
        _type = "std_srvs/TriggerResponse"
        _has_header = False
        _full_text = "bool success\nstring message\n"
        __slots__ = ["success", "message"]
        _slot_types = ["bool", "string"]

        def __init__(self, *args, **kwds):
            super().__init__(*args, **kwds)
            self.success = bool(getattr(self, "success", None) or False)
            self.message = getattr(self, "message", None) or ""

        def serialize(self, buff):
            m = self.message.encode("utf-8")
            buff.write(struct.pack("<BI", int(bool(self.success)), len(m)) + m)

        def deserialize(self, data):
            self.success = bool(data[0])
            (n,) = struct.unpack("<I", data[1:5])
            self.message = data[5:5 + n].decode("utf-8", "replace")
            return self

    class Trigger(object):
        _type = "std_srvs/Trigger"
        _md5sum = "937c9679a518e3a18d831e57125ea522"
        _request_class = _TriggerRequest
        _response_class = _TriggerResponse


def package_path():
    return rospkg.RosPack().get_path("pcc_lab")


def find_cli():
    """The pcc_lab CLI of this build: $PCC_LAB_CLI, else <devel>/lib/pcc_lab/pcc_lab next to the messages."""
    env = os.environ.get("PCC_LAB_CLI")
    if env:
        return env
    cands = []
    for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        if p:
            cands.append(os.path.join(p, "lib", "pcc_lab", "pcc_lab"))
    import pcc_lab  # the generated messages live in <devel>/lib/python3/dist-packages/pcc_lab
    devel = os.path.abspath(os.path.join(os.path.dirname(pcc_lab.__file__), "..", "..", "..", ".."))
    cands.insert(0, os.path.join(devel, "lib", "pcc_lab", "pcc_lab"))
    for c in cands:
        if os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise RuntimeError("pcc_lab CLI not found (tried %s); set PCC_LAB_CLI" % ", ".join(cands))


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
        self.sub = rospy.Subscriber("lab_status", LabStatus, self.cb, queue_size=100)

    def cb(self, m):
        with self.cv:
            if self.last is None or (m.phase, m.test_id) != (self.last.phase, self.last.test_id):
                self.history.append((m.phase, m.test_id, m.message))
            self.last = m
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
