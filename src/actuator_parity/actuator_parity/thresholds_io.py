"""Thresholds file (YAML) of the residual generator: written by ``parity_report calibrate``.

Format::

    false_alarm_probability: 1.0e-07   # per sample and statistic
    calibration: {scenario: healthy pilot, seed: 101, duration: 120.0, date: 2026-12-13}
    thresholds:
      primary.u_independent: {mean: 0.52, variance: 2.3}
"""

from __future__ import annotations

from pathlib import Path

import yaml

from .evaluation import Threshold


def load(path: str | Path) -> tuple[dict[str, Threshold], dict]:
    """Thresholds by residual name and the file's metadata; a clear error for a bad file."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as e:
        raise ValueError(f"cannot read thresholds file {path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise ValueError(f"thresholds file {path} is not valid YAML: {e}") from None
    if not isinstance(data, dict) or not isinstance(data.get("thresholds"), dict):
        raise ValueError(f"thresholds file {path} has no 'thresholds' mapping")
    out = {}
    for name, v in data["thresholds"].items():
        try:
            t = Threshold(float(v["mean"]), float(v["variance"]))
        except (TypeError, KeyError, ValueError):
            raise ValueError(f"thresholds file {path}: entry {name!r} needs numeric 'mean' and 'variance'") from None
        if not (t.mean_limit > 0 and t.variance_limit > 0):
            raise ValueError(f"thresholds file {path}: entry {name!r} must be positive")
        out[str(name)] = t
    meta = {k: v for k, v in data.items() if k != "thresholds"}
    return out, meta


def dump(path: str | Path, thresholds: dict[str, Threshold], meta: dict) -> None:
    rows = {n: {"mean": float(f"{t.mean_limit:.6g}"), "variance": float(f"{t.variance_limit:.6g}")}
            for n, t in thresholds.items()}
    body = {**meta, "thresholds": rows}
    Path(path).write_text("# Residual alarm limits from healthy data (parity_report calibrate); see docs/parity.md.\n"
                          + yaml.safe_dump(body, sort_keys=False))


def default_thresholds_path(source: bool = False) -> Path:
    """``config/parity_thresholds.yaml``: the installed share directory when ROS is set up, else
    (or with ``source``) the package's source tree."""
    here = Path(__file__).resolve().parents[1] / "config" / "parity_thresholds.yaml"
    if source or here.exists():
        return here
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory("actuator_parity")) / "config" / "parity_thresholds.yaml"
    except Exception:  # no ament index: the source tree is the only place
        return here
