"""The validated intake: bad values and stamps refused with their reason, restarts and jumps
confirmed by the next frame, and every good frame after a bad one passed on."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from actuator_sim.channels import MEASUREMENT_CHANNELS, MEASUREMENT_INDEX
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from actuator_sim.validated_intake import ChannelCheck, MeasurementIntake, StampGuard, measurement_ranges

MS = 1_000_000  # ns


@pytest.fixture(scope="module")
def healthy() -> np.ndarray:
    """200 ms of a simulated healthy run (pilot profile), one row per 1 kHz sample."""
    sim = Simulator(from_mapping({"name": "intake", "duration": 0.2, "seed": 4,
                                  "profile": {"type": "pilot", "amplitude": 0.01}}))
    return np.array([sim.step().copy() for _ in range(200)])


def take_all(intake: MeasurementIntake, stamps, rows):
    out = []
    for stamp, row in zip(stamps, rows):
        restart, frames = intake.take(stamp, MEASUREMENT_CHANNELS, row)
        out.append((restart, [f[0] for f in frames]))
    return out


def test_every_simulated_sample_is_plausible(healthy):
    intake = MeasurementIntake()
    got = take_all(intake, [k * MS for k in range(len(healthy))], healthy)
    assert all(frames == [k * MS] and not r for k, (r, frames) in enumerate(got))
    assert intake.counters.refused == 0 and intake.counters.accepted == len(healthy)


def test_ranges_cover_the_contract_and_the_sensor_limits():
    r = measurement_ranges()
    assert set(r) == set(MEASUREMENT_CHANNELS)
    assert r["yS1"][0] < -10.0 and r["yS1"][1] > 10.0  # a saturated LVDT (+-10 V) is a possible reading
    assert r["pA1"][0] < 0.0 < 350e5 < r["pA1"][1] < 1e8
    assert all(lo < hi and math.isfinite(lo) and math.isfinite(hi) for lo, hi in r.values())


@pytest.mark.parametrize("channel, value, kind", [
    ("pA1", 1e308, "out_of_range"), ("yS2", 1e300, "out_of_range"), ("i3", -1e6, "out_of_range"),
    ("U1", 400.0, "out_of_range"), ("yS4", math.nan, "non_finite"), ("pB2", math.inf, "non_finite"),
    ("x_ram", -math.inf, "non_finite"),
])
def test_an_implausible_value_is_refused_naming_the_channel(healthy, channel, value, kind):
    intake = MeasurementIntake()
    rows = healthy[:6].copy()
    rows[3, MEASUREMENT_INDEX[channel]] = value
    got = take_all(intake, [k * MS for k in range(6)], rows)
    assert [f for _, f in got] == [[0], [MS], [2 * MS], [], [4 * MS], [5 * MS]]
    assert intake.counters.rejected[kind] == 1 and intake.counters.refused == 1
    assert intake.last_kind == kind and channel in intake.last_reason


def test_unknown_channels_are_not_checked(healthy):
    intake = MeasurementIntake()
    names = MEASUREMENT_CHANNELS + ("debug.counter",)
    restart, frames = intake.take(0, names, np.append(healthy[0], math.nan))
    assert not restart and len(frames) == 1


def test_duplicate_names_and_length_mismatch_are_refused(healthy):
    intake = MeasurementIntake()
    names = list(MEASUREMENT_CHANNELS)
    names[MEASUREMENT_INDEX["i4"]] = "i2"
    assert intake.take(0, tuple(names), healthy[0]) == (False, ())
    assert intake.last_kind == "duplicate_names" and "'i2'" in intake.last_reason
    assert intake.take(0, MEASUREMENT_CHANNELS, healthy[0][:10]) == (False, ())
    assert intake.last_kind == "malformed"
    assert intake.take(0, MEASUREMENT_CHANNELS, healthy[0])[1][0][0] == 0  # the stamp was not taken by the bad ones


def test_reordered_and_repeated_stamps_are_dropped(healthy):
    intake = MeasurementIntake()
    stamps = [0, MS, 2 * MS, 2 * MS, MS, 3 * MS]
    got = take_all(intake, stamps, healthy[:6])
    assert [f for _, f in got] == [[0], [MS], [2 * MS], [], [], [3 * MS]]
    assert intake.counters.rejected["reordered"] == 2


@pytest.mark.parametrize("wild", [10 ** 15, 2 * 10 ** 9, -5 * 10 ** 9])
def test_one_wild_stamp_costs_one_frame_not_the_rest_of_the_run(healthy, wild):
    intake = MeasurementIntake()
    stamps = [k * MS for k in range(100)] + [10 ** 9 + wild] + [k * MS for k in range(101, 200)]
    got = take_all(intake, stamps, healthy)
    assert [f for _, f in got[101:]] == [[k * MS] for k in range(101, 200)]  # every good frame after it
    assert got[100] == (False, [])
    assert intake.counters.rejected["stamp_jump"] == 1 and intake.counters.restarts == 0
    assert intake.counters.accepted == 199


def test_a_source_restart_is_confirmed_by_the_next_frame_and_loses_nothing(healthy):
    intake = MeasurementIntake()
    stamps = [k * MS for k in range(150)] + [k * MS for k in range(50)]  # a second run from 0 s
    got = take_all(intake, stamps, healthy)
    assert got[150] == (False, [])  # held
    assert got[151] == (True, [0, MS])  # confirmed: the held frame first, then this one
    assert [f for _, f in got[152:]] == [[k * MS] for k in range(2, 50)]
    assert intake.counters.restarts == 1 and intake.counters.refused == 0 and intake.counters.accepted == 200


def test_a_long_pause_is_a_jump_not_a_restart(healthy):
    intake = MeasurementIntake()
    stamps = [k * MS for k in range(100)] + [5 * 10 ** 9 + k * MS for k in range(100)]
    got = take_all(intake, stamps, healthy)
    assert got[100] == (False, []) and got[101] == (False, [5 * 10 ** 9, 5 * 10 ** 9 + MS])
    assert intake.counters.jumps == 1 and intake.counters.restarts == 0 and intake.counters.accepted == 200


def test_stamp_guard_refuses_unusable_limits():
    with pytest.raises(ValueError, match="restart_back"):
        StampGuard(restart_back=0.0)
    with pytest.raises(ValueError, match="max_ahead"):
        StampGuard(max_ahead=math.nan)


@pytest.mark.parametrize("allow_nan", [False, True])
def test_compiled_value_check_equals_its_numpy_reference(allow_nan):
    """actuator_sim.kernels.ranges against ChannelCheck(implementation="numpy"): the same verdict
    and reason on 20 000 seeded frames with NaN, +-inf, values at, inside and beyond the bounds,
    and channels that are not checked."""
    rng = np.random.default_rng(4)
    names = tuple(f"c{k}" for k in range(30))
    ranges = {n: (-1.0 - k, 2.0 + k) for k, n in enumerate(names) if k % 3}  # every third unchecked
    checks = [ChannelCheck(ranges.get, allow_nan=allow_nan, implementation=i) for i in ("compiled", "numpy")]
    specials = np.array([math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0])
    verdicts = []
    for _ in range(20_000):
        values = rng.uniform(-3.0, 4.0, len(names)) * rng.choice([0.5, 10.0])
        for k in rng.integers(len(names), size=int(rng.integers(3))):
            values[k] = rng.choice(specials)
        for k in rng.integers(len(names), size=int(rng.integers(2))):  # exactly at a bound
            if names[k] in ranges:
                values[k] = ranges[names[k]][int(rng.integers(2))]
        compiled, reference = (c.check(names, values) for c in checks)
        assert compiled == reference, (values, compiled, reference)
        verdicts.append(compiled is None)
    assert 0.2 < np.mean(verdicts) < 0.8  # both verdicts were exercised


def test_channel_check_refuses_an_unknown_implementation():
    with pytest.raises(ValueError, match="'compiled' or 'numpy', got 'fortran'"):
        ChannelCheck(dict().get, implementation="fortran")


def test_a_compiled_check_has_its_kernel_loaded_when_made_not_at_its_first_frame():
    """In a new process (numba loads a cached kernel, and sets its typing up, at the first call):
    the kernel has its machine code once a ChannelCheck exists, before any frame. fusion_node's
    only kernel is this one, and loading it at the first residual frame held the run's first
    0.7 s of frames (actuator_sim.kernels.ranges.warm)."""
    code = ("from actuator_sim.kernels.ranges import first_outside as f; "
            "from actuator_sim.validated_intake import ChannelCheck; "
            "before = len(f.signatures); ChannelCheck({}.get, implementation='numpy'); "
            "numpy_only = len(f.signatures); ChannelCheck({}.get); print(before, numpy_only, len(f.signatures))")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    before, numpy_only, compiled = (int(x) for x in out.stdout.split())
    assert (before, numpy_only) == (0, 0) and compiled >= 1
