"""Compiled per-sample kernels of the residual generator (numba), one call per sample.

:class:`actuator_parity.generator.ResidualGenerator` keeps readable numpy code as the reference
(``GeneratorOptions(implementation="numpy")``); these kernels do the same arithmetic, element by
element in the same order, so that they agree with it to rounding. The only difference in
order is the matrix-vector product: here each row is summed in window order, BLAS sums in
blocks (measured: about 1e-12 apart on residuals of order 1 to 100 noise units; the spool lane
offsets and fit, which need no product, are bit for bit equal).

What the Python class keeps: counters, the stamp and gap checks (it passes their outcome in),
locks, the design installation and the :class:`~actuator_parity.generator.Sample`. Everything
else of a sample is :func:`process_sample`: resistance slew, finiteness check, voltage correction,
window write, linear and nonlinear rows, recursive statistics, alarm flags, secondary levels, spool lanes,
coil shares and fits, and the residual frame in :func:`~actuator_parity.generator.frame_names` order.

A numba call costs about 0.1 us per argument, so the parameters and the state travel in three
flat arrays (``index`` int64, ``param`` and ``state`` float64) laid out by :class:`Layout`, whose
offsets are stored in the header of ``index`` (one definition for both sides); the design's rows
travel transposed in one matrix (:func:`design_columns`). All arrays are float64 / int64 and
C-contiguous, the signature :func:`warm` compiles into numba's cache at set-up.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from actuator_sim.parameters import COILS

from .design import PRIMARY, SECONDARY
from .linear_model import N_RAW, RAW_ONE

N_FIT = 6  # spool lane fit sums: 1, m, m^2, yS, m*yS, yS^2
FIT_QUANTITIES = 4  # slope, intercept, spread, rms residual
SHARE_FLOOR = 1e-12  # A^2: (1 uA)^2, below any current the coil current sensors resolve (1 mA noise)
# the coil fit's bound on its slope and intercept and its standard deviation while it has too few
# samples to have one: "no information", finite (the fusion refuses a frame with a non-finite
# value or one beyond 1e12)
NO_FIT = 1e6
N_NONLINEAR = len(PRIMARY)  # rows per node of the nonlinear table: the primary relations (a constant: unrolled)

# stamp check made by the caller (ResidualGenerator) before the call
STAMP_OK, STAMP_GAP, STAMP_BACK = 0, 1, 2
# status returned by process_sample: negative when the sample is refused, else flags
NONFINITE, DROPPED, SHORT_FRAME = -1, -2, -3
READY, SATURATED, TRANSIENT = 1, 2, 4

# -- index header: ring state, sizes, then the bounds of every segment ------------------------
POS, FILLED = 0, 1  # ring state of the window buffer (the only state in ``index``)
WINDOW, N_RES, N_LIN, N_LIN_ROWS, N_NODES, N_LEVELS = 2, 3, 4, 5, 6, 7
INDEX_SEGMENTS = ("cols", "lin_pos", "nl_pos", "sec_pos")
PARAM_SEGMENTS = ("r_target", "r_design", "r_step", "gain", "mean_limit", "var_limit", "level_gain")
STATE_SEGMENTS = ("buf", "r_delta", "mean", "var", "level_num", "level_den", "offset", "fit_sums", "fit_line",
                  "transient", "coil_fit_sums", "coil_fit_line")
_IX = 8
_PX = _IX + len(INDEX_SEGMENTS) + 1
_SX = _PX + len(PARAM_SEGMENTS) + 1
HEADER = _SX + len(STATE_SEGMENTS) + 1
IX_COLS, IX_LIN_POS, IX_NL_POS, IX_SEC_POS = (_IX + k for k in range(len(INDEX_SEGMENTS)))
PX_R_TARGET, PX_R_DESIGN, PX_R_STEP, PX_GAIN, PX_MEAN_LIMIT, PX_VAR_LIMIT, PX_LEVEL_GAIN = (
    _PX + k for k in range(len(PARAM_SEGMENTS)))
(SX_BUF, SX_R_DELTA, SX_MEAN, SX_VAR, SX_LEVEL_NUM, SX_LEVEL_DEN, SX_OFFSET, SX_FIT_SUMS,
 SX_FIT_LINE, SX_TRANSIENT, SX_COIL_FIT_SUMS, SX_COIL_FIT_LINE) = (_SX + k for k in range(len(STATE_SEGMENTS)))
# the transient state: the previous sample's coil voltages and LVDT median, samples left to hold,
# and whether there is a previous sample (0 after a start, a gap or a missing sample)
TR_MEDIAN, TR_LEFT, TR_PRIMED = COILS, COILS + 1, COILS + 2
# scalar parameters at the head of ``param``
(P_CORRECT, P_OFFSET_FORGETTING, P_FIT_FORGETTING, P_FIT_RESTART, P_LEVEL_FORGETTING, P_SATURATION,
 P_NODE0, P_NODE_STEP, P_FRICTION_VELOCITY, P_TRANSIENT_VOLTAGE, P_TRANSIENT_SPOOL, P_TRANSIENT_HOLD,
 P_COIL_FIT_FORGETTING, P_COIL_FIT_RESTART, P_COIL_FIT_MIN_COUNT) = range(15)
P_SCALARS = 15

# numpy's floating-point semantics (x/0 is inf or nan, as in the reference, not ZeroDivisionError)
_njit = numba.njit(cache=True, error_model="numpy")


class Layout:
    """Sizes and offsets of the kernel's flat arrays for one generator (fixed by its residual names).

    ``n_residuals`` residuals of which ``n_linear`` are linear rows and the rest nonlinear
    (table) rows; with ``secondary`` the frame holds the secondary fault levels. :meth:`index`,
    :meth:`param` and :meth:`state` allocate the arrays (the header of ``index`` filled in);
    :meth:`view` gives a named segment of one of them."""

    def __init__(self, window: int, n_residuals: int, n_linear: int, secondary: bool) -> None:
        n_levels = len(SECONDARY) if secondary else 0
        if n_residuals - n_linear not in (0, N_NONLINEAR):
            raise ValueError(f"the nonlinear family has {N_NONLINEAR} rows per node, got {n_residuals - n_linear}")
        self.window, self.n_residuals, self.n_linear, self.n_levels = window, n_residuals, n_linear, n_levels
        n = n_residuals
        self.sizes = {
            "cols": 3 * COILS, "lin_pos": n_linear, "nl_pos": n - n_linear, "sec_pos": n_levels,
            "r_target": COILS, "r_design": COILS, "r_step": COILS, "gain": n, "mean_limit": n, "var_limit": n,
            "level_gain": n_levels,
            "buf": 2 * window * N_RAW, "r_delta": COILS, "mean": n, "var": n, "level_num": len(SECONDARY),
            "level_den": len(SECONDARY), "offset": COILS, "fit_sums": N_FIT * COILS, "fit_line": 2 * COILS,
            "transient": COILS + 3, "coil_fit_sums": N_FIT * COILS, "coil_fit_line": 2 * COILS,
        }
        self.slices: dict[str, slice] = {}
        for start, names in ((HEADER, INDEX_SEGMENTS), (P_SCALARS, PARAM_SEGMENTS), (0, STATE_SEGMENTS)):
            for name in names:
                self.slices[name] = slice(start, start + self.sizes[name])
                start += self.sizes[name]
        self.frame_size = 5 * n + n_levels + COILS + FIT_QUANTITIES * COILS + 2 * COILS + FIT_QUANTITIES * COILS

    def index(self) -> np.ndarray:
        """The int64 array: ring state, sizes and segment bounds (header), then the positions."""
        ix = np.zeros(self.slices[INDEX_SEGMENTS[-1]].stop, dtype=np.int64)
        ix[WINDOW], ix[N_RES], ix[N_LIN], ix[N_LEVELS] = self.window, self.n_residuals, self.n_linear, self.n_levels
        for first, names in ((_IX, INDEX_SEGMENTS), (_PX, PARAM_SEGMENTS), (_SX, STATE_SEGMENTS)):
            for k, name in enumerate(names):
                ix[first + k] = self.slices[name].start
            ix[first + len(names)] = self.slices[names[-1]].stop
        return ix

    def param(self) -> np.ndarray:
        """The float64 array of what the design, the options and the thresholds fix (zeros)."""
        return np.zeros(self.slices[PARAM_SEGMENTS[-1]].stop)

    def state(self) -> np.ndarray:
        """The float64 array of what a sample updates (zeros)."""
        return np.zeros(self.slices[STATE_SEGMENTS[-1]].stop)

    def view(self, array: np.ndarray, name: str) -> np.ndarray:
        return array[self.slices[name]]


def design_columns(linear: np.ndarray, table: np.ndarray | None) -> np.ndarray:
    """The design's rows on the raw window, transposed (window*N_RAW, rows), C-contiguous: the
    linear rows first, then the nonlinear table node by node (``table``: nodes x 3 x window*N_RAW)."""
    rows = linear if table is None else np.vstack((linear, table.reshape(-1, table.shape[-1])))
    return np.ascontiguousarray(rows.T, dtype=np.float64)


# -- the pieces ---------------------------------------------------------------------------------
@_njit
def slew_resistances(r_target: np.ndarray, r_design: np.ndarray, r_step: np.ndarray, r_delta: np.ndarray) -> None:
    """Adaptive coupling: ``R - R_design`` approached by at most ``r_step`` per sample."""
    for j in range(COILS):
        r_delta[j] += min(max(r_target[j] - r_design[j] - r_delta[j], -r_step[j]), r_step[j])


@_njit
def correct_previous_voltages(buf: np.ndarray, ring: np.ndarray, raw: np.ndarray, r_delta: np.ndarray) -> None:
    """The voltages of the previous sample in the window, held over the interval that ends now,
    corrected by ``-(R - R_design) * i`` with the currents of this sample ``raw`` (the first-order
    change of eq. 1; why the interval's end: ResidualGenerator.set_resistances). Nothing to
    correct after a restart of the window."""
    if ring[FILLED] == 0:
        return
    w = buf.shape[0] // 2
    prev = (ring[POS] + w - 1) % w
    for j in range(COILS):
        c = r_delta[j] * raw[COILS + j]
        buf[prev, j] -= c
        buf[prev + w, j] -= c


@_njit
def all_finite(raw: np.ndarray) -> bool:
    for v in raw:
        if not math.isfinite(v):
            return False
    return True


@_njit
def write_window(buf: np.ndarray, raw: np.ndarray, ring: np.ndarray) -> int:
    """Write ``raw`` twice into the ``2*window`` row buffer (rows ``pos`` and ``pos + window``) so
    that the newest window is one contiguous slice from the new ``pos``; returns the samples held."""
    w = buf.shape[0] // 2
    pos = ring[POS]
    for c in range(raw.size):
        buf[pos, c] = raw[c]
        buf[pos + w, c] = raw[c]
    ring[POS] = (pos + 1) % w
    ring[FILLED] = min(ring[FILLED] + 1, w)
    return ring[FILLED]


@_njit
def linear_rows(columns: np.ndarray, n_rows: int, z: np.ndarray, out: np.ndarray) -> None:
    """``out[:n_rows] = rows @ z`` for the first ``n_rows`` rows of the transposed design
    ``columns`` (each row summed in window order; the inner loop runs over rows, contiguous)."""
    out[:n_rows] = 0.0
    for j in range(z.size):
        zj = z[j]
        c = columns[j]
        for i in range(n_rows):
            out[i] += c[i] * zj


@_njit
def nonlinear_rows(columns: np.ndarray, first: int, n_nodes: int, node0: float, node_step: float,
                   friction_velocity: float, speed: float, z: np.ndarray, out: np.ndarray) -> None:
    """Residuals of the trajectory linearization (Figs. 6-7): the table of primary designs at
    the nodes ``asinh(v / v_F)``, interpolated linearly at the window's spool speed ``out =
    (1-a) T_k z + a T_k+1 z``. The table's node ``k`` is rows ``first + 3k .. first + 3k + 2``
    of the transposed design ``columns``; ``out`` has 2 * N_NONLINEAR entries, the upper half
    is scratch."""
    q = (math.asinh(speed / friction_velocity) - node0) / node_step
    q = min(max(q, 0.0), n_nodes - 1.000001)
    k = int(q)
    a = q - k
    lo = first + N_NONLINEAR * k
    out[:] = 0.0
    for j in range(z.size):
        zj = z[j]
        c = columns[j]
        for i in range(2 * N_NONLINEAR):
            out[i] += c[lo + i] * zj
    for i in range(N_NONLINEAR):
        out[i] = (1.0 - a) * out[i] + a * out[N_NONLINEAR + i]


@_njit
def update_statistics(r: np.ndarray, gain: np.ndarray, mean: np.ndarray, var: np.ndarray) -> None:
    """Section 4.1, filtering: ``m += (1-l)(r - m)``, ``v += (1-l)((r - m)^2 - v)`` (evaluation.py)."""
    for i in range(r.size):
        mean[i] += gain[i] * (r[i] - mean[i])
        d = r[i] - mean[i]
        var[i] += gain[i] * (d * d - var[i])


@_njit
def alarm_flags(mean: np.ndarray, var: np.ndarray, mean_limit: np.ndarray, var_limit: np.ndarray,
                alarm_mean: np.ndarray, alarm_var: np.ndarray) -> None:
    """``|mean| > mean_limit`` and ``variance > variance_limit``, as 1.0 / 0.0."""
    for i in range(mean.size):
        alarm_mean[i] = 1.0 if abs(mean[i]) > mean_limit[i] else 0.0
        alarm_var[i] = 1.0 if var[i] > var_limit[i] else 0.0


@_njit
def median4(a: float, b: float, c: float, d: float) -> float:
    """The median of four values: the mean of the middle two (the sum less the extremes, halved)."""
    return (a + b + c + d - max(max(a, b), max(c, d)) - min(min(a, b), min(c, d))) * 0.5


@_njit
def transient(raw: np.ndarray, tr: np.ndarray, voltage_jump: float, spool_step: float, hold: float) -> bool:
    """Whether this sample's residuals lie outside the linear model's validity domain: a fast
    transient (actuator_sim.ddv's rule, as the simulator's and the DDV filter's) in this sample
    or in the ``hold - 1`` before it. Fast: a coil voltage that jumped by more than
    ``voltage_jump`` (V) since the last sample, or the LVDTs' median (robust to one faulty lane)
    moved by more than ``spool_step`` (V per sample). ``tr``: the transient state (TR_*)."""
    med = median4(raw[2 * COILS], raw[2 * COILS + 1], raw[2 * COILS + 2], raw[2 * COILS + 3])
    fast = False
    if tr[TR_PRIMED] != 0.0:
        for j in range(COILS):
            if abs(raw[j] - tr[j]) > voltage_jump:
                fast = True
        if abs(med - tr[TR_MEDIAN]) > spool_step:
            fast = True
    for j in range(COILS):
        tr[j] = raw[j]
    tr[TR_MEDIAN] = med
    tr[TR_PRIMED] = 1.0
    if fast:
        tr[TR_LEFT] = hold
    if tr[TR_LEFT] > 0.0:
        tr[TR_LEFT] -= 1.0
        return True
    return False


@_njit
def secondary_levels(r: np.ndarray, sens: np.ndarray, sec_pos: np.ndarray, mean: np.ndarray,
                     level_gain: np.ndarray, forgetting: float, num: np.ndarray, den: np.ndarray,
                     level: np.ndarray, update: bool) -> None:
    """Secondary fault levels (Fig. 5): f_R and f_d by recursive least squares of the residual on
    its online sensitivity ``sens``, the additive faults' from the filtered mean over the gain.
    ``update`` False (a transient): the regression holds, the levels are read from it."""
    for k in range(2):
        if update:
            rs = r[sec_pos[k]]
            num[k] = forgetting * num[k] + rs * sens[k]
            den[k] = forgetting * den[k] + sens[k] * sens[k]
        level[k] = num[k] / max(den[k], 1e-300)
    for k in range(2, level.size):
        level[k] = mean[sec_pos[k]] / level_gain[k]


@_njit
def _median3(a: float, b: float, c: float) -> float:
    return max(min(a, b), min(max(a, b), c))


@_njit
def _accumulate_fit(sums: np.ndarray, j: int, forgetting: float, m: float, y: float) -> None:
    """Lane j's weighted sums of 1, m, m^2, y, m*y, y^2 of a recursive line fit of y on m."""
    sums[0, j] = sums[0, j] * forgetting + 1.0
    sums[1, j] = sums[1, j] * forgetting + m
    sums[2, j] = sums[2, j] * forgetting + m * m
    sums[3, j] = sums[3, j] * forgetting + y
    sums[4, j] = sums[4, j] * forgetting + m * y
    sums[5, j] = sums[5, j] * forgetting + y * y


@_njit
def spool_lanes(ys: np.ndarray, offset: np.ndarray, sums: np.ndarray, line: np.ndarray,
                offset_forgetting: float, fit_forgetting: float, fit_restart: float, fit: np.ndarray) -> None:
    """Hardware redundancy of the four LVDTs: per lane ``yS_j - median(other lanes)`` filtered
    (``offset``), and the recursive line fit ``yS_j = slope * median + intercept`` (``sums``: the
    weighted sums of 1, m, m^2, yS, m*yS, yS^2 by lane, (6, 4); ``line``: last slope and
    intercept, (2, 4)); a lane off its line by more than ``fit_restart`` restarts its fit.
    ``fit`` (4, 4): slope, intercept, spread of the others' median, rms residual."""
    lam = offset_forgetting
    for j in range(COILS):
        a, b, c = ys[(j + 1) % COILS], ys[(j + 2) % COILS], ys[(j + 3) % COILS]
        m = _median3(a, b, c)
        offset[j] = lam * offset[j] + (1.0 - lam) * (ys[j] - m)
        if sums[0, j] > 20.0 and abs(ys[j] - line[0, j] * m - line[1, j]) > fit_restart:
            sums[:, j] = 0.0
        y = ys[j]
        _accumulate_fit(sums, j, fit_forgetting, m, y)
        n = max(sums[0, j], 1e-300)
        sm, smm, sy, smy, syy = sums[1, j], sums[2, j], sums[3, j], sums[4, j], sums[5, j]
        var = max(n * smm - sm * sm, 1e-300)
        slope = (n * smy - sm * sy) / var
        icpt = (sy - slope * sm) / n
        sse = syy - 2.0 * (slope * smy + icpt * sy) + slope * slope * smm + 2.0 * slope * icpt * sm + icpt * icpt * n
        line[0, j] = slope
        line[1, j] = icpt
        fit[0, j] = slope
        fit[1, j] = icpt
        fit[2, j] = math.sqrt(var) / n
        fit[3, j] = math.sqrt(max(sse, 0.0) / n)


@_njit
def coil_shares(currents: np.ndarray, share: np.ndarray, others: np.ndarray) -> None:
    """Hardware redundancy of the four coils, which one voltage drives: per lane ``others``, the
    median of the other lanes' currents (A), and ``share = i_j / others``, lane j's current as a
    share of theirs (about R_others / R_j: 1 for healthy coils, 0 for an open coil). One sample,
    no memory: an open coil's current is gone within a sample of the break. Finite always (the
    fusion refuses a frame with a non-finite value): ``i_j m / max(m^2, SHARE_FLOOR)``, which is
    ``i_j / m`` for any current the sensors resolve and 0 where the others carry exactly none (a
    quantized sensor at rest)."""
    for j in range(COILS):
        m = _median3(currents[(j + 1) % COILS], currents[(j + 2) % COILS], currents[(j + 3) % COILS])
        others[j] = m
        share[j] = currents[j] * m / max(m * m, SHARE_FLOOR)


@_njit
def coil_fits(currents: np.ndarray, others: np.ndarray, sums: np.ndarray, line: np.ndarray, forgetting: float,
              restart: float, min_count: float, fit: np.ndarray) -> None:
    """Hardware redundancy of the four coils over time: per lane the recursive line fit
    ``i_j = slope * m + intercept`` against ``m = others[j]``, the median of the other lanes'
    currents as :func:`coil_shares` wrote it (``sums``: the weighted sums of 1, m, m^2, i_j,
    m*i_j, i_j^2 by lane, (6, 4); ``line``: the last slope and intercept, (2, 4)); a lane off
    its line by more than ``restart`` (A) restarts its fit, so that it describes the lane after
    a fault's onset. ``fit`` (4, 4): slope, intercept (A), and their standard deviations from
    the fit's residual (``NO_FIT`` until the fit holds ``min_count`` samples' weight). A
    resistance change moves the slope (R_others / R_j), an additive voltage or current-sensor
    offset the intercept."""
    lam = forgetting
    for j in range(COILS):
        m = others[j]
        y = currents[j]
        if sums[0, j] > min_count and abs(y - line[0, j] * m - line[1, j]) > restart:
            sums[:, j] = 0.0
        _accumulate_fit(sums, j, lam, m, y)
        n = sums[0, j]
        sm, smm, sy, smy, syy = sums[1, j], sums[2, j], sums[3, j], sums[4, j], sums[5, j]
        var = max(n * smm - sm * sm, 1e-300)
        slope = min(max((n * smy - sm * sy) / var, -NO_FIT), NO_FIT)
        icpt = min(max((sy - slope * sm) / n, -NO_FIT), NO_FIT)
        line[0, j] = slope
        line[1, j] = icpt
        slope_sd = icpt_sd = NO_FIT
        if n >= min_count:
            sse = (syy - 2.0 * (slope * smy + icpt * sy) + slope * slope * smm + 2.0 * slope * icpt * sm
                   + icpt * icpt * n)
            s2 = max(sse, 0.0) / (n - 2.0)
            slope_sd = min(math.sqrt(s2 * n / var), NO_FIT)
            icpt_sd = min(math.sqrt(s2 * (1.0 / n + sm * sm / (n * var))), NO_FIT)
        fit[0, j] = slope
        fit[1, j] = icpt
        fit[2, j] = slope_sd
        fit[3, j] = icpt_sd


# -- one sample --------------------------------------------------------------------------------
@_njit
def _seg(a: np.ndarray, index: np.ndarray, k: int) -> np.ndarray:
    return a[index[k]:index[k + 1]]


@_njit
def process_sample(values: np.ndarray, stamp_check: int, columns: np.ndarray, index: np.ndarray,
                   param: np.ndarray, state: np.ndarray, frame: np.ndarray) -> int:
    """One measurement frame ``values`` through the generator (see the module docstring).

    ``stamp_check``: STAMP_OK, STAMP_GAP (the window restarts) or STAMP_BACK (dropped). Returns
    SHORT_FRAME (fewer values than the channel positions need: nothing done), NONFINITE or
    DROPPED (nothing but the voltage correction's slew advanced), else READY when
    ``frame`` holds the residual frame (raw, mean, var, alarm_mean, alarm_var per residual; the
    secondary levels; spool offsets; spool fit; coil shares and the others' currents; coil fits), or-ed with
    SATURATED when an LVDT is beyond the saturation level."""
    cols = _seg(index, index, IX_COLS)
    raw = np.empty(cols.size)
    for c in range(cols.size):
        if cols[c] >= values.size:
            return SHORT_FRAME
        raw[c] = values[cols[c]]
    correct = param[P_CORRECT] != 0.0
    if correct:
        slew_resistances(_seg(param, index, PX_R_TARGET), _seg(param, index, PX_R_DESIGN),
                         _seg(param, index, PX_R_STEP), _seg(state, index, SX_R_DELTA))
    tr = _seg(state, index, SX_TRANSIENT)
    if not all_finite(raw):
        index[FILLED] = 0  # a missing sample: the window restarts
        tr[TR_PRIMED] = 0.0
        return NONFINITE
    if stamp_check == STAMP_BACK:
        return DROPPED
    if stamp_check == STAMP_GAP:
        index[FILLED] = 0
        tr[TR_PRIMED] = 0.0
    status = 0
    for j in range(2 * COILS, 3 * COILS):
        if abs(raw[j]) > param[P_SATURATION]:
            status = SATURATED
    if transient(raw, tr, param[P_TRANSIENT_VOLTAGE], param[P_TRANSIENT_SPOOL], param[P_TRANSIENT_HOLD]):
        status |= TRANSIENT
    w = index[WINDOW]
    buf = _seg(state, index, SX_BUF).reshape((2 * w, N_RAW))
    if correct:
        correct_previous_voltages(buf, index, raw, _seg(state, index, SX_R_DELTA))
    if write_window(buf[:, :RAW_ONE], raw, index) < w:
        return status
    pos = index[POS]
    z = _seg(state, index, SX_BUF)[pos * N_RAW:(pos + w) * N_RAW]
    n, n_lin, n_lin_rows = index[N_RES], index[N_LIN], index[N_LIN_ROWS]
    lin = np.empty(n_lin_rows)
    linear_rows(columns, n_lin_rows, z, lin)
    r = frame[0:5 * n:5]
    lin_pos = _seg(index, index, IX_LIN_POS)
    for k in range(n_lin):
        r[lin_pos[k]] = lin[k]
    nl_pos = _seg(index, index, IX_NL_POS)
    if nl_pos.size > 0:
        nl = np.empty(2 * N_NONLINEAR)
        nonlinear_rows(columns, n_lin_rows, index[N_NODES], param[P_NODE0], param[P_NODE_STEP],
                       param[P_FRICTION_VELOCITY], lin[n_lin_rows - 1], z, nl)
        for k in range(nl_pos.size):
            r[nl_pos[k]] = nl[k]
    mean, var = _seg(state, index, SX_MEAN), _seg(state, index, SX_VAR)
    valid = (status & TRANSIENT) == 0
    if valid:  # a transient's residuals are not the model's: the statistics hold through it
        update_statistics(r, _seg(param, index, PX_GAIN), mean, var)
    frame[1:5 * n:5] = mean
    frame[2:5 * n:5] = var
    alarm_flags(mean, var, _seg(param, index, PX_MEAN_LIMIT), _seg(param, index, PX_VAR_LIMIT),
                frame[3:5 * n:5], frame[4:5 * n:5])
    k = 5 * n
    n_levels = index[N_LEVELS]
    if n_levels > 0:
        secondary_levels(r, lin[n_lin:n_lin + 2], _seg(index, index, IX_SEC_POS), mean,
                         _seg(param, index, PX_LEVEL_GAIN), param[P_LEVEL_FORGETTING],
                         _seg(state, index, SX_LEVEL_NUM), _seg(state, index, SX_LEVEL_DEN), frame[k:k + n_levels],
                         valid)
        k += n_levels
    offset = _seg(state, index, SX_OFFSET)
    spool_lanes(raw[2 * COILS:3 * COILS], offset, _seg(state, index, SX_FIT_SUMS).reshape((N_FIT, COILS)),
                _seg(state, index, SX_FIT_LINE).reshape((2, COILS)), param[P_OFFSET_FORGETTING],
                param[P_FIT_FORGETTING], param[P_FIT_RESTART],
                frame[k + COILS:k + COILS + FIT_QUANTITIES * COILS].reshape((FIT_QUANTITIES, COILS)))
    frame[k:k + COILS] = offset
    k += COILS + FIT_QUANTITIES * COILS
    coil_shares(raw[COILS:2 * COILS], frame[k:k + COILS], frame[k + COILS:k + 2 * COILS])
    k += 2 * COILS
    coil_fits(raw[COILS:2 * COILS], frame[k - COILS:k],  # the others' medians coil_shares wrote
              _seg(state, index, SX_COIL_FIT_SUMS).reshape((N_FIT, COILS)),
              _seg(state, index, SX_COIL_FIT_LINE).reshape((2, COILS)), param[P_COIL_FIT_FORGETTING],
              param[P_COIL_FIT_RESTART], param[P_COIL_FIT_MIN_COUNT],
              frame[k:k + FIT_QUANTITIES * COILS].reshape((FIT_QUANTITIES, COILS)))
    return status | READY


def warm() -> None:
    """Compile every kernel once (into numba's cache, ``NUMBA_CACHE_DIR``) on small inputs of the
    run-time types: float64 C-contiguous arrays, int64 indices and counts."""
    rng = np.random.default_rng(0)
    window, n_lin = 2, 6
    n = n_lin + N_NONLINEAR
    lay = Layout(window, n, n_lin, secondary=True)
    index, param, state = lay.index(), lay.param(), lay.state()
    index[N_LIN_ROWS], index[N_NODES] = n_lin + 3, 2
    lay.view(index, "cols")[:] = np.arange(3 * COILS)
    lay.view(index, "lin_pos")[:] = np.arange(n_lin)
    lay.view(index, "nl_pos")[:] = np.arange(n_lin, n)
    lay.view(index, "sec_pos")[:] = np.arange(len(SECONDARY))
    param[P_CORRECT] = 1.0
    param[[P_OFFSET_FORGETTING, P_FIT_FORGETTING, P_LEVEL_FORGETTING, P_COIL_FIT_FORGETTING]] = 0.99
    param[[P_COIL_FIT_RESTART, P_COIL_FIT_MIN_COUNT]] = 0.02, 30.0
    param[[P_FIT_RESTART, P_SATURATION, P_NODE_STEP, P_FRICTION_VELOCITY]] = 1.0
    param[[P_TRANSIENT_VOLTAGE, P_TRANSIENT_SPOOL, P_TRANSIENT_HOLD]] = 2.0, 0.2, 10.0
    lay.view(param, "r_target")[:] = lay.view(param, "r_design")[:] = 10.0
    lay.view(param, "gain")[:] = 0.01
    lay.view(param, "mean_limit")[:] = lay.view(param, "var_limit")[:] = np.inf
    lay.view(param, "level_gain")[:] = 1.0
    lay.view(state, "fit_line")[:COILS] = 1.0
    lay.view(state, "coil_fit_line")[:COILS] = 1.0
    lay.view(state, "buf").reshape(2 * window, N_RAW)[:, RAW_ONE] = 1.0
    columns = design_columns(rng.normal(size=(n_lin + 3, window * N_RAW)),
                             rng.normal(size=(2, N_NONLINEAR, window * N_RAW)))
    frame = np.empty(lay.frame_size)
    values = rng.normal(size=3 * COILS + 1)
    for check in (STAMP_OK, STAMP_GAP, STAMP_OK, STAMP_BACK):
        process_sample(values, check, columns, index, param, state, frame)
    # the pieces, called on their own (their cache entries; process_sample has its own copies)
    raw, four, out = values[:3 * COILS].copy(), np.ones(COILS), np.empty(n)
    slew_resistances(four, four, four, np.zeros(COILS))
    correct_previous_voltages(np.zeros((2 * window, N_RAW)), np.ones(2, dtype=np.int64), raw, np.zeros(COILS))
    all_finite(raw)
    write_window(np.zeros((2 * window, 3 * COILS)), raw, np.zeros(2, dtype=np.int64))
    z = rng.normal(size=window * N_RAW)
    linear_rows(columns, n_lin, z, out)
    nonlinear_rows(columns, n_lin + 3, 2, 0.0, 1.0, 1.0, 0.5, z, np.empty(2 * N_NONLINEAR))
    update_statistics(out, np.full(n, 0.01), np.zeros(n), np.zeros(n))
    alarm_flags(out, out, np.ones(n), np.ones(n), np.empty(n), np.empty(n))
    levels = len(SECONDARY)
    secondary_levels(out, four, np.arange(levels, dtype=np.int64), out, np.ones(levels), 0.99, np.zeros(levels),
                     np.zeros(levels), np.empty(levels), True)
    median4(1.0, 2.0, 3.0, 4.0)
    transient(raw, np.zeros(COILS + 3), 2.0, 0.2, 10.0)
    spool_lanes(raw[8:], np.zeros(COILS), np.zeros((N_FIT, COILS)), np.zeros((2, COILS)), 0.99, 0.99, 0.25,
                np.empty((FIT_QUANTITIES, COILS)))
    coil_shares(raw[4:8], np.empty(COILS), np.empty(COILS))
    coil_fits(raw[4:8], np.ones(COILS), np.zeros((N_FIT, COILS)), np.zeros((2, COILS)), 0.99, 0.02, 30.0,
              np.empty((FIT_QUANTITIES, COILS)))
