"""Shared helpers of the EKF tests: seeded simulations run through the filters."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.frames import FrameMap
from actuator_ekf.offline import simulate_and_estimate
from actuator_sim.channels import MEASUREMENT_CHANNELS

FRAME = FrameMap(MEASUREMENT_CHANNELS)
RTOL = 1e-9  # kernel against reference, relative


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


def same_filter(c: ParameterEKF, r: ParameterEKF) -> None:
    """The compiled filter ``c`` and the reference ``r`` agree: states and covariances to RTOL,
    NIS, stamps, flags, counters and reset reasons."""
    assert c.initialized == r.initialized and c.t_ns == r.t_ns
    d = np.abs(c.ekf.x - r.ekf.x) / np.maximum(np.abs(r.ekf.x), 1.0)
    assert np.all(d <= RTOL), f"states differ by {d.max():.2e}"
    if r.initialized:
        s = np.sqrt(np.outer(np.diag(r.ekf.P), np.diag(r.ekf.P)))
        e = np.abs(c.ekf.P - r.ekf.P) / s
        assert np.all(e <= RTOL), f"covariances differ by {e.max():.2e}"
    assert c.nis == pytest.approx(r.nis, rel=1e-7, nan_ok=True)
    assert c.parameters_enabled == r.parameters_enabled
    assert np.array_equal(c.output_valid, r.output_valid)
    hc, hr = dataclasses.asdict(c.health), dataclasses.asdict(r.health)
    assert hc["nis_window_mean"] == pytest.approx(hr.pop("nis_window_mean"), rel=1e-7, nan_ok=True)
    hc.pop("nis_window_mean")
    assert hc == hr
