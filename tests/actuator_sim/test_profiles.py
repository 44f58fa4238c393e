import numpy as np
import pytest

from actuator_sim.profiles import Profile, make_segment


def values(specs, seconds, seed=0, dt=1e-3):
    prof = Profile([make_segment(s) for s in specs], seed, dt)
    return np.array([prof.value(k * dt) for k in range(int(seconds / dt))])


def test_step_alternates_between_plus_and_minus_amplitude():
    v = values([{"type": "step", "amplitude": 0.004, "period": 1.0}], 2.0)
    assert np.all(v[:500] == 0.004) and np.all(v[500:1000] == -0.004) and np.all(v[1000:1500] == 0.004)


def test_hold_is_constant_and_segments_follow_each_other_and_repeat():
    v = values([{"type": "hold", "duration": 0.5, "value": 0.002},
                {"type": "hold", "duration": 0.5, "value": -0.001}], 2.0)
    assert np.all(v[:500] == 0.002) and np.all(v[500:1000] == -0.001) and np.all(v[1000:1500] == 0.002)


def test_pilot_demand_is_seeded_bounded_and_band_limited():
    spec = [{"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.5}]
    a, b, c = values(spec, 20.0, seed=1), values(spec, 20.0, seed=1), values(spec, 20.0, seed=2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.abs(a).max() <= 0.01 * 1.1 and a.std() > 0.002
    spectrum = np.abs(np.fft.rfft((a - a.mean()) * np.hanning(a.size))) ** 2
    freqs = np.fft.rfftfreq(a.size, 1e-3)
    assert spectrum[freqs > 10].sum() < 1e-4 * spectrum.sum()  # no power above 5x the bandwidth


def test_sweep_frequency_rises():
    v = values([{"type": "sweep", "amplitude": 0.001, "f0": 1.0, "f1": 8.0, "duration": 4.0}], 4.0)
    crossings = np.where(np.diff(np.sign(v)) != 0)[0]
    early = np.sum(crossings < 1000)
    late = np.sum(crossings > 3000)
    assert late > 3 * early


def test_bad_segments_are_refused():
    with pytest.raises(ValueError, match="bandwidth: must be > 0"):
        make_segment({"type": "pilot", "bandwidth": 0})
