#!/usr/bin/python3
"""scripts/flight_report.py on the synthetic bags of make_report_bag.py (no simulator, a few
seconds): metrics.json's keys and units, the ATE against an independent computation (scipy's
rotation fit, not the report's Umeyama code), the figures known by construction, the TUM files,
a bag without the needed topics (plots and figures skipped with a reason, exit 0), a stack in a
namespace (found from the topic names) and a file that is not a bag (one message, exit 2). Runs as a rostest (flight_report.test) or alone:
    /usr/bin/python3 test/report/test_flight_report.py"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np
from scipy.spatial.transform import Rotation

HERE = os.path.dirname(os.path.abspath(__file__))
REPORT = os.path.join(HERE, "..", "..", "scripts", "flight_report.py")
sys.path.insert(0, HERE)
import make_report_bag as synth  # noqa: E402

METRICS = ["ate", "ate_no_alignment", "ate_per_origin", "ate_yaw_translation", "tracking_error", "tracking_error_estimate", "hover_rms",
           "hover_rms_estimate", "scale_convergence_time", "reinitialisations", "vo_tracking_ratio",
           "vo_reinitialisations", "scale_final", "flight_state_time", "cpu_per_node"]
PLOTS = ["trajectory_3d", "position_axes", "attitude_axes", "errors", "scale_bias", "vo_quality", "timing", "power"]


def run_report(bag, out):
    return subprocess.run(["/usr/bin/python3", REPORT, bag, out, "--quiet"], capture_output=True, text=True,
                          timeout=120)


class FlightReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="flight_report_test_")
        cls.bag = os.path.join(cls.tmp, "full.bag")
        synth.write(cls.bag)
        cls.out = os.path.join(cls.tmp, "full_report")
        cls.result = run_report(cls.bag, cls.out)
        with open(os.path.join(cls.out, "metrics.json")) as f:
            cls.report = json.load(f)
        cls.m = cls.report["metrics"]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_exit_code_and_files(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertIn("report.html", self.result.stdout)
        for name in ["metrics.json", "report.html", "estimate.tum", "truth.tum"] + [p + ".png" for p in PLOTS]:
            self.assertTrue(os.path.isfile(os.path.join(self.out, name)), name)

    def test_metrics_keys_and_units(self):
        self.assertEqual(sorted(self.m), sorted(METRICS))
        for key in METRICS:
            self.assertIn("value", self.m[key], f"{key}: {self.m[key]}")
            self.assertTrue(self.m[key]["unit"], key)
            self.assertTrue(self.m[key]["method"], key)
        self.assertEqual(self.report["skipped"], {})
        self.assertTrue(all("file" in self.report["plots"][p] for p in PLOTS))

    def healthy_pairs(self):
        """The samples the ATE scores, from the generator's own arrays."""
        rows = [(p_true, p_est) for t, p_true, p_est, ph in synth.flight() if ph == synth.FusionState.PHASE_HEALTHY]
        return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])

    def test_ate_matches_independent_computation(self):
        p_true, p_est = self.healthy_pairs()
        c_true, c_est = p_true.mean(axis=0), p_est.mean(axis=0)
        rot, _ = Rotation.align_vectors(p_true - c_true, p_est - c_est)
        err = (p_true - c_true) - rot.apply(p_est - c_est)
        ate = float(np.sqrt(np.mean(np.sum(err ** 2, axis=1))))
        self.assertAlmostEqual(self.m["ate"]["value"], ate, delta=1e-9)
        self.assertEqual(self.m["ate"]["samples"], len(p_true))
        no_align = float(np.sqrt(np.mean(np.sum((p_true - p_est) ** 2, axis=1))))
        self.assertAlmostEqual(self.m["ate_no_alignment"]["value"], no_align, delta=1e-9)

    def test_ate_per_origin(self):
        # One fit over both origins counts the origin's jump; each origin's own fit finds the
        # frames' known rotation and leaves the noise.
        per_origin = self.m["ate_per_origin"]
        self.assertEqual([s["origin_reset_count"] for s in per_origin["segments"]], [1, 2])
        self.assertEqual(per_origin["samples"], self.m["ate"]["samples"])
        noise = synth.NOISE * np.sqrt(3)
        self.assertAlmostEqual(per_origin["value"], noise, delta=0.2 * noise)
        for seg in per_origin["segments"]:
            self.assertAlmostEqual(seg["yaw_deg"], np.degrees(synth.YAW), delta=1.0)
        self.assertGreater(self.m["ate"]["value"], 5 * per_origin["value"])

    def test_true_tracking_error_per_origin(self):
        # The truth against the setpoint, each in its origin: the generator's tracking error.
        rows = [synth.position(t) - synth.setpoint(t)[0] for t, _, _, ph in synth.flight()
                if ph == synth.FusionState.PHASE_HEALTHY and t >= synth.T_HOLD + 5.0]
        expected = np.sqrt(np.mean(np.sum(np.square(rows), axis=1)))
        self.assertEqual(self.m["tracking_error"]["samples"], len(rows))
        self.assertAlmostEqual(self.m["tracking_error"]["value"], expected, delta=0.002)

    def test_tum_files_give_the_same_ate(self):
        est = np.loadtxt(os.path.join(self.out, "estimate.tum"))
        truth = np.loadtxt(os.path.join(self.out, "truth.tum"))
        p_true, p_est = self.healthy_pairs()
        self.assertEqual(est.shape, (len(p_est), 8))
        np.testing.assert_allclose(est[:, 1:4], p_est, atol=1e-8)
        self.assertEqual(len(truth), len(synth.stamps()))
        np.testing.assert_allclose(np.linalg.norm(est[:, 4:8], axis=1), 1.0, atol=1e-8)  # qx qy qz qw

    def test_figures_known_by_construction(self):
        m = self.m
        self.assertAlmostEqual(m["scale_convergence_time"]["value"], synth.T_HEALTHY - synth.T_INIT, delta=1e-6)
        self.assertEqual(m["reinitialisations"]["value"], 1)
        period = m["reinitialisations"]["periods"][0]
        self.assertAlmostEqual(period["start_s"], synth.T_LOST, delta=1e-6)
        self.assertAlmostEqual(period["duration_s"], synth.T_BACK - synth.T_LOST, delta=1e-6)
        self.assertEqual(m["vo_reinitialisations"]["value"], 1)
        times = m["flight_state_time"]["value"]
        self.assertAlmostEqual(times["DISARMED"], synth.T_LAUNCH, delta=1e-6)
        self.assertAlmostEqual(times["LAUNCH"], synth.T_HOLD - synth.T_LAUNCH, delta=1e-6)
        self.assertAlmostEqual(times["POSITION_HOLD"], synth.T_TRACK - synth.T_HOLD, delta=1e-6)
        self.assertAlmostEqual(times["TRACKING"], synth.DURATION - 1 / synth.RATE - synth.T_TRACK, delta=1e-6)
        # Hover: hold samples from 5 s after the first hold until the setpoint moves, HEALTHY only.
        rows = [(p_est, synth.setpoint(t)[0]) for t, _, p_est, ph in synth.flight()
                if ph == synth.FusionState.PHASE_HEALTHY and synth.T_HOLD + 5.0 <= t < synth.T_TRACK]
        expected = np.sqrt(np.mean([np.sum((a - b) ** 2) for a, b in rows]))
        self.assertAlmostEqual(m["hover_rms_estimate"]["value"], expected, delta=1e-9)
        self.assertEqual(m["hover_rms_estimate"]["samples"], len(rows))
        # 1 - the frames without TRACKING after the first TRACKING one.
        self.assertGreater(m["vo_tracking_ratio"]["value"], 0.9)
        self.assertLess(m["vo_tracking_ratio"]["value"], 1.0)
        self.assertAlmostEqual(m["cpu_per_node"]["value"]["position_fuser: cpu"]["percent_of_one_core"], 5.0, delta=1e-6)
        self.assertAlmostEqual(m["scale_final"]["true_value"], 2.0, delta=1e-3)

    def test_html_shows_every_plot(self):
        with open(os.path.join(self.out, "report.html")) as f:
            text = f.read()
        for p in PLOTS:
            self.assertIn(f'src="{p}.png"', text)

    def test_missing_topics_skip_plots(self):
        bag = os.path.join(self.tmp, "minimal.bag")
        synth.write(bag, minimal=True)
        out = os.path.join(self.tmp, "minimal_report")
        result = run_report(bag, out)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "metrics.json")) as f:
            report = json.load(f)
        self.assertEqual(sorted(report["metrics"]), sorted(METRICS))
        for key in ["ate", "ate_per_origin", "tracking_error", "hover_rms", "vo_tracking_ratio"]:
            self.assertIn("skipped", report["metrics"][key], key)
        self.assertIn("value", report["metrics"]["scale_convergence_time"])
        for p in ["position_axes", "attitude_axes", "errors", "vo_quality", "timing", "power"]:
            self.assertIn("skipped", report["plots"][p], p)
            self.assertIn("plot " + p, report["skipped"])
            self.assertFalse(os.path.exists(os.path.join(out, p + ".png")), p)
        self.assertIn("file", report["plots"]["trajectory_3d"])
        self.assertIn("file", report["plots"]["scale_bias"])
        with open(os.path.join(out, "report.html")) as f:
            text = f.read()
        self.assertIn("skipped: the bag has no /setpoint", text)

    def test_namespaced_stack(self):
        bag = os.path.join(self.tmp, "uav1.bag")
        synth.write(bag, ns="/uav1/")
        out = os.path.join(self.tmp, "uav1_report")
        self.assertEqual(run_report(bag, out).returncode, 0)
        with open(os.path.join(out, "metrics.json")) as f:
            report = json.load(f)
        self.assertEqual(report["bag"]["prefix"], "/uav1/")
        self.assertEqual(report["metrics"], self.m)

    def test_not_a_bag_exits_2(self):
        junk = os.path.join(self.tmp, "junk.bag")
        with open(junk, "w") as f:
            f.write("not a bag\n")
        for path in (junk, os.path.join(self.tmp, "missing.bag")):
            result = run_report(path, os.path.join(self.tmp, "junk_report"))
            self.assertEqual(result.returncode, 2, result.stderr)
            lines = result.stderr.strip().splitlines()
            self.assertEqual(len(lines), 1, result.stderr)
            self.assertIn("cannot read", lines[0])


if __name__ == "__main__":
    import rostest
    rostest.rosrun("monoquad", "flight_report", FlightReportTest, sys.argv)
