#!/usr/bin/env python3
"""The offline pipeline with the EKF frames reaching the coupling core late, as from an ekf_node
that lags behind parity_node on a busy machine: are the decisions those of the frames in order?

    python benchmarks/lagging_ekf.py [--lag-ms 60 80 150]

fusion_graph_test's leak case (seed 9 pilot, system 1 inner leakage x10 at 3 s, 7 s): each EKF
frame is handed to the coupling core once the residual stream has passed its stamp + the lag,
in stamp order (as DDS delivers one topic). Prints, per lag, the late EKF frames the coupling
core counted and the decisions. At 966d2c7 every lag gives 0 late frames and cylinder1 isolated
at 4.11 s, as without lag; the rule before it (cb1d30f) gave 697 late frames at 80 ms and 4.13 s,
the live figure of that fresh-clone run (docs/fusion.md, "One coupling core").
"""

from __future__ import annotations

import argparse

import numpy as np

from actuator_parity.offline import simulate_frames
from actuator_sim.channels import MEASUREMENT_CHANNELS
from fdi_fusion.pipeline import Pipeline

MS = 1_000_000
LEAK = {"name": "lagging_ekf", "duration": 7.0, "seed": 9,
        "profile": {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6},
        "faults": [{"kind": "inner_leakage", "lane": 1, "magnitude": 10.0, "onset": 3.0}]}


def run(rows: np.ndarray, lag_ns: int) -> Pipeline:
    pipe = Pipeline()
    coupling, held = pipe.coupling, []
    ekf_frame, residual_frame = coupling.ekf_frame, coupling.residual_frame

    def lagging_ekf(name, stamp, names, values):
        held.append((name, stamp, names, values))
        return []

    def residual_then_due_ekf(stamp, names, values):
        out = []
        while held and held[0][1] + lag_ns <= stamp:
            out += ekf_frame(*held.pop(0))
        return out + residual_frame(stamp, names, values)

    coupling.ekf_frame, coupling.residual_frame = lagging_ekf, residual_then_due_ekf
    for k, row in enumerate(rows):
        pipe.feed(k * MS, MEASUREMENT_CHANNELS, row)
    for frame in held:
        ekf_frame(*frame)
    pipe.finish()
    return pipe


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lag-ms", type=float, nargs="+", default=[0.0, 60.0, 80.0, 150.0])
    a = ap.parse_args()
    rows, _ = simulate_frames(LEAK)
    for lag in a.lag_ms:
        pipe = run(rows, round(lag * MS))
        got = {c: (d.fault_class, d.isolated_at) for c, d in pipe.core.decisions.items()}
        print(f"EKF {lag:g} ms behind: {pipe.coupling.late_ekf_frames} late EKF frames, decisions {got}", flush=True)


if __name__ == "__main__":
    main()
