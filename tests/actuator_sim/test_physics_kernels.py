"""The compiled physics (actuator_sim.kernels) equals its numpy reference (ddv, cylinder, plant).

Pointwise at the Jacobian tests' operating points (friction knee, end stops, laminar orifice
region), and along simulated runs: the compiled sample integration follows the reference
trajectory, faults included.
"""

import numpy as np
import pytest
from test_jacobians import CYL_POINTS, DDV_POINTS, ddv_point, plant_point

from actuator_sim import cylinder, ddv, kernels, plant
from actuator_sim.integrator import ros2_integrate
from actuator_sim.parameters import CYLINDER, DDV
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

RTOL = 1e-9


def close(a, b, rtol=RTOL):
    """Equal to rounding: relative to the largest entry of the reference (its scale)."""
    a, b = np.asarray(a), np.asarray(b)
    scale = max(float(np.abs(b).max()), 1e-300)
    return a.shape == b.shape and float(np.abs(a - b).max()) <= rtol * scale


@pytest.mark.parametrize("y,yd,dpsi", DDV_POINTS)
def test_ddv_kernels_equal_reference(y, yd, dpsi):
    x, u, p = ddv_point(y, yd, dpsi)
    k = kernels.ddv
    assert close(k.derivatives(x, u, p), ddv.derivatives(x, u, p))
    assert close(k.jacobian_state(x, u, p), ddv.jacobian_state(x, u, p))
    G, Gr = k.jacobian_params(x, u, p), ddv.jacobian_params(x, u, p)
    for c in range(DDV.size):  # column by column: the scales of the parameters differ by 1e12
        assert close(G[:, c], Gr[:, c]), DDV.names[c]
    assert close(k.outputs(x, p), ddv.outputs(x, p))
    assert close(k.output_jacobian_state(x, p), ddv.output_jacobian_state(x, p))
    assert close(k.output_jacobian_params(x, p), ddv.output_jacobian_params(x, p))


@pytest.mark.parametrize("pa,pb,y,xd,xr", CYL_POINTS)
def test_cylinder_kernels_equal_reference(pa, pb, y, xd, xr):
    p = CYLINDER.vector(inner_leakage=1e-12, overlap_2=1e-5)
    x = np.array([pa, pb])
    u = np.array([y, xd, xr, 2.068e7, 5e5])
    assert close(kernels.cylinder.derivatives(x, u, p), cylinder.derivatives(x, u, p))
    F, B, G = kernels.cylinder.jacobians(x, u, p)
    Fr, Br, Gr = cylinder.jacobians(x, u, p, with_params=True)
    assert close(F, Fr) and close(B, Br)
    for c in range(CYLINDER.size):
        assert close(G[:, c], Gr[:, c]), CYLINDER.names[c]


def _plant_args(params: plant.PlantParameters):
    return (params.ddv, params.cylinders[0], params.cylinders[1], params.ram,
            np.asarray(params.supply_pressure, dtype=float), np.asarray(params.return_pressure, dtype=float))


def test_plant_kernels_equal_reference():
    params, xp, v = plant_point()
    args = _plant_args(params)
    d, dr = kernels.plant.derivatives(xp, v, *args), plant.derivatives(xp, v, params)
    J, Jr = kernels.plant.jacobian(xp, v, *args), plant.jacobian(xp, v, params)
    for r in range(plant.N_STATES):  # row by row: fluxes (1e-2 Wb) and pressures (1e7 Pa) differ in scale
        assert close(d[r:r + 1], dr[r:r + 1]), plant.STATE_NAMES[r]
        assert close(J[r], Jr[r]), plant.STATE_NAMES[r]
    for substeps, shared in ((2, True), (16, False)):
        x1 = kernels.plant.integrate(xp, v, 1e-3, substeps, shared, *args)
        x2 = ros2_integrate(xp, 1e-3, substeps, lambda z: plant.derivatives(z, v, params),
                            lambda z: plant.jacobian(z, v, params), shared)
        for r in range(plant.N_STATES):
            assert close(x1[r:r + 1], x2[r:r + 1]), plant.STATE_NAMES[r]


SCENARIO_FAULTS = [
    [],
    [{"kind": "coil_break", "lane": 2, "onset": 0.5}],
    [{"kind": "coil_short", "lane": 1, "magnitude": 0.5, "onset": 0.5}],
    [{"kind": "valve_friction", "magnitude": 5.0, "onset": 0.5}],
    [{"kind": "inner_leakage", "lane": 1, "magnitude": 50.0, "onset": 0.5}],
    [{"kind": "edge_wear", "lane": 2, "magnitude": 2e-5, "onset": 0.5}],
    [{"kind": "sensor_hard", "lane": 3, "magnitude": 10.0, "onset": 0.5},
     {"kind": "current_sensor", "lane": 1, "magnitude": 0.1, "onset": 0.8}],
    [{"kind": "spool_sensor", "lane": 4, "magnitude": 1e-4, "onset": 0.5},
     {"kind": "coil_voltage", "lane": 2, "magnitude": 3.0, "onset": 0.7, "ramp": 0.5}],
]


@pytest.mark.parametrize("faults", SCENARIO_FAULTS, ids=lambda f: f[0]["kind"] if f else "healthy")
def test_simulated_trajectory_equal_reference(faults):
    """2 s of the pilot profile, end stops and fast transients included: the compiled simulator
    (sensors, electronics, integration in one kernel) gives the reference measurements at every
    sample, and the same ground truth."""
    spec = {"duration": 2.0, "rate": 1000, "seed": 3, "faults": faults,
            "profile": [{"type": "pilot", "duration": 1.0, "amplitude": 0.015}, {"type": "step", "duration": 1.0,
                                                                                 "amplitude": 0.01, "period": 0.4}]}
    sims = [Simulator(from_mapping(spec), implementation=impl) for impl in ("compiled", "numpy")]
    n = 2000
    out = np.zeros((2, n, len(sims[0].measurement)))
    for k in range(n):
        for s_i, sim in enumerate(sims):
            out[s_i, k] = sim.step()
    for c in range(out.shape[2]):  # per channel: volts, amperes and pascals
        assert close(out[0, :, c], out[1, :, c], 1e-8), c
    assert close(sims[0].x[7:11], sims[1].x[7:11], 1e-8)
    assert sims[0].ground_truth() == sims[1].ground_truth() or close(np.array(sims[0].ground_truth()[1]),
                                                                     np.array(sims[1].ground_truth()[1]), 1e-8)
