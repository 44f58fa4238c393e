"""Decision tests: stated false-alarm rates hold on simulated healthy signals; confirmation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fdi_fusion.detectors import Confirmation, Cusum, ParameterTest, chi_square_limit, cusum_limit


def test_cusum_false_alarm_rate_matches_the_design_on_white_noise():
    """Design rate 1e-3 per sample: the measured rate on 2e6 healthy samples is within a factor
    1.6 of it (Siegmund's approximation of the run length)."""
    rng = np.random.default_rng(0)
    rate = 1e-3
    c = Cusum(k=0.5, false_alarm_rate=rate)
    alarms, n = 0, 2_000_000
    z = rng.normal(size=n)
    for v in z:
        if c.update(float(v)):
            alarms += 1
            c.reset()
    measured = alarms / n
    assert rate / 1.6 < measured < rate * 1.6, measured


def test_cusum_detects_a_one_sigma_shift_quickly():
    c = Cusum(k=0.5, false_alarm_rate=1e-6)
    rng = np.random.default_rng(1)
    steps = next(k for k, v in enumerate(rng.normal(size=1000) + 1.0) if c.update(float(v)))
    assert steps < 60  # ARL1 of a 1-sigma shift with h ~ 14 is about 30 samples
    with pytest.raises(ValueError):
        cusum_limit(0.0, 100)


def test_parameter_test_false_alarm_probability_inside_the_band():
    """An estimate on the band's edge with sd 1 violates it with probability P_fa."""
    t = ParameterTest("x", 10.0, None, 13.0, false_alarm_probability=1e-3)
    rng = np.random.default_rng(2)
    v = 13.0 + rng.normal(size=200_000)
    rate = np.mean([t.evaluate(float(x), 1.0) for x in v])
    assert 0.5e-3 < rate < 2e-3
    assert t.evaluate(20.0, 1.0) and not t.evaluate(20.0, 1.0, support=0.1)  # no support: not tested
    assert not t.evaluate(float("nan"), 1.0)
    low = ParameterTest("R", 10.0, 7.5, None)
    assert low.evaluate(5.0, 0.1) and not low.evaluate(9.0, 0.1)


def test_an_estimate_inside_its_band_by_z_sd_is_identified_healthy():
    """inside_margin mirrors margin: above 0 when the band holds the estimate by more than z(P_fa)
    of its sd (z = 3.09 at 1e-3), in sd; no support or no estimate is no evidence."""
    t = ParameterTest("D_vis", 20.0, None, 40.0, false_alarm_probability=1e-3)
    assert t.inside_margin(20.3, 1.2) == pytest.approx((40.0 - 20.3) / 1.2 - 3.0902, abs=1e-3)
    assert t.inside_margin(34.0, 15.0) < 0  # a damping fault on its way up, weakly identified
    assert t.inside_margin(20.0, 1.0, support=0.1) == -math.inf
    assert t.inside_margin(math.nan, 1.0) == -math.inf
    both = ParameterTest("S", 1.0, 0.9, 1.1, false_alarm_probability=1e-3)
    assert both.inside_margin(1.08, 0.001) == pytest.approx(20.0 - 3.0902, abs=1e-3)  # the nearer bound
    assert t.inside_margin(20.0, 1.0) > 0 and not t.evaluate(20.0, 1.0)


def test_chi_square_limit_of_a_window_mean():
    rng = np.random.default_rng(3)
    lim = chi_square_limit(500, 8, 1e-3)
    means = rng.chisquare(8, size=(20_000, 500)).mean(axis=1)
    assert 0.2e-3 < np.mean(means > lim) < 3e-3
    assert 8.0 < lim < 9.5


def test_confirmation_debounces_and_releases():
    c = Confirmation(on_time=0.01, off_time=0.1)
    assert not c.update(True, 0.000)
    assert not c.update(False, 0.005)  # an interruption restarts the count
    assert not c.update(True, 0.006)
    assert c.update(True, 0.017)
    assert c.update(False, 0.05)  # held through short gaps
    assert not c.update(False, 0.2)


def test_median_nis_limit_has_the_stated_false_alarm_rate():
    from fdi_fusion.detectors import chi_square_median_limit

    rng = np.random.default_rng(3)
    limit = chi_square_median_limit(9, 8, 1e-2)
    medians = np.median(rng.chisquare(8, size=(200_000, 9)), axis=1)
    rate = float(np.mean(medians > limit))
    assert 0.8e-2 < rate < 1.2e-2, rate
    # an isolated spike (a friction reversal) does not move the median, a persistent misfit does
    assert np.median([3.0] * 8 + [500.0]) < limit < np.median([300.0] * 5 + [3.0] * 4)
    with pytest.raises(ValueError, match="odd window"):
        chi_square_median_limit(10, 8, 1e-2)
