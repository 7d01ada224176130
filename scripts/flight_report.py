#!/usr/bin/python3
"""Flight report of a recorded bag (sim_flight/sim_estimation bag:=..., or onboard.launch on the
vehicle): figures, plots and trajectories a user studies after a flight (docs/user_guide.md,
"Flight reports").

    flight_report.py BAG [OUT]      (also: rosrun monoquad flight_report BAG [OUT])

OUT (default: BAG without .bag, plus _report) receives metrics.json (every figure with its unit
and how it was computed), PNG plots, report.html (one page showing them together) and the TUM
trajectories estimate.tum / truth.tum (`evo_ape tum truth.tum estimate.tum -a` gives metrics.json's
ate). Ground truth (ground_truth/odom) is used when the bag has it. A figure or plot whose topics
are missing is skipped with the reason, in metrics.json and in the HTML. Exit code 2: BAG missing
or not a bag.

Topic names are looked up under the stack's namespace, found from the bag (a stack recorded in
<group ns="uav1"> has /uav1/odom ...), or given with --prefix.
"""
import argparse
import html
import json
import math
import os
import struct
import sys
import time

import numpy as np

try:
    from monoquad_eval import align_by_heading, quat_to_rpy, sim3_align, umeyama_align
except ImportError:  # run from a source tree without a sourced workspace (or another checkout's)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
    sys.modules.pop("monoquad_eval", None)
    from monoquad_eval import align_by_heading, quat_to_rpy, sim3_align, umeyama_align

# Message constants (msg/*.msg); read from the bag's own definitions, so no build is needed.
PHASE_INITIALISING, PHASE_HEALTHY = 1, 2
STAGE_NAMES = {0: "PAUSED", 1: "INITIALIZING", 2: "TRACKING", 3: "RELOCALIZING", 4: "LOST"}
STAGE_TRACKING = 2
STATE_POSITION_HOLD, STATE_TRACKING, STATE_OPEN_LOOP_HOVER, STATE_LANDING = 3, 4, 5, 6
HOLD_STATES = (STATE_POSITION_HOLD, STATE_TRACKING)

SETPOINT_MAX_AGE = 0.1  # [s] a setpoint older than this at a sample is not scored (mission paused)
HOVER_SPEED = 0.01  # [m/s] setpoint speed below which a hold sample counts as hovering
PLOT_POINTS = 4000  # samples per plotted line (decimated: the PNGs stay readable and fast)
COLOURS = {"setpoint": "tab:red", "estimate": "tab:blue", "truth": "tab:green"}


class Skip(Exception):
    """A figure or plot that the bag cannot give (a topic is missing): the reason is reported."""


# ---------------------------------------------------------------------------------------- reading

def vec3(v):
    return (v.x, v.y, v.z)


def quat(q):
    return (q.w, q.x, q.y, q.z)


def stamp_ns(msg):
    return msg.header.stamp.to_nsec()


# stream -> (topic relative to the stack's namespace, row of a message: a tuple of floats)
EXTRACTORS = {
    "truth": ("ground_truth/odom", lambda m: (stamp_ns(m),) + vec3(m.pose.pose.position) + quat(m.pose.pose.orientation)),
    "odom": ("odom", lambda m: (stamp_ns(m),) + vec3(m.pose.pose.position) + quat(m.pose.pose.orientation)),
    "fusion": ("fusion/state", lambda m: (stamp_ns(m), m.phase, m.scale, m.scale_variance) + vec3(m.accel_bias)
               + (m.origin_reset_count,)),
    "setpoint": ("setpoint", lambda m: (stamp_ns(m),) + vec3(m.position) + vec3(m.velocity) + vec3(m.acceleration)
                 + (m.heading,)),
    "status": ("controller/status", lambda m: (stamp_ns(m), m.state, m.state_name)),
    "debug": ("controller/debug", lambda m: (stamp_ns(m),) + quat(m.attitude_desired) + (m.thrust_desired,)),
    "imu": ("imu/data", lambda m: (stamp_ns(m),) + quat(m.orientation)),
    "vo": ("vo/status", lambda m: (stamp_ns(m), m.stage, m.tracking_quality, m.n_tracked_features, m.n_map_points,
                                   m.processing_time, m.reset_count)),
    "vo_pose": ("vo/pose", lambda m: (stamp_ns(m),) + vec3(m.pose.pose.position)),
    "planner": ("planner/status", lambda m: (stamp_ns(m), m.plan_time, m.predicted_trace_cov)),
    # sensor_msgs/BatteryState (docs/power.md): current < 0 drains the bus; tether/reset: converter off
    "power": ("power/state", lambda m: (stamp_ns(m), m.voltage, -m.current, float(m.location == "tether/reset"))),
}
DIAGNOSTICS = "/diagnostics"  # global (architecture.md, "Namespaces")
GYRO_BIAS_KEYS = ("gyro_bias_x [rad/s]", "gyro_bias_y [rad/s]", "gyro_bias_z [rad/s]")


def find_prefix(topics):
    """The stack's namespace ("/" or "/uav1/"): the one whose fusion/state (or controller/status,
    vo/status, ground_truth/odom, odom) the bag holds."""
    for suffix in ("fusion/state", "controller/status", "vo/status", "ground_truth/odom", "odom"):
        for name in sorted(topics):
            if name.endswith("/" + suffix) and not (suffix == "odom" and name.endswith("ground_truth/odom")):
                return name[:-len(suffix)]
    return "/"


class Progress:
    """A plain-text progress bar on stderr: redrawn in place on a terminal, a line per 10 % in a
    log."""

    def __init__(self, total, label):
        self.total, self.label = total, label
        self.tty = sys.stderr.isatty()
        self.shown = -1
        self.start = time.time()

    def update(self, done):
        pct = int(100 * done / self.total) if self.total else 100
        step = pct if self.tty else pct // 10 * 10
        if step == self.shown:
            return
        self.shown = step
        bar = "#" * (pct // 4) + "-" * (25 - pct // 4)
        line = f"{self.label} [{bar}] {pct:3d}% ({done}/{self.total} messages, {time.time() - self.start:.1f} s)"
        sys.stderr.write(("\r" + line) if self.tty else (line + "\n"))
        if self.tty and done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


class BagError(Exception):
    """The file is not a readable ROS bag."""


U32, U64, TIME = struct.Struct("<I"), struct.Struct("<Q"), struct.Struct("<II")
OP_CONNECTION, OP_MESSAGE, OP_CHUNK_INFO = 7, 2, 6
OP_FIELD, CONN_FIELD = U32.pack(4) + b"op=", U32.pack(9) + b"conn="  # (length, name=) of a header field


def header_fields(buf):
    """A bag record header (length-prefixed name=value fields) as {name: value bytes}."""
    out, i = {}, 0
    while i < len(buf):
        (size,) = U32.unpack_from(buf, i)
        field = buf[i + 4:i + 4 + size]
        i += 4 + size
        k = field.index(b"=")
        out[field[:k]] = field[k + 1:]
    return out


def read_record(f):
    """(header fields, data) of the record at the file position; None at the end."""
    raw = f.read(4)
    if len(raw) < 4:
        return None
    header = f.read(U32.unpack(raw)[0])
    (size,) = U32.unpack(f.read(4))
    return header_fields(header), f.read(size)


class BagFile:
    """A sequential reader of ROS bag format 2.0 (what rosbag writes): the index at the end
    gives the connections, per-topic counts and chunk positions; the chunks are then read in
    file order and only the wanted connections deserialised. rosbag.Bag.read_messages seeks
    and parses every message through its index, several times slower on a long flight."""

    def __init__(self, path):
        self.path = path
        try:
            with open(path, "rb") as f:
                if f.readline() != b"#ROSBAG V2.0\n":
                    raise BagError("not a ROS bag (no '#ROSBAG V2.0' at its start)")
                bag_header = read_record(f)
                index_pos = U64.unpack(bag_header[0][b"index_pos"])[0] if bag_header else 0
                if not index_pos or index_pos >= os.path.getsize(path):
                    raise BagError("the bag has no index (still recording, or cut short: `rosbag reindex` it)")
                f.seek(index_pos)
                self.connections, self.chunks = {}, []
                while (rec := read_record(f)) is not None:
                    header, data = rec
                    op = header[b"op"][0]
                    if op == OP_CONNECTION:
                        fields = header_fields(data)
                        self.connections[U32.unpack(header[b"conn"])[0]] = {
                            "topic": fields[b"topic"].decode(), "type": fields[b"type"].decode(),
                            "md5sum": fields[b"md5sum"].decode(), "definition": fields[b"message_definition"].decode()}
                    elif op == OP_CHUNK_INFO:
                        counts = dict(struct.iter_unpack("<II", data))
                        self.chunks.append((U64.unpack(header[b"chunk_pos"])[0], TIME.unpack(header[b"start_time"]),
                                            TIME.unpack(header[b"end_time"]), counts))
        except (KeyError, IndexError, struct.error, ValueError) as e:
            raise BagError(f"malformed bag record ({type(e).__name__}: {e})")
        self.chunks.sort()
        self.counts = {}
        for _, _, _, counts in self.chunks:
            for conn, n in counts.items():
                topic = self.connections[conn]["topic"]
                self.counts[topic] = self.counts.get(topic, 0) + n
        self.start = min((c[1][0] + 1e-9 * c[1][1] for c in self.chunks), default=None)
        self.end = max((c[2][0] + 1e-9 * c[2][1] for c in self.chunks), default=None)

    def message_class(self, conn):
        import genpy.dynamic

        c = self.connections[conn]
        return genpy.dynamic.generate_dynamic(c["type"], c["definition"])[c["type"]]

    def read(self, topics, progress=None):
        """(topic, message) of the wanted topics, chunk by chunk in file order."""
        import genpy

        try:
            yield from self._read(topics, progress)
        except (KeyError, IndexError, struct.error, ValueError, TypeError, OSError, genpy.DeserializationError) as e:
            raise BagError(f"damaged chunk ({type(e).__name__}: {e})")

    def _read(self, topics, progress):
        import bz2

        wanted = {conn: (c["topic"], self.message_class(conn)) for conn, c in self.connections.items()
                  if c["topic"] in topics}
        total = sum(n for _, _, _, counts in self.chunks for conn, n in counts.items() if conn in wanted)
        done = 0
        with open(self.path, "rb") as f:
            for pos, _, _, counts in self.chunks:
                if not any(conn in wanted for conn in counts):
                    continue
                f.seek(pos)
                header, data = read_record(f)
                compression = header[b"compression"]
                if compression == b"lz4":
                    import roslz4
                    data = roslz4.decompress(data)
                elif compression == b"bz2":
                    data = bz2.decompress(data)
                i, n = 0, len(data)
                while i < n:
                    # Only op and conn of a record's header matter here: found in place with
                    # their length prefixes (a header_fields dict per message was a third of
                    # the reading time).
                    (h_size,) = U32.unpack_from(data, i)
                    h_end = i + 4 + h_size
                    op = data.find(OP_FIELD, i + 4, h_end)
                    conn = data.find(CONN_FIELD, i + 4, h_end)
                    (d_size,) = U32.unpack_from(data, h_end)
                    i = h_end + 4
                    if data[op + len(OP_FIELD)] == OP_MESSAGE:
                        target = wanted.get(U32.unpack_from(data, conn + len(CONN_FIELD))[0])
                        if target is not None:
                            msg = target[1]()
                            msg.deserialize(data[i:i + d_size])
                            yield target[0], msg
                            done += 1
                            if progress and done % 2000 == 0:
                                progress.update(done)
                    i += d_size
        if progress:
            progress.update(total)
        self.total_read = done


def read_bag(path, prefix=None, quiet=False):
    """The streams of EXTRACTORS as numpy arrays (stamps in ns, int64), the diagnostics as
    {status name: {key: [(stamp ns, value)]}} and the bag's summary."""
    if not os.path.isfile(path):
        raise OSError(f"no such file: {path}")
    bag = BagFile(path)
    counts = bag.counts
    prefix = prefix if prefix is not None else find_prefix(counts)
    wanted = {prefix + topic: stream for stream, (topic, _) in EXTRACTORS.items()}
    if DIAGNOSTICS in counts:
        wanted[DIAGNOSTICS] = "diagnostics"
    topics = [t for t in wanted if t in counts]
    total = sum(counts[t] for t in topics)
    rows = {stream: [] for stream in EXTRACTORS}
    diagnostics = {}
    progress = None if quiet else Progress(total, f"reading {os.path.basename(path)}")
    for topic, msg in bag.read(set(topics), progress):
        stream = wanted[topic]
        if stream == "diagnostics":
            read_diagnostics(msg, diagnostics)
        else:
            rows[stream].append(EXTRACTORS[stream][1](msg))
    summary = {"path": os.path.abspath(path), "prefix": prefix,
               "duration_s": bag.end - bag.start if bag.start is not None else 0.0, "start_stamp_s": bag.start,
               "topics": counts}
    streams = {}
    for stream, r in rows.items():
        if not r:
            continue
        if stream == "status":  # the state name is a string: kept apart
            r.sort(key=lambda x: x[0])
            streams[stream] = (np.array([x[0] for x in r], dtype=np.int64), np.array([x[1] for x in r]),
                               [x[2] for x in r])
            continue
        a = np.array(r, dtype=float)
        order = np.argsort(a[:, 0], kind="stable")
        stamps = np.array([r[i][0] for i in order], dtype=np.int64)  # exact ns (float loses them)
        streams[stream] = (stamps, a[order, 1:])
    return streams, diagnostics, summary


def read_diagnostics(msg, out):
    stamp = msg.header.stamp.to_nsec()
    for status in msg.status:
        values = out.setdefault(status.name, {})
        for kv in status.values:
            try:
                values.setdefault(kv.key, []).append((stamp, float(kv.value)))
            except ValueError:
                pass  # a text value (converged: True ...): not a figure


# ------------------------------------------------------------------------------------ the figures

def need(streams, *names):
    missing = ["/" + EXTRACTORS[n][0] for n in names if n not in streams]
    if missing:
        raise Skip("the bag has no " + ", ".join(missing))


def metric(value, unit, method, **extra):
    out = {"value": value, "unit": unit, "method": method}
    out.update(extra)
    return out


class Flight:
    """The streams of one bag and the pairings the figures share (estimate with truth, samples
    with the setpoint and the flight state)."""

    def __init__(self, streams, diagnostics, settle_time):
        self.s, self.diag, self.settle_time = streams, diagnostics, settle_time
        firsts = [v[0][0] for v in streams.values() if len(v[0])]
        self.t0_ns = int(min(firsts)) if firsts else 0
        lasts = [v[0][-1] for v in streams.values() if len(v[0])]
        self.t_end = (max(lasts) - self.t0_ns) * 1e-9 if lasts else 0.0
        self._alignment = None
        self._origin_fits = None

    def t(self, stamps):
        """Seconds since the first stamp of the bag."""
        return (np.asarray(stamps, dtype=np.int64) - self.t0_ns) * 1e-9

    def phase_at(self, stamps):
        """fusion/state phase of each stamp's own fusion/state (-1: none with that stamp)."""
        f_stamps, f = self.s["fusion"]
        i = np.clip(np.searchsorted(f_stamps, stamps), 0, len(f_stamps) - 1)
        return np.where(f_stamps[i] == stamps, f[i, 0], -1)

    def healthy_odom(self):
        """(stamps, positions) of /odom while its own fusion/state was HEALTHY (all /odom when
        the bag has no fusion/state)."""
        need(self.s, "odom")
        stamps, o = self.s["odom"]
        if "fusion" in self.s:
            keep = self.phase_at(stamps) == PHASE_HEALTHY
            stamps, o = stamps[keep], o[keep]
        if not len(stamps):
            raise Skip("no HEALTHY /odom sample (fusion/state never HEALTHY)")
        return stamps, o

    def truth_at(self, stamps):
        """Truth positions at the stamps: the sample of the same stamp (the simulator stamps
        ground_truth/odom as the IMU sample the estimate answers), else linear interpolation;
        NaN outside the truth's time span or in a gap of more than 10 ms (evo's association)."""
        t_stamps, tr = self.s["truth"]
        i = np.clip(np.searchsorted(t_stamps, stamps), 0, len(t_stamps) - 1)
        exact = t_stamps[i] == stamps
        out = np.empty((len(stamps), 3))
        out[exact] = tr[i[exact], :3]
        rest = ~exact
        if rest.any():
            tq, tt = self.t(stamps[rest]), self.t(t_stamps)
            out[rest] = np.column_stack([np.interp(tq, tt, tr[:, k]) for k in range(3)])
            j = np.clip(np.searchsorted(t_stamps, stamps[rest]), 1, len(t_stamps) - 1)
            gap = (t_stamps[j] - t_stamps[j - 1]) * 1e-9
            bad = (stamps[rest] < t_stamps[0]) | (stamps[rest] > t_stamps[-1]) | (gap > 0.01)
            out[np.flatnonzero(rest)[bad]] = np.nan
        return out

    def pairs(self):
        """(stamps, p_est, p_true) of the HEALTHY /odom samples that have a truth."""
        need(self.s, "odom", "truth")
        stamps, o = self.healthy_odom()
        p_true = self.truth_at(stamps)
        ok = np.all(np.isfinite(p_true), axis=1)
        if ok.sum() < 3:
            raise Skip("fewer than 3 HEALTHY /odom samples with a ground truth")
        return stamps[ok], o[ok, :3], p_true[ok]

    def alignment(self):
        """(R, t) with p_true ~= R p_est + t: the SE(3) fit of the ATE (None without truth)."""
        if self._alignment is None:
            try:
                _, p_est, p_true = self.pairs()
                self._alignment = umeyama_align(p_est, p_true)[1:]
            except Skip:
                self._alignment = False
        return self._alignment or None

    def origin_at(self, stamps):
        """fusion/state origin_reset_count at each stamp (the last state at or before it; -1
        before the first)."""
        f_stamps, f = self.s["fusion"]
        k = np.searchsorted(f_stamps, stamps, side="right") - 1
        return np.where(k >= 0, f[np.maximum(k, 0), 6], -1)

    def origin_fits(self):
        """{origin_reset_count: (R, t, samples)}: the SE(3) fit p_true ~= R p_est + t of each
        estimator origin's own scored samples (the fuser moves its origin at every
        re-initialisation); empty without fusion/state."""
        if self._origin_fits is None:
            self._origin_fits = {}
            if "fusion" in self.s:
                stamps, p_est, p_true = self.pairs()
                origin = self.origin_at(stamps)
                for value in np.unique(origin):
                    sel = origin == value
                    if sel.sum() >= 3:
                        self._origin_fits[int(value)] = umeyama_align(p_est[sel], p_true[sel])[1:] + (sel,)
        return self._origin_fits

    def truth_in_estimate_frame(self, stamps):
        """Truth positions at the stamps mapped into the estimator's `world` (where /odom and
        /setpoint live): by the inverse of the SE(3) fit of the origin current at each stamp,
        else of the ATE's fit over the whole flight."""
        R, t = self.alignment()
        p = self.truth_at(stamps)
        out = (p - t) @ R
        if self.origin_fits():
            origin = self.origin_at(stamps)
            for value, (R_o, t_o, _) in self.origin_fits().items():
                sel = origin == value
                out[sel] = (p[sel] - t_o) @ R_o
        return out

    def setpoint_at(self, stamps):
        """p* at the stamps from the last /setpoint before each, moved along its own v* and a*
        (NaN where none is younger than SETPOINT_MAX_AGE)."""
        sp_stamps, sp = self.s["setpoint"]
        k = np.searchsorted(sp_stamps, stamps, side="right") - 1
        out = np.full((len(stamps), 3), np.nan)
        ok = k >= 0
        dt = np.where(ok, (stamps - sp_stamps[np.maximum(k, 0)]) * 1e-9, np.inf)
        ok &= dt <= SETPOINT_MAX_AGE
        kk, d = k[ok], dt[ok][:, None]
        out[ok] = sp[kk, 0:3] + sp[kk, 3:6] * d + 0.5 * sp[kk, 6:9] * d * d
        speed = np.full(len(stamps), np.nan)
        speed[ok] = np.linalg.norm(sp[kk, 3:6], axis=1)
        return out, speed

    def state_at(self, stamps):
        """Controller state at each stamp (-1 before the first controller/status)."""
        st_stamps, states, _ = self.s["status"]
        k = np.searchsorted(st_stamps, stamps, side="right") - 1
        return np.where(k >= 0, states[np.maximum(k, 0)], -1)

    def first_hold(self):
        st_stamps, states, _ = self.s["status"]
        hold = np.flatnonzero(np.isin(states, HOLD_STATES))
        return st_stamps[hold[0]] if len(hold) else None

    def scored_samples(self):
        """HEALTHY /odom stamps in POSITION_HOLD or TRACKING, settle_time after the first hold,
        with a setpoint: (stamps, p_est, p*, setpoint speed)."""
        need(self.s, "odom", "setpoint", "status")
        stamps, o = self.healthy_odom()
        first = self.first_hold()
        if first is None:
            raise Skip("the controller never reached POSITION_HOLD or TRACKING")
        keep = np.isin(self.state_at(stamps), HOLD_STATES) & (stamps >= first + int(self.settle_time * 1e9))
        p_sp, speed = self.setpoint_at(stamps)
        keep &= np.all(np.isfinite(p_sp), axis=1)
        if not keep.any():
            raise Skip(f"no HEALTHY /odom sample in hold with a setpoint after the first {self.settle_time:g} s of hold")
        return stamps[keep], o[keep, :3], p_sp[keep], speed[keep]


def error_figures(err):
    norm = np.linalg.norm(err, axis=1)
    return {"rms": float(np.sqrt(np.mean(norm ** 2))), "mean": float(norm.mean()), "max": float(norm.max()),
            "rms_xyz": [float(x) for x in np.sqrt(np.mean(err ** 2, axis=0))], "samples": int(len(err))}


def ate_metrics(fl):
    stamps, p_est, p_true = fl.pairs()
    out = {}
    s, R, t = umeyama_align(p_est, p_true)
    err = p_true - (p_est @ R.T + t)
    fig = error_figures(err)
    out["ate"] = metric(fig.pop("rms"), "m", (
        "RMS over the HEALTHY /odom samples (fusion/state of the same stamp HEALTHY) of |p_true - (R p_est + t)|, "
        "p_true the ground_truth/odom sample of the same stamp (else interpolated), (R, t) the SE(3) least-squares "
        "fit of the positions (Umeyama, no scale): what `evo_ape tum truth.tum estimate.tum -a` computes"),
        alignment={"type": "SE(3) position fit (rotation + translation, no scale)",
                   "yaw_deg": math.degrees(math.atan2(R[1, 0], R[0, 0])),
                   "tilt_deg": math.degrees(math.acos(max(-1.0, min(1.0, R[2, 2])))),
                   "translation_m": [float(x) for x in t]}, **fig)
    fig = error_figures(p_true - p_est)
    out["ate_no_alignment"] = metric(fig.pop("rms"), "m", (
        "as ate, without alignment (estimator world taken as the simulator's): `evo_ape tum truth.tum estimate.tum`"),
        **fig)
    try:
        out["ate_per_origin"] = ate_per_origin(fl, stamps, p_est, p_true)
    except Skip as e:
        out["ate_per_origin"] = {"skipped": str(e)}
    o_stamps, o = fl.s["odom"]
    i = np.searchsorted(o_stamps, stamps)
    yaw_est = [quat_to_rpy(*q)[2] for q in o[i, 3:7]]
    t_stamps, tr = fl.s["truth"]
    j = np.clip(np.searchsorted(t_stamps, stamps), 0, len(t_stamps) - 1)
    yaw_true = [quat_to_rpy(*q)[2] for q in tr[j, 3:7]]
    R4, t4 = align_by_heading(p_est, yaw_est, p_true, yaw_true)
    fig = error_figures(p_true - (p_est @ R4.T + t4))
    out["ate_yaw_translation"] = metric(fig.pop("rms"), "m", (
        "as ate, aligned by yaw (mean heading difference of /odom and the truth) and translation (mean offset): "
        "gravity fixes roll and pitch, so this 4-DoF fit is the one a VIO is judged by"), **fig)
    return out


def ate_per_origin(fl, stamps, p_est, p_true):
    """As ate, each estimator origin aligned on its own (Flight.origin_fits), the RMS taken over
    all samples."""
    need(fl.s, "fusion")
    fits = fl.origin_fits()
    if not fits:
        raise Skip("no estimator origin with 3 scored samples")
    sq, segs = [], []
    for value, (R, t, sel) in fits.items():
        e = np.sum((p_true[sel] - (p_est[sel] @ R.T + t)) ** 2, axis=1)
        sq.append(e)
        segs.append({"origin_reset_count": value, "samples": int(sel.sum()), "rms": float(np.sqrt(e.mean())),
                     "from_s": float(fl.t(stamps[sel][0])), "yaw_deg": math.degrees(math.atan2(R[1, 0], R[0, 0]))})
    e = np.concatenate(sq)
    return metric(float(np.sqrt(e.mean())), "m", (
        "as ate, but every estimator origin (fusion/state origin_reset_count, which moves at each re-initialisation) "
        "SE(3)-aligned on its own; equals ate when the flight kept one origin"), segments=segs, samples=int(len(e)))


def tracking_metrics(fl):
    stamps, p_est, p_sp, speed = fl.scored_samples()
    hover = speed < HOVER_SPEED
    out = {}
    scope = (f"HEALTHY /odom samples in POSITION_HOLD or TRACKING from {fl.settle_time:g} s after the first hold, "
             f"p* the last /setpoint moved along its v* and a* (none older than {SETPOINT_MAX_AGE:g} s)")
    fig = error_figures(p_est - p_sp)
    out["tracking_error_estimate"] = metric(fig.pop("rms"), "m", "RMS of |p_est - p*| (what the controller sees) over "
                                            + scope, **fig)
    if hover.any():
        fig = error_figures(p_est[hover] - p_sp[hover])
        out["hover_rms_estimate"] = metric(fig.pop("rms"), "m", f"as tracking_error_estimate, samples whose setpoint "
                                           f"speed is below {HOVER_SPEED:g} m/s only", **fig)
    else:
        out["hover_rms_estimate"] = {"skipped": f"no hold sample with a setpoint speed below {HOVER_SPEED:g} m/s"}
    if fl.alignment() is None:
        reason = "no ground truth paired with HEALTHY /odom (the bag has no /ground_truth/odom)"
        out["tracking_error"] = {"skipped": reason}
        out["hover_rms"] = {"skipped": reason}
        return out
    p_true = fl.truth_in_estimate_frame(stamps)
    ok = np.all(np.isfinite(p_true), axis=1)
    fig = error_figures(p_true[ok] - p_sp[ok])
    out["tracking_error"] = metric(fig.pop("rms"), "m", "RMS of |p_true - p*| (how the vehicle really flew), p_true "
                                   "mapped into the estimator's world by the inverse of its origin's SE(3) fit "
                                   "(ate_per_origin's), over " + scope,
                                   **fig)
    if (hover & ok).any():
        fig = error_figures(p_true[hover & ok] - p_sp[hover & ok])
        out["hover_rms"] = metric(fig.pop("rms"), "m", f"as tracking_error, samples whose setpoint speed is below "
                                  f"{HOVER_SPEED:g} m/s only", **fig)
    else:
        out["hover_rms"] = {"skipped": f"no hold sample with a setpoint speed below {HOVER_SPEED:g} m/s"}
    return out


def segments(times, flag):
    """(start, end) of the runs where flag is true; end None when the run lasts to the end."""
    out = []
    edges = np.diff(flag.astype(int))
    starts = list(np.flatnonzero(edges == 1) + 1)
    ends = list(np.flatnonzero(edges == -1) + 1)
    if flag[0]:
        starts.insert(0, 0)
    for k, s in enumerate(starts):
        e = ends[k] if k < len(ends) else None
        out.append((float(times[s]), None if e is None else float(times[e])))
    return out


def fusion_metrics(fl):
    need(fl.s, "fusion")
    stamps, f = fl.s["fusion"]
    t, phase = fl.t(stamps), f[:, 0]
    out = {}
    init = np.flatnonzero(phase == PHASE_INITIALISING)
    healthy = np.flatnonzero(phase == PHASE_HEALTHY)
    if len(init) and len(healthy) and healthy[-1] > init[0]:
        first_healthy = healthy[healthy > init[0]][0]
        out["scale_convergence_time"] = metric(float(t[first_healthy] - t[init[0]]), "s", (
            "fusion/state: from the first INITIALISING sample (the VO's first good measurements) to the first HEALTHY "
            "one (scale converged: docs/fusion.md)"), scale_at_convergence=float(f[first_healthy, 1]),
            converged_at_s=float(t[first_healthy]))
    else:
        out["scale_convergence_time"] = {"skipped": "fusion/state never went from INITIALISING to HEALTHY"}
    # Re-initialisations: every time the fuser left HEALTHY, until HEALTHY again.
    losses = []
    if len(healthy):
        after = np.arange(len(phase)) >= healthy[0]
        for start, end in segments(t, after & (phase != PHASE_HEALTHY)):
            losses.append({"start_s": start, "end_s": end, "duration_s": None if end is None else end - start,
                           "recovered": end is not None})
    durations = [x["duration_s"] for x in losses if x["duration_s"] is not None]
    out["reinitialisations"] = metric(len(losses), "count", (
        "fusion/state: times the fuser left HEALTHY after its first HEALTHY sample; each period lasts until HEALTHY "
        "again (duration [s]; null: not back by the end of the bag)"), periods=losses,
        total_duration_s=float(sum(durations)), origin_resets=int(f[-1, 6]))
    if "vo" in fl.s:
        v_stamps, v = fl.s["vo"]
        out["vo_tracking_ratio"], out["vo_reinitialisations"] = vo_metrics(fl.t(v_stamps), v)
    else:
        out["vo_tracking_ratio"] = {"skipped": "the bag has no /vo/status"}
        out["vo_reinitialisations"] = {"skipped": "the bag has no /vo/status"}
    return out


def vo_metrics(t, v):
    stage = v[:, 0]
    tracking = np.flatnonzero(stage == STAGE_TRACKING)
    if not len(tracking):
        return {"skipped": "vo/status never TRACKING"}, {"skipped": "vo/status never TRACKING"}
    after = stage[tracking[0]:]
    ratio = metric(float(np.mean(after == STAGE_TRACKING)), "fraction", (
        "vo/status: share of frames with stage TRACKING from the first TRACKING frame on"),
        frames=int(len(after)), all_frames_ratio=float(np.mean(stage == STAGE_TRACKING)),
        mean_tracked_features=float(np.mean(v[tracking, 2])), mean_tracking_quality=float(np.mean(v[tracking, 1])))
    lost = []
    for start, end in segments(t[tracking[0]:], after != STAGE_TRACKING):
        lost.append({"start_s": start, "end_s": end, "duration_s": None if end is None else end - start})
    resets = metric(int(v[-1, 5] - v[tracking[0], 5]), "count", (
        "vo/status: new VO maps (reset_count increments) after the first TRACKING frame; periods: each stretch "
        "without TRACKING (relocalising or re-initialising) until TRACKING again"), lost_periods=lost,
        lost_duration_s=float(sum(x["duration_s"] for x in lost if x["duration_s"] is not None)))
    return ratio, resets


def state_metrics(fl):
    need(fl.s, "status")
    stamps, states, names = fl.s["status"]
    t = fl.t(stamps)
    per_state = {}
    change = np.flatnonzero(np.r_[True, states[1:] != states[:-1]])
    ends = np.r_[t[change[1:]], t[-1]]
    for k, e in zip(change, ends):
        per_state[names[k]] = per_state.get(names[k], 0.0) + float(e - t[k])
    return {"flight_state_time": metric(per_state, "s", (
        "controller/status: time from each state change to the next (the last state until the last status message)"),
        transitions=[{"t_s": float(t[k]), "state": names[k]} for k in change])}


def cpu_metrics(fl):
    """CPU time per node from /diagnostics: a status whose values carry `cpu_time [s]` (the
    process's cumulative CPU time) or `cpu [%]` (of one core over the last wall-clock second),
    and the total of the processes. Nodelets in one manager report the manager's figures, each
    with the same `pid`: the total counts a process once."""
    out, by_process = {}, {}
    for name, values in fl.diag.items():
        cum = [v for k, v in values.items() if k.lower().startswith("cpu_time")]
        pct = [v for k, v in values.items() if k.lower().startswith("cpu") and "%" in k]
        pid = values.get("pid")
        entry = {}
        if cum and len(cum[0]) >= 2:
            (s0, c0), (s1, c1) = cum[0][0], cum[0][-1]
            entry = {"cpu_time_s": c1 - c0, "percent_of_one_core": 100.0 * (c1 - c0) / max((s1 - s0) * 1e-9, 1e-9)}
        if pct:  # wall clock: the stamps are the ROS clock's, which a lockstep runs faster
            entry["percent_of_one_core"] = float(np.mean([x[1] for x in pct[0]]))
        if not entry:
            continue
        if pid:
            entry["pid"] = int(pid[-1][1])
        out[name] = entry
        by_process.setdefault(entry.get("pid", name), []).append(name)
    if not out:
        raise Skip("not recorded: no /diagnostics status carries a `cpu_time [s]` or `cpu [%]` value")
    for names in by_process.values():
        scope = "manager" if len(names) > 1 else "process"
        for n in names:
            out[n]["cpu_scope"] = scope
    first = [out[names[0]] for names in by_process.values()]
    total = {"percent_of_one_core": float(sum(e["percent_of_one_core"] for e in first)), "processes": len(first)}
    if all("cpu_time_s" in e for e in first):
        total["cpu_time_s"] = float(sum(e["cpu_time_s"] for e in first))
    return {"cpu_per_node": metric(out, "s and % of one core", (
        "/diagnostics: per status, the increase of its cumulative `cpu_time [s]` over the bag and the mean of its "
        "`cpu [%]` (of one core, wall clock; without one, the increase as a share of the elapsed stamps); "
        "statuses with one `pid` are nodelets of one manager (cpu_scope manager: the manager's figures); total: "
        "each process once"), total=total)}


def scale_truth(fl):
    """Per VO map (vo/status reset_count): its true scale [VO units/m], the Sim(3) fit of its
    vo/pose positions to the truth at their stamps; [(t_from, t_to, scale)]."""
    need(fl.s, "vo_pose", "vo", "truth")
    p_stamps, p = fl.s["vo_pose"]
    v_stamps, v = fl.s["vo"]
    i = np.clip(np.searchsorted(v_stamps, p_stamps), 0, len(v_stamps) - 1)
    maps = np.where(v_stamps[i] == p_stamps, v[i, 5], -1)
    p_true = fl.truth_at(p_stamps)
    out = []
    for m in np.unique(maps[maps >= 0]):
        sel = (maps == m) & np.all(np.isfinite(p_true), axis=1)
        fit = sim3_align(p_true[sel], p[sel]) if sel.sum() >= 3 else None
        if fit is not None:
            ts = fl.t(p_stamps[sel])
            out.append((float(ts[0]), float(ts[-1]), fit[0]))
    return out


def scale_metrics(fl):
    need(fl.s, "fusion")
    stamps, f = fl.s["fusion"]
    healthy = f[:, 0] == PHASE_HEALTHY
    if not healthy.any():
        raise Skip("fusion/state never HEALTHY")
    k = np.flatnonzero(healthy)[-1]
    out = {"scale_final": metric(float(f[k, 1]), "VO units/m", "fusion/state scale lambda of the last HEALTHY sample",
                                 std=float(math.sqrt(max(f[k, 2], 0.0))))}
    try:
        truths = scale_truth(fl)
    except Skip:
        return out
    t_k = float(fl.t(stamps[k]))
    current = [s for a, b, s in truths if a <= t_k + 1e-9]
    if current:
        out["scale_final"]["true_value"] = current[-1]
        out["scale_final"]["error_pct"] = 100.0 * (float(f[k, 1]) / current[-1] - 1.0)
        out["scale_final"]["true_value_method"] = ("Sim(3) fit of the current VO map's vo/pose positions to the "
                                                   "truth at their stamps")
    return out


# ------------------------------------------------------------------------------------------ plots

def decimate(n):
    return slice(None, None, max(1, n // PLOT_POINTS))


def with_gaps(t, y, max_gap=0.2):
    """y with NaN rows inserted where t jumps by more than max_gap, so lines do not bridge gaps."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(t) < 2:
        return t, y
    cut = np.flatnonzero(np.diff(t) > max_gap) + 1
    return np.insert(t, cut, np.nan), np.insert(y, cut, np.nan, axis=0)


def new_figure(plt, rows, title, height=2.4):
    fig, axes = plt.subplots(rows, 1, figsize=(10, height * rows + 0.8), sharex=True, squeeze=False)
    fig.suptitle(title)
    return fig, axes[:, 0]


def plot_trajectory(fl, plt, path):
    need(fl.s, "odom")
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)

    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(111, projection="3d")
    stamps, o = fl.healthy_odom()
    d = decimate(len(stamps))
    _, pe = with_gaps(fl.t(stamps)[d], o[d, :3])
    ax.plot(pe[:, 0], pe[:, 1], pe[:, 2], color=COLOURS["estimate"], label="estimate (/odom, HEALTHY)")
    if fl.alignment() is not None:
        t_stamps, _ = fl.s["truth"]
        d = decimate(len(t_stamps))
        pt = fl.truth_in_estimate_frame(t_stamps[d])
        ax.plot(pt[:, 0], pt[:, 1], pt[:, 2], color=COLOURS["truth"], lw=1, label="ground truth (SE(3)-aligned)")
    if "setpoint" in fl.s:
        sp_stamps, sp = fl.s["setpoint"]
        d = decimate(len(sp_stamps))
        _, ps = with_gaps(fl.t(sp_stamps)[d], sp[d, :3])
        ax.plot(ps[:, 0], ps[:, 1], ps[:, 2], color=COLOURS["setpoint"], ls="--", lw=1.5, label="setpoint (/setpoint)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("3D trajectory in the estimator's world frame")
    ax.legend(loc="upper left")
    equal_3d(ax)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def equal_3d(ax):
    lims = np.array([ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()])
    centre, half = lims.mean(axis=1), max((lims[:, 1] - lims[:, 0]).max() / 2, 0.25)
    ax.set_xlim3d(centre[0] - half, centre[0] + half)
    ax.set_ylim3d(centre[1] - half, centre[1] + half)
    ax.set_zlim3d(max(centre[2] - half, lims[2, 0] - 0.05), centre[2] + half)


STATE_NOTE = "background: green POSITION_HOLD, blue TRACKING, orange OPEN_LOOP_HOVER, red LANDING, grey the others"


def shade_states(fl, axes):
    """Light background per flight state, so a response can be read against what the
    controller was doing."""
    if "status" not in fl.s:
        return
    stamps, states, names = fl.s["status"]
    t = fl.t(stamps)
    change = np.flatnonzero(np.r_[True, states[1:] != states[:-1]])
    ends = np.r_[t[change[1:]], fl.t_end]
    cmap = {STATE_POSITION_HOLD: "#e8f4e8", STATE_TRACKING: "#e8eef8", STATE_OPEN_LOOP_HOVER: "#fbeedd",
            STATE_LANDING: "#f8e0e0"}
    for k, e in zip(change, ends):
        colour = cmap.get(int(states[k]), "#f4f4f4")
        for ax in axes:
            ax.axvspan(t[k], e, color=colour, lw=0, zorder=0)


def plot_axes(fl, plt, path, title, series, names, unit, note):
    """Three stacked time plots, one per axis, over the flight states. series: (t, values N x 3,
    style kwargs, label); note ends the time axis' label."""
    fig, axes = new_figure(plt, 3, title)
    shade_states(fl, axes)
    for k, (ax, name) in enumerate(zip(axes, names)):
        for ts, values, style, label in series:
            ax.plot(ts, values[:, k], label=label, **style)
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[-1].set_xlabel("time since the start of the bag [s]\n" + note, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def plot_position_axes(fl, plt, path):
    need(fl.s, "odom", "setpoint")
    sp_stamps, sp = fl.s["setpoint"]
    o_stamps, o = fl.s["odom"]
    d_sp, d_o = decimate(len(sp_stamps)), decimate(len(o_stamps))
    # The setpoint as a wide pale band: the response lines are drawn over it and stay readable.
    series = [with_gaps(fl.t(sp_stamps)[d_sp], sp[d_sp, :3])
              + ({"color": COLOURS["setpoint"], "lw": 3, "alpha": 0.5}, "command p* (/setpoint)"),
              with_gaps(fl.t(o_stamps)[d_o], o[d_o, :3]) + ({"color": COLOURS["estimate"], "lw": 1}, "estimate (/odom)")]
    if fl.alignment() is not None:
        t_stamps, _ = fl.s["truth"]
        d = decimate(len(t_stamps))
        series.append((fl.t(t_stamps[d]), fl.truth_in_estimate_frame(t_stamps[d]),
                       {"color": COLOURS["truth"], "lw": 1, "ls": "--"}, "ground truth"))
    plot_axes(fl, plt, path, "Position command (/setpoint) against response, per axis (thesis fig. 5.15, 5.18, 5.21)",
              series, "xyz", "m", STATE_NOTE)


def rpy_rows(q):
    return np.array([quat_to_rpy(*row) for row in q])


def plot_attitude_axes(fl, plt, path):
    need(fl.s, "debug")
    if "imu" not in fl.s and "truth" not in fl.s:
        raise Skip("the bag has no /imu/data and no /ground_truth/odom (the attitude response)")
    sources = [("debug", slice(0, 4), {"color": COLOURS["setpoint"], "lw": 1}, "command R* (controller/debug)"),
               ("imu", slice(0, 4), {"color": COLOURS["estimate"], "lw": 1}, "estimate (/imu/data)"),
               ("truth", slice(3, 7), {"color": COLOURS["truth"], "lw": 1, "ls": "--"}, "ground truth")]
    series = []
    for stream, cols, style, label in sources:
        if stream in fl.s:
            stamps, q = fl.s[stream]
            d = decimate(len(stamps))
            series.append(with_gaps(fl.t(stamps)[d], np.unwrap(rpy_rows(q[d, cols]), axis=0)) + (style, label))
    plot_axes(fl, plt, path, "Attitude command (controller/debug) against response (thesis fig. 5.16, 5.19, 5.22)",
              series, ("roll", "pitch", "yaw"), "rad", STATE_NOTE + "; truth yaw in the simulator's frame")


def gyro_bias_series(fl):
    for name, values in sorted(fl.diag.items()):
        if all(k in values for k in GYRO_BIAS_KEYS):
            rows = [values[k] for k in GYRO_BIAS_KEYS]
            n = min(len(r) for r in rows)
            stamps = np.array([x[0] for x in rows[0][:n]], dtype=np.int64)
            return name, fl.t(stamps), np.array([[x[1] for x in r[:n]] for r in rows]).T
    return None


def plot_scale_bias(fl, plt, path):
    need(fl.s, "fusion")
    gyro = gyro_bias_series(fl)
    fig, axes = new_figure(plt, 3 if gyro else 2, "Visual scale and IMU biases")
    stamps, f = fl.s["fusion"]
    d = decimate(len(stamps))
    t = fl.t(stamps)[d]
    live = f[d, 0] != 0  # WAITING: no filter, its scale means nothing
    scale = np.where(live, f[d, 1], np.nan)
    std = np.sqrt(np.maximum(f[d, 2], 0.0))
    axes[0].plot(t, scale, color=COLOURS["estimate"], label="estimate lambda (fusion/state)")
    axes[0].fill_between(t, scale - 3 * std, scale + 3 * std, where=live, color=COLOURS["estimate"], alpha=0.2,
                         label="+-3 sigma")
    try:
        for k, (a, b, s) in enumerate(scale_truth(fl)):
            axes[0].plot([a, b], [s, s], color=COLOURS["truth"], ls="--", label="true scale of the VO map" if k == 0 else None)
    except Skip:
        pass
    finite = scale[np.isfinite(scale)]
    if finite.size:
        lo, hi = np.percentile(finite, [1, 99])
        pad = max(0.1 * (hi - lo), 0.05 * abs(hi), 1e-3)
        axes[0].set_ylim(lo - pad, hi + pad)
    axes[0].set_ylabel("scale [VO units/m]")
    axes[0].legend(loc="upper right", fontsize=8)
    for k, name in enumerate("xyz"):
        axes[1].plot(t, np.where(live, f[d, 3 + k], np.nan), label=f"b_{name}")
    axes[1].set_ylabel("accel bias [m/s^2]")
    axes[1].legend(loc="upper right", fontsize=8, ncol=3)
    if gyro:
        name, tg, b = gyro
        for k, axis in enumerate("xyz"):
            axes[2].plot(tg, np.degrees(b[:, k]), marker=".", label=f"b_{axis}")
        axes[2].set_ylabel("gyro bias [deg/s]")
        axes[2].legend(loc="upper right", fontsize=8, ncol=3, title=f"/diagnostics '{name}'", title_fontsize=7)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time since the start of the bag [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    if not gyro:
        return "gyro bias not shown: no /diagnostics status with gyro_bias_{x,y,z} [rad/s] (attitude_filter)"
    return None


def plot_vo_quality(fl, plt, path):
    need(fl.s, "vo")
    stamps, v = fl.s["vo"]
    t = fl.t(stamps)
    fig, axes = new_figure(plt, 3, "Visual odometry quality (vo/status)")
    # Stretches without any frame (a camera blackout): hatched, the lines not drawn across.
    period = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    gaps = np.flatnonzero(np.diff(t) > 3 * period) if period > 0 else []
    for k in gaps:
        for ax in axes:
            ax.axvspan(t[k], t[k + 1], facecolor="none", hatch="//", edgecolor="0.6", lw=0,
                       label="no frame" if ax is axes[0] and k == gaps[0] else None)
    t_gap, v = with_gaps(t, v, 3 * period) if period > 0 else (t, v)
    t = t_gap
    axes[0].step(t, v[:, 0], where="post", color="black", lw=1)
    if len(gaps):
        axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_yticks(sorted(STAGE_NAMES))
    axes[0].set_yticklabels([STAGE_NAMES[k] for k in sorted(STAGE_NAMES)], fontsize=7)
    axes[0].set_ylabel("stage")
    axes[1].plot(t, v[:, 1], color=COLOURS["estimate"], lw=1)
    axes[1].set_ylim(-0.05, 1.05)
    axes[1].set_ylabel("tracking quality [0-1]")
    axes[2].plot(t, v[:, 2], color=COLOURS["estimate"], lw=1, label="tracked features")
    axes[2].plot(t, v[:, 3], color="tab:orange", lw=1, label="local map points")
    axes[2].set_ylabel("count")
    axes[2].legend(loc="upper right", fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("image stamp since the start of the bag [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def plot_timing(fl, plt, path):
    stages = []
    if "vo" in fl.s and np.any(fl.s["vo"][1][:, 4] > 0):
        stages.append(("VO frame (vo/status processing_time)", 1e3 * fl.s["vo"][1][:, 4]))
    if "planner" in fl.s and np.any(fl.s["planner"][1][:, 0] > 0):
        stages.append(("planner cycle (planner/status plan_time)", 1e3 * fl.s["planner"][1][:, 0]))
    if not stages:
        raise Skip("no per-stage timing in the bag (vo/status processing_time all zero or absent: the VO emulator "
                   "reports none; no planner/status)")
    fig, axes = plt.subplots(1, len(stages), figsize=(5 * len(stages) + 1, 4), squeeze=False)
    fig.suptitle("Per-stage wall time")
    for ax, (label, ms) in zip(axes[0], stages):
        ax.hist(ms, bins=50, color=COLOURS["estimate"])
        p50, p99 = np.percentile(ms, [50, 99])
        for value, name, ls in ((p50, "median", "-"), (p99, "p99", "--")):
            ax.axvline(value, color="black", ls=ls, lw=1, label=f"{name} {value:.2f} ms")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("count")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def plot_errors(fl, plt, path):
    stamps, p_est, _ = fl.pairs()
    fig, axes = new_figure(plt, 2 if "setpoint" in fl.s and "status" in fl.s else 1, "Position errors over time")
    d = decimate(len(stamps))
    err = np.linalg.norm(fl.truth_in_estimate_frame(stamps) - p_est, axis=1)
    ts, e = with_gaps(fl.t(stamps)[d], err[d])
    axes[0].plot(ts, 100 * e, color=COLOURS["estimate"], lw=1, label="|truth - estimate|, each origin aligned (ate_per_origin)")
    axes[0].set_ylabel("estimate error [cm]")
    axes[0].legend(loc="upper right", fontsize=8)
    if len(axes) > 1:
        try:
            s_stamps, p_e, p_sp, _ = fl.scored_samples()
            d = decimate(len(s_stamps))
            ts, e1 = with_gaps(fl.t(s_stamps)[d], np.linalg.norm(p_e - p_sp, axis=1)[d])
            axes[1].plot(ts, 100 * e1, color=COLOURS["estimate"], lw=1, label="|estimate - setpoint|")
            pt = fl.truth_in_estimate_frame(s_stamps)
            ts, e2 = with_gaps(fl.t(s_stamps)[d], np.linalg.norm(pt - p_sp, axis=1)[d])
            axes[1].plot(ts, 100 * e2, color=COLOURS["truth"], lw=1, label="|truth - setpoint|")
            axes[1].legend(loc="upper right", fontsize=8)
        except Skip:
            pass
        axes[1].set_ylabel("tracking error [cm]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time since the start of the bag [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def plot_power(fl, plt, path):
    need(fl.s, "power")
    stamps, v = fl.s["power"]
    t = fl.t(stamps)
    fig, axes = new_figure(plt, 3, "Bus voltage, current and power (power/state; thesis figures 7.4, 7.7)")
    series = [(v[:, 0], "bus voltage [V]", "tab:blue"), (v[:, 1], "load current [A]", "tab:red"),
              (v[:, 0] * v[:, 1], "load power [W]", "tab:olive")]
    for ax, (y, label, colour) in zip(axes, series):
        ax.plot(t, y, color=colour, lw=1)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    reset = v[:, 2] > 0.5
    if np.any(reset):
        axes[0].plot(t[reset], np.zeros(int(np.sum(reset))), "k|", label="converter reset")
        axes[0].legend(loc="lower right", fontsize=8)
    axes[-1].set_xlabel("time since the start of the bag [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)


PLOTS = [  # (name, function, caption)
    ("trajectory_3d", plot_trajectory, "3D trajectory: ground truth, estimate and setpoint"),
    ("position_axes", plot_position_axes, "Per-axis position command against response"),
    ("attitude_axes", plot_attitude_axes, "Attitude command against response"),
    ("errors", plot_errors, "Estimate and tracking errors over time"),
    ("scale_bias", plot_scale_bias, "Scale and IMU biases over time"),
    ("vo_quality", plot_vo_quality, "VO stage, quality and tracked features over time"),
    ("timing", plot_timing, "Per-stage timing histograms"),
    ("power", plot_power, "Bus voltage, current and power (power/state)"),
]


# ----------------------------------------------------------------------------------------- output

def write_tum(path, stamps, rows):
    """TUM trajectory: stamp [s] x y z qx qy qz qw (rows: x y z qw qx qy qz)."""
    with open(path, "w") as f:
        for s, r in zip(stamps, rows):
            f.write(f"{s // 1000000000}.{s % 1000000000:09d} {r[0]:.9f} {r[1]:.9f} {r[2]:.9f} "
                    f"{r[4]:.9f} {r[5]:.9f} {r[6]:.9f} {r[3]:.9f}\n")


def write_trajectories(fl, out_dir):
    out = {}
    try:
        stamps, _ = fl.healthy_odom()
        o_stamps, o = fl.s["odom"]
        write_tum(os.path.join(out_dir, "estimate.tum"), stamps, o[np.searchsorted(o_stamps, stamps)])
        out["estimate.tum"] = "/odom while its own fusion/state was HEALTHY (the samples ate scores)"
    except Skip as e:
        out["estimate.tum"] = {"skipped": str(e)}
    if "truth" in fl.s:
        stamps, tr = fl.s["truth"]
        write_tum(os.path.join(out_dir, "truth.tum"), stamps, tr)
        out["truth.tum"] = "ground_truth/odom, every sample"
    else:
        out["truth.tum"] = {"skipped": "the bag has no /ground_truth/odom"}
    return out


HEADLINE = [  # (metric, label, scale, unit shown)
    ("ate", "ATE (SE(3)-aligned)", 100, "cm"),
    ("ate_per_origin", "ATE (SE(3) per estimator origin)", 100, "cm"),
    ("ate_yaw_translation", "ATE (yaw + translation)", 100, "cm"),
    ("hover_rms", "hover RMS (truth)", 100, "cm"),
    ("hover_rms_estimate", "hover RMS (estimate)", 100, "cm"),
    ("tracking_error", "tracking RMS (truth)", 100, "cm"),
    ("tracking_error_estimate", "tracking RMS (estimate)", 100, "cm"),
    ("scale_convergence_time", "scale convergence", 1, "s"),
    ("vo_tracking_ratio", "VO frames tracked", 100, "%"),
    ("reinitialisations", "estimator re-initialisations", 1, ""),
    ("vo_reinitialisations", "VO new maps", 1, ""),
]


def write_html(path, report):
    m = report["metrics"]
    rows = []
    for key, label, scale, unit in HEADLINE:
        entry = m.get(key)
        if entry is None:
            continue
        if "skipped" in entry:
            cell = f"<i>skipped: {html.escape(entry['skipped'])}</i>"
        else:
            v = entry["value"]
            cell = f"{v * scale:.2f} {unit}" if isinstance(v, float) else f"{v} {unit}"
        rows.append(f"<tr><td>{html.escape(label)}</td><td>{cell}</td></tr>")
    states = m.get("flight_state_time", {})
    if "value" in states:
        cell = ", ".join(f"{html.escape(k)} {v:.1f} s" for k, v in states["value"].items())
        rows.append(f"<tr><td>time per flight state</td><td>{cell}</td></tr>")
    cpu = m.get("cpu_per_node", {})
    cell = (", ".join(f"{html.escape(k)} {v['percent_of_one_core']:.1f} %" for k, v in cpu["value"].items())
            + f"; total {cpu['total']['percent_of_one_core']:.1f} % in {cpu['total']['processes']} process(es)"
            if "value" in cpu else f"<i>skipped: {html.escape(cpu.get('skipped', ''))}</i>")
    rows.append(f"<tr><td>CPU per node (of one core)</td><td>{cell}</td></tr>")
    figures = []
    for name, _, caption in PLOTS:
        p = report["plots"][name]
        if "file" in p:
            note = f"<br><small>{html.escape(p['note'])}</small>" if p.get("note") else ""
            figures.append(f'<figure><img src="{p["file"]}" alt="{html.escape(caption)}">'
                           f"<figcaption>{html.escape(caption)}{note}</figcaption></figure>")
        else:
            figures.append(f'<figure class="skipped"><figcaption>{html.escape(caption)}: '
                           f"<i>skipped: {html.escape(p['skipped'])}</i></figcaption></figure>")
    bag = report["bag"]
    skipped = [f"<li>{html.escape(k)}: {html.escape(v)}</li>" for k, v in report["skipped"].items()]
    with open(path, "w") as f:
        f.write(f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Flight report: {html.escape(os.path.basename(bag['path']))}</title>
<style>
body {{ font-family: sans-serif; margin: 1em 2em; }}
table {{ border-collapse: collapse; }} td {{ padding: 2px 12px; border-bottom: 1px solid #ddd; vertical-align: top; }}
.grid {{ display: flex; flex-wrap: wrap; gap: 1em; }} figure {{ margin: 0; max-width: 48%; }}
figure img {{ width: 100%; border: 1px solid #ccc; }} .skipped {{ color: #a00; }}
</style></head><body>
<h1>Flight report</h1>
<p>{html.escape(bag['path'])}: {bag['duration_s']:.1f} s, stack namespace {html.escape(bag['prefix'])},
ground truth {'present' if report['ground_truth'] else 'absent'}. Figures with units and methods:
<a href="metrics.json">metrics.json</a>; trajectories for evo: <a href="estimate.tum">estimate.tum</a>,
<a href="truth.tum">truth.tum</a>.</p>
<table>{''.join(rows)}</table>
<h2>Plots</h2><div class="grid">{''.join(figures)}</div>
<h2>Skipped</h2><ul>{''.join(skipped) or '<li>nothing</li>'}</ul>
</body></html>
""")


def make_report(bag_path, out_dir, prefix=None, settle_time=5.0, quiet=False):
    streams, diagnostics, summary = read_bag(bag_path, prefix, quiet)
    os.makedirs(out_dir, exist_ok=True)
    fl = Flight(streams, diagnostics, settle_time)
    metrics, skipped = {}, {}
    groups = [("ate", ["ate", "ate_no_alignment", "ate_per_origin", "ate_yaw_translation"], ate_metrics),
              ("tracking", ["tracking_error", "tracking_error_estimate", "hover_rms", "hover_rms_estimate"],
               tracking_metrics),
              ("fusion", ["scale_convergence_time", "reinitialisations", "vo_tracking_ratio", "vo_reinitialisations"],
               fusion_metrics),
              ("scale", ["scale_final"], scale_metrics),
              ("states", ["flight_state_time"], state_metrics),
              ("cpu", ["cpu_per_node"], cpu_metrics)]
    for _, keys, fn in groups:
        try:
            metrics.update(fn(fl))
        except Skip as e:
            for k in keys:
                metrics[k] = {"skipped": str(e)}
    for k, v in metrics.items():
        if "skipped" in v:
            skipped[k] = v["skipped"]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plots = {}
    for name, fn, _ in PLOTS:
        file = name + ".png"
        try:
            note = fn(fl, plt, os.path.join(out_dir, file))
            plots[name] = {"file": file, "note": note} if note else {"file": file}
        except Skip as e:
            plots[name] = {"skipped": str(e)}
            skipped["plot " + name] = str(e)
            if os.path.exists(os.path.join(out_dir, file)):
                os.remove(os.path.join(out_dir, file))  # a stale plot of an earlier report
        finally:
            plt.close("all")
    trajectories = write_trajectories(fl, out_dir)
    for k, v in trajectories.items():
        if isinstance(v, dict):
            skipped[k] = v["skipped"]
    summary["end_stamp_s"] = None if summary["start_stamp_s"] is None else summary["start_stamp_s"] + summary["duration_s"]
    report = {"bag": summary, "ground_truth": "truth" in streams, "time_origin_ns": fl.t0_ns,
              "time_note": "times *_s inside metrics are seconds since time_origin_ns (the first stamp read)",
              "metrics": metrics, "plots": plots, "trajectories": trajectories, "skipped": skipped}
    with open(os.path.join(out_dir, "metrics.json"), "w") as f:
        json.dump(report, f, indent=2, allow_nan=False, default=float)
    write_html(os.path.join(out_dir, "report.html"), report)
    return report


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", help="recorded bag (sim_flight.launch bag:=..., onboard.launch bag:=...)")
    parser.add_argument("out", nargs="?", help="report folder (default: BAG without .bag, plus _report)")
    parser.add_argument("--prefix", help="the stack's namespace in the bag, e.g. /uav1/ (default: found from the bag)")
    parser.add_argument("--settle", type=float, default=5.0,
                        help="[s] after the first POSITION_HOLD not scored by the tracking figures (default 5)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    out = args.out or (args.bag[:-4] if args.bag.endswith(".bag") else args.bag) + "_report"
    prefix = args.prefix
    if prefix is not None:
        prefix = "/" + prefix.strip("/") + "/" if prefix.strip("/") else "/"
    try:
        report = make_report(args.bag, out, prefix, args.settle, args.quiet)
    except (OSError, BagError) as e:
        print(f"flight_report: cannot read {args.bag} as a bag: {e}", file=sys.stderr)
        return 2
    ate, per_origin = report["metrics"]["ate"], report["metrics"]["ate_per_origin"]
    figure = f" (ATE {100 * ate['value']:.2f} cm" if "value" in ate else ""
    if figure and len(per_origin.get("segments", [])) > 1:
        figure += f"; {100 * per_origin['value']:.2f} cm with each of its {len(per_origin['segments'])} origins aligned"
    print(f"flight report: {os.path.join(os.path.abspath(out), 'report.html')}" + (figure + ")" if figure else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
