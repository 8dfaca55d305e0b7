"""Ballasted track models of the reference study (../shared/reference/track.md).

Model I (after Yang 2004): the rail on continuous vertical and longitudinal spring-dampers.
Model II (after Man 2002): rail, railpads, sleeper masses, ballast springs.
Model III (ERRI D214, 1999): as II plus ballast masses and ballast-deck spring-dampers.

Parameter names follow the study's Tables 1-3; every default is the published value.  Point
values of Models II and III (pads, sleepers, ballast) are per sleeper for the whole track
(both rails), unless ``per_rail_seat`` says they are per rail seat (then they are doubled).

Approach embankments (issue 16): by default the deck's track continues on both approaches on
a rigid base.  :attr:`Track.approach_support` may give the approaches other values, and their
own layering: the column under each approach sleeper is (sleeper, a downward chain, base)

=====  =================================  =====================================================
model  on the deck                        on the approaches
=====  =================================  =====================================================
II     sleeper -K_b- deck                 sleeper -K_b- base; with a sub-ballast layer:
                                          sleeper -K_b- M_b -K_sb- base (``approach_support``
                                          with a ballast mass whose K_bb, C_bb are K_sb, C_sb)
III    sleeper -K_bs- M_b -K_bb- deck     sleeper -K_bs- M_b -K_bb- base; the ballast on the
                                          sub-ballast: sleeper -K_bs- M_b -K_sb- base (K_bb,
                                          C_bb := K_sb, C_sb); or a further level
                                          (:class:`SubBallast`): ... M_b -K_bb- M_sb -K_sb- base
=====  =================================  =====================================================

(``-K-`` a spring K in parallel with its dashpot C.)  Model I's approaches may take other
``K_bv, C_bv, K_bh, C_bh``; a layered continuous foundation is not modelled (its static
stiffness would be that of springs in series; there is no distributed ballast mass in Model I).

Rail damping: ``Rail.alpha``, ``Rail.beta`` add ``alpha M_r + beta K_r`` of the rail beam's own
mass and stiffness matrices (bending; with Model I also axial) to the damping, on the whole
rail.  Default 0 (the rail is damped only through the track's dashpots).

Presets (:data:`TRACK_PRESETS`): named published tracks with their source, e.g.
``"zhai-2004"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Literal, cast

from ..errors import FieldError

__all__ = [
    "Rail", "ContinuousSupport", "DiscreteSupport", "SubBallast", "Track", "TrackPreset", "TRACK_DEFAULTS",
    "TRACK_PRESETS", "APPROACH_KEYS", "ApproachError", "TrackParameterError", "approach_key_error",
    "DEFAULT_APPROACH_LENGTH", "MIN_SLEEPER_SPACING", "MAX_SLEEPER_SPACING",
]

#: Track on each approach embankment [m], from the convergence study of
#: ``benchmarks/approach_study.py`` (reference viaduct, ICE2, Models II and III, 200 and
#: 259 km/h, against a 400 m approach): the deck maxima are within 0.3 % from 3 m on for moving
#: loads and from 6 m on for sprung-mass vehicles (which enter in static equilibrium,
#: :mod:`railbridge.interaction.entry`); 15 m is the shortest that also holds the whole vehicle
#: window (the deck and 7.5 m of each approach, :func:`railbridge.solve.vehicle_window`), over
#: which every vehicle result is then within 0.04 % (deck 0.005 %).
DEFAULT_APPROACH_LENGTH = 15.0


def _check_positive(obj, allow_zero=()):
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        ok = math.isfinite(v) and (v >= 0 if f.name in allow_zero else v > 0)
        if not ok:
            raise ValueError(f"{f.name} must be {'>= 0' if f.name in allow_zero else '> 0'}, got {v}")


@dataclass(frozen=True)
class Rail:
    """The rail beam: UIC60 by default, ``rails`` of them lumped into one beam.

    Attributes
    ----------
    E : float
        [Pa].
    density : float
        [kg/m^3].
    I : float
        Second moment of area of ONE rail [m^4].
    A : float
        Cross-section of ONE rail [m^2].
    rails : int
        1 or 2 rails lumped (plane model of the whole track: 2).
    alpha : float
        Rayleigh damping of the rail, mass-proportional coefficient [1/s] (default 0).
    beta : float
        Rayleigh damping of the rail, stiffness-proportional coefficient [s] (default 0).
        The rail beam gets ``C_r = alpha M_r + beta K_r`` from its own element matrices, so a
        mode that lives in the rail alone has the ratio ``alpha / (2 omega) + beta omega / 2``.
    """

    E: float = 210e9
    density: float = 7850.0
    I: float = 3055e-8
    A: float = 76.9e-4
    rails: int = 2
    alpha: float = 0.0
    beta: float = 0.0

    def __post_init__(self):
        _check_positive(self, allow_zero=("alpha", "beta"))
        if isinstance(self.rails, bool) or self.rails not in (1, 2):
            # the [track] key ``rails`` (the rail's own values are [track.rail]'s)
            raise FieldError("rails", f"expected 1 or 2 rails lumped into the plane model, got {self.rails!r}")

    @property
    def EI(self) -> float:
        """Flexural stiffness of the lumped rail [N m^2]."""
        return self.rails * self.E * self.I

    @property
    def EA(self) -> float:
        """Axial stiffness of the lumped rail [N]."""
        return self.rails * self.E * self.A

    @property
    def mass(self) -> float:
        """Mass per metre of the lumped rail [kg/m]."""
        return self.rails * self.density * self.A

    @property
    def damped(self) -> bool:
        """True when the rail has Rayleigh damping of its own."""
        return self.alpha > 0 or self.beta > 0


@dataclass(frozen=True)
class ContinuousSupport:
    """Model I: continuous spring-dampers per metre of track (study Table 1).

    Attributes
    ----------
    K_bv, K_bh : float
        Vertical and longitudinal stiffness [N/m per m].
    C_bv, C_bh : float
        Vertical and longitudinal damping [N s/m per m].
    """

    K_bv: float = 104e6
    C_bv: float = 50e3
    K_bh: float = 104e6
    C_bh: float = 50e3

    def __post_init__(self):
        _check_positive(self, allow_zero=("C_bv", "C_bh", "K_bh"))


class TrackParameterError(FieldError):
    """A track parameter out of its range; ``key`` is the parameter (a ``[track]`` key)."""


#: Shortest sleeper spacing [m]: concrete sleepers are 0.22-0.30 m wide at the base, so
#: closer ones would touch (a slip of the unit, or of the decimal point); real tracks have
#: 0.5-0.75 m (0.60 m on high-speed lines, ERRI D214).
MIN_SLEEPER_SPACING = 0.3
#: Longest sleeper spacing [m]: no ballasted track has sleepers over 1 m apart; a longer one
#: also leaves the rail between sleepers longer than the contact models are validated for.
MAX_SLEEPER_SPACING = 1.0


@dataclass(frozen=True)
class DiscreteSupport:
    """Models II and III: railpads, sleepers and ballast at every sleeper (Tables 2, 3).

    Attributes
    ----------
    K_rp, C_rp : float
        Railpad (rail-sleeper) stiffness [N/m] and damping [N s/m].
    M_s : float
        Sleeper mass [kg].
    d_s : float
        Sleeper spacing [m].
    K_b, C_b : float
        Spring-damper under the sleeper: ballast (II) or ballast-sleeper K_bs, C_bs (III).
    M_b : float or None
        Ballast mass under each sleeper [kg] (III only).
    K_bb, C_bb : float or None
        Bridge-ballast spring-damper (III only).
    """

    K_rp: float
    C_rp: float
    M_s: float
    d_s: float
    K_b: float
    C_b: float
    M_b: float | None = None
    K_bb: float | None = None
    C_bb: float | None = None

    def __post_init__(self):
        _check_positive(self, allow_zero=("C_rp", "C_b", "C_bb"))
        if not MIN_SLEEPER_SPACING <= self.d_s <= MAX_SLEEPER_SPACING:
            raise TrackParameterError(
                "d_s", f"a sleeper spacing of {self.d_s:g} m is no ballasted track (sleepers lie 0.5-0.75 m apart, "
                f"0.60 m on high-speed lines); expected {MIN_SLEEPER_SPACING:g}-{MAX_SLEEPER_SPACING:g} m: is it in "
                "m (0.6, not 600 mm)?")
        third = (self.M_b, self.K_bb, self.C_bb)
        if any(v is None for v in third) and any(v is not None for v in third):
            raise ValueError("a ballast mass needs M_b, K_bb and C_bb together")

    @property
    def has_ballast_mass(self) -> bool:
        return self.M_b is not None

    def doubled(self) -> "DiscreteSupport":
        """Per-rail-seat values turned into per-sleeper (whole-track) values."""
        kw = {f.name: getattr(self, f.name) for f in fields(self)}
        for k in ("K_rp", "C_rp", "K_b", "C_b", "K_bb", "C_bb"):
            if kw[k] is not None:
                kw[k] = 2 * kw[k]
        return DiscreteSupport(**kw)


@dataclass(frozen=True)
class SubBallast:
    """A further level of the approach column of Model III: a sub-ballast mass ``M_sb`` [kg]
    under the ballast's ``K_bb, C_bb``, on ``K_sb`` [N/m], ``C_sb`` [N s/m] to the base (per
    sleeper, whole track)."""

    M_sb: float
    K_sb: float
    C_sb: float

    def __post_init__(self):
        _check_positive(self, allow_zero=("C_sb",))

    def doubled(self) -> "SubBallast":
        """Per-rail-seat stiffness and damping turned into whole-track values (mass kept)."""
        return SubBallast(self.M_sb, 2 * self.K_sb, 2 * self.C_sb)


#: Published parameters of each model, in case-file key names (study Tables 1-3).
TRACK_DEFAULTS: dict[str, dict[str, float]] = {
    "I": {"K_bv": 104e6, "C_bv": 50e3, "K_bh": 104e6, "C_bh": 50e3},
    "II": {"K_rp": 300e6, "C_rp": 80e3, "M_s": 300.0, "d_s": 0.60, "K_b": 120e6, "C_b": 114e3},
    "III": {
        "K_rp": 500e6, "C_rp": 200e3, "M_s": 290.0, "d_s": 0.60, "K_bs": 538e6, "C_bs": 120e3,
        "M_b": 412.0, "K_bb": 1000e6, "C_bb": 50e3,
    },
}


@dataclass(frozen=True)
class Track:
    """A ballasted track on the bridge and on both approach embankments.

    Attributes
    ----------
    model : {"I", "II", "III"}
    support : ContinuousSupport or DiscreteSupport
        Whole-track values (per-rail-seat input already doubled).
    rail : Rail
    approach_length : float
        Track on each embankment, on a rigid base [m].
    deck_mass_includes_track : bool
        True: the deck's mass per metre already contains the modelled track, which is taken
        off the deck so the total mass is unchanged.  False: the track adds to the deck mass.
    eccentricity : float
        Distance from the deck's neutral axis up to its top surface, where the longitudinal
        springs of Model I attach [m].
    rail_element_length : float or None
        Target rail element length [m]; default: the sleeper spacing (II, III; one element
        per bay, nodes at the sleepers) or 0.25 m (I: a quarter of the rail's decay length
        on Model I ballast).
    deck_damping_only : bool
        True (track.md interpretation 4): the bridge's Rayleigh damping acts on the deck's
        mass and stiffness only and the track is damped by its dashpots.  False: the
        Rayleigh matrices are those of the whole model (deck and track, as a global
        C = alpha M + beta K would be), in addition to the dashpots.
    approach_support : ContinuousSupport or DiscreteSupport or None
        The support on both approaches (sleepers outside ``[0, L]``); None (default): the
        deck's ``support`` continues there, on a rigid base.  Same kind and sleeper spacing as
        ``support``; with Model II it may carry a ballast mass (its ``K_bb, C_bb`` are then the
        sub-ballast layer under it), with Model III it must (the module docstring has the
        columns).
    sub_ballast : SubBallast or None
        A further mass level under the approach column's ballast (Model III only).
    preset : str or None
        Name of the :data:`TRACK_PRESETS` entry the values were taken from (provenance only).
    """

    model: Literal["I", "II", "III"]
    support: ContinuousSupport | DiscreteSupport
    rail: Rail = Rail()
    approach_length: float = DEFAULT_APPROACH_LENGTH
    deck_mass_includes_track: bool = True
    eccentricity: float = 0.0
    rail_element_length: float | None = None
    deck_damping_only: bool = True
    approach_support: ContinuousSupport | DiscreteSupport | None = None
    sub_ballast: SubBallast | None = None
    preset: str | None = None

    def __post_init__(self):
        if self.model not in ("I", "II", "III"):
            raise ValueError(f"track model must be 'I', 'II' or 'III', got {self.model!r}")
        if (self.model == "I") != isinstance(self.support, ContinuousSupport):
            raise ValueError(f"model {self.model} needs a {'continuous' if self.model == 'I' else 'discrete'} support")
        if self.model == "III" and not self.support.has_ballast_mass:
            raise ValueError("model III needs the ballast mass M_b and K_bb, C_bb")
        if self.model == "II" and self.support.has_ballast_mass:
            raise ValueError("model II has no ballast mass; use model III")
        if not (math.isfinite(self.approach_length) and self.approach_length >= 0):
            raise FieldError("approach_length", f"approach_length must be >= 0 m, got {self.approach_length}")
        if not (math.isfinite(self.eccentricity) and self.eccentricity >= 0):
            raise FieldError("eccentricity", f"eccentricity must be >= 0 m, got {self.eccentricity}")
        if self.rail_element_length is not None and not self.rail_element_length > 0:
            raise FieldError("rail_element_length", f"rail_element_length must be > 0 m, got {self.rail_element_length}")
        a = self.approach_support
        if a is not None:
            if type(a) is not type(self.support):
                raise ValueError(f"the approach support of model {self.model} must be a {type(self.support).__name__}")
            if isinstance(a, DiscreteSupport):
                if a.d_s != self.support.d_s:
                    raise ValueError(f"the sleeper spacing on the approaches ({a.d_s:g} m) must be the deck's "
                                     f"({self.support.d_s:g} m)")
                if self.model == "III" and not a.has_ballast_mass:
                    raise ValueError("model III needs a ballast mass on the approaches too")
        if self.sub_ballast is not None:
            if self.model != "III":
                raise ValueError(f"a sub-ballast mass level hangs under the ballast of model III; model {self.model} "
                                 "takes its sub-ballast as the spring under an approach ballast mass")
            if not isinstance(self.sub_ballast, SubBallast):
                raise ValueError("sub_ballast must be a SubBallast")

    @classmethod
    def from_parameters(
        cls, model: str, params: dict | None = None, *, per_rail_seat: bool = False, approach: dict | None = None,
        **kw,
    ) -> "Track":
        """A track with the published parameters of ``model``, overridden by ``params``
        (case-file key names, see :data:`TRACK_DEFAULTS`).

        ``approach`` (case-file key names of ``[track.approach]``, see :data:`APPROACH_KEYS`):
        values on the approaches that differ from the deck's, and their sub-ballast layer
        ``K_sb, C_sb`` (with ``M_b`` for Model II; optionally ``M_sb`` for Model III).  None or
        empty: the deck's track continues on the approaches (the behaviour before issue 16).
        """
        if model not in TRACK_DEFAULTS:
            raise ValueError(f"track model must be 'I', 'II' or 'III', got {model!r}")
        p = {**TRACK_DEFAULTS[model], **(params or {})}
        unknown = set(p) - set(TRACK_DEFAULTS[model])
        if unknown:
            raise ValueError(f"unknown parameter(s) of model {model}: {', '.join(sorted(unknown))}")
        support = _support(model, p, per_rail_seat)
        if approach:
            kw["approach_support"], kw["sub_ballast"] = _approach(model, p, dict(approach), per_rail_seat)
        # model is one of TRACK_DEFAULTS' keys (checked above), which mypy cannot follow
        return cls(cast(Literal["I", "II", "III"], model), support, **kw)

    @property
    def approach(self) -> ContinuousSupport | DiscreteSupport:
        """The support on the approaches: :attr:`approach_support`, or the deck's."""
        return self.support if self.approach_support is None else self.approach_support

    @property
    def mass_per_metre(self) -> float:
        """Mass of the modelled track per metre [kg/m]: rail, plus sleepers and ballast."""
        m = self.rail.mass
        s = self.support
        if isinstance(s, DiscreteSupport):
            m += s.M_s / s.d_s + ((s.M_b or 0.0) / s.d_s)
        return m

    @property
    def element_length(self) -> float:
        """Rail element length target [m]."""
        if self.rail_element_length is not None:
            return self.rail_element_length
        return self.support.d_s if isinstance(self.support, DiscreteSupport) else 0.25


def _support(model: str, p: dict, per_rail_seat: bool) -> ContinuousSupport | DiscreteSupport:
    """The support from case-file key names ``p`` (complete for ``model``)."""
    if model == "I":
        return ContinuousSupport(**p)
    p = dict(p)
    if model == "III":
        p["K_b"], p["C_b"] = p.pop("K_bs"), p.pop("C_bs")
    support = DiscreteSupport(**p)
    return support.doubled() if per_rail_seat else support


#: Keys of ``[track.approach]`` per model: the deck's parameters (but the sleeper spacing) and
#: the sub-ballast layer.
APPROACH_KEYS: dict[str, tuple[str, ...]] = {
    "I": ("K_bv", "C_bv", "K_bh", "C_bh"),
    "II": ("K_rp", "C_rp", "M_s", "K_b", "C_b", "M_b", "K_sb", "C_sb"),
    "III": ("K_rp", "C_rp", "M_s", "K_bs", "C_bs", "M_b", "K_bb", "C_bb", "K_sb", "C_sb", "M_sb"),
}
_SUB_BALLAST_KEYS = ("K_sb", "C_sb", "M_sb")


class ApproachError(FieldError):
    """An inconsistent approach description at the ``[track.approach]`` key ``key``; its
    :attr:`~railbridge.errors.FieldError.key` is ``"approach." + key`` (relative to
    ``[track]``, as for every error of :meth:`Track.from_parameters`)."""

    def __init__(self, key: str, message: str):
        super().__init__(key if key.startswith("approach.") else f"approach.{key}", message)


def approach_key_error(model: str, key: str) -> str | None:
    """Why ``key`` is not a ``[track.approach]`` key of ``model`` (None when it is one)."""
    allowed = APPROACH_KEYS[model]
    if key in allowed:
        return None
    if model == "I" and key in _SUB_BALLAST_KEYS + ("M_b",):
        return ("model I has no sub-ballast layer (a continuous foundation without masses); give the approaches' "
                "K_bv, C_bv (springs in series: 1/K = 1/K_bv + 1/K_sb), or use model II or III")
    if key == "d_s":
        return "the sleeper spacing d_s is the same on the deck and the approaches; set it in [track]"
    if model == "II" and key == "M_sb":
        return ("model II's approach layering is the ballast mass M_b on the sub-ballast K_sb, C_sb; a further mass "
                "level needs model III (M_b -K_bb- M_sb -K_sb- base)")
    if model == "II" and key in ("K_bb", "C_bb", "K_bs", "C_bs"):
        return ("not a parameter of model II; on its approaches the ballast spring is K_b, C_b and the ballast mass "
                "M_b rests on K_sb, C_sb")
    return f"not a key of the approaches of model {model}; allowed: {', '.join(allowed)}"


def _approach(model: str, deck: dict, a: dict, per_rail_seat: bool):
    """``(approach_support, sub_ballast)`` from ``[track.approach]`` key names ``a`` over the
    deck's complete parameters ``deck``; :class:`ApproachError` names the offending key."""
    for k in a:
        why = approach_key_error(model, k)
        if why is not None:
            raise ApproachError(k, why)
    sub = {k: a.pop(k) for k in _SUB_BALLAST_KEYS if k in a}
    p = {**deck, **a}
    sub_ballast = None
    if model == "II":
        layered = ("M_b" in p) or sub
        if layered:
            missing = [k for k in ("M_b", "K_sb", "C_sb") if k not in p and k not in sub]
            if missing:
                raise ApproachError(missing[0], "the approach layering of model II needs M_b (ballast mass), K_sb and "
                                                "C_sb (sub-ballast) together")
            p["K_bb"], p["C_bb"] = sub["K_sb"], sub["C_sb"]
    elif model == "III" and sub:
        missing = [k for k in ("K_sb", "C_sb") if k not in sub]
        if missing:
            raise ApproachError(missing[0], "the sub-ballast layer needs K_sb and C_sb together")
        if "M_sb" in sub:
            sub_ballast = SubBallast(sub["M_sb"], sub["K_sb"], sub["C_sb"])
            if per_rail_seat:
                sub_ballast = sub_ballast.doubled()
        else:
            given = [k for k in ("K_bb", "C_bb") if k in a]
            if given:
                raise ApproachError(given[0], "without M_sb the ballast mass rests on K_sb, C_sb on the approaches, "
                                              "and K_bb, C_bb (ballast-deck) are not used there; give M_sb for a "
                                              f"sub-ballast mass between them, or remove {given[0]}")
            p["K_bb"], p["C_bb"] = sub["K_sb"], sub["C_sb"]
    return _support(model, p, per_rail_seat), sub_ballast


@dataclass(frozen=True)
class TrackPreset:
    """A published track: model, parameters (case-file key names), rail and approach layering.

    Attributes
    ----------
    name : str
    model : {"I", "II", "III"}
    params : dict
        Parameters of ``model`` in case-file key names (per sleeper, whole track).
    rail : dict
        :class:`Rail` keyword arguments.
    approach : dict
        ``[track.approach]`` keys.
    source : str
        Citation.
    note : str
        How the published model maps onto railbridge's.
    """

    name: str
    model: str
    params: dict
    rail: dict
    approach: dict
    source: str
    note: str = ""

    def track(self, **kw) -> Track:
        """The :class:`Track` of this preset (``kw``: further Track fields, e.g. approach_length)."""
        return Track.from_parameters(self.model, self.params, approach=self.approach, rail=Rail(**self.rail),
                                     preset=self.name, **kw)


#: Zhai, Wang & Lin (2004) rail: mass 2 x 60.64 kg/m; the area is not published there, so the
#: UIC60 area is kept (it enters Model I's axial stiffness only) and the density chosen so that
#: density * A = 60.64 kg/m per rail [C].
_ZHAI_RAIL_A = 76.9e-4

#: Named published tracks (``[track] preset``).
TRACK_PRESETS: dict[str, TrackPreset] = {
    "zhai-2004": TrackPreset(
        name="zhai-2004",
        model="II",
        params={"K_rp": 6.5e7, "C_rp": 7.5e4, "M_s": 2 * 125.5, "d_s": 0.6, "K_b": 1.3775e8, "C_b": 5.88e4},
        rail={"E": 2.059e11, "I": 3.217e-5, "A": _ZHAI_RAIL_A, "density": 60.64 / _ZHAI_RAIL_A, "rails": 2},
        approach={"M_b": 531.4, "K_sb": 7.75e7, "C_sb": 3.115e4},
        source=(
            "W. Zhai, K. Wang, J. Lin, Modelling and experiment of railway ballast vibrations, J. Sound Vib. "
            "270 (2004) 673-683, doi:10.1016/S0022-460X(03)00186-X, as transcribed in D. Cantero's TTB-2D "
            "(github.com/DanielCanteroNTNU/TTB-2D, TrackProp_Zhai_et_al_WithBallastOnBridge.m); "
            "../shared/reference/track.md [H]"
        ),
        note=(
            "planar, both rails; on the deck the sleeper's ballast spring acts on the deck and the ballast mass "
            "(531.4 kg per bay, 885.7 kg/m) moves with the deck, i.e. model II with the ballast in the deck mass "
            "(with deck_mass_includes_track = false add it to bridge.mass); on the embankments the ballast mass "
            "rests on the sub-ballast"
        ),
    ),
}
