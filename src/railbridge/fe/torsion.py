"""A deck with torsion: eccentric observation and loads, torsional moments and the deck twist.

Conventions of :mod:`railbridge.model.torsion`: a deck point at ``y`` moves down by
``w + y phi``; the twist ``phi`` is linear on each element (St Venant torsion), so a
quantity at ``y`` is the Hermite interpolation of ``w`` plus ``y`` times the linear
interpolation of ``phi`` -- six DOFs of an element.

**Torsional moment** ``T = GJ dphi/dx`` at a section x of element e = [x_i, x_j] (offset
``d``), from the element's end torques in the dynamic equilibrium
``M_e a_e + C_e v_e + K_e u_e = f_e + g_e`` (as the shear of :mod:`.section_forces`):

    T(x) = -g_i - sum_{s_k <= x} F_k y_k + int_0^d I_p (a + alpha v) dxi

(``g_i`` of the twist DOF of node i, ``F_k y_k`` the torque of an axle at ``s_k`` on the
element, deck Rayleigh damping ``C_e = alpha M_e + beta K_e``).  Everything but the axle
term is a linear functional of the state (rows the time-stepping kernels record); the axle
term is ``F y (1 - xi_s) - F y [s <= x]`` of the axles on the element.  The modal solver
takes the same rows by the mode-acceleration method, the static part from the influence
``z = K^-1 g_u`` (:func:`railbridge.fe.section_forces.modal_maps` for moments).

**Deck twist** over 3 m (EN 1990 A2.4.4.2.2): the change of cant of a track of gauge
``s = 1.435 m`` over a base of 3 m, ``t(a) = s (phi(a + 3) - phi(a))``; the rigid
cross-section makes it the same under every track (the bending ``w`` cancels between its
rails).  Off the deck (on the embankments) ``phi = 0``.  ``t(a)`` is piecewise linear in
``a`` between the windows whose ends meet a node, so its extremes over the deck are taken
exactly at those windows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..integrate.base import StateObservation
from ..model.torsion import TRACK_GAUGE
from .deck import element_torsion, torsion_mass, torsion_stiffness
from .shape import observation_matrix

__all__ = ["eccentric_observation", "RunningLine", "running_line", "TWIST_BASE", "TorsionPlan", "TorsionResult",
           "torsion_plan", "first_torsional_frequency", "twist_windows"]

#: Base length of the deck twist [m] (EN 1990 A2.4.4.2.2).
TWIST_BASE = 3.0


def eccentric_observation(line_x: np.ndarray, line_dofs: np.ndarray, twist_dofs: np.ndarray, x, y: float):
    """Rows (idx, weights), float64 (n, 6), of ``w + y phi`` at the deck points ``x`` [m]:
    the Hermite row of ``w`` (:func:`~railbridge.fe.shape.observation_matrix`) and ``y``
    times the linear interpolation of ``phi`` (0 where the DOF is held)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    i4, w4 = observation_matrix(line_x, line_dofs, x)
    e, xi = _elements(line_x, x)
    idx = np.zeros((x.size, 6), dtype=np.int64)
    wts = np.zeros((x.size, 6))
    idx[:, :4], wts[:, :4] = i4, w4
    for j, (node, n) in enumerate(((e, 1.0 - xi), (e + 1, xi))):
        d = twist_dofs[node]
        ok = d >= 0
        idx[ok, 4 + j] = d[ok]
        wts[ok, 4 + j] = (y * n)[ok]
    return idx, wts


def _elements(line_x: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Element (as :func:`~railbridge.fe.shape.locate`: the one to the right of a node, the
    last node on the last element) and local coordinate of each ``s`` on the line."""
    e = np.clip(np.searchsorted(line_x, s, side="right") - 1, 0, line_x.size - 2)
    h = line_x[e + 1] - line_x[e]
    return e, np.clip((s - line_x[e]) / h, 0.0, 1.0)


class RunningLine(NamedTuple):
    """Where a train's loads act: the Hermite line ``x``, ``dofs`` (w, theta per node) and,
    on a deck with torsion at ``y != 0``, the ``twist`` DOFs of its nodes that take the
    loads' torques (empty otherwise)."""

    x: np.ndarray
    dofs: np.ndarray
    twist: np.ndarray
    y: float


def running_line(structure, y: float = 0.0) -> RunningLine:
    """The running line of a line at ``y`` [m] on the bare deck of ``structure``: the deck's
    Hermite line, with its twist DOFs when the line is off the axis of a deck with
    torsion."""
    twist = structure.twist_dofs if structure.has_torsion and y != 0.0 else np.zeros(0, dtype=np.int64)
    if y != 0.0 and not structure.has_torsion:
        raise ValueError(f"a line at y = {y:g} m needs a deck with torsion")
    return RunningLine(np.asarray(structure.running_x, dtype=float), structure.running_dofs,
                       np.ascontiguousarray(twist, dtype=np.int64), float(y))


def twist_windows(deck_x: np.ndarray, base: float = TWIST_BASE) -> np.ndarray:
    """Start ``a`` [m] of every 3 m window whose ends meet a deck node or a deck end: the
    breakpoints of the piecewise linear twist ``t(a)`` for ``a`` from ``-base`` (the window
    ending at the left deck end) to the right deck end."""
    x0, x1 = float(deck_x[0]), float(deck_x[-1])
    a = np.concatenate([deck_x, deck_x - base])
    a = a[(a >= x0 - base - 1e-9) & (a <= x1 + 1e-9)]
    return np.unique(np.round(a, 9))


def _twist_rows(structure, windows: np.ndarray, gauge: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows (idx, u weights), (n_windows, 4): ``gauge (phi(a + 3) - phi(a))`` of each window,
    phi = 0 off the deck."""
    xn = structure.mesh.x
    twist = structure.twist_dofs
    idx = np.zeros((windows.size, 4), dtype=np.int64)
    w = np.zeros((windows.size, 4))
    for col, (z, sign) in enumerate(((windows + TWIST_BASE, 1.0), (windows, -1.0))):
        on = (z >= xn[0] - 1e-9) & (z <= xn[-1] + 1e-9)
        e, xi = _elements(xn, np.clip(z, xn[0], xn[-1]))
        for j, (node, n) in enumerate(((e, 1.0 - xi), (e + 1, xi))):
            d = twist[node]
            ok = on & (d >= 0)
            idx[ok, 2 * col + j] = d[ok]
            w[ok, 2 * col + j] = sign * gauge * n[ok]
    return idx, w


@dataclass(frozen=True)
class TorsionResult:
    """Torsional moments and the deck twist of one passage.

    Attributes
    ----------
    torque : float64 (n_steps + 1, n_points)
        Torsional moment at the output points [N m] (``GJ dphi/dx``).
    grid_x : float64 (n_grid,)
        The deck grid (:func:`railbridge.fe.section_forces.deck_grid`) [m].
    grid_side : int64 (n_grid,)
    grid_max, grid_min : float64 (n_grid,)
        Largest and smallest torsional moment of the passage at each grid section [N m].
    twist_windows : float64 (n_windows,)
        Start of each 3 m window [m] (:func:`twist_windows`).
    twist_max : float64 (n_windows,)
        Largest |twist| of each window over the passage [m over 3 m].
    max_twist : float
        The largest of them [m over 3 m].
    max_twist_x : float
        Start of its window [m].
    max_twist_t : float
        When [s].
    """

    torque: np.ndarray
    grid_x: np.ndarray
    grid_side: np.ndarray
    grid_max: np.ndarray
    grid_min: np.ndarray
    twist_windows: np.ndarray
    twist_max: np.ndarray
    max_twist: float
    max_twist_x: float
    max_twist_t: float


@dataclass(frozen=True)
class TorsionPlan:
    """What a run of a deck with torsion records and how it becomes a :class:`TorsionResult`.

    Attributes
    ----------
    x, side, element, offset : ndarray (n_sec,)
        The torque sections: the output points then the deck grid, as in
        :class:`~railbridge.fe.section_forces.DeckSections`.
    n_points : int
        Of the sections, the output points'.
    on_deck : bool (n_points,)
        The output points on the deck (those off it, on an approach, have no torque: NaN).
    windows : float64 (n_windows,)
        The twist windows.
    rows : StateObservation
        Torques (``n_sec`` rows) then twists (``n_windows`` rows) as state functionals.
    line_x : float64 (n_nodes,)
        The deck's nodes (where the axles' local torque terms are found).
    z : float64 (n_nodes, 3, n_sec + n_windows)
        Static influence ``K^-1 g_u`` of each row (torques, then twists) at the deck nodes'
        ``(w, theta, phi)`` (0 at held DOFs): by Maxwell-Betti the static value of a unit load
        at ``s`` on a line at ``y`` is the Hermite interpolation of ``w, theta`` plus ``y``
        times the linear one of ``phi`` (the torques' local terms apart).
    """

    x: np.ndarray
    side: np.ndarray
    element: np.ndarray
    offset: np.ndarray
    n_points: int
    on_deck: np.ndarray
    windows: np.ndarray
    rows: StateObservation
    line_x: np.ndarray
    z: np.ndarray

    @property
    def n_sec(self) -> int:
        return int(self.x.size)

    # -- the axles' local terms ----------------------------------------------------------------
    def axle_terms(self, positions: np.ndarray, torques: np.ndarray) -> np.ndarray:
        """``F y (1 - xi_s) - F y [s <= x]`` of the axles on each section's element, float64
        (n_rows, n_sec); ``positions`` (n_rows, n_axles) [m], ``torques`` ``F_k y_k`` [N m]
        (n_axles,) or (n_rows, n_axles)."""
        xn = self.line_x
        s = np.asarray(positions, dtype=float)
        torques = np.broadcast_to(np.asarray(torques, dtype=float), s.shape)
        on = (s >= xn[0]) & (s <= xn[-1])
        e, xi = _elements(xn, np.clip(s, xn[0], xn[-1]))
        out = np.zeros((s.shape[0], self.n_sec))
        for c in range(self.n_sec):
            m = on & (e == self.element[c])
            if not m.any():
                continue
            term = torques * ((1.0 - xi) - (s <= self.x[c]))
            out[:, c] = np.where(m, term, 0.0).sum(axis=1)
        return out

    def static_terms(self, positions: np.ndarray, loads: np.ndarray, y: np.ndarray) -> np.ndarray:
        """``z . f(s)`` of every axle at every row, float64 (n_rows, n_sec + n_windows): the
        static torques (without their local terms) and twists of the current loads
        (``loads`` [N] and ``y`` [m] per axle)."""
        xn = self.line_x
        s = np.asarray(positions, dtype=float)
        loads = np.asarray(loads, dtype=float)
        y = np.broadcast_to(np.asarray(y, dtype=float), loads.shape)
        z = self.z
        out = np.zeros((s.shape[0], z.shape[2]))
        for k in range(s.shape[1]):  # axle by axle: (n_rows, n_cols) at a time
            sk = s[:, k]
            on = (sk >= xn[0]) & (sk <= xn[-1])
            if not on.any():
                continue
            e, xi = _elements(xn, np.clip(sk, xn[0], xn[-1]))
            e, xi = e[on], xi[on]
            h = xn[e + 1] - xn[e]
            xi2, xi3 = xi * xi, xi * xi * xi
            val = ((1 - 3 * xi2 + 2 * xi3)[:, None] * z[e, 0] + (h * (xi - 2 * xi2 + xi3))[:, None] * z[e, 1]
                   + (3 * xi2 - 2 * xi3)[:, None] * z[e + 1, 0] + (h * (xi3 - xi2))[:, None] * z[e + 1, 1])
            if y[k] != 0.0:
                val += y[k] * ((1 - xi)[:, None] * z[e, 2] + xi[:, None] * z[e + 1, 2])
            out[on] += loads[k] * val
        return out

    # -- results ---------------------------------------------------------------------------------
    def result(self, recorded: np.ndarray, positions: np.ndarray, torques, dt: float) -> TorsionResult:
        """:class:`TorsionResult` from a time integration's records of :attr:`rows`
        (n_rows, n_sec + n_windows), the axles' local terms added."""
        T = recorded[:, :self.n_sec] + self.axle_terms(positions, torques)
        return self.of(T, recorded[:, self.n_sec:], dt)

    def of(self, T: np.ndarray, twist: np.ndarray, dt: float) -> TorsionResult:
        """:class:`TorsionResult` of the torque histories at every section and the twist
        histories of every window."""
        k = self.n_points
        T = np.array(T, dtype=float)
        T[:, :k][:, ~self.on_deck] = np.nan
        a = np.abs(twist)
        tmax = a.max(axis=0) if a.size else np.zeros(self.windows.size)
        j = int(np.argmax(tmax)) if tmax.size else 0
        i = int(np.argmax(a[:, j])) if a.size else 0
        return TorsionResult(
            torque=np.ascontiguousarray(T[:, :k]), grid_x=self.x[k:], grid_side=self.side[k:],
            grid_max=T[:, k:].max(axis=0), grid_min=T[:, k:].min(axis=0), twist_windows=self.windows, twist_max=tmax,
            max_twist=float(tmax[j]) if tmax.size else 0.0, max_twist_x=float(self.windows[j]) if tmax.size else 0.0,
            max_twist_t=i * dt)


def torsion_plan(structure, points_x, gauge: float = TRACK_GAUGE) -> TorsionPlan:
    """The :class:`TorsionPlan` of a deck with torsion: torques at ``points_x`` [m] (on the
    deck) and the deck grid, twists of every 3 m window."""
    from .section_forces import deck_grid

    gx, gs = deck_grid(structure)
    px = np.asarray(points_x, dtype=float)
    xn0 = structure.mesh.x
    on_deck = (px >= xn0[0] - 1e-9) & (px <= xn0[-1] + 1e-9)
    x = np.concatenate([px, gx])
    side = np.concatenate([np.ones(px.size, dtype=np.int64), gs])
    xn = structure.mesh.x
    tol = 1e-9 * max(1.0, float(xn[-1]))
    x = np.clip(x, xn[0], xn[-1])
    n_el = xn.size - 1
    e = np.searchsorted(xn, x, side="right") - 1
    at_node = np.abs(xn[np.clip(e, 0, n_el)] - x) <= tol
    e = np.clip(np.where(at_node & (side < 0), e - 1, e), 0, n_el - 1)
    d = np.clip(x - xn[e], 0.0, np.diff(xn)[e])
    ti, tw = _torque_rows(structure, e, d, x, side, tol)
    windows = twist_windows(xn)
    wi, ww = _twist_rows(structure, windows, gauge)
    width = max(ti.shape[1], wi.shape[1])
    idx = np.zeros((ti.shape[0] + wi.shape[0], width), dtype=np.int64)
    wts = np.zeros((idx.shape[0], 3, width))
    idx[:ti.shape[0], :ti.shape[1]], wts[:ti.shape[0], :, :ti.shape[1]] = ti, tw
    idx[ti.shape[0]:, :wi.shape[1]], wts[ti.shape[0]:, 0, :wi.shape[1]] = wi, ww
    z = _static_influence(structure, idx, wts[:, 0, :])
    return TorsionPlan(x, side, e.astype(np.int64), d, int(px.size), on_deck, windows, StateObservation(idx, wts),
                       np.ascontiguousarray(xn, dtype=float), z)


def _torque_rows(structure, e: np.ndarray, d: np.ndarray, x: np.ndarray, side: np.ndarray,
                 tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows (idx (n, k), weights (n, 3, k)) of the state part of the torque at offset ``d``
    of element ``e`` (module docstring).  Under tracks off the axis their loads on the deck
    are the element's torques: a spring force ``F`` (a functional of the state) at ``s`` on
    a line at ``y`` adds ``y F ((1 - xi_s) - [s <= x])``, as an axle's local term."""
    from .lines import track_mass_offsets
    from .track_loads import TrackLoads

    xn = structure.mesh.x
    h = np.diff(xn)
    GJ, Ip = element_torsion(structure.bridge, structure.mesh)
    tracked = [(ln.y, ln.track) for ln in structure.lines if ln.track is not None]
    _, polar_offset = track_mass_offsets(tracked, structure.track)
    if polar_offset:
        Ip = Ip - polar_offset  # the deck as modelled (deck_blocks' polar_offset)
    Ke = torsion_stiffness(GJ, h)
    Me = torsion_mass(Ip, h)
    alpha, beta = float(structure.rayleigh.alpha), float(structure.rayleigh.beta)
    tw = structure.twist_dofs
    loads = TrackLoads(structure) if structure.track is not None else None
    if loads is not None and not loads.eccentric:
        loads = None
    terms: list[dict[int, np.ndarray]] = [{} for _ in range(e.size)]

    def add(c, dof, wu, wv, wa):
        if dof >= 0:
            t = terms[c].setdefault(int(dof), np.zeros(3))
            t += (wu, wv, wa)

    for c, (ec, dc) in enumerate(zip(e, d)):
        hc = h[ec]
        int_n = np.array([dc - dc * dc / (2 * hc), dc * dc / (2 * hc)])  # int_0^d N
        wu = -Ke[ec, 0]
        wa = -Me[ec, 0] + Ip[ec] * int_n
        wv = beta * wu + alpha * wa
        for q, node in enumerate((ec, ec + 1)):
            add(c, tw[node], wu[q], wv[q], wa[q])
        if loads is None:
            continue
        for s_k, F, y in loads.torques_on(ec):
            coef = y * (1.0 - (s_k - xn[ec]) / hc)
            for dof, (fu, fv) in F.items():
                add(c, dof, coef * fu, coef * fv, 0.0)
        for _s, F, y in loads.torques_left_of(ec, x[c], side[c], tol):
            for dof, (fu, fv) in F.items():
                add(c, dof, -y * fu, -y * fv, 0.0)
    width = max(2, max(len(t) for t in terms))
    idx = np.zeros((e.size, width), dtype=np.int64)
    w = np.zeros((e.size, 3, width))
    for c, t in enumerate(terms):
        for q, (dof, wq) in enumerate(t.items()):
            idx[c, q] = dof
            w[c, :, q] = wq
    return idx, w


def _static_influence(structure, idx: np.ndarray, gu: np.ndarray) -> np.ndarray:
    """``K^-1 g_u`` of each torque row at the deck nodes' ``(w, theta, phi)``, float64
    (n_nodes, 3, n_rows) (one solve per row; K is symmetric)."""
    from ..integrate.banded import cholesky_solve_inplace, factor

    chol = factor(structure.system.stiffness)
    n_nodes = structure.mesh.x.size
    dofs = np.column_stack([structure.deck_dofs, structure.twist_dofs])  # (n_nodes, 3)
    out = np.zeros((n_nodes, 3, idx.shape[0]))
    for c in range(idx.shape[0]):
        rhs = np.zeros(structure.n_dof)
        np.add.at(rhs, idx[c], gu[c])
        cholesky_solve_inplace(chol, rhs)
        out[:, :, c] = np.where(dofs >= 0, rhs[np.clip(dofs, 0, None)], 0.0)
    return out


def first_torsional_frequency(structure, max_modes: int = 96) -> float:
    """The lowest frequency [Hz] of a mode that is mostly twist of the deck (at least half its
    kinetic energy in the ``phi`` DOFs), looked for among ever more of the lowest modes (up
    to ``max_modes``); NaN without torsion or when none is found."""
    from .eigen import eigenmodes
    from .structure import BENDING_SHARE, deck_bending_shares

    if not structure.has_torsion:
        return float("nan")
    f = structure.torsional_frequencies
    if f.size:
        return float(f[0])
    s = structure.system
    k = max(2 * structure.modes.frequencies.size, 12)
    while True:
        k = min(k, s.n_dof, max_modes)
        modes = eigenmodes(s.mass, s.stiffness, k)
        share = deck_bending_shares(s.mass, modes, structure.twist_dofs)
        f = modes.frequencies[share >= BENDING_SHARE]
        if f.size:
            return float(f[0])
        if k >= min(s.n_dof, max_modes) or modes.frequencies.size < k:
            return float("nan")
        k *= 2
