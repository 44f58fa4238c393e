"""Linearized, discretized DDV models for the parity space (paper section 4.2).

Every matrix comes from :mod:`actuator_sim.ddv` (its analytic Jacobians and its derivative
function, evaluated at an operating point); nothing here restates the physics. Two structures:

- the *equivalent coil* model of eq. (10): states ``[Psi_C, Psi_h, ydot, y]``, inputs
  ``[U_eq, 1]``, outputs ``[i, yS]``. With four equal coils the lane mean (``U_eq = mean U_j``,
  ``i = mean i_j``, ``yS = mean yS_j``) obeys this model exactly in its linear part, so the
  reduction is a projection of the 7-state Jacobian, not a second model;
- the *full* four-coil model (section 3.1): states ``[Psi_C1..4, Psi_h, ydot, y]``, inputs
  ``[U_1..U_4, 1]``, outputs ``[i_1..i_4, yS_1..yS_4]``.

The constant input ``1`` carries the affine part of a linearization away from rest (the friction
offset ``F(v0) - F'(v0)*v0`` of the local linearization along the trajectory). Outputs are
divided by their noise standard deviation, so parity vectors of unit norm have unit noise gain.

Every model acts on a *raw sample vector* of the DDV channels in :data:`RAW_CHANNELS` order:
``input_map`` and ``output_map`` take the model's inputs and (normalized) outputs from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from actuator_sim import ddv
from actuator_sim.channels import COIL_CURRENTS, COIL_VOLTAGES, SPOOL_SENSORS
from actuator_sim.parameters import COILS, DDV, SensorSpec

RAW_CHANNELS: tuple[str, ...] = COIL_VOLTAGES + COIL_CURRENTS + SPOOL_SENSORS + ("one",)
N_RAW = len(RAW_CHANNELS)
RAW_U = slice(0, COILS)
RAW_I = slice(COILS, 2 * COILS)
RAW_Y = slice(2 * COILS, 3 * COILS)
RAW_ONE = 3 * COILS


@dataclass(frozen=True)
class LinearModel:
    """``x[k+1] = A x[k] + B u[k]``, ``y[k] = C x[k]`` (zero-order hold, sample time ``Ts``)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Ts: float
    input_map: np.ndarray  # (m, N_RAW): model inputs from a raw sample
    output_map: np.ndarray  # (p, N_RAW): normalized model outputs from a raw sample
    output_names: tuple[str, ...]
    input_names: tuple[str, ...]
    force_input: np.ndarray  # (n,) continuous-time entry of an additive spool force (1/m_s on ydot), discretized
    voltage_input: np.ndarray  # (n, COILS) discretized entry of an additive coil voltage per coil

    @property
    def n(self) -> int:
        return self.A.shape[0]


def noise_sd(sensors: SensorSpec | None = None) -> tuple[float, float]:
    """(current, spool sensor) measurement noise standard deviations (A, V)."""
    s = sensors or SensorSpec()
    return s.current_noise, s.spool_sensor_noise


def continuous_linearization(p: np.ndarray, dp: float, speed: float = 0.0,
                             damping: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """7-state (A, B, C, affine) of eq. (1) at rest position ``y = 0``, spool speed ``speed`` (m/s).

    ``A`` is the analytic Jacobian at that point, so the friction enters through its local slope
    (the local linearization along the trajectory); ``affine`` is the constant part of the
    linearization, ``f(x0, u0) - A x0``. With ``damping`` (N s/m) given, the friction is replaced
    by a viscous damping of that value (the local-damping models of paper Fig. 8).
    """
    x0, u0 = ddv.equilibrium(0.0, dp, p)
    x0[ddv.I_YDOT] = speed
    q = p.copy()
    if damping is not None:
        q[DDV.idx("viscous_damping")] = damping
        q[DDV.idx("coulomb_friction")] = 0.0
    A = ddv.jacobian_state(x0, u0, q)
    B = ddv.jacobian_input(x0, u0, q)[:, :COILS]
    C = ddv.output_jacobian_state(x0, q)
    affine = ddv.derivatives(x0, u0, q) - A @ x0 - B @ u0[:COILS]
    return A, B, C, affine


def equivalent_damping(p: np.ndarray, speed: float) -> float:
    """Secant damping ``D_vis + F_C*phi(v)/v`` (N s/m) of viscous plus arctan friction at ``speed``
    (paper Fig. 8, damping along the speed range), from the spool equation of eq. (1)."""
    x0, u0 = ddv.equilibrium(0.0, 0.0, p)
    xa = x0.copy()
    xa[ddv.I_YDOT] = speed
    m_s = p[DDV.idx("spool_mass")]
    return -m_s * (ddv.derivatives(xa, u0, p)[ddv.I_YDOT] - ddv.derivatives(x0, u0, p)[ddv.I_YDOT]) / speed


def _discretize(Ac: np.ndarray, Bc: np.ndarray, Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretization by the matrix exponential of the augmented system."""
    n, m = Bc.shape
    Z = scipy.linalg.expm(np.block([[Ac, Bc], [np.zeros((m, n + m))]]) * Ts)
    return Z[:n, :n], Z[:n, n:]


def _raw_selector(rows: list[np.ndarray]) -> np.ndarray:
    return np.array(rows, dtype=float).reshape(len(rows), N_RAW)


def full_model(p: np.ndarray, dp: float, Ts: float, speed: float = 0.0, damping: float | None = None,
               sensors: SensorSpec | None = None) -> LinearModel:
    """Four-coil model (7 states, inputs ``[U_1..U_4, 1]``, outputs ``[i_1..i_4, yS_1..yS_4]``)."""
    A7, B7, C7, aff = continuous_linearization(p, dp, speed, damping)
    sd_i, sd_y = noise_sd(sensors)
    m_s = p[DDV.idx("spool_mass")]
    force = np.zeros(ddv.N_STATES)
    force[ddv.I_YDOT] = 1.0 / m_s
    Bc = np.column_stack((B7, aff, force))
    A, Bd = _discretize(A7, Bc, Ts)
    sd = np.array([sd_i] * COILS + [sd_y] * COILS)
    C = C7 / sd[:, None]
    umap = np.zeros((COILS + 1, N_RAW))
    umap[range(COILS), range(COILS)] = 1.0
    umap[COILS, RAW_ONE] = 1.0
    ymap = np.zeros((2 * COILS, N_RAW))
    ymap[range(2 * COILS), range(COILS, 3 * COILS)] = 1.0 / sd
    return LinearModel(A=A, B=Bd[:, :COILS + 1], C=C, Ts=Ts, input_map=umap, output_map=ymap,
                       output_names=COIL_CURRENTS + SPOOL_SENSORS, input_names=COIL_VOLTAGES + ("one",),
                       force_input=Bd[:, COILS + 1], voltage_input=Bd[:, :COILS])


def equivalent_coil_model(p: np.ndarray, dp: float, Ts: float, speed: float = 0.0, damping: float | None = None,
                          sensors: SensorSpec | None = None) -> LinearModel:
    """Eq. (10): the four coils as one (lane means), states ``[Psi_C, Psi_h, ydot, y]``."""
    A7, B7, C7, aff = continuous_linearization(p, dp, speed, damping)
    expand = np.zeros((ddv.N_STATES, 4))  # reduced -> full: Psi_Cj = Psi_C
    expand[:COILS, 0] = 1.0
    expand[COILS:, 1:] = np.eye(3)
    reduce = np.zeros((4, ddv.N_STATES))  # full -> reduced: Psi_C = mean Psi_Cj
    reduce[0, :COILS] = 1.0 / COILS
    reduce[1:, COILS:] = np.eye(3)
    Ac = reduce @ A7 @ expand
    m_s = p[DDV.idx("spool_mass")]
    force = np.zeros(4)
    force[2] = 1.0 / m_s
    u_eq = reduce @ B7 @ np.ones(COILS)
    A, Bd = _discretize(Ac, np.column_stack((u_eq, reduce @ aff, force)), Ts)
    sd_i, sd_y = noise_sd(sensors)
    sd = np.array([sd_i, sd_y]) / np.sqrt(COILS)  # noise of a mean of four lanes
    mean_out = np.zeros((2, 2 * COILS))
    mean_out[0, :COILS] = mean_out[1, COILS:] = 1.0 / COILS
    C = (mean_out @ C7 @ expand) / sd[:, None]
    umap = np.zeros((2, N_RAW))
    umap[0, RAW_U] = 1.0 / COILS
    umap[1, RAW_ONE] = 1.0
    ymap = np.zeros((2, N_RAW))
    ymap[0, RAW_I] = 1.0 / COILS / sd[0]
    ymap[1, RAW_Y] = 1.0 / COILS / sd[1]
    return LinearModel(A=A, B=Bd[:, :2], C=C, Ts=Ts, input_map=umap, output_map=ymap,
                       output_names=("i", "yS"), input_names=("U_eq", "one"),
                       force_input=Bd[:, 2], voltage_input=np.tile(Bd[:, :1] / COILS, (1, COILS)))
