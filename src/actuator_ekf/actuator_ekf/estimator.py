"""Continuous-discrete EKF with the dynamic states extended by parameters (paper section 3.2).

- state ``x = [x_dyn, x_p]`` (eq. 3); dynamics ``dx_dyn/dt = f(x_dyn, u, p)``, parameters a
  random walk (eq. 7) whose covariance follows the first-order parameter-variance model
  (eq. 8-9): ``P_p(k+1|k) = (1 - T_s/T_para)^2 P_p(k|k) + Q_p``, so that without excitation
  ``P_p`` settles at ``Q_p / (1 - (1 - T_s/T_para)^2)`` instead of growing;
- transition matrix by implicit Euler ``Phi = (I - T_s F)^-1`` (eq. 6) from the analytic
  Jacobian; the state is propagated with the same matrix (linearly implicit Euler,
  ``x+ = x + T_s Phi f(x)``), which stays stable on the stiff electrical modes;
- P symmetrized after every prediction (the paper mirrors the upper triangle);
- the measurement update: filterpy's ``ExtendedKalmanFilter.update`` (Joseph form) with
  ``update_method="filterpy"``, or by default the same equations without filterpy's per-call
  bookkeeping (deep copies of z, x and P, two extra n x n products of the Joseph form): the same
  estimate to rounding (tested), at a fraction of the cost (benchmarks/ekf_benchmark.py);
- ``implementation="compiled"`` (default) runs the whole of :meth:`ParameterEKF.step` (checks,
  counters, prediction, update, NIS test) as one numba kernel call (:func:`actuator_ekf.kernels.step`),
  Python only for a (re)start or a reset; ``"numpy"`` runs the numpy code below, the reference the
  kernel is tested against (tests/actuator_ekf/test_ekf_kernels.py, test_ekf_step_kernel.py).

The filter works on scaled states ``xi = x / scale`` so that all entries of P are of order one.
Bad input never reaches the filter: non-finite samples are rejected and counted, the step is
taken from the stamps (gaps are predicted across, reordered or duplicated stamps dropped), a
window chi-square test on the NIS and a positive-definiteness check reset the filter with a
stated reason instead of publishing nonsense.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from scipy.special import chdtri

from actuator_sim.integrator import GAMMA, ros2_integrate, ros2_step

from . import kernels

IMPLEMENTATIONS = ("compiled", "numpy")
UNHEALTHY = "covariance lost positive definiteness or the state became non-finite"


def inv_small(M: np.ndarray) -> np.ndarray:
    """Inverse; closed form for 2x2 (the cylinder filter's dynamic block)."""
    if M.shape == (2, 2):
        a, b, c, d = M.ravel().tolist()
        det = a * d - b * c
        return np.array([[d / det, -b / det], [-c / det, a / det]])
    return np.linalg.inv(M)


@dataclass
class FilterModel:
    """What a concrete filter (DDV, cylinder) provides to the estimator; all in physical units."""

    state_names: tuple[str, ...]  # dynamic states then parameter states
    n_dyn: int
    scale: np.ndarray  # typical magnitude of every state (scaling of the filter)
    output_names: tuple[str, ...]
    # the compiled twin of this model (actuator_ekf.kernels.DDV / CYLINDER), None: numpy only
    kernel_kind: ClassVar[int | None] = None
    # what marks a fast transient (Tuning.transient_hold): a jump of one of the first
    # ``fast_inputs`` inputs, the magnitude of the dynamic state ``fast_state`` (-1: none)
    fast_inputs: ClassVar[int] = 0
    fast_state: ClassVar[int] = -1
    # Tuning.transient_refinement: the position state checked against ``stroke`` (-1: none) and the
    # speed change that crosses the friction knee
    fast_position: ClassVar[int] = -1
    knee_speed_change: ClassVar[float] = math.inf  # (a model sets its own from its parameters)
    stroke: ClassVar[float] = math.inf

    def derivatives(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:  # dx_dyn/dt
        raise NotImplementedError

    def jacobian(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:  # d(dx_dyn/dt)/dx, n_dyn x n
        raise NotImplementedError

    def outputs(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def output_jacobian(self, x: np.ndarray) -> np.ndarray:  # m x n
        raise NotImplementedError

    def initial_state(self, z: np.ndarray, u: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def clamp(self, x: np.ndarray) -> np.ndarray:
        """Keep estimates physically meaningful (e.g. positive resistances); default: none."""
        return x


@dataclass
class Tuning:
    """Noise and adaptation settings, in physical units (standard deviations)."""

    process_sd: np.ndarray  # per dynamic state, per sqrt(s): Q_dyn = (sd^2) * T_s
    parameter_sd: np.ndarray  # random-walk sd per sqrt(s) of each parameter: Q_p = sd^2 * T_s
    measurement_sd: np.ndarray  # per output
    initial_sd: np.ndarray  # P0 per state
    t_para: float = 30.0  # s, eq. 8-9: how long missing excitation is tolerated
    nis_window: int = 500  # samples of the NIS chi-square test
    nis_alpha: float = 1e-9  # false-alarm probability of that test per window
    nis_persist: float = 2.0  # s the test must keep failing before the filter counts as diverged
    #                           (an abrupt fault makes the NIS jump until the estimate follows it)
    max_gap: float = 0.05  # s, longer gaps reset the filter instead of predicting across
    max_step: float = 2e-3  # s, gaps are predicted in steps no longer than this
    state_substeps: int = 1  # ROS2 steps per sample for the state prediction
    update_every: int = 1  # covariance propagation and measurement update every N samples (the
    #                        paper's DSP cycle: 5 ms DDV, 2 ms cylinder); the state follows every sample
    # predict across a sample with the mean of the inputs at its two ends instead of the first one
    # held: for inputs that are samples of continuous signals (the cylinders' spool position and
    # ram motion), not for inputs held by the electronics (the DDV's coil voltages)
    midpoint_inputs: bool = False
    # parameter updates paused through fast transients, where the linearization over one sample
    # fails (a coil-voltage jump, a fast spool): for ``transient_hold`` s after every sample where
    # one of the model's ``fast_inputs`` jumped by more than ``transient_input_jump`` since the
    # last sample, or its ``fast_state`` exceeded ``transient_speed`` in magnitude; 0 s: never.
    # The states still follow the measurements, the parameters keep their estimate
    transient_input_jump: float = math.inf
    transient_speed: float = math.inf
    transient_hold: float = 0.0
    # parameter updates paused for ``gap_hold`` s from every sample that came over a gap (a step
    # over 1.5 nominal samples, under ``max_gap``): the filter predicts across the gap with the
    # inputs held, which are not the plant's, and with the parameters free the model error went
    # into them: a healthy pilot run with 2 s of the stream thinned to every second or third
    # sample (a starved late joiner under load, docs/ekf.md "Gaps") drove D_vis to 0.0-30 N*s/m
    # (nominal 20), recovering over tens of seconds; with the pause it stayed within 21.8-23.9
    # (tests/actuator_ekf/test_gap_pause.py). The states follow the measurements through the
    # pause; 0 s: no pause
    gap_hold: float = 0.05
    # the state steps through a fast sample refined as the simulator's (Simulator.advance): this
    # many times ``state_substeps`` steps with a fresh Jacobian each, when one of ``fast_inputs``
    # jumped before the sample, or ``fast_state`` is faster than ``transient_speed`` or the
    # model's ``fast_position`` beyond its ``stroke`` at the sample's start or end, or the speed
    # changed by more than the model's ``knee_speed_change`` over it; 1: never
    transient_refinement: int = 1


class Excitation:
    """Online excitation measure: exponentially weighted standard deviation of one input signal
    over ``window`` seconds. Below a filter's threshold the estimates are not backed by data
    (the fusion stage pauses parameter updates then).

    The state lives in ``state`` ([mean, var, started, window], float64), which the compiled
    FilterBank.process updates in place (kernels._excite)."""

    def __init__(self, window: float = 1.0, state: np.ndarray | None = None) -> None:
        self._s = np.zeros(4) if state is None else state
        self._s[:] = (0.0, 0.0, 0.0, window)

    window = property(lambda self: float(self._s[3]), lambda self, v: self._s.__setitem__(3, v))
    mean = property(lambda self: float(self._s[0]), lambda self, v: self._s.__setitem__(0, v))
    var = property(lambda self: float(self._s[1]), lambda self, v: self._s.__setitem__(1, v))
    started = property(lambda self: bool(self._s[2]), lambda self, v: self._s.__setitem__(2, float(v)))

    def update(self, value: float, dt: float) -> float:
        if not self.started:
            self.mean, self.started = value, True
        w = min(1.0, dt / self.window)
        d = value - self.mean
        self.mean += w * d
        self.var = (1.0 - w) * (self.var + w * d * d)
        return self.value

    @property
    def value(self) -> float:
        return math.sqrt(max(self.var, 0.0))


@dataclass
class Health:
    accepted: int = 0
    rejected_nonfinite: int = 0
    dropped_stamps: int = 0
    gaps: int = 0
    resets: int = 0
    last_reset_reason: str = ""
    nis_window_mean: float = float("nan")
    paused_samples: int = 0  # samples with parameter updates paused (a fast transient, a gap)
    refined_samples: int = 0  # samples whose state steps were refined (Tuning.transient_refinement)
    reasons: list[str] = field(default_factory=list)


class FilterState:
    """What a filter carries from step to step: the scaled state ``x``, its covariance ``P`` and the
    last update's innovation ``y`` and inverse innovation covariance ``SI`` -- the attributes of
    filterpy's ``ExtendedKalmanFilter`` that the lean update and the kernel use, without importing
    filterpy, whose package imports scipy.stats: 1.5 s of every ekf_node and fusion_node start
    (2026-12-17). ``update_method="filterpy"`` still uses filterpy's own object."""

    __slots__ = ("P", "SI", "x", "y")

    def __init__(self, n: int, m: int) -> None:
        self.x = np.zeros(n)
        self.P = np.eye(n)
        self.y = np.zeros(m)
        self.SI = np.zeros((m, m))


def _filterpy_ekf(n: int, m: int):
    from filterpy.kalman import ExtendedKalmanFilter  # only for update_method="filterpy" (see FilterState)

    return ExtendedKalmanFilter(dim_x=n, dim_z=m)


class ParameterEKF:
    def __init__(self, model: FilterModel, tuning: Tuning, dt_nominal: float, update_method: str = "lean",
                 implementation: str = "compiled") -> None:
        if update_method not in ("lean", "filterpy"):
            raise ValueError(f"update_method: lean or filterpy, got {update_method!r}")
        if implementation not in IMPLEMENTATIONS:
            raise ValueError(f"implementation: one of {', '.join(IMPLEMENTATIONS)}, got {implementation!r}")
        if implementation == "compiled" and (getattr(model, "kernel_kind", None) is None or update_method != "lean"):
            raise ValueError("implementation compiled needs a model with a kernel (kernel_kind) and the lean update; "
                             "use implementation='numpy' for this filter")
        self.update_method = update_method
        self.compiled = implementation == "compiled"
        self.implementation = implementation
        self.state_substeps = tuning.state_substeps
        self.model = model
        self.tuning = tuning
        self.dt_nominal = dt_nominal
        n, m = len(model.state_names), len(model.output_names)
        self.n, self.m, self.nd = n, m, model.n_dyn
        self.scale = np.asarray(model.scale, dtype=float)
        self.ekf = _filterpy_ekf(n, m) if update_method == "filterpy" else FilterState(n, m)
        self._health = Health()
        # the kernel state (kernels.filter_arrays): also the storage of t_ns, initialized, nis,
        # parameters_enabled, output_valid and (compiled) the counters, in both implementations
        nominal = np.asarray(getattr(model, "nominal", np.zeros(0)), dtype=float)
        est = np.asarray(getattr(model, "est", np.arange(n - model.n_dyn)), dtype=np.int64)
        low = np.asarray(getattr(model, "low", np.full(n - model.n_dyn, -np.inf)), dtype=float)
        high = np.asarray(getattr(model, "high", np.full(n - model.n_dyn, np.inf)), dtype=float)
        nu = int(getattr(model, "n_inputs", 5))
        self._fast_inputs = int(getattr(model, "fast_inputs", 0))  # (FilterModel.fast_inputs, fast_state)
        self._fast_state = int(getattr(model, "fast_state", -1))
        self._kf, self._ki = kernels.filter_arrays(
            getattr(model, "kernel_kind", None) or 0, np.asarray(model.scale, dtype=float), nominal, est, low, high,
            (tuning.process_sd / np.asarray(model.scale[:model.n_dyn], dtype=float)) ** 2,
            (tuning.parameter_sd / np.asarray(model.scale[model.n_dyn:], dtype=float)) ** 2,
            np.diag(tuning.measurement_sd ** 2), nu, tuning.state_substeps, tuning.update_every, tuning.nis_window,
            dt_nominal, tuning.max_gap, tuning.max_step, tuning.t_para,
            chdtri(tuning.nis_window * m, tuning.nis_alpha) / tuning.nis_window, tuning.nis_persist,
            tuning.midpoint_inputs,
            (self._fast_inputs, self._fast_state, tuning.transient_input_jump, tuning.transient_speed,
             tuning.transient_hold), self._refinement(model, tuning), tuning.gap_hold)
        self._u_slice = slice(int(self._ki[kernels.O_UPREV]), int(self._ki[kernels.O_UPREV]) + nu)
        self._valid_slice = slice(int(self._ki[kernels.O_VALID]), int(self._ki[kernels.O_VALID]) + m)
        self.u_prev: np.ndarray | None = None
        self._nis = deque(maxlen=tuning.nis_window)
        self._nis_limit = chdtri(tuning.nis_window * m, tuning.nis_alpha) / tuning.nis_window
        self.nis = float("nan")
        self._I = np.eye(n)
        self._Ind = np.eye(model.n_dyn)
        self._diag = np.arange(n) * (n + 1)  # flat indices of the diagonal
        self._pdiag = self._diag[model.n_dyn:]
        self._R = np.diag(tuning.measurement_sd ** 2)
        self._qd = (tuning.process_sd / self.scale[:model.n_dyn]) ** 2
        self._qp = (tuning.parameter_sd / self.scale[model.n_dyn:]) ** 2
        self._nis_sum = 0.0
        self._count = 0
        self._pending = 0.0
        self._over_since: int | None = None
        self._w_inv: np.ndarray | None = None
        self._w_dt = 0.0
        self._w_stale = True
        self.initialized = False
        self.p_nodata = self._nodata_variance(dt_nominal)
        if self.compiled:  # the kernel's arrays: 1-D float64 state (filterpy starts with an (n, 1) x)
            self.ekf.x = np.zeros(n)
            self.ekf.P = np.eye(n)

    @staticmethod
    def _refinement(model: FilterModel, tuning: Tuning) -> tuple[int, int, float, float]:
        """kernels.filter_arrays' refinement: (factor, position state, knee speed change, stroke)."""
        if tuning.transient_refinement <= 1 or getattr(model, "fast_position", -1) < 0:
            return kernels.NO_REFINEMENT
        if tuning.transient_refinement > 64:
            raise ValueError(f"transient_refinement: 1..64, got {tuning.transient_refinement}")
        return (int(tuning.transient_refinement), int(model.fast_position), float(model.knee_speed_change),
                float(model.stroke))

    # -- state shared with the kernel (kernels.filter_arrays) ------------------------------------
    @property
    def t_ns(self) -> int | None:
        """Stamp of the last sample taken (None: none since the last reset)."""
        return int(self._ki[kernels.I_T_NS]) if self._ki[kernels.I_HAS_T] else None

    @t_ns.setter
    def t_ns(self, v: int | None) -> None:
        self._ki[kernels.I_HAS_T] = v is not None
        self._ki[kernels.I_T_NS] = 0 if v is None else v

    @property
    def initialized(self) -> bool:
        return bool(self._ki[kernels.I_INIT])

    @initialized.setter
    def initialized(self, v: bool) -> None:
        self._ki[kernels.I_INIT] = bool(v)

    @property
    def parameters_enabled(self) -> bool:
        """Parameter updates on (the fusion stage pauses them without excitation)."""
        return bool(self._ki[kernels.I_PARAMS])

    @parameters_enabled.setter
    def parameters_enabled(self, v: bool) -> None:
        self._ki[kernels.I_PARAMS] = bool(v)

    @property
    def _updating_parameters(self) -> bool:
        """Parameter updates on for this sample: enabled, and no pause (a fast transient,
        Tuning.transient_hold; a gap, Tuning.gap_hold)."""
        return bool(self._ki[kernels.I_PARAMS]) and not self._ki[kernels.I_FAST_NOW]

    @property
    def output_valid(self) -> np.ndarray:
        """Per output, whether it enters the update (a copy: assign to change it)."""
        return self._ki[self._valid_slice] != 0

    @output_valid.setter
    def output_valid(self, v: np.ndarray) -> None:
        self._ki[self._valid_slice] = np.asarray(v, dtype=bool)

    @property
    def nis(self) -> float:
        """NIS of the last measurement update (NaN before the first)."""
        return float(self._kf[kernels.F_NIS])

    @nis.setter
    def nis(self, v: float) -> None:
        self._kf[kernels.F_NIS] = v

    @property
    def resets(self) -> int:
        """Restarts so far (gaps, divergence, gating, requests): :attr:`health`'s count, without
        its copy of the kernel's counters (read per sample by ekf_node)."""
        return self._health.resets

    @property
    def health(self) -> Health:
        """Counters and reset reasons (compiled: the kernel's counters copied in when read)."""
        h = self._health
        h.paused_samples = int(self._ki[kernels.I_FAST_SAMPLES])
        h.refined_samples = int(self._ki[kernels.I_REFINED_SAMPLES])
        if self.compiled:
            ki = self._ki
            h.accepted, h.rejected_nonfinite = int(ki[kernels.I_ACCEPTED]), int(ki[kernels.I_REJECTED])
            h.dropped_stamps, h.gaps = int(ki[kernels.I_DROPPED]), int(ki[kernels.I_GAPS])
            if ki[kernels.I_LEN] == ki[kernels.I_WINDOW]:
                h.nis_window_mean = float(self._kf[kernels.F_NIS_MEAN])
        return h

    # -- configuration --------------------------------------------------------------------------
    def _nodata_variance(self, dt: float) -> np.ndarray:
        """Steady parameter variance without updates, eq. 9: Q_p / (1 - a^2), scaled units."""
        a = 1.0 - dt / self.tuning.t_para
        qp = (self.tuning.parameter_sd / self.scale[self.nd:]) ** 2 * dt
        return qp / (1.0 - a * a)

    def reset(self, reason: str, x: np.ndarray | None = None) -> None:
        """Restart from ``x`` (physical units) or from the model's initial state at the next sample."""
        self.health.resets += 1
        self.health.last_reset_reason = reason
        self.health.reasons.append(reason)
        self.initialized = False
        self.t_ns = None
        self._nis.clear()
        self._nis_sum = 0.0
        self._count = 0
        self._pending = 0.0
        self._over_since = None
        self._w_inv = None
        if self.compiled:  # the same in the kernel's state
            ki, kf = self._ki, self._kf
            ki[kernels.I_COUNT] = ki[kernels.I_HEAD] = ki[kernels.I_LEN] = ki[kernels.I_HAS_OVER] = 0
            kf[kernels.F_PENDING] = kf[kernels.F_NIS_SUM] = kf[kernels.W_VALID] = 0.0
        self._ki[kernels.I_HAS_FAST] = self._ki[kernels.I_FAST_NOW] = self._ki[kernels.I_JUMPED] = 0  # (both)
        if x is not None:
            self._start(x)

    def _start(self, x: np.ndarray) -> None:
        self.ekf.x = x / self.scale
        self.ekf.P = np.diag((self.tuning.initial_sd / self.scale) ** 2)
        self.initialized = True

    # -- estimates --------------------------------------------------------------------------------
    @property
    def x(self) -> np.ndarray:
        """Current estimate in physical units."""
        return self.ekf.x * self.scale

    @property
    def sd(self) -> np.ndarray:
        """Standard deviations in physical units."""
        return np.sqrt(np.maximum(np.diag(self.ekf.P), 0.0)) * self.scale

    def support(self) -> np.ndarray:
        """Per parameter, how much the data constrain it: 1 - P / P_nodata, in [0, 1]
        (0: the variance is what eq. 9 gives without any measurement)."""
        p = np.diag(self.ekf.P)[self.nd:]
        return np.clip(1.0 - p / self.p_nodata, 0.0, 1.0)

    # -- one sample -------------------------------------------------------------------------------
    def step(self, stamp_ns: int, z: np.ndarray, u: np.ndarray) -> bool:
        """Process one sample: ``z`` measured outputs at the stamp, ``u`` the inputs held from the
        stamp on (used for the next prediction). Returns True when the sample was used."""
        if self.compiled:
            code = kernels.step(self._kf, self._ki, self.ekf.x, self.ekf.P, stamp_ns, z, u)
            return code == kernels.OK or self._finish(code, stamp_ns, z, u)
        h = self.health
        if not kernels.all_finite(z, u):
            h.rejected_nonfinite += 1
            return False
        if self.t_ns is not None and stamp_ns <= self.t_ns:
            h.dropped_stamps += 1
            return False
        if not self.initialized:
            self._start(self.model.initial_state(z, u))
            self.t_ns, self.u_prev = stamp_ns, u.copy()
            h.accepted += 1
            return True
        dt = (stamp_ns - self.t_ns) * 1e-9
        if dt > self.tuning.max_gap:
            h.gaps += 1
            self.reset(self._gap_reason(dt))
            self._start(self.model.initial_state(z, u))
            self.t_ns, self.u_prev = stamp_ns, u.copy()
            return True
        if dt > 1.5 * self.dt_nominal:
            h.gaps += 1
            self._pause_after_gap(stamp_ns)
        steps = max(1, math.ceil(dt / self.tuning.max_step - 1e-9))
        self._count += 1
        self._transient(stamp_ns, u)
        jumped = self._input_jumped(u)  # for the next sample's prediction (kernels.input_jumped)
        up = 0.5 * (self.u_prev + u) if self.tuning.midpoint_inputs else self.u_prev
        if self._count % self.tuning.update_every and self._w_inv is not None:
            # between update cycles: the state follows the inputs, P waits for the cycle
            for _ in range(steps):
                self._predict_state(dt / steps, up)
            self._pending += dt
            self._ki[kernels.I_JUMPED] = jumped
        else:
            total = self._pending + dt
            self._pending = 0.0
            if total > dt:  # end of a decimated cycle: one covariance step over the whole cycle
                for _ in range(steps):
                    self._predict_state(dt / steps, up)
                self.predict(total, up, state=False)
            else:
                for _ in range(steps):
                    self.predict(dt / steps, up)
            # set before the check, as the kernel does before Python resets a diverged filter
            self._ki[kernels.I_JUMPED] = jumped
            self.update(z)
            self._check()
        self.t_ns, self.u_prev = stamp_ns, u.copy()
        h.accepted += 1
        return True

    def _input_jumped(self, u: np.ndarray) -> bool:
        k = self._fast_inputs
        return bool(np.any(np.abs(u[:k] - self.u_prev[:k]) > self.tuning.transient_input_jump))

    def _finish(self, code: int, stamp_ns: int, z: np.ndarray, u: np.ndarray) -> bool:
        """What :func:`kernels.step` leaves to Python, as :meth:`step`'s numpy branches do it."""
        if code == kernels.NONFINITE or code == kernels.DROPPED:
            return False  # (counted by the kernel)
        ki = self._ki
        if code == kernels.START:
            self._start(self.model.initial_state(z, u))
            self._kernel_took(stamp_ns, u)
            ki[kernels.I_ACCEPTED] += 1
        elif code == kernels.GAP:
            ki[kernels.I_GAPS] += 1
            self.reset(self._gap_reason((stamp_ns - self.t_ns) * 1e-9))
            self._start(self.model.initial_state(z, u))
            self._kernel_took(stamp_ns, u)
        elif code == kernels.DIVERGED:  # the sample was taken, then the test failed
            self.reset(self._diverged_reason(self.tuning.nis_window, float(self._kf[kernels.F_NIS_MEAN])))
            self.t_ns = stamp_ns
        elif code == kernels.UNHEALTHY:
            self.reset(UNHEALTHY)
            self.t_ns = stamp_ns
        else:
            raise RuntimeError(f"kernels.step returned {code}")
        return True

    def _transient(self, stamp_ns: int, u: np.ndarray) -> None:
        """Whether this sample's parameter updates pause: a fast transient (Tuning.transient_hold)
        or within the pause after a gap (Tuning.gap_hold, :meth:`_pause_after_gap`); the state is in
        the kernel's ``ki``, kernels._transient the compiled twin."""
        t = self.tuning
        if t.transient_hold > 0.0:
            s = self._fast_state
            fast = self._input_jumped(u)
            if s >= 0 and abs(self.ekf.x[s] * self.scale[s]) > t.transient_speed:
                fast = True
            if fast:
                self._pause_until(stamp_ns + int(round(t.transient_hold * 1e9)))
        ki = self._ki
        now = bool(ki[kernels.I_HAS_FAST]) and stamp_ns <= ki[kernels.I_FAST_UNTIL]
        ki[kernels.I_FAST_NOW] = now
        ki[kernels.I_FAST_SAMPLES] += now

    def _pause_after_gap(self, stamp_ns: int) -> None:
        """A sample over a gap pauses the parameter updates from it for ``gap_hold`` (Tuning.gap_hold;
        kernels._pause_after_gap the compiled twin)."""
        if self.tuning.gap_hold > 0.0:
            self._pause_until(stamp_ns + int(round(self.tuning.gap_hold * 1e9)))

    def _pause_until(self, until_ns: int) -> None:
        """Parameter updates paused up to ``until_ns`` (a later end already set is kept)."""
        ki = self._ki
        if not ki[kernels.I_HAS_FAST] or until_ns > ki[kernels.I_FAST_UNTIL]:
            ki[kernels.I_FAST_UNTIL], ki[kernels.I_HAS_FAST] = until_ns, 1

    def _kernel_took(self, stamp_ns: int, u: np.ndarray) -> None:
        self.t_ns = stamp_ns
        self._kf[self._u_slice] = u

    def _gap_reason(self, dt: float) -> str:
        return f"gap of {dt * 1e3:.1f} ms in the measurements (limit {self.tuning.max_gap * 1e3:.0f} ms)"

    def _diverged_reason(self, n: int, mean: float) -> str:
        return (f"NIS over the last {n} updates is {mean:.1f} per update, above the chi-square limit "
                f"{self._nis_limit:.1f} (m = {self.m}) for {self.tuning.nis_persist:g} s: the filter diverged")

    def _predict_state(self, dt: float, u: np.ndarray) -> None:
        """ROS2 step of the dynamic states only, with the W matrix of the last full prediction
        (ROS2 keeps order two with any W), rebuilt if the step size changed. A fast sample
        (Tuning.transient_refinement) again from its start with finer steps and a fresh Jacobian
        each, as the simulator integrates it: one Jacobian from a sample's start is wrong across a
        28 V jump or the friction knee (the prediction of the spool speed 7x too small)."""
        s, nd = self.scale, self.nd
        if self._w_inv is None or abs(dt - self._w_dt) > 1e-12 or self._w_stale:
            self._w_stale = False
            self._w_inv = inv_small(self._Ind - (GAMMA * dt / self.state_substeps) * self._Fdd)
            self._w_dt = dt
        sd = s[:nd]
        work = self.ekf.x * s
        model, u_ = self.model, u

        def f(xd):
            work[:nd] = xd * sd
            return model.derivatives(work, u_) / sd

        x0 = self.ekf.x
        refine = int(self._ki[kernels.I_REFINE])  # (filter_arrays: 1 when off)
        fast = refine > 1 and (bool(self._ki[kernels.I_JUMPED]) or self._fast_at(x0))
        xi = x0.copy()
        if not fast:
            h = dt / self.state_substeps
            for _ in range(self.state_substeps):
                xi[:nd] = ros2_step(xi[:nd], h, f, self._w_inv)
            v = self._fast_state
            if refine <= 1 or not (self._fast_at(xi) or abs(xi[v] - x0[v]) * s[v] > model.knee_speed_change):
                self.ekf.x = xi
                return
            xi = x0.copy()

        def jacobian(xd):
            work[:nd] = xd * sd
            return model.jacobian(work, u_)[:, :nd] * sd / sd[:, None]

        xi[:nd] = ros2_integrate(xi[:nd], dt, self.state_substeps * refine, f, jacobian, shared_jacobian=False)
        self._ki[kernels.I_REFINED_SAMPLES] += 1
        self.ekf.x = xi

    def _fast_at(self, xi: np.ndarray) -> bool:
        """kernels._fast_at: the checked speed above the limit or the position beyond the stroke."""
        v, q = self._fast_state, self.model.fast_position
        return bool(abs(xi[v] * self.scale[v]) > self.tuning.transient_speed
                    or abs(xi[q] * self.scale[q]) > self.model.stroke)

    def predict(self, dt: float, u: np.ndarray, state: bool = True) -> None:
        """Eq. 6-9: implicit-Euler transition for P, random-walk parameters with limited variance.

        ``F = [[F_dd, F_dp], [0, 0]]`` (parameters are constant in the model), so
        ``Phi = (I - T_s F)^-1 = [[A, T_s A F_dp], [0, I]]`` with ``A = (I - T_s F_dd)^-1``: only
        the dynamic block is inverted. The parameter rows then follow eq. 9 (``a = 1 - T_s/T_para``).
        The state is propagated by one ROS2 step (second order, L-stable) with ``A``'s matrix:
        first-order implicit Euler would add numerical damping to the 170 Hz spool mode that the
        filter would then wrongly take out of ``D_vis``.
        """
        model, s, nd, n = self.model, self.scale, self.nd, self.n
        sd = s[:nd]
        x = self.ekf.x * s
        J = model.jacobian(x, u) * s / sd[:, None]  # scaled: diag(1/s) J diag(s), nd x n
        Fdd, Fdp = J[:, :nd], J[:, nd:]
        A = inv_small(self._Ind - dt * Fdd)
        G = np.hstack((A, dt * (A @ Fdp)))  # the dynamic rows of Phi; its parameter rows are a I
        a = (1.0 - dt / self.tuning.t_para) if self._updating_parameters else 1.0
        self._Fdd = Fdd
        self._w_stale = True  # a fresh Jacobian: rebuild W for the state steps
        if state:
            self._predict_state(dt, u)
        # Phi P Phi^T by blocks: a quarter of the products of the full one for the DDV filter
        # (7 dynamic states of 21)
        P0 = self.ekf.P
        GP = G @ P0
        P = np.empty((n, n))
        P[:nd, :nd] = GP @ G.T
        P[:nd, nd:] = a * GP[:, nd:]
        P[nd:, :nd] = P[:nd, nd:].T
        P[nd:, nd:] = a * (a * P0[nd:, nd:])
        P.flat[self._diag[:nd]] += self._qd * dt
        if self._updating_parameters:
            P.flat[self._pdiag] += self._qp * dt
        P += P.T
        P *= 0.5
        self.ekf.P = P
        self.ekf.x = self.model.clamp(self.ekf.x * s) / s

    def update(self, z: np.ndarray) -> None:
        """Measurement update through filterpy (invalid outputs are left out)."""
        s = self.scale
        valid = self.output_valid
        R = self._R
        model = self.model
        if valid.all():
            zz, RR = z, R

            def hj(xi):
                return model.output_jacobian(xi * s) * s

            def hx(xi):
                return model.outputs(xi * s)
        else:
            if not valid.any():
                return
            zz, RR = z[valid], R[np.ix_(valid, valid)]

            def hj(xi):
                return (model.output_jacobian(xi * s) * s)[valid]

            def hx(xi):
                return model.outputs(xi * s)[valid]

        nd = self.nd
        frozen = None if self._updating_parameters else (self.ekf.x[nd:].copy(), self.ekf.P[nd:, nd:].copy())
        if self.update_method == "filterpy":
            self.ekf.update(zz, hj, hx, R=RR)
        else:
            e = self.ekf
            H = hj(e.x)
            PHt = e.P @ H.T
            S = H @ PHt + RR
            SI = inv_small(S)
            K = PHt @ SI
            e.y = zz - hx(e.x)
            e.x = e.x + K @ e.y
            P = e.P - K @ PHt.T
            e.P = 0.5 * (P + P.T)
            e.SI = SI
        if frozen is not None:  # parameter updates paused: only the dynamic states move
            self.ekf.x[nd:], self.ekf.P[nd:, nd:] = frozen
        y = self.ekf.y
        self._record_nis(float(y @ self.ekf.SI @ y) * (self.m / max(1, len(zz))))
        self.ekf.x = model.clamp(self.ekf.x * s) / s

    def _record_nis(self, nis: float) -> None:
        """The NIS of the last update into the window of the divergence test."""
        self.nis = nis
        if len(self._nis) == self._nis.maxlen:
            self._nis_sum -= self._nis[0]
        self._nis.append(nis)
        self._nis_sum += nis

    def _check(self) -> None:
        """Divergence guard: NIS window test and positive definiteness of P."""
        if len(self._nis) == self._nis.maxlen:
            mean = self._nis_sum / len(self._nis)
            self.health.nis_window_mean = mean
            if mean > self._nis_limit:
                if self._over_since is None:
                    self._over_since = self.t_ns
                elif (self.t_ns - self._over_since) * 1e-9 >= self.tuning.nis_persist:
                    self.reset(self._diverged_reason(len(self._nis), mean))
                    return
            else:
                self._over_since = None
        if not kernels.covariance_healthy(self.ekf.P, self.ekf.x):
            self.reset(UNHEALTHY)
