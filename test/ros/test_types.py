#!/usr/bin/python3
"""rostest test_types: each test type of the rock lab (ucs, brazilian on a 30 mm disc, direct_tension) run
through load_frame_node (test_type, diameter) writes a summary equal, key for key, to the CLI's `pcc_lab ucs`,
`pcc_lab brazilian`, `pcc_lab tension` for the same config and seed; lab_status and test_summary carry the test
type; the stress_strain messages carry the type's own stress (their maximum is the summary's peak); and
set_test_type refuses an unknown type and a type the specimen does not suit (success: false). The load frame's
protocol comes typed on load_frame/protocol_typed (pcc_lab/Protocol), one field per key of the JSON on
load_frame/protocol, with the same values, and frame_id `sample`; the load frame runs its long phases as
actions with feedback, and its Ctrl-C cancels the test in the sim node (issue 31)."""
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import CrackCounts, LabStatus, Protocol, StressStrain, TestSummary  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from pcc_lab.srv import GenerateSample, GenerateSampleRequest, SetTestType  # noqa: E402

SAME_KEYS = ["particles", "bonds", "steps", "seed", "peak_axial_stress_mpa", "youngs_modulus_gpa", "poisson_ratio",
             "crack_initiation_stress_mpa", "tensile_cracks", "shear_cracks", "confining_stress_mpa",
             "axial_strain_at_peak", "intact_bonds", "loading_steps", "confining_steps", "timestep_s", "stop_reason",
             "test_type", "ucs_mpa", "tensile_strength_mpa", "version"]
# (test_type, CLI command, extra CLI args, extra load-frame params)
CASES = [("ucs", "ucs", [], {}),
         ("brazilian", "brazilian", ["--set", "sample.diameter=0.03"], {"diameter": 0.03}),
         ("direct_tension", "tension", [], {})]


class TestTypes(unittest.TestCase):
    def setUp(self):
        self.dir = H.tmpdir("test_types")
        self.lock = threading.Lock()
        self.samples, self.status, self.typed = [], [], []

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def on_ss(self, m):
        with self.lock:
            self.samples.append(m)

    def on_status(self, m):
        with self.lock:
            self.status.append(m)

    def cli(self, command, extra):
        cmd = [H.find_cli(), command, "--quiet", "--seed", str(H.SEED), "--threads", "1"] + extra
        for s in H.SMALL_OVERRIDES.split():
            cmd += ["--set", s]
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, timeout=120)
        self.assertEqual(r.returncode, 0, "%s: %s" % (" ".join(cmd), r.stderr[-2000:]))
        return json.loads([ln for ln in r.stdout.splitlines() if ln.strip()][-1])

    def run_lab(self, test_type, params):
        with self.lock:
            self.samples, self.status = [], []
        name = "lab_" + test_type
        p = {"output_dir": self.dir, "test_name": name, "seed": H.SEED, "solution": "air", "test_type": test_type,
             "plot": False, "shutdown_on_done": True, "wait_for_logger": False, "wait_for_nmr": False,
             "max_test_seconds": 100}
        p.update(params)
        lf = H.rosrun("load_frame_node.py", "load_frame_" + test_type, p, os.path.join(self.dir, name + ".log"))
        rc = lf.wait(150.0)
        out = lf.output()
        lf.stop()
        self.assertEqual(rc, 0, "load_frame (%s) exit %s:\n%s" % (test_type, rc, out[-4000:]))
        with open(os.path.join(self.dir, name + ".json")) as f:
            return json.load(f)

    def test_each_type_equals_the_cli(self):
        sub = rospy.Subscriber("stress_strain", StressStrain, self.on_ss, queue_size=100000)
        st_sub = rospy.Subscriber("lab_status", LabStatus, self.on_status, queue_size=1000)
        ts_sub = rospy.Subscriber("test_summary", TestSummary, self.typed.append, queue_size=10)
        self.counts, self.protocols, self.protocol_json = [], [], []
        cc_sub = rospy.Subscriber("crack_counts", CrackCounts, self.counts.append, queue_size=1000)
        pr_sub = rospy.Subscriber("load_frame/protocol_typed", Protocol, self.protocols.append, queue_size=10)
        pj_sub = rospy.Subscriber("load_frame/protocol", String, self.protocol_json.append, queue_size=10)
        rospy.wait_for_service("set_test_type", timeout=30.0)
        H.wait_connected(sub)
        for test_type, command, cli_extra, lf_params in CASES:
            lab = self.run_lab(test_type, lf_params)
            ref = self.cli(command, cli_extra)
            self.assertEqual(lab["result"], "done", lab.get("message"))
            bad = [(k, lab.get(k), ref.get(k)) for k in SAME_KEYS if k in ref and lab.get(k) != ref.get(k)]
            self.assertEqual(bad, [], "%s: keys differing lab vs CLI (key, lab, cli): %s" % (test_type, bad))
            self.assertEqual(lab["test_type"], test_type)
            time.sleep(0.5)  # the last messages are in flight
            with self.lock:
                ss, status = list(self.samples), list(self.status)
            self.assertGreater(len(ss), 5, test_type)
            self.assertEqual(max(m.axial_stress for m in ss) / 1e6, lab["peak_axial_stress_mpa"], test_type)
            self.assertIn(test_type, [s.test_type for s in status], "%s: lab_status never carried the type" % test_type)
            deadline = time.monotonic() + 5.0
            while (not self.typed or self.typed[-1].test_type != test_type) and time.monotonic() < deadline:
                time.sleep(0.1)
            t = self.typed[-1]
            self.assertEqual(t.test_type, test_type)
            if "tensile_strength_mpa" in lab:
                self.assertEqual(t.tensile_strength, lab["tensile_strength_mpa"] * 1e6)
            if "ucs_mpa" in lab:
                self.assertEqual(t.ucs, lab["ucs_mpa"] * 1e6)
            # crack_counts counts the loading's cracks, as the summary (issue 30: it included the confinement's)
            c = self.counts[-1]
            self.assertEqual((c.tensile, c.shear), (lab["tensile_cracks"], lab["shear_cracks"]), test_type)
            self.check_protocol("lab_" + test_type, test_type)
            # the load frame ran the long phases as actions, with feedback (issue 31)
            self.assertEqual(lab["via"].get("generate_sample"), "action", lab["via"])
            self.assertEqual(lab["via"].get("run_test"), "action", lab["via"])
            self.assertGreater(lab["action_feedback"].get("run_test", 0), 0, lab["action_feedback"])
            log = open(os.path.join(self.dir, "lab_" + test_type + ".log")).read()
            self.assertNotIn('"protocol": {', log, "the whole protocol JSON went to the log")
        for s in (sub, st_sub, ts_sub, cc_sub, pr_sub, pj_sub):
            s.unregister()

    def check_protocol(self, name, test_type):
        deadline = time.monotonic() + 5.0
        typed = texts = []
        while time.monotonic() < deadline:
            typed = [m for m in self.protocols if m.test_name == name]
            texts = [m.data for m in self.protocol_json if json.loads(m.data)["test_name"] == name]
            if typed and texts:
                break
            time.sleep(0.1)
        self.assertTrue(typed and texts, "%s: no load_frame/protocol_typed or load_frame/protocol" % name)
        m, text = typed[-1], texts[-1]
        self.assertEqual(m.header.frame_id, "sample")
        self.assertEqual(m.json, text)
        protocol = json.loads(text)["protocol"]
        fields = set(Protocol.__slots__) - {"header", "test_name", "protocol_file", "json"}
        self.assertEqual(fields, set(protocol), "Protocol.msg fields and the protocol keys differ")
        bad = [(k, getattr(m, k), v) for k, v in protocol.items() if getattr(m, k) != v]
        self.assertEqual(bad, [], "typed fields differing from the JSON (key, typed, json)")
        self.assertEqual(m.test_type, test_type)

    def test_ctrl_c_of_the_load_frame_cancels_the_test(self):
        # SIGINT of the load frame mid-loading cancels run_test_action (rospy.on_shutdown, before the topics
        # close): the sim node stops the test (operator_stop) instead of loading on alone
        status, summaries = [], []
        st_sub = rospy.Subscriber("lab_status", LabStatus, status.append, queue_size=1000)
        ts_sub = rospy.Subscriber("test_summary", TestSummary, summaries.append, queue_size=10)
        p = {"output_dir": self.dir, "test_name": "lab_cancel", "seed": H.SEED, "solution": "air", "test_type": "ucs",
             "plot": False, "shutdown_on_done": True, "wait_for_logger": False, "wait_for_nmr": False,
             "max_test_seconds": 100, "axial_strain_rate": 0.05}
        lf = H.rosrun("load_frame_node.py", "load_frame_cancel", p, os.path.join(self.dir, "lab_cancel.log"))
        try:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not any(m.phase == LabStatus.LOADING for m in status):
                time.sleep(0.1)
            self.assertTrue(any(m.phase == LabStatus.LOADING for m in status), "the test never loaded")
            n = len(summaries)
            lf.signal(signal.SIGINT)
            deadline = time.monotonic() + 15
            while time.monotonic() < deadline and len(summaries) == n:
                time.sleep(0.1)
            self.assertGreater(len(summaries), n, "no test summary after the load frame's Ctrl-C: the test loads on")
            self.assertEqual(summaries[-1].stop_reason, "operator_stop")
            self.assertNotEqual(status[-1].phase, LabStatus.LOADING)
        finally:
            lf.stop()
            st_sub.unregister()
            ts_sub.unregister()

    def test_set_test_type_refuses_what_does_not_fit(self):
        rospy.wait_for_service("set_test_type", timeout=30.0)
        gen = rospy.ServiceProxy("generate_sample", GenerateSample)
        stt = rospy.ServiceProxy("set_test_type", SetTestType)
        rs = gen(GenerateSampleRequest(seed=2, shape="rectangle"))
        self.assertTrue(rs.success, rs.message)
        r = stt("shear_box")
        self.assertFalse(r.success)
        self.assertIn("test.type", r.message)
        r = stt("brazilian")
        self.assertFalse(r.success)
        self.assertIn("disc", r.message)
        self.assertTrue(stt("ucs").success)
        rs = gen(GenerateSampleRequest(seed=2, shape="ellipse"))
        self.assertFalse(rs.success)
        self.assertIn("sample.shape", rs.message)
        rs = gen(GenerateSampleRequest(seed=2, shape="disc", diameter=0.03))
        self.assertTrue(rs.success, rs.message)
        r = stt("ucs")
        self.assertFalse(r.success)
        self.assertIn("rectangular", r.message)
        self.assertTrue(stt("brazilian").success)


if __name__ == "__main__":
    rospy.init_node("test_test_types")
    rostest.rosrun("pcc_lab", "test_types", TestTypes)
