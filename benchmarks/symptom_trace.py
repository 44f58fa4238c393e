#!/usr/bin/env python3
"""One run of an evaluation suite through the offline pipeline: every change of the active
symptom set (sample time, labels) and every change of the decisions.

    python benchmarks/symptom_trace.py SUITE LABEL [--estimates FILTER --keys K1,K2 [--every S]]

LABEL is a run's label as fdi_evaluate prints it (``edge_wear lane 1 2e-05 at 2.45 s steps seed
1``, ``healthy steps seed 1``). docs/evaluation.md ("2026-12-24, seventh session") quotes its
output for general.yaml's edge wear under steps against the healthy steps run: both cylinder
filters' windowed NIS test active from 3.3 s in both, and (``--estimates cyl1 --keys
overlap_1,overlap_2,overlap_3,overlap_4,overlap_1.support``) the overlap estimates and their
support. ``--estimates``: also the named filter's estimate frame, every ``--every`` s (default 1).
"""

from __future__ import annotations

import argparse

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion import suite
from fdi_fusion.pipeline import Pipeline
from fdi_fusion.settings import graph_settings


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("suite")
    ap.add_argument("label")
    ap.add_argument("--estimates", default=None, metavar="FILTER", help="also print this filter's estimates")
    ap.add_argument("--keys", default="", help="comma-separated channels of the estimate frame (default: all)")
    ap.add_argument("--every", type=float, default=1.0, help="s between two printed estimate frames")
    a = ap.parse_args()
    keys = [k for k in a.keys.split(",") if k]
    printed = [-float("inf")]

    def on_estimates(t: float, name: str, d: dict[str, float]) -> None:
        if name == a.estimates and t - printed[0] >= a.every:
            printed[0] = t
            print(f"{t:8.3f} s  {name}: " + " ".join(f"{k}={d[k]:.4g}" for k in (keys or d) if k in d))

    _, specs = suite.load(a.suite)
    spec = next((s for s in specs if s.label == a.label), None)
    if spec is None:
        ap.error(f"no run labelled {a.label!r} in {a.suite}")
    sc = from_mapping(spec.scenario)
    sim = Simulator(sc)
    pipe = Pipeline(None, graph_settings(None, {"fusion_node": {"scheme": spec.scheme}}),
                    on_estimates=on_estimates if a.estimates else None)
    active, decided = None, {}
    for k in range(sc.samples):
        stamp = round(k * 1e9 / sc.rate)  # the stamps of sim_node and fdi_evaluate
        pipe.feed(stamp, MEASUREMENT_CHANNELS, sim.step())
        now = tuple(sorted(map(str, pipe.core.evidence.active())))
        if now != active:
            active = now
            print(f"{pipe.time_of(stamp):8.3f} s  symptoms: {' '.join(now) or 'none'}")
        classes = {c: d.fault_class for c, d in pipe.core.decisions.items()}
        if classes != decided:
            decided = classes
            print(f"{pipe.time_of(stamp):8.3f} s  decisions: {classes}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
