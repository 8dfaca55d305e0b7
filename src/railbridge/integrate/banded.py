"""Symmetric banded matrices: storage, products and Cholesky solves (numba kernels).

Storage is LAPACK's upper band form, the one ``scipy.linalg.cholesky_banded`` takes with
``lower=False``: for a symmetric ``A`` of half-bandwidth ``u``, ``ab`` has shape
``(u + 1, n)`` and ``ab[u + i - j, j] = A[i, j]`` for ``max(0, j - u) <= i <= j``.

Factorisation happens once per run in scipy (LAPACK ``pbtrf``); the per-step work -- products
and the two triangular solves -- is here, compiled, because a scipy call per step would cost
more than the step's arithmetic.  The per-step kernels take flat layouts derived from the
band storage (:func:`band_rows`, :func:`factor`).
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.linalg
import scipy.sparse

__all__ = [
    "band_rows",
    "band_matvec_add",
    "band_matvec2_add",
    "cholesky_solve_inplace",
    "factor",
    "dense_to_band",
    "band_to_sparse",
]


# Per-step kernels work on *flat* arrays with a fixed inner trip count: numba vectorises
# such loops (5-8x faster here than indexing the 2-D band storage, whose strided inner loops
# it does not vectorise).  The layouts:
#   rows  (n * w,), w = 2u + 1:  rows[i*w + k] = A[i, i - u + k]   (full band, row by row)
#   chol  (n * (2u + 1),):       [ fwd (n*u) | bwd (n*u) | 1/diag (n) ] of A = U^T U, with
#                                fwd[j*u + k] = U[j - u + k, j] (column j above the diagonal)
#                                bwd[i*u + k] = U[i, i + 1 + k] (row i right of the diagonal)
# Entries outside the matrix are zero, so the edge rows only shorten the loops.


def band_rows(ab: np.ndarray) -> np.ndarray:
    """Flat full-band row layout of the symmetric band matrix ``ab`` (see module notes)."""
    u = ab.shape[0] - 1
    n = ab.shape[1]
    w = 2 * u + 1
    rows = np.zeros((n, w))
    for k in range(u + 1):  # k-th super-diagonal: A[i, i + k] = ab[u - k, i + k]
        d = ab[u - k, k:]
        rows[: n - k, u + k] = d
        rows[k:, u - k] = d
    return rows.ravel()


@nb.njit(cache=True, fastmath=True, inline="always")
def _dot(a, b):
    # on slices LLVM sees two contiguous, non-overlapping operands and vectorises the sum
    s = 0.0
    for k in range(a.size):
        s += a[k] * b[k]
    return s


@nb.njit(cache=True, fastmath=True)
def band_matvec_add(rows, x, scale, out):
    """``out += scale * A @ x`` for ``A`` in flat row layout (:func:`band_rows`)."""
    n = x.size
    w = rows.size // n
    u = (w - 1) // 2
    for i in range(n):
        lo = max(0, u - i)
        hi = min(w, n - i + u)
        out[i] += scale * _dot(rows[i * w + lo : i * w + hi], x[i - u + lo : i - u + hi])


@nb.njit(cache=True, fastmath=True)
def band_matvec2_add(rows_a, x, rows_b, y, scale, out):
    """``out += scale * (A @ x + B @ y)`` for two matrices of the same band layout (one pass)."""
    n = x.size
    w = rows_a.size // n
    u = (w - 1) // 2
    for i in range(n):
        lo = max(0, u - i)
        hi = min(w, n - i + u)
        r0, r1 = i * w + lo, i * w + hi
        c0, c1 = i - u + lo, i - u + hi
        out[i] += scale * (_dot(rows_a[r0:r1], x[c0:c1]) + _dot(rows_b[r0:r1], y[c0:c1]))


@nb.njit(cache=True, fastmath=True)
def cholesky_solve_inplace(chol, b):
    """Solve ``A x = b`` in place with the packed factor of :func:`factor`."""
    n = b.size
    u = (chol.size // n - 1) // 2
    nu = n * u
    # forward: U^T y = b
    for j in range(n):
        lo = max(0, u - j)
        b[j] = (b[j] - _dot(chol[j * u + lo : j * u + u], b[j - u + lo : j])) * chol[2 * nu + j]
    # backward: U x = y
    for i in range(n - 1, -1, -1):
        m = min(u, n - 1 - i)
        base = nu + i * u
        b[i] = (b[i] - _dot(chol[base : base + m], b[i + 1 : i + 1 + m])) * chol[2 * nu + i]


def factor(ab: np.ndarray) -> np.ndarray:
    """Packed Cholesky factor (see module notes) of a symmetric positive definite band matrix.

    The factorisation is LAPACK's ``pbtrf`` through ``scipy.linalg.cholesky_banded``.

    Raises
    ------
    numpy.linalg.LinAlgError
        If the matrix is not positive definite (e.g. a mechanism: an unsupported span).
    """
    cb = scipy.linalg.cholesky_banded(np.ascontiguousarray(ab), lower=False)
    u = cb.shape[0] - 1
    n = cb.shape[1]
    fwd = np.zeros((n, u))
    bwd = np.zeros((n, u))
    for k in range(1, u + 1):  # U[i, i + k] = cb[u - k, i + k]
        d = cb[u - k, k:]
        fwd[k:, u - k] = d  # column j = i + k, row i = j - k -> slot u - k
        bwd[: n - k, k - 1] = d  # row i, column i + k -> slot k - 1
    return np.concatenate([fwd.ravel(), bwd.ravel(), 1.0 / cb[u]])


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
