"""The actuator's own digital electronics: ram position loop, spool loop, four coil drivers.

Runs once per sample (zero-order hold on the coil voltages):

- ram loop: ``y_cmd = sat(K_x*(x_cmd - x_meas), +-y_cmd_max)``
- spool position: mid-value select of the four LVDT lanes (mean of the two middle values, each
  converted with the nominal scale factor), as quadruplex electronics do to ride through one
  sensor fault;
- spool loop, the same for the four lanes:
  ``U = sat(U_ff(y_cmd) + K_y*(y_cmd - y_meas) - K_v*ydot_meas, +-U_max)`` with the static
  feed-forward ``U_ff = R_nom*k_net*y_cmd/(4*K_F)`` of the nominal model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .channels import MEASUREMENT_INDEX
from .parameters import COILS, DDV, RETURN_PRESSURE, SUPPLY_PRESSURE


@dataclass(frozen=True)
class ElectronicsGains:
    ram_gain: float = 0.2  # K_x, m of spool per m of ram error
    spool_command_limit: float = 0.9e-3  # m
    spool_gain: float = 2.0e4  # K_y, V/m
    spool_rate_gain: float = 20.0  # K_v, V/(m/s)
    voltage_limit: float = 28.0  # V
    nominal_scale: float = 1.0e4  # V/m, LVDT scale the electronics assumes


class Electronics:
    def __init__(self, gains: ElectronicsGains, sample_time: float) -> None:
        self.g = gains
        self.dt = sample_time
        p = DDV.as_dict(DDV.default())
        net = (p["spring_stiffness"] + p["flow_force_gain"] * (SUPPLY_PRESSURE - RETURN_PRESSURE)
               - p["force_constant"] ** 2 / p["main_inductance"] - p["magnetic_stiffness"])
        self.ff_gain = p["coil_resistance_1"] * net / (COILS * p["force_constant"])  # V/m
        self._y_prev: float | None = None
        self.spool_command = 0.0

    def reset(self) -> None:
        self._y_prev = None

    def kernel_gains(self) -> np.ndarray:
        """The gains in the order of :mod:`actuator_sim.kernels.sample` (its compiled twin)."""
        g = self.g
        return np.array([g.ram_gain, g.spool_command_limit, g.spool_gain, g.spool_rate_gain, g.voltage_limit,
                         g.nominal_scale, self.ff_gain, self.dt])

    def voltages(self, measurement: np.ndarray, demand: float) -> np.ndarray:
        """Coil voltages (V) for the next sample period from this sample's measurements."""
        g = self.g
        lv = np.sort(measurement[_LVDT]) / g.nominal_scale
        y_meas = 0.5 * (lv[1] + lv[2])
        yd = 0.0 if self._y_prev is None else (y_meas - self._y_prev) / self.dt
        self._y_prev = y_meas
        x_meas = measurement[MEASUREMENT_INDEX["x_ram"]]
        y_cmd = min(max(g.ram_gain * (demand - x_meas), -g.spool_command_limit), g.spool_command_limit)
        self.spool_command = y_cmd
        u = self.ff_gain * y_cmd + g.spool_gain * (y_cmd - y_meas) - g.spool_rate_gain * yd
        u = min(max(u, -g.voltage_limit), g.voltage_limit)
        return np.full(COILS, u)


_LVDT = slice(MEASUREMENT_INDEX["yS1"], MEASUREMENT_INDEX["yS1"] + COILS)
