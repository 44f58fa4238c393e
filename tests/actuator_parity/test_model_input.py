"""Parity models applied at their stamps (actuator_parity.model_input): the voltage correction
from the stamped sample on, a re-design installed redesign_delay after its start, rate-limited
in sample time, refused models named, late ones counted."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_parity.design import design
from actuator_parity.generator import COIL_RESISTANCES, GeneratorOptions, ResidualGenerator
from actuator_parity.model_input import ModelInput, ModelInputOptions
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.parameters import DDV

MS = 1_000_000
R0 = DDV.default()[COIL_RESISTANCES]
NAMES = [f"ddv.coil_resistance_{j}" for j in range(1, 5)]
QUICK = GeneratorOptions(redesign_warmup=0.01)  # a re-design warms up for one sample (0.01 time constants)


@pytest.fixture(scope="module")
def base_design():
    return design()


def run(model_input: ModelInput, samples: range) -> None:
    frame = np.zeros(len(MEASUREMENT_CHANNELS))
    for k in samples:
        model_input.before_sample(k * MS)
        model_input.gen.process(k * MS, MEASUREMENT_CHANNELS, frame)


def test_a_far_model_is_redesigned_and_installed_redesign_delay_after_its_start(base_design):
    gen = ResidualGenerator(base_design, options=GeneratorOptions(redesign_warmup=0.5))  # 50 samples
    mi = ModelInput(gen, options=ModelInputOptions(redesign_min_interval=1.0, redesign_delay=0.5))
    assert not mi.receive(100 * MS, NAMES, list(R0 * 1.1))  # 10 % off: far (threshold 5 %)
    run(mi, range(0, 100))
    assert mi.models == 0 and mi.redesigns_started == 0
    run(mi, range(100, 101))
    assert mi.models == 1 and mi.redesigns_started == 1 and gen.design is base_design  # computed, not yet installed
    run(mi, range(101, 600))
    assert gen.design is base_design and not gen.changing_over
    run(mi, range(600, 650))  # installed 100 ms + 0.5 s: warming up beside the old design for 50 samples
    assert gen.design is base_design and gen.changing_over and gen.counters.redesigns == 0
    run(mi, range(650, 651))
    assert gen.counters.redesigns == 1 and np.allclose(gen.design.parameters[COIL_RESISTANCES], R0 * 1.1)
    # a second far model within redesign_min_interval of the first start waits for it
    mi.receive(700 * MS, NAMES, list(R0 * 1.2))
    run(mi, range(601, 1100))
    assert mi.redesigns_started == 1
    run(mi, range(1100, 1101))  # 1 s after the first start
    assert mi.redesigns_started == 2 and mi.late == 0


def test_a_near_model_only_corrects_the_voltages(base_design):
    gen = ResidualGenerator(base_design)
    mi = ModelInput(gen)
    mi.receive(10 * MS, NAMES, list(R0 * 1.02))
    run(mi, range(0, 20))
    assert mi.models == 1 and mi.redesigns_started == 0 and np.allclose(gen._r_target, R0 * 1.02)


def test_a_design_not_ready_in_time_is_installed_when_ready_and_counted_late(base_design):
    gen = ResidualGenerator(base_design, options=QUICK)
    mi = ModelInput(gen, options=ModelInputOptions(redesign_delay=0.0, background=True))
    mi.receive(1 * MS, NAMES, list(R0 * 1.1))
    run(mi, range(0, 3))  # the design (some 0.5 s) cannot be ready 1 ms after its start
    assert mi.late_designs == 1
    mi.wait()
    run(mi, range(3, 5))
    assert gen.counters.redesigns == 1 and mi.late_designs == 1


def test_a_model_after_its_sample_is_applied_at_the_next_and_counted(base_design):
    mi = ModelInput(ResidualGenerator(base_design))
    run(mi, range(0, 50))
    assert mi.receive(20 * MS, NAMES, list(R0)) and mi.late == 1
    run(mi, range(50, 51))
    assert mi.models == 1


@pytest.mark.parametrize("names, values, reason", [
    (["ddv.no_such"], [1.0], "unknown DDV parameter 'ddv.no_such'"),
    (NAMES, [10.0, 10.0, -1.0, 10.0], "coil_resistance_3"),
    (NAMES, [10.0, 10.0], "4 names but 2 values"),
])
def test_bad_models_are_refused_with_the_reason(base_design, names, values, reason):
    mi = ModelInput(ResidualGenerator(base_design))
    with pytest.raises(ValueError, match=reason):
        mi.receive(0, names, values)
    assert len(mi.queue) == 0


def test_unequal_coils_are_designed_for_their_mean_and_corrected_per_lane(base_design):
    """Coil 3 alone warmer: the equivalent-coil families are exact for equal coils only, so the
    design is made for the coils' mean and each lane's difference is the voltage correction's.
    +16 % on coil 3 moves the mean by 4 %: no re-design; +40 % moves it by 10 %: a re-design
    for four equal coils at the mean."""
    gen = ResidualGenerator(base_design, options=QUICK)
    mi = ModelInput(gen, options=ModelInputOptions(redesign_min_interval=0.0, redesign_delay=0.0))
    warm = R0 * np.array([1.0, 1.0, 1.16, 1.0])
    mi.receive(1 * MS, NAMES, list(warm))
    run(mi, range(0, 5))
    assert mi.redesigns_started == 0 and np.allclose(gen._r_target, warm)
    hot = R0 * np.array([1.0, 1.0, 1.4, 1.0])
    mi.receive(5 * MS, NAMES, list(hot))
    run(mi, range(5, 8))
    assert mi.redesigns_started == 1 and gen.counters.redesigns == 1
    assert np.allclose(gen.design.parameters[COIL_RESISTANCES], np.mean(hot))
    assert np.allclose(gen._r_target - gen._r_design, hot - np.mean(hot))  # each lane's difference, corrected
