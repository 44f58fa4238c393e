"""Offline analysis of a recorded bag: the EKF, parity and fusion cores over its measurements.

:func:`analyze_bag` reads ``/actuator/measurements`` (and ``/actuator/ground_truth`` when the
bag has it) with ``actuator_sim.bag_io``, feeds every frame to the same
:class:`~fdi_fusion.pipeline.Pipeline` the offline harness uses (no ROS transport), and keeps
the decision timeline, traces for the plots (EKF estimates at 50 Hz, residual statistics
against their thresholds every ``residual_every`` samples) and, with ground truth, the score of
the decisions (:mod:`fdi_fusion.scoring`). A storage file that breaks off part-way (truncated
or corrupt) is analysed up to the damage, which is reported.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from actuator_sim.bag_io import BagError, BagSource, StorageDamaged, open_bag, read_frames
from actuator_sim.channels import TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS

from .catalog import FAULT_CLASSES
from .coupling import DecisionChanges
from .fusion import Decision, FusionOptions
from .offline import track_decisions
from .pipeline import Pipeline
from .scoring import FaultResult, TrueFault, faults_from_ground_truth, score
from .settings import GraphSettings

# the residuals the plots show (statistic mean against its limit), by family
PLOTTED_RESIDUALS = ("nonlinear.u_independent", "nonlinear.yx_independent", "nonlinear.yi_independent",
                     "set_of_models.lane1", "set_of_models.lane2", "set_of_models.lane3", "set_of_models.lane4",
                     "secondary.f_R", "secondary.f_u", "secondary.f_yi")


@dataclass
class Traces:
    estimate_t: dict[str, list[float]] = field(default_factory=dict)  # filter -> times
    estimates: dict[str, list[dict[str, float]]] = field(default_factory=dict)  # filter -> frames
    residual_t: list[float] = field(default_factory=list)
    residual_ratio: dict[str, list[float]] = field(default_factory=dict)  # |mean| / mean limit
    truth_t: list[float] = field(default_factory=list)
    truth: list[dict[str, float]] = field(default_factory=list)


@dataclass
class BagAnalysis:
    bag: str
    samples: int = 0
    span_s: float = 0.0
    wall_s: float = 0.0
    damage: str = ""  # what broke off, if the storage is damaged part-way
    ground_truth: bool = False
    decisions: dict[str, Decision] = field(default_factory=dict)
    timeline: list[tuple[float, str, str]] = field(default_factory=list)
    faults: list[TrueFault] = field(default_factory=list)
    results: list[FaultResult] = field(default_factory=list)
    false_decisions: list[dict] = field(default_factory=list)
    rejected_frames: int = 0
    parity_counters: dict[str, int] = field(default_factory=dict)
    intake_counters: dict[str, int] = field(default_factory=dict)  # actuator_sim.validated_intake
    fusion_input_counters: dict[str, int] = field(default_factory=dict)  # fdi_fusion.input_check
    source_restarts: list[tuple[float, float]] = field(default_factory=list)  # (newest s before, first s after)
    traces: Traces = field(default_factory=Traces)

    @property
    def speed(self) -> float:
        """Multiple of real time the analysis ran at."""
        return self.span_s / self.wall_s if self.wall_s > 0 else math.nan


def _read_truth(source: BagSource, t0_ns: int | None, traces: Traces
                ) -> tuple[list[tuple[float, dict[str, float]]], str]:
    frames, damage = [], ""
    try:
        for f in read_frames(source, TOPIC_GROUND_TRUTH):
            t0_ns = f.stamp_ns if t0_ns is None else t0_ns
            d = dict(zip(f.names, f.values.tolist()))
            t = (f.stamp_ns - t0_ns) * 1e-9
            frames.append((t, d))
            traces.truth_t.append(t)
            traces.truth.append(d)
    except BagError:
        raise
    except StorageDamaged:
        pass  # reported with the measurements
    except Exception as e:  # a damaged sqlite3 file raises whatever its reader raises
        damage = f"{TOPIC_GROUND_TRUTH} unreadable after {len(frames)} messages: {type(e).__name__}: {e}"
    return frames, damage


def analyze_bag(path: str | Path, fusion: FusionOptions | None = None, graph: GraphSettings | None = None,
                progress: Callable[[int, int], None] | None = None, residual_every: int = 10) -> BagAnalysis:
    """Analyse a bag with the nodes' settings ``graph`` (default: the package configs; see
    :func:`fdi_fusion.settings.graph_settings`); raises :class:`~actuator_sim.bag_io.BagError`
    for a bag that cannot be analysed at all (missing, not a rosbag2 directory, no or mistyped
    measurement topic)."""
    path = str(path)
    source = open_bag(path)  # a missing or unreadable one raises here; a damaged one says why
    damage = source.damage
    total = source.require(TOPIC_MEASUREMENTS)
    out = BagAnalysis(path, ground_truth=TOPIC_GROUND_TRUTH in source.topics)
    tr = out.traces

    def on_estimates(t: float, name: str, d: dict[str, float]) -> None:
        tr.estimate_t.setdefault(name, []).append(t)
        tr.estimates.setdefault(name, []).append(d)

    pipe = Pipeline(fusion, graph, on_estimates=on_estimates)
    gen = pipe.gen
    plotted = [gen.names.index(n) for n in PLOTTED_RESIDUALS if n in gen.names]
    tr.residual_ratio = {gen.names[k]: [] for k in plotted}

    def on_residuals(t: float, s) -> None:
        if pipe.samples % residual_every == 0:
            tr.residual_t.append(t)
            for k in plotted:
                tr.residual_ratio[gen.names[k]].append(float(abs(s.mean[k]) / pipe.gen.mean_limit[k]))

    pipe.on_residuals = on_residuals
    changes = DecisionChanges()
    t0 = time.perf_counter()
    first = last = None
    frames = read_frames(source, TOPIC_MEASUREMENTS)
    try:
        for f in frames:
            first = f.stamp_ns if first is None else first
            last = f.stamp_ns
            pipe.feed(f.stamp_ns, f.names, f.values)
            track_decisions(changes, pipe.core, pipe.time_of(f.stamp_ns), out.timeline)
            if progress is not None and pipe.samples % 500 == 0:
                progress(pipe.samples, total)
    except BagError:
        raise
    except StorageDamaged:
        out.damage = f"{damage}; the {pipe.samples} readable measurement frames were analysed"
    except Exception as e:  # a damaged sqlite3 file raises whatever its reader raises
        out.damage = (f"{TOPIC_MEASUREMENTS} unreadable after {pipe.samples} of {total} messages "
                      f"({type(e).__name__}: {e}); the readable part was analysed")
    pipe.finish()
    if last is not None:
        track_decisions(changes, pipe.core, pipe.time_of(last), out.timeline)
    if damage and not out.damage:
        out.damage = damage
    if pipe.samples == 0:
        raise BagError(f"{path}: no readable {TOPIC_MEASUREMENTS} message" + (f" ({out.damage})" if out.damage else ""))
    out.wall_s = time.perf_counter() - t0
    out.samples = pipe.samples
    out.span_s = (last - first) * 1e-9 + 1.0 / pipe.settings.ekf["sample_rate"]
    out.decisions = pipe.core.decisions
    out.rejected_frames = pipe.rejected
    c, ic = pipe.gen.counters, pipe.intake.counters
    out.parity_counters = {"accepted": c.accepted, "gaps": c.gaps, "saturated": c.saturated,
                           "redesigns": c.redesigns}
    out.intake_counters = ic.as_dict()
    out.fusion_input_counters = pipe.input_check.as_dict()
    out.source_restarts = [(a * 1e-9, b * 1e-9) for a, b in pipe.restarts]
    if progress is not None:
        progress(total, total)
    if out.ground_truth:
        truth_frames, damage = _read_truth(source, first, tr)
        if damage:
            out.damage = "; ".join(x for x in (out.damage, damage) if x)
        out.faults = faults_from_ground_truth(truth_frames)
        final = truth_frames[-1][1] if truth_frames else {}
        out.results, out.false_decisions = score(out.faults, out.decisions, final, out.timeline)
    return out


def summary(a: BagAnalysis) -> dict:
    """JSON-ready summary: the bag, the decisions (final state and timeline), the score."""
    def dec(d: Decision) -> dict:
        return {"component": d.component, "class": d.fault_class, "magnitude": d.magnitude, "unit": d.unit,
                "confidence": d.confidence, "detected_at": d.detected_at, "isolated_at": d.isolated_at,
                "classified_at": d.classified_at, "resolved": FAULT_CLASSES[d.fault_class].resolved,
                "methods": d.methods, "agreement": d.agreement, "evidence": list(d.evidence)}
    return {
        "bag": a.bag, "samples": a.samples, "span_s": a.span_s, "analysis_wall_s": a.wall_s,
        "speed_x_real_time": a.speed, "damage": a.damage, "rejected_frames": a.rejected_frames,
        "parity_counters": a.parity_counters, "intake_counters": a.intake_counters,
        "fusion_input_counters": a.fusion_input_counters,
        "source_restarts": a.source_restarts,
        "decisions": [dec(d) for d in sorted(a.decisions.values(), key=lambda d: d.isolated_at)],
        "timeline": [{"t": t, "component": c, "class": k} for t, c, k in a.timeline],
        "ground_truth": a.ground_truth,
        "faults": [r.as_dict() for r in a.results],
        "false_decisions": a.false_decisions,
    }


def markdown(a: BagAnalysis) -> str:
    s = summary(a)
    lines = [f"# FDI analysis of `{a.bag}`", "",
             f"{a.samples} samples over {a.span_s:.3f} s, analysed in {a.wall_s:.2f} s "
             f"({a.speed:.1f}x real time).", ""]
    if a.damage:
        lines += [f"**Damaged bag:** {a.damage}", ""]
    pc, ic = a.parity_counters, a.intake_counters
    refused = ", ".join(f"{v} {k.removeprefix('rejected_').replace('_', ' ')}" for k, v in ic.items()
                        if k.startswith("rejected_") and v)
    lines += [f"Input: {ic.get('accepted', 0)} frames accepted; refused: {refused or 'none'} "
              f"(actuator_sim.validated_intake); {pc.get('gaps', 0)} gaps, {pc.get('saturated', 0)} saturated "
              f"LVDT samples, {a.rejected_frames} frames without the contract's channels; "
              f"{sum(a.fusion_input_counters.values())} residual or estimate frames refused by the coupling "
              "core's input contract (fdi_fusion.input_check).", ""]
    if a.source_restarts:
        lines += [f"**{len(a.source_restarts)} source restart(s)** (the stamps started again: "
                  + ", ".join(f"{b:.3f} s after {x:.3f} s" for x, b in a.source_restarts)
                  + "): every core was re-initialised at each, as the nodes are; the decisions are those of "
                  "the last run.", ""]
    lines += ["## Decisions", ""]
    if not s["decisions"]:
        lines.append("No fault decided.")
    else:
        lines += ["| component | class | magnitude | detected (s) | isolated (s) | class named (s) | methods |",
                  "|---|---|---|---|---|---|---|"]
        lines += [f"| {d['component']} | {d['class']} | {d['magnitude']:.4g} {d['unit']} | {d['detected_at']:.3f} | "
                  f"{d['isolated_at']:.3f} | {d['classified_at']:.3f} | {d['methods']} |" for d in s["decisions"]]
    if a.ground_truth:
        lines += ["", "## Against the ground truth", ""]
        if not a.results:
            lines.append("No fault in the ground truth.")
        else:
            lines += ["| fault | onset (s) | component | isolated | class | delay (s) | magnitude error |",
                      "|---|---|---|---|---|---|---|"]
            for r in a.results:
                err = "" if math.isnan(r.magnitude_error) else f"{100 * r.magnitude_error:.1f} %"
                delay = "" if math.isnan(r.isolation_delay) else f"{r.isolation_delay:.3f}"
                verdict = " (right)" if r.classified else (" (wrong)" if r.isolated else "")
                lines.append(f"| {r.kind} lane {r.lane} ({r.magnitude:g}) | {r.onset:.3f} | {r.component} | "
                             f"{'yes' if r.isolated else 'no'} | {r.decided_class or '-'}{verdict} | {delay} | {err} |")
        false = ", ".join(f"{e['component']} {e['class']} at {e['at']:.3f} s" for e in a.false_decisions)
        lines += ["", f"False decisions: {false or 'none'}."]
    return "\n".join(lines) + "\n"


def write_outputs(a: BagAnalysis, out: Path, plots: bool = True) -> list[str]:
    """summary.json, summary.md and (``plots``) estimates.png, residuals.png in ``out``; the
    names written (OSError when ``out`` cannot be written)."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary(a), indent=2, default=_json_default))
    (out / "summary.md").write_text(markdown(a))
    written = ["summary.json", "summary.md"]
    if plots:
        from .plots import plot_estimates, plot_residuals  # matplotlib only when plotting
        plot_estimates(a, out / "estimates.png")
        plot_residuals(a, out / "residuals.png")
        written += ["estimates.png", "residuals.png"]
    return written


def _json_default(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    raise TypeError(type(v))


def estimate_series(tr: Traces, filt: str, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times, values and sd of one EKF estimate."""
    frames = tr.estimates.get(filt, [])
    t = np.asarray(tr.estimate_t.get(filt, []))
    v = np.array([f.get(name, np.nan) for f in frames])
    sd = np.array([f.get(f"{name}.sd", np.nan) for f in frames])
    return t, v, sd
