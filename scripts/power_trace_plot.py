#!/usr/bin/python3
"""Plots the bus over a throttle-step take-off on the tether, without and with the backup
battery (the simulator's counterparts of thesis figures 7.4 and 7.7; docs/power.md):

  MONOQUAD_POWER_TRACE=/tmp/power_trace.csv $WS/devel/lib/monoquad/test_control \\
      --gtest_filter=PowerControl.TakeOffSpike*
  /usr/bin/python3 scripts/power_trace_plot.py /tmp/power_trace.csv docs/img/power_takeoff_spike.png
"""
import csv
import sys


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    runs = {"0": [], "1": []}
    with open(argv[1]) as f:
        for row in csv.DictReader(f):
            runs[row["backup"]].append({k: float(v) for k, v in row.items()})
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for ax, (key, title) in zip(axes, [("0", "without the backup battery (cf. thesis figure 7.4)"),
                                       ("1", "with the 350 mAh backup battery (cf. thesis figure 7.7)")]):
        rows = runs[key]
        t = [1e3 * r["t"] for r in rows]
        ax.plot(t, [r["bus_voltage"] for r in rows], "b", label="bus voltage [V]")
        ax.plot(t, [r["load_current"] for r in rows], "r", label="load current [A]")
        ax.plot(t, [r["converter_current"] for r in rows], "m--", label="converter current [A]")
        ax.plot(t, [r["load_power"] / 10.0 for r in rows], "y", label="load power [10 W]")
        off = [ti for ti, r in zip(t, rows) if r["converter_on"] < 0.5]
        if off:
            ax.plot(off, [0.0] * len(off), "k|", ms=8, label="converter in reset")
        ax.axhline(52.0, color="gray", ls=":", lw=1, label="trip current 52 A")
        ax.set_title(f"Throttle-step take-off on the tether, {title}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time after the launch [ms]")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    print("wrote", argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
