"""The structural model of a viaduct: a chain of decks (joints), bare or under a track.

:func:`build_chain` is :func:`~railbridge.fe.structure.build_structure` for a bridge with
deck joints.  What a single deck takes from its own eigen-analysis, each deck of the chain
takes from its own too -- from the model of that deck alone (:meth:`Bridge.deck_bridge
<railbridge.model.bridge.Bridge.deck_bridge>`: its spans, bearings and damping on rigid pier
heads, with the same track), built once per distinct deck:

* its **mesh** (the element length of its wavelength rule; the chain takes the shortest);
* its **Rayleigh damping** (the ratio matched on its own modes, as for a single deck), applied
  to its own blocks only -- so a chain of equal decks on rigid piers is, deck by deck, the
  single deck, bit for bit in its matrices;
* its **bending frequencies and cut-off** (EN 1990 A2.4.4.2.1's f1 and f3 are a deck's: the
  chain's third mode is another deck's first); the chain filters at the highest cut-off of its
  decks (the safe side where decks differ).

The chain's own modes (reported, and the modal solver's) are computed block by block where
the matrices fall apart into independent blocks (decks on rigid piers without a track: each
deck a block, :func:`independent_blocks`), so that a chain of n equal decks -- whose modes
come in n-fold degenerate groups -- costs n small eigen-problems, exact, instead of one
large one in which Lanczos struggles with the multiplicities.
"""

from __future__ import annotations

import dataclasses
import logging

import numpy as np

from ..integrate.base import LinearSystem
from ..model.bridge import Bridge
from ..model.limits import MAX_ELEMENTS_PER_SPAN
from ..model.track import Track
from .assembly import assemble_band, half_bandwidth
from .eigen import Modes, eigenmodes
from .lines import line_layers

__all__ = ["build_chain", "independent_blocks", "block_modes", "chain_modes", "deck_rayleigh_of_elements"]

log = logging.getLogger(__name__)


def independent_blocks(*bands: np.ndarray) -> list[tuple[int, int]]:
    """The DOF ranges ``[a, b)`` that no entry of the symmetric band matrices ``bands``
    (upper band storage, :mod:`railbridge.integrate.banded`) couples to any other: the
    diagonal blocks of a block-diagonal system, in order (one range when it is connected)."""
    n = bands[0].shape[1]
    top = np.arange(n)  # the topmost row i <= j with A[i, j] != 0, per column j
    for b in bands:
        ub = b.shape[0] - 1
        for d in range(1, ub + 1):
            nz = b[ub - d] != 0.0
            top = np.where(nz, np.minimum(top, np.arange(n) - d), top)
    suffix = np.minimum.accumulate(top[::-1])[::-1]  # min over columns >= c
    cuts = [c for c in range(1, n) if suffix[c] >= c]
    edges = [0, *cuts, n]
    return list(zip(edges[:-1], edges[1:]))


def _sub_band(band: np.ndarray, a: int, b: int) -> np.ndarray:
    return np.ascontiguousarray(band[:, a:b])


def block_modes(mass_band: np.ndarray, stiffness_band: np.ndarray, n_modes: int | None = None, *,
                f_max: float | None = None, per_block: int | None = None,
                blocks: list[tuple[int, int]] | None = None) -> Modes:
    """Modes of a possibly block-diagonal banded system, block by block (exact: the modes of
    a block-diagonal system are those of its blocks, zero elsewhere), sorted by frequency.

    ``n_modes``: the lowest so many of the whole system; or ``per_block`` modes of each
    block, optionally (``f_max`` [Hz]) every mode up to ``f_max`` and at least
    ``per_block``.  Each block's modes come from :func:`~railbridge.fe.eigen.eigenmodes`
    (dense up to its size limit, as every block of a bare chain is).
    """
    blocks = blocks or independent_blocks(mass_band, stiffness_band)
    n = mass_band.shape[1]
    freqs, vecs = [], []
    for a, b in blocks:
        M, K = _sub_band(mass_band, a, b), _sub_band(stiffness_band, a, b)
        size = b - a
        if n_modes is not None:
            k = min(n_modes, size)
            m = eigenmodes(M, K, k)
        else:
            k = min(per_block or 1, size)
            m = eigenmodes(M, K, k)
            while f_max is not None and m.frequencies.size == k and k < size and m.frequencies[-1] <= f_max:
                k = min(2 * k, size)
                m = eigenmodes(M, K, k)
            if f_max is not None:
                keep = max(min(per_block or 1, m.frequencies.size), int(np.count_nonzero(m.frequencies <= f_max)))
                m = Modes(m.frequencies[:keep], m.vectors[:, :keep])
        v = np.zeros((n, m.frequencies.size))
        v[a:b] = m.vectors
        freqs.append(m.frequencies)
        vecs.append(v)
    f = np.concatenate(freqs)
    order = np.argsort(f, kind="stable")
    if n_modes is not None:
        order = order[:n_modes]
    return Modes(f[order], np.concatenate(vecs, axis=1)[:, order])


def _decks(bridge: Bridge, track: Track | None, cutoff_hz: float | None):
    """The model of every deck unit alone (distinct ones built once): a list, per deck."""
    from .structure import build_structure

    built: dict[Bridge, object] = {}
    out = []
    for k in range(len(bridge.decks)):
        deck = bridge.deck_bridge(k)
        if deck not in built:
            built[deck] = build_structure(deck, track, cutoff_hz=cutoff_hz)
        out.append(built[deck])
    return out


def chain_element_length(bridge: Bridge, decks) -> float:
    """Target element length [m] of the chain: given, or the shortest of its decks' own."""
    if bridge.element_length is not None:
        return bridge.element_length
    h = []
    for s in decks:
        d = s.bridge
        # the element count of each of its spans, turned back into the target length that gives it
        h.append(min(L / n for L, n in zip(d.spans, _counts(s))))
    return max(min(h), max(bridge.spans) / MAX_ELEMENTS_PER_SPAN)


def _counts(structure) -> list[int]:
    """Elements per span of a single deck's mesh."""
    sup = structure.mesh.support_nodes
    return [int(b - a) for a, b in zip(sup[:-1], sup[1:])]


def build_chain(bridge: Bridge, track: Track | None = None, *, cutoff_hz: float | None = None):
    """The :class:`~railbridge.fe.structure.Structure` of a chain of decks (module docstring)."""
    from .deck import deck_blocks, mesh_deck
    from .structure import BENDING_SHARE, N_MODES, Structure, _Assembled, _check_mesh, deck_bending_shares

    decks = _decks(bridge, track, cutoff_hz)
    h = chain_element_length(bridge, decks)
    mesh = mesh_deck(bridge, h)
    # a span of the chain meshed as its deck alone (the same count), when the target allows it
    _check_mesh(bridge, mesh)
    rayleigh = [s.rayleigh for s in decks]
    if track is None:
        blocks = deck_blocks(bridge, mesh)
        parts = blocks.decks
        every = blocks.stiffness + blocks.mass
        u = half_bandwidth([d for d, _ in every])
        K = assemble_band(blocks.n_dof, u, blocks.stiffness)
        M = assemble_band(blocks.n_dof, u, blocks.mass)
        C = np.zeros_like(K)
        for r, (kb, mb) in zip(rayleigh, parts):
            C += r.alpha * assemble_band(blocks.n_dof, u, mb) + r.beta * assemble_band(blocks.n_dof, u, kb)
        from .joints import joint_surface

        running_x, running_dofs = joint_surface(bridge, mesh, blocks.line_dofs, blocks.pier_dofs)
        asm = _Assembled(K, M, K, M, None, blocks.line_dofs, running_x, running_dofs, bridge.mass, {}, {})
        pier_dofs = blocks.pier_dofs
    else:
        asm, C, pier_dofs = _assemble_track(bridge, mesh, track, rayleigh)
    blocks_of = independent_blocks(asm.M, asm.K, C)
    modes = block_modes(asm.M, asm.K, N_MODES, blocks=blocks_of)  # replaced below by each deck's own where it is alone
    cut = [s.cutoff_hz for s in decks]
    top = int(np.argmax(cut))
    fc = float(cutoff_hz) if cutoff_hz is not None else float(max(cut))
    notes = list(dict.fromkeys(s.damping_note for s in decks))
    note = notes[0] if len(notes) == 1 else "; ".join(f"deck {k + 1}: {s.damping_note}" for k, s in enumerate(decks))
    if len(notes) == 1 and len(decks) > 1:
        note = f"every deck: {note}"
    if track is not None:
        share = deck_bending_shares(asm.M, modes, asm.deck_dofs)
        log.debug("chain: lowest modes' deck shares %s (bending mode: >= %g)", np.round(share, 3), BENDING_SHARE)
    log.info("model: chain of %d decks, %d deck elements, %d DOFs in %d independent block(s), half-bandwidth %d, "
             "f1 = %.3f Hz, cut-off %.1f Hz", len(decks), int(mesh.beams.sum()), asm.K.shape[1], len(blocks_of),
             asm.K.shape[0] - 1, modes.frequencies[0], fc)
    structure = Structure(
        system=LinearSystem(asm.M, C, asm.K),
        mesh=mesh,
        deck_dofs=asm.deck_dofs,
        running_x=asm.running_x,
        running_dofs=asm.running_dofs,
        modes=modes,
        rayleigh=rayleigh[top],
        damping_note=note,
        cutoff_hz=fc,
        element_length=float(mesh.element_lengths.max()),
        track=track,
        point_layers=asm.point_layers,
        deck_mass_per_m=float(asm.deck_mass),
        bridge=bridge,
        bending_frequencies=np.asarray(decks[top].bending_frequencies, dtype=float),
        columns=asm.columns,
        deck_rayleigh=tuple(rayleigh),
        blocks=tuple(blocks_of),
        deck_models=tuple(decks),
        pier_dofs=np.asarray(pier_dofs, dtype=np.int64),
    )
    return dataclasses.replace(structure, modes=_lowest_of_decks(structure, N_MODES))


def _lowest_of_decks(structure, n: int) -> Modes:
    """The ``n`` lowest modes of the chain, block by block; a block that is one deck alone
    takes its deck model's modes (:func:`_the_deck`: the single deck's to the last bit)."""
    s = structure.system
    freqs, vecs = [], []
    for a, b in structure.blocks:
        deck = _the_deck(structure, a, b)
        if deck is not None:
            m = structure.deck_models[deck].modes
            v = np.zeros((s.n_dof, m.frequencies.size))
            v[a:b] = m.vectors
            m = Modes(m.frequencies, v)
        else:
            m = block_modes(s.mass, s.stiffness, n, blocks=[(a, b)])
        freqs.append(m.frequencies)
        vecs.append(m.vectors)
    f = np.concatenate(freqs)
    order = np.argsort(f, kind="stable")[:n]
    return Modes(f[order], np.concatenate(vecs, axis=1)[:, order])


def deck_rayleigh_of_elements(structure) -> tuple[np.ndarray, np.ndarray]:
    """``(alpha, beta)`` of every deck element's Rayleigh damping, float64 (n_el,) each
    (the chain's per-deck coefficients, or the deck's one pair)."""
    from .deck import element_decks

    n_el = structure.mesh.x.size - 1
    if not structure.deck_rayleigh:
        r = structure.rayleigh
        return np.full(n_el, float(r.alpha)), np.full(n_el, float(r.beta))
    d = element_decks(structure.bridge, structure.mesh)
    a = np.array([r.alpha for r in structure.deck_rayleigh])
    b = np.array([r.beta for r in structure.deck_rayleigh])
    return a[d], b[d]


def _assemble_track(bridge: Bridge, mesh, track: Track, rayleigh):
    """The chain under its track (:func:`~railbridge.fe.track.assemble_track`): the
    assembled matrices and the damping ``C`` (each deck's Rayleigh on its own blocks, or on
    the whole model's blocks of its stretch when ``deck_damping_only`` is false, plus the
    track's dashpots)."""
    from .structure import _Assembled
    from .track import assemble_track

    ta = assemble_track(bridge, mesh, track)
    u = half_bandwidth([d for d, _ in ta.stiffness + ta.mass + ta.damping])
    K = assemble_band(ta.n_dof, u, ta.stiffness)
    M = assemble_band(ta.n_dof, u, ta.mass)
    C = assemble_band(ta.n_dof, u, ta.damping)
    if not track.deck_damping_only:
        raise NotImplementedError("deck_damping_only = false with deck joints")  # refused by the case reader
    for r, (kb, mb) in zip(rayleigh, ta.deck_parts):
        C += r.alpha * assemble_band(ta.n_dof, u, mb) + r.beta * assemble_band(ta.n_dof, u, kb)
    point_layers, columns = line_layers(ta, ta.lines[0])  # the chain's one track line
    K_deck = assemble_band(ta.n_dof, u, ta.deck_stiffness)
    M_deck = assemble_band(ta.n_dof, u, ta.deck_mass)
    asm = _Assembled(K, M, K_deck, M_deck, None, ta.deck_dofs, ta.rail_x, ta.rail_dofs, ta.deck_mass_per_m,
                     point_layers, columns)
    return asm, C, ta.pier_dofs


def chain_modes(structure, f_max: float | None, count: int | None, lowest) -> Modes:
    """The modal solver's modes (:func:`railbridge.modal.basis.modal_basis`) of a chain of
    decks: ``count`` modes per deck (the chain's lowest ``count`` x n_decks), or every mode
    up to ``f_max`` [Hz] and at least three per deck, block by block (:func:`block_modes`);
    a block that is one deck alone takes that deck's own model's modes, ``lowest(model,
    f_max, count)`` -- the single deck's choice of modes (:func:`_the_deck`)."""
    from ..errors import CaseError
    from .structure import N_BENDING

    s = structure.system
    n_decks = len(structure.bridge.decks)
    blocks = list(structure.blocks)
    per_block = [sum(1 for k in range(n_decks) if _deck_in(structure, k, a, b)) or 1 for a, b in blocks]
    if count is not None:
        total = count * n_decks
        if total > s.n_dof:
            raise CaseError(f"modes = {count} per deck: the {n_decks} decks' model has {s.n_dof} degrees of freedom, "
                            f"so at most {s.n_dof // n_decks} modes per deck", key="analysis.modes")
    out_f, out_v = [], []
    own: dict[int, Modes] = {}
    for (a, b), n in zip(blocks, per_block):
        deck = _the_deck(structure, a, b) if n == 1 else None
        if deck is not None:  # the deck alone: its own model's modes, embedded
            model = structure.deck_models[deck]
            if id(model) not in own:
                own[id(model)] = lowest(model, f_max, count)
            mm = own[id(model)]
            v = np.zeros((s.n_dof, mm.frequencies.size))
            v[a:b] = mm.vectors
            m = Modes(mm.frequencies, v)
        else:
            want = None if count is None else count * n
            m = block_modes(s.mass, s.stiffness, want, f_max=f_max, per_block=N_BENDING * n, blocks=[(a, b)])
        out_f.append(m.frequencies)
        out_v.append(m.vectors)
    f = np.concatenate(out_f)
    order = np.argsort(f, kind="stable")
    return Modes(f[order], np.concatenate(out_v, axis=1)[:, order])


def _the_deck(structure, a: int, b: int) -> int | None:
    """The deck unit whose model alone is the block [a, b) of the chain's matrices (a deck on
    rigid piers without a track: the same DOFs in the same order, the same matrices to
    rounding), or None.  Its modes are then that model's, computed as for a single deck --
    the chain of equal decks is, deck by deck, the single deck to the last bit of its modes
    (a separate eigen-solution of the block would differ by the solver's rounding of the
    lowest eigenvalues, ~1e-9 relative at (L/h)^4 ~ 1e6, which a long passage turns into
    phase drift)."""
    decks = [k for k in range(len(structure.bridge.decks)) if _deck_in(structure, k, a, b)]
    if len(decks) != 1 or not structure.deck_models:
        return None
    model = structure.deck_models[decks[0]]
    sm, mm = structure.system, model.system
    if mm.n_dof != b - a:
        return None
    for x, y in ((sm.mass, mm.mass), (sm.stiffness, mm.stiffness), (sm.damping, mm.damping)):
        sub, rows = x[:, a:b], y.shape[0]  # band storage: the block's bands are the last rows
        if sub.shape[0] < rows or np.any(sub[:sub.shape[0] - rows] != 0.0):
            return None
        if not np.allclose(sub[sub.shape[0] - rows:], y, rtol=1e-12, atol=1e-12 * np.abs(y).max()):
            return None
    return decks[0]


def _deck_in(structure, deck: int, a: int, b: int) -> bool:
    """True when deck unit ``deck``'s first free DOF lies in the DOF range [a, b)."""
    first, last = structure.bridge.decks[deck]
    x0 = float(structure.bridge.span_starts[first])
    node = int(np.searchsorted(structure.mesh.x, x0, side="right")) - 1  # its own first node
    d = structure.deck_dofs
    for i in range(node, d.shape[0]):
        for j in range(2):
            if d[i, j] >= 0:
                return a <= d[i, j] < b
    return False
