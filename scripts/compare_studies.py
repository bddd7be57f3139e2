#!/usr/bin/python3
"""Compares study folders trial by trial: correct rate, collisions and minimum clearance per
policy and gesture, and the fallback reasons seen (e.g. a study with sensor faults against the
same study without them; README "Sensor faults").

Usage: scripts/compare_studies.py LABEL=REPORT_DIR [LABEL=REPORT_DIR ...] [--policies=mpc,g2p]
Prints a Markdown table; only the (policy, gesture) pairs of the first folder are listed.
"""
import collections
import glob
import json
import sys


def load(folder):
    trials = []
    for path in sorted(glob.glob(folder + "/trials/*.jsonl")):
        with open(path) as f:
            trials += [json.loads(line) for line in f if line.strip()]
    if not trials:
        sys.exit(f"compare_studies: no trials under {folder}/trials")
    return trials


def summarize(trials, policies):
    rows = collections.OrderedDict()
    for t in trials:
        if policies and t["policy"] not in policies:
            continue
        r = rows.setdefault((t["policy"], t["gesture"]),
                            {"n": 0, "correct": 0, "collisions": 0, "clear": [], "reasons": collections.Counter()})
        r["n"] += 1
        r["correct"] += t["metrics"]["correct"] >= 0.5
        r["collisions"] += int(t["metrics"]["collisions"])
        r["clear"].append(t["metrics"]["min_clearance_m"])
        for reason in t.get("fallback_reasons", []):
            r["reasons"][reason] += 1
    return rows


def main(argv):
    policies = None
    for a in argv:
        if a.startswith("--policies="):
            policies = set(a.split("=", 1)[1].split(","))
    studies = []
    for a in argv:
        if a.startswith("--policies="):
            continue
        if "=" in a:
            label, folder = a.split("=", 1)
            studies.append((label, summarize(load(folder), policies)))
        else:
            sys.exit(__doc__)
    if not studies:
        sys.exit(__doc__)
    head = "| policy | gesture | " + " | ".join(
        f"{label}: correct, collisions, min clearance (m)" for label, _ in studies) + " |"
    print(head)
    print("|" + "---|" * (2 + len(studies)))
    for key in studies[0][1]:
        cells = []
        for _, rows in studies:
            r = rows.get(key)
            if not r:
                cells.append("—")
                continue
            clear = sorted(r["clear"])
            cells.append(f"{r['correct']}/{r['n']} ({100 * r['correct'] / r['n']:.0f} %), "
                         f"{r['collisions']}, {clear[0]:.2f}")
        print(f"| {key[0]} | {key[1]} | " + " | ".join(cells) + " |")
    for label, rows in studies:
        seen = collections.Counter()
        trials = collections.Counter()
        for (policy, _), r in rows.items():
            seen.update({(policy, k): v for k, v in r["reasons"].items()})
            trials[policy] += r["n"]
        if seen:
            print(f"\n{label}: trials in which each fallback reason occurred")
            for (policy, reason), n in sorted(seen.items()):
                print(f"- {policy}: {reason}: {n} of {trials[policy]}")


if __name__ == "__main__":
    main(sys.argv[1:])
