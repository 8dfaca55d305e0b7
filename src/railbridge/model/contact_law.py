"""The wheel-rail contact law of vehicles in contact: rigid (a unilateral constraint) or a
non-linear Hertz spring.

Hertz (``../shared/reference/vehicles.md``, Zhai's formulation): a wheel pressed into the rail
by ``delta`` > 0 carries ``F = (delta / G)^(3/2)``, nothing in tension, with
``G = 4.57e-8 R^(-0.149)`` m/N^(2/3) for a worn-profile wheel of radius ``R`` [m].  The plane
model carries an axle's two wheels as one contact: in parallel, ``F_axle = 2 (delta / G)^(3/2)
= (delta / G_axle)^(3/2)`` with ``G_axle = G / 2^(2/3)``.  Linearised about the static axle
load ``P``, ``k_H = (3/2) P^(1/3) / G_axle`` (about 3e9 N/m an axle at 150 kN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import FieldError

__all__ = ["HertzContact", "CONTACT_LAWS", "DEFAULT_WHEEL_RADIUS"]

#: Contact laws of the case-file format (``[train] contact``).
CONTACT_LAWS = ("rigid", "hertz")
#: Wheel radius [m] of high-speed wheels (vehicles.md: 0.43-0.46 m).
DEFAULT_WHEEL_RADIUS = 0.46


@dataclass(frozen=True)
class HertzContact:
    """Non-linear Hertz wheel-rail springs (module docstring).

    Parameters
    ----------
    wheel_radius : float, default 0.46
        Rolling radius of the wheels [m], 0.2-0.8 m.
    """

    wheel_radius: float = DEFAULT_WHEEL_RADIUS

    def __post_init__(self):
        r = self.wheel_radius
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r) or not 0.2 <= r <= 0.8:
            raise FieldError("wheel_radius", f"wheel_radius must be a wheel's radius in m, between 0.2 and 0.8, got {r!r}")
        object.__setattr__(self, "wheel_radius", float(r))

    @property
    def wheel_constant(self) -> float:
        """``G`` of one wheel [m/N^(2/3)]."""
        return 4.57e-8 * self.wheel_radius ** -0.149

    @property
    def axle_constant(self) -> float:
        """``G_axle = G / 2^(2/3)`` [m/N^(2/3)]: an axle's two wheels in parallel."""
        return self.wheel_constant / 2.0 ** (2.0 / 3.0)

    def static_compression(self, loads: np.ndarray) -> np.ndarray:
        """Compression [m] under static axle loads [N]: ``G_axle P^(2/3)``."""
        return self.axle_constant * np.asarray(loads, dtype=float) ** (2.0 / 3.0)

    def stiffness(self, loads: np.ndarray) -> np.ndarray:
        """Linearised stiffness [N/m] about static axle loads [N]: ``(3/2) P^(1/3) / G_axle``."""
        return 1.5 * np.asarray(loads, dtype=float) ** (1.0 / 3.0) / self.axle_constant
