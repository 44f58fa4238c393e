#!/usr/bin/env python3
"""Benchmark of the parity-to-fusion message path, frame by frame: the whole residual frame
(raw residuals, means, variances, alarm flags, levels, lane fits: 100 channels, what
/parity/residuals carried before) against the residual frame of today (55 channels: what the
decision stage reads, actuator_parity.frames), side by side in one run.

    source ros2_ws/env.sh && python benchmarks/message_path.py [--frames 20000] [--repeats 5]

One process, its own ROS_DOMAIN_ID, localhost only: a publisher and a raw subscription on a
helper node (as fusion_node takes /parity/residuals), the frames of a simulated pilot run
published three at a time and taken with
actuator_sim.ros.main.drain after each batch. Printed per layout: the bytes of a frame, the CPU
time per frame (process time: both ends and the DDS threads; median over the repeats, the
layouts alternating) and the ratio. The payload is the same values either way (checked).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("ROS_DOMAIN_ID", "87")
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import rclpy
from sensor_msgs.msg import JointState

from actuator_parity.frames import ParityFrames
from actuator_sim.bag_io import FrameSerializer
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion.pipeline import Pipeline


def samples(n: int):
    """``n`` residual samples of a healthy pilot run (parity generator only)."""
    sc = from_mapping({"duration": n / 1000 + 0.05, "seed": 5, "profile": {"type": "pilot", "amplitude": 0.01}})
    sim, gen = Simulator(sc), Pipeline().gen
    out = []
    for k in range(sc.samples):
        s = gen.process(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step().copy())
        if s is not None:
            out.append(s)
    return out[:n], ParityFrames(gen)


def run(node, layout: str, frames: ParityFrames, data, raw: bool) -> tuple[float, int]:
    """CPU seconds per frame, bytes per frame, for one layout (``raw``: CDR bytes and FrameDecoder,
    as fusion_node; else rclpy message objects, as sim_monitor and the test watchers)."""
    names = frames.residual_names if layout == "residual" else frames.statistics_names
    values = frames.residual_values if layout == "residual" else frames.statistics_values
    serialize = FrameSerializer(names)
    topic = f"/bench/{layout}_{int(raw)}"
    pub = node.create_publisher(JointState, topic, ros_qos.stream())
    intake = rclpy.create_node(f"intake_{layout}_{int(raw)}")  # not spun: drained below, as fusion_node's thread
    sub = intake.create_subscription(JointState, topic, lambda _m: None, ros_qos.stream(), raw=raw)
    take = (lambda cdr: got.append(decoder.decode(cdr)[2][0])) if raw else (lambda m: got.append(m.position[0]))
    decoder = FrameDecoder()
    got = []
    deadline = time.monotonic() + 10
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.2)  # the match completes on both sides
    size = len(serialize(0, values(data[0])))
    c0 = time.process_time()
    for k in range(0, len(data), 3):
        for s in data[k:k + 3]:
            pub.publish(serialize(s.stamp_ns, values(s)))
        ros_main.drain(sub, take, limit=5000)
    while len(got) < len(data) and time.monotonic() < deadline + 30:
        ros_main.drain(sub, take, limit=5000)
    cpu = time.process_time() - c0
    if len(got) != len(data) or got[-1] != values(data[-1])[0]:
        raise SystemExit(f"{layout}: {len(got)} of {len(data)} frames arrived")
    node.destroy_publisher(pub)
    intake.destroy_node()
    return cpu / len(data), size


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    data, frames = samples(a.frames)
    rclpy.init()
    node = rclpy.create_node("message_path_benchmark")
    cases = [(layout, raw) for raw in (True, False) for layout in ("statistics", "residual")]
    cost: dict[tuple[str, bool], list[float]] = {c: [] for c in cases}
    size = {}
    try:
        for _ in range(a.repeats):
            for layout, raw in cases:
                c, size[layout] = run(node, layout, frames, data, raw)
                cost[layout, raw].append(c)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    print(f"parity -> fusion message path, {len(data)} frames x {a.repeats} repeats (CPU per frame: serialize, "
          "publish, DDS, take, decode; median over the repeats)")
    med = {k: statistics.median(v) * 1e6 for k, v in cost.items()}
    for raw, how in ((True, "raw CDR + FrameDecoder (fusion_node)"), (False, "rclpy message objects (monitors)")):
        print(f" subscriber: {how}")
        for layout, label in (("statistics", "whole frame (before)"), ("residual", "residual frame (now)")):
            n = len(frames.statistics_names if layout == "statistics" else frames.residual_names)
            print(f"  {label:22s} {n:4d} channels {size[layout]:6d} bytes  {med[layout, raw]:7.1f} us/frame  "
                  f"(runs {', '.join(f'{c * 1e6:.1f}' for c in cost[layout, raw])})")
        print(f"  ratio whole / residual: {med['statistics', raw] / med['residual', raw]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
