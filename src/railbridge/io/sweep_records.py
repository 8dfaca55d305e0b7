"""The finished speeds of a sweep on disk, and reading them back to resume it.

Every finished speed has a *record*: the settings digest
(:func:`~railbridge.io.case_digest.settings_digest`), the speed, its
:func:`~railbridge.post.envelopes.run_maxima` rows, its vehicle extremes
(:class:`~railbridge.interaction.response.VehicleSummary`, trains of vehicles), the extremes
of its section forces over the deck grid, its step count and integration time.  While a
sweep runs, the records of the speeds finished since the last write go together into one
file ``DIR/runs/records-NNNN.json`` (twice a second at most, and when the sweep is
interrupted); the histories of those the writer holds -- every speed's with ``[analysis]
histories = "all"``, those that may govern with ``"governing"`` -- go, first, into
``DIR/runs/histories-NNNN.npz`` (float64, as computed).  A finished sweep keeps every record
in ``DIR/speeds.json`` and the histories it keeps in ``DIR/histories.nc``.  Earlier versions
wrote one ``runs/v0250.000.json`` (and ``.nc``) per speed; they are read too.

A speed is finished once its record exists: the record alone is enough to reuse it (its rows
are exact -- JSON ``repr`` of a float round-trips float64 bit for bit), so a resumed sweep
integrates only the speeds without one.  Histories are extra: where a file holds a speed's
histories they are read back (netCDF and npz round-trip float64 exactly) and offered only if
the maxima recomputed from them equal the recorded ones; a speed whose histories the outputs
need but no file holds is integrated again by the writer's caller, to the same bits
(:class:`~railbridge.io.sweep_files.SweepWriter`).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..interaction.response import KinkEvent, Separation, VehicleSummary
from ..post.envelopes import run_maxima
from ..solve import PassageMaxima, RunResult
from .results import atomic_path, json_list_text, json_text, read_histories, read_json, write_text_atomic

__all__ = ["run_stem", "speed_record", "EarlierRun", "earlier_runs", "RECORDS_FILE", "write_batch", "batch_number",
           "records_in"]

log = logging.getLogger(__name__)

#: The records of all speeds of a finished sweep (its histories are in ``histories.nc``).
RECORDS_FILE = "speeds.json"
#: A batch of records, and of histories, in ``runs/`` while a sweep runs.
_BATCH = re.compile(r"^(records|histories)-(\d{4,})\.(json|npz)$")


def run_stem(speed_kmh: float) -> str:
    """File name, without suffix, of one speed's files in ``runs/`` (earlier versions)."""
    return f"v{speed_kmh:08.3f}"


def speed_record(run: RunResult | PassageMaxima, digest: str) -> dict:
    """The JSON-ready record of one finished run, or of the maxima of a passage without
    histories (module docstring)."""
    v = run.vehicles
    if v is not None:
        v = _vehicle_record(v.summarize())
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
        "n_steps": int(run.n_steps),
        "rows": list(run.rows) if isinstance(run, PassageMaxima) else run_maxima(run),
        "vehicles": v,
        "sections": sections,
    }
    if isinstance(run, PassageMaxima):
        record["histories"] = False
    return record


def _vehicle_record(v) -> dict:
    """A :class:`VehicleSummary` JSON-ready; several trains' (``TrainsSummary``) with each
    train's own record and its place (``trains``)."""
    v_by_span = v.body_acceleration_by_span
    out = {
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
        out["body_acceleration_by_span"] = v_by_span.tolist()
    if getattr(v, "trains", ()):
        out["trains"] = [{"block": {"index": b.index, "name": b.name, "line": b.line, "reverse": b.reverse,
                                    "axles": list(b.axles), "recorded": list(b.recorded), "estimate": b.estimate},
                          **_vehicle_record(t)} for b, t in zip(v.blocks, v.trains)]
    return out


def record_maxima(record: dict) -> PassageMaxima:
    """A record as the :class:`~railbridge.solve.PassageMaxima` of its passage: its rows, step
    count, integration time and vehicle extremes (the section extremes stay in the record)."""
    return PassageMaxima(float(record["speed_kmh"]), tuple(record["rows"]),
                         compute_seconds=float(record["compute_seconds"]), n_steps=int(record.get("n_steps", 0)),
                         vehicles=None if record.get("vehicles") is None else _vehicle_summary(record["vehicles"]))


def _plain(x):
    return x.item() if isinstance(x, np.generic) else x


def _array_or_none(x):
    return None if x is None else np.array(x, dtype=float)


def _flags_or_none(x):
    return None if x is None else np.array(x, dtype=bool)


def _vehicle_summary(d: dict) -> VehicleSummary:
    if "trains" in d:  # several trains: the whole and each train's
        from ..interaction.trains import TrainBlock, TrainsSummary

        blocks = tuple(TrainBlock(**{**t["block"], "axles": tuple(t["block"]["axles"]),
                                     "recorded": tuple(t["block"]["recorded"])}, recorded_x=None, sprung_mass=None)
                       for t in d["trains"])
        whole = _vehicle_summary({k: x for k, x in d.items() if k != "trains"})
        return TrainsSummary(**{f.name: getattr(whole, f.name) for f in dataclasses.fields(whole)},
                             trains=tuple(_vehicle_summary(t) for t in d["trains"]), blocks=blocks)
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


# --- batches of records and histories in runs/ ---------------------------------------------------------------------


def batch_number(runs_dir: Path) -> int:
    """The number of the last batch file in ``runs_dir`` (0 when there is none)."""
    nums = [int(m.group(2)) for p in runs_dir.glob("*-*.*") if (m := _BATCH.match(p.name))] if runs_dir.is_dir() else []
    return max(nums, default=0)


#: The arrays of a run kept in a histories batch (the section forces when it has them).
_ARRAYS = ("displacement", "acceleration", "acceleration_raw")


def write_batch(runs_dir: Path, number: int, digest: str, records: list[dict], runs: Sequence[RunResult] = (),
                texts: Sequence[str] | None = None) -> None:
    """Write ``records`` as ``records-NNNN.json``; before it, ``runs`` (their histories) as
    ``histories-NNNN.npz``: every run's arrays stacked along time, with the row where each
    starts, so that reading them back gives each run's arrays bit for bit.  ``texts``: the
    records' :func:`~railbridge.io.results.json_text`, where the caller holds them."""
    runs_dir.mkdir(parents=True, exist_ok=True)
    stem = f"{number:04d}"
    if runs:
        sizes = np.array([r.t.size for r in runs], dtype=np.int64)
        data = {k: np.concatenate([getattr(r, k) for r in runs]) for k in _ARRAYS}
        if all(r.forces is not None for r in runs):
            data["moment"] = np.concatenate([r.forces.moment for r in runs])
            data["shear"] = np.concatenate([r.forces.shear for r in runs])
        data.update(speed_kmh=np.array([r.speed_kmh for r in runs]), sizes=sizes,
                    t_last_axle_off=np.array([r.t_last_axle_off for r in runs]))
        with atomic_path(runs_dir / f"histories-{stem}.npz") as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **data)
    if texts is None:
        texts = [json_text(r) for r in records]
    write_text_atomic(runs_dir / f"records-{stem}.json", json_list_text({"settings_digest": digest}, "records", texts) + "\n")


def records_in(runs_dir: Path) -> list[tuple[Path, dict]]:
    """The records of the batch files in ``runs_dir``, in file order (a later record of a
    speed replaces an earlier one); unreadable files are left out (logged)."""
    out = []
    for p in sorted(runs_dir.glob("records-*.json"), key=lambda p: int(_BATCH.match(p.name).group(2))
                    if _BATCH.match(p.name) else -1):
        try:
            out += [(p, r) for r in read_json(p)["records"]]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            log.warning("%s: unreadable (%s); its speeds are run again", p, exc)
    return out


def _npz_runs(path: Path, records: dict[float, dict], prepared) -> dict[float, RunResult]:
    """The runs of a histories batch (``records``: speed -> its record), rebuilt as in
    :func:`_run_from`."""
    case, dt = prepared.case, prepared.case.analysis.dt
    out = {}
    with np.load(path) as z:
        starts = np.concatenate([[0], np.cumsum(z["sizes"])])
        arrays = {k: z[k] for k in z.files}
    for i, v in enumerate(arrays["speed_kmh"].tolist()):
        rec = records.get(float(v))
        if rec is None:
            continue
        a, b = int(starts[i]), int(starts[i + 1])
        out[float(v)] = RunResult(
            speed_kmh=float(v), dt=dt, t=np.arange(b - a, dtype=np.float64) * dt,
            points=tuple(o.name for o in case.outputs), x=np.array([o.x for o in case.outputs]),
            displacement=arrays["displacement"][a:b], acceleration=arrays["acceleration"][a:b],
            acceleration_raw=arrays["acceleration_raw"][a:b], cutoff_hz=float(prepared.structure.cutoff_hz),
            t_last_axle_off=float(arrays["t_last_axle_off"][i]), compute_seconds=float(rec["compute_seconds"]),
            vehicles=None if rec["vehicles"] is None else _vehicle_summary(rec["vehicles"]),
            forces=_forces(arrays["moment"][a:b], arrays["shear"][a:b], rec.get("sections"))
            if "moment" in arrays else None,
        )
    return out


def _run_from(ds, i: int, record: dict, dt: float) -> RunResult:
    """Member ``i`` of a histories dataset as the run it was written from (its padding cut
    off; vehicles as their summary)."""
    n = int(ds["n_steps"].values[i]) + 1
    forces = None
    if record.get("sections") is not None and "moment" in ds:
        forces = _forces(np.array(ds["moment"].values[i, :n]), np.array(ds["shear"].values[i, :n]), record["sections"])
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
        forces=forces,
    )


def _forces(moment, shear, sections: dict | None):
    """The run's :class:`~railbridge.fe.section_forces.InternalForces`: histories from the
    file, the grid's extremes and the static passage from the record."""
    if sections is None:
        return None
    from ..fe.section_forces import InternalForces

    return InternalForces(
        moment=moment, shear=shear,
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
        Rebuilt with its histories where a file holds them (vehicles as their summary), else
        from the record alone (:func:`record_maxima`).
    source : Path
        The file it was read from (the histories' file when it has them).
    full_vehicle_histories : bool
        The source holds the per-axle vehicle histories of this speed (a one-speed file
        written from the full run).
    """

    record: dict
    run: RunResult | PassageMaxima
    source: Path
    full_vehicle_histories: bool


def earlier_runs(out: Path, digest: str, speeds_kmh, prepared=None) -> tuple[dict[float, EarlierRun], int]:
    """The speeds of ``speeds_kmh`` [km/h] an earlier sweep in ``out`` finished with settings
    ``digest``, and how many recorded speeds were computed with other settings.

    Unreadable or inconsistent files count as not finished (logged); records of speeds not
    asked for are left out.  ``runs/`` (a sweep that did not finish) takes precedence over
    ``speeds.json`` + ``histories.nc`` (one that did).  ``prepared`` (the sweep's set-up:
    its outputs, time step and cut-off) is needed to read the histories batches of ``runs/``.
    """
    wanted = set(map(float, speeds_kmh))
    found: dict[float, EarlierRun] = {}
    others: set = set()  # speeds recorded with other settings

    def mine(record) -> bool:
        if record.get("settings_digest") != digest:
            others.add(record.get("speed_kmh"))
            return False
        return float(record["speed_kmh"]) in wanted

    def offer(record, ds, i, source):
        speed = float(record["speed_kmh"])
        try:
            dt = float(ds.attrs["dt"])
            run = _run_from(ds, i, record, dt)
            exact = json.dumps(run_maxima(run)) == json.dumps(record["rows"]) and run.speed_kmh == speed
        except (KeyError, ValueError, TypeError, IndexError) as exc:
            log.warning("%s: cannot rebuild the run at %g km/h (%s); it is run again", source, speed, exc)
            return
        if not exact:
            log.warning("%s does not reproduce the recorded maxima at %g km/h; it is run again", source, speed)
            return
        found[speed] = EarlierRun(record, run, source, "contact_force" in ds and ds.sizes["speed_kmh"] == 1)

    def offer_record(record, source, run=None):
        speed = float(record["speed_kmh"])
        try:
            if run is not None:
                if json.dumps(run_maxima(run)) != json.dumps(record["rows"]):
                    log.warning("%s does not reproduce the recorded maxima at %g km/h; its record is used", source,
                                speed)
                    run = None
            found[speed] = EarlierRun(record, run if run is not None else record_maxima(record), source, False)
        except (KeyError, ValueError, TypeError) as exc:
            log.warning("%s: unreadable record at %g km/h (%s); it is run again", source, speed, exc)

    runs_dir = out / "runs"
    # this version's batches: the latest record of a speed counts
    latest: dict[float, tuple[Path, dict]] = {}
    for path, record in records_in(runs_dir) if runs_dir.is_dir() else []:
        if mine(record):
            latest[float(record["speed_kmh"])] = (path, record)
    by_file: dict[Path, dict[float, dict]] = {}
    for v, (path, record) in latest.items():
        by_file.setdefault(path, {})[v] = record
    for path, in_file in by_file.items():
        runs: dict[float, RunResult] = {}
        npz = path.with_name(path.name.replace("records-", "histories-").replace(".json", ".npz"))
        if npz.exists() and prepared is not None:
            try:
                runs = _npz_runs(npz, in_file, prepared)
            except (OSError, ValueError, KeyError, IndexError) as exc:
                log.warning("%s: unreadable (%s); the histories of its speeds are computed again", npz, exc)
        for v, record in in_file.items():
            offer_record(record, npz if v in runs else path, runs.get(v))
    # earlier versions: one record (and one histories file) per speed
    for rec_path in sorted(runs_dir.glob("v*.json")) if runs_dir.is_dir() else []:
        try:
            record = read_json(rec_path)
            if not mine(record) or float(record["speed_kmh"]) in found:
                continue
            if record.get("histories", True) is False:
                offer_record(record, rec_path)
                continue
            ds = read_histories(rec_path.with_suffix(".nc"))
        except (OSError, ValueError, KeyError) as exc:
            log.warning("%s: unreadable (%s); that speed is run again", rec_path, exc)
            continue
        offer(record, ds, 0, rec_path.with_suffix(".nc"))
    if (out / RECORDS_FILE).exists():
        try:
            records = read_json(out / RECORDS_FILE)["speeds"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            log.warning("%s: unreadable (%s)", out / RECORDS_FILE, exc)
            records = []
        pending = [r for r in records if mine(r) and float(r["speed_kmh"]) not in found]
        ds = None
        if pending and (out / "histories.nc").exists():
            try:
                ds = read_histories(out / "histories.nc")
            except (OSError, ValueError, KeyError) as exc:
                log.warning("%s: unreadable (%s); the histories of its speeds are computed again",
                            out / "histories.nc", exc)
        index = {} if ds is None else {float(v): i for i, v in enumerate(ds["speed_kmh"].values)}
        for r in pending:
            v = float(r["speed_kmh"])
            if v in index:  # (a record of maxima may have had its histories computed after)
                offer(r, ds, index[v], out / "histories.nc")
            if v not in found:  # no histories kept (or not reproducible): the record
                offer_record(r, out / RECORDS_FILE)
    return found, len(others)
