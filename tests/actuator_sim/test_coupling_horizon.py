"""The nodes' hold on fusion_node's coupling horizon (actuator_sim.coupling_horizon), ROS-free.

The graph-level property (a fusion_node far behind at a run's start: no command late, the
decisions of the offline pipeline) is tested in tests/fdi_fusion/test_coupling.py."""

import math

import pytest

from actuator_sim.coupling_horizon import HORIZON_CHANNEL, CouplingHorizon, horizon_delay

MS = 1_000_000


def frames(first_ms: int, last_ms: int) -> list[tuple[int, str]]:
    return [(k * MS, f"sample {k}") for k in range(first_ms, last_ms + 1)]


def stamps(taken) -> list[int]:
    return [f[0] // MS for f in taken]


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_a_node_without_a_horizon_frame_is_not_held():
    """ekf_node alone, or a fusion_node with a scheme that sends no command: nothing waits."""
    h = CouplingHorizon(wait=0.8, clock=Clock())
    for f in frames(0, 999):
        h.push(f)
    assert stamps(h.take()) == list(range(1000)) and h.holds == 0


def test_samples_wait_past_the_first_sample_plus_the_delay_then_follow_each_horizon():
    clock = Clock()
    h = CouplingHorizon(wait=0.8, clock=clock)
    h.receive(0, 0.2)  # fusion_node's start: the delay alone
    for f in frames(5, 400):
        h.push(f)
    # its first commands take effect at the first EKF stamp + 0.2 s, not before 5 + 200 ms
    assert stamps(h.take()) == list(range(5, 206)) and h.pending == 195 and h.holds == 1
    clock.t = 0.3
    assert h.take() == []  # still waiting (0.3 s < 0.8 s)
    h.receive(219 * MS, 0.2)  # the fusion fed the EKF frame of 19 ms
    assert stamps(h.take()) == list(range(206, 220)) and h.limit_ns == 219 * MS
    clock.t = 0.35
    h.receive(239 * MS, 0.2)
    assert stamps(h.take()) == list(range(220, 240))
    assert h.releases == 0 and h.holds == 3 and math.isclose(h.longest_hold, 0.3)


def test_a_hold_ends_after_the_wait_and_comes_back_with_a_horizon_ahead_of_the_samples():
    """fusion_node gone: the node goes on after ``wait`` s; when a horizon ahead of its samples
    comes (a new fusion_node caught up) it is held again."""
    clock = Clock()
    h = CouplingHorizon(wait=0.8, clock=clock)
    h.receive(300 * MS, 0.2)
    for f in frames(100, 600):
        h.push(f)
    assert stamps(h.take())[-1] == 300
    clock.t = 0.79
    assert h.take() == [] and not h.released
    clock.t = 0.81
    assert stamps(h.take()) == list(range(301, 601)) and h.released and h.releases == 1
    assert "no coupling horizon from fusion_node" in h.release_message() and "0.300 s" in h.release_message()
    for f in frames(601, 900):
        h.push(f)
    assert len(h.take()) == 300  # released: not held
    assert not h.receive(800 * MS, 0.2)  # behind the samples: still released
    assert h.receive(1100 * MS, 0.2) and not h.released  # ahead of them: held again
    assert "1.100 s" in h.engaged_message()
    for f in frames(901, 1200):
        h.push(f)
    assert stamps(h.take())[-1] == 1100 and h.pending == 100


def test_a_source_restart_returns_the_held_samples_and_holds_the_new_run_from_its_first_sample():
    h = CouplingHorizon(wait=0.8, clock=Clock())
    h.receive(400 * MS, 0.2)
    for f in frames(100, 500):
        h.push(f)
    assert stamps(h.take())[-1] == 400
    old = h.restart()
    assert stamps(old) == list(range(401, 501)) and h.pending == 0
    for f in frames(0, 300):  # the new run, from 0: its first commands at 0.2 s or later
        h.push(f)
    assert stamps(h.take())[-1] == 200


def test_a_zero_wait_never_holds():
    h = CouplingHorizon(wait=0.0, clock=Clock())
    h.receive(10 * MS, 0.2)
    for f in frames(0, 500):
        h.push(f)
    assert len(h.take()) == 501 and h.holds == 0 and h.releases == 0


def test_horizon_frames_are_told_from_commands_and_a_bad_delay_is_refused_with_its_value():
    assert horizon_delay([HORIZON_CHANNEL], [0.2]) == 0.2
    assert horizon_delay(["sensor_valid.i1"], [1.0]) is None
    assert horizon_delay([HORIZON_CHANNEL, "restart.ddv"], [0.2, 1.0]) is None
    for bad in ([math.nan], [-0.1], [math.inf], []):
        with pytest.raises(ValueError, match="horizon frame with coupling delay"):
            horizon_delay([HORIZON_CHANNEL], bad)
    with pytest.raises(ValueError, match="horizon_wait"):
        CouplingHorizon(wait=math.nan)
