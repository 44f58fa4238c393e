"""fdi_evaluate: run an evaluation suite (scenario matrix) offline on every core and print the
DAMADICS-style indices per fault kind.

    fdi_evaluate <suite.yaml> [--jobs N | --scheduler ADDRESS] [--out DIR] [--tables] [--params-file FILE]
                 [--kinds K1,K2]

Each run simulates its scenario and passes it through the same cores as the four-node graph
(fdi_fusion.pipeline), with the nodes' settings (their package configs and FILE, a ROS 2 parameter
file); decisions are scored against the scenario's faults (fdi_fusion.scoring). Runs are tasks on
Dask distributed (fdi_fusion.engine): a local cluster of N worker processes (default: one per
core; --jobs 1 runs them one after the other in this process) or, with --scheduler, a running
cluster (tcp://host:8786); the results are the same either way. --kinds runs only the suite's
fault entries of those kinds (its multi-fault entries made of them only, its healthy runs as they
are), with the labels of the whole suite's runs.
Prints and writes (DIR, default bags/evaluation_<suite name>): results.json (every run), and
indices.md: per fault kind the detection rate, isolation accuracy (component), class accuracy,
isolation delay (median, worst), magnitude error (median), abrupt/incipient class accuracy; false
decisions per hour of healthy operation; the measured version of the paper's Table 3 (EKF
against parity space: plant against instrument faults, first-symptom delay of each method,
behaviour without input excitation in the profiles named hold*); with --tables the regenerated
Tables 1 and 2 (actuator_parity parity_report tables). Exit 0 when the suite's thresholds are
met, 1 when one is missed, 2 for a suite that cannot be run (with the reason).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import sys
import time
from pathlib import Path

from ..engine import EngineError
from ..settings import graph_settings
from ..suite import SuiteError, check_thresholds, expand, indices, load, only_kinds, run_suite
from .suite_cli import add_suite_arguments, jobs_and_place


def _f(v: float, pct: bool = False, digits: int = 3) -> str:
    if not isinstance(v, float) or not math.isfinite(v):
        return "-"
    return f"{100 * v:.0f} %" if pct else f"{v:.{digits}f}"


def render(name: str, ix: dict, wall: float, where: str, tables: str = "") -> str:
    lines = [f"# Evaluation suite `{name}`", "",
             f"{ix['overall']['runs']} fault runs and {ix['healthy_hours'] * 3600:.0f} s of healthy runs "
             f"in {wall:.0f} s on {where}.", "",
             "| fault kind | runs | detected | isolated (component) | class right | delay median (s) | "
             "delay worst (s) | class delay median (s) | magnitude error (median) | abrupt class | incipient class |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for kind, r in sorted(ix["per_kind"].items()):
        lines.append(f"| {kind} | {r['runs']} | {_f(r['detection_rate'], True)} | "
                     f"{_f(r['isolation_accuracy'], True)} | "
                     f"{_f(r['class_accuracy'], True)} | {_f(r['delay_median_s'])} | {_f(r['delay_worst_s'])} | "
                     f"{_f(r['class_delay_median_s'])} | "
                     f"{_f(r['magnitude_error_median'], True)} | {_f(r['abrupt_class_accuracy'], True)} | "
                     f"{_f(r['incipient_class_accuracy'], True)} |")
    ov, ex = ix["overall"], ix["overall_excited"]
    lines += ["", f"Overall: detected {_f(ov['detection_rate'], True)}, isolated {_f(ov['isolation_accuracy'], True)}, "
              f"class right {_f(ov['class_accuracy'], True)}; with input excitation ({ex['runs']} runs): detected "
              f"{_f(ex['detection_rate'], True)}, isolated {_f(ex['isolation_accuracy'], True)}, class right "
              f"{_f(ex['class_accuracy'], True)}; wrong-component decisions in fault runs: "
              f"{ix['wrong_decisions_in_fault_runs']}.",
              f"False decisions in healthy runs: {ix['healthy_false_decisions']} in {ix['healthy_hours']:.3f} h "
              f"({_f(ix['false_alarms_per_hour'], digits=1)} per hour).", "",
              *_multi_lines(ix.get("multi") or {}),
              "## Table 3, measured: EKF against parity space", "",
              "| fault kind | category | EKF first symptom (s) | EKF saw it | parity first symptom (s) | "
              "parity saw it | class right without excitation |",
              "|---|---|---|---|---|---|---|"]
    for kind, r in sorted(ix["table3"].items(), key=lambda kv: (kv[1]["category"], kv[0])):
        lines.append(f"| {kind} | {r['category']} | {_f(r['ekf_first_symptom_s'])} | {_f(r['ekf_seen'], True)} | "
                     f"{_f(r['parity_first_symptom_s'])} | {_f(r['parity_seen'], True)} | "
                     f"{_f(r['without_excitation_class_accuracy'], True)} |")
    if tables:
        lines += ["", "## Tables 1 and 2, regenerated (actuator_parity parity_report tables)", "", "```",
                  tables.rstrip(), "```"]
    return "\n".join(lines) + "\n"


def _multi_lines(m: dict) -> list[str]:
    if not m.get("runs"):
        return []
    lines = ["## Multiple faults", "",
             f"{m['runs']} runs: class right {_f(m['class_accuracy'], True)} of all their faults, "
             f"{_f(m['later_class_accuracy'], True)} of the faults after the first (delay median "
             f"{_f(m['later_delay_median_s'])} s); decisions on components no fault explains: {m['wrong_decisions']}"
             + (f" ({', '.join(e['run'] + ': ' + e['component'] + ' ' + e['class'] for e in m['false_decisions'])})"
                if m["false_decisions"] else "") + ".", "",
             "| run | fault | onset (s) | decided | delay (s) | its kind alone, median delay (s) |",
             "|---|---|---|---|---|---|"]
    for r in m["faults"]:
        decided = (f"{r['component']} {r['decided_class']}" if r["isolated"] else "not isolated") + (
            "" if r["classified"] else " (MISSED)")
        lines.append(f"| {r['run']} | {r['order']}: {r['kind']} lane {r['lane']} | {r['onset']:g} | {decided} | "
                     f"{_f(r['isolation_delay'])} | {_f(r['alone_delay_median_s'])} |")
    return lines + [""]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fdi_evaluate", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    add_suite_arguments(ap)
    ap.add_argument("--tables", action="store_true", help="also regenerate the paper's Tables 1 and 2")
    ap.add_argument("--kinds", default=None, metavar="K1,K2",
                    help="only the suite's fault entries of these kinds (and its multi-fault entries made "
                         "of them only); its healthy runs as they are")
    a = ap.parse_args(argv)
    try:
        graph_settings(a.params_file)  # refused here, with the reason, not in every worker
    except ValueError as e:
        print(f"fdi_evaluate: error: {e}", file=sys.stderr)
        return 2
    try:
        suite, specs = load(a.suite)
        if a.kinds is not None:
            suite = only_kinds(suite, [k.strip() for k in a.kinds.split(",") if k.strip()])
            specs = expand(suite)
    except SuiteError as e:
        print(f"fdi_evaluate: error: {e}", file=sys.stderr)
        return 2
    name = str(suite.get("name", Path(a.suite).stem))
    if a.jobs is not None and a.jobs < 1:
        print(f"fdi_evaluate: error: --jobs must be >= 1, got {a.jobs}", file=sys.stderr)
        return 2
    jobs, where = jobs_and_place(a.jobs, a.scheduler)
    print(f"fdi_evaluate: suite {name}: {len(specs)} runs on {where}", flush=True)
    t0 = time.perf_counter()

    def progress(done: int, total: int, o) -> None:
        verdicts = ", ".join(f"{r['component']} {r['decided_class'] or 'not isolated'}"
                             f"{'' if r['classified'] else ' (MISSED)'}" for r in o.results)
        false = f"; false: {', '.join(e['component'] for e in o.false_decisions)}" if o.false_decisions else ""
        print(f"  [{done:3d}/{total}] {o.spec.label}: {verdicts or 'healthy'}{false} ({o.wall_s:.0f} s)", flush=True)

    try:
        outcomes = run_suite(specs, jobs, progress, a.params_file, a.scheduler)
    except EngineError as e:
        print(f"fdi_evaluate: error: {e}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    ix = indices(outcomes)
    tables = ""
    if a.tables:
        from actuator_parity.tools import parity_report
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            parity_report.cmd_tables(argparse.Namespace(seed=21))
        tables = buf.getvalue()
    text = render(name, ix, wall, where, tables)
    print(text)
    out = Path(a.out) if a.out else Path("bags") / f"evaluation_{name}"
    out.mkdir(parents=True, exist_ok=True)
    (out / "indices.md").write_text(text)
    (out / "results.json").write_text(json.dumps({"suite": suite, "indices": ix, "runs": [
        {"label": o.spec.label, "profile": o.spec.profile, "seed": o.spec.seed, "healthy": o.spec.healthy,
         "results": o.results, "false_decisions": o.false_decisions, "first_symptom": o.first_symptom,
         "wall_s": o.wall_s} for o in outcomes]}, indent=1, default=lambda v: None))
    print(f"wrote {out / 'indices.md'} and {out / 'results.json'}")
    missed = check_thresholds(ix, suite.get("thresholds") or {})
    if missed:
        print(f"fdi_evaluate: thresholds missed: {'; '.join(missed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
