"""Fleet analysis: many bags through the offline analysis as engine tasks, and the fleet report.

:func:`find_bags` turns the paths a user gives (bags, or directories holding bags) into bags;
:func:`analyze_task` is one bag's task (the analysis of :mod:`fdi_fusion.analysis` and its
outputs next to the bag, as ``fdi_analyze BAG`` writes them); :func:`fleet_report` gathers the
tasks' summaries: per bag the decisions and their times and, where the bag has ground truth,
the false decisions; across the fleet which component shows which fault class how often and
how early; and which bags could not be read, with the reason.
"""

from __future__ import annotations

import json
import math
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any

STORAGE_SUFFIXES = (".mcap", ".db3")


def is_bag(path: Path) -> bool:
    """A rosbag2 directory: its metadata.yaml, or a storage file (a killed recording has no metadata)."""
    return path.is_dir() and ((path / "metadata.yaml").is_file()
                              or any(p.suffix in STORAGE_SUFFIXES for p in path.iterdir() if p.is_file()))


def find_bags(paths: list[str]) -> tuple[list[str], list[dict[str, str]]]:
    """The bags of ``paths`` (each a bag, or a directory whose sub-directories are bags; sorted,
    the analyses' own ``*_analysis`` directories left out), and the paths that are neither,
    each with the reason."""
    bags: list[str] = []
    problems: list[dict[str, str]] = []
    for given in paths:
        p = Path(given)
        if not p.exists():
            problems.append({"bag": given, "reason": "no such file or directory"})
        elif is_bag(p):
            bags.append(str(p))
        elif p.is_dir():
            inside = sorted(str(q) for q in p.iterdir() if not q.name.endswith("_analysis") and is_bag(q))
            if inside:
                bags += inside
            else:
                problems.append({"bag": given, "reason": "neither a bag nor a directory holding bags"})
        else:
            problems.append({"bag": given, "reason": "not a bag directory (a rosbag2 bag is a directory)"})
    seen: set[str] = set()
    unique = [b for b in bags if not (b in seen or seen.add(b))]
    return unique, problems


def output_dir(bag: str) -> Path:
    """Where ``fdi_analyze`` writes a bag's analysis: ``<bag>_analysis`` next to it."""
    return Path(str(Path(bag).resolve()) + "_analysis")


def analyze_task(bag: str, params_file: str | None = None, scheme: str | None = None, plots: bool = True) -> dict:
    """One bag of a fleet: its analysis written to :func:`output_dir` and its summary returned
    (``error`` instead, with the reason, for a bag that cannot be analysed: the fleet goes on)."""
    from actuator_sim.bag_io import BagError

    from .analysis import analyze_bag, summary, write_outputs
    from .settings import graph_settings
    try:
        graph = graph_settings(params_file, {"fusion_node": {"scheme": scheme}} if scheme else None)
        res = analyze_bag(bag, graph=graph)
        out = output_dir(bag)
        write_outputs(res, out, plots)
    except BagError as e:
        return {"bag": bag, "error": str(e)}
    except OSError as e:
        return {"bag": bag, "error": f"cannot write the analysis ({e.strerror or e})"}
    except Exception as e:  # a bag damaged in a way no reader names: reported, the fleet goes on
        return {"bag": bag, "error": f"{type(e).__name__}: {e}"}
    return {**summary(res), "out": str(out)}


@dataclass
class FleetReport:
    data: dict[str, Any]
    markdown: str


def _median(v: list[float]) -> float:
    v = [x for x in v if isinstance(x, (int, float)) and math.isfinite(x)]
    return statistics.median(v) if v else math.nan


def _fmt(v: float, digits: int = 3) -> str:
    return f"{v:.{digits}f}" if isinstance(v, (int, float)) and math.isfinite(v) else "-"


def fleet_report(summaries: list[dict], problems: list[dict[str, str]], engine: dict[str, Any]) -> FleetReport:
    """The fleet's report from the tasks' summaries (bags analysed and bags refused) and the
    paths that were no bags; ``engine``: workers, scheduler and wall time, as run."""
    analysed = [s for s in summaries if "error" not in s]
    unreadable = problems + [{"bag": s["bag"], "reason": s["error"]} for s in summaries if "error" in s]
    components: dict[str, dict[str, dict[str, Any]]] = {}
    for s in analysed:
        for d in s["decisions"]:
            entry = components.setdefault(d["component"], {}).setdefault(
                d["class"], {"count": 0, "bags": [], "isolated_at_s": [], "delay_s": []})
            entry["count"] += 1
            entry["bags"].append(s["bag"])
            entry["isolated_at_s"].append(d["isolated_at"])
        for r in s.get("faults", []):
            if r.get("isolated") and r.get("decided_class"):
                entry = components.get(r["component"], {}).get(r["decided_class"])
                if entry is not None:
                    entry["delay_s"].append(r["isolation_delay"])
    for classes in components.values():
        for entry in classes.values():
            entry["isolated_at_median_s"] = _median(entry["isolated_at_s"])
            entry["delay_median_s"] = _median(entry["delay_s"])
    with_truth = [s for s in analysed if s.get("ground_truth")]
    data = {
        "bags": len(summaries) + len(problems), "analysed": len(analysed), "unreadable": unreadable,
        "engine": engine,
        "with_ground_truth": len(with_truth),
        "false_decisions": sum(len(s["false_decisions"]) for s in with_truth),
        "faults": sum(len(s["faults"]) for s in with_truth),
        "faults_classified": sum(sum(bool(r["classified"]) for r in s["faults"]) for s in with_truth),
        "components": components,
        "per_bag": [{"bag": s["bag"], "span_s": s["span_s"], "speed_x_real_time": s["speed_x_real_time"],
                     "damage": s["damage"], "ground_truth": s["ground_truth"], "decisions": s["decisions"],
                     "false_decisions": s["false_decisions"], "faults": s["faults"], "out": s.get("out", "")}
                    for s in analysed],
    }
    return FleetReport(data, _markdown(data))


def _markdown(d: dict[str, Any]) -> str:
    e = d["engine"]
    lines = ["# Fleet analysis", "",
             f"{d['analysed']} of {d['bags']} bags analysed on {e.get('workers', '?')} worker(s) "
             f"({e.get('scheduler', 'local')}) in {_fmt(e.get('wall_s', math.nan), 1)} s.", ""]
    if d["with_ground_truth"]:
        lines += [f"Bags with ground truth: {d['with_ground_truth']}: {d['faults_classified']} of {d['faults']} "
                  f"faults isolated with the right class, {d['false_decisions']} false decisions.", ""]
    lines += ["## Which component shows which fault, how often and how early", ""]
    if not d["components"]:
        lines.append("No fault decided in any bag.")
    else:
        lines += ["| component | class | bags | isolated at, median (s from the bag's start) | "
                  "delay after the onset, median (s; bags with ground truth) |", "|---|---|---|---|---|"]
        for comp, classes in sorted(d["components"].items()):
            for cls, entry in sorted(classes.items()):
                lines.append(f"| {comp} | {cls} | {entry['count']} | {_fmt(entry['isolated_at_median_s'])} | "
                             f"{_fmt(entry['delay_median_s'])} |")
    lines += ["", "## Per bag", "", "| bag | span (s) | decisions (component class at s) | faults right | "
              "false decisions |", "|---|---|---|---|---|"]
    for b in d["per_bag"]:
        decided = "; ".join(f"{x['component']} {x['class']} {x['isolated_at']:.3f}" for x in b["decisions"]) or "none"
        right = (f"{sum(bool(r['classified']) for r in b['faults'])} of {len(b['faults'])}"
                 if b["ground_truth"] else "(no ground truth)")
        false = (", ".join(f"{x['component']} {x['class']} at {x['at']:.3f} s" for x in b["false_decisions"]) or "none"
                 ) if b["ground_truth"] else "-"
        damage = " (damaged: analysed up to the damage)" if b["damage"] else ""
        lines.append(f"| `{b['bag']}`{damage} | {b['span_s']:.2f} | {decided} | {right} | {false} |")
    lines += ["", "## Bags that could not be read", ""]
    lines += [f"- `{u['bag']}`: {u['reason']}" for u in d["unreadable"]] or ["None."]
    return "\n".join(lines) + "\n"


def write_report(report: FleetReport, out: Path, plots: bool = True) -> list[Path]:
    """fleet.md, fleet.json and (``plots``) fleet.png in ``out``; the paths written."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "fleet.md", out / "fleet.json"]
    written[0].write_text(report.markdown)
    written[1].write_text(json.dumps(_nan_to_none(report.data), indent=1))
    if plots:
        written.append(out / "fleet.png")
        _plot(report.data, written[-1])
    return written


def _nan_to_none(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _nan_to_none(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_nan_to_none(x) for x in v]
    return v


def _plot(d: dict[str, Any], path: Path) -> None:
    """Left: how often each component shows each class (bags); right: when (isolation times)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    rows = [(c, k, e) for c, classes in sorted(d["components"].items()) for k, e in sorted(classes.items())]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, max(3.0, 0.4 * len(rows) + 1.5)), sharey=True)
    labels = [f"{c}: {k}" for c, k, _ in rows]
    y = list(range(len(rows)))
    ax1.barh(y, [e["count"] for _, _, e in rows], color="tab:red")
    ax1.set_yticks(y, labels, fontsize=8)
    ax1.set_xlabel("bags with the decision")
    ax1.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax1.invert_yaxis()
    for k, (_, _, e) in enumerate(rows):
        ax2.scatter(e["isolated_at_s"], [k] * len(e["isolated_at_s"]), s=12, color="tab:blue")
    ax2.set_xlabel("isolated at (s from the bag's start)")
    unread = len(d["unreadable"])
    fig.suptitle(f"Fleet: {d['analysed']} of {d['bags']} bags analysed"
                 + (f", {unread} unreadable" if unread else "")
                 + (f"; {d['false_decisions']} false decisions in {d['with_ground_truth']} bags with ground truth"
                    if d["with_ground_truth"] else ""), fontsize=10)
    if not rows:
        ax1.text(0.5, 0.5, "no fault decided", ha="center", transform=ax1.transAxes)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
