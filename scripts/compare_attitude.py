#!/usr/bin/env python3
"""Compare monoquad's attitude filter with two PyPI references on the same raw IMU + VO data.

References (installed by this script in build/venv_attitude, the project's code never uses
them): x-io's imufusion 1.3.x fed the external VO heading at every IMU sample (known initial
attitude, start-up skipped) and the plain Madgwick filter of the `ahrs` package (IMU only).
Two runs: the data as recorded (no gyro bias) and with a constant 0.8 deg/s bias added on
every gyro axis. Prints roll/pitch/yaw RMS errors against truth side by side.

  scripts/compare_attitude.py --bag test/data/attitude_figure8.bag
  scripts/compare_attitude.py --synthetic figure8      # analytic data from bench_attitude_replay
  scripts/compare_attitude.py --csv dataset.csv

monoquad's filter runs in bench_attitude_replay (MONOQUAD_BUILD_DIR or build/ workspace).
Dataset CSV columns: see test/bench/attitude_replay.cpp.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from monoquad_eval import quat_to_rpy, wrap  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, "build", "venv_attitude")
VENV_PY = os.path.join(VENV, "bin", "python")
REQUIREMENTS = ["imufusion>=1.3,<1.4", "ahrs>=0.3", "numpy"]
BIAS_DEG = 0.8


def ensure_venv():
    """Re-runs this script inside build/venv_attitude, creating it on first use."""
    if os.path.realpath(sys.prefix) == os.path.realpath(VENV):
        return
    if not os.path.exists(VENV_PY):
        # System site packages: the venv also sees Debian's rosbag for reading bags.
        subprocess.check_call(["/usr/bin/python3", "-m", "venv", "--system-site-packages", VENV])
        subprocess.check_call([VENV_PY, "-m", "pip", "install", "-q"] + REQUIREMENTS)
    os.execv(VENV_PY, [VENV_PY] + sys.argv)


def find_replay():
    build = os.environ.get("MONOQUAD_BUILD_DIR", os.path.join(ROOT, "build"))
    path = os.path.join(build, "ws", "devel", "lib", "monoquad", "bench_attitude_replay")
    if not os.path.exists(path):
        sys.exit("bench_attitude_replay not found at %s: build the attitude module first" % path)
    return path


# --- quaternion helpers, [w, x, y, z]; q_ES rotates sensor vectors into the earth frame ---
def quat_mul(a, b):
    return [a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]]


def rpy(q):
    return quat_to_rpy(*q)


def slerp(a, b, s):
    d = sum(x * y for x, y in zip(a, b))
    if d < 0:
        b, d = [-x for x in b], -d
    if d > 0.9995:
        q = [x + (y - x) * s for x, y in zip(a, b)]
    else:
        th = math.acos(d)
        q = [(math.sin((1 - s) * th) * x + math.sin(s * th) * y) / math.sin(th) for x, y in zip(a, b)]
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


# --- data ---
COLUMNS = ["t", "gx", "gy", "gz", "ax", "ay", "az", "qw", "qx", "qy", "qz",
           "vo", "vo_t", "vo_qw", "vo_qx", "vo_qy", "vo_qz"]


def read_csv(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("t"):
                continue
            rows.append([float(v) for v in line.split(",")])
    return rows


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r in rows:
            f.write(",".join("%.10g" % v for v in r) + "\n")


def bag_to_rows(bag_path):
    """IMU rows from /imu/data_raw with the truth orientation (/ground_truth/odom, slerped to
    the IMU stamp) and each /vo/pose on the first IMU row at or after its arrival."""
    import rosbag
    imu, truth, vo = [], [], []
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, t in bag.read_messages(topics=["/imu/data_raw", "/ground_truth/odom", "/vo/pose"]):
            stamp = msg.header.stamp.to_sec()
            if topic == "/imu/data_raw":
                g, a = msg.angular_velocity, msg.linear_acceleration
                imu.append((stamp, [g.x, g.y, g.z], [a.x, a.y, a.z]))
            elif topic == "/ground_truth/odom":
                o = msg.pose.pose.orientation
                truth.append((stamp, [o.w, o.x, o.y, o.z]))
            else:
                o = msg.pose.pose.orientation
                vo.append((t.to_sec(), stamp, [o.w, o.x, o.y, o.z]))
    truth.sort()
    vo.sort()
    rows, k, j = [], 0, 0
    for stamp, g, a in imu:
        while k + 1 < len(truth) and truth[k + 1][0] < stamp:
            k += 1
        if k + 1 >= len(truth) or truth[k][0] > stamp:
            continue  # no truth around this sample
        t0, q0 = truth[k]
        t1, q1 = truth[k + 1]
        q = slerp(q0, q1, (stamp - t0) / (t1 - t0) if t1 > t0 else 0.0)
        row = [stamp] + g + a + q + [0, 0, 1, 0, 0, 0]
        if j < len(vo) and vo[j][0] <= stamp:
            row[11:17] = [1, vo[j][1]] + vo[j][2]
            j += 1
        rows.append(row)
    if not rows:
        sys.exit("no IMU samples with ground truth in " + bag_path)
    return rows


def with_bias(rows, bias_rad):
    out = []
    for r in rows:
        r = list(r)
        r[1:4] = [v + bias_rad for v in r[1:4]]
        out.append(r)
    return out


# --- filters ---
def run_monoquad(replay, rows, skip, params):
    with tempfile.TemporaryDirectory() as tmp:
        data, est = os.path.join(tmp, "data.csv"), os.path.join(tmp, "est.csv")
        write_csv(data, rows)
        cmd = [replay, "--csv-in", data, "--csv-out", est, "--skip", str(skip)]
        if params:
            cmd += ["--params", params]
        subprocess.check_call(cmd, stdout=subprocess.DEVNULL)
        out = [[float(v) for v in line.split(",")] for line in open(est)]
    return [r[1:5] for r in out], out[-1][5:8]


def vo_heading_in_E(rows):
    """VO heading per row, held between VO samples, with V aligned to the true heading at the
    first VO sample (what a known initial attitude gives the reference)."""
    heading, offset, out = None, None, []
    for r in rows:
        if r[11] > 0.5:
            yaw_vs = rpy(r[13:17])[2]
            if offset is None:
                offset = rpy(r[7:11])[2] - yaw_vs
            heading = wrap(yaw_vs + offset)
        out.append(heading)
    return out


def run_imufusion(rows, rate, rejection):
    import imufusion
    import numpy as np
    ahrs = imufusion.Ahrs()
    settings = imufusion.AhrsSettings()
    settings.convention = imufusion.CONVENTION_NWU  # x forward, y left, z up, as base_link
    settings.gain = 0.5                 # Fusion's default
    settings.gyroscope_range = 1000.0   # [deg/s], MPU6050 setting of the simulator
    # Fusion's example settings use 10 deg (0 disables): under hand-held linear acceleration
    # it then ignores the accelerometer for long stretches.
    settings.acceleration_rejection = rejection
    settings.magnetic_rejection = rejection
    settings.rejection_timeout = int(5 * rate)
    settings.sample_rate = rate
    ahrs.set_settings(settings)
    ahrs.set_sample_period(1.0 / rate)
    ahrs.set_quaternion(np.array(rows[0][7:11]))
    ahrs.skip_startup()
    out = []
    for r, heading in zip(rows, vo_heading_in_E(rows)):
        g = np.degrees(np.array(r[1:4]))
        a = np.array(r[4:7]) / 9.80665
        if heading is None:
            ahrs.update_no_magnetometer(g, a)
        else:
            # In the NWU convention Fusion's heading is the yaw (checked on the analytic data:
            # the opposite sign diverges).
            ahrs.update_external_heading(g, a, math.degrees(heading))
        out.append(list(ahrs.get_quaternion()))
    return out


def run_madgwick(rows, rate, gain):
    import numpy as np
    from ahrs.filters import Madgwick
    f = Madgwick(frequency=rate, gain=gain)
    q = np.array(rows[0][7:11])
    out = []
    for r in rows:
        q = f.updateIMU(q, gyr=np.array(r[1:4]), acc=np.array(r[4:7]))
        out.append(list(q))
    return out


def rms_errors(rows, estimates, skip):
    t0 = rows[0][0] + skip
    s, n = [0.0, 0.0, 0.0], 0
    for r, q in zip(rows, estimates):
        if r[0] < t0:
            continue
        e = [wrap(a - b) for a, b in zip(rpy(q), rpy(r[7:11]))]
        s = [x + y * y for x, y in zip(s, e)]
        n += 1
    return [math.degrees(math.sqrt(x / n)) for x in s]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--bag", help="bag with /imu/data_raw, /vo/pose, /ground_truth/odom")
    src.add_argument("--csv", help="dataset CSV (bench_attitude_replay format)")
    src.add_argument("--synthetic", choices=["figure8", "handheld"], help="analytic data, 120 s")
    ap.add_argument("--params", help="attitude filter YAML (default: built-in defaults)")
    ap.add_argument("--skip", type=float, default=5.0, help="[s] not counted at the start")
    ap.add_argument("--rate", type=float, default=400.0, help="[Hz] IMU rate")
    args = ap.parse_args()
    ensure_venv()
    replay = find_replay()
    params = args.params or os.path.join(ROOT, "config", "attitude_filter.yaml")

    if args.bag:
        rows, name = bag_to_rows(args.bag), os.path.basename(args.bag)
    elif args.csv:
        rows, name = read_csv(args.csv), os.path.basename(args.csv)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "synthetic.csv")
            subprocess.check_call([replay, "--write-dataset", path, "--trajectory", args.synthetic,
                                   "--bias-deg", "0"], stdout=subprocess.DEVNULL)
            rows = read_csv(path)
        name = "synthetic " + args.synthetic
    duration = rows[-1][0] - rows[0][0]
    print("data: %s, %.1f s, %d IMU samples, %d VO samples; errors RMS over t > %.0f s [deg]"
          % (name, duration, len(rows), sum(1 for r in rows if r[11] > 0.5), args.skip))
    print("%-36s %-12s %7s %7s %7s" % ("filter", "gyro bias", "roll", "pitch", "yaw"))
    for label, data in (("recorded", rows), ("+%.1f deg/s" % BIAS_DEG, with_bias(rows, math.radians(BIAS_DEG)))):
        q_mq, bias = run_monoquad(replay, data, args.skip, params)
        results = [
            ("monoquad attitude_filter (VO)", q_mq),
            ("imufusion 1.3 ext. heading rej 10", run_imufusion(data, args.rate, 10.0)),
            ("imufusion 1.3 ext. heading rej off", run_imufusion(data, args.rate, 0.0)),
            ("ahrs Madgwick gain 0.033", run_madgwick(data, args.rate, 0.033)),
            ("ahrs Madgwick gain 0.005", run_madgwick(data, args.rate, 0.005)),
        ]
        for fname, est in results:
            print("%-36s %-12s %7.3f %7.3f %7.3f" % ((fname, label) + tuple(rms_errors(data, est, args.skip))))
        print("%-36s %-12s final gyro bias estimate [deg/s]: %s"
              % ("monoquad attitude_filter (VO)", label, " ".join("%.3f" % math.degrees(b) for b in bias)))


if __name__ == "__main__":
    main()
