"""Compiled twins of :mod:`actuator_sim.ddv` (paper eq. 1): same arguments, same results.

The reference implementation is :mod:`actuator_sim.ddv` (readable numpy, the definition); these
numba kernels repeat its scalar arithmetic line by line so that the EKF and the simulator can
call the physics from compiled code. ``tests/actuator_sim/test_kernels.py`` holds them equal to
the reference (to rounding) at every point of the Jacobian tests and along simulated runs.

The parameter vector is read by position (the order of :data:`actuator_sim.parameters.DDV`);
:func:`actuator_sim.kernels.check_layout` refuses to run when that order changed, because
numba's cache would keep kernels compiled for the old one.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

N_STATES = 7
N_PARAMS = 26
N_MODEL_PARAMS = 18  # parameters entering the state equation (up to stop_damping)
BIAS0, SCALE0 = 18, 22  # sensor_bias_1, sensor_scale_1
LS, LM, TAU, KF, KM, MS, CSP, KFF, DV, FC, VF, YMAX, KST, DST = range(4, 18)
TWO_PI = 2.0 / math.pi
# the order the kernels assume (checked against actuator_sim.parameters.DDV at import)
LAYOUT = ("coil_resistance_1", "coil_resistance_2", "coil_resistance_3", "coil_resistance_4",
          "leakage_inductance", "main_inductance", "eddy_time_constant", "force_constant",
          "magnetic_stiffness", "spool_mass", "spring_stiffness", "flow_force_gain", "viscous_damping",
          "coulomb_friction", "friction_velocity", "spool_stroke", "stop_stiffness", "stop_damping",
          "sensor_bias_1", "sensor_bias_2", "sensor_bias_3", "sensor_bias_4",
          "sensor_scale_1", "sensor_scale_2", "sensor_scale_3", "sensor_scale_4")


@njit(cache=True)
def stop_force(y: float, ydot: float, ymax: float, kstop: float, dstop: float):
    """End-stop force and its derivatives (F, dF/dy, dF/dydot, dF/dymax) (ddv._stop)."""
    if y > ymax:
        return kstop * (y - ymax) + dstop * ydot, kstop, dstop, -kstop
    if y < -ymax:
        return kstop * (y + ymax) + dstop * ydot, kstop, dstop, kstop
    return 0.0, 0.0, 0.0, 0.0


@njit(cache=True)
def derivatives_into(x: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """dx/dt of eq. (1) written into ``out[:7]`` (ddv.derivatives)."""
    ls, lm, tau, kf, ms = p[LS], p[LM], p[TAU], p[KF], p[MS]
    ph, yd, y = x[4], x[5], x[6]
    i1, i2, i3, i4 = (x[0] - ph) / ls, (x[1] - ph) / ls, (x[2] - ph) / ls, (x[3] - ph) / ls
    fstop = stop_force(y, yd, p[YMAX], p[KST], p[DST])[0]
    force = ((kf / lm) * ph + p[KM] * y - p[CSP] * y - p[DV] * yd - p[FC] * TWO_PI * math.atan(yd / p[VF])
             - p[KFF] * u[4] * y - fstop)
    out[0] = u[0] - p[0] * i1
    out[1] = u[1] - p[1] * i2
    out[2] = u[2] - p[2] * i3
    out[3] = u[3] - p[3] * i4
    out[4] = (lm * (i1 + i2 + i3 + i4) + kf * y - ph) / tau
    out[5] = force / ms
    out[6] = yd


@njit(cache=True)
def derivatives(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    out = np.empty(N_STATES)
    derivatives_into(x, u, p, out)
    return out


@njit(cache=True)
def jacobian_state_into(x: np.ndarray, u: np.ndarray, p: np.ndarray, J: np.ndarray) -> None:
    """Analytic d(dx/dt)/dx (7x7) written into ``J[:7, :7]`` (ddv.jacobian_state)."""
    yd, y = x[5], x[6]
    ls, lm, tau, kf, ms, vf = p[LS], p[LM], p[TAU], p[KF], p[MS], p[VF]
    _, dfs_dy, dfs_dyd, _ = stop_force(y, yd, p[YMAX], p[KST], p[DST])
    g = 1.0 / ls
    q = yd / vf
    dphi = TWO_PI / vf / (1.0 + q * q)
    a = lm * g / tau
    for r in range(N_STATES):
        for c in range(N_STATES):
            J[r, c] = 0.0
    for k in range(4):
        J[k, k] = -p[k] * g
        J[k, 4] = p[k] * g
        J[4, k] = a
    J[4, 4] = (-4.0 * lm * g - 1.0) / tau
    J[4, 6] = kf / tau
    J[5, 4] = kf / (lm * ms)
    J[5, 5] = (-p[DV] - p[FC] * dphi - dfs_dyd) / ms
    J[5, 6] = (p[KM] - p[CSP] - p[KFF] * u[4] - dfs_dy) / ms
    J[6, 5] = 1.0


@njit(cache=True)
def jacobian_state(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    J = np.empty((N_STATES, N_STATES))
    jacobian_state_into(x, u, p, J)
    return J


@njit(cache=True)
def jacobian_params_column(x: np.ndarray, u: np.ndarray, p: np.ndarray, k: int, col: np.ndarray) -> None:
    """Column ``k`` of the analytic d(dx/dt)/dp (ddv.jacobian_params) written into ``col[:7]``:
    the EKF needs only its estimated columns, so the kernel builds them one by one."""
    for r in range(N_STATES):
        col[r] = 0.0
    ls, lm, tau, kf, ms, vf = p[LS], p[LM], p[TAU], p[KF], p[MS], p[VF]
    ph, yd, y = x[4], x[5], x[6]
    if k < 4:
        col[k] = -(x[k] - ph) / ls
        return
    if k >= N_MODEL_PARAMS:
        return  # sensor parameters do not enter the state equation
    isum = (x[0] - ph) / ls + (x[1] - ph) / ls + (x[2] - ph) / ls + (x[3] - ph) / ls  # as i.sum()
    if k == LS:
        for j in range(4):
            col[j] = p[j] * ((x[j] - ph) / ls) / ls
        col[4] = -lm * isum / (ls * tau)
    elif k == LM:
        col[4] = isum / tau
        col[5] = -kf * ph / (lm * lm * ms)
    elif k == TAU:
        col[4] = -((lm * isum + kf * y - ph) / tau) / tau
    elif k == KF:
        col[4] = y / tau
        col[5] = ph / (lm * ms)
    elif k == KM:
        col[5] = y / ms
    elif k == MS:
        fstop = stop_force(y, yd, p[YMAX], p[KST], p[DST])[0]
        force = ((kf / lm) * ph + p[KM] * y - p[CSP] * y - p[DV] * yd - p[FC] * TWO_PI * math.atan(yd / vf)
                 - p[KFF] * u[4] * y - fstop)
        col[5] = -force / (ms * ms)
    elif k == CSP:
        col[5] = -y / ms
    elif k == KFF:
        col[5] = -u[4] * y / ms
    elif k == DV:
        col[5] = -yd / ms
    elif k == FC:
        col[5] = -(TWO_PI * math.atan(yd / vf)) / ms
    elif k == VF:
        q = yd / vf
        col[5] = p[FC] * TWO_PI * q / vf / (1.0 + q * q) / ms
    else:  # spool_stroke, stop_stiffness, stop_damping: only in contact with an end stop
        fstop, _, _, dfs_dymax = stop_force(y, yd, p[YMAX], p[KST], p[DST])
        if fstop != 0.0:
            pen = y - p[YMAX] if y > 0 else y + p[YMAX]
            if k == YMAX:
                col[5] = -dfs_dymax / ms
            elif k == KST:
                col[5] = -pen / ms
            else:
                col[5] = -yd / ms


@njit(cache=True)
def jacobian_params(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    G = np.empty((N_STATES, N_PARAMS))
    col = np.empty(N_STATES)
    for k in range(N_PARAMS):
        jacobian_params_column(x, u, p, k, col)
        G[:, k] = col
    return G


@njit(cache=True)
def outputs_into(x: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Noise-free outputs ``[i_1..i_4, yS_1..yS_4]`` written into ``out[:8]`` (ddv.outputs)."""
    ls = p[LS]
    for j in range(4):
        out[j] = (x[j] - x[4]) / ls
        out[4 + j] = p[SCALE0 + j] * x[6] + p[BIAS0 + j]


@njit(cache=True)
def outputs(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    out = np.empty(8)
    outputs_into(x, p, out)
    return out


@njit(cache=True)
def output_jacobian_state(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """d(outputs)/dx (8x7) (ddv.output_jacobian_state)."""
    g = 1.0 / p[LS]
    H = np.zeros((8, N_STATES))
    for j in range(4):
        H[j, j] = g
        H[j, 4] = -g
        H[4 + j, 6] = p[SCALE0 + j]
    return H


@njit(cache=True)
def output_jacobian_params_column(x: np.ndarray, p: np.ndarray, k: int, col: np.ndarray) -> None:
    """Column ``k`` of d(outputs)/dp (ddv.output_jacobian_params) written into ``col[:8]``."""
    for r in range(8):
        col[r] = 0.0
    if k == LS:
        ls = p[LS]
        for j in range(4):
            col[j] = -(x[j] - x[4]) / (ls * ls)
    elif BIAS0 <= k < BIAS0 + 4:
        col[4 + k - BIAS0] = 1.0
    elif SCALE0 <= k < SCALE0 + 4:
        col[4 + k - SCALE0] = x[6]


@njit(cache=True)
def output_jacobian_params(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    D = np.empty((8, N_PARAMS))
    col = np.empty(8)
    for k in range(N_PARAMS):
        output_jacobian_params_column(x, p, k, col)
        D[:, k] = col
    return D
