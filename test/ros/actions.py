#!/usr/bin/python3
"""rostest actions (issue 31): a by-hand actionlib client runs a whole test through pcc_sim_node's actions,
with feedback, and cancels each long phase:
  generate_sample_action (feedback in genesis) -> corrode_action cancelled (rolled back: no damage) ->
  corrode_action pH3 20 d -> run_test_action to its end (the result's peak is get_summary's) ->
  a new sample, run_test_action cancelled mid-loading (preempted, operator_stop) ->
  a new sample, creep_test_action cancelled (preempted); a larger genesis cancelled (the previous sample kept).
The typed GetSummary response and test_info_typed carry the same test."""
import json
import os
import sys
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

from pcc_lab.msg import (CorrodeAction, CorrodeGoal, CreepTestAction, CreepTestGoal, GenerateSampleAction,  # noqa: E402
                         GenerateSampleGoal, LabStatus, RunTestAction, RunTestGoal, TestInfo)
from pcc_lab.srv import GetSummary, MeasurePorosity, MeasurePorosityRequest  # noqa: E402


class Actions(unittest.TestCase):
    def client(self, name, typ):
        c = actionlib.SimpleActionClient(name, typ)
        self.assertTrue(c.wait_for_server(rospy.Duration(30)), "no action server %s" % name)
        return c

    def run_goal(self, client, goal, cancel_when=None, timeout=120.0):
        """Send `goal`; collect the feedback; cancel once `cancel_when(feedback)` holds. (state, result, feedback)"""
        fb, lock, cancelled = [], threading.Lock(), []

        def on_fb(f):
            with lock:
                fb.append(f)
            if cancel_when and not cancelled and cancel_when(f):
                cancelled.append(True)
                client.cancel_goal()
        client.send_goal(goal, feedback_cb=on_fb)
        self.assertTrue(client.wait_for_result(rospy.Duration(timeout)), "no result within %.0f s" % timeout)
        return client.get_state(), client.get_result(), fb

    def test_actions(self):
        status = H.StatusWatch()
        gen = self.client("generate_sample_action", GenerateSampleAction)
        cor = self.client("corrode_action", CorrodeAction)
        run = self.client("run_test_action", RunTestAction)
        creep = self.client("creep_test_action", CreepTestAction)
        state, res, fb = self.run_goal(gen, GenerateSampleGoal(seed=1))
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        self.assertGreater(res.particles, 100)
        self.assertTrue(any(f.phase == LabStatus.GENESIS for f in fb), "no genesis feedback: %s" % [f.phase for f in fb])
        self.assertTrue(all(f.elapsed >= 0 for f in fb))
        # a corrosion cancelled at its first feedback in the corroding phase: preempted and rolled back
        state, res, fb = self.run_goal(cor, CorrodeGoal(solution="pH3", days=20.0, increments=200000),
                                       cancel_when=lambda f: f.phase == LabStatus.CORRODING)
        self.assertEqual(state, GoalStatus.PREEMPTED, "cancelled corrosion: state %d, %s" % (state, res.message))
        por = H.call("measure_porosity", MeasurePorosity, MeasurePorosityRequest())
        self.assertEqual(por.measurement.bond_damage, 0.0, "a cancelled corrosion left damage")
        state, res, fb = self.run_goal(cor, CorrodeGoal(solution="pH3", days=20.0))
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        self.assertGreater(res.bond_damage, 0.1)
        # a whole loading test through the action
        state, res, fb = self.run_goal(run, RunTestGoal(confining_stress=10e6))
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        self.assertTrue(any(f.phase in (LabStatus.LOADING, LabStatus.POST_PEAK) and f.axial_strain > 0 for f in fb),
                        "no loading feedback")
        gs = H.call("get_summary", GetSummary)
        summary = json.loads(gs.json)
        self.assertEqual(res.peak_axial_stress, summary["peak_axial_stress_mpa"] * 1e6)
        # typed beside the JSON (issue 31): GetSummary.summary and the latched test_info_typed
        self.assertEqual(gs.summary.peak_axial_stress, res.peak_axial_stress)
        self.assertEqual(gs.summary.test_id, res.test_id)
        info = rospy.wait_for_message("test_info_typed", TestInfo, timeout=10.0)
        self.assertEqual(info.test_id, res.test_id)
        self.assertEqual(info.header.frame_id, "sample")
        self.assertIn("sample:", info.config_yaml)
        self.assertEqual((info.solution, info.days), ("pH3", 20.0))
        self.assertEqual(json.loads(res.json)["peak_axial_stress_mpa"], summary["peak_axial_stress_mpa"])
        # cancelled mid-loading: preempted, the test ended by the operator
        state, res, fb = self.run_goal(gen, GenerateSampleGoal(seed=2))
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        # at a twentieth of this test's rate (5 /s): on a fast host the small test could reach its end before the
        # cancel sent at strain 1e-4 arrived (seen once: SUCCEEDED, post_peak)
        state, res, fb = self.run_goal(run, RunTestGoal(confining_stress=10e6, strain_rate=0.25),
                                       cancel_when=lambda f: f.phase == LabStatus.LOADING and f.axial_strain > 1e-4)
        self.assertEqual(state, GoalStatus.PREEMPTED, "cancelled test: state %d, %s" % (state, res.message))
        self.assertEqual(res.stop_reason, "operator_stop", res.json[:300])
        # a creep test cancelled at its first held-load feedback
        state, res, fb = self.run_goal(gen, GenerateSampleGoal(seed=3))
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        t0 = time.monotonic()
        state, res, fb = self.run_goal(creep, CreepTestGoal(stress_ratio=0.8, max_days=1000.0),
                                       cancel_when=lambda f: time.monotonic() - t0 > 1.0, timeout=150.0)
        self.assertEqual(state, GoalStatus.PREEMPTED, "cancelled creep: state %d, %s" % (state, res.message))
        st = status.wait(lambda m: m.phase not in (LabStatus.CONFINING, LabStatus.CONFINED, LabStatus.LOADING), 30.0,
                         "the lab after the cancelled creep")
        self.assertNotEqual(st.phase, LabStatus.ERROR, st.message)
        # a genesis cancelled in progress (issue 31: Ctrl-C on the service did not stop it): preempted, and the
        # previous sample is kept, in the phase it was in
        before = status.wait(lambda m: True, 5.0, "a lab_status").phase
        por0 = H.call("measure_porosity", MeasurePorosity, MeasurePorosityRequest()).measurement.porosity
        state, res, fb = self.run_goal(gen, GenerateSampleGoal(seed=4, width=0.05, height=0.1, rmin=0.0003),
                                       cancel_when=lambda f: f.phase == LabStatus.GENESIS and f.progress > 0.0)
        self.assertEqual(state, GoalStatus.PREEMPTED, "cancelled genesis: state %d, %s" % (state, res.message))
        st = status.wait(lambda m: m.phase != LabStatus.GENESIS, 30.0, "the lab after the cancelled genesis")
        self.assertEqual(st.phase, before, "after a cancelled genesis: %s (%s)" % (st.phase, st.message))
        por1 = H.call("measure_porosity", MeasurePorosity, MeasurePorosityRequest()).measurement.porosity
        self.assertEqual(por1, por0, "the previous sample was not kept")


if __name__ == "__main__":
    rospy.init_node("test_actions")
    rostest.rosrun("pcc_lab", "actions", Actions)
