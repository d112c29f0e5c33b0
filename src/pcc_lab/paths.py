"""Where the package's files and programs are: the source tree, the devel space or an install."""
import os


def package_dir():
    """The pcc_lab package folder (source tree or install share): config/, data/, launch/, rviz/."""
    try:
        import rospkg
        return rospkg.RosPack().get_path("pcc_lab")
    except Exception:  # noqa: BLE001 (no ROS environment: the source tree this file is in)
        return os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def find_cli():
    """The pcc_lab CLI of this build: $PCC_LAB_CLI, else <prefix>/lib/pcc_lab/pcc_lab of the workspaces on
    CMAKE_PREFIX_PATH (devel or install), else next to the generated messages."""
    env = os.environ.get("PCC_LAB_CLI")
    if env:
        return env
    cands = []
    for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        if p:
            cands.append(os.path.join(p, "lib", "pcc_lab", "pcc_lab"))
    try:
        import pcc_lab.msg as m  # <space>/lib/python3/dist-packages/pcc_lab/msg
        space = os.path.abspath(os.path.join(os.path.dirname(m.__file__), "..", "..", "..", "..", ".."))
        cands.append(os.path.join(space, "lib", "pcc_lab", "pcc_lab"))
    except ImportError:
        pass
    for c in cands:
        if os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise RuntimeError("pcc_lab CLI not found (tried %s); set PCC_LAB_CLI" % ", ".join(cands) or "nothing")


def check_file_name(name, what="test_name"):
    """A plain result file name: letters, digits, '.', '_', '-', at most 100 characters, not starting with
    '.' (the rule of pcc::check_file_name, include/pcc_lab/base/paths.hpp). ValueError naming `what`."""
    import re
    if not (isinstance(name, str) and 0 < len(name) <= 100 and not name.startswith(".")
            and re.fullmatch(r"[A-Za-z0-9._-]+", name)):
        raise ValueError("%s %r is not a plain file name (letters, digits, '.', '_', '-'; at most 100 characters, "
                         "not starting with '.')" % (what, name))
    return name
