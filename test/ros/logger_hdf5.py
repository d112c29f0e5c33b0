#!/usr/bin/python3
"""rostest logger_hdf5: a small test (pH5 20 d corrosion, then the biaxial test) with data_logger_node
running; its <test_name>.h5 must hold every stress_strain sample and crack event the test received (same
count, same values), no gaps, the root attributes of test_info (program, version, seed, config, solution,
days, ...) and a units attribute on every dataset."""
import json
import os
import shutil
import sys
import threading
import time
import unittest

import h5py
import numpy as np
import rospy
import rostest
import yaml
from std_msgs.msg import String

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import CrackEvent, CrackEventArray, StressStrain  # noqa: E402
from pcc_lab.srv import Corrode, CorrodeRequest, GenerateSample, GenerateSampleRequest, GetSummary  # noqa: E402

LOGGER_TOPICS = ["stress_strain", "cracks", "crack_counts", "lab_status", "test_info", "summary", "porosity",
                 "load_frame/status", "load_frame/protocol"]
SS_FIELDS = ["step", "time", "axial_strain", "lateral_strain", "volumetric_strain", "axial_stress", "lateral_stress",
             "deviatoric_stress", "tensile_cracks", "shear_cracks", "seq_no"]
CRACK_FIELDS = ["step", "time", "axial_strain", "axial_stress", "x", "y", "orientation", "size", "mode", "bond_id",
                "cause", "seq_no"]
UNITS = {("stress_strain", "axial_stress"): "Pa", ("stress_strain", "time"): "s", ("stress_strain", "step"): "-",
         ("stress_strain", "axial_strain"): "-", ("stress_strain", "stamp"): "s", ("cracks", "x"): "m",
         ("cracks", "size"): "m", ("cracks", "orientation"): "rad", ("cracks", "axial_stress"): "Pa",
         ("porosity", "days"): "d", ("status", "lateral_stress"): "Pa"}


def stamp(m):
    return m.header.stamp.secs + 1e-9 * m.header.stamp.nsecs


def text(v):
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)


def wait_closed(path, timeout):
    """Wait until the logger has closed `path` (closed_reason set); returns the reason or None."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if os.path.exists(path):
            try:
                with h5py.File(path, "r") as f:
                    r = text(f.attrs.get("closed_reason", ""))
                if r:
                    return r
            except (OSError, ValueError):
                pass
        time.sleep(0.2)
    return None


class LoggerHdf5(unittest.TestCase):
    def setUp(self):
        self.dir = H.tmpdir("logger_hdf5")
        self.lock = threading.Lock()
        self.ss, self.cracks, self.info = [], [], []
        self.logger = None

    def tearDown(self):
        if self.logger is not None:
            self.logger.stop()
        shutil.rmtree(self.dir, ignore_errors=True)

    def keep(self, lst):
        def cb(m):
            with self.lock:
                lst.append(m)
        return cb

    def keep_events(self, lst):
        def cb(a):
            with self.lock:
                lst.extend(a.events)
        return cb

    def test_hdf5_has_every_sample(self):
        t0 = time.monotonic()
        status = H.StatusWatch()
        subs = [rospy.Subscriber("stress_strain", StressStrain, self.keep(self.ss), queue_size=100000),
                rospy.Subscriber("cracks", CrackEventArray, self.keep_events(self.cracks), queue_size=100000),
                rospy.Subscriber("test_info", String, self.keep(self.info), queue_size=10)]
        self.logger = H.rosrun("data_logger_node.py", "data_logger",
                               {"output_dir": self.dir, "test_name": "logged", "flush_period": 0.3},
                               os.path.join(self.dir, "data_logger.log"))
        rospy.wait_for_service("generate_sample", timeout=30.0)
        for s in subs:
            H.wait_connected(s)
        H.wait_subscribed("/data_logger", LOGGER_TOPICS)
        # start after the logger's first batch (~startup_wait 1 s): a test that is over by then is taken for a
        # latched old one and its test_info is ignored (data_logger_node lookahead(); reported to the lead)
        time.sleep(1.8)
        self.assertTrue(self.logger.alive(), self.logger.output())
        # garbage on the logger's input topics (a stray publisher): warnings, never a file
        junk_ss = rospy.Publisher("stress_strain", StressStrain, queue_size=10)
        junk_sum = rospy.Publisher("summary", String, queue_size=10)
        H.wait_connected(junk_ss)
        H.wait_connected(junk_sum)
        junk_ss.publish(StressStrain())                      # no stamp, all zero
        bad = StressStrain()
        bad.header.stamp = rospy.Time.now()
        bad.axial_stress = float("nan")
        junk_ss.publish(bad)
        junk_sum.publish(String(data="not JSON at all"))
        junk_sum.publish(String(data='{"test_id": "x"}'))
        junk_cr = rospy.Publisher("cracks", CrackEventArray, queue_size=10)
        H.wait_connected(junk_cr, n=2)  # the logger and this test's own subscriber
        arr = CrackEventArray()
        arr.events = [CrackEvent(mode=7), CrackEvent()]      # an unknown mode, no stamp
        junk_cr.publish(arr)
        time.sleep(1.2)
        self.assertEqual([f for f in os.listdir(self.dir) if f.endswith(".h5")], [],
                         "garbage messages made a file; logger output:\n" + self.logger.output()[-2000:])
        self.assertTrue(self.logger.alive(), self.logger.output())
        with self.lock:
            del self.ss[:]  # our own junk came back to this subscriber too: it is not the lab's
            del self.cracks[:]

        gen = H.call("generate_sample", GenerateSample, GenerateSampleRequest(seed=H.SEED))
        self.assertTrue(gen.success, gen.message)
        cor = H.call("corrode", Corrode, CorrodeRequest(solution="pH5", days=20.0, increments=2))
        self.assertTrue(cor.success, cor.message)
        _, tid, _ = H.run_small_test(status, generate=False)
        summary = json.loads(H.call("get_summary", GetSummary).json)

        path = os.path.join(self.dir, "logged.h5")
        reason = wait_closed(path, 20.0)
        self.assertEqual(reason, "summary", "logger did not close %s after the summary; its output:\n%s" % (
            path, self.logger.output()[-4000:]))
        time.sleep(0.2)
        with self.lock:
            ss, cracks, info = list(self.ss), list(self.cracks), list(self.info)
        self.assertGreater(len(ss), 10)
        self.assertEqual(len(info), 1)
        info = json.loads(info[0].data)

        with h5py.File(path, "r") as f:
            # every published sample, same values
            g = f["stress_strain"]
            n = g["step"].shape[0]
            self.assertEqual(n, len(ss), "/stress_strain/step has %d rows, %d stress_strain messages received" % (
                n, len(ss)))
            lengths = {k: g[k].shape[0] for k in g}
            self.assertEqual(set(lengths.values()), {n}, "stress_strain datasets of unequal length: %s" % lengths)
            for k in SS_FIELDS:
                want = np.array([getattr(m, k) for m in ss], dtype=g[k].dtype)
                np.testing.assert_array_equal(g[k][...], want, err_msg="/stress_strain/" + k)
            np.testing.assert_array_equal(g["stamp"][...], np.array([stamp(m) for m in ss]))
            self.assertEqual(list(g["seq_no"][...]), list(range(n)))
            # every crack event (corrosion cracks before the test included), same values
            c = f["cracks"]
            self.assertEqual(c["step"].shape[0], len(cracks), "/cracks rows vs crack events received")
            for k in CRACK_FIELDS:
                want = np.array([getattr(m, k) for m in cracks], dtype=c[k].dtype)
                np.testing.assert_array_equal(c[k][...], want, err_msg="/cracks/" + k)
            # no gaps
            for k in f["gaps"]:
                self.assertEqual(f["gaps"][k].shape[0], 0, "/gaps/%s not empty: %s" % (k, f["gaps"][k][...]))
            # root attributes
            a = f.attrs
            self.assertEqual(text(a["program"]), "pcc_lab")
            self.assertEqual(text(a["version"]), info["version"])
            self.assertEqual(text(a["version"]), summary["version"])
            self.assertEqual(int(a["seed"]), H.SEED)
            self.assertEqual(text(a["config"]), info["config"])
            cfg = yaml.safe_load(text(a["config"]))
            self.assertAlmostEqual(float(cfg["sample"]["width"]), 0.02)
            self.assertAlmostEqual(float(cfg["sample"]["rmin"]), 0.0004)
            self.assertEqual(int(cfg["seed"]), H.SEED)
            self.assertEqual(text(a["solution"]), "pH5")
            self.assertEqual(float(a["days"]), 20.0)
            self.assertEqual(float(a["bond_damage"]), cor.bond_damage)
            self.assertEqual(int(a["particles"]), gen.particles)
            self.assertEqual(int(a["bonds"]), gen.bonds)
            self.assertEqual(float(a["confining_stress"]), 10e6)
            self.assertEqual(int(a["test_id"]), tid)
            self.assertEqual(int(a["complete"]), 1)
            self.assertIn("SI", text(a["units"]))
            # the summary group
            s = f["summary"].attrs
            self.assertEqual(json.loads(text(s["summary_json"])), summary)
            self.assertEqual(float(s["peak_axial_stress_mpa"]), summary["peak_axial_stress_mpa"])
            self.assertEqual(float(s["peak_axial_stress_mpa"]), max(m.axial_stress for m in ss) / 1e6)
            # units (and a description) on every dataset
            missing = []
            for gname in f:
                if not isinstance(f[gname], h5py.Group):
                    continue
                for dname, d in f[gname].items():
                    if not isinstance(d, h5py.Dataset):
                        continue
                    if not text(d.attrs.get("units", "")) or not text(d.attrs.get("description", "")):
                        missing.append("/%s/%s" % (gname, dname))
            self.assertEqual(missing, [], "datasets without units/description attributes")
            for (gname, dname), u in UNITS.items():
                self.assertEqual(text(f[gname][dname].attrs["units"]), u, "/%s/%s units" % (gname, dname))
        rospy.loginfo("logger_hdf5: %d samples, %d cracks logged, %.1f s", len(ss), len(cracks), time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_logger_hdf5")
    rostest.rosrun("pcc_lab", "logger_hdf5", LoggerHdf5)
