"""Influence lines of the output points: the static response at a point to a unit load moved
along the running surface (the deck, or the rail with a track).

Deflection: by Maxwell's reciprocity the deflection at a point under a unit load at ``s`` is
the running surface's deflection at ``s`` under a unit load at the point, so one solve per
point gives its whole line (as :func:`railbridge.fe.static.influence_line`, for any layer).
Bending moment and shear of the deck section at a point come from the static influence maps
of :mod:`railbridge.fe.section_forces` (Maxwell-Betti too: one solve per section), the same
lines the static passage and the LM71 checks place the loads on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..integrate.banded import cholesky_solve_inplace, factor
from .section_forces import DeckSections, static_influence
from .shape import observation_matrix
from .structure import Structure

__all__ = ["InfluenceLines", "influence_lines", "INFLUENCE_GRID"]

#: Spacing [m] of the load positions: 5 cm resolves the lines of decks and tracks (their
#: curvature scale is metres); the shear's jump at its own section is smeared over one step.
INFLUENCE_GRID = 0.05


@dataclass(frozen=True)
class InfluenceLines:
    """Influence lines of output points on the running surface.

    Attributes
    ----------
    s : float64 (n,)
        Positions of the unit downward load [m] on the running surface.
    points : tuple of str
        Output point names.
    deflection : float64 (n_points, n)
        Vertical displacement at the point (its layer) per unit load [m/N], positive down.
    moment, shear : float64 (n_points, n) or None
        Bending moment [N m / N] (sagging positive) and shear [N / N] (V = dM/dx, just right
        of the section) of the deck section at the point per unit load; None when the case
        computes no section forces (README, "Bending moments and shears").
    """

    s: np.ndarray
    points: tuple[str, ...]
    deflection: np.ndarray
    moment: np.ndarray | None = None
    shear: np.ndarray | None = None


def influence_lines(structure: Structure, outputs, sections: DeckSections | None = None,
                    grid: float = INFLUENCE_GRID) -> InfluenceLines:
    """The influence lines of ``outputs`` (:class:`~railbridge.model.analysis.OutputPoint`)
    on ``structure``'s running surface, every ``grid`` [m].

    ``sections``: deck sections whose first ``len(outputs)`` are those of the output points
    (``Prepared.sections.sections`` of :func:`railbridge.solve.prepare`, which puts them
    first), for the moment and shear lines; None for deflections only.
    """
    s0, s1 = float(structure.running_x[0]), float(structure.running_x[-1])
    n = int(np.ceil((s1 - s0) / grid - 1e-9)) + 1
    s = np.linspace(s0, s1, n)
    chol = factor(structure.system.stiffness)
    run_idx, run_w = observation_matrix(structure.running_x, structure.running_dofs, s)
    deflection = np.empty((len(outputs), n))
    for i, o in enumerate(outputs):
        idx, w = structure.observe(o.layer, [o.x], o.side)
        f = np.zeros(structure.n_dof)
        np.add.at(f, idx[0], w[0])
        cholesky_solve_inplace(chol, f)
        deflection[i] = np.sum(run_w * f[run_idx], axis=1)
    moment = shear = None
    if sections is not None:
        k = len(outputs)
        eta = static_influence(sections, s0, (s1 - s0) / (n - 1), n)  # (n, 2 n_sec)
        moment, shear = eta[:, :k].T.copy(), eta[:, sections.n:sections.n + k].T.copy()
    return InfluenceLines(s, tuple(o.name for o in outputs), deflection, moment, shear)
