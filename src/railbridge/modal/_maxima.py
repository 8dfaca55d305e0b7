"""Compiled maxima of a batch of modal passages without their histories (what the design
check reads: :func:`railbridge.modal.solver.passage_maxima`), from the loops of
:mod:`railbridge.modal._kernels` -- the same arithmetic, so the same bits as the histories'
maxima.  No ``fastmath``, for the reason given there.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..post.filter_kernels import carve as _carve
from ..post.filter_kernels import sections_row as _sections_row
from ..post.filter_kernels import sosfilt_lanes as _sosfilt_lanes
from ..post.filter_kernels import start_backward as _start_backward
from ._kernels import _passage_modes, _passage_scratch

__all__ = ["passage_maxima", "BOUND_SLACK"]


#: Slack of the bound that lets :func:`_backward_peaks` skip a step: the bound and the outputs
#: are sums of at most n_modes products, each within n_modes x 1.1e-16 of its exact value
#: (relative to the sum of |terms|), so a computed output exceeds the computed bound by at
#: most 2 n_modes x 1.1e-16 relative -- 1e-10 covers a thousand modes.
BOUND_SLACK = 1.0 + 1e-10


@nb.njit(cache=True, nogil=True)
def _backward_peaks(sos, zi, x, ext_len, padlen, n_rows, m, ht, n_full, hmax, best, idx, top):
    """:func:`_sosfilt_lanes_backward` (names without a module: :mod:`._kernels`) of the work
    array ``x`` (rows, B m: passage b's modes in columns b m .. b m + m - 1, odd-extended,
    forward-filtered), each finished row observed at once (the sums of :func:`observe_rows`,
    y_o = sum_n ht[n, o] x_n) for the samples i < ``n_rows[b]`` of each passage b:

    * outputs o < ``n_full``: ``best[b, o]`` = max_i |y_o(t_i)| and ``idx[b, o]`` its first i;
    * the others (the deck grid) together: ``top[b]`` = (max over them and i of |y_o(t_i)|,
      the first such o, the first i of that o), as ``max`` over the outputs' ``argmax``
      rows would choose.  A step is skipped when the bound sum_n ``hmax[n]`` |x_n| >= |y_o|
      (``hmax``: max over those o of |ht[n, o]|), with :data:`BOUND_SLACK`, stays below the
      best so far: it cannot hold the maximum nor a tie, so the result is exact, and the
      grid costs n_modes operations at most steps instead of n_modes x n_grid.

    The rows run backward in time, so of equal values the later-visited (earlier) step wins."""
    ns = sos.shape[0]
    rows, cols = x.shape
    nb_ = n_rows.size
    n_obs = ht.shape[1]
    uc = np.uintp(cols)
    z0 = np.zeros((ns, cols))
    z1 = np.zeros((ns, cols))
    xc = np.empty(cols)
    y = np.empty(n_obs)
    for b in range(nb_):
        for o in range(n_obs):
            best[b, o] = -1.0
            idx[b, o] = 0
        top[b, 0] = -1.0
        top[b, 1] = n_obs
        top[b, 2] = 0
    order = np.argsort(-ext_len)  # the columns in the order they start
    k = 0
    for i in range(ext_len.max() - 1, -1, -1):
        xr = x[i]
        k = _start_backward(zi, ext_len, order, k, i, xr, z0, z1)
        _sections_row(sos, z0, z1, xr, xc, uc)
        j = i - padlen
        if j < 0:
            continue
        for b in range(nb_):
            if j >= n_rows[b]:
                continue
            c0 = b * m
            for o in range(n_full):
                yo = 0.0
                for n in range(m):
                    yo += ht[n, o] * xr[c0 + n]
                v = abs(yo)
                if v >= best[b, o]:
                    best[b, o] = v
                    idx[b, o] = j
            if n_full == n_obs:
                continue
            bound = 0.0
            for n in range(m):
                bound += hmax[n] * abs(xr[c0 + n])
            if bound * BOUND_SLACK < top[b, 0]:
                continue
            for o in range(n_full, n_obs):
                y[o] = 0.0
            for n in range(m):
                xv = xr[c0 + n]
                for o in range(n_full, n_obs):
                    y[o] += ht[n, o] * xv
            for o in range(n_full, n_obs):
                v = abs(y[o])
                if v > top[b, 0] or (v == top[b, 0] and o <= top[b, 1]):
                    top[b, 0] = v
                    top[b, 1] = o
                    top[b, 2] = j


@nb.njit(cache=True, nogil=True)
def passage_maxima(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0s, loads, speeds, lengths, ht,
                   n_full, sos, zi, padlen, peaks, at, top, work):
    """The maxima of :func:`modal_passages`' outputs (names without a module: :mod:`._kernels`),
    without their histories.

    For passage ``b`` and each of the first ``n_full`` outputs o (``ht``: (n_modes, n_obs))
    into ``peaks[b, o]`` (float64 (B, n_full, 3)): max_i |u_o(t_i)|, max_i |a_o(t_i)| of the
    acceleration low-passed by ``sos`` (zero phase, :func:`sosfiltfilt_lanes`; every length
    must exceed ``padlen``), and max_i |a_o(t_i)| raw; into ``at[b, o]`` (int64 (B, n_full,
    2)) the first step i of the displacement's and of the filtered acceleration's maximum
    (``argmax``'s choice).  Of the other outputs (the design check's deck grid, of which it
    reads the largest filtered acceleration only) into ``top[b]`` (float64 (B, 3)): that
    largest value, its output and its first step (:func:`_backward_peaks`).  Returns False
    if a response is not finite.

    The arithmetic is that of :func:`modal_passages` with the modal accelerations filtered
    (``qdd_out`` through :func:`sosfiltfilt_flat`) and observed (:func:`observe_rows`) as
    ``solver._lanes`` does -- the same operations in the same order -- so the maxima are
    those of its histories bit for bit.  What is saved is the histories: the displacement and
    raw acceleration are formed per step and compared, the modal accelerations go straight
    into the filter's work array, and its backward pass observes each row as it finishes.
    ``work``: flat float64 scratch reused between calls (see :func:`_carve`).
    """
    m = omega2.size
    n_obs = ht.shape[1]
    nb_ = speeds.size
    n_max = lengths.max()
    width = nb_ * m
    n_ext = n_max + 2 * padlen
    ext, k = _carve(work, 0, n_ext, width)
    p, qs, accs, vs, steps, xi, _ = _passage_scratch(work, k, m, n_max, 0)
    ext_len = np.empty(width, dtype=np.int64)
    for b in range(nb_):
        for n in range(m):
            ext_len[b * m + n] = lengths[b] + 2 * padlen
    # below each column's record the filter runs on zeros (they are not results); the rows
    # above are all written below
    for i in range(lengths.min() + 2 * padlen, n_ext):
        for j in range(width):
            if i >= ext_len[j]:
                ext[i, j] = 0.0
    finite = True
    for b in range(nb_):
        n_rows = lengths[b]
        _passage_modes(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0s[b], loads, speeds[b], n_rows,
                       steps, xi, p, qs, accs, vs, False)
        # a non-finite value, once in the recursion's state, stays there (finite coefficients):
        # the last step tells for the whole history
        for n in range(m):
            finite = finite and np.isfinite(qs[n, n_rows - 1]) and np.isfinite(accs[n, n_rows - 1])
        for o in range(n_full):  # displacement and raw acceleration, the sums of _observe
            bd = -1.0
            kd = 0
            br = -1.0
            for i in range(n_rows):
                u = 0.0
                ar = 0.0
                for n in range(m):
                    u += ht[n, o] * qs[n, i]
                    ar += ht[n, o] * accs[n, i]
                u = abs(u)
                if u > bd:
                    bd = u
                    kd = i
                br = max(br, abs(ar))
            peaks[b, o, 0] = bd
            peaks[b, o, 2] = br
            at[b, o, 0] = kd
        # the odd extension of sosfiltfilt_lanes, columns b m .. b m + m - 1, row by row (the
        # passage's columns share cache lines; a column at a time would touch each row's
        # line once per mode)
        c0 = b * m
        for i in range(padlen):
            for n in range(m):
                ext[i, c0 + n] = 2.0 * accs[n, 0] - accs[n, padlen - i]
        for i in range(n_rows):
            for n in range(m):
                ext[padlen + i, c0 + n] = accs[n, i]
        for i in range(padlen):
            for n in range(m):
                ext[n_rows + padlen + i, c0 + n] = 2.0 * accs[n, n_rows - 1] - accs[n, n_rows - 2 - i]
    _sosfilt_lanes(sos, zi, ext, ext_len)
    hmax = np.zeros(m)
    for n in range(m):
        for o in range(n_full, n_obs):
            hmax[n] = max(hmax[n], abs(ht[n, o]))
    best = np.empty((nb_, n_obs))
    idx = np.empty((nb_, n_obs), dtype=np.int64)
    _backward_peaks(sos, zi, ext, ext_len, padlen, lengths, m, ht, n_full, hmax, best, idx, top)
    for b in range(nb_):
        for o in range(n_full):
            peaks[b, o, 1] = best[b, o]
            at[b, o, 1] = idx[b, o]
    return finite
