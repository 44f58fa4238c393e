"""The DDV filter through fast transients: the refined state steps (the default) keep its
damping and friction estimates at the truth through healthy steps, with its parameter updates
running; the optional pause of those updates (Tuning.transient_hold, off by default since
2026-12-17) still works, the same in the kernel and the reference.

A 5 mm step demand drives the coils with jumps of up to 28 V and the spool at 0.38 m/s. Predicted
with one Jacobian from each sample's start, the steps made a healthy valve's damping estimate run
to hundreds of N s/m (a false valve damping decision in the soak); the pause of 20 ms after each
such sample was the first remedy, the refined integration of those samples (test_transient_refinement.py)
the one of the cause: with it the updates through the transients identify the damping, and the
pause only keeps them from doing so (3 mm steps every 0.5 s: D_vis 19.4-21.0 without it, 0-70.6
with it).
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
FAST_STEPS = {"type": "step", "amplitude": 0.003, "period": 0.5}
NAMES = list(MEASUREMENT_CHANNELS)
D_VIS, F_C = DDV.default()[DDV.idx("viscous_damping")], DDV.default()[DDV.idx("coulomb_friction")]


def _healthy_steps(seconds: float, hold: float, refinement: int | None = None, profile: dict = STEPS,
                   ) -> tuple[np.ndarray, np.ndarray, ParameterEKF]:
    """The DDV filter's damping and friction estimates at every sample of healthy steps."""
    sim = Simulator(from_mapping({"duration": seconds, "seed": 3, "profile": profile}))
    tuning = dataclasses.replace(ddv_tuning(), transient_hold=hold)
    if refinement is not None:
        tuning = dataclasses.replace(tuning, transient_refinement=refinement)
    bank = FilterBank(["ddv"], 1e-3, {"ddv": tuning})
    f = bank.filters["ddv"]
    i_dv, i_fc = f.model.state_names.index("viscous_damping"), f.model.state_names.index("coulomb_friction")
    dv, fc = [], []
    for k in range(int(seconds * 1000)):
        bank.process(k * 1_000_000, NAMES, sim.step())
        x = f.x
        dv.append(x[i_dv])
        fc.append(x[i_fc])
    return np.array(dv), np.array(fc), f


@pytest.mark.parametrize("profile", [STEPS, FAST_STEPS], ids=["5 mm steps", "3 mm steps every 0.5 s"])
def test_damping_and_friction_stay_at_the_truth_through_healthy_steps(profile):
    dv, fc, f = _healthy_steps(12.0, hold=ddv_tuning().transient_hold, profile=profile)
    after = slice(3000, None)  # after the filter's start-up
    assert f.health.resets == 0 and f.health.paused_samples == 0  # the default: no pause
    # measured (20 s): D_vis 19.4-22.1 and 19.4-21.0, F_C 4.53-5.13 and 4.80-5.10
    assert 0.85 * D_VIS <= dv[after].min() and dv[after].max() <= 1.25 * D_VIS, (dv[after].min(), dv[after].max())
    assert 0.85 * F_C <= fc[after].min() and fc[after].max() <= 1.15 * F_C, (fc[after].min(), fc[after].max())


def test_unrefined_and_unpaused_the_steps_corrupt_the_damping_estimate():
    """The filter before 2026-12-17's fixes (and a check that the test above can fail): measured,
    the estimate collapsed to under 1 N s/m (and ran to 1340 at a 5 ms cycle)."""
    dv, _, f = _healthy_steps(6.0, hold=0.0, refinement=1)
    assert f.health.paused_samples == 0 and f.health.refined_samples == 0
    assert dv[3000:].min() < 0.5 * D_VIS or dv[3000:].max() > 2 * D_VIS


def test_the_optional_pause_holds_the_parameters_through_each_transient():
    dv, _, f = _healthy_steps(6.0, hold=0.02)
    # some 7 % of the samples of this profile, parameters frozen through each of them
    assert 0 < f.health.paused_samples < 0.15 * len(dv)


@pytest.mark.parametrize("every", [1, 5])
def test_kernel_equals_reference_through_fast_transients(every):
    sim = Simulator(from_mapping({"duration": 2.5, "seed": 3, "profile": STEPS}))
    frames = [sim.step().copy() for _ in range(2500)]
    tuning = dataclasses.replace(ddv_tuning(), update_every=every, transient_hold=0.02)  # the pause on
    filters = [ParameterEKF(DdvFilterModel(), tuning, 1e-3, implementation=impl) for impl in ("compiled", "numpy")]
    for k, v in enumerate(frames):
        z, u = FRAME.ddv(v)
        if k == 1200:  # a reset in the middle of a pause's hold is a fresh start
            for f in filters:
                f.reset("reset requested")
        used = [f.step(k * 1_000_000, z, u) for f in filters]
        assert used[0] == used[1], k
        same_filter(*filters)
    assert filters[0].health.paused_samples > 50
