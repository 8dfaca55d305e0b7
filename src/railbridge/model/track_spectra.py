"""Spectra of the vertical track profile: the German high-speed spectra, the FRA track classes
and user tables (:data:`SPECTRA` by name).

Every spectrum here follows the convention of :mod:`railbridge.model.irregularity`: ``S(Omega)``
[m^2/(rad/m)] is ONE-SIDED in the spatial angular frequency ``Omega`` [rad/m], so the variance
of ``r`` in a band is ``integral of S(Omega) dOmega`` over it (positive ``Omega`` only), and a
random profile is ``sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k s + phi_k)``.  Each spectrum
has :meth:`density` and a closed-form :meth:`variance` (tested against quadrature).

German high-speed track spectra, vertical profile
-------------------------------------------------
The German high-speed track spectra for the vertical profile (longitudinal level)
(``"german-low"``, ``"german-high"``),

    S_v(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2) (Omega^2 + Omega_c^2))   [m^2/(rad/m)]

with Omega the spatial angular frequency [rad/m] and

=================  ================  ==============  ===============
level              A_v [m rad]       Omega_c [rad/m]  Omega_r [rad/m]
=================  ================  ==============  ===============
low disturbance    4.032e-7          0.8246           0.0206
high disturbance   10.80e-7          0.8246           0.0206
=================  ================  ==============  ===============

Sources: W. Zhai, *Vehicle-Track Coupled Dynamics*, Springer (the usual citation of these
spectra); W.W. Guo, H. Xia, G. De Roeck, K. Liu, "Integral model for train-track-bridge
interaction on the Sesia viaduct: dynamic simulation and critical assessment", Computers &
Structures 112-113 (2012) 205-216, doi:10.1016/j.compstruc.2012.09.001, as quoted with the
low-disturbance values above in the TTB-2D train-track-bridge tool (D. Cantero, SoftwareX 20,
2022; file ``A04_Options.m`` of github.com/DanielCanteroNTNU/TTB-2D).  Both levels (A_v =
4.032e-7 and 10.80e-7, same Omega_c and Omega_r) were cross-checked against independent public
implementations of the same spectra.

FRA track classes (US Federal Railroad Administration), vertical profile
------------------------------------------------------------------------

    S_v(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)),   k = 0.25

with the published constants in **cm^2 rad/m** (so ``S_v`` comes out in cm^2/(rad/m)) and
``Omega`` in rad/m:

=====  =====================  ===============
class  A_v [cm^2 rad/m]       Omega_c [rad/m]
=====  =====================  ===============
1      1.2107                 0.8245
2      1.0181                 0.8245
3      0.6816                 0.8245
4      0.5376                 0.8245
5      0.2095                 0.8245
6      0.0339                 0.8245
=====  =====================  ===============

Class 6 is the best-kept track (the FRA classes rise with the permitted speed).  Here the
constants are converted to SI once, ``A_v [m^2 rad/m] = 1e-4 A_v [cm^2 rad/m]``, and ``S_v``
is in m^2/(rad/m).  Sources and confidence: the analytical representation of US track
geometry is FRA report DOT/FRA/ORD-83/03.1 (A. Hamid, K. Rasmussen, M. Baluja, T-L. Yang,
"Analytical descriptions of track geometry variations", ENSCO for the FRA, 1983,
https://www.fra.dot.gov/eLib/details/L16793); the form above with k = 0.25 and the table is
the one reproduced in the vehicle-dynamics literature after V.K. Garg and R.V. Dukkipati,
*Dynamics of Railway Vehicle Systems*, Academic Press (1984).  The table was not re-read in
either original here: it is tagged **[M]** (a standard value widely reproduced), and was
cross-checked against an independent public implementation (a TTB-2D-based MATLAB study whose
configuration holds ``A_v = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339]``, ``k = 0.25``,
``Omega_c = 0.8245 rad/m`` and the factor 1e-4 from cm^2 to m^2) and, for class 5, the
default ``A_v = 2.095e-5 m^2 rad/m`` of the TU Delft STEM/UVEC rail-irregularity code.  The
unit of the formula (cm^2/(rad/m) with the constants as published) is the one a SIMPACK user
forum thread on FRA vertical irregularities reads from it (3dswym.3dexperience.3ds.com,
"Track irregularity input for SIMPACK").

The SNCF spectrum is **not** provided: no reliable public source of its constants was found
(:data:`UNAVAILABLE_SPECTRA`); give it as a table if you have them.

User tables
-----------
:class:`TableSpectrum` interpolates given points ``(Omega_i, S_i)`` log-log (a power law
between neighbouring points); it is zero outside its range, and a random profile's band must
lie inside it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["TrackSpectrum", "FRASpectrum", "TableSpectrum", "SPECTRA", "FRA_SPECTRA", "FRA_A_V_CM2", "FRA_OMEGA_C", "FRA_K",
           "FRA_CLASS_SPEED_KMH", "UNAVAILABLE_SPECTRA"]

#: FRA roughness constants of the vertical profile per track class [cm^2 rad/m] [M].
FRA_A_V_CM2: dict[int, float] = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}
#: FRA break frequency of the vertical profile, every class [rad/m] [M].
FRA_OMEGA_C = 0.8245
#: Factor of the FRA form [-].
FRA_K = 0.25
#: The highest speed an FRA track class is maintained for [km/h]: the maximum allowable
#: operating speed of passenger trains, 49 CFR 213.9(a) (classes 1-5: 15, 30, 60, 80, 90 mph)
#: and 213.307(a) (class 6: 110 mph), at 1.609344 km/h per mph.  The spectra describe track
#: kept to that class: above its speed the track is rougher than any line run that fast.
FRA_CLASS_SPEED_KMH: dict[int, float] = {c: mph * 1.609344 for c, mph in
                                         {1: 15, 2: 30, 3: 60, 4: 80, 5: 90, 6: 110}.items()}
#: cm^2 -> m^2.
_CM2 = 1e-4

_FRA_SOURCE = (
    "FRA track class {c}, vertical profile: S = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)), k = 0.25, "
    "A_v = {a} cm^2 rad/m, Omega_c = 0.8245 rad/m (FRA DOT/FRA/ORD-83/03.1, Hamid et al. 1983, as reproduced by "
    "Garg & Dukkipati 1984) [M]"
)

#: Spectra named in the literature that this version does not provide, and why.
UNAVAILABLE_SPECTRA: dict[str, str] = {
    "sncf": (
        "the SNCF spectrum is not provided: no reliable public source of its constants was found for this "
        "version; if you have them, give the spectrum as psd = \"table\" (psd_omega or psd_wavelength with psd_S) "
        "or psd = \"file\""
    ),
}


def _positive(name: str, v) -> float:
    number = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
    if not number or not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class FRASpectrum:
    """The FRA vertical-profile spectrum of one track class (module docstring), in SI.

    Parameters
    ----------
    name : str
        ``"fra-1"`` ... ``"fra-6"``.
    A_v : float
        Roughness constant [m^2 rad/m] (the published cm^2 rad/m value times 1e-4).
    omega_c : float
        Break frequency [rad/m].
    k : float
        Factor of the form (0.25).
    source : str
    """

    name: str
    A_v: float
    omega_c: float
    k: float
    source: str

    def __post_init__(self):
        for f in ("A_v", "omega_c", "k"):
            object.__setattr__(self, f, _positive(f"FRASpectrum.{f}", getattr(self, f)))

    @classmethod
    def of_class(cls, track_class: int) -> "FRASpectrum":
        """The spectrum of FRA track class 1 to 6."""
        if track_class not in FRA_A_V_CM2:
            raise ValueError(f"FRA track classes are 1 to 6, got {track_class!r}")
        a = FRA_A_V_CM2[track_class]
        return cls(f"fra-{track_class}", a * _CM2, FRA_OMEGA_C, FRA_K, _FRA_SOURCE.format(c=track_class, a=a))

    def density(self, omega):
        """``S_v(Omega)`` [m^2/(rad/m)] at ``omega`` [rad/m] (> 0; any shape)."""
        w2 = np.square(np.asarray(omega, dtype=np.float64))
        return self.k * self.A_v * self.omega_c**2 / (w2 * (w2 + self.omega_c**2))

    def variance(self, omega_min: float, omega_max: float) -> float:
        """Variance [m^2] in ``[omega_min, omega_max]`` (> 0) [rad/m], closed form:
        ``Omega_c^2 / (W^2 (W^2 + Omega_c^2)) = 1/W^2 - 1/(W^2 + Omega_c^2)``, whose primitive
        is ``-1/W - atan(W / Omega_c) / Omega_c``."""
        c = self.omega_c

        def primitive(w):
            return self.k * self.A_v * (-1.0 / w - math.atan(w / c) / c)

        return primitive(omega_max) - primitive(omega_min)


@dataclass(frozen=True)
class TableSpectrum:
    """A spectrum given by points, interpolated log-log (a power law between neighbours).

    Parameters
    ----------
    omega : sequence of float, (n,)
        Spatial angular frequencies [rad/m], strictly increasing, > 0, n >= 2.
    S : sequence of float, (n,)
        One-sided ``S(Omega)`` [m^2/(rad/m)] at ``omega``, > 0.
    name : str
        ``"table"`` or ``"file"`` (the ``psd`` of the case file).
    source : str
        Where the points come from (a file name), for messages and reports.

    Notes
    -----
    Zero outside ``[omega[0], omega[-1]]``.  Tuples of floats are stored.
    """

    omega: Sequence[float] | np.ndarray  # stored as tuples of float
    S: Sequence[float] | np.ndarray
    name: str = "table"
    source: str = ""

    def __post_init__(self):
        where = f" ({self.source})" if self.source else ""
        try:
            w = np.array(self.omega, dtype=np.float64)
            S = np.array(self.S, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"the PSD table must hold numbers{where}: {exc}") from None
        if w.ndim != 1 or S.ndim != 1 or w.size != S.size:
            raise ValueError(f"the PSD table needs as many S values as frequencies{where}, got {w.size} and {S.size}")
        if w.size < 2:
            raise ValueError(f"the PSD table needs at least 2 points{where}, got {w.size}")
        for name, a in (("frequency", w), ("S", S)):
            bad = ~(np.isfinite(a) & (a > 0))
            if np.any(bad):
                i = int(np.argmax(bad))
                raise ValueError(f"PSD table point {i}: {name} must be finite and > 0 (log-log interpolation){where}, "
                                 f"got {a[i]!r}")
        if np.any(np.diff(w) <= 0):
            i = int(np.argmax(np.diff(w) <= 0)) + 1
            raise ValueError(f"the PSD table's frequencies must be strictly monotonic{where}; point {i} "
                             f"({w[i]:g} rad/m) does not follow point {i - 1} ({w[i - 1]:g} rad/m)")
        object.__setattr__(self, "omega", tuple(float(v) for v in w))
        object.__setattr__(self, "S", tuple(float(v) for v in S))

    @property
    def range(self) -> tuple[float, float]:
        """``(Omega_first, Omega_last)`` [rad/m] of the table."""
        return self.omega[0], self.omega[-1]

    def _powers(self):
        w, S = np.array(self.omega), np.array(self.S)
        p = np.diff(np.log(S)) / np.diff(np.log(w))  # exponent of each segment
        return w, S, p

    def density(self, omega):
        """``S(Omega)`` [m^2/(rad/m)]: the power law through the neighbouring points; 0
        outside the table."""
        x = np.asarray(omega, dtype=np.float64)
        w, S, p = self._powers()
        xs = np.clip(x, w[0], w[-1])
        i = np.clip(np.searchsorted(w, xs, side="right") - 1, 0, w.size - 2)
        v = S[i] * (xs / w[i]) ** p[i]
        return np.where((x >= w[0]) & (x <= w[-1]), v, 0.0)

    def variance(self, omega_min: float, omega_max: float) -> float:
        """Variance [m^2] in the band, closed form: on a segment ``S_i (W/W_i)^p`` integrates
        to ``S_i W_i ((W/W_i)^(p+1)) / (p+1)`` (``S_i W_i ln(W/W_i)`` for p = -1)."""
        w, S, p = self._powers()
        lo, hi = max(omega_min, w[0]), min(omega_max, w[-1])
        total = 0.0
        for i in range(w.size - 1):
            a, b = max(lo, w[i]), min(hi, w[i + 1])
            if b <= a:
                continue
            q = p[i] + 1.0
            if abs(q) < 1e-12:
                total += S[i] * w[i] * math.log(b / a)
            else:
                total += S[i] * w[i] / q * ((b / w[i]) ** q - (a / w[i]) ** q)
        return float(total)


#: The FRA spectra by name (``"fra-1"`` ... ``"fra-6"``).
FRA_SPECTRA: dict[str, FRASpectrum] = {f"fra-{c}": FRASpectrum.of_class(c) for c in FRA_A_V_CM2}


@dataclass(frozen=True)
class TrackSpectrum:
    """A track-irregularity spectrum of the German type (module docstring).

    Parameters
    ----------
    name : str
        Key in :data:`SPECTRA` (``"german-low"``, ``"german-high"``).
    A_v : float
        Roughness constant [m rad].
    omega_c, omega_r : float
        Cut-off frequencies [rad/m].
    source : str
        Citation.

    Notes
    -----
    One-sided in Omega: the variance in a band is the integral of :meth:`density` over it.
    """

    name: str
    A_v: float
    omega_c: float
    omega_r: float
    source: str

    def __post_init__(self):
        for f in ("A_v", "omega_c", "omega_r"):
            _positive(f"TrackSpectrum.{f}", getattr(self, f))
        if self.omega_r == self.omega_c:
            raise ValueError("TrackSpectrum.omega_r must differ from omega_c")

    def density(self, omega):
        """``S_v(Omega)`` [m^2/(rad/m)] at ``omega`` [rad/m] (scalar or array, any shape)."""
        w2 = np.square(np.asarray(omega, dtype=np.float64))
        return self.A_v * self.omega_c**2 / ((w2 + self.omega_r**2) * (w2 + self.omega_c**2))

    def variance(self, omega_min: float, omega_max: float) -> float:
        """Variance [m^2] of ``r`` in the band ``[omega_min, omega_max]`` [rad/m], closed form.

        Partial fractions: ``1/((W^2+a^2)(W^2+b^2)) = (1/(W^2+a^2) - 1/(W^2+b^2)) / (b^2-a^2)``
        and ``integral dW/(W^2+a^2) = atan(W/a)/a``.
        """
        a, c = self.omega_r, self.omega_c

        def primitive(w):
            return (math.atan(w / a) / a - math.atan(w / c) / c) * self.A_v * c * c / (c * c - a * a)

        return primitive(omega_max) - primitive(omega_min)


_GERMAN_SOURCE = (
    "German high-speed track spectrum, vertical profile (Zhai, Vehicle-Track Coupled Dynamics; "
    "Guo, Xia, De Roeck & Liu, Computers & Structures 112-113 (2012) 205-216)"
)

#: Published spectra by name: the German high-speed spectra and the FRA track classes 1-6.
SPECTRA: dict[str, TrackSpectrum | FRASpectrum] = {
    "german-low": TrackSpectrum("german-low", 4.032e-7, 0.8246, 0.0206, _GERMAN_SOURCE + ", low disturbance"),
    "german-high": TrackSpectrum("german-high", 10.80e-7, 0.8246, 0.0206, _GERMAN_SOURCE + ", high disturbance"),
    **FRA_SPECTRA,
}
