"""The design check of a viaduct: a chain of decks (``[bridge] joints``), every deck checked.

What changes against a single deck (:mod:`railbridge.checks.design`):

* **Each deck has its own basis** (:func:`span_bases`): its L_Φ (EN 1991-2 Table 6.2 for its
  own spans: a simply supported deck's span, a continuous unit's k × L_m) and so its Φ, φ″,
  SW/0 where it is continuous, and the span arrangement of EN 1990 A2.4.4.3.2(5) (Figure
  A2.3): a simply supported deck is one of the run of successive simply supported decks it
  belongs to (``[design] successive_spans`` defaults to that count: 1.0 from three on), a
  continuous unit a continuous beam of its spans.  The rows take each span's basis.
* **The deck ends** (:func:`deck_end_rows`), for ballasted track:

  - the end rotation under α × LM71 ("+" SW/0 on a continuous unit) × Φ: at an abutment
    θ ≤ 6.5 × 10⁻³ rad, at a joint the angle between the two deck ends θ1 + θ2 ≤ 10 × 10⁻³
    rad, taken under one placement of the load (the worst one of the angle itself).
    **Not verified against the standard**: EN 1990 A2.4.4.2.3(2) (as reproduced publicly)
    says the end-rotation limits of ballasted decks are implicit in EN 1991-2 6.5.4; the values
    are those of Infrabel's PTR CE01 §9.1.4.2 (a national document, extract in a public
    repository) and of UIC 776-3 / ENV 1991-3, measured at the track axis;
  - the vertical displacement of the deck's upper surface relative to the adjacent
    construction (the next deck, or the abutment), EN 1991-2 6.5.4.5.2(3): δV ≤ 3 mm for a
    line speed up to 160 km/h, 2 mm above, under α × LM71 × Φ, from ahmedksentini-bit/PSIDA
    ``src/rail_deformations.js`` (``deltaVLim``, read on NF EN 1991-2).  In this model the
    bearings sit at the deck ends, so δV is the difference of the bearings' (and pier heads')
    deflections; the lift of a deck end that overhangs its bearing (θ times the overhang) is
    not modelled and is said so in the row.

  For direct fastening the limits are project-specific (EN 1990 A2.4.4.2.3(3)): the rows say
  "not checked".
* The deck acceleration over every deck node of every deck, the 6.4.6.5 rows over every
  output and section (each with its span's Φ), and the car-body b_v of multibody trains over
  the whole viaduct, as for one deck.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .basis import CheckBasis, check_basis
from .rows import CheckResult, check_row, not_checked

__all__ = ["span_bases", "deck_end_rows", "successive_runs", "chain_decision", "ROTATION_LIMITS", "DISPLACEMENT_LIMITS",
           "ROTATION_SOURCE", "DISPLACEMENT_SOURCE"]

#: End rotation limits for ballasted track [rad]: (deck next to the embankment, between two
#: successive decks).  Module docstring for the source (not verified against EN text).
ROTATION_LIMITS = (6.5e-3, 10e-3)
ROTATION_SOURCE = ("Infrabel PTR CE01 §9.1.4.2 (ballasted track: 6.5e-3 rad deck to embankment, 10e-3 rad between "
                   "two successive decks; the values of UIC 776-3 / ENV 1991-3); EN 1990 A2.4.4.2.3(2) leaves them "
                   "implicit in EN 1991-2 6.5.4 -- not verified against the standard's text")
#: EN 1991-2 6.5.4.5.2(3): δV [m] for line speeds up to 160 km/h and above.
DISPLACEMENT_LIMITS = (3e-3, 2e-3)
DISPLACEMENT_SOURCE = ("EN 1991-2 6.5.4.5.2(3) as read on NF EN 1991-2 by ahmedksentini-bit/PSIDA "
                       "src/rail_deformations.js (deltaVLim: 3 mm up to 160 km/h, 2 mm above)")
#: Grid [m] of the influence lines the LM71 load is placed on (as :mod:`railbridge.fe.static`).
GRID = 0.02


def successive_runs(bridge) -> list[int]:
    """Per span: the number of successive simply supported decks (one-span deck units) in
    the run it belongs to; 0 for a span of a continuous unit."""
    single = [b - a == 1 for a, b in bridge.decks]
    out = []
    k = 0
    while k < len(single):
        if not single[k]:
            a, b = bridge.decks[k]
            out += [0] * (b - a)
            k += 1
            continue
        m = k
        while m < len(single) and single[m]:
            m += 1
        out += [m - k] * (m - k)
        k = m
    return out


def span_bases(bridge, settings) -> list[CheckBasis]:
    """The :class:`~railbridge.checks.basis.CheckBasis` of every span of a chain of decks
    (module docstring): its deck's own, the successive simply supported decks counted."""
    runs = successive_runs(bridge)
    out = []
    for j in range(len(bridge.spans)):
        k = bridge.deck_of_span(j)
        deck = bridge.deck_bridge(k)
        n = runs[j]
        s = settings
        if len(deck.spans) == 1:
            given = settings.successive_spans
            s = dataclasses.replace(settings, successive_spans=given if given is not None else n)
        else:
            s = dataclasses.replace(settings, successive_spans=None)
        b = check_basis(deck, s)
        if len(deck.spans) == 1 and settings.successive_spans is None:
            b = dataclasses.replace(b, successive_given=False, successive_from_chain=True)
        out.append(b)
    return out


def _rotation_line(structure, node: int, s: np.ndarray) -> np.ndarray:
    """Influence line of the deck's rotation theta = dw/dx at ``node`` [rad per N] for a unit
    downward load at ``s`` on the running surface (Maxwell: the running surface's deflection
    under a unit couple on the node's rotation DOF)."""
    from ..fe.shape import observation_matrix
    from ..integrate.banded import cholesky_solve_inplace, factor

    dof = int(structure.deck_dofs[node, 1])
    f = np.zeros(structure.n_dof)
    if dof < 0:  # clamped: no rotation
        return np.zeros(s.size)
    f[dof] = 1.0
    cholesky_solve_inplace(factor(structure.system.stiffness), f)
    idx, w = observation_matrix(structure.running_x, structure.running_dofs, s)
    return np.sum(w * f[idx], axis=1)


def _deflection_line(structure, node: int, s: np.ndarray) -> np.ndarray:
    """Influence line of the deck's deflection w at ``node`` [m per N] (0 where it is fixed)."""
    from ..fe.shape import observation_matrix
    from ..integrate.banded import cholesky_solve_inplace, factor

    dof = int(structure.deck_dofs[node, 0])
    if dof < 0:
        return np.zeros(s.size)
    f = np.zeros(structure.n_dof)
    f[dof] = 1.0
    cholesky_solve_inplace(factor(structure.system.stiffness), f)
    idx, w = observation_matrix(structure.running_x, structure.running_dofs, s)
    return np.sum(w * f[idx], axis=1)


def _worst(s, eta, sw0: bool) -> float:
    """The largest |effect| of LM71 (and SW/0) with influence ``eta`` on the grid ``s``,
    either sense, α = 1, no Φ."""
    from ..fe.static import lm71_effect
    from ..model.train import LoadModel71
    from .load_models import sw0_effect

    lm71 = LoadModel71()
    best = max(float(lm71_effect(s - s[0], eta, lm71)[0].max()), float(lm71_effect(s - s[0], -eta, lm71)[0].max()))
    if sw0:
        best = max(best, float(sw0_effect(s, eta)), float(sw0_effect(s, -eta)))
    return best


def _ends(structure):
    """The deck ends: ``(label, kind, nodes, spans)``: an abutment (one node) or a joint (the
    left deck's end and the right deck's start)."""
    bridge, mesh = structure.bridge, structure.mesh
    n = len(bridge.spans)
    out = [("left abutment", "abutment", [int(mesh.support_nodes[0])], [0])]
    k = 0
    for j in range(1, n):
        if bridge.joint_at(j):
            k += 1
            node = int(mesh.support_nodes[j])
            out.append((f"joint {k} (support {j + 1}, x = {float(bridge.support_positions[j]):.2f} m)", "joint",
                        [node, node + 1], [j - 1, j]))
    out.append(("right abutment", "abutment", [int(mesh.support_nodes[-1])], [n - 1]))
    return out


def deck_end_rows(structure, bases: list[CheckBasis], settings) -> list[CheckResult]:
    """The deck-end rotation and relative displacement rows of a viaduct (module docstring),
    each the governing deck end with every end's value in its note."""
    if settings.track != "ballasted":
        why = ("not checked: the deck-end limits for direct fastening are to be specified for the project "
               "(EN 1990 A2.4.4.2.3(3)); this check states those of ballasted track")
        return [not_checked("deck-end-rotation", "EN 1991-2 6.5.4 / EN 1990 A2.4.4.2.3", "deck-end rotation", "rad",
                            why),
                not_checked("deck-end-displacement", "EN 1991-2 6.5.4.5.2(3)",
                            "vertical displacement of a deck end relative to the adjacent construction", "m", why)]
    x0, x1 = float(structure.running_x[0]), float(structure.running_x[-1])
    # LM71 on the deck's length, as the check's static rows place it (approach loads negligible)
    L = float(structure.bridge.length)
    s = np.linspace(0.0, L, int(np.ceil(L / GRID)) + 1)
    s = s[(s >= x0) & (s <= x1)]
    V = settings.line_speed_kmh
    dv_lim = DISPLACEMENT_LIMITS[0] if V <= 160.0 else DISPLACEMENT_LIMITS[1]
    rot, disp = [], []
    for label, kind, nodes, spans in _ends(structure):
        b = [bases[j] for j in spans]
        Phi = max(x.Phi for x in b)  # at a joint: the larger of the two decks' (the safe side)
        alpha = b[0].alpha
        sw0 = any(x.sw0 for x in b)
        if kind == "abutment":
            th = alpha * Phi * _worst(s, _rotation_line(structure, nodes[0], s), sw0)
            dv = alpha * Phi * _worst(s, _deflection_line(structure, nodes[0], s), sw0)
            lim = ROTATION_LIMITS[0]
        else:
            # the angle between the two deck ends' tangents, theta_right - theta_left, under one placement
            eta = _rotation_line(structure, nodes[1], s) - _rotation_line(structure, nodes[0], s)
            th = alpha * Phi * _worst(s, eta, sw0)
            eta = _deflection_line(structure, nodes[1], s) - _deflection_line(structure, nodes[0], s)
            dv = alpha * Phi * _worst(s, eta, sw0)
            lim = ROTATION_LIMITS[1]
        rot.append((th / lim, th, lim, label, kind, Phi))
        disp.append((dv / dv_lim, dv, label))
    r = max(rot, key=lambda t: t[0])
    each = "; ".join(f"{lab}: {1e3 * th:.3f} mrad" for _, th, _, lab, _, _ in rot)
    rot_row = check_row(
        "deck-end-rotation", "EN 1991-2 6.5.4 / EN 1990 A2.4.4.2.3 (ballasted track)",
        "deck-end rotation under α × LM71 × Φ (θ at an abutment, θ1 + θ2 at a joint)", r[1], r[2], "rad",
        governing=r[3],
        note=(f"α = {bases[0].alpha:.2f}, Φ of the deck(s) at the end ({r[5]:.4f} here); limits "
              f"{ROTATION_LIMITS[0]:g} rad next to the embankment, {ROTATION_LIMITS[1]:g} rad between two decks, "
              f"from {ROTATION_SOURCE}. At a joint the angle between the two deck ends under one placement of the "
              f"load. Every end: {each}."))
    d = max(disp, key=lambda t: t[1])
    rigid = all(v == 0.0 for _, v, _ in disp)
    each = "; ".join(f"{lab}: {1e3 * v:.3f} mm" for _, v, lab in disp)
    note = (f"limit {1e3 * dv_lim:g} mm for V = {V:g} km/h ({DISPLACEMENT_SOURCE}); α × LM71 × Φ. The bearings sit "
            "at the deck ends in this model: δV is the difference of the bearings' (and pier heads') deflections"
            + (" -- nil here, every bearing and pier head rigid" if rigid else "")
            + "; the lift of a deck end that overhangs its bearing (θ × the overhang) is not modelled: assess it "
            f"with the rotation above. Every end: {each}.")
    if rigid:
        disp_row = check_row("deck-end-displacement", "EN 1991-2 6.5.4.5.2(3)",
                             "vertical displacement of a deck end relative to the adjacent construction", 0.0,
                             dv_lim, "m", governing="every deck end (rigid bearings)", note=note)
    else:
        disp_row = check_row("deck-end-displacement", "EN 1991-2 6.5.4.5.2(3)",
                             "vertical displacement of a deck end relative to the adjacent construction", d[1],
                             dv_lim, "m", governing=d[2], note=note)
    return [rot_row, disp_row]


def chain_decision(bridge, structure, line_speed_kmh: float):
    """EN 1991-2 6.4.4 for every deck of a chain: a dynamic analysis is required when it is
    for one of them (:func:`~railbridge.checks.eurocode.dynamic_analysis_required`, each deck
    with its own spans and first frequency)."""
    from .eurocode import Decision, dynamic_analysis_required

    decisions = []
    for k, model in enumerate(structure.deck_models):
        d = bridge.deck_bridge(k)
        decisions.append(dynamic_analysis_required(line_speed_kmh, d.spans, float(model.frequencies[0]),
                                                   len(d.spans) > 1))
    req = [d for d in decisions if d.required]
    top = req[0] if req else decisions[0]
    reasons = tuple(dict.fromkeys(r for d in decisions for r in d.reasons))
    return Decision(bool(req), top.branch, reasons, top.clause)
