"""The paper's two filters on actuator_sim's model functions (no second copy of the physics).

- :class:`DdvFilterModel`: 21 states (eq. 4) ``Psi_C1..4, Psi_h, ydot, y, R_C1..4, F_C, D_vis,
  S_b1..4, Skf_1..4``; inputs ``[U_1..U_4, pS - pR]``; outputs ``[i_1..i_4, yS_1..yS_4]``.
- :class:`CylinderFilterModel`: 9 states (eq. 5) ``pA, pB, K_Li, alpha_D*sqrt(2/rho), E,
  y01..y04`` of one hydraulic system; inputs ``[y, xdot, x, pS, pR]``; outputs ``[pA, pB]``.

Each evaluates ``actuator_sim.ddv`` / ``actuator_sim.cylinder`` with a parameter vector whose
estimated entries come from the filter state and the others from a nominal set.
"""

from __future__ import annotations

import numpy as np

from actuator_sim import cylinder, ddv
from actuator_sim.parameters import COILS, CYLINDER, DDV

from . import kernels
from .estimator import FilterModel

DDV_ESTIMATED = ("coil_resistance_1", "coil_resistance_2", "coil_resistance_3", "coil_resistance_4",
                 "coulomb_friction", "viscous_damping",
                 "sensor_bias_1", "sensor_bias_2", "sensor_bias_3", "sensor_bias_4",
                 "sensor_scale_1", "sensor_scale_2", "sensor_scale_3", "sensor_scale_4")
CYLINDER_ESTIMATED = CYLINDER.names[:7]  # inner_leakage, flow_coefficient, bulk_modulus, overlap_1..4


class DdvFilterModel(FilterModel):
    kernel_kind = kernels.DDV
    fast_inputs = COILS  # the coil voltages' jumps, the spool speed (actuator_sim.ddv.FAST_*)
    fast_state = ddv.I_YDOT
    fast_position = ddv.I_Y  # and the spool position, against the end stops (Tuning.transient_refinement)

    def __init__(self, nominal: np.ndarray | None = None) -> None:
        self.nominal = DDV.default() if nominal is None else np.asarray(nominal, dtype=float).copy()
        DDV.validate(self.nominal)
        self.est = np.array([DDV.idx(n) for n in DDV_ESTIMATED])
        scale_p = np.array([1.0] * 4 + [1.0, 10.0] + [0.01] * 4 + [100.0] * 4)
        super().__init__(
            state_names=ddv.STATE_NAMES + DDV_ESTIMATED, n_dyn=ddv.N_STATES,
            scale=np.concatenate(([0.01] * 5, [0.01, 1e-4], scale_p)), output_names=ddv.OUTPUT_NAMES)
        self._p = self.nominal.copy()
        # the simulator's tests of a fast sample (actuator_sim.ddv.KNEE_CROSSING, the end stops)
        self.knee_speed_change = ddv.KNEE_CROSSING * float(self.nominal[DDV.idx("friction_velocity")])
        self.stroke = float(self.nominal[DDV.idx("spool_stroke")])
        self.low = DDV.low[self.est]
        self.high = DDV.high[self.est]

    def params(self, x: np.ndarray) -> np.ndarray:
        p = self._p
        p[self.est] = x[ddv.N_STATES:]
        return p

    def derivatives(self, x, u):
        return ddv.derivatives(x[:ddv.N_STATES], u, self.params(x))

    def jacobian(self, x, u):
        p = self.params(x)
        xd = x[:ddv.N_STATES]
        return np.concatenate((ddv.jacobian_state(xd, u, p), ddv.jacobian_params(xd, u, p)[:, self.est]), axis=1)

    def outputs(self, x):
        return ddv.outputs(x[:ddv.N_STATES], self.params(x))

    def output_jacobian(self, x):
        p = self.params(x)
        xd = x[:ddv.N_STATES]
        return np.concatenate((ddv.output_jacobian_state(xd, p), ddv.output_jacobian_params(xd, p)[:, self.est]),
                              axis=1)

    def initial_state(self, z, u):
        """Static state consistent with the first sample: spool from the LVDTs (nominal sensor
        parameters), fluxes from the currents; parameters at their nominal values."""
        p = self.nominal
        i = z[:COILS]
        scale = p[ddv.SENSOR_SCALE]
        y = float(np.median((z[COILS:] - p[ddv.SENSOR_BIAS]) / scale))
        lm, kf, ls = p[DDV.idx("main_inductance")], p[DDV.idx("force_constant")], p[DDV.idx("leakage_inductance")]
        psi_h = lm * i.sum() + kf * y
        x = np.concatenate((ls * i + psi_h, [psi_h, 0.0, y], p[self.est]))
        return x

    def clamp(self, x):
        x[ddv.N_STATES:] = np.clip(x[ddv.N_STATES:], self.low, self.high)
        return x


class CylinderFilterModel(FilterModel):
    kernel_kind = kernels.CYLINDER

    def __init__(self, nominal: np.ndarray | None = None) -> None:
        self.nominal = CYLINDER.default() if nominal is None else np.asarray(nominal, dtype=float).copy()
        CYLINDER.validate(self.nominal)
        self.est = np.arange(len(CYLINDER_ESTIMATED))
        super().__init__(
            state_names=cylinder.STATE_NAMES + CYLINDER_ESTIMATED, n_dyn=cylinder.N_STATES,
            scale=np.array([1e6, 1e6, 1e-13, 1e-3, 1e8, 1e-6, 1e-6, 1e-6, 1e-6]),
            output_names=cylinder.STATE_NAMES)
        self._p = self.nominal.copy()
        self.low = CYLINDER.low[self.est]
        self.high = CYLINDER.high[self.est]

    def params(self, x: np.ndarray) -> np.ndarray:
        p = self._p
        p[:len(self.est)] = x[cylinder.N_STATES:]
        return p

    def derivatives(self, x, u):
        return cylinder.derivatives(x[:2], u, self.params(x))

    def jacobian(self, x, u):
        F, _, G = cylinder.jacobians(x[:2], u, self.params(x), with_params=True)
        return np.concatenate((F, G[:, :7]), axis=1)

    def outputs(self, x):
        return x[:2].copy()

    def output_jacobian(self, x):
        return self._H

    _H = np.eye(2, 9)

    def initial_state(self, z, u):
        return np.concatenate((z[:2], self.nominal[self.est]))

    def clamp(self, x):
        x[2:] = np.clip(x[2:], self.low, self.high)
        return x
