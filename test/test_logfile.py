#!/usr/bin/python3
"""The data logger's file writer (src/pcc_lab/logfile.py) without ROS: the columns come from the data
schema (config/schema.yaml) in its order, with units; rows flushed are readable while the file is open;
the file is complete only with a summary, and closing releases it."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))  # the package from the source tree, no ROS needed
sys.dont_write_bytecode = True

import h5py  # noqa: E402
import yaml  # noqa: E402

from pcc_lab import logfile  # noqa: E402


class LogFileTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="pcc_logfile_")
        with open(os.path.join(HERE, "..", "config", "schema.yaml")) as f:
            self.schema = yaml.safe_load(f)

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_columns_follow_the_schema(self):
        for table in ("stress_strain", "cracks"):
            want = [(c["name"], c["dtype"], str(c["units"])) for c in self.schema["tables"][table]]
            got = [(n, d, u) for n, d, u, _ in logfile.LAYOUT[table][1]]
            self.assertEqual(got, want, table)

    def test_rows_summary_and_close(self):
        path = os.path.join(self.dir, "t.h5")
        log = logfile.LogFile(path, test_id=3, info={"seed": 7, "solution": "pH3", "days": 60.0, "particles": 10},
                              protocol="p")
        ss = (5, 1e-3, 0.001, -0.0002, 0.0006, 2e7, 1e7, 1e7, 1, 0, 0, 1.5)
        log.add("stress_strain", ss)
        log.add("cracks", (5, 1e-3, 0.001, 2e7, 0.01, 0.02, 0.3, 4e-4, 1, 17, 0, 0, 1.5))
        log.flush()
        # readable by another process while the writer holds it (the flushed rows), as after a SIGKILL
        probe = ("import h5py, sys; f = h5py.File(sys.argv[1], 'r'); d = f['stress_strain/axial_stress']; "
                 "print(d[()].tolist(), d.attrs['units'], int(f.attrs['complete']))")
        out = subprocess.run([sys.executable, "-c", probe, path], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             universal_newlines=True, env=dict(os.environ, HDF5_USE_FILE_LOCKING="FALSE"))
        self.assertEqual(out.stdout.split(), ["[20000000.0]", "Pa", "0"], out.stderr)
        self.assertEqual(log.rows("stress_strain"), 1)
        summary = {"peak_axial_stress_mpa": 123.5, "stop_reason": "post_peak", "tips": [1, 2], "n1": None}
        log.write_summary(summary, json.dumps(summary))
        counts = log.close("summary", protocol="p2")
        self.assertEqual(counts["stress_strain"], 1)
        self.assertEqual(counts["cracks"], 1)
        with h5py.File(path, "r") as f:
            a = f.attrs
            self.assertEqual(a["kind"], "ros_test_log")
            self.assertEqual(int(a["complete"]), 1)
            self.assertEqual(a["closed_reason"], "summary")
            self.assertEqual(a["protocol"], "p2")
            self.assertEqual(int(a["test_id"]), 3)
            self.assertEqual(int(a["seed"]), 7)
            self.assertEqual(a["label"], "pH3, 60 d")
            for k in ("git_commit", "created_utc", "command_line", "host"):  # provenance, as the CLI's files
                self.assertTrue(a[k], k)
            self.assertEqual(float(f["summary"].attrs["peak_axial_stress_mpa"]), 123.5)
            self.assertEqual(json.loads(f["summary"].attrs["tips"]), [1, 2])
            self.assertEqual(json.loads(f["summary"].attrs["summary_json"]), summary)
            self.assertEqual(f["cracks/bond_id"][()].tolist(), [17])

    def test_final_state_renames_the_crack_bonds(self):
        # a test re-sorts the bonds (issue 29): each crack message carried its bond's index at the break; with
        # the final state copied in, /cracks/bond_id points at the rows of the copied /bonds
        path = os.path.join(self.dir, "t.h5")
        log = logfile.LogFile(path, test_id=1, info={"seed": 1, "particles": 2}, protocol="p")
        log.add("cracks", (5, 1e-3, 0.001, 2e7, 0.01, 0.02, 0.3, 4e-4, 1, 17, 0, 0, 1.5))
        log.add("cracks", (9, 2e-3, 0.002, 3e7, 0.03, 0.04, 0.3, 4e-4, 2, 4, 0, 1, 1.6))
        log.flush()
        sample = os.path.join(self.dir, "final.h5")
        with h5py.File(sample, "w") as f:
            f["particles/radius"] = [1e-3, 1e-3]
            f["bonds/intact"] = [0, 0]
            for k, v in {"step": [9, 5], "x": [0.03, 0.01], "y": [0.04, 0.02], "bond_id": [0, 1]}.items():
                f["cracks/" + k] = v
        self.assertEqual(log.add_state(sample, {"particles": 2, "intact_bonds": 0}), "")
        log.close("summary")
        with h5py.File(path, "r") as f:
            self.assertEqual(f["cracks/bond_id"][()].tolist(), [1, 0])

    def test_without_summary_the_file_is_incomplete(self):
        path = os.path.join(self.dir, "u.h5")
        log = logfile.LogFile(path)
        log.add("status", (1.0, b"loading", b"axial 20 MPa", 0.5, 100, 1, 1e-3, 2e7, 1e7))
        log.close("shutdown")
        with h5py.File(path, "r") as f:
            self.assertEqual(int(f.attrs["complete"]), 0)
            self.assertEqual(f.attrs["closed_reason"], "shutdown")
            self.assertEqual(f["status/phase"][()].tolist(), [b"loading"])

    def test_full_disk_keeps_the_flushed_rows(self):
        """On a 1 MiB tmpfs: rows go in until a flush fails (LogWriteError, not a crash); abandon() marks the
        file incomplete if it can and releases it; the rows flushed before the disk filled are readable."""
        mnt = os.path.join(self.dir, "small")
        os.makedirs(mnt)
        if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", mnt],
                                               stderr=subprocess.DEVNULL).returncode != 0:
            self.skipTest("cannot mount a small tmpfs here (needs root): the full-disk case is not checked")
        try:
            path = os.path.join(mnt, "full.h5")
            log = logfile.LogFile(path, test_id=1)
            row = (5, 1e-3, 0.001, -0.0002, 0.0006, 2e7, 1e7, 1e7, 1, 0, 0, 1.5)
            flushed, err = 0, None
            for k in range(200000):
                for _ in range(500):
                    log.add("stress_strain", row)
                try:
                    log.flush()
                    flushed = log.rows("stress_strain")
                except logfile.LogWriteError as e:
                    err = e
                    break
            self.assertIsNotNone(err, "1 MiB never filled")
            self.assertIn("full.h5", str(err))
            log.abandon("write_error: %s" % err)
            self.assertIsNone(log.f)
            self.assertGreater(flushed, 0)
            with h5py.File(path, "r") as f:
                self.assertGreaterEqual(f["stress_strain/step"].shape[0], flushed - 0)
                self.assertEqual(int(f.attrs["complete"]), 0)
        finally:
            subprocess.run(["umount", mnt])

    def test_malformed_messages_are_recognised(self):
        from types import SimpleNamespace as NS
        stamp = NS(secs=5, nsecs=0)
        ss = NS(header=NS(stamp=stamp), step=10, seq_no=0, time=1e-3, axial_strain=1e-4, lateral_strain=0.0,
                volumetric_strain=0.0, axial_stress=1e6, lateral_stress=1e6, deviatoric_stress=0.0)
        self.assertEqual(logfile.ss_problem(ss), "")
        self.assertIn("stamp", logfile.ss_problem(NS(**dict(vars(ss), header=NS(stamp=NS(secs=0, nsecs=0))))))
        self.assertIn("finite", logfile.ss_problem(NS(**dict(vars(ss), axial_stress=float("nan")))))
        self.assertIn("negative", logfile.ss_problem(NS(**dict(vars(ss), step=-1))))
        cr = NS(header=NS(stamp=stamp), mode=1, cause=0, x=0.01, y=0.02, orientation=0.3, size=1e-3, axial_stress=2e7,
                axial_strain=1e-3)
        self.assertEqual(logfile.crack_problem(cr), "")
        self.assertIn("mode", logfile.crack_problem(NS(**dict(vars(cr), mode=7))))
        self.assertEqual(logfile.info_problem({"test_id": 3, "program": "pcc_lab"}), "")
        for bad in ({}, {"test_id": "3"}, {"test_id": -1}, {"test_id": True}, [], "x"):
            self.assertNotEqual(logfile.info_problem(bad), "", bad)

    def test_fixed_strings_truncate_without_splitting_a_character(self):
        self.assertEqual(logfile.fixed("abc", 2), b"ab")
        self.assertEqual(logfile.fixed("\u00e9\u00e9", 3), "\u00e9".encode("utf-8"))
        self.assertEqual(logfile.fixed(None, 4), b"")


if __name__ == "__main__":
    unittest.main()
