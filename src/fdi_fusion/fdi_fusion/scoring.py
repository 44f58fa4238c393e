"""Decisions against the truth: which fault was there, was it detected and isolated, how fast,
how large — for ``fdi_analyze`` (truth from a bag's /actuator/ground_truth) and
``fdi_evaluate`` (truth from the scenario and the simulator).

A true fault is *detected* when any decision is made after its onset, *isolated* when a decision
names its component (:func:`expected_component`), *classified* when that decision's final class
is one of the classes that produce its kind (``catalog.FAULT_CLASSES[..].sim_kinds``). A
decision on a component no true fault explains is a *false decision*.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass

from actuator_sim.parameters import DDV

from .catalog import FAULT_CLASSES
from .fusion import Decision

_SKF0 = float(DDV.default()[DDV.idx("sensor_scale_1")])  # V/m: an f_yx in m is reported in V


@dataclass(frozen=True)
class TrueFault:
    kind: str
    lane: int
    onset: float  # s of sample time
    magnitude: float  # the fault's own magnitude (actuator_sim unit)
    ramp: float = 0.0

    @property
    def component(self) -> str:
        return expected_component(self.kind, self.lane)

    @property
    def classes(self) -> tuple[str, ...]:
        return tuple(c.name for c in FAULT_CLASSES.values() if self.kind in c.sim_kinds)


def expected_component(kind: str, lane: int) -> str:
    """The monitored component an actuator_sim fault kind on a lane is a fault of: the component
    family of the catalog's classes that the kind produces, with the lane (the valve has none)."""
    families = {c.component for c in FAULT_CLASSES.values() if kind in c.sim_kinds}
    if len(families) != 1:
        raise ValueError(f"no component for fault kind {kind!r}")
    family = families.pop()
    return family if family == "valve" else f"{family}{lane}"


def faults_from_scenario(mapping: Mapping) -> list[TrueFault]:
    """The faults of an actuator_sim scenario mapping (coil_break's default magnitude 1)."""
    return [TrueFault(f["kind"], int(f.get("lane", 0)), float(f.get("onset", 0.0)),
                      float(f.get("magnitude", 1.0)), float(f.get("ramp", 0.0)))
            for f in mapping.get("faults") or []]


def faults_from_ground_truth(frames: Iterable[tuple[float, Mapping[str, float]]]) -> list[TrueFault]:
    """The faults seen in /actuator/ground_truth frames ``(t, {channel: value})``: each
    ``fault.<kind>.<lane>`` channel from its first appearance (onset), with its last value."""
    first: dict[str, float] = {}
    last: dict[str, float] = {}
    for t, values in frames:
        for name, v in values.items():
            if name.startswith("fault."):
                first.setdefault(name, t)
                last[name] = float(v)
    out = []
    for name, onset in sorted(first.items(), key=lambda kv: kv[1]):
        _, kind, lane = name.split(".")
        out.append(TrueFault(kind, int(lane), onset, last[name]))
    return out


def true_magnitude(fault: TrueFault, truth: Mapping[str, float]) -> float:
    """The fault's size in the unit its decision reports (catalog): a true parameter where the
    class is a parameter (R in ohm, F_C, D_vis, K_Li, mean overlap), else the fault's own value
    (V, A, relative scale); NaN where there is no finite one (an open coil)."""
    k, j = fault.kind, fault.lane
    if k in ("coil_short", "coil_resistance"):  # lane 0 (every coil): coil 1 stands for them
        return float(truth.get(f"ddv.coil_resistance_{j or 1}", math.nan))
    if k == "coil_break":
        return math.nan
    if k == "spool_sensor":
        return fault.magnitude * _SKF0
    if k == "valve_friction":
        return float(truth.get("ddv.coulomb_friction", math.nan))
    if k == "damping":
        return float(truth.get("ddv.viscous_damping", math.nan))
    if k == "inner_leakage":
        return float(truth.get(f"cyl{j}.inner_leakage", math.nan))
    if k == "edge_wear":
        ov = [truth.get(f"cyl{j}.overlap_{e}", math.nan) for e in range(1, 5)]
        return float(sum(ov) / 4.0)
    return fault.magnitude


@dataclass
class FaultResult:
    kind: str
    lane: int
    onset: float
    magnitude: float
    ramp: float
    component: str
    detected: bool = False
    isolated: bool = False  # a decision names the component
    classified: bool = False  # ... with one of the right classes
    decided_class: str = ""
    detection_delay: float = math.nan  # s from the onset to the first decision (any component)
    isolation_delay: float = math.nan  # s from the onset to the decision on the component
    # s from the onset to the decision's final class first named, when that class is right (a
    # provisional class may come before it; a right class refined into another right one counts
    # from the later)
    classification_delay: float = math.nan
    true_value: float = math.nan
    estimated_value: float = math.nan
    magnitude_error: float = math.nan  # relative (absolute where the true value is 0)
    methods: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


def score(faults: list[TrueFault], decisions: Mapping[str, Decision], truth: Mapping[str, float],
          timeline: list[tuple[float, str, str]]) -> tuple[list[FaultResult], list[dict]]:
    """Per true fault its result; and the false decisions (component, class, time)."""
    results = []
    explained: set[str] = set()
    for f in faults:
        r = FaultResult(f.kind, f.lane, f.onset, f.magnitude, f.ramp, f.component)
        after = [d for d in decisions.values() if d.isolated_at >= f.onset]
        if after:
            r.detected = True
            r.detection_delay = min(d.detected_at for d in after) - f.onset
        d = decisions.get(f.component)
        if d is not None and d.isolated_at >= f.onset:
            explained.add(f.component)
            r.isolated, r.decided_class, r.methods = True, d.fault_class, d.methods
            r.classified = d.fault_class in f.classes
            r.isolation_delay = d.isolated_at - f.onset
            if r.classified:
                r.classification_delay = d.classified_at - f.onset
            r.true_value, r.estimated_value = true_magnitude(f, truth), d.magnitude
            if r.classified and math.isfinite(r.true_value) and math.isfinite(d.magnitude):
                r.magnitude_error = (abs(d.magnitude - r.true_value) / abs(r.true_value) if r.true_value
                                     else abs(d.magnitude))
        results.append(r)
    false: dict[str, dict] = {}  # component -> its first decision
    for t, c, _ in timeline:
        if c not in explained and c in decisions:
            false.setdefault(c, {"component": c, "class": decisions[c].fault_class, "at": t})
    return results, list(false.values())
