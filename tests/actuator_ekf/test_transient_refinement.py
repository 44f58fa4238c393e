"""The DDV filter integrates a fast sample as finely as the simulator (Tuning.transient_refinement).

A 5 mm step demand jumps the coil voltages by up to 28 V: with one Jacobian from the sample's
start (the friction knee's damping of a spool at rest) the filter predicted the spool several
times too slow (per-update NIS up to 51 520 in 20 s, benchmarks/transient_consistency.py) and
re-converged for tens of ms after each edge.
Refined as the simulator refines it (8 x the steps, a fresh Jacobian each: an input jump before
the sample, the spool fast or at a stop, or across the friction knee), the innovations stay
consistent. Only fast samples are refined: none on a pilot profile.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.frames import FrameMap
from actuator_ekf.models import DdvFilterModel
from actuator_ekf.tuning import ddv_tuning
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

STEPS = {"type": "step", "amplitude": 0.005, "period": 2.0}
PILOT = {"type": "pilot", "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5}


def _samples(profile: dict, seconds: float) -> list[tuple[np.ndarray, np.ndarray]]:
    sim = Simulator(from_mapping({"duration": seconds, "seed": 3, "profile": profile}))
    fm = FrameMap(MEASUREMENT_CHANNELS)
    return [fm.ddv(sim.step().copy()) for _ in range(int(seconds * 1000))]


def _run(samples, refinement: int, implementation: str = "compiled") -> tuple[np.ndarray, np.ndarray, ParameterEKF]:
    """NIS and scaled state after every sample (after the first second) of a DDV filter."""
    f = ParameterEKF(DdvFilterModel(), dataclasses.replace(ddv_tuning(), transient_refinement=refinement), 1e-3,
                     implementation=implementation)
    nis, states = [], []
    for k, (z, u) in enumerate(samples):
        f.step(k * 1_000_000, z, u)
        if k >= 1000:
            nis.append(f.nis)
            states.append(f.ekf.x.copy())
    return np.array(nis), np.array(states), f


@pytest.fixture(scope="module")
def steps():
    return _samples(STEPS, 10.0)


def test_refined_fast_samples_keep_the_innovations_consistent_through_steps(steps):
    nis, _, f = _run(steps, ddv_tuning().transient_refinement)
    # measured (20 s): p99 14, max 110; chi-square of 8 outputs: p99 20
    assert np.percentile(nis, 99) < 30 and nis.max() < 400, (np.percentile(nis, 99), nis.max())
    assert f.health.resets == 0
    # the steps' edges and ringing only: some 5 % of the samples
    assert 0 < f.health.refined_samples < 0.15 * len(steps)


def test_without_the_refinement_the_edges_throw_the_filter_off(steps):
    """The reason for the refinement, and a check that the test above can fail."""
    nis, _, f = _run(steps, 1)
    assert f.health.refined_samples == 0
    assert nis.max() > 3000, nis.max()  # measured: 11 737


def test_a_pilot_profile_refines_nothing():
    nis, _, f = _run(_samples(PILOT, 4.0), ddv_tuning().transient_refinement)
    assert f.health.refined_samples == 0
    assert np.percentile(nis, 99) < 30


def test_refined_samples_are_the_same_in_the_kernel_and_the_reference(steps):
    window = steps[:2600]  # the first edge at 2 s, its ringing and the settling after it
    _, xc, fc = _run(window, ddv_tuning().transient_refinement)
    _, xn, fn = _run(window, ddv_tuning().transient_refinement, implementation="numpy")
    assert fc.health.refined_samples == fn.health.refined_samples > 0
    assert np.max(np.abs(xc - xn) / np.maximum(np.abs(xn), 1.0)) < 1e-9
