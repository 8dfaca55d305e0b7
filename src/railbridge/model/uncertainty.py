"""What an uncertainty study samples (``[uncertainty]`` of a case file): the inputs, each with
a stated distribution, the sampler and the sample count.

Scalar inputs are factors on the case's nominal values (mean 1 = the case as written):

* ``damping``: on the damping (a ratio, or both Rayleigh coefficients: every modal damping
  ratio scales with it);
* ``mass``: on the deck mass per metre (every span in proportion; point masses unchanged);
* ``stiffness``: on Young's modulus of the deck (every span; EI in proportion);

and ``irregularity`` draws a new realisation of the case's random irregularity for each
sample (a new seed: new phases, the same spectrum).  The mapping of a uniform variate to a
distribution is :mod:`railbridge.sampling`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import FieldError

__all__ = ["InputDistribution", "UncertaintySettings", "INPUTS", "SCALAR_INPUTS", "DISTRIBUTIONS", "SAMPLERS",
           "MAX_SAMPLES"]

#: The inputs an uncertainty study may sample.
SCALAR_INPUTS = ("damping", "mass", "stiffness")
INPUTS = (*SCALAR_INPUTS, "irregularity")
#: Distributions of a scalar input (factors on the nominal value).
DISTRIBUTIONS = ("lognormal", "normal", "uniform")
#: ``"lhs"``: Latin hypercube (scipy.stats.qmc.LatinHypercube); ``"sobol"``: scrambled Sobol'
#: points; ``"random"``: independent uniform draws (plain Monte Carlo).
SAMPLERS = ("lhs", "sobol", "random")
#: More samples than this are refused (a sweep each).
MAX_SAMPLES = 100_000


@dataclass(frozen=True)
class InputDistribution:
    """One sampled input.

    Attributes
    ----------
    name : str
        One of :data:`INPUTS`.
    distribution : str
        One of :data:`DISTRIBUTIONS` for a scalar input; ``"realisations"`` for the
        irregularity.
    mean : float
        Mean of the factor (lognormal, normal), > 0.
    cov : float
        Coefficient of variation of the factor (lognormal, normal), >= 0 (0: deterministic).
    low, high : float or None
        Bounds of a uniform factor, 0 < low <= high.
    """

    name: str
    distribution: str
    mean: float = 1.0
    cov: float = 0.0
    low: float | None = None
    high: float | None = None

    def __post_init__(self):
        if self.name not in INPUTS:
            raise FieldError("name", f"unknown input {self.name!r}; expected one of {', '.join(INPUTS)}")
        if self.name == "irregularity":
            if self.distribution != "realisations":
                raise FieldError("distribution", "the irregularity input is sampled as realisations (new seeds of the case's random "
                                 "irregularity), distribution = \"realisations\"")
            return
        if self.distribution not in DISTRIBUTIONS:
            raise FieldError("distribution", f"unknown distribution {self.distribution!r}; expected one of {', '.join(DISTRIBUTIONS)}")
        if self.distribution == "uniform":
            if self.low is None or self.high is None:
                raise FieldError("low" if self.low is None else "high", "a uniform factor needs low and high")
            for key, v in (("low", self.low), ("high", self.high)):
                if not (math.isfinite(v) and v > 0):
                    raise FieldError(key, f"a uniform factor needs 0 < low <= high, got {key} = {v}")
            if self.high < self.low:
                raise FieldError("high", f"high ({self.high:g}) is below low ({self.low:g})")
            return
        if not (math.isfinite(self.mean) and self.mean > 0):
            raise FieldError("mean", f"mean must be > 0 (a factor on the nominal value), got {self.mean}")
        if not (math.isfinite(self.cov) and self.cov >= 0):
            raise FieldError("cov", f"cov must be >= 0, got {self.cov}")
        if self.distribution == "normal" and self.cov > 0.25:
            # P(factor <= 0) = Phi(-1/cov): 3e-5 at cov = 0.25, 2.9e-7 at 0.2; beyond, the normal
            # gives negative stiffness, mass or damping often enough to matter: use lognormal
            raise FieldError("cov", f"a normal factor with cov = {self.cov:g} is negative with probability "
                             f"{0.5 * math.erfc(1 / (self.cov * math.sqrt(2))):.2g}; use cov <= 0.25 or a lognormal")

    @property
    def deterministic(self) -> bool:
        """True when every sample takes the same value."""
        if self.name == "irregularity":
            return False
        if self.distribution == "uniform":
            return self.low == self.high
        return self.cov == 0.0

    def describe(self) -> str:
        if self.name == "irregularity":
            return "irregularity: a new realisation (seed) of the case's random irregularity per sample"
        if self.distribution == "uniform":
            return f"{self.name}: factor uniform on [{self.low:g}, {self.high:g}]"
        return f"{self.name}: factor {self.distribution}, mean {self.mean:g}, cov {self.cov:g}"


@dataclass(frozen=True)
class UncertaintySettings:
    """The ``[uncertainty]`` table.

    Attributes
    ----------
    inputs : tuple of InputDistribution
        At least one, each name once.
    samples : int
        Number of samples (sweeps), >= 2.
    sampler : str
        One of :data:`SAMPLERS`.
    seed : int
        Seed of the sampler (and of the irregularity realisations), >= 0.
    confidence : float
        Confidence level of the intervals, in (0, 1).
    """

    inputs: tuple[InputDistribution, ...]
    samples: int = 200
    sampler: str = "lhs"
    seed: int = 0
    confidence: float = 0.95

    def __post_init__(self):
        object.__setattr__(self, "inputs", tuple(self.inputs))
        # keys of the case file's [uncertainty] table
        if not self.inputs:
            raise FieldError("input", f"give at least one [[uncertainty.input]] (name = one of {', '.join(INPUTS)})")
        names = [i.name for i in self.inputs]
        for i, n in enumerate(names):
            if n in names[:i]:
                raise FieldError(f"input[{i}].name", f"input {n!r} is given twice: each input once")
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or not 2 <= self.samples:
            raise FieldError("samples", f"samples must be an integer in [2, {MAX_SAMPLES}], got {self.samples!r}")
        if self.samples > MAX_SAMPLES:
            raise FieldError("samples", f"at most {MAX_SAMPLES} samples (one sweep each), got {self.samples}")
        if self.sampler not in SAMPLERS:
            raise FieldError("sampler", f"unknown sampler {self.sampler!r}; expected one of {', '.join(SAMPLERS)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise FieldError("seed", f"seed must be an integer >= 0, got {self.seed!r}")
        if not (math.isfinite(self.confidence) and 0 < self.confidence < 1):
            raise FieldError("confidence", f"a confidence level is a fraction in (0, 1) (0.95 = 95 %), got "
                                           f"{self.confidence:g}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(i.name for i in self.inputs)

    def input(self, name: str) -> InputDistribution | None:
        return next((i for i in self.inputs if i.name == name), None)
