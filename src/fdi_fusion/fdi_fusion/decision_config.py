"""The decision configuration: every number the decisions use, in one YAML file.

``config/decision.yaml`` of this package holds each value with the reason for it, in two
sections: ``evidence`` (:class:`fdi_fusion.evidence.EvidenceOptions`) and ``fusion`` (the decision
numbers of :class:`fdi_fusion.fusion.FusionOptions`). The options' defaults are read from it
(:func:`packaged`), so no number of the decisions lives in code. fusion_node declares each as a
read-only parameter ``decision.<section>.<name>`` with that default (fdi_fusion.settings), and
the offline pipeline resolves the same parameters, so a value set for a live run (a
``--params-file``, ``-p``) reaches the offline analysis of its recording. This module holds what
the file cannot: each number's type, range and unit.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from actuator_sim.channels import EKF_FILTERS
from actuator_sim.param_spec import config_path

FILE = ("fdi_fusion", "decision.yaml")


@dataclass(frozen=True)
class Number:
    """One number of the decision configuration: its range (inclusive) and unit."""

    low: float
    high: float
    unit: str
    integer: bool = False
    per_filter: bool = False  # a mapping filter -> value, one per EKF filter (ddv, cyl1, cyl2)
    odd: bool = False

    def check(self, where: str, value: Any) -> Any:
        """The value, converted; ValueError naming ``where`` and the reason otherwise."""
        if self.per_filter:
            if not isinstance(value, dict) or set(value) != set(EKF_FILTERS):
                raise ValueError(f"{where}: expected a value for each filter ({', '.join(EKF_FILTERS)}), "
                                 f"got {value!r}")
            return {f: Number(self.low, self.high, self.unit).check(f"{where}.{f}", value[f]) for f in EKF_FILTERS}
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{where}: expected a number, got {value!r}")
        if self.integer and value != int(value):
            raise ValueError(f"{where}: expected an integer, got {value!r}")
        if not math.isfinite(value) or not self.low <= value <= self.high:
            raise ValueError(f"{where}: {value!r} outside [{self.low:g}, {self.high:g}] {self.unit}".rstrip())
        if self.odd and int(value) % 2 == 0:
            raise ValueError(f"{where}: must be odd (a median of that many frames), got {value!r}")
        return int(value) if self.integer else float(value)


_P, _S, _REL = Number(1e-15, 0.1, "per evaluation"), Number(0.0, 60.0, "s"), Number(0.0, 100.0, "x nominal")
SPEC: dict[str, dict[str, Number]] = {
    "evidence": {
        "parameter_false_alarm": _P, "nis_false_alarm": _P,
        "nis_fast_frames": Number(1, 99, "frames", integer=True, odd=True),
        "nis_fast_release": _S, "ekf_confirm": _S, "cylinder_confirm": _S, "parity_confirm": _S, "release": _S,
        "min_support": Number(0.0, 1.0, ""),
        "coil_low": Number(0.0, 1.0, "x R0"), "coil_high": Number(1.0, 100.0, "x R0"),
        "coil_break": Number(1.0, 1e6, "x R0"),
        "sensor_bias_band": Number(0.0, 10.0, "V"), "sensor_hard_band": Number(0.0, 20.0, "V"),
        "sensor_scale_band": Number(0.0, 1.0, "relative"),
        "friction_high": _REL, "damping_high": _REL, "leakage_high": Number(1.0, 1e6, "x K_Li0"),
        "overlap_low": Number(0.0, 1.0, "x y0"),
        "fit_confirm": _S, "fit_min_spread": Number(0.0, 20.0, "V"), "stuck_slope": Number(0.0, 1.0, ""),
        "fit_max_residual": Number(0.0, 20.0, "V rms"), "spool_offset_min": Number(0.0, 20.0, "V"),
        "coil_share_min_current": Number(0.0, 10.0, "A"), "coil_open_current": Number(0.0, 10.0, "A"),
        "coil_open_transition": _S, "coil_open_spread": Number(0.0, 10.0, "A"),
        "coil_fit_false_alarm": _P, "coil_fit_confirm": _S, "coil_offset_band": Number(0.0, 10.0, "A"),
    },
    "fusion": {
        "min_excitation": Number(0.0, 1.0, "support"),
        "excitation_threshold": Number(0.0, 1e3, "V or m", per_filter=True),
        "shift_min": Number(0.0, 10.0, "relative"),
        "isolation_delay": Number(0.0, 10.0, "s"), "ekf_isolation_delay": Number(0.0, 10.0, "s"),
        "coil_isolation_delay": Number(0.0, 10.0, "s"), "ekf_settle": Number(0.0, 600.0, "s"),
        "ekf_warmup": Number(0.0, 600.0, "s", per_filter=True),
    },
}


def _load(path: Path) -> dict:
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise ValueError(f"{path}: cannot read the decision configuration: {e}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a decision configuration maps sections (evidence, fusion) to numbers")
    return data


def _checked(data: dict, path: Path | str) -> dict[str, dict[str, Any]]:
    unknown = sorted(set(data) - set(SPEC))
    if unknown:
        raise ValueError(f"{path}: unknown section(s) {', '.join(unknown)}; known: {', '.join(SPEC)}")
    out: dict[str, dict[str, Any]] = {}
    for section, numbers in SPEC.items():
        given = data.get(section) or {}
        if not isinstance(given, dict):
            raise ValueError(f"{path}: {section}: expected a mapping of names to numbers")
        unknown = sorted(set(given) - set(numbers))
        if unknown:
            raise ValueError(f"{path}: unknown name(s) in {section}: {', '.join(unknown)}")
        missing = sorted(set(numbers) - set(given))
        if missing:
            raise ValueError(f"{path}: {section} lacks {', '.join(missing)}")
        out[section] = {k: numbers[k].check(f"{path}: {section}.{k}", v) for k, v in given.items()}
    return out


@functools.cache
def packaged() -> dict[str, dict[str, Any]]:
    """The package's decision configuration (every number), checked; the options' defaults."""
    path = config_path(*FILE)
    if path is None:
        raise FileNotFoundError(f"the package's decision configuration {'/config/'.join(FILE)} is not installed")
    return check_file(path)


def check_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """A decision configuration file read and checked as the package's is (every name, typed, in
    range): ValueError with the reason otherwise."""
    return _checked(_load(Path(path)), path)


def default(section: str, name: str) -> Callable[[], Any]:
    """A ``default_factory`` for the option ``name`` of ``section``: its value in the package's
    file (a mapping copied, so that no two options share it)."""
    if name not in SPEC[section]:
        raise KeyError(f"the decision configuration has no {section}.{name}")

    def factory() -> Any:
        value = packaged()[section][name]
        return dict(value) if isinstance(value, dict) else value

    return factory


def option(section: str, name: str) -> Any:
    """A dataclass field whose default is the option ``name`` of ``section`` in the package's file."""
    return field(default_factory=default(section, name))
