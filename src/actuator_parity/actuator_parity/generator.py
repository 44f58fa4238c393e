"""The on-board residual generator: raw samples in, residuals, statistics and alarms out.

One :class:`ResidualGenerator` runs every enabled family on each sample of the DDV channels. The
raw window is kept twice in a buffer of ``2*window`` rows, so the newest ``window`` samples are
always one contiguous slice and a sample costs one matrix-vector product (all linear rows) plus
the interpolated nonlinear rows. Bad input never reaches the statistics: non-finite samples are
rejected and counted, stamps that do not advance are dropped and counted, and a gap (missing
samples) restarts the window, so that no residual is computed across it.

Two implementations of the per-sample work (``GeneratorOptions.implementation``): ``"compiled"``
(default), one call of the numba kernel :func:`actuator_parity.kernels.process_sample` per
sample, and ``"numpy"``, the readable reference below that the kernels are tested against
(tests/actuator_parity/test_kernels.py). Both keep their state in the same flat arrays
(:class:`actuator_parity.kernels.Layout`), viewed here under the reference's names.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from actuator_sim import ddv
from actuator_sim.channels import COIL_CURRENTS, COIL_VOLTAGES, SPOOL_SENSORS
from actuator_sim.parameters import COILS, DDV

from . import kernels
from .design import FAMILIES, SECONDARY, Design
from .evaluation import RecursiveStatistics, Threshold
from .kernels import DROPPED, NONFINITE, READY, SATURATED, SHORT_FRAME, STAMP_BACK, STAMP_GAP, STAMP_OK, process_sample
from .linear_model import N_RAW, RAW_ONE

IMPLEMENTATIONS = ("compiled", "numpy")
COIL_FIT_QUANTITIES = ("slope", "intercept", "slope_sd", "intercept_sd")  # the coil_fit.<q>.<j> channels
_SAMPLE_FIELDS = ("raw", "mean", "var", "alarm_mean", "alarm_var", "level", "spool_offset", "spool_fit", "coil_share",
                  "coil_others", "coil_fit")


@dataclass
class Counters:
    accepted: int = 0
    rejected_nonfinite: int = 0
    dropped_stamps: int = 0
    gaps: int = 0
    redesigns: int = 0
    saturated: int = 0
    invalid_statistics: int = 0  # restarts of the statistics found not finite (guard_statistics)
    transient: int = 0  # samples the statistics held through (a fast transient, GeneratorOptions.transient_hold)


# accepted samples between two checks that the recursive statistics are finite: a cost of some
# 3 us per check, so 3 ns per sample; a statistic gone non-finite is restarted within 1 s at 1 kHz
STATISTICS_CHECK_EVERY = 1000


@dataclass(slots=True)
class Sample:
    """Residuals of one sample (vectors over :attr:`ResidualGenerator.names`).

    The compiled generator builds it from the residual frame its kernel wrote (:attr:`frame`,
    :func:`frame_names` order, see :meth:`of_frame`): the fields are then views of that frame,
    made on first access; the numpy reference builds it from the fields (``frame`` None)."""

    stamp_ns: int
    raw: np.ndarray
    mean: np.ndarray
    var: np.ndarray
    alarm_mean: np.ndarray
    alarm_var: np.ndarray
    level: np.ndarray  # secondary fault levels (LEVEL_UNITS)
    spool_offset: np.ndarray  # V, per lane: filtered yS_j - median of the other lanes (hardware redundancy)
    # per lane (4, 4): slope, intercept (V), spread of the others' median (V) and rms residual (V) of
    # the line fit of yS_j against the others' median
    spool_fit: np.ndarray
    # per lane: i_j as a share of the other lanes' median current (about 1 healthy, 0 for an open
    # coil), and that median (A)
    coil_share: np.ndarray
    coil_others: np.ndarray
    # per lane (4, 4): slope, intercept (A) and their standard deviations of the line fit of i_j
    # against the others' median current (kernels.coil_fits)
    coil_fit: np.ndarray
    frame: np.ndarray | None = None  # the /parity/residuals values, when the generator wrote them
    # (number of residuals, of secondary levels) of ``frame`` while the fields are not read from it yet
    _layout: tuple[int, int] | None = field(default=None, init=False, repr=False, compare=False)

    @classmethod
    def of_frame(cls, stamp_ns: int, frame: np.ndarray, layout: tuple[int, int]) -> Sample:
        """A sample whose fields are read from ``frame`` when first used (``layout``: number of
        residuals and of secondary levels); costs an object, not nine arrays."""
        s = _new(cls)
        s.stamp_ns, s.frame, s._layout = stamp_ns, frame, layout
        return s

    def __getattr__(self, name: str) -> np.ndarray:  # only reached for the unset fields of an of_frame sample
        if name not in _SAMPLE_FIELDS or self._layout is None:
            raise AttributeError(name)
        frame, (n, n_levels) = self.frame, self._layout
        per = frame[:5 * n].reshape(n, 5)
        k = 5 * n + n_levels
        self.raw, self.mean, self.var = per[:, 0], per[:, 1], per[:, 2]
        self.alarm_mean, self.alarm_var = per[:, 3] != 0.0, per[:, 4] != 0.0
        self.level, self.spool_offset = frame[5 * n:k], frame[k:k + 4]
        self.spool_fit = frame[k + 4:k + 20].reshape(4, 4)
        self.coil_share, self.coil_others = frame[k + 20:k + 24], frame[k + 24:k + 28]
        self.coil_fit = frame[k + 28:k + 44].reshape(4, 4)
        self._layout = None
        return getattr(self, name)


_new = object.__new__


def _check_implementation(name: str) -> None:
    if name not in IMPLEMENTATIONS:
        raise ValueError(f"implementation: must be one of {', '.join(IMPLEMENTATIONS)}, got {name!r}")


@dataclass
class GeneratorOptions:
    families: tuple[str, ...] = FAMILIES
    forgetting: dict[str, float] = field(default_factory=lambda: {
        "primary": 0.99, "secondary": 0.95, "nonlinear": 0.99, "set_of_models": 0.99})
    level_forgetting: float = 0.9995  # 2 s memory of the fault-level regression
    offset_forgetting: float = 0.99  # 0.1 s memory of the spool lane offsets
    fit_forgetting: float = 0.995  # 0.2 s memory of the spool lane line fit (scale and stuck sensors)
    fit_restart: float = 0.25  # V: a lane that leaves its fitted line by this much restarts its fit (a step)
    # the coil current fits (kernels.coil_fits): 0.1 s memory; restarted by a jump of 20 mA (20 sd
    # of the current sensors' noise: a fault's onset); standard deviations once the fit holds
    # 30 samples' weight (fewer make the residual's variance, and the test, meaningless)
    coil_fit_forgetting: float = 0.99
    coil_fit_restart: float = 0.02
    coil_fit_min_count: float = 30.0
    # adaptive coupling between re-designs: the coil voltages are corrected for the difference
    # between the EKF's coil resistances and the design's, approached at most this fast
    resistance_slew: float = 0.02  # relative R per second (coil heating is about 0.3 %/s at most)
    redesign_threshold: float = 0.05  # relative R difference beyond which a re-design is advised (0: always)
    sample_time: float = 1.0e-3
    gap_factor: float = 1.5  # a stamp step above gap_factor*Ts is a gap
    saturation: float = 9.95  # V: LVDT signals beyond are counted as saturated
    # The linear parity relations hold for the slow dynamics the design linearizes; a fast transient
    # (actuator_sim.ddv's rule, the one the simulator and the DDV filter refine: a coil voltage
    # jump above ddv.FAST_VOLTAGE_JUMP, the spool faster than ddv.FAST_SPOOL_SPEED, here from the
    # LVDTs' median) is outside it: under 5 mm ram steps its residuals reached 600 alarm limits
    # and kept every parity symptom confirmed through healthy step runs (fdi_false_alarms). The
    # statistics and the fault levels hold through such a sample and the ``transient_hold``
    # windows after it (its samples are in the windows that follow; the electrical and 170 Hz
    # spool modes ring for some ms): one window left the statistics at up to 1.08 limits under
    # 3 mm steps every 0.5 s, two windows at 0.85 (docs/parity.md). 0: never held.
    transient_hold: float = 2.0  # windows
    transient_voltage_jump: float = ddv.FAST_VOLTAGE_JUMP  # V between two samples
    transient_spool_speed: float = ddv.FAST_SPOOL_SPEED  # m/s, of the LVDTs' median over their scale factor
    # A re-design changes the relations, so the statistics of the old design's residuals do not
    # continue into the new one's. The new design first runs beside the old one (a shadow
    # generator on the same samples) for this many time constants 1/(1 - forgetting) of the
    # slowest statistic, then its window, voltage correction and statistics take over: what
    # remains of its start is forgetting**(warm-up) = exp(-5) = 0.7 % of the start's value. The
    # hold this replaced froze the statistics through 2 windows and spliced them onto the new
    # residuals: a re-design to the very same design, at each sample of a healthy pilot minute
    # (seed 77), took primary.yx_independent to 1.75 limits and secondary.f_R to 1.32 at the worst
    # sample (0.75 and 0.66 without a re-design); a restart of the statistics at the install to
    # 1.20 and 1.09, because a window relation's mean has a boundary term a start does not cancel
    # (docs/parity.md "Re-design").
    redesign_warmup: float = 5.0  # time constants of the slowest statistic
    # "compiled": the numba kernels (actuator_parity.kernels); "numpy": the reference implementation
    implementation: str = "compiled"

    def __post_init__(self) -> None:
        _check_implementation(self.implementation)


# the coil resistances R_C1..R_C4 and the LVDT scale factors in a DDV parameter vector (Design.parameters)
COIL_RESISTANCES = slice(DDV.idx("coil_resistance_1"), DDV.idx("coil_resistance_1") + COILS)
SENSOR_SCALES = slice(DDV.idx("sensor_scale_1"), DDV.idx("sensor_scale_1") + COILS)


def channel_indices(names: Sequence[str]) -> np.ndarray:
    """Positions of the raw DDV channels (U, i, yS) in a measurement frame, by name."""
    idx = {n: k for k, n in enumerate(names)}
    wanted = COIL_VOLTAGES + COIL_CURRENTS + SPOOL_SENSORS
    missing = [n for n in wanted if n not in idx]
    if missing:
        raise ValueError(f"measurement frame lacks channel(s) {', '.join(missing)}")
    return np.array([idx[n] for n in wanted])


class ResidualGenerator:
    def __init__(self, design: Design, thresholds: dict[str, Threshold] | None = None,
                 options: GeneratorOptions | None = None) -> None:
        self.options = o = options or GeneratorOptions()
        unknown = set(o.families) - set(FAMILIES)
        if unknown or not o.families:
            raise ValueError(f"unknown or no residual families {sorted(unknown)}; known: {', '.join(FAMILIES)}")
        _check_implementation(o.implementation)
        self._compiled = o.implementation == "compiled"
        self.families = tuple(f for f in FAMILIES if f in o.families)
        self.names: tuple[str, ...] = tuple(f"{f}.{n}" for f in self.families for n in design.names[f])
        self.family_of = np.array([f for f in self.families for _ in design.names[f]])
        lam = np.array([o.forgetting[f] for f in self.family_of])
        self.stats = RecursiveStatistics(lam)
        self.warmup_samples = math.ceil(o.redesign_warmup / (1.0 - float(np.max(lam))))
        self.counters = Counters()
        self._lock = threading.Lock()
        self._pending: Design | None = None
        self._shadow: ResidualGenerator | None = None  # a re-design warming up (request_redesign)
        self._shadow_fed = 0
        self.window = design.window
        # parameters and state in the kernel's flat arrays; the attributes below are views of them
        n_nonlinear = len(design.names["nonlinear"]) if "nonlinear" in self.families else 0
        self._layout = lay = kernels.Layout(self.window, len(self.names), len(self.names) - n_nonlinear,
                                            "secondary" in self.families)
        self._index, self._param, self._state = lay.index(), lay.param(), lay.state()
        self._frame_layout = (len(self.names), lay.n_levels)
        self._frame = np.empty(lay.frame_size)  # the next sample's residual frame (compiled)
        self.stats.mean, self.stats.var = lay.view(self._state, "mean"), lay.view(self._state, "var")
        lay.view(self._param, "gain")[:] = self.stats.gain
        self.mean_limit = lay.view(self._param, "mean_limit")
        self.var_limit = lay.view(self._param, "var_limit")
        self._r_delta = lay.view(self._state, "r_delta")  # correction in use: plant minus design resistance (ohm)
        self._install(design)
        self.set_thresholds(thresholds or {})
        self._buf = lay.view(self._state, "buf").reshape(2 * self.window, N_RAW)
        self._buf[:, RAW_ONE] = 1.0
        self._pos = 0
        self._filled = 0
        self._last_stamp: int | None = None
        self._gap_ns = o.gap_factor * o.sample_time * 1e9
        self._frame_names: tuple[str, ...] | None = None
        self._cols = np.zeros(0, dtype=int)
        self._offset = lay.view(self._state, "offset")
        self._r_target: np.ndarray | None = None  # coil resistances of the plant (EKF, via the fusion)
        self._aligned = False  # a model has been applied since the start (set_resistances)
        # weighted sums of 1, m, m^2, yS, m*yS, yS^2 per lane (m: others' median)
        self._fit_sums = lay.view(self._state, "fit_sums").reshape(kernels.N_FIT, COILS)
        self._fit_term = np.ones((6, 4))
        self._fit_line = lay.view(self._state, "fit_line").reshape(2, COILS)  # last slope and intercept
        self._fit_line[0] = 1.0
        self._level_num = lay.view(self._state, "level_num")
        self._level_den = lay.view(self._state, "level_den")
        self._transient = lay.view(self._state, "transient")  # kernels.TR_* (shared by both paths)
        self._coil_fit_sums = lay.view(self._state, "coil_fit_sums").reshape(kernels.N_FIT, COILS)
        self._coil_fit_line = lay.view(self._state, "coil_fit_line").reshape(2, COILS)
        self._coil_fit_line[0] = 1.0

    # -- design and thresholds ------------------------------------------------------------
    def _install(self, d: Design) -> None:
        newest = slice((d.window - 1) * N_RAW, (d.window - 1) * N_RAW + COILS)
        if np.any(d.linear[:, newest]) or np.any(d.nonlinear_table[..., newest]):
            # the voltage correction completes a sample's voltages at the next sample
            raise ValueError("design: a relation uses the newest sample's coil voltages (direct feed-through); "
                             "the resistance correction needs them unused")
        self._r_design = d.parameters[COIL_RESISTANCES].copy()
        self._r_step = self.options.resistance_slew * self.options.sample_time * self._r_design  # per sample
        rows = [np.arange(d.linear.shape[0])[d.linear_slices[f]] for f in self.families if f != "nonlinear"]
        self.design = d
        self._lin_rows = np.concatenate(rows + [np.arange(d.sensitivity_rows.start, d.sensitivity_rows.stop),
                                                [d.speed_row]]).astype(int)
        self._lin = np.ascontiguousarray(d.linear[self._lin_rows])
        self._n_lin = sum(len(r) for r in rows)
        pos = 0
        lin_pos, nl_pos = [], []
        for f in self.families:
            k = len(d.names[f])
            (nl_pos if f == "nonlinear" else lin_pos).extend(range(pos, pos + k))
            pos += k
        self._lin_pos = np.array(lin_pos, dtype=int)
        self._nl_pos = np.array(nl_pos, dtype=int)
        self._sec_pos = np.array([self.names.index(f"secondary.{n}") for n in SECONDARY], dtype=int) \
            if "secondary" in self.families else np.zeros(0, dtype=int)
        self._nl = d.nonlinear_table if "nonlinear" in self.families else None
        self._node0 = float(d.nonlinear_nodes[0])
        self._node_step = float(d.nonlinear_nodes[1] - d.nonlinear_nodes[0])
        self._vf = d.friction_velocity
        self._pack(d)

    def _pack(self, d: Design) -> None:
        """The installed design and the options in the kernel's ``index``, ``param`` and columns."""
        lay, ix, par, o = self._layout, self._index, self._param, self.options
        self._columns = kernels.design_columns(self._lin, self._nl)
        ix[kernels.N_LIN_ROWS] = len(self._lin_rows)
        ix[kernels.N_NODES] = 0 if self._nl is None else self._nl.shape[0]
        lay.view(ix, "lin_pos")[:] = self._lin_pos
        lay.view(ix, "nl_pos")[:] = self._nl_pos
        lay.view(ix, "sec_pos")[:] = self._sec_pos
        lay.view(par, "r_design")[:] = self._r_design
        lay.view(par, "r_step")[:] = self._r_step
        lay.view(par, "level_gain")[:] = d.level_gain[:lay.n_levels]
        par[kernels.P_OFFSET_FORGETTING] = o.offset_forgetting
        par[kernels.P_FIT_FORGETTING] = o.fit_forgetting
        par[kernels.P_FIT_RESTART] = o.fit_restart
        par[kernels.P_LEVEL_FORGETTING] = o.level_forgetting
        par[kernels.P_COIL_FIT_FORGETTING] = o.coil_fit_forgetting
        par[kernels.P_COIL_FIT_RESTART] = o.coil_fit_restart
        par[kernels.P_COIL_FIT_MIN_COUNT] = o.coil_fit_min_count
        par[kernels.P_SATURATION] = o.saturation
        par[kernels.P_NODE0] = self._node0
        par[kernels.P_NODE_STEP] = self._node_step
        par[kernels.P_FRICTION_VELOCITY] = self._vf
        par[kernels.P_TRANSIENT_VOLTAGE] = o.transient_voltage_jump
        scale = float(np.mean(np.abs(d.parameters[SENSOR_SCALES])))  # V/m of the design's LVDTs
        par[kernels.P_TRANSIENT_SPOOL] = o.transient_spool_speed * scale * o.sample_time  # V per sample
        par[kernels.P_TRANSIENT_HOLD] = float(round(o.transient_hold * self.window))

    def set_thresholds(self, thresholds: dict[str, Threshold]) -> None:
        """Alarm limits by residual name (``family.residual``); residuals without one never alarm."""
        unknown = set(thresholds) - set(self.names)
        if unknown:
            raise ValueError(f"thresholds for unknown residual(s) {sorted(unknown)}")
        self.mean_limit[:] = [thresholds[n].mean_limit if n in thresholds else math.inf for n in self.names]
        self.var_limit[:] = [thresholds[n].variance_limit if n in thresholds else math.inf for n in self.names]

    def request_redesign(self, design: Design) -> None:
        """Change over to ``design`` (thread safe): from the next sample it runs beside the
        installed one for :attr:`warmup_samples`, then takes over between two samples with the
        window, voltage correction and statistics it built on the same samples
        (``GeneratorOptions.redesign_warmup``); counted in ``counters.redesigns`` then. A newer
        request restarts the change-over with its design."""
        if design.window != self.design.window:
            raise ValueError(f"a redesign must keep the window length {self.design.window}, got {design.window}")
        with self._lock:
            self._pending = design

    @property
    def changing_over(self) -> bool:
        """True while a re-design warms up beside the installed design."""
        return self._shadow is not None or self._pending is not None

    def _start_shadow(self, d: Design) -> ResidualGenerator:
        """A generator of ``d`` that corrects the coil voltages as this one does (the same plant
        resistances, relative to its design's): its residuals are the new design's from its first
        full window."""
        shadow = ResidualGenerator(d, None, self.options)
        if shadow.names != self.names:
            raise ValueError("a redesign must keep the residuals")
        shadow._r_delta[:] = self._r_delta - (shadow._r_design - self._r_design)
        shadow._aligned = self._aligned
        if self._r_target is not None:
            shadow._r_target = self._r_target.copy()
            shadow._layout.view(shadow._param, "r_target")[:] = self._r_target
            shadow._param[kernels.P_CORRECT] = self._param[kernels.P_CORRECT]
        return shadow

    def _take_over(self, shadow: ResidualGenerator) -> None:
        """The warmed-up design replaces the installed one: its design, window (ring and
        corrected voltages), voltage correction and statistics. The secondary fault levels (in
        physical units), the spool lanes' fits and the transient state are not the design's and
        go on."""
        self._install(shadow.design)
        lay = self._layout
        for name in ("buf", "r_delta", "mean", "var"):
            lay.view(self._state, name)[:] = lay.view(shadow._state, name)
        ring = [kernels.POS, kernels.FILLED]
        self._index[ring] = shadow._index[ring]
        self._pos, self._filled = shadow._pos, shadow._filled
        self._shadow = None
        self.counters.redesigns += 1

    def set_resistances(self, resistances: Sequence[float]) -> bool:
        """Plant coil resistances (ohm, coils 1..4) for the adaptive coupling (paper section 5):
        until the next re-design the coil voltages are corrected by ``-(R - R_design) * i``, the
        exact first-order change of the electrical equation ``U = R i + dPsi/dt`` (eq. 1), slewed
        at ``resistance_slew`` so that an abrupt coil fault cannot be absorbed. The voltage held
        over [t_k, t_k+1) is corrected with the current at t_k+1, once that sample is in (no
        relation uses the newest sample's voltages: ``_install`` checks it). The coil's leakage
        time constant ``L_sigma / R`` (0.5 ms) is half the sample time: the current of the
        interval's end is the one the discrete model's fast mode weights most. With the current
        at t_k, coil 3 alone 16 % warmer (given exactly) under a 5-10 Hz sweep took
        ``set_of_models.lane3`` and ``secondary.f_u`` to 1.00 and 1.34 alarm limits; with the
        current at t_k+1 to 0.65 and 0.86, equal coils 0.74 and 1.00
        (``tests/actuator_parity/test_generator.py``, docs/parity.md). The first model
        since the start is applied at once: it aligns the cold design with the plant as it is (a
        graph started on warm coils had the mismatch's residuals decide a coil fault while the
        slew took 12 s to get there, docs/evaluation.md "Start on a warm actuator"); the fusion
        stage sends no resistance outside the healthy band, so a coil fault is not absorbed by it
        either. Thread safe. Returns True when the coils' mean R is more than ``redesign_threshold``
        away from the design's (a re-design is advised: the linearization then changes too)."""
        r = np.asarray(resistances, dtype=float)
        if r.shape != (4,) or not np.all(np.isfinite(r)) or np.any(r <= 0.0):
            raise ValueError(f"coil resistances must be 4 finite positive values (ohm), got {resistances!r}")
        with self._lock:
            self._r_target = r.copy()
            self._layout.view(self._param, "r_target")[:] = r
            if not self._aligned:
                self._r_delta[:] = r - self._r_design  # (the compiled and the numpy path share it)
                self._aligned = True
            self._param[kernels.P_CORRECT] = 1.0  # after the target: a kernel call never sees a partial one
            r_design = self._r_design
            shadow = self._shadow
        if shadow is not None:  # a re-design warming up corrects its voltages for the same plant
            shadow.set_resistances(r)
        limit = self.options.redesign_threshold  # 0: every model is re-designed
        # a re-design is made for the coils' mean (model_input.design_parameters: the lanes'
        # differences are the correction's, exactly): it is advised when the mean moved
        return limit <= 0.0 or abs(float(np.mean(r)) / float(np.mean(r_design)) - 1.0) > limit

    def guard_statistics(self) -> bool:
        """True when every recursive statistic is finite; else restart them (counted in
        ``counters.invalid_statistics``) and return False. The intake refuses non-finite and
        implausible inputs, so this is the guard behind it: a statistic never stays NaN."""
        if np.isfinite(self.stats.mean).all() and np.isfinite(self.stats.var).all():
            return True
        self.counters.invalid_statistics += 1
        self.reset()
        return False

    def reset(self) -> None:
        if self._shadow is not None:
            self._shadow.reset()
        self.stats.reset()
        self._filled = 0
        self._index[kernels.FILLED] = 0
        self._transient[:] = 0.0
        self._last_stamp = None
        self._level_num[:] = 0.0
        self._level_den[:] = 0.0
        self._offset[:] = 0.0
        self._fit_sums[:] = 0.0
        self._fit_line[:] = ((1.0,), (0.0,))
        self._coil_fit_sums[:] = 0.0
        self._coil_fit_line[:] = ((1.0,), (0.0,))

    # -- one sample -------------------------------------------------------------------------
    def process(self, stamp_ns: int, names: Sequence[str], values: np.ndarray) -> Sample | None:
        """Feed one measurement frame; returns the residuals once the window is full, else None."""
        if self._pending is not None:
            with self._lock:
                self._shadow, self._shadow_fed = self._start_shadow(self._pending), 0
                self._pending = None
        if self._shadow is not None:
            if self._shadow_fed >= self.warmup_samples:
                self._take_over(self._shadow)  # before this sample: it has seen every one before
            else:
                self._shadow.process(stamp_ns, names, values)
                self._shadow_fed += 1
        if names is not self._frame_names and tuple(names) != self._frame_names:
            self._cols = channel_indices(names)
            self._layout.view(self._index, "cols")[:] = self._cols
            self._frame_names = tuple(names)
        if not self._compiled:
            return self._process_numpy(stamp_ns, values)
        # compiled: one kernel call; the stamp checks and the counters stay here
        last = self._last_stamp
        if last is None:
            check = STAMP_OK
        else:
            dt = stamp_ns - last
            check = STAMP_OK if 0 < dt <= self._gap_ns else STAMP_BACK if dt <= 0 else STAMP_GAP
        v = np.asarray(values, dtype=np.float64)
        if not v.flags.carray or v.ndim != 1:  # the compiled signature: 1-d, C-contiguous, aligned, writeable
            if v.ndim != 1:
                raise ValueError(f"a measurement frame is one vector of values, got shape {v.shape}")
            v = v.copy()
        frame = self._frame
        status = process_sample(v, check, self._columns, self._index, self._param, self._state, frame)
        c = self.counters
        if status < 0:
            if status == NONFINITE:
                c.rejected_nonfinite += 1
            elif status == DROPPED:
                c.dropped_stamps += 1
            elif status == SHORT_FRAME:
                raise ValueError(f"measurement frame has {v.size} values for {len(self._frame_names)} channel names")
            return None
        if check == STAMP_GAP:
            c.gaps += 1
        self._last_stamp = stamp_ns
        c.accepted += 1
        if status & SATURATED:
            c.saturated += 1
        if status & kernels.TRANSIENT:
            c.transient += 1
        if c.accepted % STATISTICS_CHECK_EVERY == 0 and not self.guard_statistics():
            return None
        if not status & READY:
            return None
        self._frame = np.empty(frame.size)
        s = _new(Sample)  # Sample.of_frame, inlined
        s.stamp_ns, s.frame, s._layout = stamp_ns, frame, self._frame_layout
        return s

    def _process_numpy(self, stamp_ns: int, values: np.ndarray) -> Sample | None:
        """The reference implementation of :meth:`process` after the re-design and the frame names."""
        raw = np.asarray(values, dtype=float)[self._cols]
        correct = self._r_target is not None
        if correct:
            self._r_delta += np.clip(self._r_target - self._r_design - self._r_delta, -self._r_step, self._r_step)
        if not np.all(np.isfinite(raw)):
            self.counters.rejected_nonfinite += 1
            self._filled = 0  # a missing sample: the window restarts
            self._transient[kernels.TR_PRIMED] = 0.0
            return None
        if self._last_stamp is not None:
            dt = stamp_ns - self._last_stamp
            if dt <= 0:
                self.counters.dropped_stamps += 1
                return None
            if dt > self.options.gap_factor * self.options.sample_time * 1e9:
                self.counters.gaps += 1
                self._filled = 0
                self._transient[kernels.TR_PRIMED] = 0.0
        self._last_stamp = stamp_ns
        self.counters.accepted += 1
        if np.any(np.abs(raw[8:12]) > self.options.saturation):
            self.counters.saturated += 1
        held = self._in_transient(raw)
        if held:
            self.counters.transient += 1
        if self.counters.accepted % STATISTICS_CHECK_EVERY == 0 and not self.guard_statistics():
            return None
        w = self.window
        pos = self._pos
        if correct and self._filled > 0:  # the previous voltages, held until now (set_resistances)
            prev, c = (pos - 1) % w, self._r_delta * raw[4:8]
            self._buf[prev, :4] -= c
            self._buf[prev + w, :4] -= c
        self._buf[pos, :RAW_ONE] = raw
        self._buf[pos + w, :RAW_ONE] = raw
        self._pos = pos = (pos + 1) % w
        self._filled = min(self._filled + 1, w)
        if self._filled < w:
            return None
        z = self._buf[pos:pos + w].reshape(-1)
        lin = self._lin @ z
        r = np.empty(len(self.names))
        r[self._lin_pos] = lin[:self._n_lin]
        if self._nl is not None:
            r[self._nl_pos] = self._nonlinear(float(lin[-1]), z)
        if not held:  # a transient's residuals are not the model's: the statistics hold through it
            self.stats.update(r)
        return Sample(stamp_ns, r, self.stats.mean.copy(), self.stats.var.copy(),
                      np.abs(self.stats.mean) > self.mean_limit, self.stats.var > self.var_limit,
                      self._levels(r, lin[self._n_lin:self._n_lin + 2], not held), *self._spool_lanes(raw[8:12]),
                      *self._coil_lanes(raw[4:8]))

    def _in_transient(self, raw: np.ndarray) -> bool:
        """The reference of :func:`kernels.transient`: this sample or one of the hold before it
        was fast (a coil voltage jump, the LVDTs' median moving fast)."""
        tr, par = self._transient, self._param
        a, b, c, d = (float(x) for x in raw[8:12])
        med = (a + b + c + d - max(max(a, b), max(c, d)) - min(min(a, b), min(c, d))) * 0.5
        fast = bool(tr[kernels.TR_PRIMED] != 0.0 and (
            np.any(np.abs(raw[:COILS] - tr[:COILS]) > par[kernels.P_TRANSIENT_VOLTAGE])
            or abs(med - tr[kernels.TR_MEDIAN]) > par[kernels.P_TRANSIENT_SPOOL]))
        tr[:COILS] = raw[:COILS]
        tr[kernels.TR_MEDIAN] = med
        tr[kernels.TR_PRIMED] = 1.0
        if fast:
            tr[kernels.TR_LEFT] = par[kernels.P_TRANSIENT_HOLD]
        if tr[kernels.TR_LEFT] > 0.0:
            tr[kernels.TR_LEFT] -= 1.0
            return True
        return False

    def _spool_lanes(self, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hardware redundancy of the four LVDTs: per lane ``yS_j - median(other lanes)`` filtered
        (0.1 s), and a recursive line fit ``yS_j = slope * median + intercept`` (0.5 s). Not
        residuals (the paper's design uses analytical redundancy only) but the size and kind of a
        spool sensor fault once the residuals have located it: a bias moves the intercept, a
        scale fault the slope, a sensor stuck at 0 V or +-10 V has slope 0. A lane that jumps off
        its fitted line (a bias or a stuck sensor appearing) restarts its fit, so that the fit
        describes the lane after the step rather than a mixture."""
        m = _median_of_others(ys)
        lam = self.options.offset_forgetting
        self._offset[:] = lam * self._offset + (1.0 - lam) * (ys - m)
        term, sums, line = self._fit_term, self._fit_sums, self._fit_line
        jumped = (sums[0] > 20.0) & (np.abs(ys - line[0] * m - line[1]) > self.options.fit_restart)
        if jumped.any():
            sums[:, jumped] = 0.0
        term[1] = m
        term[2] = m * m
        term[3] = ys
        term[4] = m * ys
        term[5] = ys * ys
        sums *= self.options.fit_forgetting
        sums += term
        n, sm, smm, sy, smy, syy = sums
        n = np.maximum(n, 1e-300)
        var = np.maximum(n * smm - sm * sm, 1e-300)
        slope = (n * smy - sm * sy) / var
        icpt = (sy - slope * sm) / n
        sse = syy - 2.0 * (slope * smy + icpt * sy) + slope * slope * smm + 2.0 * slope * icpt * sm + icpt * icpt * n
        line[0], line[1] = slope, icpt
        fit = np.array((slope, icpt, np.sqrt(var) / n, np.sqrt(np.maximum(sse, 0.0) / n)))
        return self._offset.copy(), fit

    def _coil_lanes(self, currents: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hardware redundancy of the four coils (one voltage drives them all, U_1 = .. = U_4):
        per lane ``i_j / m_j`` and ``m_j``, the median of the other lanes' currents
        (:func:`kernels.coil_shares`: finite, 0 where the others carry exactly none). Healthy
        coils share the current as R_others / R_j (coil heating of +-40 K: 0.86-1.16); an open
        coil's share is 0 from the sample after the break, far sooner than any estimate of R_j
        moves. Not a residual of the paper's design but, like the LVDT lanes, the evidence that
        names an open coil. With the lanes' coil fits (:meth:`_coil_fits`) on the same medians."""
        m = _median_of_others(currents)
        return currents * m / np.maximum(m * m, kernels.SHARE_FLOOR), m, self._coil_fits(currents, m)

    def _coil_fits(self, currents: np.ndarray, m: np.ndarray) -> np.ndarray:
        """The reference of :func:`kernels.coil_fits`: per lane the recursive line fit of i_j
        against the others' median current, restarted by a jump off its line; (4, 4) slope,
        intercept and their standard deviations (``kernels.NO_FIT`` without enough samples);
        ``m``: the others' median current (:meth:`_coil_lanes`)."""
        o, sums, line, cap = self.options, self._coil_fit_sums, self._coil_fit_line, kernels.NO_FIT
        jumped = (sums[0] > o.coil_fit_min_count) & (np.abs(currents - line[0] * m - line[1]) > o.coil_fit_restart)
        if jumped.any():
            sums[:, jumped] = 0.0
        lam = o.coil_fit_forgetting
        for q, term in enumerate((1.0, m, m * m, currents, m * currents, currents * currents)):
            sums[q] = sums[q] * lam + term
        n, sm, smm, sy, smy, syy = sums
        var = np.maximum(n * smm - sm * sm, 1e-300)
        slope = np.minimum(np.maximum((n * smy - sm * sy) / var, -cap), cap)
        icpt = np.minimum(np.maximum((sy - slope * sm) / n, -cap), cap)
        line[0], line[1] = slope, icpt
        sse = syy - 2.0 * (slope * smy + icpt * sy) + slope * slope * smm + 2.0 * slope * icpt * sm + icpt * icpt * n
        ok = n >= o.coil_fit_min_count
        with np.errstate(divide="ignore", invalid="ignore"):  # the lanes without enough samples: NO_FIT
            s2 = np.maximum(sse, 0.0) / (n - 2.0)
            slope_sd = np.where(ok, np.minimum(np.sqrt(s2 * n / var), cap), cap)
            icpt_sd = np.where(ok, np.minimum(np.sqrt(s2 * (1.0 / n + sm * sm / (n * var))), cap), cap)
        return np.array((slope, icpt, slope_sd, icpt_sd))

    def _nonlinear(self, speed: float, z: np.ndarray) -> np.ndarray:
        """Residuals of the trajectory linearization: table interpolated at the window's speed."""
        q = (math.asinh(speed / self._vf) - self._node0) / self._node_step
        n = self._nl.shape[0]
        q = min(max(q, 0.0), n - 1.000001)
        k = int(q)
        a = q - k
        return (1.0 - a) * (self._nl[k] @ z) + a * (self._nl[k + 1] @ z)

    def _levels(self, r: np.ndarray, sens: np.ndarray, update: bool = True) -> np.ndarray:
        """Secondary fault levels: the additive faults' from the filtered mean over the residual's
        gain; R and d (parametric: their effect is modulated by the current and the spool speed)
        by a recursive least-squares regression of the residual on its online sensitivity
        (``update`` False, a transient: the regression holds)."""
        if self._sec_pos.size == 0:
            return np.zeros(0)
        if update:
            rs = r[self._sec_pos[:2]]
            lam = self.options.level_forgetting
            self._level_num[:2] = lam * self._level_num[:2] + rs * sens
            self._level_den[:2] = lam * self._level_den[:2] + sens * sens
        level = np.empty(len(SECONDARY))
        level[:2] = self._level_num[:2] / np.maximum(self._level_den[:2], 1e-300)
        level[2:] = self.stats.mean[self._sec_pos[2:]] / self.design.level_gain[2:]
        return level


def _median_of_others(lanes: np.ndarray) -> np.ndarray:
    """Per lane the median of the other three lanes' values (the kernels' ``_median3``): the
    upper middle value for the two lower lanes, the lower middle one for the two upper lanes."""
    order = np.argsort(lanes)
    s = lanes[order]
    rank = np.empty(4, dtype=int)
    rank[order] = np.arange(4)
    return np.where(rank < 2, s[2], s[1])


def frame_names(gen: ResidualGenerator) -> list[str]:
    """Channel names of a /parity/residuals frame (README topic contract), in :func:`frame_values` order."""
    names = []
    for n in gen.names:
        names += [n, f"{n}.mean", f"{n}.var", f"{n}.alarm_mean", f"{n}.alarm_var"]
    if "secondary" in gen.families:
        names += [f"secondary.{f}.level" for f in SECONDARY]
    return (names + [f"spool_offset.{j}" for j in range(1, 5)]
            + [f"spool_fit.{q}.{j}" for q in ("slope", "intercept", "spread", "residual") for j in range(1, 5)]
            + [f"coil_share.{j}" for j in range(1, 5)] + [f"coil_others.{j}" for j in range(1, 5)]
            + [f"coil_fit.{q}.{j}" for q in COIL_FIT_QUANTITIES for j in range(1, 5)])


def frame_values(s: Sample) -> np.ndarray:
    """Values of one sample's /parity/residuals frame (alarm flags as 0/1): the frame the compiled
    kernel wrote (the sample's own array: do not modify it), else assembled from the fields; the
    assembly below is the definition (the kernel's frame equals it, tests/actuator_parity/test_kernels.py)."""
    if s.frame is not None:
        return s.frame
    per_residual = np.column_stack((s.raw, s.mean, s.var, s.alarm_mean, s.alarm_var)).reshape(-1)
    return np.concatenate((per_residual, s.level, s.spool_offset, s.spool_fit.reshape(-1), s.coil_share,
                           s.coil_others, s.coil_fit.reshape(-1)))
