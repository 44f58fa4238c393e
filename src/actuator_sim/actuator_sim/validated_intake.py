"""The validated intake: every measurement frame is checked once before a core sees it.

ekf_node, parity_node and the offline pipeline (``fdi_fusion.pipeline``: fdi_analyze,
fdi_evaluate) take ``/actuator/measurements`` through one :class:`MeasurementIntake`, so a bad
frame is refused the same way live and offline, with a counted reason, and nothing after it is
lost:

- **Values.** Duplicate channel names (which value would a core take?), a non-finite value, or a
  value no sensor of this actuator can report (:func:`measurement_ranges`: beyond the LVDT's
  +-10 V, the transducers' 0..350 bar, the coil driver's voltage and current, each with a
  margin) refuse the whole frame: a core then sees one sample missing, as after a dropped frame
  (the EKF predicts across it, the parity window restarts). Channels outside the topic contract
  are not checked: no core reads them. A saturated but possible reading (an LVDT at 10 V) is no
  error: the cores flag saturation themselves.
- **Stamps** (:class:`StampGuard`). A frame stamped at or before the newest one, by less than
  ``restart_back``, is a reordered or repeated frame and dropped. A frame stamped far from the
  newest (more than ``max_ahead`` after it, or more than ``restart_back`` before it) is held: if
  the next frame follows it (stamped after it, within ``max_ahead``), the stream has a new time
  base — before the newest stamp it is a **source restart** (a second replay of a bag, a new
  sim_node), after it a jump (a long pause) — and the held frame and the new one are both
  passed on, the restart flagged so that the caller re-initialises its cores first; if the next
  frame continues the old stamps, the held one was a bad stamp and is refused. One bad stamp
  (1e6 s in the future) so costs one frame, not the rest of the run.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .channels import (
    CHAMBER_PRESSURES,
    COIL_CURRENTS,
    COIL_VOLTAGES,
    DEMAND,
    SPOOL_SENSORS,
    SUPPLY,
)
from .electronics import ElectronicsGains
from .faults import FAULT_KINDS
from .kernels.ranges import first_outside
from .kernels.ranges import warm as load_range_kernel
from .parameters import DDV, RAM, SensorSpec, reference_checks

Frame = tuple[int, Sequence[str], np.ndarray]  # (stamp ns, channel names, values)

# a stamp more than this before the newest is a new time base, not a reordering: frames of one
# publisher arrive in order on a reliable topic and a bag holds them in the order they came, so a
# real reordering is a few samples (1 kHz) — 0.1 s is 100 samples, and a source restart jumps
# back by the length of the run before it
RESTART_BACK = 0.1  # s
# a stamp more than this after the newest is held until the next frame confirms it: the EKF
# resets on gaps of 50 ms already (a long pause loses one more frame), and a single wild stamp
# (1e6 s ahead) is refused instead of leaving every later frame "in the past"
MAX_AHEAD = 1.0  # s
MARGIN = 0.1  # of each range's span beyond the sensor or driver limit: noise and calibration

REASONS = ("malformed", "duplicate_names", "non_finite", "out_of_range", "reordered", "stamp_jump")


def widened(low: float, high: float) -> tuple[float, float]:
    """``[low, high]`` with :data:`MARGIN` of its span beyond each end (noise and calibration)."""
    m = MARGIN * (high - low)
    return low - m, high + m


def measurement_ranges(sensors: SensorSpec | None = None,
                       gains: ElectronicsGains | None = None) -> dict[str, tuple[float, float]]:
    """The plausible range (SI) of every channel of the topic contract: what a sensor or the
    coil driver of this actuator can report at all, with :data:`MARGIN` of the span beyond."""
    s, g = sensors or SensorSpec(), gains or ElectronicsGains()
    r0 = DDV.as_dict(DDV.default())["coil_resistance_1"]
    short = FAULT_KINDS["coil_short"].high  # the most shorted coil of the fault model: R_C x (1 - 0.95)
    # the steady current the driver's voltage limit sends through that coil, twice (a current
    # sensor fault adds its offset on top)
    current = 2.0 * g.voltage_limit / (r0 * (1.0 - short))
    stroke = RAM.as_dict(RAM.default())["ram_stroke"]
    rate = reference_checks()["no_load_ram_rate_m_per_s"]
    ranges: dict[str, tuple[float, float]] = {}
    for n in COIL_VOLTAGES:
        ranges[n] = widened(-g.voltage_limit, g.voltage_limit)
    for n in COIL_CURRENTS:
        ranges[n] = (-current, current)
    for n in SPOOL_SENSORS:
        ranges[n] = widened(-s.spool_sensor_limit, s.spool_sensor_limit)
    for n in CHAMBER_PRESSURES + SUPPLY:
        ranges[n] = widened(*s.pressure_range)
    ranges["x_ram"] = (-2.0 * stroke, 2.0 * stroke)  # the end stops hold the ram within +-x_max
    ranges["v_ram"] = (-10.0 * rate, 10.0 * rate)  # 10 x the no-load rate at full valve opening
    for n in DEMAND:
        ranges[n] = (-10.0 * stroke, 10.0 * stroke)  # a demand far beyond the stroke is a broken one
    return ranges


class ChannelCheck:
    """``check(names, values) -> (reason kind, reason) | None``: one frame's channel names and
    values against per-channel ranges — duplicate names, a count of values that is not the count
    of names, a value outside ``range_of(name)`` (``None``: the channel is not checked). The
    layout's columns and bounds are worked out once per names tuple (the frame decoders return
    the same tuple for frames of one layout), so a frame costs two vectorised comparisons.
    ``allow_nan``: NaN passes (a frame whose convention for "not yet" is NaN); +-inf fails any
    finite range. ``where``: the module that states the ranges, named in the reason.
    ``layout_rule``: a further check of the names alone (``names -> reason | None``), refused as
    ``malformed``, worked out once per layout too. ``implementation``: ``"compiled"`` (one call
    of :func:`actuator_sim.kernels.ranges.first_outside`) or ``"numpy"`` (the reference)."""

    def __init__(self, range_of: Callable[[str], tuple[float, float] | None], allow_nan: bool = False,
                 where: str = "actuator_sim.validated_intake",
                 layout_rule: Callable[[Sequence[str]], str | None] | None = None,
                 implementation: str = "compiled") -> None:
        if implementation not in ("compiled", "numpy"):
            raise ValueError(f"implementation must be 'compiled' or 'numpy', got {implementation!r}")
        self.compiled = implementation == "compiled"
        if self.compiled:  # the kernel loaded as the node starts, not at its first frame (ranges.warm)
            load_range_kernel()
        self.range_of = range_of
        self.allow_nan = allow_nan
        self.where = where
        self.layout_rule = layout_rule
        self._names: Sequence[str] | None = None
        self._duplicate: str | None = None
        self._malformed: str | None = None
        self._cols = np.zeros(0, dtype=np.intp)
        self._low = self._high = np.zeros(0)

    def check(self, names: Sequence[str], values: np.ndarray) -> tuple[str, str] | None:
        if names is not self._names:
            self._layout(names)
        if self._duplicate is not None:
            return "duplicate_names", f"channel {self._duplicate!r} appears more than once"
        if self._malformed is not None:
            return "malformed", self._malformed
        if values.shape != (len(names),):
            return "malformed", f"{values.size} values for {len(names)} channel names"
        if self.compiled:
            k = first_outside(values, self._cols, self._low, self._high, self.allow_nan)
            return None if k < 0 else self._reason(names, values, k)
        v = values[self._cols]
        if self.allow_nan:
            bad = (v < self._low) | (v > self._high)  # NaN passes both comparisons
        else:
            bad = ~((v >= self._low) & (v <= self._high))  # NaN fails both comparisons
        return self._reason(names, values, int(np.flatnonzero(bad)[0])) if bad.any() else None

    def _layout(self, names: Sequence[str]) -> None:
        seen: set[str] = set()
        self._duplicate = next((n for n in names if n in seen or seen.add(n)), None)
        self._malformed = None if self.layout_rule is None else self.layout_rule(names)
        ranges = [(k, self.range_of(n)) for k, n in enumerate(names)]
        ranges = [(k, r) for k, r in ranges if r is not None]
        self._cols = np.asarray([k for k, _ in ranges], dtype=np.intp)
        self._low = np.asarray([r[0] for _, r in ranges], dtype=float)
        self._high = np.asarray([r[1] for _, r in ranges], dtype=float)
        self._names = names

    def _reason(self, names: Sequence[str], values: np.ndarray, k: int) -> tuple[str, str]:
        """The reason for the ``k``-th checked channel, which is outside its range."""
        col = int(self._cols[k])
        name, value = names[col], float(values[col])
        if not math.isfinite(value):
            return "non_finite", f"{name} = {value}"
        return "out_of_range", (f"{name} = {value:.6g} outside its plausible range "
                                f"[{self._low[k]:.6g}, {self._high[k]:.6g}] ({self.where})")


# what StampGuard.check says about a stamp
ACCEPT, REORDERED, HOLD, RESTART, JUMP = range(5)


class StampGuard:
    """The stamp rules of the module docstring for one stream of frames."""

    def __init__(self, restart_back: float = RESTART_BACK, max_ahead: float = MAX_AHEAD) -> None:
        for name, value in (("restart_back", restart_back), ("max_ahead", max_ahead)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0 s, got {value}")
        self.back_ns = round(restart_back * 1e9)
        self.ahead_ns = round(max_ahead * 1e9)
        self.newest: int | None = None  # stamp of the newest frame accepted
        self.held: int | None = None  # stamp of a frame far from the newest, until the next one
        self.dropped_held = False  # the last check dropped a held stamp the stream did not follow

    def check(self, stamp_ns: int) -> int:
        self.dropped_held = False
        newest = self.newest
        if newest is None:
            self.newest = stamp_ns
            return ACCEPT
        d = stamp_ns - newest
        if 0 < d <= self.ahead_ns or -self.back_ns <= d <= 0:
            if self.held is not None:  # the stream went on from its newest stamp: the held one was wrong
                self.held = None
                self.dropped_held = True
            if d <= 0:
                return REORDERED
            self.newest = stamp_ns
            return ACCEPT
        held = self.held
        if held is not None and 0 < stamp_ns - held <= self.ahead_ns:
            self.held = None
            self.newest = stamp_ns
            return RESTART if held < newest else JUMP
        self.dropped_held = held is not None
        self.held = stamp_ns
        return HOLD


@dataclass
class IntakeCounters:
    """What the intake did with the frames it was given."""

    accepted: int = 0
    rejected: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REASONS, 0))
    restarts: int = 0  # source restarts (new time base before the old one)
    jumps: int = 0  # new time bases after the old one (long pauses)

    @property
    def refused(self) -> int:
        return sum(self.rejected.values())

    @property
    def seen(self) -> int:
        """Frames given to the intake, accepted or refused."""
        return self.accepted + self.refused

    def as_dict(self) -> dict[str, int]:
        return {"accepted": self.accepted, **{f"rejected_{k}": v for k, v in self.rejected.items()},
                "source_restarts": self.restarts, "stamp_jumps": self.jumps}


class MeasurementIntake:
    """``take(stamp_ns, names, values) -> (restart, frames)``: the frames (0, 1 or 2) the cores
    should process now, in order; ``restart`` is True when they start a new run of the source
    (re-initialise the cores before them). A refused frame's reason is in :attr:`last_reason`
    and counted in :attr:`counters`."""

    def __init__(self, ranges: dict[str, tuple[float, float]] | None = None,
                 restart_back: float = RESTART_BACK, max_ahead: float = MAX_AHEAD) -> None:
        self.ranges = measurement_ranges() if ranges is None else ranges
        self.values = ChannelCheck(self.ranges.get)
        self.stamps = StampGuard(restart_back, max_ahead)
        self.counters = IntakeCounters()
        self.last_reason = ""
        self.last_kind = ""
        self._held: Frame | None = None

    def take(self, stamp_ns: int, names: Sequence[str], values: np.ndarray) -> tuple[bool, tuple[Frame, ...]]:
        bad = self.values.check(names, values)
        if bad is not None:
            return self.refuse(*bad)
        verdict = self.stamps.check(stamp_ns)
        if self.stamps.dropped_held:  # a held frame the stream did not follow
            self._count_outlier()
        if verdict == ACCEPT:
            self.counters.accepted += 1
            return False, ((stamp_ns, names, values),)
        if verdict == REORDERED:
            return self.refuse("reordered", f"stamp {stamp_ns * 1e-9:.6f} s is not after the newest, "
                                f"{self.stamps.newest * 1e-9:.6f} s (a repeated or reordered frame)")
        if verdict == HOLD:
            self._held = (stamp_ns, names, values.copy())
            return False, ()
        held, self._held = self._held, None
        self.counters.accepted += 2
        if verdict == RESTART:
            self.counters.restarts += 1
        else:
            self.counters.jumps += 1
        return verdict == RESTART, (held, (stamp_ns, names, values))

    def describe_restart(self, frames: tuple[Frame, ...], before_ns: int | None) -> str:
        """One log line for the restart that ``take`` flagged with ``frames``."""
        old = "" if before_ns is None else f" from {before_ns * 1e-9:.3f} s"
        return f"source restart: stamps jumped back{old} to {frames[0][0] * 1e-9:.3f} s"

    def _count_outlier(self) -> None:
        held, self._held = self._held, None
        what = "" if held is None else f" {held[0] * 1e-9:.6f} s"
        self.counters.rejected["stamp_jump"] += 1
        self.last_kind = "stamp_jump"
        self.last_reason = (f"stamp{what} far from the newest, {self.stamps.newest * 1e-9:.6f} s, and the next frame "
                            "did not follow it")

    def refuse(self, kind: str, reason: str) -> tuple[bool, tuple[Frame, ...]]:
        """Count a refused frame (also one a core refused after the intake passed it)."""
        self.counters.rejected[kind] += 1
        self.last_kind, self.last_reason = kind, reason
        return False, ()


class FrameIntake:
    """A node's measurement input: raw CDR frames through :class:`~actuator_sim.frame_codec.FrameDecoder`
    and a :class:`MeasurementIntake`, with the node's log lines — a refusal at the first of its
    reason and every 1000th after, a source restart always (``warn``, ``info``: the logger's)."""

    LOG_EVERY = 1000

    def __init__(self, warn: Callable[[str], None], info: Callable[[str], None],
                 intake: MeasurementIntake | None = None) -> None:
        from .frame_codec import FrameDecoder
        self.decoder = FrameDecoder()
        self.intake = intake or MeasurementIntake()
        self.warn, self.info = warn, info
        self._refused = 0

    def take(self, cdr: bytes) -> tuple[bool, tuple[Frame, ...]]:
        try:
            stamp, names, values = self.decoder.decode(cdr)
        except ValueError as e:
            return self.refuse("malformed", str(e))
        newest = self.intake.stamps.newest
        restart, frames = self.intake.take(stamp, names, values)
        if restart:
            self.info(f"{self.intake.describe_restart(frames, newest)}: re-initialised, as a new node")
        elif not frames and self.intake.counters.refused != self._refused:
            self._log_refusal()
        return restart, frames

    def refuse(self, kind: str, reason: str) -> tuple[bool, tuple[Frame, ...]]:
        """Count a frame the node's core refused (or could not decode) with the intake's."""
        self.intake.refuse(kind, reason)
        self._log_refusal()
        return False, ()

    def _log_refusal(self) -> None:
        self._refused = c = self.intake.counters.refused
        kind = self.intake.last_kind
        n = self.intake.counters.rejected[kind]
        if n == 1 or n % self.LOG_EVERY == 0:
            self.warn(f"measurement frame refused ({kind}, {n} so far): {self.intake.last_reason}; "
                      f"{c} refused in all")

    def summary(self) -> str:
        """``"N measurement frames refused (n kind, ...)"`` for the node's last log line."""
        c = self.intake.counters
        kinds = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in c.rejected.items() if v)
        return f"{c.refused} measurement frames refused" + (f" ({kinds})" if kinds else "") + (
            f", {c.restarts} source restart(s)" if c.restarts else "")

    def status(self) -> tuple[bool, str, dict[str, int | str]]:
        """(all frames good, message, counters) for the node's /diagnostics."""
        c = self.intake.counters
        values: dict[str, int | str] = {**c.as_dict(), "last_refusal": self.intake.last_reason}
        if c.refused:
            kinds = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in c.rejected.items() if v)
            return False, f"input frames refused: {kinds}", values
        return True, "", values
