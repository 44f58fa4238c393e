"""Analytic Jacobians of the model functions against central finite differences."""

import numpy as np
import pytest

from actuator_sim import cylinder, ddv, plant
from actuator_sim.parameters import CYLINDER, DDV


def numeric(f, x, rel=1e-6, floor=1e-9):
    f0 = f(x)
    J = np.zeros((f0.size, x.size))
    for k in range(x.size):
        h = max(abs(x[k]) * rel, floor)
        d = np.zeros_like(x)
        d[k] = h
        J[:, k] = (f(x + d) - f(x - d)) / (2 * h)
    return J


def assert_close(A, N, tol=1e-5):
    scale = np.maximum(np.abs(N).max(axis=0, keepdims=True), 1e-12)
    err = np.abs(A - N) / scale
    assert err.max() < tol, f"worst column {np.unravel_index(err.argmax(), err.shape)}: {err.max():.2e}"


DDV_POINTS = [
    # (spool position m, spool velocity m/s, coil flux perturbation Wb)
    (3e-4, 0.02, 1e-4),
    (-6e-4, -0.2, -2e-4),
    (1.0e-4, 2e-4, 0.0),  # inside the friction knee
    (1.05e-3, 0.05, 1e-4),  # in contact with the end stop
    (-1.02e-3, -0.01, 0.0),
]


def ddv_point(y, yd, dpsi):
    """(x, u, p) at one of DDV_POINTS: off-nominal parameters, unequal coil fluxes and voltages."""
    p = DDV.vector(coil_resistance_2=7.0, sensor_bias_3=0.2, sensor_scale_4=1.1e4)
    x, u = ddv.equilibrium(float(np.clip(y, -9e-4, 9e-4)), 2.0e7, p)
    x[ddv.I_Y], x[ddv.I_YDOT] = y, yd
    x[:4] += dpsi * np.array([1.0, -0.5, 0.3, 0.0])
    u[:4] += np.array([1.0, -2.0, 0.5, 3.0])
    return x, u, p


@pytest.mark.parametrize("y,yd,dpsi", DDV_POINTS)
def test_ddv_jacobians(y, yd, dpsi):
    x, u, p = ddv_point(y, yd, dpsi)
    assert_close(ddv.jacobian_state(x, u, p), numeric(lambda z: ddv.derivatives(z, u, p), x))
    assert_close(ddv.jacobian_input(x, u, p), numeric(lambda z: ddv.derivatives(x, z, p), u))
    Jp = ddv.jacobian_params(x, u, p)
    Np = numeric(lambda z: ddv.derivatives(x, u, z), p, floor=1e-6)
    assert_close(Jp, Np, tol=1e-4)
    assert_close(ddv.output_jacobian_state(x, p), numeric(lambda z: ddv.outputs(z, p), x))
    assert_close(ddv.output_jacobian_params(x, p), numeric(lambda z: ddv.outputs(x, z), p, floor=1e-6))


CYL_POINTS = [
    # pA, pB (Pa), y, xdot, x
    (1.2e7, 0.9e7, 3e-4, 0.02, 5e-3),
    (0.8e7, 1.4e7, -5e-4, -0.05, -1e-2),
    (1.0e7, 1.0e7, 1e-5, 0.0, 0.0),  # near null: overlapped edges, laminar leakage
    (2.0e7, 6e5, 8e-4, 0.1, 1.5e-2),  # near supply and return: laminar orifice region
]


@pytest.mark.parametrize("pa,pb,y,xd,xr", CYL_POINTS)
def test_cylinder_jacobians(pa, pb, y, xd, xr):
    p = CYLINDER.vector(inner_leakage=1e-12, overlap_2=1e-5)
    x = np.array([pa, pb])
    u = np.array([y, xd, xr, 2.068e7, 5e5])
    assert_close(cylinder.jacobian_state(x, u, p), numeric(lambda z: cylinder.derivatives(z, u, p), x, 1e-7))
    assert_close(cylinder.jacobian_input(x, u, p), numeric(lambda z: cylinder.derivatives(x, z, p), u, 1e-6, 1e-9))
    assert_close(cylinder.jacobian_params(x, u, p), numeric(lambda z: cylinder.derivatives(x, u, z), p, 1e-4, 1e-22),
                 tol=1e-3)
    F, B = cylinder.jacobians(x, u, p)
    assert np.array_equal(F, cylinder.jacobian_state(x, u, p)) and np.array_equal(B, cylinder.jacobian_input(x, u, p))


def plant_point():
    """(params, state, coil voltages): a moving ram, unbalanced chambers, unequal voltages."""
    params = plant.PlantParameters()
    xp = plant.equilibrium(params, 2e-4)
    xp[plant.I_RAM_V], xp[plant.I_RAM_X] = 0.03, 4e-3
    xp[7:11] += np.array([1e6, -1e6, 5e5, -2e5])
    return params, xp, np.array([3.0, 2.5, 3.5, 3.0])


def test_plant_jacobian():
    params, xp, v = plant_point()
    assert_close(plant.jacobian(xp, v, params), numeric(lambda z: plant.derivatives(z, v, params), xp, 1e-7))
