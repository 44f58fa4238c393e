"""Evidence: the confirmed state of every symptom (:mod:`fdi_fusion.symptoms`), from EKF estimate
frames and parity residual frames.

EKF symptoms come from :class:`~fdi_fusion.detectors.ParameterTest` on the estimate frames
(value, ``.sd``, ``.support``) plus chi-square tests of the NIS; parity symptoms come from the
residual frames' alarm flags (the parity node already tests each statistic at P_fa 1e-7 per
sample) and from the LVDT line fit and offsets of its hardware redundancy. Every symptom goes
through a :class:`~fdi_fusion.detectors.Confirmation` and records when it was first confirmed
and its last value (for the magnitude).

Per residual frame (1 kHz) the work is kept small: the frame's columns are resolved to index
plans once per column layout, a symptom whose Confirmation is off with its raw test False is not
touched (its update would change nothing), and :attr:`Evidence.version` counts the changes of the
active set, so :meth:`Evidence.active` and the decision core rebuild only when a symptom flipped.
``Evidence(reference=True)`` keeps the straightforward per-frame code as the reference.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Iterator, Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

import numpy as np

from actuator_parity.generator import COIL_FIT_QUANTITIES
from actuator_sim.parameters import COILS, CYLINDER, DDV, HYDRAULIC_SYSTEMS

from . import symptoms as sym
from .decision_config import option
from .detectors import Confirmation, ParameterTest, chi_square_limit, chi_square_median_limit
from .symptoms import CYLINDER_FILTERS, OVERLAP_MEAN, PARITY_RESIDUALS, Condition, Symptom


@dataclass
class SymptomState:
    symptom: Symptom
    confirm: Confirmation
    active: bool = False
    since: float | None = None  # time it was (last) confirmed
    value: float = float("nan")  # EKF: the estimate; parity: the secondary level when there is one


@dataclass
class EvidenceOptions:
    """The numbers of the evidence (units in fdi_fusion.decision_config.SPEC)."""

    parameter_false_alarm: float = option("evidence", "parameter_false_alarm")
    nis_false_alarm: float = option("evidence", "nis_false_alarm")
    nis_fast_frames: int = option("evidence", "nis_fast_frames")
    nis_fast_release: float = option("evidence", "nis_fast_release")
    ekf_confirm: float = option("evidence", "ekf_confirm")
    cylinder_confirm: float = option("evidence", "cylinder_confirm")
    parity_confirm: float = option("evidence", "parity_confirm")
    release: float = option("evidence", "release")
    min_support: float = option("evidence", "min_support")
    coil_low: float = option("evidence", "coil_low")
    coil_high: float = option("evidence", "coil_high")
    coil_break: float = option("evidence", "coil_break")
    sensor_bias_band: float = option("evidence", "sensor_bias_band")
    sensor_hard_band: float = option("evidence", "sensor_hard_band")
    sensor_scale_band: float = option("evidence", "sensor_scale_band")
    friction_high: float = option("evidence", "friction_high")
    damping_high: float = option("evidence", "damping_high")
    leakage_high: float = option("evidence", "leakage_high")
    overlap_low: float = option("evidence", "overlap_low")
    fit_confirm: float = option("evidence", "fit_confirm")
    fit_min_spread: float = option("evidence", "fit_min_spread")
    stuck_slope: float = option("evidence", "stuck_slope")
    fit_max_residual: float = option("evidence", "fit_max_residual")
    spool_offset_min: float = option("evidence", "spool_offset_min")
    coil_share_min_current: float = option("evidence", "coil_share_min_current")
    coil_open_current: float = option("evidence", "coil_open_current")
    coil_open_transition: float = option("evidence", "coil_open_transition")
    coil_open_spread: float = option("evidence", "coil_open_spread")
    coil_fit_false_alarm: float = option("evidence", "coil_fit_false_alarm")
    coil_fit_confirm: float = option("evidence", "coil_fit_confirm")
    coil_offset_band: float = option("evidence", "coil_offset_band")


def ekf_tests(o: EvidenceOptions) -> dict[str, list[tuple[Symptom, ParameterTest]]]:
    """Per filter: (symptom, test) pairs on that filter's parameter estimates."""
    p, c = DDV.default(), CYLINDER.default()
    pfa, sup = o.parameter_false_alarm, o.min_support

    def t(name, nominal, low, high):
        return ParameterTest(name, nominal, low, high, pfa, sup)

    ddv = []
    for j in range(1, COILS + 1):
        r = f"coil_resistance_{j}"
        r0 = p[DDV.idx(r)]
        ddv += [(sym.coil(j, Condition.LOW), t(r, r0, o.coil_low * r0, None)),
                (sym.coil(j, Condition.HIGH), t(r, r0, None, o.coil_high * r0)),
                (sym.coil(j, Condition.BREAK), t(r, r0, None, o.coil_break * r0))]
        b, s = f"sensor_bias_{j}", f"sensor_scale_{j}"
        s0 = p[DDV.idx(s)]
        ddv += [(sym.lvdt_bias(j), t(b, 0.0, -o.sensor_bias_band, o.sensor_bias_band)),
                (sym.lvdt_bias(j, hard=True), t(b, 0.0, -o.sensor_hard_band, o.sensor_hard_band)),
                (sym.lvdt_scale(j), t(s, s0, (1 - o.sensor_scale_band) * s0, (1 + o.sensor_scale_band) * s0))]
    fc, dv = p[DDV.idx("coulomb_friction")], p[DDV.idx("viscous_damping")]
    ddv += [(sym.valve("coulomb_friction"), t("coulomb_friction", fc, None, o.friction_high * fc)),
            (sym.valve("viscous_damping"), t("viscous_damping", dv, None, o.damping_high * dv))]
    out = {sym.DDV_FILTER: ddv}
    kli, ov = c[CYLINDER.idx("inner_leakage")], c[CYLINDER.idx("overlap_1")]
    for j in range(1, HYDRAULIC_SYSTEMS + 1):
        out[CYLINDER_FILTERS[j - 1]] = [
            (sym.cylinder(j, "inner_leakage", Condition.HIGH), t("inner_leakage", kli, None, o.leakage_high * kli)),
            (sym.cylinder(j, OVERLAP_MEAN, Condition.LOW), t(OVERLAP_MEAN, ov, o.overlap_low * ov, None))]
    return out


_VALVE_PARAMETERS = ("coulomb_friction", "viscous_damping")  # the valve's mechanics in the DDV filter
_OVERLAP = tuple(f"overlap_{k}" for k in range(1, 5))
_OVERLAP_SD = tuple(f"overlap_{k}.sd" for k in range(1, 5))
_OVERLAP_SUPPORT = tuple(f"overlap_{k}.support" for k in range(1, 5))

@dataclass(frozen=True)
class _ParityPlan:
    """Where a residual frame of one column layout keeps what the evidence reads."""

    names: tuple[str, ...]
    # (symptom state, its confirmation, alarm_mean, alarm_var, level or -1)
    alarms: tuple[tuple[SymptomState, Confirmation, int, int, int], ...]
    # per lane (fit scale, stuck, slope, intercept, spread, residual); None when a lane's fit is missing
    fit: tuple[tuple[SymptomState, SymptomState, int, int, int, int], ...] | None
    coils: tuple[tuple[int, ...], ...] | None  # Evidence._coil_columns
    # per lane in the frame (its offset symptom, the spool_offset column)
    offsets: tuple[tuple[SymptomState, int], ...]


class _Levels(Mapping[str, float]):
    """The levels of the latest residual frame, read from its values where asked (the frame's
    level columns by name) instead of copied into a dict per frame; levels of an earlier column
    layout that the current one lacks keep their last value, as in the reference dict."""

    __slots__ = ("base", "idx", "vals")

    def __init__(self) -> None:
        self.base: dict[str, float] = {}
        self.idx: dict[str, int] = {}
        self.vals: list[float] = []

    def relayout(self, idx: dict[str, int]) -> None:
        """A new column layout: the current frame's levels become the kept ones."""
        if self.vals:
            self.base.update({n: self.vals[k] for n, k in self.idx.items()})
        self.idx, self.vals = idx, []

    def get(self, key: str, default: float | None = None) -> float | None:
        k = self.idx.get(key)
        if k is not None and self.vals:
            return self.vals[k]
        return self.base.get(key, default)

    def __getitem__(self, key: str) -> float:
        k = self.idx.get(key)
        if k is not None and self.vals:
            return self.vals[k]
        return self.base[key]

    def __contains__(self, key: object) -> bool:
        return (key in self.idx and bool(self.vals)) or key in self.base

    def __iter__(self) -> Iterator[str]:
        current = self.idx if self.vals else {}
        return iter({**self.base, **current})

    def __len__(self) -> int:
        return sum(1 for _ in self)


@dataclass
class Evidence:
    """The state of every symptom, updated from frames.

    ``version`` grows whenever a symptom's confirmed state flips (and on reset): an unchanged
    version means an unchanged :meth:`active` set. ``reference``: the per-frame parsing and the
    active set without the shortcuts (the always-step reference of the decision core)."""

    options: EvidenceOptions = field(default_factory=EvidenceOptions)
    reference: bool = False

    def __post_init__(self) -> None:
        o = self.options
        self.tests = ekf_tests(o)
        self._valve_tests = tuple(t for s, t in self.tests[sym.DDV_FILTER] if s.parameter in _VALVE_PARAMETERS)
        self.symptoms: dict[Symptom, SymptomState] = {}

        def add(s: Symptom, confirm: float, release: float = o.release) -> None:
            self.symptoms[s] = SymptomState(s, Confirmation(confirm, release))

        for f, tests in self.tests.items():
            for s, _ in tests:
                add(s, o.cylinder_confirm if f in CYLINDER_FILTERS else o.ekf_confirm)
        for f in self.tests:
            add(sym.nis(f), o.ekf_confirm)
            add(sym.nis(f, fast=True), o.ekf_confirm, o.nis_fast_release)
        for res in PARITY_RESIDUALS:
            add(sym.residual(res), o.parity_confirm)
        for j in range(1, COILS + 1):
            add(sym.lane_fit(j, Condition.FIT_SCALE), o.fit_confirm)
            add(sym.lane_fit(j, Condition.STUCK), o.fit_confirm)
            add(sym.lane_offset(j), o.parity_confirm)
            add(sym.coil_open(j), o.parity_confirm)
            for condition in sym.COIL_FIT_CONDITIONS:
                add(sym.coil_fit(j, condition), o.coil_fit_confirm)
        # the EKF reports the mean NIS over its last 500 updates (actuator_ekf Tuning.nis_window)
        # and each frame its last NIS: the median of the last frames' tells within 0.2 s whether the
        # filter explains the data now (the 500-update window keeps a transient for seconds)
        outputs = {f: 2 * COILS if f == sym.DDV_FILTER else 2 for f in self.tests}  # measured outputs per filter
        self.nis_fast_limit = {f: chi_square_median_limit(o.nis_fast_frames, outputs[f], o.nis_false_alarm)
                               for f in self.tests}
        self._nis_recent: dict[str, deque[float]] = {f: deque(maxlen=o.nis_fast_frames) for f in self.tests}
        self.nis_limit = {f: chi_square_limit(500, outputs[f], o.nis_false_alarm) for f in self.tests}
        self.estimates: dict[str, dict[str, float]] = {}
        # the reference keeps a dict; the fast path a view on the latest frame (no per-frame copy)
        self.levels: Mapping[str, float] = {} if self.reference else _Levels()
        self._ekf_plan = {f: [(self.symptoms[s], test, test.parameter, f"{test.parameter}.sd",
                               f"{test.parameter}.support") for s, test in tests]
                          for f, tests in self.tests.items()}
        self._nis_symptoms = {f: (self.symptoms[sym.nis(f)], self.symptoms[sym.nis(f, fast=True)]) for f in self.tests}
        self._offsets = tuple((j, self.symptoms[sym.lane_offset(j)]) for j in range(1, COILS + 1))
        self._opens = tuple(self.symptoms[sym.coil_open(j)] for j in range(1, COILS + 1))
        self._coil_fit_states = tuple(tuple(self.symptoms[sym.coil_fit(j, c)] for c in sym.COIL_FIT_CONDITIONS)
                                      for j in range(1, COILS + 1))
        # the coil fits' tests (HIGH, LOW, OFFSET): the slope (R_others / R_j) outside the coil
        # resistance band [coil_low, coil_high] R0, the intercept (A) beyond the offset band, each
        # by z(P_fa) of its sd; _coil_lanes writes them out (12 tests a frame), the false-alarm
        # probe takes their margins
        pfa = o.coil_fit_false_alarm
        self.coil_fit_tests = (ParameterTest("coil_fit.slope", 1.0, None, 1.0 / o.coil_low, pfa, 0.0),
                               ParameterTest("coil_fit.slope", 1.0, 1.0 / o.coil_high, None, pfa, 0.0),
                               ParameterTest("coil_fit.intercept", 0.0, -o.coil_offset_band, o.coil_offset_band,
                                             pfa, 0.0))
        self._coil_fit_z = self.coil_fit_tests[0]._z  # the tests' z(P_fa), for _coil_lanes' written-out tests
        self._coil_fit_pending = [False] * (COILS + 1)  # per lane: one of its fit symptoms on or pending
        self._open_pending = [False] * (COILS + 1)  # per lane: its OPEN symptom on or pending
        self._share_healthy_at = [-math.inf] * (COILS + 1)  # per lane: the last time its share was healthy
        # per lane: the range of the others' current (A) since the lane's current fell within the
        # open-coil band (None: it is outside)
        self._zero_range: list[list[float] | None] = [None] * (COILS + 1)
        self._fits = tuple((j, self.symptoms[sym.lane_fit(j, Condition.FIT_SCALE)],
                            self.symptoms[sym.lane_fit(j, Condition.STUCK)]) for j in range(1, COILS + 1))
        self._parity_cols: tuple | None = None  # (names, alarm columns, level columns, coil columns)
        self._plan: _ParityPlan | None = None
        self.version = 0
        self._active: frozenset[Symptom] = frozenset()
        self._active_version = 0

    def active(self) -> AbstractSet[Symptom]:
        """The confirmed symptoms: a frozenset rebuilt only after a symptom flipped (the reference:
        a new set every call)."""
        if self.reference:
            return {n for n, s in self.symptoms.items() if s.active}
        if self._active_version != self.version:
            self._active = frozenset(n for n, s in self.symptoms.items() if s.active)
            self._active_version = self.version
        return self._active

    def _set(self, symptom: Symptom, raw: bool, t: float, value: float = float("nan")) -> None:
        self._update(self.symptoms[symptom], raw, t, value)

    def _update(self, s: SymptomState, raw: bool, t: float, value: float) -> None:
        state = s.confirm.update(raw, t)
        if state != s.active:
            self.version += 1
            if state:
                s.since = t
        s.active = state
        if raw:
            s.value = value  # the value while the test holds (a gated or reset EKF does not erase it)

    # -- EKF estimate frames ---------------------------------------------------------------
    def update_ekf(self, filter_name: str, t: float, names: Sequence[str], values: Sequence[float],
                   tested: bool = True) -> None:
        """One estimate frame of a filter: its parameter tests and the two NIS tests. ``tested``
        False (a filter still warming up): the frame is kept, its tests count as not holding, so
        that nothing its transient confirmed outlasts the warm-up."""
        if filter_name not in self.tests:
            raise ValueError(f"unknown filter {filter_name!r}; known: {', '.join(self.tests)}")
        if self.reference:
            self._update_ekf_reference(filter_name, t, names, values, tested)
            return
        d = dict(zip(names, np.asarray(values, dtype=float).tolist()))  # the same floats as float(v)
        if filter_name in CYLINDER_FILTERS:
            self._overlap_mean_fast(d)
        self.estimates[filter_name] = d
        updates = tested and d.get("parameter_updates", 1.0) >= 0.5
        get, update, nan = d.get, self._update, math.nan
        for s, test, key, sd_key, support_key in self._ekf_plan[filter_name]:
            v = get(key, nan)
            raw = updates and test.evaluate(v, get(sd_key, nan), get(support_key, 1.0))
            c = s.confirm
            if raw or c.state or c.first_seen is not None or s.active:  # else: off, nothing pending, stays off
                update(s, raw, t, v)
        nis_sym, fast_sym = self._nis_symptoms[filter_name]
        nis = get("nis_window_mean", nan)
        update(nis_sym, tested and bool(math.isfinite(nis) and nis > self.nis_limit[filter_name]), t, nis)
        recent = self._nis_recent[filter_name]
        last = get("nis", nan)
        if math.isfinite(last):
            recent.append(last)
        # the median of an odd number of values is the middle one (np.median returns it exactly)
        fast = sorted(recent)[len(recent) // 2] if len(recent) == recent.maxlen else nan
        update(fast_sym, tested and bool(fast > self.nis_fast_limit[filter_name]), t, fast)

    def valve_identified_margin(self, d: Mapping[str, float]) -> float:
        """Of the DDV filter's estimates ``d``: the smaller of the friction's and the damping's
        :meth:`~fdi_fusion.detectors.ParameterTest.inside_margin` (sd), above 0 while the filter
        identifies both inside their healthy bands (``E.valve.identified``, derived by the fusion
        core); -inf while its parameter updates pause (estimates frozen without excitation vouch
        for nothing)."""
        get = d.get
        if get("parameter_updates", 1.0) < 0.5:
            return -math.inf
        return min(test.inside_margin(get(test.parameter, math.nan), get(f"{test.parameter}.sd", math.nan),
                                      get(f"{test.parameter}.support", 0.0)) for test in self._valve_tests)

    def overlap_mean(self, d: dict[str, float]) -> None:
        """The mean overlap of the edges the data supports (the pilot profile excites the four
        edges unevenly: some stay unsupported for seconds)."""
        ov = np.array([d.get(f"overlap_{k}", np.nan) for k in range(1, 5)])
        sd = np.array([d.get(f"overlap_{k}.sd", np.nan) for k in range(1, 5)])
        sup = np.array([d.get(f"overlap_{k}.support", 0.0) for k in range(1, 5)])
        ok = sup >= self.options.min_support
        if ok.any():
            d["overlap_mean"] = float(np.mean(ov[ok]))
            d["overlap_mean.sd"] = float(np.mean(sd[ok]) / np.sqrt(ok.sum()))
            d["overlap_mean.support"] = float(np.mean(sup[ok]))
        else:
            d["overlap_mean"], d["overlap_mean.sd"], d["overlap_mean.support"] = float(np.mean(ov)), np.inf, 0.0

    def _overlap_mean_fast(self, d: dict[str, float]) -> None:
        """`overlap_mean` without the array set-up: ``np.mean(x)`` is ``np.add.reduce(x)``
        divided by the count, so the sums stay numpy's (its pairwise order) and the results are
        the same floats."""
        ov = [d.get(k, math.nan) for k in _OVERLAP]
        sup = [d.get(k, 0.0) for k in _OVERLAP_SUPPORT]
        ok = [k for k in range(4) if sup[k] >= self.options.min_support]
        if ok:
            n = len(ok)
            sd = [d.get(_OVERLAP_SD[k], math.nan) for k in ok]
            d["overlap_mean"] = float(np.add.reduce(np.array([ov[k] for k in ok]))) / n
            d["overlap_mean.sd"] = float(np.add.reduce(np.array(sd))) / n / math.sqrt(n)
            d["overlap_mean.support"] = float(np.add.reduce(np.array([sup[k] for k in ok]))) / n
        else:
            d["overlap_mean"], d["overlap_mean.sd"], d["overlap_mean.support"] = float(np.mean(ov)), np.inf, 0.0

    def _update_ekf_reference(self, filter_name: str, t: float, names: Sequence[str], values: Sequence[float],
                              tested: bool = True) -> None:
        d = dict(zip(names, (float(v) for v in values)))
        if filter_name in CYLINDER_FILTERS:
            self.overlap_mean(d)
        self.estimates[filter_name] = d
        updates = tested and d.get("parameter_updates", 1.0) >= 0.5
        for s, test in self.tests[filter_name]:
            v = d.get(test.parameter, np.nan)
            raw = updates and test.evaluate(v, d.get(f"{test.parameter}.sd", np.nan),
                                            d.get(f"{test.parameter}.support", 1.0))
            self._set(s, raw, t, v)
        nis = d.get("nis_window_mean", np.nan)
        self._set(sym.nis(filter_name), tested and bool(np.isfinite(nis) and nis > self.nis_limit[filter_name]),
                  t, nis)
        recent = self._nis_recent[filter_name]
        last = d.get("nis", np.nan)
        if np.isfinite(last):
            recent.append(last)
        fast = float(np.median(recent)) if len(recent) == recent.maxlen else np.nan
        self._set(sym.nis(filter_name, fast=True), tested and bool(fast > self.nis_fast_limit[filter_name]), t,
                  fast)

    # -- parity residual frames ------------------------------------------------------------
    def update_parity(self, t: float, names: Sequence[str], values: Sequence[float]) -> None:
        """One residual frame: the alarm symptoms, the secondary levels and the LVDT line fit."""
        if self.reference:
            self._update_parity_reference(t, names, values)
            return
        plan = self._plan
        # the senders pass one tuple per column layout (frame_codec, ParityFrames): the same
        # object is the same layout, without comparing 79 names a frame
        if plan is None or (names is not plan.names and plan.names != tuple(names)):
            key = tuple(names)
            plan = self._plan = self._parity_plan(key)
            self.levels.relayout(self._level_columns({n: k for k, n in enumerate(key)}))
        vals = np.asarray(values, dtype=float).tolist()  # Python floats: the same values as float(v[k])
        if len(vals) < len(plan.names):
            raise ValueError(f"residual frame with {len(plan.names)} names and {len(vals)} values")
        update = self._update
        for s, c, km, kv, kl in plan.alarms:
            if vals[km] > 0.5 or vals[kv] > 0.5:
                if c.state and s.active:  # confirmed and held: only the last-held time and the value move
                    c.since = t
                    s.value = vals[kl] if kl >= 0 else math.nan
                else:
                    update(s, True, t, vals[kl] if kl >= 0 else math.nan)
            elif c.state or c.first_seen is not None or s.active:
                update(s, False, t, math.nan)  # (off, nothing pending and raw False: it stays as it is)
        self.levels.vals = vals
        self._lane_offsets_fast(t, plan.offsets, vals)
        if plan.coils is not None:
            self._coil_lanes(t, plan.coils, vals)
        if plan.fit is not None:
            self._lane_fit_fast(t, plan.fit, vals)
        elif "slope1" in self.levels:
            self._lane_fit(t)

    def _parity_plan(self, names: tuple[str, ...]) -> _ParityPlan:
        idx = {n: k for k, n in enumerate(names)}
        states = [self.symptoms[sym.residual(res)] for res in PARITY_RESIDUALS]
        alarms = tuple((s, s.confirm, idx[f"{res}.alarm_mean"], idx[f"{res}.alarm_var"], idx.get(f"{res}.level", -1))
                       for s, res in zip(states, PARITY_RESIDUALS) if f"{res}.alarm_mean" in idx)
        fit = None
        cols = [[idx.get(f"spool_fit.{q}.{j}") for q in ("slope", "intercept", "spread", "residual")]
                for j in range(1, COILS + 1)]
        if all(k is not None for lane in cols for k in lane):
            fit = tuple((skf, stuck, *cols[j - 1]) for j, skf, stuck in self._fits)
        offsets = tuple((s, idx[f"spool_offset.{j}"]) for j, s in self._offsets if f"spool_offset.{j}" in idx)
        return _ParityPlan(names, alarms, fit, self._coil_columns(idx), offsets)

    @staticmethod
    def _level_columns(idx: dict[str, int]) -> dict[str, int]:
        """The level name -> frame column (secondary levels, spool offsets, the LVDT line fit, the
        coil fits' slopes)."""
        levels = {f: idx[f"secondary.{f}.level"] for f in ("f_R", "f_d", "f_u", "f_yi", "f_yx")
                  if f"secondary.{f}.level" in idx}
        levels.update({f"offset{j}": idx[f"spool_offset.{j}"] for j in range(1, COILS + 1)
                       if f"spool_offset.{j}" in idx})
        levels.update({f"{q}{j}": idx[f"spool_fit.{q}.{j}"] for q in ("slope", "intercept", "spread", "residual")
                       for j in range(1, COILS + 1) if f"spool_fit.{q}.{j}" in idx})
        levels.update({f"coil_slope{j}": idx[f"coil_fit.slope.{j}"] for j in range(1, COILS + 1)
                       if f"coil_fit.slope.{j}" in idx})
        return levels

    @staticmethod
    def _coil_columns(idx: dict[str, int]) -> tuple[tuple[int, ...], ...] | None:
        """Per lane the frame columns of its coil share, the others' current and its coil fit
        (slope, intercept, their sds); None for a frame without them (an older layout)."""
        names = [[f"coil_share.{j}", f"coil_others.{j}"] + [f"coil_fit.{q}.{j}" for q in COIL_FIT_QUANTITIES]
                 for j in range(1, COILS + 1)]
        if not all(n in idx for lane in names for n in lane):
            return None
        return tuple(tuple(idx[n] for n in lane) for lane in names)

    def _update_parity_reference(self, t: float, names: Sequence[str], values: Sequence[float]) -> None:
        names = tuple(names)
        if self._parity_cols is None or self._parity_cols[0] != names:
            idx = {n: k for k, n in enumerate(names)}
            cols = []
            for res in PARITY_RESIDUALS:
                if f"{res}.alarm_mean" in idx:
                    level = idx.get(f"{res}.level", -1)
                    cols.append((sym.residual(res), idx[f"{res}.alarm_mean"], idx[f"{res}.alarm_var"], level))
            self._parity_cols = (names, cols, self._level_columns(idx), self._coil_columns(idx))
        v = np.asarray(values, dtype=float)
        for s, km, kv, kl in self._parity_cols[1]:
            raw = bool(v[km] > 0.5 or v[kv] > 0.5)
            self._set(s, raw, t, float(v[kl]) if kl >= 0 else float("nan"))
        for f, k in self._parity_cols[2].items():
            self.levels[f] = float(v[k])
        self._lane_offsets(t)
        if self._parity_cols[3] is not None:
            self._coil_lanes(t, self._parity_cols[3], v.tolist())
        if "slope1" in self.levels:
            self._lane_fit(t)

    def _coil_lanes(self, t: float, columns: tuple[tuple[int, ...], ...], vals: list[float]) -> None:
        """The coil symptoms of one residual frame (``columns``: :meth:`_coil_columns`): OPEN from
        the shares, the fits' tests from the fits.

        OPEN: coil j's current is gone while the other coils, at the same voltage, carry
        ``coil_share_min_current`` or more: its current (its share of the others' median times
        that median) within ``coil_open_current`` of 0, and either entered within
        ``coil_open_transition`` of a healthy share (1 / ``coil_high`` to 1 / ``coil_low``: the
        coil's resistance in its healthy band) or held while the others' current moved by
        ``coil_open_spread``. An open coil goes from one to the other between two samples and
        stays at 0 whatever the others carry; a coil voltage or current sensor offset reads a
        current near 0 only while it cancels the current, which it reaches gradually and leaves
        as soon as the current moves (its lane follows the others). Full suite, 2026-12-24: 6
        coil voltage and 7 current sensor runs were decided as open coils by the share alone.
        While the others carry too little current, a lane at 0 keeps the symptom's state (no
        current is no evidence). The value: the share.

        HIGH / LOW: the fit's slope (R_others / R_j) above 1 / ``coil_low`` (a short) or below
        1 / ``coil_high`` (a resistance increase), OFFSET: its intercept beyond
        ``coil_offset_band`` (an additive coil voltage or current-sensor fault: slope 1), each by
        z(``coil_fit_false_alarm``) of its sd; a fit without enough samples (sd ``NO_FIT``)
        holds nothing. The value: the slope, or the intercept (A)."""
        o, update = self.options, self._update
        low, high = 1.0 / o.coil_high, 1.0 / o.coil_low  # the healthy share, and coil_fit_tests' bands
        z, band = self._coil_fit_z, o.coil_offset_band
        open_current, min_current = o.coil_open_current, o.coil_share_min_current
        healthy_at, spans, pending_open, pending_fit = (self._share_healthy_at, self._zero_range, self._open_pending,
                                                        self._coil_fit_pending)
        for j, (k_share, k_others, k_slope, k_icpt, k_slope_sd, k_icpt_sd) in enumerate(columns, start=1):
            share, others = vals[k_share], vals[k_others]
            carried = abs(others) >= min_current
            if abs(share * others) < open_current:  # lane j's current at 0 (False when not finite)
                span = spans[j]
                if span is None:
                    span = spans[j] = [others, others]
                elif others < span[0]:
                    span[0] = others
                elif others > span[1]:
                    span[1] = others
                if carried and (pending_open[j] or t - healthy_at[j] <= o.coil_open_transition
                                or span[1] - span[0] >= o.coil_open_spread):
                    s = self._opens[j - 1]
                    update(s, True, t, share)
                    pending_open[j] = True
            else:
                spans[j] = None
                if carried and low <= share <= high:
                    healthy_at[j] = t
                if pending_open[j]:
                    s = self._opens[j - 1]
                    update(s, False, t, share)
                    pending_open[j] = s.active or s.confirm.first_seen is not None
            slope, z_slope = vals[k_slope], z * vals[k_slope_sd]
            icpt = vals[k_icpt]
            high_raw, low_raw = slope - high > z_slope, low - slope > z_slope
            offset_raw = abs(icpt) - band > z * vals[k_icpt_sd]
            if pending_fit[j] or high_raw or low_raw or offset_raw:
                held = False
                for state, raw, v in zip(self._coil_fit_states[j - 1], (high_raw, low_raw, offset_raw),
                                         (slope, slope, icpt)):
                    c = state.confirm
                    if raw or state.active or c.state or c.first_seen is not None:
                        update(state, raw, t, v)
                        held = held or state.active or c.first_seen is not None
                pending_fit[j] = held

    def _lane_offsets(self, t: float) -> None:
        """Lane j's LVDT off the median of the other lanes (hardware redundancy)."""
        lv, limit = self.levels, self.options.spool_offset_min
        for j, s in self._offsets:
            off = lv.get(f"offset{j}")
            if off is None:  # a frame without that lane's offset
                continue
            raw = abs(off) >= limit
            if raw or s.active or s.confirm.first_seen is not None or s.confirm.state:
                self._update(s, raw, t, off)

    def _lane_offsets_fast(self, t: float, offsets: tuple[tuple[SymptomState, int], ...], vals: list[float]) -> None:
        """:meth:`_lane_offsets` on this frame's columns (a lane the frame lacks keeps its state)."""
        limit, update = self.options.spool_offset_min, self._update
        for s, k in offsets:
            off = vals[k]
            raw = abs(off) >= limit
            if raw or s.active or s.confirm.first_seen is not None or s.confirm.state:
                update(s, raw, t, off)

    def _lane_fit(self, t: float) -> None:
        """FIT_SCALE: lane j's LVDT scale differs from the others' (relative slope beyond the
        scale band); STUCK: it no longer follows them (slope near 0: stuck at 0 V or +-10 V).
        Tested only while the spool moves enough for a slope to mean something and the line
        explains the lane (no step inside the fit's memory, as when a bias appears); otherwise both
        keep their state (no information is not evidence of health)."""
        o, lv = self.options, self.levels
        for j, skf, stuck in self._fits:
            if not (lv[f"spread{j}"] >= o.fit_min_spread and lv[f"residual{j}"] <= o.fit_max_residual):
                continue
            slope = lv[f"slope{j}"]
            self._update(skf, slope >= o.stuck_slope and abs(slope - 1.0) > o.sensor_scale_band, t, slope - 1.0)
            self._update(stuck, slope < o.stuck_slope, t, lv[f"intercept{j}"])

    def _lane_fit_fast(self, t: float, fit: tuple[tuple[SymptomState, SymptomState, int, int, int, int], ...],
                       vals: list[float]) -> None:
        """:meth:`_lane_fit` on this frame's columns (the levels it reads were just set from them)."""
        o = self.options
        min_spread, max_res, stuck, band = o.fit_min_spread, o.fit_max_residual, o.stuck_slope, o.sensor_scale_band
        update = self._update
        for skf, stk, ks, ki, kp, kr in fit:
            if not (vals[kp] >= min_spread and vals[kr] <= max_res):
                continue
            slope = vals[ks]
            c = skf.confirm
            if slope >= stuck and abs(slope - 1.0) > band:
                update(skf, True, t, slope - 1.0)
            elif c.state or c.first_seen is not None or skf.active:
                update(skf, False, t, math.nan)
            c = stk.confirm
            if slope < stuck:
                update(stk, True, t, vals[ki])
            elif c.state or c.first_seen is not None or stk.active:
                update(stk, False, t, math.nan)

    def restart_filter(self, filter_name: str) -> None:
        """A filter starts again (a restarted ekf_node, a gap): its symptoms forget what they
        had pending or confirmed, its NIS median starts empty."""
        if filter_name not in self.tests:
            raise ValueError(f"unknown filter {filter_name!r}; known: {', '.join(self.tests)}")
        self._nis_recent[filter_name].clear()
        self.estimates.pop(filter_name, None)
        self._clear((*(self.symptoms[s] for s, _ in self.tests[filter_name]), *self._nis_symptoms[filter_name]))

    def reset(self) -> None:
        for recent in self._nis_recent.values():
            recent.clear()
        self._share_healthy_at[:] = [-math.inf] * (COILS + 1)
        self._zero_range[:] = [None] * (COILS + 1)
        self._coil_fit_pending[:] = [False] * (COILS + 1)
        self._open_pending[:] = [False] * (COILS + 1)
        self._clear(self.symptoms.values())

    def _clear(self, symptoms: Iterable[SymptomState]) -> None:
        """Symptoms back to off with nothing pending (``version`` moves on)."""
        self.version += 1
        for s in symptoms:
            s.confirm.reset()
            s.active, s.since, s.value = False, None, float("nan")
