"""The decision rules of the fusion core (:class:`fdi_fusion.fusion.FusionCore`), as pure
functions of a row, the active symptoms and what is decided, each testable on its own
(tests/fdi_fusion/test_rules.py):

- :func:`refines`: when a matching row changes a latched decision (its class, its magnitude's
  source): better support, an escalation, an EKF estimate, or new evidence for a persisting fault;
- :func:`isolation_delay`: how long a candidate must stay the best match before it is decided,
  and the single-fault rule that holds an EKF-only candidate back while another DDV fault is
  decided;
- :func:`fault_class`: the class a row names, given its magnitude (a parity-only resistance
  fault with a negative level is a short).
"""

from __future__ import annotations

from collections.abc import Set as AbstractSet
from typing import TYPE_CHECKING

from actuator_sim.parameters import COILS, DDV

from .catalog import component_family, lane_of
from .signatures import Row, isolate
from .symptoms import CYLINDER_FILTERS, DDV_NIS_FAST, Method, SecondaryLevel, Symptom, nis

if TYPE_CHECKING:  # (fusion imports this module)
    from .fusion import Decision, FusionOptions

DDV_FAMILIES = frozenset({"coil", "spool_sensor", "current_sensor", "valve"})  # what the DDV filter estimates
F_R_LEVEL = SecondaryLevel("f_R")
R0 = DDV.default()[:COILS].copy()  # the nominal coil resistances (ohm)


def filter_nis(component: str) -> Symptom:
    """The fast NIS test of the filter that estimates the component's parameters."""
    if component_family(component) in DDV_FAMILIES:
        return DDV_NIS_FAST
    return nis(CYLINDER_FILTERS[lane_of(component) - 1], fast=True)


def refines(old: Decision, row: Row, score: int, active: AbstractSet[Symptom]) -> bool:
    """Whether ``row`` (matching ``active`` with ``score`` symptoms) replaces the latched
    decision ``old`` of its component. Never the row that made it, nor a decision without one."""
    if old.row is None or row is old.row:
        return False
    # an EKF estimate changes a decided class only while that filter explains the data (NIS
    # healthy; an escalation excepted): under an additive voltage fault the R estimate wanders
    # between short and open
    if row.ekf_backed and filter_nis(old.component) in active and row.priority <= old.row.priority:
        return False
    if old.row.ekf_backed and not row.ekf_backed:
        return False  # a downgrade: an EKF estimate is not replaced by a parity level
    quantified = row.ekf_backed and not old.row.ekf_backed
    # the symptoms that named the class are gone while the component's fault persists under
    # another pattern (f_u first excites the f_R residual, which then falls quiet)
    revised = not old.row.matches(active)
    if revised and row.fault_class == "coil_voltage" and DDV_NIS_FAST not in active:
        # the EKF (which has no voltage-offset state) explains the data with a changed R: a
        # resistance fault whose f_R residual fell quiet, not an f_u
        revised = False
    return score > old.score or row.priority > old.row.priority or quantified or revised


def isolation_delay(options: FusionOptions, rows: tuple[Row, ...], component: str, row: Row, first: bool,
                    ddv_decided: bool, active: AbstractSet[Symptom]) -> float | None:
    """Seconds the candidate ``row`` of ``component`` must stay the best match before it is
    decided; None: not now (the single-fault rule). ``first``: the component has no decision
    yet; ``ddv_decided``: some component of the DDV has one."""
    family = component_family(component)
    if row.ekf_only and family in DDV_FAMILIES:
        # single fault: the EKF is pulled by the fault already decided, not a second one, unless
        # the parity space alone isolates this component too (two methods agree: the demo's coil
        # 2 short after the LVDT 1 bias, whose R_2 estimate now comes before the parity-named
        # coil_resistance it used to refine)
        if ddv_decided and first and component not in isolate(rows, {s for s in active if s.method is Method.PARITY}):
            return None
        return options.ekf_isolation_delay
    if family == "coil" and not row.ekf_backed:
        return options.coil_isolation_delay
    return options.isolation_delay


def fault_class(row: Row, magnitude: float) -> str:
    """The class ``row`` names at ``magnitude``: a parity-only coil resistance decision with a
    negative level (a resistance below R0) is a short."""
    r0 = R0[max(lane_of(row.component), 1) - 1]
    if row.fault_class == "coil_resistance" and row.magnitude_from == (F_R_LEVEL,) and magnitude < r0:
        return "coil_short"
    return row.fault_class
