"""The coupling core (fdi_fusion.coupling) and the stamped coupling commands: offline = live.

The central test runs the graph's data flow in one process with the nodes' own classes and the
timing of the live graph: ekf_node takes its samples in 10 ms batches and parity_node and
fusion_node in 3 ms ones, every message arrives after a random transport delay, and on a "busy"
machine a batch is sometimes held back by tens of ms and fusion_node starts 0.1 s behind. The
decisions (every field), the estimate frames and the coupling commands must equal those of the
offline pipeline.
"""

from __future__ import annotations

import heapq
import random
from dataclasses import fields

import numpy as np
import pytest

from actuator_ekf import settings as ekf_settings
from actuator_ekf.gating_input import GatingInput
from actuator_ekf.schedule import EstimateSchedule
from actuator_parity import settings as parity_settings
from actuator_parity.frames import ParityFrames
from actuator_parity.model_input import ModelInput
from actuator_sim.channels import MEASUREMENT_CHANNELS, RESTART_DDV_CHANNEL
from actuator_sim.coupling_horizon import CouplingHorizon, HorizonFrame, horizon_due
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from actuator_sim.stamped_commands import StampedQueue
from fdi_fusion import settings
from fdi_fusion.coupling import Coupling, DecisionChanges
from fdi_fusion.fusion import FusionCore, FusionOptions
from fdi_fusion.pipeline import Pipeline, _initial_design, default_settings
from fdi_fusion.source_restart import SourceRestarts

PILOT = {"type": "pilot", "amplitude": 0.01}
MS = 1_000_000
# ns of CPU per sample in the nodes (README's benchmark table: FilterBank.process 33 us for the
# three filters, the parity families 4 us, plus intake and frames): a batch that catches up on many
# samples sends their frames over its run, not all at one instant
SAMPLE_CPU = {"ekf": 40_000, "parity": 15_000}


def frames_of(scenario: dict) -> list[tuple[int, np.ndarray]]:
    sc = from_mapping(scenario)
    sim = Simulator(sc)
    return [(round(k * 1e9 / sc.rate), sim.step().copy()) for k in range(sc.samples)]


def offline(frames, graph=None) -> tuple[Pipeline, list]:
    pipe = Pipeline(graph=graph)
    commands = []
    receive_g, receive_m = pipe.gating.receive, pipe.model_input.receive
    pipe.gating.receive = lambda a, n, v: commands.append(("g", a, tuple(n), tuple(v))) or receive_g(a, n, v)
    pipe.model_input.receive = lambda a, n, v: commands.append(("m", a, tuple(n), tuple(v))) or receive_m(a, n, v)
    for stamp, m in frames:
        pipe.feed(stamp, MEASUREMENT_CHANNELS, m)
    pipe.finish()
    return pipe, commands


class LiveGraph:
    """ekf_node, parity_node and fusion_node as three batch-driven processes exchanging messages
    with delays, in simulated wall time (ns); each built from the same settings and classes."""

    def __init__(self, seed: int, busy: bool, graph=None, fusion_start: int | None = None,
                 horizon: bool = True) -> None:
        """``fusion_start``: fusion_node's first batch (ns; default 3 ms, busy 0.1 s); ``horizon``:
        the nodes hold their samples past fusion_node's coupling horizon, as live."""
        g = graph or default_settings()
        self.fusion_start = fusion_start
        self.rng = random.Random(seed)
        self.busy = busy
        self.bank = ekf_settings.build(g.ekf)
        self.gating = GatingInput(self.bank)
        self.schedule = EstimateSchedule(g.ekf["publish_rate"], g.ekf["sample_rate"])
        setup = parity_settings.build(g.parity, initial=_initial_design(g.parity))
        self.gen = setup.gen
        self.model_input = ModelInput(self.gen, setup.design_options, setup.model_options)
        self.core = FusionCore(settings.fusion_options(g.fusion))
        self.now = 0
        self.coupling = settings.coupling(self.core, g.fusion, clock=lambda: self.now * 1e-9)
        self.events: list = []
        self.seq = 0
        self.inbox = {"ekf": [], "parity": [], "fusion": []}  # measurement or message arrivals
        self.commands: list = []
        self.frames = ParityFrames(self.gen)  # parity_node's residual frame, as published
        self.last_arrival: dict[str, int] = {}
        clock = lambda: self.now * 1e-9  # noqa: E731
        self.horizons = {"ekf": CouplingHorizon("gating", g.ekf["horizon_wait"], clock=clock),
                         "parity": CouplingHorizon("model", g.parity["horizon_wait"], clock=clock)}
        self.horizon = horizon and self.coupling.horizon_works  # as fusion_node decides (adaptive here)
        self.horizon_sent: int | None = None
        self.working, self.work = "", 0  # the node whose batch runs, samples it processed so far
        self.sources = SourceRestarts()
        self.unsent = 0  # coupling outputs of estimate frames taken for far behind

    def at(self, t: int, what, *args) -> None:
        heapq.heappush(self.events, (t, self.seq, what, args))
        self.seq += 1

    def send(self, topic: str, node: str, message, sent: int | None = None) -> None:
        """Deliver ``message`` after a random transport delay, in order per topic (DDS keeps a
        publisher's order on a reliable topic); sent when the sample that made it was processed
        (default: the batch's time plus the CPU of the samples the batch processed before)."""
        sent = self.now + self.work * SAMPLE_CPU.get(self.working, 0) if sent is None else sent
        arrival = max(sent + self.rng.randint(200_000, 2 * MS),
                      self.last_arrival.get(topic, 0))
        self.last_arrival[topic] = arrival
        self.at(arrival, "deliver", node, message)

    def hold(self) -> int:
        """A busy machine sometimes runs a batch late (another process had the core)."""
        return self.rng.choice([0] * 8 + [15 * MS, 40 * MS]) if self.busy else 0

    def run(self, frames) -> None:
        for stamp, m in frames:  # the simulator publishes each sample at its stamp (real time)
            for node in ("ekf", "parity"):
                self.send(f"measurements>{node}", node, ("meas", stamp, m), sent=stamp)
        end = frames[-1][0] + 2_000 * MS
        if self.horizon:  # fusion_node sends the delay as it starts (a horizon frame stamped 0)
            self._send_horizon(0, sent=0)
        for node, period in (("ekf", 10 * MS), ("parity", 3 * MS), ("fusion", 3 * MS)):
            # busy: fusion_node's first batch 0.1 s late (a start-up hold the 0.2 s delay covers
            # alone; the longest start-up lags fusion_graph_test logged are not: fusion.yaml)
            first = 100 * MS if self.busy and node == "fusion" else period
            if node == "fusion" and self.fusion_start is not None:
                first = self.fusion_start
            self.at(first, "batch", node, period, end)
        while self.events:
            self.now, _, what, args = heapq.heappop(self.events)
            getattr(self, what)(*args)
        self.commands.sort(key=lambda c: (c[1], c[0]))

    def deliver(self, node: str, message) -> None:
        self.inbox[node].append(message)

    def batch(self, node: str, period: int, end: int) -> None:
        queued, self.inbox[node] = self.inbox[node], []
        self.working, self.work = node, 0
        for message in queued:
            getattr(self, f"_{node}")(message)
        if node == "fusion":  # after each batch, as fusion_node: the reorder wait, the horizon
            self._send(self.coupling.waiting())
            if self.horizon and horizon_due(self.coupling.horizon_ns, self.horizon_sent):
                self._send_horizon(self.coupling.horizon_ns)
        else:
            self._samples(node)
        if self.now < end:
            self.at(self.now + period + self.hold(), "batch", node, period, end)
        elif node == "fusion":
            self._send(self.coupling.finish())

    def _send_horizon(self, horizon_ns: int, sent: int | None = None) -> None:
        """As fusion_node: on its own topic (its own transport delays: it may overtake a command)."""
        self.horizon_sent = horizon_ns
        c = self.coupling
        frame = HorizonFrame(horizon_ns, c.delay_ns * 1e-9,
                             dict(c.newest_sent) if horizon_ns else {"gating": None, "model": None})
        names, values = frame.encode()  # through the wire format
        for node in ("ekf", "parity"):
            self.send(f"horizon>{node}", node, ("horizon", horizon_ns, (names, values)), sent=sent)

    def _command(self, node: str, kind: str, stamp: int, payload) -> bool:
        """A horizon frame for ``node`` (True: taken), else a command: noted (False)."""
        if kind == "horizon":
            self.horizons[node].receive(HorizonFrame.decode(stamp, *payload))
            return True
        self.horizons[node].command(stamp)
        return False

    def _samples(self, node: str) -> None:
        """The node's samples its horizon lets through (all of them without the horizon)."""
        for stamp, m in self.horizons[node].take():
            getattr(self, f"_{node}_sample")(stamp, m)
            self.work += 1

    def _ekf(self, message) -> None:
        kind, stamp, payload = message
        if kind in ("gating", "horizon"):
            if not self._command("ekf", kind, stamp, payload):
                self.gating.receive(stamp, *payload)
            return
        self.horizons["ekf"].push((stamp, payload))
        self._samples("ekf")

    def _ekf_sample(self, stamp: int, payload) -> None:
        self.gating.before_sample(stamp)
        if self.bank.process(stamp, MEASUREMENT_CHANNELS, payload) and self.schedule.due(stamp):
            for name, f in self.bank.filters.items():
                if f.initialized:
                    n, v = self.bank.estimates(name)
                    self.send(f"ekf/{name}", "fusion", ("ekf", stamp, (name, n, v)))

    def _parity(self, message) -> None:
        kind, stamp, payload = message
        if kind in ("model", "horizon"):
            if not self._command("parity", kind, stamp, payload):
                self.model_input.receive(stamp, *payload)
            return
        self.horizons["parity"].push((stamp, payload))
        self._samples("parity")

    def _parity_sample(self, stamp: int, payload) -> None:
        self.model_input.before_sample(stamp)
        s = self.gen.process(stamp, MEASUREMENT_CHANNELS, payload)
        if s is not None:
            self.send("residuals", "fusion", ("res", stamp, self.frames.residual_values(s)))

    def _fusion(self, message) -> None:
        """As fusion_node: the outputs of an estimate frame far behind the residual stream and
        late in the order (another run's, a late joiner's history: fdi_fusion.source_restart)
        are not sent."""
        kind, stamp, payload = message
        if kind == "ekf":
            frame = (payload[0], stamp, payload[1], payload[2])
            outputs = self.coupling.ekf_frame(*frame)
            if self.sources.ekf(frame, late=self.coupling.last_frame_late):
                self.unsent += sum(o.gating is not None for o in outputs) + sum(o.model is not None for o in outputs)
            else:
                self._send(outputs)
        else:
            restart, frames = self.sources.residual(stamp, self.frames.residual_names, payload)
            assert not restart
            for frame in frames:
                self._send(self.coupling.residual_frame(*frame))
        self._send(self.coupling.waiting())

    def _send(self, outputs) -> None:
        for o in outputs:
            for c, node, kind in ((o.gating, "ekf", "gating"), (o.model, "parity", "model")):
                if c is not None:
                    self.commands.append((kind[0], c.apply_ns, c.names, c.values))
                    self.send(kind, node, (kind, c.apply_ns, (c.names, c.values)))


def assert_same_decisions(a: FusionCore, b: FusionCore) -> None:
    assert list(a.decisions) == list(b.decisions)
    for comp, da in a.decisions.items():
        for f in fields(da):
            va, vb = getattr(da, f.name), getattr(b.decisions[comp], f.name)
            assert va == vb or (va != va and vb != vb), f"{comp}.{f.name}: live {va!r}, offline {vb!r}"


SCENARIOS = {
    # a spool sensor fault: decided, gated out of the EKF, the DDV filter restarted
    "sensor_bias": {"duration": 6.0, "seed": 3, "profile": PILOT,
                    "faults": [{"kind": "sensor_bias", "lane": 2, "magnitude": 0.5, "onset": 2.0}]},
    # a healthy heating: parity models every 0.2 s, re-designs (installed 5 s after their start)
    "heating": {"duration": 22.0, "seed": 5, "profile": PILOT,
                "drifts": [{"kind": "coil_temperature", "delta_kelvin": 40, "onset": 1.0, "duration": 12.0}]},
}


@pytest.mark.parametrize("busy", [False, True])
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_live_timing_gives_the_offline_decisions_and_coupling(name, busy):
    frames = frames_of(SCENARIOS[name])
    pipe, commands = offline(frames)
    live = LiveGraph(seed=7, busy=busy)
    live.run(frames)
    assert live.gating.late == 0 and live.model_input.late == 0 and live.coupling.late_ekf_frames == 0
    assert live.unsent == 0
    assert live.commands == sorted(commands, key=lambda c: (c[1], c[0]))
    assert_same_decisions(live.core, pipe.core)
    assert live.gen.counters.redesigns == pipe.gen.counters.redesigns
    assert np.array_equal(live.bank.filters["ddv"].x, pipe.bank.filters["ddv"].x)
    if name == "sensor_bias":
        assert "spool_sensor2" in pipe.core.decisions
        assert pipe.gating.restarts == 1 and any(RESTART_DDV_CHANNEL in c[2] for c in commands)
    else:
        assert pipe.core.decisions == {} and pipe.redesigns >= 1 and pipe.model_input.models > 10


def test_a_fusion_node_far_behind_at_the_start_holds_the_nodes_and_no_command_comes_late():
    """fusion_node's first batch 0.6 s after the first sample (the 0.2 s coupling delay covers
    0.2 s): ekf_node and parity_node hold their samples past its coupling horizon, so every
    command still reaches its sample and the run decides as offline. Without the horizon (the
    premise) the first commands come late."""
    frames = frames_of(SCENARIOS["sensor_bias"])
    pipe, commands = offline(frames)
    live = LiveGraph(seed=7, busy=True, fusion_start=600 * MS)
    live.run(frames)
    assert live.gating.late == 0 and live.model_input.late == 0 and live.coupling.late_ekf_frames == 0
    assert all(h.holds >= 1 and h.releases == 0 for h in live.horizons.values()) and live.unsent == 0
    assert live.commands == sorted(commands, key=lambda c: (c[1], c[0]))
    assert_same_decisions(live.core, pipe.core)
    assert np.array_equal(live.bank.filters["ddv"].x, pipe.bank.filters["ddv"].x)
    unheld = LiveGraph(seed=7, busy=True, fusion_start=600 * MS, horizon=False)
    unheld.run(frames)
    assert unheld.gating.late + unheld.model_input.late >= 1


def test_a_fusion_node_that_does_not_come_holds_the_nodes_for_horizon_wait_only():
    """fusion_node sent its delay, then nothing for 3 s: each node waits horizon_wait (0.8 s)
    once, then goes on; the late commands are counted, not hidden."""
    frames = frames_of(SCENARIOS["sensor_bias"])
    live = LiveGraph(seed=7, busy=False, fusion_start=3_000 * MS)
    live.run(frames)
    for h in live.horizons.values():
        assert h.releases == 1 and h.pending == 0
    assert live.gating.late >= 1


def test_a_command_stamped_later_than_the_lag_would_be_counted_late():
    """With no coupling delay the live timing cannot meet the offline samples: the late
    commands are counted (the node reports them), not hidden."""
    g = default_settings()
    graph = settings.GraphSettings(g.ekf, g.parity, {**g.fusion, "coupling_delay": 0.0})
    frames = frames_of(SCENARIOS["sensor_bias"])
    live = LiveGraph(seed=7, busy=False, graph=graph)
    live.run(frames)
    assert live.gating.late >= 1
    # a delay that leaves the nodes no room ahead of the fusion: no horizon is sent, nothing waits
    assert not live.horizon and all(h.holds == 0 and h.releases == 0 for h in live.horizons.values())


def test_a_gap_in_the_stream_longer_than_the_delay_stalls_nothing_and_decides_as_offline():
    """0.4 s without samples (the delay is 0.2 s): the samples after the gap are past the horizon,
    which the fusion moves only with them. They go unheld (no wait runs out) until the fusion's
    horizon is ahead again; the commands and decisions are the pipeline's."""
    frames = [f for f in frames_of(SCENARIOS["sensor_bias"]) if not 2_500 * MS <= f[0] < 2_900 * MS]
    pipe, commands = offline(frames)
    live = LiveGraph(seed=7, busy=True)
    live.run(frames)
    assert all(h.releases == 0 and h.gap_passes == 1 for h in live.horizons.values()) and live.unsent == 0
    assert live.gating.late == pipe.gating.late and live.model_input.late == pipe.model_input.late
    assert live.commands == sorted(commands, key=lambda c: (c[1], c[0]))
    assert_same_decisions(live.core, pipe.core)
    assert "spool_sensor2" in pipe.core.decisions


def recording_coupling(log: list, t_of, **kwargs) -> Coupling:
    """A coupling core over a fusion core that only logs the calls it gets (times via ``t_of``)."""
    core = FusionCore(FusionOptions())
    core.update_parity = lambda t, n, v: log.append(("p", t_of(t)))
    core.update_ekf = lambda f, t, n, v: log.append(("e", f, t_of(t)))
    core.gating_update = lambda t: None
    core.parity_model = lambda t: None
    return Coupling(core, delay=0.2, ekf_join=0.05, **kwargs)


def test_frames_in_any_arrival_order_reach_the_core_in_stamp_order():
    """Residual frames and EKF frames interleaved at random (the EKF up to ekf_join late): the
    core gets the same call sequence as from frames in stamp order."""
    calls: dict[str, list] = {"sorted": [], "shuffled": []}

    def make(key):
        return recording_coupling(calls[key], lambda t: t, clock=lambda: 0.0)

    residuals = [(k * MS, "r") for k in range(400)]
    ekf = [(k * MS, f) for k in range(19, 400, 20) for f in ("ddv", "cyl1", "cyl2")]
    c = make("sorted")
    for stamp, kind in sorted(residuals + ekf, key=lambda e: (e[0], e[1] != "r")):
        c.residual_frame(stamp, [], []) if kind == "r" else c.ekf_frame(kind, stamp, [], [])
    c.finish()
    rng = random.Random(1)
    last: dict[str, int] = {}

    def arrival(stamp: int, topic: str, low: int, high: int) -> int:  # in order per topic, as DDS
        last[topic] = max(last.get(topic, 0), stamp + rng.randint(low, high))
        return last[topic]

    arrivals = [(arrival(s, k, 0, 3 * MS), s, k) for s, k in residuals]
    arrivals += [(arrival(s, k, 5 * MS, 45 * MS), s, k) for s, k in ekf]
    c = make("shuffled")
    for _, stamp, kind in sorted(arrivals):
        c.residual_frame(stamp, [], []) if kind == "r" else c.ekf_frame(kind, stamp, [], [])
    c.finish()
    assert calls["shuffled"] == calls["sorted"] and c.late_ekf_frames == 0
    # an EKF frame is fed right before the first residual frame stamped after it + ekf_join
    first = calls["sorted"].index(("e", "ddv", 0.019))
    assert calls["sorted"][first - 1] == ("p", 0.069) and calls["sorted"][first + 3] == ("p", 0.07)


def test_no_output_takes_effect_at_or_before_a_horizon_already_given():
    """The coupling horizon's promise (what ekf_node and parity_node hold their samples by): every
    output returned after a horizon takes effect after it, whatever the EKF's lag, an EKF frame
    exactly ekf_join behind the residual stream included."""
    core = FusionCore(FusionOptions())
    core.update_parity = lambda t, n, v: None
    core.update_ekf = lambda f, t, n, v: None
    core.gating_update = lambda t: (["parameter_update.ddv"], [1.0])  # an output at every EKF stamp
    core.parity_model = lambda t: None
    rng = random.Random(3)
    for lag_ms in (0, 50, 10, 35):
        c = Coupling(core, delay=0.2, ekf_join=0.05, clock=lambda: 0.0)
        given, outputs = [], 0
        ekf = [k * MS for k in range(19, 2000, 20)]
        for k in range(2000):
            r = k * MS
            while ekf and ekf[0] + (lag_ms + rng.randint(0, 3)) * MS <= r:  # the EKF lag_ms behind
                for o in c.ekf_frame("ddv", ekf.pop(0), [], []):
                    outputs += 1
                    assert not given or o.gating.apply_ns > max(given), (lag_ms, o.gating.apply_ns, max(given))
                if c.horizon_ns is not None:
                    given.append(c.horizon_ns)
            for o in c.residual_frame(r, [], []):
                outputs += 1
                assert not given or o.gating.apply_ns > max(given), (lag_ms, o.gating.apply_ns, max(given))
            if c.horizon_ns is not None:
                given.append(c.horizon_ns)
        assert outputs > 90 and c.late_ekf_frames == 0


def test_residual_frames_wait_for_a_due_ekf_frame_then_give_up_after_reorder_wait():
    now = [0.0]
    seen = []
    c = recording_coupling(seen, lambda t: round(t * 1e3), reorder_wait=0.5, clock=lambda: now[0])
    c.ekf_frame("ddv", 19 * MS, [], [])
    c.ekf_frame("ddv", 39 * MS, [], [])  # the EKF's period (20 ms) is known: the next is due at 59 ms
    for k in range(0, 120):
        c.residual_frame(k * MS, [], [])
    assert seen[-1] == ("p", 109) and c.waiting_frames == 10  # 110 ms > 59 + 50: waits for it
    now[0] = 0.4
    c.waiting()
    assert c.waiting_frames == 10 and c.timeouts == 0
    now[0] = 0.6  # ekf_node is gone: after reorder_wait the frames go on without it
    c.waiting()
    assert c.waiting_frames == 0 and c.timeouts == 1 and seen[-1] == ("p", 119)
    c.ekf_frame("ddv", 59 * MS, [], [])  # it does come, late: fed at once and counted
    assert c.late_ekf_frames == 1 and seen[-1] == ("e", "ddv", 59)


def test_ekf_frames_flow_without_the_residual_stream_after_parity_wait():
    """parity_node gone: the EKF frames it would have ordered reach the core after parity_wait
    s of the clock, then as they come; the first residual frame restores the order."""
    now = [0.0]
    seen = []
    c = recording_coupling(seen, lambda t: round(t * 1e3), reorder_wait=0.5, parity_wait=2.0, clock=lambda: now[0])
    for k in range(100):
        c.residual_frame(k * MS, [], [])
    for k in range(119, 400, 20):  # the residual stream stopped at 99 ms
        c.ekf_frame("ddv", k * MS, [], [])
    assert seen[-1] == ("p", 99) and ("e", "ddv", 119) not in seen
    now[0] = 1.9
    c.waiting()
    assert c.parity_timeouts == 0 and ("e", "ddv", 119) not in seen
    now[0] = 2.1
    c.waiting()
    assert c.parity_timeouts == 1 and seen[-1] == ("e", "ddv", 399)
    c.ekf_frame("ddv", 419 * MS, [], [])  # fed as it comes
    assert seen[-1] == ("e", "ddv", 419) and c.late_ekf_frames == 0
    c.residual_frame(420 * MS, [], [])  # parity_node is back: frames are ordered again
    c.ekf_frame("ddv", 439 * MS, [], [])
    assert seen[-1] == ("p", 420)
    for k in range(421, 491):
        c.residual_frame(k * MS, [], [])
    assert seen.index(("e", "ddv", 439)) == seen.index(("p", 490)) - 1  # before the first after 439 + 50
    now[0] = 4.0
    c.residual_frame(491 * MS, [], [])
    c.waiting()  # residual frames flow: no timeout
    assert c.parity_timeouts == 1


def test_stamped_queue_releases_in_stamp_order_and_counts_late_items():
    q: StampedQueue[str] = StampedQueue()
    q.push(5, "b")
    q.push(3, "a")
    q.push(5, "c")
    assert q.due(2) == [] and q.due(4) == ["a"] and q.due(5) == ["b", "c"]
    assert q.push(5, "late") and q.late == 1 and q.last_late_ns == 0
    assert not q.push(0, "at once") and q.due(6) == ["at once", "late"] and q.late == 1


def test_decision_changes_report_new_and_reclassified_decisions_once():
    from fdi_fusion.fusion import Decision
    ch = DecisionChanges()
    d = Decision("coil3", "coil_break", 1.0, "ohm", 0.9, 1.0, 1.1, "parity", "parity only", ())
    assert ch.poll({"coil3": d}) == [("coil3", d)] and ch.poll({"coil3": d}) == []
    d2 = Decision("coil3", "coil_short", 1.0, "ohm", 0.9, 1.0, 1.1, "parity", "parity only", ())
    assert ch.poll({"coil3": d2}) == [("coil3", d2)]
    assert ch.cleared({}) and not ch.cleared({})


def test_coupling_rejects_invalid_delays():
    with pytest.raises(ValueError, match="coupling delay"):
        Coupling(FusionCore(), delay=float("nan"))
    with pytest.raises(ValueError, match="parity_every"):
        Coupling(FusionCore(), parity_every=0)


def test_residual_frames_wait_for_the_first_ekf_frames_of_a_run():
    """At a run's start ekf_node may lag more than ekf_join (a fresh clone's test run, the unit
    tests beside): its first frames still reach the core in the offline order, not late."""
    now = [0.0]
    seen = []
    c = recording_coupling(seen, lambda t: round(t * 1e3), reorder_wait=0.5, clock=lambda: now[0])
    for k in range(4, 150):  # the residual stream first, the EKF's first frames 100 ms behind it
        c.residual_frame(k * MS, [], [])
    assert seen[-1] == ("p", 54) and c.waiting_frames == 95  # 55 ms > 4 + 50: waits for the EKF
    for k in (19, 39, 59, 79):
        c.ekf_frame("ddv", k * MS, [], [])
    assert c.late_ekf_frames == 0 and c.timeouts == 0
    assert seen.index(("e", "ddv", 19)) == seen.index(("p", 70)) - 1  # its offline place: before 19 + 50 < 70
    assert seen[-1] == ("p", 149)


def test_without_any_ekf_frame_the_residual_frames_flow_after_reorder_wait_once():
    """No ekf_node at all: the wait for the first EKF frame ends after reorder_wait, once."""
    now = [0.0]
    seen = []
    c = recording_coupling(seen, lambda t: round(t * 1e3), reorder_wait=0.5, clock=lambda: now[0])
    for k in range(100):
        c.residual_frame(k * MS, [], [])
    assert seen[-1] == ("p", 50)
    now[0] = 0.6
    c.waiting()
    assert seen[-1] == ("p", 99) and c.timeouts == 1
    for k in range(100, 300):
        c.residual_frame(k * MS, [], [])
        now[0] += 0.01
        c.waiting()
    assert seen[-1] == ("p", 299) and c.timeouts == 1


def test_an_ekf_stream_behind_by_more_than_ekf_join_keeps_the_offline_order():
    """ekf_node 80 ms behind the residual stream (a busy machine), its three frames of a stamp
    arriving one by one with residual frames between them: the core gets the call sequence of
    frames in stamp order, none late. Before, the DDV frame of a stamp moved the expectation on
    and both cylinder frames came late, 39 of 60 here; a fresh clone's fusion_graph_test decided
    the leak 20 ms later live than offline (offline with this lag: 697 late frames, 4.13 s
    against 4.11 s)."""
    calls: dict[str, list] = {"sorted": [], "behind": []}
    residuals = [(k * MS, "r") for k in range(4, 420)]
    ekf = [(k * MS, f) for k in range(19, 400, 20) for f in ("ddv", "cyl1", "cyl2")]
    c = recording_coupling(calls["sorted"], lambda t: t, clock=lambda: 0.0)
    for stamp, kind in sorted(residuals + ekf, key=lambda e: (e[0], e[1] != "r")):
        c.residual_frame(stamp, [], []) if kind == "r" else c.ekf_frame(kind, stamp, [], [])
    c.finish()
    # arrival: residual frames at their stamp, EKF frames 80 ms later, 1 ms apart per filter
    order = {"ddv": 0, "cyl1": 1, "cyl2": 2}
    arrivals = [(s, 0, s, k) for s, k in residuals] + [(s + 80 * MS + order[k] * MS, 1, s, k) for s, k in ekf]
    c = recording_coupling(calls["behind"], lambda t: t, clock=lambda: 0.0)
    for _, _, stamp, kind in sorted(arrivals):
        c.residual_frame(stamp, [], []) if kind == "r" else c.ekf_frame(kind, stamp, [], [])
    c.finish()
    assert c.late_ekf_frames == 0
    assert calls["behind"] == calls["sorted"]
