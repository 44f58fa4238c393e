"""The parity design does not depend on how many threads BLAS uses: a design made in a Dask
worker (one OpenBLAS thread) equals the node's (two). Before top_direction, the set-of-models
lane residuals were 23 degrees apart: their spool-sensor problem has a repeated largest
eigenvalue, and the combination with the coil direction was signed by a product of 1e-14."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from actuator_parity.design import top_direction

SCRIPT = """
import sys, numpy as np
from actuator_parity.design import design
d = design()
np.savez(sys.argv[1], linear=d.linear, table=d.nonlinear_table)
"""


def test_the_design_is_the_same_with_one_and_two_blas_threads(tmp_path):
    out = {}
    for n in ("1", "2"):
        path = tmp_path / f"design_{n}.npz"
        env = {**os.environ, "OPENBLAS_NUM_THREADS": n, "OMP_NUM_THREADS": n}
        subprocess.run([sys.executable, "-c", SCRIPT, str(path)], env=env, check=True, timeout=300)
        out[n] = np.load(path)
    for key in ("linear", "table"):
        a, b = out["1"][key], out["2"][key]
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(a)), key


def test_top_direction_does_not_depend_on_the_eigenbasis():
    """Three equal sensor faults seen only through their differences (a 2-dimensional top
    eigenspace): the direction is the same whichever basis of that space is used, and it has
    the weights 2, -1, -1 on the three faults."""
    rng = np.random.default_rng(8)
    n = 12
    Q = np.linalg.qr(rng.normal(size=(n, n)))[0]
    F = Q[:, :3] @ (np.eye(3) - 1.0 / 3.0)  # three faults whose common part is invisible
    metric = np.eye(n)
    u = top_direction(F, metric)
    w = Q[:, :3].T @ u
    assert np.allclose(w / w[np.argmax(np.abs(w))], [1.0, -0.5, -0.5], atol=1e-9)
    R = np.linalg.qr(rng.normal(size=(n, n)))[0]  # the same problem in other coordinates
    assert np.allclose(R @ u, top_direction(R @ F, metric), atol=1e-9) or \
        np.allclose(-(R @ u), top_direction(R @ F, metric), atol=1e-9)
