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
