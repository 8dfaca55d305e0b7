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
from ._kernels import _passage_scratch, modal_forces

__all__ = ["passage_maxima", "BOUND_SLACK"]


@nb.njit(cache=True, nogil=True)  # the two-step split is the point
def _recursion_ext(a, b, c, d, e, f, g, h, w2, c2, p, n_rows, qs, accs, ext, r0, col):
    """:func:`railbridge.modal._kernels._recursion` (without velocities), its operations
    exactly, with each acceleration also stored into the filter's work array ``ext`` at
    ``[r0 + i, col]``: the recursion's dependency chain leaves time for the store, and the
    copy row by row afterwards (the work array's lines fetched once more per passage) cost
    5 % of :func:`passage_maxima` (measured on the design check's batches)."""
    a2 = a * a + b * e
    b2 = a * b + b * f
    e2 = e * a + f * e
    f2 = e * b + f * f
    q = 0.0
    qd = 0.0
    qs[0] = 0.0
    accs[0] = p[0]
    ext[r0, col] = p[0]
    i = 1
    while i + 1 < n_rows:
        p0 = p[i - 1]
        p1 = p[i]
        p2 = p[i + 1]
        g0q = c * p0 + d * p1
        g0v = g * p0 + h * p1
        q1 = (a * q + b * qd) + g0q
        v1 = (e * q + f * qd) + g0v
        hq = (a * g0q + b * g0v) + (c * p1 + d * p2)
        hv = (e * g0q + f * g0v) + (g * p1 + h * p2)
        q2 = (a2 * q + b2 * qd) + hq
        v2 = (e2 * q + f2 * qd) + hv
        qs[i] = q1
        y1 = p1 - c2 * v1 - w2 * q1
        accs[i] = y1
        ext[r0 + i, col] = y1
        qs[i + 1] = q2
        y2 = p2 - c2 * v2 - w2 * q2
        accs[i + 1] = y2
        ext[r0 + i + 1, col] = y2
        q = q2
        qd = v2
        i += 2
    if i < n_rows:
        p0 = p[i - 1]
        p1 = p[i]
        q1 = (a * q + b * qd) + (c * p0 + d * p1)
        v1 = (e * q + f * qd) + (g * p0 + h * p1)
        qs[i] = q1
        y1 = p1 - c2 * v1 - w2 * q1
        accs[i] = y1
        ext[r0 + i, col] = y1


#: Slack of the bound that lets :func:`_backward_peaks` skip a step: the bound and the outputs
#: are sums of at most n_modes products, each within n_modes x 1.1e-16 of its exact value
#: (relative to the sum of |terms|), so a computed output exceeds the computed bound by at
#: most 2 n_modes x 1.1e-16 relative -- 1e-10 covers a thousand modes.
BOUND_SLACK = 1.0 + 1e-10


#: Rows of the work array observed together by :func:`_backward_peaks`: a block of a
#: passage's modes, gathered contiguous, makes each output's sums SIMD over the rows; 64 rows
#: of the widest batch (12 passages x 14 modes) stay in the level-1 cache from the filter's
#: pass.
BLOCK = 64
#: Steps observed together by the forward pass of :func:`passage_maxima` (the histories are
#: contiguous there; longer blocks spread the loops' set-up: measured 6 % of the kernel
#: against 64).
FBLOCK = 512
#: Consecutive outputs of the deck grid bounded together (:func:`_grid_groups`).
GROUP = 4
#: The rounding allowance of a group's bound (:func:`_grid_block`), relative to the row's
#: bound A: the computed |y_o| exceeds the exact by at most n_modes x 1.1e-16 A, the computed
#: centre and spread terms fall short of theirs by at most 3 n_modes x 1.1e-16 A (both at
#: most 2 A), so 1e-10 covers a thousand modes, as :data:`BOUND_SLACK`.
GROUP_SLACK = 1e-10


@nb.njit(cache=True, nogil=True)
def _columns(ht, a, b):
    """Columns ``a`` .. ``b - 1`` of ``ht`` (n_modes, n_obs) as rows (b - a, n_modes),
    contiguous over the modes."""
    m = ht.shape[0]
    h = np.empty((b - a, m))
    for o in range(a, b):
        for n in range(m):
            h[o - a, n] = ht[n, o]
    return h


@nb.njit(cache=True, nogil=True, inline="always")
def _reaches(y, cnt, t, ties):
    """Whether some |y[r]|, r < ``cnt``, exceeds ``t`` (or equals it when ``ties``): a test
    without branches, SIMD, that spares the scans in order where nothing changes."""
    hit = False
    if ties:
        for r in range(cnt):
            hit |= abs(y[r]) >= t
    else:
        for r in range(cnt):
            hit |= abs(y[r]) > t
    return hit


@nb.njit(cache=True, nogil=True, inline="always")
def _gather(x, r0, cnt, c0, m, buf):
    """``buf[n, r] = x[r0 + r, c0 + n]`` for r < ``cnt``, n < ``m``: a block of one passage's
    modes with the rows contiguous."""
    for n in range(m):
        bn = buf[n]
        for r in range(cnt):
            bn[r] = x[r0 + r, c0 + n]


@nb.njit(cache=True, nogil=True, inline="always")
def _sums(buf, a, h, cnt, y):
    """``y[r] = sum_n h[n] buf[n, a + r]`` for r < ``cnt``, summed in mode order from 0.0 (the
    order of :func:`observe_rows`), SIMD over r (unsigned indices, see
    :func:`railbridge.modal._kernels.modal_forces`)."""
    uc = np.uintp(cnt)
    ua = np.uintp(a)
    for r in range(uc):
        y[r] = 0.0
    for n in range(h.size):
        hn = h[n]
        bn = buf[n]
        for r in range(uc):
            y[r] += hn * bn[ua + r]


@nb.njit(cache=True, nogil=True, inline="always")
def _abs_sums(buf, h, cnt, y):
    """``y[r] = sum_n h[n] |buf[n, r]|`` (the bound of :func:`_backward_peaks`), as
    :func:`_sums`."""
    uc = np.uintp(cnt)
    for r in range(uc):
        y[r] = 0.0
    for n in range(h.size):
        hn = h[n]
        bn = buf[n]
        for r in range(uc):
            y[r] += hn * abs(bn[r])


@nb.njit(cache=True, nogil=True)
def _grid_groups(hgrid, hmax):
    """Of the deck grid's outputs (``hgrid``: (n_grid, n_modes), their columns of ht) in
    groups of :data:`GROUP` consecutive ones, per group and mode the centre ``hc`` = (max +
    min) / 2 of the outputs' coefficients and their largest distance ``hd`` from it: then
    |y_o| <= |sum_n hc_n x_n| + sum_n hd_n |x_n| for every o of the group, close when the
    outputs (neighbouring points of the deck) see the modes alike."""
    n_grid, m = hgrid.shape
    n_groups = (n_grid + GROUP - 1) // GROUP
    hc = np.empty((n_groups, m))
    hd = np.zeros((n_groups, m))
    for g in range(n_groups):
        o1 = min(n_grid, (g + 1) * GROUP)
        for n in range(m):
            lo = hgrid[g * GROUP, n]
            hi = lo
            for o in range(g * GROUP, o1):
                lo = min(lo, hgrid[o, n])
                hi = max(hi, hgrid[o, n])
            c = 0.5 * (hi + lo)
            hc[g, n] = c
            for o in range(g * GROUP, o1):
                hd[g, n] = max(hd[g, n], abs(hgrid[o, n] - c))
    return hc, hd


@nb.njit(cache=True, nogil=True)
def _grid_block(x, i0, j0, cnt, c0, hmax, hgrid, hc, hd, n_full, buf, sel, s, top):
    """The deck grid's outputs (``hgrid``: their columns of ht as rows; ``hc``, ``hd``:
    :func:`_grid_groups`) at the rows ``i0`` .. ``i0 + cnt - 1`` of ``x`` (the steps j0 ..)
    of one passage (modes in columns ``c0`` ..) into ``top`` (value, output, step): the
    largest |y_o|, then the smallest o, then the smallest step, as the exhaustive search over
    every o and step would choose.

    A row whose bound A = sum_n ``hmax[n]`` |x_n| (with :data:`BOUND_SLACK`) stays below the
    best so far cannot hold it nor a tie and is left out; the others are gathered (``buf``,
    ``sel`` their steps).  A group of outputs is then skipped where its bound |sum_n hc_n
    x_n| + sum_n hd_n |x_n| + :data:`GROUP_SLACK` A stays below the best at every gathered
    row; otherwise each of its outputs is summed over them at once (:func:`_sums`) and its
    values scanned where one reaches the best.  ``s``: scratch (4, :data:`BLOCK`)."""
    m = hmax.size
    y, ab, s1, s2 = s[0], s[1], s[2], s[3]
    _gather(x, i0, cnt, c0, m, buf)
    _abs_sums(buf, hmax, cnt, y)
    t = top[0]
    k = 0
    for r in range(cnt):
        if y[r] * BOUND_SLACK >= t:
            for n in range(m):
                buf[n, k] = buf[n, r]
            ab[k] = y[r]
            sel[k] = j0 + r
            k += 1
    n_grid = hgrid.shape[0]
    for g in range(hc.shape[0]):
        _sums(buf, 0, hc[g], k, s1)
        _abs_sums(buf, hd[g], k, s2)
        t = top[0]
        hit = False
        for r in range(k):
            hit |= (abs(s1[r]) + s2[r]) + GROUP_SLACK * ab[r] >= t
        if not hit:
            continue
        for og in range(g * GROUP, min(n_grid, (g + 1) * GROUP)):
            o = n_full + og
            _sums(buf, 0, hgrid[og], k, y)
            if not _reaches(y, k, top[0], True):
                continue
            for r in range(k):
                v = abs(y[r])
                j = sel[r]
                if v > top[0] or (v == top[0] and (o < top[1] or (o == top[1] and j < top[2]))):
                    top[0] = v
                    top[1] = o
                    top[2] = j


@nb.njit(cache=True, nogil=True)
def _backward_peaks(sos, zi, x, ext_len, padlen, n_rows, m, ht, n_full, hmax, best, idx, top):
    """:func:`_sosfilt_lanes_backward` (names without a module: :mod:`._kernels`) of the work
    array ``x`` (rows, B m: passage b's modes in columns b m .. b m + m - 1, odd-extended,
    forward-filtered), in place, and the filtered outputs (the sums of :func:`observe_rows`,
    y_o = sum_n ht[n, o] x_n) for the samples i < ``n_rows[b]`` of each passage b:

    * outputs o < ``n_full``: ``best[b, o]`` = max_i |y_o(t_i)| and ``idx[b, o]`` its first i,
      observed a block of :data:`BLOCK` rows at a time as soon as the pass has filtered it
      (the rows are still in cache);
    * the others (the deck grid) together: ``top[b]`` = (max over them and i of |y_o(t_i)|,
      the first such o, the first i of that o), as ``max`` over the outputs' ``argmax``
      rows would choose.  The bound sum_n ``hmax[n]`` |x_n| >= |y_o| (``hmax``: max over
      those o of |ht[n, o]|) is summed per row with the block's other sums and its largest
      value kept per block; after the pass the blocks are visited by decreasing bound and
      only those whose bound (with :data:`BOUND_SLACK`) reaches the best so far are
      evaluated (:func:`_grid_block`): a skipped row cannot hold the maximum nor a tie, so
      the result is exact, and the grid costs n_modes x n_grid operations at a few blocks
      instead of at every step the bound of a single pass let through.
    """
    ns = sos.shape[0]
    rows, cols = x.shape
    nb_ = n_rows.size
    n_obs = ht.shape[1]
    grid = n_full < n_obs
    uc = np.uintp(cols)
    z0 = np.zeros((ns, cols))
    z1 = np.zeros((ns, cols))
    xc = np.empty(cols)
    buf = np.empty((m, BLOCK))
    y = np.empty(max(BLOCK, n_obs))
    hfull = _columns(ht, 0, n_full)
    hgrid = _columns(ht, n_full, n_obs)
    hc, hd = _grid_groups(hgrid, hmax)
    sel = np.empty(BLOCK, dtype=np.int64)
    sc = np.empty((4, BLOCK))
    n_blocks = (n_rows.max() + BLOCK - 1) // BLOCK
    bmax = np.full((nb_, n_blocks), -1.0)  # per passage and block: the largest row bound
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
        j0 = i - padlen
        if j0 < 0 or j0 % BLOCK != 0:
            continue
        # rows j0 .. j0 + BLOCK - 1 are filtered: observe them, each passage's rows from the
        # last down (the pass's order, so of equal values the earlier step wins)
        kb = j0 // BLOCK
        for b in range(nb_):
            cnt = min(BLOCK, n_rows[b] - j0)
            if cnt <= 0:
                continue
            c0 = b * m
            _gather(x, i, cnt, c0, m, buf)
            for o in range(n_full):
                _sums(buf, 0, hfull[o], cnt, y)
                bo = best[b, o]
                if not _reaches(y, cnt, bo, True):
                    continue
                ko = idx[b, o]
                for r in range(cnt - 1, -1, -1):
                    v = abs(y[r])
                    if v >= bo:
                        bo = v
                        ko = j0 + r
                best[b, o] = bo
                idx[b, o] = ko
            if grid:
                _abs_sums(buf, hmax, cnt, y)
                bm = -1.0
                for r in range(cnt):
                    bm = max(bm, y[r])
                bmax[b, kb] = bm
    if grid:
        for b in range(nb_):
            c0 = b * m
            for kb in np.argsort(-bmax[b]):
                if bmax[b, kb] * BOUND_SLACK < top[b, 0]:
                    break
                j0 = kb * BLOCK
                _grid_block(x, padlen + j0, j0, min(BLOCK, n_rows[b] - j0), c0, hmax, hgrid, hc, hd, n_full, buf,
                            sel, sc, top[b])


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
    raw acceleration are formed a block of steps at a time and compared, the recursion
    stores the modal accelerations straight into the filter's work array
    (:func:`_recursion_ext`), and its backward pass observes each block of rows as it
    finishes (:func:`_backward_peaks`).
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
    hfull = _columns(ht, 0, n_full)
    yd = np.empty(FBLOCK)
    ya = np.empty(FBLOCK)
    for b in range(nb_):
        n_rows = lengths[b]
        # _passage_modes with the recursion that also fills the work array
        p[:, :n_rows] = 0.0
        modal_forces(line_x, element_cubics, dt, pos0s[b], loads, speeds[b], n_rows - 1, steps, xi, p)
        for n in range(m):
            _recursion_ext(coef[n, 0], coef[n, 1], coef[n, 2], coef[n, 3], coef[n, 4], coef[n, 5], coef[n, 6],
                           coef[n, 7], omega2[n], two_zeta_omega[n], p[n], n_rows, qs[n], accs[n], ext, padlen, b * m + n)
        # a non-finite value, once in the recursion's state, stays there (finite coefficients):
        # the last step tells for the whole history
        for n in range(m):
            finite = finite and np.isfinite(qs[n, n_rows - 1]) and np.isfinite(accs[n, n_rows - 1])
        for o in range(n_full):  # displacement and raw acceleration, the sums of _observe
            bd = -1.0
            kd = 0
            br = -1.0
            for i0 in range(0, n_rows, FBLOCK):
                cnt = min(FBLOCK, n_rows - i0)
                _sums(qs, i0, hfull[o], cnt, yd)
                _sums(accs, i0, hfull[o], cnt, ya)
                # the scans, in order, only where a value beats the best so far
                if _reaches(yd, cnt, bd, False):
                    for r in range(cnt):
                        u = abs(yd[r])
                        if u > bd:
                            bd = u
                            kd = i0 + r
                if _reaches(ya, cnt, br, False):
                    for r in range(cnt):
                        br = max(br, abs(ya[r]))
            peaks[b, o, 0] = bd
            peaks[b, o, 2] = br
            at[b, o, 0] = kd
        # the odd extension's pads of sosfiltfilt_lanes, columns b m .. b m + m - 1 (the record
        # between them the recursion stored)
        c0 = b * m
        for i in range(padlen):
            for n in range(m):
                ext[i, c0 + n] = 2.0 * accs[n, 0] - accs[n, padlen - i]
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
