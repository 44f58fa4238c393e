#!/usr/bin/env python3
"""How long each node takes from its process start to its ready line (issue 11: "a node starts in
under 2 s"), the installed workspace as `ros2 run` starts it (ros2_ws/run), medians of repeats.

    source ros2_ws/env.sh && python benchmarks/node_startup.py [--repeats 3]

What the time is made of: imports (rclpy, numpy, scipy, numba), loading the compiled kernels from
numba's cache, and for parity_node the nominal parity design (from actuator_parity.design_cache
since 2026-12-17; 1.4-1.7 s when it is made). Each node alone on its own ROS domain, stopped with
SIGINT once ready.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

RUN = Path(__file__).resolve().parents[1] / "ros2_ws" / "run"
# (package, executable, what the node logs once it is ready for data)
NODES = (("actuator_sim", "sim_node", "simulating"), ("actuator_ekf", "ekf_node", "running filters"),
         ("actuator_parity", "parity_node", "families"), ("fdi_fusion", "fusion_node", "coupling scheme"))


def startup_seconds(package: str, executable: str, ready: str, domain: int, timeout: float = 60.0) -> float:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_LOCALHOST_ONLY="1", PYTHONUNBUFFERED="1")
    args = [str(RUN), package, executable]
    if executable == "sim_node":  # waits for no subscriber, runs for 2 s
        args += ["--ros-args", "-p", "duration:=2.0"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in proc.stdout:  # the ROS logger writes to stderr, merged here
            if ready in line:
                return time.perf_counter() - t0
            if time.perf_counter() - t0 > timeout:
                break
        raise RuntimeError(f"{executable}: no line with {ready!r} within {timeout:g} s")
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    domain = 150 + os.getpid() % 50
    print(f"node start to its ready line, median of {a.repeats} (target < 2 s):")
    for package, executable, ready in NODES:
        runs = [startup_seconds(package, executable, ready, domain) for _ in range(a.repeats)]
        print(f"  {executable:12s} {statistics.median(runs):5.2f} s (runs: {', '.join(f'{r:.2f}' for r in runs)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
