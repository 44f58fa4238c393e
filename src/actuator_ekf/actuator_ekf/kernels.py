"""Compiled EKF cycle (numba): the numerics of :class:`actuator_ekf.estimator.ParameterEKF` for
one sample in one call.

The reference is the numpy code of ``ParameterEKF`` (``_predict_state``, ``predict``, ``update``
with ``implementation="numpy"``); this module repeats it step for step on the same arrays, and
``tests/actuator_ekf/test_kernels.py`` holds both equal (states and covariances to 1e-9
relative over 10 s of 1 kHz data for every fault class). The physics is actuator_sim's
(:mod:`actuator_sim.kernels`), selected by the filter kind:

- :data:`DDV` (paper eq. 4): 7 dynamic states, the estimated DDV parameters ``est`` of
  :data:`actuator_ekf.models.DDV_ESTIMATED`, outputs ``[i1..i4, yS1..yS4]``;
- :data:`CYLINDER` (eq. 5): ``[pA, pB]``, the first 7 cylinder parameters, outputs ``[pA, pB]``.

What stays in Python: stamps, gaps, resets, the NIS window test and counters (per sample a few
scalar operations), so that bad input is handled and reported in one readable place.

One call of :func:`sample` does, on scaled states ``xi = x / scale``:

- ``mode`` STATE: ``steps`` ROS2 steps of the dynamic states with the last W matrix (between
  the paper's update cycles, eq. 6's covariance waits for the cycle);
- ``mode`` CYCLE_END: the same, then one covariance step over the whole cycle ``total``
  (eq. 6-9) and the measurement update;
- ``mode`` FULL: ``steps`` full predictions (state and covariance), then the update.

It returns the NIS of the update (NaN when there was none).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from actuator_sim.kernels import cylinder as cyl_k
from actuator_sim.kernels import ddv as ddv_k
from actuator_sim.kernels.plant import GAMMA

DDV, CYLINDER = 0, 1  # filter kinds
STATE, CYCLE_END, FULL = 0, 1, 2  # modes of one sample
# layout of the W-matrix bookkeeping array ``wstate``
W_DT, W_STALE, W_VALID = 0, 1, 2


@njit(cache=True)
def all_finite(z: np.ndarray, u: np.ndarray) -> bool:
    """Every entry of both vectors finite (one call instead of four numpy reductions)."""
    for v in z:
        if not np.isfinite(v):
            return False
    for v in u:
        if not np.isfinite(v):
            return False
    return True


@njit(cache=True)
def covariance_healthy(P: np.ndarray, xi: np.ndarray) -> bool:
    """P's diagonal positive and P's diagonal and the state finite (ParameterEKF._check)."""
    s = 0.0
    for k in range(P.shape[0]):
        if not P[k, k] > 0.0:
            return False
        s += P[k, k]
    for v in xi:
        s += v
    return np.isfinite(s)


@njit(cache=True)
def _params(nominal: np.ndarray, est: np.ndarray, x: np.ndarray, nd: int) -> np.ndarray:
    """The model's parameter vector: nominal values with the estimated entries from the state."""
    p = nominal.copy()
    for k in range(est.size):
        p[est[k]] = x[nd + k]
    return p


@njit(cache=True)
def _derivatives(kind: int, x: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    if kind == DDV:
        ddv_k.derivatives_into(x, u, p, out)
    else:
        cyl_k.derivatives_into(x, u, p, out)


@njit(cache=True)
def _jacobian(kind: int, x: np.ndarray, u: np.ndarray, p: np.ndarray, est: np.ndarray, nd: int) -> np.ndarray:
    """d(dx_dyn/dt)/d[x_dyn, estimated parameters] (nd x n), physical units."""
    n = nd + est.size
    J = np.empty((nd, n))
    if kind == DDV:
        ddv_k.jacobian_state_into(x, u, p, J[:, :nd])
        col = np.empty(nd)
        for k in range(est.size):
            ddv_k.jacobian_params_column(x, u, p, est[k], col)
            J[:, nd + k] = col
    else:
        F, B, G = np.empty((2, 2)), np.empty((2, 5)), np.empty((2, cyl_k.N_PARAMS))
        cyl_k.jacobians_into(x, u, p, F, B, G, True)
        J[:, :2] = F
        for k in range(est.size):
            J[:, 2 + k] = G[:, est[k]]
    return J


@njit(cache=True)
def _outputs(kind: int, x: np.ndarray, p: np.ndarray, m: int) -> np.ndarray:
    out = np.empty(m)
    if kind == DDV:
        ddv_k.outputs_into(x, p, out)
    else:
        out[0], out[1] = x[0], x[1]
    return out


@njit(cache=True)
def _output_jacobian(kind: int, x: np.ndarray, p: np.ndarray, est: np.ndarray, nd: int, m: int) -> np.ndarray:
    n = nd + est.size
    H = np.zeros((m, n))
    if kind == DDV:
        H[:, :nd] = ddv_k.output_jacobian_state(x, p)
        col = np.empty(m)
        for k in range(est.size):
            ddv_k.output_jacobian_params_column(x, p, est[k], col)
            H[:, nd + k] = col
    else:
        H[0, 0], H[1, 1] = 1.0, 1.0
    return H


@njit(cache=True)
def inv_small(M: np.ndarray) -> np.ndarray:
    """Inverse; closed form for 2x2 (estimator.inv_small). Larger ones by LAPACK's gesv on the
    identity, as numpy.linalg.inv does (numba's own inv uses getrf/getri, whose rounding differs)."""
    if M.shape[0] == 2:
        a, b, c, d = M[0, 0], M[0, 1], M[1, 0], M[1, 1]
        det = a * d - b * c
        R = np.empty((2, 2))
        R[0, 0], R[0, 1], R[1, 0], R[1, 1] = d / det, -b / det, -c / det, a / det
        return R
    return np.ascontiguousarray(np.linalg.solve(M, np.eye(M.shape[0])))


@njit(cache=True)
def _clamp(xi: np.ndarray, scale: np.ndarray, low: np.ndarray, high: np.ndarray, nd: int) -> None:
    """``xi = clamp(xi * scale) / scale`` (models' clamp: parameters inside their ranges)."""
    for k in range(xi.size):
        v = xi[k] * scale[k]
        if k >= nd:
            v = min(max(v, low[k - nd]), high[k - nd])
        xi[k] = v / scale[k]


@njit(cache=True)
def predict_state(kind: int, xi: np.ndarray, scale: np.ndarray, nominal: np.ndarray, est: np.ndarray, nd: int,
                  u: np.ndarray, dt: float, substeps: int, fdd: np.ndarray, w_inv: np.ndarray,
                  wstate: np.ndarray) -> None:
    """ROS2 steps of the dynamic states (ParameterEKF._predict_state), W rebuilt when stale."""
    if wstate[W_VALID] == 0.0 or abs(dt - wstate[W_DT]) > 1e-12 or wstate[W_STALE] != 0.0:
        wstate[W_STALE] = 0.0
        w_inv[:, :] = inv_small(np.eye(nd) - (GAMMA * dt / substeps) * fdd)
        wstate[W_DT] = dt
        wstate[W_VALID] = 1.0
    work = xi * scale
    p = _params(nominal, est, work, nd)
    sd = scale[:nd]
    h = dt / substeps
    f = np.empty(nd)
    xd = xi[:nd].copy()
    for _ in range(substeps):
        for k in range(nd):
            work[k] = xd[k] * sd[k]
        _derivatives(kind, work, u, p, f)
        k1 = w_inv @ (f / sd)
        for k in range(nd):
            work[k] = (xd[k] + h * k1[k]) * sd[k]
        _derivatives(kind, work, u, p, f)
        k2 = w_inv @ (f / sd - 2.0 * k1)
        xd = xd + (1.5 * h) * k1 + (0.5 * h) * k2
    xi[:nd] = xd


@njit(cache=True)
def predict(kind: int, xi: np.ndarray, P: np.ndarray, scale: np.ndarray, nominal: np.ndarray, est: np.ndarray,
            nd: int, low: np.ndarray, high: np.ndarray, u: np.ndarray, dt: float, substeps: int, fdd: np.ndarray,
            w_inv: np.ndarray, wstate: np.ndarray, qd: np.ndarray, qp: np.ndarray, t_para: float,
            parameters_enabled: bool, state: bool) -> None:
    """Eq. 6-9 (ParameterEKF.predict): ``Phi = [[A, T_s A F_dp], [0, a I]]`` with
    ``A = (I - T_s F_dd)^-1``; ``P = Phi P Phi^T + Q``, symmetrized; parameters clamped."""
    n = xi.size
    x = xi * scale
    p = _params(nominal, est, x, nd)
    J = _jacobian(kind, x[:nd], u, p, est, nd)
    for r in range(nd):
        for c in range(n):
            J[r, c] = J[r, c] * scale[c] / scale[r]
    A = inv_small(np.eye(nd) - dt * J[:, :nd])
    phi = np.zeros((n, n))
    phi[:nd, :nd] = A
    phi[:nd, nd:] = dt * (A @ np.ascontiguousarray(J[:, nd:]))
    a = (1.0 - dt / t_para) if parameters_enabled else 1.0
    for k in range(nd, n):
        phi[k, k] = a
    fdd[:, :] = J[:, :nd]
    wstate[W_STALE] = 1.0
    if state:
        predict_state(kind, xi, scale, nominal, est, nd, u, dt, substeps, fdd, w_inv, wstate)
    Pn = (phi @ P) @ np.ascontiguousarray(phi.T)
    for k in range(nd):
        Pn[k, k] += qd[k] * dt
    if parameters_enabled:
        for k in range(nd, n):
            Pn[k, k] += qp[k - nd] * dt
    P[:, :] = 0.5 * (Pn + Pn.T)
    _clamp(xi, scale, low, high, nd)


@njit(cache=True)
def update(kind: int, xi: np.ndarray, P: np.ndarray, scale: np.ndarray, nominal: np.ndarray, est: np.ndarray,
           nd: int, low: np.ndarray, high: np.ndarray, z: np.ndarray, valid: np.ndarray, R: np.ndarray,
           parameters_enabled: bool) -> float:
    """The lean measurement update (ParameterEKF.update, Joseph-free form) on the valid outputs;
    with parameter updates paused only the dynamic states move. Returns the NIS, scaled to the
    full output count."""
    m = z.size
    mv = 0
    for k in range(m):
        if valid[k]:
            mv += 1
    if mv == 0:
        return math.nan
    rows = np.empty(mv, dtype=np.int64)
    j = 0
    for k in range(m):
        if valid[k]:
            rows[j] = k
            j += 1
    n = xi.size
    x = xi * scale
    p = _params(nominal, est, x, nd)
    Hf = _output_jacobian(kind, x[:nd], p, est, nd, m)
    hf = _outputs(kind, x[:nd], p, m)
    H = np.empty((mv, n))
    y = np.empty(mv)
    RR = np.empty((mv, mv))
    for a in range(mv):
        for c in range(n):
            H[a, c] = Hf[rows[a], c] * scale[c]
        y[a] = z[rows[a]] - hf[rows[a]]
        for b in range(mv):
            RR[a, b] = R[rows[a], rows[b]]
    if not parameters_enabled:
        x_frozen = xi[nd:].copy()
        P_frozen = P[nd:, nd:].copy()
    PHt = P @ np.ascontiguousarray(H.T)
    S = H @ PHt + RR
    SI = inv_small(S)
    K = PHt @ SI
    xi[:] = xi + K @ y
    Pn = P - K @ np.ascontiguousarray(PHt.T)
    P[:, :] = 0.5 * (Pn + Pn.T)
    if not parameters_enabled:
        xi[nd:] = x_frozen
        P[nd:, nd:] = P_frozen
    nis = (y @ (SI @ y)) * (m / max(1, mv))
    _clamp(xi, scale, low, high, nd)
    return nis


@njit(cache=True)
def sample(kind: int, mode: int, xi: np.ndarray, P: np.ndarray, scale: np.ndarray, nominal: np.ndarray,
           est: np.ndarray, nd: int, low: np.ndarray, high: np.ndarray, u: np.ndarray, z: np.ndarray,
           valid: np.ndarray, R: np.ndarray, dt: float, steps: int, total: float, substeps: int,
           fdd: np.ndarray, w_inv: np.ndarray, wstate: np.ndarray, qd: np.ndarray, qp: np.ndarray,
           t_para: float, parameters_enabled: bool) -> float:
    """One sample of ParameterEKF.step's numerics (see the module docstring); NIS or NaN."""
    h = dt / steps
    if mode == FULL:
        for _ in range(steps):
            predict(kind, xi, P, scale, nominal, est, nd, low, high, u, h, substeps, fdd, w_inv, wstate, qd, qp,
                    t_para, parameters_enabled, True)
    else:
        for _ in range(steps):
            predict_state(kind, xi, scale, nominal, est, nd, u, h, substeps, fdd, w_inv, wstate)
        if mode == STATE:
            return math.nan
        predict(kind, xi, P, scale, nominal, est, nd, low, high, u, total, substeps, fdd, w_inv, wstate, qd, qp,
                t_para, parameters_enabled, False)
    return update(kind, xi, P, scale, nominal, est, nd, low, high, z, valid, R, parameters_enabled)


def warm() -> None:
    """Compile (or load from numba's cache) the kernels with the types the filters use: run the
    three filters of a FilterBank over a few simulated samples."""
    from actuator_sim import kernels as physics
    from actuator_sim.channels import MEASUREMENT_CHANNELS
    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator

    from .filters import FilterBank
    from .tuning import paper_tunings

    physics.warm()
    sim = Simulator(from_mapping({"duration": 0.02, "profile": {"type": "sine", "amplitude": 0.002}}))
    bank = FilterBank(tunings=paper_tunings())
    for k in range(12):
        bank.process(k * 1_000_000, MEASUREMENT_CHANNELS, sim.step())
