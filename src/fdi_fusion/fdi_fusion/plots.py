"""PNG figures of a bag analysis in the style of the paper's figures: parameter estimates with
their 3-sigma band and the true value, residual statistics against their thresholds, fault
windows shaded and decisions marked."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # after selecting the backend
import numpy as np

from .analysis import BagAnalysis, estimate_series

# (filter, estimate, ground-truth channel, label, unit scale, unit)
ESTIMATE_PANELS = [
    *[("ddv", f"coil_resistance_{j}", f"ddv.coil_resistance_{j}", f"R_C{j}", 1.0, "ohm") for j in range(1, 5)],
    ("ddv", "coulomb_friction", "ddv.coulomb_friction", "F_C", 1.0, "N"),
    ("ddv", "viscous_damping", "ddv.viscous_damping", "D_vis", 1.0, "N s/m"),
    *[("ddv", f"sensor_bias_{j}", f"ddv.sensor_bias_{j}", f"S_b{j}", 1.0, "V") for j in range(1, 5)],
    *[(f"cyl{j}", "inner_leakage", f"cyl{j}.inner_leakage", f"K_Li system {j}", 1e12, "1e-12 m^3/(s Pa)")
      for j in (1, 2)],
]


def _shade(ax, a: BagAnalysis, end: float) -> None:
    for f in a.faults:
        ax.axvspan(f.onset, end, color="tab:red", alpha=0.08, lw=0)
    for d in a.decisions.values():
        ax.axvline(d.isolated_at, color="tab:red", lw=0.8, ls="--")


def _truth_series(a: BagAnalysis, channel: str) -> tuple[np.ndarray, np.ndarray]:
    tr = a.traces
    return np.asarray(tr.truth_t), np.array([d.get(channel, np.nan) for d in tr.truth])


def plot_estimates(a: BagAnalysis, path: Path) -> Path:
    panels = [p for p in ESTIMATE_PANELS if p[0] in a.traces.estimates]
    cols = 4
    rows = max(1, -(-len(panels) // cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.4 * rows), sharex=True, squeeze=False)
    end = a.span_s
    for ax, (filt, name, truth, label, scale, unit) in zip(axes.flat, panels):
        t, v, sd = estimate_series(a.traces, filt, name)
        ax.plot(t, v * scale, color="tab:blue", lw=1.0, label="EKF estimate")
        ax.fill_between(t, (v - 3 * sd) * scale, (v + 3 * sd) * scale, color="tab:blue", alpha=0.2, lw=0,
                        label="+-3 sd")
        if a.traces.truth:
            tt, tv = _truth_series(a, truth)
            tv = np.where(np.abs(tv) > 1e5 * max(np.nanmedian(np.abs(tv)), 1e-30), np.nan, tv)  # open coil: off scale
            ax.plot(tt, tv * scale, color="k", lw=0.9, ls=":", label="true value")
        _shade(ax, a, end)
        ax.set_title(f"{label} ({unit})", fontsize=9)
        ax.tick_params(labelsize=7)
        finite = v[np.isfinite(v)] * scale
        if finite.size:
            lo, hi = np.percentile(finite, [1, 99])
            pad = 0.2 * (hi - lo) + 1e-12 + 0.05 * abs(hi)
            ax.set_ylim(lo - pad, hi + pad)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)", fontsize=8)
    fig.suptitle(f"EKF parameter estimates: {Path(a.bag).name} (faults shaded, decisions dashed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_residuals(a: BagAnalysis, path: Path) -> Path:
    tr = a.traces
    names = list(tr.residual_ratio)
    fig, axes = plt.subplots(len(names), 1, figsize=(10, 1.3 * len(names) + 1), sharex=True, squeeze=False)
    t = np.asarray(tr.residual_t)
    for ax, name in zip(axes[:, 0], names):
        ax.semilogy(t, np.maximum(np.asarray(tr.residual_ratio[name]), 1e-3), color="tab:green", lw=0.8)
        ax.axhline(1.0, color="tab:red", lw=0.8)
        _shade(ax, a, a.span_s)
        ax.set_ylabel(name.replace("set_of_models.", "set.").replace("nonlinear.", "nl.").replace("secondary.", "sec."),
                      fontsize=7, rotation=0, ha="right")
        ax.tick_params(labelsize=7)
    axes[-1, 0].set_xlabel("time (s)", fontsize=8)
    fig.suptitle("parity residuals: |filtered mean| / threshold (alarm above 1)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
