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
_CHAMBERS = slice(CYL_SLICES[0].start, CYL_SLICES[-1].stop)  # pA1 pB1 pA2 pB2 are contiguous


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
        self._block = np.empty((0, 0))
        self._block_pos = self.NOISE_BLOCK

    NOISE_BLOCK = 1000  # samples of noise drawn per call of the generator

    def _noise(self) -> np.ndarray:
        if self._block_pos >= self.NOISE_BLOCK:
            self._block = self.rng.standard_normal((self.NOISE_BLOCK, self.noise_sd.shape[0])) * self.noise_sd
            self._block_pos = 0
        row = self._block[self._block_pos]
        self._block_pos += 1
        return row

    def measure(self, xp: np.ndarray, params: PlantParameters, out: np.ndarray,
                current_offset: np.ndarray, spool_offset: np.ndarray, stuck: np.ndarray) -> None:
        """Fill the sensor channels of ``out`` from plant state ``xp``.

        ``current_offset`` (A, f_yi) and ``spool_offset`` (m, f_yx) are additive sensor faults per
        lane; ``stuck`` holds a hard-fault voltage per spool sensor lane or NaN where healthy.
        """
        s = self.spec
        noise = self._noise()
        y_true = ddv.outputs(xp[:ddv.N_STATES], params.ddv)
        out[_CUR] = y_true[:COILS] + current_offset + noise[_CUR]
        lv = y_true[COILS:] + params.ddv[ddv.SENSOR_SCALE] * spool_offset + noise[_LVDT]
        np.clip(lv, -s.spool_sensor_limit, s.spool_sensor_limit, out=lv)
        if self.any_stuck(stuck):
            lv = np.where(np.isnan(stuck), lv, stuck)
        out[_LVDT] = lv
        lo, hi = s.pressure_range
        out[_PRESS] = np.clip(xp[_CHAMBERS] + noise[_PRESS], lo, hi)
        ps, pr = params.supply_pressure, params.return_pressure
        out[_SUP] = np.clip(np.array((ps[0], pr[0], ps[1], pr[1])) + noise[_SUP], lo, hi)
        out[_I["x_ram"]] = xp[I_RAM_X] + noise[_I["x_ram"]]
        out[_I["v_ram"]] = xp[I_RAM_V] + noise[_I["v_ram"]]

    @staticmethod
    def any_stuck(stuck: np.ndarray) -> bool:
        return not np.isnan(stuck).all()
