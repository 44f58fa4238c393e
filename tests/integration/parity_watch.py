#!/usr/bin/env python3
"""Watch /parity/residuals for the parity integration test (waits on the topic, never sleeps).

    parity_watch.py --onset T --until T_END [--timeout S]

Stamps are sim time (sim_node publish_clock). Prints "matched" once the residual publisher is
seen, then at the end one line of JSON: frames seen, the first stamp, the frames missed (gaps in
the 1 ms stamps: the watcher fell behind and its history overflowed), false alarms before the
onset (any residual, mean or variance), and the delay from the onset to the first alarm of every
residual.

The frames are taken as raw CDR and read with :class:`actuator_sim.frame_codec.FrameDecoder`:
deserializing each 1 kHz JointState into a Python message cost enough CPU that, with one core
kept busy, the watcher fell behind and lost some 3 500 of 62 500 frames (a run on 2026-12-20),
which the test then read as "the healthy minute was not seen".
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
from actuator_sim.frame_codec import FrameDecoder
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
    state = {"frames": 0, "missed": 0, "false_alarms": {}, "false_alarm_at": {}, "first_alarm": {},
             "first_stamp": None, "last_stamp": 0.0}
    idx: dict[str, list[int]] = {}
    decoder = FrameDecoder()
    last_ns = [0]

    cols: dict[str, np.ndarray] = {}

    def on_msg(cdr: bytes) -> None:
        stamp_ns, names, v = decoder.decode(cdr)
        t = stamp_ns * 1e-9
        if last_ns[0]:
            state["missed"] += max(0, round((stamp_ns - last_ns[0]) / 1e6) - 1)  # 1 kHz frames
        last_ns[0] = stamp_ns
        if state["first_stamp"] is None:
            state["first_stamp"] = t
        state["frames"] += 1
        state["last_stamp"] = t
        if not cols:
            for k, n in enumerate(names):
                if n.endswith(".alarm_mean") or n.endswith(".alarm_var"):
                    idx.setdefault(n.rsplit(".", 1)[0], []).append(k)
            cols["names"] = np.array(list(idx))
            cols["mean"] = np.array([v[0] for v in idx.values()])
            cols["var"] = np.array([v[1] for v in idx.values()])
        hit = (v[cols["mean"]] > 0.5) | (v[cols["var"]] > 0.5)
        if not hit.any():
            return
        for res in cols["names"][hit]:
            res = str(res)
            if t < a.onset:
                state["false_alarms"][res] = state["false_alarms"].get(res, 0) + 1
                # when, and which flag: one busy run (2026-12-23) had one frame of
                # primary.yx_independent alarming that the same data offline do not raise
                state["false_alarm_at"].setdefault(res, (round(t, 3), "mean" if v[idx[res][0]] > 0.5 else "var"))
            elif res not in state["first_alarm"]:
                state["first_alarm"][res] = round((t - a.onset) * 1e3, 1)  # ms

    def on_batch(cdr: bytes) -> None:  # one wake-up per batch: a wake-up per frame fell behind
        on_msg(cdr)  # 1 kHz on a busy machine (a CI run saw 58 413 of 62 996 frames, the rest dropped)
        drain(sub, on_msg)

    # transient local like the publisher (5 s of history), and "matched" printed once the parity
    # node's publisher is seen: the test starts the simulator only then. A watcher that joined
    # late (volatile, a fresh-clone CI run beside pytest, 2026-12-20) began 4.5 s into the minute
    sub = node.create_subscription(JointState, TOPIC_RESIDUALS, on_batch, ros_qos.stream(), raw=True)
    deadline = time.monotonic() + a.timeout
    while time.monotonic() < deadline and node.count_publishers(TOPIC_RESIDUALS) == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    print("matched", flush=True)
    while time.monotonic() < deadline and state["last_stamp"] < a.until:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps({"frames": state["frames"], "missed": state["missed"], "first_stamp": state["first_stamp"],
                      "last_stamp": state["last_stamp"],
                      "false_alarms": state["false_alarms"], "false_alarm_at": state["false_alarm_at"],
                      "delay_ms": state["first_alarm"]}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if state["last_stamp"] >= a.until else 1


if __name__ == "__main__":
    sys.exit(main())
