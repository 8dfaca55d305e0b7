"""What a fatigue assessment needs (``[fatigue]`` of a case file): the details, their S-N
curves, the traffic mix and the design life.

S-N curves of EN 1993-1-9:2005, 7.1 and Figures 7.1 / 7.2 (eurocode text as remembered and as
reproduced in every steel-design handbook; tagged [M] in the README):

* direct stress (``"direct"``, Figure 7.1): ``N_R = 2e6 (dsigma_C / dsigma)^3`` up to
  ``N_D = 5e6`` cycles, where the constant-amplitude fatigue limit is
  ``dsigma_D = (2/5)^(1/3) dsigma_C = 0.737 dsigma_C``; then
  ``N_R = 5e6 (dsigma_D / dsigma)^5`` up to ``N_L = 1e8`` cycles, where the cut-off limit is
  ``dsigma_L = (5/100)^(1/5) dsigma_D = 0.549 dsigma_D``; ranges below the cut-off do no
  damage (eq. 7.2 and 7.3);
* shear stress (``"shear"``, Figure 7.2): ``N_R = 2e6 (dtau_C / dtau)^5`` up to
  ``N_L = 1e8``, cut-off ``dtau_L = (2/100)^(1/5) dtau_C = 0.457 dtau_C`` (eq. 7.4);
* a user curve (``"user"``): the same form with its own slopes and knee / cut-off counts.

The detail category is the reference value ``dsigma_C`` (``dtau_C``) at ``N_C = 2e6`` cycles,
in N/mm^2 = MPa (category 71 = 71 MPa); inside, Pa.

Frozen dataclasses validated on construction; the numbers (endurance, damage) are computed
in :mod:`railbridge.fatigue`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import FieldError
from .train import Train

__all__ = ["SNCurve", "FatigueDetail", "TrafficEntry", "FatigueSettings", "SN_CURVES", "EFFECTS",
           "N_C", "en1993_direct", "en1993_shear"]

#: Reference number of cycles of a detail category [cycles] (EN 1993-1-9 7.1(3)).
N_C = 2.0e6
#: The curves of the case file (``[[fatigue.detail]] curve``).
SN_CURVES = ("direct", "shear", "user")
#: The section force a detail's stress follows (``[[fatigue.detail]] effect``).
EFFECTS = ("moment", "shear")


@dataclass(frozen=True)
class SNCurve:
    """A piecewise power-law S-N curve ``N_R(dsigma)``.

    Attributes
    ----------
    reference_range : float
        ``dsigma_C``: the stress range [Pa] that gives :data:`N_C` cycles (the detail category).
    m1 : float
        Slope up to ``knee_cycles`` (3 for direct stress, 5 for shear).
    m2 : float or None
        Slope from ``knee_cycles`` to ``cutoff_cycles`` (5 for direct stress); None: ``m1``
        throughout (no knee).
    knee_cycles : float
        Where the slope changes [cycles] (5e6 for direct stress; ignored without ``m2``).
    cutoff_cycles : float or None
        Where the curve ends [cycles]: ranges below the range there do no damage (1e8 in
        EN 1993-1-9); None: no cut-off (the last slope goes on).
    name : str
        For reports.
    """

    reference_range: float
    m1: float = 3.0
    m2: float | None = 5.0
    knee_cycles: float = 5.0e6
    cutoff_cycles: float | None = 1.0e8
    name: str = "user"

    def __post_init__(self):
        for key in ("reference_range", "m1", "knee_cycles"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                # the reference range is the category of a case file's [[fatigue.detail]]
                raise FieldError("category" if key == "reference_range" else key,
                                 f"{key} must be a finite number > 0, got {v!r}")
            object.__setattr__(self, key, float(v))
        if self.m2 is not None:
            if isinstance(self.m2, bool) or not (math.isfinite(self.m2) and self.m2 > 0):
                raise FieldError("m2", f"m2 must be a finite number > 0 or None, got {self.m2!r}")
            object.__setattr__(self, "m2", float(self.m2))
            if not self.knee_cycles > N_C:
                # the curve is anchored at N_C on its first slope: a knee at or below 2e6 cycles
                # would put the category on the second slope
                raise FieldError("knee_cycles", f"knee_cycles must exceed {N_C:g} (the category's cycles), got "
                                                f"{self.knee_cycles:g}")
        if self.cutoff_cycles is not None:
            c = self.cutoff_cycles
            if isinstance(c, bool) or not (math.isfinite(c) and c > N_C):
                raise FieldError("cutoff_cycles", f"cutoff_cycles must be a finite number > {N_C:g} cycles or None, "
                                                  f"got {c!r}")
            object.__setattr__(self, "cutoff_cycles", float(c))
            if self.m2 is not None and not c > self.knee_cycles:
                raise FieldError("cutoff_cycles", f"cutoff_cycles ({c:g}) must lie beyond knee_cycles "
                                                  f"({self.knee_cycles:g})")

    @property
    def knee_range(self) -> float:
        """Stress range at the knee [Pa] (``dsigma_D``); the reference range's when there is
        no knee."""
        if self.m2 is None:
            return self.reference_range
        return self.reference_range * (N_C / self.knee_cycles) ** (1.0 / self.m1)

    @property
    def cutoff_range(self) -> float:
        """Stress range at the cut-off [Pa] (``dsigma_L``); 0 without a cut-off."""
        if self.cutoff_cycles is None:
            return 0.0
        if self.m2 is None:
            return self.reference_range * (N_C / self.cutoff_cycles) ** (1.0 / self.m1)
        return self.knee_range * (self.knee_cycles / self.cutoff_cycles) ** (1.0 / self.m2)

    @property
    def slope_at_reference(self) -> float:
        """The slope through ``(N_C, reference_range)``: ``m1`` (the knee lies beyond N_C)."""
        return self.m1

    def describe(self) -> str:
        mpa = self.reference_range / 1e6
        if self.m2 is None:
            shape = f"m = {self.m1:g}"
        else:
            shape = f"m = {self.m1:g} to {self.knee_cycles:.3g} cycles, then m = {self.m2:g}"
        cut = "no cut-off" if self.cutoff_cycles is None else (
            f"cut-off {self.cutoff_range / 1e6:.4g} MPa at {self.cutoff_cycles:.3g} cycles")
        return f"{self.name}: {mpa:g} MPa at 2e6 cycles, {shape}, {cut}"


def en1993_direct(category_mpa: float) -> SNCurve:
    """EN 1993-1-9 Figure 7.1 (direct stress) for detail category ``category_mpa`` [MPa]."""
    return SNCurve(category_mpa * 1e6, 3.0, 5.0, 5.0e6, 1.0e8, f"EN 1993-1-9 direct stress, category {category_mpa:g}")


def en1993_shear(category_mpa: float) -> SNCurve:
    """EN 1993-1-9 Figure 7.2 (shear stress) for detail category ``category_mpa`` [MPa]."""
    return SNCurve(category_mpa * 1e6, 5.0, None, 5.0e6, 1.0e8, f"EN 1993-1-9 shear stress, category {category_mpa:g}")


@dataclass(frozen=True)
class FatigueDetail:
    """A constructional detail at one deck section.

    Attributes
    ----------
    name : str
    x : float
        Section [m] from the deck's left end (an output point's position, or any section on
        the deck; at an intermediate support the section just right of it, at the deck's right
        end the one left of it).
    effect : {"moment", "shear"}
        The section force whose history makes the stress.
    stress_per_unit : float
        Stress [Pa] per N m of bending moment (``1 / W``, the section modulus at the detail) or
        per N of shear, > 0.  Sagging moments are positive; only ranges enter the damage, so
        the sign of the factor does not matter.
    curve : SNCurve
    gamma_Mf : float
        Partial factor for fatigue strength (EN 1993-1-9 Table 3.1), >= 1.
    point : str or None
        The output point the detail was given at, if any (for reports).
    """

    name: str
    x: float
    effect: str
    stress_per_unit: float
    curve: SNCurve
    gamma_Mf: float = 1.35
    point: str | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise FieldError("name", "a fatigue detail needs a name")
        if self.effect not in EFFECTS:
            raise FieldError("effect", f"effect must be one of {', '.join(EFFECTS)}, got {self.effect!r}")
        if not (math.isfinite(self.stress_per_unit) and self.stress_per_unit > 0):
            raise FieldError("stress_per_unit", f"stress_per_unit must be > 0, got {self.stress_per_unit!r}")
        if not (math.isfinite(self.gamma_Mf) and self.gamma_Mf >= 1.0):
            raise FieldError("gamma_Mf", f"gamma_Mf must be >= 1 (EN 1993-1-9 Table 3.1: 1.0-1.35), got {self.gamma_Mf!r}")


@dataclass(frozen=True)
class TrafficEntry:
    """One train of the traffic mix.

    Attributes
    ----------
    train : Train
    speed_kmh : float
        The speed it runs at [km/h].
    per_day : float
        Passages per day (> 0; fractions allowed: 0.5 = one every other day).
    given_as : str
        The name or file it was given as.
    """

    train: Train
    speed_kmh: float
    per_day: float
    given_as: str = ""

    def __post_init__(self):
        if not (math.isfinite(self.speed_kmh) and self.speed_kmh > 0):
            raise FieldError("speed_kmh", f"speed_kmh must be > 0, got {self.speed_kmh!r}")
        if not (math.isfinite(self.per_day) and self.per_day > 0):
            raise FieldError("per_day", f"per_day must be > 0, got {self.per_day!r}")


@dataclass(frozen=True)
class FatigueSettings:
    """The ``[fatigue]`` table.

    Attributes
    ----------
    details : tuple of FatigueDetail
    traffic : tuple of TrafficEntry
    design_life_years : float
        Design working life [years] (EN 1991-2 Annex D: 100 years).
    days_per_year : float
        Traffic days per year (365).
    gamma_Ff : float
        Partial factor for fatigue loads (EN 1993-1-9 3(7): 1.0 recommended).
    """

    details: tuple[FatigueDetail, ...]
    traffic: tuple[TrafficEntry, ...]
    design_life_years: float = 100.0
    days_per_year: float = 365.0
    gamma_Ff: float = 1.0
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self):
        object.__setattr__(self, "details", tuple(self.details))
        object.__setattr__(self, "traffic", tuple(self.traffic))
        # keys of the case file's [fatigue] table
        if not self.details:
            raise FieldError("detail", "give at least one [[fatigue.detail]] (the section, its stress per unit moment "
                                       "or shear and its detail category)")
        if not self.traffic:
            raise FieldError("traffic", "give at least one [[fatigue.traffic]] train (train, speed_kmh, per_day)")
        names = [d.name for d in self.details]
        for i, n in enumerate(names):
            if n in names[:i]:
                raise FieldError(f"detail[{i}].name", f"duplicate detail name {n!r}")
        for key in ("design_life_years", "days_per_year"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise FieldError(key, f"{key} must be > 0, got {v!r}")
        if self.days_per_year > 366:
            raise FieldError("days_per_year", f"days_per_year must be at most 366, got {self.days_per_year:g}")
        if not (math.isfinite(self.gamma_Ff) and self.gamma_Ff >= 1.0):
            raise FieldError("gamma_Ff", f"gamma_Ff must be >= 1, got {self.gamma_Ff!r}")

    @property
    def life_days(self) -> float:
        """Traffic days over the design life."""
        return self.design_life_years * self.days_per_year
