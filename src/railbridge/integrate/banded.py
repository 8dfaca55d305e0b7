"""Symmetric banded matrices: storage, products and Cholesky solves (numba kernels).

Storage is LAPACK's upper band form, the one ``scipy.linalg.cholesky_banded`` takes with
``lower=False``: for a symmetric ``A`` of half-bandwidth ``u``, ``ab`` has shape
``(u + 1, n)`` and ``ab[u + i - j, j] = A[i, j]`` for ``max(0, j - u) <= i <= j``.

Factorisation happens once per run in scipy (LAPACK ``pbtrf``); the per-step work -- products
and the two triangular solves -- is here, compiled, because a scipy call per step would cost
more than the step's arithmetic.  The kernels take flat layouts derived from the band
storage (:func:`factor`, :func:`band_csr`).
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.linalg
import scipy.sparse

from ._simd import vadd, vfma, vfms, vload, vscale, vstore, vsub, vzeros

__all__ = [
    "cholesky_solve_inplace",
    "band_csr",
    "csr_matvec_add_many",
    "csr_matvec2_add_many",
    "factor_profile",
    "cholesky_solve_many",
    "factor",
    "dense_to_band",
    "band_to_sparse",
]


# Compiled solves work on a *flat* packed factor: numba vectorises loops over contiguous
# slices, not the strided inner loops of the 2-D band storage (5-8x slower here).  Layout:
#   chol  (n * (2u + 1),):       [ fwd (n*u) | bwd (n*u) | 1/diag (n) ] of A = U^T U, with
#                                fwd[j*u + k] = U[j - u + k, j] (column j above the diagonal)
#                                bwd[i*u + k] = U[i, i + 1 + k] (row i right of the diagonal)
# Entries outside the matrix are zero, so the edge rows only shorten the loops.


@nb.njit(cache=True, fastmath=True, inline="always")
def _dot(a, b):
    # on slices LLVM sees two contiguous, non-overlapping operands and vectorises the sum
    s = 0.0
    for k in range(a.size):
        s += a[k] * b[k]
    return s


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



# Batched variants: B right-hand sides at once, lane-interleaved (x[i * B + b] is entry i of
# member b, see ._simd), B = len(lanes) fixed at compile time.  Each matrix entry is loaded
# once for the whole batch and multiplies a B-wide vector; the substitutions' dependency
# chain (row j needs row j - 1) is shared by the batch.  Band matrices of track models are
# sparse inside the band (the 390-DOF, u = 15 model: K fills 17 % of it, C 9 %, the factor
# 30 %), so the products take the matrices as CSR without zeros (band_csr) and the solve
# skips the leading / trailing zeros of each factor row (factor_profile).  Summation order
# differs from the single-vector kernels above (fastmath reassociation, several partial
# sums per row to shorten the FMA latency chains): results agree to rounding, not bitwise.


def band_csr(*abs_: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(indptr, indices, data_1, data_2, ...)``: the full symmetric band matrices ``abs_``
    (same shape) in CSR form on the union of their non-zero patterns, int64 / int64 /
    float64 arrays; the layout of the batched products.  Sharing the pattern lets
    :func:`csr_matvec2_add_many` form ``A x + B y`` in one loop per row."""
    mats = [band_to_sparse(ab).tocsr() for ab in abs_]
    pattern = abs(mats[0])
    for a in mats[1:]:
        pattern = pattern + abs(a)
    pattern = pattern.tocsr()
    pattern.eliminate_zeros()
    pattern.sort_indices()
    indptr = np.ascontiguousarray(pattern.indptr, dtype=np.int64)
    indices = np.ascontiguousarray(pattern.indices, dtype=np.int64)
    rows = np.repeat(np.arange(pattern.shape[0]), np.diff(indptr))
    data = [np.asarray(a[rows, indices], dtype=np.float64).ravel() for a in mats]
    return (indptr, indices, *data)


@nb.njit(cache=True, fastmath=True)
def csr_matvec_add_many(indptr, indices, a, x, scale, out, lanes):
    """``out += scale * A @ X`` for ``A`` in CSR form (:func:`band_csr`, values ``a``) and
    ``B = len(lanes)`` lane-interleaved vectors ``X``."""
    nl = len(lanes)
    for i in range(indptr.size - 1):
        s0 = vzeros(lanes)
        s1 = vzeros(lanes)
        p = indptr[i]
        end = indptr[i + 1]
        while p + 2 <= end:
            s0 = vfma(s0, a[p], vload(x, indices[p] * nl, lanes))
            s1 = vfma(s1, a[p + 1], vload(x, indices[p + 1] * nl, lanes))
            p += 2
        if p < end:
            s0 = vfma(s0, a[p], vload(x, indices[p] * nl, lanes))
        vstore(out, i * nl, vfma(vload(out, i * nl, lanes), scale, vadd(s0, s1)))


@nb.njit(cache=True, fastmath=True)
def csr_matvec2_add_many(indptr, indices, a, x, b, y, scale, out, lanes):
    """``out += scale * (A @ X + B @ Y)`` for two matrices on one CSR pattern (values ``a``,
    ``b``, :func:`band_csr`): one loop per row, two products per entry."""
    nl = len(lanes)
    for i in range(indptr.size - 1):
        sa = vzeros(lanes)
        sb = vzeros(lanes)
        for p in range(indptr[i], indptr[i + 1]):
            c = indices[p] * nl
            sa = vfma(sa, a[p], vload(x, c, lanes))
            sb = vfma(sb, b[p], vload(y, c, lanes))
        vstore(out, i * nl, vfma(vload(out, i * nl, lanes), scale, vadd(sa, sb)))


def factor_profile(chol: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Non-zero extent of the rows of a packed factor (:func:`factor`), for
    :func:`cholesky_solve_many`: ``first[j]`` is the first non-zero slot of forward row
    ``j`` (``u`` if none), ``stop[i]`` one past the last non-zero slot of backward row ``i``
    (0 if none)."""
    u = (chol.size // n - 1) // 2 if n else 0
    first = np.full(n, u, dtype=np.int64)
    stop = np.zeros(n, dtype=np.int64)
    if u:
        fwd = chol[: n * u].reshape(n, u) != 0.0
        bwd = chol[n * u : 2 * n * u].reshape(n, u) != 0.0
        rows = fwd.any(axis=1)
        first[rows] = np.argmax(fwd[rows], axis=1)
        rows = bwd.any(axis=1)
        stop[rows] = u - np.argmax(bwd[rows, ::-1], axis=1)
    return first, stop


@nb.njit(cache=True, fastmath=True, inline="always")
def _dot_many(coef, c0, x, x0, k0, k1, lanes):
    """``sum_{k0 <= k < k1} coef[c0 + k] * X[x0 + k * B : ...]`` with four partial sums."""
    nl = len(lanes)
    s0 = vzeros(lanes)
    s1 = vzeros(lanes)
    s2 = vzeros(lanes)
    s3 = vzeros(lanes)
    k = k0
    while k + 4 <= k1:
        p = x0 + k * nl
        s0 = vfma(s0, coef[c0 + k], vload(x, p, lanes))
        s1 = vfma(s1, coef[c0 + k + 1], vload(x, p + nl, lanes))
        s2 = vfma(s2, coef[c0 + k + 2], vload(x, p + 2 * nl, lanes))
        s3 = vfma(s3, coef[c0 + k + 3], vload(x, p + 3 * nl, lanes))
        k += 4
    while k < k1:
        s0 = vfma(s0, coef[c0 + k], vload(x, x0 + k * nl, lanes))
        k += 1
    return vadd(vadd(s0, s1), vadd(s2, s3))


@nb.njit(cache=True, fastmath=True)
def cholesky_solve_many(chol, profile, b, lanes):
    """Solve ``A X = B`` in place for ``len(lanes)`` lane-interleaved right-hand sides, with
    the packed factor of :func:`factor` and its :func:`factor_profile`.

    The neighbour row just computed (the head of the recurrence) is kept in registers and
    enters each row's sum last, so a row waits for its predecessor through one multiply-add
    and one multiply only; the older rows' terms are summed ahead of it.
    """
    first, stop = profile
    nl = len(lanes)
    n = b.size // nl
    u = (chol.size // n - 1) // 2
    nu = n * u
    if u == 0:  # diagonal matrix: A = U^T U with U = diag(1 / chol)
        for j in range(n):
            vstore(b, j * nl, vscale(chol[j], vscale(chol[j], vload(b, j * nl, lanes))))
        return
    # forward: U^T y = b; fwd[j*u + k] multiplies row j - u + k, k = u - 1 is row j - 1
    # (zero for j = 0, where prev is the zero vector)
    prev = vzeros(lanes)
    for j in range(n):
        s = _dot_many(chol, j * u, b, (j - u) * nl, first[j], u - 1, lanes)
        t = vfms(vsub(vload(b, j * nl, lanes), s), chol[j * u + u - 1], prev)
        prev = vscale(chol[2 * nu + j], t)
        vstore(b, j * nl, prev)
    # backward: U x = y; bwd[i*u + k] multiplies row i + 1 + k, k = 0 is row i + 1 (zero
    # for i = n - 1)
    prev = vzeros(lanes)
    for i in range(n - 1, -1, -1):
        base = nu + i * u
        s = _dot_many(chol, base, b, (i + 1) * nl, 1, stop[i], lanes)
        t = vfms(vsub(vload(b, i * nl, lanes), s), chol[base], prev)
        prev = vscale(chol[2 * nu + i], t)
        vstore(b, i * nl, prev)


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
