"""A current sensor fault is decided on its own sensor and not on the other lanes' (issue 12: the
soak suite decided current sensors 1 and 2 after sensor 3). On the code before the fix, seed 12
decided current sensors of other lanes 0.06-0.10 s after the right one: the DDV filter, restarted
without the faulty sensor, moved another lane's resistance estimate in its transient, and that
lane's shift was taken as the sensor's lane. The row now also requires the lane's set-of-models
residual, which sees its current sensor within ms. (Still open, docs/fusion.md: at this low
excitation seed 11 decides `coil<j> coil_resistance` 0.126 s after the onset, before the
U-independent symptom that names the current sensor confirms at 0.25 s.)"""

from __future__ import annotations

import pytest

from fdi_fusion.offline import run_scenario

LOW_EXCITATION = {"type": "pilot", "amplitude": 0.004, "bandwidth": 3.0, "mean_interval": 0.3}
ONSET = 4.0


@pytest.mark.parametrize("lane", [3, 1])
def test_a_current_sensor_fault_is_not_decided_on_other_lanes_after_the_restart(lane):
    run = run_scenario({"duration": 7.0, "seed": 12, "profile": LOW_EXCITATION,
                        "faults": [{"kind": "current_sensor", "lane": lane, "magnitude": 0.1, "onset": ONSET}]})
    assert {c for _, c, _ in run.timeline} == {f"current_sensor{lane}"}, run.timeline
    d = run.decisions[f"current_sensor{lane}"]
    assert d.fault_class == "current_sensor_fault"
    assert d.isolated_at - ONSET < 0.3
    assert d.magnitude == pytest.approx(0.1, rel=0.1)


STEPS = {"type": "step", "amplitude": 0.005, "period": 1.0}  # general.yaml's steps: a demand jump every 0.5 s


@pytest.mark.parametrize("seed", [2, 3])
def test_a_current_sensor_fault_before_a_demand_jump_is_decided_on_its_sensor_alone(seed):
    """general.yaml, current sensor 3 +0.1 A at 2.45 s on the steps profile (the demand jumps at
    2.5 s): the right decision at 2.64 s, then lanes 1, 2 and 4 alarm from the jump, the EKF's R
    shift moves to another lane, and before the fix current_sensor4 (seed 3) or current sensors
    1 and 2 and coil 4 (seed 2) were decided 0.17-0.31 s after it. The row now requires the coil
    fit's intercept of the sensor's own lane, which those lanes never had."""
    onset = 2.45
    run = run_scenario({"duration": 6.45, "seed": seed, "profile": STEPS,
                        "faults": [{"kind": "current_sensor", "lane": 3, "magnitude": 0.1, "onset": onset}]})
    assert {c for _, c, _ in run.timeline} == {"current_sensor3"}, run.timeline
    d = run.decisions["current_sensor3"]
    assert d.fault_class == "current_sensor_fault"
    assert d.isolated_at - onset < 0.3
    assert d.magnitude == pytest.approx(0.1, rel=0.1)
