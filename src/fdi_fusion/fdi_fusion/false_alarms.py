"""The false-alarm design of the symptoms (issue 12, item 1): how often a confirmed symptom
rises in healthy operation, counted and extrapolated to the hours a counted figure cannot reach.

A symptom's raw test holds while its *margin* is above 0 (:meth:`ParameterTest.margin` of an
EKF parameter, in sd of the estimate; :func:`actuator_parity.evaluation.alarm_ratio` - 1 of a
parity residual, in units of its alarm limit; a lane offset over its band - 1), and the symptom
is confirmed when the raw test held on every frame of its confirmation (``confirm`` s at the
frame rate: ``round(confirm * rate) + 1`` frames, :class:`~fdi_fusion.detectors.Confirmation`).
So the confirmed test holds exactly where the running minimum of the margin over those frames
(:func:`confirmed_margin`) is above 0, and every false confirmation starts on a frame where it
is: the probability ``p`` per frame that the confirmed margin is above 0 bounds the rate of false
confirmations, ``rate <= p * frame_rate``, whatever the correlation of the statistic (an
exponentially weighted mean keeps a crossing for many frames: the bound is then pessimistic by
the mean length of an excursion).

``p`` is counted where healthy data reach 0, and extrapolated where they do not: the confirmed
margin's exceedances over its ``1 - tail_fraction`` quantile are fitted by an exponential law
(generalized Pareto of shape 0, :class:`Tail`), the law ``tail_threshold`` of the parity
calibration uses. An extrapolation over many decades assumes the tail stays exponential: the
report prints the margin's largest healthy value beside it, and the counted confirmations, which
an extrapolation must not contradict.

A decision needs at least one confirmed symptom, so the sum of the symptoms' rates (the union
bound, :func:`union_mtbfa_hours`) bounds the rate of false decisions from above: its inverse is
a *design* mean time between false decisions, stated without counting hours of runs.

That bound counts symptoms that decide nothing alone (a filter's NIS test is only ever forbidden
or a gate). The tighter bound is over the rows of the signature table
(:func:`fdi_fusion.signatures.signature_table`), the only way to a decision. A row matches only
while each of its required symptoms is active, and a decision is latched (one per component
until a reset), so the false decisions of a row are at most the *episodes* in which all its
required symptoms are active at once. An episode starts when the last of them confirms: at its
start some required symptom's confirmed margin is above 0, and every other one is active. A
confirmed symptom stays active until ``release`` s after its raw test last held, so each of them
had its raw margin above 0 in the ``release`` s before. Cut the time into blocks of ``release``
s. The block in which an episode starts then has

- some required symptom's confirmed margin above 0 in the block, and
- every required symptom's raw margin above 0 in the block or the one before.

With ``M[s, k]`` the largest raw margin of symptom s in block k and ``C[s, k]`` its largest
confirmed margin (:func:`block_max`), the **row margin** of block k (:func:`row_margin`),
``min(max_s C[s, k], min_s max(M[s, k - 1], M[s, k]))``, is above 0 in every block where an
episode starts. The rate of such blocks, ``p / release``, bounds the row's false decisions. One
value per block also makes the tail fit sound: a debounced margin repeats one excursion for many
frames, block maxima do not. The isolation delay, the forbidden symptoms and the best-match and
single-fault rules are left out (each only removes decisions), as is a required symptom without
a recorded margin (the lane fits): every omission makes the bound larger. One forbidden symptom is
counted, the derived ``E.valve.identified``: it blocks the valve's provisional row in blocks where
it held throughout, and its release can start an episode by itself (:func:`forbidden_row_margin`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

HOUR = 3600.0
TAIL_FRACTION = 0.01  # the exponential tail is fitted above the 99th percentile (as the parity calibration)


def confirmation_frames(confirm: float, rate: float) -> int:
    """Frames a :class:`~fdi_fusion.detectors.Confirmation` of ``confirm`` s needs at ``rate`` Hz:
    the raw test on the first and on every frame until ``confirm`` later."""
    if confirm < 0 or rate <= 0:
        raise ValueError(f"confirmation needs confirm >= 0 and rate > 0, got {confirm} s at {rate} Hz")
    return int(round(confirm * rate)) + 1


def confirmed_margin(margin: np.ndarray, frames: int) -> np.ndarray:
    """The running minimum of ``margin`` over the last ``frames`` frames (the first ``frames - 1``
    frames, which no confirmation can cover, are left out): above 0 exactly where the raw test
    held on each of them."""
    x = np.asarray(margin, dtype=float)
    if frames < 1:
        raise ValueError(f"a confirmation covers at least 1 frame, got {frames}")
    if frames == 1 or x.size < frames:
        return x[frames - 1:].copy()
    import scipy.ndimage  # a running minimum in O(n) whatever the length (hours of 1 kHz frames)
    centred = scipy.ndimage.minimum_filter1d(x, frames, origin=0)  # the window of k is k - frames//2 ..
    return centred[frames // 2:frames // 2 + x.size - frames + 1]


# of the blocks pooled over a profile's runs: the healthy_2h suite's six 600 s runs of a profile
# have 3 600 blocks of 1 s, 36 in the tail
ROW_TAIL_FRACTION = 0.01


def block_max(times: np.ndarray, values: np.ndarray, start: float, width: float, blocks: int) -> np.ndarray:
    """The largest of ``values`` (frames at increasing ``times``) in each of ``blocks`` blocks
    ``[start + k width, start + (k + 1) width)``; -inf in a block without frames."""
    if width <= 0 or blocks < 0:
        raise ValueError(f"blocks need width > 0 and a count >= 0, got {width} s x {blocks}")
    t, v = np.asarray(times, dtype=float), np.asarray(values, dtype=float)
    out = np.full(blocks, -np.inf)
    k = np.floor((t - start) / width).astype(np.int64)
    inside = (k >= 0) & (k < blocks)
    np.maximum.at(out, k[inside], v[inside])
    return out


def row_margin(raw_maxima: Sequence[np.ndarray], confirmed_maxima: Sequence[np.ndarray]) -> np.ndarray:
    """Per block, of a row's required symptoms (the same order in both): the largest of their
    confirmed maxima, capped by the smallest of their raw maxima over this block and the one before
    (module docstring). Above 0 in every block where an episode of the row starts."""
    if not raw_maxima or len(raw_maxima) != len(confirmed_maxima):
        raise ValueError(f"a row margin needs each required symptom's raw and confirmed maxima, got "
                         f"{len(raw_maxima)} and {len(confirmed_maxima)}")
    active = None
    for m in raw_maxima:
        held = np.maximum(m, np.concatenate(([-np.inf], m[:-1]))) if m.size else m
        active = held if active is None else np.minimum(active, held)
    return np.minimum(active, np.max(np.vstack(confirmed_maxima), axis=0))


def forbidden_row_margin(raw_maxima: Sequence[np.ndarray], confirmed_maxima: Sequence[np.ndarray],
                         cap: np.ndarray) -> np.ndarray:
    """:func:`row_margin` of a row that a forbidding symptom blocks, ``cap`` per block below 0
    where that symptom held throughout the block. There no episode starts; elsewhere an episode
    also starts when the forbidding symptom drops while every required one is still active (each
    one's raw margin above 0 in the block or the one before), with none of them confirming in
    the block: that block counts by the required symptoms' raw maxima alone (review, 2026-12-25:
    the cap alone missed those episodes)."""
    active = row_margin(raw_maxima, [np.full_like(raw_maxima[0], np.inf)] * len(raw_maxima))
    return np.maximum(np.minimum(row_margin(raw_maxima, confirmed_maxima), cap), np.where(cap >= 0, active, -np.inf))


@dataclass(frozen=True)
class RowBound:
    """One row's bound on false decisions per hour, its largest row margin and the blocks whose
    margin was above 0."""

    per_hour: float
    largest: float
    above: int


def row_bound(blocks: np.ndarray, block_seconds: float) -> RowBound:
    """A row's bound from its row margins (one per block of ``block_seconds``): the probability
    per block that the margin is above 0 (:class:`Tail`, the top :data:`ROW_TAIL_FRACTION`),
    times the blocks per hour."""
    tail = fit_tail(blocks, ROW_TAIL_FRACTION)
    return RowBound(tail.probability() * HOUR / block_seconds, tail.largest, int(np.count_nonzero(blocks > 0)))


def combine_rows(parts: list[tuple[float, dict[str, RowBound]]]) -> dict[str, RowBound]:
    """Several profiles' row bounds as one, weighted by their healthy ``seconds``: each profile
    is fitted on its own (a tail fitted over a mixture of profiles is the widest one's, not a
    bound of the mixture)."""
    total = sum(sec for sec, _ in parts)
    out: dict[str, RowBound] = {}
    for lab in parts[0][1] if parts else {}:
        out[lab] = RowBound(sum(sec * rows[lab].per_hour for sec, rows in parts) / total if total else math.nan,
                            max(rows[lab].largest for _, rows in parts), sum(rows[lab].above for _, rows in parts))
    return out


def rows_mtbfa_hours(rows: dict[str, RowBound]) -> float:
    """The design mean time between false decisions: the inverse of the rows' summed bounds."""
    return mtbfa_hours(sum(r.per_hour for r in rows.values()))


def onsets(margin: np.ndarray) -> int:
    """Upcrossings of 0 (a frame above 0 after one that is not, or the first frame above 0)."""
    a = np.asarray(margin) > 0
    return int(a[0]) + int(np.count_nonzero(a[1:] & ~a[:-1])) if a.size else 0


@dataclass(frozen=True)
class Tail:
    """The upper tail of a margin: ``P(x > level) = fraction * exp(-(level - u) / beta)`` above
    the quantile ``u`` (``fraction`` of the ``frames`` values lie above it); ``above_zero`` the
    counted fraction of frames above 0 and ``largest`` the largest value."""

    frames: int
    u: float
    beta: float
    fraction: float
    above_zero: float
    largest: float

    def probability(self) -> float:
        """Per frame, of a margin above 0: counted where the tail's quantile is above 0 (the data
        reach 0 often enough to count), else the exponential extrapolation."""
        if self.frames == 0:
            return 0.0
        if self.u >= 0.0 or self.beta <= 0.0:
            return self.above_zero
        return self.fraction * math.exp(self.u / self.beta)  # exp(-(0 - u) / beta)


def fit_tail(margin: np.ndarray, tail_fraction: float = TAIL_FRACTION) -> Tail:
    """The exponential tail of the finite values of ``margin`` (-inf: no evidence, never above 0,
    counts as a frame); fewer than ``1 / tail_fraction`` finite values are too few for a fit."""
    x = np.asarray(margin, dtype=float)
    n = x.size
    fin = x[np.isfinite(x)]
    above = float(np.count_nonzero(x > 0)) / n if n else 0.0
    largest = float(np.max(x)) if n else -math.inf
    if fin.size * tail_fraction < 1.0:
        return Tail(n, math.inf if above > 0 else -math.inf, 0.0, 0.0, above, largest)
    # the quantile of all frames: a frame without evidence is a frame below any level
    q = 1.0 - tail_fraction * n / fin.size
    u = float(np.quantile(fin, max(q, 0.0)))
    excess = fin[fin > u] - u
    beta = float(np.mean(excess)) if excess.size else 0.0
    return Tail(n, u, beta, excess.size / n, above, largest)


@dataclass
class SymptomRate:
    """One symptom's false confirmations over healthy runs: counted, and the per-frame bound ``p``
    of each confirmation length tried (``frames`` -> pooled tails)."""

    label: str
    rate: float  # frames per second of its statistic
    confirm_frames: int  # the configured confirmation
    seconds: float = 0.0  # healthy time observed
    confirmations: int = 0  # counted false confirmations (the evidence's own, at the configured confirmation)
    active_seconds: float = 0.0  # healthy time the symptom was confirmed
    tails: dict[int, list[Tail]] = field(default_factory=dict)

    def add(self, seconds: float, confirmations: int, tails: dict[int, Tail], active_seconds: float = 0.0) -> None:
        self.seconds += seconds
        self.confirmations += confirmations
        self.active_seconds += active_seconds
        for k, t in tails.items():
            self.tails.setdefault(k, []).append(t)

    def probability(self, frames: int | None = None) -> float:
        """Per frame, pooled over the runs (weighted by their frames)."""
        ts = self.tails.get(self.confirm_frames if frames is None else frames, [])
        n = sum(t.frames for t in ts)
        return sum(t.frames * t.probability() for t in ts) / n if n else math.nan

    def bound_per_hour(self, frames: int | None = None) -> float:
        """Upper bound of false confirmations per hour."""
        return self.probability(frames) * self.rate * HOUR

    def active_share(self) -> float:
        """Share of the healthy time the symptom was confirmed."""
        return self.active_seconds / self.seconds if self.seconds > 0 else math.nan

    def counted_per_hour(self) -> float:
        return self.confirmations / (self.seconds / HOUR) if self.seconds > 0 else math.nan

    def largest(self, frames: int | None = None) -> float:
        ts = self.tails.get(self.confirm_frames if frames is None else frames, [])
        return max((t.largest for t in ts), default=-math.inf)


def mtbfa_hours(per_hour: float) -> float:
    return math.inf if per_hour <= 0 else 1.0 / per_hour


def union_mtbfa_hours(rates: Iterable[SymptomRate], frames: dict[str, int] | None = None) -> float:
    """The design mean time between false decisions: the inverse of the summed bounds (a decision
    needs a confirmed symptom). ``frames``: a confirmation length per label other than the
    configured one."""
    total = 0.0
    for r in rates:
        total += r.bound_per_hour((frames or {}).get(r.label))
    return mtbfa_hours(total)


def shortest_confirmation(rate: SymptomRate, per_hour: float, candidates: Sequence[int]) -> int | None:
    """The fewest frames among ``candidates`` whose bound is at most ``per_hour`` (None: none is)."""
    for k in sorted(candidates):
        p = rate.bound_per_hour(k)
        if math.isfinite(p) and p <= per_hour:
            return k
    return None
