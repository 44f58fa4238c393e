"""Physical plausibility of the plant: statics, rate and force limits, pressures, flow signs, coil break."""

import numpy as np
import pytest

from actuator_sim import cylinder, ddv, plant
from actuator_sim.channels import MEASUREMENT_INDEX as M
from actuator_sim.faults import Fault
from actuator_sim.integrator import ros2_integrate
from actuator_sim.parameters import CYLINDER, DDV, RAM, RETURN_PRESSURE, SUPPLY_PRESSURE, reference_checks
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

DP = SUPPLY_PRESSURE - RETURN_PRESSURE


def settle_ddv(volts, p, seconds=0.1, dt=1e-4):
    x, _ = ddv.equilibrium(0.0, DP, p)
    u = np.append(volts, DP)
    for _ in range(int(seconds / dt)):
        x = ros2_integrate(x, dt, 1, lambda z: ddv.derivatives(z, u, p), lambda z: ddv.jacobian_state(z, u, p))
    return x


def test_steady_spool_position_is_proportional_to_coil_current():
    p = DDV.vector(coulomb_friction=0.0)  # friction would add a dead band
    ratios = []
    for volts in (2.0, 5.0, 9.0, -7.0):
        x = settle_ddv(np.full(4, volts), p)
        i = ddv.coil_currents(x, p)
        assert np.allclose(i, volts / 10.0, rtol=1e-6)  # steady state: i = U/R
        ratios.append(x[ddv.I_Y] / i.sum())
    c = reference_checks()
    expected = 20.0 / c["net_spool_stiffness_N_per_m"]  # K_F / (c_sp + K_ff*dp - K_F^2/L_m)
    assert np.allclose(ratios, expected, rtol=1e-6)


def test_full_stroke_needs_about_1_4_A_per_coil():
    p = DDV.vector(coulomb_friction=0.0)
    x = settle_ddv(np.full(4, 14.29), p)
    assert x[ddv.I_Y] == pytest.approx(1e-3, rel=0.01)


def _ram_only(params, spool, seconds, x0=0.0):
    """Integrate the hydraulics and ram with the spool held at `spool`."""
    xp = plant.equilibrium(params)
    xp[plant.I_RAM_X] = x0
    u = np.zeros(4)

    def f(z):
        d = plant.derivatives(z, u, params)
        d[:7] = 0.0  # spool held
        return d

    def jac(z):
        J = plant.jacobian(z, u, params)
        J[:7, :] = 0.0
        return J

    xp[6] = spool
    out = []
    for _ in range(int(seconds / 1e-4)):
        xp = ros2_integrate(xp, 1e-4, 1, f, jac)
        out.append(xp.copy())
    return np.array(out)


def test_no_load_ram_rate_at_full_spool_opening():
    params = plant.PlantParameters(ram=RAM.vector(aero_stiffness=0.0, ram_damping=0.0))
    traj = _ram_only(params, 1e-3, 0.05)
    v = traj[-1, plant.I_RAM_V]
    assert v == pytest.approx(reference_checks()["no_load_ram_rate_m_per_s"], rel=0.05)


def test_stall_force_is_area_times_supply_minus_return():
    # a very stiff load blocks the ram: the chambers go to pS and pR
    params = plant.PlantParameters(ram=RAM.vector(aero_stiffness=1e9, ram_damping=1e6))
    traj = _ram_only(params, 1e-3, 0.05)
    pa1, pb1, pa2, pb2 = traj[-1, 7:11]
    area = CYLINDER.default()[CYLINDER.idx("piston_area")]
    force = area * ((pa1 - pb1) + (pa2 - pb2))
    assert force == pytest.approx(2 * area * DP, rel=0.02)


def test_flows_have_the_right_signs():
    p = CYLINDER.default()
    mid = 0.5 * (SUPPLY_PRESSURE + RETURN_PRESSURE)
    x = np.array([mid, mid])
    qa, qb, ql = cylinder.flows(x, np.array([5e-4, 0.0, 0.0, SUPPLY_PRESSURE, RETURN_PRESSURE]), p)
    assert qa > 0 and qb < 0 and ql == 0  # spool positive: P->A and B->R open
    qa, qb, _ = cylinder.flows(x, np.array([-5e-4, 0.0, 0.0, SUPPLY_PRESSURE, RETURN_PRESSURE]), p)
    assert qa < 0 and qb > 0
    _, _, ql = cylinder.flows(np.array([1.5e7, 0.5e7]), np.array([0.0, 0.0, 0.0, SUPPLY_PRESSURE, RETURN_PRESSURE]), p)
    assert ql > 0  # leakage from the high-pressure chamber A to B
    d = cylinder.derivatives(np.array([mid, mid]), np.array([0.0, 0.05, 0.0, SUPPLY_PRESSURE, RETURN_PRESSURE]), p)
    assert d[0] < 0 and d[1] > 0  # extending ram with a closed valve: A expands, B is compressed


def run(profile, duration, faults=(), seed=1):
    sc = from_mapping({"duration": duration, "seed": seed, "profile": profile})
    sc.faults = list(faults)
    sim = Simulator(sc)
    return np.array([sim.step().copy() for _ in range(sc.samples)]), sim


def test_chamber_pressures_stay_between_return_and_supply_in_a_pilot_run():
    data, _ = run({"type": "pilot", "amplitude": 0.015, "mean_interval": 0.3}, 10.0)
    press = data[:, M["pA1"]:M["pA1"] + 4]
    margin = 1.0e5  # Pa: sensor noise (0.2 bar sd) and dynamic overshoot
    assert press.min() > RETURN_PRESSURE - margin
    assert press.max() < SUPPLY_PRESSURE + margin
    # the ram follows the demand
    err = data[:, M["x_ram"]] - data[:, M["x_cmd"]]
    assert np.sqrt(np.mean(err ** 2)) < 2e-3


def test_coil_break_drops_its_current_and_the_other_coils_carry_the_load():
    hold = {"type": "hold", "value": 0.005}
    before, _ = run(hold, 1.0)
    after, sim = run(hold, 1.0, [Fault("coil_break", lane=3, onset=0.0)])
    cur_b = before[-200:, M["i1"]:M["i1"] + 4].mean(axis=0)
    cur_a = after[-200:, M["i1"]:M["i1"] + 4].mean(axis=0)
    assert abs(cur_a[2]) < 3e-3  # open circuit: noise only
    healthy = [0, 1, 3]
    assert np.allclose(cur_a[healthy].sum(), cur_b.sum(), rtol=0.05)  # same total ampere-turns
    assert np.all(cur_a[healthy] > 1.25 * cur_b[healthy])  # each healthy coil carries about 4/3
    assert after[-1, M["x_ram"]] == pytest.approx(0.005, abs=3e-4)  # the actuator still holds position
