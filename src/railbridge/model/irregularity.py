"""Vertical track irregularity (rail roughness) descriptions: a cosine defect, measured points,
or a random profile drawn from a published spectrum.

Sign convention (the project's, see the README): ``s`` is the track coordinate [m] along x in
the direction of travel, vertical quantities are positive DOWNWARD.  The irregularity ``r(s)``
[m] is the downward deviation of the running surface from its ideal line: a dip is ``r > 0``,
a bump ``r < 0``.  A wheel in contact sits at ``z = w_rail(s) + r(s)``.

Each description is a frozen dataclass validated on construction; :meth:`Irregularity.profile`
turns it into a :class:`~railbridge.model.profile.Profile` (a piecewise cubic, zero
outside its ends, with ``r`` and ``dr/ds`` vanishing at both ends) that the interaction kernel
samples under every wheel.  "No irregularity" is ``None``; the caller then uses
:meth:`Profile.none() <railbridge.model.profile.Profile.none>` (see :func:`profile_of`).

Random profiles: spectrum and convention
----------------------------------------
The spectra (:data:`SPECTRA`: the German high-speed spectra, the FRA track classes 1-6, user
tables) are in :mod:`railbridge.model.track_spectra`, with their sources.  The SNCF spectrum is
not provided (no reliable constants found; :data:`~railbridge.model.track_spectra.UNAVAILABLE_SPECTRA`).

Convention used here: ``S_v`` is ONE-SIDED in Omega, i.e. the variance of ``r`` in a band is
``sigma^2 = integral of S_v(Omega) dOmega`` over that band (positive Omega only).  The profile
is synthesised by the spectral representation method

    r(s) = scale * sum_k sqrt(2 S_v(Omega_k) dOmega) cos(Omega_k s + phi_k)

with ``n_waves`` frequencies at the midpoints of equal intervals ``dOmega`` of
``[2 pi / wavelength_max, 2 pi / wavelength_min]`` and independent phases ``phi_k`` uniform in
``[0, 2 pi)`` from :func:`numpy.random.default_rng` (seed).  Each cosine of amplitude ``a``
contributes ``a^2 / 2 = S_v dOmega`` to the variance, hence the factor 2.  Readers who take
the spectrum as two-sided (variance = twice the one-sided integral) obtain it with
``scale = sqrt(2)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import FieldError
from .profile import Profile
from .track_spectra import FRA_CLASS_SPEED_KMH, SPECTRA, UNAVAILABLE_SPECTRA, FRASpectrum, TableSpectrum, TrackSpectrum


__all__ = [
    "Irregularity",
    "CosineIrregularity",
    "PointsIrregularity",
    "RandomIrregularity",
    "TrackSpectrum",
    "FRASpectrum",
    "TableSpectrum",
    "SPECTRA",
    "IRREGULARITY_KINDS",
    "END_TOLERANCE",
    "profile_of",
]


#: Largest |r| [m] accepted at the first and last point of a ``points`` profile (they are then
#: set to exactly 0): a wheel must not meet a step where the profile starts or ends.
END_TOLERANCE = 1e-9

#: Cubic pieces per wavelength of a cosine defect.  A clamped cubic spline through the exact
#: values has a second-derivative error of about (2 pi / m)^2 / 12 of the peak r''; with
#: m = 128 that is 2e-4 (measured, tested < 1e-3), r' is exact to 1e-6 and r to 1e-8.
COSINE_PIECES_PER_WAVELENGTH = 128

#: Fewest samples per shortest wavelength of a random profile: the spline's second
#: derivative at ``wavelength_min`` is then within about 3 % (20 samples, the default: 1 %).
MIN_SAMPLES_PER_WAVELENGTH = 10




def _number(value, what: str, unit: str, *, positive=False, minimum=None, nonzero=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise FieldError(what, f"{what} must be a number [{unit}], got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise FieldError(what, f"{what} must be finite, got {v!r}")
    if positive and not v > 0:
        raise FieldError(what, f"{what} must be > 0 {unit}, got {v:g}")
    if minimum is not None and v < minimum:
        raise FieldError(what, f"{what} must be >= {minimum:g} {unit}, got {v:g}")
    if nonzero and v == 0:  # the cosine's amplitude
        raise FieldError(what, f"{what} must not be 0 (peak r in m: > 0 a dip, < 0 a bump; positive downward)")
    return v


def _integer(value, what: str, *, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise FieldError(what, f"{what} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _extent(extent) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in extent)
    except (TypeError, ValueError):
        raise ValueError(f"extent must be a pair (x_start, x_end) in m, got {extent!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and b > a):
        raise ValueError(f"extent must be a pair x_start < x_end in m, got {extent!r}")
    return a, b


def _outside(what: str, a: float, b: float, extent, window) -> list[str]:
    """A deterministic defect over ``[a, b]`` that lies off the running line or the window."""
    x0, x1 = extent
    if b <= x0 or a >= x1:
        return [f"the {what} [{a:g}, {b:g}] m lies outside the running line [{x0:g}, {x1:g}] m: no wheel meets it"]
    w0, w1 = window
    if b <= w0 or a >= w1:
        return [f"the {what} [{a:g}, {b:g}] m lies outside the stretch where vehicle results are taken "
                f"[{w0:g}, {w1:g}] m: no reported result sees it"]
    return []


# -- descriptions -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Irregularity:
    """Base of the irregularity descriptions; see the subclasses and :data:`IRREGULARITY_KINDS`."""

    kind: ClassVar[str] = ""

    @property
    def shortest_wavelength(self) -> float:
        """The shortest wavelength [m] the profile holds: what the time step must resolve
        (:func:`railbridge.guards.irregularity_warnings`)."""
        raise NotImplementedError

    @property
    def speed_class(self) -> tuple[str, float] | None:
        """``(track class, highest speed [km/h] it is kept for)`` where the spectrum says so
        (the FRA classes: ``("FRA class 6 ('fra-6')", 177.0)``), else None."""
        return None

    def notes(self, extent: tuple[float, float], window: tuple[float, float]) -> list[str]:
        """What a run should be told about this irregularity on the running line ``extent``
        [m] when vehicle results are taken over ``window`` [m] (:func:`railbridge.solve.vehicle_window`):
        a defect that no reported wheel meets, a random profile tapered inside the window,
        or begun before the line, or repeating."""
        return []

    def profile(self, extent: tuple[float, float]) -> "Profile":
        """The piecewise-cubic profile of this irregularity.

        Parameters
        ----------
        extent : (float, float)
            ``(x_start, x_end)`` [m] of the modelled running line, used for defaults and
            checks.

        Returns
        -------
        Profile
            ``r(s)`` [m], positive downward, zero outside its breaks, with ``r`` and ``dr/ds``
            zero at both ends.
        """
        raise NotImplementedError


@dataclass(frozen=True)
class CosineIrregularity(Irregularity):
    """A full-cosine dip (or bump), repeated ``count`` times.

    ``r(s) = amplitude / 2 * (1 - cos(2 pi (s - start) / wavelength))`` for
    ``start <= s <= start + count * wavelength``, 0 elsewhere: ``r`` and ``dr/ds`` are
    continuous, ``d2r/ds2`` jumps by ``amplitude / 2 * (2 pi / wavelength)^2`` at both ends.

    Parameters
    ----------
    wavelength : float
        Length of one cosine wave [m], > 0.
    amplitude : float
        Peak value of ``r`` [m], non-zero: > 0 a dip, < 0 a bump (positive downward).
    start : float
        Track coordinate where the defect begins [m].
    count : int, optional
        Number of consecutive waves, >= 1 (default 1).
    """

    kind: ClassVar[str] = "cosine"

    wavelength: float
    amplitude: float
    start: float
    count: int = 1

    def __post_init__(self):
        object.__setattr__(self, "wavelength", _number(self.wavelength, "wavelength", "m", positive=True))
        object.__setattr__(self, "amplitude", _number(self.amplitude, "amplitude", "m", nonzero=True))
        object.__setattr__(self, "start", _number(self.start, "start", "m"))
        object.__setattr__(self, "count", _integer(self.count, "count", minimum=1))

    @property
    def end(self) -> float:
        """Track coordinate where the defect ends [m]."""
        return self.start + self.count * self.wavelength

    def exact(self, s, nu: int = 0):
        """Closed form of ``r`` (``nu = 0``), ``dr/ds`` (1) or ``d2r/ds2`` (2) at ``s`` [m].

        Zero outside ``[start, end]``; used by the tests and for checks.
        """
        s = np.asarray(s, dtype=np.float64)
        k = 2.0 * math.pi / self.wavelength
        phase = k * (s - self.start)
        half = 0.5 * self.amplitude
        inside = (s >= self.start) & (s <= self.end)
        if nu == 0:
            v = half * (1.0 - np.cos(phase))
        elif nu == 1:
            v = half * k * np.sin(phase)
        elif nu == 2:
            v = half * k * k * np.cos(phase)
        else:
            raise ValueError(f"nu must be 0, 1 or 2, got {nu!r}")
        return np.where(inside, v, 0.0)

    @property
    def shortest_wavelength(self) -> float:
        return self.wavelength

    def notes(self, extent: tuple[float, float], window: tuple[float, float]) -> list[str]:
        return _outside("cosine irregularity", self.start, self.end, _extent(extent), window)

    def profile(self, extent: tuple[float, float]) -> "Profile":
        from scipy.interpolate import CubicSpline

        _extent(extent)
        n = COSINE_PIECES_PER_WAVELENGTH * self.count
        u = np.linspace(0.0, float(self.count), n + 1)  # in wavelengths
        s = self.start + self.wavelength * u
        s[-1] = self.end
        r = 0.5 * self.amplitude * (1.0 - np.cos(2.0 * math.pi * u))
        r[0] = r[-1] = 0.0
        spline = CubicSpline(s, r, bc_type=((1, 0.0), (1, 0.0)))  # r' = 0 at both ends (exact)
        P = Profile
        return P.from_ppoly(
            spline,
            source=f"cosine irregularity: {self.count} x {self.wavelength:g} m, amplitude {self.amplitude:g} m "
            f"from x = {self.start:g} m",
        )


@dataclass(frozen=True)
class PointsIrregularity(Irregularity):
    """A profile through given points: a cubic spline with clamped ends (``r' = 0`` there), or
    the polyline through them.

    Parameters
    ----------
    x : sequence of float, (n,)
        Track coordinates [m], strictly increasing, ``n >= 2``.
    r : sequence of float, (n,)
        Irregularity at ``x`` [m], positive downward (a dip is > 0).  The first and last
        values must be 0 (|r| <= :data:`END_TOLERANCE`) so that wheels do not meet a step.
    scale : float, optional
        Factor applied to ``r`` (default 1), >= 0.
    source : str, optional
        Where the points come from (e.g. a file name), for messages and reports.
    interpolation : {"spline", "linear"}, optional
        ``"spline"`` (default): the clamped cubic spline, smooth (C2).  ``"linear"``: straight
        lines between the points, so the running surface kinks at every point where the slope
        changes (a welded joint, a dipped rail end): wheels cross these with an impact, and
        vehicle results report them as kink events (README, "Contact forces at kinks").

    Notes
    -----
    ``x`` and ``r`` are stored as tuples of floats.  ``r = 0`` outside ``[x[0], x[-1]]``.
    """

    kind: ClassVar[str] = "points"

    x: Sequence[float] | np.ndarray
    r: Sequence[float] | np.ndarray
    scale: float = 1.0
    source: str = ""
    interpolation: str = "spline"

    def __post_init__(self):
        where = f" ({self.source})" if self.source else ""
        try:
            x = np.array(self.x, dtype=np.float64)
            r = np.array(self.r, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"x and r must be sequences of numbers{where}: {exc}") from None
        if x.ndim != 1 or r.ndim != 1:
            raise ValueError(f"x and r must be 1-D sequences{where}")
        if x.size != r.size:
            raise FieldError("r", f"must have as many values as x ({x.size}){where}, got {r.size}")
        if x.size < 2:
            raise ValueError(f"a points profile needs at least 2 points{where}, got {x.size}")
        for name, a in (("x", x), ("r", r)):
            if not np.all(np.isfinite(a)):
                i = int(np.argmax(~np.isfinite(a)))
                raise FieldError(f"{name}[{i}]", f"{name}[{i}] must be finite{where}, got {a[i]!r}")
        steps = np.diff(x)
        if np.any(steps <= 0):
            i = int(np.argmax(steps <= 0)) + 1
            raise FieldError(
                f"x[{i}]", f"x must be strictly increasing{where}; x[{i}] = {x[i]:g} m follows x[{i - 1}] = {x[i - 1]:g} m"
            )
        for i in (0, x.size - 1):
            if abs(r[i]) > END_TOLERANCE:
                raise FieldError(
                    f"r[{i}]", f"r[{i}] = {r[i]:g} m at x = {x[i]:g} m{where}: the profile must start and end at 0 "
                    f"so that wheels do not meet a step (|r| <= {END_TOLERANCE:g} m at both ends)"
                )
        object.__setattr__(self, "x", tuple(float(v) for v in x))
        object.__setattr__(self, "r", tuple(float(v) for v in r))
        object.__setattr__(self, "scale", _number(self.scale, "scale", "-", minimum=0.0))
        if not isinstance(self.source, str):
            raise ValueError(f"source must be a string, got {self.source!r}")
        if self.interpolation not in ("spline", "linear"):
            raise ValueError(f"interpolation must be 'spline' or 'linear'{where}, got {self.interpolation!r}")

    @property
    def shortest_wavelength(self) -> float:
        """Twice the closest spacing of the points (the shortest wave they can describe)."""
        return 2.0 * float(np.min(np.diff(self.x)))

    def notes(self, extent: tuple[float, float], window: tuple[float, float]) -> list[str]:
        return _outside("points irregularity", self.x[0], self.x[-1], _extent(extent), window)

    def profile(self, extent: tuple[float, float]) -> "Profile":
        from scipy.interpolate import CubicSpline

        _extent(extent)
        x = np.array(self.x)
        r = self.scale * np.array(self.r)
        r[0] = r[-1] = 0.0
        label = f"points irregularity ({x.size} points" + (f", {self.source}" if self.source else "") + ")"
        if self.interpolation == "linear":
            coefs = np.zeros((x.size - 1, 4))
            coefs[:, 2] = np.diff(r) / np.diff(x)
            coefs[:, 3] = r[:-1]
            return Profile(x, coefs, source=label.replace(" points", " points, linear"))
        spline = CubicSpline(x, r, bc_type="clamped")
        return Profile.from_ppoly(spline, source=label)


@dataclass(frozen=True)
class RandomIrregularity(Irregularity):
    """A random profile with a published spectrum, reproducible from its seed.

    Spectrum, PSD convention and synthesis: see the module docstring.  The realisation is a
    function of the absolute track coordinate: the same seed and band give the same ``r(s)``
    at the same ``s`` whatever ``start`` and ``end`` (apart from the taper).

    Parameters
    ----------
    psd : str or TableSpectrum
        Spectrum name, a key of :data:`SPECTRA` (``"german-low"``, ``"german-high"``,
        ``"fra-1"`` ... ``"fra-6"``), or a user table
        (:class:`~railbridge.model.track_spectra.TableSpectrum`), whose range must contain the
        band.
    seed : int
        Seed of :func:`numpy.random.default_rng` for the phases, >= 0 (required, for
        reproducibility).
    start, end : float, optional
        Track coordinates [m] of the profile; default: the extent passed to :meth:`profile`.
    wavelength_min : float, optional
        Shortest wavelength [m] (default 1.0).
    wavelength_max : float, optional
        Longest wavelength [m] (default 80.0): the upper limit of the band in which these
        spectra are usually applied (e.g. Guo et al. 2012) and of the EN 13848 D2 band (25 to
        70 m) rounded up; at 360 km/h it is excited at 1.25 Hz, below the car-body and bridge
        frequencies of interest, while still longer waves mostly shift the car body rigidly.
        It may be longer than ``end - start``: the profile is then a window of the same process
        (:meth:`notes`).
    spacing : float, optional
        Sample spacing [m] of the spline fit; default ``wavelength_min / 20`` (0.05 m).  At
        most ``wavelength_min / 10``.
    taper : float, optional
        Length [m] of the cosine taper at each end (default 5.0), > 0: ``r`` is multiplied by
        ``(1 - cos(pi u)) / 2`` with ``u`` the distance to the end over ``taper``, so that
        ``r`` and ``dr/ds`` are 0 at both ends.
    n_waves : int, optional
        Number of harmonic components (default 2000), >= 1.  The pattern of the sum repeats
        after ``2 pi / dOmega = 2 pi n_waves / (Omega_max - Omega_min)`` (2025 m with the
        defaults; its envelope is periodic, the waves shift by a common phase); :meth:`notes`
        says when the profile is longer.
    scale : float, optional
        Factor on ``r`` (default 1), >= 0.
    """

    kind: ClassVar[str] = "random"

    psd: str | TableSpectrum
    seed: int
    start: float | None = None
    end: float | None = None
    wavelength_min: float = 1.0
    wavelength_max: float = 80.0
    spacing: float | None = None
    taper: float = 5.0
    n_waves: int = 2000
    scale: float = 1.0

    def __post_init__(self):
        if not isinstance(self.psd, TableSpectrum):
            if isinstance(self.psd, str) and self.psd in UNAVAILABLE_SPECTRA:
                raise ValueError(f"psd {self.psd!r}: {UNAVAILABLE_SPECTRA[self.psd]}")
            if not isinstance(self.psd, str) or self.psd not in SPECTRA:
                raise ValueError(f"unknown psd {self.psd!r}; expected one of {', '.join(map(repr, SPECTRA))} "
                                 "or a TableSpectrum")
        object.__setattr__(self, "seed", _integer(self.seed, "seed", minimum=0))
        for name in ("start", "end"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, _number(v, name, "m"))
        if self.start is not None and self.end is not None and not self.end > self.start:
            raise FieldError("end", f"must be > start ({self.start:g} m), got {self.end:g}")
        lmin = _number(self.wavelength_min, "wavelength_min", "m", positive=True)
        lmax = _number(self.wavelength_max, "wavelength_max", "m", positive=True)
        if not lmax > lmin:
            raise FieldError("wavelength_max", f"must be > wavelength_min ({lmin:g} m), got {lmax:g}")
        object.__setattr__(self, "wavelength_min", lmin)
        object.__setattr__(self, "wavelength_max", lmax)
        if isinstance(self.psd, TableSpectrum):
            lo, hi = self.psd.range
            for key, w, ok in (("wavelength_min", 2 * math.pi / lmin, 2 * math.pi / lmin <= hi * (1 + 1e-9)),
                               ("wavelength_max", 2 * math.pi / lmax, 2 * math.pi / lmax >= lo * (1 - 1e-9))):
                if not ok:
                    raise FieldError(key, f"the band {lmin:g} to {lmax:g} m reaches {w:.4g} rad/m, outside the PSD "
                                          f"table ({lo:.4g} to {hi:.4g} rad/m, i.e. wavelengths {2 * math.pi / hi:.4g} "
                                          f"to {2 * math.pi / lo:.4g} m; zero outside it: a band not inside the PSD "
                                          "table misses the waves there): set wavelength_min and "
                                          "wavelength_max inside the table, or extend it")
        if self.spacing is not None:
            sp = _number(self.spacing, "spacing", "m", positive=True)
            if sp > lmin / MIN_SAMPLES_PER_WAVELENGTH:
                raise FieldError(
                    "spacing", f"must be <= wavelength_min / {MIN_SAMPLES_PER_WAVELENGTH} "
                    f"({lmin / MIN_SAMPLES_PER_WAVELENGTH:g} m) to resolve the shortest waves, got {sp:g}"
                )
            object.__setattr__(self, "spacing", sp)
        object.__setattr__(self, "taper", _number(self.taper, "taper", "m", positive=True))
        object.__setattr__(self, "n_waves", _integer(self.n_waves, "n_waves", minimum=1))
        object.__setattr__(self, "scale", _number(self.scale, "scale", "-", minimum=0.0))

    @property
    def spectrum(self) -> TrackSpectrum | FRASpectrum | TableSpectrum:
        """The spectrum: named by ``psd`` in :data:`SPECTRA`, or the table itself."""
        return self.psd if isinstance(self.psd, TableSpectrum) else SPECTRA[self.psd]

    @property
    def band(self) -> tuple[float, float]:
        """``(Omega_min, Omega_max)`` [rad/m] of the synthesised band."""
        return 2.0 * math.pi / self.wavelength_max, 2.0 * math.pi / self.wavelength_min

    def variance(self) -> float:
        """Target variance [m^2] of ``r`` (away from the tapers): ``scale^2`` times the integral
        of the spectrum over :attr:`band`."""
        return self.scale**2 * self.spectrum.variance(*self.band)

    def harmonics(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The harmonic components ``(omega [rad/m], amplitude [m], phase [rad])``, each (n_waves,).

        ``r(s) = sum amplitude * cos(omega * s + phase)`` before the taper; ``amplitude``
        includes ``scale``.
        """
        w0, w1 = self.band
        dw = (w1 - w0) / self.n_waves
        omega = w0 + (np.arange(self.n_waves) + 0.5) * dw
        amp = self.scale * np.sqrt(2.0 * self.spectrum.density(omega) * dw)
        phase = np.random.default_rng(self.seed).uniform(0.0, 2.0 * math.pi, self.n_waves)
        return omega, amp, phase

    @property
    def shortest_wavelength(self) -> float:
        return self.wavelength_min

    @property
    def speed_class(self) -> tuple[str, float] | None:
        """The FRA class and its speed (:data:`~railbridge.model.track_spectra.FRA_CLASS_SPEED_KMH`)."""
        if isinstance(self.psd, str) and self.psd.startswith("fra-"):
            return f"FRA class {self.psd[4:]} ({self.psd!r})", FRA_CLASS_SPEED_KMH[int(self.psd[4:])]
        return None

    @property
    def period(self) -> float:
        """Length [m] after which the sum of the harmonics repeats, ``2 pi n_waves / (Omega_max - Omega_min)``."""
        w0, w1 = self.band
        return 2.0 * math.pi * self.n_waves / (w1 - w0)

    def notes(self, extent: tuple[float, float], window: tuple[float, float]) -> list[str]:
        """A taper inside the window (results there are on a profile ramped in from 0, not on the
        spectrum), a profile begun before (or ended after) the running line (the wheels meet
        it with r != 0 there, a step), a pattern that repeats.

        Waves up to ``wavelength_max`` longer than the profile are not a note: the realisation
        is a function of the absolute coordinate, so a short profile is a window of the same
        stationary process, and its own RMS scatters from seed to seed as that of a short piece
        of real track does (README: run several seeds)."""
        x0, x1 = _extent(extent)
        a = x0 if self.start is None else self.start
        b = x1 if self.end is None else self.end
        out = []
        if a < x0 - 1e-9 or b > x1 + 1e-9:
            out.append(
                f"the random irregularity [{a:g}, {b:g}] m reaches beyond the running line [{x0:g}, {x1:g}] m: wheels "
                f"meet it where the line begins or ends with r != 0, a step; keep start and end inside the line")
        w0, w1 = window
        if a + self.taper > w0 + 1e-9 or b - self.taper < w1 - 1e-9:
            out.append(
                f"the random irregularity is tapered to 0 over taper = {self.taper:g} m at each end of [{a:g}, {b:g}] m, "
                f"inside the stretch where vehicle results are taken [{w0:g}, {w1:g}] m: results there are on a profile "
                f"ramped in from 0, not on the spectrum; give the track approaches of at least "
                f"{2 * self.taper:g} m (then the tapers lie outside it), or a shorter taper")
        if b - a > self.period:
            out.append(
                f"the random profile ({b - a:g} m) is longer than the period of its {self.n_waves} harmonics "
                f"({self.period:g} m): its pattern repeats; raise n_waves")
        return out

    def samples(self, extent: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        """The tapered samples the spline goes through: ``(s [m], r [m])``, each (m + 1,)."""
        x0, x1 = _extent(extent)
        a = x0 if self.start is None else self.start
        b = x1 if self.end is None else self.end
        if not b > a:
            raise ValueError(f"the random irregularity's end ({b:g} m) must be > its start ({a:g} m)")
        length = b - a
        if 2.0 * self.taper > length:
            raise ValueError(
                f"the profile [{a:g}, {b:g}] m is shorter than twice the taper ({self.taper:g} m)"
            )
        spacing = self.spacing if self.spacing is not None else self.wavelength_min / 20.0
        m = max(int(math.ceil(length / spacing)), 2)
        s = np.linspace(a, b, m + 1)
        r = _harmonic_sum(s, *self.harmonics())
        u = np.minimum(s - a, b - s) / self.taper
        w = np.where(u < 1.0, 0.5 * (1.0 - np.cos(math.pi * np.clip(u, 0.0, 1.0))), 1.0)
        r = r * w
        r[0] = r[-1] = 0.0
        return s, r

    def profile(self, extent: tuple[float, float]) -> "Profile":
        from scipy.interpolate import CubicSpline

        s, r = self.samples(extent)
        spline = CubicSpline(s, r, bc_type="clamped")
        return Profile.from_ppoly(
            spline,
            source=f"random irregularity {self.spectrum.name}"
            + (f" ({self.psd.source})" if isinstance(self.psd, TableSpectrum) and self.psd.source else "")
            + f", seed {self.seed}, wavelengths {self.wavelength_min:g}-"
            f"{self.wavelength_max:g} m" + (f", scale {self.scale:g}" if self.scale != 1.0 else ""),
        )


def _harmonic_sum(s: np.ndarray, omega: np.ndarray, amp: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """``sum_k amp_k cos(omega_k s_j + phase_k)`` on a uniform grid ``s``, exactly but fast.

    Splitting ``s_j = base_b + t_i`` (blocks of ``B`` samples) turns the double sum into one
    complex matrix product, ``Re(C @ E)`` with ``C[b, k] = amp_k exp(i (omega_k base_b +
    phase_k))`` and ``E[k, i] = exp(i omega_k t_i)``: ``(n_blocks + B) * n_waves`` complex
    exponentials instead of ``n_samples * n_waves`` cosines, and a BLAS product.
    """
    n = s.size
    ds = (s[-1] - s[0]) / (n - 1) if n > 1 else 0.0
    B = max(int(math.sqrt(n)), 1)
    n_blocks = -(-n // B)
    t = ds * np.arange(B)
    E = np.exp(1j * np.outer(omega, t))  # (n_waves, B)
    base = s[0] + ds * B * np.arange(n_blocks)
    out = np.empty(n_blocks * B)
    rows = max(1, (1 << 22) // max(omega.size, 1))  # cap C at ~64 MB
    for b0 in range(0, n_blocks, rows):
        b1 = min(n_blocks, b0 + rows)
        C = amp * np.exp(1j * (np.outer(base[b0:b1], omega) + phase))  # (rows, n_waves)
        out[b0 * B: b1 * B] = (C @ E).real.ravel()
    return out[:n]


#: Irregularity classes by the ``kind`` of the case file.
IRREGULARITY_KINDS: dict[str, type[Irregularity]] = {
    cls.kind: cls for cls in (CosineIrregularity, PointsIrregularity, RandomIrregularity)
}


def profile_of(irregularity: Irregularity | None, extent: tuple[float, float]) -> "Profile":
    """The profile of ``irregularity`` over ``extent`` [m], or the zero profile for ``None``."""
    if irregularity is None:
        return Profile.none()
    return irregularity.profile(extent)
