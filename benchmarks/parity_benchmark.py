#!/usr/bin/env python3
"""Benchmark of the parity-space residual generator (actuator_parity), per family and all together.

    source ros2_ws/env.sh && python benchmarks/parity_benchmark.py [--repeats 5] [--seconds 3] [--live-seconds 10]

Feeds the same simulated 1 kHz frames through ResidualGenerator.process() (the code path of
parity_node: validation, window, residuals, statistics, alarms, levels) with one family enabled,
then with all of them; prints the median cost per sample over the repeats, and the design time
of the parity matrices (all families; a re-design from /fdi/parity_model costs the same).
Target (issue 4): all families together at most 50 us per sample.
"""

from __future__ import annotations

import argparse
import statistics
import time

from live import node_cpu  # benchmarks/live.py

from actuator_parity.design import FAMILIES, design
from actuator_parity.generator import GeneratorOptions, ResidualGenerator
from actuator_parity.offline import simulate_frames
from actuator_sim.channels import MEASUREMENT_CHANNELS


def per_sample_us(d, frames, families) -> float:
    gen = ResidualGenerator(d, {}, GeneratorOptions(families=families))
    names = MEASUREMENT_CHANNELS
    t0 = time.perf_counter()
    for k, f in enumerate(frames):
        gen.process(k * 1_000_000, names, f)
    return (time.perf_counter() - t0) / len(frames) * 1e6


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--live-seconds", type=float, default=0.0, help="also measure parity_node's CPU on a live stream")
    a = ap.parse_args()
    frames, _ = simulate_frames({"duration": a.seconds, "seed": 3, "profile": {"type": "pilot", "amplitude": 0.01}})
    designs = []
    for _ in range(a.repeats):
        d = design()
        designs.append(d.design_seconds)
    print(f"design of all families: median {statistics.median(designs) * 1e3:.0f} ms over {a.repeats}")
    cases = [(f,) for f in FAMILIES] + [FAMILIES]
    results = {c: [] for c in cases}
    for _ in range(a.repeats):
        for c in cases:  # interleaved, so that machine noise hits every case alike
            results[c].append(per_sample_us(d, frames, c))
    for c in cases:
        label = "all families" if len(c) > 1 else c[0]
        med = statistics.median(results[c])
        print(f"{label:15s} {med:7.1f} us per sample (median of {a.repeats}; min {min(results[c]):.1f})")
    med_all = statistics.median(results[FAMILIES])
    print(f"target all families <= 50 us per sample: {'met' if med_all <= 50 else 'NOT met'} ({med_all:.1f} us)")
    if a.live_seconds > 0:
        cpu = node_cpu("actuator_parity", "parity_node", a.live_seconds, 72)
        print(f"parity_node CPU on a live 1 kHz stream (all families, a residual frame per sample): {cpu:.2f} core")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
