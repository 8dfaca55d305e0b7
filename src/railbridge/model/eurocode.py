"""Formulas and limits of EN 1990 Annex A2 and EN 1991-2 that the model itself needs.

Source: ../shared/reference/eurocode.md (values tagged [M] there are standard values widely
reproduced; re-check against the standard's text where one is at hand).
"""

from __future__ import annotations

__all__ = [
    "BRIDGE_TYPES",
    "code_damping_ratio",
    "acceleration_cutoff",
    "ACCELERATION_LIMIT_BALLASTED",
    "ACCELERATION_LIMIT_DIRECT_FASTENING",
    "COMFORT_LIMITS",
    "comfort_level",
]

BRIDGE_TYPES: tuple[str, ...] = ("steel-composite", "prestressed-concrete", "reinforced-concrete", "filler-beam")

#: EN 1990 A2.4.4.2.1: peak deck acceleration limits [m/s^2].
ACCELERATION_LIMIT_BALLASTED = 3.5
ACCELERATION_LIMIT_DIRECT_FASTENING = 5.0


def code_damping_ratio(bridge_type: str, span: float) -> float:
    """Lower-limit damping ratio of EN 1991-2 Table 6.6 [-] (a fraction, not per cent).

    Parameters
    ----------
    bridge_type : str
        One of :data:`BRIDGE_TYPES` (filler-beam and reinforced concrete share a row).
    span : float
        Span length L [m].
    """
    short = max(20.0 - span, 0.0)
    if bridge_type == "steel-composite":
        pct = 0.5 + 0.125 * short
    elif bridge_type == "prestressed-concrete":
        pct = 1.0 + 0.07 * short
    elif bridge_type in ("reinforced-concrete", "filler-beam"):
        pct = 1.5 + 0.07 * short
    else:
        raise ValueError(f"unknown bridge type {bridge_type!r}; expected one of {', '.join(BRIDGE_TYPES)}")
    return pct / 100.0


def acceleration_cutoff(f1: float, f3: float) -> float:
    """EN 1990 A2.4.4.2.1 frequency cut-off for deck accelerations [Hz].

    The greatest of 30 Hz, 1.5 times the first frequency and the third mode's frequency.
    """
    return max(30.0, 1.5 * f1, f3)


#: EN 1990 A2.4.4.3.1, Table A2.9: level of comfort and the recommended limit of the vertical
#: car-body acceleration b_v [m/s^2] (eurocode.md [M]); the vehicles' results report their
#: level, the design check verifies one.
COMFORT_LIMITS: dict[str, float] = {"very good": 1.0, "good": 1.3, "acceptable": 2.0}


def comfort_level(b_v: float) -> str:
    """The best level of comfort of EN 1990 A2.4.4.3, Table A2.9, that a car-body acceleration
    ``b_v`` [m/s^2] meets: "very good" (<= 1.0), "good" (<= 1.3), "acceptable" (<= 2.0), else
    "not acceptable"."""
    for level, limit in COMFORT_LIMITS.items():
        if abs(b_v) <= limit:
            return level
    return "not acceptable"
