"""Compiled loops of the modal solver: the modal recursion of a batch of passages (the
zero-phase low-pass of the acceleration filter is :mod:`railbridge.post.filter_kernels`'; the
maxima without histories, for the design check and sweeps: :mod:`railbridge.modal._maxima`).

Imported by :mod:`railbridge.modal.solver` when a run starts (reading a case file does not
load numba).  No ``fastmath``: with it, a kernel compiled in one process and loaded from
numba's cache in another gave results that differed in the last bits (measured: fleet.csv of
serial and worker runs differed at 1e-16 on a cold cache), so a run's numbers depended on
which process ran it; without it they are bit for bit the same, at no measured cost (the
33-speed sweep 14.0 ms against 15.4 ms with fastmath, benchmarks/bench_modal.py).
"""

from __future__ import annotations

import numba as nb
import numpy as np

# the zero-phase filter is shared with every method's lowpass (railbridge.post.filters)
from ..post.filter_kernels import carve as _carve
from ..post.filter_kernels import sosfiltfilt_columns, sosfiltfilt_flat, sosfiltfilt_lanes

__all__ = ["modal_forces", "modal_passages", "observe_rows", "sosfiltfilt_columns", "sosfiltfilt_lanes", "sosfiltfilt_flat"]


@nb.njit(cache=True, nogil=True)
def _passage_scratch(work, offset, m, n_max, n_vel):
    """The per-passage work arrays of :func:`modal_passages` and
    :func:`~railbridge.modal._maxima.passage_maxima` from ``work`` at ``offset``: modal
    forces, coordinates and accelerations (m, n_max), velocities (m, n_vel), the step
    numbers 0 .. n_max - 1 and the load-sampling scratch (n_max,); then the next offset."""
    p, k = _carve(work, offset, m, n_max)
    qs, k = _carve(work, k, m, n_max)
    accs, k = _carve(work, k, m, n_max)
    vs, k = _carve(work, k, m, n_vel)
    steps, k = _carve(work, k, 1, n_max)
    xi, k = _carve(work, k, 1, n_max)
    steps = steps[0]
    for i in range(n_max):
        steps[i] = i
    return p, qs, accs, vs, steps, xi[0], k


@nb.njit(cache=True, nogil=True, inline="always")
def _first_step_at(x0, v, dt, inv_vdt, x, guess, last, inclusive):
    """The first step i >= ``guess`` with s_i = x0 + v (i dt) >= x (``> x`` when
    ``inclusive``), at most ``last + 1``; positions by the time integration's formula.

    s_i is monotonic in i, so the answer is ``g`` plus the count of steps from a guess ``g``
    below it that are still short of x: four probes from g = floor((x - x0) / (v dt)) - 1
    (``inv_vdt`` = 1 / (v dt); rounding moves the quotient by far less than a step, so the
    answer is g + 1 or g + 2), without the branches a search would mispredict (they made
    these bounds half the cost of the modal forces); a walk on from g + 4 keeps the answer
    exact should the guess ever fall short."""
    g = max(guess, int(np.floor((x - x0) * inv_vdt)) - 1)
    j = g
    for d in range(4):
        s = x0 + v * ((g + d) * dt)
        j += (s < x) | ((s == x) & inclusive)
    if j == g + 4:
        while j <= last:
            s = x0 + v * (j * dt)
            if s > x or (s == x and not inclusive):
                break
            j += 1
    return min(j, last + 1)


@nb.njit(cache=True, nogil=True)
def modal_forces(line_x, element_cubics, dt, pos0, loads, v, last, steps, xi, p):
    """``p[n, i] += sum_k F_k phi_n(s_k(t_i))`` for steps i = 0..last (``p``: (n_modes, >
    last)), s_k = pos0[k] + v t_i: the Hermite interpolation of mode n on element e is the
    cubic ``element_cubics[e, :, n]`` of the local coordinate xi (the projection
    ``phi_n^T F`` of the consistent nodal loads of
    :func:`~railbridge.fe.shape.add_moving_forces`).

    Axle by axle and element by element over the steps the axle spends in it: x[e] <= s <
    x[e + 1] as :func:`~railbridge.fe.shape.locate` decides (the last node belongs to the
    last element, beyond it the axle has left), with s by the time integration's formula (to
    rounding: fastmath may contract it); the steps of one element then run in a loop without
    branches, in SIMD (``steps`` = 0., 1., 2., ... and the scratch ``xi`` have > last
    entries; the indices are unsigned, so that no negative-index wrap-around stands in the
    vectoriser's way).
    """
    m = p.shape[0]
    n_el = line_x.size - 1
    x_first = line_x[0]
    inv_vdt = 1.0 / (v * dt)
    for k in range(loads.size):
        f = loads[k]
        x0 = pos0[k]
        i = _first_step_at(x0, v, dt, inv_vdt, x_first, 0, last, False)
        for e in range(n_el):
            if i > last:
                break
            lo = line_x[e]
            j = _first_step_at(x0, v, dt, inv_vdt, line_x[e + 1], i, last, e == n_el - 1)
            inv_h = 1.0 / (line_x[e + 1] - lo)
            ui = np.uintp(i)
            uj = np.uintp(j)
            for ii in range(ui, uj):
                xi[ii] = (x0 + v * (steps[ii] * dt) - lo) * inv_h
            for n in range(m):
                c0 = f * element_cubics[e, 0, n]
                c1 = f * element_cubics[e, 1, n]
                c2 = f * element_cubics[e, 2, n]
                c3 = f * element_cubics[e, 3, n]
                row = p[n]
                for ii in range(ui, uj):
                    x = xi[ii]
                    row[ii] += c0 + x * (c1 + x * (c2 + x * c3))
            i = j


@nb.njit(cache=True, nogil=True)  # the two-step split is the point
def _recursion(a, b, c, d, e, f, g, h, w2, c2, p, n_rows, qs, accs, vs, keep_v):
    """One mode from rest: ``s_{i+1} = Phi s_i + g_i`` with s = (q, q'), Phi = [[a, b], [e, f]]
    and g_i = (c p_i + d p_{i+1}, g p_i + h p_{i+1}) (:func:`recursion_coefficients`), into
    ``qs[i]`` = q(t_i) and ``accs[i]`` = q''(t_i) = p_i - c2 q'_i - w2 q_i, i < n_rows, and
    when ``keep_v`` into ``vs[i]`` = q'(t_i) (the recursion's own state: no extra arithmetic;
    the flag is loop-invariant, so the loop without the stores is what runs otherwise).

    Two steps per link of the dependency chain, ``s_{i+2} = Phi^2 s_i + (Phi g_i + g_{i+1})``,
    with ``s_{i+1}`` computed beside it from ``s_i``: the chain's latency, not the arithmetic,
    bounds a single recursion, and this halves it (measured 11.5 against 15.4 ns per step for
    five modes); the result differs from one step at a time by rounding (4e-14 relative)."""
    a2 = a * a + b * e
    b2 = a * b + b * f
    e2 = e * a + f * e
    f2 = e * b + f * f
    q = 0.0
    qd = 0.0
    qs[0] = 0.0
    accs[0] = p[0]
    if keep_v:
        vs[0] = 0.0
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
        accs[i] = p1 - c2 * v1 - w2 * q1
        qs[i + 1] = q2
        accs[i + 1] = p2 - c2 * v2 - w2 * q2
        if keep_v:
            vs[i] = v1
            vs[i + 1] = v2
        q = q2
        qd = v2
        i += 2
    if i < n_rows:
        p0 = p[i - 1]
        p1 = p[i]
        q1 = (a * q + b * qd) + (c * p0 + d * p1)
        v1 = (e * q + f * qd) + (g * p0 + h * p1)
        qs[i] = q1
        accs[i] = p1 - c2 * v1 - w2 * q1
        if keep_v:
            vs[i] = v1


@nb.njit(cache=True, nogil=True)
def _passage_modes(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0, loads, v, n_rows, steps, xi,
                   p, qs, accs, vs, keep_v):
    """Steps 1 and 2 of :func:`modal_passages` for one passage (axles at ``pos0`` [m] at t = 0,
    speed ``v`` [m/s]): the modal forces into ``p`` and each mode's recursion into ``qs``,
    ``accs`` (and ``vs`` when ``keep_v``), all (n_modes, >= n_rows), mode by mode."""
    m = omega2.size
    p[:, :n_rows] = 0.0
    modal_forces(line_x, element_cubics, dt, pos0, loads, v, n_rows - 1, steps, xi, p)
    for n in range(m):
        _recursion(coef[n, 0], coef[n, 1], coef[n, 2], coef[n, 3], coef[n, 4], coef[n, 5], coef[n, 6],
                   coef[n, 7], omega2[n], two_zeta_omega[n], p[n], n_rows, qs[n], accs[n], vs[n], keep_v)


@nb.njit(cache=True, nogil=True)
def _observe(x, y, ht, a, n_rows, out_x, out_y):
    """``out_x[a + i, o] = sum_n ht[n, o] x[n, i]`` for i < n_rows (``x``: (n_modes, >= n_rows)
    modal histories), summed in mode order from 0.0 whichever loop runs, and the same of
    ``y`` into ``out_y`` in the same loops (``y`` may be ``x`` with ``out_y`` of no rows:
    then only ``out_x``)."""
    m = ht.shape[0]
    n_obs = ht.shape[1]
    both = out_y.shape[0] > 0
    if n_obs < 4:  # few outputs: along the steps (SIMD over i; unsigned indices, see modal_forces)
        ua = np.uintp(a)
        un = np.uintp(n_rows)
        for o in range(n_obs):
            for i in range(un):
                out_x[ua + i, o] = 0.0
            if both:
                for i in range(un):
                    out_y[ua + i, o] = 0.0
            for n in range(m):
                h = ht[n, o]
                xr = x[n]
                yr = y[n]
                if both:
                    for i in range(un):
                        out_x[ua + i, o] += h * xr[i]
                        out_y[ua + i, o] += h * yr[i]
                else:
                    for i in range(un):
                        out_x[ua + i, o] += h * xr[i]
    else:  # many (the design check's deck grid): along the outputs (SIMD over o)
        for i in range(n_rows):
            r = a + i
            for o in range(n_obs):
                out_x[r, o] = 0.0
            for n in range(m):
                xv = x[n, i]
                for o in range(n_obs):
                    out_x[r, o] += ht[n, o] * xv
            if both:
                for o in range(n_obs):
                    out_y[r, o] = 0.0
                for n in range(m):
                    yv = y[n, i]
                    for o in range(n_obs):
                        out_y[r, o] += ht[n, o] * yv


@nb.njit(cache=True, nogil=True)
def modal_passages(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0s, loads, speeds, starts, lengths,
                   ht, disp_out, acc_out, qdd_out, vel_out, work):
    """Observed response of a batch of passages, each from rest.

    Passage ``b`` (axles at ``pos0s[b]`` [m] at t = 0, speed ``speeds[b]`` [m/s]) runs
    ``lengths[b] - 1`` steps of ``dt``; rows ``starts[b] + i`` of ``disp_out`` and ``acc_out``
    (float64 (total_rows, n_obs)) receive the observed displacement ``sum_n ht[n, o] q_n(t_i)``
    and acceleration ``sum_n ht[n, o] q_n''(t_i)``, t_i = i dt; when ``vel_out`` has rows
    (float64 (total_rows, n_obs), else (0, n_obs)) the observed velocity ``sum_n ht[n, o]
    q_n'(t_i)``, and when ``qdd_out`` has rows (float64 (total_rows, n_modes), else (0,
    n_modes)) ``q_n''(t_i)`` itself.

    Per passage (its modal forces and coordinates stay in cache):

    1. the modal forces at every step (:func:`modal_forces`);
    2. mode by mode, the exact recursion ``coef`` (:func:`recursion_coefficients`) for the
       load sampled at the step ends and linear in between, and the acceleration from the
       equation of motion at t_i, ``p_n - 2 zeta_n omega_n q_n' - omega_n^2 q_n``
       (:func:`_recursion`; once the last axle has left, the load is zero and the recursion
       is the free vibration);
    3. the outputs ``y = sum_n (H phi_n) q_n`` (:func:`_observe`).

    ``work``: flat float64 scratch, reused between calls (:func:`work_size` doubles; shorter:
    allocated here).
    """
    m = omega2.size
    keep = qdd_out.shape[0] > 0
    keep_v = vel_out.shape[0] > 0
    n_max = lengths.max()
    p, qs, accs, vs, steps, xi, _ = _passage_scratch(work, 0, m, n_max, n_max if keep_v else 0)
    for b in range(speeds.size):
        a = starts[b]
        n_rows = lengths[b]
        _passage_modes(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0s[b], loads, speeds[b], n_rows,
                       steps, xi, p, qs, accs, vs, keep_v)
        _observe(qs, accs, ht, a, n_rows, disp_out, acc_out)
        if keep_v:
            _observe(vs, vs, ht, a, n_rows, vel_out, vel_out[:0])
        if keep:
            for i in range(n_rows):
                for n in range(m):
                    qdd_out[a + i, n] = accs[n, i]


@nb.njit(cache=True, nogil=True)
def observe_rows(x, ht, out):
    """``out = x @ ht`` for x (rows, n_modes), ht (n_modes, n_obs), row by row (a compiled
    loop, not BLAS: the products are thin, and a threaded BLAS on a busy machine costs more
    to wake than to compute)."""
    rows, m = x.shape
    n_obs = ht.shape[1]
    for r in range(rows):
        for o in range(n_obs):
            out[r, o] = 0.0
        for n in range(m):
            xv = x[r, n]
            for o in range(n_obs):
                out[r, o] += ht[n, o] * xv
