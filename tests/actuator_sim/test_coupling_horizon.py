"""The nodes' hold on fusion_node's coupling horizon (actuator_sim.coupling_horizon), ROS-free.

The graph-level properties (a fusion_node far behind at a run's start, gone, or slow; a gap in
the stream; a delay too short for a horizon: no command late, the decisions of the offline
pipeline) are tested in tests/fdi_fusion/test_coupling.py."""

import math

import pytest

from actuator_sim.coupling_horizon import HORIZON_CHANNELS, CouplingHorizon, HorizonFrame

MS = 1_000_000


def frames(first_ms: int, last_ms: int) -> list[tuple[int, str]]:
    return [(k * MS, f"sample {k}") for k in range(first_ms, last_ms + 1)]


def stamps(taken) -> list[int]:
    return [f[0] // MS for f in taken]


def feed(h: CouplingHorizon, first_ms: int, last_ms: int) -> list[int]:
    """Push the samples of ``first_ms``..``last_ms``; the stamps (ms) ``take`` then lets through."""
    for f in frames(first_ms, last_ms):
        h.push(f)
    return stamps(h.take())


def horizon(h_ms: int, gating_ms: int | None = None, delay: float = 0.2) -> HorizonFrame:
    return HorizonFrame(h_ms * MS, delay, {"gating": None if gating_ms is None else gating_ms * MS, "model": None})


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def held(clock: Clock | None = None, wait: float = 0.8) -> CouplingHorizon:
    return CouplingHorizon("gating", wait=wait, clock=clock or Clock())


def test_a_node_without_a_horizon_frame_is_not_held():
    """ekf_node alone, or a fusion_node with a scheme that sends no command: nothing waits."""
    h = held()
    assert feed(h, 0, 999) == list(range(1000)) and h.holds == 0


def test_samples_wait_past_the_first_sample_plus_the_delay_then_follow_each_horizon():
    clock = Clock()
    h = held(clock)
    h.receive(horizon(0))  # fusion_node's start: the delay alone
    for f in frames(5, 400):
        h.push(f)
    # its first commands take effect at the first EKF stamp + 0.2 s, not before 5 + 200 ms
    assert stamps(h.take()) == list(range(5, 206)) and h.pending == 195 and h.holds == 1
    clock.t = 0.3
    assert h.take() == []  # still waiting (0.3 s < 0.8 s)
    h.receive(horizon(219))
    assert stamps(h.take()) == list(range(206, 220)) and h.limit_ns == 219 * MS
    clock.t = 0.35
    h.receive(horizon(239))
    assert stamps(h.take()) == list(range(220, 240))
    assert h.releases == 0 and h.holds == 3 and math.isclose(h.longest_hold, 0.3)


def test_a_horizon_waits_for_the_command_it_covers():
    """The horizon and the commands travel on two topics: a horizon that overtook the gating
    frame it covers is used only once that frame has come."""
    h = held()
    h.receive(horizon(0))
    assert feed(h, 0, 400)[-1] == 200
    h.receive(horizon(300, gating_ms=280))  # covers the gating frame stamped 280 ms
    assert h.take() == [] and h.horizon_ns is None
    h.command(250 * MS)  # an older one: not yet
    assert h.take() == []
    h.command(280 * MS)
    assert stamps(h.take())[-1] == 300


def test_a_sample_waits_at_most_the_wait_from_its_arrival_then_the_node_goes_on_until_a_horizon_leads():
    """fusion_node gone, or slower than real time: no sample waits longer than ``wait``; a
    horizon ahead of the samples (a fusion_node caught up) holds the node again."""
    clock = Clock()
    h = held(clock)
    h.receive(horizon(300))
    assert feed(h, 100, 600)[-1] == 300
    clock.t = 0.5
    h.receive(horizon(310))  # a fusion_node that creeps on does not reset the samples' wait
    assert stamps(h.take())[-1] == 310
    clock.t = 0.79
    assert h.take() == [] and not h.released
    clock.t = 0.81
    assert stamps(h.take()) == list(range(311, 601)) and h.released and h.releases == 1
    line = h.new_release()
    assert "no coupling horizon from fusion_node" in line and "0.310 s" in line and h.new_release() is None
    for f in frames(601, 900):
        h.push(f)
    assert len(h.take()) == 300  # released: not held
    assert not h.receive(horizon(800))  # behind the samples: still released
    assert h.receive(horizon(1100)) and not h.released  # ahead of them: held again
    assert "1.100 s" in h.engaged_message()
    assert feed(h, 901, 1200)[-1] == 1100 and h.pending == 100


def test_a_sample_after_a_gap_goes_unheld_until_a_horizon_ahead_of_the_samples_comes():
    """A gap in the stream longer than the delay: the post-gap samples are past the horizon,
    which the fusion can move only with them: they are not held (and no wait runs out)."""
    h = held()
    h.receive(horizon(0))
    for f in frames(0, 250):
        h.push(f)
    h.receive(horizon(400))
    assert stamps(h.take())[-1] == 250
    # 9 ms without samples: no gap, the horizon holds nothing here
    assert feed(h, 260, 270)[-1] == 270 and h.gap_passes == 0
    # 630 ms without samples
    assert feed(h, 900, 950) == list(range(900, 951)) and h.gap_passes == 1 and h.released and h.releases == 0
    assert h.new_release() is None  # not a wait given up: nothing to warn about
    assert h.receive(horizon(1100)) and not h.released  # the fusion is past the gap
    assert feed(h, 951, 1200)[-1] == 1100


def test_a_source_restart_returns_the_held_samples_and_holds_the_new_run_while_fusion_node_is_alive():
    clock = Clock()
    h = held(clock)
    h.receive(horizon(400))
    assert feed(h, 100, 500)[-1] == 400
    clock.t = 2.0  # fusion_node's last frame 2 s ago (it repeats its newest every second)
    old = h.restart()
    assert stamps(old) == list(range(401, 501)) and h.pending == 0 and h.delay_ns == 200 * MS
    # the new run, from 0: its first commands take effect at 0.2 s or later
    assert feed(h, 0, 300)[-1] == 200
    h.receive(horizon(400))  # fusion_node's first horizon of the new run
    assert stamps(h.take())[-1] == 300
    clock.t = 10.0  # then nothing for 8 s: fusion_node is gone
    h.restart()
    assert h.delay_ns is None
    assert feed(h, 0, 300)[-1] == 300  # free
    h.receive(horizon(0))  # a fusion_node comes, the node past its first sample + 0.2 s: released
    assert h.released


def test_a_horizon_of_another_run_far_ahead_of_the_samples_is_ignored():
    h = held()
    h.receive(horizon(0))
    for f in frames(0, 100):
        h.push(f)
    h.receive(horizon(30_000))  # the previous run's, 30 s: more than 1 s past the samples + delay
    assert h.ignored == 1 and stamps(h.take())[-1] == 100 and h.limit_ns == 200 * MS


def test_a_zero_wait_never_holds():
    h = held(wait=0.0)
    h.receive(horizon(10))
    for f in frames(0, 500):
        h.push(f)
    assert len(h.take()) == 501 and h.holds == 0 and h.releases == 0


def test_horizon_frames_round_trip_and_bad_ones_are_refused_with_the_channel_named():
    f = HorizonFrame(1_799_000_000_123_456_789, 0.2, {"gating": 1_798_999_999_900_000_001, "model": None})
    names, values = f.encode()
    assert names == HORIZON_CHANNELS and HorizonFrame.decode(f.horizon_ns, names, values) == f
    for bad, what in (([0.2, math.nan, -1.0], "coupling.gating_before"), ([-0.1, 0.0, -1.0], "delay"),
                      ([0.2, -1.0, -2.0], "coupling.model_before")):
        with pytest.raises(ValueError, match=what):
            HorizonFrame.decode(10 * MS, names, bad)
    with pytest.raises(ValueError, match="needs the channels"):
        HorizonFrame.decode(10 * MS, ["coupling.delay"], [0.2])
    with pytest.raises(ValueError, match="horizon_wait"):
        CouplingHorizon("gating", wait=math.nan)
    with pytest.raises(ValueError, match="unknown command topic"):
        CouplingHorizon("decisions")
