r"""Independent reference: planar multibody cars crossing a chain of simply supported decks.

The car model, its conventions and the contact formulation are those of ``modal_multibody.py``
(body on two bogies on four wheelsets, 10 DOF a car, wheelsets in permanent contact, DOP853
at tight tolerance); here the "beam" is a row of ``n`` equal simply supported decks of span
``L``, deck ``j`` occupying ``[X_j, X_j + L]`` with ``X_j = j (L + gap)``, each with its own
sine modes

    phi_{j,n}(x) = sin(n pi (x - X_j) / L)  on deck j,  0 elsewhere,

so the modal coordinates are ``n_decks x N`` independent oscillators (diagonal modal mass
``m L / 2``, Rayleigh damping per mode), coupled only through the wheelsets on them.  A
wheelset in a joint's gap, or off the chain, rides on rigid ground (r = 0).  The integration
is split at every instant a wheelset passes a deck end (enters or leaves a deck); there r is
continuous and r' jumps (the kink between the rotated deck ends, or between a deck end and
the ground) by an impulse the support takes, exactly as at the single beam's ends.

Nothing from the ``railbridge`` package is used: it validates railbridge's finite-element
chain of decks (``[bridge] joints``) with multibody cars, in particular the car-body
accelerations span by span (tests/test_viaduct.py).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np
from scipy.integrate import solve_ivp

from modal_multibody import Car

__all__ = ["ChainResult", "simulate_chain"]


@dataclasses.dataclass
class ChainResult:
    """Histories at the output times (n_t,): ``w`` (n_t, n_x) deck deflections at ``x_out``,
    ``body_acc`` (n_t, 3 n_cars) body accelerations at front bogie, centre and rear bogie of
    every car, ``F`` (n_t, n_axles) contact forces, ``body_x`` (n_t, 3 n_cars) the positions
    of those body points."""

    t: np.ndarray
    w: np.ndarray
    body_acc: np.ndarray
    F: np.ndarray
    body_x: np.ndarray


class _Chain:
    def __init__(self, L, n_decks, gap, EI, m, cars: Sequence[Car], speed, t_end, x0, n_modes, rayleigh, rtol):
        self.L, self.n, self.gap = float(L), int(n_decks), float(gap)
        self.X = np.arange(self.n) * (self.L + self.gap)
        self.cars = list(cars)
        self.v, self.t_end, self.x0 = float(speed), float(t_end), float(x0)
        self.Nd = int(n_modes)
        self.N = self.Nd * self.n
        nc = len(self.cars)
        self.nu, self.K = 6 * nc, 4 * nc
        self.s = np.concatenate([c.axle_offsets for c in self.cars])
        self.P = np.concatenate([c.static_loads() for c in self.cars])
        self.mw = np.repeat([c.m_w for c in self.cars], 4).astype(float)
        self.Mu = np.concatenate([c.mass_u() for c in self.cars])
        nu, K = self.nu, self.K
        self.Kuu, self.Cuu = np.zeros((nu, nu)), np.zeros((nu, nu))
        self.Kur, self.Cur = np.zeros((nu, K)), np.zeros((nu, K))
        self.krr, self.crr = np.zeros(K), np.zeros(K)
        for i, c in enumerate(self.cars):
            A, B, kk, cc = c.springs()
            iu, ir = slice(6 * i, 6 * i + 6), slice(4 * i, 4 * i + 4)
            self.Kuu[iu, iu] = A.T @ (kk[:, None] * A)
            self.Cuu[iu, iu] = A.T @ (cc[:, None] * A)
            self.Kur[iu, ir] = A.T @ (kk[:, None] * B)
            self.Cur[iu, ir] = A.T @ (cc[:, None] * B)
            self.krr[ir] = np.diag(B.T @ (kk[:, None] * B))
            self.crr[ir] = np.diag(B.T @ (cc[:, None] * B))
        self.x_cg = np.array([c.x_cg for c in self.cars])
        self.points = np.concatenate([c.body_points for c in self.cars])
        kn = np.arange(1, self.Nd + 1) * math.pi / self.L
        omega = kn**2 * math.sqrt(EI / m)
        self.kn = np.tile(kn, self.n)  # per modal coordinate, deck after deck
        self.Mn = 0.5 * m * self.L
        self.Kn = np.tile(self.Mn * omega**2, self.n)
        alpha, beta = rayleigh
        self.Cn = alpha * self.Mn + beta * self.Kn
        w_ref = float(self.P.sum()) * self.L**3 / (48.0 * EI)
        d, vel = rtol * w_ref, rtol * w_ref * omega[0]
        lever = np.concatenate([[1.0, 0.5 * (c.x_b2 - c.x_b1), 1.0, 0.5 * c.wheelbase, 1.0, 0.5 * c.wheelbase]
                                for c in self.cars])
        self.rtol = rtol
        self.atol = np.concatenate([np.full(self.N, d), np.full(self.N, vel), d / lever, vel / lever])
        self.y0 = np.zeros(2 * self.N + 2 * nu)
        self._segments = []

    def positions(self, t):
        return self.x0 + self.v * t - self.s

    def decks_of(self, x) -> np.ndarray:
        """Deck index of each position (-1: ground, a gap or off the chain)."""
        j = np.floor((x - self.X[0]) / (self.L + self.gap)).astype(int)
        ok = (j >= 0) & (j < self.n) & (x - self.X[np.clip(j, 0, self.n - 1)] <= self.L) & (x >= 0.0)
        return np.where(ok, j, -1)

    def shape_rows(self, x, deck):
        """Phi, Phi', Phi'' (len(x), N) of the modal coordinates at x on the given decks."""
        Phi = np.zeros((x.size, self.N))
        dPhi = np.zeros((x.size, self.N))
        ddPhi = np.zeros((x.size, self.N))
        for i, (xi, j) in enumerate(zip(x, deck)):
            if j < 0:
                continue
            blk = slice(j * self.Nd, (j + 1) * self.Nd)
            k = self.kn[blk]
            arg = k * (xi - self.X[j])
            Phi[i, blk] = np.sin(arg)
            dPhi[i, blk] = k * np.cos(arg)
            ddPhi[i, blk] = -k * k * np.sin(arg)
        return Phi, dPhi, ddPhi

    def accelerations(self, t, y, deck):
        N, nu, K = self.N, self.nu, self.K
        q, qd, u, ud = y[:N], y[N:2 * N], y[2 * N:2 * N + nu], y[2 * N + nu:]
        on = deck >= 0
        x = self.positions(t)
        r, rd, ac = np.zeros(K), np.zeros(K), np.zeros(K)
        rhs = -self.Cn * qd - self.Kn * q
        Phi = None
        if on.any():
            Phi, dPhi, ddPhi = self.shape_rows(x[on], deck[on])
            r[on] = Phi @ q
            rd[on] = Phi @ qd + self.v * (dPhi @ q)
            ac[on] = 2.0 * self.v * (dPhi @ qd) + self.v**2 * (ddPhi @ q)
        udd = (-self.Kuu @ u - self.Cuu @ ud - self.Kur @ r - self.Cur @ rd) / self.Mu
        susp = self.Kur.T @ u + self.Cur.T @ ud + self.krr * r + self.crr * rd
        Gk = self.P - self.mw * ac - susp
        rdd = np.zeros(K)
        if Phi is not None:
            rhs = rhs + Phi.T @ Gk[on]
            M = (Phi.T * self.mw[on]) @ Phi
            M[np.diag_indices(N)] += self.Mn
            qdd = np.linalg.solve(M, rhs)
            rdd[on] = Phi @ qdd + ac[on]
        else:
            qdd = rhs / self.Mn
        F = self.P - self.mw * rdd - susp
        return qdd, udd, F, r, rd

    def event_times(self):
        edges = np.concatenate([self.X, self.X + self.L])
        te = ((edges[None, :] + self.s[:, None]) - self.x0).ravel() / self.v
        te = np.sort(te[(te > 0.0) & (te < self.t_end)])
        if te.size:
            te = te[np.concatenate([[True], np.diff(te) > 1e-12 * self.t_end])]
        return te

    def integrate(self):
        bounds = np.concatenate([[0.0], self.event_times(), [self.t_end]])
        y = self.y0.copy()
        N, nu = self.N, self.nu
        for ta, tb in zip(bounds[:-1], bounds[1:]):
            deck = self.decks_of(self.positions(0.5 * (ta + tb)))

            def f(t, yy, deck=deck):
                qdd, udd, *_ = self.accelerations(t, yy, deck)
                return np.concatenate((yy[N:2 * N], qdd, yy[2 * N + nu:], udd))

            sol = solve_ivp(f, (ta, tb), y, method="DOP853", rtol=self.rtol, atol=self.atol, dense_output=True)
            if not sol.success:
                raise RuntimeError(f"solve_ivp failed on [{ta}, {tb}]: {sol.message}")
            self._segments.append((ta, tb, deck, sol.sol))
            y = sol.y[:, -1].copy()

    def collect(self, t, x_out) -> ChainResult:
        starts = np.array([s[0] for s in self._segments])
        seg = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self._segments) - 1)
        N = self.N
        x_out = np.atleast_1d(np.asarray(x_out, dtype=float))
        shapes = self.shape_rows(x_out, self.decks_of(x_out))[0]  # (n_x, N)
        w = np.empty((t.size, x_out.size))
        body = np.empty((t.size, 3 * len(self.cars)))
        F = np.empty((t.size, self.K))
        for j in range(t.size):
            a, b, deck, sol = self._segments[seg[j]]
            y = sol(t[j])
            qdd, udd, Fj, _, _ = self.accelerations(t[j], y, deck)
            w[j] = shapes @ y[:N]
            F[j] = Fj
            for i in range(len(self.cars)):
                for p in range(3):
                    body[j, 3 * i + p] = udd[6 * i] + (self.x_cg[i] - self.points[3 * i + p]) * udd[6 * i + 1]
        body_x = self.x0 + self.v * t[:, None] - self.points[None, :]
        return ChainResult(t, w, body, F, body_x)


def simulate_chain(L: float, n_decks: int, EI: float, m: float, cars: Sequence[Car], speed: float, t_end: float, *,
                   gap: float = 0.0, x0: float = 0.0, n_modes: int = 20,
                   rayleigh: tuple[float, float] = (0.0, 0.0), x_out=None, t_eval=None,
                   rtol: float = 1e-9) -> ChainResult:
    """``cars`` crossing ``n_decks`` equal simply supported decks at ``speed`` [m/s] over
    [0, t_end] (module docstring); x0: the first axle's position at t = 0 (0: it enters the
    first deck); ``n_modes`` per deck; x_out: output abscissae (default every mid-span);
    t_eval: output times."""
    model = _Chain(L, n_decks, gap, EI, m, cars, speed, t_end, x0, n_modes, rayleigh, rtol)
    model.integrate()
    if x_out is None:
        x_out = model.X + 0.5 * L
    if t_eval is None:
        t_eval = np.linspace(0.0, t_end, 2001)
    return model.collect(np.atleast_1d(np.asarray(t_eval, dtype=float)), x_out)
