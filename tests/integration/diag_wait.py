#!/usr/bin/env python3
"""Wait for, or follow, a /diagnostics status.

    diag_wait.py NAME REGEX [TIMEOUT]   exit 0 once a status named NAME has a message matching
                                        REGEX; else 1, printing the last message seen
    diag_wait.py --follow NAME          print ``first message: ...`` at the first status named
                                        NAME, then ``message: ...`` each time its message
                                        changes, until SIGINT (exit 0)

``--follow`` is for checks after a node is SIGKILLed: a DDS participant that starts after a
SIGKILL sometimes never matches the running graph (Fast DDS shared memory; fusion_graph_test.sh
says when it was seen), so the follower is started, and matched, while the graph is whole.
"""

from __future__ import annotations

import re
import signal
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.signals import SignalHandlerOptions

from actuator_sim.channels import TOPIC_DIAGNOSTICS
from actuator_sim.ros import qos as ros_qos


def follow(name: str) -> int:
    stop: list[int] = []  # our SIGINT handler: rclpy's would shut the context down under spin_once
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda signum, _frame: stop.append(signum))
    node = rclpy.create_node("diag_follow")
    last: list[str | None] = [None]

    def on_msg(msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name == name and st.message != last[0]:
                print(f"{'first message' if last[0] is None else 'message'}: {st.message}", flush=True)
                last[0] = st.message

    node.create_subscription(DiagnosticArray, TOPIC_DIAGNOSTICS, on_msg, ros_qos.reliable(50))
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def wait(name: str, pattern: re.Pattern, timeout: float) -> int:
    rclpy.init()
    node = rclpy.create_node("diag_wait")
    last = {"message": None}
    done = [False]

    def on_msg(msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name == name:
                last["message"] = st.message
                if pattern.search(st.message):
                    done[0] = True

    node.create_subscription(DiagnosticArray, TOPIC_DIAGNOSTICS, on_msg, ros_qos.reliable(50))
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end and not done[0]:
        rclpy.spin_once(node, timeout_sec=0.05)
    if not done[0]:
        print(f"diag_wait: {name!r} never matched {pattern.pattern!r}; last message: {last['message']!r}")
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if done[0] else 1


def main() -> int:
    if sys.argv[1:2] == ["--follow"] and len(sys.argv) == 3:
        return follow(sys.argv[2])
    if len(sys.argv) not in (3, 4) or sys.argv[1].startswith("--"):
        print(__doc__, file=sys.stderr)
        return 2
    return wait(sys.argv[1], re.compile(sys.argv[2]), float(sys.argv[3]) if len(sys.argv) > 3 else 20.0)


if __name__ == "__main__":
    sys.exit(main())
