#!/usr/bin/python3
"""bag_recorder: start `rosbag record` for one test without a shell line.

Private parameters: ~output_dir (folder, created if missing), ~test_name (a plain file name: letters,
digits, '.', '_', '-'; the bag is <output_dir>/<test_name>.bag), ~topics (list of topic names).
The node validates both, creates the folder, then replaces itself by `rosbag record -O BAG TOPICS...`
with an argument list (os.execvp): no argument is ever pasted into a shell line, so an output folder
such as "Bob's run" works and one such as "x' ; rm -rf ~ '" is just a folder name. ROS remapping
arguments (__name:=..., __log:=...) are passed on, so the recorder keeps its node name.
"""
import os
import re
import sys

import rosgraph

NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9._-]*$")


def fail(msg):
    sys.stderr.write("bag_recorder: " + msg + "\n")
    return 2


def main():
    # the node's name and namespace as roslaunch gives them (__name:=, __ns:= or ROS_NAMESPACE); the
    # parameters are read from the master without registering a node (rosbag registers as this name)
    name = "recorder"
    ns = os.environ.get("ROS_NAMESPACE", "/")
    for a in sys.argv[1:]:
        if a.startswith("__name:="):
            name = a.split(":=", 1)[1]
        elif a.startswith("__ns:="):
            ns = a.split(":=", 1)[1]
    private = rosgraph.names.ns_join(rosgraph.names.make_global_ns(ns), name)
    master = rosgraph.Master("/bag_recorder_setup")
    try:
        out_dir = str(master.getParam(private + "/output_dir"))
        test_name = str(master.getParam(private + "/test_name"))
        topics = master.getParam(private + "/topics")
    except Exception as e:  # noqa: BLE001 (missing parameter or no master)
        return fail("cannot read the parameters of %s: %s" % (private, e))
    if not NAME.match(test_name) or len(test_name) > 200:
        return fail("test_name %r is not a plain file name (letters, digits, '.', '_', '-')" % test_name)
    if not isinstance(topics, list) or not topics or not all(isinstance(t, str) and t for t in topics):
        return fail("~topics must be a non-empty list of topic names")
    out_dir = os.path.abspath(os.path.expanduser(out_dir))
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        return fail("cannot create output_dir %r: %s" % (out_dir, e))
    bag = os.path.join(out_dir, test_name + ".bag")
    remap = [a for a in sys.argv[1:] if ":=" in a]
    sys.stderr.write("bag_recorder: recording %d topics to %s\n" % (len(topics), bag))
    os.execvp("rosbag", ["rosbag", "record", "-O", bag] + list(topics) + remap)  # no shell


if __name__ == "__main__":
    sys.exit(main())
