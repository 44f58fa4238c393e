#!/usr/bin/env python3
"""Wait for a /diagnostics status: ``diag_wait.py NAME REGEX [TIMEOUT]`` exits 0 once a status
named NAME has a message matching REGEX; else 1, printing the last message seen."""

from __future__ import annotations

import re
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray

from actuator_sim.channels import TOPIC_DIAGNOSTICS
from actuator_sim.ros import qos as ros_qos


def main() -> int:
    name, pattern = sys.argv[1], re.compile(sys.argv[2])
    timeout = float(sys.argv[3]) if len(sys.argv) > 3 else 20.0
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


if __name__ == "__main__":
    sys.exit(main())
