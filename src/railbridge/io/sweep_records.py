"""The finished speeds of a sweep on disk, and reading them back to resume it.

A finished speed is two files in ``DIR/runs/`` (``v0250.000`` for 250 km/h): its histories
``.nc`` (:func:`~railbridge.io.results.write_histories` of that one run) and, written after
it, its record ``.json``: the settings digest (:func:`~railbridge.io.case_digest.settings_digest`),
the speed, its :func:`~railbridge.post.envelopes.run_maxima` rows, its vehicle extremes
(:class:`~railbridge.interaction.response.VehicleSummary`, sprung-mass trains) and its
integration time.  A finished sweep keeps every record in ``DIR/speeds.json`` and the
histories in ``DIR/histories.nc`` instead.  A method without histories (the single-mode
estimates) writes the record alone, marked ``"histories": false``.

Reading back is exact: netCDF and JSON (``repr`` of a float) both round-trip float64 bit for
bit, so a run rebuilt from them gives the very rows and histories it was written from --
which :func:`earlier_runs` checks (rows recomputed from the rebuilt run must equal the
recorded ones) before it offers a speed for reuse.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..interaction.response import KinkEvent, Separation, VehicleSummary
from ..post.envelopes import run_maxima
from ..solve import PassageMaxima, RunResult
from .results import read_histories, read_json

__all__ = ["run_stem", "speed_record", "EarlierRun", "earlier_runs", "RECORDS_FILE"]

log = logging.getLogger(__name__)

#: The records of all speeds of a finished sweep (its histories are in ``histories.nc``).
RECORDS_FILE = "speeds.json"


def run_stem(speed_kmh: float) -> str:
    """File name, without suffix, of one speed's files in ``runs/``."""
    return f"v{speed_kmh:08.3f}"


def speed_record(run: RunResult | PassageMaxima, digest: str) -> dict:
    """The JSON-ready record of one finished run, or of the maxima of a passage without
    histories (module docstring)."""
    v = run.vehicles
    if v is not None:
        v = v.summarize()
        v_by_span = v.body_acceleration_by_span
        v = {
            "static_load": v.static_load.tolist(),
            "contact_force_min": v.contact_force_min.tolist(),
            "contact_force_max": v.contact_force_max.tolist(),
            "sprung_acceleration_max": None if v.sprung_acceleration_max is None else v.sprung_acceleration_max.tolist(),
            "body_acceleration_max": None if v.body_acceleration_max is None else v.body_acceleration_max.tolist(),
            "hertz": v.hertz,
            "kink_wake_min": None if v.kink_wake_min is None else v.kink_wake_min.tolist(),
            "kink_wake_max": None if v.kink_wake_max is None else v.kink_wake_max.tolist(),
            "separations": [{k: _plain(x) for k, x in dataclasses.asdict(s).items()} for s in v.separations],
            "kink_events": [{k: _plain(x) for k, x in dataclasses.asdict(e).items()} for e in v.kink_events],
            "estimate": v.estimate,
        }
        if v_by_span is not None:  # a chain of decks: the car bodies' response span by span
            v["body_acceleration_by_span"] = v_by_span.tolist()
    f = run.forces
    sections = None if f is None else {
        "x": f.grid_x.tolist(), "side": f.grid_side.tolist(),
        "max": f.grid_max.tolist(), "min": f.grid_min.tolist(),
        "static_max": f.static_max.tolist(), "static_min": f.static_min.tolist(),
    }
    record = {
        "settings_digest": digest,
        "speed_kmh": float(run.speed_kmh),
        "compute_seconds": float(run.compute_seconds),
        "rows": list(run.rows) if isinstance(run, PassageMaxima) else run_maxima(run),
        "vehicles": v,
        "sections": sections,
    }
    if isinstance(run, PassageMaxima):
        record["histories"] = False
    return record


def _maxima_from(record: dict) -> PassageMaxima:
    """A record without histories as the :class:`~railbridge.solve.PassageMaxima` it was
    written from (vehicle extremes and section forces are not kept by the methods without
    histories)."""
    return PassageMaxima(float(record["speed_kmh"]), tuple(record["rows"]),
                         compute_seconds=float(record["compute_seconds"]))


def _plain(x):
    return x.item() if isinstance(x, np.generic) else x


def _array_or_none(x):
    return None if x is None else np.array(x, dtype=float)


def _flags_or_none(x):
    return None if x is None else np.array(x, dtype=bool)


def _vehicle_summary(d: dict) -> VehicleSummary:
    return VehicleSummary(
        static_load=np.array(d["static_load"], dtype=float),
        contact_force_min=np.array(d["contact_force_min"], dtype=float),
        contact_force_max=np.array(d["contact_force_max"], dtype=float),
        sprung_acceleration_max=_array_or_none(d["sprung_acceleration_max"]),
        body_acceleration_max=_array_or_none(d.get("body_acceleration_max")),
        hertz=bool(d.get("hertz", False)),
        kink_wake_min=_flags_or_none(d.get("kink_wake_min")),
        kink_wake_max=_flags_or_none(d.get("kink_wake_max")),
        body_acceleration_by_span=_array_or_none(d.get("body_acceleration_by_span")),
        separations=tuple(Separation(**s) for s in d["separations"]),
        estimate=d["estimate"],
        # a record without kink events is of an older version (its extremes include the
        # landing impacts): KeyError, so the speed is integrated again; so is one whose kink
        # events lack their zone extremes (TypeError: its zones started at the kink, and Hertz
        # contact left none out)
        kink_events=tuple(KinkEvent(**e) for e in d["kink_events"]),
    )


def _run_from(ds, i: int, record: dict, dt: float) -> RunResult:
    """Member ``i`` of a histories dataset as the run it was written from (its padding cut
    off; vehicles as their summary)."""
    n = int(ds["n_steps"].values[i]) + 1
    return RunResult(
        speed_kmh=float(ds["speed_kmh"].values[i]),
        dt=dt,
        t=np.arange(n, dtype=np.float64) * dt,  # as the integrators make it
        points=tuple(str(p) for p in ds["point"].values),
        x=np.asarray(ds["x"].values, dtype=float),
        displacement=np.array(ds["displacement"].values[i, :n]),
        acceleration=np.array(ds["acceleration"].values[i, :n]),
        acceleration_raw=np.array(ds["acceleration_raw"].values[i, :n]),
        cutoff_hz=float(ds.attrs["cutoff_hz"]),
        t_last_axle_off=float(ds["t_last_axle_off"].values[i]),
        compute_seconds=float(record["compute_seconds"]),
        vehicles=None if record["vehicles"] is None else _vehicle_summary(record["vehicles"]),
        forces=_forces_from(ds, i, n, record.get("sections")),
    )


def _forces_from(ds, i: int, n: int, sections: dict | None):
    """The run's :class:`~railbridge.fe.section_forces.InternalForces`: histories from the
    file, the grid's extremes and the static passage from the record."""
    if sections is None or "moment" not in ds:
        return None
    from ..fe.section_forces import InternalForces

    return InternalForces(
        moment=np.array(ds["moment"].values[i, :n]), shear=np.array(ds["shear"].values[i, :n]),
        grid_x=np.asarray(sections["x"], dtype=float), grid_side=np.asarray(sections["side"], dtype=np.int64),
        grid_max=np.asarray(sections["max"], dtype=float), grid_min=np.asarray(sections["min"], dtype=float),
        static_max=np.asarray(sections["static_max"], dtype=float),
        static_min=np.asarray(sections["static_min"], dtype=float),
    )


@dataclass(frozen=True)
class EarlierRun:
    """A speed an earlier sweep finished with the same settings.

    Attributes
    ----------
    record : dict
        Its record (:func:`speed_record`).
    run : RunResult or PassageMaxima
        Rebuilt from the histories file (vehicles as their summary), or from the record of
        a method without histories.
    source : Path
        The file its histories were read from (``runs/*.nc`` or ``histories.nc``; the
        record's own file without histories).
    full_vehicle_histories : bool
        The source holds the per-axle vehicle histories of this speed (a one-speed file
        written from the full run).
    """

    record: dict
    run: RunResult | PassageMaxima
    source: Path
    full_vehicle_histories: bool


def earlier_runs(out: Path, digest: str, speeds_kmh) -> tuple[dict[float, EarlierRun], int]:
    """The speeds of ``speeds_kmh`` [km/h] an earlier sweep in ``out`` finished with settings
    ``digest``, and how many recorded speeds were computed with other settings.

    Unreadable or inconsistent files count as not finished (logged); records of speeds not
    asked for are left out.  ``runs/`` (a sweep that did not finish) takes precedence over
    ``speeds.json`` + ``histories.nc`` (one that did).
    """
    wanted = set(map(float, speeds_kmh))
    found: dict[float, EarlierRun] = {}
    other = 0

    def offer(record, source, ds=None, i=0):
        """Take ``record`` (and member ``i`` of the histories ``ds``; none for a method
        without histories, whose record is its result) if it is of these settings."""
        nonlocal other
        if record.get("settings_digest") != digest:
            other += 1
            return
        speed = float(record["speed_kmh"])
        if speed not in wanted or speed in found:
            return
        try:
            if ds is None:
                found[speed] = EarlierRun(record, _maxima_from(record), source, False)
                return
            run = _run_from(ds, i, record, float(ds.attrs["dt"]))
            exact = json.dumps(run_maxima(run)) == json.dumps(record["rows"]) and run.speed_kmh == speed
        except (KeyError, ValueError, TypeError, IndexError) as exc:
            log.warning("%s: cannot rebuild the run at %g km/h (%s); it is run again", source, speed, exc)
            return
        if not exact:
            log.warning("%s does not reproduce the recorded maxima at %g km/h; it is run again", source, speed)
            return
        found[speed] = EarlierRun(record, run, source, "contact_force" in ds and ds.sizes["speed_kmh"] == 1)

    for rec_path in sorted((out / "runs").glob("v*.json")):
        nc = rec_path.with_suffix(".nc")
        try:
            record = read_json(rec_path)
            if record.get("histories", True) is False:
                offer(record, rec_path)
                continue
            ds = read_histories(nc)
        except (OSError, ValueError, KeyError) as exc:
            log.warning("%s: unreadable (%s); that speed is run again", rec_path, exc)
            continue
        offer(record, nc, ds, 0)
    if (out / RECORDS_FILE).exists():
        try:
            manifest = read_json(out / RECORDS_FILE)
            records = manifest["speeds"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            log.warning("%s: unreadable (%s)", out / RECORDS_FILE, exc)
            records = []
        for r in records:
            if r.get("histories", True) is False:
                offer(r, out / RECORDS_FILE)
        records = [r for r in records if r.get("histories", True) is not False]
        pending = [r for r in records if r.get("settings_digest") != digest or float(r["speed_kmh"]) not in found]
        ds = None
        if any(r.get("settings_digest") == digest and float(r["speed_kmh"]) in wanted for r in pending):
            try:
                ds = read_histories(out / "histories.nc")
            except (OSError, ValueError, KeyError) as exc:
                log.warning("%s: unreadable (%s); its speeds are run again", out / "histories.nc", exc)
        index = {} if ds is None else {float(v): i for i, v in enumerate(ds["speed_kmh"].values)}
        for r in pending:
            if r.get("settings_digest") != digest:
                other += 1
            elif float(r["speed_kmh"]) in index:
                offer(r, out / "histories.nc", ds, index[float(r["speed_kmh"])])
    return found, other
