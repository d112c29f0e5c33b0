#!/usr/bin/python3
"""rostest lab_cli_equality: a full small test of a flawed sample through load_frame_node (seed 1, air, flaw
layout two_flaw_beta45) writes <output_dir>/<test_name>.json whose summary, crack analysis included (n1,
wing cracks per tip, rock-bridge coalescence), equals `pcc_lab biaxial --flaws two_flaw_beta45` for the same
config and seed, and whose peak axial stress is the maximum of the stress_strain messages received during
the test."""
import json
import os
import shutil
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

from pcc_lab.msg import StressStrain, TestSummary  # noqa: E402

# summary keys that depend only on config and seed (not wall time, threads or the host)
SAME_KEYS = ["particles", "bonds", "steps", "seed", "peak_axial_stress_mpa", "peak_deviatoric_stress_mpa",
             "youngs_modulus_gpa", "poisson_ratio", "crack_initiation_stress_mpa", "tensile_cracks", "shear_cracks",
             "confining_stress_mpa", "axial_strain_at_peak", "intact_bonds", "loading_steps", "confining_steps",
             "timestep_s", "stop_reason", "solution", "days", "bond_damage", "corrosion_cracks", "version",
             # crack analysis (paper Section 4), computed by the same core function in both
             "n1", "first_crack_mode", "early_cracks_at_tips", "early_tensile", "early_shear", "early_crack_tips",
             "first_tip_crack_stress_mpa", "first_tip_crack_mode", "tips_first_tensile", "tips", "bridge_cracks",
             "bridge_cracks_pre_peak", "coalescence", "coalescence_stress_mpa", "coalescence_ratio",
             "coalescence_pre_peak", "coalescence_stage", "flaws_linked", "flaws_linked_stress_mpa",
             "crack_clusters", "largest_cluster", "stages"]
LAYOUT = "two_flaw_beta45"


def close(a, b, rel=1e-12):
    if isinstance(a, float) or isinstance(b, float):
        return a == b or abs(a - b) <= rel * max(abs(a), abs(b))
    return a == b


class LabCliEquality(unittest.TestCase):
    def setUp(self):
        self.dir = H.tmpdir("lab_cli")
        self.samples = []
        self.lock = threading.Lock()

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def on_ss(self, m):
        with self.lock:
            self.samples.append(m)

    def test_lab_equals_cli(self):
        t0 = time.monotonic()
        cli = H.find_cli()
        cmd = [cli, "biaxial", "--quiet", "--seed", str(H.SEED), "--threads", "1", "--flaws", LAYOUT]
        for s in H.SMALL_OVERRIDES.split():
            cmd += ["--set", s]
        # the CLI runs beside the lab (one thread each)
        cli_p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=self.dir,
                                 universal_newlines=True)

        sub = rospy.Subscriber("stress_strain", StressStrain, self.on_ss, queue_size=100000)
        self.typed = []
        typed_sub = rospy.Subscriber("test_summary", TestSummary, self.typed.append, queue_size=10)
        rospy.wait_for_service("generate_sample", timeout=30.0)
        H.wait_connected(sub)
        lf = H.rosrun("load_frame_node.py", "load_frame",
                      {"output_dir": self.dir, "test_name": "lab_cli", "seed": H.SEED, "solution": "air",
                       "flaws_layout": LAYOUT, "plot": False, "shutdown_on_done": True, "wait_for_logger": False, "wait_for_nmr": False,
                       "max_test_seconds": 100},
                      os.path.join(self.dir, "load_frame.log"))
        rc = lf.wait(120.0)
        out = lf.output()
        lf.stop()
        self.assertEqual(rc, 0, "load_frame exit status %s; its output:\n%s" % (rc, out[-4000:]))
        with open(os.path.join(self.dir, "lab_cli.json")) as f:
            lab = json.load(f)
        self.assertEqual(lab["result"], "done", lab.get("message"))
        self.assertEqual(lab["test_name"], "lab_cli")

        cli_out, cli_err = cli_p.communicate(timeout=120.0)
        self.assertEqual(cli_p.returncode, 0, "%s: exit %d\n%s" % (" ".join(cmd), cli_p.returncode, cli_err[-3000:]))
        lines = [ln for ln in cli_out.splitlines() if ln.strip()]
        ref = json.loads(lines[-1])

        # the peak: the CLI's, exactly (both are the max over the same deterministic record)
        self.assertTrue(close(lab["peak_axial_stress_mpa"], ref["peak_axial_stress_mpa"]),
                        "lab peak %r != CLI peak %r" % (lab["peak_axial_stress_mpa"], ref["peak_axial_stress_mpa"]))
        bad = [(k, lab.get(k), ref.get(k)) for k in SAME_KEYS
               if k in ref and not (lab.get(k) is None and ref.get(k) is None) and not close(lab.get(k), ref.get(k))]
        self.assertEqual(bad, [], "summary keys differing lab vs CLI (key, lab, cli): %s" % bad)
        missing = [k for k in SAME_KEYS if k not in lab or k not in ref]
        self.assertEqual(missing, [], "summary keys missing from the lab or the CLI JSON")
        self.assertEqual(len(lab["tips"]), 4)  # two flaws, two tips each
        self.assertEqual(lab["flaws"]["layout"], LAYOUT)
        self.assertGreater(lab["flaws"]["removed_particles"], 0)

        # the peak is the maximum of the published samples (the summary's peak is the max over the record)
        time.sleep(0.5)  # the last samples are in flight
        with self.lock:
            ss = list(self.samples)
        self.assertGreater(len(ss), 10)
        seqs = [m.seq_no for m in ss]
        self.assertEqual(seqs, list(range(len(ss))), "stress_strain seq_no not 0..n-1 (lost or repeated samples)")
        peak = max(m.axial_stress for m in ss) / 1e6
        self.assertTrue(close(peak, lab["peak_axial_stress_mpa"]),
                        "max axial_stress of %d stress_strain messages %r MPa != summary peak %r MPa" % (
                            len(ss), peak, lab["peak_axial_stress_mpa"]))
        ipk = max(range(len(ss)), key=lambda k: ss[k].deviatoric_stress)
        self.assertTrue(close(ss[ipk].axial_strain, lab["axial_strain_at_peak"]))
        self.assertTrue(close(max(m.deviatoric_stress for m in ss) / 1e6, lab["peak_deviatoric_stress_mpa"]))
        self.assertEqual(ss[-1].tensile_cracks, lab["tensile_cracks"])
        self.assertEqual(ss[-1].shear_cracks, lab["shear_cracks"])
        # the typed summary (test_summary, SI units) says what the JSON says
        deadline = time.monotonic() + 5.0
        while not self.typed and time.monotonic() < deadline:
            time.sleep(0.1)
        typed_sub.unregister()
        self.assertTrue(self.typed, "no pcc_lab/TestSummary on test_summary")
        t = self.typed[-1]
        for field, key, scale in [("peak_axial_stress", "peak_axial_stress_mpa", 1e6),
                                  ("peak_deviatoric_stress", "peak_deviatoric_stress_mpa", 1e6),
                                  ("youngs_modulus", "youngs_modulus_gpa", 1e9), ("poisson_ratio", "poisson_ratio", 1),
                                  ("crack_initiation_stress", "crack_initiation_stress_mpa", 1e6),
                                  ("confining_stress", "confining_stress_mpa", 1e6), ("n1", "n1", 1),
                                  ("axial_strain_at_peak", "axial_strain_at_peak", 1), ("bond_damage", "bond_damage", 1)]:
            self.assertTrue(close(getattr(t, field), lab[key] * scale, rel=1e-12),
                            "test_summary.%s %r != JSON %s %r x %g" % (field, getattr(t, field), key, lab[key], scale))
        for field in ("seed", "particles", "bonds", "intact_bonds", "tensile_cracks", "shear_cracks", "steps",
                      "stop_reason", "solution"):
            self.assertEqual(getattr(t, field), lab[field], "test_summary.%s" % field)
        self.assertEqual(t.flaws, 2)
        self.assertEqual(t.test_id, lab["test_id"])
        rospy.loginfo("lab_cli_equality: peak %.6f MPa (lab = CLI = max of %d samples) in %.1f s",
                      peak, len(ss), time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_lab_cli_equality")
    rostest.rosrun("pcc_lab", "lab_cli_equality", LabCliEquality)
