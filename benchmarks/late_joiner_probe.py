#!/usr/bin/env python3
"""A late joiner to a 1 kHz stream's 5000-frame history that reads nothing for a while: which
frames does it get?

    python benchmarks/late_joiner_probe.py [--reader-depth 5000] [--stall 1.0]

A publisher with the stream QoS (actuator_sim.ros.qos.stream: reliable, transient local, 5000)
publishes 6000 frames, a subscriber with a reader queue of ``--reader-depth`` joins, the stream
goes on at about 1 kHz for ``--stall`` s while the subscriber reads nothing, then it reads until
nothing more comes for 1 s. Prints the frames it got, the first and last, and the gaps.
docs/fusion.md ("A source restart") quotes it: 5000 frames and none published after them, at
reader depth 5000 and 10000 alike (2026-12-24). Run with a ROS_DOMAIN_ID of its own.
"""

from __future__ import annotations

import argparse
import time

import rclpy
from std_msgs.msg import Header

from actuator_sim.ros import qos as ros_qos


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reader-depth", type=int, default=ros_qos.STREAM_HISTORY)
    ap.add_argument("--stall", type=float, default=1.0)
    a = ap.parse_args()
    rclpy.init()
    writer, reader = rclpy.create_node("late_joiner_writer"), rclpy.create_node("late_joiner_reader")
    pub = writer.create_publisher(Header, "/late_joiner_probe", ros_qos.stream())
    sent = 0

    def publish(n: int) -> None:
        nonlocal sent
        for _ in range(n):
            h = Header()
            h.stamp.sec = sent
            pub.publish(h)
            sent += 1

    publish(6000)
    got: list[int] = []
    reader.create_subscription(Header, "/late_joiner_probe", lambda m: got.append(m.stamp.sec),
                               ros_qos.latched(a.reader_depth))
    t0 = time.monotonic()
    while time.monotonic() - t0 < a.stall:  # matched, nothing read, the stream goes on
        publish(1)
        time.sleep(0.001)
    quiet = time.monotonic()
    while time.monotonic() - quiet < 1.0:
        n = len(got)
        rclpy.spin_once(reader, timeout_sec=0.01)
        if len(got) != n:
            quiet = time.monotonic()
    gaps = [(x, y) for x, y in zip(got, got[1:]) if y != x + 1]
    print(f"reader depth {a.reader_depth}: got {len(got)} frames, first {got[0] if got else None}, "
          f"last {got[-1] if got else None}, published {sent}, gaps {gaps[:5]}")
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
