#!/usr/bin/env python3
"""Benchmark of actuator_sim: offline simulation speed and sim_node at 1 kHz.

    source ros2_ws/env.sh && python benchmarks/sim_benchmark.py [--repeats 5] [--live-seconds 10]

Prints (figures are medians over the repeats, measured side by side in this one run):
  1. offline simulation speed as a multiple of real time at 1 kHz output: the Simulator alone and
     the `simulate` tool writing an MCAP bag (target: at least 5x on one core);
  2. sim_node at 1 kHz, real-time paced, for publish_batch 1 and 2: CPU of the node process
     (target: under half a core), achieved rate from the stamps, inter-arrival jitter and
     arrival lateness (receive time - stamp) at a subscriber in this process.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from live import cpu_seconds  # benchmarks/live.py

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = {"duration": 10.0, "rate": 1000, "seed": 1, "profile": {"type": "pilot", "amplitude": 0.01}}


def offline(repeats: int) -> None:
    import yaml

    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator
    from actuator_sim.tools import simulate

    core, ref, bag = [], [], []
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.yaml"
        path.write_text(yaml.safe_dump(SCENARIO))
        for r in range(repeats):
            sim = Simulator(from_mapping(SCENARIO))
            t0 = time.perf_counter()
            for _ in range(sim.scenario.samples):
                sim.step()
            core.append(SCENARIO["duration"] / (time.perf_counter() - t0))
            sim = Simulator(from_mapping(SCENARIO), implementation="numpy")  # the reference, side by side
            t0 = time.perf_counter()
            for _ in range(sim.scenario.samples):
                sim.step()
            ref.append(SCENARIO["duration"] / (time.perf_counter() - t0))
            t0 = time.perf_counter()
            simulate.run(str(path), str(Path(d) / f"bag{r}"), progress=False)
            bag.append(SCENARIO["duration"] / (time.perf_counter() - t0))
    print("offline simulation, 10 s healthy pilot profile at 1 kHz (multiple of real time, median of "
          f"{repeats}; min..max):")
    print(f"  Simulator.step only        {statistics.median(core):6.2f}x   ({min(core):.2f}..{max(core):.2f})"
          "   target >= 50x")
    print(f"  the same, numpy reference  {statistics.median(ref):6.2f}x   ({min(ref):.2f}..{max(ref):.2f})"
          f"   compiled / numpy {statistics.median(core) / statistics.median(ref):.1f}x")
    print(f"  simulate -> MCAP bag       {statistics.median(bag):6.2f}x   ({min(bag):.2f}..{max(bag):.2f})"
          "   target >= 5x")


def live(seconds: float, batch: int, domain: int) -> dict:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    from actuator_sim.ros.main import drain

    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    os.environ.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.Popen([str(ROOT / "ros2_ws/run"), "actuator_sim", "sim_node", "--ros-args",
                             "-p", f"publish_batch:={batch}", "-p", "wait_for_subscribers:=1",
                             "-p", "ground_truth_rate:=100.0"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    node = rclpy.create_node("sim_benchmark")
    arrivals: list[tuple[int, int]] = []

    def record(m):
        arrivals.append((time.time_ns(), m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec))

    def on_message(m):
        record(m)
        drain(sub, record)

    sub = node.create_subscription(JointState, "/actuator/measurements", on_message,
                                   QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    stop = threading.Event()
    th = threading.Thread(target=lambda: [ex.spin_once(timeout_sec=0.05) for _ in iter(stop.is_set, True)])
    th.start()
    try:
        t_end = time.monotonic() + 30
        while not arrivals and time.monotonic() < t_end:
            time.sleep(0.05)
        time.sleep(2.0)  # warm-up after the first sample
        n0, c0, w0 = len(arrivals), cpu_seconds(proc.pid), time.monotonic()
        time.sleep(seconds)
        n1, c1, w1 = len(arrivals), cpu_seconds(proc.pid), time.monotonic()
    finally:
        stop.set()
        th.join()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=20)
        node.destroy_node()
        rclpy.try_shutdown()
    win = np.array(arrivals[n0:n1], dtype=np.int64)
    rx, st = win[:, 0], win[:, 1]
    inter = np.diff(rx) / 1e6
    late = (rx - st) / 1e6
    return {"cpu": (c1 - c0) / (w1 - w0), "rate": (len(st) - 1) / ((st[-1] - st[0]) / 1e9),
            "received": (n1 - n0) / (w1 - w0), "gaps": int(np.sum(np.diff(st) != 1_000_000)),
            "inter_p50": np.percentile(inter, 50), "inter_p99": np.percentile(inter, 99),
            "late_p50": np.percentile(late, 50), "late_p99": np.percentile(late, 99), "exit": proc.returncode}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--live-seconds", type=float, default=10.0)
    ap.add_argument("--skip-live", action="store_true")
    a = ap.parse_args()
    offline(a.repeats)
    if a.skip_live:
        return 0
    print(f"\nsim_node at 1 kHz, real time, {a.live_seconds:g} s window (CPU of the node process; target < 0.5 core):")
    print("  publish_batch  cpu[core]  rate[Hz]  rx[Hz]  gaps  inter-arrival p50/p99 [ms]  lateness p50/p99 [ms]")
    for batch in (1, 2):
        r = live(a.live_seconds, batch, 60 + batch)
        print(f"  {batch:13d}  {r['cpu']:9.2f}  {r['rate']:8.1f}  {r['received']:6.0f}  {r['gaps']:4d}  "
              f"{r['inter_p50']:11.2f} / {r['inter_p99']:5.2f}      {r['late_p50']:9.2f} / {r['late_p99']:5.2f}"
              f"   (exit {r['exit']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
