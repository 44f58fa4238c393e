"""Design of the four residual families of paper section 4.3 from one DDV parameter vector.

- ``primary``: three structured Chow-Willsky relations on the equivalent-coil model (eq. 10),
  independent of U, of y_x and of y_i (Table 1).
- ``secondary``: an orthonormal parity basis and one linear transformation per fault
  (f_R, f_d, f_u, f_yi, f_yx) maximizing its sensitivity against the other faults (Table 2), with
  a fault-level estimate per residual (Fig. 5).
- ``nonlinear``: the primary relations re-designed along the trajectory: the model is linearized
  at the spool speed measured over the window (arctan friction, paper Figs. 6-7), from a table
  of designs over the speed range, interpolated per sample.
- ``set_of_models``: four robust residuals on the four-coil model after Lou, Willsky & Verghese:
  residual j is decoupled from spool sensor j and optimized over a set of models with the damping
  along the speed range (Fig. 8) and the other coils' resistances in {0.5, 0.7, 1, 1.3, 1.5} R,
  so it reacts to coil j and to the other lanes' sensors (Fig. 9).

Every linear residual, every sensitivity the level estimates need and the speed estimate are rows
of one matrix acting on the raw window, so that a sample costs one matrix-vector product.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from actuator_sim import ddv
from actuator_sim.parameters import COILS, DDV, SensorSpec

from .linear_model import N_RAW, RAW_I, RAW_Y, LinearModel, equivalent_coil_model, equivalent_damping, full_model
from .parity import embed, entry_toeplitz, output_rows, parity_basis, stack, structured_residual, window_operator

PRIMARY = ("u_independent", "yx_independent", "yi_independent")
SECONDARY = ("f_R", "f_d", "f_u", "f_yi", "f_yx")
SET_OF_MODELS = tuple(f"lane{j}" for j in range(1, COILS + 1))
FAMILIES = ("primary", "secondary", "nonlinear", "set_of_models")
# units of the secondary fault-level estimates (equivalent coil: lane-mean signals)
LEVEL_UNITS = {"f_R": "ohm", "f_d": "N*s/m", "f_u": "V", "f_yi": "A", "f_yx": "V"}


@dataclass
class DesignOptions:
    """Orders, operating envelope and model set of the design (config/parity.yaml ``design.*``)."""

    sample_time: float = 1.0e-3  # s
    supply_pressure_difference: float = 206.8e5 - 5.0e5  # pS - pR (Pa) at which the models are linearized
    primary_order: int = 4  # s: window of s + 1 samples (6 relations with 2 outputs and 4 states)
    primary_speed: float = 0.0  # m/s: linearization speed of the primary model (0: friction slope at rest)
    nonlinear_max_speed: float = 0.3  # m/s: speed range of the trajectory linearization table
    nonlinear_nodes: int = 81
    set_order: int = 3  # window of the four-coil set-of-models residuals
    set_speeds: tuple[float, ...] = (1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1, 0.2)  # Fig. 8 damping nodes
    resistance_factors: tuple[float, ...] = (0.5, 0.7, 1.0, 1.3, 1.5)
    decoupling_weight: float = 100.0  # weight of the other faults in the secondary transformation
    nuisance_weight: float = 1.0e4  # weight of the friction the linear model lacks (secondary)
    set_robustness_weight: float = 1.0e6  # weight of the model-set mismatch against noise (set of models)
    set_sensor_offset: float = 1.0e-4  # m: spool sensor offset the set-of-models residuals are made sensitive to
    current_rms: float = 0.3  # A: current level (operating envelope of the design)
    speed_rms: float = 5e-3  # m/s: spool speed level
    position_rms: float = 3e-4  # m: spool position level


@dataclass
class Design:
    """All residual rows on the raw window, plus what the per-sample evaluation needs."""

    window: int  # samples in the raw window
    names: dict[str, tuple[str, ...]]  # family -> residual names
    linear: np.ndarray  # rows: primary, secondary, set_of_models residuals, then auxiliary rows
    linear_slices: dict[str, slice]
    level_gain: np.ndarray  # (5,) secondary additive sensitivities (NaN for the parametric f_R, f_d)
    sensitivity_rows: slice  # rows of ``linear`` giving the online sensitivity of f_R, f_d
    speed_row: int  # row of ``linear`` giving the spool speed over the window (m/s)
    nonlinear_nodes: np.ndarray  # asinh(speed / v_F) of the table nodes
    nonlinear_table: np.ndarray  # (nodes, 3, window*N_RAW)
    friction_velocity: float
    design_seconds: float = 0.0
    parameters: np.ndarray = field(default_factory=lambda: DDV.default())

    @property
    def size(self) -> int:
        return sum(len(v) for v in self.names.values())


def _typical_state(p: np.ndarray, dp: float, o: DesignOptions, reduced: bool) -> tuple[np.ndarray, float]:
    """Magnitudes of the states and of the voltage in the operating envelope (design scaling)."""
    x, u = ddv.equilibrium(o.position_rms, dp, p)
    x = np.abs(x)
    x[ddv.I_YDOT] = o.speed_rms
    x[:COILS] = np.maximum(x[:COILS], p[DDV.idx("leakage_inductance")] * o.current_rms + x[ddv.I_PSI_H])
    volt = max(abs(float(u[0])), o.current_rms * float(np.mean(p[:COILS])))
    if reduced:
        return np.concatenate(([x[0]], x[COILS:])), volt
    return x, volt


def _scaled_stack(model: LinearModel, s: int, xs: np.ndarray, volt: float) -> np.ndarray:
    """[O*diag(x_typ), T*diag(u_typ)] of a model: its unknown-state and input directions, scaled."""
    O, T = stack(model, s)
    m = len(model.input_names)
    us = np.tile([volt] * (m - 1) + [0.0], s + 1)  # the affine input is exact, not uncertain
    return np.hstack((O * xs, T * us))


def _primary(p: np.ndarray, o: DesignOptions, sensors: SensorSpec | None, speed: float) -> np.ndarray:
    dp, Ts, s = o.supply_pressure_difference, o.sample_time, o.primary_order
    model = equivalent_coil_model(p, dp, Ts, speed=speed, sensors=sensors)
    # the free directions go to robustness against the damping change between rest and motion
    xs, volt = _typical_state(p, dp, o, reduced=True)
    alt = equivalent_coil_model(p, dp, Ts, damping=equivalent_damping(p, max(o.speed_rms, abs(speed) + o.speed_rms)),
                                sensors=sensors)
    robust = _scaled_stack(alt, s, xs, volt) - _scaled_stack(model, s, xs, volt)
    return np.vstack([
        structured_residual(model, s, exclude_inputs=("U_eq",), robust_to=robust),
        structured_residual(model, s, exclude_outputs=("yS",), robust_to=robust),
        structured_residual(model, s, exclude_outputs=("i",), robust_to=robust),
    ])


def _secondary(p: np.ndarray, o: DesignOptions,
               sensors: SensorSpec | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(residual rows, additive level gains, sensitivity rows of f_R and f_d) on the s+1 window."""
    dp, Ts, s = o.supply_pressure_difference, o.sample_time, o.primary_order
    model = equivalent_coil_model(p, dp, Ts, speed=o.primary_speed, sensors=sensors)
    W, _, T = parity_basis(model, s)
    op = window_operator(model, s, T)
    Tv = entry_toeplitz(model, s, model.voltage_input[:, 0] * COILS)  # per V of U_eq
    Tf = entry_toeplitz(model, s, model.force_input)  # per N of spool force
    ones, ramp = np.ones(s + 1), np.linspace(-0.5, 0.5, s + 1)
    acc = o.speed_rms * 2.0 * math.pi * 5.0 * Ts * s  # speed change over the window at ~5 Hz
    di = o.current_rms * 2.0 * math.pi * 5.0 * Ts * s
    i_rows = output_rows(model, s, ("i",))
    y_rows = output_rows(model, s, ("yS",))
    e_i, e_y = np.zeros(op.shape[0]), np.zeros(op.shape[0])
    e_i[i_rows] = model.output_map[0, RAW_I][0] * COILS  # per A on the mean current
    e_y[y_rows] = model.output_map[1, RAW_Y][0] * COILS  # per V on the mean spool signal
    # fault directions in the parity space; parametric faults modulate their entry by a signal
    # (R by the current, d by the spool speed), represented over the window by level and slope
    dirs = {
        "f_R": W @ Tv @ np.column_stack((ones * o.current_rms, ramp * di)),
        "f_d": W @ Tf @ np.column_stack((ones * o.speed_rms, ramp * acc)),
        "f_u": (W @ Tv @ ones)[:, None],
        "f_yi": (W @ e_i)[:, None],
        "f_yx": (W @ e_y)[:, None],
    }
    unit = {"f_R": 0.1 * p[0], "f_d": 20.0, "f_u": 0.1, "f_yi": 0.01, "f_yx": 0.05}  # fault sizes to separate
    gram = {k: (d * unit[k]) @ (d * unit[k]).T for k, d in dirs.items()}
    # nuisance: the Coulomb friction the linear model lacks acts as an unknown spool force
    fc = p[DDV.idx("coulomb_friction")]
    slope = fc * 2.0 / math.pi / p[DDV.idx("friction_velocity")]  # friction slope at rest (N s/m)
    friction = W @ Tf @ np.column_stack((ones * fc, ramp * fc, ones * slope * o.speed_rms, ramp * slope * acc))
    nuisance = o.nuisance_weight * friction @ friction.T
    rows, gains = [], []
    for name in SECONDARY:
        others = sum(g for k, g in gram.items() if k != name) + (nuisance if name != "f_d" else 0.0)
        vals, vecs = scipy.linalg.eigh(gram[name], o.decoupling_weight * others + np.eye(W.shape[0]))
        t = vecs[:, -1] / np.linalg.norm(vecs[:, -1])
        if name in ("f_u", "f_yi", "f_yx"):
            gain = float(t @ dirs[name][:, 0])
            if gain < 0:
                t, gain = -t, -gain
        else:
            gain = math.nan
            if float(t @ dirs[name][:, 0]) < 0:
                t = -t
        rows.append(t @ W @ op)
        gains.append(gain)
    rows = np.array(rows)
    # online sensitivities of the parametric faults: -i(t) enters like a voltage, -ydot(t) like a force
    eye = np.eye(s + 1)
    sel_i = np.zeros(N_RAW)
    sel_i[RAW_I] = 1.0 / COILS
    # t W Tv: weights on the window's input samples; times -i(t) (R) or -ydot(t) (d)
    wR = _transform_of(rows[0], W, op) @ W @ Tv
    wd = _transform_of(rows[1], W, op) @ W @ Tf
    sens = np.vstack((-(wR @ np.kron(eye, sel_i[None, :])), -(wd @ _interval_speeds(s, p, Ts))))
    return rows, np.array(gains), sens


def _transform_of(row: np.ndarray, W: np.ndarray, op: np.ndarray) -> np.ndarray:
    """Recover ``t`` from a secondary row ``t W op`` (W op has full row rank)."""
    return np.linalg.lstsq((W @ op).T, row, rcond=None)[0]


def _interval_speeds(s: int, p: np.ndarray, Ts: float) -> np.ndarray:
    """(s+1, (s+1)*N_RAW): mean spool speed over each sample interval of the window (m/s), from
    the lane-mean LVDT signal; the last interval (after the newest sample) repeats the one before."""
    scale = float(np.mean(p[DDV.idx("sensor_scale_1"):DDV.idx("sensor_scale_1") + COILS]))
    Ts_inv = 1.0 / Ts
    rows = np.zeros((s + 1, (s + 1) * N_RAW))
    for k in range(s + 1):
        a, b = (k, k + 1) if k < s else (s - 1, s)
        rows[k, b * N_RAW + RAW_Y.start:b * N_RAW + RAW_Y.stop] += Ts_inv / COILS / scale
        rows[k, a * N_RAW + RAW_Y.start:a * N_RAW + RAW_Y.stop] -= Ts_inv / COILS / scale
    return rows


def _speed_row(s: int, p: np.ndarray, Ts: float) -> np.ndarray:
    """Mean spool speed over the window (m/s) from the lane-mean LVDT signal."""
    return _interval_speeds(s, p, Ts)[:s].mean(axis=0)


def _nonlinear_table(p: np.ndarray, o: DesignOptions, sensors: SensorSpec | None) -> tuple[np.ndarray, np.ndarray]:
    vf = p[DDV.idx("friction_velocity")]
    a = math.asinh(o.nonlinear_max_speed / vf)
    nodes = np.linspace(-a, a, o.nonlinear_nodes)
    table = np.array([_primary(p, o, sensors, speed=vf * math.sinh(q)) for q in nodes])
    # keep each residual's sign continuous along the speed axis, outward from rest
    mid = len(nodes) // 2
    for rng in (range(mid + 1, len(nodes)), range(mid - 1, -1, -1)):
        for k in rng:
            prev = k - 1 if k > mid else k + 1
            for r in range(table.shape[1]):
                if table[k, r] @ table[prev, r] < 0:
                    table[k, r] = -table[k, r]
    return nodes, table


def top_direction(F: np.ndarray, metric: np.ndarray, rtol: float = 1e-6) -> np.ndarray:
    """The unit direction ``u`` maximizing ``|F' u|^2 / u' metric u`` (the generalized eigenvector
    of ``(F F', metric)`` with the largest eigenvalue), made unique. Where that eigenvalue is
    repeated (within ``rtol``) the eigenvector is any of a subspace, and the one the solver returns
    depends on rounding: the set-of-models problem of the other lanes' three spool sensors has a
    2-dimensional top eigenspace (the combinations of the three offsets that sum to zero), and the
    lane residuals made with one and with two OpenBLAS threads were 23 degrees apart, so a design
    made in a Dask worker differed from the node's. There the direction is the eigenspace's
    projection of the first column of ``F`` the eigenspace sees (for the sum-zero space of three
    sensors: weights 2, -1, -1, the combination whose smallest sensitivity is largest), which
    does not depend on the basis the solver picked; the sign puts the largest entry positive."""
    vals, vecs = scipy.linalg.eigh(F @ F.T, metric)
    top = vecs[:, vals >= vals[-1] * (1.0 - rtol)]
    if top.shape[1] == 1:
        u = top[:, 0]
    else:
        seen = top.T @ F  # each column's coordinates in the eigenspace (metric-orthonormal basis)
        k = int(np.argmax(np.linalg.norm(seen, axis=0) > 1e-6 * np.max(np.linalg.norm(seen, axis=0))))
        u = top @ seen[:, k]
    u = u / np.linalg.norm(u)
    return -u if u[np.argmax(np.abs(u))] < 0 else u


def _set_of_models(p: np.ndarray, o: DesignOptions, sensors: SensorSpec | None) -> np.ndarray:
    """Four robust residuals (Lou, Willsky & Verghese) on the four-coil model."""
    dp, Ts, s = o.supply_pressure_difference, o.sample_time, o.set_order
    xs, volt = _typical_state(p, dp, o, reduced=False)
    dampings = [equivalent_damping(p, v) for v in o.set_speeds]
    d_nom = float(np.exp(np.mean(np.log(dampings))))
    nominal = full_model(p, dp, Ts, damping=d_nom, sensors=sensors)
    O0, T0 = stack(nominal, s)
    m = len(nominal.input_names)
    us = np.tile([volt] * (m - 1) + [0.0], s + 1)

    def mismatch(q: np.ndarray, d: float) -> np.ndarray:
        O, T = stack(full_model(q, dp, Ts, damping=d, sensors=sensors), s)
        return np.hstack((O * xs, (T - T0) * us))

    # the Coulomb friction beyond the local damping acts as an unknown spool force over the window
    fc = p[DDV.idx("coulomb_friction")]
    friction = entry_toeplitz(nominal, s, nominal.force_input) @ np.column_stack(
        (np.ones(s + 1) * fc, np.linspace(-0.5, 0.5, s + 1) * fc))

    rows = []
    for j in range(COILS):
        blocks = []
        for d in dampings:
            for c in range(COILS):
                if c == j:
                    continue
                for f in o.resistance_factors:
                    q = p.copy()
                    q[c] *= f
                    blocks.append(mismatch(q, d))
        Z = np.hstack(blocks + [friction * math.sqrt(len(blocks))])
        coil = []
        for f in (0.5, 1.5):
            q = p.copy()
            q[j] *= f
            coil.append(mismatch(q, d_nom) - mismatch(p, d_nom))
        # and to the other lanes' spool sensors (offset set_sensor_offset over the window, noise units)
        sensor = []
        for c in range(COILS):
            if c != j:
                e = np.zeros((O0.shape[0], 1))
                e[output_rows(nominal, s, (f"yS{c + 1}",)), 0] = nominal.output_map[COILS + c, RAW_Y.start + c] \
                    * p[DDV.idx("sensor_scale_1") + c] * o.set_sensor_offset
                sensor.append(e)
        keep = np.setdiff1d(np.arange(O0.shape[0]), output_rows(nominal, s, (f"yS{j + 1}",)))
        Zk = Z[keep]
        robust = Zk @ Zk.T / np.linalg.norm(Zk, 2) ** 2 * o.set_robustness_weight + np.eye(len(keep))
        # the most sensitive robust direction for the coil and for the sensors, combined: one
        # residual per lane that sees both (a single generalized eigenvector picks one of them)
        v = np.zeros(len(keep))
        for F in (np.hstack(coil), np.hstack(sensor)):
            u = top_direction(F[keep], robust)
            # the two directions are orthogonal for the nominal set (|u v| ~ 1e-14): aligning on the
            # sign of that rounding made the lane residual depend on the BLAS threads; each is
            # sign-fixed, and only a clear overlap is aligned (no cancellation)
            v = v + (-u if u @ v < -1e-6 else u)
        w = np.zeros(O0.shape[0])
        w[keep] = v / np.linalg.norm(v)
        if w[np.argmax(np.abs(w))] < 0:
            w = -w
        rows.append(w @ window_operator(nominal, s, T0))
    return np.array(rows)


def design(p: np.ndarray | None = None, options: DesignOptions | None = None,
           sensors: SensorSpec | None = None) -> Design:
    """Design every family for the DDV parameters ``p`` (``actuator_sim.parameters.DDV`` vector)."""
    t0 = time.perf_counter()
    p = DDV.default() if p is None else np.asarray(p, dtype=float).copy()
    DDV.validate(p)
    o = options or DesignOptions()
    window = max(o.primary_order, o.set_order) + 1
    prim = _primary(p, o, sensors, o.primary_speed)
    sec, gains, sens = _secondary(p, o, sensors)
    som = _set_of_models(p, o, sensors)
    nodes, table = _nonlinear_table(p, o, sensors)
    sp = _speed_row(o.primary_order, p, o.sample_time)
    blocks = [embed(prim, o.primary_order, window), embed(sec, o.primary_order, window),
              embed(som, o.set_order, window), embed(sens, o.primary_order, window),
              embed(sp, o.primary_order, window)]
    linear = np.vstack(blocks)
    n1, n2, n3 = len(PRIMARY), len(SECONDARY), len(SET_OF_MODELS)
    slices = {"primary": slice(0, n1), "secondary": slice(n1, n1 + n2), "set_of_models": slice(n1 + n2, n1 + n2 + n3)}
    return Design(
        window=window,
        names={"primary": PRIMARY, "secondary": SECONDARY, "nonlinear": PRIMARY, "set_of_models": SET_OF_MODELS},
        linear=linear, linear_slices=slices, level_gain=gains,
        sensitivity_rows=slice(n1 + n2 + n3, n1 + n2 + n3 + 2), speed_row=n1 + n2 + n3 + 2,
        nonlinear_nodes=nodes, nonlinear_table=embed(table.reshape(-1, table.shape[-1]), o.primary_order, window)
        .reshape(len(nodes), n1, -1),
        friction_velocity=float(p[DDV.idx("friction_velocity")]),
        design_seconds=time.perf_counter() - t0, parameters=p,
    )
