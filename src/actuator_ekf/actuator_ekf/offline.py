"""Run the EKF filters over a simulated scenario without ROS (for reports, tests and benchmarks)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

from .filters import FilterBank


@dataclass
class Trace:
    t: list[float] = field(default_factory=list)
    x: dict[str, list[np.ndarray]] = field(default_factory=dict)
    sd: dict[str, list[np.ndarray]] = field(default_factory=dict)
    truth: list[dict[str, float]] = field(default_factory=list)

    def arrays(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.array(self.t), np.array(self.x[name]), np.array(self.sd[name])

    def true(self, key: str) -> np.ndarray:
        return np.array([d.get(key, np.nan) for d in self.truth])


def simulate_and_estimate(scenario: dict, filters=("ddv", "cyl1", "cyl2"), every: int = 20) -> tuple[Trace, FilterBank]:
    """Simulate ``scenario`` (a scenario mapping) and run the filter bank on every sample;
    record estimates, standard deviations and the ground truth every ``every`` samples."""
    sc = from_mapping(scenario)
    sim = Simulator(sc)
    bank = FilterBank(filters, 1.0 / sc.rate)
    tr = Trace(x={n: [] for n in bank.filters}, sd={n: [] for n in bank.filters})
    names = list(MEASUREMENT_CHANNELS)
    for k in range(sc.samples):
        m = sim.step()
        bank.process(round(k * 1e9 / sc.rate), names, m)
        if k % every == every - 1:
            tr.t.append((k + 1) / sc.rate)
            for n, f in bank.filters.items():
                tr.x[n].append(f.x.copy())
                tr.sd[n].append(f.sd.copy())
            tr.truth.append(dict(zip(*sim.ground_truth())))
    return tr, bank
