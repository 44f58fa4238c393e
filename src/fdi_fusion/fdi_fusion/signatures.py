"""The fault signature matrix: which symptoms make which (component, fault class), and isolation.

A row names a component and a fault class, the symptoms it *requires* (all present), those it
*forbids* (none present) and those that *support* it (raise its confidence). The structure
follows what is measured (docs/parity.md, docs/ekf.md):

- spool sensor j: the EKF's S_b_j / Skf_j tests; in the parity space the set-of-models
  residuals of every lane but j, and the U- and y_i-independent structured residuals;
- coil j: the EKF's R_j tests (short, break, increase); the set-of-models residual of lane j
  alone, the y_x-independent structured residual; an open coil from the coil current shares
  (coil j carries none of the current the others carry);
- current sensor: the U- and y_x-independent structured residuals without the y_i-independent
  one; the lane from the EKF's R_j that moves most (a current offset biases R_j = U/i);
- coil voltage f_u: the y_x- and y_i-independent residuals without the U-independent one;
- valve: friction and damping from the EKF; cylinder j: leakage and edge wear from the EKF.

:func:`isolate` evaluates every row; per component the matching row with the most matched
symptoms wins. :func:`check_table` proves the table unambiguous: for every row, its required
symptoms alone select exactly that row for its component.
"""

from __future__ import annotations

from collections.abc import Set as AbstractSet
from dataclasses import dataclass, replace
from functools import cached_property

from actuator_sim.parameters import COILS, HYDRAULIC_SYSTEMS

from .catalog import COMPONENTS, FAULT_CLASSES
from .symptoms import (
    COIL_FIT_CONDITIONS,
    DDV_NIS_FAST,
    F_R,
    F_U,
    F_YI,
    OVERLAP_MEAN,
    U_INDEPENDENT,
    VALVE_IDENTIFIED,
    YI_INDEPENDENT,
    YX_INDEPENDENT,
    CoilSlope,
    Condition,
    MagnitudeSource,
    Method,
    SecondaryLevel,
    SpoolOffset,
    Symptom,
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


@dataclass(frozen=True)
class Row:
    component: str
    fault_class: str
    required: frozenset[Symptom]
    forbidden: frozenset[Symptom] = frozenset()
    supporting: frozenset[Symptom] = frozenset()
    magnitude_from: tuple[MagnitudeSource, ...] = ()  # giving the magnitude, first finite wins
    priority: int = 0  # a matching row of higher priority (an escalation: break, hard fault) refines a decision
    # required parity symptoms that only confirm the row's EKF test: dropped while the parity
    # space is out (:func:`without_parity`), so that the EKF alone still names the fault
    parity_confirms: frozenset[Symptom] = frozenset()

    def matches(self, active: AbstractSet[Symptom], explained: AbstractSet[Symptom] = frozenset()) -> bool:
        """All required symptoms active and none of the forbidden. ``explained``: active symptoms
        other decisions explain (:func:`fdi_fusion.rules.explained`); they forbid nothing when the
        row rests on fresh evidence alone (none of its required symptoms is explained)."""
        if not self.required <= active:
            return False
        if explained and self.required <= explained:
            # every symptom it needs is one other decisions explain: no evidence of a fault of
            # its own (multi suite, 2026-12-23: an open coil 3's lane residual, y_x-independent
            # residual and R_3 shift with an LVDT 2 bias's U-independent one made a current
            # sensor 3 decision 3.4 s after the bias)
            return False
        forbidding = active - explained if explained and not (self.required & explained) else active
        return not (self.forbidden & forbidding)

    def score(self, active: AbstractSet[Symptom]) -> tuple[int, float]:
        sup = len(self.supporting & active)
        return len(self.required) + sup, (sup / len(self.supporting)) if self.supporting else 1.0

    @property
    def ekf_backed(self) -> bool:
        """The row requires an EKF parameter test: its magnitude is an estimate of that parameter."""
        return any(s.method is Method.EKF for s in self.required)

    @cached_property  # read for every row at every isolation: looked up once
    def provisional(self) -> bool:
        """The row names a provisional class: the component located, its class not yet resolved."""
        return not FAULT_CLASSES[self.fault_class].resolved

    @property
    def ekf_only(self) -> bool:
        """No parity symptom is required: the EKF alone names the row."""
        return all(s.method is Method.EKF for s in self.required)


def _lanes(j: int) -> frozenset[Symptom]:
    """The set-of-models residuals of every lane but j (all four for j = 0)."""
    return frozenset(lane_residual(m) for m in range(1, COILS + 1) if m != j)


def signature_table() -> tuple[Row, ...]:
    rows: list[Row] = []
    for j in range(1, COILS + 1):
        others, own = _lanes(j), frozenset({lane_residual(j)})
        offset = frozenset({lane_offset(j)})  # lane j off the other LVDTs: supports every sensor-j row
        sensor = frozenset({U_INDEPENDENT, YI_INDEPENDENT}) | others | offset
        bias, hard, scale = lvdt_bias(j), lvdt_bias(j, hard=True), lvdt_scale(j)
        stuck, fit_scale = lane_fit(j, Condition.STUCK), lane_fit(j, Condition.FIT_SCALE)
        low, high, open_ = coil(j, Condition.LOW), coil(j, Condition.HIGH), coil(j, Condition.BREAK)
        shift = coil(j, Condition.SHIFT)  # R_j the resistance that moved most: a coil j fault moves it too
        # the coil fit (parity node): coil j's current against the others', slope R_others / R_j
        fit_high, fit_low, fit_offset = (coil_fit(j, c) for c in COIL_FIT_CONDITIONS)
        # a faulty spool sensor j leaves the lane-j set-of-models residual (which does not use
        # yS_j) quiet: an EKF sensor symptom with that residual alarming is the EKF being pulled
        # by another lane's fault, not this sensor
        rows += [
            Row(f"spool_sensor{j}", "sensor_hard", frozenset({hard}), own, supporting=sensor,
                magnitude_from=(hard, SpoolOffset(j)), priority=1),
            # once the sensor is gated out of the EKF its bias estimate freezes: the size comes
            # from the lane's offset against the median of the other lanes (parity node). That
            # offset is required: a bias beyond the EKF's band (50 mV) is five times the offset
            # band (10 mV, 20 sd of the filtered offset) in the direct comparison with the three
            # other LVDTs, so an EKF bias that comparison does not see is the filter pulled by
            # another fault (full suite, 2026-12-23: a ramped current-sensor fault made the DDV
            # filter decide LVDTs 1, 3 and 4 biased, with offsets of 0.2-0.7 mV)
            Row(f"spool_sensor{j}", "sensor_bias", frozenset({bias}) | offset, own | {hard},
                supporting=sensor - offset, magnitude_from=(SpoolOffset(j), bias), parity_confirms=offset),
            Row(f"spool_sensor{j}", "sensor_scale", frozenset({scale}), own | {bias},
                supporting=others | offset, magnitude_from=(scale,)),
            # once located, the kind of an LVDT fault from the lane's line fit against the others
            # (parity node): slope near 0 is a stuck sensor, a slope off 1 a scale fault
            Row(f"spool_sensor{j}", "sensor_hard", others | {stuck}, own,
                supporting=frozenset({U_INDEPENDENT, YI_INDEPENDENT}) | offset, magnitude_from=(stuck,), priority=1),
            Row(f"spool_sensor{j}", "sensor_scale", others | {fit_scale}, own | {stuck},
                supporting=frozenset({U_INDEPENDENT, YI_INDEPENDENT}) | offset, magnitude_from=(fit_scale,)),
            # the hardware redundancy alone locates it: lane j off the median of the other three
            # LVDTs, which read the same spool (no other component's fault moves that
            # comparison). The class needs more: an offset is what a bias, an f_yx, a stuck
            # sensor and a scale fault with the spool away from null all show. A provisional
            # decision (priority -1: every other row of the sensor resolves it), which gates
            # nothing (full suite, 2026-12-25: a stuck LVDT 4 at 0 V, seed 3, named 19 ms after its
            # onset, the lanes' pattern had taken 0.33 s; a 10 % scale on LVDT 2, seed 1, 67 ms
            # against 2.08 s; no class or false decision changed in any suite, and one scale
            # fault no decision had named was located, its class left unresolved)
            Row(f"spool_sensor{j}", "spool_sensor_unresolved", offset, own,
                magnitude_from=(SpoolOffset(j),), priority=-1),
            # the lane pattern locates it; the lane's offset against the other LVDTs confirms it
            Row(f"spool_sensor{j}", "spool_sensor_fault", others | offset, own | {bias, scale},
                supporting=frozenset({U_INDEPENDENT, YI_INDEPENDENT}),
                magnitude_from=(SpoolOffset(j), SecondaryLevel("f_yx"))),
            Row(f"coil{j}", "coil_break", frozenset({open_}), supporting=own, magnitude_from=(open_,), priority=1),
            # the coil current shares (parity node): coil j carries no current while the others,
            # at the same voltage, do. Seen 7-9 samples after the break, 0.3-0.5 s before the
            # EKF's R_j. A current-sensor offset reads a share near 0 only while it cancels the
            # current; the U-independent residual its wrong current raises forbids the row
            Row(f"coil{j}", "coil_break", frozenset({coil_open(j)}), frozenset({U_INDEPENDENT}),
                supporting=own | {F_R, YX_INDEPENDENT, YI_INDEPENDENT}, magnitude_from=(open_,), priority=1),
            # a low R estimate counts while the DDV filter explains the data (NIS healthy): with an
            # additive voltage fault f_u the estimate first drops, then wanders, its innovations
            # stay large (a rising R is not held back: an open coil's estimate climbs with large
            # innovations too)
            Row(f"coil{j}", "coil_short", frozenset({low}), frozenset({U_INDEPENDENT, DDV_NIS_FAST, fit_offset}),
                supporting=own | {YX_INDEPENDENT, F_R, shift}, magnitude_from=(low,)),
            Row(f"coil{j}", "coil_resistance", frozenset({high}), frozenset({open_, fit_offset}),
                supporting=own | {YX_INDEPENDENT, F_R, shift}, magnitude_from=(high,)),
            Row(f"coil{j}", "coil_resistance", own | {F_R}, others | {low, high, U_INDEPENDENT, fit_offset},
                supporting=frozenset({YX_INDEPENDENT, YI_INDEPENDENT}), magnitude_from=(SecondaryLevel("f_R"),)),
            # the coil fit's slope names the resistance change itself, whatever the f_R residual
            # (quiet while the currents stay near null) and before the EKF's R_j: R_j below the
            # others' is a short, above them a resistance increase; the size from the slope
            # until the EKF's estimate confirms
            Row(f"coil{j}", "coil_short", frozenset({fit_high}), frozenset({U_INDEPENDENT, fit_offset}),
                supporting=own | {F_R, shift, low}, magnitude_from=(low, CoilSlope(j))),
            Row(f"coil{j}", "coil_resistance", frozenset({fit_low}), frozenset({U_INDEPENDENT, fit_offset, open_}),
                supporting=own | {F_R, shift, high}, magnitude_from=(high, CoilSlope(j))),
            # slope and intercept both off: a resistance change whose transient the fit's memory
            # still holds (a short's current settles with the coil's new time constant), or a
            # ramped additive fault that biases the slope; the secondary f_R residual, which
            # reacts to a resistance change and not to an additive voltage, tells them apart
            Row(f"coil{j}", "coil_short", frozenset({fit_high, fit_offset, F_R}), frozenset({U_INDEPENDENT}),
                supporting=own | {shift, low}, magnitude_from=(low, CoilSlope(j))),
            Row(f"coil{j}", "coil_resistance", frozenset({fit_low, fit_offset, F_R}), frozenset({U_INDEPENDENT, open_}),
                supporting=own | {shift, high}, magnitude_from=(high, CoilSlope(j))),
            # f_u and f_R share their structured column (Table 1); the secondary f_R residual
            # reacts to f_R and not to f_u (Table 2, measured), which separates them; so does the
            # coil fit: an additive voltage leaves the slope of the coil's current at 1
            Row(f"coil{j}", "coil_voltage", frozenset({YX_INDEPENDENT, YI_INDEPENDENT, F_U}) | own,
                frozenset({U_INDEPENDENT, F_R, coil(j, Condition.CONSISTENT), fit_high, fit_low}) | others,
                supporting=frozenset({fit_offset}), magnitude_from=(SecondaryLevel("f_u"),)),
            Row(f"coil{j}", "coil_voltage", frozenset({fit_offset, YI_INDEPENDENT}) | own,
                frozenset({U_INDEPENDENT, fit_high, fit_low}) | others,
                supporting=frozenset({F_U, YX_INDEPENDENT, F_R}), magnitude_from=(SecondaryLevel("f_u"),)),
            # lane j's set-of-models residual sees its current sensor within ms (it uses i_j): the
            # lane the EKF's resistances name must be the lane the parity space sees (2026-12-20:
            # without it a small fault's shift named another lane first, and a restarted filter's
            # transient named a third after the right one). And the coil fit's intercept of lane
            # j, which an offset on i_j always moves (36-56 ms after the onset, before the
            # U-independent residual): on a steps profile a current sensor 3 fault made lanes 1,
            # 2 and 4 alarm at the next demand jump, the EKF's R shift then moved from lane 3 to
            # another, and a second current sensor (or two) was decided 0.2 s after the right
            # one, with no intercept on its lane (general.yaml, 5 of 5 seeds, 2026-12-24)
            Row(f"current_sensor{j}", "current_sensor_fault",
                frozenset({U_INDEPENDENT, YX_INDEPENDENT, shift, fit_offset}) | own, frozenset({YI_INDEPENDENT}),
                supporting=frozenset({F_YI}), magnitude_from=(SecondaryLevel("f_yi"),)),
        ]
    # every parity symptom that names a lane (set-of-models residuals, LVDT offsets and line fits,
    # coil fits and current shares) and the structured residuals of the coil and sensor faults
    lane_named = _lanes(0) | {YX_INDEPENDENT, F_R} | frozenset(
        s for j in range(1, COILS + 1)
        for s in (lane_offset(j), lane_fit(j, Condition.STUCK), lane_fit(j, Condition.FIT_SCALE), coil_open(j),
                  *(coil_fit(j, c) for c in COIL_FIT_CONDITIONS)))
    spool_force = frozenset({U_INDEPENDENT, YI_INDEPENDENT})
    rows += [
        # a force on the spool (more friction, more damping) raises the U- and y_i-independent
        # residuals and no lane's symptom: the parity model's mechanics (docs/parity.md) see it,
        # its lane residuals are robust to it by design. An LVDT fault raises the same two
        # (f_yx's column) with its lane's offset against the other three, a coil or current
        # sensor fault the y_x-independent residual and its lane's: each of those forbids the
        # row. Which force (F_C or D_vis) the parity space does not say: a provisional class,
        # resolved by the EKF's estimate (priority -1, as the LVDT's). Full suite, 2026-12-25: a
        # x4 damping on the pilot (seed 1) raised both residuals 2.07 s after its onset and the
        # EKF's D_vis never confirmed, so no decision named it in 14 s. And not while the EKF,
        # whose model has the friction nonlinearity the parity space's linear one lacks,
        # identifies both inside their healthy bands: the two residuals also rise at the top of a
        # healthy 10 Hz sweep, with D_vis at 20.3 +- 1.2 N*s/m (support 0.98) and F_C at 5.0 N
        # (healthy_2h.yaml, every mixed run: one false valve decision each without this)
        Row("valve", "valve_unresolved", spool_force, lane_named | {VALVE_IDENTIFIED}, priority=-1),
        # friction and damping are what the set-of-models residuals are robust to: with one of
        # them alarming, an EKF friction symptom is the EKF pulled by a coil or sensor fault. And
        # the DDV filter must explain the data (its fast NIS test quiet), as for the coil short
        # below: the estimates of a filter whose innovations are far out are no evidence (an
        # ekf_node restarted under load, fed a thinned stream, came out of it diverged, NIS 13-1000
        # per update, its friction estimate 16-25 N with an sd of 0.1: a false valve friction
        # 1.2 s later, before ekf_node restarted the filter on its 500-update NIS; 2026-12-24)
        Row("valve", "valve_friction", frozenset({friction := valve("coulomb_friction")}), _lanes(0) | {DDV_NIS_FAST},
            magnitude_from=(friction,)),
        Row("valve", "damping", frozenset({damping := valve("viscous_damping")}), _lanes(0) | {DDV_NIS_FAST},
            magnitude_from=(damping,)),
    ]
    for j in range(1, HYDRAULIC_SYSTEMS + 1):
        leak, wear = cylinder(j, "inner_leakage", Condition.HIGH), cylinder(j, OVERLAP_MEAN, Condition.LOW)
        rows += [
            # worn edges leak near null too: the K_Li estimate jumps while the overlap estimates
            # are still unsure; once they confirm, the leak is the wear
            Row(f"cylinder{j}", "inner_leakage", frozenset({leak}), frozenset({wear}), magnitude_from=(leak,)),
            Row(f"cylinder{j}", "edge_wear", frozenset({wear}), magnitude_from=(wear,)),
        ]
    for r in rows:
        assert r.component in COMPONENTS and r.fault_class in FAULT_CLASSES, r
    return tuple(rows)


def without_parity(rows: tuple[Row, ...]) -> tuple[Row, ...]:
    """The table while the parity space is out (parity_node stale: the fusion core then drops
    every parity symptom): the rows that require a parity symptom only to confirm an EKF test
    (``parity_confirms``: the LVDT bias's lane offset) without it, and sized by the EKF alone (the
    parity levels keep the last frame's values); every other row the same object. The EKF alone
    then names what it names alone in the paper, with no parity check."""
    return tuple(replace(r, required=r.required - r.parity_confirms, parity_confirms=frozenset(),
                         magnitude_from=tuple(m for m in r.magnitude_from
                                              if isinstance(m, Symptom) and m.method is Method.EKF))
                 if r.parity_confirms else r for r in rows)


def component_symptoms(rows: tuple[Row, ...]) -> dict[str, frozenset[Symptom]]:
    """Per component, every symptom one of its resolved rows requires or is supported by: what a
    fault of it can cause (:func:`fdi_fusion.rules.explained`). A provisional row's pattern is
    left out: the valve's (the U- and y_i-independent residuals) would make a valve decision
    explain the very residuals that tell a current-sensor offset from a coil fault on any lane,
    so that a coil row could follow a current-sensor fault (review, 2026-12-25)."""
    out: dict[str, frozenset[Symptom]] = {}
    for r in rows:
        if not r.provisional:
            out[r.component] = out.get(r.component, frozenset()) | r.required | r.supporting
    return out


def isolate(rows: tuple[Row, ...], active: AbstractSet[Symptom],
            explained: AbstractSet[Symptom] = frozenset()) -> dict[str, tuple[Row, float]]:
    """Per component the best matching row and its confidence (0.5..1: the share of supporting
    symptoms present, plus agreement of the two methods). ``explained``: :meth:`Row.matches`."""
    best: dict[str, tuple[Row, tuple[bool, int, float]]] = {}
    for r in rows:
        if not r.matches(active, explained):
            continue
        s = (not r.provisional, *r.score(active))  # a provisional row only where no resolved one matches
        if r.component not in best or s > best[r.component][1]:
            best[r.component] = (r, s)
    out = {}
    for comp, (r, (_, _, frac)) in best.items():
        methods = {s.method for s in (r.required | (r.supporting & active))}
        both = len(methods) == 2
        out[comp] = (r, min(1.0, 0.5 + 0.3 * frac + (0.2 if both else 0.0)))
    return out


def check_table(rows: tuple[Row, ...]) -> list[str]:
    """Problems of the table: rows whose required symptoms alone do not isolate them."""
    problems = []
    for r in rows:
        got = isolate(rows, set(r.required)).get(r.component)
        if got is None or got[0] is not r:
            problems.append(f"{r.component}/{r.fault_class} (requires {sorted(map(str, r.required))}) resolves to "
                            f"{got[0].fault_class if got else 'nothing'}")
    return problems
