"""The paper's modifications of the EKF (eq. 6-9) and the filter's handling of bad input."""

import numpy as np
import pytest

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.models import CylinderFilterModel, DdvFilterModel
from actuator_ekf.tuning import cylinder_tuning, ddv_tuning

Z_CYL = np.array([1.1e7, 0.9e7])
U_CYL = np.array([1e-4, 0.01, 0.002, 2.068e7, 5e5])


def started(model=CylinderFilterModel, tuning=cylinder_tuning, z=Z_CYL, u=U_CYL, dt=1e-3):
    f = ParameterEKF(model(), tuning(), dt)
    f.step(0, z, u)
    return f


def test_transition_is_implicit_euler_eq6_with_eq9_parameter_rows():
    f = started()
    f.ekf.P = f.ekf.P + 0.1  # some correlation
    f.ekf.P = 0.5 * (f.ekf.P + f.ekf.P.T) + np.eye(f.n)
    P0, xi0 = f.ekf.P.copy(), f.ekf.x.copy()
    dt, s, nd, n = 1e-3, f.scale, f.nd, f.n
    f.predict(dt, U_CYL)
    # reference: full (I - T_s F)^-1 of eq. 6, F with zero parameter rows, then eq. 9 rows
    F = np.zeros((n, n))
    F[:nd] = f.model.jacobian(xi0 * s, U_CYL) * s / s[:nd, None]
    phi = np.linalg.inv(np.eye(n) - dt * F)
    assert np.allclose(phi[nd:, nd:], np.eye(n - nd)) and np.allclose(phi[nd:, :nd], 0.0)
    a = 1.0 - dt / f.tuning.t_para
    phi[nd:, nd:] = a * np.eye(n - nd)
    Q = np.concatenate(((f.tuning.process_sd / s[:nd]) ** 2, (f.tuning.parameter_sd / s[nd:]) ** 2)) * dt
    ref = phi @ P0 @ phi.T + np.diag(Q)
    assert np.allclose(f.ekf.P, 0.5 * (ref + ref.T), rtol=1e-10, atol=1e-14)
    assert np.array_equal(f.ekf.P, f.ekf.P.T)  # symmetrized


def test_parameter_variance_settles_as_eq9_says_without_measurements():
    dt = 0.01
    f = started(dt=dt)
    for _ in range(int(8 * f.tuning.t_para / dt)):
        f.predict(dt, U_CYL)
    p = np.diag(f.ekf.P)[f.nd:]
    a = 1 - dt / f.tuning.t_para
    expected = (f.tuning.parameter_sd / f.scale[f.nd:]) ** 2 * dt / (1 - a * a)
    assert np.allclose(p, expected, rtol=0.01)
    # the plain random walk of eq. 7 alone would have grown linearly, 8x t_para worth
    assert np.all(p < 0.2 * (f.tuning.parameter_sd / f.scale[f.nd:]) ** 2 * 8 * f.tuning.t_para)
    assert np.allclose(f.support(), 0.0, atol=0.01)  # no data, no support


def test_non_finite_samples_are_rejected_and_counted():
    f = started()
    x0 = f.x.copy()
    assert not f.step(1_000_000, np.array([np.nan, 1e7]), U_CYL)
    assert not f.step(1_000_000, Z_CYL, np.array([np.inf, 0, 0, 2e7, 5e5]))
    assert f.health.rejected_nonfinite == 2 and np.array_equal(f.x, x0)
    assert f.step(1_000_000, Z_CYL, U_CYL)


def test_reordered_and_duplicate_stamps_are_dropped_gaps_predicted_across():
    f = started()
    assert f.step(1_000_000, Z_CYL, U_CYL)
    assert not f.step(1_000_000, Z_CYL, U_CYL)  # duplicate
    assert not f.step(500_000, Z_CYL, U_CYL)  # reordered
    assert f.health.dropped_stamps == 2
    assert f.step(11_000_000, Z_CYL, U_CYL)  # 10 ms gap: predicted across in 2 ms steps
    assert f.health.gaps == 1 and f.health.resets == 0
    assert f.step(200_000_000, Z_CYL, U_CYL)  # 189 ms gap: longer than max_gap, restart
    assert f.health.resets == 1 and "gap of 189.0 ms" in f.health.last_reset_reason


def test_divergence_is_detected_by_the_nis_window_test_and_reset_with_a_reason():
    f = started(DdvFilterModel, ddv_tuning, np.array([0.1] * 4 + [1.0] * 4), np.array([1.0] * 4 + [2e7]))
    z = np.array([0.1] * 4 + [1.0] * 4)
    for k in range(1, 6 * f.tuning.nis_window):
        zk = z + (np.array([0.0] * 4 + [3.0, -3.0, 2.0, -2.0]) if k % 2 else 0.0)  # jumping sensors
        f.step(k * 1_000_000, zk, np.array([1.0] * 4 + [2e7]))
        if f.health.resets:
            break
    assert f.health.resets >= 1
    assert "NIS over the last 500 updates" in f.health.last_reset_reason
    assert k >= f.tuning.nis_window + 1000 * f.tuning.nis_persist  # only once the failure persisted


@pytest.mark.parametrize("model", [DdvFilterModel, CylinderFilterModel])
def test_filter_jacobians_match_finite_differences(model):
    m = model()
    if model is DdvFilterModel:
        x = m.initial_state(np.array([0.1, 0.12, 0.09, 0.1, 2.0, 2.1, 1.9, 2.0]), None)
        x[5] = 0.01
        u = np.array([1.0, 1.2, 0.8, 1.0, 2e7])
    else:
        x = m.initial_state(Z_CYL, U_CYL)
        u = U_CYL
    J = m.jacobian(x, u)
    H = m.output_jacobian(x)
    for k in range(x.size):
        h = max(abs(x[k]) * 1e-6, m.scale[k] * 1e-6)
        d = np.zeros_like(x)
        d[k] = h
        num = (m.derivatives(x + d, u) - m.derivatives(x - d, u)) / (2 * h)
        assert np.allclose(J[:, k], num, rtol=1e-4, atol=1e-6 * np.abs(J).max()), k
        numh = (m.outputs(x + d) - m.outputs(x - d)) / (2 * h)
        assert np.allclose(H[:, k], numh, rtol=1e-5, atol=1e-9), k


@pytest.mark.parametrize("model,tuning", [(DdvFilterModel, ddv_tuning), (CylinderFilterModel, cylinder_tuning)])
def test_lean_update_equals_filterpys_update(model, tuning):
    """The default measurement update is filterpy's (Joseph form) without its bookkeeping."""
    from helpers import FRAME

    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator

    sim = Simulator(from_mapping({"duration": 0.3, "seed": 9, "profile": {"type": "sine", "amplitude": 0.003}}))
    lean = ParameterEKF(model(), tuning(), 1e-3)
    ref = ParameterEKF(model(), tuning(), 1e-3, update_method="filterpy", implementation="numpy")
    for k in range(300):
        m = sim.step()
        z, u = FRAME.ddv(m) if model is DdvFilterModel else FRAME.cylinder(m, 1, FRAME.spool_position(m))
        lean.step(k * 1_000_000, z, u)
        ref.step(k * 1_000_000, z, u)
    assert np.allclose(lean.ekf.x, ref.ekf.x, rtol=1e-8, atol=1e-10)
    assert np.allclose(lean.ekf.P, ref.ekf.P, rtol=1e-6, atol=1e-12 * np.abs(ref.ekf.P).max())
    assert lean.nis == pytest.approx(ref.nis, rel=1e-6)


def test_decimated_update_cycle_matches_the_full_rate_filter_closely():
    """update_every = N (the paper's DSP cycle): state every sample, covariance and update every
    N-th; the estimates stay close to the full-rate filter on the same data."""
    from helpers import FRAME

    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator

    sim = Simulator(from_mapping({"duration": 2.0, "seed": 3, "profile": {"type": "pilot", "amplitude": 0.01}}))
    full = ParameterEKF(DdvFilterModel(), ddv_tuning(), 1e-3)
    t2 = ddv_tuning()
    t2.update_every = 2
    half = ParameterEKF(DdvFilterModel(), t2, 1e-3)
    for k in range(2000):
        z, u = FRAME.ddv(sim.step())
        full.step(k * 1_000_000, z, u)
        half.step(k * 1_000_000, z, u)
    assert np.allclose(half.x[7:11], full.x[7:11], rtol=5e-3)  # coil resistances
    assert half.x[11] == pytest.approx(full.x[11], rel=0.05)  # friction
    assert half.health.accepted == full.health.accepted == 2000 and half.health.resets == 0
