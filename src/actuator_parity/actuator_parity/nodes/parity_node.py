"""parity_node: the paper's parity-space residuals (section 4) as a ROS 2 node.

Subscribes ``/actuator/measurements`` and ``/fdi/parity_model`` (DDV parameter values from the
fusion stage, applied at the sample the frame is stamped with, ``actuator_parity.model_input``:
the coil voltages are corrected for the new coil resistances from that sample, and a re-design
follows when they moved more than the generator's ``redesign_threshold``) and
``/fdi/coupling_horizon`` (samples past fusion_node's horizon wait for it, at most
``horizon_wait``: ``actuator_sim.coupling_horizon``); publishes
``/parity/residuals`` (one named-channel frame per sample with what the decision stage reads:
alarm flags per residual of every family, the secondary fault levels, the LVDT lane offsets and
fits), ``/parity/statistics`` (every ``statistics_every``-th sample the whole sample: raw
residuals, filtered means and variances as well; ``actuator_parity.frames``) and its health on
``/diagnostics``; ``~/reset`` restarts the statistics. A re-design runs
in a worker thread and is installed ``redesign_delay`` s of sample time after its start (as
offline), rate-limited, with the raw window kept: the residual stream has no gap. Parameters:
``actuator_parity.settings``. It never subscribes to ``/actuator/ground_truth``.
"""

from __future__ import annotations

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from actuator_sim.bag_io import FrameSerializer
from actuator_sim.channels import (
    TOPIC_COUPLING_HORIZON,
    TOPIC_DIAGNOSTICS,
    TOPIC_MEASUREMENTS,
    TOPIC_PARITY_MODEL,
    TOPIC_PARITY_STATISTICS,
    TOPIC_RESIDUALS,
)
from actuator_sim.coupling_horizon import CouplingHorizon
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.ros.intake_thread import IntakeThread
from actuator_sim.ros.params import config_defaults, declare
from actuator_sim.validated_intake import FrameIntake

from .. import kernels, settings
from ..design_cache import nominal_design
from ..frames import ParityFrames
from ..generator import COIL_RESISTANCES
from ..model_input import ModelInput
from ..settings import CONFIG, NODE_NAME, PARAMS


class ParityNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        # numba loads each cached kernel at its first call: now, not at the first sample (measured:
        # the first second of residual frames came out 0.5 s late)
        kernels.warm()
        self.values = v = declare(self, PARAMS, config_defaults(*CONFIG, NODE_NAME))
        t0 = time.perf_counter()
        self._initial_design = nominal_design(settings.design_options(v))
        setup = self._generator()
        self.design_seconds = time.perf_counter() - t0
        self.frames = ParityFrames(self.gen)
        self.serialize_residuals = FrameSerializer(self.frames.residual_names)
        self.serialize_statistics = FrameSerializer(self.frames.statistics_names)
        # every measurement frame checked once (actuator_sim.validated_intake), as offline
        self.input = FrameIntake(self.get_logger().warning, self.get_logger().info)
        # samples past fusion_node's coupling horizon wait for it (actuator_sim.coupling_horizon)
        self.horizon = CouplingHorizon("model", v["horizon_wait"])
        # the data flow (measurements in, parity models in, residual frames out) on its own thread,
        # in batches at most every batch_period (actuator_sim.ros.intake_thread: why not the executor)
        self.flow = IntakeThread(self, v["batch_period"], on_batch=self._after_batch)
        # measurements transient local like the publisher: a node that joins late, or while DDS
        # completes the match, starts from the publisher's recent history
        # 10 samples per round: catching up on a backlog, a coupling frame is taken within 10 samples
        self.flow.subscribe(JointState, TOPIC_MEASUREMENTS, ros_qos.stream(), self._on_measurement,
                            raw=True, per_round=10)
        self.flow.subscribe(JointState, TOPIC_PARITY_MODEL, ros_qos.commands(), self._on_model)
        self.flow.subscribe(JointState, TOPIC_COUPLING_HORIZON, ros_qos.latched(),
                            ros_main.horizon_callback(self, self.horizon))
        # transient local like the measurements: a fusion node whose match completes late (Fast DDS
        # took 0.8 s in a demo run) still gets every frame from the first on (5 s of history)
        self.pub = self.create_publisher(JointState, TOPIC_RESIDUALS, ros_qos.stream())
        self.pub_statistics = self.create_publisher(JointState, TOPIC_PARITY_STATISTICS,
                                                     ros_qos.latched(ros_qos.STATISTICS_HISTORY))
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.create_service(Trigger, "~/reset", self._on_reset)
        # says so if no frame ever comes: on the executor's thread, which owns the node's graph
        # queries (rcl_count_publishers is not thread-safe), reading the intake's counters
        self.silent = ros_main.SilentInput(self, TOPIC_MEASUREMENTS)
        self.create_timer(1.0, lambda: self.silent.check(self.input.intake.counters.seen))
        self.create_timer(1.0, lambda: self.flow.post(self._diagnostics))  # counters between batches
        self.add_on_set_parameters_callback(self._on_set)
        self.publish_every = v["publish_every"]
        self.statistics_every = v["statistics_every"]
        self.processed = 0
        self.refused_models = 0
        self.last_refusal = ""
        self._redesigns_logged = 0
        self._first_model_logged = False
        self.get_logger().info(f"families {', '.join(self.gen.families)}; {len(self.gen.names)} residuals; "
                               f"design {self.design_seconds * 1e3:.0f} ms; thresholds from {setup.thresholds_path} "
                               f"(P_fa {setup.thresholds_meta.get('false_alarm_probability', '?')} per sample)")
        self.flow.start()

    def _generator(self):
        """The generator and its model input as the node starts them (also after a source
        restart: the re-designs and pending parity models belong to the old run)."""
        setup = settings.build(self.values, background=True, initial=self._initial_design)
        self.gen, self.thresholds = setup.gen, setup.thresholds
        self.model_input = ModelInput(self.gen, setup.design_options, setup.model_options,
                                      log=self.get_logger().warning)
        self._redesigns_logged = 0
        self._invalid_logged = 0
        return setup

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult
        for p in params:
            if p.name in self.values:
                self.values[p.name] = p.value  # a source restart rebuilds the generator with it
            if p.name == "threshold_scale":
                limits = settings.scaled(self.thresholds, self.gen.names, float(p.value))
                self.flow.post(lambda limits=limits: self.gen.set_thresholds(limits))
            elif p.name == "publish_every":
                self.publish_every = int(p.value)
            elif p.name == "statistics_every":
                self.statistics_every = int(p.value)
        return SetParametersResult(successful=True)

    def destroy_node(self) -> None:
        self.flow.stop()
        super().destroy_node()

    def _after_batch(self) -> None:
        for frame in self.horizon.take():  # let through by a horizon frame (or the wait ran out)
            self._sample(*frame)
        if (line := self.horizon.new_release()) is not None:
            self.get_logger().warning(f"{line} (a parity model may now come late)")
        m = self.model_input
        if m.models and not self._first_model_logged:
            self._first_model_logged = True
            rs = ", ".join(f"{r:.3f}" for r in m.last_model[COIL_RESISTANCES])
            self.get_logger().info(f"first parity model: coil voltages corrected for the coil resistances {rs} ohm"
                                   + ("; re-design started" if m.redesigns_started else ""))
        if self.gen.counters.invalid_statistics != self._invalid_logged:
            self._invalid_logged = self.gen.counters.invalid_statistics
            self.get_logger().error("residual statistics were not finite: restarted (the intake let something "
                                    f"through; {self._invalid_logged} time(s) so far)")
        if self.gen.counters.redesigns != self._redesigns_logged:
            self._redesigns_logged = self.gen.counters.redesigns
            self.get_logger().info(f"re-designed in {m.last_design_seconds * 1e3:.0f} ms (installed "
                                   f"{m.options.redesign_delay} s of sample time after its start, as offline)")

    def _on_measurement(self, cdr: bytes) -> None:
        restart, frames = self.input.take(cdr)
        if restart:
            for frame in self.horizon.restart():  # the old run's held samples, then the new run
                self._sample(*frame)
            self._generator()
        for frame in frames:
            self.horizon.push(frame)
        for frame in self.horizon.take():
            self._sample(*frame)

    def _sample(self, stamp: int, names, values) -> None:
        self.model_input.before_sample(stamp)
        try:
            s = self.gen.process(stamp, names, values)
        except ValueError as e:  # a frame without the contract's channels
            self.input.refuse("malformed", str(e))
            return
        if s is None:
            return
        self.processed += 1
        if self.statistics_every and self.processed % self.statistics_every == 0:
            self.pub_statistics.publish(self.serialize_statistics(stamp, self.frames.statistics_values(s)))
        if self.processed % self.publish_every:
            return
        self.pub.publish(self.serialize_residuals(stamp, self.frames.residual_values(s)))  # JointState as CDR bytes

    # -- the parity model from /fdi/parity_model (applied at its stamp: model_input) ------------
    def _on_model(self, msg: JointState) -> None:
        """Applied at the sample it is stamped with (``actuator_parity.model_input``)."""
        stamp = ros_main.stamp_ns(msg)
        if self.horizon.command(stamp):  # a horizon that waited for this model
            self.get_logger().info(self.horizon.engaged_message())
        try:
            late = self.model_input.receive(stamp, list(msg.name), list(msg.position))
        except ValueError as e:
            self.refused_models += 1
            self.last_refusal = str(e).strip("'\"")
            self.get_logger().warning(f"parity model refused: {self.last_refusal}")
            return
        if late:
            self.get_logger().warning(self.model_input.queue.late_message("parity model", stamp))

    def _on_reset(self, _request, response):
        try:
            self.flow.call(self.gen.reset)
        except TimeoutError as e:
            response.success, response.message = False, str(e)
            return response
        response.success = True
        response.message = "residual statistics restart at the next sample"
        return response

    def _diagnostics(self) -> None:
        c, m = self.gen.counters, self.model_input
        ok, refused, values = self.input.status()
        if c.accepted == 0:
            level, message = DiagnosticStatus.WARN, "no measurements yet"
        elif c.invalid_statistics:
            level, message = DiagnosticStatus.ERROR, (f"residual statistics found not finite and restarted "
                                                      f"{c.invalid_statistics}x")
        elif not ok:
            level, message = DiagnosticStatus.WARN, refused
        elif m.late:
            level, message = DiagnosticStatus.WARN, "coupling applied late (the live run differs from offline)"
        else:
            level, message = DiagnosticStatus.OK, "generating residuals"
        ros_main.publish_diagnostics(self, self.pub_diag, [ros_main.diagnostic_status(
            f"{NODE_NAME}: residuals", "actuator_parity", level, message, {
            **values, "gaps": c.gaps, "saturated": c.saturated, "transient_samples": c.transient,
            "redesigns": c.redesigns,
            "invalid_statistics": c.invalid_statistics,
            "models": m.models, "late_models": m.queue.late, "late_designs": m.late_designs,
            "failed_designs": m.failed_designs, "refused_models": self.refused_models,
            "last_refusal": self.last_refusal or m.last_error,
            "design_ms": f"{self.design_seconds * 1e3:.0f}", "published": self.processed,
            **self.horizon.as_dict()})])


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, ParityNode, argv=argv, done=lambda n: n.flow.error is not None,
                        failed=lambda n: n.flow.error is not None,
                        on_stop=lambda n: n.get_logger().info(f"stopped after {n.processed} residual samples; "
                                                              f"{n.input.summary()}; {n.horizon.summary()}"))


if __name__ == "__main__":
    sys.exit(main())
