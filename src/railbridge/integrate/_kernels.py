"""The compiled step loops of the schemes: one numba kernel per kernel family for a
lane-interleaved batch of members (``Integrator.integrate_many``) -- the generalized-alpha
family (:mod:`.newmark`), Wilson-theta (:mod:`.wilson`) and Bathe (:mod:`.bathe`) --
registered by family name in :data:`BATCHED_KERNELS` (a scheme names its family,
:mod:`.scheme`).

Kept apart from the schemes' parameters and validation so that reading a case file (which
builds the integrator to validate its parameters) does not import numba;
``Integrator.batched_kernel`` imports this module when a run starts.
"""

from __future__ import annotations

from typing import Any

import numba as nb
import numpy as np

from ._common import load_windows, loads_many, record_many
from .banded import cholesky_solve_many, csr_matvec2_add_many, csr_matvec_add_many

__all__ = ["alpha_kernel_many", "wilson_kernel_many", "bathe_kernel_many", "BATCHED_KERNELS"]


@nb.njit(cache=True, nogil=True)
def alpha_kernel_many(
    ptr, col, mval, cval, kval, chol, prof, beta, gamma, am, af, dt,
    n_steps, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels,
    u, v, a, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes,
):  # fmt: skip
    """All steps of the generalized-alpha family (:mod:`.newmark` docstring) for ``B = len(lanes)``
    lane-interleaved members; member ``b`` runs ``n_steps[b]`` steps (-1: padding lane) and
    ends in ``fu, fv, fa``."""
    size = u.size
    f0 = np.zeros(size)
    f1 = np.zeros(size)
    ut = np.empty(size)
    vt = np.empty(size)
    wk = np.empty(size)
    wc = np.empty(size)
    rhs = np.empty(size)
    window = load_windows(pos0s, speeds, lanes)
    loads_many(0, 0.0, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels, n_steps, window, f0, lanes)
    record_many(0, n_steps, u, v, a, f0, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes)
    cu = (0.5 - beta) * dt * dt
    cv = (1.0 - gamma) * dt
    bdt2 = beta * dt * dt
    gdt = gamma * dt
    bf = 1.0 - af
    for step in range(n_steps.max()):
        t1 = (step + 1) * dt
        loads_many(
            step + 1, t1, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels, n_steps, window, f1, lanes
        )
        for i in range(size):
            ut[i] = u[i] + dt * v[i] + cu * a[i]
            vt[i] = v[i] + cv * a[i]
            rhs[i] = bf * f1[i] + af * f0[i]
        if af != 0.0:
            for i in range(size):
                wk[i] = bf * ut[i] + af * u[i]
                wc[i] = bf * vt[i] + af * v[i]
            csr_matvec2_add_many(ptr, col, kval, wk, cval, wc, -1.0, rhs, lanes)
        else:
            csr_matvec2_add_many(ptr, col, kval, ut, cval, vt, -1.0, rhs, lanes)
        if am != 0.0:
            csr_matvec_add_many(ptr, col, mval, a, -am, rhs, lanes)
        cholesky_solve_many(chol, prof, rhs, lanes)
        for i in range(size):
            a[i] = rhs[i]
            u[i] = ut[i] + bdt2 * rhs[i]
            v[i] = vt[i] + gdt * rhs[i]
        f0, f1 = f1, f0
        record_many(step + 1, n_steps, u, v, a, f0, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes)


@nb.njit(cache=True, nogil=True)
def wilson_kernel_many(
    ptr, col, mval, cval, kval, chol, prof, theta, dt,
    n_steps, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels,
    u, v, a, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes,
):  # fmt: skip
    """All steps of Wilson-theta (:mod:`.wilson` docstring) for ``B = len(lanes)`` lane-interleaved members; member ``b``
    runs ``n_steps[b]`` steps (-1: padding lane) and ends in ``fu, fv, fa``."""
    size = u.size
    f0 = np.zeros(size)
    f1 = np.zeros(size)
    wk = np.empty(size)
    wc = np.empty(size)
    rhs = np.empty(size)
    window = load_windows(pos0s, speeds, lanes)
    loads_many(0, 0.0, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels, n_steps, window, f0, lanes)
    record_many(0, n_steps, u, v, a, f0, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes)
    tau = theta * dt
    for step in range(n_steps.max()):
        t1 = (step + 1) * dt
        loads_many(
            step + 1, t1, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels, n_steps, window, f1, lanes
        )
        for i in range(size):
            rhs[i] = f0[i] + theta * (f1[i] - f0[i])
            wc[i] = v[i] + 0.5 * tau * a[i]
            wk[i] = u[i] + tau * v[i] + tau * tau / 3.0 * a[i]
        csr_matvec2_add_many(ptr, col, kval, wk, cval, wc, -1.0, rhs, lanes)
        cholesky_solve_many(chol, prof, rhs, lanes)
        for i in range(size):
            a0 = a[i]
            a1 = a0 + (rhs[i] - a0) / theta
            u[i] = u[i] + dt * v[i] + dt * dt / 6.0 * (a1 + 2.0 * a0)
            v[i] = v[i] + 0.5 * dt * (a0 + a1)
            a[i] = a1
        f0, f1 = f1, f0
        record_many(step + 1, n_steps, u, v, a, f0, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes)


@nb.njit(cache=True, nogil=True)
def bathe_kernel_many(
    ptr, col, mval, cval, kval, chol1, prof1, chol2, prof2, gamma, dt,
    n_steps, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels,
    u, v, a, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes,
):  # fmt: skip
    """All steps of the Bathe composite scheme (:mod:`.bathe` docstring) for ``B = len(lanes)`` lane-interleaved members; member ``b``
    runs ``n_steps[b]`` steps (-1: padding lane) and ends in ``fu, fv, fa``."""
    size = u.size
    f = np.zeros(size)
    w1 = np.empty(size)
    w2 = np.empty(size)
    dx = np.empty(size)
    dv = np.empty(size)
    rhs = np.empty(size)
    window = load_windows(pos0s, speeds, lanes)
    record_many(0, n_steps, u, v, a, f, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes)
    h = gamma * dt
    c2 = -1.0 / (gamma * (1.0 - gamma) * dt)
    c3 = (2.0 - gamma) / ((1.0 - gamma) * dt)
    for step in range(n_steps.max()):
        t0 = step * dt
        # sub-step 1: trapezoidal rule to t0 + h
        loads_many(
            step + 1, t0 + h, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels, n_steps, window, f, lanes
        )
        for i in range(size):
            rhs[i] = f[i]
            w1[i] = v[i] + 0.5 * h * a[i]
            w2[i] = u[i] + h * v[i] + 0.25 * h * h * a[i]
        csr_matvec2_add_many(ptr, col, cval, w1, kval, w2, -1.0, rhs, lanes)
        cholesky_solve_many(chol1, prof1, rhs, lanes)
        for i in range(size):
            dv[i] = 0.5 * h * (a[i] + rhs[i])
            dx[i] = h * v[i] + 0.25 * h * h * (a[i] + rhs[i])
        # sub-step 2: three-point backward Euler to t1, unknown d = x1 - x0
        t1 = (step + 1) * dt
        loads_many(
            step + 1, t1, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels, n_steps, window, f, lanes
        )
        for i in range(size):
            rhs[i] = f[i]
            w1[i] = c2 * dx[i]
            w2[i] = c2 * dv[i] + c3 * c2 * dx[i] - c3 * v[i]
        csr_matvec2_add_many(ptr, col, kval, u, cval, w1, -1.0, rhs, lanes)
        csr_matvec_add_many(ptr, col, mval, w2, -1.0, rhs, lanes)
        cholesky_solve_many(chol2, prof2, rhs, lanes)
        for i in range(size):
            v1 = c2 * dx[i] + c3 * rhs[i]
            a[i] = c2 * dv[i] + c3 * (v1 - v[i])
            u[i] = u[i] + rhs[i]
            v[i] = v1
        record_many(step + 1, n_steps, u, v, a, f, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes)


#: The batched kernel of each kernel family (``Integrator.kernel_family``).
BATCHED_KERNELS: dict[str, Any] = {"alpha": alpha_kernel_many, "wilson": wilson_kernel_many, "bathe": bathe_kernel_many}
