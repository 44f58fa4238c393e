"""The decision stage's input contract: residual and estimate frames are checked first, before
their stamps are looked at (as the measurements' :mod:`actuator_sim.validated_intake`) and before
the coupling core sees them — in fusion_node and in the offline pipeline alike.

ekf_node and parity_node take validated measurements (:mod:`actuator_sim.validated_intake`), so
their frames pass; this is for every other publisher on ``/parity/residuals`` or ``/ekf/*`` (a
node of another version, a replayed bag of another layout, a hostile test): such a frame must not
crash the core (a residual frame with ``.alarm_mean`` but no ``.alarm_var`` raised a KeyError in
the evidence) nor latch a decision of magnitude 1e298. A refused frame is one frame missing for
the core — a residual sample (the core's tests go on with the next one) or one 50 Hz estimate
frame — counted with its reason (:attr:`InputCheck.rejected`).

- **Residual frames** (:class:`actuator_parity.frames.ParityFrames`, either frame): unique names;
  ``<residual>.alarm_mean`` and ``.alarm_var`` in pairs, each 0..1 (the generator's flags are 0
  or 1); the LVDT lane offsets ``spool_offset.<j>`` within twice the LVDT's range (the difference
  of two readings) with :data:`~actuator_sim.validated_intake.MARGIN`; every value finite and
  within :data:`ABSURD`.
- **Estimate frames** (actuator_ekf's frame of each filter): unique names; each estimated
  parameter within its physical range (the :mod:`actuator_sim.parameters` spec the EKF clamps
  its estimates to); ``.sd`` >= 0, ``.support`` and ``parameter_updates`` 0..1;
  every other value within :data:`ABSURD`. NaN passes: it is these frames' "not yet" (the NIS
  window mean before its window has an update), which the evidence reads as "no test".
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from actuator_sim.channels import EKF_FILTERS, SPOOL_SENSORS
from actuator_sim.parameters import CYLINDER, DDV, ParameterSet, SensorSpec
from actuator_sim.validated_intake import ChannelCheck, widened

from .symptoms import CYLINDER_FILTERS, DDV_FILTER

# larger than any quantity of these frames that is not range-checked on its own: pressure states
# reach 3.9e7 Pa, the NIS of a gross sensor fault some 1e8, the count of accepted samples 3.6e6
# per hour at 1 kHz (1e12 after 30 years); the poisoned values of issue 13 were 1e294 and more
ABSURD = 1e12
CLAMP_TOLERANCE = 1e-9  # relative
REASONS = ("malformed", "duplicate_names", "non_finite", "out_of_range")
WHERE = "fdi_fusion.input_check"
Range = tuple[float, float]


def residual_range_of(sensors: SensorSpec | None = None) -> Callable[[str], Range]:
    """The range of a residual-frame channel by its name."""
    lvdt = (sensors or SensorSpec()).spool_sensor_limit
    offset = widened(-2.0 * lvdt, 2.0 * lvdt)
    lanes = {f"spool_offset.{j}" for j in range(1, len(SPOOL_SENSORS) + 1)}

    def range_of(name: str) -> Range:
        if name.endswith((".alarm_mean", ".alarm_var")):
            return 0.0, 1.0
        if name in lanes:
            return offset
        return -ABSURD, ABSURD
    return range_of


def residual_layout_rule(names: Sequence[str]) -> str | None:
    """A residual's two alarm flags come together (the evidence reads both)."""
    present = set(names)
    for n in names:
        for have, need in ((".alarm_mean", ".alarm_var"), (".alarm_var", ".alarm_mean")):
            if n.endswith(have) and n[:-len(have)] + need not in present:
                return f"{n} without {n[:-len(have)] + need}"
    return None


def estimate_range_of(spec: ParameterSet) -> Callable[[str], Range]:
    """The range of a channel of an estimate frame of a filter whose parameters ``spec`` states."""
    # the EKF clamps its estimates to exactly these ranges; the tolerance covers the rounding of
    # its scaled state (a few ulp)
    params = {n: (lo - CLAMP_TOLERANCE * max(abs(lo), abs(hi)), hi + CLAMP_TOLERANCE * max(abs(lo), abs(hi)))
              for n, lo, hi in zip(spec.names, spec.low.tolist(), spec.high.tolist())}

    def range_of(name: str) -> Range:
        r = params.get(name)
        if r is not None:
            return r
        if name.endswith(".sd"):
            return 0.0, ABSURD
        if name.endswith(".support") or name == "parameter_updates":
            return 0.0, 1.0
        return -ABSURD, ABSURD
    return range_of


FILTER_SPECS: dict[str, ParameterSet] = {DDV_FILTER: DDV, **dict.fromkeys(CYLINDER_FILTERS, CYLINDER)}
assert set(FILTER_SPECS) == set(EKF_FILTERS)


class InputCheck:
    """``residual(names, values)`` and ``estimate(filter, names, values)``: True when the frame
    may go to the core; a refusal's kind and reason in :attr:`last_kind` and :attr:`last_reason`,
    counted per stream in :attr:`rejected`."""

    def __init__(self) -> None:
        self._residual = ChannelCheck(residual_range_of(), where=WHERE, layout_rule=residual_layout_rule)
        self._estimates = {f: ChannelCheck(estimate_range_of(spec), allow_nan=True, where=WHERE)
                           for f, spec in FILTER_SPECS.items()}
        self.rejected: dict[str, dict[str, int]] = {s: dict.fromkeys(REASONS, 0) for s in ("residual", "estimate")}
        self.last_kind = ""
        self.last_reason = ""

    def residual(self, names: Sequence[str], values: Sequence[float]) -> bool:
        return self._verdict("residual", "residual frame", self._residual, names, values)

    def estimate(self, filter_name: str, names: Sequence[str], values: Sequence[float]) -> bool:
        check = self._estimates.get(filter_name)
        if check is None:
            return self._refuse("estimate", "malformed", f"estimate frame of unknown filter {filter_name!r} "
                                f"(known: {', '.join(self._estimates)})")
        return self._verdict("estimate", f"{filter_name} estimate frame", check, names, values)

    @property
    def refused(self) -> int:
        return sum(n for kinds in self.rejected.values() for n in kinds.values())

    def summary(self) -> str:
        """``"3 residual non finite, 1 estimate out of range"`` (empty: none refused)."""
        return ", ".join(f"{n} {s} {k.replace('_', ' ')}" for s, kinds in self.rejected.items()
                         for k, n in kinds.items() if n)

    def as_dict(self) -> dict[str, int]:
        return {f"refused_{s}_{k}": n for s, kinds in self.rejected.items() for k, n in kinds.items()}

    def _verdict(self, stream: str, what: str, check: ChannelCheck, names: Sequence[str],
                 values: Sequence[float]) -> bool:
        v = values if isinstance(values, np.ndarray) else np.asarray(values, dtype=float)
        bad = check.check(names, v)
        return True if bad is None else self._refuse(stream, bad[0], f"{what}: {bad[1]}")

    def _refuse(self, stream: str, kind: str, reason: str) -> bool:
        self.rejected[stream][kind] += 1
        self.last_kind, self.last_reason = kind, reason
        return False
