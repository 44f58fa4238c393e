"""Direct drive valve with quadruplex force motor: the 7th-order model of paper eq. (1).

States ``x = [Psi_C1..Psi_C4, Psi_h, ydot, y]`` (Wb, Wb, m/s, m), inputs
``u = [U_1..U_4, pS - pR]`` (V, Pa), outputs ``[i_1..i_4, yS_1..yS_4]`` (A, V); parameters are a
:data:`actuator_sim.parameters.DDV` vector. The equations (DESIGN section 5):

- coil j: ``dPsi_Cj/dt = U_j - R_Cj*i_j`` with ``i_j = (Psi_Cj - Psi_h)/L_sigma``
- main flux with eddy currents: ``tau_e*dPsi_h/dt = L_m*sum(i) + K_F*y - Psi_h``
- spool: ``m_s*yddot = (K_F/L_m)*Psi_h + k_m*y - c_sp*y - D_vis*ydot - F_C*(2/pi)*atan(ydot/v_F)
  - K_ff*(pS-pR)*y - F_stop``, with stiff-contact end stops at +-y_max
- sensors: ``yS_j = Skf_j*y + S_bj`` (noise and the +-10 V saturation live in :mod:`sensors`).

All functions are pure and take the parameter vector explicitly, so that the EKF evaluates them
with estimated values; each has an analytic Jacobian checked against finite differences in the
tests.
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import COILS, DDV

N_STATES = 7
N_INPUTS = COILS + 1
N_OUTPUTS = 2 * COILS
STATE_NAMES = ("Psi_C1", "Psi_C2", "Psi_C3", "Psi_C4", "Psi_h", "ydot", "y")
INPUT_NAMES = ("U1", "U2", "U3", "U4", "dp_SR")
OUTPUT_NAMES = ("i1", "i2", "i3", "i4", "yS1", "yS2", "yS3", "yS4")
I_PSI_H, I_YDOT, I_Y = 4, 5, 6
# Fast transients, where a sample's dynamics are far from linear: a coil-voltage jump between two
# samples excites the electrical and 170 Hz spool modes, and a fast spool runs through the steep
# friction knee. The simulator and the DDV filter integrate them with finer steps and a fresh
# Jacobian each (Simulator.advance, Tuning.transient_refinement; docs/physics.md, docs/ekf.md)
FAST_VOLTAGE_JUMP = 2.0  # V between two samples
FAST_SPOOL_SPEED = 0.02  # m/s (2 % of the stroke per ms)
# A sample over which the spool velocity changed by more than this many friction velocities v_F
# crossed the friction knee (the arctan's slope falls 5-fold within 2 v_F of rest): a Jacobian
# taken at the sample's start is wrong for its end. The simulator integrates such a sample again
# with the fine steps (checked after the normal step: without it, the spool leaving rest in an
# edge's ringing gave one-sample spool position errors of 8.6e-3 of the peak under 3 mm steps,
# 2.9e-3 with it: `python benchmarks/integrator_accuracy.py`)
KNEE_CROSSING = 2.0  # friction velocities
TRANSIENT_REFINEMENT = 8  # times the normal steps for a fast sample, each with a fresh Jacobian
N_MODEL_PARAMS = DDV.idx("sensor_bias_1")  # parameters entering the state equation
_TWO_PI = 2.0 / math.pi


def coil_currents(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Coil currents ``i_j = (Psi_Cj - Psi_h)/L_sigma`` (A)."""
    return (x[:COILS] - x[I_PSI_H]) / p[DDV.index["leakage_inductance"]]


def _stop(y: float, ydot: float, ymax: float, kstop: float, dstop: float) -> tuple[float, float, float, float]:
    """End-stop force and its derivatives: (F, dF/dy, dF/dydot, dF/dymax)."""
    if y > ymax:
        return kstop * (y - ymax) + dstop * ydot, kstop, dstop, -kstop
    if y < -ymax:
        return kstop * (y + ymax) + dstop * ydot, kstop, dstop, kstop
    return 0.0, 0.0, 0.0, 0.0


def derivatives(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """State derivative dx/dt of paper eq. (1) model."""
    p1, p2, p3, p4, ph, yd, y = x.tolist()
    u1, u2, u3, u4, dp = u.tolist()
    r1, r2, r3, r4, ls, lm, tau, kf, km, ms, csp, kff, dv, fc, vf, ymax, kst, dst = p[:N_MODEL_PARAMS].tolist()
    i1, i2, i3, i4 = (p1 - ph) / ls, (p2 - ph) / ls, (p3 - ph) / ls, (p4 - ph) / ls
    fstop = _stop(y, yd, ymax, kst, dst)[0]
    force = (kf / lm) * ph + km * y - csp * y - dv * yd - fc * _TWO_PI * math.atan(yd / vf) - kff * dp * y - fstop
    return np.array([
        u1 - r1 * i1, u2 - r2 * i2, u3 - r3 * i3, u4 - r4 * i4,
        (lm * (i1 + i2 + i3 + i4) + kf * y - ph) / tau,
        force / ms,
        yd,
    ])


def jacobian_state(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Analytic d(dx/dt)/dx (7x7)."""
    yd, y = float(x[I_YDOT]), float(x[I_Y])
    r1, r2, r3, r4, ls, lm, tau, kf, km, ms, csp, kff, dv, fc, vf, ymax, kst, dst = p[:N_MODEL_PARAMS].tolist()
    dp = float(u[COILS])
    _, dfs_dy, dfs_dyd, _ = _stop(y, yd, ymax, kst, dst)
    g = 1.0 / ls
    q = yd / vf
    dphi = _TWO_PI / vf / (1.0 + q * q)
    a = lm * g / tau
    return np.array([
        [-r1 * g, 0.0, 0.0, 0.0, r1 * g, 0.0, 0.0],
        [0.0, -r2 * g, 0.0, 0.0, r2 * g, 0.0, 0.0],
        [0.0, 0.0, -r3 * g, 0.0, r3 * g, 0.0, 0.0],
        [0.0, 0.0, 0.0, -r4 * g, r4 * g, 0.0, 0.0],
        [a, a, a, a, (-COILS * lm * g - 1.0) / tau, 0.0, kf / tau],
        [0.0, 0.0, 0.0, 0.0, kf / (lm * ms), (-dv - fc * dphi - dfs_dyd) / ms, (km - csp - kff * dp - dfs_dy) / ms],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
    ])


def jacobian_input(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Analytic d(dx/dt)/du (7x5), used by the parity-space linearization."""
    B = np.zeros((N_STATES, N_INPUTS))
    B[range(COILS), range(COILS)] = 1.0
    B[I_YDOT, COILS] = -p[DDV.index["flow_force_gain"]] * x[I_Y] / p[DDV.index["spool_mass"]]
    return B


def jacobian_params(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Analytic d(dx/dt)/dp (7 x DDV.size); sensor-parameter columns are zero."""
    psi = x[:COILS]
    ph, yd, y = float(x[I_PSI_H]), float(x[I_YDOT]), float(x[I_Y])
    dp = float(u[COILS])
    _, _, _, _, ls, lm, tau, kf, km, ms, csp, kff, dv, fc, vf, ymax, kst, dst = p[:N_MODEL_PARAMS].tolist()
    r = p[:COILS]
    i = (psi - ph) / ls
    isum = float(i.sum())
    fh = (lm * isum + kf * y - ph) / tau
    q = yd / vf
    phi = _TWO_PI * math.atan(q)
    fstop, _, _, dfs_dymax = _stop(y, yd, ymax, kst, dst)
    force = (kf / lm) * ph + km * y - csp * y - dv * yd - fc * phi - kff * dp * y - fstop
    ix = DDV.index
    G = np.zeros((N_STATES, DDV.size))
    G.flat[_G_R_DIAG] = -i
    G[:COILS, ix["leakage_inductance"]] = r * i / ls
    G[I_PSI_H, ix["leakage_inductance"]] = -lm * isum / (ls * tau)
    G[I_PSI_H, ix["main_inductance"]] = isum / tau
    G[I_PSI_H, ix["eddy_time_constant"]] = -fh / tau
    G[I_PSI_H, ix["force_constant"]] = y / tau
    G[I_YDOT, ix["main_inductance"]] = -kf * ph / (lm * lm * ms)
    G[I_YDOT, ix["force_constant"]] = ph / (lm * ms)
    G[I_YDOT, ix["magnetic_stiffness"]] = y / ms
    G[I_YDOT, ix["spool_mass"]] = -force / (ms * ms)
    G[I_YDOT, ix["spring_stiffness"]] = -y / ms
    G[I_YDOT, ix["flow_force_gain"]] = -dp * y / ms
    G[I_YDOT, ix["viscous_damping"]] = -yd / ms
    G[I_YDOT, ix["coulomb_friction"]] = -phi / ms
    G[I_YDOT, ix["friction_velocity"]] = fc * _TWO_PI * q / vf / (1.0 + q * q) / ms
    if fstop != 0.0:
        pen = y - ymax if y > 0 else y + ymax
        G[I_YDOT, ix["spool_stroke"]] = -dfs_dymax / ms
        G[I_YDOT, ix["stop_stiffness"]] = -pen / ms
        G[I_YDOT, ix["stop_damping"]] = -yd / ms
    return G


SENSOR_BIAS = slice(DDV.idx("sensor_bias_1"), DDV.idx("sensor_bias_1") + COILS)
SENSOR_SCALE = slice(DDV.idx("sensor_scale_1"), DDV.idx("sensor_scale_1") + COILS)
_BIAS0 = SENSOR_BIAS.start
_SCALE0 = SENSOR_SCALE.start
# flat indices of the diagonal blocks the Jacobians fill (numpy fancy indexing is slow)
_G_R_DIAG = np.array([k * DDV.size + k for k in range(COILS)])
_H_I_DIAG = np.array([k * N_STATES + k for k in range(COILS)])
_D_BIAS = np.array([(COILS + k) * DDV.size + _BIAS0 + k for k in range(COILS)])
_D_SCALE = np.array([(COILS + k) * DDV.size + _SCALE0 + k for k in range(COILS)])


def outputs(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Noise-free outputs ``[i_1..i_4, yS_1..yS_4]`` (A, V), unsaturated."""
    y = x[I_Y]
    return np.concatenate((coil_currents(x, p), p[_SCALE0:_SCALE0 + COILS] * y + p[_BIAS0:_BIAS0 + COILS]))


def output_jacobian_state(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """d(outputs)/dx (8x7)."""
    g = 1.0 / p[DDV.index["leakage_inductance"]]
    H = np.zeros((N_OUTPUTS, N_STATES))
    H.flat[_H_I_DIAG] = g
    H[:COILS, I_PSI_H] = -g
    H[COILS:, I_Y] = p[_SCALE0:_SCALE0 + COILS]
    return H


def output_jacobian_params(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """d(outputs)/dp (8 x DDV.size)."""
    ls = p[DDV.index["leakage_inductance"]]
    D = np.zeros((N_OUTPUTS, DDV.size))
    D[:COILS, DDV.index["leakage_inductance"]] = -(x[:COILS] - x[I_PSI_H]) / (ls * ls)
    D.flat[_D_BIAS] = 1.0
    D.flat[_D_SCALE] = x[I_Y]
    return D


def equilibrium(y: float, dp: float, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Static state and equal coil voltages that hold the spool at ``y`` (inside the stroke).

    Solves the steady state of eq. (1) with friction zero: returns (x, u).
    """
    r = p[:COILS]
    ls, lm, _, kf, km, _, csp, kff = p[COILS:COILS + 8].tolist()
    # force balance: (K_F/L_m)*Psi_h = (c_sp + K_ff*dp - k_m)*y ; Psi_h = L_m*sum(i) + K_F*y
    psi_h = (csp + kff * dp - km) * y * lm / kf
    isum = (psi_h - kf * y) / lm
    # equal voltages U on coils with resistance R_j: i_j = U/R_j
    volt = isum / float(np.sum(1.0 / r))
    i = volt / r
    x = np.concatenate((ls * i + psi_h, [psi_h, 0.0, y]))
    return x, np.concatenate((np.full(COILS, volt), [dp]))
