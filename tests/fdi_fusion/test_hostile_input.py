"""Hostile input through the whole offline pipeline (the nodes' intake and cores): 10 000 seeded
malformed and extreme frames between the frames of a healthy run change nothing the cores
compute, and a source restart re-initialises every core as new nodes would be."""

import math

import numpy as np
import pytest

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion.pipeline import Pipeline
from fdi_fusion.source_restart import SourceRestarts

MS = 1_000_000


def simulate(mapping: dict) -> np.ndarray:
    sc = from_mapping(mapping)
    sim = Simulator(sc)
    return np.array([sim.step().copy() for _ in range(sc.samples)])


def run(frames, **hooks) -> Pipeline:
    pipe = Pipeline(**hooks)
    for stamp, names, values in frames:
        pipe.feed(stamp, names, values)
    pipe.finish()
    return pipe


def decisions(pipe: Pipeline) -> dict:
    return {c: (d.fault_class, d.isolated_at, d.classified_at, round(d.magnitude, 9))
            for c, d in pipe.core.decisions.items()}


def corrupt(rng: np.random.Generator, good: np.ndarray, stamp: int):
    """One bad frame next to the good one stamped ``stamp``: what it is, and the frame."""
    kind = rng.integers(6)
    names, values = MEASUREMENT_CHANNELS, good.copy()
    k = int(rng.integers(len(names)))
    if kind == 0:
        values[k] = rng.choice([math.nan, math.inf, -math.inf])
    elif kind == 1:
        values[k] = rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(9, 308)
    elif kind == 2:  # a duplicate name (the last value would have won)
        names = list(names)
        names[k] = names[(k + 1 + int(rng.integers(len(names) - 1))) % len(names)]
        names = tuple(names)
    elif kind == 3:  # fewer values than names
        values = values[:int(rng.integers(len(names)))]
    elif kind == 4:  # a repeated or slightly reordered stamp
        return kind, (stamp - int(rng.integers(0, 50)) * MS, names, values)
    else:  # a wild stamp, seconds to days away
        return kind, (stamp + int(rng.choice([-1, 1]) * 10.0 ** rng.uniform(9.4, 14)), names, values)
    return kind, (stamp, names, values)


@pytest.fixture(scope="module")
def healthy_run() -> np.ndarray:
    return simulate({"name": "fuzz", "duration": 10.0, "seed": 21,
                     "profile": {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6}})


def test_ten_thousand_bad_frames_change_nothing_the_cores_compute(healthy_run):
    rng = np.random.default_rng(13)
    clean = [(k * MS, MEASUREMENT_CHANNELS, row) for k, row in enumerate(healthy_run)]
    mixed, kinds = [], np.zeros(6, dtype=int)
    for stamp, names, row in clean:
        mixed.append((stamp, names, row))
        kind, frame = corrupt(rng, row, stamp)
        kinds[kind] += 1
        mixed.append(frame)
    assert len(mixed) - len(clean) == 10_000 and kinds.min() > 1500

    estimates = {"clean": [], "mixed": []}
    residuals = []

    def hook(key):
        return lambda t, name, d: estimates[key].append((t, name, d))

    def on_residuals(t, s):
        residuals.append((t, s.mean.copy(), s.var.copy()))

    reference = run(clean, on_estimates=hook("clean"))
    pipe = run(mixed, on_estimates=hook("mixed"), on_residuals=on_residuals)
    c = pipe.intake.counters
    assert c.refused == 10_000 and c.accepted == len(clean) and c.restarts == 0 and c.jumps == 0
    assert c.rejected["stamp_jump"] == kinds[5] and c.rejected["reordered"] == kinds[4]
    assert c.rejected["duplicate_names"] == kinds[2]
    assert c.rejected["non_finite"] + c.rejected["out_of_range"] == kinds[0] + kinds[1]
    # nothing absurd came out, and the good frames were all processed as without the bad ones
    # (an NIS window mean is NaN until its window has an update: "not yet", in the clean run too)
    assert all(math.isfinite(v) for t, _, d in estimates["mixed"] for k, v in d.items()
               if not (k == "nis_window_mean" and t < 1.0))
    assert len(estimates["mixed"]) == len(estimates["clean"]) > 1000
    for (t, n, d), (t0, n0, d0) in zip(estimates["mixed"], estimates["clean"]):
        assert (t, n) == (t0, n0) and np.array_equal(list(d.values()), list(d0.values()), equal_nan=True)
    assert all(np.isfinite(m).all() and np.isfinite(v).all() for _, m, v in residuals)
    assert decisions(pipe) == decisions(reference) == {}
    for name, f in pipe.bank.filters.items():
        np.testing.assert_array_equal(f.ekf.x, reference.bank.filters[name].ekf.x)
    np.testing.assert_array_equal(pipe.gen.stats.mean, reference.gen.stats.mean)


def test_a_source_restart_starts_every_core_again():
    """A recording of two runs (a second sim_node): after the restart the pipeline decides as a
    fresh one on the second run alone — the first run's fault and gating leave nothing behind."""
    base = {"duration": 4.0, "seed": 5,
            "profile": {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6}}
    first = simulate({**base, "name": "first", "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 0.5,
                                                          "onset": 1.0}]})
    second = simulate({**base, "name": "second", "seed": 6,
                       "faults": [{"kind": "coil_short", "lane": 3, "magnitude": 0.5, "onset": 1.5}]})
    frames = lambda rows: [(k * MS, MEASUREMENT_CHANNELS, r) for k, r in enumerate(rows)]  # noqa: E731
    both = run(frames(first) + frames(second))
    alone = run(frames(second))
    assert len(both.restarts) == 1 and both.restarts[0][1] == 0
    assert decisions(both) == decisions(alone)
    assert set(decisions(alone)) == {"coil3"}
    assert both.intake.counters.refused == 0


def test_fusion_keeps_the_new_runs_early_estimate_frames_for_its_new_core():
    s = SourceRestarts()
    names, values = ("a",), np.zeros(1)
    for k in range(300):  # the old run, to 0.3 s
        restart, fed = s.residual(k * MS, names, values)
        assert not restart and [f[0] for f in fed] == [k * MS]
    assert s.ekf(("ddv", 280 * MS, names, values)) is False  # in order: nothing kept
    early = [("ddv", 20 * MS, names, values), ("cyl1", 20 * MS, names, values)]
    for f in early:  # the new run's first estimates, before its residual frames
        assert s.ekf(f) is True
    assert s.residual(0, names, values) == (False, ())  # held: a new time base?
    restart, fed = s.residual(MS, names, values)
    assert restart and [f[0] for f in fed] == [0, MS]
    assert s.early_ekf() == early and s.early_ekf() == []
    assert s.restarts == 1 and s.refused == 0


def test_fusion_forgets_far_estimate_frames_once_in_order_ones_come():
    """A restarted ekf_node replays its history (stamps seconds back): fed late, not kept."""
    s = SourceRestarts()
    names, values = ("a",), np.zeros(1)
    for k in range(0, 6000, 10):
        s.residual(k * MS, names, values)
    assert s.ekf(("ddv", 1000 * MS, names, values)) is True
    assert s.ekf(("ddv", 5990 * MS, names, values)) is False
    assert s.early_ekf() == []
    assert s.residual(6000 * MS, names, values)[0] is False and s.restarts == 0
