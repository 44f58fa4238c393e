#!/usr/bin/env python3
"""What the filters estimate on healthy runs of each demand profile, and what is decided (issue 12).

The offline pipeline (the graph's cores, :class:`fdi_fusion.pipeline.Pipeline`) over a healthy
run per profile: the range, after the first 5 s, of cylinder 1's leakage (relative to nominal)
and window NIS, of the DDV filter's damping and friction and window NIS, and the decisions (all
false: nothing is faulty). ``--held-inputs`` runs the cylinder filters with their inputs held
over each sample (``Tuning.midpoint_inputs`` off: the filters before 2026-12-17).

    python benchmarks/profile_estimates.py [--seconds 30] [--held-inputs]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from actuator_ekf import settings as ekf_settings
from actuator_ekf import tuning
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.parameters import CYLINDER, DDV
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion.evidence import Evidence
from fdi_fusion.pipeline import Pipeline

PROFILES = {
    "pilot": {"type": "pilot", "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5},
    "steps 5 mm": {"type": "step", "amplitude": 0.005, "period": 2.0},
    "steps 2 mm": {"type": "step", "amplitude": 0.002, "period": 2.0},
    "sweep 5-10 Hz": {"type": "sweep", "amplitude": 0.002, "f0": 5.0, "f1": 10.0},
}


def span(values: list[float], fmt: str) -> str:
    a = np.array(values)
    return f"{format(a.min(), fmt)}..{format(a.max(), fmt)}"


def healthy_run(spec: dict, seconds: float) -> tuple[dict[str, list[dict[str, float]]], Pipeline]:
    """The estimate frames after 5 s (DDV, cylinder 1) and the pipeline of one healthy run."""
    est: dict[str, list[dict[str, float]]] = {"ddv": [], "cyl1": []}

    def keep(t: float, name: str, frame: dict[str, float]) -> None:
        if name in est and t >= 5.0:
            est[name].append(frame)

    pipe = Pipeline(on_estimates=keep)
    sc = from_mapping({"duration": seconds, "seed": 3, "profile": spec})
    sim = Simulator(sc)
    for k in range(sc.samples):
        pipe.feed(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step())
    pipe.finish()
    return est, pipe


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--held-inputs", action="store_true", help="cylinder filters with their inputs held over a sample")
    a = ap.parse_args()
    if a.held_inputs:
        held = dataclasses.replace(tuning.cylinder_tuning(), midpoint_inputs=False)
        ekf_settings.cylinder_tuning = lambda: held  # the settings build the tunings from this function
    leak0 = float(CYLINDER.default()[CYLINDER.idx("inner_leakage")])
    limit = Evidence().nis_limit  # the fusion stage's window NIS tests
    d0 = DDV.default()
    inputs = "held" if a.held_inputs else "mean of the sample"
    print(f"healthy runs of {a.seconds:g} s, seed 3; cylinder inputs {inputs}; ranges after 5 s (nominal damping "
          f"{d0[DDV.idx('viscous_damping')]:g} N s/m, friction {d0[DDV.idx('coulomb_friction')]:g} N; "
          f"window NIS limits ddv {limit['ddv']:.3g}, cylinder {limit['cyl1']:.3g})")
    for name, spec in PROFILES.items():
        est, pipe = healthy_run(spec, a.seconds)
        cyl, ddv = est["cyl1"], est["ddv"]
        print(f"{name}:")
        print(f"  cylinder 1 leakage x nominal {span([d['inner_leakage'] / leak0 for d in cyl], '.2g')}, "
              f"window NIS {span([d['nis_window_mean'] for d in cyl if np.isfinite(d['nis_window_mean'])], '.3g')}")
        print(f"  DDV damping {span([d['viscous_damping'] for d in ddv], '.3g')} N s/m, friction "
              f"{span([d['coulomb_friction'] for d in ddv], '.3g')} N, window NIS "
              f"{span([d['nis_window_mean'] for d in ddv if np.isfinite(d['nis_window_mean'])], '.3g')}")
        decided = [f"{c} {d.fault_class} at {d.isolated_at:.2f} s" for c, d in sorted(pipe.core.decisions.items())]
        print(f"  decisions: {', '.join(decided) if decided else 'none'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
