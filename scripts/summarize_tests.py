#!/usr/bin/python3
"""Counts the test cases in the xunit files catkin writes and prints one closing line:
'N passed, N failed, N skipped'. Exits 1 when any test failed or no test ran. Each failed case
is listed with the first lines of its failure message and the last lines the test printed, so a
CI log alone tells why it failed.

gtest-*.xml: one case per TEST. rostest-*.xml: one case per <test> node, whose own results
are in rosunit-<test-name>.xml; rostest's summary can say "passed" while the node's unittest
failed, so the rosunit file is what counts, and the rostest case only when the node wrote no
results (it crashed or timed out)."""
import glob
import os
import sys
import xml.etree.ElementTree as ET


MESSAGE_LINES = 6  # of a failure message
OUTPUT_LINES = 4  # the last non-empty lines the test printed


def lines_of(text, keep_last=False, n=MESSAGE_LINES):
    text = (text or "").replace("<![CDATA[", "").replace("]]>", "")
    lines = [l.rstrip() for l in text.splitlines() if l.strip()]
    return lines[-n:] if keep_last else lines[:n]


def cases(path):
    """(name, status, detail lines) per test case; status is passed, failed or skipped."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return [(f"{os.path.basename(path)} (unreadable: {e})", "failed", [])]
    printed = lines_of(root.findtext("system-out"), keep_last=True, n=OUTPUT_LINES)
    out = []
    for case in root.iter("testcase"):
        name = f"{os.path.basename(path)}: {case.get('classname', '')}.{case.get('name', '')}"
        problem = case.find("failure")
        if problem is None:
            problem = case.find("error")
        if case.find("skipped") is not None or case.get("status") == "notrun":
            out.append((name, "skipped", []))
        elif problem is not None:
            message = lines_of(problem.get("message", "") + "\n" + (problem.text or ""))
            out.append((name, "failed", message + printed))
        else:
            out.append((name, "passed", []))
    if not out and (root.get("errors", "0") != "0" or root.get("failures", "0") != "0"):
        out.append((f"{os.path.basename(path)}: no test cases, errors reported", "failed", printed))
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
        for name, status, detail in cases(path):
            test_name = name.rsplit(".", 1)[-1]
            node_results = os.path.join(os.path.dirname(path), "rosunit-" + test_name[len("test"):] + ".xml")
            if test_name.startswith("test") and os.path.exists(node_results):
                results += cases(node_results)
            else:
                results.append((name, status, detail))
    counts = {s: sum(1 for _, st, _ in results if st == s) for s in ("passed", "failed", "skipped")}
    for name, status, detail in results:
        if status == "failed":
            print(f"FAILED: {name}")
            for line in detail:
                print(f"    {line}")
    failed = counts["failed"]
    if counts["passed"] + failed == 0:
        print("no test ran", file=sys.stderr)
        failed = 1
    print(f"{counts['passed']} passed, {failed} failed, {counts['skipped']} skipped")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
