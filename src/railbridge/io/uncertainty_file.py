"""The ``[uncertainty]`` table of a case file: sampled inputs with their distributions, the
sampler, the sample count (:class:`~railbridge.model.uncertainty.UncertaintySettings`; every
key in the README, "Uncertainty")."""

from __future__ import annotations

from ..model.irregularity import Irregularity, RandomIrregularity
from ..model.uncertainty import DISTRIBUTIONS, INPUTS, SAMPLERS, InputDistribution, UncertaintySettings
from ..tables import Table

__all__ = ["parse_uncertainty"]


def parse_uncertainty(top: Table, irregularity: Irregularity | None, interaction: bool) -> UncertaintySettings | None:
    """``[uncertainty]`` of the case (None when absent)."""
    u = top.sub("uncertainty")
    if u is None:
        return None
    samples = u.integer("samples", 200, minimum=2)  # at most MAX_SAMPLES: UncertaintySettings' rule
    sampler = u.string("sampler", "lhs", choices=SAMPLERS)
    seed = u.integer("seed", 0, minimum=0)
    confidence = u.number("confidence", 0.95, positive=True)
    inputs = tuple(_input(t, irregularity, interaction) for t in u.tables("input"))
    u.finish()
    with u.building():  # at least one input, each once, the sample count, the confidence below 1
        return UncertaintySettings(inputs, samples, sampler, seed, confidence)


def _input(t: Table, irregularity, interaction: bool) -> InputDistribution:
    name = t.string("name", choices=INPUTS)
    if name == "irregularity":
        dist = t.string("distribution", "realisations", choices=("realisations",))
        t.finish()
        if not isinstance(irregularity, RandomIrregularity):
            raise t.error("name", "samples realisations of the case's random irregularity, but the case has "
                                  + ("none" if irregularity is None else f"a {irregularity.kind!r} one")
                                  + ": give [track.irregularity] with kind = \"random\" (its seed is replaced per sample)")
        if not interaction:
            raise t.error("name", "moving loads do not follow the running surface, so irregularity realisations "
                                  "change nothing: use [train] model = \"sprung-mass\" or \"multibody\"")
        return InputDistribution(name, dist)
    dist = t.string("distribution", "lognormal", choices=DISTRIBUTIONS)
    kw = {}
    if dist == "uniform":
        for k in ("mean", "cov"):
            if t.has(k):
                raise t.error(k, f"a uniform factor is given by low and high, not {k}")
        t.allow("mean", "cov")
        kw["low"] = t.number("low", unit="(factor)", positive=True)
        kw["high"] = t.number("high", unit="(factor)", positive=True)  # not below low: InputDistribution's rule
    else:
        for k in ("low", "high"):
            if t.has(k):
                raise t.error(k, f"a {dist} factor is given by mean and cov, not {k}")
        t.allow("low", "high")
        kw["mean"] = t.number("mean", 1.0, unit="(factor)", positive=True)
        kw["cov"] = t.number("cov", unit="(coefficient of variation)", minimum=0.0)
        if kw["cov"] >= 1.0 and dist == "lognormal":
            raise t.error("cov", f"cov = {kw['cov']:g} is a coefficient of variation (0.1 = 10 %): a factor of "
                                 "damping, mass or stiffness varying by 100 % or more is no design input; "
                                 f"did you mean {kw['cov'] / 100:g}?")
    t.finish()
    with t.building():
        return InputDistribution(name, dist, **kw)
