"""The decision core (paper section 5): evidence -> isolation -> latched decisions, and coupling.

Coupling schemes:

- ``none``: one isolation over the symptoms of both methods, no coupling topics;
- ``comparison`` (scheme a): each method isolates on its own symptoms; the decision states
  whether the EKF and the parity space agree, disagree or only one of them saw the fault;
- ``adaptive`` (scheme b): as ``comparison``, plus the coupling outputs: the parity model is
  recovered from the EKF (:meth:`FusionCore.parity_model`: only while the EKF is excited, its NIS
  is healthy and no decision is active; rate-limited; only values inside the healthy bands, so a
  healthy drift is absorbed and a fault is not) and the EKF's input is ensured by the parity
  space (:meth:`FusionCore.ekf_gating`: a spool sensor the parity space flags is taken out of the
  EKF update; parameter updates pause without excitation). :class:`fdi_fusion.coupling.Coupling`
  turns both into commands stamped with the sample time they take effect at.

Decisions latch until :meth:`FusionCore.reset`; each has the component, class, magnitude (EKF
estimate where it estimates that parameter, else the secondary residual's level), confidence,
times of detection and isolation, and the methods that saw it.

Event-driven decisions (``FusionOptions.event_driven``, the default): whether a decision step
decides anything depends only on the filtered active symptom set (evidence, EKF warm-up, blackout,
gated lanes, the derived ``E.R<j>`` symptoms), on the decisions and on the candidates' delays;
evidence values (levels, estimates) only fill in a decision when it is made, and the symptoms'
confirmation times, which set when a candidate's wait ends, move only with that set. So the
step runs in full only when that set changed, when the previous step changed a decision (the
single-fault rule, latching and refinements see it) or when a waiting candidate's delay expired;
every other frame only moves the magnitudes of the latched decisions (the estimates they follow,
the parity peaks they keep). ``event_driven=False`` runs the full step on every frame with the
plain evidence code: the reference the event-driven core is tested against, decision by decision.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

from actuator_sim.channels import EKF_FILTERS, RESTART_DDV_CHANNEL, parameter_update_channel, sensor_valid_channel
from actuator_sim.parameters import COILS, CYLINDER, DDV

from .catalog import COMPONENTS, FAULT_CLASSES, component_family, lane_of
from .decision_config import default, option
from .evidence import Evidence, EvidenceOptions
from .rules import (
    F_R_LEVEL,
    R0,
    explained,
    fault_class,
    isolation_delay,
    refines,
    resistance_shift,
    single_fault_context,
)
from .signatures import Row, component_symptoms, isolate, signature_table, without_parity
from .symptoms import (
    COIL_LANE_SOURCES,
    DDV_FILTER,
    DDV_NIS,
    DDV_NIS_FAST,
    VALVE_IDENTIFIED,
    CoilSlope,
    Condition,
    Method,
    SecondaryLevel,
    SpoolOffset,
    Symptom,
    coil,
)

SCHEMES = ("none", "comparison", "adaptive")
_FILTER_ORDER = {name: k for k, name in enumerate(EKF_FILTERS)}  # the gating frame's order, whatever came first
_COIL_FAMILIES = frozenset({"coil", "current_sensor"})


@dataclass
class Decision:
    component: str
    fault_class: str
    magnitude: float
    unit: str
    confidence: float
    detected_at: float  # s, sample time of the first confirmed symptom of the row (not another decision's residue)
    isolated_at: float  # s, sample time the row's wait ended: never before its newest required symptom
    methods: str  # "ekf", "parity" or "ekf+parity"
    agreement: str  # comparison: "agree", "ekf only", "parity only", "disagree: ..."
    evidence: tuple[str, ...]  # the labels of the symptoms used (fdi_fusion.symptoms), sorted
    score: int = 0  # symptoms matched by the row (a later, better-supported row refines the decision)
    refined_at: float = float("nan")  # s, sample time of the last refinement (class or magnitude source)
    classified_at: float = float("nan")  # s, sample time the current class was first named
    row: Row | None = field(default=None, repr=False, compare=False)


@dataclass
class FusionOptions:
    """The decision core's options. The decision numbers (delays, warm-ups, excitation) default
    to config/decision.yaml, where each value's reason is (units in
    fdi_fusion.decision_config.SPEC); the others are fusion_node's parameters (settings.py)."""

    scheme: str = "adaptive"
    stale_after: float = 1.0  # s of sample time without input from a source
    # s between two parity models (adaptive): the parity node corrects its coil voltages at once
    # and re-designs only when the resistances moved far (actuator_parity generator)
    model_update_interval: float = 0.2
    min_excitation: float = option("fusion", "min_excitation")  # EKF support before its R feed the parity model
    # excitation (the EKF's input standard deviation over 1 s) below which parameter updates pause
    excitation_threshold: dict[str, float] = field(default_factory=default("fusion", "excitation_threshold"))
    shift_min: float = option("fusion", "shift_min")  # relative R_j change naming a current sensor's lane
    isolation_delay: float = option("fusion", "isolation_delay")  # s a candidate must stay the best match
    ekf_isolation_delay: float = option("fusion", "ekf_isolation_delay")  # s, EKF-only DDV candidates
    coil_isolation_delay: float = option("fusion", "coil_isolation_delay")  # s, parity-only coil candidates
    ekf_settle: float = option("fusion", "ekf_settle")  # s after a gating restart without the DDV filter's symptoms
    # s of excitation before a filter's symptoms count
    ekf_warmup: dict[str, float] = field(default_factory=default("fusion", "ekf_warmup"))
    evidence: EvidenceOptions = field(default_factory=EvidenceOptions)
    # decide when a symptom (or anything the isolation depends on) changes; False: the whole
    # decision step on every frame (the reference; the decisions are identical)
    event_driven: bool = True


_DDV0, _CYL0 = DDV.default(), CYLINDER.default()
_CLASS_NOMINAL = {"valve_friction": float(_DDV0[DDV.idx("coulomb_friction")]),
                  "damping": float(_DDV0[DDV.idx("viscous_damping")]),
                  "inner_leakage": float(_CYL0[CYLINDER.idx("inner_leakage")]),
                  "edge_wear": float(_CYL0[CYLINDER.idx("overlap_1")])}
_SCALE0 = float(_DDV0[DDV.idx("sensor_scale_1")])
# the derived symptoms, once: (low, high, consistent), shift
_CONSISTENT = tuple((coil(j, Condition.LOW), coil(j, Condition.HIGH), coil(j, Condition.CONSISTENT))
                    for j in range(1, COILS + 1))
_SHIFT = tuple(coil(j, Condition.SHIFT) for j in range(1, COILS + 1))
# the EKF symptoms of spool sensor j's parameters (left out while the sensor is gated)
_SENSOR_PARAMETERS = {j: frozenset({f"sensor_bias_{j}", f"sensor_scale_{j}"}) for j in range(1, COILS + 1)}
_SCALE_PARAMETERS = frozenset(f"sensor_scale_{j}" for j in range(1, COILS + 1))


def _nominal(fault_class: str, component: str) -> float:
    """The healthy value of a decision's magnitude (its deviation from it is the fault's size)."""
    if component_family(component) == "coil" and fault_class != "coil_voltage":
        return float(R0[lane_of(component) - 1])
    return _CLASS_NOMINAL.get(fault_class, 0.0)


def _follows(row: Row) -> bool:
    """The magnitude is an estimate (EKF parameter, LVDT line fit) that follows the fault, not a
    parity level whose peak is kept (the level vanishes when the fault enters the model)."""
    return bool(row.magnitude_from) and isinstance(row.magnitude_from[0], Symptom)


def _coil_resistance(lane: int, slope: float) -> float:
    """Coil ``lane``'s resistance (ohm) from its coil fit's slope R_others / R_j, the others taken
    as nominal; NaN for a slope that names no resistance (0 or below)."""
    return float(R0[lane - 1]) / slope if slope > 0.0 else math.nan


def _relative_scale(src: Symptom) -> bool:
    """The symptom's value is the EKF's LVDT scale factor (V/m), reported relative to nominal."""
    return src.filter == DDV_FILTER and src.parameter in _SCALE_PARAMETERS


class FusionCore:
    def __init__(self, options: FusionOptions | None = None) -> None:
        self.options = o = options or FusionOptions()
        if o.scheme not in SCHEMES:
            raise ValueError(f"unknown coupling scheme {o.scheme!r}; known: {', '.join(SCHEMES)}")
        self._table = signature_table()
        self._table_without_parity = without_parity(self._table)  # while the parity space is out
        self.rows = self._table  # the table of the last decision step
        self._caused = component_symptoms(self._table)  # what each component's faults explain (rules.explained)
        self.evidence = Evidence(o.evidence, reference=not o.event_driven)
        self.decisions: dict[str, Decision] = {}
        self.last_input: dict[str, float] = {}
        self.t = 0.0
        self._last_model_t = -math.inf
        self._candidates: dict[str, tuple[Row, float]] = {}  # component -> (row, since)
        self._gating: tuple[float, ...] = ()
        self._ekf_blackout_until = -math.inf
        self._ekf_excited: dict[str, float] = {}  # filter -> s of excitation seen since its first frame
        self._ekf_last: dict[str, float] = {}
        self._gated_lanes: set[int] = set()
        self._gating_sent: tuple = ()  # the last gating frame gating_update returned
        self.decision_steps = 0  # full decision steps run (event-driven: far fewer than frames)
        # event-driven bookkeeping: what the last decision step saw and left pending
        self._active: frozenset[str] | None = None  # filtered active set of the last step
        self._seen_version = -1  # evidence.version the set was built from
        self._seen_blackout = False
        self._seen_parity_out = False
        self._filters_changed = True  # warm-up or gated lanes changed since
        self._estimates_changed = True  # the DDV estimates (derived symptoms) changed since
        self._base: frozenset[str] = frozenset()  # the filtered set before the derived symptoms
        self._changed = True  # the last decision step changed a decision (or reset): the next one runs
        self._waiting: list[tuple[float, float]] = []  # (since, delay) of candidates still settling
        # latched decisions whose row matched, with their magnitude plan: the magnitudes move per frame
        self._following: list[tuple[Decision, tuple, bool, float]] = []
        self._plans: dict[int, tuple[Row, tuple]] = {}  # id(row) -> (row, magnitude plan)

    # -- inputs ------------------------------------------------------------------------------
    def update_ekf(self, filter_name: str, t: float, names: Sequence[str], values: Sequence[float]) -> None:
        last = self._ekf_last.get(filter_name)
        if last is not None and self._restarted(filter_name, t, last, names, values):
            # a new filter (ekf_node restarted: it replays the measurements' 5 s of history from
            # its initial state) or one back after a gap: its warm-up starts again and what its
            # predecessor's symptoms had pending is dropped; the gap is no excitation time
            self.evidence.restart_filter(filter_name)
            self._ekf_excited[filter_name] = 0.0
            self._filters_changed = True
            last = None
        warming = last is not None and self._warming(filter_name)
        # a warming filter's tests do not hold (its transient leaves no symptom behind)
        self.evidence.update_ekf(filter_name, t, names, values, tested=last is not None and not warming)
        self.last_input[f"ekf.{filter_name}"] = t
        self._ekf_last[filter_name] = t
        d = self.evidence.estimates.get(filter_name, {})
        excited = d.get("excitation", math.inf) >= self.options.excitation_threshold.get(filter_name, 0.0)
        if last is not None and excited:
            self._ekf_excited[filter_name] = self._ekf_excited.get(filter_name, 0.0) + (t - last)
        # the filtered set changes with the DDV estimates (derived E.R<j> symptoms) and when a
        # filter starts or ends its warm-up; a symptom that flipped shows in evidence.version
        self._estimates_changed |= filter_name == "ddv"
        self._filters_changed |= warming != self._warming(filter_name)
        self._step(t)

    def update_parity(self, t: float, names: Sequence[str], values: Sequence[float]) -> None:
        self.evidence.update_parity(t, names, values)
        self.last_input["parity"] = t
        self._step(t)

    def _restarted(self, filter_name: str, t: float, last: float, names: Sequence[str],
                   values: Sequence[float]) -> bool:
        """The frame is not the next one of the filter that sent the previous frame: its stamp is
        not after that frame's, more than ``stale_after`` s after it, or its count of accepted
        samples (``accepted``, which only grows within one ekf_node) went down; or its input had
        a gap since (its ``gaps`` count went up): over the EKF's ``max_gap``, 50 ms, the filter
        restarted from its initial state; under it, the filter predicted across with the input
        held, and its estimates carry that longer step's model error. Symptoms: a restarted
        ekf_node stopped for 5.3-5.7 s (SIGSTOP, as a starved process under load) lost 331-725 ms
        of measurements from its 5 s history, restarted its filters, and their transient counted
        as evidence (tests/integration/restart_stall_probe.sh); an ekf_node restarted under load
        took every second or third sample for 2 s (gaps of 2-130 ms, 41 of them, ten over 50 ms;
        docs/fusion.md, "A source restart"), and a fresh-clone run's DDV filter so fed decided a
        false valve friction of 322 N 1.6 s after its first restart (2026-12-24). Only a
        restart counted before: the thinned stream's small gaps went on as evidence."""
        if not 0.0 < t - last <= self.options.stale_after:
            return True
        previous = self.evidence.estimates.get(filter_name, {})
        if previous.get("accepted") is None:
            return False
        def now(n: str) -> float:  # NaN (compares false) for a frame without the counter
            return float(values[names.index(n)]) if n in names else math.nan

        return now("accepted") < previous["accepted"] or now("gaps") > previous.get("gaps", math.inf)

    def _warming(self, filter_name: str) -> bool:
        """The filter has not yet been excited long enough: its estimates are no evidence."""
        return self._ekf_excited.get(filter_name, 0.0) < self.options.ekf_warmup.get(filter_name, 0.0)

    def stale(self, t: float | None = None) -> list[str]:
        """Sources without input for ``stale_after`` s (sample time of the newest input)."""
        t = self.t if t is None else t
        return sorted(s for s, ts in self.last_input.items() if t - ts > self.options.stale_after)

    def parity_out(self, t: float | None = None) -> bool:
        """The parity space is out: no residual frame for ``stale_after`` s of sample time (or none
        yet). Its symptoms are then no evidence (they would stay as the last frame left them) and
        the isolation uses :func:`~fdi_fusion.signatures.without_parity`'s table: the EKF alone."""
        t = self.t if t is None else t
        return t - self.last_input.get("parity", -math.inf) > self.options.stale_after

    def reset(self) -> None:
        self.decisions.clear()
        self.evidence.reset()
        self._candidates.clear()
        self._changed = self._filters_changed = self._estimates_changed = True

    # -- isolation ---------------------------------------------------------------------------
    def _derived(self, active: AbstractSet[str]) -> AbstractSet[str]:
        """``E.R<j>.shift``: the lane whose coil resistance estimate moved most (> shift_min);
        ``E.R<j>.consistent``: R_j is out of its band and the DDV filter explains the data (fast
        NIS healthy), i.e. the EKF sees a resistance fault, not the wandering R of an f_u;
        ``E.valve.identified``: the filter identifies friction and damping inside their bands."""
        d = self.evidence.estimates.get(DDV_FILTER)
        if not d:
            return active
        if self.evidence.valve_identified_margin(d) > 0:
            active = active | {VALVE_IDENTIFIED}
        if DDV_NIS_FAST not in active:
            active = active | {c for low, high, c in _CONSISTENT if low in active or high in active}
        finite = []
        for j in range(1, COILS + 1):
            v = resistance_shift(d, j)
            if math.isfinite(v):
                finite.append((v, j))
        if finite:
            v, j = max(finite)
            if v > self.options.shift_min:
                return active | {_SHIFT[j - 1]}
        return active

    def _magnitude(self, row: Row) -> float:
        for src in row.magnitude_from:
            if isinstance(src, SpoolOffset):
                v = self.evidence.levels.get(f"offset{src.lane}", math.nan)
            elif isinstance(src, CoilSlope):
                v = _coil_resistance(src.lane, self.evidence.levels.get(f"coil_slope{src.lane}", math.nan))
            elif isinstance(src, SecondaryLevel):
                # the secondary residuals see lane means: a one-lane fault enters with 1/4 of its size
                v = self.evidence.levels.get(src.fault, math.nan) * COILS
                if src == F_R_LEVEL:  # coil magnitudes are resistances (ohm), like the EKF's
                    v += R0[lane_of(row.component) - 1]
            else:
                s = self.evidence.symptoms.get(src)
                v = math.nan if s is None else s.value
                if _relative_scale(src):  # the EKF estimates Skf in V/m; the decision is relative
                    v = v / _SCALE0 - 1.0
            if math.isfinite(v):
                return v
        return math.nan

    def _step(self, t: float) -> None:
        self.t = max(self.t, t)
        out = self.parity_out(t)
        self.rows = self._table_without_parity if out else self._table
        if not self.options.event_driven:
            self._decide(t, self._derived(self._filtered(t)))
            return
        blackout = t < self._ekf_blackout_until
        if (self._filters_changed or self.evidence.version != self._seen_version or blackout != self._seen_blackout
                or out != self._seen_parity_out):
            self._filters_changed, self._seen_version, self._seen_blackout = False, self.evidence.version, blackout
            self._seen_parity_out = out
            self._base = frozenset(self._filtered(t))
            self._estimates_changed = True
        if self._estimates_changed:
            self._refresh_active()
        # a candidate's delay is tested exactly as _decide tests it (self.t - since < delay)
        if self._changed or (self._waiting and any(not self.t - since < delay for since, delay in self._waiting)):
            self._decide(t, self._active)
            if self._filters_changed:  # the decision changed what is filtered (a current sensor's
                # lane): the set of the next step, made now as the always-step core makes it then
                self._filters_changed = False
                self._base = frozenset(self._filtered(t))
                self._refresh_active()
        else:  # nothing the decisions depend on changed: only the latched magnitudes move
            for entry in self._following:
                self._follow_planned(*entry)

    def _refresh_active(self) -> None:
        """The derived active set from the filtered one; a change makes the next step decide."""
        self._estimates_changed = False
        active = frozenset(self._derived(self._base))
        if active != self._active:
            self._active, self._changed = active, True

    def _filtered(self, t: float) -> AbstractSet[Symptom]:
        """The active symptoms the isolation uses (before :meth:`_derived`): without a warming
        filter's, without the DDV filter's during its blackout and those of gated sensors; without
        the parity space's while it is out (:meth:`parity_out`)."""
        active = self.evidence.active()
        if self.parity_out(t):
            active = {s for s in active if s.method is not Method.PARITY}
        warming = {f for f in self._ekf_last if self._ekf_excited.get(f, 0.0) < self.options.ekf_warmup.get(f, 0.0)}
        if warming:  # a filter that has not yet been excited long enough: its estimates are no evidence
            active = {s for s in active if s.filter not in warming}
        if t < self._ekf_blackout_until:  # the restarted DDV filter converges again
            active = {s for s in active if s.filter != DDV_FILTER}
        if self._gated_lanes:  # the EKF knows nothing of a sensor it no longer uses
            gated = frozenset().union(*(_SENSOR_PARAMETERS[j] for j in self._gated_lanes))
            active = {s for s in active if not (s.filter == DDV_FILTER and s.parameter in gated)}
        wrong_currents = {lane_of(c) for c in self.decisions if component_family(c) == "current_sensor"}
        if wrong_currents:  # a lane whose current reading is decided wrong tells nothing by its
            # share or fit (CI suite, 2026-12-24: a 0.1 A offset read a share near 0 while the current
            # crossed -0.1 A, 1.3 s after its current-sensor decision, and made a coil break
            # decision; full suite: a ramped offset biased its lane's fit slope low, and a coil
            # resistance decision followed the current sensor's)
            active = {s for s in active if not (s.source in COIL_LANE_SOURCES and s.lane in wrong_currents)}
        return active

    def _follow(self, d: Decision) -> None:
        """A latched decision's magnitude follows the EKF estimate while its symptoms last; a
        parity size (which vanishes with the fault) keeps its peak."""
        m = self._magnitude(d.row)
        if not math.isfinite(m):
            return
        nominal = _nominal(d.fault_class, d.component)
        if _follows(d.row) or not math.isfinite(d.magnitude) or abs(m - nominal) > abs(d.magnitude - nominal):
            d.magnitude = m

    def _magnitude_plan(self, row: Row) -> tuple:
        """:meth:`_magnitude`'s sources of a row, resolved once: (kind, key, extra) with kind 0 a
        spool offset, 1 a secondary level (extra: the R0 added to f_R), 2 a symptom's value
        (extra: Skf, made relative), 3 a coil fit's slope (extra: the lane)."""
        got = self._plans.get(id(row))
        if got is not None and got[0] is row:
            return got[1]
        plan = []
        for src in row.magnitude_from:
            if isinstance(src, SpoolOffset):
                plan.append((0, f"offset{src.lane}", None))
            elif isinstance(src, CoilSlope):
                plan.append((3, f"coil_slope{src.lane}", src.lane))
            elif isinstance(src, SecondaryLevel):
                plan.append((1, src.fault, R0[lane_of(row.component) - 1] if src == F_R_LEVEL else None))
            else:
                plan.append((2, self.evidence.symptoms.get(src), _relative_scale(src)))
        self._plans[id(row)] = (row, tuple(plan))
        return tuple(plan)

    def _follow_planned(self, d: Decision, plan: tuple, follows: bool, nominal: float) -> None:
        """:meth:`_follow` with the sources resolved (the same operations in the same order)."""
        levels = self.evidence.levels
        m = math.nan
        for kind, key, extra in plan:
            if kind == 0:
                v = levels.get(key, math.nan)
            elif kind == 1:
                v = levels.get(key, math.nan) * COILS
                if extra is not None:
                    v += extra
            elif kind == 3:
                v = _coil_resistance(extra, levels.get(key, math.nan))
            else:
                v = math.nan if key is None else key.value
                if extra:
                    v = v / _SCALE0 - 1.0
            if math.isfinite(v):
                m = v
                break
        if not math.isfinite(m):
            return
        if follows or not math.isfinite(d.magnitude) or abs(m - nominal) > abs(d.magnitude - nominal):
            d.magnitude = m

    def _decide(self, t: float, active: AbstractSet[Symptom]) -> None:
        """The decision step on the filtered active set; records what the event-driven core needs
        to know when the next one is due (a decision changed, candidates still settling)."""
        self.decision_steps += 1
        self._changed = False
        self._waiting = waiting = []
        self._following = following = []
        if not active:
            self._candidates.clear()
            return
        scheme = self.options.scheme
        views = self._views(active)
        joint = self._isolate(active, views)
        per_method: dict[str, dict[str, tuple[Row, float]]] = {}  # filled only when a decision is made
        for comp in list(self._candidates):
            if comp not in joint or joint[comp][0] is not self._candidates[comp][0]:
                del self._candidates[comp]
        for d in self.decisions.values():  # latched: the magnitudes move while the row's symptoms last
            if d.row is not None and d.row.matches(active):
                if self.options.event_driven:
                    following.append((d, self._magnitude_plan(d.row), _follows(d.row),
                                      _nominal(d.fault_class, d.component)))
                self._follow(d)
        explains = DDV_NIS_FAST not in active  # rules.pulls_ddv_filter: the fast test, not the window
        for comp, (row, conf) in joint.items():
            score = row.score(active)[0]
            old = self.decisions.get(comp)
            if old is not None and not refines(old, row, score, active):
                continue  # latched until reset, unless the rules of refinement say otherwise
            # a provisional decision (its class unresolved) is resolved as a first decision is
            first = old is None or not FAULT_CLASSES[old.fault_class].resolved
            ddv_decided, ddv_pulled = single_fault_context(self.decisions, comp,
                                                           lambda c: self._sensor_removed(c, t), explains)
            delay = isolation_delay(self.options, self.rows, comp, row, first, ddv_decided, active,
                                    views.get(comp, views[None]), ddv_pulled)
            if delay is None:
                continue  # the single-fault rule
            syms = [self.evidence.symptoms[s] for s in row.required if s in self.evidence.symptoms]
            # a candidate starts no earlier than its newest required symptom, and its wait counts
            # from there: an EKF frame is stepped after the residual frames up to its stamp plus
            # ekf_join, so the row may match, at the EKF frame's step, on residual evidence newer
            # than that step's time. Its wait ends against the newest sample time the core has
            # seen (self.t), and the decision is stamped when it ended. Before (2026-12-25), a row
            # without a wait was stamped before its evidence (multi suite: an LVDT 2 bias at 5.0 s
            # decided at 4.999 s, its lane offset confirmed at 5.008 s), and the wait of a row with
            # one counted from the EKF frame's earlier stamp
            start = max([t] + [s.since for s in syms if s.since is not None])
            since = self._candidates.setdefault(comp, (row, start))[1]
            if self.t - since < delay:
                waiting.append((since, delay))
                continue  # the symptom pattern is still settling (lanes confirm one by one)
            at = max(t, min(self.t, since + delay))  # s: when the wait ended, this step's time at the earliest
            # the first of the row's symptoms this fault raised: those another decision explains
            # are its residue (an open coil's lane residuals under a later LVDT bias), not this one's
            others = views.get(comp, views[None])
            fresh = [s for s in syms if s.symptom not in others] or syms
            detected = min((s.since for s in fresh if s.since is not None), default=at)
            used = row.required | (row.supporting & active)
            methods = "+".join(m.value for m in Method if any(u.method is m for u in used))
            if scheme != "none" and not per_method:
                per_method.update({m.value: isolate(self.rows, {s for s in active if s.method is m}) for m in Method})
            agreement = self._agreement(comp, row, per_method) if per_method else ""
            magnitude = self._magnitude(row)
            named = fault_class(row, magnitude)
            d = Decision(comp, named, magnitude, FAULT_CLASSES[named].unit, conf, detected, at,
                         methods, agreement, tuple(sorted(map(str, used))), score, row=row)
            d.classified_at = at
            if old is not None:
                d.detected_at, d.isolated_at, d.refined_at = min(old.detected_at, detected), old.isolated_at, at
                if old.fault_class == named:
                    d.classified_at = old.classified_at
                # the old size stands in for a missing one only in the same unit (a provisional
                # LVDT decision's offset in V is no size of a scale fault)
                same_unit = FAULT_CLASSES[old.fault_class].unit == FAULT_CLASSES[named].unit
                if (not math.isfinite(d.magnitude) and same_unit) or (not _follows(row) and old.fault_class == named):
                    d.magnitude = old.magnitude
            self.decisions[comp] = d
            self._changed = True  # the next step sees it (single-fault rule, latching, refinements)
            if old is None and component_family(comp) == "current_sensor":
                self._filters_changed = True  # its lane's coil share leaves the filtered set (_filtered)

    def _views(self, active: frozenset[Symptom]) -> dict[str | None, frozenset[Symptom]]:
        """What other decisions explain, per component (:func:`fdi_fusion.rules.explained`):
        ``None`` -> all decisions (the undecided components); a decided component -> the *other*
        decisions (its own symptoms refine it)."""
        if not self.decisions:
            return {None: frozenset()}
        by = {c: explained(d, self._caused, active) for c, d in self.decisions.items()}
        views: dict[str | None, frozenset[Symptom]] = {None: frozenset().union(*by.values())}
        for c in by:
            views[c] = frozenset().union(*(e for k, e in by.items() if k != c))
        return views

    def _isolate(self, active: frozenset[Symptom],
                 views: dict[str | None, frozenset[Symptom]]) -> dict[str, tuple[Row, float]]:
        """:func:`isolate` per component with what the other decisions explain (one call while
        nothing is decided)."""
        if len(views) == 1:
            return isolate(self.rows, active)
        out = {c: v for c, v in isolate(self.rows, active, views[None]).items() if c not in views}
        for c, others in views.items():
            if c is not None and (got := isolate(self.rows, active, others).get(c)) is not None:
                out[c] = got
        return out

    def _sensor_removed(self, component: str, t: float) -> bool:
        """A decided sensor fault's sensor is gated out of the DDV filter, which restarted without
        it and settled (its blackout is over)."""
        if t < self._ekf_blackout_until or component_family(component) not in ("spool_sensor", "current_sensor"):
            return False
        k = lane_of(component) - 1 + (COILS if component_family(component) == "spool_sensor" else 0)
        return len(self._gating) > k and self._gating[k] < 0.5

    @staticmethod
    def _agreement(comp: str, row: Row, per_method: dict[str, dict[str, tuple[Row, float]]]) -> str:
        seen = {m: iso.get(comp) for m, iso in per_method.items()}
        e, p = seen.get("ekf"), seen.get("parity")
        if e and p:
            if e[0].fault_class == p[0].fault_class:
                return "agree"
            # the parity space names the component; the EKF, where it estimates the parameter, the class
            return f"agree on the component (ekf: {e[0].fault_class}, parity: {p[0].fault_class})"
        if e:
            return "ekf only"
        if p:
            return "parity only"
        return "joint only"

    # -- coupling outputs (scheme b) ------------------------------------------------------------
    def parity_model(self, t: float) -> tuple[list[str], list[float]] | None:
        """DDV parameters for the parity re-design, or None when the EKF must not feed it now."""
        if self.options.scheme != "adaptive" or t - self._last_model_t < self.options.model_update_interval:
            return None
        d = self.evidence.estimates.get(DDV_FILTER)
        if not d or self.evidence.symptoms[DDV_NIS].active or t < self._ekf_blackout_until:
            return None
        # a decided coil or current sensor stops the model: the DDV filter is pulled by that lane's
        # fault, its other lanes' R too (with them followed, fusion_graph_test's coil voltage fault
        # of 2 V ended its run sized 2.9 V). A decision elsewhere (valve, cylinders, spool
        # sensors) does not: with the model frozen by any decision, the coils that kept heating
        # were decided as coil_voltage faults minutes later (issue 12: docs/evaluation.md)
        if any(component_family(c) in _COIL_FAMILIES for c in self.decisions):
            return None
        o = self.options.evidence
        r0 = R0
        names, values = [], []
        for j in range(1, COILS + 1):
            r = d.get(f"coil_resistance_{j}", math.nan)
            if not math.isfinite(r) or d.get(f"coil_resistance_{j}.support", 0.0) < self.options.min_excitation:
                return None
            if not o.coil_low * r0[j - 1] <= r <= o.coil_high * r0[j - 1]:
                return None  # outside the healthy band: a fault for the decisions, not a model update
            names.append(f"ddv.coil_resistance_{j}")
            values.append(r)
        self._last_model_t = t
        return names, values

    def ekf_gating(self) -> tuple[list[str], list[float]]:
        """Sensor validity and parameter-update enable for the EKF, as the decisions and the
        excitation stand now (no side effects; :meth:`gating_update` sends it)."""
        names, values = [], []
        adaptive = self.options.scheme == "adaptive"
        for family, channel in (("current_sensor", "i"), ("spool_sensor", "yS")):
            # a provisional class gates nothing: the sensor's data stay evidence for its class
            flagged = {lane_of(c) for c, d in self.decisions.items()
                       if component_family(c) == family and FAULT_CLASSES[d.fault_class].resolved}
            for j in range(1, COILS + 1):
                names.append(sensor_valid_channel(f"{channel}{j}"))
                values.append(0.0 if (j in flagged and adaptive) else 1.0)
        for f, d in sorted(self.evidence.estimates.items(), key=lambda e: _FILTER_ORDER.get(e[0], len(EKF_FILTERS))):
            names.append(parameter_update_channel(f))
            excited = d.get("excitation", math.inf) >= self.options.excitation_threshold.get(f, 0.0)
            values.append(1.0 if excited or not adaptive else 0.0)
        return names, values

    def gating_update(self, apply_t: float) -> tuple[list[str], list[float]] | None:
        """The gating frame if it changed since the last call (None: unchanged), taking effect
        at sample time ``apply_t``. When a sensor's validity changed (adaptive) the frame carries
        ``restart.ddv`` = 1: the EKF saw the faulty sensor until then and restarts on the valid
        sensors, and its symptoms are not used until ``ekf_settle`` s after the restart."""
        names, values = self.ekf_gating()
        valid = tuple(values[:2 * COILS])
        gated = {j for j in range(1, COILS + 1) if valid[COILS + j - 1] < 0.5}
        if gated != self._gated_lanes:
            self._gated_lanes = gated
            self._filters_changed = True
        restart = False
        if valid != self._gating:
            if self._gating and self.options.scheme == "adaptive":
                restart = True
                self._ekf_blackout_until = apply_t + self.options.ekf_settle
            self._gating = valid
        frame = (tuple(names), tuple(values), restart)
        if frame == self._gating_sent:
            return None
        self._gating_sent = frame
        if restart:
            return names + [RESTART_DDV_CHANNEL], values + [1.0]
        return names, values

    def status(self) -> dict[str, Decision | None]:
        """Every monitored component with its decision (None: healthy so far)."""
        return {c: self.decisions.get(c) for c in COMPONENTS}
