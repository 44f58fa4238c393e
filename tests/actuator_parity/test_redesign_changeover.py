"""A re-design changes over without a step in the statistics (GeneratorOptions.redesign_warmup):
the new design warms up beside the installed one on the same samples and takes over with its own
window, voltage correction and statistics, so that a re-design raises no alarm a run without it
would not raise, wherever in a healthy run it falls."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_parity.design import design
from actuator_parity.design_cache import nominal_design
from actuator_parity.generator import COIL_RESISTANCES, GeneratorOptions, ResidualGenerator
from actuator_parity.offline import simulate_frames
from actuator_parity.thresholds_io import default_thresholds_path, load
from actuator_sim.channels import MEASUREMENT_CHANNELS

THRESHOLDS, _ = load(default_thresholds_path())
# parity_node_test.sh's healthy pilot; a re-design requested at 6.278 s was the worst sample of its
# first minute for the hold this change-over replaced (secondary.f_R at 1.32 limits, an alarm;
# 0.66 at most without a re-design)
PILOT = {"duration": 8.0, "seed": 77, "profile": {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0,
                                                  "mean_interval": 0.6}}
REQUEST = 6278


@pytest.fixture(scope="module")
def frames():
    return simulate_frames(PILOT)[0]


def levels(frames, redesign_to=None, options=None, resistances=None, start_design=None):
    """|mean| / mean limit per sample (NaN before the first window) and whether any alarm rose."""
    gen = ResidualGenerator(start_design or nominal_design(), THRESHOLDS, options or GeneratorOptions())
    if resistances is not None:
        gen.set_resistances(resistances)
    out = np.full((len(frames), len(gen.names)), np.nan)
    alarm = np.zeros(len(frames), bool)
    for k, f in enumerate(frames):
        if k == REQUEST and redesign_to is not None:
            gen.request_redesign(redesign_to)
        s = gen.process(k * 1_000_000, MEASUREMENT_CHANNELS, f)
        if s is not None:
            out[k] = np.abs(s.mean) / gen.mean_limit
            alarm[k] = s.alarm_mean.any() or s.alarm_var.any()
    return out, alarm, gen


@pytest.fixture(scope="module")
def baseline(frames):
    return levels(frames)


def test_a_redesign_to_the_same_design_leaves_the_statistics_as_they_were(frames, baseline):
    base, base_alarm, _ = baseline
    same = design(nominal_design().parameters)
    got, alarm, gen = levels(frames, redesign_to=same)
    take_over = REQUEST + gen.warmup_samples
    assert gen.design is same and gen.counters.redesigns == 1
    assert not base_alarm.any() and not alarm.any()
    assert np.array_equal(got[:take_over], base[:take_over], equal_nan=True)  # the old design until the take-over
    # after it, the new design's statistics, which started 0.5 s before: exp(-5) of their start left
    assert np.nanmax(np.abs(got[take_over:] - base[take_over:])) < 0.01


def test_a_redesign_takes_over_the_statistics_the_new_design_would_have_had(frames):
    """Coils 10 % warmer in the new design; the plant's resistances (the nominal ones) known to
    the voltage correction: after the take-over the statistics are those of a generator that
    ran the new design from the start with the same correction."""
    nominal = nominal_design()
    p = nominal.parameters.copy()
    p[COIL_RESISTANCES] *= 1.1
    warmer = design(p)
    plant = nominal.parameters[COIL_RESISTANCES]
    got, alarm, gen = levels(frames, redesign_to=warmer, resistances=plant)
    ref, _, _ = levels(frames, resistances=plant, start_design=warmer)
    take_over = REQUEST + gen.warmup_samples
    assert gen.counters.redesigns == 1 and not alarm.any()
    assert np.nanmax(np.abs(got[take_over:] - ref[take_over:])) < 0.01


def test_the_warm_up_is_the_slowest_statistics_time_constants():
    gen = ResidualGenerator(nominal_design(), THRESHOLDS, GeneratorOptions(redesign_warmup=5.0))
    assert gen.warmup_samples == 500  # forgetting 0.99: 100 samples a time constant
    slow = GeneratorOptions(forgetting={"primary": 0.999, "secondary": 0.95, "nonlinear": 0.99,
                                        "set_of_models": 0.99})
    assert ResidualGenerator(nominal_design(), THRESHOLDS, slow).warmup_samples == 5000
