"""The compiled generator (numba kernels, actuator_parity.kernels) against the numpy reference.

Both implementations of ResidualGenerator.process run side by side on the same frames: 10 s of
simulated 1 kHz data, healthy and for every DDV-side fault class (onset at 2 s), then one
stream with a NaN sample, stamp faults, a resistance correction, a re-design and a reset.

Tolerance: ``|compiled - numpy| <= RTOL * |numpy| + ATOL``, RTOL 1e-9 and ATOL 1e-9 in each
quantity's own unit (residuals and means: noise standard deviations, variances: their square;
levels: ohm, N*s/m, V, A, V; spool offsets and fit: V and 1). The kernels do the numpy code's
arithmetic element by element in the same order, except the matrix-vector products, which sum in
window order where BLAS sums in blocks: the differences measured are about 1e-12 absolute, so the
floor only matters for values crossing zero. Alarm flags must be equal wherever the reference's
statistic is not within that tolerance of its limit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_parity import kernels
from actuator_parity.design import FAMILIES, design
from actuator_parity.generator import GeneratorOptions, ResidualGenerator, Sample, frame_names, frame_values
from actuator_parity.offline import simulate_frames
from actuator_parity.thresholds_io import default_thresholds_path, load
from actuator_sim.channels import MEASUREMENT_CHANNELS, MEASUREMENT_INDEX
from actuator_sim.parameters import DDV

RTOL = 1e-9
ATOL = 1e-9
PILOT = {"type": "pilot", "amplitude": 0.01}
SECONDS = 10.0
ONSET = 2.0
DESIGN = design()
THRESHOLDS, _ = load(default_thresholds_path())
# (kind, lane, magnitude): the DDV-side classes, sizes as in the CI suite (src/fdi_fusion/suites/ci.yaml)
FAULTS = [
    ("healthy", 0, 0.0),
    ("coil_short", 2, 0.5),
    ("coil_break", 3, 1.0),
    ("coil_resistance", 4, 0.5),
    ("coil_voltage", 1, 2.0),
    ("current_sensor", 2, 0.1),
    ("spool_sensor", 3, 5e-5),
    ("sensor_bias", 1, 0.5),
    ("sensor_scale", 2, 0.1),
    ("sensor_hard", 4, 10.0),  # stuck at +10 V: the saturation count too
    ("valve_friction", 0, 3.0),
    ("damping", 0, 3.0),
]
FIELDS = ("raw", "mean", "var", "level", "spool_offset", "spool_fit", "coil_share", "coil_others", "coil_fit")


def scenario(kind: str, lane: int, magnitude: float, seed: int, seconds: float = SECONDS) -> dict:
    sc = {"duration": seconds, "seed": seed, "profile": PILOT}
    if kind != "healthy":
        sc["faults"] = [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": ONSET}]
    return sc


def pair(thresholds=THRESHOLDS, **options) -> dict[str, ResidualGenerator]:
    """A numpy and a compiled generator with the same design, thresholds and options."""
    return {i: ResidualGenerator(DESIGN, {n: t for n, t in thresholds.items() if n.split(".")[0] in
                                          options.get("families", FAMILIES)},
                                 GeneratorOptions(implementation=i, **options))
            for i in ("numpy", "compiled")}


class Trace:
    """Per-sample outputs of one generator, stacked (rows: samples with residuals)."""

    def __init__(self) -> None:
        self.ready: list[bool] = []
        self.samples: list[Sample] = []

    def add(self, s: Sample | None) -> None:
        self.ready.append(s is not None)
        if s is not None:
            self.samples.append(s)

    def stack(self, name: str) -> np.ndarray:
        if name == "frame":
            return np.array([frame_values(s) for s in self.samples])
        return np.array([np.asarray(getattr(s, name), dtype=float).reshape(-1) for s in self.samples])


def feed(gens: dict[str, ResidualGenerator], frames: np.ndarray, events=None, stamps=None) -> dict[str, Trace]:
    """Frames through both generators; ``events[k](gen)`` runs on each before sample k."""
    traces = {i: Trace() for i in gens}
    for k, f in enumerate(frames):
        st = k * 1_000_000 if stamps is None else stamps[k]
        for i, g in gens.items():
            if events and k in events:
                events[k](g)
            traces[i].add(g.process(st, MEASUREMENT_CHANNELS, f))
    return traces


def assert_close(name: str, compiled: np.ndarray, reference: np.ndarray) -> None:
    assert compiled.shape == reference.shape, name
    bad = ~(np.abs(compiled - reference) <= RTOL * np.abs(reference) + ATOL)
    if bad.any():
        k, j = np.argwhere(bad)[0]
        raise AssertionError(f"{name}: {int(bad.sum())} value(s) differ beyond the tolerance, first at sample "
                             f"{k} column {j}: compiled {compiled[k, j]!r}, numpy {reference[k, j]!r}")


def assert_flags_equal(name: str, compiled: np.ndarray, reference: np.ndarray, statistic: np.ndarray,
                       limit: np.ndarray) -> None:
    """Flags equal except where the reference statistic is within the tolerance of its limit."""
    near = np.abs(statistic - limit) <= RTOL * np.abs(limit) + ATOL
    bad = (compiled != reference) & ~near
    assert not bad.any(), f"{name}: {int(bad.sum())} flag(s) differ, first at {np.argwhere(bad)[0]}"


def assert_same(traces: dict[str, Trace], gens: dict[str, ResidualGenerator]) -> dict[str, int]:
    """Every output of the two implementations agrees; returns the reference's alarm counts."""
    ref, cmp_ = traces["numpy"], traces["compiled"]
    assert ref.ready == cmp_.ready, "the two implementations return residuals on different samples"
    assert gens["numpy"].counters == gens["compiled"].counters
    if not ref.samples:
        return {"mean": 0, "var": 0}
    for name in FIELDS:
        assert_close(name, cmp_.stack(name), ref.stack(name))
    mean, var = ref.stack("mean"), ref.stack("var")
    g = gens["numpy"]
    assert_flags_equal("alarm_mean", cmp_.stack("alarm_mean"), ref.stack("alarm_mean"), np.abs(mean), g.mean_limit)
    assert_flags_equal("alarm_var", cmp_.stack("alarm_var"), ref.stack("alarm_var"), var, g.var_limit)
    # the frames: the kernel's vector against the reference's frame_values (alarm entries: above)
    names = frame_names(g)
    values = [j for j, n in enumerate(names) if not n.endswith((".alarm_mean", ".alarm_var"))]
    assert_close("frame", cmp_.stack("frame")[:, values], ref.stack("frame")[:, values])
    return {"mean": int(ref.stack("alarm_mean").sum()), "var": int(ref.stack("alarm_var").sum())}


@pytest.fixture(scope="module", params=FAULTS, ids=[f[0] for f in FAULTS])
def fault_run(request):
    kind, lane, magnitude = request.param
    frames, _ = simulate_frames(scenario(kind, lane, magnitude, seed=60 + FAULTS.index(request.param)))
    gens = pair()
    return kind, gens, feed(gens, frames)


def test_compiled_equals_numpy_on_healthy_and_faulty_data(fault_run):
    kind, gens, traces = fault_run
    alarms = assert_same(traces, gens)
    assert len(traces["compiled"].samples) == SECONDS * 1000 - DESIGN.window + 1
    if kind == "healthy":
        assert alarms == {"mean": 0, "var": 0}
    elif kind in ("coil_short", "coil_break", "coil_voltage", "current_sensor", "sensor_bias", "sensor_hard"):
        assert alarms["mean"] + alarms["var"] > 0  # the flags compared are not all zero
    if kind == "sensor_hard":
        assert gens["compiled"].counters.saturated > 0


def test_kernel_frame_is_frame_values_of_its_fields(fault_run):
    """The frame the kernel wrote is exactly the definition (frame_values) applied to the sample's
    fields, and the fields have the reference's types and shapes."""
    _, gens, traces = fault_run
    names = frame_names(gens["compiled"])
    for s, r in zip(traces["compiled"].samples[::997], traces["numpy"].samples[::997]):
        fields = Sample(s.stamp_ns, s.raw, s.mean, s.var, s.alarm_mean, s.alarm_var, s.level, s.spool_offset,
                        s.spool_fit, s.coil_share, s.coil_others, s.coil_fit)
        assert fields.frame is None and s.frame is not None
        np.testing.assert_array_equal(frame_values(fields), s.frame)
        assert len(names) == s.frame.size
        for name in FIELDS + ("alarm_mean", "alarm_var"):
            a, b = getattr(s, name), getattr(r, name)
            assert a.dtype == b.dtype and a.shape == b.shape, name


@pytest.mark.parametrize("family", FAMILIES)
def test_compiled_equals_numpy_per_family(family):
    """One family at a time: no secondary levels, no nonlinear rows, or only those."""
    frames, _ = simulate_frames(scenario("coil_voltage", 2, 2.0, seed=71, seconds=3.0))
    gens = pair(families=(family,))
    traces = feed(gens, frames)
    assert_same(traces, gens)
    assert traces["compiled"].samples[0].level.size == (5 if family == "secondary" else 0)


def test_compiled_equals_numpy_through_bad_input_corrections_and_a_redesign():
    """A NaN and an inf sample, a duplicate, a backwards stamp and a 50 ms gap, a resistance
    correction (slewed), new thresholds, a re-design, a large correction (re-design advised) and a
    reset, mid-stream: both implementations agree on every sample and every counter."""
    frames, _ = simulate_frames(scenario("coil_short", 2, 0.3, seed=72, seconds=4.0))
    frames[500, MEASUREMENT_INDEX["i2"]] = math.nan
    frames[501, MEASUREMENT_INDEX["yS3"]] = math.inf
    frames[2600, MEASUREMENT_INDEX["U1"]] = math.nan  # while the resistance correction is active
    stamps = [k * 1_000_000 for k in range(len(frames))]
    stamps[900] = stamps[899]  # duplicate
    stamps[901] = stamps[850]  # backwards
    stamps[1000:] = [s + 50_000_000 for s in stamps[1000:]]  # a 50 ms gap
    p = DDV.default()
    p[DDV.idx("coil_resistance_2")] *= 0.7
    redesigned = design(p)
    r0 = DESIGN.parameters[:4]
    advised = {}
    events = {
        1200: lambda g: advised.setdefault(("small", g.options.implementation), g.set_resistances(1.03 * r0)),
        1500: lambda g: g.set_thresholds({n: t for n, t in THRESHOLDS.items() if n.startswith("primary.")}),
        2000: lambda g: g.request_redesign(redesigned),
        2500: lambda g: advised.setdefault(("large", g.options.implementation),
                                           g.set_resistances(redesigned.parameters[:4] * [1.0, 0.6, 1.0, 1.0])),
        3500: lambda g: g.reset(),
    }
    gens = pair()
    traces = feed(gens, frames, events, stamps)
    assert_same(traces, gens)
    c = gens["compiled"].counters
    # gaps: the 50 ms one, and the holes the rejected samples (500-501, 2600) and the dropped stamps leave
    assert (c.rejected_nonfinite, c.dropped_stamps, c.gaps, c.redesigns) == (3, 2, 4, 1)
    assert advised == {("small", "numpy"): False, ("small", "compiled"): False,
                       ("large", "numpy"): True, ("large", "compiled"): True}
    assert gens["compiled"].design is redesigned
    np.testing.assert_allclose(gens["compiled"]._r_delta, gens["numpy"]._r_delta, rtol=0, atol=0)
    assert np.any(gens["compiled"]._r_delta != 0.0)


def test_inputs_of_other_types_take_the_compiled_signature():
    """Lists, float32, read-only and strided frames are converted to the one signature warm()
    compiles (float64, C-contiguous, writeable), and give the same residuals."""
    kernels.warm()
    frames, _ = simulate_frames(scenario("healthy", 0, 0.0, seed=73, seconds=0.05))
    frames = frames.astype(np.float32).astype(np.float64)  # so that the float32 frames hold the same values
    ref = ResidualGenerator(DESIGN)
    expected = [ref.process(k * 1_000_000, MEASUREMENT_CHANNELS, f) for k, f in enumerate(frames)]
    wide = np.repeat(frames, 2, axis=1)[:, ::2]  # rows are strided views
    ro = frames.copy()
    ro.flags.writeable = False
    variants = [list(frames[k]) if k % 4 == 0 else frames[k].astype(np.float32) if k % 4 == 1
                else ro[k] if k % 4 == 2 else wide[k] for k in range(len(frames))]
    gen = ResidualGenerator(DESIGN)
    got = [gen.process(k * 1_000_000, MEASUREMENT_CHANNELS, v) for k, v in enumerate(variants)]
    assert [s is None for s in got] == [e is None for e in expected]
    for s, e in zip(got, expected):
        if s is not None:
            np.testing.assert_array_equal(s.frame, e.frame)
    assert len(kernels.process_sample.signatures) == 1, kernels.process_sample.signatures


def test_implementation_option_is_checked():
    with pytest.raises(ValueError, match=r"implementation: must be one of compiled, numpy"):
        GeneratorOptions(implementation="fortran")
    o = GeneratorOptions()
    assert o.implementation == "compiled"
    o.implementation = "numba"
    with pytest.raises(ValueError, match="implementation"):
        ResidualGenerator(DESIGN, options=o)


def test_malformed_frames_are_refused_with_a_value_error():
    """The kernel does not index past a frame: too few values, or not one vector, are refused."""
    frames, _ = simulate_frames(scenario("healthy", 0, 0.0, seed=74, seconds=0.01))
    gen = ResidualGenerator(DESIGN)
    gen.process(0, MEASUREMENT_CHANNELS, frames[0])
    with pytest.raises(ValueError, match="values for"):
        gen.process(1_000_000, MEASUREMENT_CHANNELS, frames[1][:5])
    with pytest.raises(ValueError, match="one vector"):
        gen.process(1_000_000, MEASUREMENT_CHANNELS, frames[1:3])
    assert gen.process(1_000_000, MEASUREMENT_CHANNELS, frames[1]) is None and gen.counters.accepted == 2


@pytest.mark.parametrize("kind, lane, magnitude", [("healthy", 0, 0.0), ("coil_voltage", 1, 5.0),
                                                   ("sensor_hard", 2, 10.0)])
def test_compiled_equals_numpy_through_fast_transients(kind, lane, magnitude):
    """5 mm ram steps every second (each a 28 V coil voltage jump and the spool at 0.2 m/s), a 5 V
    coil voltage jump, an LVDT jumping to +10 V: both implementations hold the statistics on the
    same samples (the transient counter is compared with the others) and agree on every output."""
    sc = scenario(kind, lane, magnitude, seed=76, seconds=4.0)
    sc["profile"] = {"type": "step", "amplitude": 0.005, "period": 1.0}
    frames, _ = simulate_frames(sc)
    gens = pair()
    assert_same(feed(gens, frames), gens)
    assert gens["compiled"].counters.transient > 100
