#!/usr/bin/python3
"""rostest node: a subset of the fault matrix (scripts/fault_matrix.py, docs/reliability.md) on
the VO emulator, one cell after the other on this test's master; each must keep the promise the
design makes for its fault (no non-finite output, no node crash or restart, the expected state
machine path, inside the 2 m bound, the estimate converged).

~cells: comma-separated cell names; ~timeout: wall seconds per cell."""
import os
import sys
import tempfile
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "scripts"))
import fault_matrix  # noqa: E402


class FaultMatrixCi(unittest.TestCase):
    def test_cells_keep_their_promise(self):
        cells = [c for c in rospy.get_param("~cells").split(",") if c]
        timeout = rospy.get_param("~timeout", 300.0)
        out_dir = tempfile.mkdtemp(prefix="fault_matrix_ci_")
        failed = []
        for cell in cells:
            self.assertIn(cell, fault_matrix.cells())
            r = fault_matrix.run_cell(cell, "emulated", out_dir, timeout)
            print(f"[ figure ] {cell}: {'pass' if r['passed'] else 'FAIL'} in {r['wall_s']} s wall; {r['states']}; "
                  f"max deviation {r['deviation_max_m']} m; estimate rms {r['estimate_rms_m']} m"
                  + (f"; {'; '.join(r['failures'])} (logs in {out_dir})" if r["failures"] else ""), flush=True)
            if not r["passed"]:
                failed.append(f"{cell}: {'; '.join(r['failures'])}")
        self.assertFalse(failed, " | ".join(failed))


if __name__ == "__main__":
    rospy.init_node("fault_matrix_ci")
    rostest.rosrun("monoquad", "fault_matrix_ci", FaultMatrixCi, sys.argv)
