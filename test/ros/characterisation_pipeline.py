#!/usr/bin/python3
"""rostest characterisation_pipeline: the ROS characterisation of one condition (air, one seed, the triaxial
test at 10 MPa) ends with characterisation.csv; its UCS and tensile strengths equal the CLI's, its runs carry
the CLI campaign's case names, and the Mohr-Coulomb and Hoek-Brown fits are present."""
import csv
import json
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

SMALL = "sample.width=0.02 sample.height=0.04 sample.rmin=0.0004 sample.diameter=0.03 test.axial_strain_rate=5"


def cli(command):
    cmd = [H.find_cli(), command, "--quiet", "--seed", "1", "--threads", "1"]
    for s in SMALL.split():
        cmd += ["--set", s]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, timeout=120)
    return json.loads([ln for ln in r.stdout.splitlines() if ln.strip()][-1])


class Pipeline(unittest.TestCase):
    def test_pipeline_writes_the_cli_numbers(self):
        out = rospy.get_param("~output_dir")
        path = os.path.join(out, "characterisation.csv")
        deadline = time.monotonic() + 200
        while not os.path.exists(path) and time.monotonic() < deadline:
            time.sleep(0.5)
        self.assertTrue(os.path.exists(path), "no %s" % path)
        time.sleep(0.5)
        runs = sorted(os.listdir(os.path.join(out, "runs")))
        for name in ("air_0d_ucs_seed1.json", "air_0d_brazilian_seed1.json", "air_0d_direct_tension_seed1.json",
                     "air_0d_triaxial10mpa_seed1.json"):
            self.assertIn(name, runs)
        with open(path) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 1, rows)
        r = rows[0]
        self.assertEqual(r["solution"], "air")
        self.assertEqual(int(r["seeds"]), 1)
        ucs, br, dt = cli("ucs"), cli("brazilian"), cli("tension")
        self.assertAlmostEqual(float(r["ucs_mpa"]), ucs["ucs_mpa"], delta=1e-4 * ucs["ucs_mpa"])
        self.assertAlmostEqual(float(r["tensile_strength_mpa"]), br["tensile_strength_mpa"],
                               delta=1e-4 * br["tensile_strength_mpa"])
        self.assertAlmostEqual(float(r["direct_tension_mpa"]), dt["tensile_strength_mpa"],
                               delta=1e-4 * dt["tensile_strength_mpa"])
        self.assertGreater(float(r["friction_angle_deg"]), 0)
        self.assertGreater(float(r["cohesion_mpa"]), 0)
        self.assertGreater(float(r["hoek_brown_mi"]), 0)
        with open(os.path.join(out, "runs", "air_0d_ucs_seed1.json")) as f:
            self.assertEqual(json.load(f)["ucs_mpa"], ucs["ucs_mpa"])  # bit for bit


if __name__ == "__main__":
    rospy.init_node("test_characterisation_pipeline")
    rostest.rosrun("pcc_lab", "characterisation_pipeline", Pipeline)
