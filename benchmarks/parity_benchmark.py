#!/usr/bin/env python3
"""Benchmark of the parity-space residual generator (actuator_parity), per family and all together.

    source ros2_ws/env.sh && python benchmarks/parity_benchmark.py [--repeats 5] [--seconds 3] [--live-seconds 10]

Feeds the same simulated 1 kHz frames through ResidualGenerator.process() (the code path of
parity_node: validation, window, residuals, statistics, alarms, levels, spool lanes) with one
family enabled, then with all of them, for both implementations (GeneratorOptions.implementation:
"numpy", the reference, and "compiled", the numba kernels of actuator_parity.kernels); prints
the median cost per sample over the repeats side by side, their ratio, the cost of frame_values()
per sample, and the design time of the parity matrices (all families; a re-design from
/fdi/parity_model costs the same). Targets: all families at most 50 us per sample (issue 4);
compiled at most 5 us per sample for every family.
"""

from __future__ import annotations

import argparse
import statistics
import time

from live import node_cpu  # benchmarks/live.py

from actuator_parity import kernels
from actuator_parity.design import FAMILIES, design
from actuator_parity.generator import GeneratorOptions, ResidualGenerator, frame_values
from actuator_parity.offline import simulate_frames
from actuator_sim.channels import MEASUREMENT_CHANNELS

IMPLEMENTATIONS = ("numpy", "compiled")


def generator(d, families, implementation: str) -> ResidualGenerator:
    return ResidualGenerator(d, {}, GeneratorOptions(families=families, implementation=implementation))


def per_sample_us(d, frames, families, implementation: str) -> float:
    """Microseconds per sample of process() over ``frames`` (a fresh generator)."""
    gen = generator(d, families, implementation)
    names = MEASUREMENT_CHANNELS
    t0 = time.perf_counter()
    for k, f in enumerate(frames):
        gen.process(k * 1_000_000, names, f)
    return (time.perf_counter() - t0) / len(frames) * 1e6


def frame_values_us(d, frames, implementation: str) -> float:
    """Microseconds per sample of frame_values() (all families), on the samples of ``frames``."""
    gen = generator(d, FAMILIES, implementation)
    samples = [gen.process(k * 1_000_000, MEASUREMENT_CHANNELS, f) for k, f in enumerate(frames)]
    samples = [s for s in samples if s is not None]
    t0 = time.perf_counter()
    for s in samples:
        frame_values(s)
    return (time.perf_counter() - t0) / len(samples) * 1e6


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--live-seconds", type=float, default=0.0, help="also measure parity_node's CPU on a live stream")
    a = ap.parse_args()
    t0 = time.perf_counter()
    kernels.warm()  # numba's cache: a load when setup.sh filled it, else a compile
    print(f"kernels.warm(): {time.perf_counter() - t0:.2f} s")
    frames, _ = simulate_frames({"duration": a.seconds, "seed": 3, "profile": {"type": "pilot", "amplitude": 0.01}})
    designs = []
    for _ in range(a.repeats):
        d = design()
        designs.append(d.design_seconds)
    print(f"design of all families: median {statistics.median(designs) * 1e3:.0f} ms over {a.repeats}")
    cases = [(f,) for f in FAMILIES] + [FAMILIES]
    results = {(c, i): [] for c in cases for i in IMPLEMENTATIONS}
    fv = {i: [] for i in IMPLEMENTATIONS}
    for _ in range(a.repeats):
        for c in cases:  # interleaved, so that machine noise hits every case alike
            for i in IMPLEMENTATIONS:
                results[c, i].append(per_sample_us(d, frames, c, i))
        for i in IMPLEMENTATIONS:
            fv[i].append(frame_values_us(d, frames, i))
    print(f"per-sample cost of process(), median of {a.repeats} runs over {len(frames)} samples (min in brackets)")
    print(f"{'families':15s} {'numpy us':>16s} {'compiled us':>16s} {'ratio':>7s}")
    med = {}
    for c in cases:
        label = "all families" if len(c) > 1 else c[0]
        cols = []
        for i in IMPLEMENTATIONS:
            med[c, i] = statistics.median(results[c, i])
            cols.append(f"{med[c, i]:7.1f} ({min(results[c, i]):6.1f})")
        print(f"{label:15s} {cols[0]:>16s} {cols[1]:>16s} {med[c, 'numpy'] / med[c, 'compiled']:6.1f}x")
    print("frame_values() per sample, all families: "
          + ", ".join(f"{i} {statistics.median(fv[i]):.2f} us" for i in IMPLEMENTATIONS)
          + " (compiled: the frame the kernel wrote)")
    worst = max(med[c, "compiled"] for c in cases)
    print(f"target compiled <= 5 us per sample, every family: {'met' if worst <= 5 else 'NOT met'} "
          f"(worst {worst:.1f} us)")
    med_all = med[FAMILIES, "compiled"]
    print(f"target all families <= 50 us per sample (compiled): {'met' if med_all <= 50 else 'NOT met'} "
          f"({med_all:.1f} us)")
    if a.live_seconds > 0:
        cpu = node_cpu("actuator_parity", "parity_node", a.live_seconds, 72)
        print(f"parity_node CPU on a live 1 kHz stream (all families, a residual frame per sample): {cpu:.2f} core")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
