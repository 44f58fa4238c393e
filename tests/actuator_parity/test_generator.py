"""Per-sample generator: bad input, redesign without a gap, evaluation and thresholds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_parity.design import design
from actuator_parity.evaluation import RecursiveStatistics, Threshold, tail_threshold
from actuator_parity.generator import GeneratorOptions, ResidualGenerator
from actuator_parity.offline import simulate_frames
from actuator_sim.channels import MEASUREMENT_CHANNELS, MEASUREMENT_INDEX
from actuator_sim.parameters import DDV

PILOT = {"type": "pilot", "amplitude": 0.01}
DESIGN = design()


@pytest.fixture(scope="module")
def frames():
    return simulate_frames({"duration": 0.5, "seed": 2, "profile": PILOT})[0]


def feed(gen, frames, start=0, stamps=None):
    out = []
    for k, f in enumerate(frames):
        st = (start + k) * 1_000_000 if stamps is None else stamps[k]
        out.append(gen.process(st, MEASUREMENT_CHANNELS, f))
    return out


def test_window_fills_then_every_sample_gives_residuals(frames):
    gen = ResidualGenerator(DESIGN)
    out = feed(gen, frames[:20])
    assert all(s is None for s in out[:DESIGN.window - 1])
    assert all(s is not None and np.all(np.isfinite(s.raw)) for s in out[DESIGN.window - 1:])
    assert len(out[-1].raw) == 15 and gen.names[0] == "primary.u_independent"


def test_nonfinite_samples_are_rejected_counted_and_restart_the_window(frames):
    gen = ResidualGenerator(DESIGN)
    bad = frames[:40].copy()
    bad[20, MEASUREMENT_INDEX["i2"]] = math.nan
    bad[21, MEASUREMENT_INDEX["yS3"]] = math.inf
    out = feed(gen, bad)
    assert gen.counters.rejected_nonfinite == 2
    assert out[20] is None and out[21] is None
    assert all(s is None for s in out[22:22 + DESIGN.window - 1])  # the window restarts
    assert out[22 + DESIGN.window - 1] is not None
    assert np.all(np.isfinite(gen.stats.mean)) and np.all(np.isfinite(gen.stats.var))


def test_reordered_and_duplicate_stamps_are_dropped_and_gaps_restart(frames):
    gen = ResidualGenerator(DESIGN)
    stamps = [k * 1_000_000 for k in range(30)]
    stamps[10] = stamps[9]  # duplicate
    stamps[11] = 5 * 1_000_000  # goes back
    stamps[20:] = [s + 50_000_000 for s in stamps[20:]]  # a 50 ms gap
    out = feed(gen, frames[:30], stamps=stamps)
    # the two dropped samples leave a hole (a gap) too, then the 50 ms gap
    assert gen.counters.dropped_stamps == 2 and gen.counters.gaps == 2
    assert out[10] is None and out[11] is None
    assert all(s is None for s in out[20:20 + DESIGN.window - 1])


def test_missing_channel_and_unknown_settings_are_refused_with_the_name(frames):
    gen = ResidualGenerator(DESIGN)
    names = [n for n in MEASUREMENT_CHANNELS if n != "yS4"]
    with pytest.raises(ValueError, match="yS4"):
        gen.process(0, names, frames[0][[MEASUREMENT_INDEX[n] for n in names]])
    with pytest.raises(ValueError, match="bogus"):
        ResidualGenerator(DESIGN, {"bogus.residual": Threshold(1.0, 1.0)})
    with pytest.raises(ValueError, match="families"):
        ResidualGenerator(DESIGN, options=GeneratorOptions(families=("primary", "nope")))


def test_redesign_warms_up_beside_then_takes_over_between_samples_without_a_gap(frames):
    gen = ResidualGenerator(DESIGN, options=GeneratorOptions(redesign_warmup=1.0))
    assert gen.warmup_samples == 100  # one time constant of the slowest forgetting factor, 0.99
    feed(gen, frames[:100])
    p = DDV.default()
    p[DDV.idx("coil_resistance_1")] *= 1.2
    new = design(p)
    gen.request_redesign(new)
    out = feed(gen, frames[100:200], start=100)
    assert gen.design is DESIGN and gen.changing_over and gen.counters.redesigns == 0  # warming up beside
    out += feed(gen, frames[200:300], start=200)
    assert all(s is not None for s in out)  # no gap in the residual stream
    assert gen.design is new and not gen.changing_over and gen.counters.redesigns == 1


def test_recursive_statistics_block_equals_per_sample():
    rng = np.random.default_rng(0)
    R = rng.normal(size=(500, 3)) + [0.0, 1.0, -2.0]
    a, b = RecursiveStatistics(np.array([0.9, 0.99, 0.95])), RecursiveStatistics(np.array([0.9, 0.99, 0.95]))
    M, V = a.run(R)
    for r in R:
        b.update(r)
    assert np.allclose(M[-1], b.mean) and np.allclose(V[-1], b.var)
    with pytest.raises(ValueError):
        RecursiveStatistics(np.array([1.0]))


def test_tail_threshold_matches_the_false_alarm_probability_on_gaussian_data():
    x = np.abs(np.random.default_rng(1).normal(size=400_000))
    th = tail_threshold(x, 1e-4)
    # P(|N(0,1)| > 3.89) = 1e-4; the exponential tail fit is slightly conservative
    assert 3.7 < th < 4.3
    with pytest.raises(ValueError, match="at least 1000"):
        tail_threshold(x[:10], 1e-4)


def test_coil_resistance_correction_removes_the_alarms_of_a_resistance_mismatch():
    """Adaptive coupling between re-designs: all coils 3 % above the design's resistance (coil
    heating of about 8 K) make the residuals alarm; the same data with the plant's resistances
    given to the generator (voltages corrected by -(R - R_design) i, eq. 1) do not."""
    from actuator_parity.thresholds_io import default_thresholds_path, load

    warm, _ = simulate_frames({"duration": 1.5, "seed": 4, "profile": PILOT,
                               "faults": [{"kind": "coil_resistance", "lane": 0, "magnitude": 0.03, "onset": 0.0}]})
    th, _ = load(default_thresholds_path())

    def alarms(gen):
        out = feed(gen, warm)[500:]
        return sum(bool(s.alarm_mean.any() or s.alarm_var.any()) for s in out)

    assert alarms(ResidualGenerator(DESIGN, th)) > 500
    corrected = ResidualGenerator(DESIGN, th, GeneratorOptions(resistance_slew=1e3))
    assert corrected.set_resistances(1.03 * DESIGN.parameters[:4]) is False  # 3 %: no re-design advised
    assert alarms(corrected) == 0
    assert corrected.set_resistances(1.2 * DESIGN.parameters[:4]) is True
    with pytest.raises(ValueError, match="4 finite positive"):
        corrected.set_resistances([10.0, 10.0, math.nan, 10.0])


UNEVEN = {"duration": 12.0, "seed": 1, "parameters": {"ddv": {"coil_resistance_3": 11.6}},
          "profile": {"type": "sweep", "duration": 12.0, "amplitude": 0.002, "f0": 5.0, "f1": 10.0}}


@pytest.mark.parametrize("implementation", ["compiled", "numpy"])
def test_one_warm_coil_under_a_fast_sweep_looks_like_the_design_once_corrected(implementation):
    """Uneven coil heating (coil 3 alone 40 K warmer: R_3 +16 %) under a 5-10 Hz sweep, the
    plant's resistances given: coil 3's lane residual stays well below its limit and f_u no
    closer to its limit than with four equal coils. With the voltage held over a sample interval
    corrected by the current at the interval's start (the code before), lane 3 reached 1.00 and
    f_u 1.34 limits here, against 0.65 and 0.86 now (equal coils: 0.74 and 1.00; this sweep
    takes f_u to its limit by itself)."""
    from actuator_parity.evaluation import alarm_ratio
    from actuator_parity.thresholds_io import default_thresholds_path, load

    th, _ = load(default_thresholds_path())
    watched = ("set_of_models.lane3", "secondary.f_u")

    def peak(scenario, resistances):
        gen = ResidualGenerator(DESIGN, th, GeneratorOptions(implementation=implementation))
        gen.set_resistances(resistances)
        idx = [gen.names.index(n) for n in watched]
        out = [s for s in feed(gen, simulate_frames(scenario)[0])[2000:] if s is not None]
        return np.max([alarm_ratio(s.mean[idx], s.var[idx], gen.mean_limit[idx], gen.var_limit[idx])
                       for s in out], axis=0)

    uneven = peak(UNEVEN, [10.0, 10.0, 11.6, 10.0])
    equal = peak({**UNEVEN, "parameters": {}}, [10.0] * 4)
    assert uneven[0] < 0.8, dict(zip(watched, uneven))
    assert uneven[1] < equal[1] + 0.05, (dict(zip(watched, uneven)), dict(zip(watched, equal)))


def test_resistance_correction_is_slew_limited_so_an_abrupt_fault_is_not_absorbed(frames):
    gen = ResidualGenerator(DESIGN)  # default slew: 2 % of R per second
    gen.set_resistances(DESIGN.parameters[:4])  # the first model (applied at once: the next test)
    feed(gen, frames[:10])
    gen.set_resistances(0.5 * DESIGN.parameters[:4])
    feed(gen, frames[10:110])  # 0.1 s
    assert np.allclose(gen._r_delta, -0.002 * DESIGN.parameters[:4], rtol=0.02)


def test_the_first_model_is_applied_at_once(frames):
    """A graph started on warm coils: the first model aligns the cold design with the plant at
    once (slewed at 2 %/s, 24 % took 12 s, and the mismatch's residuals decided a coil fault);
    the models after it are slewed."""
    gen = ResidualGenerator(DESIGN)
    warm = np.array([1.16, 1.16, 1.24, 1.16]) * DESIGN.parameters[:4]
    gen.set_resistances(warm)
    feed(gen, frames[:10])
    assert np.allclose(gen._r_delta, warm - DESIGN.parameters[:4])
    gen.set_resistances(1.2 * warm)
    feed(gen, frames[10:20])
    assert np.allclose(gen._r_delta, warm - DESIGN.parameters[:4] + 10 * 2e-5 * DESIGN.parameters[:4])


@pytest.mark.parametrize("implementation", ["compiled", "numpy"])
def test_statistics_that_are_not_finite_are_restarted_not_kept(implementation):
    """The guard behind the validated intake: a statistic poisoned by whatever got through is
    restarted within STATISTICS_CHECK_EVERY samples and counted; the residuals come back."""
    from actuator_parity.design_cache import nominal_design
    from actuator_parity.generator import STATISTICS_CHECK_EVERY, GeneratorOptions, ResidualGenerator
    from actuator_sim.channels import MEASUREMENT_CHANNELS
    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator

    sim = Simulator(from_mapping({"name": "guard", "duration": 3.0, "seed": 2,
                                  "profile": {"type": "pilot", "amplitude": 0.01}}))
    gen = ResidualGenerator(nominal_design(), {}, GeneratorOptions(implementation=implementation))
    out = []
    for k in range(3000):
        s = gen.process(k * 1_000_000, MEASUREMENT_CHANNELS, sim.step())
        if k == 500:
            gen.stats.mean[3] = np.nan  # poisoned (e.g. by an overflow)
        out.append(s)
    assert gen.counters.invalid_statistics == 1
    assert np.isfinite(gen.stats.mean).all() and np.isfinite(gen.stats.var).all()
    assert out[STATISTICS_CHECK_EVERY - 1] is None  # the restart at the check
    assert all(s is not None and np.isfinite(s.mean).all() for s in out[-500:])
