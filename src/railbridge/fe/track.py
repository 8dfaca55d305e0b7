"""Finite-element model of deck + ballasted track (Models I, II, III) with approaches.

The rail runs continuously from the start of the left approach to the end of the right
one; on the bridge its supports (continuous springs, or railpad-sleeper-ballast chains at
every sleeper) rest on the deck, on the approaches on a rigid base -- with the approach's own
values and layering when the track has them (``Track.approach``, ``Track.sub_ballast``: the
columns are drawn in :mod:`railbridge.model.track`).  The rail's own Rayleigh damping
(``Rail.alpha``, ``Rail.beta``) is added element by element from its beam matrices.  The
deck runs from x = 0 to ``Bridge.length``: it ends at its end supports, or at the free ends
of its overhangs (``Bridge.overhangs``), and the rail continues over the gap to the
approach's rigid base; everything between the deck's ends rests on the deck.  Point connections that do not fall on a deck node are
distributed to the deck element's DOFs with its Hermite shape functions (work-consistent).

All DOFs are numbered by station (their x coordinate), so every connection couples DOFs
that are close in the numbering and M, C, K stay banded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.bridge import Bridge
from ..model.track import ContinuousSupport, DiscreteSupport, Track
from .deck import DeckMesh, deck_blocks, element_decks, element_sections
from .elements import beam_consistent_mass, beam_stiffness
from .lines import track_mass_offsets
from .shape import locate

__all__ = ["TrackAssembly", "LineAssembly", "assemble_track", "rail_nodes", "sleeper_positions", "deck_element"]

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)  # exact for the degree-6 products


@dataclass(frozen=True)
class TrackAssembly:
    """Blocks and numbering of the coupled deck-track model.

    Attributes
    ----------
    n_dof : int
    stiffness, mass, damping : list of (dofs, mats)
        Element blocks in the final (station-ordered) numbering.  ``damping`` holds the
        track dashpots only; the deck's Rayleigh damping is built from ``deck_stiffness`` and
        ``deck_mass``.
    deck_stiffness, deck_mass : list of (dofs, mats)
        The deck's own blocks (for Rayleigh damping of the deck only).
    deck_dofs : int64 (n_deck_nodes, 2)
    rail_x : float64 (n_rail_nodes,)
    rail_dofs : int64 (n_rail_nodes, 2)
    sleeper_x : float64 (n_sleepers,)
    sleeper_dofs, ballast_dofs, sub_ballast_dofs : int64 (n_sleepers,)
        -1 where the layer does not exist (Model II has ballast masses only on layered
        approaches; sub-ballast masses exist only there).
    deck_mass_per_m : float
        Mass per metre given to the deck beam [kg/m].
    deck_axial_dofs, rail_axial_dofs : int64 (n_deck_nodes,), (n_rail_nodes,) or None
        Model I with longitudinal springs: the axial DOF of every deck and rail node (-1 where
        fixed); None otherwise.
    deck_parts : tuple of (list, list)
        A chain of decks: each deck unit's own stiffness and mass blocks (its Rayleigh
        damping's); empty for a single deck.
    pier_dofs : int64 (n_spans - 1,) or None
        A chain of decks: the DOF of each pier head (-1: rigid or condensed).
    twist_dofs : int64 (n_deck_nodes,)
        A deck with torsion: the twist DOF of every deck node (-1 at forks); empty otherwise.
    lines : tuple of LineAssembly
        Every track line (the fields above from ``rail_x`` on are the first one's).
    """

    n_dof: int
    stiffness: list
    mass: list
    damping: list
    deck_stiffness: list
    deck_mass: list
    deck_dofs: np.ndarray
    rail_x: np.ndarray
    rail_dofs: np.ndarray
    sleeper_x: np.ndarray
    sleeper_dofs: np.ndarray
    ballast_dofs: np.ndarray
    deck_mass_per_m: float
    sub_ballast_dofs: np.ndarray | None = None
    deck_axial_dofs: np.ndarray | None = None
    rail_axial_dofs: np.ndarray | None = None
    deck_parts: tuple = ()
    pier_dofs: np.ndarray | None = None
    twist_dofs: np.ndarray | None = None
    lines: tuple = ()


@dataclass(frozen=True)
class LineAssembly:
    """One track line of a :class:`TrackAssembly`: its lateral position ``y`` [m], track, rail
    and sleeper columns (the fields of the same names there)."""

    y: float
    track: Track
    rail_x: np.ndarray
    rail_dofs: np.ndarray
    sleeper_x: np.ndarray
    sleeper_dofs: np.ndarray
    ballast_dofs: np.ndarray
    sub_ballast_dofs: np.ndarray | None = None
    rail_axial_dofs: np.ndarray | None = None


def sleeper_positions(length: float, track: Track) -> np.ndarray:
    """Sleeper x [m]: every ``d_s``, symmetric about mid-bridge, over bridge and approaches."""
    d = track.support.d_s
    mid = 0.5 * length
    half = mid + track.approach_length
    k = int(np.floor(half / d + 1e-9))
    return mid + d * np.arange(-k, k + 1)


def rail_nodes(deck_x: np.ndarray, track: Track) -> np.ndarray:
    """Rail node x [m], no element longer than ``track.element_length``.

    Model I: the rail nodes contain every deck node, so each rail element lies inside one
    deck element and the rail-deck spring integrals are exact.  Models II/III: a node at every
    sleeper (and at the rail ends, half a bay beyond the outer sleepers).
    """
    L = float(deck_x[-1])
    h = track.element_length
    if isinstance(track.support, DiscreteSupport):
        xs = sleeper_positions(L, track)
        d = track.support.d_s
        breaks = np.concatenate([[xs[0] - 0.5 * d], xs, [xs[-1] + 0.5 * d]])
    else:
        a = track.approach_length
        left = np.linspace(-a, 0.0, max(1, int(np.ceil(a / h - 1e-9))) + 1) if a > 0 else np.array([0.0])
        right = L + (left[::-1] * -1.0)
        breaks = np.unique(np.concatenate([left, deck_x, right]))
    out = [breaks[:1]]
    for x0, x1 in zip(breaks[:-1], breaks[1:]):
        n = max(1, int(np.ceil((x1 - x0) / h - 1e-9)))
        out.append(x0 + (x1 - x0) * np.arange(1, n + 1) / n)
    return np.concatenate(out)


def _hermite_row(x_nodes, dofs, s):
    """(dofs(4), N(4), dN/dx(4)) of a Hermite line at s (on the element that holds s)."""
    return _row_on(x_nodes, dofs, s, locate(x_nodes, s))


class _Blocks:
    """Collects (dofs, matrix) blocks of varying size, grouped by size for assembly."""

    def __init__(self):
        self.items: dict[int, tuple[list, list]] = {}

    def add(self, dofs, mat):
        d, m = self.items.setdefault(len(dofs), ([], []))
        d.append(np.asarray(dofs, dtype=np.int64))
        m.append(np.asarray(mat, dtype=float))

    def add_spring(self, dofs, coeffs, k):
        """Spring of stiffness k on the relative displacement sum(coeffs * u[dofs])."""
        c = np.asarray(coeffs, dtype=float)
        self.add(dofs, k * np.outer(c, c))

    def blocks(self, remap):
        out = []
        for d, m in self.items.values():
            d = np.stack(d)
            out.append((np.where(d >= 0, remap[np.clip(d, 0, None)], -1), np.stack(m)))
        return out


class _Stations:
    """The provisional numbering: every DOF gets the station x [m] it sits at and a tie-break
    rank (0 rail, 1 sleeper, 2 ballast and sub-ballast, 3 deck); :meth:`remap` then numbers
    them by station, so that every connection couples DOFs close in the numbering."""

    def __init__(self):
        self.xs: list[float] = []
        self.order: list[int] = []

    def new(self, x, rank) -> int:
        self.xs.append(x)
        self.order.append(rank)
        return len(self.xs) - 1

    def remap(self) -> np.ndarray:
        """Provisional DOF -> final DOF (by station, then rank, then creation)."""
        xs_a, order_a = np.asarray(self.xs), np.asarray(self.order)
        perm = np.lexsort((np.arange(xs_a.size), order_a, np.round(xs_a, 9)))
        remap = np.empty(perm.size, dtype=np.int64)
        remap[perm] = np.arange(perm.size)
        return remap


def assemble_track(bridge: Bridge, mesh: DeckMesh, track: Track, lines=None) -> TrackAssembly:
    """Number the DOFs of deck and track by station and build all element blocks.

    ``lines``: ``(y, track)`` of every track line, each resting on the deck at its lateral
    position ``y`` [m] (on ``w + y phi`` of a deck with torsion); default one line at y = 0
    carrying ``track``, the numbering and blocks exactly as before lines existed."""
    lines = [(0.0, track)] if lines is None else list(lines)
    L = bridge.length
    # the modelled tracks' mass comes off the deck beam where the deck mass is said to include it
    offset, polar_offset = track_mass_offsets(lines, track)
    m_track = sum(t.mass_per_metre for _, t in lines)
    m_deck = bridge.mass - offset  # of the reference section (the longest span's)
    if float(bridge.span_mass.min()) - offset <= 0:
        raise ValueError(
            f"the deck mass ({float(bridge.span_mass.min()):g} kg/m) is smaller than the modelled track ({m_track:g} kg/m); "
            "set deck_mass_includes_track = false"
        )
    if bridge.has_torsion and float(bridge.span_polar_mass.min()) - polar_offset <= 0:
        raise ValueError(f"the deck's polar mass ({float(bridge.span_polar_mass.min()):g} kg m^2/m) is smaller than "
                         f"that of the modelled tracks at their y ({polar_offset:g} kg m^2/m) it is said to include; "
                         "set deck_mass_includes_track = false")

    # -- provisional numbering: station x and a tie-break order per DOF -----------------------
    st = _Stations()
    deck_dofs, deck_map, deck, twist = _deck_stations(bridge, mesh, offset, st, polar_offset)
    support = _DeckSupport(bridge, mesh, deck_dofs, deck_map, deck, twist)

    K, M, C = _Blocks(), _Blocks(), _Blocks()
    Kd, Md = _Blocks(), _Blocks()
    for blocks, out in ((deck.stiffness, Kd), (deck.mass, Md)):
        for dofs, mats in blocks:
            for d, m in zip(dofs, mats):
                out.add(np.where(d >= 0, deck_map[np.clip(d, 0, None)], -1), m)
    parts = []
    for kb, mb in deck.decks:  # a chain of decks: each deck's own blocks, for its own damping
        part = (_Blocks(), _Blocks())
        for blocks, out in ((kb, part[0]), (mb, part[1])):
            for dofs, mats in blocks:
                for d, m in zip(dofs, mats):
                    out.add(np.where(d >= 0, deck_map[np.clip(d, 0, None)], -1), m)
        parts.append(part)

    deck_u = None
    built = []
    for y, tk in lines:
        xr = rail_nodes(mesh.x, tk)
        # the rail continues beyond the model: its far ends are clamped (no DOFs)
        last = xr.size - 1
        rail_dofs = np.array(
            [[-1, -1] if i in (0, last) else [st.new(x, 0), st.new(x, 0)] for i, x in enumerate(xr)], dtype=np.int64
        )
        # rail beam
        hr = np.diff(xr)
        rel = np.column_stack([rail_dofs[:-1, 0], rail_dofs[:-1, 1], rail_dofs[1:, 0], rail_dofs[1:, 1]])
        rail_a, rail_b = tk.rail.alpha, tk.rail.beta
        for d, k, m in zip(rel, beam_stiffness(tk.rail.EI, hr), beam_consistent_mass(tk.rail.mass, hr)):
            K.add(d, k)
            M.add(d, m)
            if tk.rail.damped:  # the rail's own Rayleigh damping, element by element
                C.add(d, rail_a * m + rail_b * k)
        rail_u = None
        x_sl = np.zeros(0)
        sl_dofs = np.zeros(0, dtype=np.int64)
        bl_dofs = np.zeros(0, dtype=np.int64)
        sb_dofs = np.zeros(0, dtype=np.int64)
        support.y = y
        if isinstance(tk.support, ContinuousSupport):
            deck_u, rail_u = _ballast_layer(bridge, mesh, tk, st, xr, rail_dofs, deck_dofs, offset, K, M, C, Kd, Md,
                                            support, parts, deck_u)
        else:
            x_sl, sl_dofs, bl_dofs, sb_dofs = _sleeper_columns(L, mesh, tk, st, xr, rail_dofs, deck_dofs, K, M, C,
                                                               support)
        built.append((y, tk, xr, rail_dofs, x_sl, sl_dofs, bl_dofs, sb_dofs, rail_u))

    # -- final numbering by station ------------------------------------------------------------
    remap = st.remap()

    def rm(a):
        a = np.asarray(a)
        return np.where(a >= 0, remap[np.clip(a, 0, None)], -1)

    line_asm = tuple(LineAssembly(y, tk, xr, rm(rd), x_sl, rm(sl), rm(bl), rm(sb), None if ru is None else rm(ru))
                     for y, tk, xr, rd, x_sl, sl, bl, sb, ru in built)
    first = line_asm[0]
    return TrackAssembly(
        n_dof=int(remap.size),
        stiffness=K.blocks(remap) + Kd.blocks(remap),
        mass=M.blocks(remap) + Md.blocks(remap),
        damping=C.blocks(remap),
        deck_stiffness=Kd.blocks(remap),
        deck_mass=Md.blocks(remap),
        deck_dofs=rm(deck_dofs),
        rail_x=first.rail_x,
        rail_dofs=first.rail_dofs,
        sleeper_x=first.sleeper_x,
        sleeper_dofs=first.sleeper_dofs,
        ballast_dofs=first.ballast_dofs,
        deck_mass_per_m=float(m_deck),
        sub_ballast_dofs=first.sub_ballast_dofs,
        deck_axial_dofs=None if deck_u is None else rm(deck_u),
        rail_axial_dofs=first.rail_axial_dofs,
        deck_parts=tuple((kb.blocks(remap), mb.blocks(remap)) for kb, mb in parts),
        pier_dofs=rm(np.where(deck.pier_dofs >= 0, deck_map[np.clip(deck.pier_dofs, 0, None)], -1))
        if deck.pier_dofs.size else np.zeros(0, dtype=np.int64),
        twist_dofs=rm(twist) if twist.size else np.zeros(0, dtype=np.int64),
        lines=line_asm,
    )


class _DeckSupport:
    """What carries the track at a station x: the deck (its Hermite row), a pier head in the
    gap of a deck joint (its DOF, or the rigid ground), or the ground off the bridge.  On a
    deck without joints: the deck over [0, L], the ground elsewhere (as it always was)."""

    def __init__(self, bridge, mesh, deck_dofs, deck_map, deck, twist=None):
        self.L = bridge.length
        self.mesh, self.deck_dofs = mesh, deck_dofs
        self.twist = twist if twist is not None and twist.size else None
        self.y = 0.0  # the lateral position of the line being built
        self.gaps = bridge.gaps if bridge.has_joints else ()
        heads = []
        for _, j in zip(self.gaps, [k for k in range(len(bridge.spans) + 1) if bridge.joint_at(k)]):
            p = int(deck.pier_dofs[j - 1]) if deck.pier_dofs.size else -1
            heads.append(int(deck_map[p]) if p >= 0 else -1)
        self.heads = heads

    def on_deck(self, x: float) -> bool:
        """The deck carries x (not the ground, nor a pier head in a gap)."""
        if not 0.0 <= x <= self.L:
            return False
        return not any(a < x < b for a, b in self.gaps)

    def on_bridge(self, x: float) -> bool:
        """x lies between the bridge's ends (on a deck or in a joint's gap)."""
        return 0.0 <= x <= self.L

    def head(self, x: float) -> int:
        """The pier head's DOF under x in a joint's gap (-1: rigid)."""
        for (a, b), p in zip(self.gaps, self.heads):
            if a < x < b:
                return p
        return -1

    def row(self, x: float):
        """The deck's Hermite row at x (on a deck): the element of the deck that holds x
        (:func:`deck_element`).  A deck with torsion: the row of ``w + y phi`` at the line's
        ``y`` (six DOFs; the slope row's twist entries 0)."""
        if self.gaps:
            return _row_on(self.mesh.x, self.deck_dofs, x, deck_element(self.mesh, x))
        d, n, dn = _hermite_row(self.mesh.x, self.deck_dofs, x)
        if self.twist is None:
            return d, n, dn
        xn = self.mesh.x
        e = locate(xn, x)
        xi = (x - xn[e]) / (xn[e + 1] - xn[e])
        return (np.concatenate([d, [self.twist[e], self.twist[e + 1]]]),
                np.concatenate([n, [self.y * (1 - xi), self.y * xi]]), np.concatenate([dn, [0.0, 0.0]]))


def deck_element(mesh: DeckMesh, x: float) -> int:
    """The deck element holding x [m] on the deck (-1 off it), as the track's connections
    take it: the element to the right of a node (:func:`~.shape.locate`), but at the left
    deck's end of a joint with a gap, that deck's last element."""
    e = int(locate(mesh.x, x))
    if e >= 0 and mesh.joints.size and mesh.joints[e]:
        e -= 1
    return e


def _row_on(x_nodes, dofs, s, e):
    """(dofs(4), N(4), dN/dx(4)) of a Hermite line at s, on element ``e`` (at a node, the
    element the caller chose)."""
    h = x_nodes[e + 1] - x_nodes[e]
    xi = (s - x_nodes[e]) / h
    n = np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, h * (xi**3 - xi**2)])
    dn = np.array([(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h, -2 * xi + 3 * xi**2])
    d = np.array([dofs[e, 0], dofs[e, 1], dofs[e + 1, 0], dofs[e + 1, 1]])
    return d, n, dn


def _deck_stations(bridge, mesh, offset, st, polar_offset: float = 0.0):
    """The deck's blocks (:func:`~.deck.deck_blocks`) with its DOFs re-issued through
    ``st.new`` so that they carry their station: ``(deck_dofs, deck_map, deck, twist)``, the
    new DOFs of the deck line, the map old -> new and the new twist DOFs (a deck with
    torsion; empty otherwise)."""
    deck = deck_blocks(bridge, mesh, mass_offset=offset, polar_offset=polar_offset)
    deck_dofs = deck.line_dofs.copy()
    deck_map = -np.ones(deck.n_dof, dtype=np.int64)
    pier = {int(p): j for j, p in enumerate(deck.pier_dofs) if p >= 0}
    tw = deck.twist_dofs
    for i, x in enumerate(mesh.x):
        for j in range(2):
            if deck_dofs[i, j] >= 0 and deck_map[deck_dofs[i, j]] < 0:  # a pier head's shared w: once
                deck_map[deck_dofs[i, j]] = st.new(x, 3)
        if tw.size and tw[i] >= 0:
            deck_map[tw[i]] = st.new(x, 3)
        if pier and i + 1 < mesh.x.size and mesh.joints[i]:
            for p, j in pier.items():  # a pier head's own DOF, at the joint's station
                if deck_map[p] < 0 and j + 1 == _support_of_joint(bridge, mesh, i):
                    deck_map[p] = st.new(x, 3)
    twist = np.where(tw >= 0, deck_map[np.clip(tw, 0, None)], -1) if tw.size else tw
    return np.where(deck_dofs >= 0, deck_map[np.clip(deck_dofs, 0, None)], -1), deck_map, deck, twist


def _support_of_joint(bridge, mesh, node: int) -> int:
    """The support whose joint starts at deck node ``node`` (the left deck's end)."""
    return int(np.flatnonzero(mesh.support_nodes == node)[0])


def _ballast_layer(bridge, mesh, track, st, xr, rail_dofs, deck_dofs, offset, K, M, C, Kd, Md, support, parts=(),
                   deck_u=None):
    """Model I: the continuous ballast layer between rail and deck (and the approaches' rigid
    base), integrated by Gauss points on each rail element, with its longitudinal springs
    when the track has them (then the deck's and the rail's axial DOFs and bars, returned as
    ``(deck_u, rail_u)``; ``(None, None)`` otherwise).  ``deck_u``: the deck's axial DOFs
    and bars a line before this one built (several lines share them)."""
    L = bridge.length
    s, ap = track.support, track.approach
    longitudinal = s.K_bh + s.C_bh > 0 or ap.K_bh + ap.C_bh > 0
    hr = np.diff(xr)
    last = xr.size - 1
    rail_u = None
    if longitudinal and deck_u is not None:  # another line's: the deck's axial DOFs exist
        rail_u = np.array([-1 if i in (0, last) else st.new(x, 0) for i, x in enumerate(xr)], dtype=np.int64)
        _rail_bars(track, xr, rail_u, hr, K, M, C)
    elif longitudinal:
        # axial DOFs: deck fixed at its left support (pinned), free at the others
        # (rollers); the rail's far ends fixed like its bending DOFs; a chain of decks: each
        # deck pinned at its own left bearing, no bar across a joint
        pins = {int(mesh.support_nodes[0])}
        if bridge.has_joints:
            pins |= set((np.flatnonzero(mesh.joints) + 1).tolist())
            deck_of = element_decks(bridge, mesh)
        deck_u = np.array([-1 if i in pins else st.new(x, 3) for i, x in enumerate(mesh.x)], dtype=np.int64)
        rail_u = np.array([-1 if i in (0, last) else st.new(x, 0) for i, x in enumerate(xr)], dtype=np.int64)
        EAd = bridge.E * _deck_area(bridge)
        hd = np.diff(mesh.x)
        md = element_sections(bridge, mesh)[1] - offset
        for e in range(mesh.x.size - 1):
            if mesh.joints.size and mesh.joints[e]:
                continue
            d = [deck_u[e], deck_u[e + 1]]
            kbar, mbar = EAd / hd[e] * np.array([[1, -1], [-1, 1]]), md[e] * hd[e] / 6 * np.array([[2, 1], [1, 2]])
            Kd.add(d, kbar)
            Md.add(d, mbar)
            if parts:  # the deck's own blocks, for its own damping
                parts[deck_of[e]][0].add(d, kbar)
                parts[deck_of[e]][1].add(d, mbar)
        _rail_bars(track, xr, rail_u, hr, K, M, C)
    for e in range(xr.size - 1):
        x0, h = xr[e], hr[e]
        on_bridge = x0 >= -1e-9 and x0 + h <= L + 1e-9
        sup = s if on_bridge else ap
        for g, wg in zip(_GAUSS_X, _GAUSS_W):
            xg = x0 + 0.5 * h * (g + 1)
            wq = 0.5 * h * wg
            dr, nr, _ = _hermite_row(xr, rail_dofs, xg)
            gap = on_bridge and bool(support.gaps) and not support.on_deck(xg)
            if gap:  # a joint's gap: on the pier head
                p = support.head(xg)
                dofs, coef = (np.append(dr, p), np.append(nr, -1.0)) if p >= 0 else (dr, nr)
            elif on_bridge:
                dd, nd, dnd = support.row(xg)
                dofs, coef = np.concatenate([dr, dd]), np.concatenate([nr, -nd])
            else:
                dofs, coef = dr, nr
            K.add_spring(dofs, coef, sup.K_bv * wq)
            C.add_spring(dofs, coef, sup.C_bv * wq)
            if longitudinal:
                xi = (xg - x0) / h
                ur = [rail_u[e], rail_u[e + 1]]
                cr = [1 - xi, xi]
                if on_bridge and not gap:
                    ed = deck_element(mesh, xg)
                    xid = (xg - mesh.x[ed]) / (mesh.x[ed + 1] - mesh.x[ed])
                    # deck top-surface axial displacement: u + e * dw/dx (w down, x along)
                    dofs = np.concatenate([ur, [deck_u[ed], deck_u[ed + 1]], dd])
                    coef = np.concatenate([cr, [-(1 - xid), -xid], -track.eccentricity * dnd])
                else:
                    dofs, coef = np.array(ur), np.array(cr)
                K.add_spring(dofs, coef, sup.K_bh * wq)
                C.add_spring(dofs, coef, sup.C_bh * wq)
    return deck_u, rail_u


def _rail_bars(track, xr, rail_u, hr, K, M, C) -> None:
    """The rail's axial bars (Model I with longitudinal springs)."""
    rail_a, rail_b = track.rail.alpha, track.rail.beta
    for e in range(xr.size - 1):
        d = [rail_u[e], rail_u[e + 1]]
        ka = track.rail.EA / hr[e] * np.array([[1, -1], [-1, 1]])
        ma = track.rail.mass * hr[e] / 6 * np.array([[2, 1], [1, 2]])
        K.add(d, ka)
        M.add(d, ma)
        if track.rail.damped:
            C.add(d, rail_a * ma + rail_b * ka)


def _sleeper_columns(L, mesh, track, st, xr, rail_dofs, deck_dofs, K, M, C, support):
    """Models II and III: the railpad-sleeper-ballast chain under every sleeper, resting on
    the deck on the bridge (on a pier head in the gap of a deck joint) and on the approaches'
    (possibly layered) base off it; returns the sleeper positions and the DOFs of sleepers,
    ballast and sub-ballast masses (-1: none)."""
    s, ap = track.support, track.approach
    x_sl = sleeper_positions(L, track)
    # the column under each sleeper: the deck's support on the bridge, the approach's off it
    cols = [s if 0.0 <= x <= L else ap for x in x_sl]
    sub = track.sub_ballast
    sl_dofs = np.array([st.new(x, 1) for x in x_sl], dtype=np.int64)
    bl_dofs = np.array([st.new(x, 2) if c.has_ballast_mass else -1 for x, c in zip(x_sl, cols)], dtype=np.int64)
    sb_dofs = np.array([st.new(x, 2) if sub is not None and not 0.0 <= x <= L else -1 for x in x_sl], dtype=np.int64)
    for i, x in enumerate(x_sl):
        c = cols[i]
        dr, nr, _ = _hermite_row(xr, rail_dofs, x)
        K.add_spring(np.append(dr, sl_dofs[i]), np.append(nr, -1.0), c.K_rp)
        C.add_spring(np.append(dr, sl_dofs[i]), np.append(nr, -1.0), c.C_rp)
        M.add([sl_dofs[i]], [[c.M_s]])
        on_bridge = 0.0 <= x <= L
        head = None
        if on_bridge and support.gaps and not support.on_deck(x):  # in a joint's gap: on the pier head
            on_bridge, head = False, support.head(x)
        if on_bridge:
            dd, nd, _ = support.row(x)
        top = sl_dofs[i]
        if c.has_ballast_mass:
            K.add_spring([sl_dofs[i], bl_dofs[i]], [1.0, -1.0], c.K_b)
            C.add_spring([sl_dofs[i], bl_dofs[i]], [1.0, -1.0], c.C_b)
            M.add([bl_dofs[i]], [[c.M_b]])
            top, kb, cb = bl_dofs[i], c.K_bb, c.C_bb
        else:
            kb, cb = c.K_b, c.C_b
        if sb_dofs[i] >= 0:  # a further level: ... -K_bb- M_sb -K_sb- base
            K.add_spring([top, sb_dofs[i]], [1.0, -1.0], kb)
            C.add_spring([top, sb_dofs[i]], [1.0, -1.0], cb)
            M.add([sb_dofs[i]], [[sub.M_sb]])
            top, kb, cb = sb_dofs[i], sub.K_sb, sub.C_sb
        if on_bridge:
            K.add_spring(np.append(top, dd), np.append(1.0, -nd), kb)
            C.add_spring(np.append(top, dd), np.append(1.0, -nd), cb)
        elif head is not None and head >= 0:
            K.add_spring([top, head], [1.0, -1.0], kb)
            C.add_spring([top, head], [1.0, -1.0], cb)
        else:
            K.add_spring([top], [1.0], kb)
            C.add_spring([top], [1.0], cb)
    return x_sl, sl_dofs, bl_dofs, sb_dofs


def _deck_area(bridge: Bridge) -> float:
    """Deck cross-section for its axial stiffness [m^2]: given, or mass / 2500 kg/m^3."""
    return bridge.A if bridge.A is not None else bridge.mass / 2500.0
