#!/usr/bin/python3
"""Plots of docs/planning.md over the low_contrast world's carpets (docs/img/planning_*.png).
  plot_planning.py trend DUMP OUT.png TITLE [top|side]
      thesis figures 6.4 to 6.7 from a check_quality_trend.py dump (a sample a line: the trend's
      x, Tr(P*) [m^2], true x y z [m]): the flown path, each sample drawn with a size and colour
      from the predicted sqrt(Tr(P*)).
  plot_planning.py flights OUT.png TITLE DUMP...
      the true paths of check_goal_flight.py dumps (t, odom xyz, true xyz, ...): a file name
      with "passive" is drawn grey, the others blue; a red cross where the VO stopped tracking."""
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

# config/worlds/low_contrast.yaml, in the simulator's frame (the ground truth's; floor z = 0).
CARPETS = [((-1.5, -1.5), (1.5, 1.5)), ((3.0, -1.0), (5.0, 1.0)), ((-1.5, 2.2), (5.0, 3.0)),
           ((0.3, 1.5), (1.1, 2.2)), ((3.6, 1.0), (4.4, 2.2))]
MAX_STD = math.sqrt(27.0)  # [m] the prior's sqrt(3) * 3 m: a lost view
STAGE_TRACKING = 2  # monoquad/VoStatus


def carpets(ax):
    for (x0, y0), (x1, y1) in CARPETS:
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="0.85", zorder=0))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def rows(path):
    return [line.split() for line in open(path) if line.strip()]


def trend(dump, out, title, view="top"):
    data = [list(map(float, r)) for r in rows(dump)]
    xs, ys, zs = [r[2] for r in data], [r[3] for r in data], [r[4] for r in data]
    std = [math.sqrt(max(r[1], 0.0)) for r in data]
    fig, ax = plt.subplots(figsize=(6, 5))
    if view == "top":
        carpets(ax)
        h, v = xs, ys
        ax.set_xlim(min(h) - 0.8, max(h) + 0.8)
        ax.set_ylim(min(v) - 0.8, max(v) + 0.8)
        ax.set_aspect("equal")
    else:
        h, v = xs, zs
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
    ax.plot(h, v, color="0.3", lw=0.5, zorder=1)
    sc = ax.scatter(h, v, s=[4 + 300 * (s / MAX_STD) ** 2 for s in std], c=std, cmap="RdYlGn_r",
                    vmin=0.0, vmax=MAX_STD, alpha=0.6, zorder=2, edgecolors="none")
    fig.colorbar(sc, ax=ax, label="predicted sqrt(Tr P*) [m]")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out, dpi=90)


def flights(out, title, dumps):
    fig, ax = plt.subplots(figsize=(7, 5))
    carpets(ax)
    for d in dumps:
        r = rows(d)
        passive = "passive" in d
        xs, ys = [float(x[4]) for x in r], [float(x[5]) for x in r]
        ax.plot(xs, ys, color="0.45" if passive else "tab:blue", lw=0.8, alpha=0.8, zorder=2)
        lost = [(float(a[4]), float(a[5])) for a, b in zip(r, r[1:])
                if a[15] == str(STAGE_TRACKING) and b[15] != str(STAGE_TRACKING)]
        if lost:
            ax.plot(*zip(*lost), "x", color="tab:red", ms=6, zorder=3)
    ax.plot([], [], color="tab:blue", label="active")
    ax.plot([], [], color="0.45", label="passive (straight line)")
    ax.plot([], [], "x", color="tab:red", label="VO stops tracking")
    ax.legend(loc="lower right", fontsize=8)
    ax.set_xlim(-1.6, 5.1)
    ax.set_ylim(-1.6, 3.1)
    ax.set_aspect("equal")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out, dpi=90)


if __name__ == "__main__":
    if sys.argv[1] == "trend":
        trend(*sys.argv[2:])
    else:
        flights(sys.argv[2], sys.argv[3], sys.argv[4:])
