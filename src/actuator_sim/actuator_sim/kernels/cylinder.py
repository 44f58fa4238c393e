"""Compiled twins of :mod:`actuator_sim.cylinder` (paper eq. 2): same arguments, same results.

The reference is :mod:`actuator_sim.cylinder`; these kernels repeat its scalar arithmetic so
that the cylinder filters and the simulated plant run it compiled (tests/actuator_sim/
test_kernels.py holds them equal). Parameters by position, order :data:`LAYOUT`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

N_STATES = 2
N_PARAMS = 13
AREA = 7
LAYOUT = ("inner_leakage", "flow_coefficient", "bulk_modulus", "overlap_1", "overlap_2", "overlap_3",
          "overlap_4", "piston_area", "dead_volume_a", "dead_volume_b", "port_width", "null_opening",
          "transition_pressure")


@njit(cache=True)
def derivatives_into(x: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """``[dpA/dt, dpB/dt]`` of eq. (2) written into ``out[:2]`` (cylinder.derivatives)."""
    pa, pb = x[0], x[1]
    y, xd, xr, ps, pr = u[0], u[1], u[2], u[3], u[4]
    kl, c, e, y01, y02, y03, y04, area, va0, vb0, w, eps, pt = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],
                                                                p[7], p[8], p[9], p[10], p[11], p[12])
    e2 = eps * eps
    a1 = w * 0.5 * (y - y01 + math.sqrt((y - y01) ** 2 + e2))
    a2 = w * 0.5 * (-y - y02 + math.sqrt((y + y02) ** 2 + e2))
    a3 = w * 0.5 * (-y - y03 + math.sqrt((y + y03) ** 2 + e2))
    a4 = w * 0.5 * (y - y04 + math.sqrt((y - y04) ** 2 + e2))
    pt2 = pt * pt
    d1, d2, d3, d4 = ps - pa, pa - pr, ps - pb, pb - pr
    qa = c * (a1 * d1 * (d1 * d1 + pt2) ** -0.25 - a2 * d2 * (d2 * d2 + pt2) ** -0.25)
    qb = c * (a3 * d3 * (d3 * d3 + pt2) ** -0.25 - a4 * d4 * (d4 * d4 + pt2) ** -0.25)
    ql = kl * (pa - pb)
    out[0] = e / (va0 + area * xr) * (qa - area * xd - ql)
    out[1] = e / (vb0 - area * xr) * (qb + area * xd + ql)


@njit(cache=True)
def derivatives(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    out = np.empty(N_STATES)
    derivatives_into(x, u, p, out)
    return out


@njit(cache=True)
def jacobians_into(x: np.ndarray, u: np.ndarray, p: np.ndarray, F: np.ndarray, B: np.ndarray,
                   G: np.ndarray, with_params: bool) -> None:
    """State (2x2), input (2x5) and with ``with_params`` parameter (2x13) Jacobians written into
    ``F``, ``B``, ``G`` (cylinder.jacobians)."""
    pa, pb = x[0], x[1]
    y, xd, xr, ps, pr = u[0], u[1], u[2], u[3], u[4]
    kl, c, e, y01, y02, y03, y04, area, va0, vb0, w, eps, pt = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],
                                                                p[7], p[8], p[9], p[10], p[11], p[12])
    e2 = eps * eps
    pt2 = pt * pt
    o1, o2, o3, o4 = y - y01, -y - y02, -y - y03, y - y04
    r1, r2, r3, r4 = (math.sqrt(o1 * o1 + e2), math.sqrt(o2 * o2 + e2),
                      math.sqrt(o3 * o3 + e2), math.sqrt(o4 * o4 + e2))
    m1, m2, m3, m4 = 0.5 * (o1 + r1), 0.5 * (o2 + r2), 0.5 * (o3 + r3), 0.5 * (o4 + r4)
    a1, a2, a3, a4 = w * m1, w * m2, w * m3, w * m4
    g1, g2, g3, g4 = w * 0.5 * (1 + o1 / r1), w * 0.5 * (1 + o2 / r2), w * 0.5 * (1 + o3 / r3), w * 0.5 * (1 + o4 / r4)
    d1, d2, d3, d4 = ps - pa, pa - pr, ps - pb, pb - pr
    b1, b2, b3, b4 = d1 * d1 + pt2, d2 * d2 + pt2, d3 * d3 + pt2, d4 * d4 + pt2
    q1, q2, q3, q4 = b1 ** -0.25, b2 ** -0.25, b3 ** -0.25, b4 ** -0.25
    s1, s2, s3, s4 = d1 * q1, d2 * q2, d3 * q3, d4 * q4
    t1 = (0.5 * d1 * d1 + pt2) * q1 / b1
    t2 = (0.5 * d2 * d2 + pt2) * q2 / b2
    t3 = (0.5 * d3 * d3 + pt2) * q3 / b3
    t4 = (0.5 * d4 * d4 + pt2) * q4 / b4
    qa = c * (a1 * s1 - a2 * s2)
    qb = c * (a3 * s3 - a4 * s4)
    dab = pa - pb
    ql = kl * dab
    va, vb = va0 + area * xr, vb0 - area * xr
    ka, kb = e / va, e / vb
    fa, fb = ka * (qa - area * xd - ql), kb * (qb + area * xd + ql)
    F[0, 0] = ka * (c * (-a1 * t1 - a2 * t2) - kl)
    F[0, 1] = ka * kl
    F[1, 0] = kb * kl
    F[1, 1] = kb * (c * (-a3 * t3 - a4 * t4) - kl)
    B[0, 0] = ka * c * (s1 * g1 + s2 * g2)
    B[0, 1] = -ka * area
    B[0, 2] = -fa * area / va
    B[0, 3] = ka * c * a1 * t1
    B[0, 4] = ka * c * a2 * t2
    B[1, 0] = kb * c * (-s3 * g3 - s4 * g4)
    B[1, 1] = kb * area
    B[1, 2] = fb * area / vb
    B[1, 3] = kb * c * a3 * t3
    B[1, 4] = kb * c * a4 * t4
    if not with_params:
        return
    h1, h2, h3, h4 = 0.5 * eps / r1, 0.5 * eps / r2, 0.5 * eps / r3, 0.5 * eps / r4
    v1 = -0.5 * d1 * pt * q1 / b1
    v2 = -0.5 * d2 * pt * q2 / b2
    v3 = -0.5 * d3 * pt * q3 / b3
    v4 = -0.5 * d4 * pt * q4 / b4
    G[0, 0] = -ka * dab
    G[0, 1] = ka * qa / c
    G[0, 2] = fa / e
    G[0, 3] = -ka * c * s1 * g1
    G[0, 4] = ka * c * s2 * g2
    G[0, 5] = 0.0
    G[0, 6] = 0.0
    G[0, 7] = -fa * xr / va - ka * xd
    G[0, 8] = -fa / va
    G[0, 9] = 0.0
    G[0, 10] = ka * qa / w
    G[0, 11] = ka * c * w * (s1 * h1 - s2 * h2)
    G[0, 12] = ka * c * (a1 * v1 - a2 * v2)
    G[1, 0] = kb * dab
    G[1, 1] = kb * qb / c
    G[1, 2] = fb / e
    G[1, 3] = 0.0
    G[1, 4] = 0.0
    G[1, 5] = -kb * c * s3 * g3
    G[1, 6] = kb * c * s4 * g4
    G[1, 7] = fb * xr / vb + kb * xd
    G[1, 8] = 0.0
    G[1, 9] = -fb / vb
    G[1, 10] = kb * qb / w
    G[1, 11] = kb * c * w * (s3 * h3 - s4 * h4)
    G[1, 12] = kb * c * (a3 * v3 - a4 * v4)


@njit(cache=True)
def jacobians(x: np.ndarray, u: np.ndarray, p: np.ndarray):
    """(F, B, G) as :func:`actuator_sim.cylinder.jacobians` with ``with_params=True``."""
    F, B, G = np.empty((2, 2)), np.empty((2, 5)), np.empty((2, N_PARAMS))
    jacobians_into(x, u, p, F, B, G, True)
    return F, B, G
