"""Event-driven decisions (the default) against the always-step reference, decision by decision.

Each scenario is simulated once through the per-sample pipeline; the calls its fusion core gets
(residual frames, estimate frames, gating, parity model) are recorded and replayed into two fresh
cores, ``event_driven=True`` and ``event_driven=False``. After every call the decisions (every
field, the signature row too), the symptoms (state, times, values, confirmation state), the levels
and the coupling outputs must be identical; the pipeline's own core must end where both do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np
import pytest

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.parameters import DDV
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion.evidence import Evidence
from fdi_fusion.fusion import Decision, FusionCore, FusionOptions
from fdi_fusion.pipeline import Pipeline
from fdi_fusion.symptoms import lvdt_bias

PILOT = {"type": "pilot", "amplitude": 0.01}


@dataclass
class Recording:
    parity_names: list[str] = field(default_factory=list)
    calls: list[tuple] = field(default_factory=list)  # ("p", t, values) | ("e", filter, t, names, values) | ...
    core: FusionCore | None = None  # the pipeline's own (event-driven) core at the end


def record(scenario: dict) -> Recording:
    """Run ``scenario`` through the pipeline and record every call its fusion core gets."""
    sc = from_mapping(scenario)
    sim, pipe = Simulator(sc), Pipeline()
    core, rec = pipe.core, Recording()
    rec.core = core
    parity, ekf, gating, model = core.update_parity, core.update_ekf, core.gating_update, core.parity_model

    def on_parity(t, names, values):
        if not rec.parity_names:
            rec.parity_names = list(names)
        rec.calls.append(("p", t, np.array(values, dtype=float)))
        parity(t, names, values)

    def on_ekf(name, t, names, values):
        rec.calls.append(("e", name, t, list(names), np.array(values, dtype=float)))
        ekf(name, t, names, values)

    def on_gating(apply_t):
        rec.calls.append(("g", apply_t))
        return gating(apply_t)

    def on_model(t):
        rec.calls.append(("m", t))
        return model(t)

    core.update_parity, core.update_ekf, core.gating_update, core.parity_model = on_parity, on_ekf, on_gating, on_model
    for k in range(sc.samples):
        pipe.feed(round(k * 1e9 / sc.rate), MEASUREMENT_CHANNELS, sim.step())
    pipe.finish()
    return rec


def _same(a, b) -> bool:
    """Equal and of the same type (a magnitude stays a numpy or a Python float), NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float):
        return type(a) is type(b) and (a == b or (math.isnan(a) and math.isnan(b)))
    return a == b


def decision_fields(d: Decision) -> tuple:
    return tuple((f.name, getattr(d, f.name)) for f in fields(d))


def assert_same_decisions(a: FusionCore, b: FusionCore, where: str) -> None:
    assert list(a.decisions) == list(b.decisions), where
    for comp, da in a.decisions.items():
        for (name, va), (_, vb) in zip(decision_fields(da), decision_fields(b.decisions[comp])):
            assert _same(va, vb), f"{where}: {comp}.{name}: {va!r} != {vb!r}"


def symptom_state(ev: Evidence) -> list[tuple]:
    return [(n, s.active, s.since, repr(s.value), s.confirm.state, s.confirm.since, s.confirm.first_seen)
            for n, s in ev.symptoms.items()]


def assert_same_evidence(a: Evidence, b: Evidence, where: str) -> None:
    assert set(a.active()) == set(b.active()), where
    assert symptom_state(a) == symptom_state(b), where
    assert {k: repr(v) for k, v in a.levels.items()} == {k: repr(v) for k, v in b.levels.items()}, where


def replay(rec: Recording, scheme: str = "adaptive", **options) -> tuple[FusionCore, FusionCore]:
    """Feed the recorded calls to an event-driven and an always-step core, comparing after each."""
    fast = FusionCore(FusionOptions(scheme=scheme, **options))
    ref = FusionCore(FusionOptions(scheme=scheme, event_driven=False, **options))
    names = rec.parity_names
    for k, call in enumerate(rec.calls):
        where = f"call {k} {call[0]} {call[1:3] if call[0] == 'e' else call[1:2]}"
        kind = call[0]
        if kind == "g":
            assert fast.gating_update(call[1]) == ref.gating_update(call[1]), where
            continue
        if kind == "m":
            assert fast.parity_model(call[1]) == ref.parity_model(call[1]), where
            continue
        for core in (fast, ref):
            if kind == "p":
                core.update_parity(call[1], names, call[2])
            else:
                core.update_ekf(call[1], call[2], call[3], call[4])
        # the set the event-driven core decides on is the one the reference filters afresh
        t = call[1] if kind == "p" else call[2]
        assert fast._active == ref._derived(ref._filtered(t)), where
        assert_same_decisions(fast, ref, where)
        assert fast.t == ref.t and fast._candidates == ref._candidates, where  # rows compared by value
        assert_same_evidence(fast.evidence, ref.evidence, where)
    assert_same_evidence(fast.evidence, ref.evidence, "end")
    assert fast.stale() == ref.stale()
    return fast, ref


_RECORDINGS: dict[str, Recording] = {}


def recording(label: str, scenario: dict) -> Recording:
    """One simulation per scenario for the whole module (several schemes replay it)."""
    if label not in _RECORDINGS:
        _RECORDINGS[label] = record(scenario)
    return _RECORDINGS[label]


def fault(kind: str, lane: int, magnitude: float, duration: float = 3.0, onset: float = 1.5) -> dict:
    return {"duration": duration, "seed": 9, "profile": PILOT,
            "faults": [{"kind": kind, "lane": lane, "magnitude": magnitude, "onset": onset}]}


# every fault class of the offline harness (tools/fusion_report CASES) and the component decided;
# short runs (the EKF-only plant faults start earlier and last longer: they are decided late)
CASES = {
    "sensor_bias": (fault("sensor_bias", 1, 0.5), "spool_sensor1"),
    "spool_sensor": (fault("spool_sensor", 3, 5e-5), "spool_sensor3"),
    "sensor_scale": (fault("sensor_scale", 2, 0.1), "spool_sensor2"),
    "coil_short": (fault("coil_short", 2, 0.5), "coil2"),
    "coil_break": (fault("coil_break", 3, 1.0), "coil3"),
    "coil_voltage": (fault("coil_voltage", 1, 2.0), "coil1"),
    "current_sensor": (fault("current_sensor", 2, 0.1), "current_sensor2"),
    "valve_friction": (fault("valve_friction", 0, 3.0), "valve"),
    "inner_leakage": (fault("inner_leakage", 1, 10.0, duration=4.5), "cylinder1"),
    "sensor_hard": (fault("sensor_hard", 4, 0.0), "spool_sensor4"),
    "coil_resistance": (fault("coil_resistance", 4, 0.5), "coil4"),
    "damping": (fault("damping", 0, 3.0, duration=7.5, onset=0.5), "valve"),
    "edge_wear": (fault("edge_wear", 2, 2.0e-5, duration=7.0, onset=0.5), "cylinder2"),
}


@pytest.mark.parametrize("kind", list(CASES))
def test_event_driven_decisions_equal_the_always_step_reference(kind):
    scenario, component = CASES[kind]
    rec = recording(kind, scenario)
    fast, ref = replay(rec)
    assert component in fast.decisions  # the run does decide: the comparison covers a decision
    assert_same_decisions(fast, rec.core, "pipeline core")


def test_healthy_run_is_equal_and_undecided():
    rec = recording("healthy", {"duration": 4.0, "seed": 12, "profile": PILOT})
    fast, _ = replay(rec)
    assert fast.decisions == {} and rec.core.decisions == {}


def test_two_faults_with_gating_and_the_ekf_blackout_are_equal():
    """Valve edge wear of system 2 and an LVDT bias (gated out of the EKF: a 3 s blackout of the
    DDV filter's symptoms, which ends inside the run); a coil short on lane 3 meanwhile is held
    back by the single-fault rule of the DDV (the EKF is pulled by the fault already decided)."""
    sc = {"duration": 7.0, "seed": 9, "profile": PILOT,
          "faults": [{"kind": "edge_wear", "lane": 2, "magnitude": 2.0e-5, "onset": 0.5},
                     {"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 1.0},
                     {"kind": "coil_short", "lane": 3, "magnitude": 0.5, "onset": 2.5}]}
    rec = recording("two_faults", sc)
    fast, _ = replay(rec)
    assert {"spool_sensor1", "cylinder2"} <= set(fast.decisions)
    assert fast._ekf_blackout_until < fast.t  # the blackout started and expired inside the run
    assert_same_decisions(fast, rec.core, "pipeline core")


@pytest.mark.parametrize("scheme", ["none", "comparison"])
@pytest.mark.parametrize("kind", ["sensor_hard", "coil_voltage", "valve_friction"])
def test_other_coupling_schemes_are_equal_on_the_same_frames(kind, scheme):
    scenario, component = CASES[kind]
    fast, _ = replay(recording(kind, scenario), scheme)
    assert component in fast.decisions


@pytest.mark.parametrize("kind", ["sensor_bias", "sensor_scale"])
def test_gating_without_a_blackout_is_equal(kind):
    """The sensor fault streams with ekf_settle 0: the gating without the blackout (whose start
    also rebuilds the active set)."""
    scenario, component = CASES[kind]
    fast, _ = replay(recording(kind, scenario), ekf_settle=0.0)
    assert component in fast.decisions and fast._gated_lanes


def _ddv_frame(bias_1: float) -> tuple[list[str], np.ndarray]:
    """A DDV estimate frame: every parameter nominal and well supported, LVDT 1 biased."""
    p = DDV.default()
    names, values = ["excitation", "parameter_updates", "nis", "nis_window_mean"], [1.0, 1.0, 1.0, 1.0]
    for n in DDV.names:
        names += [n, f"{n}.sd", f"{n}.support"]
        values += [bias_1 if n == "sensor_bias_1" else float(p[DDV.idx(n)]), 1e-4, 1.0]
    return names, np.array(values)


def test_a_gated_sensor_leaves_the_set_at_once():
    """An LVDT 1 bias from the EKF and lane 1's offset against the others is decided, then gated
    out of the EKF with no blackout (ekf_settle 0): its EKF symptom leaves the active set at the
    gating, not at the next symptom change."""
    rec = Recording(parity_names=[f"spool_offset.{j}" for j in range(1, 5)])
    for k in range(150):  # 3 s of 50 Hz estimate frames, the gating after each (as the pipeline)
        offsets = np.array([0.5 + 1e-3 * k, 0.0, 0.0, 0.0])
        rec.calls += [("p", 0.02 * k, offsets), ("e", "ddv", 0.02 * k, *_ddv_frame(0.5 + 1e-3 * k)),
                      ("g", 0.02 * k)]
    fast, _ = replay(rec, ekf_settle=0.0)
    assert "spool_sensor1" in fast.decisions and fast._gated_lanes == {1}
    assert lvdt_bias(1) in fast.evidence.active() and lvdt_bias(1) not in fast._active


def _frame(names: list[str], on: set[str], levels: dict[str, float]) -> list[float]:
    return [1.0 if n in on else levels.get(n, 0.0) for n in names]


def test_latching_reset_and_a_changing_column_layout_are_equal():
    """Synthetic residual frames: a spool sensor 3 pattern that comes and goes, a reset while it is
    latched, and a frame layout that drops the secondary levels (the kept levels stay)."""
    alarms = ["nonlinear.u_independent", "nonlinear.yi_independent"] + [f"set_of_models.lane{j}" for j in (1, 2, 4)]
    full = [f"{a}.alarm_{s}" for a in alarms for s in ("mean", "var")] + ["set_of_models.lane3.alarm_mean",
                                                                          "set_of_models.lane3.alarm_var"]
    full += [f"secondary.{f}.level" for f in ("f_R", "f_d", "f_u", "f_yi", "f_yx")]
    full += [f"spool_offset.{j}" for j in range(1, 5)]
    short = full[:12] + [f"spool_offset.{j}" for j in range(1, 5)]
    on = {n for n in full if "lane3" not in n and "alarm" in n}
    fast, ref = FusionCore(FusionOptions(scheme="comparison")), FusionCore(FusionOptions(scheme="comparison",
                                                                                          event_driven=False))
    for k in range(3000):
        t = k * 1e-3
        names = full if k < 1500 else short
        active = on if (k // 400) % 2 == 0 else set()
        values = _frame(names, active, {"spool_offset.3": 0.4 + 1e-4 * k, "secondary.f_yx.level": 0.01 * k})
        for core in (fast, ref):
            core.update_parity(t, names, values)
            if k == 1000:
                core.reset()
        assert_same_decisions(fast, ref, f"frame {k}")
        assert_same_evidence(fast.evidence, ref.evidence, f"frame {k}")
    assert "spool_sensor3" in fast.decisions


def test_empty_frames_and_stale_sources_are_equal():
    fast, ref = FusionCore(), FusionCore(FusionOptions(event_driven=False))
    for core in (fast, ref):
        core.update_parity(0.0, [], [])
        core.update_parity(5.0, [], [])
    assert fast.stale(7.0) == ref.stale(7.0) == ["parity"]
    assert fast.decisions == ref.decisions == {}
