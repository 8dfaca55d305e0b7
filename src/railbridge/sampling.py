"""Sampling designs and the statistics of a sample: pure functions, no railbridge model.

Sampler (``[uncertainty] sampler``):

* ``"lhs"`` (default): Latin hypercube (:class:`scipy.stats.qmc.LatinHypercube`, each point
  placed at random inside its stratum).  Every input's marginal is stratified into n equal-
  probability bins with one sample each, so sums and quantiles of a response dominated by a
  few inputs converge faster than plain Monte Carlo (their variance is asymptotically never
  larger, Stein 1987), it works for any sample count (Sobol' points keep their balance only at
  powers of 2) and its points are exchangeable, so the order-statistic intervals below remain
  valid (conservative) and a run can be cut at any count.
* ``"sobol"``: scrambled Sobol' points (:class:`scipy.stats.qmc.Sobol`), best for smooth
  responses at n = 2^k.
* ``"random"``: independent uniform draws (plain Monte Carlo), for which the intervals are
  exact.

Percentile confidence intervals are distribution-free: for the p-quantile of n independent
samples the order statistics ``x_(l) <= q_p <= x_(u)`` with ranks from the binomial
distribution ``Bin(n, p)`` cover it with probability >= the confidence level.
"""

from __future__ import annotations

import math

import numpy as np

from .model.uncertainty import InputDistribution

__all__ = ["unit_design", "to_factor", "percentile_interval", "exceedance", "rank_sensitivity", "sample_seed"]


def unit_design(n: int, d: int, sampler: str, seed: int) -> np.ndarray:
    """``n`` points in the unit hypercube ``(0, 1)^d``, float64 (n, d), reproducible from
    ``seed``."""
    from scipy.stats import qmc

    if d == 0:
        return np.zeros((n, 0))
    rng = np.random.default_rng(seed)
    if sampler == "lhs":
        u = qmc.LatinHypercube(d, rng=rng).random(n) if _has_rng_kw() else qmc.LatinHypercube(d, seed=rng).random(n)
    elif sampler == "sobol":
        import warnings

        eng = qmc.Sobol(d, scramble=True, rng=rng) if _has_rng_kw() else qmc.Sobol(d, scramble=True, seed=rng)
        with warnings.catch_warnings():  # balance at powers of 2 only: said in the README
            warnings.simplefilter("ignore", UserWarning)
            u = eng.random(n)
    elif sampler == "random":
        u = rng.random((n, d))
    else:
        raise ValueError(f"unknown sampler {sampler!r}")
    # keep strictly inside (0, 1): the inverse CDFs are infinite at the ends
    return np.clip(u, 1e-12, 1.0 - 1e-12)


def _has_rng_kw() -> bool:
    """scipy >= 1.15 names the generator ``rng`` (``seed`` is deprecated there)."""
    import inspect

    from scipy.stats import qmc

    return "rng" in inspect.signature(qmc.LatinHypercube.__init__).parameters


def to_factor(spec: InputDistribution, u) -> np.ndarray:
    """The factor of a scalar input at uniform variates ``u`` (inverse CDF)."""
    from scipy.special import ndtri

    u = np.asarray(u, dtype=float)
    if spec.distribution == "uniform":
        if spec.low is None or spec.high is None:  # InputDistribution refuses this
            raise ValueError("a uniform factor needs low and high")
        return spec.low + (spec.high - spec.low) * u
    if spec.cov == 0.0:
        return np.full(u.shape, spec.mean)
    z = ndtri(u)
    if spec.distribution == "normal":
        return spec.mean * (1.0 + spec.cov * z)
    # lognormal with the given mean and coefficient of variation
    s = math.sqrt(math.log1p(spec.cov**2))
    return spec.mean * np.exp(s * z - 0.5 * s * s)


def sample_seed(seed: int, index: int) -> int:
    """The irregularity seed of sample ``index``: independent streams from one seed
    (:class:`numpy.random.SeedSequence` of ``(seed, index)``)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1, dtype=np.uint32)[0])


def percentile_interval(values, q: float, confidence: float = 0.95) -> tuple[float, float, float]:
    """``(estimate, low, high)`` of the ``q``-th percentile (0-100) of ``values``: the
    estimate by linear interpolation (numpy's default), the interval from the order
    statistics whose ranks the binomial distribution gives (distribution-free; NaN where the
    sample is too small to bound it at this confidence)."""
    from scipy.stats import binom

    x = np.sort(np.asarray(values, dtype=float))
    n = x.size
    if n == 0:
        return math.nan, math.nan, math.nan
    p = q / 100.0
    est = float(np.percentile(x, q))
    a = (1.0 - confidence) / 2.0
    # ranks l, u (1-based) with P(B < l) <= a and P(B >= u) <= a, B ~ Bin(n, p)
    lo_rank = int(binom.ppf(a, n, p))           # P(B <= lo_rank - 1) <= a  -> x_(lo_rank)
    hi_rank = int(binom.ppf(1.0 - a, n, p)) + 1
    lo = float(x[lo_rank - 1]) if lo_rank >= 1 else math.nan
    hi = float(x[hi_rank - 1]) if hi_rank <= n else math.nan
    return est, lo, hi


def exceedance(values, limit: float, confidence: float = 0.95) -> tuple[float, float, float]:
    """``(probability, low, high)`` that a value exceeds ``limit``: the fraction of the
    sample above it and its Clopper-Pearson interval."""
    from scipy.stats import binomtest

    x = np.asarray(values, dtype=float)
    k = int(np.sum(x > limit))
    ci = binomtest(k, x.size).proportion_ci(confidence_level=confidence, method="exact")
    return k / x.size, float(ci.low), float(ci.high)


def rank_sensitivity(inputs, response) -> tuple[np.ndarray, float]:
    """``(srcc, r2)``: the Spearman rank correlation of the response with each input column
    (float64 (d,), NaN for a constant input) and the R^2 of the linear regression of the
    response's ranks on the inputs' ranks (what the scalar inputs explain; the rest is the
    irregularity realisations, interactions and non-monotone effects)."""
    from scipy.stats import rankdata

    X = np.asarray(inputs, dtype=float)
    y = rankdata(np.asarray(response, dtype=float))
    n, d = X.shape
    srcc = np.full(d, np.nan)
    ranks = []
    for j in range(d):
        if np.ptp(X[:, j]) == 0:
            continue
        r = rankdata(X[:, j])
        ranks.append(r)
        if np.ptp(y) > 0:
            srcc[j] = float(np.corrcoef(r, y)[0, 1])
    if not ranks or np.ptp(y) == 0:
        return srcc, math.nan
    A = np.column_stack([np.ones(n), *ranks])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    return srcc, float(1.0 - res @ res / np.sum((y - y.mean()) ** 2))
