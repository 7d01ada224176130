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
that two runs with the same messages give the same report whatever the machine's load. The
final report covers the samples stamped up to the end of the scored window and waits until the
per-sample streams (/odom, fusion/state, setpoint, vo/status: each arrives on its own
connection, so one may lag behind another) have all reached it. Topic names are relative (a launch may use a namespace).
"""
import bisect
import copy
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
        self.lock = threading.Lock()
        self.write_lock = threading.Lock()
        self.final_written = False
        self.truth = {}  # stamp [ns] -> (p, yaw)
        self.setpoints = {}  # stamp [s] -> (p*, v*, a*)
        self.states = []  # (t, state, name) transitions
        self.odom = {}  # stamp [ns] -> (p_est, yaw_est)
        self.fusion = {}  # stamp [ns] -> (phase, origin reset count)
        self.contacts = []  # (stamp [ns], event, impact speed)
        self.vo = {}  # stamp [ns] -> (stage, reset_count) of vo/status
        self.newest_ns = {}  # stream -> newest stamp [ns] received, for the final wait
        self.last_receipt = time.time()  # [s wall] of the newest per-sample message
        self.end_ns = None  # stamp of the end of the scored window, once the truth reached it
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

    def window(self):
        """A copy of the stored streams, cut at the end of the scored window once it is known."""
        end = self.end_ns if self.end_ns is not None else float("inf")
        snap = copy.copy(self)
        snap.truth = {k: v for k, v in self.truth.items() if k <= end}
        snap.setpoints = {k: v for k, v in self.setpoints.items() if k * 1e9 <= end + 1}
        snap.states = [x for x in self.states if x[0] * 1e9 <= end + 1]
        snap.contacts = [x for x in self.contacts if x[0] <= end]
        snap.vo = {k: v for k, v in self.vo.items() if k <= end}
        fusion = {k: v for k, v in self.fusion.items() if k <= end}
        snap.origin_resets = int(fusion[max(fusion)][1]) if fusion else 0
        # (stamp [ns], origin reset count, p_est, yaw_est) of /odom while its own fusion/state was HEALTHY
        snap.healthy_odom = sorted((k, fusion[k][1], p, yaw) for k, (p, yaw) in self.odom.items()
                                   if k <= end and k in fusion and fusion[k][0] == FusionState.PHASE_HEALTHY)
        snap.crashes = sum(1 for _, e, _ in snap.contacts if e == SimContact.CRASH)
        snap.touchdowns = [v for _, e, v in snap.contacts if e == SimContact.TOUCHDOWN]
        snap.complete = self.end_ns is not None
        return snap

    def alignments(self):
        """(t_from, R, t) per origin: /odom -> truth over the first healthy seconds."""
        segments = {}
        for stamp, origin, p_est, yaw_est in self.healthy_odom:
            truth = self.truth.get(stamp)
            if truth is None:
                continue
            seg = segments.setdefault(origin, [])
            if not seg or stamp * 1e-9 - seg[0][0] <= self.align_window:
                seg.append((stamp * 1e-9, p_est, yaw_est, truth[0], truth[1]))
        out = []
        for seg in segments.values():
            if len(seg) >= 20:
                _, pe, ye, pt, yt = zip(*seg)
                out.append((seg[0][0],) + align_by_heading(pe, ye, pt, yt))
        return sorted(out, key=lambda x: x[0])

    def errors(self, aligns, hold_last=False):
        """(t, truth - setpoint in the simulator's frame, controller state) per truth sample;
        hold_last: also where no setpoint is near (the mission paused while the controller
        holds or flies open loop), against the last one."""
        sp_t = sorted(self.setpoints)
        align_t = [a[0] for a in aligns]
        state_t = [s[0] for s in self.states]
        out = []
        # Every n-th sample counted from time zero, not from the first one received.
        for stamp in (s for s in sorted(self.truth) if round(s / IMU_PERIOD_NS) % self.decimation == 0):
            t = stamp * 1e-9
            k, j = bisect.bisect_right(sp_t, t) - 1, bisect.bisect_right(align_t, t) - 1
            if k < 0 or j < 0:
                continue
            i = bisect.bisect_right(state_t, t) - 1
            dt = t - sp_t[k]  # the setpoint's own trajectory at the truth's time
            p, v, a = self.setpoints[sp_t[k]]
            if dt > 0.1:
                if not hold_last:
                    continue  # no setpoint near this time (the mission paused, or one was dropped)
                dt = 0.0
            _, R, tr = aligns[j]
            state = self.states[i][1] if i >= 0 else None
            out.append((t, self.truth[stamp][0] - (R @ (p + v * dt + 0.5 * a * dt * dt) + tr), state))
        return out

    def figures(self):
        out = {"complete": self.complete, "states": [f"{round(t, 3)}: {n}" for t, _, n in self.states]}
        holds = [t for t, s, _ in self.states if s in HOLD_STATES]
        aligns = self.alignments()
        errs = self.errors(aligns) if holds and aligns else []
        out["flying"] = bool(errs)
        if errs:
            t0 = holds[0] + self.settle_time
            scored = np.array([np.linalg.norm(e) for t, e, s in errs if t >= t0 and s in HOLD_STATES])
            if scored.size:
                out["tracking_rms_m"] = float(np.sqrt(np.mean(scored ** 2)))
                out["tracking_max_m"] = float(scored.max())
                out["samples"] = int(scored.size)
            est = []
            align_t = [a[0] for a in aligns]
            for stamp, _, p_est, _ in self.healthy_odom:
                j = bisect.bisect_right(align_t, stamp * 1e-9) - 1
                truth = self.truth.get(stamp)
                if j >= 0 and truth is not None and stamp * 1e-9 >= t0:
                    _, R, tr = aligns[j]
                    est.append(np.linalg.norm(truth[0] - (R @ p_est + tr)))
            if est:
                out["estimate_rms_m"] = float(np.sqrt(np.mean(np.square(est))))
            # The fault matrix's flyaway bound (docs/reliability.md): from the first hold on, in
            # every state; in 3-D except while landing (which leaves the setpoint's height by design).
            after = [(e, s) for t, e, s in self.errors(aligns, hold_last=True) if t >= holds[0]]
            out["deviation_xy_max_m"] = float(max(np.linalg.norm(e[:2]) for e, _ in after)) if after else 0.0
            out["deviation_max_m"] = float(max([np.linalg.norm(e) for e, s in after if s not in LANDED] or [0.0]))
            starts = [p["start"] for p in self.pushes[1:]] + [float("inf")]
            out["pushes"] = [self.push_recovery(errs, p, until) for p, until in zip(self.pushes, starts)]
        out.update(self.open_loop_figures())
        out["vo_after_blackouts"] = [self.vo_after_blackout(b) for b in self.blackouts]
        out["origin_resets"] = int(self.origin_resets)
        out["crashes"] = self.crashes
        out["touchdown_speeds_mps"] = self.touchdowns
        out["final_state"] = self.states[-1][2] if self.states else None
        return out

    def open_loop_figures(self):
        """Drift of the true position while the controller flew without an estimate
        (OPEN_LOOP_HOVER), its longest stay there, and whether position hold came back after
        every such period."""
        periods, drift, resumed, longest = 0, 0.0, True, 0.0
        bounds = [(t, s) for t, s, _ in self.states] + [(float("inf"), None)]
        if not any(s == OPEN_LOOP for _, s in bounds):
            return {"open_loop_periods": 0, "open_loop_drift_max_m": 0.0, "open_loop_longest_s": 0.0,
                    "resumed_hold_after_loss": False}
        stamps = sorted(self.truth)
        times = np.array(stamps) * 1e-9
        positions = np.array([self.truth[k][0] for k in stamps])
        for (t_in, s), (t_out, s_next) in zip(bounds[:-1], bounds[1:]):
            if s != OPEN_LOOP:
                continue
            periods += 1
            resumed = resumed and s_next in HOLD_STATES
            if s_next is not None:
                longest = max(longest, t_out - t_in)
            inside = positions[(times >= t_in) & (times < t_out)]
            if len(inside):
                drift = max(drift, float(np.linalg.norm(inside - inside[0], axis=1).max()))
        return {"open_loop_periods": periods, "open_loop_drift_max_m": drift, "open_loop_longest_s": longest,
                "resumed_hold_after_loss": resumed}

    def vo_after_blackout(self, blackout):
        """After a scripted camera blackout: how long from the first frame back until the VO
        reported TRACKING again, and whether in the map it had before (relocalised, same scale)
        or in a new one (reset_count changed)."""
        start_ns = blackout["start"] * 1e9
        end_ns = (blackout["start"] + blackout["duration"]) * 1e9
        stamps = sorted(self.vo)
        before = [self.vo[k] for k in stamps if k < start_ns]
        after = [k for k in stamps if k >= end_ns]
        tracking = [k for k in after if self.vo[k][0] == VoStatus.STAGE_TRACKING]
        # drift_m: the true position's largest departure from where the blackout began, until
        # BLACKOUT_SETTLE_S after it ended (the estimate's error shows up as the controller's drift).
        inside = [self.truth[k][0] for k in sorted(self.truth) if start_ns <= k <= end_ns + BLACKOUT_SETTLE_S * 1e9]
        drift = float(max(np.linalg.norm(p - inside[0]) for p in inside)) if inside else None
        if not before or not after or not tracking:
            return {"start": blackout["start"], "tracking_after_s": None, "same_map": None, "drift_m": drift}
        return {"start": blackout["start"], "tracking_after_s": float((tracking[0] - after[0]) * 1e-9),
                "same_map": bool(self.vo[tracking[0]][1] == before[-1][1]), "drift_m": drift}

    @staticmethod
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
        # Scored on a snapshot, so the callbacks are not held up (and drop nothing) meanwhile.
        with self.lock:
            if self.end_ns is not None and not final:
                return  # the final report is on its way
            snapshot = self.window()
        figures = snapshot.figures()
        text = yaml.safe_dump(figures, sort_keys=False)
        with self.write_lock:  # the timer and the end-of-run report race: the final one wins
            if self.final_written:
                return
            self.final_written = final
            if self.report_path:  # first: the file survives a launch that is already ending
                with open(self.report_path, "w") as f:
                    f.write(text)
            self.pub.publish(String(data=text))


if __name__ == "__main__":
    rospy.init_node("flight_monitor")
    FlightMonitor()
    rospy.spin()
