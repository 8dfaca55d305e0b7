"""Vertical forces the ground takes, recomputed from the components (not from the global K).

:func:`vertical_reactions` rebuilds every force path to the ground from the description of
the structure -- the deck's EI, its supports, the rail's EI, the track's spring constants,
the mesh coordinates and the DOF maps of :class:`~railbridge.fe.structure.Structure` -- with
its own beam-element shear formula, its own Hermite shape functions and its own quadrature.
Nothing here reads the assembled matrices, so comparing the sum of the reactions with the
applied load checks the assembly (a spring counted twice, a block on the wrong DOF, a lost
connection all break the balance).

Sign convention: ``w`` and loads positive downward (the project's convention, see
:mod:`railbridge.fe.shape`); a reaction is **positive when the ground pushes up**, i.e. when
it carries downward load.  Under static loads the reactions sum to the applied load.

For a dynamic state ``u`` the values are the *elastic* forces of the ground connections
(the part of the reaction proportional to displacement); the inertia and damping shares of
the fixed DOFs are not included.
"""

from __future__ import annotations

import numpy as np

from ..model.track import ContinuousSupport, DiscreteSupport
from .deck import element_sections
from .structure import Structure

__all__ = ["vertical_reactions"]

#: 4-point Gauss-Legendre: exact for the degree-6 products (cubic x cubic) of the springs.
_GX, _GW = np.polynomial.legendre.leggauss(4)
_TOL = 1e-9  # m, geometric tolerance of "on the bridge"


def _element(line_x: np.ndarray, s: float) -> int:
    """Element [x_e, x_e+1] holding s (the last node belongs to the last element)."""
    e = int(np.searchsorted(line_x, s, side="right")) - 1
    return min(max(e, 0), line_x.size - 2)


def _shape(line_x: np.ndarray, line_dofs: np.ndarray, s: float):
    """(element, dofs(4), N(4)) of the cubic Hermite interpolation of w at s."""
    e = _element(line_x, s)
    h = line_x[e + 1] - line_x[e]
    xi = (s - line_x[e]) / h
    n = np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, h * (xi**3 - xi**2)])
    d = np.array([line_dofs[e, 0], line_dofs[e, 1], line_dofs[e + 1, 0], line_dofs[e + 1, 1]])
    return e, d, n


def _value(u: np.ndarray, dofs: np.ndarray, n: np.ndarray) -> float:
    """sum n_j u[dofs_j] over the free DOFs (fixed DOFs are zero)."""
    free = dofs >= 0
    return float(np.dot(n[free], u[dofs[free]]))


def _nodal(u: np.ndarray, dofs) -> np.ndarray:
    dofs = np.asarray(dofs)
    return np.where(dofs >= 0, u[np.clip(dofs, 0, None)], 0.0)


def _end_shear(EI: float, h: float, ue: np.ndarray, end: int) -> float:
    """Force the beam element needs at its end ``end`` (0 = i, 1 = j) in the w direction,
    (K_e u_e) of the w row, for u_e = (w_i, theta_i, w_j, theta_j), w down, theta = dw/dx."""
    wi, ti, wj, tj = ue
    f = EI / h**3 * (12.0 * (wi - wj) + 6.0 * h * (ti + tj))
    return f if end == 0 else -f


class _FixedNodes:
    """Reactions at fixed ``w`` DOFs of one Hermite line: R = applied share - (K_full u)_w."""

    def __init__(self, line_x, line_dofs, nodes, EI, u, beams=None):
        # EI [N m^2]: one value, or one per element; beams: which node pairs are elements
        # (a chain of decks: not the pairs of a deck joint)
        self.x, self.dofs, self.u = line_x, line_dofs, u
        self.beams = beams
        self.R = {int(i): 0.0 for i in nodes}
        for i in self.R:
            for e, end in ((i - 1, 1), (i, 0)):  # the element ending at i, the one starting at i
                if 0 <= e < line_x.size - 1 and (beams is None or beams[e]):
                    ue = _nodal(u, [line_dofs[e, 0], line_dofs[e, 1], line_dofs[e + 1, 0], line_dofs[e + 1, 1]])
                    self.R[i] -= _end_shear(EI if np.ndim(EI) == 0 else EI[e], line_x[e + 1] - line_x[e], ue, end)

    def add(self, s: float, force: float):
        """A downward force ``force`` [N] applied to the line at ``s`` (consistently)."""
        if self.beams is not None:
            from .track import deck_element

            e = deck_element(_Mesh(self.x, ~self.beams), s)
            h = self.x[e + 1] - self.x[e]
            xi = (s - self.x[e]) / h
            n = np.array([1 - 3 * xi**2 + 2 * xi**3, 0.0, 3 * xi**2 - 2 * xi**3, 0.0])
            for node, j in ((e, 0), (e + 1, 2)):
                if node in self.R:
                    self.R[node] += force * n[j]
            return
        e, _, n = _shape(self.x, self.dofs, s)
        for node, j in ((e, 0), (e + 1, 2)):
            if node in self.R:
                self.R[node] += force * n[j]


class _Mesh:
    """The two fields of a deck mesh :func:`~.track.deck_element` reads."""

    def __init__(self, x, joints):
        self.x, self.joints = x, joints


def _gap_support(bridge, x: float) -> int | None:
    """The support whose joint's gap holds x [m] (strictly inside), or None."""
    if not bridge.has_joints:
        return None
    supports = [j for j in range(len(bridge.spans) + 1) if bridge.joint_at(j)]
    for (a, b), j in zip(bridge.gaps, supports):
        if a < x < b:
            return j
    return None


def _chain_supports(structure: Structure, u: np.ndarray, deck: _FixedNodes, gap_loads: dict) -> dict[str, float]:
    """``deck_support_<j>``: the vertical force of every support of a chain of decks to the
    ground (its bearings on a rigid pier head, or its pier's spring; with the loads that
    stand on a rigid pier head in a joint's gap)."""
    bridge, mesh, dofs = structure.bridge, structure.mesh, structure.deck_dofs
    out = {f"deck_support_{j}": gap_loads.get(j, 0.0) for j in range(len(bridge.spans) + 1)}
    kp_all = bridge.pier_stiffnesses
    heads: dict[int, list] = {}
    for i, b in enumerate(bridge.bearings):
        node = int(mesh.bearing_nodes[i])
        j = b.support
        if bridge.joint_at(j) and kp_all[j - 1] is not None:
            heads.setdefault(j, []).append((node, b.stiffness))
            continue
        w = float(u[dofs[node, 0]]) if dofs[node, 0] >= 0 else 0.0
        out[f"deck_support_{j}"] += deck.R[node] if b.stiffness is None else float(b.stiffness) * w
    pier = structure.pier_dofs if structure.pier_dofs.size else None
    for j, bearings in heads.items():
        kp = float(kp_all[j - 1])
        (nl, kl), (nr, kr) = bearings
        p = -1 if pier is None else int(pier[j - 1])
        if p >= 0:
            w_head = float(u[p])
        elif kl is None:
            w_head = float(u[dofs[nl, 0]])
        elif kr is None:
            w_head = float(u[dofs[nr, 0]])
        else:  # a massless head between two elastic bearings (condensed): its static position
            w_head = (kl * float(u[dofs[nl, 0]]) + kr * float(u[dofs[nr, 0]])) / (kl + kr + kp)
        out[f"deck_support_{j}"] += kp * w_head
    return out


def vertical_reactions(structure: Structure, u, positions=(), loads=()) -> dict[str, float]:
    """Vertical forces [N] the ground takes, positive upward (carrying downward load).

    Parameters
    ----------
    structure : Structure
        From :func:`~railbridge.fe.structure.build_structure` (deck alone, or deck + track).
    u : float64 (n_dof,)
        Displacements [m, rad] of the free DOFs, e.g. from
        :func:`~railbridge.fe.static.static_displacement`.
    positions, loads : sequence of float, optional
        The point loads [m], [N] (downward) on the running surface that produced ``u``.  They
        are needed only for the share of a load standing on an element with a fixed DOF (a
        deck element next to a rigid support without track; a rail end element), which goes
        straight to that support and never enters ``u``.  Loads off the running surface are
        ignored, as :func:`~railbridge.fe.static.static_displacement` ignores them.

    Returns
    -------
    dict of str to float
        ``deck_support_<j>`` for every support j of the deck (rigid: the shear of the deck
        elements next to it plus the shares of the loads and track springs acting on those
        elements at its fixed ``w``; elastic: ``k w``); with a track also ``rail_end_left``,
        ``rail_end_right`` (the clamped far ends of the rail: end-element shear plus the
        shares at the fixed ``w``) and ``approach_left``, ``approach_right`` (Model I:
        ``int K_bv w_rail dx`` over the approach rail elements, Gauss quadrature; Models
        II/III: ``K_b`` or ``K_bb`` times the displacement of the lowest mass of every
        off-bridge sleeper; on layered approaches the spring under their lowest mass, from
        the approach's own values: ``K_bb`` of the approach column, or ``K_sb``).

    Raises
    ------
    NotImplementedError
        Model I with longitudinal springs and ``eccentricity > 0``: those springs then act on
        the deck's ``w`` DOFs through the deck's axial DOFs, which ``Structure`` does not
        expose.
    """
    u = np.asarray(u, dtype=float)
    if u.shape != (structure.n_dof,):
        raise ValueError(f"u must have shape ({structure.n_dof},), got {u.shape}")
    positions = np.atleast_1d(np.asarray(positions, dtype=float))
    loads = np.atleast_1d(np.asarray(loads, dtype=float))
    if positions.shape != loads.shape:
        raise ValueError("positions and loads must have the same length")
    bridge, track, mesh = structure.bridge, structure.track, structure.mesh
    if bridge is None:
        raise ValueError("the structure does not carry its bridge description")
    deck_x, deck_dofs = mesh.x, structure.deck_dofs
    out: dict[str, float] = {}

    gap_loads: dict[int, float] = {}
    if bridge.has_joints:
        rigid = [int(n) for n in mesh.bearing_nodes if deck_dofs[n, 0] < 0]
        deck = _FixedNodes(deck_x, deck_dofs, rigid, element_sections(bridge, mesh)[0], u, mesh.beams)
    else:
        rigid = [int(n) for n, k in zip(mesh.support_nodes, bridge.support_stiffness) if k is None]
        deck = _FixedNodes(deck_x, deck_dofs, rigid, element_sections(bridge, mesh)[0], u)
    rx, rdofs = structure.running_x, structure.running_dofs
    on_line = (positions >= rx[0]) & (positions <= rx[-1])

    if track is None:
        for s, p in zip(positions[on_line], loads[on_line]):
            j = _gap_support(bridge, float(s))
            if j is None:
                deck.add(float(s), float(p))
            elif not _head_moves(structure, j):  # on a rigid pier head
                gap_loads[j] = gap_loads.get(j, 0.0) + float(p)
    else:
        ends = [i for i in (0, rx.size - 1) if rdofs[i, 0] < 0]
        rail = _FixedNodes(rx, rdofs, ends, track.rail.EI, u)
        for s, p in zip(positions[on_line], loads[on_line]):
            rail.add(float(s), float(p))
        ground = {"approach_left": 0.0, "approach_right": 0.0}
        sup = track.support
        if isinstance(sup, ContinuousSupport):
            _layer_forces(structure, u, deck, rail, ground, gap_loads)
        elif isinstance(sup, DiscreteSupport):
            _column_forces(structure, u, deck, rail, ground, gap_loads)
        else:  # pragma: no cover - Track validates its support
            raise TypeError(f"unknown track support {type(sup).__name__}")

    if bridge.has_joints:
        out.update(_chain_supports(structure, u, deck, gap_loads))
    else:
        for j, (node, k) in enumerate(zip(mesh.support_nodes, bridge.support_stiffness)):
            node = int(node)
            out[f"deck_support_{j}"] = deck.R[node] if k is None else float(k) * float(u[deck_dofs[node, 0]])
    if track is not None:
        for i, name in ((0, "rail_end_left"), (rx.size - 1, "rail_end_right")):
            out[name] = rail.R.get(i, 0.0)
        out.update(ground)
    return out


def _head_moves(structure: Structure, support: int) -> bool:
    """The pier head of a joint has a DOF (what stands on it in the gap is in ``u``)."""
    pier = structure.pier_dofs
    return pier.size > 0 and int(pier[support - 1]) >= 0


def _on_head(structure: Structure, u: np.ndarray, x: float, force: float, gap_loads: dict) -> bool:
    """A downward ``force`` [N] of the track on the deck level at x: True when x lies in a
    joint's gap (on a rigid pier head it goes to the ground, on a moving one it is already
    in the head's equilibrium), False on a deck."""
    j = _gap_support(structure.bridge, x)
    if j is None:
        return False
    if not _head_moves(structure, j):
        gap_loads[j] = gap_loads.get(j, 0.0) + force
    return True


def _layer_forces(structure: Structure, u: np.ndarray, deck: _FixedNodes, rail: _FixedNodes, ground: dict,
                  gap_loads: dict) -> None:
    """Model I: the ballast layer's forces at the Gauss points of every rail element, on the
    deck and the rail on the bridge, on the rail and the ground (``ground``) on the approaches."""
    track, mesh = structure.track, structure.mesh
    sup = track.support
    L = float(mesh.x[-1])
    rx, rdofs = structure.running_x, structure.running_dofs
    if track.eccentricity > 0 and sup.K_bh + sup.C_bh > 0:
        raise NotImplementedError(
            "vertical reactions of Model I with eccentric longitudinal springs need the deck's axial DOFs"
        )
    for e in range(rx.size - 1):
        x0, h = rx[e], rx[e + 1] - rx[e]
        on_bridge = x0 >= -_TOL and x0 + h <= L + _TOL
        for g, wg in zip(_GX, _GW):
            xg = x0 + 0.5 * h * (g + 1.0)
            kq = sup.K_bv * 0.5 * h * wg  # spring of this Gauss point [N/m]
            _, dr, nr = _shape(rx, rdofs, xg)
            wr = _value(u, dr, nr)
            if on_bridge and _gap_support(structure.bridge, xg) is not None:
                head = _head_w(structure, u, xg)
                f = kq * (wr - head)
                _on_head(structure, u, xg, f, gap_loads)
                rail.add(xg, -f)
            elif on_bridge:
                dd, nd = _deck_row(structure, xg)
                f = kq * (wr - _value(u, dd, nd))  # compression: pushes rail up, deck down
                deck.add(xg, f)
                rail.add(xg, -f)
            else:
                f = kq * wr
                ground["approach_left" if x0 < 0.0 else "approach_right"] += f
                rail.add(xg, -f)


def _head_w(structure: Structure, u: np.ndarray, x: float) -> float:
    """The pier head's deflection under x in a joint's gap (0 on a rigid one)."""
    j = _gap_support(structure.bridge, x)
    p = int(structure.pier_dofs[j - 1]) if structure.pier_dofs.size else -1
    return float(u[p]) if p >= 0 else 0.0


def _deck_row(structure: Structure, x: float):
    """(dofs, N) of the deck's w at x on a deck (:func:`~.track.deck_element`)."""
    if not structure.mesh.joints.size:
        _, d, n = _shape(structure.mesh.x, structure.deck_dofs, x)
        return d, n
    from .track import _row_on, deck_element

    d, n, _ = _row_on(structure.mesh.x, structure.deck_dofs, x, deck_element(structure.mesh, x))
    return d, n


def _column_forces(structure: Structure, u: np.ndarray, deck: _FixedNodes, rail: _FixedNodes, ground: dict,
                   gap_loads: dict) -> None:
    """Models II, III: each sleeper column's pad force on the rail and the force of its lowest
    spring, on the deck (on the bridge) or on the ground (``ground``, on the approaches)."""
    track, mesh = structure.track, structure.mesh
    sup = track.support
    L = float(mesh.x[-1])
    rx, rdofs = structure.running_x, structure.running_dofs
    col = structure.columns
    ap, sub = track.approach, track.sub_ballast
    for x, d_sl, d_b, d_sb in zip(col["x"], col["sleeper"], col["ballast"], col["sub_ballast"]):
        x = float(x)
        on_bridge = -_TOL <= x <= L + _TOL
        c = sup if on_bridge else ap
        if d_sb >= 0:
            d_top, k_low = d_sb, sub.K_sb
        elif d_b >= 0:
            d_top, k_low = d_b, c.K_bb
        else:
            d_top, k_low = d_sl, c.K_b
        _, dr, nr = _shape(rx, rdofs, x)
        rail.add(x, -c.K_rp * (_value(u, dr, nr) - u[d_sl]))  # the pad pushes the rail up
        if on_bridge and _gap_support(structure.bridge, x) is not None:
            _on_head(structure, u, x, k_low * (u[d_top] - _head_w(structure, u, x)), gap_loads)
        elif on_bridge:
            dd, nd = _deck_row(structure, x)
            deck.add(x, k_low * (u[d_top] - _value(u, dd, nd)))
        else:
            ground["approach_left" if x < 0.0 else "approach_right"] += k_low * u[d_top]
