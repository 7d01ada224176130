#!/usr/bin/python3
"""Counts the test cases in the xunit files catkin writes and prints one closing line:
'N passed, N failed, N skipped'. Exits 1 when any test failed or no test ran.

gtest-*.xml: one case per TEST. rostest-*.xml: one case per <test> node, whose own results
are in rosunit-<test-name>.xml; rostest's summary can say "passed" while the node's unittest
failed, so the rosunit file is what counts, and the rostest case only when the node wrote no
results (it crashed or timed out)."""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def cases(path):
    """(name, status) per test case; status is passed, failed or skipped."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return [(f"{os.path.basename(path)} (unreadable: {e})", "failed")]
    out = []
    for case in root.iter("testcase"):
        name = f"{os.path.basename(path)}: {case.get('classname', '')}.{case.get('name', '')}"
        if case.find("skipped") is not None or case.get("status") == "notrun":
            out.append((name, "skipped"))
        elif case.find("failure") is not None or case.find("error") is not None:
            out.append((name, "failed"))
        else:
            out.append((name, "passed"))
    if not out and (root.get("errors", "0") != "0" or root.get("failures", "0") != "0"):
        out.append((f"{os.path.basename(path)}: no test cases, errors reported", "failed"))
    return out


def main(results_dir):
    files = sorted(glob.glob(os.path.join(results_dir, "**", "*.xml"), recursive=True))
    results = []
    for path in files:
        base = os.path.basename(path)
        if base.startswith("rosunit-"):
            continue  # counted through its rostest file
        if not base.startswith("rostest-"):
            results += cases(path)
            continue
        for name, status in cases(path):
            test_name = name.rsplit(".", 1)[-1]
            node_results = os.path.join(os.path.dirname(path), "rosunit-" + test_name[len("test"):] + ".xml")
            if test_name.startswith("test") and os.path.exists(node_results):
                results += cases(node_results)
            else:
                results.append((name, status))
    counts = {s: sum(1 for _, st in results if st == s) for s in ("passed", "failed", "skipped")}
    for name, status in results:
        if status == "failed":
            print(f"FAILED: {name}")
    failed = counts["failed"]
    if counts["passed"] + failed == 0:
        print("no test ran", file=sys.stderr)
        failed = 1
    print(f"{counts['passed']} passed, {failed} failed, {counts['skipped']} skipped")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
