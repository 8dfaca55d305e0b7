"""Running a study: every case of a :class:`~railbridge.io.study_file.Study`, each swept over
its speeds with refinement around the envelope peaks, written durably into one folder (an
orchestrator, a peer of :mod:`railbridge.sweep` and :mod:`railbridge.fleet`).

Layout of ``DIR``::

    study.toml        copy of the study file (when known)
    study.json        the study (axes, speeds, refinement) and the status of every case;
                      "complete": false until all cases ran
    cases/<id>/       each case's sweep output folder (railbridge.io.sweep_files), with the
                      refined speeds among the others; case.json holds its case dictionary

A case is written as it finishes; a study run again into the same folder skips the cases
already finished with the same settings (their digest), so an interrupted study resumes. A
case that fails is recorded with its error and the study goes on.

Peaks are refined with :func:`railbridge.sweep.refine_peaks`.
"""

from __future__ import annotations

import json
import logging
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .executors import SerialExecutor
from .io.results import read_json, write_json, write_text_atomic
from .io.study_file import Study, StudyCase
from .io.sweep_files import SweepWriter
from .solve import prepare
from .sweep import evaluate, histories_of, refine_peaks, result_rows

__all__ = ["run_case", "run_study", "StudyOutcome"]

log = logging.getLogger(__name__)


def run_case(sc: StudyCase, out: Path, tolerance: float | None, spectrum_kmh: float | None = None) -> dict:
    """Sweep one case into ``out`` (refined around its peaks); returns timing facts.  The
    histories kept (``[analysis] histories``) include those at the run speed nearest to
    ``spectrum_kmh`` [km/h], the study's spectrum speed, for its figures and report."""
    t0 = time.perf_counter()
    case = sc.case
    prepared = prepare(case)
    # the case is the unit of durability (a case interrupted is redone), so its files are
    # written once at the end rather than after every speed
    writer = SweepWriter(out, prepared, incremental=False, targets=() if spectrum_kmh is None else (spectrum_kmh,))
    write_text_atomic(out / "case.json", json.dumps(sc.data, indent=2, default=str))

    def rows(speeds) -> dict:
        out = {}
        for r in evaluate(speeds, prepared, histories=writer.histories == "all"):
            out[r.speed_kmh] = result_rows(r)
            writer.add(r)
        return out

    rows_by_speed = rows(case.analysis.speeds_kmh)
    refined = 0 if tolerance is None else refine_peaks(rows_by_speed, tolerance, rows)
    compute = sum(r.compute_seconds for r in writer.runs)
    writer.finish(compute, time.perf_counter() - t0, histories_of=lambda v: histories_of(prepared, v))
    return {"seconds": time.perf_counter() - t0, "compute_seconds": compute, "refined_speeds": refined}


@dataclass(frozen=True)
class StudyOutcome:
    """What :func:`run_study` did: ids of the cases run, skipped (finished before) and failed."""

    ran: tuple[str, ...]
    skipped: tuple[str, ...]
    failed: tuple[str, ...]
    seconds: float


def run_study(
    study: Study,
    out: str | Path,
    *,
    study_file: str | Path | None = None,
    on_case: Callable[[StudyCase, dict], None] | None = None,
    executor=None,
) -> StudyOutcome:
    """Run every case of ``study`` into ``out`` (module docstring), resuming a previous run.

    ``executor`` (:mod:`railbridge.executors`; default: this process) runs the cases -- each a whole
    sweep with its refinement, written by the process that runs it -- so local processes or a
    Dask cluster give the same files as a serial run.  ``on_case(case, entry)`` is called as
    each case finishes, in completion order (entry: its ``study.json`` record; finished cases
skipped come first, with ``"skipped": True``).  A
    ``KeyboardInterrupt`` stops the study with everything finished kept.
    """
    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if study_file is not None:
        write_text_atomic(out / "study.toml", Path(study_file).read_text(encoding="utf-8"))
    previous = {}
    if (out / "study.json").exists():
        try:
            previous = {c["id"]: c for c in read_json(out / "study.json").get("cases", [])}
        except (OSError, ValueError):
            previous = {}
    entries = []
    for sc in study.cases:
        entries.append({
            "id": sc.id, "dir": f"cases/{sc.id}", "coords": sc.coords, "labels": sc.labels,
            "status": "pending", "error": None, "seconds": None, "digest": sc.digest,
        })  # fmt: skip

    def save(complete: bool):
        write_json(out / "study.json", {**study.manifest(), "cases": entries, "complete": complete})

    ran, skipped, failed = [], [], []
    for sc, entry in zip(study.cases, entries):
        old = previous.get(sc.id)
        if old and old.get("status") == "done" and old.get("digest") == sc.digest and _finished(out / entry["dir"]):
            entry.update(status="done", seconds=old.get("seconds"), compute_seconds=old.get("compute_seconds"),
                         refined_speeds=old.get("refined_speeds"))
            skipped.append(sc.id)
            if on_case is not None:
                on_case(sc, {**entry, "skipped": True})
    save(False)
    pending = [(sc, entry) for sc, entry in zip(study.cases, entries) if entry["status"] != "done"]
    for _, entry in pending:
        shutil.rmtree(out / entry["dir"], ignore_errors=True)  # a half-written case is redone from scratch
    executor = executor or SerialExecutor()
    args = [(sc, out / entry["dir"], study.tolerance_kmh, study.spectrum_speed_kmh) for sc, entry in pending]
    try:
        for i, res in executor.map_unordered(run_case, args):
            sc, entry = pending[i]
            if isinstance(res, BaseException):  # recorded, and the study goes on
                log.warning("case %s failed: %s", sc.id, res)
                entry.update(status="failed", error=f"{type(res).__name__}: {res}")
                failed.append(sc.id)
            else:
                entry.update(status="done", **res)
                ran.append(sc.id)
            save(False)
            if on_case is not None:
                on_case(sc, entry)
    except KeyboardInterrupt:
        save(False)
        raise
    save(True)
    return StudyOutcome(tuple(ran), tuple(skipped), tuple(failed), time.perf_counter() - t0)


def _finished(folder: Path) -> bool:
    try:
        return bool(read_json(folder / "summary.json").get("complete"))
    except (OSError, ValueError):
        return False
