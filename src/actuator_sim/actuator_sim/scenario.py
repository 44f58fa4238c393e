"""Scenario files (YAML): profile, duration, seed, rate, faults, drifts, parameter overrides.

Format (README "Scenario files")::

    name: bias_demo            # optional, default: file stem
    duration: 20.0             # s, > 0
    rate: 1000                 # Hz, output sample rate (10..20000)
    seed: 1                    # integer, seeds noise and pilot demands
    substeps: 2                # optional, integrator steps per sample (1..50)
    profile:                   # one segment or a list of them (repeats when shorter than duration)
      - {type: pilot, duration: 10, amplitude: 0.01, bandwidth: 2.0, mean_interval: 0.6}
      - {type: hold, duration: 10, value: 0.0}
    faults:
      - {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 5.0, ramp: 0.0, duration: 1.0}
    drifts:
      - {kind: coil_temperature, delta_kelvin: 40, onset: 0, duration: 60, coils: [1, 2, 3, 4]}
    parameters:                # optional overrides of the reference set, by name
      ddv: {coulomb_friction: 5.0}
      cylinder: {inner_leakage: 1.0e-13}   # both systems; cylinder1/cylinder2 for one
      ram: {external_force: 0.0}

Invalid files are refused with a :class:`ScenarioError` naming the field and the problem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .faults import FAULT_KINDS, CoilTemperatureDrift, Fault
from .parameters import CYLINDER, DDV, HYDRAULIC_SYSTEMS, RAM
from .plant import PlantParameters
from .profiles import Segment, make_segment

TOP_FIELDS = {"name", "duration", "rate", "seed", "substeps", "profile", "faults", "drifts", "parameters"}


class ScenarioError(ValueError):
    """A scenario file or mapping that cannot be used; the message names the field."""


@dataclass
class Scenario:
    name: str = "scenario"
    duration: float = 10.0
    rate: float = 1000.0
    seed: int = 0
    substeps: int = 2
    profile: list[Segment] = field(default_factory=lambda: [make_segment({"type": "pilot"})])
    faults: list[Fault] = field(default_factory=list)
    drifts: list[CoilTemperatureDrift] = field(default_factory=list)
    parameters: PlantParameters = field(default_factory=PlantParameters)

    @property
    def samples(self) -> int:
        return int(round(self.duration * self.rate))


def _number(d: dict, key: str, where: str, default=None, integer: bool = False, low=None, high=None):
    v = d.get(key, default)
    if v is None:
        raise ScenarioError(f"{where}{key}: required")
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (isinstance(v, float) and not math.isfinite(v)):
        raise ScenarioError(f"{where}{key}: must be a {'whole ' if integer else ''}number, got {v!r}")
    if integer and int(v) != v:
        raise ScenarioError(f"{where}{key}: must be an integer, got {v!r}")
    if (low is not None and v < low) or (high is not None and v > high):
        raise ScenarioError(f"{where}{key}: {v!r} outside [{low}, {high}]")
    return int(v) if integer else float(v)


def _lane(v, kind: str, where: str) -> int:
    if v in (None, "all"):
        return 0
    if isinstance(v, bool) or not isinstance(v, int):
        raise ScenarioError(f"{where}lane: must be an integer lane or 'all', got {v!r}")
    return v


def from_mapping(data: dict, name: str = "scenario") -> Scenario:
    """Build and validate a scenario from a parsed YAML mapping."""
    if not isinstance(data, dict):
        raise ScenarioError(f"scenario must be a mapping at top level, got {type(data).__name__}")
    unknown = set(data) - TOP_FIELDS
    if unknown:
        raise ScenarioError(f"unknown top-level field(s) {sorted(unknown)}; allowed: {', '.join(sorted(TOP_FIELDS))}")
    sc = Scenario(name=str(data.get("name", name)))
    sc.duration = _number(data, "duration", "", 10.0, low=1e-3, high=86400.0)
    sc.rate = _number(data, "rate", "", 1000.0, low=10.0, high=20000.0)
    sc.seed = _number(data, "seed", "", 0, integer=True, low=0)
    sc.substeps = _number(data, "substeps", "", 2, integer=True, low=1, high=50)
    prof = data.get("profile", {"type": "pilot"})
    if isinstance(prof, dict):
        prof = [prof]
    if not isinstance(prof, list) or not prof:
        raise ScenarioError("profile: must be a segment mapping or a non-empty list of them")
    try:
        sc.profile = [make_segment(s, f"profile[{k}]") for k, s in enumerate(prof)]
    except ValueError as e:
        raise ScenarioError(str(e)) from None
    faults = data.get("faults") or []
    if not isinstance(faults, list):
        raise ScenarioError("faults: must be a list")
    for k, f in enumerate(faults):
        where = f"faults[{k}]."
        if not isinstance(f, dict):
            raise ScenarioError(f"faults[{k}]: must be a mapping")
        extra = set(f) - {"kind", "lane", "magnitude", "onset", "ramp", "duration"}
        if extra:
            raise ScenarioError(f"{where[:-1]}: unknown field(s) {sorted(extra)}")
        kind = f.get("kind")
        if kind not in FAULT_KINDS:
            raise ScenarioError(f"{where}kind: unknown fault kind {kind!r}; known: {', '.join(FAULT_KINDS)}")
        try:
            dur = f.get("duration")
            sc.faults.append(Fault(
                kind=kind, lane=_lane(f.get("lane"), kind, where),
                magnitude=_number(f, "magnitude", where, 1.0 if kind == "coil_break" else None),
                onset=_number(f, "onset", where, 0.0), ramp=_number(f, "ramp", where, 0.0),
                duration=None if dur is None else _number(f, "duration", where)))
        except ScenarioError:
            raise
        except ValueError as e:
            raise ScenarioError(f"{where}{e}") from None
        if sc.faults[-1].onset >= sc.duration:
            raise ScenarioError(f"{where}onset: {sc.faults[-1].onset:g} s is not before the end of the run "
                                f"(duration {sc.duration:g} s): the fault would never act")
    drifts = data.get("drifts") or []
    if not isinstance(drifts, list):
        raise ScenarioError("drifts: must be a list")
    for k, d in enumerate(drifts):
        where = f"drifts[{k}]."
        if not isinstance(d, dict) or d.get("kind") != "coil_temperature":
            raise ScenarioError(f"{where}kind: the only drift kind is coil_temperature")
        extra = set(d) - {"kind", "delta_kelvin", "onset", "duration", "coils", "coefficient"}
        if extra:
            raise ScenarioError(f"{where[:-1]}: unknown field(s) {sorted(extra)}")
        coils = d.get("coils", [1, 2, 3, 4])
        if not isinstance(coils, list):
            raise ScenarioError(f"{where}coils: must be a list of coil numbers")
        try:
            sc.drifts.append(CoilTemperatureDrift(
                delta_kelvin=_number(d, "delta_kelvin", where), onset=_number(d, "onset", where, 0.0),
                duration=_number(d, "duration", where, 60.0), coils=tuple(coils),
                coefficient=_number(d, "coefficient", where, 0.004, low=0.0, high=0.1)))
        except ScenarioError:
            raise
        except ValueError as e:
            raise ScenarioError(f"{where}{e}") from None
    sc.parameters = _parameters(data.get("parameters") or {})
    return sc


def _parameters(over: dict) -> PlantParameters:
    if not isinstance(over, dict):
        raise ScenarioError("parameters: must be a mapping with keys ddv, cylinder, cylinder1, cylinder2, ram")
    allowed = {"ddv", "cylinder", "ram"} | {f"cylinder{j}" for j in range(1, HYDRAULIC_SYSTEMS + 1)}
    extra = set(over) - allowed
    if extra:
        raise ScenarioError(f"parameters: unknown group(s) {sorted(extra)}; allowed: {', '.join(sorted(allowed))}")
    p = PlantParameters()

    def put(vec, pset, values, where):
        if not isinstance(values, dict):
            raise ScenarioError(f"{where}: must be a mapping of parameter name to value")
        for n in values:
            if n not in pset.index:
                raise ScenarioError(f"{where}.{n}: unknown parameter; known: {', '.join(pset.names)}")
            vec[pset.index[n]] = _number(values, n, f"{where}.")
        try:
            pset.validate(vec)
        except ValueError as e:
            raise ScenarioError(f"{where}: {e}") from None

    put(p.ddv, DDV, over.get("ddv", {}), "parameters.ddv")
    for j, c in enumerate(p.cylinders, start=1):
        put(c, CYLINDER, over.get("cylinder", {}), "parameters.cylinder")
        put(c, CYLINDER, over.get(f"cylinder{j}", {}), f"parameters.cylinder{j}")
    put(p.ram, RAM, over.get("ram", {}), "parameters.ram")
    return p


def load(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file {path} does not exist")
    try:
        data = yaml.safe_load(path.read_bytes().decode("utf-8"))
    except OSError as e:
        raise ScenarioError(f"scenario file {path}: cannot be read ({e.strerror or e})") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"scenario file {path}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except yaml.YAMLError as e:
        raise ScenarioError(f"{path}: not valid YAML: {e}") from None
    try:
        return from_mapping(data, name=path.stem)
    except ScenarioError as e:
        raise ScenarioError(f"{path}: {e}") from None
