#!/usr/bin/python3
"""data_logger_node: writes one HDF5 file per test of the pcc_lab virtual rock lab.

Subscribes to everything the lab publishes (stress_strain, cracks, crack_counts, lab_status, test_info,
summary, porosity, creep, load_frame/status, load_frame/protocol) and writes one HDF5 file per test with h5py,
laid out like the CLI's biaxial result file (src/core/io/hdf5_io.cpp write_header / write_record /
write_cracks, src/core/io/hdf5_io.cpp write_result): root attributes, /stress_strain, /cracks, /summary, plus
/porosity, /status, /crack_counts, /load_frame and /gaps. docs/ros.md describes the layout.

Private parameters:
  ~output_dir    folder of the files (default ~/pcc_lab_results; created)
  ~test_name     base name: <output_dir>/<test_name>.h5, a second test of the same run <test_name>_2.h5,
                 ...; '' (default): <output_dir>/test_<test_id>_<UTC time>.h5
  ~flush_period  [s] buffered rows are appended and the file flushed this often (default 0.5; <= 1)
  ~close_grace   [s] after the summary (or a done/error phase) the file stays open this long for
                 messages still in flight on other topics, then it is closed (default 2.0)
  ~final_state   at the summary, copy the sample's final state (/particles, /bonds, /walls, /flaws) in
                 through pcc_sim_node's save_sample (default true; needs output_dir = the node's ~files_dir)
  ~startup_wait  [s] the first batch is processed this long after subscribing, so that latched
                 messages of an already finished test are recognised and not logged (default 1.0)

A test starts when test_info arrives with a new test_id, or when the first stress_strain of a new test
arrives (seq_no 0, or any message with no file open). The file is closed (its path logged) after the
summary, when a new test starts, when the sample changes, and on shutdown.

Callbacks only append to an in-memory queue; a writer thread appends the rows to resizable chunked
datasets and flushes the file every ~flush_period, so a SIGKILLed logger leaves a readable file holding
everything up to its last flush. Contents come from the messages only (header stamps, never the wall
clock), so playing a rosbag of the topics into the logger gives the same datasets.
"""
import collections
import datetime
import json
import os
import sys
import threading
import time

import rospy
from std_msgs.msg import String

from pcc_lab.logfile import LAYOUT, SAMPLE_GROUPS, LogFile, LogWriteError, fixed, fnum  # noqa: F401
from pcc_lab.logfile import crack_problem, info_problem, ss_problem
from pcc_lab.paths import check_file_name
from pcc_lab.msg import CrackCounts, CrackEventArray, CreepSample, LabStatus, Porosity, StressStrain

from pcc_lab.phases import OVER, RUNNING  # noqa: E402,F401


def hstamp(header):
    return header.stamp.secs + 1e-9 * header.stamp.nsecs


class DataLogger(object):
    def __init__(self):
        self.output_dir = os.path.expanduser(rospy.get_param("~output_dir", "~/pcc_lab_results") or
                                             "~/pcc_lab_results")
        self.test_name = str(rospy.get_param("~test_name", "") or "")
        if self.test_name:
            check_file_name(self.test_name, "data_logger ~test_name")  # never a path out of output_dir
        self.flush_period = min(1.0, max(0.01, float(rospy.get_param("~flush_period", 0.5))))
        self.close_grace = max(0.0, float(rospy.get_param("~close_grace", 2.0)))
        # the sample's final state (/particles, /bonds, ...) from pcc_sim_node's save_sample at the summary
        self.final_state = bool(rospy.get_param("~final_state", True))
        self.startup_wait = max(0.0, float(rospy.get_param("~startup_wait", 1.0)))
        os.makedirs(self.output_dir, exist_ok=True)

        self.q = collections.deque()      # (kind, msg, arrival ROS time); callbacks only append
        self.lock = threading.Lock()      # file operations (writer thread vs shutdown)
        self.stop = threading.Event()

        # writer-thread state
        self.log = None                   # the open LogFile (pcc_lab.logfile)
        self.path = None
        self.closing_at = None            # monotonic deadline once the test is over
        self.close_reason = "summary"
        self.pending = {g: [] for g in SAMPLE_GROUPS}  # sample-level rows before a test file opens
        self.ss_expected = None
        self.crack_expected = None
        self.finished_ids = set()         # tests known to be over (summary / done status)
        self.logged_ids = set()           # tests that had a file in this run
        self.files = 0                    # files opened in this run (~test_name suffixes)
        self.protocol = ""
        self.last_phase = None
        self.last_status = None           # content of the last stored status / crack_counts row
        self.last_counts = None
        self.last_status_test_id = None
        self.first_batch = True
        self.batch_skip = set()           # tests the lookahead of the current batch found over
        self.written = []                 # closed file paths
        self.failed_ids = set()           # tests whose file could not be written (disk full): not reopened
        self.pub_status = rospy.Publisher("~status", String, queue_size=10, latch=True)
        self.rows = collections.Counter()   # rows stored per table (this run), for /diagnostics
        self.setup_diagnostics()

        sub = lambda topic, typ, kind: rospy.Subscriber(  # noqa: E731
            topic, typ, lambda m, k=kind: self.q.append((k, m, rospy.get_rostime())),
            queue_size=None, buff_size=1 << 22, tcp_nodelay=True)
        self.subs = [
            sub("stress_strain", StressStrain, "ss"),
            sub("cracks", CrackEventArray, "cracks"),
            sub("crack_counts", CrackCounts, "counts"),
            sub("lab_status", LabStatus, "status"),
            sub("test_info", String, "info"),
            sub("summary", String, "summary"),
            sub("porosity", Porosity, "porosity"),
            sub("creep", CreepSample, "creep"),
            sub("load_frame/status", String, "lf_status"),
            sub("load_frame/protocol", String, "lf_protocol"),
        ]
        self.t0 = time.monotonic()
        self.thread = threading.Thread(target=self.loop, name="data_logger_writer", daemon=True)
        self.thread.start()
        rospy.on_shutdown(self.shutdown)
        rospy.loginfo("data_logger: writing to %s (flush every %.2f s)", self.output_dir, self.flush_period)

    # -------------------------------------------------------------------------------- writer loop
    def loop(self):
        while not self.stop.wait(self.flush_period):
            if self.first_batch and time.monotonic() - self.t0 < self.startup_wait:
                continue
            try:
                with self.lock:
                    self.process()
            except Exception as e:  # keep logging whatever happens to one batch
                rospy.logerr("data_logger: %s: %s", type(e).__name__, e)
        try:
            with self.lock:
                self.process()
                self.close("shutdown")
        except Exception as e:
            rospy.logerr("data_logger: at shutdown: %s: %s", type(e).__name__, e)

    def shutdown(self):
        self.stop.set()
        self.thread.join(timeout=20.0)

    def process(self):
        n = len(self.q)
        batch = [self.q.popleft() for _ in range(n)]
        self.lookahead(batch, self.first_batch)
        self.first_batch = False
        for kind, msg, rt in batch:
            try:
                getattr(self, "on_" + kind)(msg, rt)
            except Exception as e:  # one bad message must not cost the rest of the batch
                rospy.logerr("data_logger: %s message: %s: %s", kind, type(e).__name__, e)
        if self.log is not None:
            try:
                self.log.flush()
            except LogWriteError as e:
                self.write_failed(str(e))
                return
            if self.closing_at is not None and time.monotonic() >= self.closing_at:
                self.close(self.close_reason)

    def lookahead(self, batch, first):
        """Latched messages of a test that was over before the logger started: do not log it.

        In the first batch (after ~startup_wait) a summary or a done/error status marks its test as over.
        In any batch, test_info and the summary (or done/error status) of one test with no stress_strain
        at all in the batch are the latched messages of a finished test, e.g. at the start of a rosbag.
        """
        over, infos, has_ss = set(), set(), False
        for kind, msg, _ in batch:
            if kind == "summary":
                tid = self.parse(msg).get("test_id")
                if tid is not None:
                    over.add(int(tid))
            elif kind == "status" and msg.phase in OVER:
                over.add(int(msg.test_id))
            elif kind == "info":
                tid = self.parse(msg).get("test_id")
                if tid is not None:
                    infos.add(int(tid))
            elif kind == "ss":
                has_ss = True
        skip = over if first else (over & infos if not has_ss else set())
        if first and has_ss and infos:
            # a test that ended within the logger's first batch: its stress_strain is here, log it
            skip.discard(max(infos))
        if self.log is not None:
            skip.discard(self.log.test_id)
        self.batch_skip = set(skip)
        skip -= self.finished_ids
        if skip:
            self.finished_ids |= skip
            rospy.loginfo("data_logger: test(s) %s were over before the logger saw them (latched messages): "
                          "not logged", sorted(skip))

    # -------------------------------------------------------------------------------- files
    def file_path(self, tid):
        self.files += 1
        # the name the test's load frame asked for (~next_test_name, set per case by a pool's load frame:
        # issue 31, the pool's files were only test_<id>_<UTC>.h5), taken once
        nxt = str(rospy.get_param("~next_test_name", "") or "").strip()
        if nxt:
            try:
                rospy.delete_param("~next_test_name")
            except KeyError:
                pass
            try:
                check_file_name(nxt, "data_logger ~next_test_name")
            except ValueError as e:
                rospy.logwarn("data_logger: %s: not used", e)
                nxt = ""
        if nxt:
            base = nxt  # as ~test_name: a rerun of the case (a retry) replaces its earlier file
        elif self.test_name:
            base = self.test_name if self.files == 1 else "%s_%d" % (self.test_name, self.files)
        else:
            utc = datetime.datetime.utcnow().strftime("%Y%m%dT%H%M%SZ")
            base = "test_%s_%s" % (tid if tid is not None else "unknown", utc)
            k = 2
            while os.path.exists(os.path.join(self.output_dir, base + ".h5")):
                base = "test_%s_%s_%d" % (tid if tid is not None else "unknown", utc, k)
                k += 1
        return os.path.join(self.output_dir, base + ".h5")

    def open(self, tid, info):
        self.path = self.file_path(tid)
        self.pub_status.publish(String(data="writing " + self.path))
        if os.path.exists(self.path):
            rospy.logwarn("data_logger: overwriting %s", self.path)
        self.log = LogFile(self.path, tid, info, self.protocol)
        self.closing_at = None
        self.ss_expected = 0
        if tid is not None:
            self.logged_ids.add(tid)
        # the sample's history since it was made (corrosion cracks, porosity, status) belongs to the test
        for g, rows in self.pending.items():
            self.log.extend(g, rows)
        self.pending = {g: [] for g in SAMPLE_GROUPS}
        try:
            self.log.flush()
        except LogWriteError as e:
            self.write_failed(str(e))
            return
        rospy.loginfo("data_logger: test %s -> %s", tid, self.path)

    def close(self, reason):
        if self.log is None:
            return
        try:
            counts = self.log.close(reason, self.protocol)
        except (OSError, RuntimeError, ValueError) as e:
            self.write_failed("closing: %s" % e)
            return
        self.log = None
        self.closing_at = None
        self.written.append(self.path)
        rospy.loginfo("data_logger: closed %s (%s): %d stress_strain rows, %d cracks, %d porosity, %d gaps",
                      self.path, reason, counts["stress_strain"], counts["cracks"], counts["porosity"],
                      counts["gaps"])

    def start_closing(self, reason):
        if self.log is not None:
            if self.closing_at is None or reason == "summary":
                self.close_reason = reason
            self.closing_at = time.monotonic() + self.close_grace

    def setup_diagnostics(self):
        """/diagnostics (diagnostic_updater, issue 31): the open file, rows per table, the queue depth, the
        seq_no gaps (dropped messages), the files that failed, and the free space of output_dir."""
        import diagnostic_updater
        from diagnostic_msgs.msg import DiagnosticStatus
        self.diag = diagnostic_updater.Updater()
        self.diag.setHardwareID("pcc_lab data_logger " + rospy.get_namespace())

        def task(st):
            try:
                v = os.statvfs(self.output_dir)
                free = v.f_bavail * v.f_frsize
            except OSError:
                free = -1
            gaps = self.rows.get("gaps", 0)
            level = DiagnosticStatus.ERROR if self.failed_ids or 0 <= free < 1e8 else \
                DiagnosticStatus.WARN if gaps or 0 <= free < 1e9 else DiagnosticStatus.OK
            st.summary(level, "write errors" if self.failed_ids else "messages lost" if gaps else
                       "little free space" if 0 <= free < 1e9 else ("logging" if self.log is not None else "waiting for a test"))
            st.add("file", self.path or "")
            st.add("queue_depth", len(self.q))
            for g in ("stress_strain", "cracks", "porosity", "gaps"):
                st.add("rows_" + g, self.rows.get(g, 0))
            st.add("dropped_messages", gaps)
            st.add("files_written", len(self.written))
            st.add("files_failed", len(self.failed_ids))
            st.add("free_bytes", free)
            return st
        self.diag.add("data_logger", task)
        self.diag_timer = rospy.Timer(rospy.Duration(1.0), lambda _e: self.diag.update())

    def add(self, group, row):
        self.rows[group] += 1
        if self.log is not None:
            self.log.add(group, row)
        else:
            self.pending[group].append(row)

    def gap(self, topic, expected, got, stamp):
        rospy.logwarn("data_logger: %s seq_no gap: expected %d, got %d (%s)", topic, expected, got,
                      "%d lost" % (got - expected) if got > expected else "repeat/reordered")
        self.add("gaps", (stamp, fixed(topic, 32), expected, got))

    @staticmethod
    def parse(msg):
        try:
            j = json.loads(msg.data)
            return j if isinstance(j, dict) else {}
        except ValueError:
            rospy.logwarn("data_logger: not JSON: %.80s", msg.data)
            return {}

    # -------------------------------------------------------------------------------- handlers
    def write_failed(self, why):
        """The disk is full (or the file went away): keep what was flushed, mark the file incomplete, release
        it, say so on ~status and the log; the rest of this test is not written (no retry every second)."""
        path = self.path
        self.failed_ids.update({self.log.test_id, self.last_status_test_id} - {None})
        self.log.abandon("write_error: " + why)
        self.log = None
        self.closing_at = None
        self.written.append(path)
        msg = "error: %s; the rows flushed before are kept in %s (marked complete = 0)" % (why, path)
        rospy.logerr("data_logger: %s", msg)
        self.pub_status.publish(String(data=msg))

    def malformed(self, topic, why):
        """A message the lab did not send (garbage on an input topic): a warning, never a file."""
        rospy.logwarn_throttle(5.0, "data_logger: ignored a malformed %s message: %s" % (topic, why))

    def on_info(self, msg, rt):
        info = self.parse(msg)
        why = info_problem(info) or ("" if info.get("program", "pcc_lab") == "pcc_lab" else "not from pcc_lab")
        if why:
            return self.malformed("test_info", why)
        tid = info.get("test_id")
        tid = int(tid) if tid is not None else None
        if tid is not None and tid in self.finished_ids:
            return
        if self.log is not None and self.log.test_id == tid:
            if not self.log.has_info:
                self.log.write_info(info)
            return
        if self.log is not None and self.log.test_id is not None and tid is not None and tid < self.log.test_id:
            return  # stale
        if tid is not None and tid in self.logged_ids:
            return  # repeated latched message of a test already logged
        if self.log is not None and not self.log.has_info:
            # the file was opened by the test's first stress_strain (test_info came late or was missed)
            self.log.set_test_id(tid)
            if tid is not None:
                self.logged_ids.add(tid)
            self.log.write_info(info)
            return
        self.close("new_test")
        self.open(tid, info)

    def on_ss(self, m, rt):
        why = ss_problem(m)
        if why:
            return self.malformed("stress_strain", why)
        seq = int(m.seq_no)
        stamp = hstamp(m.header)
        rows = self.log.rows("stress_strain") if self.log else 0
        if self.log is None:
            if seq != 0 and self.ss_expected is not None and seq == self.ss_expected:
                rospy.logwarn("data_logger: stress_strain seq_no %d arrived after its test's file was closed: "
                              "dropped (raise ~close_grace)", seq)
                self.ss_expected = seq + 1
                return
            if self.last_status_test_id in self.failed_ids:
                return  # its file failed (disk full): the rest of the test is not written
            self.open(self.guess_test_id(), None)
        elif seq == 0 and rows > 0:
            self.close("new_test")
            self.open(self.guess_test_id(), None)
        if self.log is None:
            return  # the file could not be created
        if seq != self.ss_expected:
            self.gap("stress_strain", self.ss_expected, seq, stamp)
        self.ss_expected = seq + 1
        self.rows["stress_strain"] += 1
        self.log.add("stress_strain", (
            m.step, m.time, m.axial_strain, m.lateral_strain, m.volumetric_strain, m.axial_stress,
            m.lateral_stress, m.deviatoric_stress, m.tensile_cracks, m.shear_cracks, seq, stamp))

    def guess_test_id(self):
        tid = self.last_status_test_id
        if tid is None or tid in self.logged_ids:
            tid = (max(self.logged_ids) + 1) if self.logged_ids else tid
        return tid

    def on_cracks(self, a, rt):
        """One pcc_lab/CrackEventArray: its events in order (one array per worker step of the sim)."""
        for m in a.events:
            self.on_crack(m, rt)

    def on_crack(self, m, rt):
        why = crack_problem(m)
        if why:
            return self.malformed("cracks", why)
        seq = int(m.seq_no)
        stamp = hstamp(m.header)
        if self.crack_expected is not None and seq != self.crack_expected and seq != 0:
            self.gap("cracks", self.crack_expected, seq, stamp)
        self.crack_expected = seq + 1
        self.add("cracks", (m.step, m.time, m.axial_strain, m.axial_stress, m.x, m.y, m.orientation, m.size,
                            m.mode, m.bond_id, m.cause, seq, stamp))

    def on_counts(self, m, rt):
        key = (m.tensile, m.shear, m.corrosion, m.total, m.bonds, m.intact_bonds)
        if key == self.last_counts:
            return  # published every 100 cycles: store changes only
        self.last_counts = key
        self.add("crack_counts", (hstamp(m.header),) + key)

    def on_status(self, m, rt):
        prev, phase = self.last_phase, m.phase
        self.last_phase = phase
        if self.last_status_test_id is not None and int(m.test_id) < self.last_status_test_id:
            # test ids went back: the simulation node was restarted (or a rosbag is played): ids are new again
            rospy.loginfo("data_logger: lab test_id went back from %d to %d: simulation node restarted",
                          self.last_status_test_id, m.test_id)
            self.logged_ids.clear()
            self.finished_ids = set(self.batch_skip)
        self.last_status_test_id = int(m.test_id)
        if phase != prev:
            new_sample = phase in (LabStatus.IDLE, LabStatus.GENESIS) or (
                phase == LabStatus.SAMPLE_READY and prev not in (None, LabStatus.CORRODING, LabStatus.SAMPLE_READY,
                                                                 LabStatus.IDLE, LabStatus.GENESIS))
            if new_sample:
                if self.log is not None:
                    self.close("sample_changed" if self.closing_at is None else self.close_reason)
                self.pending = {g: [] for g in SAMPLE_GROUPS}  # a new sample (or none): drop the old history
            if phase in OVER and self.log is not None and \
                    (self.log.test_id is None or self.log.test_id == int(m.test_id)):
                self.start_closing(phase)
        key = (fixed(phase, 16), fixed(m.message, 256), m.progress, m.step, m.test_id, m.axial_strain,
               m.axial_stress, m.lateral_stress)
        if key == self.last_status:
            return  # republished every status_period: store changes only
        self.last_status = key
        self.add("status", (hstamp(m.header),) + key)

    def save_state(self, j):
        """The sample's final state into the file (one result format with the CLI): pcc_sim_node's
        save_sample writes it to a hidden file in output_dir (which must be the node's ~files_dir, as
        lab.launch sets), copied in at once, before the lab can move on to another sample."""
        if not self.final_state or self.log is None:
            return
        tmp = os.path.join(self.output_dir, ".%s.final_state.h5" % os.path.splitext(os.path.basename(self.path))[0])
        why = ""
        try:
            from pcc_lab.srv import SampleFile
            rospy.wait_for_service("save_sample", timeout=2.0)
            rs = rospy.ServiceProxy("save_sample", SampleFile)(tmp)
            why = "" if rs.success else "save_sample: " + rs.message
            if not why:
                why = self.log.add_state(tmp, j)
        except (rospy.ROSException, rospy.ServiceException, OSError, ValueError, KeyError) as e:
            why = str(e)
        finally:
            try:
                os.remove(tmp)
            except OSError:
                pass
        if why:
            rospy.logwarn("data_logger: no final sample state in %s: %s", self.path, why)

    def on_summary(self, msg, rt):
        j = self.parse(msg)
        why = info_problem(j)
        if why:
            return self.malformed("summary", why)
        tid = j.get("test_id")
        tid = int(tid) if tid is not None else None
        if self.log is not None and (tid is None or self.log.test_id is None or tid == self.log.test_id):
            self.log.write_summary(j, msg.data)
            self.save_state(j)
            self.start_closing("summary")
        elif tid is not None:
            self.finished_ids.add(tid)

    def on_porosity(self, m, rt):
        self.add("porosity", (hstamp(m.header), fixed(m.source, 16), fixed(m.solution, 32), m.days, m.porosity,
                              m.reference_porosity, m.damage, m.bond_damage))

    def on_creep(self, m, rt):
        # the held load's strain against simulated time (lab/creep.hpp), in the schema's column order
        self.add("creep", (m.step, m.days, m.axial_strain, m.creep_strain, m.lateral_strain, m.axial_stress,
                           m.lateral_stress, m.mean_damage, m.broken_bonds, m.chemical_step, m.equilibrium_cycles,
                           m.seq_no, hstamp(m.header)))

    def on_lf_status(self, m, rt):
        self.add("load_frame", (rt.to_sec(), fixed(m.data, 1024)))

    def on_lf_protocol(self, m, rt):
        self.protocol = m.data
        if self.log is not None:
            self.log.set_protocol(m.data)


def main():
    rospy.init_node("data_logger")
    try:
        DataLogger()
    except ValueError as e:  # a bad parameter: say which and stop (a required node takes the launch down)
        rospy.logfatal("data_logger: %s", e)
        sys.exit(2)
    rospy.spin()


if __name__ == "__main__":
    main()
