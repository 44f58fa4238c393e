#!/usr/bin/env python3
"""Is the DDV filter consistent through fast transients? Its innovations per demand profile, with
the fast samples' state steps refined as the simulator's (Tuning.transient_refinement, the
default) and without (refinement 1: the filter before 2026-12-17), side by side (issue 12).

    source ros2_ws/env.sh && python benchmarks/transient_consistency.py [--seconds 20] [--transient-hold S]

With ``--transient-hold S`` a third run per profile: refined, with the parameter updates paused
for S s after each fast transient (the DDV filter's default until 2026-12-17 was 0.02).

Per profile and setting, after the first second of a healthy run (seed 3): the NIS of every
update (8 outputs: chi-square median 7.3, p99 20.1 for a consistent filter), the damping estimate
D_vis (nominal 20 N s/m), the filter's resets (the window NIS test) and the share of samples
whose state steps were refined.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.frames import FrameMap
from actuator_ekf.models import DdvFilterModel
from actuator_ekf.tuning import ddv_tuning
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

PROFILES = {
    "pilot": {"type": "pilot", "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5},
    "steps 5 mm": {"type": "step", "amplitude": 0.005, "period": 2.0},
    "steps 2 mm": {"type": "step", "amplitude": 0.002, "period": 2.0},
    "steps 3 mm every 0.5 s": {"type": "step", "amplitude": 0.003, "period": 0.5},
    "sweep 5-10 Hz": {"type": "sweep", "amplitude": 0.002, "f0": 5.0, "f1": 10.0},
}


def run(samples: list, refinement: int, hold: float = 0.0) -> str:
    model = DdvFilterModel()
    f = ParameterEKF(model, dataclasses.replace(ddv_tuning(), transient_refinement=refinement, transient_hold=hold),
                     1e-3)
    i_d = model.state_names.index("viscous_damping")
    nis, damping = [], []
    for k, (z, u) in enumerate(samples):
        f.step(k * 1_000_000, z, u)
        if k >= 1000:
            nis.append(f.nis)
            damping.append(f.x[i_d])
    nis, damping = np.array(nis), np.array(damping)
    return (f"NIS median {np.nanmedian(nis):5.1f} p99 {np.nanpercentile(nis, 99):7.1f} max {np.nanmax(nis):8.0f}; "
            f"D_vis {damping.min():5.1f}..{damping.max():5.1f} (median {np.median(damping):5.1f}); "
            f"resets {f.health.resets}; refined {f.health.refined_samples / len(samples):5.1%}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--transient-hold", type=float, default=0.0, help="also a refined run paused this long (s)")
    a = ap.parse_args()
    fm = FrameMap(MEASUREMENT_CHANNELS)
    default = ddv_tuning().transient_refinement
    print(f"DDV filter, healthy runs of {a.seconds:g} s, seed 3 (refinement {default}: the default; 1: none)")
    for name, profile in PROFILES.items():
        sc = from_mapping({"duration": a.seconds, "seed": 3, "profile": profile})
        sim = Simulator(sc)
        samples = [fm.ddv(sim.step().copy()) for _ in range(sc.samples)]
        print(f"{name}:")
        for refinement in (1, default):
            print(f"  refinement {refinement}: {run(samples, refinement)}")
        if a.transient_hold > 0:
            print(f"  refinement {default}, paused {a.transient_hold:g} s: {run(samples, default, a.transient_hold)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
