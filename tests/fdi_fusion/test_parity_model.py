"""The adaptive coupling's parity model (paper section 5) while decisions stand: a decision on
the valve, a cylinder or a spool sensor does not stop it (a frozen model had turned the heating
of healthy coils into coil_voltage decisions minutes after an unrelated decision, issue 12); a
decided coil or current sensor does."""

from __future__ import annotations

from fdi_fusion.fusion import Decision, FusionCore

PERIOD = 0.02  # s: ekf_node's estimate frames at 50 Hz


def _core_after(frame: dict[str, float], seconds: float, resistances: list[float]) -> tuple[FusionCore, float]:
    """A core fed DDV frames of a converged, excited filter with these coil resistances."""
    core = FusionCore()
    d = dict(frame)
    for j, r in enumerate(resistances, start=1):
        d[f"coil_resistance_{j}"], d[f"coil_resistance_{j}.support"] = r, 1.0
    t = 0.0
    for k in range(round(seconds / PERIOD)):
        d["accepted"] = float(20 * (k + 1))
        t = k * PERIOD
        core.update_ekf("ddv", t, list(d), list(d.values()))
    return core, t


def _decide(core: FusionCore, component: str, fault_class: str) -> None:
    core.decisions[component] = Decision(component, fault_class, 1.0, "", 0.8, 1.0, 1.0, "ekf", "ekf only", ())


def _resistances(model: tuple[list[str], list[float]] | None) -> list[float]:
    assert model is not None
    names, values = model
    assert names == [f"ddv.coil_resistance_{j}" for j in range(1, 5)]
    return values


def test_the_model_follows_the_ekf_resistances(ddv_frame):
    core, t = _core_after(ddv_frame, 2.0, [10.4, 10.3, 10.0, 10.0])
    assert _resistances(core.parity_model(t)) == [10.4, 10.3, 10.0, 10.0]


def test_a_cylinder_decision_does_not_freeze_the_coils(ddv_frame):
    core, t = _core_after(ddv_frame, 2.0, [10.4, 10.3, 10.0, 10.0])
    _decide(core, "cylinder1", "inner_leakage")
    assert _resistances(core.parity_model(t)) == [10.4, 10.3, 10.0, 10.0]


def test_a_decided_coil_or_current_sensor_stops_the_model(ddv_frame):
    """The DDV filter is pulled by a coil's or current sensor's fault on all its lanes: a coil
    voltage fault's size drifted from 2.0 to 2.9 V in 3 s while the other lanes followed it."""
    for component, fault_class in (("coil1", "coil_voltage"), ("current_sensor3", "current_sensor_fault")):
        core, t = _core_after(ddv_frame, 2.0, [10.2, 10.0, 10.0, 10.0])
        assert _resistances(core.parity_model(t)) == [10.2, 10.0, 10.0, 10.0]
        _decide(core, component, fault_class)
        assert core.parity_model(t + 1.0) is None


def test_no_model_when_a_lane_leaves_the_band(ddv_frame):
    core, t = _core_after(ddv_frame, 2.0, [10.0, 10.0, 10.0, 10.0])
    d = dict(ddv_frame)
    d["coil_resistance_4"], d["accepted"] = 16.0, 1e6  # lane 4 out of its healthy band, not yet decided
    core.update_ekf("ddv", t + PERIOD, list(d), list(d.values()))
    assert "coil4" not in core.decisions and core.parity_model(t + 1.0) is None
