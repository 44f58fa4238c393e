"""The decision rules of the fusion core (:class:`fdi_fusion.fusion.FusionCore`), as pure
functions of a row, the active symptoms and what is decided, each testable on its own
(tests/fdi_fusion/test_rules.py):

- :func:`refines`: when a matching row changes a latched decision (its class, its magnitude's
  source): better support, an escalation (never taken back), an EKF estimate, or new evidence
  for a persisting fault;
- :func:`isolation_delay`: how long a candidate must stay the best match before it is decided,
  and the single-fault rule that holds an EKF-only candidate back while a decided DDV fault
  still pulls the DDV filter (:func:`pulls_ddv_filter`);
- :func:`explained`: the symptoms a latched decision explains, which do not forbid another
  component's row resting on fresh evidence (the residue of a first fault does not block the
  next one);
- :func:`fault_class`: the class a row names, given its magnitude (a parity-only resistance
  fault with a negative level is a short).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from collections.abc import Set as AbstractSet
from typing import TYPE_CHECKING

from actuator_sim.parameters import COILS, DDV

from .catalog import component_family, lane_of
from .signatures import Row, isolate
from .symptoms import (
    COIL_FIT,
    COIL_LANE_SOURCES,
    CYLINDER_FILTERS,
    DDV_NIS,
    DDV_NIS_FAST,
    F_R,
    F_YI,
    Condition,
    Method,
    SecondaryLevel,
    Symptom,
    lane_fit,
    lane_offset,
    lane_residual,
    nis,
)

if TYPE_CHECKING:  # (fusion imports this module)
    from .fusion import Decision, FusionOptions

DDV_FAMILIES = frozenset({"coil", "spool_sensor", "current_sensor", "valve"})  # what the DDV filter estimates
F_R_LEVEL = SecondaryLevel("f_R")
R0 = DDV.default()[:COILS].copy()  # the nominal coil resistances (ohm)


_R_KEYS = tuple(f"coil_resistance_{j}" for j in range(1, COILS + 1))


def resistance_shift(estimates: Mapping[str, float], j: int) -> float:
    """|R_j / R0_j - 1| of the DDV filter's coil j estimate (NaN without one): what the lane shift
    ``E.R<j>.shift`` is derived from (a current offset biases R_j = U / i_j)."""
    return abs(estimates.get(_R_KEYS[j - 1], math.nan) / R0[j - 1] - 1.0)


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
    if row.priority < old.row.priority:
        # an escalation is not taken back: an open coil named from its current share (0 A while
        # the others carry the load) was refined into coil_resistance by the EKF's R_j on its way
        # up to the break band, and then held there (full suite, 2026-12-24, seed 1)
        return False
    # an EKF estimate changes a decided class only while that filter explains the data (NIS
    # healthy; an escalation excepted): under an additive voltage fault the R estimate wanders
    # between short and open
    if row.ekf_backed and filter_nis(old.component) in active and row.priority == old.row.priority:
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


# sensor faults the DDV filter stops seeing once their sensor is gated and the filter restarted
_REMOVED_BY_GATING = frozenset({"spool_sensor", "current_sensor"})


def single_fault_context(decided: Iterable[str], component: str, sensor_removed: Callable[[str], bool],
                         filter_explains: bool) -> tuple[bool, bool]:
    """``(ddv_decided, ddv_pulled)`` of :func:`isolation_delay` for a candidate of ``component``:
    another DDV component is decided, and one of those decisions still pulls the DDV filter
    (:func:`pulls_ddv_filter`; ``sensor_removed(c)``: c's sensor gated out and the filter settled
    without it). The component's own decision does not count: a provisional LVDT decision, never
    gated, had held back its own EKF rows (the scale's S_kf, the bias's S_b while the parity space
    is out) as a second fault pulled by the first (review of e3a816a, 2026-12-25)."""
    others = [c for c in decided if c != component]
    return (any(component_family(c) in DDV_FAMILIES for c in others),
            any(pulls_ddv_filter(c, sensor_removed(c), filter_explains) for c in others))


def pulls_ddv_filter(component: str, sensor_removed: bool, filter_explains: bool) -> bool:
    """Whether a decided fault of ``component`` may still pull the DDV filter's estimates, so that
    an EKF-only candidate of another DDV component is taken as the filter pulled, not as a second
    fault. ``filter_explains``: the filter's fast NIS test is healthy (not its 500-update window:
    a second fault's own onset keeps the window mean high for a second or more, and requiring it
    delayed second coil shorts by 1.3-2.2 s in the multi suite).

    - a spool or current sensor fault does until ``sensor_removed`` (its sensor gated and the
      filter restarted and settled without it: the coupling's gating, ``ekf_settle``) and the
      filter explains the data: a clean restart without the faulty sensor;
    - every other DDV fault does. Tried and measured (2026-12-20, ad hoc, on reverted code):
      taking a decided coil short or resistance as followed by the filter once its NIS was
      healthy let a wrong first decision cascade. A 0.1 A current-sensor fault first decided as
      `coil2 coil_resistance` (the known coil-first gap) was followed by four LVDT biases and a
      friction from the pulled filter (full suite: 8 -> 30 wrong-component decisions).

    Not a DDV component: never."""
    family = component_family(component)
    if family not in DDV_FAMILIES:
        return False
    if family in _REMOVED_BY_GATING:
        return not (sensor_removed and filter_explains)
    return True


def explained(decision: Decision, caused: Mapping[str, frozenset[Symptom]],
              active: AbstractSet[Symptom]) -> frozenset[Symptom]:
    """The active symptoms the latched ``decision`` explains: those any row of its component
    requires or is supported by (``caused``: :func:`fdi_fusion.signatures.component_symptoms`;
    whatever the class: an open coil first decided as a resistance fault causes the f_R residual
    its break row does not name). They do not forbid another
    component's row whose required symptoms are all fresh (none explained,
    :meth:`fdi_fusion.signatures.Row.matches`): a first fault's residue (the U-independent
    residual of an LVDT bias) does not hold back a second fault's row (the coil short it forbids,
    required: the EKF's low R_2). Measured on the full and multi suites (2026-12-20, ad hoc, on
    the reverted code: no command reproduces these), the wider versions tried:

    - explained symptoms left out of the other rows altogether (required too): a current-sensor
      fault first decided as its lane's coil (the coil-first gap) lost its own row, whose lane
      residual and shift the coil's decision explains (current sensor 100 -> 50 %);
    - explained symptoms forbidding nothing for any row: the lanes of a stuck LVDT 4, masked,
      made coils 1-3's parity rows (12 wrong-component decisions);
    - only the symptoms of the decision's own row: an open coil 3's f_R residual then made a
      parity-only coil 2 resistance row after an LVDT 2 bias (4 wrong-component decisions)."""
    if decision.row is None:
        return frozenset()
    return frozenset(caused.get(decision.component, frozenset()) & active)


def _specific(component: str) -> frozenset[Symptom]:
    """The parity symptoms that name ``component`` itself, not a structured pattern many faults
    share: a spool sensor's lane offset and line fits (the hardware redundancy of the four
    LVDTs), a coil's own lane residual and f_R, a current sensor's own lane residual and f_yi."""
    family, j = component_family(component), lane_of(component)
    if family == "spool_sensor":
        return frozenset({lane_offset(j), lane_fit(j, Condition.STUCK), lane_fit(j, Condition.FIT_SCALE)})
    if family == "coil":
        return frozenset({lane_residual(j), F_R})
    if family == "current_sensor":
        return frozenset({lane_residual(j), F_YI})
    return frozenset()


def isolation_delay(options: FusionOptions, rows: tuple[Row, ...], component: str, row: Row, first: bool,
                    ddv_decided: bool, active: AbstractSet[Symptom], others_explain: AbstractSet[Symptom] = frozenset(),
                    ddv_pulled: bool | None = None) -> float | None:
    """Seconds the candidate ``row`` of ``component`` must stay the best match before it is
    decided; None: not now (the single-fault rule). ``first``: the component has no decision
    yet; ``ddv_decided``: a DDV component has one; ``ddv_pulled``: such a decision still pulls
    the DDV filter (:func:`pulls_ddv_filter`; default: ``ddv_decided``); ``others_explain``: the
    active symptoms other decisions explain (:func:`explained`)."""
    family = component_family(component)
    if row.ekf_only and family in DDV_FAMILIES and _electrical_pending(component, active, others_explain):
        return None
    if row.ekf_only and family in DDV_FAMILIES:
        # single fault: the EKF is pulled by the fault already decided, not a second one, unless
        # the parity space alone isolates this component too (two methods agree: the demo's coil
        # 2 short after the LVDT 1 bias, whose R_2 estimate now comes before the parity-named
        # coil_resistance it used to refine)
        parity = {s for s in active if s.method is Method.PARITY}
        alone = isolate(rows, parity, others_explain & parity).get(component)
        # a provisional row does not count: the valve's spool-force pattern locates no fault
        # against a pulled filter (review, 2026-12-25: a friction estimate of a filter pulled by a
        # decided coil fault would pass with the U- and y_i-independent residuals up)
        if ddv_decided and first and (alone is None or alone[0].provisional):
            if ddv_pulled is None or ddv_pulled:
                return None
            # the decided fault no longer pulls the filter (its sensor gated, the filter restarted
            # without it): the EKF names a second fault that a parity symptom of the component
            # itself, not explained by the first, confirms. Without this check (multi suite,
            # 2026-12-20, ad hoc) an undecided coil voltage offset, which the restarted filter
            # explains with LVDT biases, was decided as two LVDT faults after a current-sensor
            # fault. The valve has no such symptom (the parity space is robust to friction and
            # damping by design): it needs the filter's 500-update NIS healthy too, not only the
            # fast one (an undecided current-sensor fault made the restarted filter decide
            # friction and damping)
            specific = _specific(component)
            if specific and not (specific & (frozenset(active) - others_explain)):
                return None
            if not specific and DDV_NIS in active:
                return None
        return options.ekf_isolation_delay
    if family == "spool_sensor" and first and row.required & _specific(component):
        # the hardware redundancy of the four LVDTs locates it: lane j off the median of the other
        # three, or its line fit against them. Every LVDT reads the same spool, so no other
        # component's fault moves that comparison, and there is no pattern of several
        # components' residuals to let settle: the component is named once the row's symptoms are
        # confirmed, as an open coil's share is. With isolation_delay (0.05 s) a stuck LVDT was
        # named 56 ms after its onset (general suite, median), the comparison confirmed after
        # 6-10 ms. A refinement of the class still waits: locating the sensor says nothing of how
        # long a class's evidence must hold (a stuck sensor is an escalation, never taken back)
        return 0.0
    if family == "coil" and any(s.condition is Condition.OPEN for s in row.required):
        # an open coil's current share is one test of one lane, confirmed on its own: no pattern
        # of several residuals to settle, and no current-sensor fault to wait for (an offset
        # does not hold a lane's share at 0 while the current moves)
        return 0.0
    if family == "coil" and any(s.source == COIL_FIT for s in row.required):
        # the coil fit's slope is a resistance change of that coil (an additive fault leaves the
        # slope at 1): no current-sensor fault to wait for
        return options.isolation_delay
    if family == "coil" and not row.ekf_backed:
        return options.coil_isolation_delay
    return options.isolation_delay


def _electrical_pending(component: str, active: AbstractSet[Symptom], others_explain: AbstractSet[Symptom]) -> bool:
    """A coil lane's current misbehaves (a coil fit or share symptom that no decision explains)
    in a lane other than ``component``'s own coil or current sensor: an electrical fault not yet
    decided, which pulls the DDV filter. Its EKF-only candidates of other components then wait
    (full suite, 2026-12-24: an undecided 2 V coil 1 voltage offset, its class held back until the
    y_i-independent residual confirmed, made the DDV filter decide LVDT 4 scaled 0.9 s after the
    onset)."""
    own = lane_of(component) if component_family(component) in ("coil", "current_sensor") else None
    return any(s.source in COIL_LANE_SOURCES and s.lane != own and s not in others_explain for s in active)


def fault_class(row: Row, magnitude: float) -> str:
    """The class ``row`` names at ``magnitude``: a parity-only coil resistance decision with a
    negative level (a resistance below R0) is a short."""
    r0 = R0[max(lane_of(row.component), 1) - 1]
    if row.fault_class == "coil_resistance" and row.magnitude_from == (F_R_LEVEL,) and magnitude < r0:
        return "coil_short"
    return row.fault_class
