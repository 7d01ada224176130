#!/usr/bin/python3
"""Consistency and convergence plots of the position fuser for docs/fusion.md.

Runs the Monte Carlo gtest with MONOQUAD_FUSION_CSV set (or reads existing CSVs) and writes
docs/img/fusion_consistency.png (per-time average NEES of 20 runs against the 95 % chi-square
band) and docs/img/fusion_convergence.png (scale from lambda0 = 10, position/velocity error).
Usage: scripts/fusion_consistency.py [build dir, default build/] """
import csv
import os
import subprocess
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build")
prefix = os.path.join(build, "fusion_mc")
binary = os.path.join(build, "ws", "devel", "lib", "monoquad", "test_fusion")
env = dict(os.environ, MONOQUAD_FUSION_CSV=prefix)
subprocess.run([binary, "--gtest_filter=Consistency.MonteCarlo*"], env=env, check=True)


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


nees = read(prefix + "_nees.csv")
trace = read(prefix + "_trace.csv")
os.makedirs(os.path.join(root, "docs", "img"), exist_ok=True)

fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
for ax, key, band, label in ((axes[0], "anees_p", "band3", "position (3 dof)"),
                             (axes[1], "anees_v", "band3", "velocity (3 dof)"),
                             (axes[2], "anees_s", "band1", "inverse scale (1 dof)")):
    ax.plot(nees["t"], nees[key], lw=0.8, label="average NEES, 20 runs")
    ax.axhline(nees[band + "_lo"][0], color="r", ls="--", lw=0.8, label="95 % band")
    ax.axhline(nees[band + "_hi"][0], color="r", ls="--", lw=0.8)
    ax.set_ylabel(label)
axes[0].legend(loc="upper right")
axes[2].set_xlabel("time [s]")
fig.suptitle("Position fuser consistency (hand-held Lissajous, 20 Monte Carlo runs)")
fig.tight_layout()
fig.savefig(os.path.join(root, "docs", "img", "fusion_consistency.png"), dpi=90)

fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
axes[0].plot(trace["t"], trace["scale"], label="estimate")
axes[0].fill_between(trace["t"], [s - 2 * d for s, d in zip(trace["scale"], trace["scale_std"])],
                     [s + 2 * d for s, d in zip(trace["scale"], trace["scale_std"])], alpha=0.3, label="2 sigma")
axes[0].axhline(1.26, color="k", ls=":", label="true 1.26")
axes[0].set_ylim(0.0, 4.0)
axes[0].set_ylabel("scale [VO units/m]")
axes[0].legend(loc="upper right")
axes[1].semilogy(trace["t"], trace["p_err"])
axes[1].set_ylabel("|p error| [m]")
axes[2].semilogy(trace["t"], trace["v_err"])
axes[2].set_ylabel("|v error| [m/s]")
axes[2].set_xlabel("time [s]")
fig.suptitle("Convergence from lambda0 = 10 (run 1)")
fig.tight_layout()
fig.savefig(os.path.join(root, "docs", "img", "fusion_convergence.png"), dpi=90)
print("wrote docs/img/fusion_consistency.png and docs/img/fusion_convergence.png")
