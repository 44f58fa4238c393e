"""Node parameters without ROS: their specification, their values from the config YAML files,
and the checks (shared by the nodes, :mod:`actuator_sim.ros.params`, and the offline tools).

A node's parameters are a list of :class:`Param` in a ROS-free ``settings`` module of its
package; the node declares them (``ros_params.declare``), and the offline pipeline resolves the
same values without ROS (:func:`resolve`): code default < the package's ``config/<file>`` <
a user's ``--params-file`` (the ROS 2 format: ``<node>: ros__parameters: ...``). So a parameter
set for a live run reaches the offline analysis of its recording unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml


@dataclass(frozen=True)
class Param:
    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    read_only: bool = False
    choices: tuple[str, ...] | None = None


def config_path(package: str, filename: str) -> Path | None:
    """``<package>/config/<filename>`` beside the package's source (when run from the source
    tree), else the installed ``share/<package>/config/<filename>``; None when neither exists."""
    import importlib.util
    spec = importlib.util.find_spec(package)
    if spec is not None and spec.origin:
        here = Path(spec.origin).resolve().parents[1] / "config" / filename
        if here.is_file():
            return here
    try:
        from ament_index_python.packages import get_package_share_directory
        path = Path(get_package_share_directory(package)) / "config" / filename
    except Exception:
        return None
    return path if path.is_file() else None


def node_section(data: dict, node_name: str, wildcard: bool = True) -> dict[str, Any]:
    """Flattened ``ros__parameters`` of ``/**`` (unless not ``wildcard``) and of ``node_name`` in
    a parameter file's mapping."""
    out: dict[str, Any] = {}
    for key in (("/**",) if wildcard else ()) + (node_name, f"/{node_name}"):
        section = (data.get(key) or {}).get("ros__parameters") or {}
        if not isinstance(section, dict):
            raise ValueError(f"{key}: ros__parameters must be a mapping")
        out.update(_flatten(section))
    return out


def read_params_file(path: str | Path, node_name: str, wildcard: bool = True) -> dict[str, Any]:
    """One node's values in a ROS 2 parameter file (``wildcard``: with the ``/**`` section);
    ValueError naming the file when unreadable."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise ValueError(f"{path}: cannot read the parameter file ({e.__class__.__name__}: {e})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a parameter file maps node names to ros__parameters")
    try:
        return node_section(data, node_name, wildcard)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


def config_defaults(package: str, filename: str, node_name: str) -> dict[str, Any]:
    """Flattened ``ros__parameters`` of ``/**`` and of ``node_name`` in the installed config file."""
    path = config_path(package, filename)
    return {} if path is None else read_params_file(path, node_name)


def _flatten(d: dict, prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, name + "."))
        else:
            out[name] = v
    return out


def check(p: Param, value: Any) -> str | None:
    """Project-level validation beyond rclpy's ranges; returns a reason or None."""
    if p.choices and value not in p.choices:
        return f"{p.name}: {value!r} is not one of {', '.join(p.choices)}"
    if isinstance(value, float) and not math.isfinite(value):
        return f"{p.name}: must be finite, got {value}"
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if (p.low is not None and value < p.low) or (p.high is not None and value > p.high):
            return f"{p.name}: {value} outside [{p.low}, {p.high}]"
    return None


def _typed(p: Param, value: Any) -> Any:
    """``value`` in the type of the default (as the nodes declare it), or ValueError."""
    d = p.default
    if isinstance(d, bool):
        ok = isinstance(value, bool)
    elif isinstance(d, int):
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif isinstance(d, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        value = float(value) if ok else value
    elif isinstance(d, str):
        ok = isinstance(value, str)
    elif isinstance(d, list):
        ok = isinstance(value, list)
        if ok and d and isinstance(d[0], float):
            ok = all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)
            value = [float(x) for x in value] if ok else value
    else:
        ok = True
    if not ok:
        raise ValueError(f"parameter {p.name}: expected {type(d).__name__}, got {value!r}")
    return value


def resolve(params: Sequence[Param], *layers: dict[str, Any], node_name: str = "") -> dict[str, Any]:
    """Every parameter's value: its default, overridden by each layer in turn (config file, then
    the user's file). Unknown names and invalid values raise ValueError with the reason."""
    spec = {p.name: p for p in params}
    values = {p.name: p.default for p in params}
    for layer in layers:
        unknown = sorted(set(layer) - set(spec))
        if unknown:
            where = f" of {node_name}" if node_name else ""
            raise ValueError(f"unknown parameter(s){where}: {', '.join(unknown)}")
        for name, value in layer.items():
            values[name] = _typed(spec[name], value)
    for p in params:
        reason = check(p, values[p.name])
        if reason:
            raise ValueError(f"parameter {reason}")
    return values
