"""Finite-element model of the deck: mesh, DOF numbering and element blocks.

DOFs are numbered node by node along x, ``(w, theta)`` at each node, leaving out ``w`` at
rigid supports and ``theta`` at clamped ones; the half-bandwidth is then 3.  A deck with
torsion (:mod:`railbridge.model.torsion`) numbers ``(w, theta, phi)`` at each node, leaving
out ``phi`` at forks (half-bandwidth 5); its torsion elements are linear (St Venant,
``GJ / h [[1, -1], [-1, 1]]`` and the consistent ``I_p h / 6 [[2, 1], [1, 2]]``), uncoupled
from bending except through eccentric masses.  Later layers (track) interleave their DOFs by
station to keep the band narrow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model.bridge import Bridge
from .elements import beam_consistent_mass, beam_stiffness

__all__ = ["DeckMesh", "mesh_deck", "DeckBlocks", "deck_blocks", "element_sections", "element_decks",
           "element_torsion", "torsion_stiffness", "torsion_mass", "MIN_ELEMENTS_PER_SPAN", "ELEMENTS_PER_WAVELENGTH",
           "ELEMENTS_PER_TORSION_WAVELENGTH"]

#: Fewest elements on a span whatever the wavelength rule says (moving-force accuracy: the
#: Frýba benchmark is met within 0.5 % from about 10 elements on).
MIN_ELEMENTS_PER_SPAN = 10
#: Elements per bending wavelength at the highest frequency of interest.  Cubic elements
#: then reproduce that mode's frequency within ~0.1 %.
ELEMENTS_PER_WAVELENGTH = 10
#: Linear torsion elements per torsional wavelength at the highest frequency of interest:
#: the consistent linear element overestimates a wave's frequency by (k h)^2 / 24 (k h = 2 pi
#: / n for n elements a wavelength), 0.41 % at 20 (tests/test_torsion.py measures it).
ELEMENTS_PER_TORSION_WAVELENGTH = 20


@dataclass(frozen=True)
class DeckMesh:
    """Node coordinates and the nodes that sit on supports.

    Attributes
    ----------
    x : float64 (n_nodes,)
        [m] from the deck's left end (a free end when the deck overhangs its first support).
    support_nodes : int64 (n_spans + 1,)
        Node index of each support (the first and last nodes unless the deck overhangs; at a
        joint, the left deck's end node).
    bearing_nodes : int64 (n_bearings,)
        Node of every bearing (:attr:`~railbridge.model.bridge.Bridge.bearings`); empty
        without joints (the supports are the bearings).
    joints : bool (n_nodes - 1,)
        True where two consecutive nodes are the ends of two decks (a deck joint: no element
        between them; they coincide without a gap); empty without joints.
    """

    x: np.ndarray
    support_nodes: np.ndarray
    bearing_nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    joints: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    @property
    def element_lengths(self) -> np.ndarray:
        """Lengths [m] of the deck's elements (the beam elements only, joints left out)."""
        h = np.diff(self.x)
        return h[~self.joints] if self.joints.size else h

    @property
    def beams(self) -> np.ndarray:
        """bool (n_nodes - 1,): True where nodes ``e`` and ``e + 1`` bound a beam element
        (every pair but the deck joints)."""
        return ~self.joints if self.joints.size else np.ones(self.x.size - 1, dtype=bool)


def _segment_nodes(x0: float, L: float, n: int, masses: np.ndarray) -> list[float]:
    """Nodes after ``x0`` of ``n`` uniform elements over ``[x0, x0 + L]``; with point masses
    inside, a node at each and the pieces between them meshed uniformly (at least one
    element a piece, none longer than L / n)."""
    inner = masses[(masses > x0 + 1e-9) & (masses < x0 + L - 1e-9)] if masses.size else masses
    if inner.size == 0:
        return (x0 + L * np.arange(1, n + 1) / n).tolist()
    xs = []
    cuts = np.unique(np.concatenate([[x0], inner, [x0 + L]]))
    h = L / n
    for a, b in zip(cuts[:-1], cuts[1:]):
        m = max(1, math.ceil((b - a) / h - 1e-9))
        xs.extend((a + (b - a) * np.arange(1, m + 1) / m).tolist())
    xs[-1] = x0 + L
    return xs


def mesh_deck(bridge: Bridge, element_length: float) -> DeckMesh:
    """Uniform elements on each span, no longer than ``element_length`` [m]; with point masses
    a node at each, the pieces of the span between them meshed uniformly (at least
    ``MIN_ELEMENTS_PER_SPAN`` elements a span, at least one a piece).

    An overhang gets elements no longer than those of the end span it continues (at least
    one), so the mesh does not change its size over the end support."""
    left, right = bridge.overhangs
    masses = np.array([x for x, _ in bridge.point_masses] + [x for x, _, _ in bridge.eccentric_masses])
    counts = [max(MIN_ELEMENTS_PER_SPAN, math.ceil(L / element_length - 1e-9)) for L in bridge.spans]
    if bridge.has_joints:
        return _mesh_chain(bridge, counts, masses)
    xs, sup = [0.0], []
    x0 = 0.0
    if left > 0:
        h = bridge.spans[0] / counts[0]
        xs.extend(_segment_nodes(0.0, left, max(1, math.ceil(left / h - 1e-9)), masses))
        x0 = left
    sup.append(len(xs) - 1)
    for L, n in zip(bridge.spans, counts):
        xs.extend(_segment_nodes(x0, L, n, masses))
        x0 += L
        sup.append(len(xs) - 1)
    if right > 0:
        h = bridge.spans[-1] / counts[-1]
        xs.extend(_segment_nodes(x0, right, max(1, math.ceil(right / h - 1e-9)), masses))
    return DeckMesh(np.asarray(xs), np.asarray(sup, dtype=np.int64))


def _mesh_chain(bridge: Bridge, counts: list[int], masses: np.ndarray) -> DeckMesh:
    """:func:`mesh_deck` of a chain of decks: each span meshed as on its own, a deck joint
    between the end node of one deck and the first node of the next (which coincide
    without a gap)."""
    xs, sup, joints = [], [], []
    starts = bridge.span_starts
    for j, (L, n) in enumerate(zip(bridge.spans, counts)):
        x0 = float(starts[j])
        if j == 0:
            xs.append(x0)
            sup.append(0)
        elif bridge.joint_at(j):
            sup.append(len(xs) - 1)  # a joint's support node: the left deck's end
            joints.append(len(xs) - 1)  # the pair (end of the last deck, start of this one)
            xs.append(x0)
        else:
            sup.append(len(xs) - 1)
        xs.extend(_segment_nodes(x0, L, n, masses))
    sup.append(len(xs) - 1)
    cut = np.zeros(len(xs) - 1, dtype=bool)
    cut[joints] = True
    x = np.asarray(xs)
    support_nodes = np.asarray(sup, dtype=np.int64)
    bearing_nodes = []
    for b in bridge.bearings:  # a joint's bearings: the left deck's end node, then the next deck's first
        j = b.support
        node = int(support_nodes[j]) + (1 if bridge.joint_at(j) and b.side == "left" else 0)
        bearing_nodes.append(node)
    return DeckMesh(x, support_nodes, np.asarray(bearing_nodes, dtype=np.int64), cut)


@dataclass(frozen=True)
class DeckBlocks:
    """Deck DOFs and element blocks ready for assembly.

    Attributes
    ----------
    n_dof : int
    line_dofs : int64 (n_nodes, 2)
        (w, theta) DOF per node, -1 where fixed.
    stiffness, mass : list of (dofs, mats)
        Beam element blocks plus support springs (stiffness only).
    decks : tuple of (list, list)
        A chain of decks (joints): per deck unit its own stiffness and mass blocks (beams,
        bearings, point masses: what its Rayleigh damping is built from); the pier heads'
        springs and masses are in ``stiffness`` and ``mass`` only (undamped).  Empty
        without joints.
    pier_dofs : int64 (n_spans - 1,)
        A chain of decks: the DOF of each pier head (-1 where rigid or condensed).
    twist_dofs : int64 (n_nodes,)
        A deck with torsion: the twist DOF ``phi`` of each node (-1 at forks); empty
        without torsion.
    """

    n_dof: int
    line_dofs: np.ndarray
    stiffness: list
    mass: list
    decks: tuple = ()
    pier_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    twist_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))


def element_sections(bridge: Bridge, mesh: DeckMesh) -> tuple[np.ndarray, np.ndarray]:
    """``(EI, mass)`` of every deck element [N m^2], [kg/m], float64 (n_el,) each: those of the
    span it lies on."""
    j = bridge.span_index(0.5 * (mesh.x[:-1] + mesh.x[1:]))
    return bridge.span_EI[j], bridge.span_mass[j]


def element_decks(bridge: Bridge, mesh: DeckMesh) -> np.ndarray:
    """int64 (n_nodes - 1,): the deck unit (:attr:`~railbridge.model.bridge.Bridge.decks`)
    of every element (a joint's pair: the deck to its left)."""
    spans = bridge.span_index(0.5 * (mesh.x[:-1] + mesh.x[1:]))
    of = np.array([bridge.deck_of_span(j) for j in range(len(bridge.spans))], dtype=np.int64)
    d = of[spans]
    if mesh.joints.size:  # a joint without a gap has its midpoint on the pier axis
        d[mesh.joints] = of[bridge.span_index(mesh.x[:-1][mesh.joints] - 1e-9)]
    return d


def deck_blocks(bridge: Bridge, mesh: DeckMesh, first_dof: int = 0, mass_offset: float = 0.0,
                polar_offset: float = 0.0) -> DeckBlocks:
    """Number the deck DOFs and build its element blocks.

    ``mass_offset`` [kg/m] is taken off every element's mass (a modelled track that the deck
    mass is said to include), ``polar_offset`` [kg m^2/m] off its polar mass (that track's
    ``m y^2`` on a deck with torsion).  Clamped supports fix the rotation as rigid ones fix ``w``;
    rotational and vertical support springs and the point masses are one-DOF blocks.  A
    chain of decks (joints): :func:`railbridge.fe.joints.chain_blocks`.
    """
    if bridge.has_joints:
        from .joints import chain_blocks

        return chain_blocks(bridge, mesh, first_dof, mass_offset)
    n_nodes = mesh.x.size
    fixed_w = np.zeros(n_nodes, dtype=bool)
    fixed_t = np.zeros(n_nodes, dtype=bool)
    springs, rsprings = [], []
    for node, k, kr in zip(mesh.support_nodes, bridge.support_stiffness, bridge.rotation_stiffness):
        if k is None:
            fixed_w[node] = True
        else:
            springs.append((node, k))
        if kr is not None:
            if math.isinf(kr):
                fixed_t[node] = True
            else:
                rsprings.append((node, kr))
    line_dofs = -np.ones((n_nodes, 2), dtype=np.int64)
    torsion = bridge.torsion
    twist = -np.ones(n_nodes if torsion is not None else 0, dtype=np.int64)
    fixed_p = np.zeros(n_nodes, dtype=bool)
    tsprings = []
    if torsion is not None:
        for j, node in enumerate(mesh.support_nodes):
            kt = torsion.restraint(j)
            if kt is None:
                fixed_p[node] = True  # a fork
            elif kt > 0:
                tsprings.append((node, kt))
    d = first_dof
    for i in range(n_nodes):
        if not fixed_w[i]:
            line_dofs[i, 0] = d
            d += 1
        if not fixed_t[i]:
            line_dofs[i, 1] = d
            d += 1
        if torsion is not None and not fixed_p[i]:
            twist[i] = d
            d += 1
    el = np.column_stack([line_dofs[:-1, 0], line_dofs[:-1, 1], line_dofs[1:, 0], line_dofs[1:, 1]])
    h = mesh.element_lengths
    EI, m = element_sections(bridge, mesh)
    m = m - mass_offset
    if bridge.uniform:  # scalars: bit for bit the matrices of a uniform deck as before
        EI, m = float(EI[0]), float(m[0])
    else:
        EI, m = EI[:, None, None], m[:, None, None]
    stiff = [(el, beam_stiffness(EI, h))]
    mass = [(el, beam_consistent_mass(m, h))]
    for blocks, items, col in ((stiff, springs, 0), (stiff, rsprings, 1)):
        if items:
            blocks.append((np.array([[line_dofs[n, col]] for n, _ in items], dtype=np.int64),
                           np.array([[[k]] for _, k in items], dtype=float)))
    lumped = [(int(np.argmin(np.abs(mesh.x - x))), mp) for x, mp in bridge.point_masses]
    lumped = [(n, mp) for n, mp in lumped if line_dofs[n, 0] >= 0]  # on a rigid support it moves not
    if lumped:
        mass.append((np.array([[line_dofs[n, 0]] for n, _ in lumped], dtype=np.int64),
                     np.array([[[mp]] for _, mp in lumped], dtype=float)))
    if torsion is not None:
        _torsion_blocks(bridge, mesh, line_dofs, twist, tsprings, stiff, mass, polar_offset)
    return DeckBlocks(n_dof=d - first_dof, line_dofs=line_dofs, stiffness=stiff, mass=mass, twist_dofs=twist)


def element_torsion(bridge: Bridge, mesh: DeckMesh) -> tuple[np.ndarray, np.ndarray]:
    """``(GJ, polar_mass)`` of every deck element [N m^2], [kg m^2/m], float64 (n_el,) each:
    those of the span it lies on (a deck with torsion)."""
    j = bridge.span_index(0.5 * (mesh.x[:-1] + mesh.x[1:]))
    return bridge.span_GJ[j], bridge.span_polar_mass[j]


def torsion_stiffness(GJ: np.ndarray, h: np.ndarray) -> np.ndarray:
    """St Venant torsion element stiffness ``GJ / h [[1, -1], [-1, 1]]``, float64 (n_el, 2, 2)."""
    return (np.asarray(GJ, dtype=float) / np.asarray(h, dtype=float))[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]])


def torsion_mass(polar_mass: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Consistent (linear) mass of a torsion element ``I_p h / 6 [[2, 1], [1, 2]]``, float64 (n_el, 2, 2)."""
    return (np.asarray(polar_mass, dtype=float) * np.asarray(h, dtype=float) / 6.0)[:, None, None] \
        * np.array([[2.0, 1.0], [1.0, 2.0]])


def _torsion_blocks(bridge, mesh, line_dofs, twist, tsprings, stiff, mass, polar_offset: float = 0.0) -> None:
    """The torsion elements, the supports' torsional springs and the eccentric point masses
    (``m [[1, y], [y, y^2]]`` on a node's ``(w, phi)``: the mass at y moves by ``w + y phi``)."""
    h = mesh.element_lengths
    GJ, Ip = element_torsion(bridge, mesh)
    Ip = Ip - polar_offset
    el = np.column_stack([twist[:-1], twist[1:]])
    stiff.append((el, torsion_stiffness(GJ, h)))
    mass.append((el, torsion_mass(Ip, h)))
    if tsprings:
        stiff.append((np.array([[twist[n]] for n, _ in tsprings], dtype=np.int64),
                      np.array([[[k]] for _, k in tsprings], dtype=float)))
    ecc = []
    for x, y, m in bridge.eccentric_masses:
        n = int(np.argmin(np.abs(mesh.x - x)))
        ecc.append(([line_dofs[n, 0], twist[n]], m * np.array([[1.0, y], [y, y * y]])))
    if ecc:
        mass.append((np.array([d for d, _ in ecc], dtype=np.int64), np.array([b for _, b in ecc])))
