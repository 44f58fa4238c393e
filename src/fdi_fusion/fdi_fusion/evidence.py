"""Symptoms: named, confirmed boolean evidence from EKF estimate frames and parity residual frames.

EKF symptoms ``E.<filter>.<test>`` come from :class:`~fdi_fusion.detectors.ParameterTest` on the
estimate frames (value, ``.sd``, ``.support``) plus a chi-square test of the windowed NIS;
parity symptoms ``P.<residual>`` come from the residual frames' alarm flags (the parity node
already tests each statistic at P_fa 1e-7 per sample). Every symptom goes through a
:class:`~fdi_fusion.detectors.Confirmation` and records when it was first confirmed, its last
value (for the magnitude) and which method saw it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from actuator_sim.parameters import COILS, CYLINDER, DDV, HYDRAULIC_SYSTEMS

from .detectors import Confirmation, ParameterTest, chi_square_limit, chi_square_median_limit


@dataclass
class Symptom:
    name: str
    method: str  # "ekf" or "parity"
    confirm: Confirmation
    active: bool = False
    since: float | None = None  # time it was (last) confirmed
    value: float = float("nan")  # EKF: the estimate; parity: the secondary level when there is one


@dataclass
class EvidenceOptions:
    parameter_false_alarm: float = 1e-6  # per evaluation of an EKF parameter test (50 Hz)
    nis_false_alarm: float = 1e-6
    nis_fast_frames: int = 9  # estimate frames (0.18 s at 50 Hz) of the fast innovation test (median; odd)
    nis_fast_release: float = 0.2  # s
    ekf_confirm: float = 0.2  # s the test must hold
    # cylinder filters: a leak or wear is a slow plant fault, while a fast ram step (a demand jump)
    # throws the leakage estimate up for a few tenths of a second with a small sd
    cylinder_confirm: float = 1.0
    parity_confirm: float = 0.005
    release: float = 1.0  # s without the raw test before a symptom is released
    min_support: float = 0.5
    # healthy bands (relative to nominal unless stated); coil heating of +40 K is +16 % R
    coil_low: float = 0.75
    coil_high: float = 1.3
    # an open coil: the EKF cannot estimate R beyond some 3-4 R0 (no current, R unobservable), so
    # above 2.5 R0 (40 % of the current left) a coil is reported open
    coil_break: float = 2.5
    sensor_bias_band: float = 0.05  # V
    sensor_hard_band: float = 3.0  # V
    sensor_scale_band: float = 0.03
    friction_high: float = 1.6
    damping_high: float = 2.0  # the healthy D_vis estimate is 15-20 % high and weakly identified (docs/ekf.md)
    leakage_high: float = 3.0
    overlap_low: float = 0.5
    # the parity node's line fit of each LVDT against the median of the others (hardware redundancy)
    fit_confirm: float = 0.1  # s
    fit_min_spread: float = 0.2  # V: the others' median must move this much (std over the fit's 0.2 s)
    stuck_slope: float = 0.2  # a lane whose slope is below this no longer follows the spool (stuck sensor)
    fit_max_residual: float = 0.03  # V rms: a worse fit (a step inside the fit's memory) is no evidence


def ekf_tests(o: EvidenceOptions) -> dict[str, list[tuple[str, ParameterTest]]]:
    """Per filter: (symptom name, test) pairs on that filter's parameter estimates."""
    p, c = DDV.default(), CYLINDER.default()
    pfa, sup = o.parameter_false_alarm, o.min_support

    def t(name, nominal, low, high):
        return ParameterTest(name, nominal, low, high, pfa, sup)

    ddv = []
    for j in range(1, COILS + 1):
        r = f"coil_resistance_{j}"
        r0 = p[DDV.idx(r)]
        ddv += [(f"E.R{j}.low", t(r, r0, o.coil_low * r0, None)),
                (f"E.R{j}.high", t(r, r0, None, o.coil_high * r0)),
                (f"E.R{j}.break", t(r, r0, None, o.coil_break * r0))]
        b, s = f"sensor_bias_{j}", f"sensor_scale_{j}"
        s0 = p[DDV.idx(s)]
        ddv += [(f"E.Sb{j}", t(b, 0.0, -o.sensor_bias_band, o.sensor_bias_band)),
                (f"E.Sb{j}.hard", t(b, 0.0, -o.sensor_hard_band, o.sensor_hard_band)),
                (f"E.Skf{j}", t(s, s0, (1 - o.sensor_scale_band) * s0, (1 + o.sensor_scale_band) * s0))]
    fc, dv = p[DDV.idx("coulomb_friction")], p[DDV.idx("viscous_damping")]
    ddv += [("E.F_C.high", t("coulomb_friction", fc, None, o.friction_high * fc)),
            ("E.D_vis.high", t("viscous_damping", dv, None, o.damping_high * dv))]
    out = {"ddv": ddv}
    kli, ov = c[CYLINDER.idx("inner_leakage")], c[CYLINDER.idx("overlap_1")]
    for j in range(1, HYDRAULIC_SYSTEMS + 1):
        out[f"cyl{j}"] = [(f"E.cyl{j}.K_Li.high", t("inner_leakage", kli, None, o.leakage_high * kli)),
                          (f"E.cyl{j}.overlap.low", t("overlap_mean", ov, o.overlap_low * ov, None))]
    return out


# parity residuals used as evidence (the families whose signatures are measured in docs/parity.md)
PARITY_EVIDENCE = {
    "P.u": "nonlinear.u_independent", "P.yx": "nonlinear.yx_independent", "P.yi": "nonlinear.yi_independent",
    **{f"P.lane{j}": f"set_of_models.lane{j}" for j in range(1, COILS + 1)},
    "P.f_R": "secondary.f_R", "P.f_u": "secondary.f_u", "P.f_yi": "secondary.f_yi",
}


@dataclass
class Evidence:
    """All symptoms, updated from frames; ``stamp`` of the latest input per source."""

    options: EvidenceOptions = field(default_factory=EvidenceOptions)

    def __post_init__(self) -> None:
        o = self.options
        self.tests = ekf_tests(o)
        self.symptoms: dict[str, Symptom] = {}
        for tests in self.tests.values():
            for name, _ in tests:
                confirm = o.cylinder_confirm if name.startswith("E.cyl") else o.ekf_confirm
                self.symptoms[name] = Symptom(name, "ekf", Confirmation(confirm, o.release))
        for f in self.tests:
            self.symptoms[f"E.{f}.nis"] = Symptom(f"E.{f}.nis", "ekf", Confirmation(o.ekf_confirm, o.release))
            self.symptoms[f"E.{f}.nis_fast"] = Symptom(f"E.{f}.nis_fast", "ekf",
                                                       Confirmation(o.ekf_confirm, o.nis_fast_release))
        for name in PARITY_EVIDENCE:
            self.symptoms[name] = Symptom(name, "parity", Confirmation(o.parity_confirm, o.release))
        for j in range(1, COILS + 1):
            for name in (f"P.Skf{j}", f"P.stuck{j}"):
                self.symptoms[name] = Symptom(name, "parity", Confirmation(o.fit_confirm, o.release))
        # the EKF reports the mean NIS over its last 500 updates (actuator_ekf Tuning.nis_window)
        # and each frame its last NIS: the median of the last frames' tells within 0.2 s whether the
        # filter explains the data now (the 500-update window keeps a transient for seconds)
        self.nis_fast_limit = {f: chi_square_median_limit(o.nis_fast_frames, 2 * COILS if f == "ddv" else 2,
                                                          o.nis_false_alarm) for f in self.tests}
        self._nis_recent: dict[str, deque[float]] = {f: deque(maxlen=o.nis_fast_frames) for f in self.tests}
        self.nis_limit = {f: chi_square_limit(500, 2 * COILS if f == "ddv" else 2, o.nis_false_alarm)
                          for f in self.tests}
        self.estimates: dict[str, dict[str, float]] = {}
        self.levels: dict[str, float] = {}
        self._parity_cols: tuple[tuple[str, ...], list[tuple[str, int, int, int]], dict[str, int]] | None = None

    def active(self) -> set[str]:
        return {n for n, s in self.symptoms.items() if s.active}

    def _set(self, name: str, raw: bool, t: float, value: float = float("nan")) -> None:
        s = self.symptoms[name]
        state = s.confirm.update(raw, t)
        if state and not s.active:
            s.since = t
        s.active = state
        if raw:
            s.value = value  # the value while the test holds (a gated or reset EKF does not erase it)

    # -- EKF estimate frames ---------------------------------------------------------------
    def update_ekf(self, filter_name: str, t: float, names: Sequence[str], values: Sequence[float]) -> None:
        if filter_name not in self.tests:
            raise ValueError(f"unknown filter {filter_name!r}; known: {', '.join(self.tests)}")
        d = dict(zip(names, (float(v) for v in values)))
        if filter_name.startswith("cyl"):
            # the mean overlap of the edges the data supports (the pilot profile excites the four
            # edges unevenly: some stay unsupported for seconds)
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
        self.estimates[filter_name] = d
        updates = d.get("parameter_updates", 1.0) >= 0.5
        for name, test in self.tests[filter_name]:
            v = d.get(test.parameter, np.nan)
            raw = updates and test.evaluate(v, d.get(f"{test.parameter}.sd", np.nan),
                                            d.get(f"{test.parameter}.support", 1.0))
            self._set(name, raw, t, v)
        nis = d.get("nis_window_mean", np.nan)
        self._set(f"E.{filter_name}.nis", bool(np.isfinite(nis) and nis > self.nis_limit[filter_name]), t, nis)
        recent = self._nis_recent[filter_name]
        last = d.get("nis", np.nan)
        if np.isfinite(last):
            recent.append(last)
        fast = float(np.median(recent)) if len(recent) == recent.maxlen else np.nan
        self._set(f"E.{filter_name}.nis_fast", bool(fast > self.nis_fast_limit[filter_name]), t, fast)

    # -- parity residual frames ------------------------------------------------------------
    def update_parity(self, t: float, names: Sequence[str], values: Sequence[float]) -> None:
        names = tuple(names)
        if self._parity_cols is None or self._parity_cols[0] != names:
            idx = {n: k for k, n in enumerate(names)}
            cols = []
            for sym, res in PARITY_EVIDENCE.items():
                if f"{res}.alarm_mean" in idx:
                    level = idx.get(f"{res}.level", -1)
                    cols.append((sym, idx[f"{res}.alarm_mean"], idx[f"{res}.alarm_var"], level))
            levels = {f: idx[f"secondary.{f}.level"] for f in ("f_R", "f_d", "f_u", "f_yi", "f_yx")
                      if f"secondary.{f}.level" in idx}
            levels.update({f"offset{j}": idx[f"spool_offset.{j}"] for j in range(1, COILS + 1)
                           if f"spool_offset.{j}" in idx})
            levels.update({f"{q}{j}": idx[f"spool_fit.{q}.{j}"] for q in ("slope", "intercept", "spread", "residual")
                           for j in range(1, COILS + 1) if f"spool_fit.{q}.{j}" in idx})
            self._parity_cols = (names, cols, levels)
        v = np.asarray(values, dtype=float)
        for sym, km, kv, kl in self._parity_cols[1]:
            raw = bool(v[km] > 0.5 or v[kv] > 0.5)
            self._set(sym, raw, t, float(v[kl]) if kl >= 0 else float("nan"))
        for f, k in self._parity_cols[2].items():
            self.levels[f] = float(v[k])
        if "slope1" in self.levels:
            self._lane_fit(t)

    def _lane_fit(self, t: float) -> None:
        """``P.Skf<j>``: lane j's LVDT scale differs from the others' (relative slope beyond the
        scale band); ``P.stuck<j>``: it no longer follows them (slope near 0: stuck at 0 V or
        +-10 V). Tested only while the spool moves enough for a slope to mean something and the line
        explains the lane (no step inside the fit's memory, as when a bias appears); otherwise both
        keep their state (no information is not evidence of health)."""
        o, lv = self.options, self.levels
        for j in range(1, COILS + 1):
            if not (lv[f"spread{j}"] >= o.fit_min_spread and lv[f"residual{j}"] <= o.fit_max_residual):
                continue
            slope = lv[f"slope{j}"]
            self._set(f"P.Skf{j}", slope >= o.stuck_slope and abs(slope - 1.0) > o.sensor_scale_band, t, slope - 1.0)
            self._set(f"P.stuck{j}", slope < o.stuck_slope, t, lv[f"intercept{j}"])

    def reset(self) -> None:
        for recent in self._nis_recent.values():
            recent.clear()
        for s in self.symptoms.values():
            s.confirm.reset()
            s.active, s.since, s.value = False, None, float("nan")
