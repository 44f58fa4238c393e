"""Shared helpers of the EKF tests: seeded simulations run through the filters."""

from __future__ import annotations

import numpy as np

from actuator_ekf.frames import FrameMap
from actuator_ekf.offline import simulate_and_estimate
from actuator_sim.channels import MEASUREMENT_CHANNELS

FRAME = FrameMap(MEASUREMENT_CHANNELS)


def run(scenario: dict, ddv: bool = True, cyl: bool = True, every: int = 100):
    """Simulate and filter; returns (record, ddv filter, cylinder-1 filter)."""
    filters = (("ddv",) if ddv else ()) + (("cyl1",) if cyl else ())
    tr, bank = simulate_and_estimate(scenario, filters, every)
    rec = {"t": np.array(tr.t), "truth": tr.truth}
    if ddv:
        rec["xd"], rec["sd"] = np.array(tr.x["ddv"]), np.array(tr.sd["ddv"])
    if cyl:
        rec["xc"], rec["sc"] = np.array(tr.x["cyl1"]), np.array(tr.sd["cyl1"])
    return rec, bank.filters.get("ddv"), bank.filters.get("cyl1")
