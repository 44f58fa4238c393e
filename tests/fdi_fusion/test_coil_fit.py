"""The coil fits (parity node: each coil's current against the other coils') in the evidence and
the decisions: a resistance change named by its slope, an additive fault by its offset."""

from __future__ import annotations

import pytest

from actuator_parity.design_cache import nominal_design
from actuator_parity.frames import ParityFrames
from actuator_parity.generator import COIL_FIT_QUANTITIES, ResidualGenerator
from actuator_parity.kernels import NO_FIT
from actuator_parity.offline import simulate_frames
from actuator_parity.thresholds_io import default_thresholds_path, load
from actuator_sim.channels import MEASUREMENT_CHANNELS
from fdi_fusion.evidence import Evidence
from fdi_fusion.offline import run_scenario
from fdi_fusion.signatures import isolate, signature_table
from fdi_fusion.symptoms import (
    COIL_FIT_CONDITIONS,
    F_R,
    F_U,
    F_YI,
    U_INDEPENDENT,
    YI_INDEPENDENT,
    YX_INDEPENDENT,
    Condition,
    coil,
    coil_fit,
    lane_residual,
)

PILOT = {"type": "pilot", "amplitude": 0.01}
THRESHOLDS, _ = load(default_thresholds_path())
NAMES = ([f"coil_share.{j}" for j in range(1, 5)] + [f"coil_others.{j}" for j in range(1, 5)]
         + [f"coil_fit.{q}.{j}" for q in COIL_FIT_QUANTITIES for j in range(1, 5)])


def frame(slope: float, intercept: float, slope_sd: float, intercept_sd: float) -> list[float]:
    """Lane 1's fit as given, lanes 2-4 healthy; every coil carrying 0.3 A."""
    fit = {"slope": [slope, 1, 1, 1], "intercept": [intercept, 0, 0, 0], "slope_sd": [slope_sd, 0.01, 0.01, 0.01],
           "intercept_sd": [intercept_sd, 0.001, 0.001, 0.001]}
    return [1.0] * 4 + [0.3] * 4 + [v for q in COIL_FIT_QUANTITIES for v in fit[q]]


def active_after(slope: float, intercept: float, slope_sd: float, intercept_sd: float, frames: int = 50) -> set:
    ev = Evidence()
    for k in range(frames):
        ev.update_parity(k * 0.001, NAMES, frame(slope, intercept, slope_sd, intercept_sd))
    return {c for c in COIL_FIT_CONDITIONS if ev.symptoms[coil_fit(1, c)].active}


def test_the_fit_tests_read_slope_and_intercept_against_their_bands_and_sds():
    assert active_after(2.0, 0.0, 0.01, 0.001) == {Condition.HIGH}  # a short: R_1 halved
    assert active_after(0.5, 0.0, 0.01, 0.001) == {Condition.LOW}  # R_1 doubled
    assert active_after(1.0, 0.05, 0.01, 0.001) == {Condition.OFFSET}  # a 50 mA offset
    assert active_after(1 / 1.16, 0.0, 0.01, 0.001) == set()  # a coil 40 K warmer than the others
    assert active_after(2.0, 0.05, 0.2, 0.01) == set()  # within z sd of the bands: no evidence
    assert active_after(2.0, 0.05, NO_FIT, NO_FIT) == set()  # a restarted fit
    assert active_after(2.0, 0.0, 0.01, 0.001, frames=15) == set()  # confirmed only after 20 frames


def fit_symptoms(scenario: dict, lane: int) -> dict[Condition, float | None]:
    """Per coil-fit condition of ``lane``: the first time it was confirmed (None: never), over the
    parity node's residual frames of ``scenario`` read by the fusion's evidence."""
    frames, dt = simulate_frames(scenario)
    gen = ResidualGenerator(nominal_design(), THRESHOLDS)
    pf, ev = None, Evidence()
    first: dict[Condition, float | None] = dict.fromkeys(COIL_FIT_CONDITIONS)
    for k, f in enumerate(frames):
        s = gen.process(round(k * dt * 1e9), MEASUREMENT_CHANNELS, f)
        if s is None:
            continue
        pf = pf or ParityFrames(gen)
        ev.update_parity(k * dt, pf.residual_names, pf.residual_values(s))
        for c in first:
            if first[c] is None and ev.symptoms[coil_fit(lane, c)].active:
                first[c] = k * dt
    return first


@pytest.mark.parametrize("kind, lane, magnitude, seed, named", [
    ("current_sensor", 2, 0.1, 1, Condition.OFFSET),  # an additive fault: the intercept, slope 1
    ("coil_voltage", 1, 1.0, 2, Condition.OFFSET),
    ("coil_short", 2, 0.5, 3, Condition.HIGH),  # a resistance change: the slope
    ("coil_resistance", 4, 0.8, 3, Condition.LOW),
])
def test_the_fit_names_an_offset_or_a_slope_and_never_both(kind, lane, magnitude, seed, named):
    first = fit_symptoms({"duration": 3.5, "seed": seed, "profile": PILOT,
                          "faults": [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": 2.0}]}, lane)
    assert first[named] is not None and 2.0 < first[named] < 2.5, first
    assert all(t is None for c, t in first.items() if c is not named), first


@pytest.mark.parametrize("kind, lane, magnitude, cls", [("coil_short", 2, 0.3, "coil_short"),
                                                        ("coil_resistance", 4, 0.8, "coil_resistance")])
def test_a_resistance_change_is_named_by_its_slope(kind, lane, magnitude, cls):
    """Seed 2's pilot moves the currents: the fit names the class within 0.2 s of the onset."""
    run = run_scenario({"duration": 3.0, "seed": 2, "profile": PILOT,
                        "faults": [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": 2.0}]})
    t, comp, first = run.timeline[0]
    assert comp == f"coil{lane}" and first == cls and t - 2.0 <= 0.2, run.timeline
    assert {c for _, c, _ in run.timeline} == {f"coil{lane}"}
    assert run.decisions[f"coil{lane}"].fault_class == cls


def test_an_offset_names_no_coil_until_the_residuals_tell_a_voltage_from_a_current_sensor():
    """The intercept says additive (a coil voltage or a current-sensor offset); the lane residual,
    f_R and the EKF's R_2 shift are common to both. Neither component is named from them; the
    U-independent residual (a wrong current reading) names the current sensor, the
    y_i-independent one (a changed force) the coil voltage."""
    rows = signature_table()
    common = {F_R, F_U, F_YI, lane_residual(2), YX_INDEPENDENT, coil_fit(2, Condition.OFFSET),
              coil(2, Condition.SHIFT)}
    assert isolate(rows, common) == {}
    assert {c: r.fault_class for c, (r, _) in isolate(rows, common | {U_INDEPENDENT}).items()} \
        == {"current_sensor2": "current_sensor_fault"}
    voltage = (common - {F_R}) | {YI_INDEPENDENT}
    assert {c: r.fault_class for c, (r, _) in isolate(rows, voltage).items()} == {"coil2": "coil_voltage"}
    # slope and intercept both off with f_R: a resistance change still settling in the fit's memory
    settling = {F_R, lane_residual(2), coil_fit(2, Condition.HIGH), coil_fit(2, Condition.OFFSET)}
    assert {c: r.fault_class for c, (r, _) in isolate(rows, settling).items()} == {"coil2": "coil_short"}


@pytest.mark.parametrize("kind, lane, magnitude, seed, component, cls", [
    # full suite, 2026-12-24: both were decided coil 2 first (coil_resistance, 0.12 s after the
    # onset), the current sensor only 0.1 s later
    ("current_sensor", 2, 0.1, 1, "current_sensor2", "current_sensor_fault"),
    ("current_sensor", 2, 0.1, 3, "current_sensor2", "current_sensor_fault"),
    # decided coil_short (the EKF's low R_1) before: the class is right from the first decision
    ("coil_voltage", 1, 1.0, 1, "coil1", "coil_voltage"),
    ("coil_voltage", 1, 2.0, 3, "coil1", "coil_voltage"),  # and no LVDT 4 scale fault meanwhile
])
def test_an_additive_current_fault_is_decided_on_its_own_component_and_class_only(kind, lane, magnitude, seed,
                                                                                  component, cls):
    run = run_scenario({"duration": 6.0, "seed": seed, "profile": PILOT,
                        "faults": [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": 2.0}]})
    assert {c for _, c, _ in run.timeline} == {component}, run.timeline
    assert {first for _, _, first in run.timeline} == {cls}, run.timeline
    assert run.decisions[component].fault_class == cls
