"""``histories.nc``: the time histories of a sweep's runs, as netCDF (classic format).

The file is built from a list of variables (:func:`histories_variables`) and written with
``scipy.io.netcdf_file`` (:func:`write_histories`), encoded as xarray's netCDF3 writer does
-- float64 with a NaN ``_FillValue``, int64 as int32, strings as UTF-8 character arrays, the
output positions ``x`` as a coordinate of every variable over ``point`` -- so that
``xarray.open_dataset`` reads back exactly the dataset :func:`histories_dataset` builds
(tests/test_results_io.py compares them variable by variable).  Writing it without xarray
spares a short run importing xarray, pandas and dask (about 1 s, the largest fixed cost of a
sweep after numba); reading (:func:`read_histories`) uses xarray.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..post.spectral import amplitude_spectrum

if TYPE_CHECKING:  # xarray (and pandas) load in the functions that build or read datasets
    import xarray as xr

__all__ = ["Variable", "histories_variables", "histories_dataset", "write_histories", "read_histories",
           "HistoriesFile"]


@dataclass(frozen=True)
class Variable:
    """One variable of the file: its name, dimensions, values and attributes; ``coord``: a
    coordinate (the index of its dimension, or ``x``)."""

    name: str
    dims: tuple[str, ...]
    values: np.ndarray
    attrs: dict
    coord: bool = False


def histories_variables(runs: Sequence, attrs: dict | None = None) -> tuple[list[Variable], dict]:
    """The variables and global attributes of the histories of ``runs``.

    Histories over ``(speed_kmh, time, point)``; runs shorter than the longest are padded with
    NaN after their last step (``n_steps`` tells where each ends).  Amplitude spectra of the
    filtered and raw accelerations over ``(speed_kmh, frequency, point)``.  All runs share
    ``dt``.
    """
    if not runs:
        raise ValueError("no runs to write")
    dt = runs[0].dt
    n = max(r.t.size for r in runs)
    points = list(runs[0].points)
    shape = (len(runs), n, len(points))
    out: list[Variable] = []
    units = {"displacement": "m", "acceleration": "m/s^2", "acceleration_raw": "m/s^2"}
    long = {
        "displacement": "deck deflection, positive downward",
        "acceleration": f"deck acceleration low-pass filtered to the cut-off ({runs[0].cutoff_hz:.3g} Hz)",
        "acceleration_raw": "deck acceleration, unfiltered",
    }
    hist = ("speed_kmh", "time", "point")
    for k in ("displacement", "acceleration", "acceleration_raw"):
        v = np.full(shape, np.nan)
        for i, r in enumerate(runs):
            v[i, : r.t.size] = getattr(r, k)
        out.append(Variable(k, hist, v, {"units": units[k], "long_name": long[k]}))
    out += [
        Variable("speed_kmh", ("speed_kmh",), np.array([r.speed_kmh for r in runs], dtype=float), {"units": "km/h"},
                 True),
        Variable("time", ("time",), np.arange(n) * dt, {"units": "s"}, True),
        Variable("point", ("point",), np.array(points, dtype=object), {}, True),
        Variable("x", ("point",), np.asarray(runs[0].x, dtype=float),
                 {"units": "m", "long_name": "output position from the left end"}, True),
    ]
    # amplitude spectra of the accelerations, on one frequency grid (records zero-padded to
    # the longest one; each normalised by its own length)
    for k in ("acceleration", "acceleration_raw"):
        spec = np.stack([amplitude_spectrum(getattr(r, k), dt, n_fft=n)[1] for r in runs])
        out.append(Variable(f"spectrum_{k}", ("speed_kmh", "frequency", "point"), spec,
                            {"units": "m/s^2", "long_name": f"amplitude spectrum of {k.replace('_', ' ')}"}))
    out.append(Variable("frequency", ("frequency",), np.fft.rfftfreq(n, dt), {"units": "Hz"}, True))
    if all(getattr(r, "forces", None) is not None for r in runs):
        for k, unit, what in (("moment", "N m", "bending moment of the deck, sagging positive"),
                              ("shear", "N", "shear force of the deck, the vertical force on a section")):
            h = np.full(shape, np.nan)
            for i, r in enumerate(runs):
                h[i, : r.t.size] = getattr(r.forces, k)
            out.append(Variable(k, hist, h, {"units": unit, "long_name": what}))
    glob = {"dt": dt, "cutoff_hz": runs[0].cutoff_hz, **(attrs or {})}
    if runs[0].vehicles is not None:
        glob["vehicle_data"] = _vehicle_variables(out, runs)
    out.append(Variable("n_steps", ("speed_kmh",), np.array([r.n_steps for r in runs], dtype=np.int64), {}))
    out.append(Variable("t_last_axle_off", ("speed_kmh",), np.array([r.t_last_axle_off for r in runs], dtype=float),
                        {"units": "s"}))
    return out, glob


def _vehicle_variables(out: list[Variable], runs: Sequence) -> str:
    """Per-axle extremes of every run; the full per-axle histories too for a single run that
    has them (a sweep keeps only the extremes: speeds x steps x axles would be tens of MB).
    Returns the ``vehicle_data`` attribute."""
    summ = [r.vehicles.summarize() for r in runs]
    dims = ("speed_kmh", "axle")

    def add(name, dims, values, attrs):
        out.append(Variable(name, dims, np.asarray(values), attrs))

    add("contact_force_min", dims, np.stack([v.contact_force_min for v in summ]),
        {"units": "N", "long_name": "smallest wheel-rail force on the line, landing zones after kinks left out"})
    add("contact_force_max", dims, np.stack([v.contact_force_max for v in summ]),
        {"units": "N", "long_name": "largest wheel-rail force on the line, landing zones after kinks left out"})
    if summ[0].body_acceleration_max is None:
        add("sprung_acceleration_max", dims, np.stack([v.sprung_acceleration_max for v in summ]),
            {"units": "m/s^2", "long_name": "largest |sprung-mass acceleration|"})
    else:
        add("body_acceleration_max", ("speed_kmh", "car", "car_point"), np.stack([v.body_acceleration_max for v in summ]),
            {"units": "m/s^2", "long_name": "largest |car-body acceleration| b_v at the front bogie, centre and rear "
             "bogie of each car"})
    add("static_axle_load", ("axle",), summ[0].static_load, {"units": "N", "long_name": "(M_w + M_v) g"})
    add("separations", ("speed_kmh",), np.array([len(v.separations) for v in summ], dtype=np.int64),
        {"long_name": "losses of contact away from kinks"})
    add("kink_flights", ("speed_kmh",), np.array([v.kink_flights for v in summ], dtype=np.int64),
        {"long_name": "wheel flights at kinks of the running surface (deck ends without track)"})
    add("kink_flight_time_max", ("speed_kmh",), np.array([v.max_kink_flight_time for v in summ], dtype=float),
        {"units": "s", "long_name": "longest wheel flight at a kink"})
    add("kink_landing_impulse_max", ("speed_kmh",), np.array([v.max_kink_landing_impulse for v in summ], dtype=float),
        {"units": "N s", "long_name": "largest landing impulse at a kink"})
    v = runs[0].vehicles
    if len(runs) == 1 and hasattr(v, "contact_force"):
        hist = ("speed_kmh", "time", "axle")
        add("contact_force", hist, v.contact_force[None],
            {"units": "N", "long_name": "wheel-rail contact force, positive in compression"})
        if v.sprung_acceleration is not None:
            add("sprung_acceleration", hist, v.sprung_acceleration[None],
                {"units": "m/s^2", "long_name": "sprung-mass acceleration, positive downward"})
        else:
            add("body_acceleration", ("speed_kmh", "time", "body_point"), v.body_acceleration[None],
                {"units": "m/s^2", "long_name": "car-body acceleration at the front bogie, centre and rear bogie of "
                 "each body, positive downward"})
        add("axle_state", hist, v.state[None].astype(np.int8),
            {"long_name": "0 before the line, 1 contact, 2 flying, 3 past the line"})
    return summ[0].estimate or "as given"


def _plain_attrs(attrs: dict) -> dict:
    """Attributes netCDF can hold: dicts, lists, booleans and None as JSON text."""
    return {k: (json.dumps(v) if isinstance(v, (dict, list, tuple, bool)) or v is None else v) for k, v in attrs.items()}


def _attr(value):
    """An attribute value as xarray writes it: Python floats in double precision (scipy's
    writer would take them as single)."""
    return np.float64(value) if isinstance(value, float) else value


def histories_dataset(runs: Sequence, attrs: dict | None = None) -> xr.Dataset:
    """:func:`histories_variables` as an :class:`xarray.Dataset` (what
    :func:`read_histories` gives back of :func:`write_histories`' file, but for attributes
    that netCDF holds as JSON text)."""
    import xarray as xr

    variables, glob = histories_variables(runs, attrs)
    data = {v.name: (v.dims, v.values, v.attrs) for v in variables if not v.coord}
    coords = {v.name: (v.dims, v.values.astype(str) if v.values.dtype == object else v.values, v.attrs)
              for v in variables if v.coord}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(glob)
    return ds


def _encoded(v: Variable) -> tuple[np.ndarray, tuple[str, ...], dict]:
    """``(values, dims, attrs)`` of ``v`` as xarray's netCDF3 encoding writes them."""
    values, dims, attrs = v.values, v.dims, dict(v.attrs)
    if values.dtype == object:  # strings: UTF-8 bytes in a character array over string<N>
        raw = [str(s).encode("utf-8") for s in values.ravel()]
        width = max(1, max((len(b) for b in raw), default=1))
        chars = np.zeros((len(raw), width), dtype="S1")
        for i, b in enumerate(raw):
            chars[i, :len(b)] = np.frombuffer(b, dtype="S1")
        return chars.reshape(values.shape + (width,)), dims + (f"string{width}",), {**attrs, "_Encoding": "utf-8"}
    if values.dtype.kind == "f":
        return np.asarray(values, dtype=np.float64), dims, {**attrs, "_FillValue": np.float64(np.nan)}
    if values.dtype.kind in "iu" and values.dtype.itemsize > 4:  # netCDF3 has no 64-bit integers
        if values.size and (values.max() > np.iinfo(np.int32).max or values.min() < np.iinfo(np.int32).min):
            raise ValueError(f"{v.name}: values beyond the 32-bit integers of netCDF3")
        return values.astype(np.int32), dims, attrs
    return values, dims, attrs


def write_histories(target: str | Path, runs: Sequence, attrs: dict | None = None) -> Path:
    """Write the histories of ``runs`` (:func:`histories_variables`) to ``target`` as
    netCDF3 (64-bit offset), atomically."""
    from scipy.io import netcdf_file  # here: reading a case file does not load scipy

    from .results import atomic_path

    variables, glob = histories_variables(runs, attrs)
    xs = {v.name for v in variables if v.coord and v.dims != (v.name,)}  # non-index coordinates (x)
    encoded = []
    dims: dict[str, int] = {}
    for v in variables:
        values, vdims, vattrs = _encoded(v)
        for d, size in zip(vdims, values.shape):
            dims.setdefault(d, size)
        if not v.coord:
            shared = [c for c in sorted(xs) if set(next(w.dims for w in variables if w.name == c)) <= set(v.dims)]
            if shared:
                vattrs = {**vattrs, "coordinates": " ".join(shared)}
        encoded.append((v.name, vdims, values, vattrs))
    with atomic_path(target) as tmp:
        f = netcdf_file(tmp, "w", version=2)
        try:
            for k, val in _plain_attrs(glob).items():
                setattr(f, k, _attr(val))
            for d, size in dims.items():
                f.createDimension(d, size)
            for name, vdims, values, vattrs in encoded:
                var = f.createVariable(name, values.dtype, vdims)
                for k, val in vattrs.items():
                    setattr(var, k, _attr(val))
                var[...] = values
        finally:
            f.close()
    return Path(target)


def read_histories(path: str | Path) -> xr.Dataset:
    """Load a histories file fully into memory (and close it); a file that cannot be parsed
    is a :class:`~railbridge.errors.ResultFileError`."""
    import xarray as xr

    from .results import _unreadable

    if not Path(path).is_file():  # the OS error names the file (and says what it is)
        open(path, "rb").close()
    try:
        with xr.open_dataset(path, engine="scipy") as ds:
            return ds.load()
    except (OSError, MemoryError):
        raise
    except Exception as exc:  # whatever scipy's netCDF reader meets in a broken file
        raise _unreadable(path, exc) from None


class HistoriesFile:
    """A ``histories.nc`` read without xarray (``scipy.io.netcdf_file``, into memory): what
    the figures of a folder need from it, for a process that draws them without importing
    xarray and pandas (:mod:`railbridge.plot.files`).

    Attributes
    ----------
    attrs : dict
        The global attributes (strings decoded).
    speeds : float64 (n_speeds,)
        [km/h].
    points : list of str
    """

    def __init__(self, path: str | Path):
        from scipy.io import netcdf_file

        from .results import _unreadable

        if not Path(path).is_file():
            open(path, "rb").close()  # the OS error names the file
        try:
            f = netcdf_file(path, "r", mmap=False)
            try:
                self.attrs = {k: _text(v) for k, v in f._attributes.items()}
                self._vars = {k: (tuple(v.dimensions), np.array(v.data)) for k, v in f.variables.items()}
            finally:
                f.close()
            self.speeds = self._vars["speed_kmh"][1].astype(float)
            chars = self._vars["point"][1]
            self.points = [b"".join(row).decode("utf-8") for row in chars.reshape(chars.shape[0], -1)]
            self._n = self._vars["n_steps"][1].astype(np.int64)
        except (OSError, MemoryError):
            raise
        except Exception as exc:  # whatever scipy's netCDF reader meets in a broken file
            raise _unreadable(path, exc) from None

    def __contains__(self, name: str) -> bool:
        return name in self._vars

    def index(self, speed_kmh: float) -> int:
        """The position of ``speed_kmh`` among :attr:`speeds` (KeyError when it is not there)."""
        hit = np.flatnonzero(self.speeds == float(speed_kmh))
        if not hit.size:
            raise KeyError(f"no histories at {speed_kmh:g} km/h")
        return int(hit[0])

    def n_steps(self, speed_kmh: float) -> int:
        return int(self._n[self.index(speed_kmh)])

    def values(self, name: str) -> np.ndarray:
        """The variable ``name`` as stored (all speeds, NaN padding)."""
        return self._vars[name][1]

    def of_speed(self, name: str, speed_kmh: float, point: str | None = None) -> np.ndarray:
        """Variable ``name`` at one speed: its time axis cut to that run's steps, and at one
        ``point`` when the variable has that dimension."""
        dims, data = self._vars[name]
        i = self.index(speed_kmh)
        x = data[i]
        rest = dims[1:]
        if rest and rest[0] == "time":
            x = x[: self.n_steps(speed_kmh) + 1]
        if point is not None and "point" in rest:
            x = np.take(x, self.points.index(point), axis=rest.index("point"))
        return x

    def time(self, speed_kmh: float) -> np.ndarray:
        return self._vars["time"][1][: self.n_steps(speed_kmh) + 1]


def _text(v):
    """A netCDF attribute as Python data: text decoded, one-element arrays as numbers."""
    if isinstance(v, bytes):
        return v.decode("utf-8")
    a = np.asarray(v)
    return a.item() if a.size == 1 else a
