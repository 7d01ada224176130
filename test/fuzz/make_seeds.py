#!/usr/bin/env python3
"""Writes the binary fuzz targets' seed corpora, test/fuzz/corpus/<target>/seed_*.bin, in the
byte layout of fuzz_input.h (FuzzInput): plausible sensor streams the fuzzer mutates from.
The parameter reader's seeds are the tree's config/*.yaml (scripts/fuzz.sh, test_fuzz).
Usage: /usr/bin/python3 test/fuzz/make_seeds.py   (deterministic; rerun after a layout change)
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
PLAIN = 9  # FuzzInput::number tag of a u16 spread over [lo, hi]
NAN, ZERO = 0, 3


def num(v, lo, hi):
    """FuzzInput::number(lo, hi) giving v (to the u16 step)."""
    if v == 0.0 and not lo <= 0.0 <= hi:
        raise ValueError("zero outside the range")
    u = round((v - lo) / (hi - lo) * 65535)
    return bytes([PLAIN]) + struct.pack("<H", max(0, min(65535, u)))


def u8(v):
    return bytes([v & 0xFF])


def u16(v):
    return struct.pack("<H", v)


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def attitude():
    out = b""
    for k in range(300):
        a = 0.3 * math.sin(k * 0.02)  # a slow roll after the power-on rest
        out += u8(0) + num(0.005, -0.01, 0.02)
        out += num(0.3 * math.cos(k * 0.02) if k > 100 else 0.0, -10, 10) + num(0.0, -10, 10) + num(0.0, -10, 10)
        out += num(0.0, -30, 30) + num(9.81 * math.sin(a) if k > 100 else 0.0, -30, 30) + num(9.81, -30, 30)
        if k % 10 == 0 and k > 100:  # a VO orientation 50 ms old
            out += u8(6) + num(1.0, -1, 1) + num(0.0, -1, 1) + num(0.0, -1, 1) + num(0.0, -1, 1) + num(0.05, 0, 0.2)
    write("attitude_imu", "seed_rest_roll.bin", out)
    # A NaN burst and a step back inside an otherwise plain stream.
    bad = u8(0) + num(0.005, -0.01, 0.02) + bytes([NAN]) * 6 + u8(0) + num(-0.008, -0.01, 0.02) + num(0, -10, 10) * 3
    write("attitude_imu", "seed_nan_back.bin", out[:2200] + bad + out[2200:4400])


def quat(w, x, y, z, normalise=1):
    return num(w, -1, 1) + num(x, -1, 1) + num(y, -1, 1) + num(z, -1, 1) + u8(normalise)


def fuser():
    out = b""
    for k in range(400):  # 2 s at 200 Hz, VO at 20 Hz, a sideways swing of 0.3 m
        t = k * 0.005
        ax = -0.3 * (2 * math.pi * 0.5) ** 2 * math.sin(2 * math.pi * 0.5 * t)
        out += u8(0) + num(0.005, -0.01, 0.02) + quat(1, 0, 0, 0)
        out += num(0, -5, 5) * 3 + num(ax, -20, 20) + num(0, -20, 20) + num(9.81, -20, 20)
        if k % 10 == 5:
            x = 0.3 * math.sin(2 * math.pi * 0.5 * (t - 0.03)) * 2.0  # 2 VO units per metre
            out += u8(5) + num(0.03, 0, 0.3) + num(x, -5, 5) + num(0, -5, 5) + num(0, -5, 5) + quat(1, 0, 0, 0)
            out += u8(k % 20 == 5)  # every other pose with a covariance
            out += b"".join(num(1e-4, -1e-3, 1e-2) if i % 4 == 0 else num(0, -1e-3, 1e-3) for i in range(9))
            out += u8(7) + num(0.03, 0, 0.3) + u8(2) + u8(0) + num(1.5, -1, 10)
    write("fuser", "seed_swing.bin", out)


def vo_frame(change_camera):
    w, h, f = 160, 120, 120.0

    def camera(width):
        c = u8(0) + u8(1) + u8(width - 8) + u8(1) + u8(h - 8)
        c += num(f, 1, 400) + num(f, 1, 400) + num(0, -1, 1) + num((width - 1) / 2, 0, 300)
        c += num((h - 1) / 2, 0, 300) + num(1, 0, 2) + u8(0) + u8(4) + num(0, -0.5, 0.5) * 4
        return c

    def orientation(offset):
        return u8(1) + num(1, -1, 1) + num(0, -1, 1) * 3 + num(offset, -0.1, 0.1) + u8(1)

    out = camera(w) + orientation(0.0)
    for k in range(29):
        if change_camera and k == 15:
            out += camera(w - 16)
        out += orientation(0.1)
        # image: dt, stamp = t, camera size, mono8, packed rows, shift k px, texture only, full size
        out += u8(4) + num(0.05, -0.05, 0.1) + u8(1) + u8(1) + u8(0) + u8(1) + u8(k) + u8(0) + u8(0) + u8(1)
    write("vo_frame", "seed_camera_change.bin" if change_camera else "seed_slide.bin", out)


def planner():
    out = num(0.2, -3, 3) + num(-0.1, -3, 3) + num(1.0, -3, 3) + num(0, -1, 1) * 3 + num(0.3, -4, 4)
    out += num(2.0, -5, 5) + num(0.0, -5, 5) + num(1.0, -5, 5) + u16(200) + u8(1)
    for i in range(200):  # a floor patch of points with isotropic covariances
        out += num(-2 + (i % 20) * 0.2, -5, 5) + num(-1 + (i // 20) * 0.2, -5, 5) + num(0.0, -5, 5)
        out += b"".join(num(1e-3, -1e-3, 0.05) if c % 4 == 0 else num(0, -0.01, 0.01) for c in range(9))
        out += u8(0)
    out += u8(0) + u8(1) + u8(20)  # HOO, with a covariance, budget 22
    write("planner", "seed_floor.bin", out)


def params():
    d = os.path.join(HERE, "corpus", "params")
    os.makedirs(d, exist_ok=True)
    seeds = {  # shapes the tree's files do not have: wrong types, nesting, anchors, lists
        "seed_types.yaml": "beta: [1, 2]\nstartup: 3\nvision: {enabled: maybe}\nplanner:\n  dt: .nan\n"
                            "  horizon: 1e12\n  method: grid\nK: [1, 0]\nD: ~\nflight_volume: {min: [a, b, c]}\n",
        "seed_anchor.yaml": "base: &b {beta: 0.01, zeta: 0.001}\nattitude: *b\nlist: &l [1, 2, 3]\nD: *l\n"
                             "width: 320\nheight: 240\ndistortion_model: equidistant\n",
    }
    for name, text in seeds.items():
        with open(os.path.join(d, name), "w") as f:
            f.write(text)


if __name__ == "__main__":
    attitude()
    fuser()
    vo_frame(False)
    vo_frame(True)
    planner()
    params()
