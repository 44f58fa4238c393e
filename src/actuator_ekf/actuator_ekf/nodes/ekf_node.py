"""ekf_node: the paper's EKF parameter estimation (section 3) as a ROS 2 node.

Subscribes ``/actuator/measurements`` and ``/fdi/ekf_gating`` (sensor validity and parameter-update
enable from the fusion stage; without it all sensors are valid); publishes
``/ekf/{ddv,cyl1,cyl2}/estimates`` at ``publish_rate`` (named-channel frames: estimates, their
standard deviations, parameter support, NIS, excitation, counters) and its health on
``/diagnostics``; ``~/reset`` (std_srvs/Trigger) restarts the filters. It never subscribes to
``/actuator/ground_truth``.
"""

from __future__ import annotations

import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from actuator_sim import ros_main
from actuator_sim.channels import TOPIC_DIAGNOSTICS
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.ros_params import Param, config_defaults, declare

from .. import kernels
from ..estimator import Tuning
from ..filters import FILTERS, FilterBank
from ..tuning import PAPER_UPDATE_EVERY, cylinder_tuning, ddv_tuning

NODE_NAME = "ekf_node"
TOPIC_GATING = "/fdi/ekf_gating"


def _tuning_params(prefix: str, t: Tuning, update_every: int) -> list[Param]:
    return [
        Param(f"{prefix}.process_sd", t.process_sd.tolist(), "Process noise sd per dynamic state (per sqrt(s))",
              read_only=True),
        Param(f"{prefix}.parameter_sd", t.parameter_sd.tolist(), "Random-walk sd per parameter (per sqrt(s)), eq. 7",
              read_only=True),
        Param(f"{prefix}.measurement_sd", t.measurement_sd.tolist(), "Measurement noise sd per output",
              read_only=True),
        Param(f"{prefix}.initial_sd", t.initial_sd.tolist(), "Initial sd per state (P0)", read_only=True),
        Param(f"{prefix}.t_para", t.t_para, "T_para of eq. 8-9 (s): how long missing excitation is tolerated",
              0.01, 1e5, read_only=True),
        Param(f"{prefix}.update_every", update_every, "Covariance step and measurement update every N samples "
              "(state: every sample); the paper's DSP cycle was 5 ms (DDV) and 2 ms (cylinder)", 1, 100,
              read_only=True),
    ]


PARAMS = [
    Param("filters", list(FILTERS), "Filters to run (ddv, cyl1, cyl2)", read_only=True),
    Param("sample_rate", 1000.0, "Nominal measurement rate (Hz)", 10.0, 20000.0, read_only=True),
    Param("publish_rate", 50.0, "Rate of the estimate topics (Hz of sample time)",
          0.1, 1000.0, read_only=True),
    Param("batch_period", 0.01, "Measurements are taken from the queue in batches every this many seconds "
          "(one wake-up per batch instead of per sample)", 0.0005, 1.0, read_only=True),
    *_tuning_params("ddv", ddv_tuning(), PAPER_UPDATE_EVERY["ddv"]),
    *_tuning_params("cylinder", cylinder_tuning(), PAPER_UPDATE_EVERY["cylinder"]),
]


def _tuning(v: dict, prefix: str, base: Tuning) -> Tuning:
    arrays = {}
    for key, ref in (("process_sd", base.process_sd), ("parameter_sd", base.parameter_sd),
                     ("measurement_sd", base.measurement_sd), ("initial_sd", base.initial_sd)):
        a = np.asarray(v[f"{prefix}.{key}"], dtype=float)
        if a.shape != ref.shape:
            raise ValueError(f"parameter {prefix}.{key}: needs {ref.size} values, got {a.size}")
        if not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise ValueError(f"parameter {prefix}.{key}: every value must be finite and > 0, got {a.tolist()}")
        arrays[key] = a
    return Tuning(**arrays, t_para=v[f"{prefix}.t_para"], update_every=v[f"{prefix}.update_every"])


class EkfNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        # numba loads each cached kernel at its first call (some 0.5 s for all): load them now, not
        # at the first sample (measured: the first second of samples was processed 0.5 s late)
        kernels.warm()
        v = declare(self, PARAMS, config_defaults("actuator_ekf", "ekf.yaml", NODE_NAME))
        tunings = {"ddv": _tuning(v, "ddv", ddv_tuning())}
        tunings["cyl1"] = tunings["cyl2"] = _tuning(v, "cylinder", cylinder_tuning())
        self.bank = FilterBank(v["filters"], 1.0 / v["sample_rate"], tunings)
        self.bad_frames = 0
        self.last_bad = ""
        # batches every batch_period: the process wakes 100 times a second, not 1000
        self.intake, self.sub_meas = ros_main.measurement_intake(self)
        self.decoder = FrameDecoder()
        self.create_timer(v["batch_period"], self._take_batch)
        self.create_subscription(JointState, TOPIC_GATING, self._on_gating, ros_main.latched_qos())
        self.pubs = {name: self.create_publisher(JointState, f"/ekf/{name}/estimates", 10)
                     for name in self.bank.filters}
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.create_service(Trigger, "~/reset", self._on_reset)
        for name in self.bank.filters:  # ~/reset_ddv, ~/reset_cyl1, ...: one filter only
            self.create_service(Trigger, f"~/reset_{name}", lambda req, resp, name=name: self._on_reset_one(name, resp))
        self.publish_period_ns = round(1e9 / v["publish_rate"])
        self.sample_period_ns = round(1e9 / v["sample_rate"])
        self.due_ns: int | None = None
        self.create_timer(1.0, self._diagnostics)
        self.processed = 0
        self.get_logger().info(f"running filters {', '.join(self.bank.filters)}")

    def _take_batch(self) -> None:
        ros_main.drain(self.sub_meas, self._on_measurement, limit=5000)

    def _schedule(self) -> None:
        """Publish estimates once per publish period of *sample* time (also right for a replay
        faster than real time, and independent of how the samples were batched)."""
        st = self.bank.stamp_ns
        if st is None:
            return
        if self.due_ns is None or st - self.due_ns > 10 * self.publish_period_ns:
            # start, or after a gap: restart the schedule. The first frame goes out after the last
            # sample of the first period (the 20th at 1 kHz and 50 Hz), as the offline pipeline's
            # do: the same estimates at the same sample instants live and offline
            self.due_ns = st + self.publish_period_ns - self.sample_period_ns
        if st >= self.due_ns:
            self.due_ns += self.publish_period_ns
            self._publish()

    def destroy_node(self) -> None:
        self.intake.destroy_node()
        super().destroy_node()

    def _on_measurement(self, cdr: bytes) -> None:
        try:
            stamp, names, values = self.decoder.decode(cdr)
            if self.bank.process(stamp, names, values):
                self.processed += 1
                self._schedule()
        except ValueError as e:
            self.bad_frames += 1
            if self.bad_frames == 1 or self.bad_frames % 1000 == 0:
                self.get_logger().warning(f"ignoring measurement frame ({self.bad_frames} so far): {e}")
            self.last_bad = str(e)

    def _on_gating(self, msg: JointState) -> None:
        self.bank.set_gating(list(msg.name), list(msg.position))

    def _on_reset_one(self, name: str, response):
        self.bank.filters[name].reset(f"reset requested through ~/reset_{name}")
        response.success = True
        response.message = f"filter {name} restarts at the next sample"
        return response

    def _on_reset(self, _request, response):
        self.bank.reset("reset requested through ~/reset")
        response.success = True
        response.message = f"filters {', '.join(self.bank.filters)} restart at the next sample"
        return response

    def _publish(self) -> None:
        if self.bank.stamp_ns is None:
            return
        sec, nsec = divmod(self.bank.stamp_ns, 1_000_000_000)
        for name, pub in self.pubs.items():
            if not self.bank.filters[name].initialized:
                continue
            names, values = self.bank.estimates(name)
            msg = JointState(name=names, position=values)
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
            pub.publish(msg)

    def _diagnostics(self) -> None:
        statuses = []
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
                "nis_window_mean": f"{h.nis_window_mean:.3f}", "bad_frames": self.bad_frames,
                "parameter_updates": f.parameters_enabled}))
        ros_main.publish_diagnostics(self, self.pub_diag, statuses)


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, EkfNode, argv=argv,
                        on_stop=lambda n: n.get_logger().info(f"stopped after {n.processed} samples"))


if __name__ == "__main__":
    sys.exit(main())
