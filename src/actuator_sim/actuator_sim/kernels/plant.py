"""Compiled twin of :mod:`actuator_sim.plant` and of the ROS2 integration of one sample.

Reference: :func:`actuator_sim.plant.derivatives`, :func:`actuator_sim.plant.jacobian` and
:func:`actuator_sim.integrator.ros2_integrate`. The plant's parameters travel as plain arrays
(``ddv``, ``cyl1``, ``cyl2``, ``ram``, ``supply``, ``ret``) so one compiled call advances the
whole plant over a sample.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import cylinder as cyl
from . import ddv

N_STATES = 13
I_SPOOL, I_RAM_V, I_RAM_X = 6, 11, 12
GAMMA = 1.0 + 1.0 / math.sqrt(2.0)  # ROS2 (actuator_sim.integrator.GAMMA)


@njit(cache=True)
def _ram_stop(x: float, xd: float, r: np.ndarray):
    xmax, kst, dst = r[3], r[4], r[5]
    if x > xmax:
        return kst * (x - xmax) + dst * xd, kst, dst
    if x < -xmax:
        return kst * (x + xmax) + dst * xd, kst, dst
    return 0.0, 0.0, 0.0


@njit(cache=True)
def _inputs(xp, voltages, supply, ret, u_ddv, u1, u2):
    for k in range(4):
        u_ddv[k] = voltages[k]
    u_ddv[4] = 0.5 * (supply[0] - ret[0] + supply[1] - ret[1])
    y, xd, x = xp[I_SPOOL], xp[I_RAM_V], xp[I_RAM_X]
    u1[0], u1[1], u1[2], u1[3], u1[4] = y, xd, x, supply[0], ret[0]
    u2[0], u2[1], u2[2], u2[3], u2[4] = y, xd, x, supply[1], ret[1]


@njit(cache=True)
def derivatives(xp: np.ndarray, voltages: np.ndarray, p_ddv: np.ndarray, p_cyl1: np.ndarray, p_cyl2: np.ndarray,
                p_ram: np.ndarray, supply: np.ndarray, ret: np.ndarray) -> np.ndarray:
    """dx/dt of the whole plant (plant.derivatives)."""
    u_ddv, u1, u2 = np.empty(5), np.empty(5), np.empty(5)
    _inputs(xp, voltages, supply, ret, u_ddv, u1, u2)
    out = np.empty(N_STATES)
    ddv.derivatives_into(xp[:7], u_ddv, p_ddv, out[:7])
    cyl.derivatives_into(xp[7:9], u1, p_cyl1, out[7:9])
    cyl.derivatives_into(xp[9:11], u2, p_cyl2, out[9:11])
    xd, x = xp[I_RAM_V], xp[I_RAM_X]
    force = p_cyl1[cyl.AREA] * (xp[7] - xp[8]) + p_cyl2[cyl.AREA] * (xp[9] - xp[10])
    out[11] = (force - p_ram[1] * xd - p_ram[2] * x - p_ram[6] - _ram_stop(x, xd, p_ram)[0]) / p_ram[0]
    out[12] = xd
    return out


@njit(cache=True)
def jacobian(xp: np.ndarray, voltages: np.ndarray, p_ddv: np.ndarray, p_cyl1: np.ndarray, p_cyl2: np.ndarray,
             p_ram: np.ndarray, supply: np.ndarray, ret: np.ndarray) -> np.ndarray:
    """Analytic d(dx/dt)/dx of the whole plant, 13x13 (plant.jacobian)."""
    u_ddv, u1, u2 = np.empty(5), np.empty(5), np.empty(5)
    _inputs(xp, voltages, supply, ret, u_ddv, u1, u2)
    J = np.zeros((N_STATES, N_STATES))
    ddv.jacobian_state_into(xp[:7], u_ddv, p_ddv, J[:7, :7])
    F, B, G = np.empty((2, 2)), np.empty((2, 5)), np.empty((2, 13))
    mass = p_ram[0]
    for j in range(2):
        s = 7 + 2 * j
        pc = p_cyl1 if j == 0 else p_cyl2
        cyl.jacobians_into(xp[s:s + 2], u1 if j == 0 else u2, pc, F, B, G, False)
        for r in range(2):
            J[s + r, s] = F[r, 0]
            J[s + r, s + 1] = F[r, 1]
            J[s + r, I_SPOOL] = B[r, 0]
            J[s + r, I_RAM_V] = B[r, 1]
            J[s + r, I_RAM_X] = B[r, 2]
        J[I_RAM_V, s] = pc[cyl.AREA] / mass
        J[I_RAM_V, s + 1] = -pc[cyl.AREA] / mass
    _, dk, dd = _ram_stop(xp[I_RAM_X], xp[I_RAM_V], p_ram)
    J[I_RAM_V, I_RAM_V] = (-p_ram[1] - dd) / mass
    J[I_RAM_V, I_RAM_X] = (-p_ram[2] - dk) / mass
    J[I_RAM_X, I_RAM_V] = 1.0
    return J


@njit(cache=True)
def ros2_matrix(J: np.ndarray, h: float) -> np.ndarray:
    """W^-1 = (I - gamma*h*J)^-1 (integrator.ros2_inverse), by gesv on the identity as
    numpy.linalg.inv does (numba's inv uses getrf/getri: other rounding)."""
    n = J.shape[0]
    return np.linalg.solve(np.eye(n) - (GAMMA * h) * J, np.eye(n))


@njit(cache=True)
def integrate(xp: np.ndarray, voltages: np.ndarray, dt: float, substeps: int, shared_jacobian: bool,
              p_ddv: np.ndarray, p_cyl1: np.ndarray, p_cyl2: np.ndarray, p_ram: np.ndarray,
              supply: np.ndarray, ret: np.ndarray) -> np.ndarray:
    """The plant state one sample later, voltages held: ``substeps`` ROS2 steps
    (integrator.ros2_integrate with plant.derivatives and plant.jacobian)."""
    h = dt / substeps
    x = xp.copy()
    w_inv = ros2_matrix(jacobian(x, voltages, p_ddv, p_cyl1, p_cyl2, p_ram, supply, ret), h)
    for k in range(substeps):
        if k > 0 and not shared_jacobian:
            w_inv = ros2_matrix(jacobian(x, voltages, p_ddv, p_cyl1, p_cyl2, p_ram, supply, ret), h)
        k1 = w_inv @ derivatives(x, voltages, p_ddv, p_cyl1, p_cyl2, p_ram, supply, ret)
        k2 = w_inv @ (derivatives(x + h * k1, voltages, p_ddv, p_cyl1, p_cyl2, p_ram, supply, ret) - 2.0 * k1)
        x = x + (1.5 * h) * k1 + (0.5 * h) * k2
    return x
