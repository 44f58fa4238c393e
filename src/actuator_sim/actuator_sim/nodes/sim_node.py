"""sim_node: the simulated actuator as a ROS 2 node.

Publishes ``/actuator/measurements`` (every sample), ``/actuator/ground_truth`` (evaluation only,
at ``ground_truth_rate``) and its health on ``/diagnostics``; takes ram demands from
``/actuator/demand`` (std_msgs/Float64, used by ``topic`` profile segments); faults are injected at
run time through the ``fault.*`` parameters. Real-time paced by default; ``real_time_factor``
N runs N times faster, 0 as fast as possible, and then (or with ``publish_clock``) stamps are sim
time and ``/clock`` is published for nodes started with ``use_sim_time:=true``.

``scenario`` set at run time ends the run and begins the new scenario's from t = 0 (the fault
parameters' values applied as at start-up), after the start conditions (``wait_for_*``), on the
same publishers (a late joiner's history may begin with the run before); the diagnosis nodes
take the stamps' jump back as a source restart, as of a new sim_node. ``hold``
keeps the node from producing samples (set together with ``scenario``: the new run waits until
a recorder has switched its bag, say); the real-time clock goes on from the release.
"""

from __future__ import annotations

import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from .. import kernels
from ..bag_io import FrameSerializer
from ..channels import MEASUREMENT_CHANNELS, TOPIC_DEMAND, TOPIC_DIAGNOSTICS, TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS
from ..fault_params import FAULT_PARAMS, HARD_FAULT_VALUES
from ..faults import FAULT_KINDS
from ..profiles import SEGMENT_FIELDS, make_segment
from ..ros import main as ros_main
from ..ros import qos as ros_qos
from ..ros.params import Param, check, config_defaults, declare
from ..scenario import Scenario, ScenarioError, load
from ..simulator import SimulationError, Simulator

NODE_NAME = "sim_node"
PROFILES = tuple(SEGMENT_FIELDS)

PARAMS = [
    Param("scenario", "", "Scenario YAML file; empty = built-in scenario (profile below, no faults); set at "
          "run time: the run ends and the new scenario's begins from t = 0"),
    Param("hold", False, "Produce no sample while true (changeable at run time; pacing resumes at the release)"),
    Param("rate", 1000.0, "Output sample rate (Hz)", 10.0, 20000.0, read_only=True),
    Param("seed", 0, "Noise and pilot-demand seed (when no scenario file)", 0, 2**31 - 1, read_only=True),
    Param("substeps", 2, "Integrator steps per sample (ROS2 Rosenbrock)", 1, 50, read_only=True),
    Param("profile", "pilot", "Demand profile when no scenario file; changeable at run time",
          choices=PROFILES),
    Param("profile_amplitude", 0.008, "Demand amplitude (m) of the built-in profile", 0.0, 0.022),
    Param("duration", 0.0, "Stop after this sim time (s); 0 = scenario duration, or forever without one",
          0.0, 1e7, read_only=True),
    Param("exit_at_end", True, "Exit (code 0) when the duration is reached", read_only=True),
    Param("real_time_factor", 1.0, "1 = real time, N = N times faster, 0 = as fast as possible",
          0.0, 1000.0, read_only=True),
    Param("publish_clock", False, "Publish /clock and stamp with sim time (implied by factor != 1)",
          read_only=True),
    Param("ground_truth_rate", 100.0, "Rate of /actuator/ground_truth (Hz), 0 = off", 0.0, 20000.0,
          read_only=True),
    Param("diagnostics_rate", 1.0, "Rate of /diagnostics (Hz)", 0.1, 100.0, read_only=True),
    Param("qos_depth", 5000, "History of the measurement publisher (transient local): what a late or lagging "
          "subscriber can still get", 1, 100000, read_only=True),
    Param("publish_batch", 2, "Samples produced per wake-up (stamps stay exact; adds (batch-1)/rate latency)",
          1, 1000, read_only=True),
    Param("wait_for_subscribers", 0, "Start only when this many subscribers match the measurements",
          0, 1000, read_only=True),
    Param("wait_for_topics", [""], "Start only when each of these topics has a publisher and a subscriber "
          "(e.g. the diagnosis graph's coupling topics: its first coupling frames then reach their nodes in "
          "time instead of after a late DDS match)", read_only=True),
    Param("fault_ramp", 0.0, "Ramp time (s) of faults set at run time; 0 = abrupt", 0.0, 3600.0),
]


def _fault_param(fp) -> Param:
    """The node parameter of one run-time fault (range and unit from the fault kind)."""
    k = FAULT_KINDS[fp.kind]
    if fp.kind == "sensor_hard":
        return Param(fp.name, fp.default, k.doc, choices=tuple(HARD_FAULT_VALUES))
    if fp.kind == "coil_break":
        return Param(fp.name, fp.default, k.doc)
    return Param(fp.name, fp.default, f"{k.doc} [{k.unit}]", k.low, k.high)


PARAMS += [_fault_param(fp) for fp in FAULT_PARAMS.values()]
PARAM_BY_NAME = {p.name: p for p in PARAMS}


class SimNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        kernels.warm()  # load the compiled plant from numba's cache now, not at the first sample
        v = declare(self, PARAMS, config_defaults("actuator_sim", "sim.yaml", NODE_NAME))
        self.factor = v["real_time_factor"]
        self.sim_time_stamps = v["publish_clock"] or self.factor != 1.0
        self.exit_at_end = v["exit_at_end"]
        self.fault_ramp = v["fault_ramp"]
        self.hold = v["hold"]
        self.wait_for = v["wait_for_subscribers"]
        self.wait_for_topics = [t for t in v["wait_for_topics"] if t]
        self.batch = v["publish_batch"]
        self.qos_depth = v["qos_depth"]
        self.run_id = 0  # counts the runs: a sample due in one run is never published in the next
        self.pub_meas = self.pub_truth = None
        self._begin_run(self._scenario(v), v)
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.pub_clock = self.create_publisher(Clock, "/clock", 10) if self.sim_time_stamps else None
        self.create_subscription(Float64, TOPIC_DEMAND, self._on_demand, 10)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.frame = FrameSerializer(MEASUREMENT_CHANNELS)
        self.demand: float | None = None
        self._diag_count = 0
        self._diag_t = time.monotonic()
        self.create_timer(1.0 / v["diagnostics_rate"], self._publish_diagnostics)
        # Samples are produced by a thread that sleeps until each is due: a 1 kHz executor timer
        # would cost far more CPU in wait-set handling than the simulation itself.
        self.lock = threading.Lock()
        self.stop_event = threading.Event()
        self.thread = threading.Thread(target=self._run, name="sim_loop", daemon=True)
        self.thread.start()
        self._log_run()

    # -- set-up --------------------------------------------------------------------------------
    def _begin_run(self, scenario: Scenario, v: dict) -> None:
        """A run of ``scenario`` from t = 0 (``v``: the parameters' values): a new simulator with
        the fault parameters' values applied, on the same publishers."""
        self.scenario = scenario
        self.sim = Simulator(scenario)
        end = v["duration"] or (scenario.duration if v["scenario"] else 0.0)
        self.end_sample = int(round(end * scenario.rate)) if end > 0 else None
        for name, fp in FAULT_PARAMS.items():  # faults given at start-up, or still set from the run before
            if v[name] != fp.default:
                self.sim.set_runtime_fault(fp.kind, fp.lane, fp.magnitude(v[name]), self.fault_ramp)
        # the publishers stay from run to run: their subscribers stay matched. New ones had to be
        # matched again by each subscriber, and in 2 of 12 runs of a fusion graph test one node's
        # match came 0.17-0.21 s after the others' (its first sample that much later: the first
        # coupling frames then reached ekf_node 6-60 ms late; 2026-12-24, fresh clone)
        if self.pub_meas is None:
            self.pub_meas = self.create_publisher(JointState, TOPIC_MEASUREMENTS, ros_qos.stream(self.qos_depth))
            self.pub_truth = self.create_publisher(JointState, TOPIC_GROUND_TRUTH,
                                                   ros_qos.latched(ros_qos.GROUND_TRUTH_HISTORY))
        gt = v["ground_truth_rate"]
        self.truth_every = max(1, int(round(scenario.rate / gt))) if gt > 0 else 0
        self.run_id += 1
        self.done = False
        self.error: str | None = None
        self.published = 0
        self.max_lag = 0.0
        self._t0_wall = time.monotonic()
        self._t0_ros = self.get_clock().now().nanoseconds

    def _end_run(self) -> None:
        """The run so far ended for a new one: its samples acknowledged by the reliable readers (a
        recorder then has all of them before it switches its bag; bounded), and logged."""
        self.pub_meas.wait_for_all_acked(Duration(seconds=1.0))
        self.get_logger().info(f"run of '{self.scenario.name}' ended at t = {self.sim.t:.3f} s after "
                               f"{self.published} samples: a new scenario")

    def _log_run(self) -> None:
        self.get_logger().info(
            f"simulating '{self.scenario.name}' at {self.scenario.rate:g} Hz, "
            f"{'as fast as possible' if self.factor == 0 else f'{self.factor:g}x real time'}"
            + (f", until t = {self.end_sample / self.scenario.rate:g} s" if self.end_sample else "")
            + (" (held)" if self.hold else ""))

    def _values(self) -> dict:
        """Every parameter's current value, by name."""
        return {p.name: self.get_parameter(p.name).value for p in PARAMS}

    def _new_scenario(self, path: str) -> tuple[Scenario | None, str]:
        """The scenario a run-time ``scenario`` value names, or None and the reason it is refused."""
        v = dict(self._values(), scenario=path)
        try:
            return self._scenario(v), ""
        except (ScenarioError, ValueError, OSError) as e:
            return None, f"scenario: {e}"

    def _scenario(self, v: dict) -> Scenario:
        if v["scenario"]:
            return load(v["scenario"])
        sc = Scenario(name="built-in", rate=v["rate"], seed=v["seed"], substeps=v["substeps"])
        sc.profile = [self._segment(v["profile"], v["profile_amplitude"])]
        sc.duration = v["duration"] or 1e7
        return sc

    @staticmethod
    def _segment(kind: str, amplitude: float):
        spec = {"type": kind}
        if "amplitude" in SEGMENT_FIELDS[kind]:
            spec["amplitude"] = amplitude
        return make_segment(spec)

    # -- callbacks -----------------------------------------------------------------------------
    def _wired(self) -> bool:
        """Every topic of ``wait_for_topics`` has a publisher and a subscriber in the graph."""
        return all(self.count_publishers(t) and self.count_subscribers(t) for t in self.wait_for_topics)

    def _on_demand(self, msg: Float64) -> None:
        if msg.data != msg.data or abs(msg.data) > 0.022:
            self.get_logger().warning(f"ignoring demand {msg.data!r}: must be finite and within +-0.022 m")
            return
        self.demand = float(msg.data)

    def _on_set_parameters(self, params) -> SetParametersResult:
        changes = []
        for p in params:
            spec = PARAM_BY_NAME.get(p.name)
            if spec is None:
                continue
            reason = check(spec, p.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            value = p.value
            if p.name == "scenario":  # loaded here: a bad file is refused, the run goes on
                scenario, reason = self._new_scenario(p.value)
                if scenario is None:
                    return SetParametersResult(successful=False, reason=reason)
                value = (p.value, scenario)
            changes.append((p.name, value))
        ramp = next((val for n, val in changes if n == "fault_ramp"), self.fault_ramp)
        with self.lock:
            self._apply(changes, ramp)
        return SetParametersResult(successful=True)

    def _apply(self, changes: list, ramp: float) -> None:
        for name, value in changes:
            if name == "fault_ramp":
                self.fault_ramp = value
            elif name == "hold":
                self.hold = value
                self.get_logger().info(f"{'held' if value else 'released'} at t = {self.sim.t:.3f} s")
            elif name == "scenario":
                path, scenario = value
                self._end_run()
                v = self._values()  # the values before this call, with this call's faults
                v.update({n: val for n, val in changes if n in FAULT_PARAMS}, scenario=path)
                self._begin_run(scenario, v)
                self._log_run()
            elif name == "profile":
                self.sim.profile.segments = [self._segment(value, self.get_parameter("profile_amplitude").value)]
                self.sim.profile._k = 0
                self.sim.profile._t0 = self.sim.t
            elif name == "profile_amplitude":
                kind = self.get_parameter("profile").value
                self.sim.profile.segments = [self._segment(kind, value)]
            elif name in FAULT_PARAMS:
                fp = FAULT_PARAMS[name]
                self.sim.set_runtime_fault(fp.kind, fp.lane, fp.magnitude(value), ramp)
                self.get_logger().info(f"fault parameter {name} = {value} at t = {self.sim.t:.3f} s")

    def _run(self) -> None:
        try:
            while not self.stop_event.is_set():
                wait = self._produce() if not self.done else 0.05  # after a run's end: a new scenario may come
                if wait > 0:
                    self.stop_event.wait(wait)
        except Exception as e:  # report, do not die silently in a thread
            self.error = f"simulation loop failed: {e!r}"
            self.get_logger().error(self.error)
            self.done = True

    def _produce(self) -> float:
        """Publish every sample that is due; return the time (s) until the next one."""
        run = self.run_id
        dt = self.sim.dt
        if self.hold:  # the pacing's origin moves with the hold: no burst of samples at the release
            self._t0_wall = time.monotonic() - (self.sim.k * dt / self.factor if self.factor > 0 else 0.0)
            return 0.01
        if self.published == 0 and (self.pub_meas.get_subscription_count() < self.wait_for or not self._wired()):
            self._t0_wall = time.monotonic()
            self._t0_ros = self.get_clock().now().nanoseconds
            return 0.01
        if self.factor > 0:
            elapsed = (time.monotonic() - self._t0_wall) * self.factor
            due = int(elapsed / dt) + 1
            self.max_lag = max(self.max_lag, (due - 1 - self.sim.k) * dt / self.factor)
            due = min(due, self.sim.k + 1000)
            if due - self.sim.k < self.batch and (self.end_sample is None or due < self.end_sample):
                return self._t0_wall + (self.sim.k + self.batch - 1) * dt / self.factor - time.monotonic()
        else:
            due = self.sim.k + 100
        with self.lock:
            if run != self.run_id or self.hold:  # a new run (or a hold) came while this one was due
                return 0.0
            while self.sim.k < due:
                if self.end_sample is not None and self.sim.k >= self.end_sample:
                    self.done = True
                    return 0.0
                self._publish_sample()
                if self.done:
                    return 0.0
        if self.factor == 0:
            return 0.0  # as fast as possible (subscribers may lag by qos_depth samples)
        return self._t0_wall + (self.sim.k + self.batch - 1) * dt / self.factor - time.monotonic()

    def _publish_sample(self) -> None:
        k = self.sim.k
        try:
            m = self.sim.step(self.demand)
        except SimulationError as e:
            self.error = str(e)
            self.get_logger().error(self.error)
            self.done = True
            return
        stamp = int(round(k * 1e9 / self.scenario.rate))
        if not self.sim_time_stamps:
            stamp += self._t0_ros
        self.pub_meas.publish(self.frame(stamp, m))
        self.published += 1
        if self.pub_clock is not None:
            c = Clock()
            c.clock.sec, c.clock.nanosec = divmod(stamp, 1_000_000_000)
            self.pub_clock.publish(c)
        if self.truth_every and k % self.truth_every == 0:
            names, values = self.sim.ground_truth()
            js = JointState(name=names, position=values)
            js.header.stamp.sec, js.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
            self.pub_truth.publish(js)

    def shutdown(self) -> None:
        self.stop_event.set()
        self.thread.join(timeout=5.0)

    def _publish_diagnostics(self) -> None:
        now = time.monotonic()
        rate = (self.published - self._diag_count) / max(now - self._diag_t, 1e-9)
        self._diag_count, self._diag_t = self.published, now
        lagging = self.factor > 0 and self.max_lag > 0.1
        if self.error:
            level, message = DiagnosticStatus.ERROR, self.error
        elif lagging:
            level, message = DiagnosticStatus.WARN, f"behind real time by up to {self.max_lag * 1e3:.0f} ms"
        else:
            level, message = DiagnosticStatus.OK, "running" if not self.done else "finished"
        st = ros_main.diagnostic_status(f"{NODE_NAME}: simulation", "actuator_sim", level, message, {
            "sim_time_s": f"{self.sim.t:.3f}", "samples_published": self.published,
            "publish_rate_hz": f"{rate:.1f}", "max_lag_ms": f"{self.max_lag * 1e3:.2f}",
            "active_faults": ", ".join(sorted(self.sim.active)) or "none"})
        self.max_lag = 0.0
        ros_main.publish_diagnostics(self, self.pub_diag, [st])


def _stop(node: SimNode) -> None:
    node.shutdown()
    # the last samples may still be unacknowledged by a reliable subscriber (a recorder) when the
    # node is destroyed; seen as 2 of 1900 missing at the end of an as-fast-as-possible run on a
    # busy machine. Wait (bounded) until every reliable reader has them.
    node.pub_meas.wait_for_all_acked(Duration(seconds=2.0))
    node._publish_diagnostics()
    node.get_logger().info(f"stopped at t = {node.sim.t:.3f} s after {node.published} samples")


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, SimNode, config_errors=(ScenarioError, ValueError),
                        done=lambda n: n.done and n.exit_at_end, failed=lambda n: n.error is not None,
                        on_stop=_stop, argv=argv)


if __name__ == "__main__":
    sys.exit(main())
