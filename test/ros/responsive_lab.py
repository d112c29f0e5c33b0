#!/usr/bin/python3
"""rostest responsive_lab: a long generate_sample (a 0.12 x 0.24 m sample, ~45 000 disks, tens of seconds)
runs on pcc_sim_node's worker; meanwhile get_summary, stop_loading and reset answer within a second, the
lab_status topic keeps coming, and reset cancels the genesis (the long call then answers success false,
"cancelled"). A sample far too large (rmin 2e-6 m, ~30 M disks, ~36 GB) is refused at once with its estimated size. Afterwards a
small sample is generated as usual."""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import LabStatus
from pcc_lab.srv import GenerateSample, GenerateSampleRequest, GetSummary  # noqa: E402


class ResponsiveLab(unittest.TestCase):
    def timed(self, name, typ, req=None):
        t = time.monotonic()
        proxy = rospy.ServiceProxy(name, typ)
        print("call %s" % name, flush=True)
        rs = proxy(req) if req is not None else proxy()
        print("  %s answered after %.2f s: %s %s" % (name, time.monotonic() - t, rs.success, rs.message), flush=True)
        return rs, time.monotonic() - t

    def test_responsive_while_busy(self):
        rospy.wait_for_service("generate_sample", timeout=30.0)
        status = H.StatusWatch()
        status.wait(lambda m: True, 10.0, "the first lab_status")
        # an oversized request: refused at once, naming the estimate
        rs, dt = self.timed("generate_sample", GenerateSample, GenerateSampleRequest(rmin=2.0e-6, seed=-1))
        self.assertFalse(rs.success)
        self.assertIn("max_memory", rs.message)
        self.assertLess(dt, 2.0, "the oversized request took %.1f s to refuse" % dt)
        # a long genesis in the background
        long_rs = {}

        def long_call():
            long_rs["rs"], long_rs["dt"] = self.timed("generate_sample", GenerateSample,
                                                      GenerateSampleRequest(width=0.12, height=0.24, seed=-1))
        th = threading.Thread(target=long_call)
        th.start()
        status.wait(lambda m: "genesis" in m.message, 20.0, "genesis under way on lab_status")
        # the core's phase on the topic: genesis, not idle (one vocabulary, pcc::phase_name)
        status.wait(lambda m: m.phase == LabStatus.GENESIS, 5.0, "phase genesis on lab_status while genesis runs")
        n0 = status.count
        for name, typ in (("get_summary", GetSummary), ("stop_loading", H.Trigger)):
            rs, dt = self.timed(name, typ)
            self.assertLess(dt, 1.0, "%s took %.2f s while genesis ran" % (name, dt))
        time.sleep(3.0)
        self.assertGreater(status.count, n0, "lab_status stopped while genesis ran")
        # stop_loading during genesis cancels it; reset answers too
        rs, dt = self.timed("reset", H.Trigger)
        self.assertLess(dt, 10.0, "reset took %.2f s (it waits for the genesis to stop at its next progress point)" % dt)
        self.assertTrue(rs.success, rs.message)
        th.join(30.0)
        self.assertFalse(th.is_alive(), "the cancelled generate_sample never answered")
        self.assertFalse(long_rs["rs"].success)
        self.assertIn("cancelled", long_rs["rs"].message)
        # the lab works afterwards
        rs = H.call("generate_sample", GenerateSample, GenerateSampleRequest(seed=-1))
        self.assertTrue(rs.success, rs.message)
        self.assertGreater(rs.particles, 500)


if __name__ == "__main__":
    rospy.init_node("test_responsive_lab")
    rostest.rosrun("pcc_lab", "responsive_lab", ResponsiveLab)
