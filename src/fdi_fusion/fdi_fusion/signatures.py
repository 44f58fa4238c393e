"""The fault signature matrix: which symptoms make which (component, fault class), and isolation.

A row names a component and a fault class, the symptoms it *requires* (all present), those it
*forbids* (none present) and those that *support* it (raise its confidence). The structure
follows what is measured (docs/parity.md, docs/ekf.md):

- spool sensor j: the EKF's S_b_j / Skf_j tests; in the parity space the set-of-models
  residuals of every lane but j, and the U- and y_i-independent structured residuals;
- coil j: the EKF's R_j tests (short, break, increase); the set-of-models residual of lane j
  alone, the y_x-independent structured residual;
- current sensor: the U- and y_x-independent structured residuals without the y_i-independent
  one; the lane from the EKF's R_j that moves most (a current offset biases R_j = U/i);
- coil voltage f_u: the y_x- and y_i-independent residuals without the U-independent one;
- valve: friction and damping from the EKF; cylinder j: leakage and edge wear from the EKF.

:func:`isolate` evaluates every row; per component the matching row with the most matched
symptoms wins. :func:`check_table` proves the table unambiguous: for every row, its required
symptoms alone select exactly that row for its component.
"""

from __future__ import annotations

from dataclasses import dataclass

from actuator_sim.parameters import COILS, HYDRAULIC_SYSTEMS

from .catalog import COMPONENTS, FAULT_CLASSES


@dataclass(frozen=True)
class Row:
    component: str
    fault_class: str
    required: frozenset[str]
    forbidden: frozenset[str] = frozenset()
    supporting: frozenset[str] = frozenset()
    magnitude_from: tuple[str, ...] = ()  # symptoms or parity levels giving the magnitude, first finite wins
    priority: int = 0  # a matching row of higher priority (an escalation: break, hard fault) refines a decision

    def matches(self, active: set[str]) -> bool:
        return self.required <= active and not (self.forbidden & active)

    def score(self, active: set[str]) -> tuple[int, float]:
        sup = len(self.supporting & active)
        return len(self.required) + sup, (sup / len(self.supporting)) if self.supporting else 1.0


def _lanes(j: int) -> frozenset[str]:
    return frozenset(f"P.lane{m}" for m in range(1, COILS + 1) if m != j)


def signature_table() -> tuple[Row, ...]:
    rows: list[Row] = []
    for j in range(1, COILS + 1):
        others, own = _lanes(j), frozenset({f"P.lane{j}"})
        offset = frozenset({f"P.offset{j}"})  # lane j off the other LVDTs: supports every sensor-j row
        sensor = frozenset({"P.u", "P.yi"}) | others | offset
        # a faulty spool sensor j leaves the lane-j set-of-models residual (which does not use
        # yS_j) quiet: an EKF sensor symptom with that residual alarming is the EKF being pulled
        # by another lane's fault, not this sensor
        rows += [
            Row(f"spool_sensor{j}", "sensor_hard", frozenset({f"E.Sb{j}.hard"}), own, supporting=sensor,
                magnitude_from=(f"E.Sb{j}.hard", f"offset:{j}"), priority=1),
            # once the sensor is gated out of the EKF its bias estimate freezes: the size comes
            # from the lane's offset against the median of the other lanes (parity node)
            Row(f"spool_sensor{j}", "sensor_bias", frozenset({f"E.Sb{j}"}), own | {f"E.Sb{j}.hard"},
                supporting=sensor, magnitude_from=(f"offset:{j}", f"E.Sb{j}")),
            Row(f"spool_sensor{j}", "sensor_scale", frozenset({f"E.Skf{j}"}), own | {f"E.Sb{j}"},
                supporting=others | offset, magnitude_from=(f"E.Skf{j}",)),
            # once located, the kind of an LVDT fault from the lane's line fit against the others
            # (parity node): slope near 0 is a stuck sensor, a slope off 1 a scale fault
            Row(f"spool_sensor{j}", "sensor_hard", others | {f"P.stuck{j}"}, own,
                supporting=frozenset({"P.u", "P.yi"}) | offset, magnitude_from=(f"P.stuck{j}",), priority=1),
            Row(f"spool_sensor{j}", "sensor_scale", others | {f"P.Skf{j}"}, own | {f"P.stuck{j}"},
                supporting=frozenset({"P.u", "P.yi"}) | offset, magnitude_from=(f"P.Skf{j}",)),
            # the lane pattern locates it; the lane's offset against the other LVDTs confirms it
            Row(f"spool_sensor{j}", "spool_sensor_fault", others | {f"P.offset{j}"}, own | {f"E.Sb{j}", f"E.Skf{j}"},
                supporting=frozenset({"P.u", "P.yi"}), magnitude_from=(f"offset:{j}", "level:f_yx")),
            Row(f"coil{j}", "coil_break", frozenset({f"E.R{j}.break"}), supporting=own,
                magnitude_from=(f"E.R{j}.break",), priority=1),
            # a low R estimate counts while the DDV filter explains the data (NIS healthy): with an
            # additive voltage fault f_u the estimate first drops, then wanders, its innovations
            # stay large (a rising R is not held back: an open coil's estimate climbs with large
            # innovations too)
            Row(f"coil{j}", "coil_short", frozenset({f"E.R{j}.low"}), frozenset({"P.u", "E.ddv.nis_fast"}),
                supporting=own | {"P.yx", "P.f_R"},
                magnitude_from=(f"E.R{j}.low",)),
            Row(f"coil{j}", "coil_resistance", frozenset({f"E.R{j}.high"}), frozenset({f"E.R{j}.break"}),
                supporting=own | {"P.yx", "P.f_R"}, magnitude_from=(f"E.R{j}.high",)),
            Row(f"coil{j}", "coil_resistance", own | {"P.f_R"}, others | {f"E.R{j}.low", f"E.R{j}.high", "P.u"},
                supporting=frozenset({"P.yx", "P.yi"}), magnitude_from=("level:f_R",)),
            # f_u and f_R share their structured column (Table 1); the secondary f_R residual
            # reacts to f_R and not to f_u (Table 2, measured), which separates them
            Row(f"coil{j}", "coil_voltage", frozenset({"P.yx", "P.yi", "P.f_u"}) | own,
                frozenset({"P.u", "P.f_R", f"E.R{j}.consistent"}) | others, magnitude_from=("level:f_u",)),
            Row(f"current_sensor{j}", "current_sensor_fault", frozenset({"P.u", "P.yx", f"E.R{j}.shift"}),
                frozenset({"P.yi"}), supporting=frozenset({"P.f_yi"}), magnitude_from=("level:f_yi",)),
        ]
    rows += [
        # friction and damping are what the set-of-models residuals are robust to: with one of
        # them alarming, an EKF friction symptom is the EKF pulled by a coil or sensor fault
        Row("valve", "valve_friction", frozenset({"E.F_C.high"}), _lanes(0), magnitude_from=("E.F_C.high",)),
        Row("valve", "damping", frozenset({"E.D_vis.high"}), _lanes(0), magnitude_from=("E.D_vis.high",)),
    ]
    for j in range(1, HYDRAULIC_SYSTEMS + 1):
        rows += [
            # worn edges leak near null too: the K_Li estimate jumps while the overlap estimates
            # are still unsure; once they confirm, the leak is the wear
            Row(f"cylinder{j}", "inner_leakage", frozenset({f"E.cyl{j}.K_Li.high"}),
                frozenset({f"E.cyl{j}.overlap.low"}),
                magnitude_from=(f"E.cyl{j}.K_Li.high",)),
            Row(f"cylinder{j}", "edge_wear", frozenset({f"E.cyl{j}.overlap.low"}),
                magnitude_from=(f"E.cyl{j}.overlap.low",)),
        ]
    for r in rows:
        assert r.component in COMPONENTS and r.fault_class in FAULT_CLASSES, r
    return tuple(rows)


def isolate(rows: tuple[Row, ...], active: set[str]) -> dict[str, tuple[Row, float]]:
    """Per component the best matching row and its confidence (0.5..1: the share of supporting
    symptoms present, plus agreement of the two methods)."""
    best: dict[str, tuple[Row, tuple[int, float]]] = {}
    for r in rows:
        if not r.matches(active):
            continue
        s = r.score(active)
        if r.component not in best or s > best[r.component][1]:
            best[r.component] = (r, s)
    out = {}
    for comp, (r, (_, frac)) in best.items():
        methods = {sym[0] for sym in (r.required | (r.supporting & active))}
        both = "E" in methods and "P" in methods
        out[comp] = (r, min(1.0, 0.5 + 0.3 * frac + (0.2 if both else 0.0)))
    return out


def check_table(rows: tuple[Row, ...]) -> list[str]:
    """Problems of the table: rows whose required symptoms alone do not isolate them."""
    problems = []
    for r in rows:
        got = isolate(rows, set(r.required)).get(r.component)
        if got is None or got[0] is not r:
            problems.append(f"{r.component}/{r.fault_class} (requires {sorted(r.required)}) resolves to "
                            f"{got[0].fault_class if got else 'nothing'}")
    return problems
