#!/usr/bin/env python3
"""Benchmark of a node's wake-ups: rclpy's executor timer against actuator_sim.ros.intake_thread,
side by side in one run.

    source ros2_ws/env.sh && python benchmarks/intake_benchmark.py [--seconds 8] [--repeats 3]

A publisher process sends 55-channel frames (the size of /parity/residuals) at 1 kHz; a
subscriber process takes and decodes every frame (FrameDecoder), either from an executor timer
every P ms draining the queue (how parity_node and fusion_node took their input before), or with
an IntakeThread whose batches start at most every P ms (now; P = 0: at each arrival). The
subscriber node has what a real node has besides (its parameter services, a 1 Hz timer).
Printed per mode: the subscriber's CPU (cores, from /proc over the measured window; median over
the repeats, the modes alternating), frames taken per second, and the CPU per wake-up (with the
frames it takes).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

from live import cpu_seconds

PUBLISHER = r"""
import sys, time
import numpy as np
import rclpy
from sensor_msgs.msg import JointState
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.bag_io import FrameSerializer
rclpy.init()
node = rclpy.create_node("intake_benchmark_publisher")
pub = node.create_publisher(JointState, "/intake_benchmark", ros_qos.stream())
serialize, values = FrameSerializer([f"channel_{k}.alarm_mean" for k in range(55)]), np.zeros(55)
t0, k = time.monotonic(), 0
while time.monotonic() - t0 < float(sys.argv[1]):
    k += 1
    rest = t0 + k * 1e-3 - time.monotonic()
    if rest > 0:
        time.sleep(rest)
    pub.publish(serialize(k * 1_000_000, values))
"""

SUBSCRIBER = r"""
import sys, time
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.ros.intake_thread import IntakeThread
mode, period, settle, seconds = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
rclpy.init()
node = rclpy.create_node("intake_benchmark_subscriber")
decoder, taken, wakes = FrameDecoder(), [0], [0]
def take(cdr):
    decoder.decode(cdr)
    taken[0] += 1
qos = ros_qos.stream()
if mode == "thread":
    flow = IntakeThread(node, period)
    flow.subscribe(JointState, "/intake_benchmark", qos, take, raw=True)
    flow.start()
    count = lambda: flow.batches
    stop = flow.stop
else:
    helper = rclpy.create_node("intake_benchmark_helper")
    sub = helper.create_subscription(JointState, "/intake_benchmark", lambda _m: None, qos, raw=True)
    def batch():
        wakes[0] += 1
        ros_main.drain(sub, take, 5000)
    node.create_timer(period, batch)
    count = lambda: wakes[0]
    stop = helper.destroy_node
node.create_timer(1.0, lambda: None)
executor = SingleThreadedExecutor()
executor.add_node(node)
t_end = time.monotonic() + settle
while time.monotonic() < t_end:
    executor.spin_once(timeout_sec=0.05)
print("START", taken[0], count(), flush=True)
t_end = time.monotonic() + seconds
while time.monotonic() < t_end:
    executor.spin_once(timeout_sec=0.05)
print("END", taken[0], count(), flush=True)
sys.stdin.readline()
stop()
"""

MODES = [("executor timer", "timer", 0.003), ("executor timer", "timer", 0.001),
         ("IntakeThread", "thread", 0.003), ("IntakeThread", "thread", 0.001), ("IntakeThread", "thread", 0.0)]


def measure(mode: str, period: float, seconds: float, domain: int) -> tuple[float, float, float]:
    """(cores, frames per second, wake-ups per second) of the subscriber."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    settle = 3.0
    pub = subprocess.Popen([sys.executable, "-c", PUBLISHER, str(seconds + settle + 4)], env=env)
    sub = subprocess.Popen([sys.executable, "-c", SUBSCRIBER, mode, str(period), str(settle), str(seconds)],
                           env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        start = sub.stdout.readline().split()
        c0, w0 = cpu_seconds(sub.pid), time.monotonic()
        end = sub.stdout.readline().split()
        cpu, wall = cpu_seconds(sub.pid) - c0, time.monotonic() - w0
        if start[0] != "START" or end[0] != "END":
            raise SystemExit(f"subscriber said {start} {end}")
        frames, wakes = int(end[1]) - int(start[1]), int(end[2]) - int(start[2])
        return cpu / wall, frames / wall, wakes / wall
    finally:
        sub.stdin.write("\n")
        sub.stdin.flush()
        sub.wait(timeout=20)
        pub.wait(timeout=30)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    got: dict[tuple, list] = {m: [] for m in MODES}
    for r in range(a.repeats):
        for m in MODES:
            got[m].append(measure(m[1], m[2], a.seconds, 60 + r))
    print(f"1 kHz stream of 55-channel frames, subscriber CPU over {a.seconds:g} s, median of {a.repeats} runs:")
    for (label, _mode, period), runs in got.items():
        cores = statistics.median(c for c, _, _ in runs)
        fps = statistics.median(f for _, f, _ in runs)
        wps = statistics.median(w for _, _, w in runs)
        print(f"  {label:15s} period {period * 1e3:3.1f} ms: {cores:.3f} core, {fps:6.0f} frames/s, "
              f"{wps:6.0f} wake-ups/s, {cores / max(wps, 1e-9) * 1e6:5.0f} us per wake-up with its frames "
              f"(runs {', '.join(f'{c:.3f}' for c, _, _ in runs)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
