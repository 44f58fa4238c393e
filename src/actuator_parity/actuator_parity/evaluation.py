"""Residual evaluation (paper 4.1, "Filtering"): recursive mean and variance, and thresholds.

The filtered mean ``m[k] = l*m[k-1] + (1-l)*r[k]`` and variance
``v[k] = l*v[k-1] + (1-l)*(r[k] - m[k])^2`` are first-order low passes of the residual and of its
square: a fault that only changes the residual's spectrum (a time-constant or damping fault)
shows as a constant part of the squared signal. Thresholds come from healthy data with a stated
false-alarm probability per sample, by a peaks-over-threshold fit (exponential tail above the
99th percentile), which does not assume Gaussian residuals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class RecursiveStatistics:
    """Vectorized recursive mean and variance with one forgetting factor per residual."""

    def __init__(self, forgetting: np.ndarray) -> None:
        self.lam = np.asarray(forgetting, dtype=float)
        if np.any((self.lam <= 0.0) | (self.lam >= 1.0)):
            raise ValueError("forgetting factors must lie in (0, 1)")
        self.gain = 1.0 - self.lam
        self.mean = np.zeros_like(self.lam)
        self.var = np.zeros_like(self.lam)

    def reset(self) -> None:
        self.mean[:] = 0.0
        self.var[:] = 0.0

    def update(self, r: np.ndarray) -> None:
        """One sample of residuals ``r`` (same length as the forgetting factors)."""
        self.mean += self.gain * (r - self.mean)
        d = r - self.mean
        self.var += self.gain * (d * d - self.var)

    def run(self, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Means and variances for a block ``R`` (samples x residuals), continuing the state."""
        import scipy.signal  # here, not at the top: 1.5 s of every parity_node start, for offline blocks only
        M = np.empty_like(R)
        V = np.empty_like(R)
        for j, lam in enumerate(self.lam):
            b, a = [1.0 - lam], [1.0, -lam]
            M[:, j] = scipy.signal.lfilter(b, a, R[:, j], zi=[lam * self.mean[j]])[0]
            D = (R[:, j] - M[:, j]) ** 2
            V[:, j] = scipy.signal.lfilter(b, a, D, zi=[lam * self.var[j]])[0]
        if len(R):
            self.mean[:] = M[-1]
            self.var[:] = V[-1]
        return M, V


@dataclass(frozen=True)
class Threshold:
    """Alarm limits of one residual: ``|mean| > mean_limit`` or ``variance > variance_limit``."""

    mean_limit: float
    variance_limit: float


def alarm_ratio(mean: np.ndarray, var: np.ndarray, mean_limit: np.ndarray, var_limit: np.ndarray) -> np.ndarray:
    """``max(|mean| / mean_limit, variance / variance_limit)`` per residual: above 1 where a
    residual alarms (the statistic of the false-alarm design, fdi_fusion.false_alarms)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.maximum(np.abs(mean) / mean_limit, var / var_limit)


def tail_threshold(samples: np.ndarray, false_alarm_probability: float, tail_fraction: float = 0.01) -> float:
    """Level exceeded with probability ``false_alarm_probability`` per sample (peaks over threshold).

    The exceedances over the ``1 - tail_fraction`` quantile are fitted by an exponential law
    (generalized Pareto with shape 0); the level is ``u + beta*ln(tail_fraction/P_fa)``.
    """
    x = np.asarray(samples, dtype=float)
    x = x[np.isfinite(x)]
    if x.size < 1000:
        raise ValueError(f"need at least 1000 healthy samples for a threshold, got {x.size}")
    if not 0.0 < false_alarm_probability < tail_fraction:
        raise ValueError(f"false-alarm probability must lie in (0, {tail_fraction}), got {false_alarm_probability}")
    u = float(np.quantile(x, 1.0 - tail_fraction))
    excess = x[x > u] - u
    beta = float(np.mean(excess)) if excess.size else 0.0
    return u + beta * math.log(tail_fraction / false_alarm_probability)


def calibrate(means: np.ndarray, variances: np.ndarray, false_alarm_probability: float,
              margin: float = 1.0) -> list[Threshold]:
    """Thresholds per residual (columns) from healthy filtered means and variances."""
    return [Threshold(margin * tail_threshold(np.abs(means[:, j]), false_alarm_probability),
                      margin * tail_threshold(variances[:, j], false_alarm_probability))
            for j in range(means.shape[1])]
