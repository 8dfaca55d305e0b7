"""Bending moments and shear forces of the deck, from the element end forces of the FE model.

Sign convention (the project's: ``w`` and loads positive downward, x to the right):

* the **bending moment** M is positive in sagging (tension at the bottom fibre),
  ``M = -EI w''`` for a static state;
* the **shear force** is ``V = dM/dx``: at the left support of a simply supported span it
  equals the support's reaction (positive upward), at the right one minus it.

A section at ``x`` lies in deck element ``e`` = [x_i, x_j], at ``d = x - x_i`` (a section at
a node takes the element on its ``side``: +1 the one to the right, -1 the one to the left;
the shear jumps at a node that carries a support, a spring or a point mass, the moment does
not).  The element's end forces are those its nodes apply to it in the FE model's dynamic
equilibrium ``M_e a_e + C_e v_e + K_e u_e = f_e + g_e``:

    g_e = K_e (u_e + beta v_e) + M_e (a_e + alpha v_e) - f_e

(deck Rayleigh damping ``C_e = alpha M_e + beta K_e``; ``f_e`` the consistent loads of the
axles on the element).  The section forces follow from the equilibrium of the part
[x_i, x] of the element, its inertia and mass-proportional damping distributed as the
Hermite interpolation of ``a + alpha v`` (the consistent mass is exactly that distribution):

    V(x) = -g_wi - sum_{s_k <= x} F_k + int_0^d m (a + alpha v) dxi
    M(x) =  g_ti - d g_wi - sum_{s_k <= x} F_k (x - s_k) + int_0^d m (a + alpha v) (d - xi) dxi

(``beta K_e v`` is the Kelvin-Voigt share of the section forces).  Because the Hermite
functions hold the element's rigid-body motions, this partial-element equilibrium at
``d = h`` gives exactly the right-end forces ``M = -g_tj``, ``V = g_wj`` (tested), so the
moment is continuous across the nodes and ``V`` jumps only by nodal forces.

Everything except the loads is linear in the element's DOFs: ``u @ gu + v @ gv + a @ ga``
over the histories of the observed DOFs.  The axle terms are compiled
(:mod:`._section_kernel`).  Static values come from the same formula with ``a = v = 0`` and
``u = K^-1 f``; by Maxwell-Betti the static section force of a unit load at ``s`` is the
Hermite interpolation at ``s`` of ``z = K^-1 gu`` on the line the loads run on, plus the
local load term, so a static passage costs one solve per section force and no solve per
position.

Under a track the deck carries no axle: its loads are the track's (:class:`~.track_loads.TrackLoads`),
the forces of the springs under the sleepers (Models II, III) or of the ballast layer and the
couples of its longitudinal springs at the deck's top fibre (Model I).  A couple ``C`` (theta
sense) enters the element's consistent loads as ``C N'`` and the partial element's moment as
``+C`` (not its shear: there ``V = dM/dx - mu``, mu the couple per metre).  Being linear in
the state, these loads join the rows: the section forces are then functionals of the state
alone, and ``z`` lives on the rail.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..integrate.base import StateObservation
from .deck import element_sections
from .elements import beam_consistent_mass, beam_shape_functions, beam_stiffness
from .lines import track_mass_offsets
from .track_loads import TrackLoads

__all__ = ["DeckSections", "deck_sections", "deck_grid", "lm71_section_extremes", "forces_from_rows", "modal_maps", "section_history", "static_influence", "static_passage",
           "GRID_PER_SPAN"]

#: Sections per span of the deck grid the envelopes along the deck are taken on: the span's
#: tenth points (and both sides of every support, where the shear jumps).
GRID_PER_SPAN = 10

#: 3-point Gauss-Legendre on [0, 1]: exact for the quartic integrands (cubic N times the lever arm).
_GX, _GW = np.polynomial.legendre.leggauss(3)
_GX, _GW = 0.5 * (_GX + 1.0), 0.5 * _GW


@dataclass(frozen=True)
class DeckSections:
    """Sections of the deck where moments and shears are evaluated, and the linear maps to them.

    Attributes
    ----------
    x : float64 (n_sec,)
        Positions [m] from the deck's left end.
    side : int64 (n_sec,)
        +1: just right of ``x``, -1: just left (matters at nodes only).
    element : int64 (n_sec,)
        Deck element holding each section.
    offset : float64 (n_sec,)
        ``x - x_i`` [m] within the element.
    dofs : int64 (n_cols,)
        Free DOFs whose histories are recorded (the deck's; with a track also the tops of
        the sleeper columns).
    gu, gv, ga : float64 (n_cols, 2 n_sec)
        Section forces from ``u``, ``v`` and ``a`` of those DOFs: columns ``0..n_sec-1`` the
        moments [N m], ``n_sec..`` the shears [N].
    line_x : float64 (n_line,)
        Nodes [m] of the line the axles run on (the deck's; the rail's with a track).
    axles_on_deck : bool
        False with a track: the axles load the rail, the deck only through the rows.
    z : float64 (n_line - 1, 4, 2 n_sec)
        Static influence: the element DOF values of ``K^-1 gu`` on that line (zero at
        fixed DOFs).
    rows : StateObservation
        The same maps as rows over the state for the time-stepping kernels: row ``c`` (the
        moment of section c, then the shears) weighs ``u``, ``v``, ``a`` with ``gu``, ``gv``,
        ``ga`` on its element's DOFs (and the sleeper tops on it).
    line_element : int64 (n_sec,)
        The element of the running line the section's deck element is (the axles' local
        terms find their sections by it): ``element`` but on a bare chain of decks with
        gaps, whose running line holds the pier heads' nodes too.
    """

    x: np.ndarray
    side: np.ndarray
    element: np.ndarray
    offset: np.ndarray
    dofs: np.ndarray
    gu: np.ndarray
    gv: np.ndarray
    ga: np.ndarray
    line_x: np.ndarray
    axles_on_deck: bool
    z: np.ndarray
    rows: "StateObservation"
    line_element: np.ndarray | None = None

    @functools.cached_property
    def by_element(self) -> tuple[np.ndarray, np.ndarray]:
        """``(ptr, order)``: the sections of line element e are ``order[ptr[e]:ptr[e + 1]]``
        (none when the axles run on a track: they load no deck element directly)."""
        if not self.axles_on_deck:
            return np.zeros(self.line_x.size, dtype=np.int64), np.zeros(0, dtype=np.int64)
        element = self.element if self.line_element is None else self.line_element
        order = np.argsort(element, kind="stable").astype(np.int64)
        ptr = np.searchsorted(element[order], np.arange(self.line_x.size)).astype(np.int64)
        return ptr, order

    @functools.cached_property
    def z_cubics(self) -> np.ndarray:
        """float64 (n_el, 4, 2 n_sec): ``z`` as power-basis cubics of the local coordinate per
        element (:func:`railbridge.modal.basis.hermite_cubics`'s layout)."""
        from ..modal.basis import hermite_cubics

        nodes = np.concatenate([self.z[:, :2, :], self.z[-1:, 2:, :]])  # (n_nodes, 2, cols)
        return hermite_cubics(self.line_x, nodes)

    @property
    def n(self) -> int:
        return self.x.size


def deck_sections(structure, x, side=None) -> DeckSections:
    """The sections at ``x`` [m] of the deck, bare or under a track.

    Parameters
    ----------
    structure : Structure
    x : float64 (n_sec,)
        On the deck, [0, deck length].
    side : int64 (n_sec,), optional
        +1 (default) or -1, see :class:`DeckSections`.

    Raises
    ------
    ValueError
        A section off the deck.
    """
    track = structure.track
    loads = TrackLoads(structure) if track is not None else None
    x = np.atleast_1d(np.asarray(x, dtype=float))
    side = np.ones(x.size, dtype=np.int64) if side is None else np.asarray(side, dtype=np.int64)
    xn = structure.mesh.x
    tol = 1e-9 * max(1.0, float(xn[-1]))
    if np.any(x < xn[0] - tol) or np.any(x > xn[-1] + tol):
        raise ValueError(f"sections must lie on the deck [{xn[0]:g}, {xn[-1]:g}] m, got {x}")
    x = np.clip(x, xn[0], xn[-1])
    n_el = xn.size - 1
    e = np.searchsorted(xn, x, side="right") - 1
    at_node = np.abs(xn[np.clip(e, 0, n_el)] - x) <= tol
    e = np.where(at_node & (side < 0), e - 1, e)
    e = np.clip(e, 0, n_el - 1)
    if structure.mesh.joints.size:
        e = _beam_elements(structure.mesh, x, side, e, tol)
    d = np.clip(x - xn[e], 0.0, np.diff(xn)[e])
    n = x.size
    terms = _section_terms(structure, loads, x, side, e, d, tol)
    # the terms as matrices over the DOFs they weigh (gu, gv, ga) and as state rows
    cols = np.unique(np.concatenate([np.fromiter(t, dtype=np.int64) for t in terms]))
    where = {int(c): i for i, c in enumerate(cols)}
    g = np.zeros((3, cols.size, 2 * n))
    width = max(len(t) for t in terms)
    idx = np.zeros((2 * n, width), dtype=np.int64)
    wts = np.zeros((2 * n, 3, width))
    for c, t in enumerate(terms):
        for q, (dof, wq) in enumerate(t.items()):
            g[:, where[dof], c] = wq
            idx[c, q] = dof
            wts[c, :, q] = wq
    z = _static_influence_vectors(structure, cols, g[0])
    line_x = np.ascontiguousarray(structure.running_x, dtype=float)
    line_e = e.astype(np.int64)
    if line_x.size != xn.size:  # a bare chain with gaps: the running line has the pier heads' nodes too
        line_e = np.searchsorted(line_x, 0.5 * (xn[e] + xn[e + 1]), side="right").astype(np.int64) - 1
    return DeckSections(x=x, side=side, element=e.astype(np.int64), offset=d, dofs=cols.astype(np.int64),
                        gu=g[0], gv=g[1], ga=g[2], line_x=line_x,
                        axles_on_deck=track is None, z=np.ascontiguousarray(z), rows=StateObservation(idx, wts),
                        line_element=line_e)


def _beam_elements(mesh, x, side, e, tol: float) -> np.ndarray:
    """The sections' elements on a chain of decks: a section at a deck joint's node takes the
    deck on its ``side`` (the pair of nodes of a joint is no element); one inside a joint's
    gap is refused (no deck there)."""
    e = e.copy()
    cut = mesh.joints
    for k in np.flatnonzero(cut[e]):
        i = e[k]
        if abs(x[k] - mesh.x[i]) <= tol and i > 0:  # the left deck's end
            e[k] = i - 1
        elif abs(x[k] - mesh.x[i + 1]) <= tol and i + 1 < cut.size:  # the right deck's start
            e[k] = i + 1
        else:
            raise ValueError(f"a section at x = {x[k]:g} m lies in the gap of a deck joint, where there is no deck")
    return e


def _section_terms(structure, loads: TrackLoads | None, x, side, e, d, tol: float) -> list[dict[int, np.ndarray]]:
    """Per section force (the moments of the sections ``x`` [m] in their elements ``e`` at
    offsets ``d`` [m], then their shears): its weights ``(wu, wv, wa)`` on the state by DOF --
    the element's end forces and the partial element's inertia (module docstring), and under
    a track the track's loads on the element (``loads``)."""
    track, mesh, dofs_line = structure.track, structure.mesh, structure.deck_dofs
    xn = mesh.x
    h = np.diff(xn)
    if mesh.joints.size:  # a joint's pair of nodes is no element (never a section's): any length
        h = np.where(mesh.joints, 1.0, h)
    EI, m = element_sections(structure.bridge, mesh)
    offset, _ = track_mass_offsets([(ln.y, ln.track) for ln in structure.lines if ln.track is not None], track)
    if offset:
        m = m - offset  # the deck beam as modelled (deck_blocks' mass_offset)
    Ke = beam_stiffness(EI[:, None, None], h)
    Me = beam_consistent_mass(m[:, None, None], h)
    r = structure.rayleigh
    alpha, beta = float(r.alpha), float(r.beta)
    if structure.deck_rayleigh:  # a chain of decks: each element its deck's coefficients
        from .chain import deck_rayleigh_of_elements

        alphas, betas = deck_rayleigh_of_elements(structure)
    el_dofs = np.column_stack([dofs_line[:-1, 0], dofs_line[:-1, 1], dofs_line[1:, 0], dofs_line[1:, 1]])
    n = x.size
    terms: list[dict[int, np.ndarray]] = [{} for _ in range(2 * n)]

    def add(c, dof, wu, wv, wa):
        if dof >= 0:
            t = terms[c].setdefault(int(dof), np.zeros(3))
            t += (wu, wv, wa)

    for j in range(n):
        ej, dj, hj = e[j], d[j], h[e[j]]
        if structure.deck_rayleigh:
            alpha, beta = float(alphas[ej]), float(betas[ej])
        xi = _GX * dj / hj  # Gauss points on [0, d] in local coordinates
        N = beam_shape_functions(xi, hj)  # (3, 4)
        w = _GW * dj
        int_n = w @ N  # int_0^d N
        int_nl = (w * (dj - xi * hj)) @ N  # int_0^d N (d - xi)
        ck = (Ke[ej, 1] - dj * Ke[ej, 0], -Ke[ej, 0])
        cm = (Me[ej, 1] - dj * Me[ej, 0] + m[ej] * int_nl, -Me[ej, 0] + m[ej] * int_n)
        for c in range(2):
            for q in range(4):  # K_e (u + beta v) + M_e (a + alpha v)
                add(c * n + j, el_dofs[ej, q], ck[c][q], beta * ck[c][q] + alpha * cm[c][q], cm[c][q])
        if loads is None:
            continue
        # the track's loads on the element, as an axle's (:mod:`._section_kernel`): force F
        # adds -F N2 + d F N1 to the moment and F N1 to the shear through the element's
        # consistent loads, couple C adds -C N2' + d C N1' and C N1'; in the part [x_i, x]
        # F adds -F (x - s) and -F, C adds C to the moment only
        for s_k, F, C in loads.on_element(ej):
            _, n_k, dn_k = loads.element_row(xn, dofs_line, s_k, ej)
            for terms_k, c_m, c_v in ((F, dj * n_k[0] - n_k[1], n_k[0]), (C, dj * dn_k[0] - dn_k[1], dn_k[0])):
                for dof, (wu, wv) in terms_k.items():
                    add(j, dof, c_m * wu, c_m * wv, 0.0)
                    add(n + j, dof, c_v * wu, c_v * wv, 0.0)
        for s_k, F, C in loads.left_of(ej, x[j], side[j], tol):
            for dof, (wu, wv) in F.items():
                add(j, dof, -(x[j] - s_k) * wu, -(x[j] - s_k) * wv, 0.0)
                add(n + j, dof, -wu, -wv, 0.0)
            for dof, (wu, wv) in C.items():
                add(j, dof, wu, wv, 0.0)
    return terms


def _static_influence_vectors(structure, cols: np.ndarray, gu: np.ndarray) -> np.ndarray:
    """``z`` of :class:`DeckSections`: the static influence vectors ``K^-1 gu`` (one solve per
    section force; K is symmetric) at the element DOFs of the line the axles run on,
    float64 (n_line - 1, 4, n_forces)."""
    from ..integrate.banded import cholesky_solve_inplace, factor

    rhs = np.zeros((structure.n_dof, gu.shape[1]))
    rhs[cols] = gu
    chol = factor(structure.system.stiffness)
    for c in range(gu.shape[1]):
        col = np.ascontiguousarray(rhs[:, c])
        cholesky_solve_inplace(chol, col)
        rhs[:, c] = col
    rd = structure.running_dofs
    line_dofs = np.column_stack([rd[:-1, 0], rd[:-1, 1], rd[1:, 0], rd[1:, 1]])
    return np.where((line_dofs >= 0)[:, :, None], rhs[np.clip(line_dofs, 0, None)], 0.0)


def _load_terms(sec: DeckSections, pos0, speed: float, dt: float, n_rows: int, values, static: bool,
                acc: float = 0.0) -> np.ndarray:
    """The axle terms (:func:`~railbridge.fe._section_kernel.section_load_terms`), (n_rows, 2 n_sec)."""
    from ._section_kernel import section_load_terms

    values = np.ascontiguousarray(np.atleast_2d(values), dtype=float)
    out = np.zeros((n_rows, 2 * sec.n))
    z = sec.z if static else np.zeros((0, 4, 2 * sec.n))
    ptr, order = sec.by_element
    section_load_terms(sec.line_x, np.ascontiguousarray(pos0, dtype=float), float(speed), float(acc), float(dt), values,
                       ptr, order, sec.offset, sec.x, z, out)
    return out


def section_history(sec: DeckSections, u, v, a, pos0, speed: float, dt: float, values,
                    acc: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Moment and shear histories of a passage.

    Parameters
    ----------
    sec : DeckSections
    u, v, a : float64 (n_rows, n_cols)
        Histories of the DOFs ``sec.dofs`` [m, rad], [m/s, rad/s], [m/s^2, rad/s^2], row i
        at t = i dt.
    pos0 : float64 (n_axles,)
        Axle positions at t = 0 [m].
    speed, dt : float
        [m/s] at t = 0, [s].
    values : float64 (n_axles,) or (n_rows, n_axles)
        Axle forces on the deck [N], downward: constant (moving loads) or per row (contact
        forces of vehicles).
    acc : float
        The train's constant acceleration [m/s^2] (:mod:`railbridge.fe.travel`).

    Returns
    -------
    moment : float64 (n_rows, n_sec)
        [N m], sagging positive.
    shear : float64 (n_rows, n_sec)
        [N].
    """
    f = u @ sec.gu + v @ sec.gv + a @ sec.ga
    f += _load_terms(sec, pos0, speed, dt, u.shape[0], values, False, acc)
    return f[:, :sec.n], f[:, sec.n:]


def forces_from_rows(sec: DeckSections, recorded, pos0, speed: float, dt: float, values,
                     acc: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """:func:`section_history` from a time integration's records of ``sec.rows``
    (float64 (n_rows, 2 n_sec), ``History.sections``): the axle terms added."""
    f = recorded + _load_terms(sec, pos0, speed, dt, recorded.shape[0], values, False, acc)
    return f[:, :sec.n], f[:, sec.n:]


def modal_maps(sec: DeckSections, vectors: np.ndarray, frequencies: np.ndarray,
               damping_ratios: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The section forces of a modal solution by the mode-acceleration method: ``F(t) =
    F_static(t) + A q''(t) + B q'(t)`` with the static forces of the current loads
    (:func:`static_influence`'s, exact whatever the modes kept) and

        A = G_a Phi - G_u Phi / omega^2,   B = G_v Phi - G_u Phi 2 zeta / omega

    (``G_u``, ``G_v``, ``G_a`` = ``gu^T``, ``gv^T``, ``ga^T``; mass-normalised modes ``Phi``
    with ``K^-1 M phi = phi / omega^2`` and ``K^-1 C phi = 2 zeta phi / omega`` under Rayleigh
    damping; on a bare deck ``gv = beta gu + alpha ga``).  The
    elastic response is ``u = K^-1 (f - M u'' - C u')``; with every mode this is the FE's
    element-force formula exactly, and with few modes the quasi-static part -- the one that
    converges slowly in a mode sum, 7 % short under a load at mid-span with five modes -- is
    still exact.

    Parameters
    ----------
    sec : DeckSections
    vectors : float64 (n_dof, n_modes)
        Mass-normalised mode shapes over the FE DOFs.
    frequencies, damping_ratios : float64 (n_modes,)
        [Hz], [-].

    Returns
    -------
    A, B : float64 (2 n_sec, n_modes)
        Moments [N m] then shears [N] per unit q'' [m/s^2] and q' [m/s].
    """
    phi = vectors[sec.dofs]  # (n_cols, n_modes)
    gu, gv, ga = sec.gu.T @ phi, sec.gv.T @ phi, sec.ga.T @ phi
    w = 2 * np.pi * np.asarray(frequencies, dtype=float)
    z = np.asarray(damping_ratios, dtype=float)
    return ga - gu / (w * w), gv - gu * 2 * z / w


def static_influence(sec: DeckSections, s0: float, step: float, n: int) -> np.ndarray:
    """Static section forces per unit downward load at ``s = s0 + i step`` [m], i < n:
    float64 (n, 2 n_sec), moments [N m / N] then shears [N / N]; zero off the deck."""
    return _load_terms(sec, np.array([s0]), step, 1.0, n, np.ones((1, 1)), True)


def static_passage(sec: DeckSections, offsets, loads, grid: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
    """Extremes of the static section forces while the train (axles ``offsets`` [m] behind the
    first, ``loads`` [N]) is moved across the deck on a ``grid`` [m].

    Returns
    -------
    maxima, minima : float64 (2 n_sec,)
        Largest and smallest static moment [N m] and shear [N] of each section (the shear's
        influence line jumps by 1 at the section; the grid misses its extreme by at most the
        line's slope times ``grid``, ~1e-3 of the axle load on a 20 m span).
    """
    offsets = np.asarray(offsets, dtype=float)
    x0, x1 = float(sec.line_x[0]), float(sec.line_x[-1])
    n_rows = int(np.ceil((x1 - x0 + offsets.max()) / grid)) + 2
    f = _load_terms(sec, x0 - offsets, grid, 1.0, n_rows, loads, True)
    return f.max(axis=0), f.min(axis=0)


def deck_grid(structure) -> tuple[np.ndarray, np.ndarray]:
    """``(x, side)`` of the deck grid: every span's :data:`GRID_PER_SPAN` parts, both sides of
    every support that has deck on both sides, the deck's ends from inside (on a chain of
    decks, each deck's ends from inside)."""
    bridge = structure.bridge
    supports = bridge.support_positions
    xs, sides = [], []
    pairs = zip(supports[:-1], supports[1:])
    if bridge.has_joints:
        pairs = zip(bridge.span_starts, bridge.span_ends)
    for a, b in pairs:
        pts = np.linspace(a, b, GRID_PER_SPAN + 1)
        xs += list(pts)
        sides += [1] * GRID_PER_SPAN + [-1]
    x0, x1 = float(structure.mesh.x[0]), float(structure.mesh.x[-1])
    for xs_end, side in ((x0, 1), (x1, -1)):  # overhanging ends (free) are no supports
        if all(abs(xs_end - x) > 1e-9 for x in xs):
            xs.append(xs_end)
            sides.append(side)
    order = np.lexsort((np.asarray(sides), np.asarray(xs)))
    return np.asarray(xs, dtype=float)[order], np.asarray(sides, dtype=np.int64)[order]


@dataclass(frozen=True)
class InternalForces:
    """Bending moments and shears of one passage.

    Attributes
    ----------
    moment, shear : float64 (n_steps + 1, n_points)
        Histories at the output points [N m] (sagging positive), [N].
    grid_x : float64 (n_grid,)
        The deck grid (:func:`deck_grid`) [m].
    grid_side : int64 (n_grid,)
    grid_max, grid_min : float64 (2, n_grid)
        Largest and smallest moment (row 0) and shear (row 1) of the passage at each grid
        section.
    static_max, static_min : float64 (2, n_points + n_grid)
        The same of the train's static passage (axle loads placed anywhere on the deck), at
        the output points then the grid.
    """

    moment: np.ndarray
    shear: np.ndarray
    grid_x: np.ndarray
    grid_side: np.ndarray
    grid_max: np.ndarray
    grid_min: np.ndarray
    static_max: np.ndarray
    static_min: np.ndarray


@dataclass(frozen=True)
class SectionPlan:
    """What a run needs to compute :class:`InternalForces`: the sections (output points
    first, then the deck grid) and the static passage of the case's train."""

    sections: DeckSections
    n_points: int
    static_max: np.ndarray
    static_min: np.ndarray

    def forces(self, recorded, pos0, speed: float, dt: float, values, acc: float = 0.0) -> InternalForces:
        """:class:`InternalForces` from the kernel's records of ``sections.rows``
        (n_steps + 1, 2 n_sec), the axle terms added (see :func:`section_history`)."""
        return self.of(*forces_from_rows(self.sections, recorded, pos0, speed, dt, values, acc))

    def modal_passages(self, basis, passages, A, B, observe=None) -> list[InternalForces]:
        """:class:`InternalForces` of modal passages at constant speed (``basis``: their
        :class:`~railbridge.modal.ModalBasis`): the modal accelerations and velocities
        through :func:`modal_maps`' ``A``, ``B``, plus the static forces of the loads at every
        step -- the modal force ``sum_k F_k N(s_k) . z`` of the influence vectors ``z`` --
        and the axles' local terms (:func:`_load_terms`' sums), for all the passages in one
        compiled loop (:func:`railbridge.modal.modal_section_forces`; ``observe``: the outputs'
        histories it fills from the same recursion, see there)."""
        from ..modal import modal_section_forces

        moment, shear, hi, lo, starts = modal_section_forces(basis, passages, self.sections, A, B, self.n_points,
                                                             observe)
        return [self._result(moment[a:a + q.n_steps + 1], shear[a:a + q.n_steps + 1], hi[b], lo[b])
                for b, (a, q) in enumerate(zip(starts, passages))]

    def modal_forces_by_deck(self, parts, pos0, speed: float, dt: float, values, line_x) -> InternalForces:
        """:meth:`modal_passages`' forces of one passage on a chain of independent decks, deck by deck: ``parts``
        holds per deck ``(qdd, qd, cols, A, B, (e0, e1))`` -- its modes' accelerations and
        velocities, the columns (moments, then shears) of its sections, their maps and the
        elements of the (compacted) running line ``line_x`` it spans; the static part on that
        stretch only (the deck's influence vectors vanish elsewhere)."""
        from ..modal import modal_forces
        from ._section_kernel import modal_rows
        from .shape import compact_line

        sec = self.sections
        n_rows = parts[0][0].shape[0]
        loads = np.ascontiguousarray(values, dtype=float)
        f = _load_terms(sec, pos0, speed, dt, n_rows, loads, False)
        _, cubics = compact_line(sec.line_x, sec.z_cubics)
        steps = np.arange(n_rows, dtype=np.float64)
        for qdd, qd, cols, A, B, (e0, e1) in parts:
            static = np.zeros((cols.size, n_rows))
            modal_forces(np.ascontiguousarray(line_x[e0:e1 + 2]), np.ascontiguousarray(cubics[e0:e1 + 1][:, :, cols]),
                         float(dt), np.ascontiguousarray(pos0, dtype=float), loads, float(speed), n_rows - 1, steps,
                         np.empty(n_rows), static)
            part = np.ascontiguousarray(f[:, cols])
            modal_rows(np.ascontiguousarray(qdd), np.ascontiguousarray(qd), np.ascontiguousarray(A.T),
                       np.ascontiguousarray(B.T), static, part)
            f[:, cols] = part
        return self.of(f[:, :sec.n], f[:, sec.n:])

    def of(self, M, V) -> InternalForces:
        """:class:`InternalForces` of the moment and shear histories at every section."""
        from ._section_kernel import column_extremes

        n = self.sections.n
        hi, lo = np.empty(2 * n), np.empty(2 * n)
        column_extremes(M, hi[:n], lo[:n])
        column_extremes(V, hi[n:], lo[n:])
        k = self.n_points
        return self._result(np.ascontiguousarray(M[:, :k]), np.ascontiguousarray(V[:, :k]), hi, lo)

    def _result(self, moment, shear, hi, lo) -> InternalForces:
        """:class:`InternalForces` of the output points' histories and the extremes ``hi``,
        ``lo`` (2 n_sec,) of every section's moment, then shear."""
        k = self.n_points
        n = self.sections.n
        return InternalForces(
            moment=moment, shear=shear, grid_x=self.sections.x[k:], grid_side=self.sections.side[k:],
            grid_max=np.stack([hi[k:n], hi[n + k:]]), grid_min=np.stack([lo[k:n], lo[n + k:]]),
            static_max=self.static_max.reshape(2, n), static_min=self.static_min.reshape(2, n),
        )


def section_plan(structure, points_x, offsets, loads) -> SectionPlan:
    """The sections of a case: its output points (``points_x`` [m], on the deck)
    and the deck grid, with the static passage of the train (``offsets`` [m], ``loads``
    [N])."""
    gx, gs = deck_grid(structure)
    px = np.asarray(points_x, dtype=float)
    sec = deck_sections(structure, np.concatenate([px, gx]), np.concatenate([np.ones(px.size, dtype=np.int64), gs]))
    hi, lo = static_passage(sec, offsets, loads)
    return SectionPlan(sec, int(px.size), hi, lo)


def lm71_section_extremes(sec: DeckSections, grid: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
    """Most unfavourable LM71 (alpha = 1, no dynamic factor) section forces, each sense apart:
    ``(maxima, minima)``, float64 (2 n_sec,) each (moments [N m] then shears [N]), the
    distributed load wherever it increases the effect sought
    (:func:`~railbridge.fe.static.lm71_effect`).  The influence lines are sampled on ``grid``
    [m]; the shear's jump at its section is then smeared over one grid step (an error of the
    distributed load over 2 cm, ~1e-3 of a span's support shear)."""
    from ..model.train import LoadModel71
    from .static import lm71_effect

    lm71 = LoadModel71()
    x0, x1 = float(sec.line_x[0]), float(sec.line_x[-1])
    n = int(np.ceil((x1 - x0) / grid)) + 1
    s = np.linspace(x0, x1, n)
    eta = static_influence(sec, x0, (x1 - x0) / (n - 1), n)
    hi = np.array([lm71_effect(s - x0, eta[:, c], lm71)[0].max() for c in range(eta.shape[1])])
    lo = np.array([-lm71_effect(s - x0, -eta[:, c], lm71)[0].max() for c in range(eta.shape[1])])
    return hi, lo
