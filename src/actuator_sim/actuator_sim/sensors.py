"""Sensor models of the plant: noise (seeded), saturation, hard faults, additive sensor faults."""

from __future__ import annotations

import numpy as np

from . import ddv
from .channels import MEASUREMENT_INDEX
from .parameters import COILS, SensorSpec
from .plant import CYL_SLICES, I_RAM_V, I_RAM_X, PlantParameters

_I = MEASUREMENT_INDEX
_CUR = slice(_I["i1"], _I["i1"] + COILS)
_LVDT = slice(_I["yS1"], _I["yS1"] + COILS)
_PRESS = slice(_I["pA1"], _I["pA1"] + 4)
_SUP = slice(_I["pS1"], _I["pS1"] + 4)


class SensorModel:
    """Turns the true plant state into measured channels (writes into a measurement vector)."""

    def __init__(self, spec: SensorSpec, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        s = spec
        # one vector of noise standard deviations in measurement-channel order (0 = noiseless)
        self.noise_sd = np.zeros(len(MEASUREMENT_INDEX))
        self.noise_sd[_CUR] = s.current_noise
        self.noise_sd[_LVDT] = s.spool_sensor_noise
        self.noise_sd[_PRESS] = s.pressure_noise
        self.noise_sd[_SUP] = s.pressure_noise
        self.noise_sd[_I["x_ram"]] = s.ram_position_noise
        self.noise_sd[_I["v_ram"]] = s.ram_velocity_noise

    def measure(self, xp: np.ndarray, params: PlantParameters, out: np.ndarray,
                current_offset: np.ndarray, spool_offset: np.ndarray, stuck: np.ndarray) -> None:
        """Fill the sensor channels of ``out`` from plant state ``xp``.

        ``current_offset`` (A, f_yi) and ``spool_offset`` (m, f_yx) are additive sensor faults per
        lane; ``stuck`` holds a hard-fault voltage per spool sensor lane or NaN where healthy.
        """
        s = self.spec
        noise = self.rng.standard_normal(out.shape[0]) * self.noise_sd
        y_true = ddv.outputs(xp[:ddv.N_STATES], params.ddv)
        out[_CUR] = y_true[:COILS] + current_offset + noise[_CUR]
        scale = params.ddv[ddv.SENSOR_SCALE]
        lv = y_true[COILS:] + scale * spool_offset + noise[_LVDT]
        np.clip(lv, -s.spool_sensor_limit, s.spool_sensor_limit, out=lv)
        out[_LVDT] = np.where(np.isnan(stuck), lv, stuck)
        lo, hi = s.pressure_range
        press = np.concatenate([xp[sl] for sl in CYL_SLICES]) + noise[_PRESS]
        out[_PRESS] = np.clip(press, lo, hi)
        sup = np.array([params.supply_pressure[0], params.return_pressure[0],
                        params.supply_pressure[1], params.return_pressure[1]]) + noise[_SUP]
        out[_SUP] = np.clip(sup, lo, hi)
        out[_I["x_ram"]] = xp[I_RAM_X] + noise[_I["x_ram"]]
        out[_I["v_ram"]] = xp[I_RAM_V] + noise[_I["v_ram"]]
