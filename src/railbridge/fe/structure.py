"""The assembled structural model of a case: matrices, running surface, modes, damping.

This is the one place where the user's description (``model``) becomes matrices; the
integrators receive only the :class:`~railbridge.integrate.base.LinearSystem`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..integrate.base import LinearSystem
from ..model.bridge import Bridge, RatioDamping, RayleighDamping
from ..model.eurocode import acceleration_cutoff
from .assembly import assemble_band, half_bandwidth
from .deck import ELEMENTS_PER_WAVELENGTH, DeckMesh, deck_blocks, mesh_deck
from .modal import Modes, bending_wavelength, eigenmodes

__all__ = ["Structure", "build_structure", "default_element_length"]

log = logging.getLogger(__name__)

#: Modes computed for reporting and the cut-off rule (f3 is needed).
N_MODES = 6


@dataclass(frozen=True)
class Structure:
    """Matrices and geometry of one structural model.

    Attributes
    ----------
    system : LinearSystem
        Banded M, C, K of the free DOFs.
    mesh : DeckMesh
        Deck nodes and supports.
    deck_dofs : int64 (n_nodes, 2)
        (w, theta) DOFs of the deck nodes (-1 = fixed).
    running_x, running_dofs : ndarray
        Hermite line the axle loads travel on (the deck when there is no track).
    modes : Modes
        Lowest modes of the undamped system.
    rayleigh : RayleighDamping
        The damping coefficients actually used.
    damping_note : str
        How they were obtained.
    cutoff_hz : float
        Frequency cut-off for filtered accelerations [Hz].
    element_length : float
        Longest deck element [m].
    """

    system: LinearSystem
    mesh: DeckMesh
    deck_dofs: np.ndarray
    running_x: np.ndarray
    running_dofs: np.ndarray
    modes: Modes
    rayleigh: RayleighDamping
    damping_note: str
    cutoff_hz: float
    element_length: float

    @property
    def n_dof(self) -> int:
        return self.system.n_dof

    @property
    def bandwidth(self) -> int:
        return self.system.bandwidth

    @property
    def frequencies(self) -> np.ndarray:
        """Lowest natural frequencies [Hz]."""
        return self.modes.frequencies


def _matrices(bridge: Bridge, mesh: DeckMesh):
    blocks = deck_blocks(bridge, mesh)
    u = half_bandwidth([d for d, _ in blocks.stiffness + blocks.mass])
    K = assemble_band(blocks.n_dof, u, blocks.stiffness)
    M = assemble_band(blocks.n_dof, u, blocks.mass)
    return blocks, K, M


def default_element_length(bridge: Bridge) -> float:
    """Element length from the shortest wavelength of interest [m].

    The highest frequency of interest is the EN 1990 A2 cut-off max(30 Hz, 1.5 f1, f3),
    estimated on a coarse mesh; elements are a tenth of the free bending wavelength at that
    frequency (:data:`~railbridge.fe.deck.ELEMENTS_PER_WAVELENGTH`).
    """
    coarse = mesh_deck(bridge, element_length=max(bridge.spans))
    _, K, M = _matrices(bridge, coarse)
    f = eigenmodes(M, K, 3).frequencies
    f3 = f[2] if f.size > 2 else f[-1]
    fc = acceleration_cutoff(f[0], f3)
    return bending_wavelength(bridge.EI, bridge.mass, fc) / ELEMENTS_PER_WAVELENGTH


def build_structure(bridge: Bridge, *, cutoff_hz: float | None = None) -> Structure:
    """Mesh, assemble and analyse the deck.

    Parameters
    ----------
    bridge : Bridge
    cutoff_hz : float, optional
        Override of the EN 1990 A2 acceleration cut-off [Hz].
    """
    h = bridge.element_length or default_element_length(bridge)
    mesh = mesh_deck(bridge, h)
    blocks, K, M = _matrices(bridge, mesh)
    modes = eigenmodes(M, K, N_MODES)
    f = modes.frequencies
    fc = cutoff_hz if cutoff_hz is not None else acceleration_cutoff(f[0], f[min(2, f.size - 1)])
    damping = bridge.damping
    if isinstance(damping, RatioDamping):
        fa, fb = damping.frequencies or (float(f[0]), fc)
        rayleigh = damping.rayleigh(fa, fb)
        note = (
            f"damping ratio {damping.ratio:.4g} ({damping.source}) matched at {fa:.3g} Hz and {fb:.3g} Hz: "
            f"alpha = {rayleigh.alpha:.4g} 1/s, beta = {rayleigh.beta:.4g} s"
        )
    else:
        rayleigh = damping
        note = f"Rayleigh alpha = {rayleigh.alpha:.4g} 1/s, beta = {rayleigh.beta:.4g} s (given)"
    C = rayleigh.alpha * M + rayleigh.beta * K
    log.info(
        "deck: %d elements (h = %.3f m), %d DOFs, half-bandwidth %d, f1 = %.3f Hz",
        mesh.x.size - 1, float(mesh.element_lengths.max()), blocks.n_dof, K.shape[0] - 1, f[0],
    )
    return Structure(
        system=LinearSystem(M, C, K),
        mesh=mesh,
        deck_dofs=blocks.line_dofs,
        running_x=mesh.x,
        running_dofs=blocks.line_dofs,
        modes=modes,
        rayleigh=rayleigh,
        damping_note=note,
        cutoff_hz=float(fc),
        element_length=float(mesh.element_lengths.max()),
    )
