"""Trains as sets of axle loads (optionally with sprung-mass vehicle data), and the static
Load Model 71 pattern.

Coordinates: an axle's offset is its distance [m] *behind* the leading axle, so the first
offset is 0 and offsets do not decrease; the train runs in +x with axle 1 first (the sign
convention of the whole package: x along the track in the direction of travel, loads positive
downward). Loads are static axle loads [N].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .cars import Cars
from .vehicles import GRAVITY, Vehicles

__all__ = ["Train", "LoadModel71", "LM71_ALPHAS", "LOAD_WEIGHT_RTOL"]

#: Relative tolerance between an axle load and its vehicle weight (M_w + M_v) g: loads are
#: published in round kN while masses are given in kg, so 1e-3 (0.2 kN on 200 kN) accepts
#: rounding and refuses a wrong mass.
LOAD_WEIGHT_RTOL = 1e-3


def _frozen_f64(values, what: str) -> np.ndarray:
    try:
        a = np.array(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be numeric: {exc}") from None
    if a.ndim != 1:
        raise ValueError(f"{what} must be a 1-D array, got shape {a.shape}")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Train:
    """A train described by its axle loads (moving-load model), optionally with the per-axle
    vehicle data of the sprung-mass model.

    Parameters
    ----------
    name : str
        Name of the train, e.g. ``"ICE2"`` or ``"HSLM-A1"``.
    offsets : float64 (n_axles,)
        Distance of each axle behind the leading axle [m]; the first is 0 and they do not
        decrease.
    loads : float64 (n_axles,)
        Static axle loads [N], all > 0.
    source : str, optional
        Where the data come from (code, clause, transcription).
    description : str, optional
        Free text.
    vehicles : Vehicles or None, optional
        Per-axle wheel mass, sprung mass and primary suspension, in the order of ``offsets``;
        ``None`` for a moving-load-only train. Each load must equal the axle's weight
        ``(M_w + M_v) g`` to a relative ``LOAD_WEIGHT_RTOL`` (1e-3).
    cars : Cars or None, optional
        Planar multibody cars (:mod:`railbridge.model.cars`) for ``model = "multibody"``;
        their wheelsets must be the axles (positions to 1e-6 m) and their static axle loads
        the loads (to ``LOAD_WEIGHT_RTOL``).

    Notes
    -----
    The arrays are stored as read-only float64 copies. Two trains compare equal when all
    fields, including the arrays and the vehicle data, are equal.
    """

    name: str
    offsets: np.ndarray
    loads: np.ndarray
    source: str = ""
    description: str = ""
    vehicles: Vehicles | None = None
    cars: Cars | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError("Train.name must be a non-empty string")
        for field_name in ("source", "description"):
            if not isinstance(getattr(self, field_name), str):
                raise ValueError(f"Train.{field_name} must be a string")
        offsets = _frozen_f64(self.offsets, "Train.offsets")
        loads = _frozen_f64(self.loads, "Train.loads")
        if offsets.size == 0:
            raise ValueError("a train needs at least one axle (offsets is empty)")
        if offsets.shape != loads.shape:
            raise ValueError(
                f"Train.offsets and Train.loads must have the same length, "
                f"got {offsets.size} and {loads.size}"
            )
        if not np.all(np.isfinite(offsets)):
            raise ValueError("Train.offsets must be finite")
        if not np.all(np.isfinite(loads)):
            raise ValueError("Train.loads must be finite")
        if offsets[0] != 0.0:
            raise ValueError(
                f"Train.offsets[0] must be 0 (offsets are measured behind the leading axle), "
                f"got {offsets[0]!r}"
            )
        steps = np.diff(offsets)
        if np.any(steps < 0):
            i = int(np.argmax(steps < 0)) + 1
            raise ValueError(
                f"Train.offsets must not decrease: offsets[{i}] = {offsets[i]!r} < "
                f"offsets[{i - 1}] = {offsets[i - 1]!r}"
            )
        if np.any(loads <= 0):
            i = int(np.argmax(loads <= 0))
            raise ValueError(f"Train.loads must be > 0 N, got loads[{i}] = {loads[i]!r}")
        if self.vehicles is not None:
            _check_vehicles(self.vehicles, loads)
        if self.cars is not None:
            _check_cars(self.cars, offsets, loads)
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "loads", loads)

    @property
    def n_axles(self) -> int:
        """Number of axles."""
        return int(self.offsets.size)

    def require_vehicles(self) -> Vehicles:
        """:attr:`vehicles`, for a train model that needs them (a case refuses such a model for
        a train without them); ValueError naming the train when there are none."""
        if self.vehicles is None:
            raise ValueError(f"train {self.name!r} has no vehicle data (sprung masses per axle)")
        return self.vehicles

    def require_cars(self) -> Cars:
        """:attr:`cars`, for a train model that needs them (a case refuses such a model for a
        train without them); ValueError naming the train when there are none."""
        if self.cars is None:
            raise ValueError(f"train {self.name!r} has no car data (multibody cars)")
        return self.cars

    @property
    def length(self) -> float:
        """Distance from the first to the last axle [m]."""
        return float(self.offsets[-1])

    @property
    def total_load(self) -> float:
        """Sum of the axle loads [N]."""
        return float(self.loads.sum())

    def with_vehicles(self, vehicles: Vehicles | None) -> "Train":
        """The same train with other vehicle data (``None``: moving loads only).

        Raises
        ------
        ValueError
            Wrong number of axles, or weights that do not match the loads.
        """
        return replace(self, vehicles=vehicles)

    def __eq__(self, other):
        if not isinstance(other, Train):
            return NotImplemented
        return (
            self.name == other.name
            and self.source == other.source
            and self.description == other.description
            and np.array_equal(self.offsets, other.offsets)
            and np.array_equal(self.loads, other.loads)
            and self.vehicles == other.vehicles
            and self.cars == other.cars
        )

    def __hash__(self):
        return hash((self.name, self.offsets.tobytes(), self.loads.tobytes()))


def _check_vehicles(vehicles: Vehicles, loads: np.ndarray) -> None:
    if not isinstance(vehicles, Vehicles):
        raise ValueError(f"Train.vehicles must be a Vehicles instance or None, got {type(vehicles).__name__}")
    if vehicles.n_axles != loads.size:
        raise ValueError(
            f"Train.vehicles has {vehicles.n_axles} axles but the train has {loads.size} loads"
        )
    weights = vehicles.weights
    rel = np.abs(loads - weights) / weights
    if np.any(rel > LOAD_WEIGHT_RTOL):
        i = int(np.argmax(rel > LOAD_WEIGHT_RTOL))
        raise ValueError(
            f"Train.loads[{i}] = {loads[i]:.6g} N does not agree with the vehicle weight "
            f"(wheel_mass + sprung_mass) g = ({vehicles.wheel_mass[i]:g} + "
            f"{vehicles.sprung_mass[i]:g}) kg x {GRAVITY} m/s^2 = {weights[i]:.6g} N "
            f"(relative difference {rel[i]:.2g} > {LOAD_WEIGHT_RTOL:g})"
        )


def _check_cars(cars: Cars, offsets: np.ndarray, loads: np.ndarray) -> None:
    if not isinstance(cars, Cars):
        raise ValueError(f"Train.cars must be a Cars instance or None, got {type(cars).__name__}")
    if cars.n_axles != offsets.size:
        raise ValueError(f"Train.cars has {cars.n_axles} wheelsets but the train has {offsets.size} axles")
    off = np.abs(cars.axle_offsets - offsets)
    if np.any(off > 1e-6):
        i = int(np.argmax(off > 1e-6))
        raise ValueError(
            f"wheelset {i + 1} of Train.cars is at {cars.axle_offsets[i]:.6g} m but axle {i + 1} of the train "
            f"at {offsets[i]:.6g} m"
        )
    p = cars.static_loads()
    rel = np.abs(loads - p) / p
    if np.any(rel > LOAD_WEIGHT_RTOL):
        i = int(np.argmax(rel > LOAD_WEIGHT_RTOL))
        raise ValueError(
            f"Train.loads[{i}] = {loads[i]:.6g} N does not agree with the static axle load of the cars, "
            f"{p[i]:.6g} N (relative difference {rel[i]:.2g} > {LOAD_WEIGHT_RTOL:g})"
        )


#: Classification factors alpha allowed by EN 1991-2, 6.3.2(3).
LM71_ALPHAS: tuple[float, ...] = (0.75, 0.83, 0.91, 1.00, 1.10, 1.21, 1.33, 1.46)

_LM71_POINT_LOAD = 250e3  # N, characteristic value of each of the four point loads
_LM71_OFFSETS = (0.0, 1.6, 3.2, 4.8)  # m, point loads relative to the first (1.6 m spacing)
_LM71_DISTRIBUTED = 80e3  # N/m, characteristic distributed load outside the 6.4 m zone
_LM71_ZONE = 6.4  # m, zone of the point loads (0.8 m + 3 x 1.6 m + 0.8 m)
_LM71_EDGE = 0.8  # m, from the zone's ends to the outer point loads


@dataclass(frozen=True)
class LoadModel71:
    """EN 1991-2 Load Model 71 (6.3.2) as a static pattern, multiplied by alpha.

    Four point loads of 250 kN at 1.6 m spacing occupy a 6.4 m zone (0.8 m before the first
    to 0.8 m after the last point load); 80 kN/m acts on the track outside that zone, on
    both sides, wherever it is unfavourable. The pattern carries no position on a bridge:
    placing it most unfavourably belongs to the analysis.

    Parameters
    ----------
    alpha : float, default 1.0
        Classification factor, one of 0.75, 0.83, 0.91, 1.00, 1.10, 1.21, 1.33, 1.46.

    Attributes
    ----------
    point_loads : float64 (4,)
        The four point loads [N], already multiplied by alpha.
    point_offsets : float64 (4,)
        Positions of the point loads relative to the first one [m]: ``[0, 1.6, 3.2, 4.8]``.
    distributed_load : float
        Distributed load outside the zone [N/m], already multiplied by alpha.
    zone_length : float
        Length of the zone without distributed load, centred on the point loads [m] (6.4).
    zone_start, zone_end : float
        Ends of that zone relative to the first point load [m] (-0.8 and 5.6).
    """

    alpha: float = 1.0

    def __post_init__(self):
        try:
            alpha = float(self.alpha)
        except (TypeError, ValueError):
            raise ValueError(f"LM71 alpha must be a number, got {self.alpha!r}") from None
        match = [a for a in LM71_ALPHAS if math.isclose(alpha, a, rel_tol=0, abs_tol=1e-9)]
        if not match:
            allowed = ", ".join(f"{a:.2f}" for a in LM71_ALPHAS)
            raise ValueError(
                f"LM71 classification factor alpha must be one of {allowed} "
                f"(EN 1991-2, 6.3.2(3)), got {self.alpha!r}"
            )
        object.__setattr__(self, "alpha", match[0])

    @property
    def point_loads(self) -> np.ndarray:
        """The four point loads [N], float64 (4,), multiplied by alpha."""
        return np.full(4, self.alpha * _LM71_POINT_LOAD)

    @property
    def point_offsets(self) -> np.ndarray:
        """Point-load positions relative to the first [m], float64 (4,)."""
        return np.array(_LM71_OFFSETS)

    @property
    def distributed_load(self) -> float:
        """Distributed load outside the 6.4 m zone [N/m], multiplied by alpha."""
        return self.alpha * _LM71_DISTRIBUTED

    @property
    def zone_length(self) -> float:
        """Length of the point-load zone [m] (6.4)."""
        return _LM71_ZONE

    @property
    def zone_start(self) -> float:
        """Start of the point-load zone relative to the first point load [m] (-0.8)."""
        return -_LM71_EDGE

    @property
    def zone_end(self) -> float:
        """End of the point-load zone relative to the first point load [m] (5.6)."""
        return _LM71_OFFSETS[-1] + _LM71_EDGE
