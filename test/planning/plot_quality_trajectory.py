#!/usr/bin/python3
"""Thesis figures 6.4 to 6.7 from a check_quality_trend.py dump (one sample a line: the trend's
x, Tr(P*) [m^2], true x y z [m]): the flown path over the low_contrast world's carpets, each
sample drawn with a thickness and colour from the predicted sqrt(Tr(P*)).
  plot_quality_trajectory.py DUMP OUT.png TITLE [top|side]"""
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


def main():
    dump, out, title = sys.argv[1], sys.argv[2], sys.argv[3]
    view = sys.argv[4] if len(sys.argv) > 4 else "top"
    rows = [list(map(float, line.split())) for line in open(dump) if line.strip()]
    xs = [r[2] for r in rows]
    ys = [r[3] for r in rows]
    zs = [r[4] for r in rows]
    std = [math.sqrt(max(r[1], 0.0)) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 5))
    if view == "top":
        for (x0, y0), (x1, y1) in CARPETS:
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="0.85", zorder=0))
        h, v = xs, ys
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_xlim(min(h) - 0.8, max(h) + 0.8)
        ax.set_ylim(min(v) - 0.8, max(v) + 0.8)
    else:
        h, v = xs, zs
        ax.axhline(0.0, color="0.6", lw=1)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
    ax.plot(h, v, color="0.3", lw=0.5, zorder=1)
    sc = ax.scatter(h, v, s=[4 + 300 * (s / MAX_STD) ** 2 for s in std], c=std, cmap="RdYlGn_r",
                    vmin=0.0, vmax=MAX_STD, alpha=0.6, zorder=2, edgecolors="none")
    fig.colorbar(sc, ax=ax, label="predicted sqrt(Tr P*) [m]")
    ax.set_aspect("equal" if view == "top" else "auto")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out, dpi=90)


if __name__ == "__main__":
    main()
