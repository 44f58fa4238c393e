"""The false-alarm design (fdi_fusion.false_alarms, false_alarm_probe, fdi_false_alarms): the
confirmed margin is the evidence's confirmation, the tail extrapolation recovers known rates,
the bound holds, and the probe counts what the evidence confirms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal

from actuator_parity.kernels import NO_FIT
from fdi_fusion.detectors import Confirmation, ParameterTest
from fdi_fusion.evidence import Evidence
from fdi_fusion.false_alarm_probe import coil_fit_margins, probe
from fdi_fusion.false_alarms import (
    SymptomRate,
    block_max,
    combine_rows,
    confirmation_frames,
    confirmed_margin,
    fit_tail,
    onsets,
    row_bound,
    row_margin,
    rows_mtbfa_hours,
    shortest_confirmation,
    union_mtbfa_hours,
)
from fdi_fusion.signatures import signature_table
from fdi_fusion.tools import fdi_false_alarms


def test_the_confirmed_margin_is_above_zero_exactly_where_a_confirmation_is_on():
    """Random raw tests at 1024 Hz (times exact in binary), a 5-frame confirmation released at
    once: its state equals (running minimum over the confirmation's frames > 0), frame by frame."""
    rng = np.random.default_rng(3)
    rate, confirm = 1024.0, 5 / 1024.0
    n = confirmation_frames(confirm, rate)
    assert n == 6
    margin = rng.normal(0.8, 1.0, 20_000)
    c = Confirmation(confirm, 0.0)
    states = np.array([c.update(bool(m > 0), k / rate) for k, m in enumerate(margin)])
    assert np.array_equal(states[n - 1:], confirmed_margin(margin, n) > 0)
    for k in (1, 2, 6, 51):  # the running minimum, against the plain one
        plain = np.lib.stride_tricks.sliding_window_view(margin, k).min(axis=1)
        assert np.array_equal(confirmed_margin(margin, k), plain)
    rises = int(np.count_nonzero(states[n:] & ~states[n - 1:-1])) + int(states[n - 1])
    assert onsets(confirmed_margin(margin, n)) == rises


def test_the_exponential_tail_recovers_a_known_exceedance_probability():
    """Exponential values: P(x > 12) = exp(-12) = 6.1e-6, extrapolated from the top 1 % of 1e6
    values (the level lies 7 tail scales above the fitted quantile)."""
    rng = np.random.default_rng(4)
    x = rng.exponential(1.0, 1_000_000)
    t = fit_tail(x - 12.0)
    assert t.u < 0
    assert t.probability() == pytest.approx(math.exp(-12.0), rel=0.15)


def test_on_a_correlated_statistic_the_bound_holds_and_the_confirmation_lowers_it():
    """An exponentially weighted mean of white noise (forgetting 0.99, as the parity statistics):
    at a level it crosses some hundred times, the extrapolated bound on onsets is at least the
    counted onsets and within a factor of the counted exceedances; six confirmation frames lower it."""
    rng = np.random.default_rng(5)
    lam, n = 0.99, 2_000_000
    m = scipy.signal.lfilter([math.sqrt(1 - lam * lam)], [1.0, -lam], rng.normal(size=n))  # AR(1), unit variance
    level = 3.5
    margin = np.abs(m) - level
    for frames in (1, 6):
        c = confirmed_margin(margin, frames)
        p = fit_tail(c).probability()
        counted_exceedance = np.mean(c > 0)
        assert onsets(c) / len(c) <= p * 1.5
        assert counted_exceedance / 2 < p < counted_exceedance * 2
    assert fit_tail(confirmed_margin(margin, 6)).probability() < fit_tail(margin).probability()


def test_block_maxima_and_an_empty_block():
    t = np.array([0.1, 0.5, 0.9, 2.2, 2.3])
    v = np.array([1.0, 3.0, 2.0, -1.0, 5.0])
    got = block_max(t, v, 0.0, 1.0, 4)
    assert got[0] == 3.0 and got[1] == -np.inf and got[2] == 5.0 and got[3] == -np.inf


def test_the_row_margin_is_above_zero_in_every_block_where_all_required_symptoms_become_active():
    """Three symptoms with their own confirmation (5 ms at 1 kHz, 0.1 s at 50 Hz) and a 0.5 s
    release, raw tests from correlated noise near their limits: every start of an episode with
    all three active (the Confirmation states, frame by frame on the 1 kHz grid) falls in a block
    whose row margin is above 0, and the row margin stays below 0 in most blocks."""
    rng = np.random.default_rng(11)
    seconds, release = 600.0, 0.5
    streams = [(1000.0, 0.005), (1000.0, 0.005), (50.0, 0.1)]
    levels = [1.8, 1.8, 1.2]
    times, margins, states = [], [], []
    grid = np.arange(int(seconds * 1000)) / 1000.0
    for (rate, confirm), level in zip(streams, levels):
        n = int(seconds * rate)
        lam = 0.99 if rate > 100 else 0.8
        x = scipy.signal.lfilter([math.sqrt(1 - lam * lam)], [1.0, -lam], rng.normal(size=n)) - level
        t = np.arange(n) / rate
        c = Confirmation(confirm, release)
        on = np.array([c.update(bool(m > 0), tk) for tk, m in zip(t, x)])
        times.append(t)
        margins.append(x)
        states.append(on[np.searchsorted(t, grid, side="right") - 1])  # held between its frames
    blocks = int(seconds / release)
    raw = [block_max(t, x, 0.0, release, blocks) for t, x in zip(times, margins)]
    confirmed = []
    for (rate, confirm), t, x in zip(streams, times, margins):
        k = confirmation_frames(confirm, rate)
        confirmed.append(block_max(t[k - 1:], confirmed_margin(x, k), 0.0, release, blocks))
    margin = row_margin(raw, confirmed)
    together = np.logical_and.reduce(states)
    starts = np.flatnonzero(together[1:] & ~together[:-1]) + 1
    assert starts.size >= 20  # the test sees episodes (53 with this seed)
    assert np.all(margin[(grid[starts] // release).astype(int)] > 0)
    assert np.mean(margin > 0) < 0.5  # and the bound is no "always" (0.36 of the blocks)


def test_profiles_are_fitted_apart_and_summed_by_their_hours():
    """Two profiles' row bounds: the combined bound per hour is their mean weighted by the hours,
    the largest margin the larger one, the blocks above 0 their sum; the design time the inverse
    of the rows' sum."""
    rng = np.random.default_rng(8)
    quiet = {"r": row_bound(rng.exponential(1.0, 36_000) - 12.0, 1.0)}
    busy = {"r": row_bound(rng.exponential(1.0, 36_000) - 8.0, 1.0)}
    assert busy["r"].per_hour > 10 * quiet["r"].per_hour > 0
    both = combine_rows([(3 * 3600.0, quiet), (3600.0, busy)])["r"]
    assert both.per_hour == pytest.approx((3 * quiet["r"].per_hour + busy["r"].per_hour) / 4)
    assert both.largest == max(quiet["r"].largest, busy["r"].largest)
    assert both.above == quiet["r"].above + busy["r"].above
    assert rows_mtbfa_hours({"a": both, "b": both}) == pytest.approx(1.0 / (2 * both.per_hour))


def test_a_parameter_test_holds_exactly_where_its_margin_is_above_zero():
    rng = np.random.default_rng(6)
    tests = [ParameterTest("p", 1.0, 0.8, 1.2), ParameterTest("p", 1.0, None, 1.2), ParameterTest("p", 0.0, -0.1, None)]
    for test in tests:
        for v, sd, sup in zip(rng.normal(1.0, 0.4, 5000), np.abs(rng.normal(0, 0.05, 5000)), rng.uniform(0, 1, 5000)):
            assert test.evaluate(v, sd, sup) == (test.margin(v, sd, sup) > 0)
    assert tests[0].margin(math.nan, 0.1) == -math.inf and tests[0].margin(2.0, 0.0) == math.inf


def test_the_union_bound_and_the_shortest_confirmation():
    a = SymptomRate("a", 1000.0, 6)
    b = SymptomRate("b", 50.0, 11)
    a.add(3600.0, 0, {6: fit_tail(np.full(10_000, -1.0)), 11: fit_tail(np.full(10_000, -1.0))})
    rng = np.random.default_rng(7)
    x = rng.exponential(1.0, 100_000)
    b.add(3600.0, 2, {11: fit_tail(x - 6.0), 26: fit_tail(x - 9.0)})
    assert a.bound_per_hour() == 0.0  # never near its limit: no extrapolation from a constant
    assert union_mtbfa_hours([a, b]) == pytest.approx(1.0 / b.bound_per_hour())
    assert b.counted_per_hour() == pytest.approx(2.0)
    assert shortest_confirmation(b, b.bound_per_hour(26) * 1.01, [11, 26]) == 26
    assert shortest_confirmation(b, 1e-30, [11, 26]) is None


def test_a_coil_fit_without_enough_samples_is_no_evidence_in_the_design():
    """A lane's coil fit holds nothing while it has too few samples (its sd NO_FIT, kernels.coil_fits):
    its margins are -inf, as an EKF estimate's without support. Taken as (excess - z sd) / sd they
    were -z to within 1e-6, the largest value the fit's margins ever took in healthy runs: the
    tail fit extrapolated that ceiling to 0, and the coil-fit rows bounded the design at 0.67 h of
    healthy_2h.yaml (2026-12-25). A fitted lane keeps its tests' margins."""
    tests = Evidence().coil_fit_tests
    slope = np.array([1.02, 1.0, 0.98, 1.0])
    icpt = np.array([0.001, 0.0, -0.002, 0.0])
    slope_sd = np.array([0.01, NO_FIT, 0.02, 0.5])
    icpt_sd = np.array([0.001, NO_FIT, 0.001, 0.01])
    m = coil_fit_margins(tests, slope, icpt, slope_sd, icpt_sd).reshape(4, 3)
    assert np.all(np.isneginf(m[1]))  # lane 2: no fit
    for j in (0, 2, 3):
        want = [tests[0].margin(slope[j], slope_sd[j]), tests[1].margin(slope[j], slope_sd[j]),
                tests[2].margin(icpt[j], icpt_sd[j])]
        assert m[j] == pytest.approx(want) and np.all(np.isfinite(m[j]))
    assert tests[0].margin(1.0, NO_FIT) == pytest.approx(-tests[0]._z, abs=1e-6)  # what the design had taken


def test_the_probe_counts_what_the_evidence_confirms():
    """A healthy pilot run: every parity residual, lane offset, EKF parameter test and NIS test
    has a row; a sensor bias on LVDT 1 at 8 s: the other lanes' set-of-models residuals confirm
    (counted), lane 1's does not (its residual does not use yS_1), and the confirmed share is
    some of the 4 s after the onset."""
    healthy = probe({"duration": 8.0, "seed": 2, "profile": {"type": "pilot", "amplitude": 0.008}}, "h", settle=3.0)
    assert healthy.decisions == []
    labels = set(healthy.tails)
    assert {"P.u", "P.lane1", "P.f_R", "P.offset1", "E.R1.low", "E.Sb4.hard", "E.cyl2.K_Li.high", "E.ddv.nis"} <= labels
    # parity 10 + 4 offsets + 4 open coils + 12 coil fits; DDV 24 + 2; 2 per cylinder; one NIS per filter
    assert len(labels) == 30 + 26 + 2 * 2 + 3
    assert healthy.seconds == pytest.approx(5.0)
    fault = probe({"duration": 12.0, "seed": 2, "profile": {"type": "pilot", "amplitude": 0.008},
                   "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 8.0}]}, "f", settle=3.0)
    assert all(fault.confirmations[f"P.lane{j}"] >= 1 for j in (2, 3, 4))
    assert fault.confirmations["P.lane1"] == 0
    assert 0.5 < fault.active_seconds["P.lane2"] <= 4.0
    assert fault.tails["P.lane2"][6].above_zero > 0.1
    # every row of the signature table has its row margin; a bias on LVDT 1 brings the rows of a
    # spool sensor 1 fault above 0, and no row of another lane's sensor
    assert set(healthy.row_margins) == set(fault.row_margins) and len(healthy.row_margins) == len(signature_table())
    assert all(len(m) == 5 and np.all(m < 0) for m in healthy.row_margins.values())  # 5 blocks of 1 s
    located = "spool_sensor1 spool_sensor_fault [P.lane2 P.lane3 P.lane4 P.offset1]"
    assert np.any(fault.row_margins[located][5:] > 0)  # the blocks after the onset at 8 s
    assert all(np.all(m < 0) for lab, m in fault.row_margins.items() if lab.startswith("spool_sensor3"))


def test_the_tool_writes_its_report_and_fails_a_target_it_does_not_meet(tmp_path):
    suite = tmp_path / "s.yaml"
    suite.write_text("name: tiny\nseeds: [1]\nprofiles:\n  pilot: {type: pilot, amplitude: 0.008}\n"
                     "faults: []\nhealthy: {duration: 115.0}\n")
    code = fdi_false_alarms.main([str(suite), "--jobs", "1", "--out", str(tmp_path / "out"), "--target-hours", "1e12"])
    assert code == 1  # 1e12 h cannot be met by any profile's extrapolated bound
    text = (tmp_path / "out" / "false_alarms.md").read_text()
    assert "Profile `pilot`" in text and "| P.lane1 |" in text
    assert "| coil1 coil_resistance [P.f_R P.lane1] |" in text
    assert fdi_false_alarms.main([str(tmp_path / "missing.yaml")]) == 2


def test_a_forbidding_symptom_held_throughout_a_block_caps_the_row_margin():
    """E.valve.identified forbids the valve's provisional row: in a block where it held on every
    estimate frame in force (those in the block and the last one before it), no episode of the
    row can start (cap below 0); a frame without it lifts the cap; no frame in force, as at the
    first block, is no cap."""
    from fdi_fusion.false_alarm_probe import _forbidding_cap, _Margins
    from fdi_fusion.symptoms import VALVE_IDENTIFIED

    def cap(frames, blocks):
        m = _Margins([VALVE_IDENTIFIED], 10)
        for t, v in frames:
            m.add(t, np.array([v]))
        return _forbidding_cap((m, 0, 50.0, None), 0.0, 1.0, blocks)

    got = cap(((0.1, 2.0), (1.1, 3.0), (2.1, 1.5), (2.6, -0.5), (3.2, 4.0), (5.3, 2.0)), 8)
    assert got[0] == np.inf  # nothing in force at its start
    assert got[1] == -2.0  # the frames of 0.1 and 1.1: held, the row cannot start
    assert got[2] == 0.5 and got[3] == 0.5  # from 2.6 s without it: it can
    assert got[4] == -4.0 and got[5] == -2.0 and got[6] == -2.0 and got[7] == -2.0  # held from the frames before
    # a block after an empty one: the frame in force at its start is the last before the gap
    assert cap(((0.1, 2.0), (1.1, 2.0), (3.2, -1.0), (5.3, 2.0)), 6)[5] == 1.0


def test_a_forbidding_symptom_that_drops_while_the_required_ones_hold_starts_an_episode():
    """The row margin with a forbidding symptom: capped where it held throughout a block; where it
    did not, an episode starts also without a confirmation in the block (the forbidding symptom
    released while every required symptom is active), so the raw maxima alone count there."""
    from fdi_fusion.false_alarms import forbidden_row_margin

    raw = [np.array([0.5, 0.5, 0.5, -1.0, -1.0]), np.array([0.2, 0.3, 0.3, 0.3, 0.3])]  # both active in 0-2
    confirmed = [np.array([0.5, -2.0, -2.0, -2.0, -2.0]), np.array([0.2, -2.0, -2.0, -2.0, -2.0])]  # in block 0 only
    cap = np.array([-1.0, 1.0, -1.0, 1.0, 1.0])
    got = forbidden_row_margin(raw, confirmed, cap)
    assert got[0] == -1.0  # confirmed under the forbidding symptom: blocked
    assert got[1] == 0.3  # released in block 1 with both still active: an episode, no confirmation needed
    assert got[2] == -2.0  # held again (and nothing confirmed)
    assert got[3] == 0.3  # released; the first symptom's raw test held in block 2, it may still be active
    assert got[4] == -1.0  # its raw test held in neither block 3 nor 4: released, no episode
