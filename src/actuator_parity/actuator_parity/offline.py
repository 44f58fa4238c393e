"""Run the residual generator over a simulated scenario without ROS (reports, tests, calibration)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

from .design import Design
from .design_cache import nominal_design
from .evaluation import Threshold
from .generator import GeneratorOptions, ResidualGenerator


@dataclass
class ResidualTrace:
    """Per-sample arrays over the residual names (samples before the first full window are NaN)."""

    names: tuple[str, ...]
    t: np.ndarray
    raw: np.ndarray
    mean: np.ndarray
    var: np.ndarray
    alarm_mean: np.ndarray
    alarm_var: np.ndarray
    level: np.ndarray
    frames: np.ndarray

    def column(self, name: str) -> int:
        return self.names.index(name)


def simulate_frames(scenario: dict) -> tuple[np.ndarray, float]:
    """Measurement frames (samples x channels) of a scenario mapping, and its sample time."""
    sc = from_mapping(scenario)
    sim = Simulator(sc)
    return np.array([sim.step().copy() for _ in range(sc.samples)]), 1.0 / sc.rate


def run_frames(frames: np.ndarray, dt: float, gen: ResidualGenerator) -> ResidualTrace:
    """Feed frames (in :data:`MEASUREMENT_CHANNELS` order) through ``gen`` one by one."""
    n, k = len(frames), len(gen.names)
    out = {a: np.full((n, k), np.nan) for a in ("raw", "mean", "var")}
    am, av = np.zeros((n, k), bool), np.zeros((n, k), bool)
    level = np.full((n, 5), np.nan)
    names = MEASUREMENT_CHANNELS
    for j in range(n):
        s = gen.process(round(j * dt * 1e9), names, frames[j])
        if s is None:
            continue
        out["raw"][j], out["mean"][j], out["var"][j] = s.raw, s.mean, s.var
        am[j], av[j] = s.alarm_mean, s.alarm_var
        if s.level.size:
            level[j] = s.level
    return ResidualTrace(gen.names, np.arange(n) * dt, out["raw"], out["mean"], out["var"], am, av, level, frames)


def simulate_residuals(scenario: dict, thresholds: dict[str, Threshold] | None = None, the_design: Design | None = None,
                       options: GeneratorOptions | None = None) -> ResidualTrace:
    frames, dt = simulate_frames(scenario)
    gen = ResidualGenerator(the_design or nominal_design(), thresholds, options)
    return run_frames(frames, dt, gen)
