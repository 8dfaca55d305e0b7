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

import contextlib
import errno
import json
import logging
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .executors import SerialExecutor
from .io.results import read_json, write_json, write_text_atomic
from .io.study_file import Study, StudyCase
from .io.sweep_files import SweepWriter
from .solve import prepare
from .sweep import evaluate, histories_of, refine_peaks, result_rows

__all__ = ["run_case", "run_study", "StudyOutcome"]

log = logging.getLogger(__name__)

#: Written into a case's folder when it finished: its settings digest (:attr:`StudyCase.digest`).
DIGEST_FILE = "study-digest.txt"
#: Errors of the environment that every further case would meet too: the study stops.
_STOP_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS)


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
    # last: the case's settings digest marks the folder finished with these settings, so that
    # a study interrupted before it recorded this case in study.json does not run it again
    write_text_atomic(out / DIGEST_FILE, sc.digest + "\n")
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
    on_plan: Callable[[int, int], None] | None = None,
    executor=None,
) -> StudyOutcome:
    """Run every case of ``study`` into ``out`` (module docstring), resuming a previous run.

    ``executor`` (:mod:`railbridge.executors`; default: this process) runs the cases -- each a whole
    sweep with its refinement, written by the process that runs it -- so local processes or a
    Dask cluster give the same files as a serial run.  ``on_plan(finished, to_run)`` is
    called once the finished cases are known; ``on_case(case, entry)`` as each case finishes,
    in completion order (entry: its ``study.json`` record; the cases finished before come
    first, with ``"skipped": True``).  A case counts as finished when ``study.json`` says so
    with its digest, or when its folder is complete with its digest (:data:`DIGEST_FILE`:
    finished, but not yet recorded when the study was interrupted).  A ``KeyboardInterrupt``
    stops the study with everything finished kept; so does an environment error that every
    case would meet (a full disk), raised as it is.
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
    entries: list[dict[str, Any]] = []  # study.json's "cases"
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
        folder = out / entry["dir"]
        if old and old.get("status") == "done" and old.get("digest") == sc.digest and _finished(folder):
            entry.update(status="done", seconds=old.get("seconds"), compute_seconds=old.get("compute_seconds"),
                         refined_speeds=old.get("refined_speeds"))
        elif _finished(folder) and _digest_on_disk(folder) == sc.digest:
            entry.update(status="done", **_facts_on_disk(folder, sc))
        else:
            continue
        skipped.append(sc.id)
    save(False)
    pending = [(sc, entry) for sc, entry in zip(study.cases, entries) if entry["status"] != "done"]
    if on_plan is not None:
        on_plan(len(skipped), len(pending))
    if on_case is not None:
        for sc, entry in zip(study.cases, entries):
            if sc.id in skipped:
                on_case(sc, {**entry, "skipped": True})
    for _, entry in pending:
        shutil.rmtree(out / entry["dir"], ignore_errors=True)  # a half-written case is redone from scratch
    executor = executor or SerialExecutor()
    args = [(sc, out / entry["dir"], study.tolerance_kmh, study.spectrum_speed_kmh) for sc, entry in pending]
    try:
        for i, res in executor.map_unordered(run_case, args):
            sc, entry = pending[i]
            if isinstance(res, OSError) and res.errno in _STOP_ERRNOS:  # every further case would fail too
                with contextlib.suppress(OSError):
                    save(False)
                raise res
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


def _digest_on_disk(folder: Path) -> str | None:
    try:
        return (folder / DIGEST_FILE).read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError):
        return None


def _facts_on_disk(folder: Path, sc: StudyCase) -> dict:
    """The timing facts of a finished case folder that study.json does not hold."""
    try:
        timing = read_json(folder / "summary.json").get("timing", {})
        n = len(read_json(folder / "speeds.json").get("speeds", []))
    except (OSError, ValueError):
        return {}
    return {"seconds": timing.get("wall_seconds"), "compute_seconds": timing.get("compute_seconds"),
            "refined_speeds": max(0, n - len(sc.case.analysis.speeds_kmh))}


def _finished(folder: Path) -> bool:
    try:
        return bool(read_json(folder / "summary.json").get("complete"))
    except (OSError, ValueError):
        return False
