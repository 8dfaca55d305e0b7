"""The track's loads on the deck as linear functionals of the state (for the section forces).

Under a track no axle stands on the deck: what loads a deck element is the track -- the
springs under the sleepers (Models II, III) or the ballast layer and its longitudinal springs
(Model I) -- and those forces are linear in the state.  :class:`TrackLoads` writes them as
weights on ``u`` and ``v`` per DOF, so that :func:`railbridge.fe.section_forces.deck_sections`
adds them to the rows of each section force.
"""

from __future__ import annotations

import numpy as np

from .elements import beam_shape_functions

__all__ = ["TrackLoads"]


class TrackLoads:
    """The loads of every track line on the deck (:class:`_LineLoads` of each, their samples
    side by side): a case without lines has one, at y = 0."""

    def __init__(self, structure):
        lines = [m for m in structure.lines if m.track is not None]
        if lines:
            self.parts = [_LineLoads(structure.on_line(m.name), m.y) for m in lines]
        else:
            self.parts = [_LineLoads(structure, 0.0)]

    def element_row(self, line_x, line_dofs, s, e):
        """(dofs(4), N(4), N'(4)) of the Hermite line on its element ``e`` at ``s``."""
        return _LineLoads.element_row(line_x, line_dofs, s, e)

    def on_element(self, e):
        return [q for p in self.parts for q in p.on_element(e)]

    def left_of(self, e, x, side, tol):
        return [q for p in self.parts for q in p.left_of(e, x, side, tol)]

    def torques_on(self, e):
        """``(s, F, y)`` of every force sample on deck element ``e``: its lateral position,
        whose torque ``y F`` loads the twist of a deck with torsion."""
        return [(q[0], q[1], p.y) for p in self.parts if p.y != 0.0 for q in p.on_element(e)]

    def torques_left_of(self, e, x, side, tol):
        """:meth:`torques_on` of the samples in the part of element ``e`` left of section ``x``
        (at ``x`` itself on its ``side`` > 0)."""
        return [(q[0], q[1], p.y) for p in self.parts if p.y != 0.0 for q in p.left_of(e, x, side, tol)]

    @property
    def eccentric(self) -> bool:
        """True when a line with a track lies off the deck axis (its loads twist the deck)."""
        return any(p.y != 0.0 for p in self.parts)


class _LineLoads:
    """The track's loads on the deck as linear functionals of the state, per deck element.

    A load *sample* ``(s, F, C)`` at ``s`` [m] holds a downward force ``F`` [N] and a couple
    ``C`` [N m] (in the sense of theta = dw/dx) as ``{dof: (weight on u, weight on v)}``.
    :meth:`on_element` gives the samples of the element's consistent load vector (as the
    assembly integrates them), :meth:`left_of` those of the part [x_i, x] of it, the partial
    element's own equilibrium (exact: 4-point Gauss on each rail element's share, polynomial
    integrands of degree <= 7).

    * Models II, III: the spring under each sleeper on the deck (0 <= s <= L, as
      :func:`railbridge.fe.track.assemble_track` builds it), ``F = k (w_top - w(s)) +
      c (v_top - v(s))``, ``w_top`` the sleeper's (II) or the ballast mass's (III); a point load
      in both sets.
    * Model I: the ballast layer between rail and deck, per metre ``q = K_bv (w_r - w) +
      C_bv (v_r - v)`` and, from the longitudinal springs at the deck's top fibre (eccentricity
      e), the shear flow ``p = K_bh (u_r - u - e w') + C_bh (...)``, whose couple ``e p`` per
      metre bends the deck (its axial share does not, in this linear model).

    Under Rayleigh damping of the whole model (``deck_damping_only = false``) each spring's
    damping gains ``beta k``, as the assembled C holds it.

    A line at ``y`` off the axis of a deck with torsion: its springs act on ``w + y phi``, so
    the forces ``F`` weigh the deck's twist DOFs too (their torques ``y F`` are the twist's
    loads, :meth:`TrackLoads.torques_on`).
    """

    def __init__(self, structure, y: float = 0.0):
        self.y = float(y)
        self.twist = structure.twist_dofs if structure.has_torsion and y != 0.0 else None
        from ..model.track import ContinuousSupport
        from .track import _GAUSS_W, _GAUSS_X

        self.s = structure
        track = structure.track
        self.extra = 0.0 if track.deck_damping_only else float(structure.rayleigh.beta)
        self.continuous = isinstance(track.support, ContinuousSupport)
        self.gauss = 0.5 * (_GAUSS_X + 1.0), 0.5 * _GAUSS_W
        if self.continuous:
            self.rail_x = structure.running_x
            self.axial = structure.columns.get("deck_axial"), structure.columns.get("rail_axial")
        else:
            sup = track.support
            cols = structure.columns
            x = np.asarray(cols["x"], dtype=float)
            on = (x >= 0.0) & (x <= structure.bridge.length)
            gaps = structure.bridge.gaps if structure.bridge.has_joints else ()
            if gaps:  # a sleeper in a joint's gap rests on the pier head, not on a deck
                on &= ~np.any([(x > a) & (x < b) for a, b in gaps], axis=0)
            self.xs = x[on]
            self.tops = np.where(cols["ballast"] >= 0, cols["ballast"], cols["sleeper"])[on].astype(np.int64)
            self.k, self.c = (sup.K_bb, sup.C_bb) if sup.has_ballast_mass else (sup.K_b, sup.C_b)
            from .track import deck_element

            self.element = np.array([deck_element(structure.mesh, v) for v in self.xs], dtype=np.int64)  # its element

    @staticmethod
    def element_row(line_x, line_dofs, s, e):
        """(dofs(4), N(4), N'(4)) of the Hermite line on its element ``e`` at ``s``."""
        h = line_x[e + 1] - line_x[e]
        t = (s - line_x[e]) / h
        n = beam_shape_functions(np.array(t), h)
        dn = np.array([(-6 * t + 6 * t * t) / h, 1 - 4 * t + 3 * t * t, (6 * t - 6 * t * t) / h, -2 * t + 3 * t * t])
        d = np.array([line_dofs[e, 0], line_dofs[e, 1], line_dofs[e + 1, 0], line_dofs[e + 1, 1]])
        return d, n, dn

    def _layer(self, s, e, r, w):
        """Model I's sample at ``s`` in deck element ``e`` and rail element ``r``, weight ``w`` [m]."""
        st, track = self.s, self.s.track
        sup = track.support
        kv, cv = sup.K_bv * w, (sup.C_bv + self.extra * sup.K_bv) * w
        dr, nr, _ = self.element_row(st.running_x, st.running_dofs, s, r)
        dd, nd, dnd = self.element_row(st.mesh.x, st.deck_dofs, s, e)
        F, C = {}, {}
        for dofs, n in ((dr, nr), (dd, -nd), *self._twist_row(s, e, -1.0)):
            for dof, ni in zip(dofs, n):
                _acc(F, dof, kv * ni, cv * ni)
        deck_u, rail_u = self.axial
        if deck_u is not None and track.eccentricity > 0.0:
            ecc = track.eccentricity
            kh, ch = sup.K_bh * w * ecc, (sup.C_bh + self.extra * sup.K_bh) * w * ecc
            xr, xn = st.running_x, st.mesh.x
            tr = (s - xr[r]) / (xr[r + 1] - xr[r])
            td = (s - xn[e]) / (xn[e + 1] - xn[e])
            # p = K_bh (u_r - u_d - e w'), u by linear interpolation of the axial DOFs
            for dof, c in ((rail_u[r], 1 - tr), (rail_u[r + 1], tr), (deck_u[e], -(1 - td)), (deck_u[e + 1], -td)):
                _acc(C, dof, kh * c, ch * c)
            for dof, c in zip(dd, -ecc * dnd):
                _acc(C, dof, kh * c, ch * c)
        return s, F, C

    def _sleeper(self, i):
        F = {}
        st = self.s
        e = int(self.element[i])
        dd, nd, _ = self.element_row(st.mesh.x, st.deck_dofs, self.xs[i], e)
        c = self.c + self.extra * self.k
        _acc(F, self.tops[i], self.k, c)
        for dof, n in zip(dd, nd):
            _acc(F, dof, -self.k * n, -c * n)
        for dofs, n in self._twist_row(self.xs[i], e, -1.0):
            for dof, ni in zip(dofs, n):
                _acc(F, dof, self.k * ni, c * ni)
        return self.xs[i], F, {}

    def _twist_row(self, s, e, sign):
        """``[(twist DOFs of element e, sign y (1 - xi, xi))]`` at ``s``: the ``y phi`` part of
        the deck's displacement under the line; empty on the axis or without torsion."""
        if self.twist is None:
            return []
        xn = self.s.mesh.x
        xi = (s - xn[e]) / (xn[e + 1] - xn[e])
        return [((self.twist[e], self.twist[e + 1]), (sign * self.y * (1 - xi), sign * self.y * xi))]

    def _rail_pieces(self, e, lo, hi):
        """(rail element, a, b): the rail elements' shares of [lo, hi] in deck element e."""
        xr = self.rail_x
        first = int(np.searchsorted(xr, self.s.mesh.x[e], side="right")) - 1
        out = []
        r = first
        while r < xr.size - 1 and xr[r] < hi:
            a, b = max(xr[r], lo), min(xr[r + 1], hi)
            if b > a:
                out.append((r, a, b))
            r += 1
        return out

    def _gauss(self, e, lo, hi):
        gx, gw = self.gauss
        return [self._layer(a + (b - a) * g, e, r, (b - a) * w)
                for r, a, b in self._rail_pieces(e, lo, hi) for g, w in zip(gx, gw)]

    def on_element(self, e):
        if self.continuous:
            xn = self.s.mesh.x
            return self._gauss(e, xn[e], xn[e + 1])
        return [self._sleeper(i) for i in np.flatnonzero(self.element == e)]

    def left_of(self, e, x, side, tol):
        if self.continuous:
            return self._gauss(e, self.s.mesh.x[e], x)
        return [self._sleeper(i) for i in np.flatnonzero(self.element == e)
                if self.xs[i] < x - tol or (self.xs[i] <= x + tol and side > 0)]


def _acc(terms: dict, dof, wu: float, wv: float) -> None:
    """``terms[dof] += (wu, wv)`` for a free DOF (fixed ones, -1, carry nothing)."""
    if dof >= 0:
        t = terms.setdefault(int(dof), np.zeros(2))
        t += (wu, wv)
