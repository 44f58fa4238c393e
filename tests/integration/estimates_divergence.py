#!/usr/bin/env python3
"""Where a live run's EKF went another way than the offline pipeline over the same measurements.

    estimates_divergence.py BAG [--params-file FILE]

BAG holds /actuator/measurements and the live ekf_node's /ekf/<filter>/estimates (the fusion
graph test records both). The offline pipeline (``fdi_fusion.analysis.analyze_bag``, with the
nodes' settings and FILE) makes its own estimate frames from the measurements; each live frame
is compared with the offline frame of the same stamp, channel by channel (relative 1e-9, as the
kernel tests). Prints one line per filter: the frames compared, those only one side has, and
the first frame and channels that differ (live and offline values). Exit 0 when every filter's
frames agree, 1 when some differ, 2 for a bag without estimate frames.

For a failed live = offline check: it says whether ekf_node's filters (the estimates) or
fusion_node (the decisions from equal estimates) went another way.
"""

from __future__ import annotations

import argparse
import math
import sys

from actuator_sim.bag_io import read_frames, topic_counts
from actuator_sim.channels import EKF_FILTERS, TOPIC_MEASUREMENTS, ekf_topic
from fdi_fusion.analysis import analyze_bag
from fdi_fusion.settings import graph_settings

RTOL = 1e-9


def _differs(live: float, offline: float) -> bool:
    if math.isnan(live) or math.isnan(offline):
        return math.isnan(live) != math.isnan(offline)
    return abs(live - offline) > RTOL * max(abs(live), abs(offline), 1e-300)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag")
    ap.add_argument("--params-file", default=None)
    a = ap.parse_args(argv)
    topics = topic_counts(a.bag)
    filters = [f for f in EKF_FILTERS if ekf_topic(f) in topics]
    if not filters:
        print(f"estimates_divergence: {a.bag} has no estimate frames ({', '.join(sorted(topics))})")
        return 2
    traces = analyze_bag(a.bag, graph=graph_settings(a.params_file)).traces
    first = next(iter(read_frames(a.bag, TOPIC_MEASUREMENTS)), None)
    first_ns, first_rx = (first.stamp_ns, first.received_ns) if first is not None else (0, 0)
    agree = True
    for f in filters:
        offline = {round(t, 6): d for t, d in zip(traces.estimate_t.get(f, []), traces.estimates.get(f, []))}
        compared, only_live, diverged = 0, 0, None
        seen = set()
        for frame in read_frames(a.bag, ekf_topic(f)):
            if frame.received_ns < first_rx:
                continue  # the latched history of the run before, taken as the recorder matched
            t = round((frame.stamp_ns - first_ns) * 1e-9, 6)
            seen.add(t)
            off = offline.get(t)
            if off is None:
                only_live += 1
                continue
            compared += 1
            if diverged is None:
                diff = [(n, v, off[n]) for n, v in frame.as_dict().items() if n in off and _differs(v, off[n])]
                if diff:
                    diverged = (t, diff)
        only_offline = len(set(offline) - seen)
        line = f"{f}: {compared} frames compared, {only_live} only live, {only_offline} only offline"
        if diverged is None and not only_live:
            print(f"{line}; all equal")
            continue
        agree = False
        if diverged is not None:
            t, diff = diverged
            shown = ", ".join(f"{n} live {v:.9g} offline {o:.9g}" for n, v, o in diff[:6])
            line += f"; first difference at {t:.3f} s in {len(diff)} channel(s): {shown}"
        print(line)
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
