"""Helpers for the rostests that start a whole launch themselves (recorded runs, determinism):
a bounded CPU load, a bounded roslaunch run, and reading a recorded topic back."""
import contextlib
import os
import signal
import subprocess
import sys

import rosbag

IMU_PERIOD_NS = 2500000  # 400 Hz
STAMP_SLACK_NS = 10      # stamps are k / 400 s rounded to nanoseconds


@contextlib.contextmanager
def cpu_load(seconds):
    """A busy loop on every core while the block runs, and for at most `seconds` in any case
    (each loop ends by itself, so a killed test leaves nothing spinning)."""
    loop = f"import time\nend = time.time() + {float(seconds)}\nwhile time.time() < end:\n    pass\n"
    procs = [subprocess.Popen([sys.executable, "-c", loop]) for _ in range(os.cpu_count() or 1)]
    try:
        yield len(procs)
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


def roslaunch(args, timeout):
    """Runs `roslaunch monoquad ARGS` on the test's master until it ends by itself.
    Returns (exit code, output); the exit code is None when it had to be stopped after `timeout`
    wall seconds (the whole process group: roslaunch and its nodes)."""
    proc = subprocess.Popen(["roslaunch", "monoquad"] + args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            out, _ = proc.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, _ = proc.communicate()
        return None, out


def read_stamped(bag_path, topic):
    """{header stamp [ns]: message} of one topic of a bag."""
    with rosbag.Bag(bag_path) as bag:
        return {m.header.stamp.to_nsec(): m for _, m, _ in bag.read_messages(topics=[topic])}


def gaps(stamps_ns, period_ns=IMU_PERIOD_NS):
    """Where a stream sampled every period_ns misses samples: [(after [s], missing count)]."""
    s = sorted(stamps_ns)
    out = []
    for a, b in zip(s, s[1:]):
        if b - a > period_ns + STAMP_SLACK_NS:
            out.append((a * 1e-9, round((b - a) / period_ns) - 1))
    return out


# Log lines, not flight data: paced sim_estimation runs show a 2-message hole (seq 3, 4) in
# /vo_emulator's /rosout sequence (every flight topic complete; two runs alike), not explained yet.
SEQUENCE_EXEMPT = ("/rosout",)


def sequence_report(bag_path):
    """Per topic of a bag: (messages, [(publisher, after seq, missing count)], counted) where the
    gaps are holes in the publisher's header.seq (roscpp and rospy count every message a
    publisher sends). A stream starts at the first message recorded (a publisher may send before
    the recorder subscribes) and a repeated seq (a latched message sent again) is no loss.
    counted is False for a topic whose messages carry no counter (no header, or seq always 0:
    tf2 broadcasters leave it so); its messages are then only counted."""
    per_publisher, totals = {}, {}
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, _, conn in bag.read_messages(return_connection_header=True):
            totals[topic] = totals.get(topic, 0) + 1
            header = getattr(msg, "header", None)
            seq = header.seq if header is not None and hasattr(header, "seq") else None
            per_publisher.setdefault(topic, {}).setdefault(conn.get("callerid", "?"), []).append(seq)
    report = {}
    for topic, publishers in per_publisher.items():
        holes, counted = [], False
        for publisher, seqs in publishers.items():
            if any(s is None for s in seqs) or not any(seqs):
                continue
            counted = True
            s = sorted(set(seqs))
            holes += [(publisher, a, b - a - 1) for a, b in zip(s, s[1:]) if b - a > 1]
        report[topic] = (totals[topic], holes, counted)
    return report
