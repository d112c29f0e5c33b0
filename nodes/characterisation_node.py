#!/usr/bin/python3
"""characterisation_node: one condition's characterisation through the lab's services, as a pipeline of
load-frame tests (launch/characterisation.launch). For each seed: ucs, brazilian, direct_tension and the
triaxial series at ~confinements, each run as load_frame_node runs one test (the same LoadFrame class and
protocol); every run's JSON goes to <output_dir>/runs/<case>.json under the name `pcc_lab campaign --matrix
characterisation` gives it (pH3_60d_ucs_seed1, pH3_60d_triaxial10mpa_seed1, ...), so the same summary reads
both: at the end `pcc_lab campaign --matrix characterisation --summary-only --solution S --days D` writes
<output_dir>/characterisation.csv (UCS, tensile strengths, Mohr-Coulomb and Hoek-Brown) and
characterisation_points.csv. A case whose JSON is there is skipped (resumable).

Parameters (besides load_frame_node's protocol keys and parameters, read the same way):
  ~seeds          seeds per test, from the protocol's seed (default 3; seed < 0: 1)
  ~confinements   the triaxial series [Pa], comma-separated (default 5e6,10e6,20e6,30e6)
  ~tests          the standard tests, comma-separated (default ucs,brazilian,direct_tension)
  ~output_dir     the study folder (required)
"""
import json
import os
import subprocess
import sys

import rospy

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import load_frame_node as lfn  # noqa: E402  (the one load frame: its protocol, its test sequence)


def case_name(solution, days, test_type, confinement, seed):
    """The CLI campaign's case name (CampaignCase::name, src/core/jobs/campaign.cpp)."""
    test = "triaxial%gmpa" % (confinement / 1e6) if test_type == "biaxial" else test_type
    return "%s_%gd_%s_seed%d" % (solution, days, test, seed)


def parse_list(name, default, conv):
    raw = str(rospy.get_param("~" + name, default))
    try:
        return [conv(x) for x in raw.replace(" ", "").split(",") if x]
    except ValueError:
        raise lfn.ProtocolError("~%s: expected a comma-separated list, got %r" % (name, raw))


def run_case(protocol, test_type, confinement, seed, out_dir, name):
    p = dict(protocol)
    p.update({"test_type": test_type, "confining_stress": confinement, "seed": seed, "generate": True,
              "sample_file": ""})
    lf = lfn.LoadFrame()
    lf.output_dir = os.path.join(out_dir, "runs")
    lf.test_name = name
    summary = lf.run(p)
    result = dict(summary)
    result.update(lf.record)
    result["case"] = name
    result["test_name"] = name
    result["result"] = "done"
    lf.write_json(result)
    lf.sub.unregister()
    lf.porosity_sub.unregister()
    return result


def main():
    rospy.init_node("characterisation")
    out_dir = str(rospy.get_param("~output_dir", "") or "")
    try:
        if not out_dir:
            raise lfn.ProtocolError("~output_dir is required (the study folder)")
        _, protocol = lfn.load_protocol()
        seeds = int(rospy.get_param("~seeds", 3))
        if seeds < 1:
            raise lfn.ProtocolError("~seeds must be >= 1")
        tests = parse_list("tests", "ucs,brazilian,direct_tension", str)
        for t in tests:
            if t not in ("ucs", "brazilian", "direct_tension"):
                raise lfn.ProtocolError("~tests: %r is not ucs, brazilian or direct_tension" % t)
        confinements = parse_list("confinements", "5e6,10e6,20e6,30e6", float)
        if any(not 0 < c <= 1e9 for c in confinements):
            raise lfn.ProtocolError("~confinements must lie in (0, 1e9] Pa (the ucs is the 0 of the series)")
    except lfn.ProtocolError as e:
        rospy.logerr("characterisation: %s", e)
        return 2
    solution = protocol["solution"] or "air"
    days = 0.0 if solution == "air" else float(protocol["days"])
    first = protocol["seed"] if protocol["seed"] >= 1 else 1
    plan = [(t, 0.0) for t in tests] + [("biaxial", c) for c in confinements]
    cases = [(t, c, first + k) for (t, c) in plan for k in range(seeds)]
    os.makedirs(os.path.join(out_dir, "runs"), exist_ok=True)
    failed = 0
    for i, (t, c, seed) in enumerate(cases):
        if rospy.is_shutdown():
            return 1
        name = case_name(solution, days, t, c, seed)
        if os.path.exists(os.path.join(out_dir, "runs", name + ".json")):
            rospy.loginfo("characterisation: skip %s (done)", name)
            continue
        rospy.loginfo("characterisation: %s (%d/%d)", name, i + 1, len(cases))
        try:
            r = run_case(protocol, t, c, seed, out_dir, name)
            rospy.loginfo("characterisation: %s: peak %.2f MPa", name, r.get("peak_axial_stress_mpa", float("nan")))
        except (lfn.ProtocolError, lfn.TestFailed) as e:
            failed += 1
            rospy.logerr("characterisation: %s failed: %s", name, e)
    cmd = [lfn.find_cli(), "campaign", "--matrix", "characterisation", "--summary-only", "--out", out_dir,
           "--seeds", str(seeds), "--seed", str(first), "--solution", solution, "--days", repr(days)]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, timeout=300)
    if r.returncode != 0:
        rospy.logerr("characterisation: %s: exit %d: %s", " ".join(cmd), r.returncode, r.stderr.strip()[-500:])
        return 1
    rospy.loginfo("characterisation: summary %s", r.stdout.strip())
    with open(os.path.join(out_dir, "characterisation.csv")) as f:
        rospy.loginfo("characterisation:\n%s", f.read())
    return 1 if failed else 0


if __name__ == "__main__":
    code = main()
    rospy.signal_shutdown("characterisation done")
    sys.exit(code)
