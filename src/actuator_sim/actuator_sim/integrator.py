"""Fixed-step linearly implicit integrator for the stiff plant.

The plant is stiff: the main-flux eddy-current mode is near -2e4 1/s, an open coil (break) near
-2e8 1/s, smoothed friction and end-stop contacts add more. Explicit Runge-Kutta would need
steps below ~0.1 ms. We use the two-stage Rosenbrock method ROS2 (Verwer, Spee, Blom,
Hundsdorfer, SIAM J. Sci. Comput. 20, 1999): second order, L-stable:

    W = I - gamma*h*J,           gamma = 1 + 1/sqrt(2)
    k1 = W^-1 f(x)
    k2 = W^-1 (f(x + h*k1) - 2*k1)
    x+ = x + 1.5*h*k1 + 0.5*h*k2

ROS2 keeps order two for *any* matrix J (it is a W-method), so the Jacobian and W^-1 are
formed once per sample and reused for its substeps. Inputs are held over the sample (the
actuator's electronics is digital: zero-order hold). Accuracy against scipy's Radau at tight
tolerances is bounded by ``test_integrator.py`` and reported in ``docs/physics.md``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

GAMMA = 1.0 + 1.0 / np.sqrt(2.0)

Derivative = Callable[[np.ndarray], np.ndarray]


def ros2_inverse(jacobian: np.ndarray, h: float) -> np.ndarray:
    """W^-1 = (I - gamma*h*J)^-1 for step h."""
    n = jacobian.shape[0]
    return np.linalg.inv(np.eye(n) - (GAMMA * h) * jacobian)


def ros2_step(x: np.ndarray, h: float, f: Derivative, w_inv: np.ndarray) -> np.ndarray:
    """One ROS2 step of size ``h`` from ``x`` for dx/dt = f(x), with W^-1 from :func:`ros2_inverse`."""
    k1 = w_inv @ f(x)
    k2 = w_inv @ (f(x + h * k1) - 2.0 * k1)
    return x + (1.5 * h) * k1 + (0.5 * h) * k2


def ros2_integrate(x: np.ndarray, dt: float, substeps: int, f: Derivative,
                   jacobian: Callable[[np.ndarray], np.ndarray], shared_jacobian: bool = True) -> np.ndarray:
    """Advance over ``dt`` with ``substeps`` ROS2 steps.

    ``shared_jacobian``: one Jacobian (at ``x``) for all substeps (cheap; right while the
    trajectory is smooth), else a fresh one per substep (for fast transients through stiff
    nonlinearities such as the smoothed friction).
    """
    h = dt / substeps
    w_inv = ros2_inverse(jacobian(x), h)
    for k in range(substeps):
        if k and not shared_jacobian:
            w_inv = ros2_inverse(jacobian(x), h)
        x = ros2_step(x, h, f, w_inv)
    return x
