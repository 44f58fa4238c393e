"""Structural properties of the parity designs (noise-free linear data, exact to round-off)."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_parity.design import DesignOptions, design
from actuator_parity.linear_model import N_RAW, RAW_ONE, equivalent_coil_model, equivalent_damping, full_model
from actuator_parity.parity import parity_basis, stack, structured_residual
from actuator_parity.thresholds_io import default_thresholds_path, load
from actuator_sim.parameters import COILS, DDV, SensorSpec

P = DDV.default()
DP = DesignOptions().supply_pressure_difference
SD = SensorSpec()


def linear_raw_samples(model, n: int, seed: int, per_coil_voltage: bool = False) -> np.ndarray:
    """Raw DDV samples (U, i, yS, 1) of the noise-free discrete *four-coil* linear model."""
    rng = np.random.default_rng(seed)
    full = full_model(P, DP, 1e-3, speed=0.0)
    x = rng.normal(size=full.n) * 1e-4
    raw = np.zeros((n, N_RAW))
    sd = np.array([SD.current_noise] * COILS + [SD.spool_sensor_noise] * COILS)
    for k in range(n):
        u = rng.normal(size=COILS) * 3.0 if per_coil_voltage else np.full(COILS, rng.normal() * 3.0)
        raw[k, :COILS] = u
        raw[k, COILS:3 * COILS] = (full.C @ x) * sd  # back to physical units
        raw[k, RAW_ONE] = 1.0
        x = full.A @ x + full.B @ np.append(u, 1.0)
    return raw


def windows(raw: np.ndarray, L: int) -> np.ndarray:
    return np.lib.stride_tricks.sliding_window_view(raw, L, axis=0).transpose(0, 2, 1).reshape(len(raw) - L + 1, -1)


def test_parity_basis_annihilates_the_observability_matrix():
    for model in (equivalent_coil_model(P, DP, 1e-3), full_model(P, DP, 1e-3, damping=500.0)):
        W, O, _ = parity_basis(model, 4)
        assert W.shape[0] == O.shape[0] - model.n  # observable: p(s+1) - n relations
        assert np.abs(W @ O).max() < 1e-9 * np.abs(O).max()
        assert np.allclose(W @ W.T, np.eye(W.shape[0]), atol=1e-10)


def test_equivalent_coil_is_exact_for_lane_means_and_primary_residuals_vanish():
    """Eq. (10) as lane means: on noise-free data of the four-coil model the residuals are zero."""
    model = equivalent_coil_model(P, DP, 1e-3)
    raw = linear_raw_samples(model, 400, seed=1)
    Z = windows(raw, 5)
    for kw in ({"exclude_inputs": ("U_eq",)}, {"exclude_outputs": ("yS",)}, {"exclude_outputs": ("i",)}, {}):
        g = structured_residual(model, 4, **kw)
        r = Z @ g
        signal = np.abs(Z * np.abs(g)).max()
        assert np.abs(r).max() < 1e-6 * signal, kw


@pytest.mark.parametrize("kw,channels", [
    ({"exclude_inputs": ("U_eq",)}, slice(0, COILS)),                 # U independent
    ({"exclude_outputs": ("yS",)}, slice(2 * COILS, 3 * COILS)),      # y_x independent
    ({"exclude_outputs": ("i",)}, slice(COILS, 2 * COILS)),           # y_i independent
])
def test_structured_residual_ignores_the_signal_it_is_decoupled_from(kw, channels):
    model = equivalent_coil_model(P, DP, 1e-3)
    raw = linear_raw_samples(model, 300, seed=2)
    g = structured_residual(model, 4, **kw)
    bad = raw.copy()
    bad[150:, channels] += np.random.default_rng(3).normal(size=(150, COILS)) * 5.0  # any corruption
    assert np.allclose(windows(bad, 5) @ g, windows(raw, 5) @ g, atol=1e-9)
    # and it does see the other signals
    other = raw.copy()
    other[150:, COILS:3 * COILS] += 0.5 if channels.start == 0 else 0.0
    other[150:, 0:COILS] += 0.0 if channels.start == 0 else 2.0
    assert np.abs(windows(other, 5) @ g - windows(raw, 5) @ g).max() > 1.0


def test_structured_residual_refuses_an_impossible_decoupling():
    model = equivalent_coil_model(P, DP, 1e-3)
    with pytest.raises(ValueError, match="no parity relation"):
        structured_residual(model, 1, exclude_outputs=("i",))


def _linear_run(m, seed: int, n: int = 600) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = np.zeros(m.n)
    raw = np.zeros((n, N_RAW))
    sd = np.array([SD.current_noise] * COILS + [SD.spool_sensor_noise] * COILS)
    for k in range(n):
        u = np.full(COILS, 2.0 * np.sin(2 * np.pi * 5 * k * 1e-3)) + rng.normal(size=COILS) * 0.2
        raw[k, :COILS] = u
        raw[k, COILS:3 * COILS] = m.C @ x * sd
        raw[k, RAW_ONE] = 1.0
        x = m.A @ x + m.B @ np.append(u, 1.0)
    return raw


def test_set_of_models_residuals_stay_below_threshold_over_the_model_set():
    """Residual j on noise-free data of every model of its set (each other coil's R in
    {0.5, 0.7, 1.3, 1.5} R, damping along the speed range), plus the unit noise variance, stays
    below its variance threshold; its own coil's R change raises it above."""
    d = design()
    o = DesignOptions()
    th, _ = load(default_thresholds_path())
    rows = d.linear[d.linear_slices["set_of_models"]]
    for j in range(COILS):
        limit = th[f"set_of_models.lane{j + 1}"].variance_limit
        worst = 0.0
        for c in range(COILS):
            if c == j:
                continue
            for factor in (f for f in o.resistance_factors if f != 1.0):
                for speed in (o.set_speeds[0], o.set_speeds[3], o.set_speeds[-1]):
                    q = P.copy()
                    q[c] *= factor
                    raw = _linear_run(full_model(q, DP, 1e-3, damping=equivalent_damping(P, speed)), seed=c)
                    r = windows(raw, d.window)[100:] @ rows[j]
                    worst = max(worst, float(np.mean(r ** 2)))
        assert worst + 1.0 < limit, (j, worst, limit)
        q = P.copy()
        q[j] *= 0.5
        own = windows(_linear_run(full_model(q, DP, 1e-3, damping=equivalent_damping(P, o.set_speeds[3])), 9),
                      d.window)[100:] @ rows[j]
        assert float(np.mean(own ** 2)) > 3 * worst


def test_design_is_validated_and_timed():
    bad = P.copy()
    bad[DDV.idx("viscous_damping")] = -1.0
    with pytest.raises(ValueError, match="viscous_damping"):
        design(bad)
    d = design()
    assert d.design_seconds > 0 and d.window == 5 and d.size == 15
    O, T = stack(equivalent_coil_model(P, DP, 1e-3), 4)
    assert O.shape == (10, 4) and T.shape == (10, 10)
