"""What to compute: integrator, time step, speeds and output points."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

__all__ = ["OutputPoint", "Analysis", "speed_range"]


def speed_range(start: float, stop: float, step: float) -> tuple[float, ...]:
    """Speeds from ``start`` to ``stop`` inclusive every ``step`` (same unit in and out).

    The end point is kept when ``stop - start`` is a multiple of ``step`` up to rounding.
    """
    if not (step > 0):
        raise ValueError(f"speed step must be > 0, got {step}")
    if not (stop >= start):
        raise ValueError(f"speed stop ({stop}) must not be below start ({start})")
    n = int(math.floor((stop - start) / step + 1e-9))
    return tuple(round(start + i * step, 10) for i in range(n + 1))


@dataclass(frozen=True)
class OutputPoint:
    """A point where histories are recorded.

    Attributes
    ----------
    name : str
        Label used in result files.
    x : float
        Position from the left end of the bridge [m].
    layer : str
        Which structural layer: ``"deck"``; with a track also ``"rail"``, and
        ``"sleeper"`` (Models II, III), ``"ballast"`` (Model III).
    """

    name: str
    x: float
    layer: Literal["deck", "rail", "sleeper", "ballast"] = "deck"


@dataclass(frozen=True)
class Analysis:
    """Time integration and speed sweep settings.

    Attributes
    ----------
    integrator : str
        Registry name, e.g. ``"newmark"``.
    integrator_parameters : dict
        Scheme parameters by name (``beta``, ``gamma``, ``theta``, ``alpha``, ``rho_inf``).
    dt : float
        Time step [s].
    speeds_kmh : tuple of float
        Train speeds [km/h], strictly increasing.
    free_vibration : float
        Time simulated after the last axle leaves the bridge [s].
    cutoff_frequency : float or None
        Frequency cut-off for the filtered deck acceleration [Hz]; ``None`` = EN 1990 A2
        rule max(30 Hz, 1.5 f1, f3).
    """

    integrator: str = "newmark"
    integrator_parameters: dict = field(default_factory=dict)
    dt: float = 0.001
    speeds_kmh: tuple[float, ...] = (140.0,)
    free_vibration: float = 1.0
    cutoff_frequency: float | None = None

    def __post_init__(self):
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt must be > 0 s, got {self.dt}")
        sp = np.asarray(self.speeds_kmh, dtype=float)
        if sp.size == 0 or np.any(~np.isfinite(sp)) or np.any(sp <= 0):
            raise ValueError(f"speeds must be positive, got {self.speeds_kmh}")
        if np.any(np.diff(sp) <= 0):
            raise ValueError(f"speeds must be strictly increasing, got {self.speeds_kmh}")
        if not (math.isfinite(self.free_vibration) and self.free_vibration >= 0):
            raise ValueError(f"free_vibration must be >= 0 s, got {self.free_vibration}")
        if self.cutoff_frequency is not None and not (self.cutoff_frequency > 0):
            raise ValueError(f"cutoff_frequency must be > 0 Hz, got {self.cutoff_frequency}")
