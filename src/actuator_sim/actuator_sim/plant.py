"""The whole simulated actuator: DDV (eq. 1) + two cylinder systems (eq. 2) + ram and load.

Plant state (13): ``[Psi_C1..4, Psi_h, ydot, y | pA1, pB1 | pA2, pB2 | xdot, x]``.
Plant inputs: the four coil voltages (V); supply and return pressures are parameters.
Ram: ``M*xddot = A*sum_j(pA_j - pB_j) - d*xdot - k_aero*x - F_ext - F_stop`` (simulation only).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from . import cylinder, ddv
from .parameters import CYLINDER, DDV, HYDRAULIC_SYSTEMS, RAM, RETURN_PRESSURE, SUPPLY_PRESSURE

N_STATES = ddv.N_STATES + HYDRAULIC_SYSTEMS * cylinder.N_STATES + 2
DDV_SLICE = slice(0, ddv.N_STATES)
CYL_SLICES = tuple(slice(ddv.N_STATES + 2 * j, ddv.N_STATES + 2 * j + 2) for j in range(HYDRAULIC_SYSTEMS))
I_SPOOL = ddv.I_Y
I_RAM_V = N_STATES - 2
I_RAM_X = N_STATES - 1
_AREA = CYLINDER.index["piston_area"]
STATE_NAMES = ddv.STATE_NAMES + ("pA1", "pB1", "pA2", "pB2", "xdot", "x")


@dataclass
class PlantParameters:
    """True parameter vectors of the plant (faults act by changing these)."""

    ddv: np.ndarray = field(default_factory=DDV.default)
    cylinders: tuple[np.ndarray, ...] = field(
        default_factory=lambda: tuple(CYLINDER.default() for _ in range(HYDRAULIC_SYSTEMS)))
    ram: np.ndarray = field(default_factory=RAM.default)
    supply_pressure: tuple[float, ...] = (SUPPLY_PRESSURE,) * HYDRAULIC_SYSTEMS
    return_pressure: tuple[float, ...] = (RETURN_PRESSURE,) * HYDRAULIC_SYSTEMS

    def copy(self) -> PlantParameters:
        return replace(self, ddv=self.ddv.copy(), cylinders=tuple(c.copy() for c in self.cylinders),
                       ram=self.ram.copy())

    def validate(self) -> None:
        DDV.validate(self.ddv)
        for c in self.cylinders:
            CYLINDER.validate(c)
        RAM.validate(self.ram)

    @property
    def valve_pressure_drop(self) -> float:
        """pS - pR seen by the DDV's flow forces: mean over the two systems (Pa)."""
        return float(np.mean(np.subtract(self.supply_pressure, self.return_pressure)))


def _ram_stop(x: float, xd: float, r: np.ndarray) -> tuple[float, float, float]:
    xmax, kst, dst = r[3], r[4], r[5]
    if x > xmax:
        return kst * (x - xmax) + dst * xd, kst, dst
    if x < -xmax:
        return kst * (x + xmax) + dst * xd, kst, dst
    return 0.0, 0.0, 0.0


def derivatives(xp: np.ndarray, voltages: np.ndarray, params: PlantParameters) -> np.ndarray:
    """dx/dt of the whole plant for coil voltages ``voltages`` (V)."""
    y, xd, x = float(xp[I_SPOOL]), float(xp[I_RAM_V]), float(xp[I_RAM_X])
    ps, pr = params.supply_pressure, params.return_pressure
    u_ddv = np.array([*voltages.tolist(), 0.5 * (ps[0] - pr[0] + ps[1] - pr[1])])
    d_ddv = ddv.derivatives(xp[DDV_SLICE], u_ddv, params.ddv)
    c1, c2 = params.cylinders
    d_c1 = cylinder.derivatives(xp[7:9], np.array([y, xd, x, ps[0], pr[0]]), c1)
    d_c2 = cylinder.derivatives(xp[9:11], np.array([y, xd, x, ps[1], pr[1]]), c2)
    pa1, pb1, pa2, pb2 = xp[7:11].tolist()
    mass, damp, kaero = params.ram[:3].tolist()
    force = c1[_AREA] * (pa1 - pb1) + c2[_AREA] * (pa2 - pb2)
    acc = (force - damp * xd - kaero * x - params.ram[6] - _ram_stop(x, xd, params.ram)[0]) / mass
    return np.concatenate((d_ddv, d_c1, d_c2, (acc, xd)))


def jacobian(xp: np.ndarray, voltages: np.ndarray, params: PlantParameters) -> np.ndarray:
    """Analytic d(dx/dt)/dx of the whole plant (13x13)."""
    J = np.zeros((N_STATES, N_STATES))
    y, xd, x = float(xp[I_SPOOL]), float(xp[I_RAM_V]), float(xp[I_RAM_X])
    ps, pr = params.supply_pressure, params.return_pressure
    u_ddv = np.array([*voltages.tolist(), 0.5 * (ps[0] - pr[0] + ps[1] - pr[1])])
    J[:7, :7] = ddv.jacobian_state(xp[DDV_SLICE], u_ddv, params.ddv)
    r = params.ram
    mass = float(r[0])
    for j, sl in enumerate(CYL_SLICES):
        F, B = cylinder.jacobians(xp[sl], np.array([y, xd, x, ps[j], pr[j]]), params.cylinders[j])
        J[sl, sl] = F
        J[sl, I_SPOOL] = B[:, 0]
        J[sl, I_RAM_V] = B[:, 1]
        J[sl, I_RAM_X] = B[:, 2]
        area = float(params.cylinders[j][_AREA])
        J[I_RAM_V, sl.start] = area / mass
        J[I_RAM_V, sl.start + 1] = -area / mass
    _, dk, dd = _ram_stop(x, xd, r)
    J[I_RAM_V, I_RAM_V] = (-r[1] - dd) / mass
    J[I_RAM_V, I_RAM_X] = (-r[2] - dk) / mass
    J[I_RAM_X, I_RAM_V] = 1.0
    return J


def equilibrium(params: PlantParameters, spool: float = 0.0) -> np.ndarray:
    """A rest state: spool held at ``spool`` (m), ram at rest at x = 0, chambers at mid pressure."""
    x_ddv, _ = ddv.equilibrium(spool, params.valve_pressure_drop, params.ddv)
    xp = np.zeros(N_STATES)
    xp[DDV_SLICE] = x_ddv
    for j, sl in enumerate(CYL_SLICES):
        mid = 0.5 * (params.supply_pressure[j] + params.return_pressure[j])
        xp[sl] = (mid, mid)
    return xp
