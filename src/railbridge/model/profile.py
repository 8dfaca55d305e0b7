"""Piecewise-cubic track irregularity profile, sampled under the wheels at every time step.

Sign convention (the project's, see the README): ``s`` is the track coordinate [m] along x in
the direction of travel; vertical quantities are positive DOWNWARD.  The irregularity
``r(s)`` [m] is the downward deviation of the running surface from its ideal line, so a dip
is ``r > 0`` and a bump ``r < 0``; a wheel in contact sits at ``z = w_rail(s) + r(s)``.

A :class:`Profile` is two flat arrays that a numba kernel can take directly:

``breaks`` : float64 (n + 1,)
    Piece boundaries [m], strictly increasing.
``coefs`` : float64 (n, 4)
    ``coefs[i] = (c3, c2, c1, c0)``: on piece ``i``, with ``d = s - breaks[i]`` [m],
    ``r(s) = c3 d^3 + c2 d^2 + c1 d + c0`` (highest power first, i.e. the transpose of
    :attr:`scipy.interpolate.PPoly.c`).  Units: [m^-2], [m^-1], [-], [m].

``r = 0`` outside ``[breaks[0], breaks[-1]]`` (and so are its derivatives).  The profile
itself does not force continuity with the zero outside: builders make ``r`` and ``dr/ds``
vanish at both ends (C1), so that a wheel meets neither a step nor a kink.

:func:`~railbridge.model.profile_kernel.profile_at` evaluates ``(r, dr/ds, d2r/ds2)`` at one
point (binary search + Horner, no allocation) inside compiled loops; it is a numba kernel in
its own module, so that describing and validating a profile does not import numba.
:meth:`Profile.__call__` is the vectorised numpy evaluation for plots and tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Profile", "KINK_SLOPE_TOLERANCE"]


#: Slope jump [-] above which a break of a profile is a kink: 1e-6 is far above the rounding
#: of a C1 spline's end slopes (1e-15) and far below anything that matters (a wheel at 100 m/s
#: meets a velocity jump of 0.1 mm/s).
KINK_SLOPE_TOLERANCE = 1e-6


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64, order="C", copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Profile:
    """A piecewise-cubic irregularity profile ``r(s)``, zero outside its breaks.

    Parameters
    ----------
    breaks : float64 (n + 1,)
        Piece boundaries [m], strictly increasing, finite, ``n >= 1``.
    coefs : float64 (n, 4)
        Polynomial coefficients of each piece in the local variable ``s - breaks[i]``,
        highest power first: ``(c3 [m^-2], c2 [m^-1], c1 [-], c0 [m])``.
    source : str, optional
        One-line description of where the profile comes from (for reports).

    Notes
    -----
    Sign convention in the module docstring (``r`` positive downward).  Arrays are stored as
    read-only C-contiguous float64 copies, ready for :func:`profile_at`.  Two profiles are
    equal when their arrays are equal (``source`` is not compared).
    """

    breaks: np.ndarray
    coefs: np.ndarray
    source: str = ""

    def __post_init__(self):
        try:
            breaks = _frozen(self.breaks)
            coefs = _frozen(self.coefs)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"Profile.breaks and Profile.coefs must be numeric arrays: {exc}") from None
        if breaks.ndim != 1 or breaks.size < 2:
            raise ValueError(f"Profile.breaks must be a 1-D array of at least 2 values, got shape {breaks.shape}")
        if not np.all(np.isfinite(breaks)):
            raise ValueError("Profile.breaks must be finite")
        steps = np.diff(breaks)
        if np.any(steps <= 0):
            i = int(np.argmax(steps <= 0))
            raise ValueError(
                f"Profile.breaks must be strictly increasing; breaks[{i + 1}] = {breaks[i + 1]!r} "
                f"follows {breaks[i]!r}"
            )
        n = breaks.size - 1
        if coefs.shape != (n, 4):
            raise ValueError(f"Profile.coefs must have shape ({n}, 4) for {n + 1} breaks, got {coefs.shape}")
        if not np.all(np.isfinite(coefs)):
            raise ValueError("Profile.coefs must be finite")
        if not isinstance(self.source, str):
            raise ValueError(f"Profile.source must be a string, got {self.source!r}")
        object.__setattr__(self, "breaks", breaks)
        object.__setattr__(self, "coefs", coefs)

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def none(cls) -> "Profile":
        """The zero profile (no irregularity): one piece on [0, 1] m with zero coefficients."""
        return cls(np.array([0.0, 1.0]), np.zeros((1, 4)), source="none")

    @classmethod
    def from_ppoly(cls, pp, *, source: str = "") -> "Profile":
        """A profile from a :class:`scipy.interpolate.PPoly` of degree <= 3 (e.g. a CubicSpline).

        Parameters
        ----------
        pp : scipy.interpolate.PPoly
            Piecewise polynomial in ``s`` [m] with increasing breakpoints ``pp.x``.  Its
            extrapolation is ignored: the profile is zero outside ``[pp.x[0], pp.x[-1]]``.
        source : str, optional
            See :class:`Profile`.
        """
        c = np.asarray(pp.c, dtype=np.float64)
        if c.ndim != 2:
            raise ValueError(f"expected a scalar-valued piecewise polynomial, got coefficients of shape {c.shape}")
        k = c.shape[0]
        if k > 4:
            if np.any(c[: k - 4] != 0.0):
                raise ValueError(f"expected a piecewise polynomial of degree <= 3, got degree {k - 1}")
            c = c[k - 4:]
        elif k < 4:
            c = np.vstack([np.zeros((4 - k, c.shape[1])), c])
        return cls(np.asarray(pp.x, dtype=np.float64), c.T, source=source)

    # -- queries ----------------------------------------------------------------------------
    @property
    def start(self) -> float:
        """First break [m]: ``r = 0`` before it."""
        return float(self.breaks[0])

    @property
    def end(self) -> float:
        """Last break [m]: ``r = 0`` after it."""
        return float(self.breaks[-1])

    @property
    def n_pieces(self) -> int:
        """Number of cubic pieces ``n``."""
        return int(self.coefs.shape[0])

    def kinks(self) -> np.ndarray:
        """Positions [m] where the slope ``dr/ds`` jumps (by more than :data:`KINK_SLOPE_TOLERANCE`).

        Builders of the library make ``r`` C1 (splines, clamped or tapered ends: no kinks);
        a piecewise-linear profile (``interpolation = "linear"`` of a points profile) has one
        at every vertex whose slope changes, and a profile whose end slope is not 0 one at
        that end (``r' = 0`` outside).  The interaction kernel crosses these with a
        velocity-level (impact) constraint (:func:`~railbridge.model.profile_kernel.kink_crossed`),
        and vehicle results report them as kink events.
        """
        c, b = self.coefs, self.breaks
        h = np.diff(b)
        left = np.concatenate([[0.0], (3.0 * c[:, 0] * h + 2.0 * c[:, 1]) * h + c[:, 2]])
        right = np.concatenate([c[:, 2], [0.0]])
        return b[np.abs(right - left) > KINK_SLOPE_TOLERANCE].copy()

    @property
    def is_zero(self) -> bool:
        """True when ``r`` vanishes everywhere (e.g. :meth:`none`)."""
        return not np.any(self.coefs)

    def __call__(self, s, nu: int = 0):
        """Vectorised evaluation of ``r`` or one of its derivatives.

        Parameters
        ----------
        s : float or array_like
            Track coordinates [m], any shape.
        nu : int, optional
            Derivative order: 0 for ``r`` [m], 1 for ``dr/ds`` [-], 2 for ``d2r/ds2`` [1/m],
            3 for ``d3r/ds3`` [1/m^2].

        Returns
        -------
        float or ndarray
            Same shape as ``s``; zero outside ``[start, end]``.  At a break the piece on the
            right is used, as in :func:`profile_at`.
        """
        from scipy.interpolate import PPoly

        if nu not in (0, 1, 2, 3):
            raise ValueError(f"nu must be 0, 1, 2 or 3, got {nu!r}")
        s_arr = np.asarray(s, dtype=np.float64)
        pp = PPoly(self.coefs.T, self.breaks, extrapolate=False)
        out = pp(s_arr, nu)
        out = np.where(np.isnan(out), 0.0, out)
        return float(out) if out.ndim == 0 else out

    def __eq__(self, other):
        if not isinstance(other, Profile):
            return NotImplemented
        return np.array_equal(self.breaks, other.breaks) and np.array_equal(self.coefs, other.coefs)

    def __hash__(self):
        return hash((self.breaks.tobytes(), self.coefs.tobytes()))
