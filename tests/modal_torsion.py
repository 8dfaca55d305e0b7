r"""Independent reference: an eccentric point force crossing a simply supported deck that bends
and twists, by modal superposition of the continuous beam integrated with scipy's solve_ivp.

The deck: span ``L``, Euler-Bernoulli bending (EI, m) and St Venant torsion (GJ, I_p) with
forks at both ends.  Its modes are sines,

    bending  w_n(x) = sin(n pi x / L),  omega_n   = (n pi / L)^2 sqrt(EI / m),
    torsion  phi_n(x) = sin(n pi x / L), omega_T,n = (n pi / L)   sqrt(GJ / I_p),

with modal masses ``m L / 2`` and ``I_p L / 2``.  A force ``P`` (downward) at the lateral
position ``y`` does the work ``P (w + y phi)``: it loads bending mode n by ``P w_n(s)`` and
torsional mode n by ``P y phi_n(s)``, ``s = v t`` while ``0 <= s <= L``.  Rayleigh damping
``C = alpha M + beta K`` of the whole deck gives each mode ``zeta = alpha / (2 omega) +
beta omega / 2``.  A point at ``(x, y_o)`` moves by ``w + y_o phi``.

Nothing from ``railbridge`` is used (tests/test_torsion.py compares the finite-element model
and the modal solver of a deck with torsion against it).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["eccentric_passage"]


def eccentric_passage(t, x_obs, y_obs, L, EI, m, GJ, Ip, P, y, v, alpha, beta, n_bending=40, n_torsion=60,
                      rtol=1e-10):
    """Displacement and acceleration [m], [m/s^2] at ``(x_obs, y_obs)`` at the times ``t``
    [s] (n_t,) of a force ``P`` [N] entering the deck at ``x = 0`` at t = 0 and travelling at
    ``v`` [m/s] along the line at ``y`` [m]; and the twist rotation ``phi`` there [rad].

    Returns ``(w + y_obs phi, a, phi)``, float64 (n_t,) each.
    """
    n = np.arange(1, n_bending + 1)
    k = np.arange(1, n_torsion + 1)
    wb = (n * math.pi / L) ** 2 * math.sqrt(EI / m)
    wt = (k * math.pi / L) * math.sqrt(GJ / Ip)
    om = np.concatenate([wb, wt])
    zeta = alpha / (2 * om) + beta * om / 2
    gen = np.concatenate([np.full(n.size, m * L / 2), np.full(k.size, Ip * L / 2)])
    order = np.concatenate([n, k])
    ecc = np.concatenate([np.ones(n.size), np.full(k.size, y)])
    N = om.size
    t_off = L / v

    def force(tt):
        if tt < 0 or tt > t_off:
            return np.zeros(N)
        return P * ecc * np.sin(order * math.pi * v * tt / L) / gen

    def rhs(tt, z):
        q, qd = z[:N], z[N:]
        return np.concatenate([qd, force(tt) - 2 * zeta * om * qd - om * om * q])

    t = np.asarray(t, dtype=float)
    z0 = np.zeros(2 * N)
    # split at the exit, where the force vanishes with a jump of its derivative
    out = np.zeros((t.size, 2 * N))
    for lo, hi in ((0.0, t_off), (t_off, float(t[-1]))):
        sel = (t >= lo) & (t <= hi)
        if hi <= lo:
            continue
        sol = solve_ivp(rhs, (lo, hi), z0, method="DOP853", t_eval=t[sel], rtol=rtol, atol=1e-14, max_step=1e-3)
        out[sel] = sol.y.T
        z0 = solve_ivp(rhs, (lo, hi), z0, method="DOP853", rtol=rtol, atol=1e-14, max_step=1e-3).y[:, -1]
    q, qd = out[:, :N], out[:, N:]
    qdd = np.array([force(tt) for tt in t]) - 2 * zeta * om * qd - om * om * q
    shape = np.sin(order * math.pi * x_obs / L)
    w = q[:, :n.size] @ shape[:n.size]
    phi = q[:, n.size:] @ shape[n.size:]
    acc = qdd[:, :n.size] @ shape[:n.size] + y_obs * (qdd[:, n.size:] @ shape[n.size:])
    return w + y_obs * phi, acc, phi
