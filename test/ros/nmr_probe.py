#!/usr/bin/python3
"""rostest nmr_probe: nmr_probe_node measures (measure_porosity) and publishes pcc_lab/Porosity on
`porosity` when a sample becomes ready (the uncorroded reference: damage 0) and after a pH3 60 d
corrosion (damage > 0, the corrosion's bond damage D_p, porosity above the reference)."""
import math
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

from pcc_lab.msg import Porosity, PorosityFit  # noqa: E402
from pcc_lab.srv import Corrode, CorrodeRequest, GenerateSample, GenerateSampleRequest  # noqa: E402


class NmrProbe(unittest.TestCase):
    def setUp(self):
        self.cv = threading.Condition()
        self.msgs = []

    def on_porosity(self, m):
        with self.cv:
            self.msgs.append(m)
            self.cv.notify_all()

    def wait_msg(self, n, timeout, what):
        with self.cv:
            ok = self.cv.wait_for(lambda: len(self.msgs) >= n, timeout=timeout)
            self.assertTrue(ok, "no porosity message %s within %.0f s (got %d)" % (what, timeout, len(self.msgs)))
            return self.msgs[n - 1]

    def test_probe_publishes(self):
        t0 = time.monotonic()
        sub = rospy.Subscriber("porosity", Porosity, self.on_porosity, queue_size=100)
        rospy.wait_for_service("generate_sample", timeout=30.0)
        H.wait_subscribed("/nmr_probe", ["lab_status"])
        H.wait_connected(sub)
        time.sleep(0.5)

        gen = H.call("generate_sample", GenerateSample, GenerateSampleRequest(seed=H.SEED))
        self.assertTrue(gen.success, gen.message)
        ref = self.wait_msg(1, 30.0, "after sample_ready")
        self.assertEqual(ref.source, "dem")
        self.assertEqual(ref.solution, "air")
        self.assertEqual(ref.days, 0.0)
        self.assertTrue(0.0 < ref.porosity < 1.0, ref.porosity)
        self.assertEqual(ref.porosity, ref.reference_porosity)
        self.assertEqual(ref.damage, 0.0)
        self.assertGreater(len(ref.t2_amplitude), 0)

        cor = H.call("corrode", Corrode, CorrodeRequest(solution="pH3", days=60.0, increments=2))
        self.assertTrue(cor.success, cor.message)
        self.assertGreater(cor.bond_damage, 0.0)
        after = self.wait_msg(2, 30.0, "after corrosion")
        self.assertEqual(after.source, "dem")
        self.assertEqual(after.solution, "pH3")
        self.assertEqual(after.days, 60.0)
        self.assertEqual(after.bond_damage, cor.bond_damage)
        self.assertEqual(after.reference_porosity, ref.porosity)
        self.assertGreater(after.porosity, ref.porosity)
        self.assertGreater(after.damage, 0.0)
        n0, n = after.reference_porosity, after.porosity
        self.assertAlmostEqual(after.damage, (n - n0) / (1 - n0), delta=1e-12)   # Eq. 1
        self.assertTrue(math.isfinite(after.damage))
        time.sleep(0.5)
        with self.cv:
            self.assertEqual(len(self.msgs), 2, "extra porosity messages: %s" % [(m.solution, m.days) for m in self.msgs])
        # the Eq. 2 fit, typed beside the JSON (issue 31): the Table 2 replay gives every solution its series
        fits = []
        fsub = rospy.Subscriber("porosity_fit_typed", PorosityFit, fits.append, queue_size=100)
        H.wait_connected(fsub)
        rs = rospy.ServiceProxy("/nmr_probe/replay", H.Trigger)()
        self.assertTrue(rs.success, rs.message)
        t1 = time.monotonic()
        while time.monotonic() - t1 < 20 and not any(f.source == "lab_table2" and f.solution == "pH3" and f.n >= 4 for f in fits):
            time.sleep(0.2)
        last = [f for f in fits if f.source == "lab_table2" and f.solution == "pH3"]
        self.assertTrue(last, "no typed porosity_fit for the replayed pH3 series: %s" % [(f.source, f.solution) for f in fits])
        f = last[-1]
        self.assertEqual(len(f.t), f.n)
        self.assertEqual(len(f.D), f.n)
        self.assertAlmostEqual(f.a1 * 60 ** 2 + f.a2 * 60 + f.c, f.fitted[list(f.t).index(60.0)], delta=1e-9)
        rospy.loginfo("nmr_probe: n0 %.5f -> n %.5f after pH3 60 d (D %.5f, D_p %.4f), %.1f s", n0, n, after.damage,
                      after.bond_damage, time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_nmr_probe")
    rostest.rosrun("pcc_lab", "nmr_probe", NmrProbe)
