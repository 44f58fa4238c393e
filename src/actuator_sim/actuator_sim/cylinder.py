"""One hydraulic system of the tandem cylinder fed by the four-edge DDV: paper eq. (2).

States ``x = [pA, pB]`` (Pa), inputs ``u = [y, xdot, x, pS, pR]`` (spool position m, ram velocity
m/s, ram position m, supply and return pressure Pa), parameters a
:data:`actuator_sim.parameters.CYLINDER` vector. Equations (DESIGN section 5):

- edge openings ``x1 = y - y01`` (P->A), ``x2 = -y - y02`` (A->R), ``x3 = -y - y03`` (P->B),
  ``x4 = y - y04`` (B->R); metering areas ``a_k = w*smax(x_k)`` where ``smax`` is a smooth
  ``max(0, .)`` whose residue at negative opening is the laminar null leakage;
- orifice flows into the chambers ``Q_A = c*(a1*s(pS-pA) - a2*s(pA-pR))``,
  ``Q_B = c*(a3*s(pS-pB) - a4*s(pB-pR))`` with ``c = alpha_D*sqrt(2/rho)`` and ``s`` a
  smoothed ``sgn*sqrt`` (laminar below the transition pressure);
- pressure build-up ``dpA/dt = E/(V_A0 + A*x)*(Q_A - A*xdot - K_Li*(pA - pB))``,
  ``dpB/dt = E/(V_B0 - A*x)*(Q_B + A*xdot + K_Li*(pA - pB))``.

Note on signs: ``Q_B`` is the flow *into* chamber B, so it enters dpB/dt with a plus sign (the
draft in DESIGN section 5 writes ``-Q_B``, which would let B gain pressure while it drains).
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import CYLINDER

N_STATES = 2
N_INPUTS = 5
STATE_NAMES = ("pA", "pB")
INPUT_NAMES = ("y", "xdot", "x", "pS", "pR")


def flows(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> tuple[float, float, float]:
    """Flows into chamber A and B through the valve, and the internal leakage A->B (m^3/s)."""
    pa, pb = x.tolist()
    e, kl = p[CYLINDER.index["bulk_modulus"]], p[CYLINDER.index["inner_leakage"]]
    d = derivatives(x, u, p)
    va = p[CYLINDER.index["dead_volume_a"]] + p[CYLINDER.index["piston_area"]] * u[2]
    vb = p[CYLINDER.index["dead_volume_b"]] - p[CYLINDER.index["piston_area"]] * u[2]
    ql = kl * (pa - pb)
    area_xd = p[CYLINDER.index["piston_area"]] * u[1]
    return float(d[0] * va / e + area_xd + ql), float(d[1] * vb / e - area_xd - ql), float(ql)


def derivatives(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """State derivative ``[dpA/dt, dpB/dt]`` of eq. (2) (Pa/s)."""
    pa, pb = x.tolist()
    y, xd, xr, ps, pr = u.tolist()
    kl, c, e, y01, y02, y03, y04, area, va0, vb0, w, eps, pt = p.tolist()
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
    return np.array([e / (va0 + area * xr) * (qa - area * xd - ql), e / (vb0 - area * xr) * (qb + area * xd + ql)])


def jacobian_state(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Analytic d(dx/dt)/dx (2x2)."""
    return jacobians(x, u, p)[0]


def jacobian_input(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Analytic d(dx/dt)/du (2x5) for u = [y, xdot, x, pS, pR]."""
    return jacobians(x, u, p)[1]


def jacobian_params(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Analytic d(dx/dt)/dp (2 x CYLINDER.size); the first 7 columns are the EKF's (eq. 5)."""
    return jacobians(x, u, p, with_params=True)[2]


def jacobians(x: np.ndarray, u: np.ndarray, p: np.ndarray, with_params: bool = False):
    """State (2x2) and input (2x5) Jacobians, and with ``with_params`` the parameter Jacobian
    (2x13), from one pass of scalar arithmetic (the hot path of simulator and EKF)."""
    pa, pb = x.tolist()
    y, xd, xr, ps, pr = u.tolist()
    kl, c, e, y01, y02, y03, y04, area, va0, vb0, w, eps, pt = p.tolist()
    e2 = eps * eps
    pt2 = pt * pt
    o1, o2, o3, o4 = y - y01, -y - y02, -y - y03, y - y04
    r1, r2, r3, r4 = (math.sqrt(o1 * o1 + e2), math.sqrt(o2 * o2 + e2),
                      math.sqrt(o3 * o3 + e2), math.sqrt(o4 * o4 + e2))
    m1, m2, m3, m4 = 0.5 * (o1 + r1), 0.5 * (o2 + r2), 0.5 * (o3 + r3), 0.5 * (o4 + r4)  # smooth max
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
    F = np.array([[ka * (c * (-a1 * t1 - a2 * t2) - kl), ka * kl],
                  [kb * kl, kb * (c * (-a3 * t3 - a4 * t4) - kl)]])
    B = np.array([
        [ka * c * (s1 * g1 + s2 * g2), -ka * area, -fa * area / va, ka * c * a1 * t1, ka * c * a2 * t2],
        [kb * c * (-s3 * g3 - s4 * g4), kb * area, fb * area / vb, kb * c * a3 * t3, kb * c * a4 * t4],
    ])
    if not with_params:
        return F, B
    # d/d eps of the smooth max, d/d pt of the orifice law
    h1, h2, h3, h4 = 0.5 * eps / r1, 0.5 * eps / r2, 0.5 * eps / r3, 0.5 * eps / r4
    v1 = -0.5 * d1 * pt * q1 / b1
    v2 = -0.5 * d2 * pt * q2 / b2
    v3 = -0.5 * d3 * pt * q3 / b3
    v4 = -0.5 * d4 * pt * q4 / b4
    G = np.array([
        [-ka * dab, ka * qa / c, fa / e, -ka * c * s1 * g1, ka * c * s2 * g2, 0.0, 0.0,
         -fa * xr / va - ka * xd, -fa / va, 0.0, ka * qa / w, ka * c * w * (s1 * h1 - s2 * h2),
         ka * c * (a1 * v1 - a2 * v2)],
        [kb * dab, kb * qb / c, fb / e, 0.0, 0.0, -kb * c * s3 * g3, kb * c * s4 * g4,
         fb * xr / vb + kb * xd, 0.0, -fb / vb, kb * qb / w, kb * c * w * (s3 * h3 - s4 * h4),
         kb * c * (a3 * v3 - a4 * v4)],
    ])
    return F, B, G
