"""Chow-Willsky parity relations over a window (paper section 4.1).

Over the window ``k-s..k`` the stacked outputs obey ``Y = O x[k-s] + T U`` with the
observability matrix ``O = [C; CA; ...; CA^s]`` and the block-Toeplitz input matrix ``T``. A
parity vector ``w`` with ``w O = 0`` gives the residual ``r = w (Y - T U)``, zero without faults
and noise whatever the state. A residual is a row ``g`` acting on the raw window vector (the
window of raw samples in :data:`linear_model.RAW_CHANNELS` order, oldest first), so that all
residual families reduce to one matrix product per sample.
"""

from __future__ import annotations

import numpy as np

from .linear_model import N_RAW, LinearModel


def stack(model: LinearModel, s: int) -> tuple[np.ndarray, np.ndarray]:
    """(O, T) of the window of ``s + 1`` samples: ``O`` is ``p(s+1) x n``, ``T`` is ``p(s+1) x m(s+1)``."""
    A, B, C = model.A, model.B, model.C
    p, m = C.shape[0], B.shape[1]
    powers = [np.eye(model.n)]
    for _ in range(s):
        powers.append(A @ powers[-1])
    O = np.vstack([C @ P for P in powers])
    T = np.zeros((p * (s + 1), m * (s + 1)))
    markov = [C @ P @ B for P in powers[:s]]  # C A^(j) B
    for r in range(1, s + 1):
        for c in range(r):
            T[p * r:p * (r + 1), m * c:m * (c + 1)] = markov[r - c - 1]
    return O, T


def entry_toeplitz(model: LinearModel, s: int, entry: np.ndarray) -> np.ndarray:
    """Toeplitz block of an additional discretized input ``entry`` (n,) -> ``p(s+1) x (s+1)``."""
    A, C = model.A, model.C
    p = C.shape[0]
    T = np.zeros((p * (s + 1), s + 1))
    v = entry.copy()
    markov = []
    for _ in range(s):
        markov.append(C @ v)
        v = A @ v
    for r in range(1, s + 1):
        for c in range(r):
            T[p * r:p * (r + 1), c] = markov[r - c - 1]
    return T


def left_null(M: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Orthonormal rows spanning the left null space of ``M`` (rows ``w`` with ``w M = 0``)."""
    U, S, _ = np.linalg.svd(M, full_matrices=True)
    rank = int(np.sum(S > rtol * S[0])) if S.size else 0
    return U[:, rank:].T


def window_operator(model: LinearModel, s: int, T: np.ndarray) -> np.ndarray:
    """Matrix mapping the raw window vector (``(s+1)*N_RAW``) to ``Y - T U`` (``p(s+1)``)."""
    eye = np.eye(s + 1)
    return np.kron(eye, model.output_map) - T @ np.kron(eye, model.input_map)


def output_rows(model: LinearModel, s: int, names: tuple[str, ...]) -> np.ndarray:
    """Indices of the stacked rows that belong to the outputs ``names`` (all window samples)."""
    p = len(model.output_names)
    cols = [model.output_names.index(n) for n in names]
    return np.array([k * p + c for k in range(s + 1) for c in cols], dtype=int)


def structured_residual(model: LinearModel, s: int, exclude_outputs: tuple[str, ...] = (),
                        exclude_inputs: tuple[str, ...] = (), robust_to: np.ndarray | None = None) -> np.ndarray:
    """One parity row ``g`` (on the raw window) decoupled from the named outputs and inputs.

    ``w`` is zero on the rows of ``exclude_outputs`` and annihilates ``O`` and the ``T`` columns of
    ``exclude_inputs``. The remaining degrees of freedom (paper 4.1: "used ... to optimize the
    robustness") minimize ``|w robust_to|`` (e.g. the sensitivity to a damping change); the row
    is scaled to unit noise gain (``|w| = 1``) and its sign fixed (largest entry positive).
    """
    O, T = stack(model, s)
    rows = np.setdiff1d(np.arange(O.shape[0]), output_rows(model, s, exclude_outputs)) if exclude_outputs \
        else np.arange(O.shape[0])
    m = len(model.input_names)
    cols = [k * m + model.input_names.index(n) for k in range(s + 1) for n in exclude_inputs]
    constraint = np.hstack((O, T[:, cols])) if cols else O
    N = left_null(constraint[rows])
    if N.shape[0] == 0:
        raise ValueError(f"no parity relation of order {s} decoupled from {exclude_outputs + exclude_inputs}")
    if robust_to is not None and N.shape[0] > 1:
        R = N @ robust_to[rows]
        _, vecs = np.linalg.eigh(R @ R.T)
        v = vecs[:, 0] @ N
    else:
        v = N[-1]
    w = np.zeros(O.shape[0])
    w[rows] = v / np.linalg.norm(v)
    if w[np.argmax(np.abs(w))] < 0:
        w = -w
    return w @ window_operator(model, s, T)


def parity_basis(model: LinearModel, s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orthonormal parity basis ``W`` (``W O = 0``, ``W W' = I``), with ``O`` and ``T``."""
    O, T = stack(model, s)
    return left_null(O), O, T


def embed(g: np.ndarray, s: int, window: int) -> np.ndarray:
    """Place rows acting on an ``s+1`` window into the newest part of a longer window."""
    g = np.atleast_2d(g)
    out = np.zeros((g.shape[0], window * N_RAW))
    out[:, (window - s - 1) * N_RAW:] = g
    return out
