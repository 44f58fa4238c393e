"""The fault signature matrix and the decision core on synthetic evidence and on the simulation."""

from __future__ import annotations

import math

import pytest

from actuator_sim.channels import MEASUREMENT_CHANNELS, sensor_valid_channel
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion.catalog import COMPONENTS
from fdi_fusion.fusion import FusionCore, FusionOptions
from fdi_fusion.offline import run_scenario
from fdi_fusion.pipeline import Pipeline
from fdi_fusion.signatures import check_table, component_symptoms, isolate, signature_table
from fdi_fusion.symptoms import (
    F_R,
    U_INDEPENDENT,
    VALVE_IDENTIFIED,
    YI_INDEPENDENT,
    YX_INDEPENDENT,
    Condition,
    coil,
    coil_fit,
    lane_offset,
    lane_residual,
    lvdt_bias,
)

ROWS = signature_table()
PILOT = {"type": "pilot", "amplitude": 0.01}


def test_signature_table_is_complete_and_unambiguous():
    assert check_table(ROWS) == []
    covered = {r.component for r in ROWS}
    assert covered == set(COMPONENTS)  # every monitored component can be decided


def test_parity_lane_pattern_locates_a_spool_sensor_and_a_coil():
    lanes_but_3 = {lane_residual(1), lane_residual(2), lane_residual(4), U_INDEPENDENT, YI_INDEPENDENT}
    sensor = isolate(ROWS, lanes_but_3 | {lane_offset(3)})
    assert set(sensor) == {"spool_sensor3"} and sensor["spool_sensor3"][0].fault_class == "spool_sensor_fault"
    # the lane pattern alone, with lane 3 agreeing with the other LVDTs (no offset): no sensor fault
    assert "spool_sensor3" not in isolate(ROWS, lanes_but_3)
    coil = isolate(ROWS, {lane_residual(2), F_R, YX_INDEPENDENT})
    assert set(coil) == {"coil2"} and coil["coil2"][0].fault_class == "coil_resistance"


def test_an_ekf_sensor_symptom_contradicted_by_the_parity_lanes_is_not_a_sensor_fault():
    # the EKF's S_b2 pulled by a fault on lane 1: lane 2's residual alarms, so it is not sensor 2
    got = isolate(ROWS, {lvdt_bias(2), lane_residual(2), lane_residual(3), lane_residual(4), lane_offset(1)})
    assert "spool_sensor2" not in got and "spool_sensor1" in got


def test_an_ekf_bias_the_direct_lvdt_comparison_does_not_see_is_not_a_sensor_bias():
    """A bias beyond the EKF's band is five times the offset band of the comparison with the other
    LVDTs: an EKF bias without the lane's offset is the filter pulled by another fault (a ramped
    current-sensor fault made it name three LVDTs), with it the sensor is biased."""
    pulled = {lvdt_bias(j) for j in (1, 3, 4)} | {lane_residual(2), YI_INDEPENDENT}
    assert not {"spool_sensor1", "spool_sensor3", "spool_sensor4"} & set(isolate(ROWS, pulled))
    biased = isolate(ROWS, {lvdt_bias(3), lane_offset(3)})
    assert set(biased) == {"spool_sensor3"} and biased["spool_sensor3"][0].fault_class == "sensor_bias"


def test_a_row_whose_every_symptom_other_decisions_explain_is_no_new_fault():
    """An open coil 3 and an LVDT 2 bias decided: their lane 3 residual, y_x-independent residual,
    R_3 shift, coil 3 fit intercept and U-independent residual are the current-sensor 3 pattern,
    but none of it is fresh; a coil 2 decided first for what is its current sensor's fault (the
    coil-first gap): the U-independent symptom no coil explains still names current sensor 2."""
    caused = component_symptoms(ROWS)
    active = {lane_residual(3), YX_INDEPENDENT, coil(3, Condition.SHIFT), coil(3, Condition.BREAK),
              coil_fit(3, Condition.OFFSET), U_INDEPENDENT, lane_offset(2), lvdt_bias(2)}
    explained = (caused["coil3"] | caused["spool_sensor2"]) & active
    assert "current_sensor3" not in isolate(ROWS, active, explained)
    assert "current_sensor3" in isolate(ROWS, active)  # the same symptoms with nothing decided
    first = {lane_residual(2), F_R, YX_INDEPENDENT, coil(2, Condition.SHIFT), coil_fit(2, Condition.OFFSET)}
    now = first | {U_INDEPENDENT}
    assert "current_sensor2" in isolate(ROWS, now, caused["coil2"] & now)


def test_decisions_latch_until_reset_and_unknown_scheme_is_refused():
    core = FusionCore(FusionOptions(scheme="comparison"))
    names = ["nonlinear.u_independent.alarm_mean", "nonlinear.u_independent.alarm_var"]
    names += [f"set_of_models.lane{j}.alarm_{s}" for j in (1, 2, 4) for s in ("mean", "var")]
    names += ["nonlinear.yi_independent.alarm_mean", "nonlinear.yi_independent.alarm_var"]
    names += ["spool_offset.3"]  # LVDT 3 off the others by 1 V
    for k in range(200):
        core.update_parity(k * 1e-3, names, [1.0] * len(names))
    assert "spool_sensor3" in core.decisions
    d = core.decisions["spool_sensor3"]
    assert d.methods == "parity" and d.agreement == "parity only" and d.detected_at <= d.isolated_at
    for k in range(200, 3000):
        core.update_parity(k * 1e-3, names, [0.0] * len(names))
    assert "spool_sensor3" in core.decisions  # latched
    core.reset()
    assert core.decisions == {}
    with pytest.raises(ValueError, match="scheme"):
        FusionCore(FusionOptions(scheme="bogus"))


def test_stale_sources_are_reported():
    core = FusionCore()
    core.update_parity(0.0, [], [])
    core.update_parity(5.0, [], [])
    assert core.stale(5.0) == []
    assert core.stale(7.0) == ["parity"]


# a constant LVDT offset is both a bias (EKF: S_b) and an additive sensor fault f_yx (parity)
OFFSET = ("sensor_bias", "spool_sensor_fault")
# s from the onset to the decision on the component: the comparison of the four LVDTs names an
# LVDT fault within a few samples (measured: 6-10 ms; issue 12's targets: 20 ms for a stuck LVDT,
# 100 ms for an additive one); every other kind within 0.9 s
ISOLATED_WITHIN = {"sensor_hard": 0.02, "sensor_bias": 0.03, "spool_sensor": 0.03}


@pytest.mark.parametrize("kind,lane,magnitude,component,classes,value,rel", [
    ("sensor_bias", 1, 0.5, "spool_sensor1", OFFSET, 0.5, 0.1),
    ("spool_sensor", 3, 5e-5, "spool_sensor3", OFFSET, 0.5, 0.1),
    ("coil_short", 2, 0.5, "coil2", ("coil_short",), 5.0, 0.1),
    ("valve_friction", 0, 3.0, "valve", ("valve_friction",), 15.0, 0.1),
    ("current_sensor", 2, 0.1, "current_sensor2", ("current_sensor_fault",), 0.1, 0.1),
    ("sensor_scale", 2, 0.1, "spool_sensor2", ("sensor_scale",), 0.1, 0.1),
    ("sensor_hard", 4, 0.0, "spool_sensor4", ("sensor_hard",), 0.0, 0.05),
    ("sensor_hard", 1, 10.0, "spool_sensor1", ("sensor_hard",), 10.0, 0.05),
    ("coil_resistance", 4, 0.5, "coil4", ("coil_resistance",), 15.0, 0.1),
    ("coil_voltage", 1, 2.0, "coil1", ("coil_voltage",), 2.0, 0.1),
])
def test_faults_are_isolated_to_the_right_component_class_and_magnitude(kind, lane, magnitude, component,
                                                                         classes, value, rel):
    """Full cores (EKF 50 Hz estimates, parity per sample, adaptive coupling), fault at 2 s."""
    run = run_scenario({"duration": 4.0, "seed": 9, "profile": PILOT,
                        "faults": [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": 2.0}]})
    assert {c for _, c, _ in run.timeline} == {component}  # the only component decided (classes may refine)
    d = run.decisions[component]
    assert d.fault_class in classes
    assert d.magnitude == pytest.approx(value, rel=rel, abs=0.05 if value == 0.0 else 0.0)
    assert 2.0 <= d.detected_at < 2.6 and d.isolated_at - 2.0 <= ISOLATED_WITHIN.get(kind, 0.9)


def test_an_lvdt_off_the_other_three_is_named_at_once_and_gated_only_once_its_class_is_resolved():
    """A 10 % scale on LVDT 2 (full suite, seed 1): lane 2 leaves the median of the other LVDTs
    67 ms after the onset, the set-of-models lanes and the line fit that name the scale 2 s
    later. The sensor is named at the offset, its class unresolved (spool_sensor_unresolved), and
    it stays in the DDV filter until the class is resolved: the coupling gates it out then, not
    before (a gated sensor's estimates freeze, and the EKF's S_kf is evidence for the class). Before
    the provisional class (2026-12-25) the first decision came at 4.08 s."""
    sc = from_mapping({"duration": 6.0, "seed": 1, "profile": PILOT,
                       "faults": [{"kind": "sensor_scale", "lane": 2, "magnitude": 0.1, "onset": 2.0}]})
    sim, pipe = Simulator(sc), Pipeline()
    valid = sensor_valid_channel("yS2")
    seen, classes = [], []  # (class, yS2 valid in the gating) at each change of either
    for k in range(sc.samples):
        pipe.feed(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step())
        d = pipe.core.decisions.get("spool_sensor2")
        if d is not None:
            names, values = pipe.core.ekf_gating()
            state = (d.fault_class, values[names.index(valid)])
            if not seen or seen[-1] != state:
                seen.append(state)
                classes.append(d)
    assert set(pipe.core.decisions) == {"spool_sensor2"}
    first, last = classes[0], pipe.core.decisions["spool_sensor2"]
    assert seen[0] == ("spool_sensor_unresolved", 1.0) and first.isolated_at - 2.0 <= 0.1
    assert last.fault_class == "sensor_scale" and last.isolated_at == first.isolated_at
    assert last.classified_at - 2.0 > 1.0  # the class came with its own evidence, later
    # gated out of the filter only with a resolved class
    assert all(v == 1.0 for c, v in seen if c == "spool_sensor_unresolved")
    assert seen[-1] == ("sensor_scale", 0.0)


def test_healthy_run_makes_no_decision():
    run = run_scenario({"duration": 20.0, "seed": 12, "profile": PILOT})
    assert run.decisions == {}, {c: d.fault_class for c, d in run.decisions.items()}


def test_a_decision_is_never_stamped_before_the_symptoms_it_rests_on():
    """An LVDT 2 bias at 5 s after an open coil 3: the core steps an EKF frame after the residual
    frames up to its stamp plus ekf_join, so the LVDT row (no isolation wait) matched at an EKF
    step stamped before the lane offset it requires was confirmed. It was decided at 4.999 s, before
    the fault, and scored as a false decision and a missed bias (multi suite, seed 2); and its
    detection time was the open coil's lane residuals' (2.2 s)."""
    run = run_scenario({"duration": 6.0, "seed": 2, "profile": PILOT,
                        "faults": [{"kind": "coil_break", "lane": 3, "onset": 2.0},
                                   {"kind": "sensor_bias", "lane": 2, "magnitude": 0.5, "onset": 5.0}]})
    assert set(run.decisions) == {"coil3", "spool_sensor2"}
    d = run.decisions["spool_sensor2"]
    assert 5.0 <= d.isolated_at <= 5.1
    # detected by the bias's own symptoms, not by the open coil's lane residuals it also requires
    assert 5.0 <= d.detected_at <= d.isolated_at


def test_coil_break_is_decided_as_a_break_of_that_coil():
    run = run_scenario({"duration": 4.0, "seed": 9, "profile": PILOT,
                        "faults": [{"kind": "coil_break", "lane": 3, "magnitude": 1.0, "onset": 2.0}]})
    assert {c for _, c, _ in run.timeline} == {"coil3"}
    d = run.decisions["coil3"]
    assert d.fault_class == "coil_break" and d.magnitude > 25.0 and d.isolated_at < 3.0  # beyond the 2.5 R0 band


def test_a_spool_force_no_lane_names_is_located_on_the_valve_with_its_class_unresolved():
    """A x4 damping on the pilot (full suite, seed 1): the U- and y_i-independent residuals rise
    2.07 s after the onset, no lane's symptom with them, and the EKF's D_vis never confirms in
    the run. The valve is named, its class unresolved, and its size unknown (the parity space
    sees a force on the spool, not which). Before the provisional class (2026-12-25) nothing was
    decided in the run."""
    run = run_scenario({"duration": 6.0, "seed": 1, "profile": PILOT,
                        "faults": [{"kind": "damping", "magnitude": 3.0, "onset": 2.0}]})
    assert set(run.decisions) == {"valve"}
    d = run.decisions["valve"]
    assert d.fault_class == "valve_unresolved" and not math.isfinite(d.magnitude)
    assert 4.0 <= d.isolated_at <= 4.3 and d.methods == "parity"


def test_a_friction_the_parity_space_locates_first_is_classified_by_the_ekf():
    """A x2.5 friction (full suite, seed 1): the spool force's residuals locate the valve 0.25 s
    before the EKF's F_C names the class, which then resolves the decision in place."""
    run = run_scenario({"duration": 5.0, "seed": 1, "profile": PILOT,
                        "faults": [{"kind": "valve_friction", "magnitude": 2.5, "onset": 2.0}]})
    assert set(run.decisions) == {"valve"}
    d = run.decisions["valve"]
    assert d.fault_class == "valve_friction" and d.magnitude == pytest.approx(2.5 * 5.0, rel=0.15)
    assert d.isolated_at < d.classified_at and d.classified_at - d.isolated_at >= 0.1


def test_a_healthy_fast_sweep_the_parity_model_misses_is_no_valve_fault():
    """At 8-10 Hz the spool moves faster than the parity space's linear model follows: its U- and
    y_i-independent residuals rise together with no lane's symptom, the valve's provisional
    pattern. The DDV filter, whose model has the friction nonlinearity, identifies friction and
    damping inside their bands then (E.valve.identified), which forbids the row: no decision.
    Without that (healthy_2h.yaml, 2026-12-25), each mixed run decided a false valve_unresolved at
    the top of its sweep."""
    sc = from_mapping({"duration": 22.0, "seed": 1, "profile": [
        {"type": "pilot", "duration": 12.0, "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5},
        {"type": "sweep", "duration": 10.0, "amplitude": 0.002, "f0": 8.0, "f1": 10.0}]})
    sim, pipe = Simulator(sc), Pipeline()
    force = {U_INDEPENDENT, YI_INDEPENDENT}
    pattern_seen = []
    for k in range(sc.samples):
        pipe.feed(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step())
        active = pipe.core._active
        if force <= pipe.core.evidence.active() and not pattern_seen:
            pattern_seen.append(frozenset(active))
    assert pattern_seen, "the premise: the fast sweep raises both residuals"
    (active,) = pattern_seen
    assert VALVE_IDENTIFIED in active
    assert isolate(ROWS, active - {VALVE_IDENTIFIED}).get("valve", (None,))[0].fault_class == "valve_unresolved"
    assert pipe.core.decisions == {}
