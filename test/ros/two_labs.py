#!/usr/bin/python3
"""rostest two_labs: lab.launch ns:=lab_a and ns:=lab_b under one master. Each lab has its own services and
topics (/lab_a/generate_sample, /lab_b/lab_status, ...); nothing remains in the root namespace. A test run
in lab_a leaves lab_b's phase, stress_strain and cracks untouched, and each summary is its own lab's
(seed 1 in lab_a, seed 2 in lab_b, from each node's ~seed)."""
import json
import os
import sys
import threading
import time
import unittest

import rospy
import rostest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import CrackEventArray, LabStatus, StressStrain  # noqa: E402
from pcc_lab.srv import (GenerateSample, GenerateSampleRequest, GetSummary, SetConfinement,  # noqa: E402
                         StartLoading, StartLoadingRequest)


class Lab(object):
    """One namespaced lab as a client sees it."""

    def __init__(self, ns):
        self.ns = ns
        self.lock = threading.Lock()
        self.status, self.ss, self.cracks = [], [], []
        self.subs = [rospy.Subscriber("/%s/lab_status" % ns, LabStatus, self.keep(self.status), queue_size=1000),
                     rospy.Subscriber("/%s/stress_strain" % ns, StressStrain, self.keep(self.ss), queue_size=10000),
                     rospy.Subscriber("/%s/cracks" % ns, CrackEventArray, self.keep(self.cracks), queue_size=10000)]

    def keep(self, lst):
        def cb(m):
            with self.lock:
                lst.append(m)
        return cb

    def call(self, name, typ, *args):
        return H.call("/%s/%s" % (self.ns, name), typ, *args)

    def phase(self):
        with self.lock:
            return self.status[-1].phase if self.status else None

    def wait_phase(self, phase, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.phase() == phase:
                return
            time.sleep(0.05)
        raise AssertionError("%s: no phase %s within %.0f s (last %s)" % (self.ns, phase, timeout, self.phase()))


class TwoLabs(unittest.TestCase):
    def test_side_by_side(self):
        t0 = time.monotonic()
        a, b = Lab("lab_a"), Lab("lab_b")
        for lab in (a, b):
            rospy.wait_for_service("/%s/generate_sample" % lab.ns, timeout=30.0)
            for s in lab.subs:
                H.wait_connected(s)
        _, _, services = H.master_state()
        root = sorted(s for s in services if s.count("/") == 1 and not s.endswith(("get_loggers", "set_logger_level")))
        self.assertEqual(root, [], "services left in the root namespace: %s" % root)

        ga = a.call("generate_sample", GenerateSample, GenerateSampleRequest())
        gb = b.call("generate_sample", GenerateSample, GenerateSampleRequest())
        self.assertTrue(ga.success and gb.success, (ga.message, gb.message))
        self.assertNotEqual(ga.porosity, gb.porosity, "lab_a (seed 1) and lab_b (seed 2) made the same sample")
        a.wait_phase(LabStatus.SAMPLE_READY, 10.0)
        b.wait_phase(LabStatus.SAMPLE_READY, 10.0)
        with b.lock:
            del b.ss[:], b.cracks[:]
            nb_status = len(b.status)

        # a test in lab_a only
        self.assertTrue(a.call("set_confinement", SetConfinement, 10e6).success)
        self.assertTrue(a.call("start_loading", StartLoading, StartLoadingRequest()).success)
        a.wait_phase(LabStatus.DONE, 120.0)
        time.sleep(0.5)
        with a.lock, b.lock:
            self.assertGreater(len(a.ss), 10, "lab_a published no stress_strain")
            self.assertGreater(sum(len(m.events) for m in a.cracks), 0, "lab_a published no cracks")
            self.assertEqual(b.ss, [], "lab_b received stress_strain during lab_a's test")
            self.assertEqual(b.cracks, [], "lab_b received cracks during lab_a's test")
            self.assertEqual(set(m.phase for m in b.status[nb_status:]) - {LabStatus.SAMPLE_READY}, set(),
                             "lab_b's phase moved during lab_a's test")
        self.assertFalse(b.call("get_summary", GetSummary).success, "lab_b has a summary before its test")

        # then lab_b's own test
        self.assertTrue(b.call("set_confinement", SetConfinement, 10e6).success)
        self.assertTrue(b.call("start_loading", StartLoading, StartLoadingRequest()).success)
        b.wait_phase(LabStatus.DONE, 120.0)
        sa = json.loads(a.call("get_summary", GetSummary).json)
        sb = json.loads(b.call("get_summary", GetSummary).json)
        self.assertEqual((sa["seed"], sb["seed"]), (1, 2))
        self.assertNotEqual(sa["peak_axial_stress_mpa"], sb["peak_axial_stress_mpa"])
        rospy.loginfo("two_labs: lab_a peak %.2f MPa (seed 1), lab_b peak %.2f MPa (seed 2), %.1f s",
                      sa["peak_axial_stress_mpa"], sb["peak_axial_stress_mpa"], time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_two_labs")
    rostest.rosrun("pcc_lab", "two_labs", TwoLabs)
