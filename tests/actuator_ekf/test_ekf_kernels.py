"""The compiled EKF (actuator_ekf.kernels) equals the numpy reference of ParameterEKF.

10 s of simulated 1 kHz data per fault class (and healthy), the three filters at ekf_node's
cycles (state every sample; covariance and update every sample for the DDV, every 2 for the
cylinders; the DDV's pauses through fast transients in the 0.5 s steps), fed to a compiled and a
numpy filter bank side by side: states (scaled units, order one) and covariances agree to 1e-9
relative at every estimate frame (50 Hz), and the NIS and health counters are the same. Gating
changes (a sensor taken out, parameter updates paused) and a non-finite sample are part of the
run, so every branch of the kernel is exercised.

The 3 s before the onset are the same data in every case (asserted sample by sample): the
numpy reference goes through them once, and each case continues from a copy of it, compared
with the compiled bank over the whole 10 s (the prefix against the reference's recorded frames).
The reference was 70 % of the module's 205 s in a fresh-clone run of the test command.
"""

from __future__ import annotations

import copy
import dataclasses
import functools

import numpy as np
import pytest

from actuator_ekf.filters import FILTERS, FilterBank
from actuator_ekf.tuning import default_tunings
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.faults import FAULT_KINDS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

SECONDS = 10.0
RTOL = 1e-9
# the filter's states are scaled by their typical magnitude (FilterModel.scale: 1 ohm, 0.01 V of
# LVDT bias, 1e-13 of leakage ...): relative to max(|x|, that magnitude), so that a bias estimate
# near 0 V is compared in units of its scale, not of its own vanishing value
STATE_FLOOR = 1.0


def _fault(kind: str) -> dict:
    k = FAULT_KINDS[kind]
    lane = 2 if k.lanes > 1 else 0
    magnitude = {"sensor_bias": 0.3, "sensor_scale": 0.1, "sensor_hard": 10.0, "coil_short": 0.4,
                 "coil_break": 1.0, "valve_friction": 4.0, "inner_leakage": 30.0, "edge_wear": 1.5e-5,
                 "coil_voltage": 2.0, "current_sensor": 0.05, "spool_sensor": 1e-4, "coil_resistance": 0.5,
                 "damping": 2.0}[kind]
    return {"kind": kind, "lane": lane, "magnitude": magnitude, "onset": ONSET_SAMPLE / 1000}


CASES = ["healthy", *sorted(FAULT_KINDS)]


def _scenario(case: str) -> dict:
    return {"duration": SECONDS, "rate": 1000, "seed": 11,
            "profile": [{"type": "pilot", "duration": 6.0, "amplitude": 0.01}, {"type": "step", "duration": 2.0,
                                                                                "amplitude": 0.006, "period": 0.5},
                        {"type": "hold", "duration": 2.0, "value": 0.002}],
            "faults": [] if case == "healthy" else [_fault(case)]}


def _close(a: np.ndarray, b: np.ndarray, floor: np.ndarray | float) -> float:
    """Largest relative difference, each entry against max(|reference|, floor)."""
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), floor)))


ONSET_SAMPLE = 3000  # every fault's onset (_fault): the data before it are the healthy case's
NAN_SAMPLE, GATE_OFF, GATE_ON = 4000, 5000, 7000
NAMES = list(MEASUREMENT_CHANNELS)


def _step(bank: FilterBank, k: int, m: np.ndarray) -> None:
    """Sample k into a bank, with the gating changes of the run."""
    if k == GATE_OFF:  # the fusion stage takes LVDT 4 out and pauses the cylinders' parameters
        bank.set_gating(["sensor_valid.yS4", "parameter_update.cyl1"], [0.0, 0.0])
    if k == GATE_ON:
        bank.set_gating(["sensor_valid.yS4", "parameter_update.cyl1"], [1.0, 1.0])
    bank.process(k * 1_000_000, NAMES, m)


def _frame(bank: FilterBank) -> dict:
    """What is compared at an estimate frame, per filter: initialized, x, P, NIS (copies)."""
    return {f: (bank.filters[f].initialized, bank.filters[f].ekf.x.copy(), bank.filters[f].ekf.P.copy(),
                bank.filters[f].nis) for f in FILTERS}


@functools.lru_cache(maxsize=1)
def _reference_prefix() -> tuple[np.ndarray, FilterBank, list[dict]]:
    """The healthy data before the onset, the numpy bank after them and its frames (every 20th)."""
    sim = Simulator(from_mapping(_scenario("healthy")))
    data = np.array([sim.step().copy() for _ in range(ONSET_SAMPLE)])
    bank = FilterBank(FILTERS, 1e-3, default_tunings(), implementation="numpy")
    frames = []
    for k in range(ONSET_SAMPLE):
        _step(bank, k, data[k])
        if k % 20 == 19:
            frames.append(_frame(bank))
    return data, bank, frames


@pytest.mark.parametrize("case", CASES)
def test_compiled_filters_equal_numpy_reference(case):
    sim = Simulator(from_mapping(_scenario(case)))
    prefix, reference_bank, reference_frames = _reference_prefix()
    compiled = FilterBank(FILTERS, 1e-3, default_tunings(), implementation="compiled")
    reference = copy.deepcopy(reference_bank)  # the numpy bank copies whole (the compiled one shares views)
    worst_x = worst_p = 0.0
    for k in range(int(SECONDS * 1000)):
        m = sim.step().copy()
        if k == NAN_SAMPLE:  # a non-finite sample: rejected and counted by both DDV filters
            m[NAMES.index("i3")] = np.nan
        if k < ONSET_SAMPLE:
            assert np.array_equal(m, prefix[k]), f"sample {k} is not the healthy prefix's"
            _step(compiled, k, m)
        else:
            _step(compiled, k, m)
            _step(reference, k, m)
        if k % 20 == 19:
            ref = reference_frames[k // 20] if k < ONSET_SAMPLE else _frame(reference)
            for f in FILTERS:
                c = compiled.filters[f]
                r_init, r_x, r_p, r_nis = ref[f]
                assert c.initialized == r_init
                worst_x = max(worst_x, _close(c.ekf.x, r_x, STATE_FLOOR))
                d = np.sqrt(np.outer(np.diag(r_p), np.diag(r_p)))  # covariance scale of each entry
                worst_p = max(worst_p, float(np.max(np.abs(c.ekf.P - r_p) / d)))
                assert c.nis == pytest.approx(r_nis, rel=1e-7, nan_ok=True)
    assert worst_x <= RTOL, f"states differ by {worst_x:.2e} relative"
    assert worst_p <= RTOL, f"covariances differ by {worst_p:.2e} relative"
    for f in FILTERS:
        hc, hr = compiled.filters[f].health, reference.filters[f].health
        assert dataclasses.astuple(hc)[:5] == dataclasses.astuple(hr)[:5]  # accepted .. resets
    assert compiled.filters["ddv"].health.rejected_nonfinite == 1  # i3 is a DDV output only
    assert compiled.estimates("ddv")[0] == reference.estimates("ddv")[0]


def test_compiled_filter_converges_like_the_reference():
    """Not only equal: the compiled DDV filter finds a coil short (R_2 down to 6 ohm)."""
    sim = Simulator(from_mapping({"duration": 4.0, "seed": 2, "profile": {"type": "pilot", "amplitude": 0.01},
                                  "faults": [{"kind": "coil_short", "lane": 2, "magnitude": 0.4, "onset": 1.0}]}))
    bank = FilterBank(("ddv",), 1e-3, default_tunings())
    for k in range(4000):
        bank.process(k * 1_000_000, MEASUREMENT_CHANNELS, sim.step())
    r2 = bank.filters["ddv"].x[8]
    assert r2 == pytest.approx(6.0, rel=0.03)


def test_unknown_implementation_is_refused():
    with pytest.raises(ValueError, match="implementation: one of compiled, numpy"):
        FilterBank(("ddv",), implementation="fortran")
