"""replay_node: publish the measurement topics of a recorded bag, the other source of measurements.

    ros2 run actuator_sim replay_node --ros-args -p bag:=bags/run1 [-p rate:=1.0] \\
        [-p start:=0.0] [-p end:=0.0] [-p wait_for_subscribers:=3]

Publishes ``/actuator/measurements`` (and ``/actuator/ground_truth`` when recorded, for the
evaluation tools) with the bag's original timing (``rate`` 1), N times faster (``rate`` N) or
as fast as the subscribers take them (``rate`` 0), as the CDR bytes that were recorded; and
``/clock`` from the measurement stamps so that nodes started with ``use_sim_time:=true`` follow
the bag's time. ``start`` / ``end`` select a window (s from the bag's first message; end 0 = to
the end). Exits 0 when the window is published; a bag that cannot be read exits 2 with the
reason. Same QoS as sim_node (reliable, transient local, deep history).
"""

from __future__ import annotations

import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from ..bag_io import JOINT_STATE, BagError, StorageDamaged, header_stamp, open_bag
from ..channels import TOPIC_DIAGNOSTICS, TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS
from ..ros import main as ros_main
from ..ros import qos as ros_qos
from ..ros.params import Param, config_defaults, declare

NODE_NAME = "replay_node"
PARAMS = [
    Param("bag", "", "Bag directory to replay (rosbag2, MCAP or sqlite3)", read_only=True),
    Param("rate", 1.0, "1 = original timing, N = N times faster, 0 = as fast as possible", 0.0, 1000.0,
          read_only=True),
    Param("start", 0.0, "Start of the replayed window (s from the bag's first message)", 0.0, 1e7, read_only=True),
    Param("end", 0.0, "End of the window (s from the bag's first message); 0 = the end of the bag", 0.0, 1e7,
          read_only=True),
    Param("publish_clock", True, "Publish /clock from the measurement stamps", read_only=True),
    Param("ground_truth", True, "Also replay /actuator/ground_truth when the bag has it", read_only=True),
    Param("qos_depth", 5000, "History of the measurement publisher (transient local)", 1, 100000, read_only=True),
    Param("wait_for_subscribers", 0, "Start only when this many subscribers match the measurements",
          0, 1000, read_only=True),
]


class ReplayNode(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        v = declare(self, PARAMS, config_defaults("actuator_sim", "replay.yaml", NODE_NAME))
        if not v["bag"]:
            raise ValueError("parameter bag: the bag directory to replay is required")
        if v["end"] and v["end"] <= v["start"]:
            raise ValueError(f"parameter end: must be 0 (to the end) or after start ({v['start']} s), got {v['end']}")
        # BagError: missing, not a bag, unreadable; a damaged recording (a recorder killed, a cut
        # file) is replayed up to the damage (actuator_sim.bag_io.open_bag)
        self.source = open_bag(v["bag"])
        self.total = self.source.require(TOPIC_MEASUREMENTS)
        if self.source.damage:
            self.get_logger().warning(f"{v['bag']}: {self.source.damage}")
        self.topics = [TOPIC_MEASUREMENTS] + ([TOPIC_GROUND_TRUTH] if v["ground_truth"]
                                              and self.source.topics.get(TOPIC_GROUND_TRUTH, ("",))[0] == JOINT_STATE
                                              else [])
        self.rate, self.start, self.end = v["rate"], v["start"], v["end"]
        self.wait_for = v["wait_for_subscribers"]
        self.pubs = {TOPIC_MEASUREMENTS: self.create_publisher(JointState, TOPIC_MEASUREMENTS,
                                                               ros_qos.stream(v["qos_depth"]))}
        if len(self.topics) > 1:
            self.pubs[TOPIC_GROUND_TRUTH] = self.create_publisher(JointState, TOPIC_GROUND_TRUTH,
                                                                  ros_qos.latched(ros_qos.GROUND_TRUTH_HISTORY))
        self.pub_clock = self.create_publisher(Clock, "/clock", 10) if v["publish_clock"] else None
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPIC_DIAGNOSTICS, 10)
        self.published = 0
        self.done = False
        self.error: str | None = None
        self.bag_time = 0.0
        self.stop_event = threading.Event()
        self.create_timer(1.0, self._publish_diagnostics)
        self.thread = threading.Thread(target=self._run, name="replay", daemon=True)
        self.thread.start()
        window = f"{self.start:g} s to {self.end:g} s" if self.end else f"{self.start:g} s to the end"
        self.get_logger().info(f"replaying {v['bag']} ({self.total} measurement frames), {window}, "
                               + ("as fast as possible" if self.rate == 0 else f"{self.rate:g}x the original timing"))

    def _run(self) -> None:
        try:
            while self.pubs[TOPIC_MEASUREMENTS].get_subscription_count() < self.wait_for:
                if self.stop_event.wait(0.01):
                    return
            self._replay()
        except Exception as e:  # a damaged storage file: report what was replayed
            self.error = f"replay stopped after {self.published} measurement frames: {type(e).__name__}: {e}"
            self.get_logger().error(self.error)
        finally:
            self.done = True

    def _replay(self) -> None:
        try:
            self._publish_all()
        except StorageDamaged:  # the readable part is replayed: said at start, said again here
            self.get_logger().warning(f"the recording breaks off after {self.published} measurement frames "
                                      f"({self.source.damage})")

    def _publish_all(self) -> None:
        first = None
        t0_wall = None
        clock = Clock()
        for topic, t_ns, raw in self.source.messages(self.topics):
            if self.stop_event.is_set():
                return
            first = t_ns if first is None else first
            rel = (t_ns - first) * 1e-9
            if rel < self.start:
                continue
            if self.end and rel > self.end:
                return
            if t0_wall is None:
                t0_wall = time.monotonic() - (rel - self.start) / self.rate if self.rate else 0.0
            if self.rate > 0:
                wait = t0_wall + (rel - self.start) / self.rate - time.monotonic()
                if wait > 0 and self.stop_event.wait(wait):
                    return
            data = bytes(raw)
            self.pubs[topic].publish(data)
            self.bag_time = rel
            if topic == TOPIC_MEASUREMENTS:
                self.published += 1
                if self.pub_clock is not None:
                    clock.clock.sec, clock.clock.nanosec = header_stamp(data)
                    self.pub_clock.publish(clock)

    def shutdown(self) -> None:
        self.stop_event.set()
        self.thread.join(timeout=5.0)

    def _publish_diagnostics(self) -> None:
        level, message = ((DiagnosticStatus.ERROR, self.error) if self.error
                          else (DiagnosticStatus.OK, "finished" if self.done else "replaying"))
        st = ros_main.diagnostic_status(f"{NODE_NAME}: replay", "actuator_sim", level, message, {
            "bag_time_s": f"{self.bag_time:.3f}", "published": self.published, "total": self.total})
        ros_main.publish_diagnostics(self, self.pub_diag, [st])


def _stop(node: ReplayNode) -> None:
    node.shutdown()
    node._publish_diagnostics()
    node.get_logger().info(f"stopped after {node.published} of {node.total} measurement frames")


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, ReplayNode, config_errors=(BagError, ValueError),
                        done=lambda n: n.done, failed=lambda n: n.error is not None, on_stop=_stop, argv=argv)


if __name__ == "__main__":
    sys.exit(main())
