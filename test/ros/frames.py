#!/usr/bin/python3
"""rostest frames (issue 31): during a small test every stamped message of pcc_sim_node (stress_strain,
cracks and their events, crack_counts, lab_status, markers) has frame_id `sample`; /tf_static holds the
transform map -> sample; under ~use_sim_clock /clock runs in simulated time (non-decreasing, far below the
wall clock's seconds since 1970) and the stress-strain stamps are that time."""
import os
import sys
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import CrackCounts, CrackEventArray, LabStatus, StressStrain  # noqa: E402


class Frames(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.frames = {}   # topic -> set of frame_ids seen
        self.clock = []
        self.stamps = []
        self.tf = []

        def seen(topic):
            def cb(m):
                with self.lock:
                    ids = self.frames.setdefault(topic, set())
                    if hasattr(m, "header"):
                        ids.add(m.header.frame_id)
                    for e in getattr(m, "events", []):
                        ids.add(e.header.frame_id)
                    for k in getattr(m, "markers", []):
                        ids.add(k.header.frame_id)
                    if topic == "stress_strain":
                        self.stamps.append(m.header.stamp.to_sec())
            return cb
        self.subs = [rospy.Subscriber(t, c, seen(t), queue_size=1000) for t, c in (
            ("stress_strain", StressStrain), ("cracks", CrackEventArray), ("crack_counts", CrackCounts),
            ("lab_status", LabStatus), ("markers", MarkerArray))]
        self.subs.append(rospy.Subscriber("/clock", Clock, lambda m: self.clock.append(m.clock.to_sec()), queue_size=1000))
        self.subs.append(rospy.Subscriber("/tf_static", TFMessage, lambda m: self.tf.extend(m.transforms)))
        self.status = H.StatusWatch()

    def test_frames(self):
        rospy.wait_for_service("generate_sample", timeout=30.0)
        H.run_small_test(self.status)
        rospy.sleep(1.0)
        with self.lock:
            for topic in ("stress_strain", "cracks", "crack_counts", "lab_status", "markers"):
                self.assertIn(topic, self.frames, "no %s message" % topic)
                self.assertEqual(self.frames[topic], {"sample"}, "%s frame_ids %s" % (topic, self.frames[topic]))
            self.assertTrue(any(t.header.frame_id == "map" and t.child_frame_id == "sample" for t in self.tf),
                            "no map -> sample on /tf_static: %s" % self.tf)
            self.assertGreater(len(self.clock), 5, "no /clock under use_sim_clock")
            self.assertEqual(self.clock, sorted(self.clock), "/clock went backwards")
            self.assertLess(max(self.clock), 1e6, "/clock is not the simulated time: %s" % max(self.clock))
            self.assertGreater(max(self.clock), 0.0)
            self.assertLess(max(self.stamps), 1e6, "stress_strain stamped with the wall clock under use_sim_clock")


if __name__ == "__main__":
    rospy.init_node("test_frames")
    rostest.rosrun("pcc_lab", "frames", Frames)
