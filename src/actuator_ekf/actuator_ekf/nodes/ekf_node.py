"""ekf_node: the paper's EKF parameter estimation (section 3) as a ROS 2 node.

Subscribes ``/actuator/measurements`` and ``/fdi/ekf_gating`` (sensor validity, parameter-update
enable and DDV restart from the fusion stage, applied at the sample each frame is stamped with:
``actuator_ekf.gating_input``; without it all sensors are valid) and ``/fdi/coupling_horizon``
(samples past fusion_node's horizon wait for it, at most ``horizon_wait``:
``actuator_sim.coupling_horizon``); publishes
``/ekf/{ddv,cyl1,cyl2}/estimates`` at ``publish_rate`` (named-channel frames: estimates, their
standard deviations, parameter support, NIS, excitation, counters) and its health on
``/diagnostics``; ``~/reset`` (std_srvs/Trigger) restarts the filters. It never subscribes to
``/actuator/ground_truth``. Parameters: ``actuator_ekf.settings``.
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from actuator_sim.channels import (
    TOPIC_COUPLING_HORIZON,
    TOPIC_DIAGNOSTICS,
    TOPIC_EKF_GATING,
    TOPIC_MEASUREMENTS,
    ekf_topic,
)
from actuator_sim.coupling_horizon import CouplingHorizon
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.ros.intake_thread import IntakeThread
from actuator_sim.ros.params import config_defaults, declare
from actuator_sim.validated_intake import FrameIntake

from .. import kernels, settings
from ..gating_input import GatingInput
from ..schedule import EstimateSchedule
from ..settings import CONFIG, NODE_NAME, PARAMS


class EkfNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        # numba loads each cached kernel at its first call (some 0.5 s for all): load them now, not
        # at the first sample (measured: the first second of samples was processed 0.5 s late)
        kernels.warm()
        self.values = v = declare(self, PARAMS, config_defaults(*CONFIG, NODE_NAME))
        self._filters()
        # every measurement frame checked once (actuator_sim.validated_intake), as offline
        self.input = FrameIntake(self.get_logger().warning, self.get_logger().info)
        # samples past fusion_node's coupling horizon wait for it (actuator_sim.coupling_horizon)
        self.horizon = CouplingHorizon("gating", v["horizon_wait"])
        # the data flow (measurements and gating in, estimates out) on its own thread, in batches
        # at most every batch_period (actuator_sim.ros.intake_thread: why not the executor)
        self.flow = IntakeThread(self, v["batch_period"], on_batch=self._after_batch)
        # measurements transient local like the publisher: a node that joins late, or while DDS
        # completes the match, starts from the publisher's recent history
        # 10 samples per round: catching up on a backlog, a coupling frame is taken within 10 samples
        self.flow.subscribe(JointState, TOPIC_MEASUREMENTS, ros_qos.stream(), self._on_measurement,
                            raw=True, per_round=10)
        self.flow.subscribe(JointState, TOPIC_EKF_GATING, ros_qos.commands(), self._on_gating)
        self.flow.subscribe(JointState, TOPIC_COUPLING_HORIZON, ros_qos.latched(),
                            ros_main.horizon_callback(self, self.horizon))
        # transient local (5 s at 50 Hz, as the residuals): a fusion node whose match completes
        # after the first frames still gets them, in order, as the offline pipeline does
        self.pubs = {name: self.create_publisher(JointState, ekf_topic(name),
                                                 ros_qos.latched(ros_qos.ESTIMATE_HISTORY))
                     for name in self.bank.filters}
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.create_service(Trigger, "~/reset", self._on_reset)
        for name in self.bank.filters:  # ~/reset_ddv, ~/reset_cyl1, ...: one filter only
            self.create_service(Trigger, f"~/reset_{name}", lambda req, resp, name=name: self._on_reset_one(name, resp))
        # says so if no frame ever comes: on the executor's thread, which owns the node's graph
        # queries (rcl_count_publishers is not thread-safe), reading the intake's counters
        self.silent = ros_main.SilentInput(self, TOPIC_MEASUREMENTS)
        self.create_timer(1.0, lambda: self.silent.check(self.input.intake.counters.seen))
        self.create_timer(1.0, lambda: self.flow.post(self._diagnostics))  # the filters' health between batches
        self.processed = 0
        self.get_logger().info(f"running filters {', '.join(self.bank.filters)}")
        self.flow.start()

    def _filters(self) -> None:
        """The filter bank, its gating input and its publishing schedule as the node starts them
        (also after a source restart: the pending gating commands belong to the old run)."""
        v = self.values
        self.bank = settings.build(v)
        self.gating = GatingInput(self.bank)
        self.schedule = EstimateSchedule(v["publish_rate"], v["sample_rate"])  # in sample time, as offline
        self._resets: dict[str, int] = {}  # each filter's restarts logged so far (_log_restarts)

    def destroy_node(self) -> None:
        self.flow.stop()
        super().destroy_node()

    def _on_measurement(self, cdr: bytes) -> None:
        restart, frames = self.input.take(cdr)
        if restart:
            self._process(self.horizon.restart())  # the old run's held samples, then the new run
            self._filters()
        for frame in frames:
            self.horizon.push(frame)
        self._process(self.horizon.take())

    def _after_batch(self) -> None:
        """Samples a horizon frame let through (or whose wait ran out) since the last sample."""
        self._process(self.horizon.take())
        if (line := self.horizon.new_release()) is not None:
            self.get_logger().warning(f"{line} (a gating frame may now come late)")

    def _process(self, frames: list) -> None:
        if not frames:
            return
        for stamp, names, values in frames:
            self.gating.before_sample(stamp)
            try:
                used = self.bank.process(stamp, names, values)
            except ValueError as e:  # a frame without the contract's channels
                self.input.refuse("malformed", str(e))
                continue
            if used:
                self.processed += 1
                if self.schedule.due(stamp):
                    self._publish()
        self._log_restarts()

    def _log_restarts(self) -> None:
        """Each restart of a filter within the run (a gap in the measurements, divergence, a
        gating restart, a request), logged with its reason: the estimates start again from the
        model's initial state, and a log that did not say so left a restarted filter's transient
        unexplained (docs/fusion.md, "Open")."""
        restarted = []
        for name, f in self.bank.filters.items():
            n = f.resets
            if n > self._resets.get(name, 0):
                restarted.append(f"{name} (restart {n} of this run): {f.health.last_reset_reason}")
                self._resets[name] = n
        if restarted:
            stamp = self.bank.stamp_ns
            at = f" at {stamp * 1e-9:.3f} s" if stamp is not None else ""
            # at most one line a second (a diverging filter restarts every window): the counts
            # say how many there were
            self.get_logger().warning(f"filters restarted{at}: {'; '.join(restarted)}", throttle_duration_sec=1.0)

    def _on_gating(self, msg: JointState) -> None:
        """Applied at the sample it is stamped with (``actuator_ekf.gating_input``; stamp 0: at once)."""
        stamp = ros_main.stamp_ns(msg)
        if self.horizon.command(stamp):  # a horizon that waited for this frame
            self.get_logger().info(self.horizon.engaged_message())
        try:
            late = self.gating.receive(stamp, list(msg.name), list(msg.position))
        except ValueError as e:
            self.get_logger().warning(f"gating frame refused: {e}")
            return
        if late:
            self.get_logger().warning(self.gating.queue.late_message("gating", stamp))

    def _on_reset_one(self, name: str, response):
        try:
            self.flow.call(lambda: self.bank.filters[name].reset(f"reset requested through ~/reset_{name}"))
        except TimeoutError as e:
            response.success, response.message = False, str(e)
            return response
        response.success = True
        response.message = f"filter {name} restarts at the next sample"
        return response

    def _on_reset(self, _request, response):
        try:
            self.flow.call(lambda: self.bank.reset("reset requested through ~/reset"))
        except TimeoutError as e:
            response.success, response.message = False, str(e)
            return response
        response.success = True
        response.message = f"filters {', '.join(self.bank.filters)} restart at the next sample"
        return response

    def _publish(self) -> None:
        stamp = self.bank.stamp_ns
        if stamp is None:
            return
        for name, pub in self.pubs.items():
            if self.bank.filters[name].initialized:
                pub.publish(ros_main.frame_message(stamp, *self.bank.estimates(name)))

    def _diagnostics(self) -> None:
        ros_main.publish_diagnostics(self, self.pub_diag, self._statuses())

    def _statuses(self) -> list:
        ok, message, values = self.input.status()
        statuses = [ros_main.diagnostic_status(
            f"{NODE_NAME}: input", "actuator_ekf", DiagnosticStatus.OK if ok else DiagnosticStatus.WARN,
            message or "measurement frames valid", values)]
        for name, f in self.bank.filters.items():
            h = f.health
            if not f.initialized and h.accepted == 0:
                level, message = DiagnosticStatus.WARN, "no measurements yet"
            elif h.resets:
                level, message = DiagnosticStatus.WARN, f"reset {h.resets}x, last: {h.last_reset_reason}"
            else:
                level, message = DiagnosticStatus.OK, "estimating"
            task = f"{NODE_NAME}: {name} filter"
            statuses.append(ros_main.diagnostic_status(task, "actuator_ekf", level, message, {
                "accepted": h.accepted, "rejected_nonfinite": h.rejected_nonfinite,
                "dropped_stamps": h.dropped_stamps, "gaps": h.gaps, "resets": h.resets,
                "paused_samples": h.paused_samples,
                "nis_window_mean": f"{h.nis_window_mean:.3f}", "refused_frames": self.input.intake.counters.refused,
                "parameter_updates": f.parameters_enabled, "gating_frames": self.gating.applied,
                "late_gating": self.gating.late, "coupling_restarts": self.gating.restarts,
                **self.horizon.as_dict()}))
        return statuses


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, EkfNode, argv=argv, done=lambda n: n.flow.error is not None,
                        failed=lambda n: n.flow.error is not None,
                        on_stop=lambda n: n.get_logger().info(
                            f"stopped after {n.processed} samples; {n.input.summary()}; {n.horizon.summary()}"))


if __name__ == "__main__":
    sys.exit(main())
