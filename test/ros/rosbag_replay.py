#!/usr/bin/python3
"""rostest rosbag_replay: a small test through the load frame is logged live by data_logger_node and
recorded with rosbag while two busy-loop processes load both cores; the bag is then played (on a second, empty
master, at 3x speed) into a fresh data logger.

- The bag holds every crack event: the lab publishes one pcc_lab/CrackEventArray per worker step, so the
  post-peak burst of breaks is a few messages (one message per event overflowed rosbag record's fixed
  100-message subscriber queue and lost 137 of 505). seq_no runs 0..n-1 and n is the summary's count.
- The replayed file holds exactly the bag's stress_strain and crack messages; its /cracks equal the live
  file's; /stress_strain and the root attributes equal the live file's whenever the bag holds every
  stress_strain message (rosbag can still drop those under load: they are one message per recorded row)."""
import json
import os
import shutil
import subprocess
import sys
import time
import unittest

import h5py
import numpy as np
import rosbag
import rosgraph
import rospy
import rostest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rostest_helpers as H  # noqa: E402

RECORD_TOPICS = ["stress_strain", "cracks", "crack_counts", "lab_status", "test_info", "summary", "porosity",
                 "load_frame/protocol", "load_frame/status"]
LOGGER_TOPICS = RECORD_TOPICS
SS_FIELDS = ["step", "time", "axial_strain", "lateral_strain", "volumetric_strain", "axial_stress", "lateral_stress",
             "deviatoric_stress", "tensile_cracks", "shear_cracks", "seq_no"]
CRACK_FIELDS = ["step", "time", "axial_strain", "axial_stress", "x", "y", "orientation", "size", "mode", "bond_id",
                "cause", "seq_no"]


# root attributes that describe the writing process (pcc_lab.logfile), which differ between the live logger
# and the one fed from the bag by design
PROVENANCE = ("created_utc", "command_line", "host")


def text(v):
    return v.decode("utf-8") if isinstance(v, bytes) else v


def stamp(m):
    return m.header.stamp.secs + 1e-9 * m.header.stamp.nsecs


def wait_closed(path, timeout):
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


def read_h5(path):
    out = {"attrs": {}, "ss": {}, "cracks": {}}
    with h5py.File(path, "r") as f:
        for k, v in f.attrs.items():
            if k in PROVENANCE:
                continue  # when, where and by which command the file was written: not its content
            out["attrs"][k] = text(v) if not isinstance(v, np.ndarray) else v.tolist()
        for g in ("stress_strain", "cracks"):
            key = "ss" if g == "stress_strain" else "cracks"
            for k, d in f[g].items():
                out[key][k] = d[...]
        out["gaps"] = {k: d.shape[0] for k, d in f["gaps"].items()}
    return out


def wait_recorder(timeout=20.0):
    """rosbag record registers as /record_<...>: wait until it subscribes to every topic."""
    topics = ["/" + t for t in RECORD_TOPICS]
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        _, subs, _ = H.master_state()
        nodes = set(n for n in subs.get("/stress_strain", set()) if n.startswith("/record"))
        if any(all(n in subs.get(t, set()) for t in topics) for n in nodes):
            return
        time.sleep(0.1)
    raise AssertionError("rosbag record did not subscribe to %s within %.0f s" % (topics, timeout))


class RosbagReplay(unittest.TestCase):
    def setUp(self):
        self.dir = H.tmpdir("rosbag_replay")
        self.procs = []

    def tearDown(self):
        for p in reversed(self.procs):
            p.stop()
        if not os.environ.get("PCC_ROSTEST_KEEP"):
            shutil.rmtree(self.dir, ignore_errors=True)

    def start(self, proc):
        self.procs.append(proc)
        return proc

    def test_replay_gives_same_file(self):
        t0 = time.monotonic()
        d = self.dir
        live_dir, replay_dir = os.path.join(d, "live"), os.path.join(d, "replay")
        bag = os.path.join(d, "x.bag")
        rospy.wait_for_service("generate_sample", timeout=30.0)

        # ---- live: logger + recorder, then the load frame runs one small test
        live = self.start(H.rosrun("data_logger_node.py", "data_logger",
                                   {"output_dir": live_dir, "test_name": "bagged", "flush_period": 0.3},
                                   os.path.join(d, "live_logger.log")))
        # rosrun rosbag record: the C++ recorder itself (the `rosbag record` wrapper exits on SIGINT before its
        # child has closed the bag)
        rec = self.start(H.Proc(["rosrun", "rosbag", "record", "-O", bag] + RECORD_TOPICS,
                                os.path.join(d, "record.log")))
        H.wait_subscribed("/data_logger", LOGGER_TOPICS)
        wait_recorder()
        time.sleep(1.6)  # past the logger's ~startup_wait
        # both cores busy while the test runs and is recorded (the condition that lost crack events)
        busy = [self.start(H.Proc([sys.executable, "-c", "while True: pass"], os.path.join(d, "busy%d.log" % i)))
                for i in range(8)]
        lf = H.rosrun("load_frame_node.py", "load_frame",
                      {"output_dir": live_dir, "test_name": "bagged", "seed": H.SEED, "plot": False,
                       # pH3 60 d: each corrosion increment breaks dozens of bonds in one cycle, the burst
                       # that overflowed rosbag's queue when each crack event was a message of its own
                       "solution": "pH3", "days": 60.0,
                       "shutdown_on_done": True, "wait_for_logger": True, "logger_timeout": 20.0,
                       "wait_for_nmr": False, "max_test_seconds": 100},
                      os.path.join(d, "load_frame.log"))
        rc = lf.wait(120.0)
        out = lf.output()
        lf.stop()
        for b in busy:
            b.stop()
        self.assertEqual(rc, 0, "load_frame exit %s:\n%s" % (rc, out[-4000:]))
        live_h5 = os.path.join(live_dir, "bagged.h5")
        self.assertEqual(wait_closed(live_h5, 20.0), "summary", live.output()[-3000:])
        time.sleep(0.5)
        rec_rc = rec.stop()
        self.assertTrue(os.path.exists(bag), "no bag %s (recorder exit %s):\n%s" % (bag, rec_rc, rec.output()[-3000:]))
        live.stop()
        with open(os.path.join(live_dir, "bagged.json")) as f:
            summary = json.load(f)

        # ---- the bag's messages (rosbag API)
        bag_ss, bag_cracks, topics = [], [], set()
        with rosbag.Bag(bag) as b:
            for topic, msg, _ in b.read_messages():
                topic = "/" + topic.lstrip("/")  # rosbag record stores the names as given (relative)
                topics.add(topic)
                if topic == "/stress_strain":
                    bag_ss.append(msg)
                elif topic == "/cracks":
                    bag_cracks.extend(msg.events)  # pcc_lab/CrackEventArray
        self.assertGreater(len(bag_ss), 10, "the bag has %d stress_strain messages" % len(bag_ss))
        for t in ("/stress_strain", "/cracks", "/lab_status", "/test_info", "/summary", "/load_frame/protocol"):
            self.assertIn(t, topics, "topic %s missing from the bag" % t)

        # ---- replay on a second master into a fresh logger
        port = H.free_port()
        uri = "http://localhost:%d/" % port
        env = dict(os.environ, ROS_MASTER_URI=uri)
        self.start(H.Proc(["rosmaster", "--core", "-p", str(port)], os.path.join(d, "master2.log"), env=env))
        deadline = time.monotonic() + 20.0
        while not rosgraph.Master("/pcc_rostest", master_uri=uri).is_online():
            self.assertLess(time.monotonic(), deadline, "second master not up")
            time.sleep(0.1)
        replay = self.start(H.rosrun("data_logger_node.py", "data_logger",
                                     {"output_dir": replay_dir, "test_name": "bagged", "flush_period": 0.3},
                                     os.path.join(d, "replay_logger.log"), env=env))
        H.wait_subscribed("/data_logger", LOGGER_TOPICS, master_uri=uri)
        time.sleep(1.6)
        play = subprocess.run(["rosbag", "play", "--quiet", "--queue=100000", "--rate=3", "--wait-for-subscribers", bag],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120,
                              universal_newlines=True)
        self.assertEqual(play.returncode, 0, play.stdout[-3000:])
        replay_h5 = os.path.join(replay_dir, "bagged.h5")
        self.assertEqual(wait_closed(replay_h5, 20.0), "summary", replay.output()[-3000:])
        replay.stop()

        live_f, rep_f = read_h5(live_h5), read_h5(replay_h5)

        # the replayed file = the bag's messages
        n = len(rep_f["ss"]["step"])
        self.assertEqual(n, len(bag_ss), "replayed /stress_strain has %d rows, the bag %d messages" % (n, len(bag_ss)))
        for k in SS_FIELDS:
            np.testing.assert_array_equal(rep_f["ss"][k], np.array([getattr(m, k) for m in bag_ss],
                                                                    dtype=rep_f["ss"][k].dtype),
                                          err_msg="replayed /stress_strain/%s vs bag" % k)
        np.testing.assert_array_equal(rep_f["ss"]["stamp"], np.array([stamp(m) for m in bag_ss]))
        self.assertEqual(len(rep_f["cracks"]["step"]), len(bag_cracks))
        for k in CRACK_FIELDS:
            np.testing.assert_array_equal(rep_f["cracks"][k], np.array([getattr(m, k) for m in bag_cracks],
                                                                        dtype=rep_f["cracks"][k].dtype),
                                          err_msg="replayed /cracks/%s vs bag" % k)

        # every crack event is in the bag (seq 0..n-1, the summary's count) and the crack tables are equal
        n_cr = len(live_f["cracks"]["step"])
        want = (summary["tensile_cracks"] + summary["shear_cracks"] + summary.get("cracks_before_loading", 0)
                + summary.get("corrosion_cracks", 0))
        self.assertEqual([int(m.seq_no) for m in bag_cracks], list(range(len(bag_cracks))),
                         "crack seq_no in the bag not continuous")
        self.assertEqual(len(bag_cracks), n_cr, "the bag holds %d crack events, the live file %d" % (len(bag_cracks), n_cr))
        self.assertEqual(n_cr, want, "live /cracks rows vs the summary's crack count")
        for k in live_f["cracks"]:
            np.testing.assert_array_equal(rep_f["cracks"][k], live_f["cracks"][k], err_msg="/cracks/%s" % k)

        # root attributes: identical to the live file's
        self.assertEqual(rep_f["attrs"], live_f["attrs"], "root attributes differ (replay vs live)")
        self.assertEqual(rep_f["attrs"]["seed"], H.SEED)
        self.assertIn('"test_name": "bagged"', rep_f["attrs"]["protocol"])

        bag_complete = (len(bag_ss) == len(live_f["ss"]["step"]) and len(bag_cracks) == len(live_f["cracks"]["step"]))
        if bag_complete:
            self.assertEqual(sorted(rep_f["ss"]), sorted(live_f["ss"]))
            for k in live_f["ss"]:
                np.testing.assert_array_equal(rep_f["ss"][k], live_f["ss"][k], err_msg="/stress_strain/%s" % k)
            for k in live_f["cracks"]:
                np.testing.assert_array_equal(rep_f["cracks"][k], live_f["cracks"][k], err_msg="/cracks/%s" % k)
            self.assertEqual(live_f["gaps"], rep_f["gaps"])
            self.assertEqual(set(live_f["gaps"].values()), {0}, "live file has gaps")
            self.assertEqual(max(live_f["ss"]["axial_stress"]) / 1e6, summary["peak_axial_stress_mpa"])
        else:
            # rosbag dropped messages: the bag's are a subset of the live file's, and the replayed logger
            # recorded the bag's seq_no jumps in /gaps
            rospy.logwarn("rosbag_replay: the bag misses messages (%d/%d stress_strain, %d/%d cracks): compared "
                          "the replay with the bag only", len(bag_ss), len(live_f["ss"]["step"]), len(bag_cracks),
                          len(live_f["cracks"]["step"]))
            self.assertTrue(set(int(m.seq_no) for m in bag_ss) <= set(live_f["ss"]["seq_no"].tolist()))
            self.assertEqual(set(live_f["gaps"].values()), {0}, "live file has gaps")
        rospy.loginfo("rosbag_replay: %d samples, %d cracks; bag complete: %s; %.1f s", n, len(bag_cracks),
                      bag_complete, time.monotonic() - t0)


if __name__ == "__main__":
    rospy.init_node("test_rosbag_replay")
    rostest.rosrun("pcc_lab", "rosbag_replay", RosbagReplay)
