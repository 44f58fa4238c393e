"""Evaluation suites: a scenario matrix run offline, scored against the truth (DAMADICS-style
indices per fault class) — the core of ``fdi_evaluate``.

A suite is a YAML mapping (docs/evaluation.md has the full format)::

    name: ci
    duration: 6.0            # s per fault run (per kind: durations: {damping: 14})
    onset: 2.0               # s, fault onset in every fault run
    seeds: [1, 2]
    scheme: adaptive         # coupling scheme of the fusion core
    profiles:                # name -> actuator_sim profile (a segment or a list of segments)
      pilot: {type: pilot, amplitude: 0.01}
    faults:                  # each entry: kind x lanes x magnitudes x ramps x onsets x profiles x seeds
      - {kind: sensor_bias, lanes: [1], magnitudes: [0.5], ramps: [0.0, 1.0], onsets: [2.0, 5.0]}
    multi_faults:            # each entry: one run per profile and seed with all its faults
      - name: bias then short
        faults: [{kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0},
                 {kind: coil_short, lane: 2, magnitude: 0.5, onset: 6.0}]
        duration: 10.0       # optional: s (default: the last onset and ramp + the suite's run after onset)
    healthy:                 # one healthy run per profile and seed (false alarms per hour) ...
      duration: 30.0
      drifts:                # ... and per named drift (actuator_sim's scenario format), if given
        uniform: [{kind: coil_temperature, delta_kelvin: 40, duration: 30, coils: [1, 2, 3, 4]}]
        coils_1_2: [{kind: coil_temperature, delta_kelvin: 40, duration: 10, coils: [1, 2]}]
    thresholds:              # optional pass/fail limits checked by fdi_evaluate (exit 1 if missed),
                             # rates over the runs with excitation (profiles not named hold*)
      isolation_accuracy: 0.9
      false_alarms_per_hour: 0.0

Runs are independent: :func:`run_suite` spreads them over the engine's workers (Dask).
"""

from __future__ import annotations

import math
import time
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from actuator_sim.faults import FAULT_KINDS
from actuator_sim.scenario import from_mapping

from .fusion import SCHEMES
from .offline import run_scenario
from .scoring import expected_component, faults_from_scenario, score
from .settings import graph_settings

PLANT_KINDS = ("coil_short", "coil_break", "coil_resistance", "valve_friction", "damping", "inner_leakage",
               "edge_wear")  # the paper's Table 3: plant (component) faults; the rest are instrument faults
SUITE_KEYS = {"name", "duration", "durations", "onset", "seeds", "scheme", "profiles", "faults", "multi_faults",
              "healthy", "thresholds"}
FAULT_KEYS = {"kind", "lanes", "magnitudes", "ramps", "onsets", "profiles"}
MULTI_KEYS = {"name", "faults", "profiles", "duration"}
MULTI_FAULT_KEYS = {"kind", "lane", "magnitude", "onset", "ramp"}
THRESHOLD_KEYS = {"detection_rate", "isolation_accuracy", "class_accuracy", "false_alarms_per_hour",
                  "multi_class_accuracy"}
HEALTHY_KEYS = {"duration", "drifts"}


class SuiteError(ValueError):
    pass


@dataclass(frozen=True)
class RunSpec:
    label: str
    profile: str
    seed: int
    scenario: dict
    scheme: str
    healthy: bool
    multi: bool = False  # a run of the multi_faults section: several faults, scored apart


@dataclass
class RunOutcome:
    spec: RunSpec
    duration: float
    results: list[dict] = field(default_factory=list)  # FaultResult dicts
    false_decisions: list[dict] = field(default_factory=list)
    first_symptom: dict[str, float] = field(default_factory=dict)
    wall_s: float = 0.0


def _check_keys(entry: Mapping, allowed: set[str], where: str) -> None:
    """:class:`SuiteError` naming ``where`` and the allowed keys when ``entry`` has others."""
    extra = set(entry) - allowed
    if extra:
        raise SuiteError(f"{where + ': ' if where else ''}unknown key(s) {sorted(extra)}; "
                         f"allowed: {', '.join(sorted(allowed))}")


def _as_list(v, where: str) -> list:
    if isinstance(v, list):
        return v
    if v is None:
        raise SuiteError(f"{where}: required")
    return [v]


def load(path: str) -> tuple[dict, list[RunSpec]]:
    """A suite file and its runs, or :class:`SuiteError` with the reason (the file's name in it)."""
    try:
        suite = yaml.safe_load(Path(path).read_text())
        return suite, expand(suite)
    except FileNotFoundError:
        raise SuiteError(f"{path}: no such suite file") from None
    except (yaml.YAMLError, SuiteError) as e:
        raise SuiteError(f"{path}: {e}") from None


def only_kinds(suite: Mapping, kinds: Sequence[str]) -> dict:
    """The suite with only its fault entries of ``kinds``, and the ``multi_faults`` entries all of
    whose faults are of them; its healthy runs, profiles and thresholds as they are (the runs keep
    their labels: ``compare_results`` compares them with the same subset of another code's). A
    kind actuator_sim does not know, or one no entry of the suite has, is refused
    (:class:`SuiteError` naming it)."""
    wanted = list(dict.fromkeys(kinds))
    unknown = [k for k in wanted if k not in FAULT_KINDS]
    if unknown:
        raise SuiteError(f"unknown fault kind(s) {unknown}; known: {', '.join(FAULT_KINDS)}")
    faults = [e for e in suite.get("faults") or [] if isinstance(e, Mapping) and e.get("kind") in wanted]
    multi = [e for e in suite.get("multi_faults") or []
             if isinstance(e, Mapping) and e.get("faults") and all(f.get("kind") in wanted for f in e["faults"])]
    present = {e["kind"] for e in faults} | {f["kind"] for e in multi for f in e["faults"]}
    missing = [k for k in wanted if k not in present]
    if missing:
        raise SuiteError(f"no fault entry of kind(s) {missing} in the suite")
    out = dict(suite)
    out["faults"] = faults
    if "multi_faults" in suite:
        out["multi_faults"] = multi
    return out


def expand(suite: Mapping) -> list[RunSpec]:
    """The suite's runs, or :class:`SuiteError` saying which entry is wrong."""
    if not isinstance(suite, Mapping):
        raise SuiteError("a suite must be a mapping")
    _check_keys(suite, SUITE_KEYS, "")
    scheme = suite.get("scheme", "adaptive")
    if scheme not in SCHEMES:
        raise SuiteError(f"scheme: {scheme!r} is not one of {', '.join(SCHEMES)}")
    profiles = suite.get("profiles") or {"pilot": {"type": "pilot", "amplitude": 0.01}}
    if not isinstance(profiles, Mapping):
        raise SuiteError("profiles: must map a name to a profile")
    seeds = [int(s) for s in _as_list(suite.get("seeds", [1]), "seeds")]
    duration, onset = float(suite.get("duration", 6.0)), float(suite.get("onset", 2.0))
    durations = dict(suite.get("durations") or {})
    specs: list[RunSpec] = []
    for k, entry in enumerate(suite.get("faults") or []):
        where = f"faults[{k}]"
        if not isinstance(entry, Mapping) or "kind" not in entry:
            raise SuiteError(f"{where}: must be a mapping with a kind")
        _check_keys(entry, FAULT_KEYS, where)
        kind = entry["kind"]
        if kind not in FAULT_KINDS:
            raise SuiteError(f"{where}.kind: unknown fault kind {kind!r}; known: {', '.join(FAULT_KINDS)}")
        lanes = [int(x) for x in _as_list(entry.get("lanes", [1 if FAULT_KINDS[kind].lanes else 0]), f"{where}.lanes")]
        mags = [float(x) for x in _as_list(entry.get("magnitudes"), f"{where}.magnitudes")]
        ramps = [float(x) for x in _as_list(entry.get("ramps", [0.0]), f"{where}.ramps")]
        # an onset later than the suite's moves the run's end with it: every run has the same
        # time after its onset (duration - onset), so delays are comparable across onsets
        onsets = [float(x) for x in _as_list(entry.get("onsets", [onset]), f"{where}.onsets")]
        names = _profile_names(entry, profiles, where)
        for lane in lanes:
            for mag in mags:
                for ramp in ramps:
                    for at in onsets:
                        for name in names:
                            for seed in seeds:
                                fault = {"kind": kind, "lane": lane, "magnitude": mag, "onset": at}
                                if ramp > 0:
                                    fault["ramp"] = ramp
                                run = max(duration, float(durations.get(kind, 0.0))) - onset
                                sc = {"duration": max(at + run, at + ramp + 1.0),
                                      "seed": seed, "profile": profiles[name], "faults": [fault]}
                                shape = f" ramp {ramp:g} s" if ramp else ""
                                when = f" at {at:g} s" if len(onsets) > 1 or at != onset else ""
                                label = f"{kind} lane {lane} {mag:g}{shape}{when} {name} seed {seed}"
                                specs.append(RunSpec(label, name, seed, sc, scheme, False))
    specs += _multi_runs(suite.get("multi_faults"), profiles, seeds, scheme, duration - onset)
    specs += _healthy_runs(suite.get("healthy"), profiles, seeds, scheme)
    if not specs:
        raise SuiteError("the suite has no runs (no faults and no healthy runs)")
    # the scenarios must be valid before any worker starts
    for s in specs:
        try:
            from_mapping(s.scenario)
        except ValueError as e:
            raise SuiteError(f"{s.label}: {e}") from None
    thresholds = suite.get("thresholds") or {}
    _check_keys(thresholds, THRESHOLD_KEYS, "thresholds")
    return specs


def _profile_names(entry: Mapping, profiles: Mapping, where: str) -> list:
    names = _as_list(entry.get("profiles", list(profiles)), f"{where}.profiles")
    for name in names:
        if name not in profiles:
            raise SuiteError(f"{where}.profiles: no profile {name!r}; defined: {', '.join(profiles)}")
    return names


def _multi_runs(entries, profiles: Mapping, seeds: list[int], scheme: str, after: float) -> list[RunSpec]:
    """One run per entry of ``multi_faults``, profile and seed, with all of the entry's faults
    (each scored against its own onset). ``after``: the run's time after the last onset and
    ramp, unless the entry gives its ``duration``."""
    if entries is None:
        return []
    if not isinstance(entries, list):
        raise SuiteError("multi_faults: must be a list of entries (name, faults, profiles, duration)")
    specs = []
    for k, entry in enumerate(entries):
        where = f"multi_faults[{k}]"
        if not isinstance(entry, Mapping) or not isinstance(entry.get("faults"), list) or len(entry["faults"]) < 2:
            raise SuiteError(f"{where}: must be a mapping whose faults list two faults or more")
        _check_keys(entry, MULTI_KEYS, where)
        faults = []
        for i, f in enumerate(entry["faults"]):
            at = f"{where}.faults[{i}]"
            if not isinstance(f, Mapping) or not {"kind", "onset"} <= set(f):
                raise SuiteError(f"{at}: must be a mapping with a kind and an onset")
            _check_keys(f, MULTI_FAULT_KEYS, at)
            if f["kind"] not in FAULT_KINDS:
                raise SuiteError(f"{at}.kind: unknown fault kind {f['kind']!r}; known: {', '.join(FAULT_KINDS)}")
            faults.append(dict(f))
        components = [expected_component(f["kind"], int(f.get("lane", 0))) for f in faults]
        if len(set(components)) != len(components):
            raise SuiteError(f"{where}: two faults of one component ({', '.join(components)}): each fault is scored "
                             "by the decision on its component")
        end = max(float(f["onset"]) + float(f.get("ramp", 0.0)) for f in faults)
        duration = float(entry.get("duration", end + after))
        name = str(entry.get("name") or " + ".join(f"{f['kind']} lane {f.get('lane', 0)}" for f in faults))
        for profile in _profile_names(entry, profiles, where):
            for seed in seeds:
                sc = {"duration": duration, "seed": seed, "profile": profiles[profile],
                      "faults": [dict(f) for f in faults]}
                specs.append(RunSpec(f"multi {name} {profile} seed {seed}", profile, seed, sc, scheme, False, True))
    return specs


def _healthy_runs(healthy, profiles: Mapping, seeds: list[int], scheme: str) -> list[RunSpec]:
    """One healthy run per profile and seed, and per named drift when ``healthy.drifts`` names
    some (a drift is the plant's healthy change, coil heating: a decision it causes is false)."""
    if not healthy:
        return []
    if healthy is True:
        healthy = {}
    if not isinstance(healthy, Mapping):
        raise SuiteError("healthy: must be a mapping (duration, drifts) or true")
    _check_keys(healthy, HEALTHY_KEYS, "healthy")
    duration = float(healthy.get("duration", 30.0))
    drifts = healthy.get("drifts")
    if drifts is not None and not (isinstance(drifts, Mapping) and drifts):
        raise SuiteError("healthy.drifts: must map a name to a list of drifts (actuator_sim's scenario format)")
    specs = []
    for name in profiles:
        for seed in seeds:
            base = {"duration": duration, "seed": seed, "profile": profiles[name]}
            if drifts is None:
                specs.append(RunSpec(f"healthy {name} seed {seed}", name, seed, base, scheme, True))
                continue
            for drift, entries in drifts.items():
                specs.append(RunSpec(f"healthy {name} drift {drift} seed {seed}", name, seed,
                                     {**base, "drifts": entries}, scheme, True))
    return specs


def run_one(spec: RunSpec, params_file: str | None = None) -> RunOutcome:
    """One run with the nodes' settings (package configs, ``params_file``) and the spec's scheme."""
    t0 = time.perf_counter()
    faults = faults_from_scenario(spec.scenario)
    onset = min((f.onset for f in faults), default=0.0)
    graph = graph_settings(params_file, {"fusion_node": {"scheme": spec.scheme}})
    run = run_scenario(spec.scenario, graph=graph, symptoms_after=onset)
    results, false = score(faults, run.decisions, run.truth, run.timeline)
    return RunOutcome(spec, float(spec.scenario["duration"]), [r.as_dict() for r in results], false,
                      dict(run.first_symptom), time.perf_counter() - t0)


def run_suite(specs: list[RunSpec], jobs: int | None = None,
              progress: Callable[[int, int, RunOutcome], None] | None = None,
              params_file: str | None = None, scheduler: str | None = None,
              task: Callable[..., Any] | None = None) -> list[RunOutcome]:
    """Every run of ``specs``, in their order: one after the other in this process for ``jobs``
    1 (and no ``scheduler``), else as tasks on the engine (:class:`fdi_fusion.engine.Engine`: a
    local cluster of ``jobs`` workers, default one per core, or the running cluster at
    ``scheduler``). ``progress(done, total, outcome)`` as each run ends. EngineError when the
    engine cannot start. ``task(spec, params_file)``: what each run does (default
    :func:`run_one`; ``fdi_false_alarms`` measures the symptoms instead)."""
    task = task or run_one
    out: list[RunOutcome] = []
    if jobs == 1 and scheduler is None:
        for s in specs:
            out.append(task(s, params_file))
            if progress:
                progress(len(out), len(specs), out[-1])
        return out
    from .engine import Engine
    done = [0]

    def on_done(_k: int, o: RunOutcome) -> None:
        done[0] += 1
        if progress:
            progress(done[0], len(specs), o)

    with Engine(scheduler, jobs) as engine:
        return engine.map(task, specs, [s.label for s in specs], on_done, params_file=params_file)


def _median(v: list[float]) -> float:
    v = [x for x in v if math.isfinite(x)]
    return float(np.median(v)) if v else math.nan


def _worst(v: list[float]) -> float:
    v = [x for x in v if math.isfinite(x)]
    return float(max(v)) if v else math.nan


def indices(outcomes: list[RunOutcome]) -> dict:
    """DAMADICS-style indices per fault kind, false alarms of the healthy runs, and Table 3."""
    per_kind: dict[str, list[dict]] = defaultdict(list)
    excited: list[dict] = []
    firsts: dict[str, dict[str, list[float]]] = defaultdict(lambda: {"ekf": [], "parity": []})
    hold: dict[str, list[dict]] = defaultdict(list)
    healthy_hours, healthy_false = 0.0, 0
    wrong_in_fault_runs = 0
    multi_runs = []
    for o in outcomes:
        if o.spec.healthy:
            healthy_hours += o.duration / 3600.0
            healthy_false += len(o.false_decisions)
            continue
        if o.spec.multi:  # scored apart: the single-fault indices stay those of one fault alone
            multi_runs.append(o)
            continue
        wrong_in_fault_runs += len(o.false_decisions)
        for r in o.results:
            per_kind[r["kind"]].append(r)
            if o.spec.profile.startswith("hold"):  # profiles named hold*: no input excitation
                hold[r["kind"]].append(r)
            else:
                excited.append(r)
            for m in ("ekf", "parity"):
                t = o.first_symptom.get(m, math.nan)
                firsts[r["kind"]][m].append(t - r["onset"] if math.isfinite(t) else math.nan)
    table = {}
    for kind, rs in per_kind.items():
        n = len(rs)
        table[kind] = {
            "runs": n,
            "detection_rate": sum(r["detected"] for r in rs) / n,
            "isolation_accuracy": sum(r["isolated"] for r in rs) / n,
            "class_accuracy": sum(r["classified"] for r in rs) / n,
            "delay_median_s": _median([r["isolation_delay"] for r in rs]),
            "delay_worst_s": _worst([r["isolation_delay"] for r in rs]),
            # the class's own delay (DAMADICS-style, apart from the component's): a provisional
            # class names the component first
            "class_delay_median_s": _median([r["classification_delay"] for r in rs]),
            "magnitude_error_median": _median([r["magnitude_error"] for r in rs]),
            "abrupt_class_accuracy": _rate([r for r in rs if r["ramp"] == 0.0]),
            "incipient_class_accuracy": _rate([r for r in rs if r["ramp"] > 0.0]),
        }
    table3 = {kind: {"category": "plant" if kind in PLANT_KINDS else "instrument",
                     "ekf_first_symptom_s": _median(firsts[kind]["ekf"]),
                     "parity_first_symptom_s": _median(firsts[kind]["parity"]),
                     "ekf_seen": _share(firsts[kind]["ekf"]), "parity_seen": _share(firsts[kind]["parity"]),
                     "without_excitation_class_accuracy": _rate(hold.get(kind, []))}
              for kind in per_kind}
    all_rs = [r for rs in per_kind.values() for r in rs]
    return {
        "per_kind": table, "table3": table3, "multi": _multi_indices(multi_runs, table),
        "healthy_hours": healthy_hours, "healthy_false_decisions": healthy_false,
        "false_alarms_per_hour": healthy_false / healthy_hours if healthy_hours else math.nan,
        "wrong_decisions_in_fault_runs": wrong_in_fault_runs,
        "overall": _overall(all_rs),
        "overall_excited": _overall(excited),  # the runs with input excitation (profiles not named hold*)
    }


def _multi_indices(runs: list[RunOutcome], alone: Mapping[str, dict]) -> dict:
    """The multi-fault runs: per run and fault (in onset order) the decision on its component and
    the delay from its own onset, beside the median delay of its kind alone (the suite's
    single-fault runs of that kind, if any); class accuracy over all their faults and over the
    faults after the first; the decisions on components no fault explains."""
    rows, later = [], []
    for o in runs:
        for order, r in enumerate(sorted(o.results, key=lambda r: r["onset"]), start=1):
            row = {"run": o.spec.label, "order": order, "kind": r["kind"], "lane": r["lane"], "onset": r["onset"],
                   "component": r["component"], "decided_class": r["decided_class"], "isolated": r["isolated"],
                   "classified": r["classified"], "isolation_delay": r["isolation_delay"],
                   "alone_delay_median_s": alone.get(r["kind"], {}).get("delay_median_s", math.nan)}
            rows.append(row)
            if order > 1:
                later.append(row)
    return {"runs": len(runs), "faults": rows, "class_accuracy": _rate(rows), "later_class_accuracy": _rate(later),
            "later_delay_median_s": _median([r["isolation_delay"] for r in later]),
            "wrong_decisions": sum(len(o.false_decisions) for o in runs),
            "false_decisions": [{"run": o.spec.label, **e} for o in runs for e in o.false_decisions]}


def _overall(rs: list[dict]) -> dict:
    return {"runs": len(rs), "detection_rate": _frac([r["detected"] for r in rs]),
            "isolation_accuracy": _frac([r["isolated"] for r in rs]),
            "class_accuracy": _frac([r["classified"] for r in rs])}


def _frac(v: list[bool]) -> float:
    return sum(v) / len(v) if v else math.nan


def _rate(rs: list[dict]) -> float:
    return _frac([r["classified"] for r in rs])


def _share(v: list[float]) -> float:
    return _frac([math.isfinite(x) for x in v])


def check_thresholds(ix: dict, thresholds: Mapping[str, float]) -> list[str]:
    """The suite's pass/fail limits that were missed (empty: all met). Rates are those of the
    runs with input excitation: without it the EKF is blind by design (Table 3)."""
    missed = []
    ov = ix["overall_excited"]
    for key in ("detection_rate", "isolation_accuracy", "class_accuracy"):
        if key in thresholds and not ov[key] >= float(thresholds[key]):
            missed.append(f"{key} {ov[key]:.3f} < {float(thresholds[key]):.3f}")
    mc = ix.get("multi", {}).get("class_accuracy", math.nan)
    if "multi_class_accuracy" in thresholds and not mc >= float(thresholds["multi_class_accuracy"]):
        missed.append(f"multi_class_accuracy {mc:.3f} < {float(thresholds['multi_class_accuracy']):.3f}")
    if "false_alarms_per_hour" in thresholds:
        fa = ix["false_alarms_per_hour"]
        if not (math.isfinite(fa) and fa <= float(thresholds["false_alarms_per_hour"])):
            missed.append(f"false_alarms_per_hour {fa:.3g} > {float(thresholds['false_alarms_per_hour']):.3g}")
    return missed

