#!/usr/bin/python3
"""The test-mirror rule, checked: every public header `include/g2p/<module>/<path>.h` that has
logic (functions, classes with behaviour) has its own test file `tests/<module>/<path>_test.cc`
(a header in a sub-folder keeps it: g2p/mpc/reference/scenes.h -> tests/mpc/reference/
scenes_test.cc). Headers without logic are listed in EXEMPT below, each with the reason; an
exempt header that gains a test file, or an entry naming no header, is reported too, so that the
list stays true.

    scripts/check_tests_mirror.py [REPO]     exit 0: clean; 1: headers without their test file
"""
import os
import sys

# header (relative to include/g2p) -> why it needs no test file of its own
EXEMPT = {
    "policy/policy.h": "abstract interfaces (Policy, PrivilegedPolicy) and the StepRecord struct; "
                       "tested through every policy's test",
}


def public_headers(root):
    """Headers under include/g2p, as paths relative to it ('core/rng.h'), sorted."""
    base = os.path.join(root, "include", "g2p")
    found = []
    for d, _, names in os.walk(base):
        for n in names:
            if n.endswith(".h"):
                found.append(os.path.relpath(os.path.join(d, n), base).replace(os.sep, "/"))
    return sorted(found)


def test_file_of(header):
    """'mpc/reference/scenes.h' -> 'tests/mpc/reference/scenes_test.cc'."""
    return "tests/" + header[:-len(".h")] + "_test.cc"


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), ".."))
    headers = public_headers(root)
    problems = []
    for header in headers:
        has_test = os.path.isfile(os.path.join(root, test_file_of(header)))
        if header in EXEMPT:
            if has_test:
                problems.append(f"include/g2p/{header}: exempt ({EXEMPT[header]}) but "
                                f"{test_file_of(header)} exists: drop it from EXEMPT")
        elif not has_test:
            problems.append(f"include/g2p/{header}: no {test_file_of(header)}")
    for header in sorted(set(EXEMPT) - set(headers)):
        problems.append(f"EXEMPT names include/g2p/{header}, which does not exist")
    for p in problems:
        print(p)
    if problems:
        print(f"check_tests_mirror: {len(problems)} problem(s) with the one-test-file-per-header "
              "rule")
        return 1
    print(f"check_tests_mirror: {len(headers)} public headers, {len(headers) - len(EXEMPT)} with "
          f"their test file, {len(EXEMPT)} exempt")
    return 0


if __name__ == "__main__":
    sys.exit(main())
