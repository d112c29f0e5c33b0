#!/usr/bin/python3
"""rostest logger_sigkill: data_logger_node is SIGKILLed while it logs a test (>= 20 stress_strain samples
received, file still open); its HDF5 file must open with h5py and hold stress_strain rows (> 0) that are
exactly the first rows the test received (everything up to the logger's last flush)."""
import os
import shutil
import signal
import sys
import threading
import time
import unittest

import h5py
import numpy as np
import rospy
import rostest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import StressStrain  # noqa: E402
from pcc_lab.srv import GenerateSample, GenerateSampleRequest, SetConfinement, StartLoading, StartLoadingRequest  # noqa: E402

LOGGER_TOPICS = ["stress_strain", "cracks", "crack_counts", "lab_status", "test_info", "summary"]
FLUSH = 0.25


def text(v):
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)


class LoggerSigkill(unittest.TestCase):
    def setUp(self):
        self.dir = H.tmpdir("logger_sigkill")
        self.lock = threading.Lock()
        self.ss = []
        self.logger = None

    def tearDown(self):
        if self.logger is not None:
            self.logger.stop()
        shutil.rmtree(self.dir, ignore_errors=True)

    def on_ss(self, m):
        with self.lock:
            self.ss.append(m)

    def count(self):
        with self.lock:
            return len(self.ss)

    def test_sigkill_leaves_readable_file(self):
        t0 = time.monotonic()
        status = H.StatusWatch()
        sub = rospy.Subscriber("stress_strain", StressStrain, self.on_ss, queue_size=100000)
        # a long close_grace keeps the file open after the test, so the kill always hits an open file
        self.logger = H.rosrun("data_logger_node.py", "data_logger",
                               {"output_dir": self.dir, "test_name": "killed", "flush_period": FLUSH,
                                "close_grace": 60.0},
                               os.path.join(self.dir, "data_logger.log"))
        rospy.wait_for_service("generate_sample", timeout=30.0)
        H.wait_connected(sub)
        H.wait_subscribed("/data_logger", LOGGER_TOPICS)
        time.sleep(1.6)  # past the logger's ~startup_wait (1 s) and a flush
        # the process rosrun started is the logger itself (rosrun execs)
        with open("/proc/%d/cmdline" % self.logger.pid, "rb") as f:
            cmdline = f.read().replace(b"\0", b" ").decode()
        self.assertIn("data_logger_node.py", cmdline)

        gen = H.call("generate_sample", GenerateSample, GenerateSampleRequest(seed=H.SEED))
        self.assertTrue(gen.success, gen.message)
        self.assertTrue(H.call("set_confinement", SetConfinement, 10e6).success)
        # a slower axial rate (1/s, config 5/s): the test is still loading when the logger is killed
        self.assertTrue(H.call("start_loading", StartLoading, StartLoadingRequest(strain_rate=1.0)).success)
        deadline = time.monotonic() + 60.0
        while self.count() < 20 and time.monotonic() < deadline:
            time.sleep(0.02)
        self.assertGreaterEqual(self.count(), 20, "fewer than 20 stress_strain samples within 60 s")
        time.sleep(3 * FLUSH)  # at least one flush with rows in it
        n_at_kill = self.count()
        os.kill(self.logger.pid, signal.SIGKILL)
        rc = self.logger.wait(10.0)
        self.assertEqual(rc, -signal.SIGKILL, "the logger did not die of SIGKILL (exit %s)" % rc)
        self.logger.stop()
        self.logger = None
        phase_at_kill = status.last.phase

        path = os.path.join(self.dir, "killed.h5")
        self.assertTrue(os.path.exists(path), "no %s after the kill" % path)
        with h5py.File(path, "r") as f:
            a = f.attrs
            self.assertEqual(text(a.get("closed_reason", "")), "", "file was closed before the kill (not a kill test)")
            self.assertEqual(int(a.get("complete", -1)), 0)
            g = f["stress_strain"]
            n = g["step"].shape[0]
            self.assertGreater(n, 0, "no stress_strain rows in the killed logger's file")
            self.assertLessEqual(n, n_at_kill)
            lengths = {k: g[k].shape[0] for k in g}
            self.assertEqual(set(lengths.values()), {n}, "datasets of unequal length after the kill: %s" % lengths)
            with self.lock:
                ss = self.ss[:n]
            for k in ("seq_no", "step", "axial_strain", "axial_stress", "lateral_stress"):
                np.testing.assert_array_equal(g[k][...], np.array([getattr(m, k) for m in ss], dtype=g[k].dtype),
                                              err_msg="/stress_strain/" + k)
            for k in f["gaps"]:
                self.assertEqual(f["gaps"][k].shape[0], 0)
            self.assertEqual(text(a["program"]), "pcc_lab")
            self.assertEqual(int(a["seed"]), H.SEED)
        # let the sim finish its test (the node must not care that the logger died)
        status.wait_phase("done", timeout=90.0)
        rospy.loginfo("logger_sigkill: killed at %d samples (phase %s), file holds %d rows, %.1f s",
                      n_at_kill, phase_at_kill, n, time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_logger_sigkill")
    rostest.rosrun("pcc_lab", "logger_sigkill", LoggerSigkill)
