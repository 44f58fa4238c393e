"""fdi_analyze: the EKF, parity and fusion cores over recorded bags, without ROS transport.

    fdi_analyze <bag> [--out DIR] [--params-file FILE] [--scheme adaptive|comparison|none]
                [--no-plots] [--quiet]
    fdi_analyze <bag or directory of bags> ... [--out DIR] [--scheduler ADDRESS | --workers N]
                [--params-file FILE] [--scheme ...] [--no-plots] [--quiet]

Reads /actuator/measurements (and /actuator/ground_truth when recorded), runs the same cores as
the four-node graph (fdi_fusion.pipeline) faster than real time with a progress bar, with the
nodes' settings: their package configs and FILE (the ROS 2 parameter file given to the nodes with
--ros-args --params-file: the same decisions as the live run), and writes
to DIR (default: <bag>_analysis next to the bag):
  summary.json, summary.md   decisions (final and timeline) and, with ground truth, the score
                             (each fault detected / isolated / classified, delays, magnitude error,
                             false decisions)
  estimates.png              EKF parameter estimates with their 3-sigma band and the true value
  residuals.png              parity residual statistics against their thresholds
Decisions are printed as they appear in the timeline. Exit 0; 2 for a bag that cannot be analysed
(missing, not a rosbag2 directory, no measurement topic, wrong type), with the reason on stderr;
a bag whose storage breaks off part-way is analysed up to the damage, which is reported (exit 0).

A fleet (several bags, a directory of bags, or --scheduler) is analysed on Dask distributed
(fdi_fusion.engine), one task per bag: by default on a local cluster of --workers worker
processes (default: one per core), with --scheduler on a running cluster (tcp://host:8786).
Each bag's outputs go next to it as above; the fleet report (fleet.md, fleet.json, fleet.png)
to DIR (default: bags/fleet_<time>): per bag the decisions and their times and the false
decisions where it has ground truth; across the fleet which component shows which fault class
how often and how early; the bags that could not be read, with the reason. A bad bag does not
stop the others. Exit 0 when every bag was analysed, 1 when some could not be, 2 when none
could or the engine could not start.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from tqdm import tqdm

from actuator_sim.bag_io import BagError

from ..analysis import analyze_bag, write_outputs
from ..engine import Engine, EngineError, default_workers
from ..fleet import analyze_task, find_bags, fleet_report, is_bag, write_report
from ..fusion import SCHEMES
from ..settings import graph_settings


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fdi_analyze", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bags", nargs="+", metavar="BAG", help="bag directories, or directories holding bags")
    ap.add_argument("--out", default=None,
                    help="output directory (one bag: default <bag>_analysis; a fleet: the report, default "
                    "bags/fleet_<time>)")
    ap.add_argument("--params-file", default=None, metavar="FILE",
                    help="ROS 2 parameter file of the live run (ekf_node, parity_node, fusion_node sections)")
    ap.add_argument("--scheme", choices=SCHEMES, default=None,
                    help="coupling scheme (default: fusion_node's, adaptive unless FILE sets it)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="a running Dask scheduler (tcp://host:8786) for a fleet; default: a local cluster")
    ap.add_argument("--workers", type=int, default=None,
                    help=f"worker processes of the local cluster (default: one per core, {default_workers()})")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    try:
        graph = graph_settings(a.params_file, {"fusion_node": {"scheme": a.scheme}} if a.scheme else None)
    except ValueError as e:
        print(f"fdi_analyze: error: {e}", file=sys.stderr)
        return 2
    if a.workers is not None and a.workers < 1:
        print(f"fdi_analyze: error: --workers must be >= 1, got {a.workers}", file=sys.stderr)
        return 2
    if len(a.bags) == 1 and a.scheduler is None and a.workers is None and (
            is_bag(Path(a.bags[0])) or not Path(a.bags[0]).is_dir()):
        return _one(a, graph)
    return _fleet(a)


def _one(a: argparse.Namespace, graph) -> int:
    """One bag in this process (no engine: nothing to spread)."""
    bag = a.bags[0]
    bar = tqdm(total=1, desc=f"fdi_analyze {Path(bag).name}", unit=" samples", disable=True if a.quiet else None,
               leave=False)

    def progress(done: int, total: int) -> None:
        bar.total = max(1, total)
        bar.update(done - bar.n)

    out = Path(a.out) if a.out else Path(str(Path(bag).resolve()) + "_analysis")
    made = not out.exists()
    try:  # before the analysis: a long bag is not analysed for nothing
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        print(f"fdi_analyze: error: cannot create the output directory {out} ({e.strerror or e})", file=sys.stderr)
        return 2
    try:
        res = analyze_bag(bag, graph=graph, progress=progress)
    except BagError as e:
        bar.close()
        if made and not any(out.iterdir()):
            out.rmdir()
        print(f"fdi_analyze: error: {e}", file=sys.stderr)
        return 2
    bar.close()
    try:
        _write(a, res, out)
    except OSError as e:  # an unwritable --out: one line, not a traceback
        print(f"fdi_analyze: error: cannot write the analysis to {out} ({e.strerror or e})", file=sys.stderr)
        return 2
    return 0


def _fleet(a: argparse.Namespace) -> int:
    """Every bag of ``a.bags`` as a task on the engine, then the fleet report."""
    bags, problems = find_bags(a.bags)
    for p in problems:
        print(f"fdi_analyze: {p['bag']}: {p['reason']}", file=sys.stderr)
    if not bags:
        print("fdi_analyze: error: no bag to analyse", file=sys.stderr)
        return 2
    out = Path(a.out) if a.out else Path("bags") / f"fleet_{time.strftime('%Y%m%d_%H%M%S')}"
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        print(f"fdi_analyze: error: cannot create the output directory {out} ({e.strerror or e})", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    try:
        engine = Engine(a.scheduler, a.workers)
    except EngineError as e:
        print(f"fdi_analyze: error: {e}", file=sys.stderr)
        return 2
    with engine:
        workers = engine.workers
        print(f"fdi_analyze: {len(bags)} bags on {workers} worker(s) ({engine.address})", flush=True)
        bar = tqdm(total=len(bags), desc="fdi_analyze", unit=" bags", disable=True if a.quiet else None)

        def done(_k: int, s: dict) -> None:
            bar.update(1)
            if "error" in s:
                bar.write(f"  {s['bag']}: not analysed: {s['error']}")
            else:
                decided = ", ".join(f"{d['component']} {d['class']} at {d['isolated_at']:.3f} s"
                                    for d in s["decisions"]) or "no fault decided"
                bar.write(f"  {s['bag']}: {decided} ({s['span_s']:.1f} s, {s['speed_x_real_time']:.1f}x real time)")

        summaries = engine.map(analyze_task, bags, [Path(b).name for b in bags], done,
                               params_file=a.params_file, scheme=a.scheme, plots=not a.no_plots)
        bar.close()
    report = fleet_report(summaries, problems, {"workers": workers, "scheduler": engine.address,
                                                "wall_s": time.perf_counter() - t0})
    try:
        written = write_report(report, out, not a.no_plots)
    except OSError as e:
        print(f"fdi_analyze: error: cannot write the fleet report to {out} ({e.strerror or e})", file=sys.stderr)
        return 2
    d = report.data
    print(f"{d['analysed']} of {d['bags']} bags analysed in {d['engine']['wall_s']:.1f} s on {workers} worker(s)"
          + (f"; {d['faults_classified']} of {d['faults']} faults right, {d['false_decisions']} false decisions "
             f"in the {d['with_ground_truth']} bags with ground truth" if d["with_ground_truth"] else "")
          + f"; wrote {', '.join(map(str, written))}")
    return 0 if not d["unreadable"] else (1 if d["analysed"] else 2)


def _write(a: argparse.Namespace, res, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for t, comp, cls in res.timeline:
        d = res.decisions[comp]
        print(f"{t:9.3f} s  {comp:16s} {cls:20s} {d.magnitude:+.4g} {d.unit} ({d.methods})")
    if not res.timeline:
        print("no fault decided")
    if res.damage:
        print(f"damaged bag: {res.damage}", file=sys.stderr)
    written = write_outputs(res, out, not a.no_plots)
    if res.ground_truth:
        ok = sum(r.classified for r in res.results)
        print(f"against the ground truth: {ok} of {len(res.results)} faults isolated with the right class, "
              f"{len(res.false_decisions)} false decisions")
    print(f"{res.samples} samples ({res.span_s:.2f} s) in {res.wall_s:.2f} s: {res.speed:.1f}x real time; "
          f"wrote {', '.join(str(out / w) for w in written)}")


if __name__ == "__main__":
    sys.exit(main())
