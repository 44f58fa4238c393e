"""The decision rules one by one (fdi_fusion.rules): refinement of a latched decision, the
isolation delays and the single-fault rule, the class of a parity-only resistance fault."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys

import pytest

from fdi_fusion.catalog import FAULT_CLASSES
from fdi_fusion.fusion import Decision, FusionOptions
from fdi_fusion.rules import (
    explained,
    fault_class,
    isolation_delay,
    pulls_ddv_filter,
    refines,
    single_fault_context,
)
from fdi_fusion.signatures import Row, component_symptoms, isolate, signature_table, without_parity
from fdi_fusion.symptoms import (
    COIL_FIT,
    COIL_SHARE,
    DDV_NIS,
    DDV_NIS_FAST,
    F_R,
    F_U,
    U_INDEPENDENT,
    VALVE_IDENTIFIED,
    YI_INDEPENDENT,
    YX_INDEPENDENT,
    Condition,
    coil,
    coil_fit,
    coil_open,
    cylinder,
    lane_fit,
    lane_offset,
    lane_residual,
    lvdt_bias,
    lvdt_scale,
    valve,
)

ROWS = signature_table()
CAUSED = component_symptoms(ROWS)
OPTIONS = FusionOptions()


def row(component: str, cls: str, ekf: bool) -> Row:
    """The table's row of ``component`` and ``cls`` that does (``ekf``) or does not need the EKF (the
    rows of the parity node's coil shares and fits aside: they have tests of their own)."""
    (r,) = [r for r in ROWS if r.component == component and r.fault_class == cls and r.ekf_backed == ekf
            and not any(s.source in (COIL_FIT, COIL_SHARE) for s in r.required)]
    return r


def decided(r: Row, active: set) -> Decision:
    """The latched decision ``r`` made on ``active``."""
    return Decision(r.component, r.fault_class, 1.0, "", 0.8, 3.0, 3.05, "", "", (), r.score(active)[0], row=r)


def test_the_symptom_labels_are_the_published_names():
    assert [str(s) for s in (coil(2, Condition.LOW), coil(3, Condition.BREAK), lvdt_bias(1), lvdt_bias(4, hard=True),
                             valve("viscous_damping"), cylinder(2, "inner_leakage", Condition.HIGH), DDV_NIS_FAST,
                             lane_residual(3), F_R, U_INDEPENDENT)] == [
        "E.R2.low", "E.R3.break", "E.Sb1", "E.Sb4.hard", "E.D_vis.high", "E.cyl2.K_Li.high", "E.ddv.nis_fast",
        "P.lane3", "P.f_R", "P.u"]
    with pytest.raises(ValueError, match="no parameter 'coil_resistance_9'"):
        coil(9, Condition.LOW)


def test_a_symptom_sent_to_another_process_is_the_same_key_there():
    """Pickled (a worker's result, a process pool): equal and of the same hash in a process whose
    string hashing is salted differently."""
    s = coil(3, Condition.SHIFT)
    assert pickle.loads(pickle.dumps(s)) == s and hash(pickle.loads(pickle.dumps(s))) == hash(s)
    code = ("import pickle, sys; from fdi_fusion.symptoms import Condition, coil; "
            "s = pickle.loads(sys.stdin.buffer.read()); sys.exit(0 if s in {coil(3, Condition.SHIFT)} else 1)")
    env = {**os.environ, "PYTHONHASHSEED": "12345", "PYTHONPATH": os.pathsep.join(sys.path)}
    assert subprocess.run([sys.executable, "-c", code], input=pickle.dumps(s), env=env).returncode == 0


# -- refinement --------------------------------------------------------------------------------
PARITY_F_R = {lane_residual(2), F_R, YX_INDEPENDENT}  # coil 2's resistance fault in the parity space


def test_an_ekf_estimate_quantifies_a_parity_decision_while_the_filter_explains_the_data():
    old = decided(row("coil2", "coil_resistance", ekf=False), PARITY_F_R)
    new = row("coil2", "coil_resistance", ekf=True)
    active = PARITY_F_R | {coil(2, Condition.HIGH)}
    assert refines(old, new, new.score(active)[0], active)
    # the same estimate while the DDV filter's innovations are too large: not evidence of a class
    assert not refines(old, new, new.score(active)[0], active | {DDV_NIS_FAST})


def test_an_escalation_refines_even_while_the_innovations_are_large():
    active = {coil(2, Condition.LOW)}
    old = decided(row("coil2", "coil_short", ekf=True), active)
    new = row("coil2", "coil_break", ekf=True)  # priority 1
    now = {coil(2, Condition.BREAK), coil(2, Condition.HIGH), DDV_NIS_FAST}
    assert refines(old, new, new.score(now)[0], now)


def test_an_escalation_is_not_taken_back_by_a_lower_priority_row():
    """An open coil named from its current share is not refined into a resistance fault by the
    EKF's R_j on its way up to the break band."""
    share_row = next(r for r in ROWS if r.component == "coil3" and coil_open(3) in r.required)
    old = decided(share_row, {coil_open(3)})
    new = next(r for r in ROWS if r.component == "coil3" and r.fault_class == "coil_resistance" and r.ekf_backed)
    now = {coil_open(3), coil(3, Condition.HIGH), coil(3, Condition.SHIFT), lane_residual(3)}
    assert new.matches(now) and new.score(now)[0] > 0
    assert not refines(old, new, new.score(now)[0], now)


def test_an_ekf_decision_is_not_downgraded_to_a_parity_level():
    active = {coil(2, Condition.HIGH)}
    old = decided(row("coil2", "coil_resistance", ekf=True), active)
    new = row("coil2", "coil_resistance", ekf=False)
    now = PARITY_F_R | {YI_INDEPENDENT}  # better supported, and the EKF symptom is gone
    assert new.score(now)[0] > old.score
    assert not refines(old, new, new.score(now)[0], now)


def test_the_row_that_made_a_decision_or_a_decision_without_one_is_never_refined():
    r = row("coil2", "coil_resistance", ekf=False)
    old = decided(r, PARITY_F_R)
    assert not refines(old, r, 99, PARITY_F_R)
    old.row = None
    assert not refines(old, row("coil2", "coil_resistance", ekf=True), 99, PARITY_F_R)


def test_better_support_refines_an_equal_one_does_not():
    sensor = {lane_residual(1), lane_residual(3), lane_residual(4)}
    old = decided(row("spool_sensor2", "sensor_bias", ekf=True), {lvdt_bias(2)})
    new = row("spool_sensor2", "sensor_hard", ekf=True)  # priority 1: refines at any support
    assert refines(old, new, new.score(sensor)[0], sensor | {lvdt_bias(2, hard=True), lvdt_bias(2)})
    same = decided(row("valve", "valve_friction", ekf=True), {valve("coulomb_friction")})
    other = row("valve", "damping", ekf=True)
    both = {valve("coulomb_friction"), valve("viscous_damping")}
    assert not refines(same, other, other.score(both)[0], both)  # equal score, old row still matches


def test_a_voltage_fault_revises_a_resistance_decision_only_while_the_ekf_cannot_explain_it():
    old = decided(row("coil2", "coil_resistance", ekf=False), PARITY_F_R)
    new = row("coil2", "coil_voltage", ekf=False)
    now = {lane_residual(2), YX_INDEPENDENT, YI_INDEPENDENT, F_U}  # f_R fell quiet, f_u alarms
    assert refines(old, new, new.score(now)[0], now | {DDV_NIS_FAST})
    # the DDV filter explains the data with a changed R: a resistance fault, not an f_u
    assert not refines(old, new, old.score, now)


# -- isolation delays and the single-fault rule -------------------------------------------------
def test_delays_follow_the_evidence_each_candidate_rests_on():
    sensor = row("spool_sensor1", "sensor_scale", ekf=True)  # EKF only
    assert sensor.ekf_only
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor1", sensor, True, False, {lvdt_scale(1)}) \
        == OPTIONS.ekf_isolation_delay
    # a bias rests on lane 1's offset against the other LVDTs too: the hardware redundancy locates
    # it, no pattern to let settle
    bias = row("spool_sensor1", "sensor_bias", ekf=True)
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor1", bias, True, False, {lvdt_bias(1), lane_offset(1)}) == 0.0
    parity_coil = row("coil2", "coil_resistance", ekf=False)
    assert isolation_delay(OPTIONS, ROWS, "coil2", parity_coil, True, False, PARITY_F_R) \
        == OPTIONS.coil_isolation_delay
    leak = row("cylinder1", "inner_leakage", ekf=True)  # EKF only, but not the DDV filter's
    leaking = {cylinder(1, "inner_leakage", Condition.HIGH)}
    assert isolation_delay(OPTIONS, ROWS, "cylinder1", leak, True, True, leaking) == OPTIONS.isolation_delay


def test_an_lvdt_located_by_the_other_three_is_decided_without_an_isolation_delay():
    """Lane j's offset or line fit against the other LVDTs names sensor j alone (every LVDT reads
    the same spool): no wait for its first decision; a refinement of its class and the EKF-only
    row still wait."""
    lanes = {lane_residual(m) for m in (1, 2, 3)}
    for r in (r for r in ROWS if r.component == "spool_sensor4" and not r.ekf_only):
        assert r.required & {lane_offset(4), lane_fit(4, Condition.STUCK), lane_fit(4, Condition.FIT_SCALE)}
        active = set(r.required) | lanes
        assert isolation_delay(OPTIONS, ROWS, "spool_sensor4", r, True, False, active) == 0.0, r
    # refining a decided sensor's class still waits: the comparison locates, it does not classify
    for r in (r for r in ROWS if r.component == "spool_sensor4" and not r.ekf_only):
        assert isolation_delay(OPTIONS, ROWS, "spool_sensor4", r, False, True, set(r.required) | lanes) \
            == OPTIONS.isolation_delay
    # while the parity space is out, the bias row rests on the EKF alone: the EKF's wait
    (bias,) = [r for r in without_parity(ROWS) if r.component == "spool_sensor4" and r.fault_class == "sensor_bias"]
    assert bias.ekf_only
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor4", bias, True, False, set(bias.required)) \
        == OPTIONS.ekf_isolation_delay


def test_an_lvdt_off_the_other_three_alone_is_located_with_its_class_unresolved():
    """Lane 2's offset against the median of the other LVDTs names spool sensor 2 at once with a
    provisional class; every other row of the sensor resolves it (as a first decision: no
    wait for a row the comparison locates), and the provisional row never replaces a class."""
    got = isolate(ROWS, {lane_offset(2)})
    assert set(got) == {"spool_sensor2"}
    provisional = got["spool_sensor2"][0]
    assert provisional.fault_class == "spool_sensor_unresolved"
    assert not FAULT_CLASSES[provisional.fault_class].resolved and not FAULT_CLASSES[provisional.fault_class].sim_kinds
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor2", provisional, True, False, {lane_offset(2)}) == 0.0
    # a faulty LVDT 2 leaves lane 2's set-of-models residual quiet: with it alarming, no sensor 2 fault
    assert "spool_sensor2" not in isolate(ROWS, {lane_offset(2), lane_residual(2)})
    lanes = {lane_residual(m) for m in (1, 3, 4)}
    old = decided(provisional, {lane_offset(2)})
    for r in (r for r in ROWS if r.component == "spool_sensor2" and r is not provisional):
        active = set(r.required) | ({lane_offset(2)} if not r.ekf_only else set())
        assert r.matches(active), r
        assert refines(old, r, r.score(active)[0], active | {DDV_NIS_FAST}), r  # even while the filter is pulled
        assert not refines(decided(r, active), provisional, 99, active | {lane_offset(2)}), r
    fyx = row("spool_sensor2", "spool_sensor_fault", ekf=False)
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor2", fyx, True, True, set(fyx.required) | lanes) == 0.0


def test_a_spool_force_without_a_lane_is_a_valve_fault_with_its_class_unresolved():
    """The U- and y_i-independent residuals with no symptom that names a lane locate the valve
    (friction or damping: a force on the spool) with a provisional class; any lane's symptom, or
    the y_x-independent residual of a coil or current-sensor fault, forbids it; the EKF's F_C or
    D_vis resolves it, and it never replaces a class."""
    force = {U_INDEPENDENT, YI_INDEPENDENT}
    got = isolate(ROWS, force)
    assert set(got) == {"valve"}
    provisional = got["valve"][0]
    assert provisional.fault_class == "valve_unresolved" and provisional.magnitude_from == ()
    assert not FAULT_CLASSES["valve_unresolved"].resolved and not FAULT_CLASSES["valve_unresolved"].sim_kinds
    assert isolation_delay(OPTIONS, ROWS, "valve", provisional, True, False, force) == OPTIONS.isolation_delay
    # nor while the DDV filter identifies friction and damping inside their bands
    for lane_named in (lane_residual(3), lane_offset(1), lane_fit(4, Condition.STUCK), coil_fit(2, Condition.OFFSET),
                       coil_open(2), YX_INDEPENDENT, F_R, VALVE_IDENTIFIED):
        assert "valve" not in isolate(ROWS, force | {lane_named}), lane_named
    old = decided(provisional, force)
    for cls, parameter in (("valve_friction", "coulomb_friction"), ("damping", "viscous_damping")):
        r = row("valve", cls, ekf=True)
        active = force | {valve(parameter)}
        assert isolate(ROWS, active)["valve"][0] is r  # the EKF's row outscores the provisional one
        assert refines(old, r, r.score(active)[0], active)
        assert not refines(decided(r, active), provisional, 99, active)


def test_the_single_fault_rule_counts_other_decisions_not_the_candidates_own():
    """A provisional LVDT 2 decision is no first fault pulling the filter for LVDT 2's own EKF rows
    (the scale's S_kf resolves it); for another DDV component's EKF-only candidate it is."""
    never_removed = lambda c: False  # noqa: E731
    assert single_fault_context({"spool_sensor2": None}, "spool_sensor2", never_removed, True) == (False, False)
    assert single_fault_context({"spool_sensor2": None}, "valve", never_removed, True) == (True, True)
    scale = row("spool_sensor2", "sensor_scale", ekf=True)
    assert scale.ekf_only
    decided_, pulled = single_fault_context({"spool_sensor2": None}, "spool_sensor2", never_removed, True)
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor2", scale, True, decided_, {lvdt_scale(2)},
                           ddv_pulled=pulled) == OPTIONS.ekf_isolation_delay
    # counted as the candidate's own first fault, it had held the row back
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor2", scale, True, True, {lvdt_scale(2)}, ddv_pulled=True) is None
    friction = row("valve", "valve_friction", ekf=True)
    decided_, pulled = single_fault_context({"spool_sensor2": None}, "valve", never_removed, True)
    assert isolation_delay(OPTIONS, ROWS, "valve", friction, True, decided_, {valve("coulomb_friction")},
                           ddv_pulled=pulled) is None


def test_an_ekf_only_second_ddv_fault_waits_for_the_parity_space():
    short = row("coil2", "coil_short", ekf=True)
    ekf_alone = {coil(2, Condition.LOW)}
    # another DDV component decided: the EKF alone is pulled by that fault
    assert isolation_delay(OPTIONS, ROWS, "coil2", short, True, True, ekf_alone) is None
    # the parity space isolates coil 2 on its own: two methods agree, the second fault is decided
    assert isolation_delay(OPTIONS, ROWS, "coil2", short, True, True, ekf_alone | PARITY_F_R) \
        == OPTIONS.ekf_isolation_delay
    # a refinement of the component's own decision is not a second fault
    assert isolation_delay(OPTIONS, ROWS, "coil2", short, False, True, ekf_alone) == OPTIONS.ekf_isolation_delay


def test_ekf_only_candidates_wait_while_a_coil_lanes_current_misbehaves_undecided():
    """An additive fault on coil 1's current not yet decided pulls the DDV filter: its LVDT 4
    scale candidate waits; once a decision explains the lane's symptom, or for coil 1's own
    rows, the EKF's delay applies."""
    scale4 = row("spool_sensor4", "sensor_scale", ekf=True)
    offset1 = coil_fit(1, Condition.OFFSET)
    pulled = {lvdt_scale(4), offset1, lane_residual(1)}
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor4", scale4, True, False, pulled) is None
    assert isolation_delay(OPTIONS, ROWS, "spool_sensor4", scale4, True, False, pulled, frozenset({offset1})) \
        == OPTIONS.ekf_isolation_delay
    short1 = row("coil1", "coil_short", ekf=True)
    assert isolation_delay(OPTIONS, ROWS, "coil1", short1, True, False, {coil(1, Condition.LOW), offset1}) \
        == OPTIONS.ekf_isolation_delay
    assert isolation_delay(OPTIONS, ROWS, "coil2", row("coil2", "coil_short", ekf=True), True, False,
                           {coil(2, Condition.LOW), coil_open(1)}) is None


def test_after_a_removed_sensor_fault_the_ekf_names_a_second_fault_its_own_parity_symptom_confirms():
    """An LVDT 1 fault decided, its sensor gated and the DDV filter restarted without it (no longer
    pulled): a coil 2 short from the EKF alone is decided when f_R (no symptom of an LVDT fault)
    confirms it; an LVDT 3 bias needs lane 3's offset against the others;
    while the first fault still pulls the filter, neither is decided."""
    short, bias3 = row("coil2", "coil_short", ekf=True), row("spool_sensor3", "sensor_bias", ekf=True)
    first = {lane_residual(2), lane_residual(3), lane_residual(4), lane_offset(1), U_INDEPENDENT}
    now = first | {coil(2, Condition.LOW), lvdt_bias(3), F_R}
    assert isolation_delay(OPTIONS, ROWS, "coil2", short, True, True, now, first, ddv_pulled=False) \
        == OPTIONS.ekf_isolation_delay
    assert isolation_delay(OPTIONS, ROWS, "coil2", short, True, True, now - {F_R}, first, ddv_pulled=False) is None
    # the bias row itself requires lane 3's offset (not explained by the first decision)
    assert not bias3.matches(now, first) and bias3.matches(now | {lane_offset(3)}, first)
    assert isolation_delay(OPTIONS, ROWS, "coil2", short, True, True, now, first, ddv_pulled=True) is None
    # the valve has no parity symptom of its own: the filter's window NIS must be healthy too
    friction = row("valve", "valve_friction", ekf=True)
    rubbing = now | {valve("coulomb_friction")}
    assert isolation_delay(OPTIONS, ROWS, "valve", friction, True, True, rubbing, first, ddv_pulled=False) \
        == OPTIONS.ekf_isolation_delay
    assert isolation_delay(OPTIONS, ROWS, "valve", friction, True, True, rubbing | {DDV_NIS}, first,
                           ddv_pulled=False) is None


def test_which_decided_faults_still_pull_the_ddv_filter():
    """A sensor fault until its sensor is removed from the filter and the filter explains the
    data again; every other DDV fault always; the cylinders never."""
    assert pulls_ddv_filter("spool_sensor1", sensor_removed=False, filter_explains=True)
    assert not pulls_ddv_filter("spool_sensor1", sensor_removed=True, filter_explains=True)
    assert pulls_ddv_filter("spool_sensor1", sensor_removed=True, filter_explains=False)
    assert pulls_ddv_filter("current_sensor3", False, True) and not pulls_ddv_filter("current_sensor3", True, True)
    assert all(pulls_ddv_filter(c, True, True) for c in ("coil2", "coil3", "valve"))
    assert not pulls_ddv_filter("cylinder1", False, False)


def test_a_decision_explains_what_its_row_requires_and_is_supported_by():
    """An LVDT 1 fault located by the lane pattern explains the U-independent residual (a
    supporting symptom), which a coil short's row forbids: for coil 2 it no longer forbids."""
    located = row("spool_sensor1", "spool_sensor_fault", ekf=False)
    pattern = {lane_residual(2), lane_residual(3), lane_residual(4), lane_offset(1), U_INDEPENDENT, YI_INDEPENDENT}
    d = decided(located, pattern)
    now = pattern | {coil(2, Condition.LOW), F_R}
    assert explained(d, CAUSED, now) == frozenset(pattern)  # f_R is no symptom of a spool sensor fault
    short = row("coil2", "coil_short", ekf=True)
    assert not short.matches(now) and short.matches(now, explained(d, CAUSED, now))
    # a row whose required symptoms are residue is not let through: coil 3's parity row of a
    # resistance fault (lane 3 and f_R) with lanes 2 and 4 forbidding it
    parity_coil = row("coil3", "coil_resistance", ekf=False)
    residue = pattern | {F_R}
    assert not parity_coil.matches(residue, explained(d, CAUSED, residue))
    # an open coil first decided as a resistance fault explains every symptom of a coil fault
    # (f_R, y_x-independent), not only those of the row that named it
    open_coil = decided(row("coil3", "coil_resistance", ekf=True), {coil(3, Condition.HIGH)})
    seen = now | {YX_INDEPENDENT, lane_residual(3)}
    assert {F_R, YX_INDEPENDENT, lane_residual(3)} <= explained(open_coil, CAUSED, seen)
    assert explained(Decision("coil2", "coil_short", 1.0, "", 0.8, 3.0, 3.05, "", "", ()), CAUSED, now) == frozenset()


# -- the class -------------------------------------------------------------------------------
def test_a_parity_only_resistance_fault_below_r0_is_a_short():
    parity = row("coil2", "coil_resistance", ekf=False)
    assert fault_class(parity, 6.0) == "coil_short"
    assert fault_class(parity, 15.0) == "coil_resistance"
    assert fault_class(row("coil2", "coil_resistance", ekf=True), 6.0) == "coil_resistance"
