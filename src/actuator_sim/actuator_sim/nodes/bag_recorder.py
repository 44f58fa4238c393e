"""bag_recorder: record topics to a rosbag2 bag from raw CDR subscriptions.

    ros2 run actuator_sim bag_recorder --ros-args -p output:=bags/run1 \
        -p topics:="['/actuator/measurements', '/actuator/ground_truth']" [-p storage:=sqlite3]

Subscribes reliable with a deep history (and transient-local where the publisher offers it) and
writes the CDR bytes as received, stamped with the receive time. Topics of the project's contract
are subscribed at once (their types are known); others when they appear in the graph. On
SIGINT/SIGTERM it closes the bag and prints how many messages it wrote per topic.

``output`` set at run time (``sim_param set /bag_recorder output bags/run2``) closes the bag so
far, with what its subscriptions still hold, and records on into the new one: a test bench
records run after run without a recorder start (some 1 s of imports) between them.
"""

from __future__ import annotations

import importlib
import sys
import time

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy

from ..bag_io import BagError, BagWriter, qos
from ..channels import TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS, TOPIC_TYPES, TRANSIENT_LOCAL_TOPICS
from ..ros import main as ros_main
from ..ros import qos as ros_qos
from ..ros.params import Param, config_defaults, declare

NODE_NAME = "bag_recorder"
PARAMS = [
    Param("topics", [TOPIC_MEASUREMENTS, TOPIC_GROUND_TRUTH], "Topics to record", read_only=True),
    Param("output", "", "Bag directory to create (must not exist); empty = bags/recording_<time>; set at run "
          "time: the bag so far is closed and the recording goes on in the new one"),
    Param("storage", "mcap", "Storage plugin", read_only=True, choices=("mcap", "sqlite3")),
    Param("depth", 10000, "Subscription history depth (messages buffered before writing)", 1, 10**7,
          read_only=True),
]


def message_class(msgtype: str):
    """'pkg/msg/Name' -> the rclpy message class."""
    pkg, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class BagRecorder(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        v = declare(self, PARAMS, config_defaults("actuator_sim", "bag_recorder.yaml", NODE_NAME))
        if v["storage"] not in ("mcap", "sqlite3"):
            raise ValueError(f"storage: must be mcap or sqlite3, got {v['storage']!r}")
        self.output = v["output"] or time.strftime("bags/recording_%Y%m%d_%H%M%S")
        self.depth = v["depth"]
        self.storage = v["storage"]
        self.wanted = [t for t in v["topics"] if t]
        if not self.wanted:
            raise ValueError("topics: give at least one topic")
        self.bag = BagWriter(self.output, self.storage)
        self.subs = {}
        self.topic_types: dict[str, tuple[str, bool]] = {}  # topic -> (type, transient local) of each subscribed
        self.writers = {}  # topic -> its write(data) into the current bag
        for topic in self.wanted:
            if topic in TOPIC_TYPES:
                self._subscribe(topic, TOPIC_TYPES[topic], topic in TRANSIENT_LOCAL_TOPICS)
        if len(self.subs) < len(self.wanted):
            self.create_timer(0.1, self._discover)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(f"recording to {self.output} ({v['storage']})")

    def _on_set_parameters(self, params) -> SetParametersResult:
        """A new ``output``: the next bag opened first (a bad path is refused, the recording goes
        on in the bag it is in), then the subscriptions' queues written to the old one, which is
        closed with its counts logged."""
        for p in params:
            if p.name != "output":
                continue
            output = p.value or time.strftime("bags/recording_%Y%m%d_%H%M%S")
            try:
                bag = BagWriter(output, self.storage)
                for topic, (msgtype, transient_local) in self.topic_types.items():
                    bag.add_topic(topic, msgtype, qos(transient_local=transient_local, depth=min(self.depth, 1000)))
            except BagError as e:
                return SetParametersResult(successful=False, reason=f"output: {e}")
            for topic, sub in self.subs.items():  # what came before the switch belongs to the old bag
                ros_main.drain(sub, self.writers[topic], limit=self.depth)
            old, counts = self.output, self.close()
            self.bag, self.output = bag, output
            self.get_logger().info(f"wrote {old}: {sum(counts.values())} messages; recording to {output}")
        return SetParametersResult(successful=True)

    def _subscribe(self, topic: str, msgtype: str, transient_local: bool) -> None:
        q = ros_qos.reliable(self.depth, transient_local)
        self.bag.add_topic(topic, msgtype, qos(transient_local=transient_local, depth=min(self.depth, 1000)))
        self.topic_types[topic] = (msgtype, transient_local)
        clock = self.get_clock()

        def write(data: bytes, topic: str = topic) -> None:
            self.bag.write(topic, clock.now().nanoseconds, data)

        self.writers[topic] = write

        def on_message(data: bytes, topic: str = topic) -> None:
            write(data)
            ros_main.drain(self.subs[topic], write)  # the rest of the queue, in this wake-up

        self.subs[topic] = self.create_subscription(message_class(msgtype), topic, on_message, q, raw=True)
        self.get_logger().info(f"subscribed {topic} [{msgtype}]")

    def _discover(self) -> None:
        types = dict(self.get_topic_names_and_types())
        for topic in self.wanted:
            if topic in self.subs or topic not in types:
                continue
            msgtype = types[topic][0]
            infos = self.get_publishers_info_by_topic(topic)
            latched = bool(infos) and all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                          for i in infos)
            try:
                self._subscribe(topic, msgtype, latched)
            except (BagError, ImportError, AttributeError) as e:
                self.get_logger().error(f"cannot record {topic}: {e}")
                self.wanted.remove(topic)

    def close(self) -> dict[str, int]:
        self.bag.close()
        return dict(self.bag.counts)


def _report(node: BagRecorder) -> None:
    counts = node.close()
    total = sum(counts.values())
    print(f"bag_recorder: wrote {node.output}: {total} messages"
          + "".join(f"\n  {t}: {n}" for t, n in counts.items()), flush=True)


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, BagRecorder, config_errors=(BagError, ValueError), on_stop=_report,
                        activity=lambda n: sum(n.bag.counts.values()), argv=argv)


if __name__ == "__main__":
    sys.exit(main())
