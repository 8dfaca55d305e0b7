"""The bridge deck as the user describes it: spans, section, supports and damping.

All quantities in SI units.  The deck is a plane Euler-Bernoulli beam over ``len(spans)``
spans: simply supported for one span, continuous over the intermediate supports for
several.  Each support is rigid or an elastic vertical spring, and free to rotate (the
default), restrained by a rotational spring, or clamped.  Each span may have its own section
(E, I, mass), and lumped masses (end cross-girders, equipment) may sit anywhere on the deck.
The deck may overhang its end supports (cantilevers with free ends).

Geometry convention: x [m] runs along the deck from its left end, x = 0, to its right end,
x = :attr:`Bridge.length`.  Without overhangs the ends are the end supports (as before
overhangs existed, so such cases keep their numbers); with a left overhang ``a`` the first
support is at x = a.  Trains enter at x = 0, the deck's left end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import FieldError
from .eurocode import BRIDGE_TYPES, code_damping_ratio

__all__ = [
    "BRIDGE_TYPES",
    "MAX_OVERHANG_RATIO",
    "RayleighDamping",
    "RatioDamping",
    "Bridge",
    "code_damping_ratio",
]



@dataclass(frozen=True)
class RayleighDamping:
    """``C = alpha M + beta K``.

    Attributes
    ----------
    alpha : float
        Mass-proportional coefficient [1/s].
    beta : float
        Stiffness-proportional coefficient [s].
    """

    alpha: float
    beta: float

    def __post_init__(self):
        if not (math.isfinite(self.alpha) and self.alpha >= 0):
            raise FieldError("alpha", f"Rayleigh alpha must be a finite number >= 0 1/s, got {self.alpha}")
        if not (math.isfinite(self.beta) and self.beta >= 0):
            raise FieldError("beta", f"Rayleigh beta must be a finite number >= 0 s, got {self.beta}")

    def ratio_at(self, frequency_hz):
        """Damping ratio [-] this matrix gives a mode of ``frequency_hz`` [Hz]."""
        w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
        return self.alpha / (2 * w) + self.beta * w / 2


@dataclass(frozen=True)
class RatioDamping:
    """Rayleigh damping fitted to a damping ratio at two frequencies.

    Attributes
    ----------
    ratio : float
        Damping ratio [-], e.g. 0.01 for 1 %.
    frequencies : tuple of 2 floats or None
        ``(f_a, f_b)`` [Hz] where the ratio is matched exactly.  ``None``: the bridge's first
        frequency and the EN 1990 A2 cut-off frequency, so that every mode in the range the
        acceleration check looks at has at most ``ratio`` (the conservative side).
    source : str
        Where the ratio came from (e.g. "EN 1991-2 Table 6.6, prestressed-concrete, L = 23.5 m").
    """

    ratio: float
    frequencies: tuple[float, float] | None = None
    source: str = "user"

    def __post_init__(self):
        if not (math.isfinite(self.ratio) and self.ratio >= 0):
            raise FieldError("ratio", f"a damping ratio must be a finite number >= 0, got {self.ratio}")
        if self.ratio >= 1:
            # a ratio >= 1 is a critically damped or overdamped bridge, which does not vibrate
            raise FieldError(
                "ratio",
                f"a damping ratio is a fraction of critical damping (0.01 = 1 %; railway bridges have "
                f"0.5-4 %, EN 1991-2 Table 6.6) and must be <= 0.999, got {self.ratio:g}; did you mean "
                f"{self.ratio / 100:g}?",
            )
        if self.frequencies is not None:
            f = tuple(self.frequencies)
            if len(f) != 2 or not all(math.isfinite(v) and v > 0 for v in f) or f[0] == f[1]:
                raise FieldError("frequencies", f"expected two different frequencies [f_a, f_b] > 0 in Hz, got {list(f)}")

    def rayleigh(self, f_a: float, f_b: float) -> RayleighDamping:
        """Coefficients matching ``ratio`` at ``f_a`` and ``f_b`` [Hz]."""
        wa, wb = 2 * np.pi * f_a, 2 * np.pi * f_b
        return RayleighDamping(alpha=2 * self.ratio * wa * wb / (wa + wb), beta=2 * self.ratio / (wa + wb))


@dataclass(frozen=True)
class Bridge:
    """A beam deck over one or several spans.

    Attributes
    ----------
    spans : tuple of float
        Span lengths [m], left to right.
    E : float
        Young's modulus [Pa].
    I : float
        Second moment of area [m^4].
    mass : float
        Mass per unit length [kg/m] (deck plus superimposed dead load).
    damping : RayleighDamping or RatioDamping
        Structural damping of the deck.
    support_stiffness : tuple of (float or None)
        Vertical stiffness of each of the ``len(spans) + 1`` supports [N/m]; ``None`` = rigid.
    element_length : float or None
        Target element length [m]; ``None`` = chosen from the shortest wavelength of interest.
    bridge_type : str or None
        EN 1991-2 Table 6.6 category, if given (used for default damping and reports).
    A : float or None
        Cross-section area [m^2] for the deck's axial stiffness E A (needed only when the
        track's longitudinal springs load the deck axially); default mass / 2500 kg/m^3.
    span_factors : tuple of (float, float, float)
        Per span, the factors on ``E``, ``I`` and ``mass`` of its section; empty: every span
        has the section ``E``, ``I``, ``mass``.  (The case file takes per-span values and makes
        ``E``, ``I``, ``mass`` those of the longest span, so closed-form estimates on the
        longest span stay right; a change of ``mass`` by ``dataclasses.replace`` scales the
        whole deck.)
    support_rotation : tuple of (float or None)
        Rotational stiffness of each support [N m/rad]: ``None`` free (pinned, the default),
        ``math.inf`` clamped.
    point_masses : tuple of (float, float)
        Lumped masses ``(x [m], mass [kg])`` on the deck, 0 <= x <= length (a mesh node is
        put at each).
    overhangs : tuple of (float, float)
        Lengths [m] by which the deck runs on beyond its left and its right end support, each
        ending free (no support); ``(0, 0)``, the default: the deck ends at its end supports.
        An overhang has the section of the end span it continues, and is at most as long as
        that span (:meth:`__post_init__`).
    """

    spans: tuple[float, ...]
    E: float
    I: float
    mass: float
    damping: RayleighDamping | RatioDamping
    support_stiffness: tuple[float | None, ...] = ()
    element_length: float | None = None
    bridge_type: str | None = None
    A: float | None = None
    span_factors: tuple[tuple[float, float, float], ...] = ()
    support_rotation: tuple[float | None, ...] = ()
    point_masses: tuple[tuple[float, float], ...] = ()
    overhangs: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        spans = tuple(float(s) for s in self.spans)
        object.__setattr__(self, "spans", spans)
        if not spans or any(not (math.isfinite(s) and s > 0) for s in spans):
            raise FieldError("spans", f"spans must be positive lengths in m, got {self.spans}")
        object.__setattr__(self, "overhangs", _check_overhangs(self.overhangs, spans))
        for name in ("E", "I", "mass"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise FieldError(name, f"{name} must be a finite number > 0, got {v}")
        sup = tuple(self.support_stiffness) or (None,) * (len(spans) + 1)
        if len(sup) != len(spans) + 1:
            raise FieldError("support_stiffness", f"support_stiffness needs {len(spans) + 1} values (one per "
                                                  f"support), got {len(sup)}")
        for i, k in enumerate(sup):
            if k is not None and not (math.isfinite(k) and k > 0):
                raise FieldError(f"support_stiffness[{i}]", f'expected "rigid" or a stiffness > 0 in N/m, got {k!r}')
        object.__setattr__(self, "support_stiffness", sup)
        if self.element_length is not None and not (self.element_length > 0):
            raise FieldError("element_length", f"element_length must be > 0 m, got {self.element_length}")
        if self.A is not None and not (math.isfinite(self.A) and self.A > 0):
            raise FieldError("A", f"A must be > 0 m^2, got {self.A}")
        if self.bridge_type is not None and self.bridge_type not in BRIDGE_TYPES:
            raise FieldError("bridge_type", f"unknown bridge type {self.bridge_type!r}; expected one of {', '.join(BRIDGE_TYPES)}")
        factors = tuple(tuple(float(v) for v in f) for f in self.span_factors)
        if factors and (len(factors) != len(spans) or any(len(f) != 3 for f in factors)):
            raise ValueError(f"span_factors needs one (E, I, mass) triple per span ({len(spans)}), got {self.span_factors!r}")
        if any(not (math.isfinite(v) and v > 0) for f in factors for v in f):
            raise ValueError(f"span_factors must be > 0, got {self.span_factors!r}")
        if factors and all(f == (1.0, 1.0, 1.0) for f in factors):
            factors = ()  # uniform: the same bridge as without
        object.__setattr__(self, "span_factors", factors)
        rot = tuple(self.support_rotation) or (None,) * (len(spans) + 1)
        if len(rot) != len(spans) + 1:
            raise FieldError("support_rotational_stiffness", f"support_rotation needs {len(spans) + 1} values (one per "
                                                             f"support), got {len(rot)}")
        for i, k in enumerate(rot):
            if k is not None and not (k > 0):
                raise FieldError(f"support_rotational_stiffness[{i}]", f'expected "free", "clamped" or a rotational '
                                                                       f'stiffness > 0 in N m/rad, got {k!r}')
        if all(k is None for k in rot):
            rot = ()
        object.__setattr__(self, "support_rotation", rot)
        pm = tuple((float(x), float(m)) for x, m in self.point_masses)
        for i, (x, m) in enumerate(pm):  # the order given (the case file's [[bridge.point_mass]])
            if not (math.isfinite(x) and -1e-9 <= x <= self.length + 1e-9):
                raise FieldError(f"point_mass[{i}].x", f"x = {x:g} m is beyond the deck (0 to {self.length:g} m)")
            if not (math.isfinite(m) and m > 0):
                raise FieldError(f"point_mass[{i}].mass", f"a point mass must be > 0 kg, got {m!r}")
        object.__setattr__(self, "point_masses", tuple(sorted(pm)))

    @property
    def uniform(self) -> bool:
        """True when every span has the section ``E``, ``I``, ``mass``."""
        return not self.span_factors

    def _per_span(self, value: float, i: int) -> np.ndarray:
        if not self.span_factors:
            return np.full(len(self.spans), value)
        return value * np.array([f[i] for f in self.span_factors])

    @property
    def span_EI(self) -> np.ndarray:
        """Flexural stiffness of each span [N m^2], float64 (n_spans,)."""
        return self._per_span(self.E, 0) * self._per_span(self.I, 1)

    @property
    def span_mass(self) -> np.ndarray:
        """Mass per metre of each span [kg/m], float64 (n_spans,)."""
        return self._per_span(self.mass, 2)

    def span_index(self, x) -> np.ndarray:
        """Index of the span each ``x`` [m] lies on (int64, the shape of ``x``); an overhang
        counts as part of the end span it continues."""
        edges = self.support_positions
        return np.clip(np.searchsorted(edges, np.asarray(x, dtype=float), side="right") - 1, 0, len(self.spans) - 1)

    @property
    def rotation_stiffness(self) -> tuple[float | None, ...]:
        """Rotational stiffness of every support (``None`` free, ``inf`` clamped)."""
        return self.support_rotation or (None,) * (len(self.spans) + 1)

    @property
    def EI(self) -> float:
        """Flexural stiffness [N m^2]."""
        return self.E * self.I

    @property
    def length(self) -> float:
        """Length of the deck from end to end [m]: the spans plus the overhangs (without
        overhangs, the length between the end supports)."""
        a, b = self.overhangs
        return float(a + sum(self.spans) + b)  # 0 + s + 0 == s exactly: no overhangs, as before

    @property
    def has_overhangs(self) -> bool:
        """True when the deck runs on beyond an end support."""
        return self.overhangs != (0.0, 0.0)

    @property
    def left_end_moves(self) -> bool:
        """True when the deck's left end (x = 0, where loads enter) moves vertically: on an
        elastic left support, or at the free end of a left overhang."""
        return self.support_stiffness[0] is not None or self.overhangs[0] > 0.0

    @property
    def support_positions(self) -> np.ndarray:
        """x of every support [m], shape (n_spans + 1,): from the deck's left end, so shifted
        by the left overhang."""
        return self.overhangs[0] + np.concatenate([[0.0], np.cumsum(self.spans)])

    def simply_supported_frequency(self, n: int = 1, span: float | None = None) -> float:
        """Closed-form n-th frequency [Hz] of a simply supported span (the longest by default)."""
        L = max(self.spans) if span is None else span
        return n * n * math.pi / (2 * L * L) * math.sqrt(self.EI / self.mass)


#: Longest overhang as a share of the end span it continues.  A uniform deck overhanging its
#: end span by ``a`` loads the span's far support with ``q (L^2 - a^2) / (2 L)`` under its own
#: weight ``q``: beyond ``a = L`` that bearing is pulled up (it would need a tension anchor),
#: and the structure is a cantilever bridge whose anchor span should be modelled as a span.
MAX_OVERHANG_RATIO = 1.0


def _check_overhangs(value, spans: tuple[float, ...]) -> tuple[float, float]:
    """``(left, right)`` overhangs [m] as floats, or FieldError."""
    try:
        left, right = (float(v) for v in value)
    except (TypeError, ValueError):
        raise FieldError("overhangs", f"overhangs must be two lengths [left, right] in m, got {value!r}") from None
    for i, (side, a, L) in enumerate((("left", left, spans[0]), ("right", right, spans[-1]))):
        if not (math.isfinite(a) and a >= 0):
            raise FieldError(f"overhangs[{i}]", f"the {side} overhang must be a length >= 0 in m, got {a!r}")
        if a > MAX_OVERHANG_RATIO * L * (1 + 1e-12):
            raise FieldError(
                f"overhangs[{i}]",
                f"the {side} overhang ({a:g} m) is longer than the end span it continues ({L:g} m): the deck's own "
                "weight would then lift that span's far bearing (a cantilever bridge: model its anchor span as a "
                "span); is it in m?")
    return left, right
