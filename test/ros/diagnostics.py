#!/usr/bin/python3
"""rostest diagnostics (issue 31): pcc_sim_node publishes /diagnostics (lab: phase, step rate, queue depth;
disk: free space of files_dir) and so does the data logger (rows, queue depth, dropped messages, disk);
during a test the step rate is positive and the logger counts rows. dynamic_reconfigure changes the
marker colour field while the node runs (a new markers frame follows) and refuses an unknown one."""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from visualization_msgs.msg import MarkerArray

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402


class Diagnostics(unittest.TestCase):
    def setUp(self):
        self.lock = threading.RLock()
        self.status = {}  # name -> list of {key: value}
        self.markers = 0

        def on_diag(m):
            with self.lock:
                for st in m.status:
                    self.status.setdefault(st.name, []).append(dict((kv.key, kv.value) for kv in st.values))
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=100)

        def on_markers(_m):
            with self.lock:
                self.markers += 1
        rospy.Subscriber("markers", MarkerArray, on_markers, queue_size=10)

    def names(self, part):
        with self.lock:
            return [n for n in self.status if part in n]

    def test_diagnostics_and_reconfigure(self):
        watch = H.StatusWatch()
        H.run_small_test(watch)
        t0 = time.monotonic()

        def logged():
            with self.lock:
                return any(int(v.get("rows_stress_strain", 0)) > 0 for n in self.names("data_logger") for v in self.status[n])
        while time.monotonic() - t0 < 20 and not (self.names("lab") and self.names("disk") and logged()):
            time.sleep(0.2)
        for part in ("lab", "disk", "data_logger"):
            self.assertTrue(self.names(part), "no /diagnostics status '%s': %s" % (part, list(self.status)))
        with self.lock:
            lab = [v for n in self.names("lab") for v in self.status[n]]
            logger = [v for n in self.names("data_logger") for v in self.status[n]]
            disk = [v for n in self.names("disk") for v in self.status[n]]
        self.assertTrue(any(float(v.get("step_rate_per_s", 0)) > 0 for v in lab), "the step rate never rose above 0")
        self.assertTrue(all("queue_depth" in v and "phase" in v for v in lab))
        self.assertTrue(any(int(v.get("rows_stress_strain", 0)) > 0 for v in logger), "the logger's rows: %s" % logger[-1:])
        self.assertTrue(all("dropped_messages" in v for v in logger))
        self.assertGreater(float(disk[-1]["free_bytes"]), 0)
        # dynamic_reconfigure: the colour field while the node runs, an unknown one kept out
        import dynamic_reconfigure.client
        client = dynamic_reconfigure.client.Client("pcc_sim_node", timeout=10)
        self.assertEqual(client.get_configuration(timeout=10)["color_field"], "displacement")
        with self.lock:
            before = self.markers
        cfg = client.update_configuration({"color_field": "damage", "marker_period": 0.2})
        self.assertEqual(cfg["color_field"], "damage")
        self.assertAlmostEqual(cfg["marker_period"], 0.2)
        t0 = time.monotonic()
        while time.monotonic() - t0 < 5 and self.markers == before:
            time.sleep(0.1)
        self.assertGreater(self.markers, before, "no markers frame after the colour changed")
        cfg = client.update_configuration({"color_field": "bogus"})
        self.assertEqual(cfg["color_field"], "damage", "an unknown colour field was taken")


if __name__ == "__main__":
    rospy.init_node("test_diagnostics")
    rostest.rosrun("pcc_lab", "diagnostics", Diagnostics)
