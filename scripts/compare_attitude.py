#!/usr/bin/env python3
"""Compare monoquad's attitude filter with two PyPI references on the same raw IMU + VO data.

References (installed by this script in build/venv_attitude, the project's code never uses
them): x-io's imufusion 1.3.x fed the external VO heading at every IMU sample (known initial
attitude, start-up skipped) and the plain Madgwick filter of the `ahrs` package (IMU only).
Two runs: the data as recorded and with a constant 0.8 deg/s bias added on every gyro axis.
Prints roll/pitch/yaw RMS errors against truth side by side.

Heading is compared fairly: the VO frame V has no known relation to the true E, so every
filter that uses it learns V -> E from its own estimate at the same instant, the one at which
monoquad's filter aligns (thesis 5.2.2; before it imufusion runs without a heading input), and
every filter's yaw is evaluated against the truth expressed in the filter's own E, i.e. less
the filter's own yaw error at that instant ("yaw"; "yaw_E" is against the true E, which
includes the unobservable heading offset at power-on).

  scripts/compare_attitude.py --bag test/data/attitude_figure8.bag [more bags]
  scripts/compare_attitude.py --synthetic figure8      # analytic data from bench_attitude_replay
  scripts/compare_attitude.py --csv dataset.csv
  scripts/compare_attitude.py --bag B1 B2 ... --sweep beta=0.01 --sweep "beta=0.01;zeta=0.0003"
      this filter with each variant of the parameter file, summed up over the bags
  scripts/compare_attitude.py --bag B1 B2 ... --monte-carlo
      this filter on each bag: tilt error and the part explained by the accelerometer bias
      (measured in the power-on rest against truth), median and worst over the bags

monoquad's filter runs in bench_attitude_replay (MONOQUAD_BUILD_DIR or build/ workspace).
Dataset CSV columns: see test/bench/attitude_replay.cpp.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

from monoquad_eval import quat_to_rpy, wrap

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, "build", "venv_attitude")
VENV_PY = os.path.join(VENV, "bin", "python")
REQUIREMENTS = ["imufusion>=1.3,<1.4", "ahrs>=0.3", "numpy"]
BIAS_DEG = 0.8
G = 9.80665  # [m/s^2], the simulator's and common::kGravity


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
    # scripts/env.sh builds in $MONOQUAD_BUILD_DIR/.ws
    path = os.path.join(build, ".ws", "devel", "lib", "monoquad", "bench_attitude_replay")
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
def run_monoquad(replay, data_csv, skip, params):
    """This filter on a dataset CSV: estimates, gyro bias estimates (per row) and the row where
    V -> E was learnt (None if never)."""
    with tempfile.TemporaryDirectory() as tmp:
        est = os.path.join(tmp, "est.csv")
        cmd = [replay, "--csv-in", data_csv, "--csv-out", est, "--skip", str(skip), "--params", params]
        subprocess.check_call(cmd, stdout=subprocess.DEVNULL)
        out = [[float(v) for v in line.split(",")] for line in open(est)]
    k_align = next((k for k, r in enumerate(out) if r[8] > 0.5), None)
    return [r[1:5] for r in out], [r[5:8] for r in out], k_align


def vo_heading_in_E(rows, estimate_at, k_align):
    """VO heading per row in the reference's E (None before row k_align), held between VO
    samples: V -> E is learnt at row k_align from the reference's own yaw (estimate_at() is its
    current orientation), as monoquad's filter learns it from its own."""
    offset, yaw_vs = None, None
    for k, r in enumerate(rows):
        if r[11] > 0.5:
            yaw_vs = rpy(r[13:17])[2]
        if offset is None and k >= k_align and yaw_vs is not None:
            offset = rpy(estimate_at())[2] - yaw_vs
        yield None if offset is None else wrap(yaw_vs + offset)


def run_imufusion(rows, rate, rejection, k_align):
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
    headings = vo_heading_in_E(rows, lambda: list(ahrs.get_quaternion()), k_align)
    for r, heading in zip(rows, headings):
        g = np.degrees(np.array(r[1:4]))
        a = np.array(r[4:7]) / G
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


def errors(rows, estimates, skip, k_align):
    """Per-row roll, pitch errors and yaw error in the filter's own E (less its yaw error at
    k_align) and against the true E, for t > skip [rad]."""
    t0 = rows[0][0] + skip
    k_ref = k_align if k_align is not None else 0
    yaw_offset = wrap(rpy(estimates[k_ref])[2] - rpy(rows[k_ref][7:11])[2])
    out = []
    for r, q in zip(rows, estimates):
        if r[0] < t0:
            continue
        e = [wrap(a - b) for a, b in zip(rpy(q), rpy(r[7:11]))]
        out.append([e[0], e[1], wrap(e[2] - yaw_offset), e[2]])
    return out


def rms_deg(errs, i):
    return math.degrees(math.sqrt(sum(e[i] ** 2 for e in errs) / len(errs)))


def mean_deg(errs, i):
    return math.degrees(sum(e[i] for e in errs) / len(errs))


# --- datasets ---
class Dataset:
    """Rows in memory and the same rows as a CSV for bench_attitude_replay."""

    def __init__(self, name, rows, tmp):
        self.name, self.rows = name, rows
        self.csv = os.path.join(tmp, "%d.csv" % id(self))
        write_csv(self.csv, rows)


def load_datasets(args, replay, tmp):
    if args.bag:
        return [Dataset(os.path.basename(b), bag_to_rows(b), tmp) for b in args.bag]
    if args.csv:
        return [Dataset(os.path.basename(args.csv), read_csv(args.csv), tmp)]
    path = os.path.join(tmp, "synthetic.csv")
    subprocess.check_call([replay, "--write-dataset", path, "--trajectory", args.synthetic,
                           "--bias-deg", "0"], stdout=subprocess.DEVNULL)
    return [Dataset("synthetic " + args.synthetic, read_csv(path), tmp)]


def compare(ds, replay, params, args, tmp):
    rows = ds.rows
    print("data: %s, %.1f s, %d IMU samples, %d VO samples; errors RMS over t > %.0f s [deg]"
          % (ds.name, rows[-1][0] - rows[0][0], len(rows), sum(1 for r in rows if r[11] > 0.5), args.skip))
    print("%-36s %-12s %7s %7s %7s %7s" % ("filter", "gyro bias", "roll", "pitch", "yaw", "yaw_E"))
    biased = Dataset(ds.name + " +bias", with_bias(rows, math.radians(BIAS_DEG)), tmp)
    for label, data in (("recorded", ds), ("+%.1f deg/s" % BIAS_DEG, biased)):
        q_mq, biases, k_align = run_monoquad(replay, data.csv, args.skip, params)
        if k_align is None:
            print("monoquad attitude_filter never aligned V -> E: references aligned at the start")
        results = [
            ("monoquad attitude_filter (VO)", q_mq),
            ("imufusion 1.3 ext. heading rej 10", run_imufusion(data.rows, args.rate, 10.0, k_align or 0)),
            ("imufusion 1.3 ext. heading rej off", run_imufusion(data.rows, args.rate, 0.0, k_align or 0)),
            ("ahrs Madgwick gain 0.033", run_madgwick(data.rows, args.rate, 0.033)),
            ("ahrs Madgwick gain 0.005", run_madgwick(data.rows, args.rate, 0.005)),
        ]
        for fname, est in results:
            e = errors(data.rows, est, args.skip, k_align)
            print("%-36s %-12s %7.3f %7.3f %7.3f %7.3f" % ((fname, label) + tuple(rms_deg(e, i) for i in range(4))))
        t_align = data.rows[k_align][0] - data.rows[0][0] if k_align is not None else float("nan")
        print("%-36s %-12s V -> E learnt at t = %.2f s; final gyro bias estimate [deg/s]: %s"
              % ("monoquad attitude_filter (VO)", label, t_align, " ".join("%.3f" % math.degrees(b) for b in biases[-1])))


def set_param(tree, key, value):
    node = tree
    parts = key.split("/")
    for p in parts[:-1]:
        node = node[p]
    if parts[-1] not in node:
        sys.exit("--sweep: no parameter %s in the parameter file" % key)
    node[parts[-1]] = type(node[parts[-1]])(value)


def accel_bias(rows, window):
    """Accelerometer bias [m/s^2] over the power-on rest (the first `window` seconds): the mean
    of a_S - g R_ES^T e_z against truth."""
    rest = [r for r in rows if r[0] - rows[0][0] < window]
    b = [0.0, 0.0, 0.0]
    for r in rest:
        w, x, y, z = r[7:11]
        up_S = [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]  # R_ES^T e_z
        b = [bi + (a - G * u) / len(rest) for bi, a, u in zip(b, r[4:7], up_S)]
    return b


def tilt_figures(rows, e, b):
    """Roll and pitch RMS [deg] and the RMS of the error less the tilt b tilts any attitude
    filter by (roll b_y / g, pitch -b_x / g) [deg]."""
    pred = [b[1] / G, -b[0] / G]
    rr = [rms_deg(e, 0), rms_deg(e, 1)]
    res = [math.degrees(math.sqrt(sum((x[i] - pred[i]) ** 2 for x in e) / len(e))) for i in range(2)]
    return rr, res, pred


def median(v):
    v = sorted(v)
    return 0.5 * (v[(len(v) - 1) // 2] + v[len(v) // 2])


def sweep(datasets, replay, params, args, tmp):
    """This filter with the parameter file changed by each variant "KEY=V[;KEY=V...]". Bags are
    grouped by the accelerometer bias found in their power-on rest: below 0.01 m/s^2
    (calibrated) or not."""
    import yaml
    base = yaml.safe_load(open(params))
    biases = [accel_bias(d.rows, args.rest_window) for d in datasets]
    calibrated = [math.sqrt(sum(x * x for x in b)) < 0.01 for b in biases]
    print("sweep, this filter, RMS over t > %.0f s [deg], %d calibrated and %d accelerometer-biased bags: "
          "tilt = max(roll, pitch) RMS, res = the same less b/g, yaw in the filter's own E"
          % (args.skip, sum(calibrated), len(datasets) - sum(calibrated)))
    print("%-34s | %-11s | %-18s | %-18s | %s" % ("variant", "calib. tilt", "biased tilt med/max",
                                                  "biased res med/max", "yaw max"))
    for variant in ["(file)"] + args.sweep:
        tree = yaml.safe_load(yaml.safe_dump(base))
        if variant != "(file)":
            for kv in variant.split(";"):
                key, value = kv.split("=", 1)
                set_param(tree, key, value)
        path = os.path.join(tmp, "sweep.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(tree, f)
        cal_tilt, tilt, res, yaw = [], [], [], []
        for d, b, cal in zip(datasets, biases, calibrated):
            q, _, k_align = run_monoquad(replay, d.csv, args.skip, path)
            e = errors(d.rows, q, args.skip, k_align)
            rr, rs, _ = tilt_figures(d.rows, e, b)
            (cal_tilt if cal else tilt).append(max(rr))
            if not cal:
                res.append(max(rs))
            yaw.append(rms_deg(e, 2))
        print("%-34s | %11s | %18s | %18s | %.3f" % (
            variant, "%.3f" % max(cal_tilt) if cal_tilt else "-",
            "%.3f / %.3f" % (median(tilt), max(tilt)) if tilt else "-",
            "%.3f / %.3f" % (median(res), max(res)) if res else "-", max(yaw)), flush=True)


def true_gyro_bias(rows, t_from, t_to):
    """Mean of gyro - true rate over [t_from, t_to] [rad/s], the true rate from the truth
    orientations of consecutive rows (2 conj(q_k) (x) q_k+1 / dt)."""
    s, n = [0.0, 0.0, 0.0], 0
    for r0, r1 in zip(rows, rows[1:]):
        if not t_from <= r1[0] - rows[0][0] <= t_to:
            continue
        d = quat_mul([r0[7], -r0[8], -r0[9], -r0[10]], r1[7:11])
        sign = 1.0 if d[0] >= 0 else -1.0
        rate = [2.0 * sign * x / (r1[0] - r0[0]) for x in d[1:]]
        s = [a + m - w for a, m, w in zip(s, r1[1:4], rate)]
        n += 1
    return [a / n for a in s]


def monte_carlo(datasets, replay, params, args):
    """Tilt error of this filter per bag and the part explained by the accelerometer's turn-on
    bias b (accel_bias, tilt_figures); the gyro bias error at 60 s against the true bias (mean
    over 55-65 s)."""
    print("per bag, RMS and mean over t > %.0f s [deg]; b from the first %.1f s (rest) [m/s^2]; "
          "'res': RMS of the error less b/g; yaw in the filter's own E, RMS and at the end; "
          "|db|: gyro bias error at 60 s [rad/s]" % (args.skip, args.rest_window))
    print("%-26s %6s %6s %6s %6s | %7s %7s | %6s %6s | %6s %6s | %5s %5s | %7s" % (
        "bag", "roll", "pitch", "mean r", "mean p", "b_x", "b_y", "b_y/g", "-b_x/g", "res r", "res p",
        "yaw", "end", "|db|"))
    worst_rms, residual, bias_err, yaw_end = [], [], [], []
    for ds in datasets:
        rows = ds.rows
        b = accel_bias(rows, args.rest_window)
        q, biases, k_align = run_monoquad(replay, ds.csv, args.skip, params)
        e = errors(rows, q, args.skip, k_align)
        rr, res, pred = tilt_figures(rows, e, b)
        k60 = next(k for k, r in enumerate(rows) if r[0] - rows[0][0] >= 60.0)
        db = math.sqrt(sum((x - y) ** 2 for x, y in zip(biases[k60], true_gyro_bias(rows, 55.0, 65.0))))
        worst_rms.append(max(rr))
        residual.append(max(res))
        bias_err.append(db)
        yaw_end.append(abs(math.degrees(e[-1][2])))
        print("%-26s %6.3f %6.3f %6.3f %6.3f | %7.4f %7.4f | %6.3f %6.3f | %6.3f %6.3f | %5.3f %5.3f | %7.5f" % (
            ds.name, rr[0], rr[1], mean_deg(e, 0), mean_deg(e, 1), b[0], b[1],
            math.degrees(pred[0]), math.degrees(pred[1]), res[0], res[1], rms_deg(e, 2), yaw_end[-1], db))
    print("max(roll, pitch) RMS over %d bags: median %.3f, worst %.3f deg; after removing b/g: "
          "median %.3f, worst %.3f deg; |yaw| at the end: worst %.3f deg; gyro bias error at 60 s: "
          "worst %.5f rad/s" % (len(worst_rms), median(worst_rms), max(worst_rms), median(residual),
                                max(residual), max(yaw_end), max(bias_err)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--bag", nargs="+", help="bags with /imu/data_raw, /vo/pose, /ground_truth/odom")
    src.add_argument("--csv", help="dataset CSV (bench_attitude_replay format)")
    src.add_argument("--synthetic", choices=["figure8", "handheld"], help="analytic data, 120 s")
    ap.add_argument("--params", help="attitude filter YAML (default: config/attitude_filter.yaml)")
    ap.add_argument("--skip", type=float, default=5.0, help="[s] not counted at the start")
    ap.add_argument("--rate", type=float, default=400.0, help="[Hz] IMU rate")
    ap.add_argument("--sweep", action="append", metavar="KEY=V[;KEY=V...]",
                    help="a parameter variant (YAML keys, e.g. vision/zeta); repeatable")
    ap.add_argument("--monte-carlo", action="store_true", help="tilt error and accelerometer bias per bag")
    ap.add_argument("--rest-window", type=float, default=1.5, help="[s] power-on rest for --monte-carlo")
    args = ap.parse_args()
    ensure_venv()
    replay = find_replay()
    params = args.params or os.path.join(ROOT, "config", "attitude_filter.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        datasets = load_datasets(args, replay, tmp)
        if args.sweep:
            sweep(datasets, replay, params, args, tmp)
        elif args.monte_carlo:
            monte_carlo(datasets, replay, params, args)
        else:
            for ds in datasets:
                compare(ds, replay, params, args, tmp)


if __name__ == "__main__":
    main()
