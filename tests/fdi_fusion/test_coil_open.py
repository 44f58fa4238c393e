"""An open coil decided from the coil current shares (parity node): within milliseconds of the
break, before the EKF's resistance estimate can climb; no share evidence without current, nor
from a lane whose current sensor is decided wrong."""

from __future__ import annotations

import math

import pytest

from actuator_parity.generator import COIL_FIT_QUANTITIES
from fdi_fusion.evidence import Evidence
from fdi_fusion.offline import run_scenario
from fdi_fusion.symptoms import coil_open

PROFILES = {"pilot": {"type": "pilot", "amplitude": 0.01}, "hold": {"type": "hold", "value": 0.002}}
NAMES = ([f"coil_share.{j}" for j in range(1, 5)] + [f"coil_others.{j}" for j in range(1, 5)]
         + [f"coil_fit.{q}.{j}" for q in COIL_FIT_QUANTITIES for j in range(1, 5)])
HEALTHY_FITS = [1.0] * 4 + [0.0] * 4 + [0.01] * 4 + [0.001] * 4  # slopes, intercepts, their sds


@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_an_open_coil_is_decided_within_20_ms(profile):
    run = run_scenario({"duration": 3.0, "seed": 9, "profile": PROFILES[profile],
                        "faults": [{"kind": "coil_break", "lane": 3, "onset": 2.0}]})
    first = run.timeline[0]
    assert first[1:] == ("coil3", "coil_break") and 2.0 <= first[0] <= 2.02, run.timeline
    assert {c for _, c, _ in run.timeline} == {"coil3"}  # the other coils and their sensors stay healthy
    d = run.decisions["coil3"]
    assert "P.open3" in d.evidence and d.detected_at <= 2.02


def test_the_ekf_quantifies_the_open_coil_later_without_changing_the_class():
    run = run_scenario({"duration": 4.0, "seed": 9, "profile": PROFILES["pilot"],
                        "faults": [{"kind": "coil_break", "lane": 3, "onset": 2.0}]})
    assert {cls for _, _, cls in run.timeline} == {"coil_break"}
    d = run.decisions["coil3"]
    assert d.classified_at <= 2.02 and d.magnitude > 25.0  # R beyond the 2.5 R0 band, in ohm


def test_a_current_sensor_offset_is_not_taken_for_an_open_coil():
    """The CI suite's 0.1 A offset on current sensor 2: its reading crosses 0 while the current
    passes -0.1 A (1.4 s after the onset), where its share of the others' current is near 0.
    That lane's current sensor is decided wrong by then, so its share is no evidence."""
    run = run_scenario({"duration": 6.0, "seed": 9, "profile": PROFILES["pilot"],
                        "faults": [{"kind": "current_sensor", "lane": 2, "magnitude": 0.1, "onset": 2.0}]})
    assert {c for _, c, _ in run.timeline} == {"current_sensor2"}, run.timeline


def frame(share: float, others: float) -> list[float]:
    return [share, 1.0, 1.0, 1.0] + [others] * 4 + HEALTHY_FITS


def feed(ev: Evidence, t0: float, samples: int, share: float, others: float) -> float:
    """``samples`` residual frames at 1 kHz from ``t0``; returns the time after the last."""
    for k in range(samples):
        ev.update_parity(t0 + k * 0.001, NAMES, frame(share, others))
    return t0 + samples * 0.001


def test_an_open_coil_confirms_on_the_parity_time_after_a_healthy_share():
    ev = Evidence()
    s = ev.symptoms[coil_open(1)]
    t = feed(ev, 0.0, 100, 1.0, 0.3)  # healthy
    start = t
    feed(ev, t, 20, 0.001, 0.3)  # 0.3 mA of 0.3 A: open
    assert s.active and s.since - start == pytest.approx(ev.options.parity_confirm, abs=1.5e-3)
    assert s.value == 0.001


def test_no_open_coil_without_current_in_the_others_or_without_the_break():
    o = Evidence().options
    ev = Evidence()  # the others carry too little current: a share near 0 is no evidence
    t = feed(ev, 0.0, 100, 1.0, o.coil_share_min_current / 2)
    feed(ev, t, 100, 0.0, o.coil_share_min_current / 2)
    assert not ev.symptoms[coil_open(1)].active and ev.symptoms[coil_open(1)].confirm.first_seen is None
    ev = Evidence()  # reached gradually (an offset cancelling the current as it moves): not open
    t = feed(ev, 0.0, 100, 1.0, 0.3)
    for k in range(100):  # the share falls from 0.5 to 0 over 100 ms
        ev.update_parity(t + k * 0.001, NAMES, frame(0.5 * (1 - k / 99), 0.3))
    assert not ev.symptoms[coil_open(1)].active
    ev = Evidence()  # a heated coil's share (R + 16 %) is no open coil
    feed(ev, 0.0, 100, 1 / 1.16, 0.3)
    assert not ev.symptoms[coil_open(1)].active and math.isnan(ev.symptoms[coil_open(1)].value)
