#!/usr/bin/python3
"""The core's layers (docs/architecture.md): base < engine < pcc < lab < io < jobs. Every header sits in
include/pcc_lab/<layer>/ and every source in src/core/<layer>/; an #include "pcc_lab/<layer>/..." only points
to the same layer or one below. Exits 1 naming each include that points up or each file outside a layer."""
import os
import re
import sys

LAYERS = ["base", "engine", "pcc", "lab", "io", "jobs"]
ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
INC = re.compile(r'^\s*#\s*include\s+"pcc_lab/([a-z_]+)/[a-z_0-9]+\.hpp"', re.M)


def main():
    bad = []
    checked = 0
    for top in ("include/pcc_lab", "src/core"):
        base = os.path.join(ROOT, top)
        for dirpath, _, files in os.walk(base):
            rel = os.path.relpath(dirpath, base)
            for f in files:
                if not f.endswith((".hpp", ".cpp", ".h")):
                    continue
                path = os.path.join(top, rel, f) if rel != "." else os.path.join(top, f)
                layer = rel.split(os.sep)[0]
                if layer not in LAYERS:
                    bad.append("%s: not in a layer folder (%s)" % (path, ", ".join(LAYERS)))
                    continue
                checked += 1
                with open(os.path.join(ROOT, path)) as fh:
                    text = fh.read()
                for m in INC.finditer(text):
                    to = m.group(1)
                    if to not in LAYERS:
                        bad.append("%s: includes unknown layer '%s'" % (path, to))
                    elif LAYERS.index(to) > LAYERS.index(layer):
                        bad.append("%s (%s) includes pcc_lab/%s/...: an include must point down" % (path, layer, to))
    for b in bad:
        print("check_layers: " + b)
    print("check_layers: %d files, %d problems" % (checked, len(bad)))
    return 1 if bad or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
