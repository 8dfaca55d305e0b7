"""Vehicle data of the sprung-mass (2-DOF per axle) interaction model.

Each axle carries a wheel (unsprung) mass ``M_w`` in contact with the rail and a sprung mass
``M_v`` (a share of the car body and bogie) on the primary suspension, a spring ``k_v`` and a
dashpot ``c_v`` in parallel (reference study, equations (1)-(2), after Biggs 1964). The static
contact force of an axle is its weight ``(M_w + M_v) g``. Vertical displacements are positive
downward and measured from the static equilibrium (the package's sign convention, see
:mod:`railbridge.model.train`); this module only holds and checks the data.

Axles are in the order of :class:`~railbridge.model.train.Train` (axle 1 leading).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import FieldError

__all__ = ["Vehicles", "GRAVITY"]

#: Acceleration of gravity [m/s^2], the value used for the train data (reference trains.md).
GRAVITY = 9.81

_FIELDS = (  # name, unit, what
    ("wheel_mass", "kg", "wheel (unsprung) mass"),
    ("sprung_mass", "kg", "sprung mass"),
    ("stiffness", "N/m", "primary suspension stiffness"),
    ("damping", "N s/m", "primary suspension damping"),
)


def _frozen_f64(values, what: str) -> np.ndarray:
    try:
        a = np.array(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be numeric: {exc}") from None
    if a.ndim != 1:
        raise ValueError(f"{what} must be a 1-D array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        i = int(np.argmax(~np.isfinite(a)))
        raise ValueError(f"{what} must be finite, got {what}[{i}] = {a[i]!r}")
    a.setflags(write=False)
    return a


def _factor(value, key: str, *, zero_ok: bool = False) -> float:
    what = f"{key} factor"  # a FieldError at the key of [train.vehicle_scale]
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise FieldError(key, f"{what} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value < 0 or (value == 0 and not zero_ok):
        raise FieldError(key, f"{what} must be {'>= 0' if zero_ok else '> 0'}, got {value!r}")
    return value


@dataclass(frozen=True, eq=False)
class Vehicles:
    """Per-axle data of the sprung-mass vehicle model.

    Parameters
    ----------
    wheel_mass : float64 (n_axles,)
        Wheel (unsprung) mass ``M_w`` in contact with the rail [kg], >= 0.
    sprung_mass : float64 (n_axles,)
        Sprung mass ``M_v`` on the primary suspension [kg], >= 0; ``M_w + M_v > 0`` on every
        axle.
    stiffness : float64 (n_axles,)
        Primary suspension stiffness ``k_v`` [N/m]: > 0 where ``M_v > 0``, >= 0 otherwise.
    damping : float64 (n_axles,)
        Primary suspension damping ``c_v`` [N s/m], >= 0.
    estimate : str, optional
        Non-empty when the data are estimates rather than published values: a one-line label
        (no line break) that every report using the data must print.
    scale : tuple of 3 floats, optional
        Cumulative factors that :meth:`scaled` applied to (wheel_mass, stiffness, damping);
        ``(1.0, 1.0, 1.0)`` for data as given.

    Notes
    -----
    The arrays are stored as read-only float64 copies. Two instances compare equal when all
    fields, including the arrays, are equal.
    """

    wheel_mass: np.ndarray
    sprung_mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    estimate: str = ""
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        arrays = {}
        for name, unit, _ in _FIELDS:
            a = _frozen_f64(getattr(self, name), f"Vehicles.{name}")
            if np.any(a < 0):
                i = int(np.argmax(a < 0))
                raise ValueError(f"Vehicles.{name}[{i}] must be >= 0 {unit}, got {a[i]!r}")
            arrays[name] = a
        n = arrays["wheel_mass"].size
        if n == 0:
            raise ValueError("Vehicles needs at least one axle (wheel_mass is empty)")
        for name, _, _ in _FIELDS[1:]:
            if arrays[name].size != n:
                raise ValueError(
                    f"Vehicles.wheel_mass and Vehicles.{name} must have the same length, "
                    f"got {n} and {arrays[name].size}"
                )
        mw, mv, kv = arrays["wheel_mass"], arrays["sprung_mass"], arrays["stiffness"]
        if np.any(mw + mv <= 0):
            i = int(np.argmax(mw + mv <= 0))
            raise ValueError(
                f"Vehicles.wheel_mass[{i}] + Vehicles.sprung_mass[{i}] must be > 0 kg "
                f"(an axle needs a mass), got 0"
            )
        bad = (mv > 0) & (kv <= 0)
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ValueError(
                f"Vehicles.stiffness[{i}] must be > 0 N/m where the sprung mass is > 0 "
                f"(sprung_mass[{i}] = {mv[i]:g} kg), got {kv[i]!r}"
            )
        if not isinstance(self.estimate, str) or "\n" in self.estimate or "\r" in self.estimate:
            raise ValueError(f"Vehicles.estimate must be a one-line string, got {self.estimate!r}")
        try:
            scale = tuple(self.scale)
        except TypeError:
            raise ValueError(f"Vehicles.scale must be 3 factors, got {self.scale!r}") from None
        if len(scale) != 3:
            raise ValueError(f"Vehicles.scale must be 3 factors (wheel_mass, stiffness, damping), got {scale!r}")
        scale = (
            _factor(scale[0], "Vehicles.scale[0] (wheel_mass)"),
            _factor(scale[1], "Vehicles.scale[1] (stiffness)"),
            _factor(scale[2], "Vehicles.scale[2] (damping)", zero_ok=True),
        )
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        object.__setattr__(self, "estimate", self.estimate.strip())
        object.__setattr__(self, "scale", scale)

    @property
    def n_axles(self) -> int:
        """Number of axles."""
        return int(self.wheel_mass.size)

    @property
    def total_mass(self) -> np.ndarray:
        """``M_w + M_v`` per axle [kg], float64 (n_axles,)."""
        return self.wheel_mass + self.sprung_mass

    @property
    def weights(self) -> np.ndarray:
        """Static axle loads ``(M_w + M_v) g`` [N], float64 (n_axles,)."""
        return self.total_mass * GRAVITY

    @property
    def suspension_frequency_hz(self) -> np.ndarray:
        """Natural frequency of the sprung mass on the primary suspension with the wheel held,
        ``sqrt(k_v / M_v) / (2 pi)`` [Hz], float64 (n_axles,); nan where ``M_v = 0``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.sqrt(self.stiffness / self.sprung_mass) / (2 * np.pi)
        return np.where(self.sprung_mass > 0, f, np.nan)

    @property
    def damping_ratio(self) -> np.ndarray:
        """Damping ratio of the primary suspension, ``c_v / (2 sqrt(k_v M_v))`` [-],
        float64 (n_axles,); nan where ``M_v = 0``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            z = self.damping / (2 * np.sqrt(self.stiffness * self.sprung_mass))
        return np.where(self.sprung_mass > 0, z, np.nan)

    def scaled(self, *, wheel_mass: float = 1.0, stiffness: float = 1.0, damping: float = 1.0) -> "Vehicles":
        """The same vehicles with ``M_w``, ``k_v`` and ``c_v`` multiplied by factors, for
        sensitivity studies of estimated data.

        Each axle keeps its total mass (so its weight and static load): the sprung mass
        becomes ``M_w + M_v - wheel_mass * M_w``.

        Parameters
        ----------
        wheel_mass : float, default 1.0
            Factor on ``M_w``, > 0; it must leave ``M_v >= 0`` on every axle.
        stiffness : float, default 1.0
            Factor on ``k_v``, > 0.
        damping : float, default 1.0
            Factor on ``c_v``, >= 0.

        Returns
        -------
        Vehicles
            New data; ``scale`` holds the cumulative factors, ``estimate`` is kept.

        Raises
        ------
        ValueError
            A factor out of range, or a wheel-mass factor that makes a sprung mass negative.
        """
        fw = _factor(wheel_mass, "wheel_mass")
        fk = _factor(stiffness, "stiffness")
        fc = _factor(damping, "damping", zero_ok=True)
        total = self.total_mass
        mw = self.wheel_mass * fw
        mv = total - mw
        # a tolerance of 1e-12 of the axle mass on M_v >= 0 absorbs the rounding of total - mw
        tol = 1e-12 * total
        if np.any(mv < -tol):
            i = int(np.argmax(mv < -tol))
            raise FieldError(
                "wheel_mass",
                f"wheel_mass factor {fw:g} makes the sprung mass of axle {i} negative: "
                f"{fw:g} x {self.wheel_mass[i]:g} kg > wheel_mass + sprung_mass = {total[i]:g} kg "
                f"(the factor keeps each axle's total mass); the largest factor allowed is "
                f"{float(np.min(total[self.wheel_mass > 0] / self.wheel_mass[self.wheel_mass > 0])):g}"
            )
        mv = np.maximum(mv, 0.0)
        s = self.scale
        return Vehicles(
            wheel_mass=mw,
            sprung_mass=mv,
            stiffness=self.stiffness * fk,
            damping=self.damping * fc,
            estimate=self.estimate,
            scale=(s[0] * fw, s[1] * fk, s[2] * fc),
        )

    def axle_types(self) -> list[tuple[np.ndarray, tuple[float, float, float, float]]]:
        """Distinct axle types in order of first appearance.

        Returns
        -------
        list of (indices, (M_w, M_v, k_v, c_v))
            For each type, the 0-based indices (int array) of its axles and its values
            [kg, kg, N/m, N s/m].
        """
        rows = np.column_stack([self.wheel_mass, self.sprung_mass, self.stiffness, self.damping])
        types: dict[tuple[float, float, float, float], list[int]] = {}
        for i, row in enumerate(rows):
            types.setdefault((float(row[0]), float(row[1]), float(row[2]), float(row[3])), []).append(i)
        return [(np.array(idx), key) for key, idx in types.items()]

    def describe(self) -> str:
        """A short multi-line summary for display: one line per distinct axle type, then the
        scale factors (when not 1) and the estimate label (when present).

        Returns
        -------
        str
        """
        types = self.axle_types()
        f = self.suspension_frequency_hz
        z = self.damping_ratio
        lines = [f"sprung-mass vehicles: {self.n_axles} axles, {len(types)} axle type{'s' * (len(types) != 1)}"]
        for idx, (mw, mv, kv, cv) in types:
            i = int(idx[0])
            susp = (
                f"f_susp = {f[i]:.2f} Hz, zeta = {100 * z[i]:.1f} %"
                if mv > 0
                else "no sprung mass"
            )
            lines.append(
                f"  {idx.size} axle{'s' * (idx.size != 1)} (first: axle {i + 1}): "
                f"Mw = {mw:g} kg, Mv = {mv:g} kg, kv = {kv:.4g} N/m, cv = {cv:.4g} N s/m, {susp}"
            )
        if self.scale != (1.0, 1.0, 1.0):
            w, k, c = self.scale
            lines.append(f"  scaled: wheel_mass x {w:g}, stiffness x {k:g}, damping x {c:g} (total mass kept)")
        if self.estimate:
            lines.append(f"  estimate: {self.estimate}")
        return "\n".join(lines)

    def __eq__(self, other):
        if not isinstance(other, Vehicles):
            return NotImplemented
        return (
            self.estimate == other.estimate
            and self.scale == other.scale
            and all(np.array_equal(getattr(self, n), getattr(other, n)) for n, _, _ in _FIELDS)
        )

    def __hash__(self):
        return hash((self.estimate, self.scale, *(getattr(self, n).tobytes() for n, _, _ in _FIELDS)))
