"""Closed-form solutions the validation tests compare against (pure numpy, no railbridge).

Units SI; deflection ``w`` positive downward, loads positive downward, x from the left
support.  Every function states where its formula comes from; the ones derived here carry
the derivation in the docstring so that a reader can check them without the package.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "simply_supported_frequency",
    "two_span_frequencies",
    "elastic_end_frequencies",
    "fryba_modal_state",
    "fryba_midspan",
    "fryba_deflection",
    "moving_forces_midspan",
    "fryba_daf",
    "fryba_free_amplitude",
    "ss_point_load_deflection",
    "ss_midspan_static",
    "two_span_point_load_midspan",
    "winkler_beta",
    "winkler_deflection",
]


# --- frequencies -------------------------------------------------------------------------------


def simply_supported_frequency(n, L, EI, m):
    """n-th natural frequency [Hz] of a simply supported Euler-Bernoulli beam.

    f_n = n^2 pi / (2 L^2) sqrt(EI / m)   (omega_n = (n pi / L)^2 sqrt(EI/m)).
    """
    n = np.asarray(n, dtype=float)
    return n * n * math.pi / (2.0 * L * L) * math.sqrt(EI / m)


def _roots(fun, z_max, n_roots, n_grid=200_000):
    """The first ``n_roots`` sign changes of ``fun`` on (0, z_max], refined by bisection.

    ``fun`` must be continuous between its roots (callers clear poles first).
    """
    z = np.linspace(1e-6, z_max, n_grid)
    f = fun(z)
    idx = np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)[0]
    out = []
    for i in idx[:n_roots]:
        a, b = z[i], z[i + 1]
        fa = fun(np.array([a]))[0]
        for _ in range(80):
            c = 0.5 * (a + b)
            fc = fun(np.array([c]))[0]
            if np.sign(fc) == np.sign(fa):
                a, fa = c, fc
            else:
                b = c
        out.append(0.5 * (a + b))
    if len(out) < n_roots:
        raise ValueError(f"found only {len(out)} roots below z = {z_max}")
    return np.array(out)


def two_span_frequencies(L1, L2, EI, m, n_modes=3):
    """Natural frequencies [Hz] of a two-span continuous beam, pinned at all three supports.

    Derivation: in each span, measured from its outer (pinned) end, w(0) = w''(0) = 0 leaves
    w = A sin(lx) + B sinh(lx); w(L) = 0 at the interior support gives B = -A sin(lL)/sinh(lL).
    Then the end moment per unit end rotation is EI l * 2 sin z sinh z / D(z) with
    z = lL and D(z) = sin z cosh z - cos z sinh z.  Moment equilibrium of the interior joint
    (one common rotation) requires the two dynamic rotational stiffnesses to sum to zero;
    cleared of denominators and divided by cosh z1 cosh z2:

        sin z1 tanh z1 (sin z2 - cos z2 tanh z2) + sin z2 tanh z2 (sin z1 - cos z1 tanh z1) = 0,

    z_i = l L_i, omega = l^2 sqrt(EI/m).  Equal spans: sin z (sin z - cos z tanh z) = 0, i.e.
    z = k pi (antisymmetric: each span a simply supported beam) or tan z = tanh z
    (symmetric: each span clamped-pinned, z = 3.9266, 7.0686, ...).
    """
    Lmax = max(L1, L2)

    def h(lam):
        z1, z2 = lam * L1, lam * L2
        t1, t2 = np.tanh(z1), np.tanh(z2)
        return np.sin(z1) * t1 * (np.sin(z2) - np.cos(z2) * t2) + np.sin(z2) * t2 * (
            np.sin(z1) - np.cos(z1) * t1
        )

    if math.isclose(L1, L2):
        # double-root-free factorised form (the sum above touches zero at z = k pi for equal spans)
        def h(lam):  # noqa: F811
            z = lam * L1
            return np.sin(z) * (np.sin(z) - np.cos(z) * np.tanh(z))

    lam = _roots(h, (n_modes + 2) * math.pi / Lmax * 1.5, n_modes)
    return lam**2 * math.sqrt(EI / m) / (2.0 * math.pi)


def elastic_end_frequencies(L, EI, m, k, n_modes=3):
    """Frequencies [Hz] of a beam pinned at x = 0 and on a vertical spring ``k`` [N/m] at x = L.

    Derivation: w(0) = w''(0) = 0 gives w = A sin(lx) + B sinh(lx); the spring end has
    w''(L) = 0 (no moment) and EI w'''(L) = k w(L) (natural boundary condition of
    U = int EI w''^2/2 + k w(L)^2/2).  The first gives B = A sin z / sinh z (z = lL), so
    w(L) = 2 A sin z and w'''(L) = l^3 A (sin z coth z - cos z), hence

        z^3 (sin z coth z - cos z) = 2 kappa sin z,   kappa = k L^3 / EI,

    omega = (z/L)^2 sqrt(EI/m).  Limits: kappa -> inf gives sin z = 0 (simply supported);
    kappa -> 0 gives tan z = tanh z (pinned-free).
    """
    kappa = k * L**3 / EI

    def g(z):
        return z**3 * (np.sin(z) / np.tanh(z) - np.cos(z)) - 2.0 * kappa * np.sin(z)

    z = _roots(g, (n_modes + 1) * math.pi, n_modes)
    return (z / L) ** 2 * math.sqrt(EI / m) / (2.0 * math.pi)


# --- Frýba: moving constant force on a simply supported beam ---------------------------------


def _forced_mode(F, wn, W, t):
    """Response and velocity of q'' + wn^2 q = F sin(W t) from rest, at times ``t``.

    q = F/(wn^2 - W^2) [sin W t - (W/wn) sin wn t]; at W = wn the limit
    q = F/(2 wn^2) [sin wn t - wn t cos wn t].
    """
    t = np.asarray(t, dtype=float)
    d = wn * wn - W * W
    if abs(d) <= 1e-9 * wn * wn:
        q = F / (2 * wn * wn) * (np.sin(wn * t) - wn * t * np.cos(wn * t))
        qd = F / 2.0 * t * np.sin(wn * t)
    else:
        q = F / d * (np.sin(W * t) - W / wn * np.sin(wn * t))
        qd = F / d * W * (np.cos(W * t) - np.cos(wn * t))
    return q, qd


def fryba_modal_state(t, L, EI, m, P, v, n_modes=200, modes=None):
    """Modal coordinates q_j(t) [m] of w = sum_j q_j sin(j pi x/L) under a moving force.

    Undamped simply supported beam; the force P enters at x = 0 at t = 0 and moves at v.
    While it is on the span (t <= tau = L/v) the modal equation is
    q_j'' + w_j^2 q_j = (2P/(mL)) sin(j w t), w = pi v/L, w_j = j^2 w_1, whose solution from
    rest is Frýba's (benchmarks.md B1): q_j = w0 [sin(j w t) - (alpha/j) sin(w_j t)] /
    (j^2 (j^2 - alpha^2)) with w0 = 2PL^3/(pi^4 EI) = (2P/(mL))/w_1^2.  After the force has
    left, each mode vibrates freely from its state at tau:
    q_j(t) = q_j(tau) cos w_j(t - tau) + q_j'(tau)/w_j sin w_j(t - tau).

    ``modes`` (int array) overrides ``range(1, n_modes + 1)``.

    Returns float64 (len(modes), t.size).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    tau = L / v
    w = math.pi * v / L
    c = math.pi**2 * math.sqrt(EI / m) / L**2  # omega_1
    F = 2.0 * P / (m * L)
    modes = np.arange(1, n_modes + 1) if modes is None else np.asarray(modes)
    q = np.empty((modes.size, t.size))
    on = t <= tau
    for i, j in enumerate(modes):
        wj = j * j * c
        W = j * w
        qj, _ = _forced_mode(F, wj, W, t[on])
        q_tau, qd_tau = _forced_mode(F, wj, W, np.array([tau]))
        s = t[~on] - tau
        q[i, on] = qj
        q[i, ~on] = q_tau[0] * np.cos(wj * s) + qd_tau[0] / wj * np.sin(wj * s)
    return q


def fryba_deflection(x, t, L, EI, m, P, v, n_modes=200):
    """w(x, t) [m], float64 (t.size, x.size), of the moving-force series (see above)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    q = fryba_modal_state(t, L, EI, m, P, v, n_modes)
    j = np.arange(1, n_modes + 1)
    return q.T @ np.sin(np.outer(j, x) * math.pi / L)


def fryba_midspan(t, L, EI, m, P, v, n_modes=200):
    """Mid-span deflection history w(L/2, t) [m] (only the odd modes j <= n_modes contribute,
    with sin(j pi/2) = (-1)^((j-1)/2))."""
    j = np.arange(1, n_modes + 1, 2)
    q = fryba_modal_state(t, L, EI, m, P, v, modes=j)
    return np.where((j // 2) % 2 == 0, 1.0, -1.0) @ q


def moving_forces_midspan(t, L, EI, m, offsets, loads, v, n_modes=200):
    """Mid-span deflection [m] under a train of forces, by superposition of the series above.

    Force k is ``offsets[k]`` [m] behind the first and enters the span at t = offsets[k]/v;
    before that it contributes nothing (the beam is linear and starts at rest).
    """
    t = np.asarray(t, dtype=float)
    w = np.zeros_like(t)
    for off, P in zip(offsets, loads):
        tk = t - off / v
        on = tk >= 0.0
        if np.any(on):
            w[on] += fryba_midspan(tk[on], L, EI, m, P, v, n_modes)
    return w


def fryba_daf(alpha, free_vibration_periods=0.0, n_modes=61, n_t=20_001):
    """Dynamic amplification max_t w(L/2, t) / (P L^3 / 48 EI) at speed parameter alpha.

    alpha = v / (2 f1 L).  The crossing lasts tau = pi/(alpha w1); ``free_vibration_periods``
    > 0 extends the search over that many first-mode periods after the force has left (the
    "max incl. free vibration" row of benchmarks.md B1).  Dimensionless: computed for a unit
    beam (L = EI = m = P = 1).  The default 61 modes truncate the series by
    (96/pi^4) sum_{j>61} 1/j^4 ~ 1.4e-6 of the static deflection.
    """
    L = EI = m = P = 1.0
    w1 = math.pi**2
    v = alpha * 2.0 * (w1 / (2 * math.pi)) * L
    tau = L / v
    t_end = tau + free_vibration_periods * 2 * math.pi / w1
    t = np.linspace(0.0, t_end, n_t)
    w = fryba_midspan(t, L, EI, m, P, v, n_modes)
    return float(w.max() / (P * L**3 / (48 * EI)))


def fryba_free_amplitude(alpha):
    """First-mode free-vibration amplitude after the force leaves, over P L^3/(48 EI).

    From the modal state at tau (omega tau = pi, omega_1 tau = pi/alpha):
    A_1 = w0 * 2 alpha |cos(pi/(2 alpha))| / |1 - alpha^2|, w0 = 2PL^3/(pi^4 EI); it vanishes
    at alpha = 1/(2k+1), the single-load form of the cancellation L/d = k + 1/2 (at the first
    resonance v = f1 d, alpha = d/(2L)).  At alpha = 1/(2k+1) every mode j cancels: mode j
    leaves with an amplitude proportional to sqrt(2 - 2 (-1)^j cos(j^2 pi / alpha)), which is
    zero because j^2 (2k+1) has the parity of j.
    """
    w0_over_static = 96.0 / math.pi**4
    if math.isclose(alpha, 1.0):
        # limit: q = F/(2w^2)[sin - w t cos], at w t = pi: q = F pi/(2 w^2), qd = 0
        return w0_over_static * math.pi / 2.0
    return w0_over_static * 2.0 * alpha * abs(math.cos(math.pi / (2 * alpha))) / abs(1.0 - alpha**2)


# --- statics ---------------------------------------------------------------------------------


def ss_point_load_deflection(x, a, L, EI, P=1.0):
    """Deflection [m] of a simply supported beam under P at x = a (Euler-Bernoulli).

    w(x) = P b x (L^2 - b^2 - x^2) / (6 L EI) for x <= a, b = L - a; mirrored for x > a.
    """
    x = np.asarray(x, dtype=float)
    b = L - a
    left = P * b * x * (L * L - b * b - x * x) / (6 * L * EI)
    xr = L - x
    right = P * a * xr * (L * L - a * a - xr * xr) / (6 * L * EI)
    return np.where(x <= a, left, right)


def ss_midspan_static(P, L, EI):
    """P L^3 / (48 EI) [m]."""
    return P * L**3 / (48.0 * EI)


def two_span_point_load_midspan(P, L, EI):
    """Two equal continuous spans, P at the middle of span 1: (w_mid1, w_mid2) [m].

    The interior moment is M_B = -3PL/32 (three-moment equation).  An end moment M on a
    simply supported span deflects its middle by M L^2/(16 EI), so
    w_mid1 = PL^3/(48EI) - 3PL^3/(512EI) = 23 PL^3/(1536 EI) and w_mid2 = -3PL^3/(512 EI)
    (upward).  The interior reaction is 11P/16.
    """
    return 23.0 * P * L**3 / (1536.0 * EI), -3.0 * P * L**3 / (512.0 * EI)


def winkler_beta(k, EI):
    """beta = (k / 4EI)^(1/4) [1/m] of a beam on a Winkler foundation of modulus k [N/m^2]."""
    return (k / (4.0 * EI)) ** 0.25


def winkler_deflection(x, P, k, EI):
    """Infinite Winkler beam under P at x = 0 (benchmarks.md B3) [m].

    w(x) = (P beta / 2k) exp(-beta|x|) (cos beta|x| + sin beta|x|).
    """
    b = winkler_beta(k, EI)
    ax = np.abs(np.asarray(x, dtype=float))
    return P * b / (2.0 * k) * np.exp(-b * ax) * (np.cos(b * ax) + np.sin(b * ax))
