#!/usr/bin/env python3
"""Watch /parity/residuals for the parity integration test (waits on the topic, never sleeps).

    parity_watch.py --onset T --until T_END [--timeout S]

Stamps are sim time (sim_node publish_clock). Prints JSON: frames seen, false alarms before the
onset (any residual, mean or variance), the delay from the onset to the first alarm of every
residual, and the last frame's names.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
import rclpy
from sensor_msgs.msg import JointState

from actuator_sim.channels import TOPIC_RESIDUALS
from actuator_sim.ros import qos as ros_qos
from actuator_sim.ros.main import drain


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--onset", type=float, required=True)
    ap.add_argument("--until", type=float, required=True)
    ap.add_argument("--timeout", type=float, default=120.0)
    a = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node("parity_watch")
    state = {"frames": 0, "false_alarms": {}, "first_alarm": {}, "last_stamp": 0.0}
    idx: dict[str, list[int]] = {}

    cols: dict[str, np.ndarray] = {}

    def on_msg(msg: JointState) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        state["frames"] += 1
        state["last_stamp"] = t
        if not cols:
            for k, n in enumerate(msg.name):
                if n.endswith(".alarm_mean") or n.endswith(".alarm_var"):
                    idx.setdefault(n.rsplit(".", 1)[0], []).append(k)
            cols["names"] = np.array(list(idx))
            cols["mean"] = np.array([v[0] for v in idx.values()])
            cols["var"] = np.array([v[1] for v in idx.values()])
        v = np.asarray(msg.position)
        hit = (v[cols["mean"]] > 0.5) | (v[cols["var"]] > 0.5)
        if not hit.any():
            return
        for res in cols["names"][hit]:
            res = str(res)
            if t < a.onset:
                state["false_alarms"][res] = state["false_alarms"].get(res, 0) + 1
            elif res not in state["first_alarm"]:
                state["first_alarm"][res] = round((t - a.onset) * 1e3, 1)  # ms

    def on_batch(msg: JointState) -> None:  # one wake-up per batch: a wake-up per frame fell behind
        on_msg(msg)  # 1 kHz on a busy machine (a CI run saw 58 413 of 62 996 frames, the rest dropped)
        drain(sub, on_msg)

    sub = node.create_subscription(JointState, TOPIC_RESIDUALS, on_batch, ros_qos.reliable(ros_qos.STREAM_HISTORY))
    deadline = time.monotonic() + a.timeout
    while time.monotonic() < deadline and state["last_stamp"] < a.until:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps({"frames": state["frames"], "last_stamp": state["last_stamp"],
                      "false_alarms": state["false_alarms"], "delay_ms": state["first_alarm"]}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if state["last_stamp"] >= a.until else 1


if __name__ == "__main__":
    sys.exit(main())
