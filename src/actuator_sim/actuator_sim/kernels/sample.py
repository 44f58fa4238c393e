"""Compiled twin of one simulated sample: sensors, electronics and the plant's integration.

Reference, in this order (``Simulator.step`` with ``implementation="numpy"``):
:meth:`actuator_sim.sensors.SensorModel.measure` (noise row drawn in Python, the same stream),
:meth:`actuator_sim.electronics.Electronics.voltages` and :meth:`actuator_sim.simulator.
Simulator.advance` (fast transients with finer steps and fresh Jacobians). The profile, the
faults' schedule and the noise generator stay in Python; per sample one call of :func:`step`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import ddv as ddv_k
from .plant import I_SPOOL, integrate

# measurement channels by position (actuator_sim.channels.MEASUREMENT_CHANNELS, checked at import)
LAYOUT = ("U1", "U2", "U3", "U4", "i1", "i2", "i3", "i4", "yS1", "yS2", "yS3", "yS4", "pA1", "pB1", "pA2",
          "pB2", "pS1", "pR1", "pS2", "pR2", "x_ram", "v_ram", "x_cmd")
U0, I0, YS0, PA1, PS1, X_RAM, V_RAM, X_CMD = 0, 4, 8, 12, 16, 20, 21, 22
# gains vector (Electronics.kernel_gains)
RAM_GAIN, CMD_LIMIT, SPOOL_GAIN, RATE_GAIN, VOLTAGE_LIMIT, NOMINAL_SCALE, FF_GAIN, DT = range(8)
# electronics state vector (Electronics.state)
Y_PREV, HAS_PREV, SPOOL_COMMAND = range(3)
# transient settings (Simulator._k_transients): voltage jump (V), spool speed (m/s), refinement,
# knee crossing (friction velocities: ddv.KNEE_CROSSING)
JUMP, SPEED, REFINE, KNEE = range(4)


@njit(cache=True)
def measure(x: np.ndarray, m: np.ndarray, noise: np.ndarray, current_offset: np.ndarray, spool_offset: np.ndarray,
            stuck: np.ndarray, p_ddv: np.ndarray, supply: np.ndarray, ret: np.ndarray, lvdt_limit: float,
            p_low: float, p_high: float) -> None:
    """The sensor channels of ``m`` from the plant state (SensorModel.measure)."""
    y_true = ddv_k.outputs(x[:7], p_ddv)
    for j in range(4):
        m[I0 + j] = y_true[j] + current_offset[j] + noise[I0 + j]
        lv = y_true[4 + j] + p_ddv[ddv_k.SCALE0 + j] * spool_offset[j] + noise[YS0 + j]
        lv = min(max(lv, -lvdt_limit), lvdt_limit)
        if not np.isnan(stuck[j]):
            lv = stuck[j]
        m[YS0 + j] = lv
    for k in range(4):
        m[PA1 + k] = min(max(x[7 + k] + noise[PA1 + k], p_low), p_high)
    sup = (supply[0], ret[0], supply[1], ret[1])
    for k in range(4):
        m[PS1 + k] = min(max(sup[k] + noise[PS1 + k], p_low), p_high)
    m[X_RAM] = x[12] + noise[X_RAM]
    m[V_RAM] = x[11] + noise[V_RAM]


@njit(cache=True)
def voltages(m: np.ndarray, demand: float, gains: np.ndarray, state: np.ndarray) -> float:
    """The one coil voltage of the four drivers for the next sample (Electronics.voltages)."""
    lv = np.sort(m[YS0:YS0 + 4]) / gains[NOMINAL_SCALE]
    y_meas = 0.5 * (lv[1] + lv[2])
    yd = 0.0 if state[HAS_PREV] == 0.0 else (y_meas - state[Y_PREV]) / gains[DT]
    state[Y_PREV], state[HAS_PREV] = y_meas, 1.0
    lim = gains[CMD_LIMIT]
    y_cmd = min(max(gains[RAM_GAIN] * (demand - m[X_RAM]), -lim), lim)
    state[SPOOL_COMMAND] = y_cmd
    u = gains[FF_GAIN] * y_cmd + gains[SPOOL_GAIN] * (y_cmd - y_meas) - gains[RATE_GAIN] * yd
    return min(max(u, -gains[VOLTAGE_LIMIT]), gains[VOLTAGE_LIMIT])


@njit(cache=True)
def step(x: np.ndarray, m: np.ndarray, noise: np.ndarray, demand: float, current_offset: np.ndarray,
         spool_offset: np.ndarray, stuck: np.ndarray, coil_voltage: np.ndarray, applied_prev: np.ndarray,
         gains: np.ndarray, state: np.ndarray, transients: np.ndarray, lvdt_limit: float, p_low: float,
         p_high: float, dt: float, substeps: int, p_ddv: np.ndarray, p_cyl1: np.ndarray, p_cyl2: np.ndarray,
         p_ram: np.ndarray, supply: np.ndarray, ret: np.ndarray) -> np.ndarray:
    """Measure at t_k into ``m``, drive the coils, return the plant state at t_k+1."""
    measure(x, m, noise, current_offset, spool_offset, stuck, p_ddv, supply, ret, lvdt_limit, p_low, p_high)
    m[X_CMD] = demand
    u = voltages(m, demand, gains, state)
    applied = np.empty(4)
    jump = 0.0
    for j in range(4):
        m[U0 + j] = u
        applied[j] = u + coil_voltage[j]
        jump = max(jump, abs(applied[j] - applied_prev[j]))
        applied_prev[j] = applied[j]
    ymax = p_ddv[ddv_k.YMAX]
    fast = jump > transients[JUMP] or abs(x[I_SPOOL]) > ymax or abs(x[I_SPOOL - 1]) > transients[SPEED]
    if not fast:  # checked again at the sample's end (Simulator.advance)
        x1 = integrate(x, applied, dt, substeps, True, p_ddv, p_cyl1, p_cyl2, p_ram, supply, ret)
        if (abs(x1[I_SPOOL - 1]) <= transients[SPEED] and abs(x1[I_SPOOL]) <= ymax
                and abs(x1[I_SPOOL - 1] - x[I_SPOOL - 1]) <= transients[KNEE] * p_ddv[ddv_k.VF]):
            return x1
    return integrate(x, applied, dt, substeps * int(transients[REFINE]), False, p_ddv, p_cyl1, p_cyl2, p_ram,
                     supply, ret)
