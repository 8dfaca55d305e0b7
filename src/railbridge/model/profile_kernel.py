"""The compiled evaluation of a :class:`~railbridge.model.profile.Profile` at one point.

Kept apart from :mod:`railbridge.model.profile` so that describing and validating a profile
(a case file's irregularity) does not import numba; the interaction kernels import this.  It
reads a profile's arrays only and imports nothing of :mod:`railbridge.model.profile` (which
does not import it either: no circle).
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["profile_at", "kink_crossed"]


@nb.njit(cache=True)
def profile_at(breaks: np.ndarray, coefs: np.ndarray, s: float):
    """Irregularity and its first two derivatives at one track coordinate.

    Parameters
    ----------
    breaks : float64 (n + 1,)
        Piece boundaries [m], strictly increasing (see the module docstring).
    coefs : float64 (n, 4)
        Coefficients ``(c3, c2, c1, c0)`` of each piece in ``s - breaks[i]``.
    s : float
        Track coordinate [m].

    Returns
    -------
    r : float
        Irregularity [m] (positive downward: a dip is > 0).
    r1 : float
        ``dr/ds`` [-].
    r2 : float
        ``d2r/ds2`` [1/m].

    Notes
    -----
    Returns ``(0, 0, 0)`` outside ``[breaks[0], breaks[-1]]`` (and for ``s = NaN``).  A point
    on an inner break belongs to the piece on its right, ``breaks[-1]`` to the last piece.
    Cost: ``log2(n)`` comparisons and 9 multiply-adds.
    """
    n = breaks.shape[0] - 1
    if not (s >= breaks[0] and s <= breaks[n]):
        return 0.0, 0.0, 0.0
    lo = 0
    hi = n
    # invariant: breaks[lo] <= s, and s < breaks[hi] or hi == n
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if s >= breaks[mid]:
            lo = mid
        else:
            hi = mid
    d = s - breaks[lo]
    c3 = coefs[lo, 0]
    c2 = coefs[lo, 1]
    c1 = coefs[lo, 2]
    c0 = coefs[lo, 3]
    r = ((c3 * d + c2) * d + c1) * d + c0
    r1 = (3.0 * c3 * d + 2.0 * c2) * d + c1
    r2 = 6.0 * c3 * d + 2.0 * c2
    return r, r1, r2


@nb.njit(cache=True)
def kink_crossed(kinks: np.ndarray, a: float, b: float) -> bool | np.bool_:
    """True when one of the sorted positions ``kinks`` [m] (:meth:`Profile.kinks
    <railbridge.model.profile.Profile.kinks>`, found once at set-up) lies in ``(a, b]``: a
    wheel that moved from ``a`` to ``b`` since the last stage solve has crossed a kink."""
    return b > a and np.searchsorted(kinks, b, side="right") > np.searchsorted(kinks, a, side="right")
