"""The EKF, parity and fusion cores over a simulated scenario, without ROS transport.

The simulator's measurement frames go through :class:`~fdi_fusion.pipeline.Pipeline` (what the
four-node graph does per sample). Returns the decisions and when they were made (sample time).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

from .coupling import DecisionChanges
from .fusion import Decision, FusionOptions
from .pipeline import EstimateHook, Pipeline
from .settings import GraphSettings
from .symptoms import Condition, Method


@dataclass
class Run:
    decisions: dict[str, Decision]
    # (t, component, class): every decision when it is made and again when its class is refined
    timeline: list[tuple[float, str, str]] = field(default_factory=list)
    redesigns: int = 0
    parity_alarm_samples: int = 0  # samples in ``count_window`` with any parity symptom active
    first_symptom: dict[str, float] = field(default_factory=dict)  # method ("ekf"/"parity") -> first time
    truth: dict[str, float] = field(default_factory=dict)  # the simulator's ground truth at the end


def track_decisions(changes: DecisionChanges, core, t: float, timeline: list[tuple[float, str, str]]) -> None:
    """Append to ``timeline`` every decision that is new or changed class since the last call
    (the change detection fusion_node publishes on)."""
    for comp, d in changes.poll(core.decisions):
        timeline.append((t, comp, d.fault_class))


def run_scenario(scenario: dict, options: FusionOptions | None = None,
                 count_window: tuple[float, float] = (0.0, 0.0), on_estimates: EstimateHook | None = None,
                 graph: GraphSettings | None = None, symptoms_after: float = 0.0) -> Run:
    """Simulate ``scenario`` (actuator_sim mapping) and run the cores over it. ``first_symptom``:
    the first time after ``symptoms_after`` that each method had a symptom (EKF NIS excluded)."""
    sc = from_mapping(scenario)
    sim = Simulator(sc)
    pipe = Pipeline(options, graph, on_estimates=on_estimates)
    core = pipe.core
    run = Run(core.decisions)
    changes = DecisionChanges()
    for k in range(sc.samples):
        m = sim.step()
        stamp = round(k * 1e9 / sc.rate)  # the stamps sim_node and the simulate tool give
        pipe.feed(stamp, MEASUREMENT_CHANNELS, m)
        t = pipe.time_of(stamp)
        if t >= symptoms_after and len(run.first_symptom) < 2:
            for n, s in core.evidence.symptoms.items():
                if s.active and n.condition is not Condition.NIS:
                    run.first_symptom.setdefault(n.method.value, t)
        if count_window[0] <= t < count_window[1] and any(
                s.active for n, s in core.evidence.symptoms.items() if n.method is Method.PARITY):
            run.parity_alarm_samples += 1
        track_decisions(changes, core, t, run.timeline)
    pipe.finish()
    track_decisions(changes, core, pipe.time_of(round((sc.samples - 1) * 1e9 / sc.rate)), run.timeline)
    run.redesigns = pipe.redesigns
    run.truth = dict(zip(*sim.ground_truth()))
    return run
