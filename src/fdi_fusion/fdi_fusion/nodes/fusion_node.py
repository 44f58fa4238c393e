"""fusion_node: the paper's EKF-to-parity coupling (section 5) and the fault decisions.

Subscribes ``/ekf/{ddv,cyl1,cyl2}/estimates`` and ``/parity/residuals``; publishes
``/fdi/decisions`` (``diagnostic_msgs/DiagnosticArray``, one status per monitored component:
level, class, magnitude, confidence, times, methods and evidence as key/values; reliable,
transient local) whenever a decision changes and once a second, a summary on ``/diagnostics``,
and for the adaptive scheme the coupling topics ``/fdi/parity_model`` and ``/fdi/ekf_gating``
(reliable, transient local), each frame stamped with the sample time it takes effect at (the
sample it was computed at plus ``coupling_delay``; a gating change that takes a sensor out
carries ``restart.ddv``: the EKF restarts on the valid sensors) and ``/fdi/coupling_horizon``
(how far the fusion has got: ekf_node and parity_node hold their samples past it,
``actuator_sim.coupling_horizon``; when it moved 10 ms or more and once a second). The frames of both methods go
through :class:`fdi_fusion.coupling.Coupling`, as offline. ``~/reset`` clears the latched
decisions. ``/fdi/decisions`` is created once the coupling loop is wired (every input with a
publisher, every output with a subscriber; at the latest ``wired_timeout`` s after start): a
simulator waiting for it starts on a loop whose first frames arrive in time. Inputs that stop
are reported as stale (level STALE), not as healthy. It never
subscribes to ``/actuator/ground_truth``. Parameters: ``fdi_fusion.settings``.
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

from actuator_sim.channels import (
    EKF_FILTERS,
    RESTART_DDV_CHANNEL,
    TOPIC_COUPLING_HORIZON,
    TOPIC_DECISIONS,
    TOPIC_DIAGNOSTICS,
    TOPIC_EKF_GATING,
    TOPIC_PARITY_MODEL,
    TOPIC_RESIDUALS,
    ekf_topic,
)
from actuator_sim.coupling_horizon import HorizonFrame, horizon_due
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.ros.intake_thread import IntakeThread
from actuator_sim.ros.params import config_defaults, declare

from .. import decision_codec, settings
from ..catalog import COMPONENTS
from ..coupling import HORIZON_MARGIN, DecisionChanges, Outputs
from ..fusion import FusionCore
from ..input_check import InputCheck
from ..settings import CONFIG, NODE_NAME, PARAMS
from ..source_restart import SourceRestarts

FILTERS = EKF_FILTERS

class FusionNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self.values = v = declare(self, PARAMS, config_defaults(*CONFIG, NODE_NAME))
        self.input_check = InputCheck()  # residual and estimate frames checked before anything else
        self._new_core()
        self.changes = DecisionChanges()
        # a new run of the source starts a new core (fdi_fusion.source_restart)
        self.sources = SourceRestarts()
        # the data flow (estimates and residual frames in, coupling frames and decisions out) on
        # its own thread, in batches at most every batch_period (actuator_sim.ros.intake_thread: why
        # not the executor); frames as CDR bytes (a message object of 55 channels costs tens of
        # us to build). The EKF topics are taken first in each batch: a residual frame then
        # finds the estimate frame it may wait for already fed.
        self.flow = IntakeThread(self, v["batch_period"], on_batch=self._after_batch)
        self.ekf_decoders = {f: FrameDecoder() for f in FILTERS}
        # One frame of each per round: a burst of stamps (ekf_node let through by the coupling
        # horizon) then reaches the coupling stamp by stamp across the three topics, not all DDV
        # frames before the cylinders' (coupling.ACTIVE_PERIODS)
        self.inputs = {ekf_topic(f): self.flow.subscribe(
            JointState, ekf_topic(f), ros_qos.latched(ros_qos.ESTIMATE_HISTORY),  # ekf_node's 5 s of history
            lambda cdr, f=f: self._on_ekf(f, cdr), raw=True, per_round=1) for f in FILTERS}
        self.inputs[TOPIC_RESIDUALS] = self.flow.subscribe(JointState, TOPIC_RESIDUALS, ros_qos.stream(),
                                                           self._on_parity, raw=True)
        self.decoder = FrameDecoder()
        self.bad_frames = 0
        self.log_symptoms = bool(v["log_symptoms"])  # read per frame: kept here, updated on set
        self.add_on_set_parameters_callback(self._on_set)
        commands = ros_qos.commands()  # every command reaches a lagging node (ros_qos.COMMAND_HISTORY)
        self.pub_model = self.create_publisher(JointState, TOPIC_PARITY_MODEL, commands)
        self.pub_gating = self.create_publisher(JointState, TOPIC_EKF_GATING, commands)
        self.pub_horizon = self.create_publisher(JointState, TOPIC_COUPLING_HORIZON, ros_qos.latched())
        # adaptive scheme only (the others send no command worth waiting for), and a delay that
        # leaves the nodes room ahead of the fusion (coupling.HORIZON_MARGIN)
        self.horizon_on = v["scheme"] == "adaptive" and self.coupling.horizon_works
        if v["scheme"] == "adaptive" and not self.horizon_on:
            self.get_logger().warning(
                f"coupling_delay {v['coupling_delay']} s is not more than ekf_join + {HORIZON_MARGIN} s: no coupling "
                "horizon is sent, and a fusion_node that falls behind by more than the delay gets its commands "
                "to ekf_node and parity_node late")
        self._send_horizon(0)  # the delay, before any sample: the nodes hold past their first sample + it
        # /fdi/decisions appears once the coupling loop is wired (_announce): fusion.yaml, wired_timeout
        self.pub_decisions = None
        self.wired_by = time.monotonic() + v["wired_timeout"]
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_timer(1.0, lambda: self.flow.post(self._periodic))  # the decisions as of a batch
        self._latency_ms: deque[float] = deque(maxlen=20000)  # parity path, last 20 s at 1 kHz
        self._symptoms: tuple = ()
        self.frames = 0
        self.restarts = 0
        self._stale_logged: list[str] = []
        self.last_rx: dict[str, float] = {}
        self.get_logger().info(f"coupling scheme {v['scheme']}; monitoring {len(COMPONENTS)} components; "
                               f"coupling outputs take effect {v['coupling_delay']} s after their sample")
        self.flow.start()

    # -- inputs ----------------------------------------------------------------------------
    def _on_ekf(self, name: str, cdr: bytes) -> None:
        try:
            stamp_ns, names, values = self.ekf_decoders[name].decode(cdr)
        except ValueError as e:
            self.bad_frames += 1
            self.get_logger().warning(f"ignoring {name} estimate frame ({self.bad_frames} bad frames so far): {e}")
            return
        self.last_rx[f"ekf.{name}"] = time.monotonic()
        if not self.input_check.estimate(name, names, values):  # before its stamp is looked at
            self._log_refusal()
            return
        frame = (name, stamp_ns, list(names), values.tolist())
        outputs = self.coupling.ekf_frame(*frame)
        # the outputs of a frame far behind the residuals and fed out of the stamp order are not
        # sent (fdi_fusion.source_restart). Far behind alone is no reason: with parity_node at the
        # coupling horizon, a busy fresh-clone run's replay_test had the EKF's frames, in order,
        # 0.1-0.2 s behind the residual stream; their gating frames went unsent, the cylinder
        # filters' parameters never updated, and the replayed leak went undecided (2026-12-25)
        if not self.sources.ekf(frame, late=self.coupling.last_frame_late):
            self._send(outputs)

    def _new_core(self) -> None:
        """The decision core and the coupling as the node starts them (also after a source restart)."""
        self.core = FusionCore(settings.fusion_options(self.values))
        self.coupling = settings.coupling(self.core, self.values)  # wall clock for reorder_wait
        self._horizon_sent: int | None = None

    def _new_run(self, newest_ns: int | None, first_ns: int) -> None:
        """A source restart: a new core, fed first the estimate frames of the new run that came
        before its residual frames; the cleared decisions go out."""
        self._new_core()
        self._send_horizon(0)  # the delay for the new run (the nodes forget it at their restart)
        early = self.sources.early_ekf()
        for frame in early:
            self._send(self.coupling.ekf_frame(*frame))
        old = "" if newest_ns is None else f" from {newest_ns * 1e-9:.3f} s"
        self.get_logger().info(f"source restart: residual stamps jumped back{old} to {first_ns * 1e-9:.3f} s: "
                               f"decisions cleared, coupling re-initialised as a new node ({len(early)} estimate "
                               "frame(s) of the new run came first)")
        self._maybe_publish()

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult
        for p in params:
            if p.name == "log_symptoms":
                self.log_symptoms = bool(p.value)
        return SetParametersResult(successful=True)

    def _after_batch(self) -> None:
        if self.pub_decisions is None:
            self._announce()
        self._reorder_timeout()
        if horizon_due(self.coupling.horizon_ns, self._horizon_sent):
            self._send_horizon(self.coupling.horizon_ns)

    def _send_horizon(self, horizon_ns: int) -> None:
        """The coupling horizon, after the commands it covers: ekf_node and parity_node hold their
        samples past it (actuator_sim.coupling_horizon)."""
        if not self.horizon_on:
            return
        self._horizon_sent = horizon_ns
        c = self.coupling
        frame = HorizonFrame(horizon_ns, c.delay_ns * 1e-9,
                             dict(c.newest_sent) if horizon_ns else {"gating": None, "model": None})
        self.pub_horizon.publish(ros_main.frame_message(horizon_ns, *frame.encode()))

    def unmatched(self) -> list[str]:
        """The coupling loop's topics whose other end has not matched yet (estimates and residuals
        without a publisher, gating and parity model without a subscriber)."""
        missing = [t for t, sub in self.inputs.items() if sub.get_publisher_count() == 0]
        return missing + [t for t, pub in ((TOPIC_EKF_GATING, self.pub_gating), (TOPIC_PARITY_MODEL, self.pub_model))
                          if pub.get_subscription_count() == 0]

    def _announce(self) -> None:
        """Create /fdi/decisions once the coupling loop is wired, or at ``wired_timeout``."""
        missing = self.unmatched()
        if missing and time.monotonic() < self.wired_by:
            return
        if missing:
            self.get_logger().warning(f"publishing decisions although not matched yet: {', '.join(missing)}")
        else:
            self.get_logger().info("coupling loop wired (estimates, residuals, gating, parity model): "
                                   f"publishing {TOPIC_DECISIONS}")
        self.pub_decisions = self.create_publisher(DiagnosticArray, TOPIC_DECISIONS, ros_qos.latched())
        self._publish_decisions()

    def _on_parity(self, cdr: bytes) -> None:
        self.last_rx["parity"] = time.monotonic()
        try:
            stamp_ns, names, values = self.decoder.decode(cdr)
        except ValueError as e:
            self.bad_frames += 1
            if self.bad_frames == 1 or self.bad_frames % 1000 == 0:
                self.get_logger().warning(f"ignoring residual frame ({self.bad_frames} so far): {e}")
            return
        if not self.input_check.residual(names, values):  # before its stamp is looked at
            self._log_refusal()
            return
        newest = self.sources.newest_ns
        restart, frames = self.sources.residual(stamp_ns, names, values)
        if restart:
            self._new_run(newest, frames[0][0])
        for frame in frames:
            self.frames += 1
            self._send(self.coupling.residual_frame(*frame))
        fed = self.coupling.fed_ns  # the newest frame the core has (a frame may wait for the EKF)
        if fed is not None:
            self._latency_ms.append((time.time_ns() - fed) * 1e-6)
        if self.log_symptoms:
            self._log_symptoms()

    def _log_refusal(self) -> None:
        """A frame the input contract refused: logged at the first of its kind and every 1000th."""
        c = self.input_check
        n = sum(kinds[c.last_kind] for kinds in c.rejected.values())
        if n == 1 or n % 1000 == 0:
            self.get_logger().warning(f"input frame refused ({c.last_kind}, {n} so far): {c.last_reason}; "
                                      f"{c.refused} refused in all (fdi_fusion.input_check)")

    def _reorder_timeout(self) -> None:
        """After each batch (at least every 0.1 s): residual frames that waited ``reorder_wait`` s
        for an EKF frame go on without it; new decisions go out."""
        timeouts, parity_timeouts = self.coupling.timeouts, self.coupling.parity_timeouts
        self._send(self.coupling.waiting())
        if self.coupling.timeouts != timeouts:
            self.get_logger().warning(f"no EKF frame for {self.coupling.reorder_wait} s: residual frames go on "
                                      "without waiting for it (until the EKF is back)")
        if self.coupling.parity_timeouts != parity_timeouts:
            self.get_logger().warning(f"no residual frame for {self.coupling.parity_wait} s: EKF frames go on "
                                      "without the parity space, which is out once stale (the EKF alone decides, "
                                      "until a residual frame comes again)")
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
    def _log_symptoms(self) -> None:
        active = tuple(sorted(map(str, self.core.evidence.active())))
        if active != self._symptoms:
            self._symptoms = active
            self.get_logger().info(f"symptoms at {self.core.t:.3f} s: {' '.join(active) or 'none'}")

    def _maybe_publish(self) -> None:
        """A new or re-classified decision goes out at once; magnitudes that follow the
        estimates go out with the periodic (1 Hz) array."""
        changed = self.changes.poll(self.core.decisions)
        for c, d in changed:
            self.get_logger().info(
                f"decision: {c} {d.fault_class} {d.magnitude:.4g} {d.unit} (conf {d.confidence:.2f}, "
                f"detected {d.detected_at:.3f} s, isolated {d.isolated_at:.3f} s, {d.methods}; "
                f"evidence {' '.join(d.evidence)})")
        if changed or self.changes.cleared(self.core.decisions):
            self._publish_decisions()

    def _publish_decisions(self) -> None:
        if self.pub_decisions is None:
            return
        stale = self.stale() if self.last_rx else []
        ros_main.publish_diagnostics(self, self.pub_decisions,
                                     [decision_codec.encode(c, d, stale) for c, d in self.core.status().items()])

    def _send(self, outputs: list[Outputs]) -> None:
        """Publish the coupling outputs, each stamped with the sample time it takes effect at."""
        for o in outputs:
            for command, pub in ((o.gating, self.pub_gating), (o.model, self.pub_model)):
                if command is None:
                    continue
                pub.publish(ros_main.frame_message(command.apply_ns, command.names, command.values))
            if o.gating is not None and RESTART_DDV_CHANNEL in o.gating.names:
                self.restarts += 1
                self.get_logger().info(f"sensor gated out of the EKF: the DDV filter restarts at "
                                       f"{o.gating.apply_ns * 1e-9:.3f} s")

    def _periodic(self) -> None:
        self._publish_decisions()
        if self.coupling.horizon_ns is not None:  # the nodes keep the delay across a restart while this comes
            self._send_horizon(self.coupling.horizon_ns)
        decisions = self.core.decisions
        stale = self.stale()
        if self.last_rx and stale != self._stale_logged:  # a source that stops (or comes back), once
            self._stale_logged = stale
            ages = ", ".join(f"{s} {time.monotonic() - self.last_rx[s]:.1f} s ago" for s in stale if s in self.last_rx)
            self.get_logger().warning(f"inputs stale: {', '.join(stale)} (last frames: {ages or 'none yet'}; "
                                      f"{self.flow.batches} batches)" if stale else "inputs fresh again")
        values = self._health(stale)
        n = len(decisions)
        if stale:
            level, message = DiagnosticStatus.STALE, f"inputs stale: {', '.join(stale)}"
        elif n:
            level, message = DiagnosticStatus.ERROR, f"{n} fault decision(s): " + ", ".join(
                f"{c} {d.fault_class}" for c, d in sorted(decisions.items()))
        elif self.input_check.refused:
            level, message = DiagnosticStatus.WARN, f"no fault; input frames refused: {self.input_check.summary()}"
        else:
            level, message = DiagnosticStatus.OK, "no fault"
        ros_main.publish_diagnostics(self, self.pub_diag, [ros_main.diagnostic_status(
            f"{NODE_NAME}: decisions", "fdi_fusion", level, message, values)])

    def _health(self, stale: list[str]) -> dict:
        c = self.coupling
        values = {"decisions": len(self.core.decisions), "scheme": self.core.options.scheme,
                  "stale": ", ".join(stale), "residual_frames": self.frames, "bad_frames": self.bad_frames,
                  "refused_residual_frames": self.sources.refused, **self.input_check.as_dict(),
                  "last_refusal": self.input_check.last_reason, "source_restarts": self.sources.restarts,
                  "late_ekf_frames": c.late_ekf_frames, "reorder_timeouts": c.timeouts,
                  "parity_timeouts": c.parity_timeouts, "waiting_frames": c.waiting_frames,
                  "ekf_restarts": self.restarts,
                  "flow_batches": self.flow.batches, "decisions_published": self.pub_decisions is not None}
        lat = self.latency()
        if lat is not None:
            values.update({"parity_latency_ms_median": f"{lat[0]:.3f}", "parity_latency_ms_p99": f"{lat[1]:.3f}",
                           "latency_frames": lat[2]})
        return values

    def destroy_node(self) -> None:
        self.flow.stop()
        super().destroy_node()

    def _on_reset(self, _request, response):
        def reset() -> None:
            self.core.reset()
            self._maybe_publish()

        try:
            self.flow.call(reset)
        except TimeoutError as e:
            response.success, response.message = False, str(e)
            return response
        response.success = True
        response.message = "decisions cleared"
        return response


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, FusionNode, argv=argv, done=lambda n: n.flow.error is not None,
                        failed=lambda n: n.flow.error is not None,
                        on_stop=lambda n: n.get_logger().info(
                            f"stopped after {n.frames} residual frames, {len(n.core.decisions)} decision(s); "
                            f"{n.coupling.late_ekf_frames} EKF frame(s) late, "
                            f"{n.coupling.timeouts} reorder timeout(s); "
                            f"{n.input_check.refused} input frames refused"
                            + (f" ({summary})" if (summary := n.input_check.summary()) else "")
                            + (f"; parity-path latency median {lat[0]:.2f} ms, p99 {lat[1]:.2f} ms over {lat[2]} "
                               f"frames" if (lat := n.latency()) else "")))


if __name__ == "__main__":
    sys.exit(main())
