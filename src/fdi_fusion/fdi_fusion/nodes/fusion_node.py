"""fusion_node: the paper's EKF-to-parity coupling (section 5) and the fault decisions.

Subscribes ``/ekf/{ddv,cyl1,cyl2}/estimates`` and ``/parity/residuals``; publishes
``/fdi/decisions`` (``diagnostic_msgs/DiagnosticArray``, one status per monitored component:
level, class, magnitude, confidence, times, methods and evidence as key/values; reliable,
transient local) whenever a decision changes and once a second, a summary on ``/diagnostics``,
and for the adaptive scheme the coupling topics ``/fdi/parity_model`` and ``/fdi/ekf_gating``
(reliable, transient local). ``~/reset`` clears the latched decisions. When the adaptive scheme
gates a sensor it asks ``/ekf_node/reset`` to restart the EKF on the valid sensors. Inputs that
stop are reported as stale (level STALE), not as healthy. It never subscribes to
``/actuator/ground_truth``.
"""

from __future__ import annotations

import math
import sys
import time
from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from actuator_sim import ros_main
from actuator_sim.channels import TOPIC_DIAGNOSTICS
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.ros_params import Param, config_defaults, declare

from ..catalog import COMPONENTS
from ..fusion import SCHEMES, Decision, FusionCore, FusionOptions

NODE_NAME = "fusion_node"
TOPIC_DECISIONS = "/fdi/decisions"
TOPIC_PARITY_MODEL = "/fdi/parity_model"
TOPIC_GATING = "/fdi/ekf_gating"
FILTERS = ("ddv", "cyl1", "cyl2")

PARAMS = [
    Param("scheme", "adaptive", "Coupling scheme: none, comparison or adaptive (paper section 5)",
          read_only=True, choices=SCHEMES),
    Param("stale_after", 1.0, "Seconds without input after which a source is reported stale", 0.1, 60.0),
    Param("isolation_delay", 0.05, "Seconds a candidate must stay the best match before it is decided", 0.0, 10.0,
          read_only=True),
    Param("model_update_interval", 0.2, "Minimum seconds between two parity models (adaptive)", 0.05, 3600.0,
          read_only=True),
    Param("ekf_reset_service", "/ekf_node/reset_ddv",
          "Trigger service that restarts the DDV filter after a gating change",
          read_only=True),
    Param("parity_every", 1, "Use every N-th residual frame", 1, 100, read_only=True),
    Param("batch_period", 0.003, "Residual frames are taken from the queue every this many seconds: each "
          "wake-up of the executor costs a few hundred us of CPU, each period adds up to its length to the "
          "decision latency", 0.0005, 0.1, read_only=True),
    Param("log_symptoms", False, "Log the set of active symptoms whenever it changes (diagnosis of the diagnosis)"),
]


def decision_status(component: str, d: Decision | None, stale: list[str]) -> DiagnosticStatus:
    """One component's status: OK (no decision), ERROR (fault decided), STALE (inputs missing)."""
    if d is None:
        if stale:
            return ros_main.diagnostic_status(f"fdi: {component}", component, DiagnosticStatus.STALE,
                                              f"inputs stale: {', '.join(stale)}", {"stale": ", ".join(stale)})
        return ros_main.diagnostic_status(f"fdi: {component}", component, DiagnosticStatus.OK, "no fault", {})
    return ros_main.diagnostic_status(f"fdi: {component}", component, DiagnosticStatus.ERROR,
                                      f"{d.fault_class} ({d.magnitude:.4g} {d.unit})", {
                                          "fault_class": d.fault_class, "magnitude": f"{d.magnitude:.6g}",
                                          "unit": d.unit, "confidence": f"{d.confidence:.2f}",
                                          "detected_at": f"{d.detected_at:.4f}", "isolated_at": f"{d.isolated_at:.4f}",
                                          "refined_at": "" if math.isnan(d.refined_at) else f"{d.refined_at:.4f}",
                                          "classified_at": f"{d.classified_at:.4f}",
                                          "methods": d.methods, "agreement": d.agreement,
                                          "evidence": " ".join(d.evidence)})


class FusionNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        v = declare(self, PARAMS, config_defaults("fdi_fusion", "fusion.yaml", NODE_NAME))
        self.core = FusionCore(FusionOptions(scheme=v["scheme"], stale_after=v["stale_after"],
                                             isolation_delay=v["isolation_delay"],
                                             model_update_interval=v["model_update_interval"]))
        self.parity_every = v["parity_every"]
        for f in FILTERS:
            self.create_subscription(JointState, f"/ekf/{f}/estimates", lambda m, f=f: self._on_ekf(f, m), 100)
        # residual frames (1 kHz) are taken in batches from a timer: one wake-up per batch, as CDR
        # bytes (a message object of ~100 channels would cost some 90 us to build per frame)
        self.intake, self.sub_res = ros_main.batched_intake(self, JointState, "/parity/residuals",
                                                            ros_main.latched_qos(5000), raw=True)
        self.decoder = FrameDecoder()
        self.bad_frames = 0
        self.log_symptoms = bool(v["log_symptoms"])  # read per frame: kept here, updated on set
        self.add_on_set_parameters_callback(self._on_set)
        self.create_timer(v["batch_period"], lambda: ros_main.drain(self.sub_res, self._on_parity, limit=5000))
        latched = ros_main.latched_qos()
        self.pub_decisions = self.create_publisher(DiagnosticArray, TOPIC_DECISIONS, latched)
        self.pub_model = self.create_publisher(JointState, TOPIC_PARITY_MODEL, latched)
        self.pub_gating = self.create_publisher(JointState, TOPIC_GATING, latched)
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.reset_client = self.create_client(Trigger, v["ekf_reset_service"])
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_timer(1.0, self._periodic)
        self.create_timer(0.02, self._coupling)
        self._ekf_queue: deque = deque()
        self._latency_ms: deque[float] = deque(maxlen=20000)  # parity path, last 20 s at 1 kHz
        self._symptoms: tuple = ()
        self.frames = 0
        self._published: tuple = ()
        self._gating: tuple = ()
        self.last_rx: dict[str, float] = {}
        self.get_logger().info(f"coupling scheme {v['scheme']}; monitoring {len(COMPONENTS)} components")

    # -- inputs ----------------------------------------------------------------------------
    @staticmethod
    def _t(msg: JointState) -> float:
        """Sample time (s) of a frame: its stamp, so decision times match the bag and the sim."""
        return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9

    # The EKF (50 Hz) and the parity space (1 kHz) arrive on two topics with different delays.
    # The core must see them in sample-time order, as offline (fusion_report, fdi_analyze) does:
    # an EKF frame waits until the residual frames up to its stamp are in, or at most
    # ``REORDER_WAIT`` s of wall time (the parity node may be gone; under load on two cores the
    # residual frames were seen more than 0.2 s late).
    REORDER_WAIT = 1.0

    def _on_ekf(self, name: str, msg: JointState) -> None:
        now = time.monotonic()
        self.last_rx[f"ekf.{name}"] = now
        self._ekf_queue.append((self._t(msg), name, list(msg.name), list(msg.position), now))

    def _flush_ekf(self, upto: float | None, strict: bool = False) -> None:
        """Feed queued EKF frames with stamps up to ``upto`` (before it with ``strict``; None: those
        waiting too long), then the coupling outputs, as the offline pipeline computes them right
        after the EKF frames of a sample."""
        now = time.monotonic()
        fed = False
        while self._ekf_queue:
            t, name, names, values, arrived = self._ekf_queue[0]
            if upto is not None and (t >= upto if strict else t > upto):
                break
            if upto is None and now - arrived < self.REORDER_WAIT:
                break
            self._ekf_queue.popleft()
            self.core.update_ekf(name, t, names, values)
            fed = True
        if fed:
            self._coupling_outputs()
        self._maybe_publish()

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult
        for p in params:
            if p.name == "log_symptoms":
                self.log_symptoms = bool(p.value)
        return SetParametersResult(successful=True)

    def _on_parity(self, cdr: bytes) -> None:
        self.last_rx["parity"] = time.monotonic()
        try:
            stamp_ns, names, values = self.decoder.decode(cdr)
        except ValueError as e:
            self.bad_frames += 1
            if self.bad_frames == 1 or self.bad_frames % 1000 == 0:
                self.get_logger().warning(f"ignoring residual frame ({self.bad_frames} so far): {e}")
            return
        self.frames += 1
        sec, nsec = divmod(stamp_ns, 1_000_000_000)
        t = sec + nsec * 1e-9  # as _t() computes the EKF frames' times (same rounding: same order)
        # the order of the offline pipeline: a sample's residual frame, then the EKF frames of that
        # sample, then the next sample's residual frame
        if self._ekf_queue and self._ekf_queue[0][0] < t:
            self._flush_ekf(t, strict=True)
        if self.frames % self.parity_every:
            return
        self.core.update_parity(t, names, values)
        self._latency_ms.append((time.time_ns() - stamp_ns) * 1e-6)
        self._maybe_publish()

    def latency(self) -> tuple[float, float, int] | None:
        """Median and p99 (ms) of the parity path, sample stamp to the core's update, over the
        last frames; None with sim-time stamps (a replay or /clock: not comparable to the wall)."""
        if not self._latency_ms:
            return None
        lat = np.asarray(self._latency_ms)
        med = float(np.median(lat))
        if not -1.0 < med < 10_000.0:
            return None
        return med, float(np.percentile(lat, 99)), int(lat.size)

    def stale(self) -> list[str]:
        """Sources whose messages stopped (wall clock: a dead node sends nothing at all)."""
        now, limit = time.monotonic(), self.get_parameter("stale_after").value
        expected = ["parity"] + [f"ekf.{f}" for f in FILTERS]
        return sorted(s for s in expected if now - self.last_rx.get(s, -math.inf) > limit)

    # -- outputs ---------------------------------------------------------------------------
    def _maybe_publish(self) -> None:
        if self.log_symptoms:
            active = tuple(sorted(self.core.evidence.active()))
            if active != self._symptoms:
                self._symptoms = active
                self.get_logger().info(f"symptoms at {self.core.t:.3f} s: {' '.join(active) or 'none'}")
        # a new or re-classified decision goes out at once; magnitudes that follow the estimates
        # go out with the periodic (1 Hz) array
        key = tuple((c, d.fault_class) for c, d in sorted(self.core.decisions.items()))
        if key != self._published:
            old = {k[0]: k[1] for k in self._published}
            for c, d in sorted(self.core.decisions.items()):
                if old.get(c) != d.fault_class:
                    self.get_logger().info(
                        f"decision: {c} {d.fault_class} {d.magnitude:.4g} {d.unit} (conf {d.confidence:.2f}, "
                        f"detected {d.detected_at:.3f} s, isolated {d.isolated_at:.3f} s, {d.methods}; "
                        f"evidence {' '.join(d.evidence)})")
            self._published = key
            self._publish_decisions()

    def _publish_decisions(self) -> None:
        stale = self.stale() if self.last_rx else []
        ros_main.publish_diagnostics(self, self.pub_decisions,
                                     [decision_status(c, d, stale) for c, d in self.core.status().items()])

    def _coupling(self) -> None:
        """50 Hz: EKF frames that waited too long for their residual frames are fed anyway."""
        self._flush_ekf(None)

    def _coupling_outputs(self) -> None:
        """Gating, EKF restart and parity model from the core (scheme b), published on change."""
        gn, gv = self.core.ekf_gating()
        if tuple(gv) != self._gating and gn:
            self._gating = tuple(gv)
            self.pub_gating.publish(JointState(name=gn, position=[float(x) for x in gv]))
        if self.core.ekf_reset_requested:
            self.core.ekf_reset_requested = False
            if self.reset_client.service_is_ready():
                self.reset_client.call_async(Trigger.Request())
                self.get_logger().info("sensor gated out of the EKF: EKF restart requested")
            else:
                self.get_logger().warning("sensor gated, but the EKF reset service is not available")
        model = self.core.parity_model(self.core.t)
        if model is not None:
            self.pub_model.publish(JointState(name=model[0], position=[float(x) for x in model[1]]))

    def _periodic(self) -> None:
        self._publish_decisions()
        stale = self.stale()
        n = len(self.core.decisions)
        if stale:
            level, message = DiagnosticStatus.STALE, f"inputs stale: {', '.join(stale)}"
        elif n:
            level, message = DiagnosticStatus.ERROR, f"{n} fault decision(s): " + ", ".join(
                f"{c} {d.fault_class}" for c, d in sorted(self.core.decisions.items()))
        else:
            level, message = DiagnosticStatus.OK, "no fault"
        ros_main.publish_diagnostics(self, self.pub_diag, [ros_main.diagnostic_status(
            f"{NODE_NAME}: decisions", "fdi_fusion", level, message, self._health(stale))])

    def _health(self, stale: list[str]) -> dict:
        values = {"decisions": len(self.core.decisions), "scheme": self.core.options.scheme,
                  "stale": ", ".join(stale), "residual_frames": self.frames, "bad_frames": self.bad_frames}
        lat = self.latency()
        if lat is not None:
            values.update({"parity_latency_ms_median": f"{lat[0]:.3f}", "parity_latency_ms_p99": f"{lat[1]:.3f}",
                           "latency_frames": lat[2]})
        return values

    def destroy_node(self) -> None:
        self.intake.destroy_node()
        super().destroy_node()

    def _on_reset(self, _request, response):
        self.core.reset()
        self._published = ()
        self._publish_decisions()
        response.success = True
        response.message = "decisions cleared"
        return response


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, FusionNode, argv=argv,
                        on_stop=lambda n: n.get_logger().info(
                            f"stopped after {n.frames} residual frames, {len(n.core.decisions)} decision(s)"
                            + (f"; parity-path latency median {lat[0]:.2f} ms, p99 {lat[1]:.2f} ms over {lat[2]} "
                               f"frames" if (lat := n.latency()) else "")))


if __name__ == "__main__":
    sys.exit(main())
