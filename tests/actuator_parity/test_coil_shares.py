"""The coil current shares of the parity node: the four coils, driven by one voltage, carry
the same current but for their resistances, so each coil's current as a share of the other
coils' names an open coil in the sample after the break, and a healthy coil's never comes near
it, with uneven coil heating and on every profile."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_parity.design_cache import nominal_design
from actuator_parity.frames import ParityFrames
from actuator_parity.generator import GeneratorOptions, ResidualGenerator
from actuator_parity.kernels import NO_FIT
from actuator_parity.offline import simulate_frames
from actuator_parity.thresholds_io import default_thresholds_path, load
from actuator_sim.channels import MEASUREMENT_CHANNELS
from fdi_fusion.evidence import EvidenceOptions
from fdi_fusion.input_check import InputCheck

THRESHOLDS, _ = load(default_thresholds_path())
OPEN = EvidenceOptions().coil_open_current  # A: the fusion's open-coil band (a current within noise of 0)
MIN_CURRENT = EvidenceOptions().coil_share_min_current  # A in the other coils: below, a share is no evidence
PROFILES = {
    "pilot": {"type": "pilot", "amplitude": 0.01},
    "hold": {"type": "hold", "value": 0.002},
    "sine": {"type": "sine", "amplitude": 0.005, "frequency": 1.0},
    "steps": {"type": "step", "amplitude": 0.005, "period": 1.0},
    "sweep": {"type": "sweep", "amplitude": 0.002, "f0": 0.2, "f1": 10.0},
}


def shares(scenario: dict, implementation: str = "compiled") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample times, coil shares and the others' median current (samples x lanes) of a scenario."""
    frames, dt = simulate_frames(scenario)
    gen = ResidualGenerator(nominal_design(), THRESHOLDS, GeneratorOptions(implementation=implementation))
    share, others = np.full((len(frames), 4), np.nan), np.full((len(frames), 4), np.nan)
    for k, f in enumerate(frames):
        s = gen.process(round(k * dt * 1e9), MEASUREMENT_CHANNELS, f)
        if s is not None:
            share[k], others[k] = s.coil_share, s.coil_others
    return np.arange(len(frames)) * dt, share, others


@pytest.mark.parametrize("profile", ["pilot", "hold"])
def test_an_open_coil_loses_its_current_in_the_sample_after_the_break(profile):
    onset = 2.0
    t, share, others = shares({"duration": 2.5, "seed": 9, "profile": PROFILES[profile],
                               "faults": [{"kind": "coil_break", "lane": 3, "onset": onset}]})
    tested = np.abs(others[:, 2]) >= MIN_CURRENT
    open_ = tested & (np.abs(share[:, 2] * others[:, 2]) < OPEN)
    after = t >= onset
    assert tested[after].mean() > 0.99  # the others carry the current the share needs, in the hold too
    first = np.flatnonzero(open_ & after)
    assert first.size and t[first[0]] - onset <= 0.002, t[first[0]] - onset if first.size else None
    assert open_[t >= onset + 0.002].all()  # and it stays open
    # the three coils left share the current evenly
    rest = share[t >= onset + 0.02][:, [0, 1, 3]]
    assert np.median(rest) == pytest.approx(1.0, abs=0.02) and (rest > 0.7).all()
    healthy = (t > 0.5) & (t < onset)
    assert not open_[healthy].any() and np.median(share[healthy]) == pytest.approx(1.0, abs=0.02)


def test_no_healthy_coil_reads_as_open_with_uneven_coil_heating():
    """Coils 1 and 2 heat by 40 K (R + 16 %) while 3 and 4 stay cold, the most uneven healthy
    case the fusion's bands allow for, through 15 s of each profile (pilot, hold, sine, steps,
    sweep): no coil's current comes within twice the open-coil band while the others carry
    current."""
    duration = 75.0
    profile = [{**PROFILES[name], "duration": 15.0} for name in ("pilot", "hold", "sine", "steps", "sweep")]
    drift = [{"kind": "coil_temperature", "delta_kelvin": 40.0, "duration": duration, "coils": [1, 2]}]
    t, share, others = shares({"duration": duration, "seed": 4, "profile": profile, "drifts": drift})
    ok = t > 0.5
    tested = np.abs(others[ok]) >= MIN_CURRENT
    for k in range(5):  # the test can fail: the others carry current most of the time in each segment
        segment = (t[ok] >= 15.0 * k) & (t[ok] < 15.0 * (k + 1))
        assert tested[segment].mean() > 0.5, k
    current = np.abs(share[ok] * others[ok])
    assert np.min(np.where(tested, current, np.inf)) > 2 * OPEN
    # the heated coils' shares fell by their resistance rise (R_cold / R_hot = 1 / 1.16)
    end = (t > duration - 1.0)[ok]
    assert np.median(share[ok][end & tested.all(axis=1)][:, :2]) == pytest.approx(1 / 1.16, abs=0.03)


@pytest.mark.parametrize("implementation", ["compiled", "numpy"])
def test_coils_without_any_current_leave_the_frame_finite_and_accepted(implementation):
    """Quantized current sensors at rest read exactly 0 A: the shares are then 0, not inf or
    NaN, and the fusion's input check (which refuses a non-finite frame) takes every frame."""
    frames, dt = simulate_frames({"duration": 0.3, "seed": 2, "profile": PROFILES["hold"]})
    currents = [MEASUREMENT_CHANNELS.index(f"i{j}") for j in range(1, 5)]
    frames[100:, currents] = 0.0
    frames[200:, currents[0]] = 0.2  # one coil carrying current, the other three none
    gen = ResidualGenerator(nominal_design(), THRESHOLDS, GeneratorOptions(implementation=implementation))
    pf, check = None, InputCheck()
    for k, f in enumerate(frames):
        s = gen.process(round(k * dt * 1e9), MEASUREMENT_CHANNELS, f)
        if s is None:
            continue
        pf = pf or ParityFrames(gen)
        values = pf.residual_values(s)
        assert np.isfinite(values).all() and check.residual(pf.residual_names, values), k
        if k >= 200:
            assert s.coil_share[0] == 0.0 and s.coil_others[0] == 0.0 and (s.coil_share[1:] == 0.0).all()


def fits(scenario: dict, implementation: str = "compiled") -> tuple[np.ndarray, np.ndarray]:
    """Sample times and the coil fits (samples x (slope, intercept, slope_sd, intercept_sd) x lanes)."""
    frames, dt = simulate_frames(scenario)
    gen = ResidualGenerator(nominal_design(), THRESHOLDS, GeneratorOptions(implementation=implementation))
    out = np.full((len(frames), 4, 4), np.nan)
    for k, f in enumerate(frames):
        s = gen.process(round(k * dt * 1e9), MEASUREMENT_CHANNELS, f)
        if s is not None:
            out[k] = s.coil_fit
    return np.arange(len(frames)) * dt, out


@pytest.mark.parametrize("kind, lane, magnitude, slope, intercept", [
    ("coil_short", 2, 0.5, 2.0, 0.0),  # R_2 halved: twice the others' current
    ("coil_resistance", 4, 0.8, 1 / 1.8, 0.0),
    ("current_sensor", 2, 0.1, 1.0, 0.1),  # an offset of the reading: slope 1, intercept 0.1 A
], ids=["short", "resistance", "current_sensor"])
def test_the_coil_fit_tells_a_resistance_change_from_an_offset(kind, lane, magnitude, slope, intercept):
    """Seed 2's pilot moves the currents: 1.5 s after the onset each fit has found its lane's
    slope (R_others / R_j) and intercept, with standard deviations that tell them apart."""
    t, fit = fits({"duration": 3.5, "seed": 2, "profile": PROFILES["pilot"],
                   "faults": [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": 2.0}]})
    end = fit[-1, :, lane - 1]
    assert end[0] == pytest.approx(slope, abs=0.05) and end[1] == pytest.approx(intercept, abs=0.01)
    assert end[2] < 0.02 and end[3] < 0.005
    healthy = (t > 0.5) & (t < 2.0)
    assert np.all(np.abs(fit[healthy, 0, :] - 1.0) < 0.1) and np.all(np.abs(fit[healthy, 1, :]) < 0.01)
    # the onset's jump restarted the fit: no standard deviation until it holds 30 samples again
    assert np.all(fit[(t >= 2.001) & (t < 2.02), 2, lane - 1] == NO_FIT)
