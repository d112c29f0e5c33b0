"""What a matplotlib figure draws, for tests and provenance: the one description every figure script of the
project writes (scripts/plot_result.py --describe, and beside every PNG when PCC_FIGURE_DESCRIBE is set).

describe_figure(fig) -> {"panels": [{"title", "xlabel", "ylabel", "lines": [points per line],
                                     "collections": [{"type", "items", "color"}]}]}
save_figure(fig, path, **savefig_kwargs): fig.savefig, then <path>.json when $PCC_FIGURE_DESCRIBE is set.
"""
import json
import os


def describe_figure(fig):
    """Per panel: its title and labels, its lines (points each) and its collections (items and first colour)."""
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_hex
    panels = []
    for ax in fig.axes:
        cols = []
        for c in ax.collections:
            n = len(c.get_segments()) if isinstance(c, LineCollection) else len(c.get_offsets())
            fc = c.get_edgecolor() if isinstance(c, LineCollection) else c.get_facecolor()
            cols.append({"type": type(c).__name__, "items": int(n), "color": to_hex(fc[0]) if len(fc) else None})
        panels.append({"title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                       "lines": [int(len(ln.get_xdata())) for ln in ax.get_lines()], "collections": cols})
    return {"panels": panels}


def save_figure(fig, path, **kwargs):
    """fig.savefig(path, **kwargs); with $PCC_FIGURE_DESCRIBE set, also <path>.json (describe_figure)."""
    fig.savefig(path, **kwargs)
    if os.environ.get("PCC_FIGURE_DESCRIBE"):
        with open(path + ".json", "w") as fh:
            json.dump(describe_figure(fig), fh, indent=1)
