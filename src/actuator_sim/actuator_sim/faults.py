"""Faults of the paper (ch. 2 and the parity study's five) and healthy drifts, as time functions.

A fault has a kind (:data:`FAULT_KINDS`), a lane (coil / spool-sensor lane 1..4, hydraulic
system 1..2, 0 = all lanes or not per lane), a magnitude in the kind's unit, an onset time, an
optional ramp (incipient fault: the effect grows linearly from the kind's neutral value to the
magnitude over ``ramp`` seconds; 0 = abrupt) and an optional duration (None = permanent).
Faults act by changing the plant's true parameters or by adding to signals; the mapping is
:func:`apply`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .parameters import COILS, COPPER_TEMPERATURE_COEFFICIENT, CYLINDER, DDV, HYDRAULIC_SYSTEMS
from .plant import PlantParameters

OPEN_CIRCUIT_RESISTANCE = 1.0e6  # ohm: a broken coil


@dataclass(frozen=True)
class FaultKind:
    name: str
    lanes: int  # number of lanes (4 coils/sensors, 2 hydraulic systems, 0 = one per actuator)
    unit: str
    low: float
    high: float
    neutral: float  # magnitude that means "no fault"
    ramp_allowed: bool
    doc: str


FAULT_KINDS: dict[str, FaultKind] = {k.name: k for k in (
    FaultKind("sensor_bias", COILS, "V", -10.0, 10.0, 0.0, True,
              "spool position sensor bias: S_bj += magnitude"),
    FaultKind("sensor_scale", COILS, "1", -0.9, 2.0, 0.0, True,
              "spool position sensor scale factor: Skf_j *= 1 + magnitude"),
    FaultKind("sensor_hard", COILS, "V", -10.0, 10.0, math.nan, False,
              "spool position sensor hard fault: output stuck at magnitude (0, +10 or -10 V)"),
    FaultKind("coil_short", COILS, "1", 0.0, 0.95, 0.0, True,
              "force-motor coil short (shorted turns): R_Cj *= 1 - magnitude"),
    FaultKind("coil_break", COILS, "1", 0.0, 1.0, 0.0, False,
              f"force-motor coil break: R_Cj = {OPEN_CIRCUIT_RESISTANCE:g} ohm (open circuit) when magnitude > 0"),
    FaultKind("valve_friction", 0, "1", 0.0, 100.0, 1.0, True,
              "increased valve (spool) friction: F_C *= magnitude"),
    FaultKind("inner_leakage", HYDRAULIC_SYSTEMS, "1", 0.0, 1.0e4, 1.0, True,
              "internal tandem-cylinder leakage of one system: K_Li *= magnitude"),
    FaultKind("edge_wear", HYDRAULIC_SYSTEMS, "m", 0.0, 1.0e-4, 0.0, True,
              "valve edge wear of one system's metering edges: overlaps y01..y04 -= magnitude"),
    FaultKind("coil_voltage", COILS, "V", -28.0, 28.0, 0.0, True,
              "additive coil voltage fault f_u (actuator fault): applied U_j = commanded U_j + magnitude"),
    FaultKind("current_sensor", COILS, "A", -5.0, 5.0, 0.0, True,
              "additive coil current sensor fault f_yi: measured i_j += magnitude"),
    FaultKind("spool_sensor", COILS, "m", -2.0e-3, 2.0e-3, 0.0, True,
              "additive spool position sensor fault f_yx: yS_j += Skf_j * magnitude"),
    FaultKind("coil_resistance", COILS, "1", -0.9, 10.0, 0.0, True,
              "coil resistance fault f_R: R_Cj *= 1 + magnitude (lane 0: all coils, the paper's equivalent coil)"),
    FaultKind("damping", 0, "1", -1.0, 100.0, 0.0, True,
              "mechanical damping fault f_d: D_vis *= 1 + magnitude"),
)}


@dataclass(frozen=True)
class Fault:
    kind: str
    lane: int = 0
    magnitude: float | None = None  # None: the kind's default (coil_break: 1), else required
    onset: float = 0.0
    ramp: float = 0.0
    duration: float | None = None

    def __post_init__(self) -> None:
        if self.magnitude is None and self.kind == "coil_break":
            object.__setattr__(self, "magnitude", 1.0)
        if self.magnitude is None:
            raise ValueError("magnitude: required")
        validate_fault(self)

    @property
    def channel(self) -> str:
        return f"fault.{self.kind}.{self.lane}"

    def active(self, t: float) -> bool:
        """True from onset until the end of its duration (if any)."""
        return self.onset <= t and (self.duration is None or t < self.onset + self.duration)

    def progress(self, t: float) -> float:
        """Development of an active fault: 0 at onset, 1 once the ramp is over (abrupt: 1)."""
        if self.ramp <= 0.0:
            return 1.0
        return min(1.0, max(0.0, (t - self.onset) / self.ramp))

    def value(self, t: float) -> float | None:
        """Effective magnitude at t, or None while the fault is not active."""
        if not self.active(t):
            return None
        k = FAULT_KINDS[self.kind]
        if math.isnan(k.neutral):
            return self.magnitude
        return k.neutral + (self.magnitude - k.neutral) * self.progress(t)


def validate_fault(f: Fault) -> None:
    """Raise ValueError with the field and the problem."""
    k = FAULT_KINDS.get(f.kind)
    if k is None:
        raise ValueError(f"kind: unknown fault kind {f.kind!r}; known: {', '.join(FAULT_KINDS)}")
    if not isinstance(f.lane, int) or isinstance(f.lane, bool):
        raise ValueError(f"lane: must be an integer, got {f.lane!r}")
    if k.lanes == 0 and f.lane != 0:
        raise ValueError(f"lane: {f.kind} is not per lane; use lane 0 or omit it")
    if k.lanes and not (0 <= f.lane <= k.lanes):
        raise ValueError(f"lane: {f.kind} has lanes 1..{k.lanes} (0 = all), got {f.lane}")
    for name in ("magnitude", "onset", "ramp"):
        v = getattr(f, name)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ValueError(f"{name}: must be a finite number, got {v!r}")
    if not (k.low <= f.magnitude <= k.high):
        raise ValueError(f"magnitude: {f.kind} accepts [{k.low:g}, {k.high:g}] {k.unit}, got {f.magnitude:g}")
    if f.kind == "sensor_hard" and f.magnitude not in (0.0, 10.0, -10.0):
        raise ValueError(f"magnitude: sensor_hard is stuck at 0, +10 or -10 V, got {f.magnitude:g}")
    if f.onset < 0.0:
        raise ValueError(f"onset: must be >= 0 s, got {f.onset:g}")
    if f.ramp < 0.0:
        raise ValueError(f"ramp: must be >= 0 s, got {f.ramp:g}")
    if f.ramp > 0.0 and not k.ramp_allowed:
        raise ValueError(f"ramp: {f.kind} is a hard fault and cannot be incipient (ramp must be 0)")
    if f.duration is not None and (not isinstance(f.duration, (int, float)) or not f.duration > 0.0):
        raise ValueError(f"duration: must be > 0 s or omitted (permanent), got {f.duration!r}")


@dataclass(frozen=True)
class CoilTemperatureDrift:
    """Healthy coil heating: ``R_Cj = R_Cj0*(1 + alpha*dT(t))``, dT rising linearly over ``duration``.

    Not a fault: a diagnoser must not raise one for it.
    """

    delta_kelvin: float
    onset: float = 0.0
    duration: float = 60.0
    coils: tuple[int, ...] = (1, 2, 3, 4)
    coefficient: float = COPPER_TEMPERATURE_COEFFICIENT

    def __post_init__(self) -> None:
        if not math.isfinite(self.delta_kelvin) or abs(self.delta_kelvin) > 200.0:
            raise ValueError(f"delta_kelvin: must be within +-200 K, got {self.delta_kelvin!r}")
        if self.onset < 0.0:
            raise ValueError(f"onset: must be >= 0 s, got {self.onset:g}")
        if not self.duration > 0.0:
            raise ValueError(f"duration: must be > 0 s, got {self.duration!r}")
        if not self.coils or any(c not in (1, 2, 3, 4) for c in self.coils):
            raise ValueError(f"coils: must list coils among 1..4, got {self.coils!r}")

    def temperature_rise(self, t: float) -> float:
        if t <= self.onset:
            return 0.0
        return self.delta_kelvin * min(1.0, (t - self.onset) / self.duration)


@dataclass
class SignalFaults:
    """Additive signal faults per lane, produced by :func:`apply`."""

    coil_voltage: np.ndarray = field(default_factory=lambda: np.zeros(COILS))
    current_offset: np.ndarray = field(default_factory=lambda: np.zeros(COILS))
    spool_offset: np.ndarray = field(default_factory=lambda: np.zeros(COILS))
    stuck: np.ndarray = field(default_factory=lambda: np.full(COILS, np.nan))


def _lanes(f: Fault, n: int) -> range:
    return range(n) if f.lane == 0 else range(f.lane - 1, f.lane)


_R = DDV.idx("coil_resistance_1")
_BIAS = DDV.idx("sensor_bias_1")
_SCALE = DDV.idx("sensor_scale_1")
_FC = DDV.idx("coulomb_friction")
_DV = DDV.idx("viscous_damping")
_KL = CYLINDER.idx("inner_leakage")
_OVL = CYLINDER.idx("overlap_1")


def apply(base: PlantParameters, faults: list[Fault], drifts: list[CoilTemperatureDrift], t: float
          ) -> tuple[PlantParameters, SignalFaults, dict[str, float]]:
    """True plant parameters and signal faults at time t; also the active faults' effective values."""
    p = base.copy()
    sig = SignalFaults()
    active: dict[str, float] = {}
    for d in drifts:
        dT = d.temperature_rise(t)
        for c in d.coils:
            p.ddv[_R + c - 1] *= 1.0 + d.coefficient * dT
    broken = []
    for f in faults:
        v = f.value(t)
        if v is None:
            continue
        active[f.channel] = v
        k = f.kind
        if k in ("coil_short", "coil_resistance", "coil_break", "coil_voltage", "current_sensor",
                 "sensor_bias", "sensor_scale", "sensor_hard", "spool_sensor"):
            for j in _lanes(f, COILS):
                if k == "coil_short":
                    p.ddv[_R + j] *= 1.0 - v
                elif k == "coil_resistance":
                    p.ddv[_R + j] *= 1.0 + v
                elif k == "coil_break":
                    if v > 0.0:
                        broken.append(j)
                elif k == "coil_voltage":
                    sig.coil_voltage[j] += v
                elif k == "current_sensor":
                    sig.current_offset[j] += v
                elif k == "sensor_bias":
                    p.ddv[_BIAS + j] += v
                elif k == "sensor_scale":
                    p.ddv[_SCALE + j] *= 1.0 + v
                elif k == "sensor_hard":
                    sig.stuck[j] = v
                else:  # spool_sensor
                    sig.spool_offset[j] += v
        elif k == "valve_friction":
            p.ddv[_FC] *= v
        elif k == "damping":
            p.ddv[_DV] *= 1.0 + v
        elif k == "inner_leakage":
            for j in _lanes(f, HYDRAULIC_SYSTEMS):
                p.cylinders[j][_KL] *= v
        elif k == "edge_wear":
            for j in _lanes(f, HYDRAULIC_SYSTEMS):
                p.cylinders[j][_OVL:_OVL + 4] -= v
    for j in broken:
        p.ddv[_R + j] = OPEN_CIRCUIT_RESISTANCE
    return p, sig, active
