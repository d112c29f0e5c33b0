#!/usr/bin/python3
"""CTest package_deps (issue 31): every module the package's Python imports and every tool its scripts run is
declared in package.xml (rosdep keys), so `rosdep install` on a clean machine gives a working lab.

    test/check_package_deps.py SOURCE_DIR

The map below ties what the code uses to the key that provides it; a use without a declared key fails,
naming the file. A new import of a module outside the map fails as well (add it to the map and package.xml).
"""
import ast
import os
import re
import sys
import xml.etree.ElementTree as ET

# Python module -> rosdep key (None: the standard library or this package)
MODULES = {
    "rospy": "rospy", "rosbag": "rosbag", "rosgraph": "rosgraph", "rostopic": "rostopic", "rosservice": "rosservice",
    "roslaunch": "roslaunch", "rospkg": "python3-rospkg", "roslib": "roslib", "rosnode": "rosnode",
    "rostest": "rostest", "rosunit": "rosunit", "actionlib": "actionlib", "actionlib_msgs": "actionlib_msgs",
    "std_msgs": "std_msgs", "std_srvs": "std_srvs", "geometry_msgs": "geometry_msgs", "visualization_msgs": "visualization_msgs",
    "diagnostic_msgs": "diagnostic_msgs", "diagnostic_updater": "diagnostic_updater", "dynamic_reconfigure": "dynamic_reconfigure",
    "tf2_ros": "tf2_ros", "rosgraph_msgs": "rosgraph_msgs",
    "h5py": "python3-h5py", "numpy": "python3-numpy", "yaml": "python3-yaml", "matplotlib": "python3-matplotlib",
    "paramiko": "python3-paramiko", "genpy": "genpy",
}
# what roslaunch needs for <machine> launches over ssh, imported by roslaunch itself, not by us
ALWAYS = ("python3-paramiko",)
# tools run by the scripts -> rosdep key
TOOLS = {"Xvfb": "xvfb", "xvfb-run": "xvfb", "convert": "imagemagick", "import -window": "imagemagick",
         "xdpyinfo": "x11-utils", "rostopic": "rostopic", "rosservice": "rosservice", "rviz": "rviz",
         "sbatch": "slurm-wlm", "rosrun": "rosbash"}
# tools the Python code runs as an argument list (subprocess): the quoted program name -> rosdep key
PY_TOOLS = {"rosrun": "rosbash", "roslaunch": "roslaunch", "rosbag": "rosbag", "rostopic": "rostopic",
            "rosservice": "rosservice", "sbatch": "slurm-wlm"}
STDLIB = set(sys.stdlib_module_names) if hasattr(sys, "stdlib_module_names") else set()


def declared(src):
    root = ET.parse(os.path.join(src, "package.xml")).getroot()
    return {e.text.strip() for e in root if e.tag.endswith("depend") and e.text}


def python_files(src):
    for d in ("nodes", "scripts", "src/pcc_lab"):
        for name in sorted(os.listdir(os.path.join(src, d))):
            p = os.path.join(src, d, name)
            if not os.path.isfile(p):
                continue
            if name.endswith(".py") or open(p, "rb").read(64).startswith(b"#!/usr/bin/python3") or \
                    open(p, "rb").read(64).startswith(b"#!/usr/bin/env python3"):
                yield p


def imports(path):
    tree = ast.parse(open(path).read(), path)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split(".")[0]


def main(src):
    have = declared(src)
    local = {os.path.splitext(f)[0] for d in ("nodes", "scripts") for f in os.listdir(os.path.join(src, d))}
    bad = []
    for p in python_files(src):
        for m in set(imports(p)):
            if m in STDLIB or m in local or m == "pcc_lab":
                continue
            key = MODULES.get(m)
            if key is None:
                bad.append("%s: imports %s, which check_package_deps.py does not know (add it to MODULES)" % (p, m))
            elif key not in have:
                bad.append("%s: imports %s, but package.xml does not declare %s" % (p, m, key))
    for name in sorted(os.listdir(os.path.join(src, "scripts"))):
        p = os.path.join(src, "scripts", name)
        if not (name.endswith(".sh") and os.path.isfile(p)):
            continue
        text = open(p).read()
        for tool, key in TOOLS.items():
            if re.search(r"(^|[\s;|&(])%s\s" % re.escape(tool).replace("\\ ", " "), text, re.M) and key not in have:
                bad.append("%s: runs %s, but package.xml does not declare %s" % (p, tool, key))
    for p in python_files(src):
        text = open(p).read()
        for tool, key in PY_TOOLS.items():
            if re.search(r"\[\s*[\"']%s[\"']" % re.escape(tool), text) and key not in have:
                bad.append("%s: runs %s, but package.xml does not declare %s" % (p, tool, key))
    for key in ALWAYS:
        if key not in have:
            bad.append("package.xml: %s is not declared (roslaunch's remote machines need it)" % key)
    for b in bad:
        print("FAIL " + b)
    print("package_deps: %d problem(s)" % len(bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
