"""The graph started on a warm actuator decides nothing (src/actuator_sim/scenarios/warm_start.yaml).

Healthy coils 16 % (coil 3: 24 %) above their cold resistance from the first sample. The parity
space starts from the cold design; the first model the fusion sends (the EKF's resistances,
within 0.06 s) is applied at once, not slewed at 2 %/s: slewed, the mismatch's residuals decided
`coil3 coil_resistance` (16.4 ohm) at 4.44 s, before the first re-design was installed.
"""

from __future__ import annotations

from pathlib import Path

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import load
from actuator_sim.simulator import Simulator
from fdi_fusion.pipeline import Pipeline

SCENARIO = Path(__file__).resolve().parents[2] / "src/actuator_sim/scenarios/warm_start.yaml"


def test_a_start_on_warm_coils_decides_no_fault():
    sc = load(SCENARIO)
    sc.duration = 12.0  # past the first re-design (installed 5 s after its start)
    pipe = Pipeline()
    sim = Simulator(sc)
    for k in range(int(sc.duration * sc.rate)):
        pipe.feed(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step())
    pipe.finish()
    assert pipe.core.decisions == {}, {c: (d.fault_class, d.isolated_at) for c, d in pipe.core.decisions.items()}
