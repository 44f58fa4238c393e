"""fdi_false_alarms: the false-alarm design of the symptoms, measured on a suite's healthy runs.

    fdi_false_alarms <suite.yaml> [--jobs N | --scheduler ADDRESS] [--target-hours 1000]
                     [--params-file FILE] [--out DIR]

Every healthy run of the suite (its ``healthy`` section: profiles x seeds x drifts) goes through
the offline pipeline with each symptom's margin recorded (fdi_fusion.false_alarm_probe). Per
profile and symptom it prints the false confirmations counted, the share of the healthy time the
symptom was confirmed, and the bound on false confirmations per hour at the configured
confirmation (counted where the data reach the limit, else extrapolated from the exponential
tail of the confirmed margin, fdi_fusion.false_alarms) and, per symptom, the shortest
confirmation that meets an equal share of ``--target-hours`` (or that none of those tried does).
Then per row of the signature table the bound on its false decisions (its row margin:
fdi_fusion.false_alarms). The design mean time between false decisions is the inverse of the
rows' summed bounds (the rows are the only way to a decision); the union bound over every
symptom, looser, is printed beside it. Writes false_alarms.md and false_alarms.json to DIR
(default bags/false_alarms_<suite name>). Exit 0 when the design mean time meets the target on
every profile, 1 when not, 2 for a suite that cannot be run.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..engine import EngineError
from ..false_alarm_probe import ProbeResult, probe
from ..false_alarms import (
    RowBound,
    SymptomRate,
    combine_rows,
    mtbfa_hours,
    row_bound,
    rows_mtbfa_hours,
    shortest_confirmation,
    union_mtbfa_hours,
)
from ..settings import graph_settings
from ..suite import RunSpec, SuiteError, load, run_suite
from .suite_cli import add_suite_arguments, jobs_and_place


def probe_one(spec: RunSpec, params_file: str | None = None) -> ProbeResult:
    """One healthy run of a suite with the nodes' settings (an engine task)."""
    graph = graph_settings(params_file, {"fusion_node": {"scheme": spec.scheme}})
    return probe(spec.scenario, spec.label, graph)


def pool(results: list[ProbeResult]) -> dict[str, SymptomRate]:
    rates: dict[str, SymptomRate] = {}
    for r in results:
        for lab, tails in r.tails.items():
            sr = rates.setdefault(lab, SymptomRate(lab, r.rate[lab], r.confirm_frames[lab]))
            sr.add(r.seconds, r.confirmations[lab], tails, r.active_seconds[lab])
    return rates


ALL = "all profiles"


def pool_rows(results: list[ProbeResult]) -> dict[str, RowBound]:
    """Per row, over the runs of one profile: one tail fitted over all their blocks together
    (:func:`fdi_fusion.false_alarms.row_bound`). Pooled before the fit: a run has some 600
    blocks, a profile's runs together thousands, and the top 1 % of thousands is the tail of the
    extremes."""
    if not results:
        return {}
    return {lab: row_bound(np.concatenate([r.row_margins[lab] for r in results]), results[0].row_block)
            for lab in results[0].row_margins}


def _h(v: float) -> str:
    if not math.isfinite(v):
        return "inf" if v > 0 else "-"
    return "> 1e9" if v > 1e9 else f"{v:.3g}"


def render(name: str, by_profile: dict[str, list[ProbeResult]], target_hours: float, wall: float,
           where: str) -> tuple[str, dict]:
    lines = [f"# False-alarm design, suite `{name}`", "",
             f"Healthy runs on {where} in {wall:.0f} s. Per symptom: false confirmations counted, share of "
             "the healthy time confirmed, and the bound on false confirmations per hour at the configured "
             "confirmation (counted where the confirmed margin reaches 0, else the exponential tail of the "
             "confirmed margin extrapolated to 0; `largest`: the largest confirmed margin seen, in sd of the "
             "estimate for EKF parameters, in alarm limits for parity statistics). Per row of the "
             "signature table: the bound on its false decisions, from its row margin per block of the "
             "release time (above 0 in every block where all its required symptoms can become active at "
             "once: fdi_fusion.false_alarms), fitted per profile; `all profiles` is the profiles' sum "
             "weighted by their hours. The design mean time between false decisions is the inverse of the "
             "rows' summed bounds (a decision is a row that matched); the union bound over every symptom "
             f"(a decision needs a confirmed symptom) is looser. Target: {target_hours:g} h.",
             ""]
    summary: dict = {"target_hours": target_hours, "profiles": {}}
    row_bounds = {p: pool_rows(rs) for p, rs in by_profile.items() if p != ALL}
    if ALL in by_profile:
        row_bounds[ALL] = combine_rows([(sum(r.seconds for r in by_profile[p]), b) for p, b in row_bounds.items()])
    for profile, results in sorted(by_profile.items()):
        rates = pool(results)
        hours = sum(r.seconds for r in results) / 3600.0
        decisions = [f"{r.label}: {d}" for r in results for d in r.decisions]
        row_rates = row_bounds[profile]
        design = rows_mtbfa_hours(row_rates)
        by_symptom = union_mtbfa_hours(rates.values())
        budget = 1.0 / (target_hours * len(rates))
        lines += [f"## Profile `{profile}`: {hours:.3f} h, {len(decisions)} false decisions", "",
                  f"Design mean time between false decisions: **{_h(design)} h** over the rows (target "
                  f"{target_hours:g} h: {'met' if design >= target_hours else 'not met'}); {_h(by_symptom)} h "
                  "by the union over the symptoms.", "",
                  "| symptom | confirmation (frames) | counted | confirmed share | bound per hour | MTBFA (h) | "
                  "largest | shortest confirmation meeting 1/N of the target (frames) |",
                  "|---|---|---|---|---|---|---|---|"]
        rows = {}
        for lab, sr in rates.items():
            per_h = sr.bound_per_hour()
            k = shortest_confirmation(sr, budget, list(sr.tails))
            rows[lab] = {"rate_hz": sr.rate, "confirm_frames": sr.confirm_frames, "counted": sr.confirmations,
                         "active_share": sr.active_share(), "bound_per_hour": per_h,
                         "mtbfa_hours": mtbfa_hours(per_h), "largest": sr.largest(), "shortest_frames": k}
            lines.append(f"| {lab} | {sr.confirm_frames} | {sr.confirmations} | {100 * sr.active_share():.1f} % | "
                         f"{per_h:.3g} | {_h(mtbfa_hours(per_h))} | {sr.largest():.3g} | "
                         f"{k if k is not None else 'none tried (' + str(max(sr.tails)) + ')'} |")
        lines += ["", "| row (component, class, required symptoms) | blocks with a margin above 0 | bound per hour | "
                  "MTBFA (h) | largest row margin |", "|---|---|---|---|---|"]
        row_summary = {}
        for lab, rr in sorted(row_rates.items(), key=lambda kv: -kv[1].per_hour):
            row_summary[lab] = {"block_s": results[0].row_block, "blocks_above_zero": rr.above,
                                "bound_per_hour": rr.per_hour, "mtbfa_hours": mtbfa_hours(rr.per_hour),
                                "largest": rr.largest}
            lines.append(f"| {lab} | {rr.above} | {rr.per_hour:.3g} | {_h(mtbfa_hours(rr.per_hour))} | "
                         f"{rr.largest:.3g} |")
        lines += [""] + ([f"- false decision {d}" for d in decisions] + [""] if decisions else [])
        summary["profiles"][profile] = {"hours": hours, "false_decisions": decisions,
                                        "design_mtbfd_hours": design, "symptom_union_mtbfd_hours": by_symptom,
                                        "symptoms": rows, "rows": row_summary}
    return "\n".join(lines) + "\n", summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fdi_false_alarms", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    add_suite_arguments(ap)
    ap.add_argument("--target-hours", type=float, default=1000.0,
                    help="wanted design mean time between false decisions (h; issue 12: 1000)")
    a = ap.parse_args(argv)
    if a.target_hours <= 0 or (a.jobs is not None and a.jobs < 1):
        print("fdi_false_alarms: error: --target-hours must be > 0 and --jobs >= 1", file=sys.stderr)
        return 2
    try:
        graph_settings(a.params_file)
        suite, specs = load(a.suite)
    except (ValueError, SuiteError) as e:
        print(f"fdi_false_alarms: error: {e}", file=sys.stderr)
        return 2
    specs = [s for s in specs if s.healthy]
    name = str(suite.get("name", Path(a.suite).stem))
    if not specs:
        print(f"fdi_false_alarms: error: {a.suite}: the suite has no healthy runs (its healthy section)",
              file=sys.stderr)
        return 2
    jobs, where = jobs_and_place(a.jobs, a.scheduler)
    print(f"fdi_false_alarms: suite {name}: {len(specs)} healthy runs on {where}", flush=True)
    t0 = time.perf_counter()

    def progress(done: int, total: int, r: ProbeResult) -> None:
        print(f"  [{done:3d}/{total}] {r.label}: {len(r.decisions)} false decisions", flush=True)

    try:
        results = run_suite(specs, jobs, progress, a.params_file, a.scheduler, task=probe_one)
    except EngineError as e:
        print(f"fdi_false_alarms: error: {e}", file=sys.stderr)
        return 2
    by_profile: dict[str, list[ProbeResult]] = {}
    for spec, r in zip(specs, results):
        by_profile.setdefault(spec.profile, []).append(r)
    by_profile[ALL] = list(results)
    text, summary = render(name, by_profile, a.target_hours, time.perf_counter() - t0, where)
    print(text)
    out = Path(a.out) if a.out else Path("bags") / f"false_alarms_{name}"
    out.mkdir(parents=True, exist_ok=True)
    (out / "false_alarms.md").write_text(text)
    (out / "false_alarms.json").write_text(json.dumps(summary, indent=1, default=lambda v: None))
    print(f"wrote {out / 'false_alarms.md'} and {out / 'false_alarms.json'}")
    met = all(p["design_mtbfd_hours"] >= a.target_hours for p in summary["profiles"].values())
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
