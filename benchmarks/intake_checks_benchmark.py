"""Cost of the input checks per 1 kHz frame: the validated intake of the measurements
(actuator_sim.validated_intake) and the decision stage's input contract (fdi_fusion.input_check).

    python benchmarks/intake_checks_benchmark.py [--frames 20000] [--repeats 5]

Prints the median over the repeats of the per-frame time of ``MeasurementIntake.take`` on good
frames (with the compiled value check and with its numpy reference), of the frame decoder alone
beside it (what a node did per frame before the intake), of the decoder plus the intake
(``FrameIntake.take``, what ekf_node and parity_node do), and of ``InputCheck.residual`` on the
residual frames of the same run (what fusion_node does per frame; compiled and numpy).
"""

from __future__ import annotations

import argparse
import statistics
import time

from actuator_sim.bag_io import FrameSerializer
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from actuator_sim.validated_intake import ChannelCheck, FrameIntake, MeasurementIntake
from fdi_fusion.input_check import InputCheck, residual_layout_rule, residual_range_of
from fdi_fusion.pipeline import Pipeline


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    sim = Simulator(from_mapping({"name": "bench", "duration": a.frames / 1000.0, "seed": 1,
                                  "profile": {"type": "pilot", "amplitude": 0.01}}))
    rows = [sim.step().copy() for _ in range(a.frames)]
    ser = FrameSerializer(MEASUREMENT_CHANNELS)
    cdrs = [ser(k * 1_000_000, r) for k, r in enumerate(rows)]
    residuals = []
    pipe = Pipeline(on_residuals=lambda _t, s: residuals.append(s))
    for k, r in enumerate(rows):
        pipe.feed(k * 1_000_000, MEASUREMENT_CHANNELS, r)
    names = pipe._frames.residual_names
    residuals = [pipe._frames.residual_values(s) for s in residuals]
    results: dict[str, list[float]] = {"intake": [], "intake (numpy)": [], "decode": [], "decode+intake": [],
                                       "fusion input": [], "fusion input (numpy)": []}
    for _ in range(a.repeats):
        for key, implementation in (("intake", "compiled"), ("intake (numpy)", "numpy")):
            intake = MeasurementIntake()
            intake.values = ChannelCheck(intake.ranges.get, implementation=implementation)
            t0 = time.perf_counter()
            for k, r in enumerate(rows):
                intake.take(k * 1_000_000, MEASUREMENT_CHANNELS, r)
            results[key].append((time.perf_counter() - t0) / a.frames * 1e6)
            assert intake.counters.accepted == a.frames
        for key, implementation in (("fusion input", "compiled"), ("fusion input (numpy)", "numpy")):
            check = InputCheck()
            check._residual = ChannelCheck(residual_range_of(), layout_rule=residual_layout_rule,
                                           implementation=implementation)
            t0 = time.perf_counter()
            for v in residuals:
                check.residual(names, v)
            results[key].append((time.perf_counter() - t0) / len(residuals) * 1e6)
            assert check.refused == 0
        dec = FrameDecoder()
        t0 = time.perf_counter()
        for c in cdrs:
            dec.decode(c)
        results["decode"].append((time.perf_counter() - t0) / a.frames * 1e6)
        both = FrameIntake(lambda _m: None, lambda _m: None)
        t0 = time.perf_counter()
        for c in cdrs:
            both.take(c)
        results["decode+intake"].append((time.perf_counter() - t0) / a.frames * 1e6)
        assert both.intake.counters.accepted == a.frames and both.intake.counters.refused == 0
    for name, v in results.items():
        print(f"{name:>14}: median {statistics.median(v):.2f} us per frame (runs {', '.join(f'{x:.2f}' for x in v)})")
    print(f"the intake adds {statistics.median(results['decode+intake']) - statistics.median(results['decode']):.2f} "
          f"us per frame to a node's decode ({a.frames} frames, {a.repeats} repeats); residual frames of "
          f"{len(names)} channels")


if __name__ == "__main__":
    main()
