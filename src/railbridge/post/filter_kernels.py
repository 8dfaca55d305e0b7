"""Compiled zero-phase low-pass of acceleration records: ``scipy.signal.sosfiltfilt``'s
arithmetic (odd extension by ``padlen`` samples, initial states ``sosfilt_zi`` scaled by the
end sample, forward then backward through the second-order sections, transposed direct form
II) in numba, one record at a time (:func:`sosfiltfilt_columns`) or many side by side
(:func:`sosfiltfilt_lanes`, :func:`sosfiltfilt_flat`: the columns of a batch of passages in
SIMD lanes).  The same operations in the same order as scipy's compiled loop, so the same
bits on x86-64 (measured on every output of the bundled examples, tests/test_filters.py);
no ``fastmath`` (it would let the compiler reorder them).

Used by :func:`railbridge.post.filters.lowpass` (every method's filtered acceleration) and
by the modal kernels, which fuse the filter with the recursion
(:mod:`railbridge.modal._maxima`).  Imported when a run filters (reading a case file does
not load numba).
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["carve", "sosfiltfilt_columns", "sosfiltfilt_lanes", "sosfiltfilt_flat", "sosfilt_lanes",
           "sections_row", "start_backward"]


@nb.njit(cache=True, nogil=True)
def carve(work, offset, rows, cols):
    """``(view, next offset)``: a (rows, cols) float64 array from the flat scratch ``work`` at
    ``offset``, or a new one when ``work`` is too short.  Why scratch at all: a fresh array
    of a few MB is fresh pages, and a page fault costs microseconds on this virtual machine
    -- measured 6 of the 15 ms of the 33-speed sweep (benchmarks/bench_modal.py) when every
    call allocated its work arrays anew."""
    n = rows * cols
    if work.size >= offset + n:
        return work[offset:offset + n].reshape((rows, cols)), offset + n
    return np.empty((rows, cols)), offset


@nb.njit(cache=True, nogil=True)
def _sosfilt_inplace(sos, zi, scale, x):
    """Filter ``x`` in place through the second-order sections ``sos`` from the state
    ``zi * scale`` (transposed direct form II, the arithmetic of scipy's ``sosfilt``)."""
    ns = sos.shape[0]
    z = np.empty((ns, 2))
    for s in range(ns):
        z[s, 0] = zi[s, 0] * scale
        z[s, 1] = zi[s, 1] * scale
    for i in range(x.size):
        xc = x[i]
        for s in range(ns):
            xn = sos[s, 0] * xc + z[s, 0]
            z[s, 0] = sos[s, 1] * xc - sos[s, 4] * xn + z[s, 1]
            z[s, 1] = sos[s, 2] * xc - sos[s, 5] * xn
            xc = xn
        x[i] = xc


@nb.njit(cache=True, nogil=True)
def sosfiltfilt_columns(sos, zi, padlen, x, out):
    """``scipy.signal.sosfiltfilt(sos, x, axis=0)`` (odd extension by ``padlen`` samples,
    initial states ``zi`` = ``sosfilt_zi(sos)`` scaled by the first sample, forward then
    backward) of every column of ``x`` (n, n_cols) into ``out``; needs n > padlen."""
    n, cols = x.shape
    ext = np.empty(n + 2 * padlen)
    for c in range(cols):
        x0 = x[0, c]
        xe = x[n - 1, c]
        for i in range(padlen):
            ext[i] = 2.0 * x0 - x[padlen - i, c]
            ext[n + padlen + i] = 2.0 * xe - x[n - 2 - i, c]
        for i in range(n):
            ext[padlen + i] = x[i, c]
        _sosfilt_inplace(sos, zi, ext[0], ext)
        # backward: filter the reversed signal (reversed in place, filtered, reversed back)
        m = ext.size
        for i in range(m // 2):
            a = ext[i]
            ext[i] = ext[m - 1 - i]
            ext[m - 1 - i] = a
        _sosfilt_inplace(sos, zi, ext[0], ext)
        for i in range(n):
            out[i, c] = ext[m - 1 - padlen - i]


@nb.njit(cache=True, nogil=True, inline="always")
def sections_row(sos, z0, z1, xr, xc, uc):
    """One row ``xr`` of side-by-side columns through the second-order sections, in place
    (states ``z0``, ``z1``: (n_sections, n_columns); ``xc`` scratch; ``uc`` the column count
    as an unsigned index, see :func:`railbridge.modal._kernels.modal_forces`)."""
    for c in range(uc):
        xc[c] = xr[c]
    for s in range(sos.shape[0]):
        b0 = sos[s, 0]
        b1 = sos[s, 1]
        b2 = sos[s, 2]
        a1 = sos[s, 4]
        a2 = sos[s, 5]
        z0s = z0[s]
        z1s = z1[s]
        for c in range(uc):
            xv = xc[c]
            xn = b0 * xv + z0s[c]
            z0s[c] = b1 * xv - a1 * xn + z1s[c]
            z1s[c] = b2 * xv - a2 * xn
            xc[c] = xn
    for c in range(uc):
        xr[c] = xc[c]


@nb.njit(cache=True, nogil=True)
def sosfilt_lanes(sos, zi, x, lengths):
    """Filter every column of ``x`` (rows, C) in place, forward over its first
    ``lengths[c]`` rows (later rows are filtered too and are not results), from the state
    ``zi * x[0, c]`` (:func:`_sosfilt_inplace`'s arithmetic); the columns side by side, in
    SIMD (unsigned indices, see :func:`railbridge.modal._kernels.modal_forces`)."""
    ns = sos.shape[0]
    rows, cols = x.shape
    uc = np.uintp(cols)
    z0 = np.empty((ns, cols))
    z1 = np.empty((ns, cols))
    for s in range(ns):
        for c in range(uc):
            z0[s, c] = zi[s, 0] * x[0, c]
            z1[s, c] = zi[s, 1] * x[0, c]
    xc = np.empty(cols)
    for i in range(lengths.max()):
        xr = x[i]
        sections_row(sos, z0, z1, xr, xc, uc)


@nb.njit(cache=True, nogil=True)
def sosfilt_lanes_backward(sos, zi, x, lengths):
    """:func:`sosfilt_lanes` run backward in time: column c from row ``lengths[c] - 1``
    (its state there ``zi * x[lengths[c] - 1, c]``) up to row 0, in place; the rows below a
    column's length are filtered as well and then overwritten by the fresh start."""
    ns = sos.shape[0]
    rows, cols = x.shape
    uc = np.uintp(cols)
    z0 = np.zeros((ns, cols))
    z1 = np.zeros((ns, cols))
    xc = np.empty(cols)
    order = np.argsort(-lengths)  # the columns in the order they start
    k = 0
    for i in range(lengths.max() - 1, -1, -1):
        xr = x[i]
        k = start_backward(zi, lengths, order, k, i, xr, z0, z1)
        sections_row(sos, z0, z1, xr, xc, uc)


@nb.njit(cache=True, nogil=True, inline="always")
def start_backward(zi, lengths, order, k, i, xr, z0, z1):
    """The backward pass's fresh starts at row ``i``: the columns ``order[k:]`` (by decreasing
    length) whose last row is ``i`` get the state ``zi * xr[c]``; returns the next ``k``."""
    ns = zi.shape[0]
    while k < order.size and lengths[order[k]] - 1 == i:
        c = order[k]
        for s in range(ns):
            z0[s, c] = zi[s, 0] * xr[c]
            z1[s, c] = zi[s, 1] * xr[c]
        k += 1
    return k


@nb.njit(cache=True, nogil=True)
def sosfiltfilt_lanes(sos, zi, padlen, x, starts, lengths, work=None):
    """``scipy.signal.sosfiltfilt(sos, x[a:a + n, c], axis=0)`` of every column ``c`` of
    every passage ``b`` (rows ``a = starts[b]`` to ``a + n``, ``n = lengths[b]`` of ``x``
    (total_rows, n_cols)), all the passages' columns side by side; needs every length >
    padlen.  Returns the work array (rows, B n_cols): passage b's filtered column c is
    ``[padlen:padlen + n, b n_cols + c]``.

    Each column is odd-extended by ``padlen`` samples into the row-major work array (column j
    in rows 0 .. m_j - 1, zeros below), filtered forward from row 0 and backward from its own
    last row, in place (:func:`sosfiltfilt_columns`' arithmetic); the copy in runs row by row
    (the columns of a row are adjacent in memory)."""
    nb_, cols = lengths.size, x.shape[1]
    width = nb_ * cols
    ext_len = np.empty(width, dtype=np.int64)
    first = np.empty(width, dtype=np.int64)
    col = np.empty(width, dtype=np.int64)
    x0 = np.empty(width)
    xe = np.empty(width)
    for b in range(nb_):
        for c in range(cols):
            j = b * cols + c
            ext_len[j] = lengths[b] + 2 * padlen
            first[j] = starts[b]
            col[j] = c
            x0[j] = x[starts[b], c]
            xe[j] = x[starts[b] + lengths[b] - 1, c]
    n_ext = ext_len.max()
    n_min = lengths.min()
    if work is None:
        ext = np.empty((n_ext, width))
    else:
        ext, _ = carve(work, 0, n_ext, width)
    # row by row (the work array is larger than the cache: a column at a time would touch
    # every row's cache line once per column); the rows every column has in its record
    # without a branch
    for i in range(padlen):
        for j in range(width):
            ext[i, j] = 2.0 * x0[j] - x[first[j] + padlen - i, col[j]]
    for i in range(padlen, padlen + n_min):
        for j in range(width):
            ext[i, j] = x[first[j] + i - padlen, col[j]]
    for i in range(padlen + n_min, n_ext):
        for j in range(width):
            n = ext_len[j] - 2 * padlen
            a = first[j]
            c = col[j]
            if i < padlen + n:
                ext[i, j] = x[a + i - padlen, c]
            elif i < n + 2 * padlen:
                ext[i, j] = 2.0 * xe[j] - x[a + n - 2 - (i - n - padlen), c]
            else:
                ext[i, j] = 0.0
    sosfilt_lanes(sos, zi, ext, ext_len)
    sosfilt_lanes_backward(sos, zi, ext, ext_len)
    return ext


@nb.njit(cache=True, nogil=True)
def sosfiltfilt_flat(sos, zi, padlen, x, starts, lengths, out, work=None):
    """:func:`sosfiltfilt_lanes` into the rows of ``x``'s layout in ``out`` (its work array
    from the scratch ``work`` when given and long enough)."""
    ext = sosfiltfilt_lanes(sos, zi, padlen, x, starts, lengths, work)
    cols = x.shape[1]
    # in blocks of rows: a block of the work array stays in cache while each passage's rows
    # are copied out in order (a column at a time would fetch every cache line per column)
    block = 64
    n_max = lengths.max()
    for i0 in range(0, n_max, block):
        for b in range(lengths.size):
            a = starts[b]
            for i in range(i0, min(i0 + block, lengths[b])):
                r = padlen + i
                for c in range(cols):
                    out[a + i, c] = ext[r, b * cols + c]
