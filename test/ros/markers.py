#!/usr/bin/python3
"""rostest markers: during and after a small test, pcc_sim_node's `markers` (visualization_msgs/MarkerArray)
show every particle once (the 'particles' SPHERE_LIST markers hold as many points as generate_sample
reported particles) and every crack event published on `cracks` as one segment of the 'cracks' LINE_LIST
(2 points, centred on the crack, tensile red r=1 g=0 b=0, shear black). The node republishes the final
frame at the end of the test and a fresh frame when a new subscriber connects."""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from visualization_msgs.msg import Marker, MarkerArray

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import CrackEvent, CrackEventArray, LabStatus  # noqa: E402
from pcc_lab.srv import GenerateSample, GenerateSampleRequest  # noqa: E402


def by_ns(arr):
    out = {}
    for m in arr.markers:
        out.setdefault(m.ns, []).append(m)
    return out


class Markers(unittest.TestCase):
    def setUp(self):
        self.cv = threading.Condition()
        self.frames = []   # (arrival monotonic time, MarkerArray)
        self.cracks = []

    def on_markers(self, m):
        with self.cv:
            self.frames.append((time.monotonic(), m))
            self.cv.notify_all()

    def on_cracks(self, a):
        with self.cv:
            self.cracks.extend(a.events)

    def wait_frame(self, after, timeout):
        """The first MarkerArray that arrived after monotonic time `after`."""
        with self.cv:
            ok = self.cv.wait_for(lambda: any(t > after for t, _ in self.frames), timeout=timeout)
            self.assertTrue(ok, "no markers within %.0f s" % timeout)
            return [m for t, m in self.frames if t > after][0]

    def check_particles(self, arr, n, what):
        parts = by_ns(arr).get("particles", [])
        self.assertGreater(len(parts), 0, "%s: no 'particles' markers" % what)
        for m in parts:
            self.assertEqual(m.type, Marker.SPHERE_LIST)
            self.assertEqual(len(m.colors), len(m.points))
        total = sum(len(m.points) for m in parts)
        self.assertEqual(total, n, "%s: %d points in the 'particles' markers (%d markers, %s per marker), "
                         "%d particles" % (what, total, len(parts), [len(m.points) for m in parts], n))

    def check_cracks(self, arr, events, what):
        cr = by_ns(arr).get("cracks", [])
        self.assertEqual(len(cr), 1, "%s: 'cracks' markers: %d" % (what, len(cr)))
        m = cr[0]
        if not events:
            self.assertTrue(m.action == Marker.DELETE or not m.points)
            return
        self.assertEqual(m.type, Marker.LINE_LIST)
        self.assertEqual(m.action, Marker.ADD)
        self.assertEqual(len(m.points), 2 * len(events), "%s: %d crack marker points for %d crack events" % (
            what, len(m.points), len(events)))
        self.assertEqual(len(m.colors), len(m.points))
        n_t = n_s = 0
        for k, e in enumerate(events):
            p, q = m.points[2 * k], m.points[2 * k + 1]
            self.assertAlmostEqual(0.5 * (p.x + q.x), e.x, delta=1e-12)
            self.assertAlmostEqual(0.5 * (p.y + q.y), e.y, delta=1e-12)
            self.assertAlmostEqual(math.hypot(q.x - p.x, q.y - p.y), e.size, delta=1e-9 * max(e.size, 1e-9))
            for c in (m.colors[2 * k], m.colors[2 * k + 1]):
                rgb = (c.r, c.g, c.b)
                if e.mode == CrackEvent.TENSILE:
                    self.assertEqual(rgb, (1.0, 0.0, 0.0), "crack %d (tensile) colour %s" % (k, rgb))
                    n_t += 1
                else:
                    self.assertEqual(e.mode, CrackEvent.SHEAR)
                    self.assertEqual(rgb, (0.0, 0.0, 0.0), "crack %d (shear) colour %s" % (k, rgb))
                    n_s += 1
                self.assertEqual(c.a, 1.0)
        return n_t // 2, n_s // 2

    def test_markers(self):
        t0 = time.monotonic()
        status = H.StatusWatch()
        crack_sub = rospy.Subscriber("cracks", CrackEventArray, self.on_cracks, queue_size=100000)
        sub = rospy.Subscriber("markers", MarkerArray, self.on_markers, queue_size=50, buff_size=1 << 24)
        rospy.wait_for_service("generate_sample", timeout=30.0)
        H.wait_connected(crack_sub)
        H.wait_connected(sub)
        time.sleep(0.3)

        t_gen = time.monotonic()
        gen = H.call("generate_sample", GenerateSample, GenerateSampleRequest(seed=H.SEED))
        self.assertTrue(gen.success, gen.message)
        first = self.wait_frame(t_gen, 10.0)
        self.check_particles(first, gen.particles, "frame after generate_sample")
        self.check_cracks(first, [], "frame after generate_sample")

        _, tid, _ = H.run_small_test(status, generate=False)
        time.sleep(1.0)  # the final frame (published at the end of the test) and the last cracks are in flight
        with self.cv:
            events = list(self.cracks)
            final = self.frames[-1][1]
            n_frames = len(self.frames)
        self.assertGreater(len(events), 0, "no crack events in a failed sample")
        self.assertEqual([e.seq_no for e in events], list(range(len(events))))
        self.assertGreater(n_frames, 2, "no marker updates during the test")
        self.check_particles(final, gen.particles, "final frame")
        n_t, n_s = self.check_cracks(final, events, "final frame")
        self.assertGreater(n_t, 0)
        self.assertGreater(n_s, 0)
        walls = by_ns(final).get("walls", [])
        self.assertEqual(len(walls), 1)
        self.assertEqual(len(walls[0].points), 8)  # the four walls in use, a segment (2 points) each

        # a new subscriber gets a fresh frame at once (rviz opened late)
        sub.unregister()
        time.sleep(0.5)
        t_new = time.monotonic()
        sub = rospy.Subscriber("markers", MarkerArray, self.on_markers, queue_size=50, buff_size=1 << 24)
        late = self.wait_frame(t_new, 10.0)
        self.check_particles(late, gen.particles, "frame for a late subscriber")
        self.check_cracks(late, events, "frame for a late subscriber")
        self.assertEqual(status.last.phase, LabStatus.DONE)
        # lab_status during the loading: progress monotone and honest to the end, elapsed counting, eta set
        loading = [r for r in status.loading if r[0] == tid]
        self.assertGreater(len(loading), 3, "few loading lab_status messages")
        prog = [r[1] for r in loading]
        self.assertEqual(prog, sorted(prog), "lab_status.progress went backwards during the loading")
        self.assertGreater(prog[-1], 0.6, "the last loading progress before done (strain/max_axial_strain gave ~0.3)")
        self.assertEqual([r[2] for r in loading], sorted(r[2] for r in loading), "lab_status.elapsed went backwards")
        self.assertTrue(all(r[3] == -1.0 or r[3] >= 0 for r in loading), "lab_status.eta neither -1 nor >= 0")
        rospy.loginfo("markers: %d particles, %d cracks (%d tensile, %d shear), %d frames, test %d, %.1f s",
                      gen.particles, len(events), n_t, n_s, n_frames, tid, time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_markers")
    rostest.rosrun("pcc_lab", "markers", Markers)
