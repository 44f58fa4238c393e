"""fdi_analyze: the EKF, parity and fusion cores over a recorded bag, without ROS transport.

    fdi_analyze <bag> [--out DIR] [--params-file FILE] [--scheme adaptive|comparison|none]
                [--no-plots] [--quiet]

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
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from actuator_sim.bag_io import BagError
from actuator_sim.progress import Progress

from ..analysis import analyze_bag, markdown, summary
from ..fusion import SCHEMES
from ..settings import graph_settings


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fdi_analyze", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag")
    ap.add_argument("--out", default=None, help="output directory (default: <bag>_analysis)")
    ap.add_argument("--params-file", default=None, metavar="FILE",
                    help="ROS 2 parameter file of the live run (ekf_node, parity_node, fusion_node sections)")
    ap.add_argument("--scheme", choices=SCHEMES, default=None,
                    help="coupling scheme (default: fusion_node's, adaptive unless FILE sets it)")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    bar = Progress(1, f"fdi_analyze {Path(a.bag).name}", enabled=None if not a.quiet else False)

    def progress(done: int, total: int) -> None:
        bar.total = max(1, total)
        bar.update(done)

    try:
        graph = graph_settings(a.params_file, {"fusion_node": {"scheme": a.scheme}} if a.scheme else None)
    except ValueError as e:
        print(f"fdi_analyze: error: {e}", file=sys.stderr)
        return 2
    out = Path(a.out) if a.out else Path(str(Path(a.bag).resolve()) + "_analysis")
    made = not out.exists()
    try:  # before the analysis: a long bag is not analysed for nothing
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        print(f"fdi_analyze: error: cannot create the output directory {out} ({e.strerror or e})", file=sys.stderr)
        return 2
    try:
        res = analyze_bag(a.bag, graph=graph, progress=progress)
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


def _write(a: argparse.Namespace, res, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for t, comp, cls in res.timeline:
        d = res.decisions[comp]
        print(f"{t:9.3f} s  {comp:16s} {cls:20s} {d.magnitude:+.4g} {d.unit} ({d.methods})")
    if not res.timeline:
        print("no fault decided")
    if res.damage:
        print(f"damaged bag: {res.damage}", file=sys.stderr)
    (out / "summary.json").write_text(json.dumps(summary(res), indent=2, default=_json_default))
    (out / "summary.md").write_text(markdown(res))
    written = ["summary.json", "summary.md"]
    if not a.no_plots:
        from ..plots import plot_estimates, plot_residuals  # matplotlib only when plotting
        plot_estimates(res, out / "estimates.png")
        plot_residuals(res, out / "residuals.png")
        written += ["estimates.png", "residuals.png"]
    if res.ground_truth:
        ok = sum(r.classified for r in res.results)
        print(f"against the ground truth: {ok} of {len(res.results)} faults isolated with the right class, "
              f"{len(res.false_decisions)} false decisions")
    print(f"{res.samples} samples ({res.span_s:.2f} s) in {res.wall_s:.2f} s: {res.speed:.1f}x real time; "
          f"wrote {', '.join(str(out / w) for w in written)}")


def _json_default(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    raise TypeError(type(v))


if __name__ == "__main__":
    sys.exit(main())
