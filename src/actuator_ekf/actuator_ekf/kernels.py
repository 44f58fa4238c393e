"""Compiled EKF (numba): :meth:`actuator_ekf.estimator.ParameterEKF.step` for one sample in one
call, and :meth:`actuator_ekf.filters.FilterBank.process` for one frame (all filters) in one call.

The reference is the numpy code of ``ParameterEKF`` (``step``, ``_predict_state``, ``predict``,
``update``, ``_check`` with ``implementation="numpy"``) and of ``FrameMap`` / ``Excitation``;
this module repeats it step for step, and ``tests/actuator_ekf/test_ekf_kernels.py`` and
``test_ekf_step_kernel.py`` hold both equal (states and covariances to 1e-9 relative over 10 s
of 1 kHz data for every fault class, gaps, reordered stamps, resets, gating changes; measured:
bit for bit). The physics is actuator_sim's (:mod:`actuator_sim.kernels`), selected by the
filter kind:

- :data:`DDV` (paper eq. 4): 7 dynamic states, the estimated DDV parameters ``est`` of
  :data:`actuator_ekf.models.DDV_ESTIMATED`, outputs ``[i1..i4, yS1..yS4]``;
- :data:`CYLINDER` (eq. 5): ``[pA, pB]``, the first 7 cylinder parameters, outputs ``[pA, pB]``.

A filter's kernel state is two flat arrays (:func:`filter_arrays`): ``kf`` (float64: settings,
the NIS window, the W-matrix bookkeeping, constants, a workspace for every temporary) and ``ki``
(int64: sizes, stamps, counters, flags, offsets into ``kf``); its estimate stays in the
``ekf.x`` / ``ekf.P`` arrays of the filter. No temporary is allocated per sample except inside
LAPACK's ``gesv`` (the inverses).

:func:`step` does what ``ParameterEKF.step`` does on the common path: the finite check, the
stamp checks, the step from the stamps (gaps predicted across), the paper's update cycle, the
numerics of :func:`sample`, the NIS window test and the covariance check, the counters. What
needs Python returns a code instead, with nothing changed that Python would not change either:
:data:`START` (not initialized: the model's initial state), :data:`GAP` (a gap over ``max_gap``:
restart), :data:`DIVERGED` and :data:`UNHEALTHY` (the sample is taken, then the filter is reset
with a stated reason).

One call of :func:`sample` does, on scaled states ``xi = x / scale``:

- ``mode`` STATE: ``steps`` ROS2 steps of the dynamic states with the last W matrix (between
  the paper's update cycles, eq. 6's covariance waits for the cycle);
- ``mode`` CYCLE_END: the same, then one covariance step over the whole cycle ``total``
  (eq. 6-9) and the measurement update;
- ``mode`` FULL: ``steps`` full predictions (state and covariance), then the update.

It returns the NIS of the update (NaN when there was none).

Rounding: every matrix product goes to the same BLAS routine (gemm / gemv / dot, same shapes and
operands) and every inverse to LAPACK's ``gesv`` on the identity, as numpy does; elementwise
steps are written as loops with the reference's operation order (numba does not contract them to
FMAs), which is why kernel and reference agree to the last bit.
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
# return codes of step (and, per filter, of bank_process)
OK, NONFINITE, DROPPED, START, GAP, DIVERGED, UNHEALTHY = range(7)
ACCEPTED_CODES = (OK, START, GAP, DIVERGED, UNHEALTHY)  # step returns True

# ---- layout of a filter's ``kf`` (float64) ---------------------------------------------------
(F_DT_NOMINAL, F_MAX_GAP, F_MAX_STEP, F_T_PARA, F_NIS_LIMIT, F_NIS_PERSIST, F_PENDING, F_NIS, F_NIS_SUM,
 F_NIS_MEAN, W_DT, W_STALE, W_VALID, F_FAST_JUMP, F_FAST_SPEED, F_FAST_HOLD, F_KNEE, F_STROKE,
 F_GAP_HOLD) = range(19)
F_HEADER = 19
# ---- layout of a filter's ``ki`` (int64) -----------------------------------------------------
(I_KIND, I_ND, I_N, I_M, I_NU, I_NNOM, I_SUBSTEPS, I_EVERY, I_WINDOW,
 I_T_NS, I_HAS_T, I_COUNT, I_INIT, I_OVER_SINCE, I_HAS_OVER, I_HEAD, I_LEN, I_PARAMS,
 I_ACCEPTED, I_REJECTED, I_DROPPED, I_GAPS, I_MIDPOINT,
 I_FAST_INPUTS, I_FAST_STATE, I_FAST_UNTIL, I_HAS_FAST, I_FAST_NOW, I_FAST_SAMPLES,
 I_REFINE, I_FAST_POSITION, I_JUMPED, I_REFINED_SAMPLES,
 O_SCALE, O_NOMINAL, O_LOW, O_HIGH, O_QD, O_QP, O_R, O_RING, O_UPREV, O_FDD, O_W, O_WS, O_EST, O_VALID,
 O_ROWS) = range(48)
I_HEADER = 48
OFF = (0, -1, 0.0, 0.0, 0.0)  # filter_arrays' transient: no input, no state checked, no hold
# filter_arrays' refinement: (factor, position state, knee speed change m/s, stroke m); factor 1: off
NO_REFINEMENT = (1, -1, 0.0, 0.0)


def _workspace_size(n: int, nd: int, m: int, nnom: int) -> int:
    """Floats of the workspace of :func:`_work` (the same slots in the same order)."""
    npar = n - nd
    prediction = n + nnom + 3 * nd * nd + 2 * nd * npar + max(nd, m) + 3 * n * n
    state = n + 5 * nd + nd * nd
    update = 2 * m * n + 3 * m + 3 * m * m + 2 * n * m + n + n * n + npar + npar * npar  # (_update_work)
    return prediction + state + update + 2 * 2 + 2 * 5 + 2 * cyl_k.N_PARAMS  # + cylinder


def filter_arrays(kind: int, scale: np.ndarray, nominal: np.ndarray, est: np.ndarray, low: np.ndarray,
                  high: np.ndarray, qd: np.ndarray, qp: np.ndarray, R: np.ndarray, nu: int, substeps: int,
                  update_every: int, nis_window: int, dt_nominal: float, max_gap: float, max_step: float,
                  t_para: float, nis_limit: float, nis_persist: float,
                  midpoint_inputs: bool = False, transient: tuple[int, int, float, float, float] = OFF,
                  refinement: tuple[int, int, float, float] = NO_REFINEMENT,
                  gap_hold: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The kernel state ``(kf, ki)`` of one filter: not initialized, no stamp, outputs valid,
    parameter updates on. ``midpoint_inputs``: Tuning.midpoint_inputs. ``transient``: (the
    leading inputs whose jump is checked, the dynamic state whose speed is, the jump limit, the
    speed limit, the hold in s; a hold of 0: off): :func:`_transient`. ``refinement``: (the
    factor of finer state steps through a fast sample, the position state, the speed change that
    crosses the friction knee, the end-stop position): :func:`_predict_state`. ``gap_hold``:
    Tuning.gap_hold (:func:`step`)."""
    n, nd, m, nnom = scale.size, qd.size, R.shape[0], nominal.size
    sizes = [(O_SCALE, n), (O_NOMINAL, nnom), (O_LOW, n - nd), (O_HIGH, n - nd), (O_QD, nd), (O_QP, n - nd),
             (O_R, m * m), (O_RING, nis_window), (O_UPREV, nu), (O_FDD, nd * nd), (O_W, nd * nd),
             (O_WS, _workspace_size(n, nd, m, nnom))]
    ki = np.zeros(I_HEADER + (n - nd) + 2 * m, dtype=np.int64)  # + est, valid outputs, their rows
    o = F_HEADER
    for slot, size in sizes:
        ki[slot] = o
        o += size
    kf = np.zeros(o)
    kf[F_DT_NOMINAL], kf[F_MAX_GAP], kf[F_MAX_STEP], kf[F_T_PARA] = dt_nominal, max_gap, max_step, t_para
    kf[F_NIS_LIMIT], kf[F_NIS_PERSIST], kf[F_NIS] = nis_limit, nis_persist, math.nan
    for slot, v in ((O_SCALE, scale), (O_NOMINAL, nominal), (O_LOW, low), (O_HIGH, high), (O_QD, qd),
                    (O_QP, qp), (O_R, np.ravel(R))):
        kf[ki[slot]:ki[slot] + v.size] = v
    ki[I_KIND], ki[I_ND], ki[I_N], ki[I_M], ki[I_NU], ki[I_NNOM] = kind, nd, n, m, nu, nnom
    ki[I_SUBSTEPS], ki[I_EVERY], ki[I_WINDOW], ki[I_PARAMS] = substeps, update_every, nis_window, 1
    ki[I_MIDPOINT] = int(midpoint_inputs)
    ki[I_FAST_INPUTS], ki[I_FAST_STATE] = transient[0], transient[1]
    kf[F_FAST_JUMP], kf[F_FAST_SPEED], kf[F_FAST_HOLD] = transient[2], transient[3], transient[4]
    kf[F_GAP_HOLD] = gap_hold
    ki[I_REFINE], ki[I_FAST_POSITION] = refinement[0], refinement[1]
    kf[F_KNEE], kf[F_STROKE] = refinement[2], refinement[3]
    ki[O_EST], ki[O_VALID], ki[O_ROWS] = I_HEADER, I_HEADER + n - nd, I_HEADER + n - nd + m
    ki[I_HEADER:I_HEADER + n - nd] = est
    ki[ki[O_VALID]:ki[O_VALID] + m] = 1
    return kf, ki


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
def _inverse_into(M: np.ndarray, out: np.ndarray, eye: np.ndarray) -> None:
    """``out = M^-1``; closed form for 2x2 (estimator.inv_small). Larger ones by LAPACK's gesv on
    the identity, as numpy.linalg.inv does (numba's own inv uses getrf/getri, whose rounding
    differs; in a diverging filter that difference grew to O(1) within a second)."""
    if M.shape[0] == 2:
        a, b, c, d = M[0, 0], M[0, 1], M[1, 0], M[1, 1]
        det = a * d - b * c
        out[0, 0], out[0, 1], out[1, 0], out[1, 1] = d / det, -b / det, -c / det, a / det
    else:
        out[:, :] = np.linalg.solve(M, eye)



@njit(cache=True)
def _mat(ws: np.ndarray, o: int, r: int, c: int):
    """An r x c matrix at offset o of the workspace, and the offset after it."""
    return ws[o:o + r * c].reshape((r, c)), o + r * c


@njit(cache=True)
def _work(kf: np.ndarray, ki: np.ndarray):
    """Views of the workspace (sizes in _workspace_size): every temporary of one sample. The update's
    matrices depend on the number of valid outputs: their offsets are returned instead."""
    n, nd, m, nnom = ki[I_N], ki[I_ND], ki[I_M], ki[I_NNOM]
    npar = n - nd
    ws = kf[ki[O_WS]:]
    x, o = ws[0:n], n
    p, o = ws[o:o + nnom], o + nnom
    Jd, o = _mat(ws, o, nd, nd)
    Jp, o = _mat(ws, o, nd, npar)
    M, o = _mat(ws, o, nd, nd)
    Ai, o = _mat(ws, o, nd, nd)
    AJp, o = _mat(ws, o, nd, npar)
    col, o = ws[o:o + max(nd, m)], o + max(nd, m)
    phi, o = _mat(ws, o, n, n)
    T, o = _mat(ws, o, n, n)
    Pn, o = _mat(ws, o, n, n)
    work, o = ws[o:o + n], o + n
    f, o = ws[o:o + nd], o + nd
    g, o = ws[o:o + nd], o + nd
    k1, o = ws[o:o + nd], o + nd
    k2, o = ws[o:o + nd], o + nd
    xd, o = ws[o:o + nd], o + nd
    Mw, o = _mat(ws, o, nd, nd)
    fdd = kf[ki[O_FDD]:ki[O_FDD] + nd * nd].reshape((nd, nd))
    w_inv = kf[ki[O_W]:ki[O_W] + nd * nd].reshape((nd, nd))
    R = kf[ki[O_R]:ki[O_R] + m * m].reshape((m, m))
    return (x, p, Jd, Jp, M, Ai, AJp, col, phi, T, Pn, work, f, g, k1, k2, xd, Mw, fdd, w_inv, R, ws, o,
            _update_work(ws, o, n, nd, m, m))


@njit(cache=True)
def _update_work(ws: np.ndarray, o: int, n: int, nd: int, m: int, mv: int):
    """The update's temporaries for ``mv`` valid outputs (slots sized for all ``m``)."""
    npar = n - nd
    Hf, o = _mat(ws, o, m, n)
    hf, o = ws[o:o + m], o + m
    H, o = _mat(ws, o, mv, n)
    o += (m - mv) * n
    y, o = ws[o:o + mv], o + m
    RR, o = _mat(ws, o, mv, mv)
    o += m * m - mv * mv
    S, o = _mat(ws, o, mv, mv)
    o += m * m - mv * mv
    SI, o = _mat(ws, o, mv, mv)
    o += m * m - mv * mv
    PHt, o = _mat(ws, o, n, mv)
    o += n * (m - mv)
    K, o = _mat(ws, o, n, mv)
    o += n * (m - mv)
    Ky, o = ws[o:o + n], o + n
    SIy, o = ws[o:o + mv], o + m
    KP, o = _mat(ws, o, n, n)
    x_frozen, o = ws[o:o + npar], o + npar
    P_frozen, o = _mat(ws, o, npar, npar)
    return Hf, hf, H, y, RR, S, SI, PHt, K, Ky, SIy, KP, x_frozen, P_frozen, o


@njit(cache=True)
def _params_into(p: np.ndarray, nominal: np.ndarray, est: np.ndarray, x: np.ndarray, nd: int) -> None:
    """The model's parameter vector: nominal values with the estimated entries from the state."""
    p[:] = nominal
    for k in range(est.size):
        p[est[k]] = x[nd + k]


@njit(cache=True)
def _derivatives(kind: int, x: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    if kind == DDV:
        ddv_k.derivatives_into(x, u, p, out)
    else:
        cyl_k.derivatives_into(x, u, p, out)


@njit(cache=True)
def _jacobian_into(kind: int, x: np.ndarray, u: np.ndarray, p: np.ndarray, est: np.ndarray, Jd: np.ndarray,
                   Jp: np.ndarray, col: np.ndarray, cyl: np.ndarray) -> None:
    """d(dx_dyn/dt)/d[x_dyn] into Jd, d/d[estimated parameters] into Jp; physical units."""
    nd = Jd.shape[0]
    if kind == DDV:
        ddv_k.jacobian_state_into(x, u, p, Jd)
        for k in range(est.size):
            ddv_k.jacobian_params_column(x, u, p, est[k], col)
            for r in range(nd):
                Jp[r, k] = col[r]
    else:
        F, o = _mat(cyl, 0, 2, 2)
        B, o = _mat(cyl, o, 2, 5)
        G, o = _mat(cyl, o, 2, cyl_k.N_PARAMS)
        cyl_k.jacobians_into(x, u, p, F, B, G, True)
        Jd[:, :] = F
        for k in range(est.size):
            for r in range(2):
                Jp[r, k] = G[r, est[k]]


@njit(cache=True)
def _clamp(xi: np.ndarray, scale: np.ndarray, low: np.ndarray, high: np.ndarray, nd: int) -> None:
    """``xi = clamp(xi * scale) / scale`` (models' clamp: parameters inside their ranges)."""
    for k in range(xi.size):
        v = xi[k] * scale[k]
        if k >= nd:
            v = min(max(v, low[k - nd]), high[k - nd])
        xi[k] = v / scale[k]


@njit(cache=True)
def _ros2_step(kind: int, xd: np.ndarray, h: float, w_inv: np.ndarray, scale: np.ndarray, work: np.ndarray,
               u: np.ndarray, p: np.ndarray, f: np.ndarray, g: np.ndarray, k1: np.ndarray, k2: np.ndarray) -> None:
    """One ROS2 step of the scaled dynamic states ``xd`` (actuator_sim.integrator.ros2_step)."""
    nd = xd.size
    c1, c2 = 1.5 * h, 0.5 * h
    for k in range(nd):
        work[k] = xd[k] * scale[k]
    _derivatives(kind, work, u, p, f)
    for k in range(nd):
        g[k] = f[k] / scale[k]
    np.dot(w_inv, g, k1)
    for k in range(nd):
        work[k] = (xd[k] + h * k1[k]) * scale[k]
    _derivatives(kind, work, u, p, f)
    for k in range(nd):
        g[k] = f[k] / scale[k] - 2.0 * k1[k]
    np.dot(w_inv, g, k2)
    for k in range(nd):
        xd[k] = xd[k] + c1 * k1[k] + c2 * k2[k]


@njit(cache=True)
def _fast_at(kf: np.ndarray, ki: np.ndarray, scale: np.ndarray, x: np.ndarray) -> bool:
    """The checked state fast or at an end stop (Simulator.advance's test at a sample's start)."""
    s, q = ki[I_FAST_STATE], ki[I_FAST_POSITION]
    return abs(x[s] * scale[s]) > kf[F_FAST_SPEED] or abs(x[q] * scale[q]) > kf[F_STROKE]


@njit(cache=True)
def _predict_state(kf: np.ndarray, ki: np.ndarray, wk, xi: np.ndarray, u: np.ndarray, dt: float) -> None:
    """ROS2 steps of the dynamic states (ParameterEKF._predict_state), W rebuilt when stale; a
    fast sample (an input jump before it, the spool fast or at a stop at its start or its end, or
    across the friction knee) again with ``ki[I_REFINE]`` times the steps, a fresh Jacobian each."""
    nd, n, substeps, kind = ki[I_ND], ki[I_N], ki[I_SUBSTEPS], ki[I_KIND]
    scale = kf[ki[O_SCALE]:ki[O_SCALE] + n]
    nominal = kf[ki[O_NOMINAL]:ki[O_NOMINAL] + ki[I_NNOM]]
    est = ki[ki[O_EST]:ki[O_EST] + n - nd]
    p, work, f, g, k1, k2, xd = wk[1], wk[11], wk[12], wk[13], wk[14], wk[15], wk[16]
    Mw, fdd, w_inv = wk[17], wk[18], wk[19]
    if kf[W_VALID] == 0.0 or abs(dt - kf[W_DT]) > 1e-12 or kf[W_STALE] != 0.0:
        kf[W_STALE] = 0.0
        c = GAMMA * dt / substeps
        for r in range(nd):
            for q in range(nd):
                Mw[r, q] = (1.0 if r == q else 0.0) - c * fdd[r, q]
        _inverse_into(Mw, w_inv, np.eye(nd))
        kf[W_DT] = dt
        kf[W_VALID] = 1.0
    for k in range(n):
        work[k] = xi[k] * scale[k]
    _params_into(p, nominal, est, work, nd)
    refine = ki[I_REFINE]
    fast = refine > 1 and (ki[I_JUMPED] != 0 or _fast_at(kf, ki, scale, xi))
    for k in range(nd):
        xd[k] = xi[k]
    if not fast:
        for _ in range(substeps):
            _ros2_step(kind, xd, dt / substeps, w_inv, scale, work, u, p, f, g, k1, k2)
        s = ki[I_FAST_STATE]
        if refine <= 1 or not (_fast_at(kf, ki, scale, xd) or abs(xd[s] - xi[s]) * scale[s] > kf[F_KNEE]):
            for k in range(nd):
                xi[k] = xd[k]
            return
        for k in range(nd):  # again from the sample's start, refined
            xd[k] = xi[k]
    # refined: the Jacobian, M and Ai of the covariance step are free here (consumed before)
    Jd, Jp, M, Ai, col, ws = wk[2], wk[3], wk[4], wk[5], wk[7], wk[21]
    steps = substeps * refine
    h = dt / steps
    eye = np.eye(nd)
    for _ in range(steps):
        for k in range(nd):
            work[k] = xd[k] * scale[k]
        _jacobian_into(kind, work, u, p, est, Jd, Jp, col, ws[wk[23][14]:])
        for r in range(nd):
            for q in range(nd):
                M[r, q] = (1.0 if r == q else 0.0) - GAMMA * h * (Jd[r, q] * scale[q] / scale[r])
        _inverse_into(M, Ai, eye)
        _ros2_step(kind, xd, h, Ai, scale, work, u, p, f, g, k1, k2)
    ki[I_REFINED_SAMPLES] += 1
    for k in range(nd):
        xi[k] = xd[k]


@njit(cache=True)
def _predict(kf: np.ndarray, ki: np.ndarray, wk, xi: np.ndarray, P: np.ndarray, u: np.ndarray, dt: float,
             state: bool) -> None:
    """Eq. 6-9 (ParameterEKF.predict): ``Phi = [[A, T_s A F_dp], [0, a I]]`` with
    ``A = (I - T_s F_dd)^-1``; ``P = Phi P Phi^T + Q``, symmetrized; parameters clamped."""
    nd, n = ki[I_ND], ki[I_N]
    npar = n - nd
    scale = kf[ki[O_SCALE]:ki[O_SCALE] + n]
    nominal = kf[ki[O_NOMINAL]:ki[O_NOMINAL] + ki[I_NNOM]]
    est = ki[ki[O_EST]:ki[O_EST] + npar]
    qd = kf[ki[O_QD]:ki[O_QD] + nd]
    qp = kf[ki[O_QP]:ki[O_QP] + npar]
    enabled = ki[I_PARAMS] != 0 and ki[I_FAST_NOW] == 0
    x, p, Jd, Jp, M, Ai, AJp, col = wk[0], wk[1], wk[2], wk[3], wk[4], wk[5], wk[6], wk[7]
    phi, T, Pn = wk[8], wk[9], wk[10]
    fdd, ws = wk[18], wk[21]
    for k in range(n):
        x[k] = xi[k] * scale[k]
    _params_into(p, nominal, est, x, nd)
    _jacobian_into(ki[I_KIND], x, u, p, est, Jd, Jp, col, ws[wk[23][14]:])
    for r in range(nd):  # scaled: diag(1/s) J diag(s)
        for c in range(nd):
            Jd[r, c] = Jd[r, c] * scale[c] / scale[r]
        for c in range(npar):
            Jp[r, c] = Jp[r, c] * scale[nd + c] / scale[r]
    for r in range(nd):
        for c in range(nd):
            M[r, c] = (1.0 if r == c else 0.0) - dt * Jd[r, c]
    _inverse_into(M, Ai, np.eye(nd))
    np.dot(Ai, Jp, AJp)
    a = (1.0 - dt / kf[F_T_PARA]) if enabled else 1.0
    G = phi[:nd]  # the dynamic rows of Phi, [A, T_s A F_dp]; its parameter rows are a I
    for r in range(nd):
        for c in range(n):
            G[r, c] = Ai[r, c] if c < nd else dt * AJp[r, c - nd]
    fdd[:, :] = Jd
    kf[W_STALE] = 1.0  # a fresh Jacobian: rebuild W for the state steps
    if state:
        _predict_state(kf, ki, wk, xi, u, dt)
    # Phi P Phi^T by blocks (ParameterEKF.predict): GP = G P, then [[GP G^T, a GP_p], [a GP_p^T, a^2 P_pp]]
    GP = T[:nd]
    np.dot(G, P, GP)
    np.dot(GP, G.T, M)  # M is free once inverted; BLAS writes contiguous arrays only
    for r in range(nd):
        for c in range(nd):
            Pn[r, c] = M[r, c]
        for c in range(nd, n):
            Pn[r, c] = a * GP[r, c]
            Pn[c, r] = Pn[r, c]
    for r in range(nd, n):
        for c in range(nd, n):
            Pn[r, c] = a * (a * P[r, c])
    for k in range(nd):
        Pn[k, k] += qd[k] * dt
    if enabled:
        for k in range(nd, n):
            Pn[k, k] += qp[k - nd] * dt
    for r in range(n):
        for c in range(n):
            P[r, c] = 0.5 * (Pn[r, c] + Pn[c, r])
    _clamp(xi, scale, kf[ki[O_LOW]:ki[O_LOW] + npar], kf[ki[O_HIGH]:ki[O_HIGH] + npar], nd)


@njit(cache=True)
def _update(kf: np.ndarray, ki: np.ndarray, wk, xi: np.ndarray, P: np.ndarray, z: np.ndarray) -> float:
    """The lean measurement update (ParameterEKF.update, Joseph-free form) on the valid outputs;
    with parameter updates paused only the dynamic states move. Returns the NIS, scaled to the
    full output count (NaN: no valid output, no update)."""
    nd, n, m, kind = ki[I_ND], ki[I_N], ki[I_M], ki[I_KIND]
    npar = n - nd
    valid = ki[ki[O_VALID]:ki[O_VALID] + m]
    rows = ki[ki[O_ROWS]:ki[O_ROWS] + m]
    mv = 0
    for k in range(m):
        if valid[k] != 0:
            rows[mv] = k
            mv += 1
    if mv == 0:
        return math.nan
    scale = kf[ki[O_SCALE]:ki[O_SCALE] + n]
    nominal = kf[ki[O_NOMINAL]:ki[O_NOMINAL] + ki[I_NNOM]]
    est = ki[ki[O_EST]:ki[O_EST] + npar]
    enabled = ki[I_PARAMS] != 0 and ki[I_FAST_NOW] == 0
    x, p, col, R = wk[0], wk[1], wk[7], wk[20]
    uw = wk[23] if mv == m else _update_work(wk[21], wk[22], n, nd, m, mv)
    Hf, hf, H, y, RR, S, SI, PHt, K, Ky, SIy, KP, x_frozen, P_frozen = (uw[0], uw[1], uw[2], uw[3], uw[4], uw[5],
                                                                      uw[6], uw[7], uw[8], uw[9], uw[10], uw[11],
                                                                      uw[12], uw[13])
    for k in range(n):
        x[k] = xi[k] * scale[k]
    _params_into(p, nominal, est, x, nd)
    Hf[:, :] = 0.0
    if kind == DDV:
        Hf[:, :nd] = ddv_k.output_jacobian_state(x, p)
        for k in range(est.size):
            ddv_k.output_jacobian_params_column(x, p, est[k], col)
            for r in range(m):
                Hf[r, nd + k] = col[r]
        ddv_k.outputs_into(x, p, hf)
    else:
        Hf[0, 0], Hf[1, 1] = 1.0, 1.0
        hf[0], hf[1] = x[0], x[1]
    for a in range(mv):
        for c in range(n):
            H[a, c] = Hf[rows[a], c] * scale[c]
        y[a] = z[rows[a]] - hf[rows[a]]
        for b in range(mv):
            RR[a, b] = R[rows[a], rows[b]]
    if not enabled:
        x_frozen[:] = xi[nd:]
        P_frozen[:, :] = P[nd:, nd:]
    np.dot(P, H.T, PHt)
    np.dot(H, PHt, S)
    for a in range(mv):
        for b in range(mv):
            S[a, b] = S[a, b] + RR[a, b]
    _inverse_into(S, SI, np.eye(mv))
    np.dot(PHt, SI, K)
    np.dot(K, y, Ky)
    for k in range(n):
        xi[k] = xi[k] + Ky[k]
    np.dot(K, PHt.T, KP)
    for r in range(n):
        for c in range(n):
            KP[r, c] = P[r, c] - KP[r, c]  # Pn = P - K PHt^T
    for r in range(n):
        for c in range(n):
            P[r, c] = 0.5 * (KP[r, c] + KP[c, r])
    if not enabled:
        xi[nd:] = x_frozen
        P[nd:, nd:] = P_frozen
    np.dot(SI, y, SIy)
    nis = np.dot(y, SIy) * (m / max(1, mv))
    _clamp(xi, scale, kf[ki[O_LOW]:ki[O_LOW] + npar], kf[ki[O_HIGH]:ki[O_HIGH] + npar], nd)
    return nis


@njit(cache=True)
def sample(kf: np.ndarray, ki: np.ndarray, mode: int, xi: np.ndarray, P: np.ndarray, u: np.ndarray,
           z: np.ndarray, dt: float, steps: int, total: float) -> float:
    """One sample of ParameterEKF.step's numerics (see the module docstring); NIS or NaN."""
    wk = _work(kf, ki)  # (the views once per sample: each reshape costs)
    h = dt / steps
    if mode == FULL:
        for _ in range(steps):
            _predict(kf, ki, wk, xi, P, u, h, True)
    else:
        for _ in range(steps):
            _predict_state(kf, ki, wk, xi, u, h)
        if mode == STATE:
            return math.nan
        _predict(kf, ki, wk, xi, P, u, total, False)
    return _update(kf, ki, wk, xi, P, z)


@njit(cache=True)
def _record_nis(kf: np.ndarray, ki: np.ndarray, nis: float) -> None:
    """ParameterEKF._record_nis: the NIS into the window of the divergence test (a ring buffer
    with the running sum updated as the deque's)."""
    window = ki[I_WINDOW]
    ring = kf[ki[O_RING]:ki[O_RING] + window]
    kf[F_NIS] = nis
    if ki[I_LEN] == window:
        head = ki[I_HEAD]
        kf[F_NIS_SUM] -= ring[head]
        ring[head] = nis
        ki[I_HEAD] = (head + 1) % window
    else:
        ring[ki[I_LEN]] = nis
        ki[I_LEN] += 1
    kf[F_NIS_SUM] += nis


@njit(cache=True)
def _check(kf: np.ndarray, ki: np.ndarray, xi: np.ndarray, P: np.ndarray) -> int:
    """ParameterEKF._check without the reset: DIVERGED, UNHEALTHY or OK."""
    window = ki[I_WINDOW]
    if ki[I_LEN] == window:
        mean = kf[F_NIS_SUM] / window
        kf[F_NIS_MEAN] = mean
        if mean > kf[F_NIS_LIMIT]:
            if ki[I_HAS_OVER] == 0:
                ki[I_OVER_SINCE], ki[I_HAS_OVER] = ki[I_T_NS], 1
            elif (ki[I_T_NS] - ki[I_OVER_SINCE]) * 1e-9 >= kf[F_NIS_PERSIST]:
                return DIVERGED
        else:
            ki[I_HAS_OVER] = 0
    if not covariance_healthy(P, xi):
        return UNHEALTHY
    return OK


@njit(cache=True)
def step(kf: np.ndarray, ki: np.ndarray, xi: np.ndarray, P: np.ndarray, stamp_ns: int, z: np.ndarray,
         u: np.ndarray) -> int:
    """ParameterEKF.step (compiled): one sample; returns OK, NONFINITE, DROPPED (counted, nothing
    else changed), START, GAP (nothing changed: Python restarts the filter) or DIVERGED,
    UNHEALTHY (the sample was taken; Python resets the filter)."""
    if not all_finite(z, u):
        ki[I_REJECTED] += 1
        return NONFINITE
    if ki[I_HAS_T] != 0 and stamp_ns <= ki[I_T_NS]:
        ki[I_DROPPED] += 1
        return DROPPED
    if ki[I_INIT] == 0:
        return START
    dt = (stamp_ns - ki[I_T_NS]) * 1e-9
    if dt > kf[F_MAX_GAP]:
        return GAP
    if dt > 1.5 * kf[F_DT_NOMINAL]:
        ki[I_GAPS] += 1
        _pause_after_gap(kf, ki, stamp_ns)
    steps = max(1, math.ceil(dt / kf[F_MAX_STEP] - 1e-9))
    ki[I_COUNT] += 1
    if ki[I_COUNT] % ki[I_EVERY] != 0 and kf[W_VALID] != 0.0:
        mode, total = STATE, dt
        kf[F_PENDING] += dt
    else:
        total = kf[F_PENDING] + dt
        kf[F_PENDING] = 0.0
        mode = CYCLE_END if total > dt else FULL
    nu = ki[I_NU]
    u_prev = kf[ki[O_UPREV]:ki[O_UPREV] + nu]
    _transient(kf, ki, xi, u_prev, u, stamp_ns)
    jumped = input_jumped(kf, ki, u_prev, u)  # for the next sample's prediction (held from this one)
    if ki[I_MIDPOINT] != 0:  # the mean of the sample's two inputs (in place: u_prev becomes u below)
        for j in range(nu):
            u_prev[j] = 0.5 * (u_prev[j] + u[j])
    nis = sample(kf, ki, mode, xi, P, u_prev, z, dt, steps, total)
    code = OK
    if mode != STATE:
        if nis == nis:  # not NaN: an update took place (some output valid)
            _record_nis(kf, ki, nis)
        code = _check(kf, ki, xi, P)
    ki[I_T_NS], ki[I_HAS_T] = stamp_ns, 1
    u_prev[:] = u
    ki[I_JUMPED] = 1 if jumped else 0
    ki[I_ACCEPTED] += 1
    return code


@njit(cache=True)
def input_jumped(kf: np.ndarray, ki: np.ndarray, u_prev: np.ndarray, u: np.ndarray) -> bool:
    """A checked input (the coil voltages) jumped by more than the jump limit between two samples."""
    for j in range(ki[I_FAST_INPUTS]):
        if abs(u[j] - u_prev[j]) > kf[F_FAST_JUMP]:
            return True
    return False


@njit(cache=True)
def _pause_after_gap(kf: np.ndarray, ki: np.ndarray, stamp_ns: int) -> None:
    """ParameterEKF._pause_after_gap: a sample over a gap pauses the parameter updates from it
    for ``gap_hold`` (Tuning.gap_hold), as a fast transient does (a later end kept)."""
    hold = kf[F_GAP_HOLD]
    if hold > 0.0:
        _pause_until(ki, stamp_ns + int(round(hold * 1e9)))


@njit(cache=True)
def _pause_until(ki: np.ndarray, until_ns: int) -> None:
    """ParameterEKF._pause_until: parameter updates paused up to ``until_ns`` (a later end kept)."""
    if ki[I_HAS_FAST] == 0 or until_ns > ki[I_FAST_UNTIL]:
        ki[I_FAST_UNTIL], ki[I_HAS_FAST] = until_ns, 1


@njit(cache=True)
def _transient(kf: np.ndarray, ki: np.ndarray, xi: np.ndarray, u_prev: np.ndarray, u: np.ndarray,
               stamp_ns: int) -> None:
    """ParameterEKF._transient: whether this sample's parameter updates pause (``ki[I_FAST_NOW]``):
    within ``hold`` of the last sample where a checked input jumped by more than the jump limit
    or the checked state moved faster than the speed limit (Tuning.transient_hold), or within
    ``gap_hold`` of the last sample over a gap (:func:`_pause_after_gap`)."""
    hold = kf[F_FAST_HOLD]
    if hold > 0.0:
        fast = input_jumped(kf, ki, u_prev, u)
        s = ki[I_FAST_STATE]
        if s >= 0 and abs(xi[s] * kf[ki[O_SCALE] + s]) > kf[F_FAST_SPEED]:
            fast = True
        if fast:
            _pause_until(ki, stamp_ns + int(round(hold * 1e9)))
    now = ki[I_HAS_FAST] != 0 and stamp_ns <= ki[I_FAST_UNTIL]
    ki[I_FAST_NOW] = 1 if now else 0
    if now:
        ki[I_FAST_SAMPLES] += 1


# ---- FilterBank.process ---------------------------------------------------------------------
# bank int array ``bi``: the filter slots (ddv, cyl1, cyl2) active, their codes of the last frame,
# the bank's stamp, the frame's channel indices (FrameMap.kernel_index)
B_ACTIVE, B_CODE, B_HAS_STAMP, B_STAMP, B_INDEX = 0, 3, 6, 7, 8
# channel index layout: U1..U4, i1..i4, yS1..yS4, pS1, pR1, pS2, pR2, pA1, pB1, pA2, pB2, x_ram, v_ram
X_U, X_Z, X_YS, X_SUP, X_P, X_X, X_V = 0, 4, 8, 12, 16, 20, 21
N_INDEX = 22
B_INTS = B_INDEX + N_INDEX
# bank float array ``bf``: the LVDT scale, per slot the excitation [mean, var, started, window],
# buffers of the filters' z and u
B_LVDT_SCALE, B_EXCITATION, B_ZD, B_UD, B_ZC, B_UC = 0, 1, 13, 21, 26, 28
B_FLOATS = 33
FALLBACK = -1  # a NaN in a valid LVDT lane: Python's sorted() decides the median, run in Python


@njit(cache=True)
def _excite(e: np.ndarray, value: float, dt: float) -> None:
    """Excitation.update on [mean, var, started, window]."""
    if e[2] == 0.0:
        e[0], e[2] = value, 1.0
    w = min(1.0, dt / e[3])
    d = value - e[0]
    e[0] += w * d
    e[1] = (1.0 - w) * (e[1] + w * d * d)


@njit(cache=True)
def bank_process(bf: np.ndarray, bi: np.ndarray, sensor_valid: np.ndarray, stamp_ns: int, v: np.ndarray,
                 x0: np.ndarray, P0: np.ndarray, kf0: np.ndarray, ki0: np.ndarray,
                 x1: np.ndarray, P1: np.ndarray, kf1: np.ndarray, ki1: np.ndarray,
                 x2: np.ndarray, P2: np.ndarray, kf2: np.ndarray, ki2: np.ndarray) -> int:
    """FilterBank.process (compiled) for one frame ``v``: the filters' outputs and inputs
    (FrameMap), the excitations, :func:`step` of each active filter (slot 0: ddv, 1: cyl1,
    2: cyl2), the bank's stamp. Returns 1 when some filter took the sample, 0 when none did, 2
    when some filter needs Python (its code in ``bi[B_CODE + slot]``: START, GAP, DIVERGED,
    UNHEALTHY), FALLBACK (nothing done) for a NaN in a valid LVDT lane."""
    idx = bi[B_INDEX:B_INDEX + N_INDEX]
    cylinders = bi[B_ACTIVE + 1] != 0 or bi[B_ACTIVE + 2] != 0
    spool = math.nan
    if cylinders:  # FrameMap.spool_position: median of the valid LVDT lanes (sorted as Python does)
        ys = np.empty(4)
        nv = 0
        for j in range(4):
            if sensor_valid[4 + j]:  # yS1..yS4 after i1..i4
                val = v[idx[X_YS + j]]
                if val != val:
                    return FALLBACK
                k = nv
                while k > 0 and ys[k - 1] > val:
                    ys[k] = ys[k - 1]
                    k -= 1
                ys[k] = val
                nv += 1
        if nv > 0:
            mid = ys[nv // 2] if nv % 2 else (ys[nv // 2 - 1] + ys[nv // 2]) / 2.0
            spool = mid / bf[B_LVDT_SCALE]
    dt = 1e-3
    if bi[B_HAS_STAMP] != 0:
        d = (stamp_ns - bi[B_STAMP]) * 1e-9
        dt = 0.0 if 0.0 > d else d  # max(d, 0.0)
    used = False
    slow = False
    for slot in range(3):
        if bi[B_ACTIVE + slot] == 0:
            continue
        e = bf[B_EXCITATION + 4 * slot:B_EXCITATION + 4 * slot + 4]
        if slot == 0:
            z, u = bf[B_ZD:B_ZD + 8], bf[B_UD:B_UD + 5]
            for j in range(8):
                z[j] = v[idx[X_Z + j]]
            for j in range(4):
                u[j] = v[idx[X_U + j]]
            u[4] = 0.5 * (v[idx[X_SUP]] - v[idx[X_SUP + 1]] + v[idx[X_SUP + 2]] - v[idx[X_SUP + 3]])
            _excite(e, (u[0] + u[1] + u[2] + u[3]) / 4.0, dt)
            code = step(kf0, ki0, x0, P0, stamp_ns, z, u)
        else:
            j = slot - 1
            z, u = bf[B_ZC:B_ZC + 2], bf[B_UC:B_UC + 5]
            z[0], z[1] = v[idx[X_P + 2 * j]], v[idx[X_P + 2 * j + 1]]
            u[0], u[1], u[2] = spool, v[idx[X_V]], v[idx[X_X]]
            u[3], u[4] = v[idx[X_SUP + 2 * j]], v[idx[X_SUP + 2 * j + 1]]
            _excite(e, spool, dt)
            if slot == 1:
                code = step(kf1, ki1, x1, P1, stamp_ns, z, u)
            else:
                code = step(kf2, ki2, x2, P2, stamp_ns, z, u)
        bi[B_CODE + slot] = code
        if code != NONFINITE and code != DROPPED:
            used = True
            if code != OK:
                slow = True
    if used:
        bi[B_STAMP], bi[B_HAS_STAMP] = stamp_ns, 1
    if slow:
        return 2
    return 1 if used else 0


def warm() -> None:
    """Compile (or load from numba's cache) the kernels with the types the filters use: run the
    three filters of a FilterBank over a few simulated samples, and each filter alone."""
    from actuator_sim.channels import MEASUREMENT_CHANNELS
    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator

    from .filters import FilterBank
    from .frames import FrameMap
    from .tuning import default_tunings

    # the samples from the numpy simulator, and no actuator_sim.kernels.warm(): the EKF's kernels
    # carry the physics kernels they call in their own cache entries, and the plant's own kernels
    # are actuator_sim's warm() to compile. Before (2026-12-24), setup.sh's EKF process compiled
    # the plant's kernels too, beside the process that compiles them: 76 s against the other's 41 s
    sim = Simulator(from_mapping({"duration": 0.02, "profile": {"type": "sine", "amplitude": 0.002}}),
                    implementation="numpy")
    bank = FilterBank(tunings=default_tunings())
    fm = FrameMap(MEASUREMENT_CHANNELS)
    for k in range(12):
        m = sim.step()
        bank.process(k * 1_000_000, MEASUREMENT_CHANNELS, m)
        for name, f in bank.filters.items():  # ParameterEKF.step alone (kernels.step)
            z, u = fm.ddv(m) if name == "ddv" else fm.cylinder(m, 1, fm.spool_position(m))
            f.step(20_000_000 + k * 1_000_000, z, u)
