#!/usr/bin/python3
"""Flight monitor: measures how well the vehicle flew a sim_flight scenario, against the
simulator's ground truth, and publishes the figures (latched flight/report, YAML text) every
~report_period and once just before the scenario ends; also writes them to ~report_path.

The estimator's `world` frame starts where the VO initialised, so setpoints (in `world`) are
mapped into the simulator's frame by the yaw and translation between /odom and
/ground_truth/odom over the first healthy seconds after each origin reset (the estimator's own
later error then shows up as tracking error).

rospy runs every subscription in its own thread, so the streams arrive in no particular order
relative to each other: the callbacks only store samples, and the figures are computed from the
stored streams by stamp (an /odom sample is scored with the fusion/state of its own stamp), so
that two runs with the same messages give the same report whatever the machine's load. Each
sample is scored once, in stamp order, when every stream (ground truth, /odom, fusion/state,
setpoint, controller/status, vo/status: each arrives on its own connection, so one may lag
behind another) has passed its stamp by align_window + SCORE_LAG (a new origin's alignment is
known align_window after its first healthy sample); only the samples not yet scored are kept,
and a report sums up the scores so far (CPU and memory no longer grow with the flight). The
final report covers the samples stamped up to the end of the scored window and waits until the
streams have all reached it. Topic names are relative (a launch may use a namespace).
"""
import array
import bisect
import threading
import time

import numpy as np
import rospy
import yaml
from monoquad.msg import ControllerStatus, FusionState, PositionTarget, SimContact, VoStatus
from nav_msgs.msg import Odometry
from std_msgs.msg import Header, String

from monoquad_eval import align_by_heading, quat_to_rpy

HOLD_STATES = (ControllerStatus.STATE_POSITION_HOLD, ControllerStatus.STATE_TRACKING)
OPEN_LOOP = ControllerStatus.STATE_OPEN_LOOP_HOVER
LANDED = (ControllerStatus.STATE_LANDING, ControllerStatus.STATE_DISARMED)
IMU_PERIOD_NS = 2500000  # the simulator's 400 Hz samples
FINAL_WAIT = 120.0  # [s wall] at most, for the per-sample streams to reach the end of the window
DRAINED = 2.0  # [s wall] without any message: the streams have stopped (an estimator died)
BLACKOUT_SETTLE_S = 1.0  # [s] after a camera blackout still counted in its drift
SCORE_LAG = 2.0  # [s sim] scored this far behind the slowest stream (past the alignment window)


def vec(p):
    return np.array([p.x, p.y, p.z])


class FlightMonitor:
    def __init__(self):
        self.duration = rospy.get_param("~duration", 0.0) or rospy.get_param("~scenario/duration", 0.0)
        self.complete_margin = rospy.get_param("~complete_margin", 2.0)  # [s] sim time before the end
        self.align_window = rospy.get_param("~align_window", 3.0)  # [s] healthy /odom used per origin
        self.settle_time = rospy.get_param("~settle_time", 5.0)  # [s] after the first hold, not scored
        self.decimation = rospy.get_param("~decimation", 4)  # score every n-th truth sample (100 Hz)
        self.report_path = rospy.get_param("~report_path", "")
        self.pushes = rospy.get_param("~scenario/pushes", [])  # [{start, duration, force}]
        self.blackouts = rospy.get_param("~scenario/camera_blackouts", [])  # [{start, duration}]
        self.lock = threading.Lock()  # the stored streams
        self.score_lock = threading.Lock()  # the scores (the timer and the final report)
        self.write_lock = threading.Lock()
        self.final_written = False
        # Stored until scored:
        self.truth = {}  # stamp [ns] -> (p, yaw)
        self.odom = {}  # stamp [ns] -> (p_est, yaw_est)
        self.fusion = {}  # stamp [ns] -> (phase, origin reset count)
        self.vo = {}  # stamp [ns] -> (stage, reset_count) of vo/status
        self.setpoints = {}  # stamp [s] -> (p*, v*, a*); the newest scored one stays
        # Kept whole (a handful per flight):
        self.states = []  # (t, state, name) transitions
        self.contacts = []  # (stamp [ns], event, impact speed)
        self.newest_ns = {}  # stream -> newest stamp [ns] received
        self.last_receipt = time.time()  # [s wall] of the newest per-sample message
        self.end_ns = None  # stamp of the end of the scored window, once the truth reached it
        self.scores = Scores(self)
        self.pub = rospy.Publisher("flight/report", String, queue_size=1, latch=True)
        # quad_sim ends the launch once this says the final report is written.
        self.done_pub = rospy.Publisher("sim/report_done", Header, queue_size=1, latch=True)
        # Unbounded queues: a loaded machine delays these threads, it must not make them drop.
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_truth, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("setpoint", PositionTarget, self.on_setpoint, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("controller/status", ControllerStatus, self.on_status, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("fusion/state", FusionState, self.on_fusion, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("sim/contact", SimContact, self.on_contact, queue_size=None)
        rospy.Subscriber("vo/status", VoStatus, self.on_vo, queue_size=None, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(rospy.get_param("~report_period", 5.0)), self.publish)

    def on_truth(self, msg):
        t = msg.header.stamp.to_sec()
        q = msg.pose.pose.orientation
        with self.lock:
            self.truth[msg.header.stamp.to_nsec()] = (vec(msg.pose.pose.position), quat_to_rpy(q.w, q.x, q.y, q.z)[2])
            self.received("truth", msg)
            finishing = self.end_ns is None and self.duration > 0 and t >= self.duration - self.complete_margin
            if finishing:
                self.end_ns = msg.header.stamp.to_nsec()
        if finishing:  # report before the simulator ends the launch, so a rostest checker sees it
            threading.Thread(target=self.publish_final, daemon=True).start()

    def on_odom(self, msg):
        q = msg.pose.pose.orientation
        with self.lock:
            self.odom[msg.header.stamp.to_nsec()] = (vec(msg.pose.pose.position), quat_to_rpy(q.w, q.x, q.y, q.z)[2])
            self.received("odom", msg)

    def on_setpoint(self, msg):
        with self.lock:
            self.setpoints[msg.header.stamp.to_sec()] = (vec(msg.position), vec(msg.velocity), vec(msg.acceleration))
            self.received("setpoint", msg)

    def on_status(self, msg):
        with self.lock:
            if not self.states or msg.state != self.states[-1][1]:
                self.states.append((msg.header.stamp.to_sec(), msg.state, msg.state_name))
            self.received("status", msg)

    def on_fusion(self, msg):
        with self.lock:
            stamp = msg.header.stamp.to_nsec()
            self.fusion[stamp] = (msg.phase, msg.origin_reset_count)
            self.received("fusion", msg)

    def on_vo(self, msg):
        with self.lock:
            self.vo[msg.header.stamp.to_nsec()] = (msg.stage, msg.reset_count)
            self.received("vo", msg)

    def received(self, stream, msg):
        """Called with self.lock held."""
        self.newest_ns[stream] = max(self.newest_ns.get(stream, -1), msg.header.stamp.to_nsec())
        self.last_receipt = time.time()

    def on_contact(self, msg):
        with self.lock:
            self.contacts.append((msg.header.stamp.to_nsec(), msg.event, float(msg.impact_speed)))

    def take(self, until_ns):
        """Moves the stored samples stamped up to until_ns out of the streams (self.lock held):
        (truth, odom, fusion, vo, setpoints, states, contacts), the per-sample ones sorted by stamp."""
        def cut(d):
            keys = sorted(k for k in d if k <= until_ns)
            return [(k, d.pop(k)) for k in keys]
        sp_keys = sorted(k for k in self.setpoints if k * 1e9 <= until_ns + 1)
        setpoints = [(k, self.setpoints.pop(k)) for k in sp_keys]
        return (cut(self.truth), cut(self.odom), cut(self.fusion), cut(self.vo), setpoints,
                [x for x in self.states if x[0] * 1e9 <= until_ns + 1],
                [x for x in self.contacts if x[0] <= until_ns])

    def publish_final(self):
        """The end-of-run report, once every per-sample stream that has sent anything has reached
        the end of the window (or has stopped: nothing received for DRAINED), then
        sim/report_done."""
        deadline = time.time() + FINAL_WAIT
        while time.time() < deadline and not rospy.is_shutdown():
            with self.lock:
                if all(stamp >= self.end_ns for stamp in self.newest_ns.values()):
                    break
                if time.time() - self.last_receipt > DRAINED:
                    rospy.logwarn("flight_monitor: final report without the end of " + ", ".join(
                        k for k, v in self.newest_ns.items() if v < self.end_ns) + " (stopped)")
                    break
            time.sleep(0.01)
        self.publish(final=True)
        self.done_pub.publish(Header(stamp=rospy.Time(0, self.end_ns), frame_id=rospy.get_name()))

    def publish(self, _event=None, final=False):
        with self.score_lock:
            # Taken under the lock, scored without it, so the callbacks are not held up meanwhile.
            with self.lock:
                if self.end_ns is not None and not final:
                    return  # the final report is on its way
                if final:
                    until = self.end_ns
                else:
                    newest = min(self.newest_ns.values(), default=-1)
                    until = newest - int((self.align_window + SCORE_LAG) * 1e9)
                taken = self.take(until)
            self.scores.add(*taken, final=final)
            figures = self.scores.figures(complete=self.end_ns is not None and final)
        text = yaml.safe_dump(figures, sort_keys=False)
        with self.write_lock:  # the timer and the end-of-run report race: the final one wins
            if self.final_written:
                return
            self.final_written = final
            if self.report_path:  # first: the file survives a launch that is already ending
                with open(self.report_path, "w") as f:
                    f.write(text)
            self.pub.publish(String(data=text))


class Scores:
    """The figures' running state, fed the samples in stamp order (FlightMonitor.take)."""

    def __init__(self, monitor):
        self.m = monitor
        self.states = []  # (t, state, name) transitions up to the scored stamp
        self.contacts = []
        self.setpoint = None  # (stamp [s], (p, v, a)) newest one scored, and the later ones:
        self.sp_t, self.sp = [], []
        self.segments = {}  # origin -> [(t, p_est, yaw_est, p_true, yaw_true)] over its first align_window
        self.aligns = []  # (t_from, R, t) per origin, once its segment is complete
        self.closed = set()  # origins whose segment is complete
        self.pending_truth = []  # (stamp [ns], (p, yaw)) waiting for the alignments of their time
        self.pending_est = []  # (stamp [ns], p_est, p_true) healthy /odom waiting likewise
        self.origin_resets = 0
        self.near_errors = 0  # truth samples with a setpoint near
        self.scored = array.array("d")  # |tracking error| in position hold after settle_time
        self.est = array.array("d")  # |estimate error| of healthy /odom after settle_time
        self.deviation_xy = None
        self.deviation = None
        self.push_errors = [[] for _ in self.m.pushes]  # (t, error) per push window
        self.open_loop = None  # (transition index, p at its start) of the open-loop period in progress
        self.open_loop_drift = 0.0
        self.blackout_first = [None] * len(self.m.blackouts)  # p at the blackout's start
        self.blackout_drift = [None] * len(self.m.blackouts)
        self.vo_before = [None] * len(self.m.blackouts)  # (stage, reset) of the last vo/status before
        self.vo_after = [None] * len(self.m.blackouts)  # stamp of the first after
        self.vo_tracking = [None] * len(self.m.blackouts)  # (stamp, reset) of the first TRACKING after

    def add(self, truth, odom, fusion, vo, setpoints, states, contacts, final):
        self.states, self.contacts = states, contacts
        for k, sp in setpoints:
            self.sp_t.append(k)
            self.sp.append(sp)
        if fusion:
            self.origin_resets = int(fusion[-1][1][1])
        fusion = dict(fusion)
        truth_at = dict(truth)
        for stamp, (p_est, yaw_est) in odom:
            f = fusion.get(stamp)
            true = truth_at.get(stamp)
            if f is None or f[0] != FusionState.PHASE_HEALTHY or true is None:
                continue
            seg = self.segments.setdefault(f[1], [])
            if not seg or stamp * 1e-9 - seg[0][0] <= self.m.align_window:
                seg.append((stamp * 1e-9, p_est, yaw_est, true[0], true[1]))
            self.pending_est.append((stamp, p_est, true[0]))
        self.pending_truth.extend(truth)
        for k, v in vo:
            self.add_vo(k, v)
        # An origin's alignment is complete align_window after its first sample (all streams passed that).
        newest = truth[-1][0] if truth else None
        for origin, seg in sorted(self.segments.items(), key=lambda x: x[1][0][0]):
            if origin in self.closed:
                continue
            if not final and (newest is None or newest * 1e-9 < seg[0][0] + self.m.align_window):
                break
            self.closed.add(origin)
            if len(seg) >= 20:
                _, pe, ye, pt, yt = zip(*seg)
                self.aligns.append((seg[0][0],) + align_by_heading(pe, ye, pt, yt))
                self.aligns.sort(key=lambda x: x[0])
            self.segments[origin] = seg[:1]  # its start stays: later samples of the origin do not join
        # Scored: everything when final, else the samples the complete alignments cover.
        open_from = min((seg[0][0] for o, seg in self.segments.items() if o not in self.closed), default=None)
        limit = None if final or open_from is None else open_from * 1e9
        self.score_truth(limit)
        self.score_est(limit)

    def add_vo(self, stamp, v):
        for i, b in enumerate(self.m.blackouts):
            if stamp < b["start"] * 1e9:
                self.vo_before[i] = v
            elif stamp >= (b["start"] + b["duration"]) * 1e9:
                if self.vo_after[i] is None:
                    self.vo_after[i] = stamp
                if self.vo_tracking[i] is None and v[0] == VoStatus.STAGE_TRACKING:
                    self.vo_tracking[i] = (stamp, v[1])

    def state_at(self, t):
        """(index, state) of the controller state at t."""
        i = bisect.bisect_right([s[0] for s in self.states], t) - 1
        return i, (self.states[i][1] if i >= 0 else None)

    def first_hold(self):
        return next((t for t, s, _ in self.states if s in HOLD_STATES), None)

    def alignment(self, t):
        j = bisect.bisect_right([a[0] for a in self.aligns], t) - 1
        return self.aligns[j] if j >= 0 else None

    def score_truth(self, limit_ns):
        n = 0
        hold0 = self.first_hold()
        for stamp, (p_true, _) in self.pending_truth:
            if limit_ns is not None and stamp >= limit_ns:
                break
            n += 1
            t = stamp * 1e-9
            i, state = self.state_at(t)
            self.score_open_loop(i, state, p_true)
            self.score_blackouts(stamp, p_true)
            if round(stamp / IMU_PERIOD_NS) % self.m.decimation != 0:
                continue
            k = bisect.bisect_right(self.sp_t, t) - 1
            align = self.alignment(t)
            if k < 0 or align is None:
                continue
            _, R, tr = align
            p, v, a = self.sp[k]
            dt = t - self.sp_t[k]  # the setpoint's own trajectory at the truth's time
            near = dt <= 0.1
            if not near:
                dt = 0.0  # no setpoint near this time: against the last one (the deviation only)
            e = p_true - (R @ (p + v * dt + 0.5 * a * dt * dt) + tr)
            if near:
                self.near_errors += 1
                if hold0 is not None and t >= hold0 + self.m.settle_time and state in HOLD_STATES:
                    self.scored.append(float(np.linalg.norm(e)))
                for j, push in enumerate(self.m.pushes):
                    until = self.m.pushes[j + 1]["start"] if j + 1 < len(self.m.pushes) else float("inf")
                    if push["start"] <= t < until:
                        self.push_errors[j].append((t, e, state))
            # The fault matrix's flyaway bound (docs/reliability.md): from the first hold on, in
            # every state; in 3-D except while landing (which leaves the setpoint's height by design).
            if hold0 is not None and t >= hold0:
                dxy = np.linalg.norm(e[:2])
                self.deviation_xy = dxy if self.deviation_xy is None else max(self.deviation_xy, dxy)
                if state not in LANDED:
                    d = np.linalg.norm(e)
                    self.deviation = d if self.deviation is None else max(self.deviation, d)
        del self.pending_truth[:n]
        # The newest setpoint before the unscored samples stays (a paused mission's last one).
        keep = max(0, bisect.bisect_right(self.sp_t, self.pending_truth[0][0] * 1e-9 if self.pending_truth else
                                          float("inf")) - 1)
        del self.sp_t[:keep], self.sp[:keep]

    def score_est(self, limit_ns):
        n = 0
        hold0 = self.first_hold()
        for stamp, p_est, p_true in self.pending_est:
            if limit_ns is not None and stamp >= limit_ns:
                break
            n += 1
            align = self.alignment(stamp * 1e-9)
            if align is not None and hold0 is not None and stamp * 1e-9 >= hold0 + self.m.settle_time:
                _, R, tr = align
                self.est.append(float(np.linalg.norm(p_true - (R @ p_est + tr))))
        del self.pending_est[:n]

    def score_open_loop(self, i, state, p):
        """Drift of the true position while the controller flew without an estimate
        (OPEN_LOOP_HOVER): the largest departure from where each such period began."""
        if state != OPEN_LOOP:
            self.open_loop = None
            return
        if self.open_loop is None or self.open_loop[0] != i:
            self.open_loop = (i, p)
        d = float(np.linalg.norm(np.array([p - self.open_loop[1]]), axis=1)[0])
        self.open_loop_drift = max(self.open_loop_drift, d)

    def score_blackouts(self, stamp, p):
        """drift_m of vo_after_blackout: the true position's largest departure from where the
        blackout began, until BLACKOUT_SETTLE_S after it ended (the estimate's error shows up as
        the controller's drift)."""
        for i, b in enumerate(self.m.blackouts):
            start_ns, end_ns = b["start"] * 1e9, (b["start"] + b["duration"]) * 1e9
            if start_ns <= stamp <= end_ns + BLACKOUT_SETTLE_S * 1e9:
                if self.blackout_first[i] is None:
                    self.blackout_first[i] = p
                d = float(np.linalg.norm(p - self.blackout_first[i]))
                self.blackout_drift[i] = d if self.blackout_drift[i] is None else max(self.blackout_drift[i], d)

    def figures(self, complete):
        out = {"complete": complete, "states": [f"{round(t, 3)}: {n}" for t, _, n in self.states]}
        holds = [t for t, s, _ in self.states if s in HOLD_STATES]
        out["flying"] = bool(holds and self.aligns and self.near_errors)
        if out["flying"]:
            if self.scored:
                scored = np.array(self.scored)
                out["tracking_rms_m"] = float(np.sqrt(np.mean(scored ** 2)))
                out["tracking_max_m"] = float(scored.max())
                out["samples"] = int(scored.size)
            if self.est:
                out["estimate_rms_m"] = float(np.sqrt(np.mean(np.square(np.array(self.est)))))
            out["deviation_xy_max_m"] = float(self.deviation_xy) if self.deviation_xy is not None else 0.0
            out["deviation_max_m"] = float(self.deviation) if self.deviation is not None else 0.0
            starts = [p["start"] for p in self.m.pushes[1:]] + [float("inf")]
            out["pushes"] = [push_recovery(errs, p, until)
                             for errs, p, until in zip(self.push_errors, self.m.pushes, starts)]
        out.update(self.open_loop_figures())
        out["vo_after_blackouts"] = [self.vo_after_blackout(i) for i in range(len(self.m.blackouts))]
        out["origin_resets"] = int(self.origin_resets)
        out["crashes"] = sum(1 for _, e, _ in self.contacts if e == SimContact.CRASH)
        out["touchdown_speeds_mps"] = [v for _, e, v in self.contacts if e == SimContact.TOUCHDOWN]
        out["final_state"] = self.states[-1][2] if self.states else None
        return out

    def open_loop_figures(self):
        """The open-loop periods (OPEN_LOOP_HOVER), the drift in them, the longest stay there,
        and whether position hold came back after every such period."""
        periods, resumed, longest = 0, True, 0.0
        bounds = [(t, s) for t, s, _ in self.states] + [(float("inf"), None)]
        if not any(s == OPEN_LOOP for _, s in bounds):
            return {"open_loop_periods": 0, "open_loop_drift_max_m": 0.0, "open_loop_longest_s": 0.0,
                    "resumed_hold_after_loss": False}
        for (t_in, s), (t_out, s_next) in zip(bounds[:-1], bounds[1:]):
            if s != OPEN_LOOP:
                continue
            periods += 1
            resumed = resumed and s_next in HOLD_STATES
            if s_next is not None:
                longest = max(longest, t_out - t_in)
        return {"open_loop_periods": periods, "open_loop_drift_max_m": self.open_loop_drift,
                "open_loop_longest_s": longest, "resumed_hold_after_loss": resumed}

    def vo_after_blackout(self, i):
        """After a scripted camera blackout: how long from the first frame back until the VO
        reported TRACKING again, and whether in the map it had before (relocalised, same scale)
        or in a new one (reset_count changed)."""
        b = self.m.blackouts[i]
        drift = self.blackout_drift[i]
        before, after, tracking = self.vo_before[i], self.vo_after[i], self.vo_tracking[i]
        if before is None or after is None or tracking is None:
            return {"start": b["start"], "tracking_after_s": None, "same_map": None, "drift_m": drift}
        return {"start": b["start"], "tracking_after_s": float((tracking[0] - after) * 1e-9),
                "same_map": bool(tracking[1] == before[1]), "drift_m": drift}


def push_recovery(errs, push, until):
    """Recovery after a scripted push: time from the end of the push until the error stays
    within 5 cm, the peak displacement, and the overshoot past the setpoint (fraction)."""
    t_end = push["start"] + push.get("duration", 0.0)
    after = [(t, e) for t, e, _ in errs if push["start"] <= t < until]
    if not after:
        return {"start": push["start"], "measured": False}
    ts = np.array([x[0] for x in after])
    e = np.array([x[1] for x in after])
    norms = np.linalg.norm(e, axis=1)
    k_peak = int(np.argmax(norms))
    direction = e[k_peak] / max(norms[k_peak], 1e-9)
    overshoot = max(0.0, -float((e[k_peak:] @ direction).min())) / max(float(norms[k_peak]), 1e-9)
    outside = np.nonzero(norms > 0.05)[0]
    settled = outside.size == 0 or outside[-1] < len(ts) - 1
    t_settled = ts[outside[-1]] if outside.size else ts[0]
    return {"start": push["start"], "measured": True, "peak_m": float(norms[k_peak]),
            "recovery_s": float(t_settled - t_end) if settled else None, "overshoot": overshoot}


if __name__ == "__main__":
    rospy.init_node("flight_monitor")
    FlightMonitor()
    rospy.spin()
