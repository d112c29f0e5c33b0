#!/usr/bin/python3
"""nmr_probe_node: the virtual NMR probe of the pcc_lab virtual rock lab.

Watches lab_status and calls pcc_sim_node's measure_porosity service
  - when a sample becomes ready (phase sample_ready reached from any phase but corroding: the
    uncorroded reference of a new sample),
  - during corrosion every ~interval seconds (0, the default: no measurements during corrosion),
  - after corrosion (phase back to sample_ready after corroding),
and publishes each measurement (pcc_lab/Porosity, source "dem") on `porosity`.

It keeps every series it has seen, one per (source, solution), and once a series has at least 3
distinct immersion times, counting the untouched state t = 0, D = 0 that is always included, it fits
the damage law of the paper's Eq. 2, D = a1*t^2 + a2*t + c (t in days; pcc::fit_damage_law through
`pcc_lab nmr`, pcc_lab.nmr), and publishes the fit as JSON (std_msgs/String, latched) on
`porosity_fit`.

Lab data replay: with ~replay_table2 true the rows of Table 2 (data/table2_nmr_porosity.csv of the
package) are published on `porosity` as source "lab_table2" (porosity = corroded fraction, reference =
initial fraction, damage = Eq. 1 (n - n0)/(1 - n0)) ~replay_delay seconds after start; the service
`~replay` (std_srvs/Trigger) publishes them again at any time.

Private parameters:
  ~interval            [s] measurement period during corrosion (default 0: only before and after)
  ~replay_table2       publish the Table 2 rows at start (default false)
  ~replay_delay        [s] pause before that replay, so that subscribers connect (default 1.0)
  ~table2_file         CSV file to replay ('' = <pcc_lab>/data/table2_nmr_porosity.csv)
  ~pixel_size          [m] probe pixel size passed to measure_porosity (0 = the node's default)
  ~surface_relaxivity  [m/s] rho2 passed to measure_porosity (0 = the node's default)
  ~service             name of the sim node's service (default measure_porosity)
  ~service_timeout     [s] longest wait for a measurement (default 120)
"""
import json
import math
import queue
import threading

import rospy
from std_msgs.msg import String
from pcc_lab import nmr  # Eq. 1, the Table 2 reader and the Eq. 2 fit: the core's, via `pcc_lab nmr`
from pcc_lab.compat import Trigger, TriggerResponse

from pcc_lab.msg import PorosityFit  # noqa: E402
from pcc_lab.msg import LabStatus, Porosity
from pcc_lab.srv import MeasurePorosity, MeasurePorosityRequest


class NmrProbe(object):
    def __init__(self):
        self.interval = float(rospy.get_param("~interval", 0.0))
        self.replay_table2 = bool(rospy.get_param("~replay_table2", False))
        self.frame_id = str(rospy.get_param("~frame_id", "sample"))  # of the replayed Table 2 points (lab.launch: the lab's)
        self.replay_delay = float(rospy.get_param("~replay_delay", 1.0))
        self.table2_file = str(rospy.get_param("~table2_file", "") or "")
        self.pixel_size = float(rospy.get_param("~pixel_size", 0.0))
        self.relaxivity = float(rospy.get_param("~surface_relaxivity", 0.0))
        self.service_name = str(rospy.get_param("~service", "measure_porosity"))
        self.service_timeout = float(rospy.get_param("~service_timeout", 120.0))

        self.pub = rospy.Publisher("porosity", Porosity, queue_size=100)
        self.pub_fit = rospy.Publisher("porosity_fit", String, queue_size=20, latch=True)
        self.pub_fit_typed = rospy.Publisher("porosity_fit_typed", PorosityFit, queue_size=20, latch=True)
        self.lock = threading.Lock()
        self.series = {}          # (source, solution) -> [(days, n0, n)]
        self.measurements = []    # every Porosity message published, in order
        self.phase = None
        self.requests = queue.Queue()
        self.in_flight = threading.Event()
        self.timer = None
        self.worker = threading.Thread(target=self.work, name="nmr_probe_worker", daemon=True)
        self.worker.start()
        self.srv = rospy.Service("~replay", Trigger, self.on_replay)
        self.sub = rospy.Subscriber("lab_status", LabStatus, self.on_status, queue_size=50)
        if self.replay_table2:
            threading.Timer(max(0.0, self.replay_delay), self.replay_quiet).start()
        rospy.loginfo("nmr_probe: interval %.3g s, replay_table2 %s", self.interval, self.replay_table2)

    # ------------------------------------------------------------------ lab status -> measurements
    def on_status(self, m):
        prev, phase = self.phase, m.phase
        if phase == prev:
            return
        self.phase = phase
        if phase == LabStatus.SAMPLE_READY:
            self.request("after_corrosion" if prev == LabStatus.CORRODING else "reference")
        if phase == LabStatus.CORRODING and self.interval > 0:
            self.timer = rospy.Timer(rospy.Duration(self.interval), lambda e: self.request("during_corrosion", True))
        elif prev == LabStatus.CORRODING and self.timer is not None:
            self.timer.shutdown()
            self.timer = None

    def request(self, why, skip_if_busy=False):
        if skip_if_busy and (self.in_flight.is_set() or not self.requests.empty()):
            return
        self.requests.put(why)

    def work(self):
        proxy = None
        while not rospy.is_shutdown():
            try:
                why = self.requests.get(timeout=0.2)
            except queue.Empty:
                continue
            self.in_flight.set()
            try:
                if proxy is None:
                    rospy.wait_for_service(self.service_name, timeout=self.service_timeout)
                    proxy = rospy.ServiceProxy(self.service_name, MeasurePorosity)
                rs = proxy(MeasurePorosityRequest(pixel_size=self.pixel_size, surface_relaxivity=self.relaxivity))
                if not rs.success:
                    rospy.logwarn("nmr_probe: %s measurement refused: %s", why, rs.message)
                    continue
                if why == "during_corrosion" and self.phase != LabStatus.CORRODING:
                    # pcc_sim_node runs measure_porosity on its worker thread, which is busy for the whole
                    # corrosion run: the answer comes after it and duplicates the after-corrosion value
                    rospy.logwarn("nmr_probe: a during-corrosion measurement returned after the corrosion ended "
                                  "(the sim node serves it only between runs): dropped")
                    continue
                m = rs.measurement
                if m.header.stamp.is_zero():
                    m.header.stamp = rospy.Time.now()
                rospy.loginfo("nmr_probe: %s: %s %.4g d: porosity %.5f, n0 %.5f, D %.5f, D_p %.4f", why,
                              m.solution, m.days, m.porosity, m.reference_porosity, m.damage, m.bond_damage)
                self.publish(m)
            except (rospy.ServiceException, rospy.ROSException) as e:
                rospy.logwarn("nmr_probe: %s measurement failed: %s", why, e)
                proxy = None
            finally:
                self.in_flight.clear()

    # ------------------------------------------------------------------ series and fit
    def publish(self, m):
        self.pub.publish(m)
        with self.lock:
            self.measurements.append(m)
            if not (m.days > 0 and math.isfinite(m.damage)):
                return  # the reference (t = 0, D = 0) is the anchor point of every fit
            key = (m.source, m.solution)
            pts = self.series.setdefault(key, [])
            pts.append((float(m.days), float(m.reference_porosity), float(m.porosity)))
            fit = nmr.fit_eq2(pts, solution=key[1] or "series")
        if fit is not None:
            fit.update({"law": "D = a1*t^2 + a2*t + c (paper Eq. 2, t in days, D of Eq. 1)",
                        "source": key[0], "solution": key[1], "units": {"a1": "1/d^2", "a2": "1/d", "c": "-"}})
            self.pub_fit.publish(String(data=json.dumps(fit)))
            typed = PorosityFit(source=key[0], solution=key[1], a1=fit["a1"], a2=fit["a2"], c=fit["c"],
                                rms_residual=fit["rms_residual"], max_abs_residual=fit["max_abs_residual"], n=fit["n"],
                                t=list(fit["t"]), D=list(fit["D"]), fitted=list(fit["fitted"]))
            typed.header.stamp = rospy.Time.now()
            typed.header.frame_id = m.header.frame_id
            self.pub_fit_typed.publish(typed)
            rospy.loginfo("nmr_probe: Eq. 2 fit %s/%s: a1 %.5g, a2 %.5g, c %.5g (%d points)", key[0], key[1],
                          fit["a1"], fit["a2"], fit["c"], fit["n"])

    # ------------------------------------------------------------------ Table 2 replay
    def table2_path(self):
        if self.table2_file:
            return self.table2_file
        return nmr.table2_path()

    def replay(self):
        path = self.table2_path()
        rows = nmr.table2_rows(path)
        with self.lock:  # a replay restarts the lab series (no doubled points)
            for key in [k for k in self.series if k[0] == "lab_table2"]:
                del self.series[key]
        for sol, days, n0, n, d_eq1 in rows:
            m = Porosity()
            m.header.stamp = rospy.Time.now()
            m.header.frame_id = self.frame_id
            m.source = "lab_table2"
            m.solution = sol
            m.days = days
            m.porosity = n
            m.reference_porosity = n0
            m.damage = d_eq1
            m.bond_damage = float("nan")
            self.publish(m)
        rospy.loginfo("nmr_probe: replayed %d Table 2 rows from %s", len(rows), path)
        return len(rows), path

    def replay_quiet(self):
        if rospy.is_shutdown():
            return
        try:
            self.replay()
        except (OSError, KeyError, ValueError, RuntimeError) as e:
            rospy.logerr("nmr_probe: Table 2 replay failed: %s", e)

    def on_replay(self, _req):
        try:
            n, path = self.replay()
            return TriggerResponse(success=True, message="published %d Table 2 rows from %s" % (n, path))
        except (OSError, KeyError, ValueError, RuntimeError) as e:
            return TriggerResponse(success=False, message="replay failed: %s" % e)


def main():
    rospy.init_node("nmr_probe")
    NmrProbe()
    rospy.spin()


if __name__ == "__main__":
    main()
