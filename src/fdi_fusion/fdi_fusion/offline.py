"""The EKF, parity and fusion cores over a simulated scenario, without ROS transport.

Per sample: the parity generator; the EKF filter bank; every ``ekf_every`` samples (50 Hz like
ekf_node) the estimate frames go to the fusion core, every ``parity_every`` sample the residual
frame. Returns the decisions and when they were made (sample time).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from actuator_ekf.filters import FilterBank
from actuator_parity.design import design
from actuator_parity.generator import ResidualGenerator, frame_names, frame_values
from actuator_parity.thresholds_io import default_thresholds_path, load
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.parameters import DDV
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

from .fusion import Decision, FusionCore, FusionOptions


@dataclass
class Run:
    decisions: dict[str, Decision]
    # (t, component, class): every decision when it is made and again when its class is refined
    timeline: list[tuple[float, str, str]] = field(default_factory=list)
    redesigns: int = 0
    parity_alarm_samples: int = 0  # samples in ``count_window`` with any parity symptom active
    estimates: dict[str, dict[str, float]] = field(default_factory=dict)  # last EKF frames


def run_scenario(scenario: dict, options: FusionOptions | None = None, ekf_every: int = 20,
                 parity_every: int = 1, filters=("ddv", "cyl1", "cyl2"),
                 count_window: tuple[float, float] = (0.0, 0.0), on_estimates=None,
                 redesign_min_interval: float = 5.0) -> Run:
    sc = from_mapping(scenario)
    sim = Simulator(sc)
    dt = 1.0 / sc.rate
    bank = FilterBank(filters, dt)
    th, _ = load(default_thresholds_path())
    gen = ResidualGenerator(design(), th)
    core = FusionCore(options)
    run = Run(core.decisions)
    chans = MEASUREMENT_CHANNELS
    pnames = None
    seen: dict[str, str] = {}
    last_redesign = -redesign_min_interval
    for k in range(sc.samples):
        m = sim.step()
        stamp = round(k * 1e9 / sc.rate)
        t = k * dt
        s = gen.process(stamp, chans, m)
        if s is not None and k % parity_every == 0:
            if pnames is None:
                pnames = frame_names(gen)
            core.update_parity(t, pnames, frame_values(s))
        bank.process(stamp, chans, m)
        if k % ekf_every == ekf_every - 1:
            for name, f in bank.filters.items():
                if f.initialized:
                    n, v = bank.estimates(name)
                    core.update_ekf(name, t, n, v)
                    if on_estimates is not None:
                        on_estimates(t, name, dict(zip(n, v)))
            gn, gv = core.ekf_gating()
            bank.set_gating(gn, gv)
            if core.ekf_reset_requested:
                core.ekf_reset_requested = False
                bank.filters["ddv"].reset("sensor gated by the parity space")
            model = core.parity_model(t)
            if model is not None:  # like parity_node: correct at once, re-design when far off
                p = gen.design.parameters.copy()
                for n, v in zip(*model):
                    p[DDV.idx(n[4:])] = v
                if gen.set_resistances(p[:4]) and t - last_redesign >= redesign_min_interval:
                    gen.request_redesign(design(p))
                    run.redesigns += 1
                    last_redesign = t
        if count_window[0] <= t < count_window[1] and any(
                s.active for n, s in core.evidence.symptoms.items() if n.startswith("P.")):
            run.parity_alarm_samples += 1
        for comp, d in core.decisions.items():
            if seen.get(comp) != d.fault_class:
                seen[comp] = d.fault_class
                run.timeline.append((t, comp, d.fault_class))
    run.estimates = {k: dict(v) for k, v in core.evidence.estimates.items()}
    return run
