"""Compiled twin of the validated intake's value check (:class:`actuator_sim.validated_intake.
ChannelCheck`, whose ``implementation="numpy"`` is the reference): the first checked channel
outside its range, in one call per frame instead of four numpy operations: every node checks
every frame it takes (the cost of both: ``python benchmarks/intake_checks_benchmark.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def first_outside(values: np.ndarray, cols: np.ndarray, low: np.ndarray, high: np.ndarray,
                  allow_nan: bool) -> int:
    """Index ``k`` (into ``cols``) of the first ``values[cols[k]]`` outside ``[low[k], high[k]]``,
    or -1. NaN is outside unless ``allow_nan``."""
    for k in range(cols.size):
        v = values[cols[k]]
        if allow_nan:
            if v < low[k] or v > high[k]:
                return k
        elif not (v >= low[k] and v <= high[k]):
            return k
    return -1


def warm() -> None:
    """Load :func:`first_outside` (both ``allow_nan`` variants) from numba's cache now.

    The first call of a process's first numba kernel also sets numba's typing up: 0.45-0.85 s
    measured in fusion_node (2026-12-24, demo.sh), whose only kernel this is. Called lazily, that
    cost fell on the first residual frame, and the run's first 0.7 s of frames waited behind it
    (the demo's parity-path p99 of 0.45-0.98 s). Every compiled
    :class:`actuator_sim.validated_intake.ChannelCheck` calls this as it is made, so each node
    that checks frames (all four, through their intake or input check) has it loaded at start.
    """
    for allow_nan in (False, True):
        first_outside(np.zeros(2), np.arange(2), -np.ones(2), np.ones(2), allow_nan)
