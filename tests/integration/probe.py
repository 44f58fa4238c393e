#!/usr/bin/env python3
"""Topic probe for the shell integration tests: waits on topics instead of sleeping.

    probe.py wait <topic> [--timeout S]                      first message arrives -> exit 0
    probe.py rate <topic> [--seconds S]                      JSON: count, rate_hz, names, stamp stats
    probe.py publish <topic> --value V [--seconds S]         std_msgs/Float64 at 50 Hz for S seconds
    probe.py until <topic> --expr EXPR [--window N] [--timeout S]
        exit 0 once EXPR (Python, channel names as variables, each the mean over the last N
        frames) is true; prints the channel means as JSON

Frames are named-channel sensor_msgs/JointState. Exit 1 on timeout, with what was seen.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import deque

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from actuator_sim.ros.main import drain


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("cmd", choices=["wait", "rate", "until", "publish"])
    ap.add_argument("--value", type=float, default=0.0)
    ap.add_argument("topic")
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--expr", default="True")
    ap.add_argument("--window", type=int, default=100)
    a = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node("probe")
    if a.cmd == "publish":
        from std_msgs.msg import Float64
        pub = node.create_publisher(Float64, a.topic, 10)
        t_end = time.monotonic() + a.seconds
        # SIGINT (how the tests stop it) shuts the context down; a publish racing with that
        # raised "publisher's context is invalid" and the probe exited 1 with a traceback
        while time.monotonic() < t_end and rclpy.ok():
            try:
                pub.publish(Float64(data=a.value))
            except Exception:
                if rclpy.ok():
                    raise
                break
            time.sleep(0.02)
        node.destroy_node()
        rclpy.try_shutdown()
        return 0
    frames: deque = deque(maxlen=max(a.window, 1))
    stamps: list[int] = []
    state = {"count": 0, "names": None}

    arrivals: list[float] = []

    def on_msg(msg: JointState) -> None:
        state["count"] += 1
        arrivals.append(time.monotonic())
        state["names"] = list(msg.name)
        frames.append(list(msg.position))
        stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)

    qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

    def on_batch(msg: JointState) -> None:  # one wake-up per batch: the probe must keep up with 1 kHz
        on_msg(msg)
        drain(sub, on_msg)

    sub = node.create_subscription(JointState, a.topic, on_batch, qos)
    deadline = time.monotonic() + a.timeout
    try:
        while time.monotonic() < deadline and state["count"] == 0:
            rclpy.spin_once(node, timeout_sec=0.05)
        if state["count"] == 0:
            print(f"probe: no message on {a.topic} within {a.timeout:g} s", file=sys.stderr)
            return 1
        if a.cmd == "wait":
            return 0
        if a.cmd == "rate":
            state["count"] = 0
            stamps.clear()
            arrivals.clear()
            t0 = time.monotonic()
            while time.monotonic() - t0 < a.seconds:
                rclpy.spin_once(node, timeout_sec=0.05)
            el = time.monotonic() - t0
            d = [b - c for c, b in zip(stamps, stamps[1:])]
            span = (stamps[-1] - stamps[0]) / 1e9 if len(stamps) > 1 else 0.0
            # arrival rate over the last two thirds of the window: the first third may still
            # hold a backlog queued while the probe started
            late = [x for x in arrivals if x >= t0 + el / 3]
            print(json.dumps({"count": state["count"], "rate_hz": len(late) / (el * 2 / 3),
                              "stamp_rate_hz": (len(stamps) - 1) / span if span > 0 else 0.0,
                              "names": state["names"],
                              "stamp_steps_ns": sorted(set(d))[:5], "reordered": sum(1 for x in d if x <= 0)}))
            return 0
        while time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
            if len(frames) == frames.maxlen:
                n = len(frames)
                means = {name: sum(f[k] for f in frames) / n for k, name in enumerate(state["names"])}
                if eval(a.expr, {"__builtins__": {"abs": abs, "min": min, "max": max}}, dict(means)):
                    print(json.dumps(means))
                    return 0
        print(f"probe: condition {a.expr!r} not met within {a.timeout:g} s; last means: "
              + json.dumps({k: round(v, 5) for k, v in means.items()} if frames else {}), file=sys.stderr)
        return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
