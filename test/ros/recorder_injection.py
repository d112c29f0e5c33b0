#!/usr/bin/python3
"""No launch argument reaches a shell (issue: command injection through output_dir).

  test/ros/run_with_ros.sh BUILD_DIR /usr/bin/python3 test/ros/recorder_injection.py   (CTest: ros_recorder_injection)

1. Static: no launch file of the package puts an $(arg ...) inside a launch-prefix (nor a shell at all).
2. Live: triaxial_test.launch record:=true with an output_dir holding apostrophes, quotes, backticks and
   ';' records its bag inside that very folder, and the would-be injected command never runs. A test_name
   that is not a plain file name (../x) records nothing and the recorder says why.
Last line: "N passed, M failed"; exit 0 only if nothing failed.
"""
import glob
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PKG = os.path.dirname(os.path.dirname(HERE))
TINY = "sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5"
results = {"passed": 0, "failed": 0}


def check(name, cond, detail=""):
    results["passed" if cond else "failed"] += 1
    print(("PASS " if cond else "FAIL ") + name + ("" if cond else "  [%s]" % detail), flush=True)


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def launch(args, timeout=240):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port)
    cmd = ["roslaunch", "-p", str(port), "pcc_lab", "triaxial_test.launch", "logger:=false", "nmr:=false",
           "plot:=false", "threads:=1", "overrides:=" + TINY] + args
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout, env=env)


def main():
    bad = []
    for f in glob.glob(os.path.join(PKG, "launch", "*.launch")):
        for m in re.finditer(r'launch-prefix\s*=\s*"([^"]*)"', open(f).read()):
            if "$(arg" in m.group(1) or re.search(r"\b(bash|sh)\b", m.group(1)):
                bad.append("%s: launch-prefix=%r" % (os.path.basename(f), m.group(1)))
    check("no launch-prefix holds an $(arg ...) or a shell", not bad, "; ".join(bad))

    tmp = tempfile.mkdtemp(prefix="recorder_injection_")
    try:
        marker = os.path.join(tmp, "INJECTED")
        # quotes, ';' and backticks (roslaunch itself refuses $(...) in an arg value: not a substitution it knows)
        weird = os.path.join(tmp, "Bob's \"run\" ; touch %s ; `touch %s` '" % (marker, marker))
        p = launch(["record:=true", "output_dir:=" + weird, "test_name:=inj"])
        check("record:=true with a hostile output_dir: roslaunch exits 0", p.returncode == 0, p.stdout[-1500:])
        check("the bag is recorded inside the folder of that very name", os.path.isfile(os.path.join(weird, "inj.bag")),
              str(os.listdir(tmp)))
        time.sleep(0.5)
        check("the injected command never ran", not os.path.exists(marker), str(os.listdir(tmp)))
        p = launch(["record:=true", "output_dir:=" + tmp, "test_name:=../escaped"], timeout=240)
        check("test_name ../escaped: no bag outside output_dir", not os.path.exists(os.path.join(os.path.dirname(tmp), "escaped.bag")))
        check("test_name ../escaped: no bag in output_dir either", not glob.glob(os.path.join(tmp, "*escaped*")))
        check("test_name ../escaped: no result file outside output_dir",
              not glob.glob(os.path.join(os.path.dirname(tmp), "escaped.*")))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("%d passed, %d failed" % (results["passed"], results["failed"]))
    return 0 if results["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
