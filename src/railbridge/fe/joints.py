"""The deck of a viaduct: a chain of decks joined only at their bearings and pier heads.

A deck joint (:attr:`~railbridge.model.bridge.Bridge.joints`) cuts the deck at a support:
the two deck ends are separate nodes (:func:`~railbridge.fe.deck.mesh_deck`), each with its
own rotation and, on an elastic bearing, its own deflection.  Both bearings of a joint rest
on the pier head, rigid or elastic (``pier_stiffness``, optionally with the head's mass
``pier_mass``):

* rigid pier: a rigid bearing fixes its deck end's ``w``, an elastic one is a spring to the
  ground (as a support of a single deck);
* elastic pier, both bearings rigid: both deck ends move with the pier head, one shared
  ``w`` DOF on the pier spring (and carrying the head's mass);
* elastic pier, one bearing rigid: that deck end's ``w`` is the pier head's, the other deck
  end is on its bearing spring to it;
* elastic pier, both bearings elastic: with a head mass, the head is a DOF of its own
  between the two bearing springs and the pier spring; without one (``pier_mass`` 0) the
  massless head is condensed out exactly: the two bearings and the pier act on the two deck
  ends as the 2 x 2 stiffness ``k_i delta_ij - k_i k_j / (k_L + k_R + k_p)``.

DOFs are numbered along x (a pier head's DOF right after the left deck end's), so the
half-bandwidth stays 3 (4 where a pier head sits between two deck ends).  Every deck keeps
its own blocks (:attr:`~railbridge.fe.deck.DeckBlocks.decks`) for its own Rayleigh damping;
the pier springs and masses are undamped (the safe side: a pier's own damping is left out).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.bridge import Bridge
from .deck import DeckBlocks, DeckMesh, element_decks, element_sections
from .elements import beam_consistent_mass, beam_stiffness

__all__ = ["chain_blocks", "joint_surface"]


def _joint_bearings(bridge: Bridge, mesh: DeckMesh) -> dict[int, tuple[int, int, float | None, float | None]]:
    """Per joint support j: ``(left node, right node, k_left, k_right)`` of its two bearings."""
    out: dict[int, tuple[int, int, float | None, float | None]] = {}
    for i, b in enumerate(bridge.bearings):
        if bridge.joint_at(b.support):
            nl, nr, kl, kr = out.get(b.support, (-1, -1, None, None))
            if b.side == "right":  # the left deck's end
                nl, kl = int(mesh.bearing_nodes[i]), b.stiffness
            else:
                nr, kr = int(mesh.bearing_nodes[i]), b.stiffness
            out[b.support] = (nl, nr, kl, kr)
    return out


def chain_blocks(bridge: Bridge, mesh: DeckMesh, first_dof: int = 0, mass_offset: float = 0.0) -> DeckBlocks:
    """:func:`~railbridge.fe.deck.deck_blocks` of a chain of decks (module docstring)."""
    n_nodes = mesh.x.size
    n_decks = len(bridge.decks)
    fixed_w = np.zeros(n_nodes, dtype=bool)
    fixed_t = np.zeros(n_nodes, dtype=bool)
    alias = -np.ones(n_nodes, dtype=np.int64)  # node whose w DOF this node's w is (a shared pier head)
    own_pier: dict[int, int] = {}  # left node -> joint support, for a pier head with a DOF of its own
    # springs: (deck or -1 for undamped, [node-or-pier refs], matrix); a ref is ("w", node) or ("p", support)
    springs: list[tuple[int, list, np.ndarray]] = []
    masses: list[tuple[int, tuple, float]] = []
    joints = _joint_bearings(bridge, mesh)
    kp_all, mp_all = bridge.pier_stiffnesses, bridge.pier_masses
    for i, b in enumerate(bridge.bearings):
        if bridge.joint_at(b.support) and kp_all[b.support - 1] is not None:
            continue  # on an elastic pier head: below
        node = int(mesh.bearing_nodes[i])
        if b.stiffness is None:
            fixed_w[node] = True
        else:
            springs.append((b.deck, [("w", node)], np.array([[b.stiffness]])))
    for j, (nl, nr, kl, kr) in joints.items():
        kp, mp = kp_all[j - 1], mp_all[j - 1]
        if kp is None:
            continue
        dl, dr = bridge.deck_of_span(j - 1), bridge.deck_of_span(j)
        if kl is None and kr is None:  # both deck ends ride on the head
            alias[nr] = nl
            head = ("w", nl)
        elif kl is None or kr is None:  # the rigid bearing's deck end is the head
            rigid, other, k, d = (nl, nr, kr, dr) if kl is None else (nr, nl, kl, dl)
            head = ("w", rigid)
            springs.append((d, [("w", other), head], k * np.array([[1.0, -1.0], [-1.0, 1.0]])))
        elif mp > 0.0:  # the head's own DOF between the bearing springs and the pier
            own_pier[nl] = j
            head = ("p", j)
            springs.append((dl, [("w", nl), head], kl * np.array([[1.0, -1.0], [-1.0, 1.0]])))
            springs.append((dr, [("w", nr), head], kr * np.array([[1.0, -1.0], [-1.0, 1.0]])))
        else:  # a massless head: condensed out exactly (undamped)
            S = kl + kr + kp
            springs.append((-1, [("w", nl), ("w", nr)],
                            np.array([[kl - kl * kl / S, -kl * kr / S], [-kl * kr / S, kr - kr * kr / S]])))
            continue
        springs.append((-1, [head], np.array([[kp]])))
        if mp > 0.0:
            masses.append((-1, head, mp))
    rsprings = []
    for node, kr, j in zip(mesh.support_nodes, bridge.rotation_stiffness, range(len(bridge.spans) + 1)):
        if kr is None:
            continue
        if math.isinf(kr):
            fixed_t[node] = True
        else:
            rsprings.append((bridge.deck_of_span(min(j, len(bridge.spans) - 1)), int(node), kr))

    # -- numbering along x --------------------------------------------------------------------
    line_dofs = -np.ones((n_nodes, 2), dtype=np.int64)
    pier_dofs = -np.ones(max(len(bridge.spans) - 1, 0), dtype=np.int64)
    d = first_dof
    for i in range(n_nodes):
        if alias[i] >= 0:
            line_dofs[i, 0] = line_dofs[alias[i], 0]
        elif not fixed_w[i]:
            line_dofs[i, 0] = d
            d += 1
        if not fixed_t[i]:
            line_dofs[i, 1] = d
            d += 1
        if i in own_pier:
            pier_dofs[own_pier[i] - 1] = d
            d += 1
    for j, (nl, nr, kl, kr) in joints.items():
        if pier_dofs[j - 1] < 0 and kp_all[j - 1] is not None and (kl is None or kr is None):
            pier_dofs[j - 1] = line_dofs[nl if kl is None else nr, 0]

    def dof(ref) -> int:
        kind, at = ref
        return int(line_dofs[at, 0]) if kind == "w" else int(pier_dofs[at - 1])

    # -- blocks ---------------------------------------------------------------------------------
    beams = mesh.beams
    el_all = np.column_stack([line_dofs[:-1, 0], line_dofs[:-1, 1], line_dofs[1:, 0], line_dofs[1:, 1]])
    EI_all, m_all = element_sections(bridge, mesh)
    deck_of = element_decks(bridge, mesh)
    h = np.diff(mesh.x)
    per_deck: list[tuple[list, list]] = [([], []) for _ in range(n_decks)]
    for k in range(n_decks):
        on = beams & (deck_of == k)
        per_deck[k][0].append((el_all[on], beam_stiffness(EI_all[on][:, None, None], h[on])))
        per_deck[k][1].append((el_all[on], beam_consistent_mass((m_all[on] - mass_offset)[:, None, None], h[on])))
    undamped_k: list = []
    undamped_m: list = []
    for deck, refs, mat in springs:
        block = (np.array([[dof(r) for r in refs]], dtype=np.int64), mat[None, :, :].astype(float))
        (undamped_k if deck < 0 else per_deck[deck][0]).append(block)
    for deck, node, kr in rsprings:
        per_deck[deck][0].append((np.array([[line_dofs[node, 1]]], dtype=np.int64), np.array([[[kr]]])))
    for _, ref, mp in masses:
        undamped_m.append((np.array([[dof(ref)]], dtype=np.int64), np.array([[[mp]]])))
    for x, mp in bridge.point_masses:
        node = int(np.argmin(np.abs(mesh.x - x)))
        if line_dofs[node, 0] >= 0:  # on a rigid support it moves not
            k = int(deck_of[min(node, n_nodes - 2)]) if node < n_nodes - 1 else int(deck_of[-1])
            per_deck[k][1].append((np.array([[line_dofs[node, 0]]], dtype=np.int64), np.array([[[mp]]])))
    stiffness = [b for k in range(n_decks) for b in per_deck[k][0]] + undamped_k
    mass = [b for k in range(n_decks) for b in per_deck[k][1]] + undamped_m
    return DeckBlocks(n_dof=d - first_dof, line_dofs=line_dofs, stiffness=stiffness, mass=mass,
                      decks=tuple(per_deck), pier_dofs=pier_dofs)


def joint_surface(bridge: Bridge, mesh: DeckMesh, line_dofs: np.ndarray, pier_dofs: np.ndarray):
    """The running surface of a bare chain of decks: ``(x, dofs)`` of a Hermite line that is
    the deck's nodes with, across each joint, the pier head between the two deck ends --
    two extra nodes at the ends of the gap holding the head's ``w`` (its DOF, or -1 where it
    is rigid or condensed) and no rotation.  A load in the gap then stands on the pier head;
    the zero-length pieces between coinciding nodes are never located (a position belongs to
    the element to its right, :func:`~railbridge.fe.shape.locate`)."""
    xs, ds = [], []
    j = 0
    gaps = [k for k in range(len(bridge.spans) + 1) if bridge.joint_at(k)]
    cut = set(np.flatnonzero(mesh.joints).tolist())
    for i, x in enumerate(mesh.x):
        xs.append(float(x))
        ds.append(line_dofs[i])
        if i in cut:
            support = gaps[j]
            j += 1
            if mesh.x[i + 1] > x:  # a gap: the pier head between the deck ends
                p = int(pier_dofs[support - 1]) if pier_dofs.size else -1
                head = np.array([p, -1], dtype=np.int64)
                xs += [float(x), float(mesh.x[i + 1])]
                ds += [head, head]
    return np.asarray(xs, dtype=float), np.asarray(ds, dtype=np.int64)
