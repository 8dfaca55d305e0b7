"""Track lines of an assembled model: each line's running surface and track layers, and the
modelled tracks' mass that comes off the deck beam.

A case with ``[[lines]]`` (:mod:`railbridge.model.lines`) may carry a ballasted track under
every line, each resting on the deck at its lateral position ``y`` (on ``w + y phi`` of a
deck with torsion, :mod:`railbridge.fe.track`).  A :class:`~.structure.Structure` then keeps
a :class:`LineModel` per line; the first line's fields are also the structure's own, so
that a case with today's single ``[track]`` (one line at y = 0) is assembled exactly as
before lines existed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.track import Track

__all__ = ["LineModel", "line_layers", "track_mass_offsets"]


@dataclass(frozen=True)
class LineModel:
    """One track line of a :class:`~.structure.Structure`.

    Attributes
    ----------
    name : str
    y : float
        Lateral position from the deck axis [m].
    track : Track or None
        None: the wheels run on the deck at ``y``.
    running_x, running_dofs : ndarray
        The running surface: its rail's Hermite line, or the deck's.
    point_layers, columns : dict
        Its track layers, as :class:`~.structure.Structure`'s.
    """

    name: str
    y: float
    track: Track | None
    running_x: np.ndarray
    running_dofs: np.ndarray
    point_layers: dict
    columns: dict


def line_layers(ta, la) -> tuple[dict, dict]:
    """``(point_layers, columns)`` of one line ``la``
    (:class:`~.track.LineAssembly`) of a track assembly ``ta``."""
    point_layers: dict = {}
    columns: dict = {}
    if la.sleeper_x.size:
        point_layers["sleeper"] = (la.sleeper_x, la.sleeper_dofs)
        if np.all(la.ballast_dofs >= 0):
            point_layers["ballast"] = (la.sleeper_x, la.ballast_dofs)
        columns = {"x": la.sleeper_x, "sleeper": la.sleeper_dofs, "ballast": la.ballast_dofs,
                   "sub_ballast": la.sub_ballast_dofs}
    elif ta.deck_axial_dofs is not None and la.rail_axial_dofs is not None:
        columns = {"deck_axial": ta.deck_axial_dofs, "rail_axial": la.rail_axial_dofs}
    return point_layers, columns


def track_mass_offsets(lines, track: Track | None) -> tuple[float, float]:
    """``(mass, polar mass)`` [kg/m, kg m^2/m] of the modelled tracks that the deck's own
    ``mass`` and ``polar_mass`` are said to include (``deck_mass_includes_track``): the deck
    beam is modelled without them.  ``lines``: ``(y, track)`` of every line with a track;
    None or empty: ``track`` alone at y = 0 (the offset as it always was)."""
    if not lines:
        if track is None or not track.deck_mass_includes_track:
            return 0.0, 0.0
        return track.mass_per_metre, 0.0
    if len(lines) == 1:
        y, t = lines[0]
        return (t.mass_per_metre, t.mass_per_metre * y * y) if t.deck_mass_includes_track else (0.0, 0.0)
    m = sum(t.mass_per_metre for _, t in lines if t.deck_mass_includes_track)
    ip = sum(t.mass_per_metre * y * y for y, t in lines if t.deck_mass_includes_track)
    return float(m), float(ip)
