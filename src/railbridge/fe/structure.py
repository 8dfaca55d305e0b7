"""The assembled structural model of a case: matrices, layers, modes, damping.

This is the one place where the user's description (``model``) becomes matrices; the
integrators receive only the :class:`~railbridge.integrate.base.LinearSystem`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from ..errors import CaseError
from ..integrate.base import LinearSystem
from ..model.bridge import Bridge, RatioDamping, RayleighDamping
from ..model.eurocode import acceleration_cutoff
from ..model.limits import MAX_ELEMENTS_PER_SPAN
from ..model.track import Track
from ..integrate.banded import band_to_sparse
from .assembly import assemble_band, half_bandwidth
from .deck import (ELEMENTS_PER_TORSION_WAVELENGTH, ELEMENTS_PER_WAVELENGTH, MIN_ELEMENTS_PER_SPAN, DeckMesh,
                   deck_blocks, mesh_deck)
from .eigen import Modes, bending_wavelength, eigenmodes, modes_near
from .shape import observation_matrix
from .lines import LineModel, line_layers
from .track import assemble_track

__all__ = [
    "Structure", "build_structure", "default_element_length", "modal_damping_ratios", "deck_bending_shares",
    "LAYERS", "BENDING_SHARE",
]

log = logging.getLogger(__name__)

#: Modes computed for reporting and the cut-off rule (f3 is needed).  On long approaches the
#: highest of them may lie in the band of the approaches' own track modes; those that do not
#: converge quickly are left out (:func:`~railbridge.fe.eigen.eigenmodes`), so a model may
#: report fewer.
N_MODES = 6
#: A mode counts as a bending mode of the deck (EN 1990 A2.4.4.2.1's f1 and f3) when at least
#: this share of its kinetic energy lies in the deck's bending DOFs (w, theta).  Measured on
#: the reference viaduct (docs/validation.md, "Deck bending modes"): its first five bending modes
#: have 1.00 (no track), 0.99 (Model I, whose rail moves with the deck; the deck's axial mode
#: at 43.0 Hz: 0.00), 0.97-0.87 (Model II) and 0.94-0.91 (Model III: the track mass, 6 % of
#: the total on the bridge, moves with the deck); the track's modes on pads and ballast have
#: at most 0.21 (a mixed mode of Model II at 86.7 Hz), most below 0.01.
BENDING_SHARE = 0.5
#: Deck bending modes wanted for the cut-off rule (f1 and f3).
N_BENDING = 3
#: Coupled modes computed about each bare-deck bending frequency when a deck bending mode is
#: not among the lowest ``N_MODES``: the coupled mode lies within a few per cent of the bare
#: deck's (12 m span, Model III: 92.4 Hz for 94.0 Hz), and eight cover it with a few track
#: modes beside it (the 12 m span's sleeper band at 137-142 Hz is 50 % away).
N_NEAR = 8
#: Output layers, from the running surface down.
LAYERS = ("rail", "sleeper", "ballast", "deck")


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
        Hermite line the axle loads travel on: the rail with a track, else the deck.
    modes : Modes
        Lowest modes of the undamped system: :data:`N_MODES` of them, or fewer when the
        highest ones lie inside a dense band of the approaches' track modes (they are then
        approach modes, not the bridge's).
    rayleigh : RayleighDamping
        The deck's damping coefficients actually used.
    damping_note : str
        How they were obtained.
    cutoff_hz : float
        Frequency cut-off for filtered accelerations [Hz].
    element_length : float
        Longest deck element [m].
    track : Track or None
    point_layers : dict
        ``{"sleeper": (x, dofs), "ballast": (x, dofs)}`` for the discrete track layers.
    deck_mass_per_m : float
        Mass per metre of the deck beam as modelled [kg/m].
    bridge : Bridge or None
        The description this model was built from.
    bending_frequencies : float64 (n,)
        Frequencies of the deck's bending modes among (and beyond) ``modes`` [Hz]: the modes
        whose kinetic energy lies mostly in the deck's w, theta DOFs (:data:`BENDING_SHARE`),
        at least the first three when the model has them; the EN 1990 A2 cut-off uses these,
        not the coupled model's third mode, which may be a track or an axial mode.
    columns : dict
        Models II/III: ``{"x", "sleeper", "ballast", "sub_ballast"}``, the sleeper positions
        and the DOF of each level of the column under them (-1 where the level does not
        exist, e.g. Model II's ballast off layered approaches); Model I with longitudinal
        springs: ``{"deck_axial", "rail_axial"}``, the axial DOF of every deck and rail node
        (-1 where fixed); empty otherwise.
    deck_rayleigh : tuple of RayleighDamping
        A chain of decks (joints): each deck unit's own damping coefficients
        (:mod:`railbridge.fe.chain`); ``rayleigh`` is then the one of the deck with the
        highest cut-off.  Empty for a single deck.
    blocks : tuple of (int, int)
        A chain of decks: the DOF ranges that no matrix entry couples to one another
        (:func:`railbridge.fe.chain.independent_blocks`; one per deck on rigid piers without
        track, one for the whole chain under a track).  Empty for a single deck.
    pier_dofs : int64 (n_spans - 1,)
        A chain of decks: the DOF of each pier head (-1 where rigid, or condensed between two
        elastic bearings without a mass); empty for a single deck.
    deck_models : tuple of Structure
        A chain of decks: the model of each deck unit alone (:meth:`Bridge.deck_bridge
        <railbridge.model.bridge.Bridge.deck_bridge>`, with the same track), which its
        damping, mesh and cut-off come from (equal decks share one).  Empty for a single deck.
    twist_dofs : int64 (n_nodes,)
        A deck with torsion: the twist DOF ``phi`` of every deck node (-1 at forks); empty
        without torsion (:mod:`railbridge.model.torsion`).
    lines : tuple of LineModel
        A case with track lines (:mod:`railbridge.model.lines`): each line's running surface
        and track layers; ``track``, ``running_x``, ``running_dofs``, ``point_layers`` and
        ``columns`` are then the first line's (:meth:`on_line` gives another's).  Empty: one
        line at y = 0, those fields.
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
    track: Track | None = None
    point_layers: dict = field(default_factory=dict)
    deck_mass_per_m: float = 0.0
    bridge: Bridge | None = None
    bending_frequencies: np.ndarray = field(default_factory=lambda: np.zeros(0))
    columns: dict = field(default_factory=dict)
    deck_rayleigh: tuple = ()
    blocks: tuple = ()
    deck_models: tuple = ()
    pier_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    twist_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    lines: tuple = ()

    def on_line(self, name: str | None) -> "Structure":
        """This model with line ``name``'s running surface, track and layers in the place of
        the first line's (what a train on that line runs on); ``self`` for the first line, a
        case without lines or ``None``."""
        if not self.lines or name is None or name == self.lines[0].name:
            return self
        ln = next((m for m in self.lines if m.name == name), None)
        if ln is None:
            raise ValueError(f"no line {name!r}; the lines are {', '.join(m.name for m in self.lines)}")
        return replace(self, running_x=ln.running_x, running_dofs=ln.running_dofs, track=ln.track,
                       point_layers=ln.point_layers, columns=ln.columns)

    def line_at(self, y: float) -> "Structure":
        """:meth:`on_line` of the line with a track at lateral position ``y`` [m] (track-layer
        outputs); ``self`` without lines."""
        if not self.lines:
            return self
        for m in self.lines:
            if m.y == y and m.track is not None:
                return self.on_line(m.name)
        raise ValueError(f"no line with a track at y = {y:g} m")

    @property
    def has_torsion(self) -> bool:
        """True when the deck has a twist DOF at its nodes."""
        return bool(self.twist_dofs.size)

    @property
    def torsional_frequencies(self) -> np.ndarray:
        """Frequencies [Hz] of the computed modes that are mostly twist of the deck (at least
        :data:`BENDING_SHARE` of their kinetic energy in its ``phi`` DOFs); empty without
        torsion (:func:`railbridge.fe.torsion.first_torsional_frequency` looks further)."""
        if not self.has_torsion:
            return np.zeros(0)
        share = deck_bending_shares(self.system.mass, self.modes, self.twist_dofs)
        return self.modes.frequencies[share >= BENDING_SHARE]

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

    @property
    def layers(self) -> tuple[str, ...]:
        """Layers that exist in this model."""
        if self.track is None:
            return ("deck",)
        return ("rail", *self.point_layers, "deck")

    def layer_extent(self, layer: str) -> tuple[float, float]:
        """x range [m] where ``layer`` exists."""
        if layer == "deck":
            return float(self.mesh.x[0]), float(self.mesh.x[-1])
        if layer == "rail":
            return float(self.running_x[0]), float(self.running_x[-1])
        x = self.point_layers[layer][0]
        return float(x[0]), float(x[-1])

    def observe(self, layer: str, x, side: str | None = None, y: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Observation rows (idx, weights), shape (n, 4), for vertical displacement.

        Line layers (deck, rail) are interpolated with their Hermite functions; point layers
        (sleeper, ballast) take the element nearest to each x.  ``side = "left"``: a deck
        point at a deck joint without a gap is the left deck's end (default: the right
        deck's start, :class:`~railbridge.model.analysis.OutputPoint`).  A deck with torsion
        observes its deck points at ``y`` [m] as ``w + y phi`` (rows of width 6:
        :func:`railbridge.fe.torsion.eccentric_observation`).
        """
        if layer not in self.layers:
            raise ValueError(f"layer {layer!r} does not exist in this model; it has {', '.join(self.layers)}")
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if layer == "deck" and self.has_torsion:
            from .torsion import eccentric_observation

            return eccentric_observation(self.mesh.x, self.deck_dofs, self.twist_dofs, x, y)
        if y != 0.0 and layer == "deck":
            raise ValueError(f"a deck point at y = {y:g} m needs a deck with torsion")
        if layer != "deck" and self.lines:
            view = self.line_at(y)
            if view is not self:
                return view.observe(layer, x, side)
        if layer == "deck" and side == "left" and self.mesh.joints.size:
            return _left_of(self.mesh, self.deck_dofs, x)
        if layer == "deck":
            return observation_matrix(self.mesh.x, self.deck_dofs, x)
        if layer == "rail":
            return observation_matrix(self.running_x, self.running_dofs, x)
        px, pd = self.point_layers[layer]
        k = np.abs(px[None, :] - x[:, None]).argmin(axis=1)
        idx = np.zeros((x.size, 4), dtype=np.int64)
        w = np.zeros((x.size, 4))
        idx[:, 0], w[:, 0] = pd[k], 1.0
        return idx, w

    def mode_shapes(self, x: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Deck deflection of each mode, scaled to a largest |w| of 1.

        Parameters
        ----------
        x : float64 (n_x,), optional
            Where to sample [m]; default every deck node.

        Returns
        -------
        x : float64 (n_x,)
        shapes : float64 (n_modes, n_x)
        """
        x = self.mesh.x if x is None else np.asarray(x, dtype=float)
        idx, w = self.observe("deck", x)
        shapes = np.einsum("pj,pjm->mp", w, self.modes.vectors[idx])
        peak = np.abs(shapes).max(axis=1, keepdims=True)
        return x, shapes / np.where(peak > 0, peak, 1.0)


def _left_of(mesh: DeckMesh, deck_dofs: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Observation rows of deck points on the element that ends at or after each x (the deck
    to the left of a joint's node)."""
    idx = np.zeros((x.size, 4), dtype=np.int64)
    w = np.zeros((x.size, 4))
    for k, s in enumerate(x):
        e = int(np.clip(np.searchsorted(mesh.x, s, side="left") - 1, 0, mesh.x.size - 2))
        if mesh.joints[e]:
            e -= 1
        i, iw = observation_matrix(mesh.x[e:e + 2], deck_dofs[e:e + 2], np.array([min(max(s, mesh.x[e]), mesh.x[e + 1])]))
        idx[k], w[k] = i[0], iw[0]
    return idx, w


def _deck_matrices(bridge: Bridge, mesh: DeckMesh, mass_offset: float = 0.0):
    blocks = deck_blocks(bridge, mesh, mass_offset=mass_offset)
    u = half_bandwidth([d for d, _ in blocks.stiffness + blocks.mass])
    K = assemble_band(blocks.n_dof, u, blocks.stiffness)
    M = assemble_band(blocks.n_dof, u, blocks.mass)
    return blocks, K, M


def default_element_length(bridge: Bridge) -> float:
    """Element length from the shortest wavelength of interest [m].

    The highest frequency of interest is the EN 1990 A2 cut-off max(30 Hz, 1.5 f1, f3),
    estimated on a coarse mesh; elements are a tenth of the free bending wavelength at that
    frequency (:data:`~railbridge.fe.deck.ELEMENTS_PER_WAVELENGTH`).
    A deck with torsion: also at most a :data:`~railbridge.fe.deck.ELEMENTS_PER_TORSION_WAVELENGTH`
    th of the torsional wavelength ``sqrt(GJ / I_p) / f_c`` (the cut-off from the bending
    modes of the deck without its torsion).
    """
    plane = replace(bridge, torsion=None, eccentric_masses=()) if bridge.has_torsion else bridge
    coarse = mesh_deck(plane, element_length=max(bridge.spans))
    _, K, M = _deck_matrices(plane, coarse)
    f = eigenmodes(M, K, 3).frequencies
    f3 = f[2] if f.size > 2 else f[-1]
    fc = acceleration_cutoff(f[0], f3)
    # the shortest wavelength of all spans' sections (the most flexible and heaviest)
    h = min(bending_wavelength(EI, m, fc) for EI, m in zip(bridge.span_EI, bridge.span_mass)) / ELEMENTS_PER_WAVELENGTH
    if bridge.has_torsion:
        c = np.sqrt(bridge.span_GJ / bridge.span_polar_mass)  # torsional wave speed [m/s]
        h = min(h, float(c.min()) / fc / ELEMENTS_PER_TORSION_WAVELENGTH)
    return h


def _rayleigh(damping, modes: Modes, M_deck, K_deck, fc: float, bending: np.ndarray) -> tuple[RayleighDamping, str]:
    """Deck Rayleigh coefficients, and a note of how they were obtained.

    A ratio is matched on the modes of the *coupled* model: deck-only damping
    ``alpha M_d + beta K_d`` gives mode i the ratio
    ``zeta_i = (alpha mu_i / omega_i + beta kappa_i omega_i) / 2`` with ``mu_i``, ``kappa_i``
    the shares of the mode's mass and stiffness that sit in the deck (both 1 without track).
    The two conditions at ``f_a`` and ``f_b`` use the shares of the deck bending modes
    (``bending``, a mask over ``modes``) nearest to them, so a track's mass and stiffness do
    not dilute the ratio the user asked for -- and a track mode near the cut-off, whose deck
    shares are nearly 0, does not stand in for the deck (Model II on a 12 m span: a sleeper
    mode at 89.7 Hz gave beta = 5 s and 166 % at f1).
    """
    f = modes.frequencies
    if not isinstance(damping, RatioDamping):
        return damping, f"Rayleigh alpha = {damping.alpha:.4g} 1/s, beta = {damping.beta:.4g} s (given, deck only)"
    fa, fb = damping.frequencies or (float(f[0]), fc)
    phi = modes.vectors
    w = 2 * np.pi * f
    mu = np.einsum("ij,ij->j", phi, band_to_sparse(M_deck) @ phi)
    kappa = np.einsum("ij,ij->j", phi, band_to_sparse(K_deck) @ phi) / np.where(w > 0, w * w, 1.0)
    candidates = np.flatnonzero(bending) if np.any(bending) else np.arange(f.size)
    ia, ib = (int(candidates[np.argmin(np.abs(f[candidates] - x))]) for x in (fa, fb))
    wa, wb = 2 * np.pi * fa, 2 * np.pi * fb
    A = 0.5 * np.array([[mu[ia] / wa, kappa[ia] * wa], [mu[ib] / wb, kappa[ib] * wb]])
    alpha, beta = np.linalg.solve(A, [damping.ratio, damping.ratio])
    r = RayleighDamping(alpha=max(float(alpha), 0.0), beta=max(float(beta), 0.0))
    return r, (
        f"damping ratio {damping.ratio:.4g} ({damping.source}) matched at {fa:.3g} Hz and {fb:.3g} Hz: "
        f"alpha = {r.alpha:.4g} 1/s, beta = {r.beta:.4g} s (deck only)"
    )


def modal_damping_ratios(system: LinearSystem, modes: Modes) -> np.ndarray:
    """Damping ratio of each computed mode, phi^T C phi / (2 omega) for mass-normalised phi
    (the whole C: deck Rayleigh damping and track dashpots)."""
    phi = modes.vectors
    w = 2 * np.pi * modes.frequencies
    c = np.einsum("ij,ij->j", phi, band_to_sparse(system.damping) @ phi)
    return c / (2 * np.where(w > 0, w, np.inf))


def deck_bending_shares(mass_band: np.ndarray, modes: Modes, deck_dofs: np.ndarray) -> np.ndarray:
    """Share of each mode's kinetic energy in the deck's bending DOFs (w, theta of every deck
    node): ``sum_{i in deck} phi_i (M phi)_i`` for mass-normalised phi.  Over all DOFs the
    shares add up to phi^T M phi = 1, so this is a partition of the mode's kinetic energy."""
    phi = modes.vectors
    Mphi = band_to_sparse(mass_band) @ phi
    d = deck_dofs[deck_dofs >= 0]
    return np.einsum("ij,ij->j", phi[d], Mphi[d])


def _bending_frequencies(M, K, modes: Modes, deck_dofs: np.ndarray, bare) -> np.ndarray:
    """Frequencies [Hz] of the deck bending modes: the coupled modes mostly in the deck
    (:data:`BENDING_SHARE`), at least :data:`N_BENDING` of them.

    Those missing among ``modes`` are looked for near the bending frequencies of the deck beam
    alone ``bare()`` (with the track's mass per metre on it), :data:`N_NEAR` coupled modes
    about each by shift-invert: the track modes below them -- one per sleeper bay of the
    approaches, hundreds with long approaches -- are never computed, so this costs the same
    whatever the approach length (computing ever more of the lowest modes instead took
    minutes at 200 m when a band of approach modes lay below the deck's third bending mode).
    When the track's own modes mix with a deck bending mode so that no coupled mode near it
    is mostly deck (Model II on a 12 m span: its third bending mode spreads over the band of
    sleeper modes at 85-95 Hz), the bare deck's bending frequencies are used instead."""
    share = deck_bending_shares(M, modes, deck_dofs)
    found = [float(f) for f in modes.frequencies[share >= BENDING_SHARE]]
    if len(found) >= N_BENDING or modes.frequencies.size >= M.shape[1]:
        return np.asarray(found)
    fb = bare()
    for target in fb[len(found):N_BENDING]:
        near = modes_near(M, K, float(target), N_NEAR)
        share = deck_bending_shares(M, near, deck_dofs)
        f = near.frequencies[(share >= BENDING_SHARE) & (near.frequencies > (found[-1] if found else 0.0) * (1 + 1e-9))]
        if f.size == 0:
            log.info("deck bending modes: none of the %d coupled modes near the bare deck's %.2f Hz is mostly deck; "
                     "using the bare deck's", near.frequencies.size, target)
            return fb
        found.append(float(f[np.argmin(np.abs(f - target))]))
    return np.asarray(found)


def _check_mesh(bridge: Bridge, mesh: DeckMesh) -> None:
    """Refuse a deck mesh whose stiffness matrix is too ill-conditioned for its first modes.

    Rounding of the assembled K (relative eps = 2.2e-16 of its entries, ~EI/h^3) shifts
    omega_1^2 by about 3 eps (L/h)^4 / pi^4 relative, whatever the eigen solver
    (:data:`~railbridge.model.limits.MAX_ELEMENTS_PER_SPAN` has the measurement).
    """
    L = max(bridge.spans)
    h = float(mesh.element_lengths.min())
    if L / h <= MAX_ELEMENTS_PER_SPAN * (1 + 1e-9):
        return
    short = min(bridge.spans)
    tiny = [a for a in bridge.overhangs if 0 < a < L / MAX_ELEMENTS_PER_SPAN]
    if tiny:  # its one element alone breaks the bound
        raise CaseError(
            f"an overhang of {min(tiny):g} m next to a span of {L:g} m is one element {L / min(tiny):.3g} times "
            f"shorter than the longest span: the stiffness matrix is then too ill-conditioned for the first "
            f"frequencies (at most {MAX_ELEMENTS_PER_SPAN}); give overhangs of at least {L / MAX_ELEMENTS_PER_SPAN:.3g} m "
            f"(longest span / {MAX_ELEMENTS_PER_SPAN}), or 0: is the overhang in m?",
            key="bridge.overhangs",
        )
    if short < L * MIN_ELEMENTS_PER_SPAN / MAX_ELEMENTS_PER_SPAN:  # its 10 elements alone break the bound
        raise CaseError(
            f"a span of {short:g} m next to one of {L:g} m needs elements of {h:.3g} m (at least "
            f"{MIN_ELEMENTS_PER_SPAN} per span), {L / h:.3g} times shorter than the longest span: the stiffness "
            f"matrix is then too ill-conditioned for the first frequencies (at most {MAX_ELEMENTS_PER_SPAN}); "
            f"spans shorter than {L * MIN_ELEMENTS_PER_SPAN / MAX_ELEMENTS_PER_SPAN:.3g} m (longest / 200) are refused: is the span in m?",
            key="bridge.spans",
        )
    raise CaseError(
        f"element_length = {h:.3g} m gives {math.ceil(L / h)} elements on the {L:g} m span: beyond "
        f"{MAX_ELEMENTS_PER_SPAN} elements per span the rounding of the stiffness matrix spoils the frequencies "
        f"(23 500 elements on the 23.5 m reference viaduct give f1 = 4.83 Hz instead of 2.72 Hz); the smallest "
        f"allowed is {L / MAX_ELEMENTS_PER_SPAN:.4g} m",
        key="bridge.element_length",
    )


def build_structure(bridge: Bridge, track: Track | None = None, *, cutoff_hz: float | None = None,
                    lines=None) -> Structure:
    """Mesh, assemble and analyse the deck (and the track, when given).

    Parameters
    ----------
    bridge : Bridge
    track : Track, optional
        Ballasted track on the bridge and the approaches; ``None`` = loads act on the deck.
    cutoff_hz : float, optional
        Override of the EN 1990 A2 acceleration cut-off [Hz].
    lines : sequence of Line, optional
        The case's track lines (:class:`~railbridge.model.lines.Line`): every line with a
        track rests on the deck at its ``y``; ``track`` must then be the first line's (every
        line has a track, or none).  Default: one line at y = 0 carrying ``track``.

    A bridge with deck joints (a viaduct: a chain of decks) is built by
    :func:`railbridge.fe.chain.build_chain`.
    """
    if bridge.has_joints:
        from .chain import build_chain

        if lines and len(lines) > 1:
            raise ValueError("several track lines on a chain of decks are not modelled")
        return build_chain(bridge, track, cutoff_hz=cutoff_hz)
    h_min = max(bridge.spans) / MAX_ELEMENTS_PER_SPAN
    if bridge.element_length is None:
        # the automatic length is bounded like a given one: an implausible section (E in GPa,
        # mass in g/m) would otherwise ask for millions of elements before f1 can show the slip
        h = max(default_element_length(bridge), h_min)
    else:
        h = bridge.element_length
    mesh = mesh_deck(bridge, h)
    _check_mesh(bridge, mesh)
    asm = _assemble(bridge, mesh, track, lines)
    K, M, deck_dofs, running_x = asm.K, asm.M, asm.deck_dofs, asm.running_x
    torsion = bridge.has_torsion
    modes = eigenmodes(M, K, N_MODES) if not torsion else _modes_with_bending(M, K, deck_dofs)
    f = modes.frequencies
    if track is None and not torsion:
        fb = f
    elif track is None:  # the torsional modes are no bending modes (no share in w, theta)
        fb = f[deck_bending_shares(M, modes, deck_dofs) >= BENDING_SHARE]
    else:
        plane = replace(bridge, torsion=None, eccentric_masses=()) if torsion else bridge

        def bare():
            # the deck with the track's mass smeared on it (its bending frequencies)
            tracks = [ln.track for ln in lines] if lines else [track]
            smeared = sum(t.mass_per_metre for t in tracks if not t.deck_mass_includes_track)
            _, Kb, Mb = _deck_matrices(plane, mesh, mass_offset=-float(smeared))
            return eigenmodes(Mb, Kb, N_BENDING).frequencies

        fb = _bending_frequencies(M, K, modes, deck_dofs, bare)
    if fb.size == 0:  # no mode is mostly in the deck (a deck far lighter than its track)
        fb = f
    # EN 1990 A2.4.4.2.1: the first and third *bending* modes of the deck
    fc = cutoff_hz if cutoff_hz is not None else acceleration_cutoff(fb[0], fb[min(2, fb.size - 1)])
    bending = np.ones(f.size, dtype=bool) if track is None and not torsion else \
        deck_bending_shares(M, modes, deck_dofs) >= BENDING_SHARE
    rayleigh, note = _rayleigh(bridge.damping, modes, asm.M_deck, asm.K_deck, fc, bending)
    # Rayleigh damping on the deck only (unless the track says otherwise); the track's
    # damping comes from its dashpots
    C = rayleigh.alpha * asm.M_deck + rayleigh.beta * asm.K_deck
    if asm.C_track is not None:
        C = C + asm.C_track
    log.info(
        "model: %d deck elements (h = %.3f m)%s, %d DOFs, half-bandwidth %d, f1 = %.3f Hz",
        mesh.x.size - 1, float(mesh.element_lengths.max()),
        f", track model {track.model} over {running_x[-1] - running_x[0]:.1f} m" if track else "",
        K.shape[1], K.shape[0] - 1, f[0],
    )
    return Structure(
        system=LinearSystem(M, C, K),
        mesh=mesh,
        deck_dofs=deck_dofs,
        running_x=running_x,
        running_dofs=asm.running_dofs,
        modes=modes,
        rayleigh=rayleigh,
        damping_note=note,
        cutoff_hz=float(fc),
        element_length=float(mesh.element_lengths.max()),
        track=track,
        point_layers=asm.point_layers,
        deck_mass_per_m=float(asm.deck_mass),
        bridge=bridge,
        bending_frequencies=np.asarray(fb, dtype=float),
        columns=asm.columns,
        twist_dofs=asm.twist_dofs,
        lines=asm.lines,
    )


def _modes_with_bending(M, K, deck_dofs: np.ndarray) -> Modes:
    """The lowest modes of a deck with torsion, at least :data:`N_MODES` and as many more as
    hold :data:`N_BENDING` bending modes (the torsional modes of a soft section may lie
    between them): doubled until they do or every DOF is a mode."""
    k = N_MODES
    while True:
        k = min(k, M.shape[1])
        modes = eigenmodes(M, K, k)
        bending = int(np.count_nonzero(deck_bending_shares(M, modes, deck_dofs) >= BENDING_SHARE))
        if bending >= N_BENDING or k >= M.shape[1] or modes.frequencies.size < k:
            return modes
        k *= 2


class _Assembled(NamedTuple):
    """The matrices of the model and the maps of its lines (:func:`_assemble`)."""

    K: np.ndarray
    M: np.ndarray
    K_deck: np.ndarray  # the matrices the deck's Rayleigh damping is built from
    M_deck: np.ndarray
    C_track: np.ndarray | None  # the track's dashpots
    deck_dofs: np.ndarray
    running_x: np.ndarray
    running_dofs: np.ndarray
    deck_mass: float
    point_layers: dict
    columns: dict
    twist_dofs: np.ndarray = np.zeros(0, dtype=np.int64)
    lines: tuple = ()


def _assemble(bridge: Bridge, mesh: DeckMesh, track: Track | None, lines=None) -> _Assembled:
    """Band matrices of the deck alone, or of deck and track (:func:`~.track.assemble_track`);
    with ``lines`` (:class:`~railbridge.model.lines.Line`) their running surfaces
    (:class:`LineModel`)."""
    if track is None:
        blocks, K, M = _deck_matrices(bridge, mesh)
        models = tuple(LineModel(ln.name, ln.y, None, mesh.x, blocks.line_dofs, {}, {}) for ln in lines or ())
        return _Assembled(K, M, K, M, None, blocks.line_dofs, mesh.x, blocks.line_dofs, bridge.mass, {}, {},
                          blocks.twist_dofs, models)
    ta = assemble_track(bridge, mesh, track, None if not lines else [(ln.y, ln.track) for ln in lines])
    u = half_bandwidth([d for d, _ in ta.stiffness + ta.mass + ta.damping])
    K = assemble_band(ta.n_dof, u, ta.stiffness)
    M = assemble_band(ta.n_dof, u, ta.mass)
    if track.deck_damping_only:
        K_deck = assemble_band(ta.n_dof, u, ta.deck_stiffness)
        M_deck = assemble_band(ta.n_dof, u, ta.deck_mass)
    else:  # Rayleigh damping of the whole model, as a global C = alpha M + beta K would be
        K_deck, M_deck = K, M
    C_track = assemble_band(ta.n_dof, u, ta.damping)
    point_layers, columns = line_layers(ta, ta.lines[0])
    models = ()
    if lines:
        models = tuple(LineModel(ln.name, ln.y, ln.track, la.rail_x, la.rail_dofs, *line_layers(ta, la))
                       for ln, la in zip(lines, ta.lines))
    return _Assembled(K, M, K_deck, M_deck, C_track, ta.deck_dofs, ta.rail_x, ta.rail_dofs, ta.deck_mass_per_m,
                      point_layers, columns, ta.twist_dofs, models)
