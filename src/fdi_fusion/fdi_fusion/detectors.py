"""Statistical tests with a stated false-alarm rate, and the confirmation rule.

- :class:`ParameterTest`: an EKF parameter against its healthy band around the nominal value;
  the estimate must leave the band by more than ``z(P_fa)`` standard deviations (one-sided
  normal test per evaluation), and only while the estimate is backed by data (support). The
  band is what makes a healthy drift (coil heating: +16 % R) no fault.
- :class:`Cusum`: two-sided CUSUM on a normalized signal (mean shift of ``2k`` sigma), the
  decision limit ``h`` from a stated false-alarm rate through Siegmund's approximation of the
  in-control average run length.
- :func:`chi_square_limit`: limit of a windowed mean of normalized squared innovations (NIS).
- :class:`Confirmation`: a symptom is confirmed when its raw test holds for ``on_time`` (s) and
  released after ``off_time`` without it; :class:`Latch` keeps a decision until reset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# scipy.special, not scipy.stats: the same functions (scipy.stats' norm.isf, chi2.isf and chi2.sf call
# them) without importing scipy.stats, which took 1.0 s of every fusion_node start (2026-12-17)
import scipy.optimize
import scipy.special


def normal_quantile(false_alarm_probability: float) -> float:
    """One-sided z with P(N(0,1) > z) = P_fa."""
    if not 0.0 < false_alarm_probability < 0.5:
        raise ValueError(f"false-alarm probability must lie in (0, 0.5), got {false_alarm_probability}")
    return float(-scipy.special.ndtri(false_alarm_probability))


@dataclass(frozen=True)
class ParameterTest:
    """An EKF parameter outside its healthy band ``[low, high]`` (absolute values, either may be
    None) by more than ``z(P_fa)`` of its standard deviation: a one-sided normal test."""

    parameter: str
    nominal: float
    low: float | None
    high: float | None
    false_alarm_probability: float = 1e-6
    min_support: float = 0.5  # estimates with less support (no excitation) are not tested

    def __post_init__(self) -> None:
        object.__setattr__(self, "_z", normal_quantile(self.false_alarm_probability))  # once, not per test

    def evaluate(self, value: float, sd: float, support: float = 1.0) -> bool:
        if not (math.isfinite(value) and math.isfinite(sd)) or support < self.min_support:
            return False
        z = self._z
        if self.high is not None and value - self.high > z * sd:
            return True
        return self.low is not None and self.low - value > z * sd

    def margin(self, value: float, sd: float, support: float = 1.0) -> float:
        """How far the test is from holding, in standard deviations of the estimate:
        ``evaluate(...)`` is ``margin(...) > 0``; -inf when the estimate is no evidence (not
        finite, or too little support). The statistic of the false-alarm design
        (:mod:`fdi_fusion.false_alarms`)."""
        if not (math.isfinite(value) and math.isfinite(sd)) or support < self.min_support:
            return -math.inf
        excess = max(-math.inf if self.high is None else value - self.high,
                     -math.inf if self.low is None else self.low - value)  # beyond the band (value units)
        if sd > 0:
            return (excess - self._z * sd) / sd
        return math.inf if excess > 0 else -math.inf  # an exact estimate: the band alone decides

    def inside_margin(self, value: float, sd: float, support: float = 1.0) -> float:
        """The mirror of :meth:`margin`: how far the estimate is *inside* its band by more than
        ``z(P_fa)`` of its sd (above 0: the filter identifies the parameter as healthy, with the
        confidence the fault test asks of a fault), in sd; -inf when it is no evidence."""
        if not (math.isfinite(value) and math.isfinite(sd)) or support < self.min_support:
            return -math.inf
        inside = min(math.inf if self.high is None else self.high - value,
                     math.inf if self.low is None else value - self.low)  # to the nearer bound (value units)
        if sd > 0:
            return (inside - self._z * sd) / sd
        return math.inf if inside > 0 else -math.inf


def cusum_limit(k: float, arl0: float) -> float:
    """Decision limit h of a one-sided CUSUM with reference k whose in-control average run length
    is ``arl0`` samples (Siegmund: ARL0 = (exp(2k(h+1.166)) - 2k(h+1.166) - 1) / (2k^2))."""
    if k <= 0 or arl0 <= 1:
        raise ValueError("CUSUM needs k > 0 and ARL0 > 1")

    def arl(h: float) -> float:
        b = h + 1.166
        return (math.exp(2 * k * b) - 2 * k * b - 1) / (2 * k * k) - arl0

    return float(scipy.optimize.brentq(arl, 0.0, 200.0 / k))


class Cusum:
    """Two-sided CUSUM on a signal normalized to zero mean and unit variance in healthy operation.

    The false-alarm rate per sample of the two-sided test is ``2/ARL0`` of each side; the
    constructor takes the wanted rate and splits it evenly."""

    def __init__(self, k: float = 0.5, false_alarm_rate: float = 1e-6) -> None:
        self.k = k
        self.h = cusum_limit(k, 2.0 / false_alarm_rate)
        self.up = 0.0
        self.down = 0.0

    def update(self, z: float) -> bool:
        self.up = max(0.0, self.up + z - self.k)
        self.down = max(0.0, self.down - z - self.k)
        return self.up > self.h or self.down > self.h

    def reset(self) -> None:
        self.up = self.down = 0.0


def chi_square_limit(window: int, dof: int, false_alarm_probability: float) -> float:
    """Limit of the mean of ``window`` independent NIS values of ``dof`` degrees of freedom."""
    n = window * dof
    return float(scipy.special.chdtri(n, false_alarm_probability) / window)


def chi_square_median_limit(window: int, dof: int, false_alarm_probability: float) -> float:
    """Limit of the median of ``window`` independent NIS values of ``dof`` degrees of freedom:
    robust to the isolated innovation spikes of a consistent filter (friction reversals)."""
    if not 0.0 < false_alarm_probability < 1.0 or window < 1 or window % 2 == 0:
        raise ValueError("the median limit needs 0 < P_fa < 1 and an odd window (the median one of the values)")
    k = window // 2 + 1  # the median exceeds x when at least k of the values do

    def excess(x: float) -> float:
        return float(scipy.special.bdtrc(k - 1, window, scipy.special.chdtrc(dof, x))) - false_alarm_probability

    return float(scipy.optimize.brentq(excess, 1e-9, 1e4 * dof))


class Confirmation:
    """Debounce: on after the raw test held for ``on_time`` s, off after ``off_time`` s without it.

    While on, ``first_seen`` is set, so a raw test that holds only moves ``since``; while off with
    ``first_seen`` None, a raw test that fails changes nothing (the evidence skips both updates)."""

    def __init__(self, on_time: float, off_time: float) -> None:
        self.on_time, self.off_time = on_time, off_time
        self.state = False
        self.since: float | None = None  # time the raw test first held (or last held, when on)
        self.first_seen: float | None = None

    def update(self, raw: bool, t: float) -> bool:
        if raw:
            if self.first_seen is None:
                self.first_seen = t
            self.since = t
            if not self.state and t - self.first_seen >= self.on_time:
                self.state = True
        else:
            if not self.state:
                self.first_seen = None
            elif self.since is not None and t - self.since >= self.off_time:
                self.state = False
                self.first_seen = None
        return self.state

    def reset(self) -> None:
        self.state = False
        self.since = self.first_seen = None
