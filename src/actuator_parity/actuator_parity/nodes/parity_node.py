"""parity_node: the paper's parity-space residuals (section 4) as a ROS 2 node.

Subscribes ``/actuator/measurements`` and ``/fdi/parity_model`` (DDV parameter values from the
fusion stage: the coil voltages are corrected for the new coil resistances from the next
sample, and a re-design follows when they moved more than the generator's
``redesign_threshold``); publishes ``/parity/residuals`` (one named-channel frame per sample:
raw residual, filtered mean and variance, alarm flags per residual of every family, the
secondary fault levels, the LVDT lane fits) and its health on ``/diagnostics``; ``~/reset``
restarts the statistics. A re-design runs in a worker thread and is installed at a sample
boundary, rate-limited, with the raw window kept: the residual stream has no gap. It never
subscribes to ``/actuator/ground_truth``.
"""

from __future__ import annotations

import sys
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from actuator_sim import ros_main
from actuator_sim.bag_io import FrameSerializer
from actuator_sim.channels import TOPIC_DIAGNOSTICS
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.parameters import DDV
from actuator_sim.ros_params import Param, config_defaults, declare

from .. import kernels
from ..design import FAMILIES, DesignOptions, design
from ..generator import COIL_RESISTANCES, GeneratorOptions, ResidualGenerator, frame_names, frame_values
from ..thresholds_io import default_thresholds_path, load

NODE_NAME = "parity_node"
TOPIC_RESIDUALS = "/parity/residuals"
TOPIC_PARITY_MODEL = "/fdi/parity_model"

PARAMS = [
    Param("families", list(FAMILIES), "Residual families to run (primary, secondary, nonlinear, set_of_models)",
          read_only=True),
    Param("sample_rate", 1000.0, "Nominal measurement rate (Hz)", 10.0, 20000.0, read_only=True),
    Param("batch_period", 0.003, "Measurements are taken from the queue every this many seconds (each executor "
          "wake-up costs CPU, each period adds up to its length to the latency)",
          0.0002, 0.1, read_only=True),
    Param("publish_every", 1, "Publish the residual frame of every N-th sample", 1, 1000),
    Param("thresholds_file", "", "YAML file of alarm limits ('' = the package's config/parity_thresholds.yaml)",
          read_only=True),
    Param("threshold_scale", 1.0, "Factor on every alarm limit", 0.1, 100.0),
    Param("primary.forgetting", 0.99, "Forgetting factor of the recursive mean/variance (primary)", 0.5, 0.99999,
          read_only=True),
    Param("secondary.forgetting", 0.95, "Forgetting factor (secondary)", 0.5, 0.99999, read_only=True),
    Param("nonlinear.forgetting", 0.99, "Forgetting factor (nonlinear)", 0.5, 0.99999, read_only=True),
    Param("set_of_models.forgetting", 0.99, "Forgetting factor (set of models)", 0.5, 0.99999, read_only=True),
    Param("design.primary_order", 4, "Parity window order s of the equivalent-coil relations", 2, 8,
          read_only=True),
    Param("design.set_order", 3, "Parity window order s of the set-of-models relations", 1, 6, read_only=True),
    Param("redesign_threshold", 0.05, "Relative coil-resistance change in /fdi/parity_model beyond which the "
          "node re-designs (below it the coil voltages are corrected; 0 = every model)", 0.0, 1.0, read_only=True),
    Param("redesign_min_interval", 5.0, "Minimum time between two re-designs from /fdi/parity_model (s)",
          0.0, 3600.0),
]


class ParityNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        # numba loads each cached kernel at its first call: now, not at the first sample (measured:
        # the first second of residual frames came out 0.5 s late)
        kernels.warm()
        v = declare(self, PARAMS, config_defaults("actuator_parity", "parity.yaml", NODE_NAME))
        self.v = v
        self.options = DesignOptions(sample_time=1.0 / v["sample_rate"], primary_order=v["design.primary_order"],
                                     set_order=v["design.set_order"])
        path = v["thresholds_file"] or default_thresholds_path()
        self.thresholds, meta = load(path)
        forgetting = {f: v[f"{f}.forgetting"] for f in FAMILIES}
        t0 = time.perf_counter()
        d = design(options=self.options)
        self.gen = ResidualGenerator(d, {}, GeneratorOptions(families=tuple(v["families"]), forgetting=forgetting,
                                                             sample_time=1.0 / v["sample_rate"],
                                                             redesign_threshold=v["redesign_threshold"]))
        self.gen.set_thresholds({n: t for n, t in self.thresholds.items() if n in self.gen.names})
        self._apply_scale(v["threshold_scale"])
        self.design_seconds = time.perf_counter() - t0
        self.frame_names = frame_names(self.gen)
        self.serializer = FrameSerializer(self.frame_names)
        self.intake, self.sub_meas = ros_main.measurement_intake(self)
        self.decoder = FrameDecoder()
        self.create_timer(v["batch_period"], self._take_batch)
        self.create_subscription(JointState, TOPIC_PARITY_MODEL, self._on_model, ros_main.latched_qos())
        # transient local like the measurements: a fusion node whose match completes late (Fast DDS
        # took 0.8 s in a demo run) still gets every frame from the first on (5 s of history)
        self.pub = self.create_publisher(JointState, TOPIC_RESIDUALS, ros_main.latched_qos(5000))
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_timer(1.0, self._diagnostics)
        self.create_timer(0.2, self._maybe_redesign)
        self.add_on_set_parameters_callback(self._on_set)
        self.publish_every = v["publish_every"]
        self.processed = 0
        self.bad_frames = 0
        self.last_bad = ""
        self.pending_model: np.ndarray | None = None
        self.last_redesign = -1e9
        self.refused_models = 0
        self.models = 0
        self.last_refusal = ""
        self._worker: threading.Thread | None = None
        self.get_logger().info(f"families {', '.join(self.gen.families)}; {len(self.gen.names)} residuals; "
                               f"design {self.design_seconds * 1e3:.0f} ms; thresholds from {path} "
                               f"(P_fa {meta.get('false_alarm_probability', '?')} per sample)")

    def _apply_scale(self, scale: float) -> None:
        self.gen.set_thresholds({n: type(t)(t.mean_limit * scale, t.variance_limit * scale)
                                 for n, t in self.thresholds.items() if n in self.gen.names})

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult
        for p in params:
            if p.name == "threshold_scale":
                self._apply_scale(float(p.value))
            elif p.name == "publish_every":
                self.publish_every = int(p.value)
        return SetParametersResult(successful=True)

    def destroy_node(self) -> None:
        self.intake.destroy_node()
        super().destroy_node()

    def _take_batch(self) -> None:
        ros_main.drain(self.sub_meas, self._on_measurement, limit=5000)

    def _on_measurement(self, cdr: bytes) -> None:
        try:
            stamp, names, values = self.decoder.decode(cdr)
            s = self.gen.process(stamp, names, values)
        except ValueError as e:
            self.bad_frames += 1
            if self.bad_frames == 1 or self.bad_frames % 1000 == 0:
                self.get_logger().warning(f"ignoring measurement frame ({self.bad_frames} so far): {e}")
            self.last_bad = str(e)
            return
        if s is None:
            return
        self.processed += 1
        if self.processed % self.publish_every:
            return
        self.pub.publish(self.serializer(stamp, frame_values(s)))  # JointState as CDR bytes

    # -- re-design from /fdi/parity_model --------------------------------------------------
    def _on_model(self, msg: JointState) -> None:
        p = self.gen.design.parameters.copy()
        try:
            for name, value in zip(msg.name, msg.position):
                key = name[4:] if name.startswith("ddv.") else name
                p[DDV.idx(key)] = float(value)
            DDV.validate(p)
            far = self.gen.set_resistances(p[COIL_RESISTANCES])  # corrected from the next sample on
        except (KeyError, ValueError) as e:
            self.refused_models += 1
            self.last_refusal = str(e).strip("'\"")
            self.get_logger().warning(f"parity model refused: {self.last_refusal}")
            return
        self.models += 1
        if self.models == 1:
            rs = ", ".join(f"{r:.3f}" for r in p[COIL_RESISTANCES])
            self.get_logger().info(f"first parity model: coil voltages corrected for the coil resistances {rs} ohm"
                                   + ("; re-design requested" if far else ""))
        if far:  # the linearization changes too: re-design (rate-limited, in a worker thread)
            self.pending_model = p

    def _maybe_redesign(self) -> None:
        if self.pending_model is None or (self._worker is not None and self._worker.is_alive()):
            return
        if time.monotonic() - self.last_redesign < self.get_parameter("redesign_min_interval").value:
            return
        p, self.pending_model = self.pending_model, None
        self.last_redesign = time.monotonic()

        def work() -> None:
            t0 = time.perf_counter()
            try:
                self.gen.request_redesign(design(p, self.options))
            except ValueError as e:
                self.refused_models += 1
                self.last_refusal = str(e)
                self.get_logger().warning(f"re-design failed: {e}")
                return
            self.design_seconds = time.perf_counter() - t0
            self.get_logger().info(f"re-designed in {self.design_seconds * 1e3:.0f} ms")

        self._worker = threading.Thread(target=work, daemon=True)
        self._worker.start()

    def _on_reset(self, _request, response):
        self.gen.reset()
        response.success = True
        response.message = "residual statistics restart at the next sample"
        return response

    def _diagnostics(self) -> None:
        c = self.gen.counters
        if c.accepted == 0:
            level, message = DiagnosticStatus.WARN, "no measurements yet"
        elif c.rejected_nonfinite or c.dropped_stamps or self.bad_frames:
            level, message = DiagnosticStatus.WARN, "bad input rejected (see counters)"
        else:
            level, message = DiagnosticStatus.OK, "generating residuals"
        ros_main.publish_diagnostics(self, self.pub_diag, [ros_main.diagnostic_status(
            f"{NODE_NAME}: residuals", "actuator_parity", level, message, {
            "accepted": c.accepted, "rejected_nonfinite": c.rejected_nonfinite, "dropped_stamps": c.dropped_stamps,
            "gaps": c.gaps, "saturated": c.saturated, "bad_frames": self.bad_frames, "redesigns": c.redesigns,
            "models": self.models,
            "refused_models": self.refused_models, "last_refusal": self.last_refusal,
            "design_ms": f"{self.design_seconds * 1e3:.0f}", "published": self.processed})])


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, ParityNode, argv=argv,
                        on_stop=lambda n: n.get_logger().info(f"stopped after {n.processed} residual samples"))


if __name__ == "__main__":
    sys.exit(main())
