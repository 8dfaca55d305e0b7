"""Symmetric banded matrices: storage, products and Cholesky solves (numba kernels).

Storage is LAPACK's upper band form, the one ``scipy.linalg.cholesky_banded`` takes with
``lower=False``: for a symmetric ``A`` of half-bandwidth ``u``, ``ab`` has shape
``(u + 1, n)`` and ``ab[u + i - j, j] = A[i, j]`` for ``max(0, j - u) <= i <= j``.

Factorisation happens once per run in scipy (LAPACK ``pbtrf``); the per-step work -- products
and the two triangular solves -- is here, compiled, because a scipy call per step would cost
more than the step's arithmetic.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.linalg
import scipy.sparse

__all__ = [
    "band_matvec_add",
    "cholesky_solve_inplace",
    "factor",
    "dense_to_band",
    "band_to_sparse",
]


@nb.njit(cache=True)
def band_matvec_add(ab, x, scale, out):
    """``out += scale * A @ x`` for symmetric ``A`` in upper band storage ``ab``."""
    u = ab.shape[0] - 1
    n = ab.shape[1]
    for j in range(n):
        xj = scale * x[j]
        acc = ab[u, j] * xj
        lo = j - u
        if lo < 0:
            lo = 0
        for i in range(lo, j):
            a = ab[u + i - j, j]
            out[i] += a * xj
            acc += scale * a * x[i]
        out[j] += acc


@nb.njit(cache=True)
def cholesky_solve_inplace(cb, b):
    """Solve ``A x = b`` in place given ``cb``, the upper banded Cholesky factor of ``A``.

    ``cb`` is what ``scipy.linalg.cholesky_banded(ab, lower=False)`` returns (A = U^T U).
    """
    u = cb.shape[0] - 1
    n = cb.shape[1]
    # forward: U^T y = b
    for j in range(n):
        s = b[j]
        lo = j - u
        if lo < 0:
            lo = 0
        for i in range(lo, j):
            s -= cb[u + i - j, j] * b[i]
        b[j] = s / cb[u, j]
    # backward: U x = y
    for i in range(n - 1, -1, -1):
        s = b[i]
        hi = i + u
        if hi > n - 1:
            hi = n - 1
        for j in range(i + 1, hi + 1):
            s -= cb[u + i - j, j] * b[j]
        b[i] = s / cb[u, i]


def factor(ab: np.ndarray) -> np.ndarray:
    """Upper banded Cholesky factor of a symmetric positive definite banded matrix.

    Raises
    ------
    numpy.linalg.LinAlgError
        If the matrix is not positive definite (e.g. a mechanism: an unsupported span).
    """
    return scipy.linalg.cholesky_banded(np.ascontiguousarray(ab), lower=False)


def dense_to_band(a: np.ndarray, u: int) -> np.ndarray:
    """Upper band storage of the symmetric dense matrix ``a`` with half-bandwidth ``u``."""
    n = a.shape[0]
    ab = np.zeros((u + 1, n))
    for k in range(u + 1):
        ab[u - k, k:] = np.diagonal(a, k)
    return ab


def band_to_sparse(ab: np.ndarray) -> scipy.sparse.csr_matrix:
    """The full symmetric matrix of ``ab`` as a CSR sparse matrix."""
    u = ab.shape[0] - 1
    n = ab.shape[1]
    diags, offsets = [ab[u]], [0]
    for k in range(1, u + 1):
        d = ab[u - k, k:]
        diags += [d, d]
        offsets += [k, -k]
    return scipy.sparse.diags(diags, offsets, shape=(n, n), format="csr")
