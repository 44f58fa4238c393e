"""From named-channel measurement frames to each filter's outputs and inputs (by channel name)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from actuator_sim.channels import COIL_CURRENTS, COIL_VOLTAGES, SPOOL_SENSORS
from actuator_sim.parameters import COILS, DDV


class FrameMap:
    """Index lookup for one channel layout (rebuilt only when the names change)."""

    def __init__(self, names: Sequence[str]) -> None:
        self.names = tuple(names)
        idx = {n: k for k, n in enumerate(self.names)}
        missing = [n for n in COIL_VOLTAGES + COIL_CURRENTS + SPOOL_SENSORS + ("pA1", "pB1", "pA2", "pB2", "pS1",
                                                                             "pR1", "pS2", "pR2", "x_ram", "v_ram")
                   if n not in idx]
        if missing:
            raise ValueError(f"measurement frame lacks channel(s) {', '.join(missing)}")
        self.u = [idx[n] for n in COIL_VOLTAGES]
        self._u = np.array(self.u)
        self._z = np.array([idx[n] for n in COIL_CURRENTS + SPOOL_SENSORS])  # DDV outputs in one index
        self.i = [idx[n] for n in COIL_CURRENTS]
        self.ys = [idx[n] for n in SPOOL_SENSORS]
        self.p = [[idx[f"pA{j}"], idx[f"pB{j}"]] for j in (1, 2)]
        self.sup = [[idx[f"pS{j}"], idx[f"pR{j}"]] for j in (1, 2)]
        self.x, self.v = idx["x_ram"], idx["v_ram"]
        self.scale = DDV.default()[DDV.idx("sensor_scale_1")]
        # the same indices in the layout of actuator_ekf.kernels (X_U .. X_V) for FilterBank.process
        self.kernel_index = np.array(self.u + self.i + self.ys + self.sup[0] + self.sup[1] + self.p[0] + self.p[1]
                                     + [self.x, self.v], dtype=np.int64)

    def ddv(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(z, u) of the DDV filter: z = [i1..i4, yS1..yS4], u = [U1..U4, mean(pS - pR)]."""
        u = np.empty(COILS + 1)
        u[:COILS] = v[self._u]
        u[COILS] = 0.5 * (v[self.sup[0][0]] - v[self.sup[0][1]] + v[self.sup[1][0]] - v[self.sup[1][1]])
        return v[self._z], u

    def spool_position(self, v: np.ndarray, valid: np.ndarray | None = None) -> float:
        """Spool position (m) for the cylinder filters: mid-value of the valid LVDT lanes."""
        ys = sorted(float(v[k]) for j, k in enumerate(self.ys) if valid is None or valid[j])
        n = len(ys)
        if n == 0:
            return float("nan")
        mid = ys[n // 2] if n % 2 else (ys[n // 2 - 1] + ys[n // 2]) / 2.0  # = numpy.median
        return mid / self.scale

    def cylinder(self, v: np.ndarray, system: int, spool: float) -> tuple[np.ndarray, np.ndarray]:
        """(z, u) of cylinder system ``system`` (1 or 2): z = [pA, pB], u = [y, xdot, x, pS, pR]."""
        j = system - 1
        z = v[self.p[j]]
        return z, np.array([spool, v[self.v], v[self.x], v[self.sup[j][0]], v[self.sup[j][1]]])
