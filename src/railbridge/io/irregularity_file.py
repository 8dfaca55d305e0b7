"""The ``[track.irregularity]`` table of a case file, and point files of measured profiles.

Keys per ``kind`` (lengths in m; ``r`` positive DOWNWARD, a dip is > 0, see
:mod:`railbridge.model.irregularity`):

``kind = "none"``
    No irregularity (:func:`parse_irregularity` returns ``None``).
``kind = "cosine"``
    ``wavelength`` (> 0, required), ``amplitude`` (peak ``r``, non-zero, required: > 0 dip,
    < 0 bump), ``start`` (required), ``count`` (integer >= 1, default 1).
``kind = "points"``
    Either ``file`` (two columns x, r in m; comma, semicolon or whitespace separated; ``#``
    starts a comment; one header line of names allowed; a relative path is resolved against
    the case file's folder) or inline ``x = [...]`` and ``r = [...]``; ``scale`` (>= 0,
    default 1; e.g. 0.001 for a file in mm), ``interpolation`` ("spline", the default, or
    "linear": straight lines between the points, kinks included).  x strictly increasing, at
    least 2 points, first and last r equal to 0.
``kind = "random"``
    ``psd`` ("german-low" | "german-high" | "fra-1" ... "fra-6" | "table" | "file", required;
    "sncf" is refused: not provided, see :mod:`railbridge.model.track_spectra`), ``seed``
    (integer >= 0, required), ``start``/``end`` (default: the modelled running line),
    ``wavelength_min`` (default 1.0), ``wavelength_max`` (default 80.0), ``spacing`` (default
    wavelength_min / 20), ``taper`` (default 5.0), ``n_waves`` (default 2000), ``scale``
    (default 1).  ``psd = "table"``: exactly one of ``psd_omega`` [rad/m], ``psd_frequency``
    [1/m] or ``psd_wavelength`` [m] (strictly monotonic), and ``psd_S`` (one-sided, > 0; in
    m^2/(rad/m), or m^2/(1/m) with ``psd_frequency``), log-log interpolated.  ``psd = "file"``:
    ``psd_file`` (two columns, as the points files) and ``psd_x`` ("omega", the default,
    "frequency" or "wavelength": what the first column is; the second is S as for the table).
    A spectrum in cm^2 is read in m^2 with ``scale = 0.01`` (S scales with r^2).

Every error is a :class:`~railbridge.errors.CaseError` naming the file and the key path.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from ..errors import CaseError, NotImplementedFeatureError
from ..model.irregularity import (
    SPECTRA,
    CosineIrregularity,
    Irregularity,
    PointsIrregularity,
    RandomIrregularity,
)
from ..model.track_spectra import UNAVAILABLE_SPECTRA, TableSpectrum
from ..tables import Table

__all__ = ["parse_irregularity", "read_points", "IRREGULARITY_KEYS"]

#: Allowed keys of [track.irregularity] per kind (besides ``kind``), in documentation order.
IRREGULARITY_KEYS: dict[str, tuple[str, ...]] = {
    "none": (),
    "cosine": ("wavelength", "amplitude", "start", "count"),
    "points": ("file", "x", "r", "scale", "interpolation"),
    "random": (
        "psd", "seed", "start", "end", "wavelength_min", "wavelength_max", "spacing", "taper", "n_waves", "scale",
        "psd_omega", "psd_frequency", "psd_wavelength", "psd_S", "psd_file", "psd_x",
    ),
}

#: ``psd`` values of a random irregularity: the named spectra, a user table or file, and the
#: names refused with a reason (:data:`~railbridge.model.track_spectra.UNAVAILABLE_SPECTRA`).
PSD_CHOICES: tuple[str, ...] = (*SPECTRA, "table", "file", *UNAVAILABLE_SPECTRA)
_TABLE_X = {"omega": "psd_omega", "frequency": "psd_frequency", "wavelength": "psd_wavelength"}
_PSD_TABLE_KEYS = (*_TABLE_X.values(), "psd_S")
_PSD_FILE_KEYS = ("psd_file", "psd_x")

_SEPARATORS = re.compile(r"[,;\s]+")


def read_points(
    path: str | Path, *, key: str | None = None, source: str | None = None, columns: str = "x [m] and r [m]",
) -> tuple[np.ndarray, np.ndarray]:
    """Read a two-column profile file: x [m], r [m] per line.

    Parameters
    ----------
    path : str or Path
        The file.  Columns are separated by commas, semicolons or whitespace; ``#`` starts a
        comment; blank lines are skipped; the first non-comment line may be a header of
        column names (no number in it).
    key : str, optional
        Key path that named the file, for messages.
    source : str, optional
        The file that named this one (the case file): the location of a "file not found"
        error.  Errors inside the points file are located in the points file itself.
    columns : str, optional
        What the two columns are, for messages (a PSD file reuses this reader).

    Returns
    -------
    x, r : float64 (n,)
        As read (validation of the profile is :class:`PointsIrregularity`'s).

    Raises
    ------
    CaseError
        File missing or unreadable, or a line that is not two finite numbers (the message
        gives the line number; ``source`` is the file).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError(f"irregularity file not found: {path}", key=key, source=source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(f"cannot read the irregularity file ({exc})", key=key, source=str(path)) from None
    xs: list[float] = []
    rs: list[float] = []
    header_allowed = True
    for lineno, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        fields = [f for f in _SEPARATORS.split(body) if f]
        values: list[float | None] = []
        for f in fields:
            try:
                values.append(float(f))
            except ValueError:
                values.append(None)
        if header_allowed and all(v is None for v in values):
            header_allowed = False  # a line of column names
            continue
        header_allowed = False
        x, r = values if len(values) == 2 else (None, None)
        if x is None or r is None or not (np.isfinite(x) and np.isfinite(r)):
            raise CaseError(
                f"line {lineno}: expected two numbers {columns}, got {body!r}", key=key, source=str(path)
            )
        xs.append(x)
        rs.append(r)
    if not xs:
        raise CaseError(f"the file holds no points (expected lines of two numbers, {columns})", key=key,
                        source=str(path))
    return np.array(xs), np.array(rs)


def parse_irregularity(t: Table, base_dir: Path) -> Irregularity | None:
    """An irregularity description from its table (e.g. ``[track.irregularity]``).

    Parameters
    ----------
    t : Table
        The table; its path and source are used in messages.
    base_dir : Path
        Folder against which a relative ``file`` is resolved (the case file's folder).

    Returns
    -------
    Irregularity or None
        ``None`` for ``kind = "none"``.
    """
    kind = t.string("kind", choices=tuple(IRREGULARITY_KEYS))
    allowed = IRREGULARITY_KEYS[kind]
    for key in t.data:
        if key != "kind" and key not in allowed:
            owners = [k for k, keys in IRREGULARITY_KEYS.items() if key in keys]
            if owners:
                raise t.error(
                    key,
                    f"'{key}' is not a key of kind {kind!r} (it belongs to {', '.join(map(repr, owners))}); "
                    f"allowed keys here: kind{''.join(', ' + k for k in allowed)}",
                )
    t.check_keys(("kind",) + allowed)
    if kind == "none":
        return None
    parse = {"cosine": _cosine, "points": _points, "random": _random}[kind]
    with t.building():  # the irregularities' rules (a points profile from 0 to 0, the band, ...) are the model's
        irr = parse(t, base_dir)
    t.finish()
    return irr


def _cosine(t: Table, base_dir: Path) -> CosineIrregularity:
    wavelength = t.number("wavelength", unit="m", positive=True)
    amplitude = t.number("amplitude", unit="m")  # not 0: CosineIrregularity's rule
    start = t.number("start", unit="m")
    count = t.integer("count", 1, minimum=1)
    return CosineIrregularity(wavelength=wavelength, amplitude=amplitude, start=start, count=count)


def _points(t: Table, base_dir: Path) -> PointsIrregularity:
    has_file = t.has("file")
    has_x, has_r = t.has("x"), t.has("r")
    if has_file and (has_x or has_r):
        raise t.error("file", "give either file or the inline arrays x and r, not both")
    scale = t.number("scale", 1.0, minimum=0.0)
    interp = t.string("interpolation", "spline", choices=("spline", "linear"))
    if has_file:
        rel = t.string("file")
        path = Path(rel) if Path(rel).is_absolute() else Path(base_dir) / rel
        key = f"{t.path}.file" if t.path else "file"
        x, r = read_points(path, key=key, source=t.source)
        try:
            return PointsIrregularity(x=x, r=r, scale=scale, source=str(path), interpolation=interp)
        except ValueError as exc:
            raise CaseError(str(exc), key=key, source=t.source) from None
    if not (has_x and has_r):
        raise t.error(None, "kind 'points' needs file, or both x and r (arrays in m)")
    xs = t.numbers("x", unit="m")
    rs = t.numbers("r", unit="m")
    # as many r as x, x increasing, r from 0 to 0: PointsIrregularity's rules (parse_irregularity)
    return PointsIrregularity(x=xs, r=rs, scale=scale, interpolation=interp)


def _random(t: Table, base_dir: Path) -> RandomIrregularity:
    psd = t.string("psd", choices=PSD_CHOICES)
    if psd in UNAVAILABLE_SPECTRA:
        raise NotImplementedFeatureError(UNAVAILABLE_SPECTRA[psd], key=f"{t.path}.psd" if t.path else "psd",
                                         source=t.source)
    own = {"table": _PSD_TABLE_KEYS, "file": _PSD_FILE_KEYS}.get(psd, ())
    for key in _PSD_TABLE_KEYS + _PSD_FILE_KEYS:
        if t.has(key) and key not in own:
            needs = "table" if key in _PSD_TABLE_KEYS else "file"
            raise t.error(key, f"is read with psd = \"{needs}\" only, but psd = {psd!r}: remove it, or set "
                               f"psd = \"{needs}\"")
    seed = t.integer("seed", minimum=0)
    # end after start, the band and the spacing that resolves it: RandomIrregularity's rules
    start = t.number("start", None, unit="m")
    end = t.number("end", None, unit="m")
    lmin = t.number("wavelength_min", 1.0, unit="m", positive=True)
    lmax = t.number("wavelength_max", 80.0, unit="m", positive=True)
    spacing = t.number("spacing", None, unit="m", positive=True)
    taper = t.number("taper", 5.0, unit="m", positive=True)
    n_waves = t.integer("n_waves", 2000, minimum=1)
    scale = t.number("scale", 1.0, minimum=0.0)
    spectrum: str | TableSpectrum = psd
    if psd == "table":
        spectrum = _psd_table(t)
    elif psd == "file":
        spectrum = _psd_file(t, base_dir)
    return RandomIrregularity(
        psd=spectrum, seed=seed, start=start, end=end, wavelength_min=lmin, wavelength_max=lmax,
        spacing=spacing, taper=taper, n_waves=n_waves, scale=scale,
    )


def _to_omega(kind: str, x: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Omega [rad/m], S [m^2/(rad/m)]) ascending, from the table's own variable: ``omega``
    (as is), ``frequency`` f [1/m] (Omega = 2 pi f, S_Omega = S_f / (2 pi): the same variance
    per band) or ``wavelength`` [m] (Omega = 2 pi / wavelength, S already per rad/m)."""
    if kind == "frequency":
        w, S = 2.0 * math.pi * x, S / (2.0 * math.pi)
    elif kind == "wavelength":
        w = 2.0 * math.pi / x
    else:
        w = x
    order = np.argsort(w)
    return w[order], S[order]


def _monotonic(t: Table, key: str, x: np.ndarray, unit: str) -> None:
    d = np.diff(x)
    if not (np.all(d > 0) or np.all(d < 0)):
        i = int(np.argmax(d <= 0) if d[0] > 0 else np.argmax(d >= 0)) + 1
        raise t.error(f"{key}[{i}]", f"must be strictly increasing or decreasing; {x[i]:g} {unit} follows "
                                     f"{x[i - 1]:g} {unit}")


def _psd_table(t: Table) -> TableSpectrum:
    given = [k for k, key in _TABLE_X.items() if t.has(key)]
    if len(given) != 1:
        raise t.error("psd_omega" if not given else _TABLE_X[given[1]],
                      "psd = \"table\" needs exactly one of psd_omega [rad/m], psd_frequency [1/m] or "
                      f"psd_wavelength [m], got {', '.join(_TABLE_X[k] for k in given) or 'none'}")
    kind = given[0]
    key = _TABLE_X[kind]
    unit = {"omega": "rad/m", "frequency": "1/m", "wavelength": "m"}[kind]
    x = np.array(t.numbers(key, unit=unit, positive=True))
    if not t.has("psd_S"):
        raise t.error("psd_S", "psd = \"table\" needs psd_S, the one-sided PSD at each point "
                               f"[m^2/({'1/m' if kind == 'frequency' else 'rad/m'})]")
    S = np.array(t.numbers("psd_S", positive=True))
    if S.size != x.size:
        raise t.error("psd_S", f"must have as many values as {key} ({x.size}), got {S.size}")
    if x.size < 2:
        raise t.error(key, "a PSD table needs at least 2 points")
    _monotonic(t, key, x, unit)
    w, S = _to_omega(kind, x, S)
    try:
        return TableSpectrum(w, S, name="table", source=f"{t.path}.{key}" if t.path else key)
    except ValueError as exc:
        raise t.error("psd_S", str(exc)) from None


def _psd_file(t: Table, base_dir: Path) -> TableSpectrum:
    if not t.has("psd_file"):
        raise t.error("psd_file", "psd = \"file\" needs psd_file: two columns, the frequency (see psd_x) and S")
    rel = t.string("psd_file")
    kind = t.string("psd_x", "omega", choices=tuple(_TABLE_X))
    path = Path(rel) if Path(rel).is_absolute() else Path(base_dir) / rel
    key = f"{t.path}.psd_file" if t.path else "psd_file"
    unit = {"omega": "rad/m", "frequency": "1/m", "wavelength": "m"}[kind]
    s_unit = "m^2/(1/m)" if kind == "frequency" else "m^2/(rad/m)"
    x, S = read_points(path, key=key, source=t.source, columns=f"{kind} [{unit}] and S [{s_unit}]")
    d = np.diff(x)
    if x.size < 2 or not (np.all(d > 0) or np.all(d < 0)):
        raise CaseError(f"the PSD file needs at least 2 points with the first column ({kind} [{unit}]) strictly "
                        f"increasing or decreasing", key=key, source=str(path))
    if np.any(x <= 0):
        raise CaseError(f"the first column ({kind} [{unit}]) must be > 0", key=key, source=str(path))
    w, S = _to_omega(kind, x, S)
    try:
        return TableSpectrum(w, S, name="file", source=str(path))
    except ValueError as exc:
        raise CaseError(str(exc), key=key, source=str(path)) from None
