"""A second DDV fault after a decided one: the main job's scenario (ros2_ws/demo.sh).

The single-fault rule of the DDV holds back an EKF-only row on a second DDV component (the EKF is
pulled by the fault already decided) unless the parity space alone isolates that component too.
Without that exception the demo's coil 2 short was not decided at all once the DDV filter ran
every sample (2026-12-17: its R_2 estimate came before the parity-named coil_resistance it used
to refine, and the short's row is EKF-only).
"""

from __future__ import annotations

import pytest

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import load
from actuator_sim.simulator import Simulator
from fdi_fusion.pipeline import Pipeline

DEMO = "src/actuator_sim/scenarios/demo_faults.yaml"


@pytest.fixture(scope="module")
def demo():
    from pathlib import Path

    sc = load(Path(__file__).resolve().parents[2] / DEMO)
    pipe = Pipeline()
    sim = Simulator(sc)
    for k in range(sc.samples):
        pipe.feed(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step())
    pipe.finish()
    return pipe.core.decisions


def test_the_demo_decides_its_three_faults_and_nothing_else(demo):
    assert {c: d.fault_class for c, d in demo.items()} == {
        "spool_sensor1": "spool_sensor_fault", "coil2": "coil_short", "cylinder1": "inner_leakage"}


def test_the_coil_short_after_the_lvdt_bias_is_decided_within_a_second(demo):
    d = demo["coil2"]
    assert 6.0 <= d.isolated_at <= 7.0, d.isolated_at  # the short at 6 s (measured: 6.88 s)
    assert "parity" in d.methods and "ekf" in d.methods
    assert abs(d.magnitude - 5.0) < 0.5  # R_2 halved: 5 ohm
