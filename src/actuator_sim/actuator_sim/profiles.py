"""Ram position demand profiles: steps, sine sweeps, pilot-like random demands, quiet holds.

A profile is a list of segments, each ``{type: ..., duration: s, ...}``; the list repeats when the
scenario is longer than it. ``type: topic`` means "take the demand from a ROS topic" and is
resolved by the node (offline it holds the last value, 0 at start).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SEGMENT_FIELDS: dict[str, dict[str, float]] = {
    # type: {field: default}; all lengths in m, frequencies in Hz, times in s
    "hold": {"value": 0.0},
    "step": {"amplitude": 5e-3, "period": 2.0, "offset": 0.0},
    "sine": {"amplitude": 5e-3, "frequency": 1.0, "offset": 0.0},
    "sweep": {"amplitude": 2e-3, "f0": 0.2, "f1": 10.0, "offset": 0.0},
    "pilot": {"amplitude": 1e-2, "bandwidth": 2.0, "mean_interval": 0.6, "offset": 0.0},
    "topic": {},
}
MAX_DEMAND = 22e-3  # m, ram stroke


@dataclass(frozen=True)
class Segment:
    type: str
    duration: float
    args: dict[str, float]


def make_segment(spec: dict, where: str = "profile") -> Segment:
    """Validate one segment mapping; errors name the field."""
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: a segment must be a mapping, got {type(spec).__name__}")
    kind = spec.get("type")
    if kind not in SEGMENT_FIELDS:
        raise ValueError(f"{where}.type: unknown profile type {kind!r}; known: {', '.join(SEGMENT_FIELDS)}")
    fields = SEGMENT_FIELDS[kind]
    extra = set(spec) - set(fields) - {"type", "duration"}
    if extra:
        raise ValueError(f"{where}: unknown field(s) {sorted(extra)} for type {kind}; allowed: "
                         f"duration, {', '.join(fields) or '(none)'}")
    dur = spec.get("duration", math.inf)
    if not isinstance(dur, (int, float)) or isinstance(dur, bool) or not dur > 0:
        raise ValueError(f"{where}.duration: must be a positive number of seconds, got {dur!r}")
    args = {}
    for name, default in fields.items():
        v = spec.get(name, default)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ValueError(f"{where}.{name}: must be a finite number, got {v!r}")
        args[name] = float(v)
    for name in ("amplitude", "value", "offset"):
        if name in args and abs(args[name]) > MAX_DEMAND:
            raise ValueError(f"{where}.{name}: {args[name]:g} m exceeds the ram stroke +-{MAX_DEMAND:g} m")
    for name in ("period", "frequency", "f0", "f1", "bandwidth", "mean_interval"):
        if name in args and not args[name] > 0:
            raise ValueError(f"{where}.{name}: must be > 0, got {args[name]:g}")
    return Segment(kind, float(dur), args)


class Profile:
    """Stateful demand generator advanced once per sample (pilot segments are filtered noise)."""

    def __init__(self, segments: list[Segment], seed: int, dt: float) -> None:
        if not segments:
            raise ValueError("profile: needs at least one segment")
        self.segments = segments
        self.dt = dt
        self.rng = np.random.default_rng([seed, 0x9E3779B9])
        self._k = 0  # segment index
        self._t0 = 0.0  # start of current segment
        self._state = (0.0, 0.0)  # pilot: 2nd-order filter (value, rate)
        self._target = 0.0
        self._next_target_time = 0.0
        self.last = 0.0
        self.external: float | None = None  # demand from a topic, set by the node

    @property
    def total_duration(self) -> float:
        return sum(s.duration for s in self.segments)

    def current_segment(self, t: float) -> Segment:
        seg = self.segments[self._k]
        while t - self._t0 >= seg.duration:
            self._t0 += seg.duration
            self._k = (self._k + 1) % len(self.segments)
            seg = self.segments[self._k]
            self._next_target_time = self._t0
            self._state = (self.last, 0.0)  # pilot filter starts where the demand is
        return seg

    def value(self, t: float) -> float:
        """Demand (m) at time t; t must advance by the sample time between calls."""
        seg = self.current_segment(t)
        a = seg.args
        tau = t - self._t0
        if seg.type == "hold":
            v = a["value"]
        elif seg.type == "step":
            v = a["offset"] + (a["amplitude"] if (tau % a["period"]) < 0.5 * a["period"] else -a["amplitude"])
        elif seg.type == "sine":
            v = a["offset"] + a["amplitude"] * math.sin(2 * math.pi * a["frequency"] * tau)
        elif seg.type == "sweep":
            f0, f1 = a["f0"], a["f1"]
            T = seg.duration if math.isfinite(seg.duration) else 60.0
            k = math.log(f1 / f0) / T
            phase = 2 * math.pi * f0 * (math.expm1(k * tau) / k if k else tau)
            v = a["offset"] + a["amplitude"] * math.sin(phase)
        elif seg.type == "pilot":
            v = self._pilot(t, a)
        else:  # topic
            v = self.last if self.external is None else self.external
        v = min(max(v, -MAX_DEMAND), MAX_DEMAND)
        self.last = v
        return v

    def _pilot(self, t: float, a: dict[str, float]) -> float:
        if t >= self._next_target_time:
            self._target = a["offset"] + a["amplitude"] * float(self.rng.uniform(-1.0, 1.0))
            self._next_target_time = t + float(self.rng.exponential(a["mean_interval"]))
        # critically damped 2nd-order low-pass (pilot stick + command shaping), semi-implicit Euler
        w = 2 * math.pi * a["bandwidth"]
        x, v = self._state
        acc = w * w * (self._target - x) - 2.0 * w * v
        v += acc * self.dt
        x += v * self.dt
        self._state = (x, v)
        return x
