"""Typed symptoms: what one test of the evidence says, about which parameter or residual.

A :class:`Symptom` is an immutable key made of what it means: the method that tests it (EKF or
parity space), the EKF filter or parity residual it reads, the physical parameter it tests (a
name of :data:`actuator_sim.parameters.DDV` or ``CYLINDER``) where there is one, the condition it
tests and the lane. Code asks for symptoms by meaning (:func:`coil`, :func:`lvdt_bias`, :func:`residual` ...)
and reads their fields; nothing parses a name. ``label`` is the short name that logs, decisions
(``/fdi/decisions``' evidence), summaries and docs print (``E.R2.low``, ``P.f_R``): made here,
once, from the fields.

Beside the symptoms, the two evidence levels a decision's magnitude can come from
(:class:`SecondaryLevel`, :class:`SpoolOffset`); a row's ``magnitude_from`` lists symptoms (their
last value) and levels.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from actuator_sim.channels import EKF_FILTERS
from actuator_sim.parameters import COILS, CYLINDER, DDV, HYDRAULIC_SYSTEMS

DDV_FILTER = EKF_FILTERS[0]
CYLINDER_FILTERS = EKF_FILTERS[1:]  # one per hydraulic system, in system order
assert DDV_FILTER == "ddv" and len(CYLINDER_FILTERS) == HYDRAULIC_SYSTEMS


class Method(enum.Enum):
    EKF = "ekf"
    PARITY = "parity"


class Condition(enum.Enum):
    """What a symptom's raw test holds (its condition)."""

    LOW = "low"  # an estimate below its healthy band
    HIGH = "high"  # above it
    BREAK = "break"  # a coil resistance above the open-coil band
    BAND = "band"  # an estimate outside its +- band (LVDT bias, scale factor)
    HARD = "hard"  # an LVDT bias outside the hard-fault band (stuck at 0 V or +-10 V)
    NIS = "nis"  # a filter's windowed NIS above its chi-square limit
    NIS_FAST = "nis_fast"  # the median of its last NIS above its limit
    ALARM = "alarm"  # a parity residual's mean or variance test
    FIT_SCALE = "fit_scale"  # a lane's LVDT line fit against the others: slope off 1
    STUCK = "stuck"  # slope near 0: the lane no longer follows the spool
    OFFSET = "offset"  # a lane's LVDT off the median of the others
    OPEN = "open"  # a coil's current share of the others' near 0: the coil carries no current
    SHIFT = "shift"  # derived: the lane whose coil resistance estimate moved most
    CONSISTENT = "consistent"  # derived: R out of band while the DDV filter explains the data
    IDENTIFIED = "identified"  # derived: the valve's friction and damping identified inside their bands


# the parameter (or derived estimate) each EKF test reads -> its short name in labels
_SHORT = {"coil_resistance": "R", "sensor_bias": "Sb", "sensor_scale": "Skf", "coulomb_friction": "F_C",
          "viscous_damping": "D_vis", "inner_leakage": "K_Li", "overlap_mean": "overlap"}
# the parity residuals used as evidence (actuator_parity's names) -> their short name in labels
PARITY_RESIDUALS = {
    "nonlinear.u_independent": "u", "nonlinear.yx_independent": "yx", "nonlinear.yi_independent": "yi",
    **{f"set_of_models.lane{j}": f"lane{j}" for j in range(1, COILS + 1)},
    "secondary.f_R": "f_R", "secondary.f_u": "f_u", "secondary.f_yi": "f_yi",
}
# the parity node's hardware-redundancy outputs
SPOOL_FIT, SPOOL_OFFSET, COIL_SHARE, COIL_FIT = "spool_fit", "spool_offset", "coil_share", "coil_fit"
COIL_LANE_SOURCES = frozenset({COIL_SHARE, COIL_FIT})  # the parity node's evidence from each lane's current
OVERLAP_MEAN = "overlap_mean"  # the mean overlap of the supported edges (fdi_fusion.evidence)
_LANE_TEST = {Condition.FIT_SCALE: "Skf", Condition.STUCK: "stuck", Condition.OFFSET: "offset",
              Condition.OPEN: "open"}  # in labels


@dataclass(frozen=True)
class Symptom:
    method: Method
    condition: Condition
    source: str  # EKF: the filter (ddv, cyl1, cyl2); parity: the residual, spool_fit or spool_offset
    parameter: str = ""  # the parameter the EKF test reads (coil_resistance_2, overlap_mean); "" else
    lane: int = 0  # coil or sensor lane, hydraulic system of a cylinder filter; 0: none
    label: str = field(default="", compare=False)
    _hash: int = field(default=0, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_hash", hash((self.method, self.condition, self.source, self.parameter, self.lane)))
        if not self.label:
            object.__setattr__(self, "label", _label(self))

    def __hash__(self) -> int:  # computed once: symptom sets are built and compared often
        return self._hash

    def __reduce__(self) -> tuple:
        # rebuilt from its fields, not its state: the cached hash of the enums' names differs from
        # one process to the next (string hashing is salted), so an unpickled copy must hash anew
        return Symptom, (self.method, self.condition, self.source, self.parameter, self.lane)

    def __str__(self) -> str:
        return self.label

    @property
    def filter(self) -> str | None:
        """The EKF filter whose estimates the symptom tests (None: a parity symptom)."""
        return self.source if self.method is Method.EKF else None


def _label(s: Symptom) -> str:
    if s.method is Method.PARITY:
        if s.condition is Condition.ALARM:
            return f"P.{PARITY_RESIDUALS[s.source]}"
        if s.source == COIL_FIT:
            return f"P.ifit_{s.condition.value}{s.lane}"
        return f"P.{_LANE_TEST[s.condition]}{s.lane}"
    if s.condition in (Condition.NIS, Condition.NIS_FAST):
        return f"E.{s.source}.{s.condition.value}"
    if s.condition is Condition.IDENTIFIED:
        return "E.valve.identified"
    base = s.parameter.rstrip("0123456789").rstrip("_") if s.lane and s.source == DDV_FILTER else s.parameter
    name = f"{_SHORT[base]}{s.lane}" if s.source == DDV_FILTER and s.lane else _SHORT[base]
    prefix = "E." if s.source == DDV_FILTER else f"E.{s.source}."
    suffix = "" if s.condition is Condition.BAND else f".{s.condition.value}"
    return f"{prefix}{name}{suffix}"


def _check_parameter(filter_name: str, parameter: str) -> None:
    known = DDV.names if filter_name == DDV_FILTER else (*CYLINDER.names, OVERLAP_MEAN)
    if parameter not in known:
        raise ValueError(f"filter {filter_name} has no parameter {parameter!r}")


def _ekf(parameter: str, condition: Condition, lane: int = 0, filter_name: str = DDV_FILTER) -> Symptom:
    _check_parameter(filter_name, parameter)
    return Symptom(Method.EKF, condition, filter_name, parameter, lane)


# -- the symptoms, by meaning ------------------------------------------------------------------
def coil(j: int, condition: Condition) -> Symptom:
    """The DDV filter's test of ``condition`` on coil j's resistance estimate R_C,j (LOW, HIGH, BREAK;
    the derived SHIFT and CONSISTENT)."""
    return _ekf(f"coil_resistance_{j}", condition, j)


def lvdt_bias(j: int, hard: bool = False) -> Symptom:
    """Spool sensor j's bias estimate S_b,j outside its band (``hard``: the hard-fault band)."""
    return _ekf(f"sensor_bias_{j}", Condition.HARD if hard else Condition.BAND, j)


def lvdt_scale(j: int) -> Symptom:
    """Spool sensor j's scale factor estimate Skf_j outside its band."""
    return _ekf(f"sensor_scale_{j}", Condition.BAND, j)


def valve(parameter: str) -> Symptom:
    """A valve parameter estimate above its band (``coulomb_friction``, ``viscous_damping``)."""
    return _ekf(parameter, Condition.HIGH)


# derived (fdi_fusion.fusion): the DDV filter identifies F_C and D_vis, each supported and inside its
# healthy band by z(P_fa) of its sd (Evidence.valve_identified_margin): the valve is healthy
VALVE_IDENTIFIED = Symptom(Method.EKF, Condition.IDENTIFIED, DDV_FILTER)


def cylinder(j: int, parameter: str, condition: Condition) -> Symptom:
    """Hydraulic system j's filter: ``inner_leakage`` HIGH, ``overlap_mean`` LOW."""
    return _ekf(parameter, condition, j, CYLINDER_FILTERS[j - 1])


def nis(filter_name: str, fast: bool = False) -> Symptom:
    """A filter's innovations too large: its windowed NIS, or (``fast``) the median of its last NIS."""
    if filter_name not in EKF_FILTERS:
        raise ValueError(f"unknown filter {filter_name!r}; known: {', '.join(EKF_FILTERS)}")
    lane = 0 if filter_name == DDV_FILTER else CYLINDER_FILTERS.index(filter_name) + 1
    return Symptom(Method.EKF, Condition.NIS_FAST if fast else Condition.NIS, filter_name, "", lane)


def residual(name: str) -> Symptom:
    """The alarm of parity residual ``name`` (a key of :data:`PARITY_RESIDUALS`)."""
    if name not in PARITY_RESIDUALS:
        raise ValueError(f"{name!r} is not a residual used as evidence; known: {', '.join(PARITY_RESIDUALS)}")
    lane = int(name[len("set_of_models.lane"):]) if name.startswith("set_of_models.lane") else 0
    return Symptom(Method.PARITY, Condition.ALARM, name, "", lane)


def lane_residual(j: int) -> Symptom:
    """The alarm of the set-of-models residual of lane j (the residual that does not use lane j)."""
    return residual(f"set_of_models.lane{j}")


def lane_fit(j: int, condition: Condition) -> Symptom:
    """Lane j's LVDT line fit against the others (parity node): FIT_SCALE or STUCK."""
    if condition not in (Condition.FIT_SCALE, Condition.STUCK):
        raise ValueError(f"a line fit tests FIT_SCALE or STUCK, not {condition}")
    return Symptom(Method.PARITY, condition, SPOOL_FIT, "", j)


def lane_offset(j: int) -> Symptom:
    """Lane j's LVDT off the median of the other lanes (parity node)."""
    return Symptom(Method.PARITY, Condition.OFFSET, SPOOL_OFFSET, "", j)


def coil_open(j: int) -> Symptom:
    """Coil j carries (almost) none of the current the other coils carry at the same voltage
    (parity node's coil current shares): an open coil."""
    return Symptom(Method.PARITY, Condition.OPEN, COIL_SHARE, "", j)


# the coil fit's tests, in the order of Evidence.coil_fit_tests and the fit's raw values
COIL_FIT_CONDITIONS = (Condition.HIGH, Condition.LOW, Condition.OFFSET)


def coil_fit(j: int, condition: Condition) -> Symptom:
    """Coil j's current against the other coils' (parity node's coil fit): HIGH, its slope above
    the band (R_j below the others': a short), LOW below it (R_j above: a resistance increase),
    OFFSET its intercept beyond the band (an additive coil voltage or current-sensor fault)."""
    if condition not in COIL_FIT_CONDITIONS:
        raise ValueError(f"a coil fit tests HIGH, LOW or OFFSET, not {condition}")
    return Symptom(Method.PARITY, condition, COIL_FIT, "", j)


# the symptoms the coupling rules name (built once)
DDV_NIS_FAST = nis(DDV_FILTER, fast=True)
DDV_NIS = nis(DDV_FILTER)
U_INDEPENDENT = residual("nonlinear.u_independent")
YX_INDEPENDENT = residual("nonlinear.yx_independent")
YI_INDEPENDENT = residual("nonlinear.yi_independent")
F_R, F_U, F_YI = residual("secondary.f_R"), residual("secondary.f_u"), residual("secondary.f_yi")


# -- magnitude sources that are not symptoms ---------------------------------------------------
@dataclass(frozen=True)
class SecondaryLevel:
    """The level of the parity node's secondary residual of fault ``fault`` (f_R, f_d, f_u,
    f_yi, f_yx): the fault's size seen in the lane means."""

    fault: str

    def __str__(self) -> str:
        return f"level:{self.fault}"


@dataclass(frozen=True)
class SpoolOffset:
    """Lane ``lane``'s LVDT offset against the median of the other lanes (V)."""

    lane: int

    def __str__(self) -> str:
        return f"offset:{self.lane}"


@dataclass(frozen=True)
class CoilSlope:
    """Coil ``lane``'s resistance from its fit's slope: ``R0_j / slope`` (ohm; the other coils
    taken as nominal)."""

    lane: int

    def __str__(self) -> str:
        return f"coil_slope:{self.lane}"


MagnitudeSource = Symptom | SecondaryLevel | SpoolOffset | CoilSlope
