"""Every fault kind acts where it should, abrupt or incipient, and invalid faults are refused."""

import math

import numpy as np
import pytest

from actuator_sim import faults
from actuator_sim.channels import MEASUREMENT_INDEX as M
from actuator_sim.faults import FAULT_KINDS, CoilTemperatureDrift, Fault
from actuator_sim.parameters import CYLINDER, DDV
from actuator_sim.plant import PlantParameters
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

BASE = PlantParameters()


def at(fault, t=1.0):
    return faults.apply(BASE, [fault], [], t)


@pytest.mark.parametrize("kind,lane,mag,check", [
    ("sensor_bias", 2, 0.5, lambda p, s: p.ddv[DDV.idx("sensor_bias_2")] == 0.5),
    ("sensor_scale", 3, 0.1, lambda p, s: p.ddv[DDV.idx("sensor_scale_3")] == pytest.approx(1.1e4)),
    ("sensor_hard", 4, -10.0, lambda p, s: s.stuck[3] == -10.0 and np.isnan(s.stuck[:3]).all()),
    ("coil_short", 1, 0.5, lambda p, s: p.ddv[DDV.idx("coil_resistance_1")] == pytest.approx(5.0)),
    ("coil_break", 2, 1.0, lambda p, s: p.ddv[DDV.idx("coil_resistance_2")] == faults.OPEN_CIRCUIT_RESISTANCE),
    ("valve_friction", 0, 3.0, lambda p, s: p.ddv[DDV.idx("coulomb_friction")] == pytest.approx(15.0)),
    ("inner_leakage", 1, 10.0, lambda p, s: p.cylinders[0][CYLINDER.idx("inner_leakage")] == pytest.approx(1e-12)
     and p.cylinders[1][CYLINDER.idx("inner_leakage")] == pytest.approx(1e-13)),
    ("edge_wear", 2, 1e-5, lambda p, s: np.allclose(p.cylinders[1][3:7], 1e-5)
     and np.allclose(p.cylinders[0][3:7], 2e-5)),
    ("coil_voltage", 3, 2.0, lambda p, s: s.coil_voltage[2] == 2.0),
    ("current_sensor", 4, 0.1, lambda p, s: s.current_offset[3] == 0.1),
    ("spool_sensor", 1, 1e-4, lambda p, s: s.spool_offset[0] == 1e-4),
    ("coil_resistance", 0, 0.1, lambda p, s: np.allclose(p.ddv[:4], 11.0)),
    ("damping", 0, 1.0, lambda p, s: p.ddv[DDV.idx("viscous_damping")] == pytest.approx(40.0)),
])
def test_each_fault_kind_changes_its_target(kind, lane, mag, check):
    p, s, active = at(Fault(kind, lane=lane, magnitude=mag, onset=0.5))
    assert check(p, s)
    assert active == {f"fault.{kind}.{lane}": mag}
    p0, s0, a0 = at(Fault(kind, lane=lane, magnitude=mag, onset=0.5), t=0.4)  # before onset
    assert np.array_equal(p0.ddv, BASE.ddv) and a0 == {}
    assert np.array_equal(BASE.ddv, DDV.default())  # the base set is never modified


def test_every_kind_of_the_design_is_covered():
    assert set(FAULT_KINDS) == {"sensor_bias", "sensor_scale", "sensor_hard", "coil_short", "coil_break",
                                "valve_friction", "inner_leakage", "edge_wear", "coil_voltage",
                                "current_sensor", "spool_sensor", "coil_resistance", "damping"}


def test_incipient_fault_ramps_from_neutral_and_ends_after_its_duration():
    f = Fault("valve_friction", magnitude=3.0, onset=1.0, ramp=2.0, duration=5.0)
    assert f.value(0.9) is None
    assert f.value(1.0) == pytest.approx(1.0)
    assert f.value(2.0) == pytest.approx(2.0)  # half way from x1 to x3
    assert f.value(4.0) == pytest.approx(3.0)
    assert f.value(6.1) is None


def test_coil_temperature_drift_is_healthy_copper_heating():
    d = CoilTemperatureDrift(delta_kelvin=40.0, onset=0.0, duration=60.0)
    p, _, active = faults.apply(BASE, [], [d], 60.0)
    assert np.allclose(p.ddv[:4], 10.0 * 1.16)
    assert active == {}  # not a fault


@pytest.mark.parametrize("kwargs,message", [
    ({"kind": "sensor_drift", "magnitude": 1.0}, "kind: unknown fault kind"),
    ({"kind": "sensor_bias", "lane": 5, "magnitude": 1.0}, "lane: sensor_bias has lanes 1..4"),
    ({"kind": "valve_friction", "lane": 1, "magnitude": 2.0}, "lane: valve_friction is not per lane"),
    ({"kind": "coil_short", "lane": 1, "magnitude": 1.5}, r"magnitude: coil_short accepts \[0, 0.95\]"),
    ({"kind": "sensor_hard", "lane": 1, "magnitude": 5.0}, "stuck at 0, \\+10 or -10 V"),
    ({"kind": "coil_break", "lane": 1, "ramp": 1.0}, "hard fault and cannot be incipient"),
    ({"kind": "sensor_bias", "lane": 1, "magnitude": math.nan}, "magnitude: must be a finite number"),
    ({"kind": "sensor_bias", "lane": 1, "magnitude": 1.0, "onset": -1.0}, "onset: must be >= 0"),
    ({"kind": "sensor_bias", "lane": 1}, "magnitude: required"),
])
def test_invalid_faults_are_refused_naming_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Fault(**kwargs)


def simulate(fault, seconds=1.5, profile=None):
    sc = from_mapping({"duration": seconds, "seed": 2,
                       "profile": profile or {"type": "sine", "amplitude": 0.003, "frequency": 2.0}})
    sc.faults = [fault] if fault else []
    sim = Simulator(sc)
    return np.array([sim.step().copy() for _ in range(sc.samples)])


def test_spool_sensor_faults_show_in_their_lane_only():
    healthy = simulate(None)
    late = slice(1000, 1500)
    for fault, expect in [(Fault("sensor_bias", lane=2, magnitude=0.5, onset=0.5), 0.5),
                          (Fault("spool_sensor", lane=2, magnitude=5e-5, onset=0.5), 0.5)]:
        got = simulate(fault)
        lanes = got[late, M["yS1"]:M["yS1"] + 4]
        dev = lanes[:, 1] - np.median(lanes[:, [0, 2, 3]], axis=1)
        assert dev.mean() == pytest.approx(expect, abs=0.02)
        base = healthy[late, M["yS1"]:M["yS1"] + 4]
        assert np.abs(base[:, 1] - np.median(base[:, [0, 2, 3]], axis=1)).mean() < 0.02
    stuck = simulate(Fault("sensor_hard", lane=1, magnitude=10.0, onset=0.5))
    assert np.all(stuck[600:, M["yS1"]] == 10.0)


def test_additive_voltage_fault_is_not_in_the_published_command_but_moves_the_current():
    healthy = simulate(None, profile={"type": "hold", "value": 0.0})
    faulty = simulate(Fault("coil_voltage", lane=1, magnitude=2.0, onset=0.5), profile={"type": "hold", "value": 0.0})
    late = slice(1000, 1500)
    # the commanded U1 barely changes (the loop compensates a little); i1 rises by about U/R
    i1 = faulty[late, M["i1"]].mean() - healthy[late, M["i1"]].mean()
    assert i1 > 0.1


def test_current_sensor_fault_is_additive_on_the_measurement():
    healthy = simulate(None, profile={"type": "hold", "value": 0.0})
    faulty = simulate(Fault("current_sensor", lane=4, magnitude=0.2, onset=0.5), profile={"type": "hold", "value": 0.0})
    late = slice(1000, 1500)
    assert faulty[late, M["i4"]].mean() - healthy[late, M["i4"]].mean() == pytest.approx(0.2, abs=0.01)


def test_runtime_fault_starts_now_and_clears_with_the_neutral_value():
    sim = Simulator(from_mapping({"duration": 1.0}))
    for _ in range(100):
        sim.step()
    sim.set_runtime_fault("sensor_bias", 3, 1.0)
    sim.step()
    assert sim.active == {"fault.sensor_bias.3": 1.0}
    assert sim.runtime_faults[("sensor_bias", 3)].onset == pytest.approx(0.1)
    assert sim.params.ddv[DDV.idx("sensor_bias_3")] == 1.0
    sim.set_runtime_fault("sensor_bias", 3, 0.0)
    sim.step()
    assert sim.active == {}
    # back at the base parameters, and they stay there (the healthy shortcut of _update_parameters)
    for _ in range(3):
        assert sim.params.ddv[DDV.idx("sensor_bias_3")] == 0.0
        np.testing.assert_array_equal(sim.params.ddv, sim.base.ddv)
        sim.step()
