"""Compiled section forces of a batch of modal passages (the mode-acceleration method of
:func:`railbridge.fe.section_forces.modal_maps`): the modal recursion, the static part of the
loads and the axles' local terms, all in one loop per passage, without histories in between.

What it replaces (before, measured on the 321-speed sweep of the reference viaduct: 0.9 s
of its 1.0 s of compute): a second pass of :func:`~._kernels.modal_passages` observing the
modal coordinates through an appended identity (a history of q'' and q' per passage), then
per passage from Python the static part (:func:`~._kernels.modal_forces` of the influence
vectors), the axles' terms (``fe._section_kernel.section_load_terms``, a located element per
axle and step), the rows ``static + A q'' + B q'`` (``modal_rows``) and the column extremes,
each a pass over arrays of (steps, sections) allocated per passage.  Here every term is the
same arithmetic in the same order -- the results are bit for bit those of that path
(tests/test_section_forces.py) -- on scratch that stays in cache:

* the recursion into the per-passage scratch (:func:`~._kernels._passage_modes`), q'' and
  q' normalised by ``+ 0.0`` (what the identity observation did: ``0.0 + 1 x``; it only
  turns -0.0 into +0.0);
* the static part by :func:`~._kernels.modal_forces` of the influence vectors' cubics;
* the axles' local terms axle by axle over the steps each spends in an element that holds
  sections (:func:`axle_terms`), the elements found as the modal forces find them;
* per section force ``(terms + static) + sum_n (A_n q''_n + B_n q'_n)``, a block of steps at
  a time, mode by mode, in SIMD along the sections, its extremes, and the histories of the
  output points only;
* with ``observe`` (:func:`modal_section_forces`) the outputs' histories from the same modal
  coordinates, so that a run with internal forces recurses its modes once.

No ``fastmath``, for the reason given in :mod:`._kernels`.
"""

from __future__ import annotations

import threading

import numba as nb
import numpy as np

from ..fe.shape import hermite
from ..post.filter_kernels import carve as _carve
from ._kernels import _first_step_at, _observe, _passage_modes, _passage_scratch

__all__ = ["BLOCK", "element_steps", "axle_terms", "static_rows", "passage_forces", "modal_section_forces"]


#: Steps of a passage whose section forces are formed together (:func:`passage_forces`): their
#: static part and axle terms, (BLOCK, 2 n_sec) each, stay in the core's cache while they are
#: summed, combined and scanned (a whole passage's, 3 MB on the reference viaduct, did not).
BLOCK = 256


@nb.njit(cache=True, nogil=True)
def element_steps(line_x, dt, pos0, v, last, out):
    """``out[k, e]`` (int64 (n_axles, n_el + 1)): the first step i <= ``last`` + 1 at which
    axle k (s = pos0[k] + v (i dt)) has reached element e, x[e] <= s (the last, ``out[k,
    n_el]``: has left the line, s > x[n_el]) -- the bounds :func:`~._kernels.modal_forces`
    walks, from the same probes (:func:`~._kernels._first_step_at`), so axle k is in element
    e at the steps ``out[k, e]`` .. ``out[k, e + 1] - 1``, the element ``locate`` finds."""
    n_el = line_x.size - 1
    inv_vdt = 1.0 / (v * dt)
    for k in range(pos0.size):
        x0 = pos0[k]
        i = _first_step_at(x0, v, dt, inv_vdt, line_x[0], 0, last, False)
        out[k, 0] = i
        for e in range(n_el):
            if i <= last:
                i = _first_step_at(x0, v, dt, inv_vdt, line_x[e + 1], i, last, e == n_el - 1)
            out[k, e + 1] = i


@nb.njit(cache=True, nogil=True)
def static_rows(line_x, cubics, dt, pos0, loads, v, bounds, cursor, r0, r1, steps, coefs, out):
    """``out[i - r0, c] += sum_k F_k z_c(s_k(t_i))`` for the steps r0 <= i < r1 (``out``:
    (>= r1 - r0, n_cols)): :func:`~._kernels.modal_forces`' terms in its order (axle by axle,
    element by element; the same arithmetic), the columns innermost, in SIMD -- the section
    forces are many columns, and an axle spends only ~h / (v dt) steps in an element, too
    few for SIMD along them.  ``cubics`` (n_el, 4, n_cols) on ``line_x``; ``bounds``: the
    axles' :func:`element_steps` on that line; ``cursor`` (n_axles,): per axle the first
    element that may still hold it (advanced here: blocks come in order); ``coefs``:
    scratch (4, n_cols)."""
    n_cols = out.shape[1]
    uc = np.uintp(n_cols)
    n_el = line_x.size - 1
    c0 = coefs[0]
    c1 = coefs[1]
    c2 = coefs[2]
    c3 = coefs[3]
    for k in range(loads.size):
        e = cursor[k]
        while e < n_el and bounds[k, e + 1] <= r0:
            e += 1
        cursor[k] = e
        f = loads[k]
        x0 = pos0[k]
        while e < n_el and bounds[k, e] < r1:
            i = max(bounds[k, e], r0)
            j = min(bounds[k, e + 1], r1)
            if j > i:
                lo = line_x[e]
                inv_h = 1.0 / (line_x[e + 1] - lo)
                ce = cubics[e]
                for c in range(uc):
                    c0[c] = f * ce[0, c]
                    c1[c] = f * ce[1, c]
                    c2[c] = f * ce[2, c]
                    c3[c] = f * ce[3, c]
                for ii in range(i, j):
                    x = (x0 + v * (steps[ii] * dt) - lo) * inv_h
                    row = out[ii - r0]
                    for c in range(uc):
                        row[c] += c0[c] + x * (c1[c] + x * (c2[c] + x * c3[c]))
            e += 1


@nb.njit(cache=True, nogil=True)
def axle_terms(line_x, dt, pos0, loads, v, bounds, cursor, r0, r1, ptr, order, sec_off, sec_x, out):
    """The axles' share of the section forces, ``out[i - r0, c]`` for the steps r0 <= i < r1
    (``out``: (>= r1 - r0, 2 n_sec)): moments in columns ``j``, shears in ``n_sec + j`` --
    the sums of ``railbridge.fe._section_kernel.section_load_terms`` (which see for the
    terms; it locates every axle at every step), in its order.

    Axle by axle (the order in which that kernel adds them), over the steps the axle spends in
    each element ``e`` that holds sections (``order[ptr[e]:ptr[e + 1]]``), from its
    :func:`element_steps` ``bounds`` on ``line_x`` (``cursor`` as :func:`static_rows`'): s =
    pos0 + v (i dt) is both kernels' formula, so the element is the one ``locate`` finds.  An
    element without sections takes no work: an axle contributes at a step only to the
    sections of its own element.  ``v`` > 0 [m/s]."""
    n_el = line_x.size - 1
    n_sec = sec_off.size
    for k in range(loads.size):
        e = cursor[k]
        while e < n_el and bounds[k, e + 1] <= r0:
            e += 1
        cursor[k] = e
        f = loads[k]
        if f == 0.0:
            continue
        x0 = pos0[k]
        while e < n_el and bounds[k, e] < r1:
            a0, a1 = ptr[e], ptr[e + 1]
            i = max(bounds[k, e], r0)
            j = min(bounds[k, e + 1], r1)
            if a1 > a0 and j > i:
                lo = line_x[e]
                h = line_x[e + 1] - lo
                for ii in range(i, j):
                    s = x0 + v * (ii * dt)
                    n1, n2, _, _ = hermite((s - lo) / h, h)
                    fw = f * n1
                    ft = f * n2
                    row = out[ii - r0]
                    for jj in range(a0, a1):
                        c = order[jj]
                        row[c] += sec_off[c] * fw - ft
                        row[n_sec + c] += fw
                        if s <= sec_x[c]:
                            row[c] -= f * (sec_x[c] - s)
                            row[n_sec + c] -= f
            e += 1


@nb.njit(cache=True, nogil=True)
def passage_forces(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0s, loads, speeds, starts, lengths,
                   z_line_x, z_cubics, sec_line_x, ptr, order, sec_off, sec_x, At, Bt, points,
                   moment_out, shear_out, hi, lo, ht, disp_out, acc_out, qdd_out, work):
    """Section forces of a batch of modal passages (module docstring).

    Passage ``b`` (axles ``pos0s[b]`` [m] at t = 0, ``loads`` [N], speed ``speeds[b]`` [m/s],
    ``lengths[b]`` steps from rest on the modes' ``line_x`` / ``element_cubics`` /
    ``coef``, as :func:`~._kernels.modal_passages`): the section force c (moments of the
    n_sec sections, then their shears) at step i is

        F_c(t_i) = (T_c(t_i) + S_c(t_i)) + sum_n (At[n, c] q''_n(t_i) + Bt[n, c] q'_n(t_i))

    with the axles' local terms T (:func:`axle_terms`, on ``sec_line_x`` with ``ptr``,
    ``order``, ``sec_off``, ``sec_x``: ``DeckSections.by_element``, ``offset``, ``x``) and
    the static part S, the modal force of the influence vectors (:func:`static_rows` of
    ``z_cubics`` (n_el, 4, 2 n_sec) on ``z_line_x``), :data:`BLOCK` steps at a time.  Into
    ``hi[b, c]``, ``lo[b, c]`` its largest and smallest value over the steps (float64 (B,
    2 n_sec)); into rows ``starts[b] + i`` of ``moment_out`` and ``shear_out`` (float64
    (total rows, n_points)) the histories of the sections ``points`` (int64 (n_points,)).
    When ``sec_line_x`` is ``z_line_x`` (a line without zero-length elements) the axles'
    element steps are found once for both.

    When ``disp_out`` has rows, the same recursion also gives what
    :func:`~._kernels.modal_passages` writes for the observation ``ht`` (n_modes, n_obs)
    into rows ``starts[b] + i`` of ``disp_out``, ``acc_out`` (float64 (total rows, n_obs))
    and, when it has rows, ``qdd_out`` (float64 (total rows, n_modes)): the outputs' histories
    without a second recursion (the same calls on the same coordinates, so the same bits;
    tests/test_modal_shared.py).  Pass arrays of no rows otherwise.  ``work``: flat float64
    scratch (shorter: allocated here).  Returns False if a response is not finite."""
    m = omega2.size
    n_cols = At.shape[1]
    uc = np.uintp(n_cols)
    n_sec = n_cols // 2
    n_max = lengths.max()
    n_ax = loads.size
    p, qs, accs, vs, steps, xi, k = _passage_scratch(work, 0, m, n_max, n_max)
    static, k = _carve(work, k, BLOCK, n_cols)
    terms, k = _carve(work, k, BLOCK, n_cols)
    flat_static = static.reshape(BLOCK * n_cols)
    flat_terms = terms.reshape(BLOCK * n_cols)
    coefs, k = _carve(work, k, 4, n_cols)
    n_points = points.size
    same_line = sec_line_x is z_line_x
    z_bounds = np.empty((n_ax, z_line_x.size), dtype=np.int64)
    s_bounds = z_bounds if same_line else np.empty((n_ax, sec_line_x.size), dtype=np.int64)
    z_cursor = np.empty(n_ax, dtype=np.int64)
    s_cursor = np.empty(n_ax, dtype=np.int64)
    finite = True
    for b in range(speeds.size):
        n_rows = lengths[b]
        v = speeds[b]
        pos0 = pos0s[b]
        _passage_modes(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0, loads, v, n_rows,
                       steps, xi, p, qs, accs, vs, True)
        # a non-finite value, once in the recursion's state, stays there: the last step tells
        for n in range(m):
            finite = finite and np.isfinite(accs[n, n_rows - 1]) and np.isfinite(vs[n, n_rows - 1])
        a = starts[b]
        if disp_out.shape[0] > 0:  # the outputs from these coordinates, as modal_passages observes them
            _observe(qs, accs, ht, a, n_rows, disp_out, acc_out)
            for i in range(n_rows if qdd_out.shape[0] > 0 else 0):
                for n in range(m):
                    qdd_out[a + i, n] = accs[n, i]
        element_steps(z_line_x, dt, pos0, v, n_rows - 1, z_bounds)
        if not same_line:
            element_steps(sec_line_x, dt, pos0, v, n_rows - 1, s_bounds)
        z_cursor[:] = 0
        s_cursor[:] = 0
        top = hi[b]
        bottom = lo[b]
        for r0 in range(0, n_rows, BLOCK):
            r1 = min(r0 + BLOCK, n_rows)
            static[:r1 - r0] = 0.0
            terms[:r1 - r0] = 0.0
            static_rows(z_line_x, z_cubics, dt, pos0, loads, v, z_bounds, z_cursor, r0, r1, steps, coefs, static)
            axle_terms(sec_line_x, dt, pos0, loads, v, s_bounds, s_cursor, r0, r1, ptr, order, sec_off, sec_x, terms)
            for j in range((r1 - r0) * n_cols):  # T + S, the block's rows in one loop
                flat_terms[j] = flat_terms[j] + flat_static[j]
            # + (A_n q''_n + B_n q'_n), mode by mode over the block's rows (q'' and q' as
            # observed through the identity: 0.0 + 1 x, -0.0 becomes +0.0): each row's terms
            # in the same order as row by row, but a row's next term is not waiting on the
            # store of the previous one (that chain through memory, row by row, was a third
            # of the kernel's time; measured 9 % less for the whole kernel)
            for n in range(m):
                ar = At[n]
                br = Bt[n]
                qa_n = accs[n]
                qv_n = vs[n]
                for i in range(r0, r1):
                    qa = qa_n[i] + 0.0
                    qv = qv_n[i] + 0.0
                    row = terms[i - r0]
                    for c in range(uc):
                        row[c] += ar[c] * qa + br[c] * qv
            for i in range(r0, r1):
                row = terms[i - r0]
                if i == 0:
                    for c in range(uc):
                        top[c] = row[c]
                        bottom[c] = row[c]
                else:  # column_extremes' scan, column by column: the first of equal values stays
                    # (as selects, not branches: stored unconditionally, the loop runs in SIMD --
                    # measured half the time of the branches' form -- with the same result)
                    for c in range(uc):
                        x = row[c]
                        t = top[c]
                        u = bottom[c]
                        top[c] = x if x > t else t
                        bottom[c] = x if x < u else u
                for j in range(n_points):
                    c = points[j]
                    moment_out[a + i, j] = row[c]
                    shear_out[a + i, j] = row[n_sec + c]
    return finite


_scratch = threading.local()


def _work(n: int) -> np.ndarray:
    """This thread's flat float64 scratch of at least ``n`` doubles, kept between calls (fresh
    pages cost their page faults, :func:`railbridge.post.filter_kernels.carve`)."""
    buf = getattr(_scratch, "buf", None)
    if buf is None or buf.size < n:
        buf = np.empty(int(n * 1.25) + 1024)
        _scratch.buf = buf
    return buf


def _distinct_sections(sec, z_cubics, At, Bt) -> tuple[np.ndarray, np.ndarray]:
    """``(keep, rank)``: the sections of ``sec`` that are not a repeat of an earlier one (an
    output point at a deck-grid section, as mid-span), ascending, and for every section the
    index in ``keep`` of the one computed for it.  Bit for bit the same inputs -- position,
    side, offset, element, the influence cubics and the modal maps of its moment and its
    shear -- give the same forces (each column's arithmetic is its own), so a repeat is
    computed once."""
    n = sec.n
    seen: dict[bytes, int] = {}
    keep = []
    rank = np.empty(n, dtype=np.int64)
    for j in range(n):
        key = b"".join(np.ascontiguousarray(a).tobytes() for a in (
            sec.x[j], sec.side[j], sec.offset[j], sec.element[j], z_cubics[:, :, j], z_cubics[:, :, n + j],
            At[:, j], At[:, n + j], Bt[:, j], Bt[:, n + j]))
        if key not in seen:
            seen[key] = len(keep)
            keep.append(j)
        rank[j] = seen[key]
    return np.array(keep, dtype=np.int64), rank


def modal_section_forces(basis, passages, sec, A: np.ndarray, B: np.ndarray, n_points: int, observe=None):
    """The section forces of modal ``passages`` (:func:`passage_forces`): ``(moment, shear,
    hi, lo, starts)`` -- the histories of the first ``n_points`` sections, all passages' rows
    in one block (passage b's from row ``starts[b]``, ``n_steps + 1`` rows), and per passage
    the extremes of every section force, float64 (n_passages, 2 n_sec).

    ``basis``: the :class:`~railbridge.modal.basis.ModalBasis`; ``sec``: the
    :class:`~railbridge.fe.section_forces.DeckSections`; ``A``, ``B``: their
    :func:`~railbridge.fe.section_forces.modal_maps`.  The passages share their axle loads
    and move forward at constant speed.  ``observe``: ``(ht, disp, acc, qdd)`` to be filled,
    from the same recursion, as :func:`~._kernels.modal_passages` fills them (the outputs'
    histories of the same passages, rows from the same ``starts``; :func:`passage_forces`),
    or None.  Raises FloatingPointError for a response that is not finite."""
    from ..fe.shape import compact_line

    lengths = np.array([q.n_steps + 1 for q in passages], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    loads = np.ascontiguousarray(passages[0].loads, dtype=float)
    if any(q.loads.shape != loads.shape or np.any(q.loads != loads) for q in passages):
        raise ValueError("the passages of a batch must have the same axle loads")
    pos0s = np.ascontiguousarray(np.stack([q.pos0 for q in passages]), dtype=float)
    speeds = np.array([q.speed for q in passages], dtype=float)
    omega = 2 * np.pi * basis.frequencies
    z_line_x, z_cubics = compact_line(sec.line_x, sec.z_cubics)  # a chain's joints: no zero-length element
    At, Bt = np.ascontiguousarray(A.T), np.ascontiguousarray(B.T)
    n = sec.n
    keep, rank = _distinct_sections(sec, z_cubics, At, Bt)
    element = sec.element if sec.line_element is None else sec.line_element
    sub_el = element[keep]
    order = np.argsort(sub_el, kind="stable").astype(np.int64)
    ptr = np.searchsorted(sub_el[order], np.arange(sec.line_x.size)).astype(np.int64)
    m, n_max, total = basis.n_modes, int(lengths.max()), int(lengths.sum())
    n_points = int(n_points)
    # the kernel's columns: the moments of the distinct sections, then their shears, each
    # half padded to an even count with a section of zeros that no element holds (its
    # columns stay 0 and are dropped below): a multiple of four columns runs its loops in
    # SIMD to the end, where the odd remainder ran a scalar loop (measured 3 % of the kernel)
    nk = keep.size
    n_pad = nk + nk % 2
    n_cols = 2 * n_pad

    def columns(a):
        out = np.zeros(a.shape[:-1] + (n_cols,))
        out[..., :nk] = a[..., keep]
        out[..., n_pad:n_pad + nk] = a[..., n + keep]
        return out

    def sections(a):
        out = np.zeros(n_pad)
        out[:nk] = a[keep]
        return out

    moment = np.empty((total, n_points))
    shear = np.empty((total, n_points))
    hi = np.empty((len(passages), n_cols))
    lo = np.empty((len(passages), n_cols))
    work = _work(4 * m * n_max + 2 * n_max + (2 * BLOCK + 4) * n_cols)
    line = np.ascontiguousarray(z_line_x)
    if observe is None:
        observe = (np.empty((m, 0)), np.empty((0, 0)), np.empty((0, 0)), np.empty((0, m)))
    finite = passage_forces(basis.line_x, basis.element_cubics, basis.coefficients, omega * omega,
                            2 * basis.damping_ratios * omega, basis.dt, pos0s, loads, speeds, starts, lengths,
                            line, columns(z_cubics), line if z_line_x is sec.line_x else sec.line_x, ptr, order,
                            sections(sec.offset), sections(sec.x), columns(At), columns(Bt), rank[:n_points].copy(),
                            moment, shear, hi, lo, *observe, work)
    if not finite:
        speeds_kmh = ", ".join(f"{q.speed_kmh:g}" for q in passages)
        raise FloatingPointError(f"the modal section forces of a passage at {speeds_kmh} km/h are not finite")
    full = np.concatenate([rank, n_pad + rank])
    return moment, shear, hi[:, full], lo[:, full], starts
