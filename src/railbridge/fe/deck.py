"""Finite-element model of the deck: mesh, DOF numbering and element blocks.

DOFs are numbered node by node along x, ``(w, theta)`` at each node, leaving out ``w`` at
rigid supports; the half-bandwidth is then 3.  Later layers (track) interleave their DOFs by
station to keep the band narrow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.bridge import Bridge
from .elements import beam_consistent_mass, beam_stiffness

__all__ = ["DeckMesh", "mesh_deck", "DeckBlocks", "deck_blocks", "MIN_ELEMENTS_PER_SPAN", "ELEMENTS_PER_WAVELENGTH"]

#: Fewest elements on a span whatever the wavelength rule says (moving-force accuracy: the
#: Frýba benchmark is met within 0.5 % from about 10 elements on).
MIN_ELEMENTS_PER_SPAN = 10
#: Elements per bending wavelength at the highest frequency of interest.  Cubic elements
#: then reproduce that mode's frequency within ~0.1 %.
ELEMENTS_PER_WAVELENGTH = 10


@dataclass(frozen=True)
class DeckMesh:
    """Node coordinates and the nodes that sit on supports.

    Attributes
    ----------
    x : float64 (n_nodes,)
        [m] from the left end.
    support_nodes : int64 (n_spans + 1,)
        Node index of each support.
    """

    x: np.ndarray
    support_nodes: np.ndarray

    @property
    def element_lengths(self) -> np.ndarray:
        return np.diff(self.x)


def mesh_deck(bridge: Bridge, element_length: float) -> DeckMesh:
    """Uniform elements on each span, no longer than ``element_length`` [m]."""
    xs, sup = [0.0], [0]
    x0 = 0.0
    for L in bridge.spans:
        n = max(MIN_ELEMENTS_PER_SPAN, math.ceil(L / element_length - 1e-9))
        xs.extend((x0 + L * np.arange(1, n + 1) / n).tolist())
        x0 += L
        sup.append(len(xs) - 1)
    return DeckMesh(np.asarray(xs), np.asarray(sup, dtype=np.int64))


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
    """

    n_dof: int
    line_dofs: np.ndarray
    stiffness: list
    mass: list


def deck_blocks(bridge: Bridge, mesh: DeckMesh, first_dof: int = 0) -> DeckBlocks:
    """Number the deck DOFs and build its element blocks."""
    n_nodes = mesh.x.size
    fixed_w = np.zeros(n_nodes, dtype=bool)
    springs = []
    for node, k in zip(mesh.support_nodes, bridge.support_stiffness):
        if k is None:
            fixed_w[node] = True
        else:
            springs.append((node, k))
    line_dofs = -np.ones((n_nodes, 2), dtype=np.int64)
    d = first_dof
    for i in range(n_nodes):
        if not fixed_w[i]:
            line_dofs[i, 0] = d
            d += 1
        line_dofs[i, 1] = d
        d += 1
    el = np.column_stack([line_dofs[:-1, 0], line_dofs[:-1, 1], line_dofs[1:, 0], line_dofs[1:, 1]])
    h = mesh.element_lengths
    stiff = [(el, beam_stiffness(bridge.EI, h))]
    mass = [(el, beam_consistent_mass(bridge.mass, h))]
    if springs:
        sd = np.array([[line_dofs[n, 0]] for n, _ in springs], dtype=np.int64)
        sk = np.array([[[k]] for _, k in springs], dtype=float)
        stiff.append((sd, sk))
    return DeckBlocks(n_dof=d - first_dof, line_dofs=line_dofs, stiffness=stiff, mass=mass)
