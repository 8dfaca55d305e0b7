"""Vehicles enter the modelled track in static equilibrium: the entry correction.

The modelled rail ends, clamped, at the far end of each approach; beyond it the vehicles stand
on rigid ground.  On the real (infinite) track a wheel rides on the rail's static deflection
under its own and its neighbours' loads, ``sum_j P_j g_inf(s_k, s_j)`` (0.26-1.08 mm for the
ICE2 on Models I-III), but on the model it would stand at 0 on the ground and then sink into
that deflection within a metre or two of the clamped end: a step input to the primary
suspension that starts a lightly damped bounce of the sprung mass (2.5 Hz, some 70 m long),
which reaches the bridge with a 15 m approach (reference viaduct at 259 km/h: deck maximum
0.76 % low on Model II against a 150 m approach, smallest contact force 3.4 % off).

The correction is a per-axle addition to the running surface near both model ends,

    c_k(s) = sum_j P_j [g_per(s_k, s_j) - g_model(s_k, s_j)],   s_j = s_k + o_k - o_j,

from static unit-load solutions of the model's own structure (``K^-1``): ``g_model(a, b)`` the
rail deflection at ``a`` under a unit load at ``b`` (0 for a load off the line), ``g_per`` the
same on the periodic track far from any end (the model's approach interior, shifted by whole
sleeper bays / rail elements so the sleeper layout under both points is the same), ``o`` the
axles' offsets in the train and ``P`` their static loads.  The wheel follows
``w_rail + r + c_k``, so in the quasi-static state of the whole train its height is exactly the
infinite track's (superposition): no step at the end, and nothing changes where the model's
track is the periodic track (``c_k = 0`` there; the deck and its transition are untouched).
The ground before (after) the line is at ``c_k`` of the line's first (last) point, where the
clamped rail does not move: a wheel arrives on the rail at the height it had.  The structure,
the loads and the contact law are unchanged; the correction is static (the rail's inertia near
the clamped end still acts, a small dynamic residue that decays within metres).

``c_k`` is C1 (the FE receptance is: Hermite rails), tabulated as a piecewise cubic per axle
from exact values and slopes at quarter-element points (Hermite interpolation, error
O(h^4)); it is tapered to 0 over the last metre of each zone, where it is below 1e-4 of its
value at the end.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

__all__ = ["EntryCorrection", "entry_correction", "ENTRY_ZONE_LENGTH"]

log = logging.getLogger(__name__)

#: Longest stretch [m] after each model end over which the correction is applied (and the
#: range of neighbouring axles it includes).  The end's influence decays like the rail on
#: ballast, exp(-beta x) with beta = 1.2-1.6 1/m on Models I-III: at 8 m it is below 1e-4.
ENTRY_ZONE_LENGTH = 8.0

#: Length [m] of the C1 taper to 0 at the inner end of each zone.
_TAPER = 1.0


@dataclass(frozen=True, eq=False)
class EntryCorrection:
    """Per-axle running-surface correction near the model ends (module docstring).

    Attributes
    ----------
    breaks : float64 (n + 1,)
        Piece boundaries [m], shared by all axles (a zero piece spans the gap between the
        zones).
    coefs : float64 (n_axles, n, 4)
        ``(c3, c2, c1, c0)`` per axle and piece, as :class:`~railbridge.model.profile.Profile`
        (positive downward).
    ground : float64 (n_axles, 2)
        Height [m] (positive downward) of the rigid ground before and after the line, per axle.
    """

    breaks: np.ndarray
    coefs: np.ndarray
    ground: np.ndarray

    @classmethod
    def none(cls, n_axles: int) -> "EntryCorrection":
        """No correction (deck without track: the ground before the bridge is rigid ground)."""
        return cls(np.array([0.0, 1.0]), np.zeros((n_axles, 1, 4)), np.zeros((n_axles, 2)))

    def __call__(self, axle: int, s) -> np.ndarray:
        """``c_axle(s)`` [m] (numpy, for tests and plots); 0 outside the zones."""
        s = np.asarray(s, dtype=float)
        i = np.clip(np.searchsorted(self.breaks, s, side="right") - 1, 0, self.breaks.size - 2)
        d = s - self.breaks[i]
        c = self.coefs[axle][i]
        r = ((c[..., 0] * d + c[..., 1]) * d + c[..., 2]) * d + c[..., 3]
        return np.where((s >= self.breaks[0]) & (s <= self.breaks[-1]), r, 0.0)


def _shape(x: np.ndarray, dofs: np.ndarray, s: np.ndarray):
    """DOFs (m, 4) and Hermite N, N' (m, 4) of the line at points ``s``; fixed DOFs weigh 0."""
    from .wheel_surface import hermite_derivatives

    e = np.clip(np.searchsorted(x, s, side="right") - 1, 0, x.size - 2)
    h = x[e + 1] - x[e]
    # the kernel's shape functions, evaluated by numpy over all points at once
    n, d1, _ = (np.stack(f, -1) for f in hermite_derivatives.py_func((s - x[e]) / h, h))
    d = np.stack([dofs[e, 0], dofs[e, 1], dofs[e + 1, 0], dofs[e + 1, 1]], -1)
    off = (s < x[0]) | (s > x[-1])
    fixed = (d < 0) | off[:, None]
    return np.where(fixed, -1, d), np.where(fixed, 0.0, n), np.where(fixed, 0.0, d1)


def _period(structure, track) -> float:
    from ..model.track import DiscreteSupport

    if isinstance(track.support, DiscreteSupport):
        return float(track.support.d_s)
    return float(structure.running_x[1] - structure.running_x[0])


def entry_correction(structure, track, offsets: np.ndarray, loads: np.ndarray) -> EntryCorrection:
    """The :class:`EntryCorrection` of a train (axle ``offsets`` behind the leading axle [m],
    static ``loads`` [N]) on a structure with a ``track``; :meth:`EntryCorrection.none` without
    one.  Cost: a few hundred banded solves with the static stiffness, once per case."""
    na = offsets.size
    if track is None:
        return EntryCorrection.none(na)
    x = np.asarray(structure.running_x, dtype=float)
    dofs = np.asarray(structure.running_dofs, dtype=np.int64)
    x0, x1 = float(x[0]), float(x[-1])
    p = _period(structure, track)
    a_left = -x0  # rail on the left approach [m] (the deck starts at x = 0)
    zone = min(ENTRY_ZONE_LENGTH, 0.5 * a_left)
    if zone < 2 * p or zone < 1.5 * _TAPER:
        log.info("approach of %.2f m too short for the entry correction: vehicles drop from rigid ground", a_left)
        return EntryCorrection.none(na)
    grids, refs = _zone_grids(x, zone, p, a_left)
    g_and_slope = _static_flexibility(structure, x, dofs, grids, refs, zone, p)
    offsets = np.asarray(offsets, dtype=float)
    loads = np.asarray(loads, dtype=float)
    # the rail's static deflection under the train's other axles, here minus at the periodic
    # reference, and its slope, per axle and grid point
    val = [np.zeros((na, g.size)) for g in grids]
    slope = [np.zeros((na, g.size)) for g in grids]
    for k in range(na):
        near = np.flatnonzero(np.abs(offsets - offsets[k]) <= zone)
        for z, (g, sh) in enumerate(zip(grids, refs)):
            for j in near:
                dlt = offsets[k] - offsets[j]  # s_j - s_k
                gp, gp1 = g_and_slope(g + sh, g + sh + dlt)
                gm, gm1 = g_and_slope(g, g + dlt)
                val[z][k] += loads[j] * (gp - gm)
                slope[z][k] += loads[j] * (gp1 - gm1)
    breaks, coefs, ground = _tapered_pieces(grids, val, slope, x0, x1, na)
    log.info("entry correction over %.2f m at each model end: wheel heights %.3f-%.3f mm before the line",
             zone, 1e3 * ground[:, 0].min(), 1e3 * ground[:, 0].max())
    if not np.all(np.isfinite(coefs)):  # pragma: no cover - a regular K gives finite values
        raise FloatingPointError("entry correction is not finite")
    return EntryCorrection(breaks, np.ascontiguousarray(coefs), ground)


def _zone_grids(x: np.ndarray, zone: float, p: float, a_left: float) -> tuple[list, list]:
    """The correction grid of each zone (quarter elements of the rail, from each model end
    over ``zone`` [m]) and its shift to the periodic reference (whole periods ``p`` [m] into
    the middle of the approach)."""
    x0, x1 = float(x[0]), float(x[-1])
    grids, refs = [], []
    for xe, sig in ((x0, 1.0), (x1, -1.0)):
        lo, hi = (xe, xe + zone) if sig > 0 else (xe - zone, xe)
        nodes = x[(x >= lo - 1e-9) & (x <= hi + 1e-9)]
        g = np.unique(np.concatenate([nodes[:-1, None] + np.diff(nodes)[:, None] * np.arange(4) / 4, nodes[-1:, None]], None))
        grids.append(g)
        m = round(0.5 * a_left / p)
        shift = sig * p * (m - np.floor(sig * (g - xe) / p + 1e-9))
        refs.append(shift)
    return grids, refs


def _static_flexibility(structure, x, dofs, grids, refs, zone: float, p: float):
    """``g_and_slope(a, b)``: the static flexibility of the rail between points ``a`` and ``b``
    (float64 (m,) each) and its derivative when both move with the train, from the columns of
    ``K^-1`` on the rail DOFs within a zone length of the grids and of their references (the
    neighbours' loads)."""
    from scipy.linalg import cho_solve_banded, cholesky_banded

    chol = cholesky_banded(np.asarray(structure.system.stiffness), lower=False)
    need = np.zeros(x.size, dtype=bool)
    for g, sh in zip(grids, refs):
        for pts in (g, g + sh):
            lo, hi = pts.min() - zone - p, pts.max() + zone + p
            need |= (x >= lo) & (x <= hi)
    cols = np.unique(dofs[need][dofs[need] >= 0])
    rhs = np.zeros((structure.system.stiffness.shape[1], cols.size))
    rhs[cols, np.arange(cols.size)] = 1.0
    X = cho_solve_banded((chol, False), rhs)  # K^-1 columns on cols
    where = -np.ones(rhs.shape[0], dtype=np.int64)
    where[cols] = np.arange(cols.size)

    def flex(da, na_, db, nb_):
        # sum_ij na_[m, i] K^-1[da[m, i], db[m, j]] nb_[m, j]; db are all in cols
        ca = np.where(da >= 0, da, 0)
        cb = np.where(db >= 0, where[np.where(db >= 0, db, 0)], 0)
        assert np.all(cb >= 0), "flexibility column missing"
        F = X[ca[:, :, None], cb[:, None, :]]
        F = np.where((da[:, :, None] >= 0) & (db[:, None, :] >= 0), F, 0.0)
        return np.einsum("mi,mij,mj->m", na_, F, nb_)

    def g_and_slope(a, b):
        """g(a, b) and d/ds of g(a + s, b + s) (both points move with the train)."""
        da, Na, Da = _shape(x, dofs, a)
        db, Nb, Db = _shape(x, dofs, b)
        return flex(da, Na, db, Nb), flex(da, Da, db, Nb) + flex(da, Na, db, Db)

    return g_and_slope


def _tapered_pieces(grids, val, slope, x0: float, x1: float, na: int):
    """``(breaks, coefs, ground)`` of the correction: the values ``val`` and slopes ``slope``
    per zone, tapered C1 to 0 at the inner end of each zone (smoothstep over :data:`_TAPER`),
    as Hermite cubics between the grid points; ``ground`` the correction at the model ends."""
    pieces_b, pieces_c = [], []
    ground = np.zeros((na, 2))
    for z, (g, sig) in enumerate(zip(grids, (1.0, -1.0))):
        dist = (g - x0) if sig > 0 else (x1 - g)  # from the end [m]
        u = np.clip((dist.max() - dist) / _TAPER, 0.0, 1.0)  # 0 at the zone's last node
        w = u * u * (3 - 2 * u)
        dw = -sig * 6 * u * (1 - u) / _TAPER  # dw/ds
        v, s1 = val[z] * w, slope[z] * w + val[z] * dw
        ground[:, 0 if sig > 0 else 1] = val[z][:, 0 if sig > 0 else -1]
        h = np.diff(g)
        c0, c1 = v[:, :-1], s1[:, :-1]
        dv = (v[:, 1:] - v[:, :-1]) / h
        c2 = (3 * dv - 2 * s1[:, :-1] - s1[:, 1:]) / h
        c3 = (s1[:, :-1] + s1[:, 1:] - 2 * dv) / (h * h)
        pieces_b.append(g)
        pieces_c.append(np.stack([c3, c2, c1, c0], -1))
    gl, gr = pieces_b
    breaks = np.concatenate([gl, gr])
    coefs = np.concatenate([pieces_c[0], np.zeros((na, 1, 4)), pieces_c[1]], axis=1)
    return breaks, coefs, ground
