#!/usr/bin/python3
"""Stale-pointer check of the documentation: every relative path a Markdown file names (links and
`code` spans that look like repository paths) must exist, and no document may point outside the
repository (../shared, absolute paths of one machine).

  /usr/bin/python3 test/check_doc_paths.py [REPO]

Checked files: README.md and docs/*.md (the generated docs/results/*.md are checked too). A path counts
when it has a '/' and a file extension or a trailing '/', with no placeholder (<, >, *, $, {, ~, ...).
It is looked up relative to the repository root and to the file's folder. Exit 0 when nothing is stale.
"""
import os
import re
import sys

EXT = re.compile(r"\.(md|csv|png|json|yaml|yml|py|sh|cpp|hpp|h|txt|launch|rviz|msg|srv|xml|h5|bag)$")
PLACEHOLDER = re.compile(r"[<>*${}~|]|\.\.\.|XXX|\bN\b")


# The one input that lives outside the repository on purpose: the peer benchmark case, a folder given to
# `pcc_lab bench --case` / `scripts/bench_peers.sh --case` (docs/benchmark.md names its files).
BENCH_CASE = ("../shared/bench/peer-2d-bonded", "shared/bench/peer-2d-bonded", "lammps/", "esys/", "yade/")


def candidates(text):
    for m in re.finditer(r"\]\(([^)\s]+)\)", text):  # [text](path)
        yield m.group(1)
    for m in re.finditer(r"`([^`\n]+)`", text):  # `path` (first word of a command span too)
        for tok in m.group(1).split():
            yield tok


def main():
    repo = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    files = [os.path.join(repo, "README.md")]
    for root, _, names in os.walk(os.path.join(repo, "docs")):
        files += [os.path.join(root, n) for n in sorted(names) if n.endswith(".md")]
    bad = []
    for f in files:
        text = open(f, encoding="utf-8").read()
        rel = os.path.relpath(f, repo)
        for raw in candidates(text):
            p = raw.strip("'\".,;:").split("#")[0]
            if not p or "://" in raw or p.startswith("-") or "=" in p or ":" in p or "(" in p or ")" in p:
                continue
            if p.startswith(BENCH_CASE):
                continue
            if p.startswith("../") or p.startswith("/work/") or p.startswith("/home/") or p.startswith("/root/"):
                bad.append("%s: points outside the repository: %s" % (rel, p))
                continue
            if p.startswith("/") or PLACEHOLDER.search(p) or "/" not in p:  # /usr/..., /tmp/... outputs
                continue
            if not (EXT.search(p) or p.endswith("/")):
                continue
            if p.startswith("results/") or p.startswith("OUT/") or p.startswith("DIR/"):
                continue  # outputs of a run, not files of the repository
            here = [os.path.join(repo, p), os.path.join(os.path.dirname(f), p)]
            if not any(os.path.exists(h) for h in here):
                bad.append("%s: no such path: %s" % (rel, p))
    # anywhere in the text (code blocks included) and in the data files' comments: no machine-specific
    # absolute path, no workspace file outside the repository (the bench case excepted)
    data = [os.path.join(repo, "data", n) for n in sorted(os.listdir(os.path.join(repo, "data")))] \
        if os.path.isdir(os.path.join(repo, "data")) else []
    for f in files + [d for d in data if os.path.isfile(d)]:
        text = open(f, encoding="utf-8", errors="replace").read()
        rel = os.path.relpath(f, repo)
        for m in re.finditer(r"(/work/|/home/|\.\./shared/)[^\s`'\")]*", text):
            if not m.group(0).startswith(BENCH_CASE):
                bad.append("%s: points outside the repository: %s" % (rel, m.group(0)))
    bad += source_pointers(repo)
    for b in sorted(set(bad)):
        print("STALE " + b)
    print("%d file(s) checked, %d stale pointer(s)" % (len(files), len(set(bad))))
    return 0 if not bad else 1


# Comments in the sources name repository files too (e.g. the engine backends under src/core/engine): each
# such path (globs allowed) must match a file. Only comment text is read: // and /// in C++, # in Python,
# shell, CMake and YAML.
SOURCE_DIRS = ("src", "include", "test", "scripts", "nodes", "config", "launch", "cmake")
SOURCE_EXT = (".cpp", ".hpp", ".h", ".py", ".sh", ".yaml", ".launch", ".cmake", ".txt")
REPO_PATH = re.compile(r"(?<![\w./-])((?:src|include|test|scripts|nodes|config|docs|launch|data|msg|srv|cmake)/"
                       r"[\w./*-]*[\w*])")


def source_pointers(repo):
    import glob
    bad = []
    files = [os.path.join(repo, "CMakeLists.txt")]
    for d in SOURCE_DIRS:
        for root, _, names in os.walk(os.path.join(repo, d)):
            files += [os.path.join(root, n) for n in names if n.endswith(SOURCE_EXT) or "." not in n]
    for f in sorted(files):
        try:
            lines = open(f, encoding="utf-8").read().splitlines()
        except (UnicodeDecodeError, OSError):
            continue
        rel = os.path.relpath(f, repo)
        for line in lines:
            k = line.find("//") if f.endswith((".cpp", ".hpp", ".h")) else line.find("#")
            if k < 0:
                continue
            for m in REPO_PATH.finditer(line[k:]):
                p = m.group(1).rstrip(".")
                if PLACEHOLDER.search(p.replace("*", "")) or p.endswith("/"):
                    continue
                if not glob.glob(os.path.join(repo, p)) and not glob.glob(os.path.join(repo, p + "*")):
                    bad.append("%s: comment names a missing path: %s" % (rel, p))
    return bad


if __name__ == "__main__":
    sys.exit(main())
