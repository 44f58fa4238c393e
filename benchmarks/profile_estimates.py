#!/usr/bin/env python3
"""What the filters estimate on healthy runs of each demand profile, and what is decided (issue 12).

The offline pipeline (the graph's cores, :class:`fdi_fusion.pipeline.Pipeline`) over a healthy
run per profile: the range, after the first 5 s, of cylinder 1's leakage (relative to nominal)
and window NIS, of the DDV filter's damping and friction and window NIS, and the decisions (all
false: nothing is faulty), and the share of samples where the DDV filter's parameter updates
paused for a fast transient. ``--held-inputs`` runs the cylinder filters with their inputs held
over each sample (``Tuning.midpoint_inputs`` off: the filters before 2026-12-17);
``--ddv-update-every 5 --transient-refinement 1`` runs the DDV filter as it was before 2026-12-17
(the paper's 5 ms cycle, no refined fast samples, no pause); ``--transient-refinement 1
--transient-hold 0.02`` as it was in the middle of that day (every sample, paused through fast
transients); ``--transient-jump`` / ``--transient-speed`` try other thresholds of the fast
samples. The simulator is today's in every case (its end-of-sample check of 2026-12-17 included).

    python benchmarks/profile_estimates.py [--seconds 30] [--held-inputs] [--ddv-update-every N]
        [--transient-refinement N] [--transient-hold S] [--transient-jump V] [--transient-speed M_PER_S]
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
from fdi_fusion.settings import graph_settings

PROFILES = {
    "pilot": {"type": "pilot", "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5},
    "steps 5 mm": {"type": "step", "amplitude": 0.005, "period": 2.0},
    "steps 2 mm": {"type": "step", "amplitude": 0.002, "period": 2.0},
    "sweep 5-10 Hz": {"type": "sweep", "amplitude": 0.002, "f0": 5.0, "f1": 10.0},
    "steps 3 mm every 0.5 s": {"type": "step", "amplitude": 0.003, "period": 0.5},
    "sine 5 Hz": {"type": "sine", "amplitude": 0.002, "frequency": 5.0},
}


def span(values: list[float], fmt: str) -> str:
    a = np.array(values)
    return f"{format(a.min(), fmt)}..{format(a.max(), fmt)}"


def healthy_run(spec: dict, seconds: float,
                ekf: dict | None = None) -> tuple[dict[str, list[dict[str, float]]], Pipeline]:
    """The estimate frames after 5 s (DDV, cylinder 1) and the pipeline of one healthy run
    (``ekf``: ekf_node parameters that differ from its config)."""
    est: dict[str, list[dict[str, float]]] = {"ddv": [], "cyl1": []}

    def keep(t: float, name: str, frame: dict[str, float]) -> None:
        if name in est and t >= 5.0:
            est[name].append(frame)

    pipe = Pipeline(graph=graph_settings(overrides={"ekf_node": ekf or {}}), on_estimates=keep)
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
    ap.add_argument("--ddv-update-every", type=int, default=tuning.UPDATE_EVERY["ddv"],
                    help="DDV covariance step and update every N samples (the paper: 5)")
    ap.add_argument("--transient-hold", type=float, default=tuning.ddv_tuning().transient_hold,
                    help="s the DDV parameter updates pause after a fast transient (0: never)")
    ap.add_argument("--transient-refinement", type=int, default=tuning.ddv_tuning().transient_refinement,
                    help="finer state steps through a fast sample, times the normal ones (1: none)")
    ap.add_argument("--transient-jump", type=float, default=tuning.ddv_tuning().transient_input_jump,
                    help="coil voltage jump (V) that marks a fast transient")
    ap.add_argument("--transient-speed", type=float, default=tuning.ddv_tuning().transient_speed,
                    help="spool speed (m/s) that marks a fast transient")
    a = ap.parse_args()
    if a.held_inputs:
        held = dataclasses.replace(tuning.cylinder_tuning(), midpoint_inputs=False)
        ekf_settings.cylinder_tuning = lambda: held  # the settings build the tunings from this function
    thresholds = dataclasses.replace(tuning.ddv_tuning(), transient_input_jump=a.transient_jump,
                                     transient_speed=a.transient_speed, transient_refinement=a.transient_refinement)
    ekf_settings.ddv_tuning = lambda: thresholds
    ekf = {"ddv.update_every": a.ddv_update_every, "ddv.transient_hold": a.transient_hold}
    leak0 = float(CYLINDER.default()[CYLINDER.idx("inner_leakage")])
    limit = Evidence().nis_limit  # the fusion stage's window NIS tests
    d0 = DDV.default()
    inputs = "held" if a.held_inputs else "mean of the sample"
    print(f"DDV filter: update every {a.ddv_update_every}, fast samples refined x{a.transient_refinement}, "
          f"pause {a.transient_hold:g} s after a jump > "
          f"{a.transient_jump:g} V or a spool speed > {a.transient_speed:g} m/s")
    print(f"healthy runs of {a.seconds:g} s, seed 3; cylinder inputs {inputs}; ranges after 5 s (nominal damping "
          f"{d0[DDV.idx('viscous_damping')]:g} N s/m, friction {d0[DDV.idx('coulomb_friction')]:g} N; "
          f"window NIS limits ddv {limit['ddv']:.3g}, cylinder {limit['cyl1']:.3g})")
    for name, spec in PROFILES.items():
        est, pipe = healthy_run(spec, a.seconds, ekf)
        cyl, ddv = est["cyl1"], est["ddv"]
        print(f"{name}:")
        print(f"  cylinder 1 leakage x nominal {span([d['inner_leakage'] / leak0 for d in cyl], '.2g')}, "
              f"window NIS {span([d['nis_window_mean'] for d in cyl if np.isfinite(d['nis_window_mean'])], '.3g')}")
        print(f"  DDV damping {span([d['viscous_damping'] for d in ddv], '.3g')} N s/m, friction "
              f"{span([d['coulomb_friction'] for d in ddv], '.3g')} N, window NIS "
              f"{span([d['nis_window_mean'] for d in ddv if np.isfinite(d['nis_window_mean'])], '.3g')}, median "
              f"damping {np.median([d['viscous_damping'] for d in ddv]):.3g}; parameter updates paused "
              f"{pipe.bank.filters['ddv'].health.paused_samples / max(pipe.samples, 1):.1%} of the samples")
        decided = [f"{c} {d.fault_class} at {d.isolated_at:.2f} s" for c, d in sorted(pipe.core.decisions.items())]
        print(f"  decisions: {', '.join(decided) if decided else 'none'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
