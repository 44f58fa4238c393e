#!/usr/bin/env python3
"""How well can a filter predict one sample ahead, per demand profile? (issue 12)

From the simulator's true state at each sample, the filters' models (actuator_sim.cylinder,
actuator_sim.ddv: the same physics) are integrated over one sample with fine RK4 and compared
with the simulator's next true state, in units of the filters' measurement standard deviations:

- cylinder 1 (pressures, 0.2 bar): inputs (spool position, ram velocity and position) held over
  the sample at their values at its start, held at the mean of the two samples' values (what the
  cylinder filters do: Tuning.midpoint_inputs), and linear between the two samples;
- DDV (currents 1 mA, LVDTs 5 mV): coil voltages held (as the electronics hold them).

What is left is what a filter must absorb into its parameters or its process noise: a large
error on a profile means biased estimates there. Prints median, p99 and max per profile.

    python benchmarks/prediction_error.py [--seconds 8]
"""

from __future__ import annotations

import argparse

import numpy as np

from actuator_sim import cylinder, ddv, plant
from actuator_sim.channels import MEASUREMENT_INDEX
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

PROFILES = {
    "pilot": {"type": "pilot", "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5},
    "steps 5 mm": {"type": "step", "amplitude": 0.005, "period": 2.0},
    "sweep 8-10 Hz": {"type": "sweep", "amplitude": 0.002, "f0": 8.0, "f1": 10.0},
    "steps 3 mm every 0.5 s": {"type": "step", "amplitude": 0.003, "period": 0.5},
}
PRESSURE_SD = 0.2e5  # Pa: the cylinder filter's measurement sd
DDV_SD = np.array([1e-3] * 4 + [5e-3] * 4)  # A, V: the DDV filter's measurement sd
RK4_STEPS = 20


def rk4(derivatives, params: np.ndarray, x: np.ndarray, u0: np.ndarray, u1: np.ndarray,
        steps: int = RK4_STEPS, dt: float = 1e-3) -> np.ndarray:
    """Integrate dx/dt = derivatives(x, u, params) over one sample, u linear from u0 to u1
    (u1 = u0: held)."""
    h = dt / steps
    for j in range(steps):
        a, m, b = j / steps, (j + 0.5) / steps, (j + 1) / steps
        k1 = derivatives(x, u0 + a * (u1 - u0), params)
        k2 = derivatives(x + h / 2 * k1, u0 + m * (u1 - u0), params)
        k3 = derivatives(x + h / 2 * k2, u0 + m * (u1 - u0), params)
        k4 = derivatives(x + h * k3, u0 + b * (u1 - u0), params)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def stats(e: np.ndarray) -> str:
    e = np.abs(e)
    return f"median {np.median(e):6.3f}  p99 {np.percentile(e, 99):6.2f}  max {e.max():6.1f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=8.0, help="simulated seconds per profile (the first is skipped)")
    a = ap.parse_args()
    iu = MEASUREMENT_INDEX["U1"]
    print("one-sample prediction error, in measurement standard deviations (the first simulated second skipped)")
    for name, spec in PROFILES.items():
        sc = from_mapping({"duration": a.seconds, "seed": 3, "profile": spec})
        sim = Simulator(sc)
        p = sim.params
        c1, ps, pr = p.cylinders[0], p.supply_pressure[0], p.return_pressure[0]
        dp = 0.5 * (p.supply_pressure[0] - p.return_pressure[0] + p.supply_pressure[1] - p.return_pressure[1])
        held, midpoint, linear, out = [], [], [], []
        for k in range(sc.samples):
            x0 = sim.x.copy()
            m = sim.step()
            x1 = sim.x
            if k < 1000:
                continue
            u0 = np.array([x0[plant.I_SPOOL], x0[plant.I_RAM_V], x0[plant.I_RAM_X], ps, pr])
            u1 = np.array([x1[plant.I_SPOOL], x1[plant.I_RAM_V], x1[plant.I_RAM_X], ps, pr])
            pc = plant.CYL_SLICES[0]
            held.append((rk4(cylinder.derivatives, c1, x0[pc], u0, u0) - x1[pc]) / PRESSURE_SD)
            um = 0.5 * (u0 + u1)
            midpoint.append((rk4(cylinder.derivatives, c1, x0[pc], um, um) - x1[pc]) / PRESSURE_SD)
            linear.append((rk4(cylinder.derivatives, c1, x0[pc], u0, u1) - x1[pc]) / PRESSURE_SD)
            u = np.array([*m[iu:iu + 4], dp])
            xd = rk4(ddv.derivatives, p.ddv, x0[:ddv.N_STATES], u, u)
            out.append((ddv.outputs(xd, p.ddv) - ddv.outputs(x1[:ddv.N_STATES], p.ddv)) / DDV_SD)
        print(f"{name}:")
        print(f"  cylinder 1 pressures, inputs held   {stats(np.array(held))}")
        print(f"  cylinder 1 pressures, inputs mean   {stats(np.array(midpoint))}")
        print(f"  cylinder 1 pressures, inputs linear {stats(np.array(linear))}")
        print(f"  DDV currents and LVDTs, U held      {stats(np.array(out))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
