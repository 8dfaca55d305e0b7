"""The bridge deck as the user describes it: spans, section, supports and damping.

All quantities in SI units.  The deck is a plane Euler-Bernoulli beam over ``len(spans)``
spans: simply supported for one span, continuous over the intermediate supports for
several.  Each support is rigid or an elastic vertical spring, and free to rotate (the
default), restrained by a rotational spring, or clamped.  Each span may have its own section
(E, I, mass), and lumped masses (end cross-girders, equipment) may sit anywhere on the deck.
The deck may overhang its end supports (cantilevers with free ends).

A *viaduct* is a chain of decks under one track: ``joints`` marks the intermediate supports
where the deck is cut (each side's deck end on its own bearing, ``joint_gap`` apart, both
bearings on a rigid or elastic pier head); between joints the deck is continuous as before.

Geometry convention: x [m] runs along the deck from its left end, x = 0, to its right end,
x = :attr:`Bridge.length`.  Without overhangs the ends are the end supports (as before
overhangs existed, so such cases keep their numbers); with a left overhang ``a`` the first
support is at x = a.  Trains enter at x = 0, the deck's left end.  At a joint with a gap
``g`` the left deck ends on its bearing at x = a and the next deck starts on its own at
x = a + g: the spans are the decks' bearing-to-bearing lengths and the gaps come between
them (:attr:`Bridge.span_starts`; :attr:`Bridge.support_positions` gives the pier axis, the
middle of the gap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import FieldError
from .deck_joints import MAX_JOINT_GAP, Bearing, check_joints
from .eurocode import BRIDGE_TYPES, code_damping_ratio
from .torsion import DeckTorsion, check_torsion

__all__ = [
    "BRIDGE_TYPES",
    "MAX_OVERHANG_RATIO",
    "MAX_JOINT_GAP",
    "Bearing",
    "RayleighDamping",
    "RatioDamping",
    "Bridge",
    "code_damping_ratio",
]


#: The metadata key of :data:`railbridge.io.case_digest.OMIT_DEFAULT` (model/ does not import io/).
_OMIT = "digest_omits_default"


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
    joints : tuple of bool
        One per intermediate support: True where the deck is cut (a deck joint: each side's
        deck end rests on its own bearing), False where it is continuous over the support;
        empty (or all False): no joint, one deck.  The decks between joints are the deck
        *units* (:attr:`decks`); with every support a joint, a chain of simply supported
        decks (a viaduct).
    joint_gap : float
        Gap [m] between the deck ends at every joint (0: they meet); the rail spans it, a
        sleeper in it rests on the pier head.
    bearing_stiffness : tuple of (float or None)
        Vertical stiffness [N/m] of every bearing, left to right (``None`` rigid): one per
        support, two at a joint (the left deck's, then the right deck's); empty: the bearings
        of a support have its ``support_stiffness``.
    pier_stiffness : tuple of (float or None)
        One per intermediate support: the vertical stiffness [N/m] of the pier head the two
        bearings of a joint rest on (``None``: rigid); only at joints (a continuous support's
        spring is its ``support_stiffness``); empty: every pier rigid.
    pier_mass : tuple of float
        One per intermediate support: the mass [kg] of an elastic pier's head (0: massless,
        the pier and its two bearings then act as one spring system on the two deck ends);
        empty: 0 everywhere.
    deck_damping : tuple of (RayleighDamping or RatioDamping)
        One per deck unit (:attr:`decks`): its own damping (e.g. EN 1991-2 Table 6.6 for its
        own span); empty: ``damping`` for every deck.
    torsion : DeckTorsion or None
        The deck's St Venant torsion (:mod:`railbridge.model.torsion`): a twist DOF at every
        node; None (the default): a plane beam, bending only.
    eccentric_masses : tuple of (float, float, float)
        Lumped masses off the deck axis, ``(x [m], y [m], mass [kg])`` (y != 0; those on the
        axis are ``point_masses``): they load ``w + y phi``, so they need ``torsion``.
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
    # (added with deck joints: left out of the settings digest at their defaults,
    # :data:`railbridge.io.case_digest.OMIT_DEFAULT`)
    joints: tuple[bool, ...] = field(default=(), metadata={_OMIT: True})
    joint_gap: float = field(default=0.0, metadata={_OMIT: True})
    bearing_stiffness: tuple[float | None, ...] = field(default=(), metadata={_OMIT: True})
    pier_stiffness: tuple[float | None, ...] = field(default=(), metadata={_OMIT: True})
    pier_mass: tuple[float, ...] = field(default=(), metadata={_OMIT: True})
    deck_damping: tuple[RayleighDamping | RatioDamping, ...] = field(default=(), metadata={_OMIT: True})
    # (added with torsion: left out of the settings digest at their defaults)
    torsion: DeckTorsion | None = field(default=None, metadata={_OMIT: True})
    eccentric_masses: tuple[tuple[float, float, float], ...] = field(default=(), metadata={_OMIT: True})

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
        check_joints(self, (RayleighDamping, RatioDamping))
        pm = tuple((float(x), float(m)) for x, m in self.point_masses)
        for i, (x, m) in enumerate(pm):  # the order given (the case file's [[bridge.point_mass]])
            if not (math.isfinite(x) and -1e-9 <= x <= self.length + 1e-9):
                raise FieldError(f"point_mass[{i}].x", f"x = {x:g} m is beyond the deck (0 to {self.length:g} m)")
            if not (math.isfinite(m) and m > 0):
                raise FieldError(f"point_mass[{i}].mass", f"a point mass must be > 0 kg, got {m!r}")
        object.__setattr__(self, "point_masses", tuple(sorted(pm)))
        if self.joints:
            for i, (x, _) in enumerate(pm):
                if any(a + 1e-9 < x < b - 1e-9 for a, b in self.gaps):
                    raise FieldError(f"point_mass[{i}].x", f"a point mass must be on a deck, not in the gap of a joint, "
                                                           f"got x = {x:g} m")
        if self.torsion is not None:
            try:
                check_torsion(self.torsion, len(spans), bool(self.joints))
            except ValueError as exc:  # its messages start with the key they name
                msg = str(exc)
                raise FieldError("support_torsional_stiffness" if msg.startswith("support_torsional_stiffness")
                                 else "GJ", msg) from None
        em = tuple((float(x), float(y), float(m)) for x, y, m in self.eccentric_masses)
        for x, y, m in em:  # (the case file's [[bridge.point_mass]] with y != 0)
            if not (math.isfinite(x) and -1e-9 <= x <= self.length + 1e-9):
                raise FieldError("point_mass", f"x = {x:g} m of a point mass off the deck axis is beyond the deck "
                                               f"(0 to {self.length:g} m)")
            if not (math.isfinite(m) and m > 0):
                raise FieldError("point_mass", f"a point mass must be > 0 kg, got {m!r}")
            if not (math.isfinite(y) and y != 0.0):
                raise FieldError("point_mass", f"an eccentric point mass needs y != 0 m (on the axis it is a point "
                                               f"mass), got {y!r}")
        if em and self.torsion is None:
            raise FieldError("point_mass", "a point mass off the deck axis (y != 0) loads the deck's twist: give the "
                                           "deck's torsion (GJ, polar_mass)")
        object.__setattr__(self, "eccentric_masses", tuple(sorted(em)))

    @property
    def has_torsion(self) -> bool:
        """True when the deck has a twist DOF (:attr:`torsion`)."""
        return self.torsion is not None

    @property
    def span_GJ(self) -> np.ndarray:
        """St Venant torsional stiffness of each span [N m^2], float64 (n_spans,) (torsion only)."""
        return np.asarray(self.torsion.GJ, dtype=float)

    @property
    def span_polar_mass(self) -> np.ndarray:
        """Polar mass per metre of each span [kg m^2/m], float64 (n_spans,) (torsion only)."""
        return np.asarray(self.torsion.polar_mass, dtype=float)

    def torsional_frequency(self, n: int = 1, span: float | None = None) -> float:
        """Closed-form n-th torsional frequency [Hz] of a span with forks at both ends, the
        longest by default: ``f_n = n / (2 L) sqrt(GJ / I_p)`` (its own section)."""
        j = int(np.argmax(self.spans)) if span is None else int(np.argmin(np.abs(np.asarray(self.spans) - span)))
        L = self.spans[j]
        return n / (2 * L) * math.sqrt(self.torsion.GJ[j] / self.torsion.polar_mass[j])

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
        overhangs, the length between the end supports) and the gaps of the joints."""
        a, b = self.overhangs
        if self.joints:
            return float(self.span_starts[-1] + self.spans[-1] + b)
        return float(a + sum(self.spans) + b)  # 0 + s + 0 == s exactly: no overhangs, as before

    # -- deck joints (a chain of decks) ----------------------------------------------------------
    @property
    def has_joints(self) -> bool:
        """True when the deck is cut at one support at least (a chain of decks)."""
        return bool(self.joints)

    def joint_at(self, support: int) -> bool:
        """True when support ``support`` (0 .. n_spans) is a deck joint."""
        return bool(self.joints) and 0 < support < len(self.spans) and self.joints[support - 1]

    @property
    def span_starts(self) -> np.ndarray:
        """x of each span's left support [m], float64 (n_spans,): after the left overhang, the
        spans and the gaps of the joints before it."""
        if not self.joints:
            return self.support_positions[:-1]
        x, out = self.overhangs[0], []
        for j, L in enumerate(self.spans):
            out.append(x)
            x += L + (self.joint_gap if j < len(self.joints) and self.joints[j] else 0.0)
        return np.asarray(out, dtype=float)

    @property
    def span_ends(self) -> np.ndarray:
        """x of each span's right support [m], float64 (n_spans,)."""
        return self.span_starts + np.asarray(self.spans)

    @property
    def gaps(self) -> tuple[tuple[float, float], ...]:
        """``(a, b)`` of every joint [m]: the left deck's end, the right deck's start (equal
        without a gap), left to right."""
        ends, starts = self.span_ends, self.span_starts
        return tuple((float(ends[j]), float(starts[j + 1])) for j, cut in enumerate(self.joints) if cut)

    @property
    def decks(self) -> tuple[tuple[int, int], ...]:
        """The deck units, ``(first span, last span + 1)`` each, left to right: the whole deck
        without joints, one per span with every support a joint."""
        cuts = [0] + [j + 1 for j, cut in enumerate(self.joints) if cut] + [len(self.spans)]
        return tuple((a, b) for a, b in zip(cuts[:-1], cuts[1:]))

    def deck_of_span(self, span: int) -> int:
        """Index of the deck unit span ``span`` belongs to."""
        return next(k for k, (a, b) in enumerate(self.decks) if a <= span < b)

    @property
    def bearings(self) -> tuple["Bearing", ...]:
        """Every bearing, left to right (:class:`Bearing`): one per support, two at a joint."""
        k_given = list(self.bearing_stiffness)
        out = []
        starts, ends = self.span_starts, self.span_ends
        for j in range(len(self.spans) + 1):
            if self.joint_at(j):
                places = [(float(ends[j - 1]), j - 1, "right"), (float(starts[j]), j, "left")]
            elif j == 0:
                places = [(float(starts[0]), 0, "left")]
            elif j == len(self.spans):
                places = [(float(ends[-1]), j - 1, "right")]
            else:
                places = [(float(starts[j]), j, "left")]  # a continuous support: under both spans
            for x, span, side in places:
                k = k_given[len(out)] if k_given else self.support_stiffness[j]
                out.append(Bearing(x, j, self.deck_of_span(span), side, k))
        return tuple(out)

    @property
    def pier_stiffnesses(self) -> tuple[float | None, ...]:
        """Pier-head stiffness [N/m] of every intermediate support (``None``: rigid)."""
        return self.pier_stiffness or (None,) * (len(self.spans) - 1)

    @property
    def pier_masses(self) -> tuple[float, ...]:
        """Pier-head mass [kg] of every intermediate support."""
        return self.pier_mass or (0.0,) * (len(self.spans) - 1)

    def deck_damping_of(self, deck: int):
        """The damping of deck unit ``deck`` (:attr:`deck_damping`, else ``damping``)."""
        return self.deck_damping[deck] if self.deck_damping else self.damping

    def deck_bridge(self, deck: int) -> "Bridge":
        """Deck unit ``deck`` alone, as a bridge of its own: its spans and sections, its
        bearings as its end supports (the pier heads rigid), its damping, no joints; the
        model its damping, mesh and frequencies are found on (:mod:`railbridge.fe.chain`)."""
        a, b = self.decks[deck]
        bear = [br for br in self.bearings if br.deck == deck]
        sup = [bear[0].stiffness] + [self.support_stiffness[j] for j in range(a + 1, b)] + [bear[-1].stiffness]
        rot = self.rotation_stiffness[a:b + 1]
        factors = self.span_factors[a:b] if self.span_factors else ()
        spans = self.spans[a:b]
        x0 = float(self.span_starts[a])
        length = float(self.span_ends[b - 1]) - x0
        pm = tuple((x - x0, m) for x, m in self.point_masses if -1e-9 <= x - x0 <= length + 1e-9)
        return Bridge(spans, self.E, self.I, self.mass, self.deck_damping_of(deck), sup, self.element_length,
                      self.bridge_type, self.A, factors, rot, pm)

    @property
    def has_overhangs(self) -> bool:
        """True when the deck runs on beyond an end support."""
        return self.overhangs != (0.0, 0.0)

    @property
    def left_end_moves(self) -> bool:
        """True when the deck's left end (x = 0, where loads enter) moves vertically: on an
        elastic left support, or at the free end of a left overhang."""
        if self.joints:  # a chain of decks: its first bearing
            return self.bearings[0].stiffness is not None
        return self.support_stiffness[0] is not None or self.overhangs[0] > 0.0

    @property
    def support_positions(self) -> np.ndarray:
        """x of every support [m], shape (n_spans + 1,): from the deck's left end, so shifted
        by the left overhang; at a joint the pier axis (the middle of the gap)."""
        if self.joints:
            ends = self.span_ends
            mid = [0.5 * (ends[j] + self.span_starts[j + 1]) for j in range(len(self.spans) - 1)]
            return np.asarray([self.span_starts[0], *mid, ends[-1]], dtype=float)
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
