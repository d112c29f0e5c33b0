#!/usr/bin/python3
"""load_frame_node: the virtual servo-hydraulic load frame of the pcc_lab virtual rock lab.

It drives pcc_sim_node through one test protocol (sample preparation, optional flaws, optional
corrosion, confinement, strain-controlled axial loading to failure), watches lab_status, reports the
failure and the test summary, and (by default) shuts itself down when done, so that a launch file with
required="true" on this node ends by itself.

Protocol: the YAML file ~protocol (default: config/protocol_default.yaml of the pcc_lab package), each
key overridable by a private parameter of the same name (~confining_stress, ~solution, ...). Every key,
its unit and its default are documented in config/protocol_default.yaml and docs/ros.md.

Run settings (private parameters, not protocol keys):
  ~protocol          YAML protocol file ('' = the package's config/protocol_default.yaml)
  ~output_dir        folder for <test_name>.json (summary) and the plot; '' = write no files
  ~test_name         base name of the result files ('' = <solution>_<days>d_seed<seed>)
  ~max_test_seconds  wall-clock limit of the confinement + loading phase [s] (0 = none; default 3600)
  ~service_timeout   how long to wait for pcc_sim_node's services at start [s] (default 60)
  ~shutdown_on_done  rospy.signal_shutdown() after the test (default true)
  ~keep_alive        on error, stay alive (publishing 'error') instead of exiting non-zero (default false)
  ~wait_for_logger   after the test wait for <output_dir>/<test_name>.h5 (data_logger_node) (default false)
  ~logger_timeout    the longest wait for that file to be complete [s] (default 10)
  ~plot              run scripts/plot_result.py on that file -> <output_dir>/<test_name>.png (default true)
  ~plot_script       path of the plot script ('' = the package's scripts/plot_result.py)
  ~start_delay       pause before the first service call [s], e.g. to let rosbag subscribe (default 0)
  ~wait_for_nmr      after genesis and after corrosion, wait for the NMR probe's `porosity` message before
                     the next step, so it measures the sample it means to (default false)
  ~nmr_timeout       the longest such wait [s] (default 30)

Publishes load_frame/status (std_msgs/String, latched): idle, preparing, corroding, confining, creeping, loading,
failed_sample, done, error; and load_frame/protocol (std_msgs/String, latched): the protocol as JSON
({"test_name", "protocol_file", "protocol": {key: value}}), read by data_logger_node.

Exit status: 0 done, 1 error (a service said success: false, bad protocol, simulation error, the
simulation node vanished), 3 timeout (max_test_seconds; the test is stopped with stop_loading first).
"""
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import rospy
import yaml
from std_msgs.msg import String

from pcc_lab.compat import Trigger  # noqa: E402
from pcc_lab.paths import check_file_name, find_cli, package_dir  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from pcc_lab.msg import LabStatus, Porosity, Protocol
from pcc_lab.msg import (CorrodeAction, CorrodeGoal, CreepTestAction, CreepTestGoal, GenerateSampleAction,  # noqa: E402
                         GenerateSampleGoal, RunTestAction, RunTestGoal)
from pcc_lab.srv import (Corrode, CorrodeRequest, CreateFlaws, CreateFlawsRequest, CreepTest, CreepTestRequest, GenerateSample,
                         GenerateSampleRequest, GetSummary, SampleFile, SetConfinement, SetTestType, StartLoading,
                         StartLoadingRequest)

# Protocol keys: name -> (default, type). Documented in config/protocol_default.yaml.
PROTOCOL_KEYS = {
    # the test (docs/model.md "Test types")
    "test_type": ("biaxial", str),
    "diameter": (0.0, float),
    # sample preparation
    "generate": (True, bool),
    "sample_file": ("", str),
    "seed": (-1, int),
    "width": (0.0, float),
    "height": (0.0, float),
    "rmin": (0.0, float),
    "material_file": ("", str),
    "flaws_layout": ("", str),
    "flaw_aperture": (0.0, float),
    # chemical corrosion
    "solution": ("air", str),
    "days": (0.0, float),
    "corrosion_increments": (0, int),
    "corrode_under_load": (False, bool),
    "corrosion_stress": (0.0, float),
    "corrosion_b1": (0.0, float),
    "corrosion_b2": (0.0, float),
    "corrosion_c": (0.0, float),
    "corrosion_model": ("", str),
    "exposed_faces": ("", str),
    "corrosion_axial_stress": (0.0, float),
    # time under load (docs/model.md 5b): a creep test instead of the strength test
    "creep_stress_ratio": (0.0, float),
    "creep_max_days": (0.0, float),
    "creep_peak": (0.0, float),
    # biaxial test
    "confining_stress": (10e6, float),
    "axial_strain_rate": (0.0, float),
    "stop_peak_fraction": (0.0, float),
    "max_axial_strain": (0.0, float),
}

from pcc_lab.phases import OVER, RUNNING  # noqa: E402,F401

# Deprecated protocol keys and private parameters (kept for one release): the old name -> the key it now is.
# One name for each quantity: the confining stress is `confining_stress` (the config's test.confining_stress).
DEPRECATED_KEYS = {"confining_pressure": "confining_stress"}


class ProtocolError(Exception):
    """The protocol cannot run: a bad protocol file, key or argument (exit status 2, before any genesis)."""

    def __init__(self, message, code=2):
        super().__init__(message)
        self.code = code


class TestFailed(Exception):
    """A step of the protocol failed; message says why, code is the exit status."""

    def __init__(self, message, code=1, summary=None):
        super().__init__(message)
        self.code = code
        self.summary = summary


def _to_bool(v):
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)):
        return v != 0
    s = str(v).strip().lower()
    if s in ("true", "yes", "on", "1"):
        return True
    if s in ("false", "no", "off", "0", ""):
        return False
    raise ValueError("not a boolean: %r" % (v,))


def _convert(key, value, typ):
    try:
        if typ is bool:
            return _to_bool(value)
        if typ is int:
            if isinstance(value, str):
                value = float(value)
            if isinstance(value, float) and value != int(value):
                raise ValueError("not an integer")
            return int(value)
        if typ is float:
            return float(value)
        return "" if value is None else str(value).strip()  # ' ': the launch files' empty default
    except (TypeError, ValueError) as e:
        raise ProtocolError("protocol key %s: %r is not a %s (%s)" % (key, value, typ.__name__, e))


def package_path():
    return package_dir()


def load_protocol():
    """The protocol file, then the private parameters of the same names on top."""
    path = rospy.get_param("~protocol", "") or os.path.join(package_path(), "config", "protocol_default.yaml")
    data = {}
    if path:
        try:
            with open(path) as f:
                data = yaml.safe_load(f) or {}
        except (OSError, yaml.YAMLError) as e:
            raise ProtocolError("cannot read protocol %s: %s" % (path, e))
        if not isinstance(data, dict):
            raise ProtocolError("protocol %s: expected a mapping of keys" % path)
    for old, new in DEPRECATED_KEYS.items():
        if old in data:
            rospy.logwarn("load_frame: protocol %s: key '%s' is deprecated, use '%s'", path, old, new)
            v = data.pop(old)
            data.setdefault(new, v)
        if rospy.has_param("~" + old):
            rospy.logwarn("load_frame: parameter ~%s is deprecated, use ~%s", old, new)
            if not rospy.has_param("~" + new):
                data[new] = rospy.get_param("~" + old)
    for k in data:
        if k not in PROTOCOL_KEYS:
            rospy.logwarn("load_frame: protocol %s: unknown key '%s' ignored", path, k)
    p = {}
    for key, (default, typ) in PROTOCOL_KEYS.items():
        v = data.get(key, default)
        v = rospy.get_param("~" + key, v)
        p[key] = _convert(key, v, typ)
    validate(p)
    return path, p


TEST_TYPES = ("biaxial", "ucs", "brazilian", "direct_tension")  # test.type (docs/model.md "Test types")


def validate(p):
    bad = ["%s must be a finite number (got %r)" % (k, p[k]) for k, (_, typ) in PROTOCOL_KEYS.items()
           if typ is float and not math.isfinite(p[k])]
    if p["test_type"] not in TEST_TYPES:
        bad.append("test_type must be one of %s (got '%s')" % (", ".join(TEST_TYPES), p["test_type"]))
    if p["diameter"] < 0:
        bad.append("diameter must be >= 0 (0 = sim config)")
    if p["test_type"] == "brazilian" and p["flaws_layout"]:
        bad.append("flaws_layout: the Brazilian disc takes no flaws")
    if not p["confining_stress"] >= 0 or p["confining_stress"] > 1e9:
        bad.append("confining_stress must be in [0, 1e9] Pa")
    if p["axial_strain_rate"] < 0:
        bad.append("axial_strain_rate must be >= 0 (0 = sim config)")
    if not 0 <= p["stop_peak_fraction"] < 1:
        bad.append("stop_peak_fraction must be in [0, 1) (0 = sim config)")
    if not 0 <= p["max_axial_strain"] < 0.5:
        bad.append("max_axial_strain must be in [0, 0.5) (0 = sim config)")
    if p["days"] < 0:
        bad.append("days must be >= 0")
    if p["corrosion_model"] not in ("", "uniform", "front"):
        bad.append("corrosion_model must be uniform or front ('' = sim config)")
    if p["exposed_faces"] not in ("", "all", "lateral", "top_bottom"):
        bad.append("exposed_faces must be all, lateral or top_bottom ('' = sim config)")
    if p["creep_stress_ratio"] != 0 and not 0.05 <= p["creep_stress_ratio"] <= 0.99:
        bad.append("creep_stress_ratio must be 0 (a strength test) or in [0.05, 0.99]")
    if p["creep_stress_ratio"] > 0 and p["test_type"] not in ("biaxial", "ucs"):
        bad.append("creep_stress_ratio: a creep test holds a compression (test_type biaxial or ucs)")
    for k in ("width", "height", "rmin", "flaw_aperture", "corrosion_stress", "corrosion_axial_stress", "creep_max_days",
              "creep_peak"):
        if p[k] < 0:
            bad.append("%s must be >= 0" % k)
    if not p["generate"] and p["sample_file"] == "":
        rospy.logwarn("load_frame: generate is false and no sample_file: testing the sample already in pcc_sim_node")
    if bad:
        raise ProtocolError("bad protocol: " + "; ".join(bad))


def fmt_days(d):
    return ("%g" % d) if d == d else "nan"


class LoadFrame:
    def __init__(self):
        self.pub = rospy.Publisher("load_frame/status", String, queue_size=10, latch=True)
        self.pub_protocol = rospy.Publisher("load_frame/protocol", String, queue_size=1, latch=True)
        self.pub_protocol_typed = rospy.Publisher("load_frame/protocol_typed", Protocol, queue_size=1, latch=True)
        self.frame_id = str(rospy.get_param("~frame_id", "sample"))
        self.via = {}            # phase -> "action" or "service": how each long phase ran (the result JSON's `via`)
        self.feedback = {}       # phase -> action feedback messages received (`action_feedback`)
        self.active_goal = None  # the action client of the phase in progress (cancelled at shutdown)
        rospy.on_shutdown(self.cancel_active_goal)
        self.phase = None
        self.set_phase("idle")
        self.cv = threading.Condition()
        self.status = None        # latest LabStatus
        self.status_time = 0.0    # wall time it arrived
        self.sub = rospy.Subscriber("lab_status", LabStatus, self.on_status, queue_size=50)
        self.porosity_count = 0
        self.porosity_sub = rospy.Subscriber("porosity", Porosity, self.on_porosity, queue_size=20)
        self.wait_for_nmr = _to_bool(rospy.get_param("~wait_for_nmr", False))
        self.nmr_timeout = float(rospy.get_param("~nmr_timeout", 30.0))
        self.t_start_wall = time.time()
        self.max_test_seconds = float(rospy.get_param("~max_test_seconds", 3600.0))
        self.service_timeout = float(rospy.get_param("~service_timeout", 60.0))
        self.clients = {}  # action clients by phase name (None: the service instead)
        self.test_goal = None  # run_test_action's client while its goal runs
        self.output_dir = str(rospy.get_param("~output_dir", "") or "")
        self.test_name = str(rospy.get_param("~test_name", "") or "")
        self.record = {}          # what goes into <test_name>.json besides the summary

    # ---------------------------------------------------------------- helpers
    def publish_protocol(self, path, protocol):
        """The protocol as JSON on load_frame/protocol (tools, bags, the logger) and typed on
        load_frame/protocol_typed (pcc_lab/Protocol: one field per PROTOCOL_KEYS key)."""
        text = json.dumps({"test_name": self.test_name, "protocol_file": path, "protocol": protocol})
        self.pub_protocol.publish(String(data=text))
        m = Protocol()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = self.frame_id
        m.test_name, m.protocol_file, m.json = self.test_name, path or "", text
        for key in PROTOCOL_KEYS:
            setattr(m, key, protocol[key])
        self.pub_protocol_typed.publish(m)

    def set_phase(self, phase):
        if phase != self.phase:
            self.phase = phase
            self.pub.publish(String(data=phase))
            rospy.loginfo("load_frame: phase %s", phase)

    def on_porosity(self, msg):
        with self.cv:
            if msg.source == "dem":
                self.porosity_count += 1
                self.cv.notify_all()

    def nmr_mark(self):
        with self.cv:
            return self.porosity_count

    def wait_nmr(self, mark, what):
        """Wait for an NMR probe measurement newer than `mark` (only with ~wait_for_nmr)."""
        if not self.wait_for_nmr:
            return
        with self.cv:
            ok = self.cv.wait_for(lambda: self.porosity_count > mark or rospy.is_shutdown(), timeout=self.nmr_timeout)
        if ok and self.porosity_count > mark:
            rospy.loginfo("load_frame: NMR probe measured the sample %s", what)
        else:
            rospy.logwarn("load_frame: no NMR porosity measurement %s within %.0f s; going on", what, self.nmr_timeout)

    def on_status(self, msg):
        with self.cv:
            self.status = msg
            self.status_time = time.monotonic()
            self.cv.notify_all()

    def call(self, name, typ, *req):
        """Call a service; success false or a failed call raises TestFailed."""
        try:
            rs = rospy.ServiceProxy(name, typ)(*req)
        except (rospy.ServiceException, rospy.ROSException) as e:
            raise TestFailed("%s: call failed: %s" % (rospy.resolve_name(name), e))
        if not rs.success:
            raise TestFailed("%s: %s" % (rospy.resolve_name(name), rs.message))
        rospy.loginfo("load_frame: %s: %s", name, rs.message)
        return rs

    def act(self, name, action, goal, service, typ, request):
        """A long phase through the sim node's action `<name>_action` (issue 31: feedback, and cancelling it
        cancels the work: a Ctrl-C of the launch cancels a genesis or corrosion in progress); the service
        `name` when the action is not there (~use_actions false, an older node). Returns the result (or
        response): success false raises TestFailed."""
        client = self.action_client(name, action)
        if client is None:
            self.via[name] = "service"
            return self.call(service, typ, request)
        self.via[name] = "action"
        self.active_goal = client
        try:
            client.send_goal(goal, feedback_cb=self.feedback_counter(name))
            while not client.wait_for_result(rospy.Duration(0.2)):
                if rospy.is_shutdown():  # the launch is ending: cancelled by on_shutdown (cancel_active_goal)
                    raise TestFailed("%s: cancelled (shutdown)" % rospy.resolve_name(name))
        finally:
            self.active_goal = None
        rs = client.get_result()
        if rs is None or not rs.success:
            raise TestFailed("%s: %s" % (rospy.resolve_name(name), rs.message if rs is not None else "no result"))
        rospy.loginfo("load_frame: %s: %s", name, rs.message)
        return rs

    def feedback_counter(self, name):
        """An action feedback callback that counts the phase's feedback messages (the JSON's action_feedback)."""
        self.feedback.setdefault(name, 0)

        def on_feedback(fb):
            self.feedback[name] += 1
        return on_feedback

    def cancel_active_goal(self):
        """rospy.on_shutdown hook: cancel the phase in progress. The hooks run before rospy closes the node's
        topics, so the cancel still reaches the sim node (after is_shutdown() it would be dropped silently)."""
        for client in (self.active_goal, self.test_goal):
            if client is None or client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                continue
            rospy.logwarn("load_frame: shutting down: cancelling the phase in progress")
            client.cancel_goal()
            time.sleep(0.2)  # the cancel message is on its way before the topic closes

    def action_client(self, name, action):
        if not _to_bool(rospy.get_param("~use_actions", True)):
            return None
        if name not in self.clients:
            import actionlib
            c = actionlib.SimpleActionClient(name + "_action", action)
            self.clients[name] = c if c.wait_for_server(rospy.Duration(5.0)) else None
            if self.clients[name] is None:
                rospy.logwarn("load_frame: no action %s_action: using the service %s", name, name)
        return self.clients[name]

    def start_test(self, p, confining, prev_id):
        """set_confinement and start_loading: through run_test_action (its cancel is stop_loading) or the two
        services. Returns when the test has started; a refusal raises TestFailed."""
        client = self.action_client("run_test", RunTestAction)
        self.via["run_test"] = "service" if client is None else "action"
        if client is None:
            self.call("set_confinement", SetConfinement, confining)
            try:
                self.call("start_loading", StartLoading,
                          StartLoadingRequest(strain_rate=p["axial_strain_rate"], stop_peak_fraction=p["stop_peak_fraction"],
                                              max_axial_strain=p["max_axial_strain"]))
            except TestFailed:
                self.try_stop()
                raise
            return
        self.test_goal = client
        client.send_goal(RunTestGoal(confining_stress=confining, strain_rate=p["axial_strain_rate"],
                                     stop_peak_fraction=p["stop_peak_fraction"], max_axial_strain=p["max_axial_strain"]),
                         feedback_cb=self.feedback_counter("run_test"))
        deadline = time.monotonic() + self.service_timeout
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            with self.cv:
                started = self.status is not None and self.status.test_id > prev_id and \
                    self.status.phase in (LabStatus.LOADING, LabStatus.POST_PEAK, LabStatus.DONE)
            if started:
                return
            if client.wait_for_result(rospy.Duration(0.1)):  # ended before it loaded: refused
                rs = client.get_result()
                with self.cv:
                    done = self.status is not None and self.status.test_id > prev_id and self.status.phase == LabStatus.DONE
                if rs is not None and rs.success or done:
                    return
                raise TestFailed("run_test_action: %s" % (rs.message if rs is not None else "no result"))
        raise TestFailed("run_test_action: the test did not start within %.0f s" % self.service_timeout)

    def wait_services(self, names):
        deadline = time.monotonic() + self.service_timeout
        for n in names:
            left = deadline - time.monotonic()
            try:
                rospy.wait_for_service(n, timeout=max(0.1, left))
            except rospy.ROSException:
                raise TestFailed("service %s not available after %.0f s (is pcc_sim_node running in this "
                                 "namespace?)" % (rospy.resolve_name(n), self.service_timeout))
        with self.cv:
            ok = self.cv.wait_for(lambda: self.status is not None or rospy.is_shutdown(),
                                  timeout=max(0.1, deadline - time.monotonic()))
        if not ok or self.status is None:
            raise TestFailed("no %s message from pcc_sim_node" % rospy.resolve_name("lab_status"))

    # ---------------------------------------------------------------- the protocol
    def check_inputs(self, p):
        """The treatment's inputs (solution, days, flaw layout) checked by the core, as `pcc_lab check` does,
        before any service call: a bad one fails in milliseconds with the core's message, not after genesis."""
        try:
            cli = find_cli()
        except RuntimeError as e:
            rospy.logwarn("load_frame: %s: inputs not checked before genesis", e)
            return
        cmd = [cli, "check", "--days", repr(float(p["days"]))]
        sol = p["solution"].strip()
        if sol:
            cmd += ["--solution", sol]
        if sol == "custom":
            for k in ("b1", "b2", "c"):
                cmd += ["--set", "corrosion.custom_%s=%r" % (k, float(p["corrosion_" + k]))]
        if p["flaws_layout"]:
            cmd += ["--flaws", p["flaws_layout"]]
        cmd += self.sim_config_args(p)
        try:
            # its own session: a launch that shuts down (a sim node that refused the same config, SIGINT
            # to the process group) does not kill the check before it names the bad input
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=60,
                               universal_newlines=True, start_new_session=True)
        except (OSError, subprocess.TimeoutExpired) as e:
            rospy.logwarn("load_frame: could not run %s (%s): inputs not checked before genesis", cli, e)
            return
        if r.returncode == 2:
            msg = (r.stderr.strip().splitlines() or ["exit 2"])[-1]
            raise ProtocolError(msg.replace("pcc_lab: error: ", "bad argument: "), code=2)
        if r.returncode != 0:  # not a verdict on the inputs: the sim node checks them again
            rospy.logwarn("load_frame: %s check exited %d (%s): inputs not checked before genesis", cli,
                          r.returncode, r.stderr.strip()[-200:])

    @staticmethod
    def sim_config_args(p):
        """The sim node's ~config and ~overrides (same namespace) and the protocol's geometry and rates, as
        `pcc_lab check` arguments: a config key that does not exist, a config file that is not one, or a
        sample too large for memory fails here with exit 2, not as a sim node that dies (issue 30)."""
        args = []
        cfg = str(rospy.get_param("pcc_sim_node/config", "") or "")
        if cfg and cfg != "default" and os.path.exists(cfg):  # a sim node on another host may name a file only it has
            args += ["--config", cfg]
        ov = rospy.get_param("pcc_sim_node/overrides", "")
        sets = [str(x) for x in ov] if isinstance(ov, (list, tuple)) else \
            str(ov or "").translate(str.maketrans("[],;'\"", "      ")).split()
        for s in sets:  # as the sim node splits them (src/ros/lab_msgs.cpp node_config)
            args += ["--set", s]
        for key, cfg_key in (("width", "sample.width"), ("height", "sample.height"), ("rmin", "sample.rmin"),
                             ("axial_strain_rate", "test.axial_strain_rate"),
                             ("confining_stress", "test.confining_stress")):
            if p[key] > 0:
                args += ["--set", "%s=%r" % (cfg_key, float(p[key]))]
        return args

    def run(self, p):
        t0 = time.monotonic()
        self.check_inputs(p)
        self.wait_services(["generate_sample", "create_flaws", "corrode", "creep_test", "set_test_type", "set_confinement", "start_loading",
                            "stop_loading", "get_summary", "load_sample"])
        delay = float(rospy.get_param("~start_delay", 0.0))
        if delay > 0:
            rospy.sleep(delay)

        # 1. sample
        self.set_phase("preparing")
        mark = self.nmr_mark()
        if p["sample_file"]:
            self.call("load_sample", SampleFile, p["sample_file"])
            self.record["sample"] = {"file": p["sample_file"]}
        elif p["generate"]:
            rq = GenerateSampleRequest(width=p["width"], height=p["height"], rmin=p["rmin"], seed=p["seed"],
                                       material_file=p["material_file"],
                                       shape="disc" if p["test_type"] == "brazilian" else "rectangle",
                                       diameter=p["diameter"])
            t = time.monotonic()
            rs = self.act("generate_sample", GenerateSampleAction,
                          GenerateSampleGoal(width=rq.width, height=rq.height, rmin=rq.rmin, seed=rq.seed,
                                             material_file=rq.material_file, shape=rq.shape, diameter=rq.diameter),
                          "generate_sample", GenerateSample, rq)
            self.record["sample"] = {"particles": rs.particles, "bonds": rs.bonds, "porosity": rs.porosity,
                                     "genesis_seconds": round(time.monotonic() - t, 3)}
        if p["flaws_layout"]:
            rq = CreateFlawsRequest(layout=p["flaws_layout"], aperture=p["flaw_aperture"])
            rs = self.call("create_flaws", CreateFlaws, rq)
            self.record["flaws"] = {"layout": p["flaws_layout"], "removed_particles": rs.removed_particles}
        if p["sample_file"] or p["generate"]:
            self.wait_nmr(mark, "after genesis")

        # 2. corrosion
        sol = p["solution"].strip()
        if sol and sol != "air" and p["days"] > 0:
            self.set_phase("corroding")
            stress = p["corrosion_stress"]
            if p["corrode_under_load"] and stress == 0:
                stress = p["confining_stress"]
            rq = CorrodeRequest(solution=sol, b1=p["corrosion_b1"], b2=p["corrosion_b2"], c=p["corrosion_c"],
                                days=p["days"], increments=p["corrosion_increments"],
                                under_load=p["corrode_under_load"], stress=stress if p["corrode_under_load"] else 0.0,
                                model=p["corrosion_model"], exposed_faces=p["exposed_faces"],
                                axial_stress=p["corrosion_axial_stress"])
            t = time.monotonic()
            mark = self.nmr_mark()
            goal = CorrodeGoal(**{k: getattr(rq, k) for k in rq.__slots__})
            rs = self.act("corrode", CorrodeAction, goal, "corrode", Corrode, rq)
            self.record["corrosion"] = {"bond_damage": rs.bond_damage, "corrosion_cracks": rs.corrosion_cracks,
                                        "corrosion_seconds": round(time.monotonic() - t, 3)}
            if p["corrosion_axial_stress"] > 0:  # corrosion under load
                ttf = rs.time_to_failure_days
                self.record["corrosion"].update({"time_to_failure_days": ttf if ttf == ttf else None,
                                                 "creep_strain": rs.creep_strain})
            rospy.loginfo("load_frame: %s %s d: bond damage D_p = %.4f, %d corrosion cracks", sol,
                          fmt_days(p["days"]), rs.bond_damage, rs.corrosion_cracks)
            self.wait_nmr(mark, "after corrosion")
        elif sol != "air" and p["days"] == 0:
            rospy.loginfo("load_frame: solution %s with days = 0: no corrosion", sol)

        # 3. confinement, then loading at once (the sim holds the confinement until start_loading)
        with self.cv:
            prev_id = self.status.test_id if self.status is not None else 0
        self.set_phase("confining")
        t_test = time.monotonic()
        self.call("set_test_type", SetTestType, p["test_type"])
        # ucs, brazilian and direct_tension are unconfined: the walls release the genesis stress to 0
        confining = p["confining_stress"] if p["test_type"] == "biaxial" else 0.0
        if confining != p["confining_stress"]:
            rospy.loginfo("load_frame: %s is unconfined: confining_stress %g Pa not used", p["test_type"],
                          p["confining_stress"])
        self.record["test_type"] = p["test_type"]
        if self.test_name:  # the lab's data logger names the test's file after it (a pool's labs: issue 31)
            rospy.set_param("data_logger/next_test_name", self.test_name)
        if p["creep_stress_ratio"] > 0:
            return self.run_creep(p, t0, t_test, confining)
        self.start_test(p, confining, prev_id)

        # 4. monitor lab_status until done / error / timeout
        timed_out = self.monitor(prev_id, t_test)

        # 5. summary
        rs = self.call("get_summary", GetSummary)
        try:
            summary = json.loads(rs.json)
        except ValueError as e:
            raise TestFailed("get_summary: JSON does not parse: %s" % e)
        # the pressure this test ran at (the summary's confining_stress_mpa reports the same, from pcc::Lab)
        self.record["applied_confining_stress_mpa"] = confining / 1e6
        self.record["test_seconds"] = round(time.monotonic() - t_test, 3)
        self.record["lab_seconds"] = round(time.monotonic() - t0, 3)
        if timed_out:
            raise TestFailed("test stopped after max_test_seconds = %.0f s (summary of the stopped test kept)"
                             % self.max_test_seconds, code=3, summary=summary)
        return summary

    def run_creep(self, p, t0, t_test, confining):
        """A creep test (creep_test, blocking): the held stress in simulated time; its summary is the creep JSON."""
        self.set_phase("creeping")
        rq = CreepTestRequest(stress_ratio=p["creep_stress_ratio"], solution=p["solution"].strip() or "air",
                              max_days=p["creep_max_days"], peak_deviatoric_stress=p["creep_peak"])
        rs = self.act("creep_test", CreepTestAction, CreepTestGoal(**{k: getattr(rq, k) for k in rq.__slots__}),
                      "creep_test", CreepTest, rq)
        try:
            summary = json.loads(rs.json)
        except ValueError as e:
            raise TestFailed("creep_test: JSON does not parse: %s" % e)
        self.record["test_type"] = "creep"
        self.record["applied_confining_stress_mpa"] = confining / 1e6
        self.record["test_seconds"] = round(time.monotonic() - t_test, 3)
        self.record["lab_seconds"] = round(time.monotonic() - t0, 3)
        return summary

    def try_stop(self):
        if self.test_goal is not None:  # the test runs as run_test_action: its cancel is stop_loading
            try:
                self.test_goal.cancel_goal()
                return
            except Exception:  # noqa: BLE001 (best effort: the service below)
                pass
        try:
            rospy.ServiceProxy("stop_loading", Trigger)()
        except Exception:  # noqa: BLE001 (best effort)
            pass

    def monitor(self, prev_id, t_test):
        failed_reported = False
        peak = 0.0
        last_log = 0.0
        my_id = None
        stop_sent = None
        while not rospy.is_shutdown():
            with self.cv:
                self.cv.wait(timeout=0.5)
                st = self.status
                age = time.monotonic() - self.status_time
            now = time.monotonic()
            if st is not None and st.test_id > prev_id:
                my_id = st.test_id if my_id is None else my_id
            if my_id is not None and st is not None and st.test_id < my_id:
                # a new pcc_sim_node counts tests from 0 again: the one running this test died (and respawned)
                raise TestFailed("pcc_sim_node restarted during the test (lab_status test_id %d, this test %d)"
                                 % (st.test_id, my_id))
            if my_id is not None and st.test_id == my_id:
                ph = st.phase
                if ph in (LabStatus.LOADING, LabStatus.POST_PEAK):
                    peak = max(peak, st.axial_stress)
                if ph == LabStatus.ERROR:
                    raise TestFailed("pcc_sim_node: %s" % st.message)
                if ph in (LabStatus.CONFINING, LabStatus.CONFINED):
                    self.set_phase("confining")
                elif ph == LabStatus.LOADING and not failed_reported:
                    self.set_phase("loading")
                elif not failed_reported and (ph == LabStatus.POST_PEAK or
                                              (ph == LabStatus.DONE and "post_peak" in st.message)):
                    failed_reported = True
                    self.set_phase("failed_sample")
                    rospy.loginfo("load_frame: sample failed: axial stress %.1f MPa fell below 95%% of the "
                                  "peak (%.1f MPa, sampled) at axial strain %.4f", st.axial_stress / 1e6,
                                  peak / 1e6, st.axial_strain)
                if ph == LabStatus.DONE:
                    rospy.loginfo("load_frame: test %d done (%s)", my_id, st.message)
                    return stop_sent is not None
                if now - last_log > 5.0 and ph in RUNNING:
                    last_log = now
                    eta = getattr(st, "eta", -1.0)
                    rospy.loginfo("load_frame: %s %.1f %%, elapsed %.0f s%s, axial strain %.5f, axial %.2f MPa, "
                                  "lateral %.2f MPa", ph, 100.0 * st.progress, getattr(st, "elapsed", 0.0),
                                  (", ETA %.0f s" % eta) if eta >= 0 else "", st.axial_strain,
                                  st.axial_stress / 1e6, st.lateral_stress / 1e6)
            elif st is not None and my_id is None and now - t_test > 10.0:
                raise TestFailed("pcc_sim_node did not start a new test (lab_status test_id still %d, phase %s)"
                                 % (st.test_id, st.phase))
            if age > 30.0:
                # the sim publishes lab_status every ~0.2 s while a test runs
                try:
                    rospy.wait_for_service("get_summary", timeout=2.0)
                except rospy.ROSException:
                    raise TestFailed("pcc_sim_node stopped (no lab_status for %.0f s, services gone)" % age)
            if self.max_test_seconds > 0 and now - t_test > self.max_test_seconds:
                if stop_sent is None:
                    rospy.logwarn("load_frame: max_test_seconds = %.0f s reached: stop_loading",
                                  self.max_test_seconds)
                    self.try_stop()
                    stop_sent = now
                elif now - stop_sent > 30.0:
                    raise TestFailed("test did not end within 30 s after stop_loading (max_test_seconds)", code=3)
        raise TestFailed("shut down before the test ended")

    # ---------------------------------------------------------------- results
    def default_test_name(self, p):
        seed = p["seed"] if p["seed"] >= 0 else rospy.get_param("pcc_sim_node/seed", 1)
        return "%s_%sd_seed%s" % (p["solution"] or "air", fmt_days(p["days"]), seed)

    def write_json(self, data, in_place=False):
        """<test_name>.json, atomically (tmp, then rename). in_place: if that fails (a full disk), overwrite the
        existing file in place when the new text is not longer (the first write reserves room for it)."""
        if not self.output_dir:
            return None
        os.makedirs(self.output_dir, exist_ok=True)
        path = os.path.join(self.output_dir, self.test_name + ".json")
        tmp = path + ".tmp"
        text = json.dumps(data, indent=1, allow_nan=True) + "\n"
        try:
            with open(tmp, "w") as f:
                f.write(text)
            os.replace(tmp, path)
        except OSError:
            try:
                os.remove(tmp)
            except OSError:
                pass
            if not in_place or not os.path.exists(path) or len(text.encode()) > os.path.getsize(path):
                raise
            with open(path, "r+") as f:  # no new block is needed: the file shrinks or keeps its size
                f.write(text)
                f.truncate()
        rospy.loginfo("load_frame: wrote %s", path)
        return path

    def wait_h5(self, path, timeout):
        """Wait until `path` exists, its size is stable and (if h5py is there) it opens for reading."""
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline and not rospy.is_shutdown():
            try:
                st = os.stat(path)
            except OSError:
                st = None
            if st is not None:
                cur = (st.st_size, st.st_mtime_ns)
                if cur == last and st.st_size > 0 and self.h5_readable(path):
                    return True
                last = cur
            time.sleep(0.5)
        return False

    @staticmethod
    def h5_readable(path):
        try:
            import h5py
        except ImportError:
            return True
        try:
            with h5py.File(path, "r") as f:
                # data_logger_node sets closed_reason when it closes the file
                reason = f.attrs.get("closed_reason", None)
                if isinstance(reason, bytes):
                    reason = reason.decode("utf-8", "replace")
                return reason is None or reason != ""
        except (OSError, ValueError):
            return False

    @staticmethod
    def logger_state(path):
        """The data logger's verdict on its file: (complete, closed_reason); (None, reason) without one."""
        try:
            import h5py
        except ImportError:
            return None, "h5py missing"
        try:
            with h5py.File(path, "r") as f:
                reason = f.attrs.get("closed_reason", "")
                if isinstance(reason, bytes):
                    reason = reason.decode("utf-8", "replace")
                return bool(int(f.attrs.get("complete", 0))), str(reason)
        except (OSError, ValueError) as e:
            return False, "unreadable: %s" % e

    def after_test(self):
        """Wait for the logger's file and plot it. Returns the logger's state for the JSON ({} when the
        logger is not waited for): logger_complete, logger_closed_reason."""
        if not self.output_dir:
            return {}
        h5 = os.path.join(self.output_dir, self.test_name + ".h5")
        want_plot = _to_bool(rospy.get_param("~plot", True))
        wait = _to_bool(rospy.get_param("~wait_for_logger", False))
        timeout = float(rospy.get_param("~logger_timeout", 10.0))
        state = {}
        if wait:
            rospy.loginfo("load_frame: waiting up to %.0f s for the data logger's %s", timeout, h5)
            if not self.wait_h5(h5, timeout):
                rospy.logwarn("load_frame: %s not complete after %.0f s", h5, timeout)
                return {"logger_complete": False, "logger_closed_reason": "no closed file after %.0f s" % timeout}
            complete, reason = self.logger_state(h5)
            state = {"logger_complete": complete, "logger_closed_reason": reason}
            if not complete:  # e.g. write_error on a full disk (issue 30): the JSON must say so
                rospy.logwarn("load_frame: the data logger's %s is not complete (closed_reason %s)", h5, reason)
        elif not os.path.exists(h5):
            if want_plot:
                rospy.loginfo("load_frame: no %s (data logger off?): no plot", h5)
            return state
        if os.path.getmtime(h5) < self.t_start_wall:
            rospy.logwarn("load_frame: %s is older than this test: not plotted", h5)
            return state
        if not want_plot:
            return state
        script = rospy.get_param("~plot_script", "") or os.path.join(package_path(), "scripts", "plot_result.py")
        png = os.path.join(self.output_dir, self.test_name + ".png")
        cmd = ["/usr/bin/python3", script, h5, "-o", png]
        rospy.loginfo("load_frame: %s", " ".join(cmd))
        try:
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=180,
                               universal_newlines=True)
            out = r.stdout.strip()
            if r.returncode == 0:
                rospy.loginfo("load_frame: plot %s%s", png, ("\n" + out) if out else "")
            else:
                rospy.logwarn("load_frame: plot_result.py exit %d:\n%s", r.returncode, out)
        except (OSError, subprocess.TimeoutExpired) as e:
            rospy.logwarn("load_frame: plot failed: %s", e)
        return state


def end_launch_quietly():
    """End the launch the way Ctrl-C does, when this node was started by a local roslaunch and is its
    required node (~end_launch, triaxial_test.launch): a required node that exits makes roslaunch print
    "REQUIRED process [load_frame-N] has died!" in red even on a normal finish (issue 31). False when the
    parent is not a roslaunch (scripts/run_test, a remote child): the node then just exits."""
    if not _to_bool(rospy.get_param("~end_launch", False)):
        return False
    try:
        with open("/proc/%d/cmdline" % os.getppid(), "rb") as f:
            argv = f.read().split(b"\0")
    except OSError:
        return False
    if not any(os.path.basename(a.decode(errors="replace")) == "roslaunch" for a in argv[:2]) or b"--child" in argv:
        return False
    os.kill(os.getppid(), signal.SIGINT)
    return True


def main():
    rospy.init_node("load_frame")
    shutdown_on_done = _to_bool(rospy.get_param("~shutdown_on_done", True))
    keep_alive = _to_bool(rospy.get_param("~keep_alive", False))
    lf = LoadFrame()
    code = 0
    protocol_path, protocol = None, None
    summary = None
    message = ""
    try:
        protocol_path, protocol = load_protocol()
        if not lf.test_name:
            lf.test_name = lf.default_test_name(protocol)
        try:  # a plain file name: never a path out of output_dir (../x, /abs/path)
            check_file_name(lf.test_name, "test_name")
        except ValueError as e:
            bad_name = lf.test_name
            lf.test_name = ""  # write nothing under a name that is not one
            raise ProtocolError("%s (got %r)" % (e, bad_name))
        rospy.loginfo("load_frame: protocol %s: %s %s, %s %s d, confining %g Pa (all keys: load_frame/protocol)",
                      protocol_path, protocol["test_type"], protocol["flaws_layout"] or "intact", protocol["solution"],
                      fmt_days(protocol["days"]), protocol["confining_stress"])
        lf.publish_protocol(protocol_path, protocol)
        summary = lf.run(protocol)
        message = "done"
    except ProtocolError as e:
        code, message = e.code, str(e)
    except TestFailed as e:
        code, message, summary = e.code, str(e), e.summary
    except rospy.ROSInterruptException:
        code, message = 1, "interrupted"

    if lf.test_name == "":
        lf.test_name = "test"
    result = dict(summary or {})
    result["test_name"] = lf.test_name
    result["via"] = dict(lf.via)
    result["action_feedback"] = dict(lf.feedback)
    result["result"] = "done" if code == 0 else ("timeout" if code == 3 else "error")
    result["message"] = message
    result["protocol_file"] = protocol_path
    result["protocol"] = protocol
    result.update(lf.record)
    waits = code == 0 and _to_bool(rospy.get_param("~wait_for_logger", False)) and bool(lf.output_dir)
    if waits:  # filled in once the logger has closed its file; the room is reserved now (a disk may fill)
        result["logger_complete"] = None
        result["logger_closed_reason"] = "pending"
        result["_reserved"] = " " * 1024
    try:
        lf.write_json(result)
    except OSError as e:
        rospy.logerr("load_frame: cannot write the result JSON: %s", e)

    if code == 0:
        rospy.logdebug("load_frame: summary %s", json.dumps(summary))  # the whole JSON is in <test_name>.json
        def num(key):
            v = summary.get(key)
            return float(v) if isinstance(v, (int, float)) else float("nan")
        rospy.loginfo("load_frame: %s: peak axial %.1f MPa, E %.2f GPa, nu %.3f, D_p %.3f, cracks %s tensile / %s "
                      "shear (stop: %s)", lf.test_name, num("peak_axial_stress_mpa"), num("youngs_modulus_gpa"),
                      num("poisson_ratio"), num("bond_damage"), summary.get("tensile_cracks"),
                      summary.get("shear_cracks"), summary.get("stop_reason"))
        lf.set_phase("done")
        state = lf.after_test()
        result.pop("_reserved", None)
        if state:  # the logger's verdict goes into the result (issue 30: a lost log said `done`)
            result.update(state)
            if not state.get("logger_complete", True):
                result["result"] = "done_with_warnings"
                result["message"] = "done; the data logger's file is not complete (%s)" % state.get("logger_closed_reason")
            try:
                lf.write_json(result, in_place=True)
            except OSError as e:
                rospy.logerr("load_frame: cannot write the result JSON: %s", e)
        if shutdown_on_done:
            if end_launch_quietly():
                rospy.spin()  # roslaunch shuts the launch down and stops this node with it
                return 0
            rospy.signal_shutdown("test done")
            return 0
        rospy.spin()
        return 0

    rospy.logerr("load_frame: %s", message)
    lf.set_phase("error")
    if keep_alive:
        rospy.spin()
        return 0
    rospy.signal_shutdown("error: " + message)
    return code


if __name__ == "__main__":
    sys.exit(main())
