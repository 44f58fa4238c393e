#!/usr/bin/env python3
"""Benchmark of the fusion decision core per input frame: always-step reference against the
event-driven core, side by side in one run.

    source ros2_ws/env.sh && python benchmarks/fusion_benchmark.py [--repeats 5] [--seconds 6]

Two streams are simulated once through the per-sample pipeline (fdi_fusion.pipeline), recording
every call its fusion core gets: a healthy run and a run whose LVDT 1 bias (onset 1 s) is decided
within some 60 ms and stays latched. Each recording is replayed into a fresh FusionCore per mode
(``event_driven=False``: evidence parsing and the whole decision step on every frame; ``True``:
the shortcuts of fdi_fusion.evidence and decisions only when their inputs change) and every
update_parity / update_ekf call is timed. Printed: the median cost per residual frame and per EKF
estimate frame (us; median over the frames, then over the repeats; the latched stream counts the
frames after its first decision), the 99th percentile, the ratio of the medians, and how many
full decision steps each core ran. Target: <= 10 us per residual frame, healthy and latched.
The replays must end with the same decisions (checked; exit 1 otherwise). On a shared machine
single frames are preempted for milliseconds: hence medians, not means.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion.fusion import FusionCore, FusionOptions
from fdi_fusion.pipeline import Pipeline

PILOT = {"type": "pilot", "amplitude": 0.01}


def record(scenario: dict) -> tuple[tuple[str, ...], list[tuple]]:
    """Simulate ``scenario`` through the pipeline; the calls its fusion core got, in order."""
    sc = from_mapping(scenario)
    sim, pipe = Simulator(sc), Pipeline()
    core, calls, names = pipe.core, [], []  # names: the layout's tuple, as the nodes pass it
    parity, ekf, gating, model = core.update_parity, core.update_ekf, core.gating_update, core.parity_model

    def on_parity(t, n, v):
        names[:] = names or [tuple(n)]
        calls.append(("p", t, np.array(v, dtype=float)))
        parity(t, n, v)

    def on_ekf(f, t, n, v):
        calls.append(("e", f, t, list(n), np.array(v, dtype=float)))
        ekf(f, t, n, v)

    def on_gating(apply_t):
        calls.append(("g", apply_t))
        return gating(apply_t)

    def on_model(t):
        calls.append(("m", t))
        return model(t)

    core.update_parity, core.update_ekf, core.gating_update, core.parity_model = on_parity, on_ekf, on_gating, on_model
    for k in range(sc.samples):
        pipe.feed(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step())
    pipe.finish()
    return names[0], calls


def replay(names: tuple[str, ...], calls: list[tuple], event_driven: bool) -> tuple[FusionCore, list, list]:
    """Per-call wall time (ns) of every residual and estimate frame, with its sample time."""
    core = FusionCore(FusionOptions(event_driven=event_driven))
    clock = time.perf_counter_ns
    parity_ns, ekf_ns = [], []
    for c in calls:
        kind = c[0]
        if kind == "p":
            t0 = clock()
            core.update_parity(c[1], names, c[2])
            parity_ns.append((c[1], clock() - t0))
        elif kind == "e":
            t0 = clock()
            core.update_ekf(c[1], c[2], c[3], c[4])
            ekf_ns.append((c[2], clock() - t0))
        elif kind == "g":
            core.gating_update(c[1])
        else:
            core.parity_model(c[1])
    return core, parity_ns, ekf_ns


def summary(samples: list[tuple[float, int]], after: float) -> tuple[float, float, int]:
    """Median and 99th percentile (us) of the frames at or after ``after`` s, and their number."""
    ns = sorted(d for t, d in samples if t >= after)
    return statistics.median(ns) * 1e-3, ns[min(len(ns) - 1, int(0.99 * len(ns)))] * 1e-3, len(ns)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=6.0, help="simulated seconds per stream")
    a = ap.parse_args()
    streams = {
        "healthy": {"duration": a.seconds, "seed": 9, "profile": PILOT},
        "latched": {"duration": a.seconds, "seed": 9, "profile": PILOT,
                    "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 1.0}]},
    }
    print(f"fusion core cost per frame (us), {a.repeats} repeats of {a.seconds:g} s streams: median over the "
          "frames (then over the repeats), p99")
    print(f"{'stream':8s} {'frame':9s} {'frames':>6s} | {'reference':>9s} {'p99':>6s} | {'event-driven':>12s} "
          f"{'p99':>6s} | {'ratio':>6s}")
    ok = True
    for label, scenario in streams.items():
        t0 = time.perf_counter()
        names, calls = record(scenario)
        sim_s = time.perf_counter() - t0
        stats: dict[tuple[bool, str], list[tuple[float, float, int]]] = {}
        decisions, steps = {}, {}
        for _ in range(a.repeats):
            for event_driven in (False, True):
                core, parity_ns, ekf_ns = replay(names, calls, event_driven)
                if label == "latched" and not core.decisions:
                    raise SystemExit("fusion_benchmark: the latched stream made no decision")
                after = min((d.isolated_at for d in core.decisions.values()), default=0.0)
                stats.setdefault((event_driven, "residual"), []).append(summary(parity_ns, after))
                stats.setdefault((event_driven, "EKF"), []).append(summary(ekf_ns, after))
                decisions[event_driven] = {c: (d.fault_class, d.magnitude, d.detected_at, d.isolated_at)
                                           for c, d in core.decisions.items()}
                steps[event_driven] = (core.decision_steps, len(parity_ns) + len(ekf_ns))
        ok &= decisions[False] == decisions[True]
        for frame in ("residual", "EKF"):
            ref, ev = stats[(False, frame)], stats[(True, frame)]
            rm, rp = statistics.median(r[0] for r in ref), statistics.median(r[1] for r in ref)
            em, ep = statistics.median(r[0] for r in ev), statistics.median(r[1] for r in ev)
            print(f"{label:8s} {frame:9s} {ev[0][2]:6d} | {rm:9.1f} {rp:6.1f} | {em:12.1f} {ep:6.1f} | {rm / em:5.1f}x")
        print(f"{'':8s} simulated in {sim_s:.1f} s; decision steps: reference {steps[False][0]}, event-driven "
              f"{steps[True][0]} of {steps[True][1]} frames; decisions "
              f"{', '.join(f'{c} {v[0]}' for c, v in decisions[True].items()) or 'none'}, "
              f"{'identical' if decisions[False] == decisions[True] else 'DIFFERENT'} in both modes")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
