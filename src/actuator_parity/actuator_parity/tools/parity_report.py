"""Reproduce the paper's section 4.3 from our own simulation (seeded, ROS-free).

    parity_report calibrate [--output FILE]   thresholds from healthy pilot runs (P_fa per sample)
    parity_report tables                      Table 1 (primary) and Table 2 (secondary), measured
    parity_report fig9 [--output PNG]         set-of-models residuals (coil 2 and sensor 1 faults)
    parity_report nonlinear                   linear against nonlinear residual on the nonlinear plant
    parity_report fig5                        secondary f_R level with R 10 % faulty
    parity_report healthy [--minutes M]       alarms in a long healthy run at the default thresholds
    parity_report transients                  ram steps: alarms with and without the transient hold
"""

from __future__ import annotations

import argparse
import datetime
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from actuator_sim.parameters import DDV

from ..design import LEVEL_UNITS, PRIMARY, SECONDARY
from ..design_cache import nominal_design
from ..evaluation import calibrate
from ..generator import GeneratorOptions, ResidualGenerator
from ..offline import ResidualTrace, run_frames, simulate_frames
from ..thresholds_io import default_thresholds_path, dump, load

PILOT = {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6}
CALIBRATION_SEEDS = (101, 102)
P_FA = 1.0e-7
# Fig. 3: each fault for one second, healthy seconds between them
FAULT_WINDOWS = (
    ("f_R", {"kind": "coil_resistance", "lane": 0, "magnitude": 0.3}),
    ("f_d", {"kind": "damping", "lane": 0, "magnitude": 100.0}),
    ("f_u", {"kind": "coil_voltage", "lane": 1, "magnitude": 2.0}),
    ("f_yi", {"kind": "current_sensor", "lane": 1, "magnitude": 0.1}),
    ("f_yx", {"kind": "spool_sensor", "lane": 1, "magnitude": 5.0e-5}),
)
PAPER_TABLE1 = {"u_independent": ("", "σ", "", "μ", "μ"), "yx_independent": ("μ,σ", "σ", "μ", "μ", ""),
                "yi_independent": ("μ,σ", "σ", "μ", "", "μ")}
PAPER_TABLE2 = {"f_R": "X....", "f_d": ".X...", "f_u": "..X.X", "f_yi": "...XX", "f_yx": "..XX."}


def fault_scenario(seed: int = 21) -> tuple[dict, list[tuple[str, float]]]:
    faults, windows = [], []
    for k, (name, f) in enumerate(FAULT_WINDOWS):
        onset = 2.0 + 2.0 * k
        faults.append({**f, "onset": onset, "duration": 1.0})
        windows.append((name, onset))
    return {"duration": 2.0 + 2.0 * len(FAULT_WINDOWS), "seed": seed, "profile": PILOT, "faults": faults}, windows


def generator(thresholds=None) -> ResidualGenerator:
    if thresholds is None:
        thresholds, _ = load(default_thresholds_path())
    return ResidualGenerator(nominal_design(), thresholds, GeneratorOptions())


def run(scenario: dict, thresholds=None) -> ResidualTrace:
    frames, dt = simulate_frames(scenario)
    return run_frames(frames, dt, generator(thresholds))


def cmd_calibrate(args) -> int:
    means, variances = [], []
    for seed in CALIBRATION_SEEDS:
        tr = run({"duration": args.duration, "seed": seed, "profile": PILOT}, thresholds={})
        ok = slice(500, None)  # after the start transient of the filters
        means.append(tr.mean[ok])
        variances.append(tr.var[ok])
    th = calibrate(np.vstack(means), np.vstack(variances), P_FA)
    names = generator({}).names
    out = Path(args.output) if args.output else default_thresholds_path(source=True)
    dump(out, dict(zip(names, th)), {"false_alarm_probability": P_FA, "calibration": {
        "profile": "pilot", "seeds": list(CALIBRATION_SEEDS), "duration_s": args.duration,
        "date": datetime.date.today().isoformat()}})
    for n, t in zip(names, th):
        print(f"{n:30s} |mean| < {t.mean_limit:9.4g}   variance < {t.variance_limit:9.4g}")
    print(f"written {out}")
    return 0


def reaction(tr: ResidualTrace, name: str, onset: float, min_fraction: float = 0.05) -> str:
    """'μ', 'σ' or 'μ,σ' when that statistic alarms during >= min_fraction of the fault second."""
    j = tr.column(name)
    sel = (tr.t >= onset) & (tr.t < onset + 1.0)
    marks = [s for s, a in (("μ", tr.alarm_mean), ("σ", tr.alarm_var)) if a[sel, j].mean() >= min_fraction]
    return ",".join(marks)


def cmd_tables(args) -> int:
    sc, windows = fault_scenario(args.seed)
    tr = run(sc)
    healthy = (tr.t > 0.5) & (tr.t < 2.0)
    faults = [n for n, _ in windows]
    print(f"Table 1, primary residuals (measured, seed {args.seed}; paper in brackets)")
    print(f"{'':18s}" + "".join(f"{f:>14s}" for f in faults) + "   healthy")
    for r in PRIMARY:
        cells = [f"{reaction(tr, 'primary.' + r, t0) or '-'} [{p or '-'}]"
                 for (_, t0), p in zip(windows, PAPER_TABLE1[r])]
        j = tr.column("primary." + r)
        fa = int((tr.alarm_mean[healthy, j] | tr.alarm_var[healthy, j]).sum())
        print(f"{r:18s}" + "".join(f"{c:>14s}" for c in cells) + f"   {fa} alarms")
    print()
    print("Table 2, secondary residuals (X = reacts in mean or variance; paper in brackets)")
    print(f"{'':18s}" + "".join(f"{f:>10s}" for f in faults))
    for r in SECONDARY:
        cells = []
        for (_, t0), p in zip(windows, PAPER_TABLE2[r]):
            cells.append(f"{'X' if reaction(tr, 'secondary.' + r, t0) else '-'} [{'X' if p == 'X' else '-'}]")
        print(f"{r:18s}" + "".join(f"{c:>10s}" for c in cells))
    print(f"  (cosine between a constant spool force and a constant LVDT offset in the parity space: "
          f"{force_offset_cosine():.5f})")
    print()
    print("Nonlinear residuals (trajectory linearization), same faults")
    for r in PRIMARY:
        print(f"{r:18s}" + "".join(f"{reaction(tr, 'nonlinear.' + r, t0) or '-':>14s}" for _, t0 in windows))
    print()
    print("Fault levels of the secondary residuals at the end of each fault second")
    for k, (name, t0) in enumerate(windows):
        i = int(np.searchsorted(tr.t, t0 + 0.999))
        print(f"  {name}: {SECONDARY[k]} level {tr.level[i, k]:+.4g} {LEVEL_UNITS[SECONDARY[k]]}")
    return 0


def force_offset_cosine() -> float:
    """|cos| of the angle between the parity-space directions of a constant spool force and of a
    constant LVDT offset over the window (primary model, docs/parity.md Table 2)."""
    from ..design import DesignOptions
    from ..linear_model import equivalent_coil_model
    from ..parity import entry_toeplitz, output_rows, parity_basis
    o = DesignOptions()
    m = equivalent_coil_model(DDV.default(), o.supply_pressure_difference, o.sample_time, speed=o.primary_speed)
    W, O, _ = parity_basis(m, o.primary_order)
    force = W @ entry_toeplitz(m, o.primary_order, m.force_input) @ np.ones(o.primary_order + 1)
    offset = np.zeros(O.shape[0])
    offset[output_rows(m, o.primary_order, ("yS",))] = 1.0
    offset = W @ offset
    return float(abs(force @ offset) / (np.linalg.norm(force) * np.linalg.norm(offset)))


def cmd_nonlinear(args) -> int:
    tr = run({"duration": args.duration, "seed": args.seed, "profile": PILOT})
    ok = tr.t > 0.5
    print("healthy pilot run: RMS of the raw residual (noise units) and peak |filtered mean|")
    for r in PRIMARY:
        a, b = tr.column("primary." + r), tr.column("nonlinear." + r)
        rl, rn = np.sqrt(np.nanmean(tr.raw[ok, a] ** 2)), np.sqrt(np.nanmean(tr.raw[ok, b] ** 2))
        print(f"  {r:16s} linear {rl:7.3f}  nonlinear {rn:7.3f}  (ratio {rl / rn:5.2f});  peak |mean| linear "
              f"{np.nanmax(np.abs(tr.mean[ok, a])):7.3f}  nonlinear {np.nanmax(np.abs(tr.mean[ok, b])):7.3f}")
    return 0


def cmd_fig5(args) -> int:
    """Secondary f_R residual and its fault level with R 10 % faulty (equivalent coil: +1 ohm)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    onset = 2.0
    sc = {"duration": 8.0, "seed": args.seed, "profile": PILOT,
          "faults": [{"kind": "coil_resistance", "lane": 0, "magnitude": 0.1, "onset": onset}]}
    tr = run(sc)
    k = SECONDARY.index("f_R")
    true = np.where(tr.t >= onset, 1.0, 0.0)
    for t in (1.9, 2.5, 3.0, 4.0, 6.0, 7.9):
        i = int(np.searchsorted(tr.t, t))
        print(f"  t = {t:4.1f} s  f_R level {tr.level[i, k]:+.3f} ohm (true {true[i]:+.3f})")
    pre = tr.level[(tr.t > 1.0) & (tr.t < onset), k]
    post = tr.level[tr.t > onset + 4.0, k]
    print(f"  healthy reading {np.mean(pre):+.3f} ohm; 4-6 s after the fault {np.mean(post):+.3f} ohm "
          f"(step {np.mean(post) - np.mean(pre):+.3f}, true +1.000)")
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    a1.plot(tr.t, tr.raw[:, tr.column("secondary.f_R")], lw=0.5)
    a1.set_ylabel("f_R residual (noise units)")
    a2.plot(tr.t, tr.level[:, k], label="estimated level")
    a2.plot(tr.t, true, "k--", label="injected (equivalent coil)")
    a2.set_ylabel("Delta R (ohm)")
    a2.set_xlabel("time (s)")
    a2.legend(fontsize=8)
    a1.set_title("Secondary residual for f_R, R 10 % faulty from 2 s (paper Fig. 5)", fontsize=9)
    fig.tight_layout()
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"written {out}")
    return 0


def cmd_healthy(args) -> int:
    tr = run({"duration": 60.0 * args.minutes, "seed": args.seed, "profile": PILOT})
    ok = tr.t > 0.5
    total = 0
    for j, n in enumerate(tr.names):
        a = int(tr.alarm_mean[ok, j].sum() + tr.alarm_var[ok, j].sum())
        total += a
        print(f"  {n:30s} alarm samples {a}")
    print(f"healthy {args.minutes} min (seed {args.seed}): {total} alarm samples")
    return 0 if total == 0 else 1


TRANSIENT_PROFILES = (("5 mm steps every 1 s", {"type": "step", "amplitude": 0.005, "period": 1.0}),
                      ("3 mm steps every 0.5 s", {"type": "step", "amplitude": 0.003, "period": 0.5}))
TRANSIENT_FAULTS = (("healthy", None), ("sensor_bias 1 0.5 V", {"kind": "sensor_bias", "lane": 1, "magnitude": 0.5}),
                    ("coil_short 2 x0.5", {"kind": "coil_short", "lane": 2, "magnitude": 0.5}),
                    ("coil_break 3", {"kind": "coil_break", "lane": 3, "magnitude": 1.0}),
                    ("coil_voltage 1 +2 V", {"kind": "coil_voltage", "lane": 1, "magnitude": 2.0}),
                    ("current_sensor 2 +0.1 A", {"kind": "current_sensor", "lane": 2, "magnitude": 0.1}))


def cmd_transients(args) -> int:
    """Ram steps with the fusion's residuals (the lanes, nonlinear and three secondary ones): the
    share of samples held, the residuals that alarm before the onset (6.3 s, between two steps),
    and the first alarm of each set-of-models lane after it; the transient hold (GeneratorOptions)
    at its default and off."""
    th, _ = load(default_thresholds_path())
    evidence = [n for n in generator({}).names if n.startswith(("nonlinear.", "set_of_models."))
                or n in ("secondary.f_R", "secondary.f_u", "secondary.f_yi")]
    onset, default = 6.3, GeneratorOptions()
    worst = 0
    for pname, profile in TRANSIENT_PROFILES:
        print(f"{pname} (seed {args.seed}), onset {onset} s:")
        for fname, fault in TRANSIENT_FAULTS:
            sc = {"duration": 9.0, "seed": args.seed, "profile": profile}
            if fault:
                sc["faults"] = [{**fault, "onset": onset}]
            frames, dt = simulate_frames(sc)
            cells = []
            for hold in (default.transient_hold, 0.0):
                gen = ResidualGenerator(nominal_design(), th, replace(default, transient_hold=hold))
                tr = run_frames(frames, dt, gen)
                cols = [tr.column(n) for n in evidence]
                a = (tr.alarm_mean | tr.alarm_var)[:, cols]
                before = int(a[(tr.t > 0.5) & (tr.t < onset)].any(axis=0).sum())
                if hold:
                    worst = max(worst, before)
                firsts = []
                for j in range(1, 5):
                    hit = np.flatnonzero(a[:, evidence.index(f"set_of_models.lane{j}")] & (tr.t >= onset))
                    firsts.append(f"{1000 * (tr.t[hit[0]] - onset):.0f}" if hit.size else "-")
                held = gen.counters.transient / gen.counters.accepted
                cells.append(f"hold {hold:g}: held {100 * held:4.1f} %, alarming before {before:2d}/{len(evidence)}, "
                             f"lanes 1-4 first alarm (ms) {'/'.join(firsts)}")
            print(f"  {fname:24s} " + " | ".join(cells))
    return 0 if worst == 0 else 1


def cmd_fig9(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    events = [("coil 2 R +50 %", {"kind": "coil_resistance", "lane": 2, "magnitude": 0.5}, 2.0),
              ("sensor 1 +20 µm", {"kind": "spool_sensor", "lane": 1, "magnitude": 2.0e-5}, 4.0),
              ("coil 3 R +30 %", {"kind": "coil_resistance", "lane": 3, "magnitude": 0.3}, 6.0),
              ("coil 4 R -30 %", {"kind": "coil_resistance", "lane": 4, "magnitude": -0.3}, 8.0),
              ("damping x5", {"kind": "damping", "lane": 0, "magnitude": 4.0}, 10.0)]
    sc = {"duration": 12.0, "seed": args.seed, "profile": PILOT,
          "faults": [{**f, "onset": t0, "duration": 1.0} for _, f, t0 in events]}
    tr = run(sc)
    th, _ = load(default_thresholds_path())
    fig, axes = plt.subplots(4, 1, figsize=(9, 8), sharex=True)
    for lane, ax in enumerate(axes, start=1):
        name = f"set_of_models.lane{lane}"
        j = tr.column(name)
        ax.plot(tr.t, tr.var[:, j], lw=0.8, label="filtered variance")
        ax.axhline(th[name].variance_limit, color="r", ls="--", lw=0.8, label="threshold")
        for _, _, t0 in events:
            ax.axvspan(t0, t0 + 1.0, color="0.85")
        ax.set_yscale("log")
        ax.set_ylabel(f"lane {lane}")
        summary = " ".join(f"{lab.split()[0]}{lab.split()[1]}:{'X' if reaction(tr, name, t0) else '-'}"
                           for lab, _, t0 in events)
        print(f"  residual lane {lane}: {summary}")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title("Set-of-models residuals: " + ", ".join(f"{lab} at {t0:g} s" for lab, _, t0 in events),
                      fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"written {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="parity_report", description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("calibrate")
    c.add_argument("--output", default=None)
    c.add_argument("--duration", type=float, default=300.0)
    for name, default in (("tables", 21), ("nonlinear", 31), ("fig5", 41), ("healthy", 51), ("fig9", 61),
                          ("transients", 5)):
        s = sub.add_parser(name)
        s.add_argument("--seed", type=int, default=default)
        if name == "nonlinear":
            s.add_argument("--duration", type=float, default=20.0)
        if name == "healthy":
            s.add_argument("--minutes", type=float, default=10.0)
        if name == "fig9":
            s.add_argument("--output", default="docs/figures/parity_fig9_set_of_models.png")
        if name == "fig5":
            s.add_argument("--output", default="docs/figures/parity_fig5_resistance_level.png")
    args = ap.parse_args(argv)
    try:
        return {"calibrate": cmd_calibrate, "tables": cmd_tables, "nonlinear": cmd_nonlinear, "fig5": cmd_fig5,
                "healthy": cmd_healthy, "fig9": cmd_fig9, "transients": cmd_transients}[args.cmd](args)
    except ValueError as e:
        print(f"parity_report: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
