#!/usr/bin/python3
"""Allan deviation of a simulated static IMU log: checks that the IMU model's white noise
density N and bias random walk K come out of the data as configured (within --tolerance) and
plots the curves (docs/sim.md).

    scripts/allan_deviation.py [--tool bench_sim_imu_log] [--seconds 3600] [--seed 1]
                               [--png docs/img/sim_allan.png]

The log is written by the bench_sim_imu_log executable (test/bench/sim_imu_log.cpp). N and K
are fitted together by weighted least squares to the model AVAR(tau) = N^2 / tau + K^2 tau / 3
(IEEE Std 952 white noise and rate random walk), over tau up to a tenth of the log.
N and K are checked on the mean AVAR of the three axes (per-axis fits are printed too).
Exit status 0 when both sensors are within tolerance.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

import numpy as np


def find_tool():
    """bench_sim_imu_log of the workspace scripts/env.sh builds ($MONOQUAD_BUILD_DIR/.ws)."""
    build = os.environ.get("MONOQUAD_BUILD_DIR", os.path.join(os.path.dirname(__file__), "..", "build"))
    return os.path.join(build, ".ws", "devel", "lib", "monoquad", "bench_sim_imu_log")


def overlapping_adev(x, fs, taus_m):
    """Overlapping Allan variance of rate samples x for cluster sizes m."""
    theta = np.concatenate(([0.0], np.cumsum(x))) / fs  # integrated signal
    n = len(x)
    out = []
    for m in taus_m:
        tau = m / fs
        d = theta[2 * m:] - 2.0 * theta[m:n + 1 - m] + theta[:n + 1 - 2 * m]
        out.append(np.sum(d * d) / (2.0 * tau * tau * (n - 2 * m + 1)))
    return np.array(out)


def fit_n_k(taus, avar, n_samples, fs):
    """Weighted least squares of AVAR = N^2 / tau + K^2 tau / 3 (both terms linear)."""
    m = taus * fs
    rel = np.sqrt(2.0 / np.maximum(n_samples / m - 1.0, 1.0))  # relative error of the AVAR estimate
    w = 1.0 / (avar * rel)
    A = np.column_stack((1.0 / taus, taus / 3.0)) * w[:, None]
    coef, *_ = np.linalg.lstsq(A, avar * w, rcond=None)
    return np.sqrt(max(coef[0], 0.0)), np.sqrt(max(coef[1], 0.0))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tool", default=find_tool())
    ap.add_argument("--seconds", type=float, default=3600.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tolerance", type=float, default=0.10)
    ap.add_argument("--png", default="")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "imu.bin")
        out = subprocess.run([args.tool, log, str(args.seconds), str(args.seed)], check=True,
                             capture_output=True, text=True).stdout
        data = np.fromfile(log, dtype=np.float64).reshape(-1, 7)
    print(out.strip())
    m = re.search(r"gyro N (\S+) rad/s/sqrt\(Hz\) K (\S+) rad.*accel N (\S+) m/s\^2/sqrt\(Hz\) K (\S+) m", out)
    configured = {"gyro": (float(m.group(1)), float(m.group(2))), "accel": (float(m.group(3)), float(m.group(4)))}

    t = data[:, 0]
    fs = 1.0 / (t[1] - t[0])
    n = len(t)
    taus_m = np.unique(np.logspace(0, np.log10(n / 10), 60).astype(int))
    taus = taus_m / fs
    ok = True
    curves = {}
    for name, cols in (("gyro", (1, 2, 3)), ("accel", (4, 5, 6))):
        n_cfg, k_cfg = configured[name]
        avars = []
        for axis, c in zip("xyz", cols):
            avar = overlapping_adev(data[:, c] - np.mean(data[:, c]), fs, taus_m)
            avars.append(avar)
            n_fit, k_fit = fit_n_k(taus, avar, n, fs)
            curves[(name, axis)] = np.sqrt(avar)
            print(f"{name} {axis}: N {n_fit:.4g} ({100 * (n_fit / n_cfg - 1):+.1f}%)  "
                  f"K {k_fit:.4g} ({100 * (k_fit / k_cfg - 1):+.1f}%)")
        # The three axes are independent realisations of one configured process: their mean
        # AVAR has a third of the variance, which the random walk (few independent samples
        # at long tau in one hour) needs.
        n_fit, k_fit = fit_n_k(taus, np.mean(avars, axis=0), 3 * n, fs)
        en, ek = n_fit / n_cfg - 1.0, k_fit / k_cfg - 1.0
        good = abs(en) <= args.tolerance and abs(ek) <= args.tolerance
        ok = ok and good
        print(f"{name} (3 axes): N {n_fit:.4g} (configured {n_cfg:.4g}, {100 * en:+.1f}%)  "
              f"K {k_fit:.4g} (configured {k_cfg:.4g}, {100 * ek:+.1f}%)  {'ok' if good else 'OUT OF TOLERANCE'}")

    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
        for ax, name, unit in ((axes[0], "gyro", "rad/s"), (axes[1], "accel", "m/s$^2$")):
            n_cfg, k_cfg = configured[name]
            for axis in "xyz":
                ax.loglog(taus, curves[(name, axis)], label=f"{axis} (simulated)")
            ax.loglog(taus, np.sqrt(n_cfg ** 2 / taus + k_cfg ** 2 * taus / 3.0), "k--", label="configured N, K")
            ax.loglog(taus, n_cfg / np.sqrt(taus), "k:", lw=0.8)
            ax.loglog(taus, k_cfg * np.sqrt(taus / 3.0), "k:", lw=0.8)
            ax.set_xlabel("tau [s]")
            ax.set_ylabel(f"Allan deviation [{unit}]")
            ax.set_title(f"{name}: {args.seconds / 3600:.1f} h static log, seed {args.seed}")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        os.makedirs(os.path.dirname(os.path.abspath(args.png)), exist_ok=True)
        fig.savefig(args.png, dpi=90)
        print(f"plot: {args.png}")
    print("allan_deviation: " + ("gyro and accel within tolerance" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
