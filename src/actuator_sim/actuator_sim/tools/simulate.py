"""simulate: run a scenario straight into a rosbag2 bag, faster than real time, without ROS transport.

    simulate --scenario scenarios/demo.yaml --out bags/demo [--storage mcap|sqlite3]
             [--ground-truth-rate 100] [--quiet]

Writes /actuator/measurements at the scenario rate and /actuator/ground_truth at
--ground-truth-rate, stamped from t = 0 (sim time), exactly what sim_node publishes.
"""

from __future__ import annotations

import argparse
import sys
import time

from tqdm import tqdm

from ..bag_io import JOINT_STATE, BagError, BagWriter, FrameSerializer, qos
from ..channels import MEASUREMENT_CHANNELS, TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS
from ..scenario import ScenarioError, load
from ..simulator import SimulationError, Simulator


def run(scenario_path: str, out: str, storage: str = "mcap", ground_truth_rate: float = 100.0,
        progress: bool | None = None) -> dict[str, int]:
    sc = load(scenario_path)
    sim = Simulator(sc)
    every = max(1, int(round(sc.rate / ground_truth_rate))) if ground_truth_rate > 0 else 0
    # a bar on a terminal (progress None), always (True) or never (False)
    bar = tqdm(total=sc.samples, desc=f"simulate {sc.name}", unit=" samples", leave=False,
               disable=None if progress is None else not progress)
    with BagWriter(out, storage) as bag:
        bag.add_topic(TOPIC_MEASUREMENTS, JOINT_STATE, qos(depth=50))
        if every:
            bag.add_topic(TOPIC_GROUND_TRUTH, JOINT_STATE, qos(depth=10))
        frame = FrameSerializer(MEASUREMENT_CHANNELS)
        for k in range(sc.samples):
            stamp = int(round(k * 1e9 / sc.rate))
            m = sim.step()
            bag.write(TOPIC_MEASUREMENTS, stamp, frame(stamp, m))
            if every and k % every == 0:
                gn, gv = sim.ground_truth()
                bag.write_frame(TOPIC_GROUND_TRUTH, stamp, gn, gv)
            if k % 200 == 199:
                bar.update(200)
        bar.close()
        return dict(bag.counts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="simulate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", required=True, help="scenario YAML file")
    ap.add_argument("--out", required=True, help="output bag directory (must not exist)")
    ap.add_argument("--storage", default="mcap", choices=["mcap", "sqlite3"])
    ap.add_argument("--ground-truth-rate", type=float, default=100.0, help="Hz, 0 = no ground truth")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    try:
        counts = run(a.scenario, a.out, a.storage, a.ground_truth_rate, progress=False if a.quiet else None)
    except (ScenarioError, BagError, SimulationError) as e:
        print(f"simulate: error: {e}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    sim_time = counts[TOPIC_MEASUREMENTS] / load(a.scenario).rate
    print(f"wrote {a.out}: " + ", ".join(f"{t} {n}" for t, n in counts.items())
          + f"; {sim_time:.2f} s simulated in {wall:.2f} s ({sim_time / wall:.1f}x real time)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
