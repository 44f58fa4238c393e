#!/usr/bin/env python3
"""Two ``fdi_evaluate`` results of one suite, compared run by run.

    python benchmarks/compare_results.py BEFORE/results.json AFTER/results.json

A run is the same when every fault of it got the same decided class, isolation and isolation
delay (to the millisecond) and the run's false decisions are the same components and classes.
Prints the number of runs, how many changed, a summary of how (faults whose class or isolation
changed, runs whose false decisions changed, faults decided sooner and later with the median
shift), and each changed run's label with both outcomes. Exit code 0 either way (1 when a file is
missing or the suites' labels differ).
"""

from __future__ import annotations

import json
import math
import statistics
import sys


def outcome(run: dict) -> tuple:
    """What a run decided: per fault (kind, class, isolated, delay in ms) and its false decisions."""
    def delay(r: dict):
        d = r["isolation_delay"]
        return None if d is None or (isinstance(d, float) and math.isnan(d)) else round(d, 3)

    faults = tuple((r["kind"], r.get("decided_class"), r["isolated"], delay(r)) for r in run["results"])
    return faults, tuple(sorted((f["component"], f["class"]) for f in run["false_decisions"]))


def load(path: str) -> dict[str, tuple]:
    with open(path) as f:
        return {r["label"]: outcome(r) for r in json.load(f)["runs"]}


def summary(before: dict[str, tuple], after: dict[str, tuple], changed: list[str]) -> str:
    """How the changed runs changed: faults whose class or isolation changed, runs whose false
    decisions changed, and the faults decided sooner or later (delay shifts in s)."""
    decided, falses, shifts = 0, 0, []
    for label in changed:
        (fb, xb), (fa, xa) = before[label], after[label]
        falses += xb != xa
        for b, a in zip(fb, fa):
            if b[1:3] != a[1:3]:
                decided += 1
            elif b[3] is not None and a[3] is not None and a[3] != b[3]:
                shifts.append(a[3] - b[3])
    sooner, later = [d for d in shifts if d < 0], [d for d in shifts if d > 0]

    def part(ds: list[float], word: str) -> str:
        return f"{len(ds)} {word}" + (f" (median {statistics.median(ds):+.3f} s)" if ds else "")
    return (f"faults with another class or isolation: {decided}; runs with other false decisions: {falses}; "
            f"same decision {part(sooner, 'sooner')}, {part(later, 'later')}")


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 1
    try:
        before, after = load(argv[0]), load(argv[1])
    except (OSError, KeyError, json.JSONDecodeError) as e:
        print(f"compare_results: cannot read the results: {e}", file=sys.stderr)
        return 1
    if set(before) != set(after):
        print(f"compare_results: the runs differ ({len(set(before) ^ set(after))} labels in one file only)",
              file=sys.stderr)
        return 1
    changed = [label for label in before if before[label] != after[label]]
    print(f"{len(before)} runs, {len(changed)} changed")
    print("  " + summary(before, after, changed))
    for label in changed:
        print(f"  {label}\n    before {before[label]}\n    after  {after[label]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
