"""The residual statistics hold through fast transients (GeneratorOptions.transient_hold): the
linear parity relations do not hold while a coil voltage jumps or the spool moves fast, so that
healthy ram steps raised every residual's alarm, while faults under the same steps are still seen
within milliseconds, on the right lanes."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_parity.design_cache import nominal_design
from actuator_parity.generator import GeneratorOptions, ResidualGenerator
from actuator_parity.offline import run_frames, simulate_frames
from actuator_parity.thresholds_io import default_thresholds_path, load
from fdi_fusion.symptoms import PARITY_RESIDUALS

THRESHOLDS, _ = load(default_thresholds_path())
STEPS = {"type": "step", "amplitude": 0.005, "period": 1.0}  # 5 mm ram steps: the valve fully open for 50 ms
FAST_STEPS = {"type": "step", "amplitude": 0.003, "period": 0.5}
EVIDENCE = tuple(PARITY_RESIDUALS)  # the residuals the fusion stage reads
ONSET = 6.3  # between two steps of either profile


def alarms(scenario: dict, hold: float):
    frames, dt = simulate_frames(scenario)
    gen = ResidualGenerator(nominal_design(), THRESHOLDS, GeneratorOptions(transient_hold=hold))
    tr = run_frames(frames, dt, gen)
    cols = [tr.column(n) for n in EVIDENCE]
    return tr.t, (tr.alarm_mean | tr.alarm_var)[:, cols], gen


@pytest.mark.parametrize("profile", [STEPS, FAST_STEPS], ids=["5 mm every 1 s", "3 mm every 0.5 s"])
def test_healthy_steps_raise_no_alarm_and_did_without_the_hold(profile):
    t, a, gen = alarms({"duration": 12.0, "seed": 5, "profile": profile}, hold=2.0)
    ok = t > 0.5
    assert not a[ok].any(), [EVIDENCE[j] for j in np.flatnonzero(a[ok].any(axis=0))]
    assert 0.05 < gen.counters.transient / gen.counters.accepted < 0.3  # held, not blind
    _, a0, _ = alarms({"duration": 12.0, "seed": 5, "profile": profile}, hold=0.0)
    assert a0[ok].mean() > 0.05  # the test can fail: without the hold the steps alarm


@pytest.mark.parametrize("kind, lane, magnitude, lanes, within", [
    ("sensor_bias", 1, 0.5, (2, 3, 4), 0.01),  # every lane but the faulty sensor's
    ("coil_short", 2, 0.5, (2,), 0.05),
    ("coil_break", 3, 1.0, (3,), 0.05),
    ("coil_voltage", 1, 2.0, (1,), 0.05),
    ("current_sensor", 2, 0.1, (2,), 0.05),
])
def test_faults_under_steps_alarm_at_once_on_their_lanes(kind, lane, magnitude, lanes, within):
    sc = {"duration": 8.0, "seed": 5, "profile": STEPS,
          "faults": [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": ONSET}]}
    t, a, _ = alarms(sc, hold=2.0)
    assert not a[(t > 0.5) & (t < ONSET)].any()
    for j in lanes:
        col = EVIDENCE.index(f"set_of_models.lane{j}")
        hit = np.flatnonzero(a[:, col] & (t >= ONSET))
        assert hit.size and t[hit[0]] - ONSET <= within, (kind, j, t[hit[0]] - ONSET if hit.size else None)
