#!/usr/bin/env python3
"""Accuracy of the plant integrator (ROS2, fixed step) against scipy's Radau (rtol 1e-9).

    source ros2_ws/env.sh && python benchmarks/integrator_accuracy.py

For each case: the worst error over the run relative to each state's peak, for substeps 1, 2
(the default) and 8. "closed loop" runs the whole simulator (noise-free sensors, same
electronics) with each integrator; "one sample" restarts every sample from the Radau state,
which isolates the integrator's own error from the loop's amplification.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from actuator_sim import plant
from actuator_sim.simulator import Simulator

TESTS = Path(__file__).resolve().parents[1] / "tests" / "actuator_sim"

GROUPS = {"coil flux": slice(0, 5), "spool vel": slice(5, 6), "spool pos": slice(6, 7),
          "pressures": slice(7, 11), "ram vel": slice(11, 12), "ram pos": slice(12, 13)}
CASES = {
    "pilot (closed loop)": ({"type": "pilot", "amplitude": 0.01}, 0.5, "closed"),
    "sweep 2->10 Hz (closed loop)": ({"type": "sweep", "amplitude": 0.0005, "f0": 2.0, "f1": 10.0,
                                      "duration": 0.5}, 0.5, "closed"),
    "3 mm steps, +-28 V (one sample)": ({"type": "step", "amplitude": 3e-3, "period": 0.3}, 0.35, "local"),
}


def main() -> int:
    sys.path.insert(0, str(TESTS))  # the Radau reference is the one the tests use
    from test_integrator import RadauSimulator, trajectory

    print(f"{'case':34s} {'substeps':>8s} " + " ".join(f"{g:>10s}" for g in GROUPS))
    for name, (profile, duration, mode) in CASES.items():
        ref, volts, rsim = trajectory(RadauSimulator, profile, duration)
        peak = np.abs(ref).max(axis=0)
        for sub in (1, 2, 8):
            if mode == "closed":
                got = trajectory(Simulator, profile, duration, substeps=sub)[0]
            else:
                sim = Simulator(rsim.scenario)
                sim.scenario.substeps = sub
                start = np.vstack([plant.equilibrium(sim.base), ref[:-1]])
                sim._applied_prev = np.zeros(4)
                got = np.array([sim.advance(start[k], volts[k], sim.params) for k in range(len(ref))])
            rel = np.abs(got - ref).max(axis=0) / peak
            print(f"{name:34s} {sub:8d} " + " ".join(f"{rel[s].max():10.1e}" for s in GROUPS.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
