"""Default tuning of the two filters (physical units; the node's config/ekf.yaml overrides it)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .estimator import Tuning

# the paper's DSP cycles: covariance step and measurement update every 5 ms (DDV) and 2 ms
# (cylinder), state prediction every 1 ms sample; ekf_node and the offline analysis run them
PAPER_UPDATE_EVERY = {"ddv": 5, "cylinder": 2}


def paper_tunings() -> dict[str, Tuning]:
    """Per filter of :data:`actuator_ekf.filters.FILTERS` the default tuning at the paper's cycles."""
    d = dataclasses.replace(ddv_tuning(), update_every=PAPER_UPDATE_EVERY["ddv"])
    c = dataclasses.replace(cylinder_tuning(), update_every=PAPER_UPDATE_EVERY["cylinder"])
    return {"ddv": d, "cyl1": c, "cyl2": c}


def ddv_tuning() -> Tuning:
    return Tuning(
        # Psi_C1..4, Psi_h [Wb/sqrt(s)], ydot [m/s/sqrt(s)], y [m/sqrt(s)]
        process_sd=np.array([2e-4] * 4 + [2e-4, 0.05, 1e-6]),
        # R_C1..4 [ohm], F_C [N], D_vis [N s/m], S_b1..4 [V], Skf_1..4 [V/m], per sqrt(s)
        parameter_sd=np.array([0.05] * 4 + [0.2, 2.0] + [0.002] * 4 + [5.0] * 4),
        measurement_sd=np.array([1e-3] * 4 + [5e-3] * 4),
        initial_sd=np.array([1e-3] * 5 + [0.01, 2e-5] + [1.0] * 4 + [2.0, 20.0] + [0.1] * 4 + [500.0] * 4),
        t_para=30.0,
        # two ROS2 steps per 1 ms sample for the 170 Hz spool mode: with one, the numerical damping
        # of the prediction is taken out of D_vis (measured: 10 N s/m with one step, 24 with two,
        # 28 with four, against 20; the simulated plant itself runs two steps per sample)
        state_substeps=2,
    )


def cylinder_tuning() -> Tuning:
    return Tuning(
        process_sd=np.array([2e5, 2e5]),  # Pa/sqrt(s)
        # K_Li [m^3/(s Pa)], flow coefficient, E [Pa], y01..y04 [m], per sqrt(s)
        parameter_sd=np.array([3e-13, 1e-4, 1e6, 1e-7, 1e-7, 1e-7, 1e-7]),
        measurement_sd=np.array([0.2e5, 0.2e5]),
        initial_sd=np.array([0.5e5, 0.5e5, 1e-13, 3e-3, 3e8, 1e-5, 1e-5, 1e-5, 1e-5]),
        t_para=30.0,
        # the spool position and ram motion change within a sample: held at the sample's start
        # they cost a one-sample pressure error of p99 7.2 measurement sd under 5 mm steps and a
        # median 0.63 sd at a 10 Hz sweep; their mean over the sample: p99 1.8 / median 0.15
        # (benchmarks/prediction_error.py). Healthy 5 mm steps: leakage up to 370x nominal and
        # window NIS up to 3170 held, 5.1x and 16.5 with the mean (benchmarks/profile_estimates.py)
        midpoint_inputs=True,
    )
