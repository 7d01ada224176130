#!/usr/bin/python3
"""Counts the test cases in the xunit files catkin writes and prints one closing line:
'N passed, N failed, N skipped'. Exits 1 when any test failed or no test ran.

gtest files count one case per TEST; rostest files one case per <test> node (the rosunit-*.xml
files repeat what the rostest file already says, so they are not counted again)."""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def main(results_dir):
    passed = failed = skipped = 0
    failures = []
    files = sorted(f for f in glob.glob(os.path.join(results_dir, "**", "*.xml"), recursive=True)
                   if not os.path.basename(f).startswith("rosunit-"))
    for path in files:
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            failed += 1
            failures.append(f"{os.path.basename(path)}: unreadable result file ({e})")
            continue
        cases = list(root.iter("testcase"))
        if not cases:  # a test binary that crashed before writing cases
            if root.get("errors", "0") != "0" or root.get("failures", "0") != "0":
                failed += 1
                failures.append(f"{os.path.basename(path)}: no test cases, errors reported")
            continue
        for case in cases:
            name = f"{os.path.basename(path)}: {case.get('classname', '')}.{case.get('name', '')}"
            if case.find("skipped") is not None or case.get("status") == "notrun":
                skipped += 1
            elif case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                failures.append(name)
            else:
                passed += 1
    for f in failures:
        print(f"FAILED: {f}")
    if passed + failed == 0:
        print("no test ran", file=sys.stderr)
        failed = 1
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
