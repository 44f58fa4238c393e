"""The DDV filter's parameter updates pause through fast transients (Tuning.transient_hold).

A 5 mm step demand drives the coils with jumps of up to 28 V and the spool at 0.38 m/s: the
dynamics over such a sample are far from the filter's linearization, and updating the parameters
through it made a healthy valve's damping estimate run to hundreds of N s/m (a false valve damping
decision in the soak). Paused for 20 ms after each such sample, the estimates stay at the truth;
the states still follow the measurements. The pause is the same in the kernel and the reference.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers import FRAME, same_filter

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.filters import FilterBank
from actuator_ekf.models import DdvFilterModel
from actuator_ekf.tuning import ddv_tuning
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.parameters import DDV
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

STEPS = {"type": "step", "amplitude": 0.005, "period": 2.0}
NAMES = list(MEASUREMENT_CHANNELS)
D_VIS, F_C = DDV.default()[DDV.idx("viscous_damping")], DDV.default()[DDV.idx("coulomb_friction")]


def _healthy_steps(seconds: float, hold: float) -> tuple[np.ndarray, np.ndarray, ParameterEKF]:
    """The DDV filter's damping and friction estimates at every sample of healthy 5 mm steps."""
    sim = Simulator(from_mapping({"duration": seconds, "seed": 3, "profile": STEPS}))
    bank = FilterBank(["ddv"], 1e-3, {"ddv": dataclasses.replace(ddv_tuning(), transient_hold=hold)})
    f = bank.filters["ddv"]
    i_dv, i_fc = f.model.state_names.index("viscous_damping"), f.model.state_names.index("coulomb_friction")
    dv, fc = [], []
    for k in range(int(seconds * 1000)):
        bank.process(k * 1_000_000, NAMES, sim.step())
        x = f.x
        dv.append(x[i_dv])
        fc.append(x[i_fc])
    return np.array(dv), np.array(fc), f


def test_damping_and_friction_stay_at_the_truth_through_healthy_steps():
    dv, fc, f = _healthy_steps(12.0, hold=ddv_tuning().transient_hold)
    after = slice(3000, None)  # after the filter's start-up
    assert f.health.resets == 0
    assert 0.7 * D_VIS <= dv[after].min() and dv[after].max() <= 1.4 * D_VIS, (dv[after].min(), dv[after].max())
    assert 0.8 * F_C <= fc[after].min() and fc[after].max() <= 1.2 * F_C, (fc[after].min(), fc[after].max())
    # the pause is short: some 6 % of the samples of this profile
    assert 0.0 < f.health.transient_samples < 0.15 * len(dv)


def test_without_the_pause_the_steps_corrupt_the_damping_estimate():
    """The reason for the pause (and a check that the test above can fail): measured, the estimate
    collapses to under 1 N s/m at the default cycle (and ran to 1340 at a 5 ms cycle)."""
    dv, _, f = _healthy_steps(6.0, hold=0.0)
    assert f.health.transient_samples == 0
    assert dv[3000:].min() < 0.5 * D_VIS or dv[3000:].max() > 2 * D_VIS


@pytest.mark.parametrize("every", [1, 5])
def test_kernel_equals_reference_through_fast_transients(every):
    sim = Simulator(from_mapping({"duration": 2.5, "seed": 3, "profile": STEPS}))
    frames = [sim.step().copy() for _ in range(2500)]
    filters = [ParameterEKF(DdvFilterModel(), dataclasses.replace(ddv_tuning(), update_every=every), 1e-3,
                            implementation=impl) for impl in ("compiled", "numpy")]
    for k, v in enumerate(frames):
        z, u = FRAME.ddv(v)
        if k == 1200:  # a reset in the middle of a pause's hold is a fresh start
            for f in filters:
                f.reset("reset requested")
        used = [f.step(k * 1_000_000, z, u) for f in filters]
        assert used[0] == used[1], k
        same_filter(*filters)
    assert filters[0].health.transient_samples > 50
