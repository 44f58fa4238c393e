#!/usr/bin/env python3
"""A hostile source for hostile_input_test.sh: a healthy simulated run on /actuator/measurements
with seeded bad frames after every good one, while it watches what the diagnosis publishes.

    hostile_publisher.py --seconds 5 [--bad-per-good 2] [--seed 7]

Bad frames (issue 13): non-finite and absurd finite values, duplicate channel names, name and
position counts that differ (23 names and 10 or 22 positions), truncated CDR bytes, repeated
and reordered stamps, wild stamps (a day ahead, a second back and more). It waits until ekf_node
and parity_node subscribe, publishes at 2 kHz of wall time (1 kHz of good samples), then keeps
listening 3 s. Prints JSON: what it sent, and per output topic the frames received and any
value that is not finite (the NIS window mean's NaN before its window has an update excepted: it
means "not yet") or absurd (|v| > 1e10).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
import rclpy
from sensor_msgs.msg import JointState

from actuator_sim.bag_io import FrameSerializer
from actuator_sim.channels import MEASUREMENT_CHANNELS, TOPIC_MEASUREMENTS, TOPIC_RESIDUALS, ekf_topic
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

MS = 1_000_000
KINDS = ("non_finite", "absurd", "duplicate_names", "count_mismatch", "truncated", "reordered", "wild_stamp")
ABSURD = 1e10


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--bad-per-good", type=int, default=2, help="bad frames after each good one")
    a = ap.parse_args()
    sc = from_mapping({"name": "hostile", "duration": a.seconds, "seed": a.seed,
                       "profile": {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6}})
    sim = Simulator(sc)
    rows = [sim.step().copy() for _ in range(sc.samples)]
    rng = np.random.default_rng(a.seed)
    names = MEASUREMENT_CHANNELS
    serialize = FrameSerializer(names)
    dup = list(names)
    dup[names.index("yS4")] = "yS2"
    serialize_dup = FrameSerializer(dup)

    rclpy.init()
    node = rclpy.create_node("hostile_publisher")
    pub = node.create_publisher(JointState, TOPIC_MEASUREMENTS, ros_qos.stream())
    seen: dict[str, dict] = {}

    def watch(topic: str, skip_nan: tuple[str, ...] = ()) -> None:
        decoder, stats = FrameDecoder(), {"frames": 0, "nonfinite": [], "absurd": []}
        seen[topic] = stats

        def on_msg(cdr: bytes) -> None:
            stamp, ns, values = decoder.decode(cdr)
            stats["frames"] += 1
            for n, v in zip(ns, values):
                if not math.isfinite(v) and n not in skip_nan and len(stats["nonfinite"]) < 5:
                    stats["nonfinite"].append(f"{n}={v} at {stamp * 1e-9:.3f} s")
                elif math.isfinite(v) and abs(v) > ABSURD and len(stats["absurd"]) < 5:
                    stats["absurd"].append(f"{n}={v:.3g} at {stamp * 1e-9:.3f} s")

        # taken with drain() in the publishing loop: one spin_once per sample fell behind the
        # residuals (1 kHz) and the estimates, and the 5000-frame history overflowed
        subs.append((node.create_subscription(JointState, topic, lambda _m: None, ros_qos.stream(),
                                              raw=True), on_msg))

    subs: list = []

    def take() -> None:
        for sub, handler in subs:
            ros_main.drain(sub, handler, limit=100_000)

    for f in ("ddv", "cyl1", "cyl2"):
        watch(ekf_topic(f), skip_nan=("nis_window_mean",))
    watch(TOPIC_RESIDUALS)

    t_end = time.monotonic() + 60.0
    while pub.get_subscription_count() < 2 and time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)
    if pub.get_subscription_count() < 2:
        print(json.dumps({"error": "ekf_node and parity_node did not subscribe within 60 s"}))
        return 1

    sent = dict.fromkeys(KINDS, 0)
    publish_bad = _bad_frames(pub, serialize, serialize_dup, names, rng, sent)
    start = time.monotonic()
    for k, row in enumerate(rows):
        stamp = k * MS
        pub.publish(serialize(stamp, row))
        for _ in range(a.bad_per_good):
            publish_bad(k, stamp, row)
        if k % 10 == 0:
            take()
        rest = start + (k + 1) * 1e-3 - time.monotonic()
        if rest > 0:
            time.sleep(rest)
    pub.publish(serialize(len(rows) * MS, rows[-1]))  # a last good frame: a held wild stamp is refused by it
    t_end = time.monotonic() + 3.0
    while time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)
        take()
    print(json.dumps({"good": len(rows) + 1, "bad": sum(sent.values()), "sent": sent, "seen": seen}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def _bad_frames(pub, serialize, serialize_dup, names, rng, sent):
    """publish_bad(k, stamp, row): one seeded bad frame next to the good frame ``row``."""

    def publish_bad(k: int, stamp: int, row) -> None:
        kind = KINDS[int(rng.integers(len(KINDS)))]
        sent[kind] += 1
        bad = row.copy()
        j = int(rng.integers(len(names)))
        if kind == "non_finite":
            bad[j] = float(rng.choice([math.nan, math.inf, -math.inf]))
            pub.publish(serialize(stamp, bad))
        elif kind == "absurd":
            bad[j] = float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(9, 308))
            pub.publish(serialize(stamp + MS // 2, bad))
        elif kind == "duplicate_names":
            pub.publish(serialize_dup(stamp + MS // 2, bad))
        elif kind == "count_mismatch":
            n = int(rng.choice([10, len(names) - 1]))
            msg = JointState(name=list(names), position=[float(x) for x in bad[:n]])
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp + MS // 2, 1_000_000_000)
            pub.publish(msg)
        elif kind == "truncated":
            cdr = serialize(stamp + MS // 2, bad)
            pub.publish(cdr[:int(rng.integers(4, len(cdr) - 8))])
        elif kind == "reordered":
            pub.publish(serialize(stamp - int(rng.integers(0, 50)) * MS, bad))
        else:  # a second to a day away, either way
            pub.publish(serialize(stamp + int(rng.choice([-1, 1]) * 10.0 ** rng.uniform(9.1, 13.9)), bad))

    return publish_bad


if __name__ == "__main__":
    sys.exit(main())
