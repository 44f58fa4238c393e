"""One healthy run through the offline pipeline, with every symptom's margin recorded: the data of
the false-alarm design (:mod:`fdi_fusion.false_alarms`, the tool ``fdi_false_alarms``).

The margins are taken where the cores make them (the parity generator's sample, the EKF bank's
estimate frame), with the tests of the evidence itself (:meth:`ParameterTest.margin`,
:func:`actuator_parity.evaluation.alarm_ratio`, the lane-offset band); the confirmations are
counted from the evidence (a symptom that becomes active), so the counted figure is exactly
what the decision core saw. The first ``settle`` seconds are left out: the filters' start-up,
which the fusion does not test (its warm-ups, docs/fusion.md).

Beside the symptoms, every row of the signature table gets its row margin per block of the
release time (:mod:`fdi_fusion.false_alarms`: above 0 in every block where all its required
symptoms can become active at once). The derived lane shift ``E.R<j>.shift`` gets its margin here from the DDV
estimates, as the fusion core derives it (without its "moved most" condition: larger). So does
``E.valve.identified`` (:meth:`Evidence.valve_identified_margin`), the one forbidden symptom the
row margins count (:func:`~fdi_fusion.false_alarms.forbidden_row_margin`): a row it forbids cannot
start in a block where it held on every estimate frame in force in the block (those in it and the
last one before its start), and elsewhere may start when it drops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from actuator_parity.evaluation import alarm_ratio
from actuator_parity.kernels import NO_FIT
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

from . import symptoms as sym
from .detectors import ParameterTest
from .false_alarms import (
    Tail,
    block_max,
    confirmation_frames,
    confirmed_margin,
    fit_tail,
    forbidden_row_margin,
    row_margin,
)
from .pipeline import Pipeline
from .rules import R0, resistance_shift
from .settings import GraphSettings
from .signatures import Row
from .symptoms import CYLINDER_FILTERS, DDV_FILTER, PARITY_RESIDUALS, Condition, Symptom

_SHIFT = tuple(sym.coil(j, Condition.SHIFT) for j in range(1, len(R0) + 1))
_DERIVED = frozenset({Condition.SHIFT, Condition.IDENTIFIED})  # no symptom of the evidence: only rows' conditions
SETTLE = 10.0  # s left out at the start of a run: the filters' start-up and the fusion's warm-ups (3 s of excitation)
# confirmation lengths tried, in frames: 1 kHz residual frames (1 ms .. 0.2 s), 50 Hz estimate frames (0.02 .. 4 s)
PARITY_CANDIDATES = (1, 3, 6, 11, 21, 51, 101, 201)
EKF_CANDIDATES = (1, 3, 6, 11, 26, 51, 101, 201)


@dataclass
class ProbeResult:
    """Per symptom label: its frame rate, configured confirmation (frames), the counted false
    confirmations and the tails of its confirmed margin per confirmation length."""

    label: str
    seconds: float
    decisions: list[str]
    rate: dict[str, float] = field(default_factory=dict)
    confirm_frames: dict[str, int] = field(default_factory=dict)
    confirmations: dict[str, int] = field(default_factory=dict)
    active_seconds: dict[str, float] = field(default_factory=dict)  # time confirmed (after the settling)
    tails: dict[str, dict[int, Tail]] = field(default_factory=dict)
    # per row of the signature table (row_label): its row margin, one value per block of
    # row_block s (the release time); the tool fits the tail over the pooled runs of a profile
    row_block: float = 0.0
    row_margins: dict[str, np.ndarray] = field(default_factory=dict)


def row_label(row: Row) -> str:
    """``component fault_class [required labels]``: unique in the table (rows of one class differ
    in what they require)."""
    return f"{row.component} {row.fault_class} [{' '.join(sorted(s.label for s in row.required))}]"


class _Margins:
    """Preallocated margin columns of one stream (rows: frames, columns: symptoms), with the
    frames' times."""

    def __init__(self, symptoms: list[Symptom], rows: int) -> None:
        self.symptoms = symptoms
        self.data = np.full((rows, len(symptoms)), -np.inf, dtype=np.float64)
        self.times = np.zeros(rows)
        self.n = 0

    def add(self, t: float, row: np.ndarray) -> None:
        if self.n < len(self.data):
            self.data[self.n] = row
            self.times[self.n] = t
            self.n += 1


def coil_fit_margins(tests: tuple[ParameterTest, ParameterTest, ParameterTest], slope: np.ndarray, icpt: np.ndarray,
                     slope_sd: np.ndarray, icpt_sd: np.ndarray) -> np.ndarray:
    """Per lane the margins of its coil fit's three tests (``tests``: HIGH and LOW on the slope,
    OFFSET on the intercept; Evidence.coil_fit_tests), lane by lane. A fit with too few samples
    (its sd ``NO_FIT``) holds nothing, as the evidence's raw tests say: -inf, no evidence. As
    (excess - z sd) / sd it was -z to within 1e-6, the ceiling of the fits' margins in healthy
    runs, which the exponential tail extrapolated to 0 (the coil-fit rows then bounded the design
    at 0.67 h of healthy_2h.yaml, 2026-12-25)."""
    out = []
    for j in range(len(slope)):
        for test, v, sd in zip(tests, (slope[j], slope[j], icpt[j]), (slope_sd[j], slope_sd[j], icpt_sd[j])):
            out.append(-math.inf if sd >= NO_FIT else test.margin(v, sd))
    return np.asarray(out)


def probe(scenario: dict, label: str = "", graph: GraphSettings | None = None, settle: float = SETTLE) -> ProbeResult:
    """Run ``scenario`` (healthy: a decision in it is false) and measure every symptom's margin."""
    sc = from_mapping(scenario)
    sim = Simulator(sc)
    holder: dict = {}  # the pipeline and the residual columns, set once the pipeline exists
    parity_syms = ([sym.residual(r) for r in PARITY_RESIDUALS] + [sym.lane_offset(j) for j in range(1, 5)]
                   + [sym.coil_open(j) for j in range(1, 5)]
                   + [sym.coil_fit(j, c) for j in range(1, 5) for c in sym.COIL_FIT_CONDITIONS])
    parity = _Margins(parity_syms, sc.samples)

    def on_residuals(t: float, s) -> None:
        if t < settle:
            return
        g = holder["pipe"].gen
        ev = holder["pipe"].core.evidence
        idx = holder["idx"]
        ratio = alarm_ratio(s.mean[idx], s.var[idx], g.mean_limit[idx], g.var_limit[idx]) - 1.0
        o = ev.options
        offsets = np.abs(s.spool_offset) / o.spool_offset_min - 1.0
        # an open coil: the lane's current within the band while the others carry current (the
        # margin of that raw test, without its transition condition: an upper bound)
        current = np.abs(s.coil_share * s.coil_others)
        opened = np.where(np.abs(s.coil_others) >= o.coil_share_min_current, 1.0 - current / o.coil_open_current,
                          -math.inf)
        parity.add(t, np.concatenate([ratio, offsets, opened, coil_fit_margins(holder["fit_tests"], *s.coil_fit)]))

    ekf: dict[str, _Margins] = {}
    estimate_rate = 0.0

    def on_estimates(t: float, name: str, d: dict[str, float]) -> None:
        if t < settle:
            return
        ev = holder["pipe"].core.evidence
        tests = ev.tests[name]
        if name not in ekf:
            derived = [*_SHIFT, sym.VALVE_IDENTIFIED] if name == DDV_FILTER else []
            ekf[name] = _Margins([s for s, _ in tests] + [sym.nis(name)] + derived,
                                 int(sc.duration * estimate_rate) + 2)
        if name in CYLINDER_FILTERS:
            d = dict(d)
            ev.overlap_mean(d)
        get = d.get
        row = [test.margin(get(test.parameter, math.nan), get(f"{test.parameter}.sd", math.nan),
                           get(f"{test.parameter}.support", 1.0)) if get("parameter_updates", 1.0) >= 0.5 else -math.inf
               for _, test in tests]
        nis = get("nis_window_mean", math.nan)
        row.append(nis / ev.nis_limit[name] - 1.0 if math.isfinite(nis) else -math.inf)
        if name == DDV_FILTER:  # E.R<j>.shift: the lane's resistance shift over shift_min
            shift_min = holder["pipe"].core.options.shift_min
            for j in range(1, len(_SHIFT) + 1):
                v = resistance_shift(d, j) / shift_min - 1.0
                row.append(v if math.isfinite(v) else -math.inf)
            row.append(ev.valve_identified_margin(d))  # E.valve.identified, as the fusion core derives it
        ekf[name].add(t, np.array(row))

    pipe = Pipeline(graph=graph, on_estimates=on_estimates, on_residuals=on_residuals)
    holder["pipe"] = pipe
    holder["idx"] = [pipe.gen.names.index(r) for r in PARITY_RESIDUALS]  # once, not per sample
    holder["fit_tests"] = pipe.core.evidence.coil_fit_tests  # as the evidence makes them
    estimate_rate = float(pipe.settings.ekf["publish_rate"])
    ev = pipe.core.evidence
    counted = {s: 0 for s in ev.symptoms}
    held = {s: 0.0 for s in ev.symptoms}
    version, active, since = ev.version, set(ev.active()), settle

    def hold_until(t: float) -> None:
        nonlocal since
        if t > since:
            for s in active:
                held[s] += t - since
            since = t

    for k in range(sc.samples):
        stamp = round(k * 1e9 / sc.rate)
        pipe.feed(stamp, MEASUREMENT_CHANNELS, sim.step())
        if ev.version != version:
            version = ev.version
            now = set(ev.active())
            t = pipe.time_of(stamp)
            hold_until(t)
            if t >= settle:
                for s in now - active:
                    counted[s] += 1
            active = now
    pipe.finish()
    hold_until(sc.duration)
    o = ev.options
    seconds = max(sc.duration - settle, 0.0)
    result = ProbeResult(label, seconds, sorted(f"{c} {d.fault_class}" for c, d in pipe.core.decisions.items()))
    streams = [(parity, sc.rate, lambda s: o.parity_confirm, PARITY_CANDIDATES)]
    streams += [(m, estimate_rate, lambda s, f=f: o.cylinder_confirm if f in CYLINDER_FILTERS and s.condition
                 is not sym.Condition.NIS else o.ekf_confirm, EKF_CANDIDATES) for f, m in ekf.items()]
    for m, rate, confirm_of, candidates in streams:
        data = m.data[:m.n]
        for j, s in enumerate(m.symptoms):
            if s.condition in _DERIVED:
                continue  # derived: no symptom of the evidence, only a row's condition
            k0 = confirmation_frames(confirm_of(s), rate)
            lab = s.label
            result.rate[lab] = rate
            result.confirm_frames[lab] = k0
            result.confirmations[lab] = counted.get(s, 0)
            result.active_seconds[lab] = held.get(s, 0.0)
            result.tails[lab] = {k: fit_tail(confirmed_margin(data[:, j], k)) for k in sorted({*candidates, k0})}
    _row_margins(result, pipe, [(m, rate, confirm_of) for m, rate, confirm_of, _ in streams], settle, sc.duration)
    return result


def _row_margins(result: ProbeResult, pipe: Pipeline, streams: list, start: float, end: float) -> None:
    """Every row's margin per block of the release time (:mod:`fdi_fusion.false_alarms`)."""
    core = pipe.core
    width = core.evidence.options.release  # every required symptom's (the fast NIS, released sooner, is never required)
    blocks = max(int(math.floor((end - start) / width)), 0)
    columns = {s: (m, j, rate, confirm_of) for m, rate, confirm_of in streams for j, s in enumerate(m.symptoms)}
    maxima: dict[Symptom, tuple[np.ndarray, np.ndarray]] = {}
    result.row_block = width

    def block_maxima(s: Symptom) -> tuple[np.ndarray, np.ndarray]:
        if s not in maxima:
            m, j, rate, confirm_of = columns[s]
            times, x = m.times[:m.n], m.data[:m.n, j]
            k = confirmation_frames(confirm_of(s), rate)  # the confirmed margin's frame i ends at frame i + k - 1
            maxima[s] = (block_max(times, x, start, width, blocks),
                         block_max(times[k - 1:], confirmed_margin(x, k), start, width, blocks))
        return maxima[s]

    for row in core.rows:
        known = sorted((s for s in row.required if s in columns), key=lambda s: s.label)
        if not known:  # nothing recorded bounds it: always above 0 (unbounded), never dropped
            result.row_margins[row_label(row)] = np.full(blocks, np.inf)
            continue
        pairs = [block_maxima(s) for s in known]
        raw, confirmed = [r for r, _ in pairs], [c for _, c in pairs]
        if sym.VALVE_IDENTIFIED in row.forbidden and sym.VALVE_IDENTIFIED in columns:
            cap = _forbidding_cap(columns[sym.VALVE_IDENTIFIED], start, width, blocks)
            result.row_margins[row_label(row)] = forbidden_row_margin(raw, confirmed, cap)
        else:
            result.row_margins[row_label(row)] = row_margin(raw, confirmed)


def _forbidding_cap(column: tuple, start: float, width: float, blocks: int) -> np.ndarray:
    """Per block, the largest ``-margin`` of a forbidding derived symptom over the frames in force
    in the block (those in it and the last one before its start): below 0 exactly where it held
    throughout the block (the row cannot start there); +inf where no frame is in force at the
    block's start (nothing known, no cap)."""
    m, j, _, _ = column
    times, neg = m.times[:m.n], -m.data[:m.n, j]
    worst = block_max(times, neg, start, width, blocks)
    starts = start + width * np.arange(blocks)
    before = np.searchsorted(times, starts, side="left") - 1  # the frame in force at each block's start
    in_force = np.where(before >= 0, neg[np.maximum(before, 0)], np.inf) if times.size else np.full(blocks, np.inf)
    return np.maximum(worst, in_force)
