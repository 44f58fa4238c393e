"""The decision stage's input contract (fdi_fusion.input_check): residual and estimate frames that
would crash or poison the decision core are refused with a reason and counted; between the
frames of a fault run, thousands of them change no decision; our own cores' frames always pass."""

import math

import numpy as np
import pytest

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion import settings
from fdi_fusion.fusion import FusionCore
from fdi_fusion.input_check import ABSURD, InputCheck
from fdi_fusion.pipeline import Pipeline

MS = 1_000_000
PAIR = ("primary.u_independent.alarm_mean", "primary.u_independent.alarm_var")


def refused(check: InputCheck, stream: str, *frame) -> str:
    ok = check.residual(*frame) if stream == "residual" else check.estimate(*frame)
    assert not ok, frame
    return check.last_reason


def test_residual_frames_that_break_the_contract_are_refused_with_the_reason():
    c = InputCheck()
    assert c.residual(PAIR + ("spool_offset.1", "secondary.f_R.level"), np.array([0.0, 1.0, 0.3, -92.0]))
    assert "alarm_mean without primary.u_independent.alarm_var" in refused(
        c, "residual", PAIR[:1], np.array([1.0]))  # the KeyError of the evidence before this check
    assert "alarm_var = 2" in refused(c, "residual", PAIR, np.array([0.0, 2.0]))
    assert "secondary.f_R.level = nan" in refused(c, "residual", PAIR + ("secondary.f_R.level",),
                                                  np.array([0.0, 0.0, math.nan]))
    assert "spool_offset.2 = 2.9e+298" in refused(c, "residual", PAIR + ("spool_offset.2",),
                                                  np.array([0.0, 0.0, 2.9e298]))
    assert "spool_offset.3 = 30" in refused(c, "residual", ("spool_offset.3",), np.array([30.0]))
    assert "'spool_offset.1' appears more than once" in refused(
        c, "residual", ("spool_offset.1", "spool_offset.1"), np.array([0.0, 0.0]))
    assert "3 values for 2 channel names" in refused(c, "residual", PAIR, np.zeros(3))
    assert c.rejected["residual"] == {"malformed": 2, "duplicate_names": 1, "non_finite": 1, "out_of_range": 3}
    assert c.refused == 7 and c.rejected["estimate"] == dict.fromkeys(c.rejected["estimate"], 0)


def test_estimate_frames_that_break_the_contract_are_refused_and_not_yet_passes():
    c = InputCheck()
    names = ("coil_resistance_1", "coil_resistance_1.sd", "coil_resistance_1.support", "nis_window_mean", "pA")
    assert c.estimate("ddv", names, [8.0, 0.01, 0.9, math.nan, 1e7])  # NaN: the window's "not yet"
    # the EKF clamps its parameters to the spec's range: beyond it, the frame is not the EKF's
    assert "coil_resistance_1 = 1e+300 outside" in refused(c, "estimate", "ddv", names,
                                                          [1e300, 0.01, 0.9, 2.0, 1e7])
    assert "coil_resistance_1 = -1 outside" in refused(c, "estimate", "ddv", names, [-1.0, 0.01, 0.9, 2.0, 1e7])
    assert "coil_resistance_1.sd = -0.01" in refused(c, "estimate", "ddv", names, [8.0, -0.01, 0.9, 2.0, 1e7])
    assert "support = 1.5" in refused(c, "estimate", "ddv", names, [8.0, 0.01, 1.5, 2.0, 1e7])
    assert "nis_window_mean = inf" in refused(c, "estimate", "ddv", names, [8.0, 0.01, 0.9, math.inf, 1e7])
    assert "pA = 3.9e+307" in refused(c, "estimate", "ddv", names, [8.0, 0.01, 0.9, 2.0, 3.9e307])
    assert "inner_leakage = 1" in refused(c, "estimate", "cyl1", ("inner_leakage",), [1.0])  # > 1e-9 m^3/(s Pa)
    assert "unknown filter 'cyl3'" in refused(c, "estimate", "cyl3", ("pA",), [1e7])
    assert c.rejected["estimate"] == {"malformed": 1, "duplicate_names": 0, "non_finite": 1, "out_of_range": 6}
    assert c.summary() == "1 estimate malformed, 1 estimate non finite, 6 estimate out of range"


def capture(mapping: dict) -> tuple[Pipeline, list, list]:
    """A pipeline run of ``mapping`` and the residual and estimate frames its coupling core took."""
    sc = from_mapping(mapping)
    sim = Simulator(sc)
    pipe = Pipeline()
    stream: list = []
    residual_frame, ekf_frame = pipe.coupling.residual_frame, pipe.coupling.ekf_frame

    def on_residual(stamp, names, values):
        stream.append(("residual", stamp, tuple(names), np.array(values, dtype=float)))
        return residual_frame(stamp, names, values)

    def on_estimate(name, stamp, names, values):
        stream.append(("estimate", name, stamp, tuple(names), np.array(values, dtype=float)))
        return ekf_frame(name, stamp, names, values)

    pipe.coupling.residual_frame, pipe.coupling.ekf_frame = on_residual, on_estimate
    for k in range(sc.samples):
        pipe.feed(k * MS, MEASUREMENT_CHANNELS, sim.step())
    pipe.finish()
    return pipe, stream, [d for d in pipe.core.decisions.items()]


def hostile(rng: np.random.Generator, frame: tuple) -> tuple:
    """A frame like ``frame`` that breaks the contract in one of seven ways."""
    names, values = list(frame[-2]), frame[-1].copy()
    k = int(rng.integers(len(names)))
    kind = int(rng.integers(6))
    if kind == 0:
        values[k] = rng.choice([math.inf, -math.inf] if frame[0] == "estimate" else [math.nan, math.inf])
    elif kind == 1:
        values[k] = rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(12.5, 308)
    elif kind == 2:
        names[k] = names[(k + 1) % len(names)]
    elif kind == 3:
        values = values[:k]
    elif kind == 4:  # an alarm flag without its partner, or a parameter beyond its range
        if frame[0] == "residual":
            drop = next(j for j, n in enumerate(names) if n.endswith(".alarm_var"))
            del names[drop]
            values = np.delete(values, drop)
        else:
            j = names.index("coil_resistance_1" if frame[1] == "ddv" else "inner_leakage")
            values[j] = -1.0
    else:  # a level or a flag beyond its range
        j = next(j for j, n in enumerate(names) if n.endswith((".alarm_mean", ".support")))
        values[j] = 1.0 + rng.uniform(0.1, 10.0)
    return (*frame[:-2], tuple(names), values)


def replay(stream: list, rng: np.random.Generator | None = None) -> tuple[FusionCore, InputCheck, int]:
    """The frames through the input contract into a new coupling core, as fusion_node takes them;
    with ``rng``, a hostile frame after each."""
    g = settings.graph_settings()
    core = FusionCore(settings.fusion_options(g.fusion))
    coupling = settings.coupling(core, g.fusion, clock=lambda: 0.0)
    check, sent = InputCheck(), 0
    frames = stream
    if rng is not None:
        frames = [f for good in stream for f in (good, hostile(rng, good))]
        sent = len(stream)
    for f in frames:
        if f[0] == "residual" and check.residual(f[2], f[3]):
            coupling.residual_frame(*f[1:])
        elif f[0] == "estimate" and check.estimate(f[1], f[3], f[4]):
            coupling.ekf_frame(*f[1:])
    coupling.finish()
    return core, check, sent


@pytest.fixture(scope="module")
def fault_run():
    return capture({"name": "contract", "duration": 9.0, "seed": 5,
                    "profile": {"type": "pilot", "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5},
                    "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 2.0, "duration": 2.0},
                               {"kind": "coil_short", "lane": 2, "magnitude": 0.5, "onset": 6.0}]})


def decided(core: FusionCore) -> dict:
    return {c: (d.fault_class, d.isolated_at, d.classified_at, d.magnitude) for c, d in core.decisions.items()}


def test_hostile_frames_between_a_fault_runs_frames_change_no_decision(fault_run):
    pipe, stream, _ = fault_run
    clean, check, _ = replay(stream)
    assert check.refused == 0 and decided(clean) == decided(pipe.core)  # the replay is the pipeline's run
    assert {"spool_sensor1", "coil2"} <= set(decided(clean))
    mixed, check, sent = replay(stream, np.random.default_rng(17))
    assert sent > 9000 and check.refused == sent  # every hostile frame refused, and counted
    assert all(n > 100 for kinds in check.rejected.values() for k, n in kinds.items() if k != "duplicate_names")
    assert decided(mixed) == decided(clean)
    assert all(abs(d.magnitude) < ABSURD for d in mixed.decisions.values())


@pytest.mark.parametrize("faults", [
    [{"kind": "coil_break", "lane": 3, "onset": 2.0}],
    [{"kind": "sensor_hard", "lane": 2, "magnitude": -10.0, "onset": 2.0}],
    [{"kind": "spool_sensor", "lane": 4, "magnitude": 0.002, "onset": 2.0}],
    [{"kind": "current_sensor", "lane": 1, "magnitude": 5.0, "onset": 2.0},
     {"kind": "inner_leakage", "lane": 2, "magnitude": 10000.0, "onset": 3.0}],
], ids=["coil_break", "lvdt_hard_-10V", "spool_sensor_2mm", "current_5A_and_leak_x1e4"])
def test_our_own_cores_frames_pass_at_the_extremes_of_the_fault_model(fault_run, faults):
    """No false refusal: the largest faults of actuator_sim.faults, through the whole pipeline."""
    pipe, _, _ = capture({"name": "extremes", "duration": 5.0, "seed": 9, "faults": faults})
    assert pipe.input_check.refused == 0, pipe.input_check.last_reason
    assert fault_run[0].input_check.refused == 0
    assert pipe.core.decisions  # the fault was decided: these frames carried it
