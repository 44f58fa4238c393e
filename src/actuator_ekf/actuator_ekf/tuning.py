"""Default tuning of the two filters (physical units; the node's config/ekf.yaml overrides it)."""

from __future__ import annotations

import dataclasses

import numpy as np

from actuator_sim import ddv

from .estimator import Tuning

# the paper's DSP cycles: covariance step and measurement update every 5 ms (DDV) and 2 ms
# (cylinder), state prediction every 1 ms sample
PAPER_UPDATE_EVERY = {"ddv": 5, "cylinder": 2}
# the cycles ekf_node and the offline analysis run. The DDV filter updates every sample: one
# implicit-Euler covariance step over 5 ms damps the 170 Hz spool mode in the transition and
# biases the damping estimate wherever the spool moves fast (healthy runs of 20 s, seed 3,
# nominal 20 N s/m: a 5-10 Hz sweep D_vis median 39.5 at 5 ms, 21.6 every sample; a 5 Hz sine
# 29.4 / 22.0; `python benchmarks/profile_estimates.py --seconds 20 [--ddv-update-every 5]`).
# Cost: 21.8-32.2 us per sample compiled against 6.3-7.1 at 5 ms (two runs of
# `python benchmarks/ekf_benchmark.py --repeats 5`, 2026-12-17)
UPDATE_EVERY = {"ddv": 1, "cylinder": PAPER_UPDATE_EVERY["cylinder"]}


def default_tunings() -> dict[str, Tuning]:
    """Per filter of :data:`actuator_ekf.filters.FILTERS` the default tuning at the default cycles."""
    d = dataclasses.replace(ddv_tuning(), update_every=UPDATE_EVERY["ddv"])
    c = dataclasses.replace(cylinder_tuning(), update_every=UPDATE_EVERY["cylinder"])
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
        # a step demand slams the spool with 28 V jumps at 0.38 m/s: far from linear over a sample
        # (thresholds: the simulator's own for its transient refinement). The pause of the
        # parameter updates through such samples (transient_hold, the morning of 2026-12-17) is
        # off since the state steps through them are refined as the simulator's (below): it was a
        # remedy for the prediction, not for the updates. With one Jacobian from the sample's
        # start the spool is predicted several times too slow after a 28 V jump (healthy 5 mm steps:
        # per-update NIS up to 51520); refined, the updates through the transients identify D_vis, and
        # the pause only kept them from it: healthy steps, 20 s, seed 3, refined without / with
        # the pause in `python benchmarks/transient_consistency.py --seconds 20 --transient-hold
        # 0.02` (docs/ekf.md)
        transient_input_jump=ddv.FAST_VOLTAGE_JUMP, transient_speed=ddv.FAST_SPOOL_SPEED, transient_hold=0.0,
        transient_refinement=ddv.TRANSIENT_REFINEMENT,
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
