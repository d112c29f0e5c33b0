#!/usr/bin/python3
"""rostest bad_service_calls: every bad request to pcc_sim_node's services answers success: false with a
non-empty message naming the problem (never a failed call), leaves the node's state as it was, and the node
stays alive: afterwards a new sample and a whole test run."""
import json
import os
import re
import shutil
import sys
import time
import unittest

import rosnode
import rospy
import rostest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import LabStatus  # noqa: E402
from pcc_lab.srv import (Corrode, CorrodeRequest, CreateFlaws, CreateFlawsRequest, GenerateSample,  # noqa: E402
                         GenerateSampleRequest, GetSummary, MeasurePorosity, MeasurePorosityRequest, SampleFile,
                         SetConfinement, StartLoading, StartLoadingRequest)


class BadServiceCalls(unittest.TestCase):
    def setUp(self):
        self.dir = H.tmpdir("bad_calls")
        self.results = []  # (label, success, message, ok?)
        self.status = H.StatusWatch()
        rospy.wait_for_service("generate_sample", timeout=30.0)
        self.status.wait(lambda m: True, 10.0, "the first lab_status")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def bad(self, label, service, typ, req, pattern):
        """The call must answer success false with a message matching `pattern` (case-insensitive)."""
        try:
            rs = rospy.ServiceProxy(service, typ)(req) if req is not None else rospy.ServiceProxy(service, typ)()
        except rospy.ServiceException as e:
            self.results.append((label, None, "call failed: %s" % e, False))
            return None
        ok = (not rs.success) and bool(rs.message.strip()) and re.search(pattern, rs.message, re.I) is not None
        self.results.append((label, rs.success, rs.message, ok))
        return rs

    def good(self, service, typ, req=None):
        rs = H.call(service, typ, req) if req is not None else H.call(service, typ)
        self.assertTrue(rs.success, "%s: %s" % (service, rs.message))
        return rs

    def phase(self):
        time.sleep(0.3)  # let a phase change reach us
        return self.status.last.phase

    def test_bad_calls(self):
        t0 = time.monotonic()
        d = self.dir
        missing = os.path.join(d, "no_such_file.yaml")
        malformed = os.path.join(d, "malformed.yaml")
        with open(malformed, "w") as f:
            f.write("sample: {width: 0.02\nmaterial: [unclosed\n  - : :\n")
        unknown = os.path.join(d, "unknown_key.yaml")
        with open(unknown, "w") as f:
            f.write("sample:\n  width: 0.02\n  height: 0.04\n  rmin: 0.0004\nmaterial:\n  no_such_key: 1.0\n")

        # ---- no sample yet
        self.assertEqual(self.status.last.phase, LabStatus.IDLE)
        self.bad("start_loading before any sample", "start_loading", StartLoading, StartLoadingRequest(),
                 r"set_confinement|confine")
        self.bad("set_confinement without sample", "set_confinement", SetConfinement, 10e6, r"no sample")
        self.bad("corrode without sample", "corrode", Corrode, CorrodeRequest(solution="pH3", days=60.0),
                 r"no sample")
        self.bad("create_flaws without sample", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(layout="two_flaw_beta45"), r"no sample")
        self.bad("save_sample without sample", "save_sample", SampleFile, os.path.join(d, "s.h5"), r"no sample")
        self.bad("measure_porosity without sample", "measure_porosity", MeasurePorosity, MeasurePorosityRequest(),
                 r"no sample")
        self.bad("get_summary before any test", "get_summary", GetSummary, None, r"no finished test")
        self.bad("stop_loading with no test", "stop_loading", H.Trigger, None, r"no test running")
        self.bad("generate_sample negative rmin", "generate_sample", GenerateSample,
                 GenerateSampleRequest(rmin=-1e-4, seed=-1), r"rmin")
        # issue 30: NaN fell back to the config's width
        self.bad("generate_sample width NaN", "generate_sample", GenerateSample,
                 GenerateSampleRequest(width=float("nan"), seed=-1), r"finite")
        self.bad("generate_sample negative width", "generate_sample", GenerateSample,
                 GenerateSampleRequest(width=-0.02, seed=-1), r"width")
        self.bad("generate_sample negative height", "generate_sample", GenerateSample,
                 GenerateSampleRequest(height=-0.04, seed=-1), r"height")
        self.bad("generate_sample missing material_file", "generate_sample", GenerateSample,
                 GenerateSampleRequest(seed=-1, material_file=missing), re.escape(missing))
        self.bad("generate_sample malformed YAML material file", "generate_sample", GenerateSample,
                 GenerateSampleRequest(seed=-1, material_file=malformed), r"malformed YAML")
        self.bad("generate_sample unknown key in material file", "generate_sample", GenerateSample,
                 GenerateSampleRequest(seed=-1, material_file=unknown), r"unknown config key 'material\.no_such_key'")
        self.bad("load_sample missing file", "load_sample", SampleFile, os.path.join(d, "missing.h5"),
                 re.escape(os.path.join(d, "missing.h5")))
        self.bad("load_sample empty path", "load_sample", SampleFile, "", r"path is empty")
        # paths outside the lab's folders (files_dir /tmp here): refused, never opened
        self.bad("load_sample outside the lab's folders", "load_sample", SampleFile, "/etc/passwd", r"outside the lab")
        self.bad("load_sample traversal", "load_sample", SampleFile, "../../../../etc/passwd", r"outside the lab")
        # issue 30: a FIFO blocked load_sample for ever, and reset behind it: refused before opening, reset answers
        fifo = os.path.join(d, "fifo.h5")
        os.mkfifo(fifo)
        t = time.monotonic()
        self.bad("load_sample a FIFO", "load_sample", SampleFile, fifo, r"not a regular file")
        self.assertLess(time.monotonic() - t, 5.0, "load_sample of a FIFO took %.1f s" % (time.monotonic() - t))
        t = time.monotonic()
        self.good("reset", H.Trigger)
        self.assertLess(time.monotonic() - t, 5.0, "reset after the FIFO took %.1f s" % (time.monotonic() - t))
        self.bad("generate_sample material_file outside", "generate_sample", GenerateSample,
                 GenerateSampleRequest(seed=-1, material_file="/etc/passwd"), r"outside the lab")
        self.assertEqual(self.phase(), LabStatus.IDLE, "phase after the refused calls without a sample")

        # ---- with a sample
        # an empty request (seed = SEED_UNSET = 0) is the node's ~seed (1), not seed 0
        empty = self.good("generate_sample", GenerateSample, GenerateSampleRequest())
        other = self.good("generate_sample", GenerateSample, GenerateSampleRequest(seed=H.SEED + 1))
        gen = self.good("generate_sample", GenerateSample, GenerateSampleRequest(seed=H.SEED))
        self.assertEqual(GenerateSampleRequest.SEED_UNSET, 0)
        self.assertEqual((empty.particles, empty.porosity), (gen.particles, gen.porosity),
                         "generate_sample {} did not use the node's seed %d" % H.SEED)
        self.assertNotEqual(other.porosity, gen.porosity)
        self.assertEqual(self.phase(), LabStatus.SAMPLE_READY)
        self.bad("corrode unknown solution pH4", "corrode", Corrode, CorrodeRequest(solution="pH4", days=20.0),
                 r"pH4")
        self.bad("corrode negative days", "corrode", Corrode, CorrodeRequest(solution="pH3", days=-5.0), r"days")
        self.bad("corrode custom coefficients D_p >= 1", "corrode", Corrode,
                 CorrodeRequest(solution="custom", b1=0.0, b2=0.0, c=1.5, days=10.0), r"D_p.*outside \[0, 1\)")
        self.bad("corrode under load with negative stress", "corrode", Corrode,
                 CorrodeRequest(solution="pH3", days=20.0, under_load=True, stress=-1e6), r"stress")
        self.bad("create_flaws outside the sample", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(x0=[1.0], y0=[1.0], x1=[1.01], y1=[1.0]), r"leaves the sample")
        self.bad("create_flaws mismatched segment arrays", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(x0=[0.005, 0.01], y0=[0.02], x1=[0.008], y1=[0.02]), r"same length")
        self.bad("create_flaws unknown layout", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(layout="five_flaw_beta33"), r"unknown flaw layout")
        self.bad("create_flaws nothing given", "create_flaws", CreateFlaws, CreateFlawsRequest(),
                 r"segments or a layout")
        # issue 30: flaws that remove most of the sample (horizontal slits every 0.5 mm over the 20 x 40 mm sample)
        ys = [0.003 + 0.0015 * k for k in range(23)]  # 1 mm slits 1.5 mm apart: about 40 % of the area
        self.bad("create_flaws removing most of the sample", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(x0=[0.003] * len(ys), y0=ys, x1=[0.017] * len(ys), y1=ys, aperture=1e-3),
                 r"more than 25 %")
        self.bad("create_flaws 2000 flaws", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(x0=[0.01] * 2000, y0=[0.02] * 2000, x1=[0.0101] * 2000, y1=[0.02] * 2000), r"at most 1000")
        self.bad("create_flaws negative aperture", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(layout="two_flaw_beta45", aperture=-1e-3), r"aperture")
        self.bad("save_sample empty path", "save_sample", SampleFile, "", r"path is empty")
        self.bad("save_sample outside the lab's folder", "save_sample", SampleFile, "/etc/pcc_lab_x.h5", r"outside the lab")
        self.bad("save_sample traversal", "save_sample", SampleFile, "../../etc/pcc_lab_x.h5", r"outside the lab")
        # issue 30: a NUL cut the path (x\0y.h5 wrote x)
        self.bad("save_sample NUL in the path", "save_sample", SampleFile, "x\x00y.h5", r"control characters")
        self.bad("measure_porosity negative pixel size", "measure_porosity", MeasurePorosity,
                 MeasurePorosityRequest(pixel_size=-1e-5), r"pixel_size")
        self.bad("measure_porosity pixel larger than the grains", "measure_porosity", MeasurePorosity,
                 MeasurePorosityRequest(pixel_size=10.0), r"pixel_size.*larger than the smallest particle")
        self.bad("get_summary before any test (with a sample)", "get_summary", GetSummary, None, r"no finished test")
        self.bad("set_confinement negative pressure", "set_confinement", SetConfinement, -1e6, r"confining stress")
        self.bad("set_confinement above 1e9 Pa", "set_confinement", SetConfinement, 2e9, r"confining stress")
        self.bad("start_loading while not confining", "start_loading", StartLoading, StartLoadingRequest(),
                 r"set_confinement|confine")
        # the refused calls left the sample untouched
        self.assertEqual(self.phase(), LabStatus.SAMPLE_READY)
        por = self.good("measure_porosity", MeasurePorosity, MeasurePorosityRequest())
        # issue 31: lab_status.message kept "... failed: ..." after a later success
        self.status.wait(lambda m: "failed" not in m.message, 5.0, "lab_status.message after a successful call")
        self.assertEqual(por.measurement.bond_damage, 0.0, "a refused corrode damaged the bonds")
        self.assertEqual(por.measurement.solution, "air", "a refused corrode changed the solution")
        # corroding twice is refused (the first treatment stays, as through the CLI)
        self.good("corrode", Corrode, CorrodeRequest(solution="pH5", days=10.0, increments=1))
        self.bad("corrode twice", "corrode", Corrode, CorrodeRequest(solution="pH3", days=20.0), r"already corroded")
        por2 = self.good("measure_porosity", MeasurePorosity, MeasurePorosityRequest())
        self.assertEqual(por2.measurement.solution, "pH5", "a refused second corrode changed the treatment")
        # the same flaws twice: the second cut overlaps the first (refused, as the CLI refuses overlapping flaws)
        self.good("create_flaws", CreateFlaws, CreateFlawsRequest(layout="two_flaw_beta45"))
        self.bad("create_flaws the same layout twice", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(layout="two_flaw_beta45"), r"already cut")

        # ---- a test running (confining / held)
        self.good("set_confinement", SetConfinement, 10e6)
        self.bad("set_confinement twice (second while confining)", "set_confinement", SetConfinement, 10e6,
                 r"already running")
        self.bad("start_loading negative strain rate", "start_loading", StartLoading,
                 StartLoadingRequest(strain_rate=-1.0), r"strain_rate")
        self.bad("start_loading at a rate that is not quasi-static", "start_loading", StartLoading,
                 StartLoadingRequest(strain_rate=1e4), r"not quasi-static")
        self.bad("start_loading stop_peak_fraction 1.5", "start_loading", StartLoading,
                 StartLoadingRequest(stop_peak_fraction=1.5), r"stop_peak_fraction")
        # issue 30: 1e-9 was done after 1 step with a 5 MPa "peak"
        self.bad("start_loading max_axial_strain 1e-9", "start_loading", StartLoading,
                 StartLoadingRequest(max_axial_strain=1e-9), r"1e-4")
        self.bad("start_loading max_axial_strain 0.7", "start_loading", StartLoading,
                 StartLoadingRequest(max_axial_strain=0.7), r"max_axial_strain")
        self.bad("generate_sample while a test runs", "generate_sample", GenerateSample,
                 GenerateSampleRequest(seed=H.SEED), r"running")
        self.bad("corrode while a test runs", "corrode", Corrode, CorrodeRequest(solution="pH3", days=20.0),
                 r"test runs|running")
        self.bad("load_sample while a test runs", "load_sample", SampleFile, os.path.join(d, "x.h5"),
                 r"test runs|running")
        self.bad("save_sample while a test runs", "save_sample", SampleFile, os.path.join(d, "x.h5"),
                 r"test runs|running")
        # a held test ends on stop_loading (operator_stop)
        st = self.status.wait_phase(LabStatus.CONFINED, timeout=30.0)
        self.good("stop_loading", H.Trigger)
        st = self.status.wait_phase(LabStatus.DONE, timeout=30.0, test_id=st.test_id)
        self.assertIn("operator_stop", st.message)
        self.good("get_summary", GetSummary)
        # ---- a tested sample
        self.bad("set_confinement on a tested sample", "set_confinement", SetConfinement, 10e6, r"already tested")
        self.bad("corrode a tested sample", "corrode", Corrode, CorrodeRequest(solution="pH3", days=20.0),
                 r"already tested")
        self.bad("create_flaws on a tested sample", "create_flaws", CreateFlaws,
                 CreateFlawsRequest(layout="two_flaw_beta45"), r"already tested")
        self.bad("stop_loading after the test", "stop_loading", H.Trigger, None, r"no test running")

        report = "\n".join("  %-50s %s success=%s: %s" % (lbl, "ok  " if ok else "BAD ", succ, msg)
                           for lbl, succ, msg, ok in self.results)
        rospy.loginfo("bad_service_calls:\n%s", report)
        failed = [r for r in self.results if not r[3]]
        self.assertEqual(failed, [], "bad calls not refused with a message naming the problem:\n" +
                         "\n".join("  %s: success=%s message=%r" % r[:3] for r in failed))
        self.assertGreaterEqual(len(self.results), 15)

        # ---- the node is alive and works
        self.assertTrue(rosnode.rosnode_ping("/pcc_sim_node", max_count=1), "pcc_sim_node does not answer ping")
        gen2, tid, st = H.run_small_test(self.status, pressure=5e6)
        self.assertEqual(gen2.particles, gen.particles, "the same seed gives the same sample")
        self.assertIn("test done", st.message)
        summary = json.loads(self.good("get_summary", GetSummary).json)
        self.assertEqual(summary["test_id"], tid)
        self.assertEqual(summary["confining_stress_mpa"], 5.0, "the summary must report the applied confinement")
        rospy.loginfo("bad_service_calls: %d bad calls refused, node alive, test %d done, %.1f s",
                      len(self.results), tid, time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_bad_service_calls")
    rostest.rosrun("pcc_lab", "bad_service_calls", BadServiceCalls)
