"""The output folder of a run or sweep.

Layout of ``DIR``::

    case.toml         copy of the case file that produced the results (when known)
    summary.json      model, analysis and governing values; "complete": false while running
    envelope.csv      one row per speed and output point (rewritten as the speeds finish)
    deck_forces.csv   with internal forces: per speed and deck-grid section the extremes of the bending
                      moment and shear, and those of the train's static passage
    influence_lines.csv  per output point the deflection (and deck moment and shear) per unit
                      load moved along the running surface (railbridge.fe.influence)
    runs/records-NNNN.json   the records of the speeds finished so far (railbridge.io.sweep_records),
    runs/histories-NNNN.npz  and the histories of those that may be kept, while the sweep runs
    histories.nc      the histories it keeps (``[analysis] histories``), dims (speed_kmh, time,
                      point), once it finished: by default those of the governing speeds and of
                      the figures; none from a method without histories (the single-mode estimates)
    speeds.json       then the records of all speeds (runs/ is removed)
    figures/*.png     written by :mod:`railbridge.plot.files`

Everything is written atomically, so an interrupted sweep keeps the speeds it finished, and
a sweep into the same folder with the same settings (:func:`~railbridge.io.case_digest.settings_digest`)
reuses them: :class:`SweepWriter` reads them back (exactly) and the sweep integrates only
the lockstep batches with a speed missing (:func:`railbridge.sweep.pending_batches`).

Which histories are kept (:data:`~railbridge.model.analysis.HISTORIES`): ``"governing"`` the
speeds of :class:`~railbridge.post.envelopes.GoverningSpeeds` -- the largest value of every
envelope column per output point (the governing values of ``summary.json``, the history and
spectrum figures), the smallest of the ``min_`` columns, the lowest speed (the second
spectrum) -- ``"all"`` every speed, ``"none"`` none.  The writer holds a passage's histories
only while it may still govern; a governing speed whose histories it does not hold (a
method whose maxima come without histories, a speed reused from an earlier sweep) is
computed again through the ``histories_of`` its caller gives :meth:`SweepWriter.finish`, to
the same bits (the lockstep kernels compute each speed on its own).
"""

from __future__ import annotations

import dataclasses
import logging
import shutil
import time
from collections.abc import Callable
from pathlib import Path

from ..fe.influence import influence_lines
from ..guards import deflection_warnings, passage_warnings
from ..post.envelopes import GoverningSpeeds, envelope_of
from ..solve import PassageMaxima, Prepared, RunResult
from ..summary import model_summary, point_governing, vehicle_governing
from .case_digest import settings_digest
from .results import (
    json_list_text, json_text, write_deck_forces_csv, write_envelope_csv, write_histories, write_influence_csv, write_json,
    write_text_atomic,
)
from .span_files import span_summary, write_spans_csv
from .sweep_records import RECORDS_FILE, batch_number, earlier_runs, record_maxima, speed_record, write_batch

__all__ = ["SweepWriter", "FLUSH_SECONDS"]

log = logging.getLogger(__name__)

#: An incremental writer writes the records of the speeds finished since its last write (and
#: the envelope) at most this often [s], and at once when asked (:meth:`SweepWriter.flush`:
#: the command line does on Ctrl-C): a process killed outright loses at most this much work.
#: Writing every speed's record and the whole envelope after each of 321 modal passages of
#: 2 ms cost 10 times the integration (O(n^2) in the envelope alone).
FLUSH_SECONDS = 0.5


class SweepWriter:
    """Writes a sweep's results into ``out`` as the speeds finish, resuming an earlier sweep.

    Parameters
    ----------
    out : path
        Output folder (created).
    prepared : Prepared
        The sweep's model; ``prepared.case`` holds all its speeds.
    case_file : path, optional
        Copied to ``out/case.toml`` for provenance.
    incremental : bool
        Write the records of the finished speeds (and their histories, with ``histories =
        "all"``) and the envelope as the speeds finish (an interrupted sweep keeps them), and
        reuse the speeds of ``prepared.case`` that an earlier sweep in ``out`` finished with
        the same settings: they are read back at once (:attr:`reused`) and the others' files
        removed.  False: start afresh, everything written at :meth:`finish` (for callers
        that redo an interrupted sweep anyway, e.g. a study case).
    histories : str, optional
        Which histories ``histories.nc`` keeps (module docstring); default the case's
        ``[analysis] histories``.
    targets : sequence of float, optional
        Speeds [km/h] whose nearest run keeps its histories too (a study's spectrum speed).

    Attributes
    ----------
    reused : tuple of float
        Speeds [km/h] taken over from the earlier sweep, sorted; hand them to
        :func:`railbridge.sweep.sweep` as ``done``.
    discarded : int
        Speeds the earlier sweep finished with other settings (removed).
    """

    def __init__(self, out, prepared: Prepared, case_file=None, *, incremental: bool = True,
                 histories: str | None = None, targets=()):
        self.incremental = incremental
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.prepared = prepared
        self.histories = histories or prepared.case.analysis.histories
        self.digest = settings_digest(prepared.case)
        self.summary = model_summary(prepared)
        self._governing = GoverningSpeeds(targets)
        # speed [km/h] -> its record, and its run: with histories (vehicles summarised, but for
        # a one-speed sweep) while they may be kept, else its maxima (record_maxima)
        self._records: dict[float, dict] = {}
        # speed [km/h] -> its record's JSON text, encoded once for the runs/ batch and
        # speeds.json (encoding, float repr mostly, cost 30 ms of the 321-speed modal sweep
        # each time)
        self._texts: dict[float, str] = {}
        self._runs: dict[float, RunResult | PassageMaxima] = {}
        self._held: set[float] = set()  # the speeds of _runs with histories
        self._fresh: set[float] = set()  # speeds run in this session
        self._unwritten: list[float] = []  # finished, not yet in a runs/ file
        self._batch = 0
        self._last_write = time.monotonic()
        self._single = None  # the one-speed histories file of a finished vehicle run, moved aside
        self.reused: tuple[float, ...] = ()
        self.discarded = 0
        if case_file is not None:
            write_text_atomic(self.out / "case.toml", Path(case_file).read_text(encoding="utf-8"))
        if incremental:
            self._take_over()
        else:
            for stale in ("histories.nc", "envelope.csv", "deck_forces.csv", RECORDS_FILE):
                (self.out / stale).unlink(missing_ok=True)
            shutil.rmtree(self.out / "runs", ignore_errors=True)
        self._write_summary(complete=False)
        # the influence lines depend on the model alone: written now, so that their figure can be
        # drawn while the sweep runs (railbridge.plot.background)
        p = self.prepared
        sections = p.sections.sections if p.sections is not None else None
        write_influence_csv(self.out / "influence_lines.csv", influence_lines(p.structure, p.case.outputs, sections))

    @property
    def _one_speed(self) -> bool:
        return len(self.prepared.case.analysis.speeds_kmh) == 1

    def _take_over(self) -> None:
        """Keep the earlier sweep's speeds of this one (same settings) in one batch of
        ``runs/`` (with the histories held), remove everything else of it."""
        runs_dir = self.out / "runs"
        case = self.prepared.case
        found, self.discarded = earlier_runs(self.out, self.digest, case.analysis.speeds_kmh, self.prepared)
        if self._one_speed and self.prepared.vehicles is not None:
            # a one-speed sweep's histories.nc holds the per-axle vehicle histories: reuse
            # only a file that has them (not a speed cut out of a sweep's histories.nc)
            found = {v: e for v, e in found.items() if e.full_vehicle_histories}
        for speed, e in found.items():
            self._records[speed] = e.record
            self._texts.pop(speed, None)
            self._governing.add(e.record["rows"])
            self._hold(speed, e.run if isinstance(e.run, RunResult) else record_maxima(e.record))
            if e.full_vehicle_histories:  # the file itself, with the vehicle histories: set aside as it is
                self._single = runs_dir / "single.nc"
                runs_dir.mkdir(exist_ok=True)
                e.source.replace(self._single)
        self._release()
        keep = {self._single} if self._single is not None else set()
        if runs_dir.is_dir():
            for f in runs_dir.iterdir():
                if f not in keep:
                    f.unlink(missing_ok=True)
        for stale in ("histories.nc", RECORDS_FILE, "envelope.csv", "deck_forces.csv"):
            (self.out / stale).unlink(missing_ok=True)
        self.reused = tuple(sorted(found))
        if found:
            # all in one batch again (the first): a later interruption keeps them as they were
            self._unwritten = sorted(found)
            self.flush()
        if self.discarded:
            log.info("%s: %d speed(s) computed with other settings discarded", self.out, self.discarded)

    @property
    def rows(self) -> list[dict]:
        """:func:`run_maxima` rows of the finished speeds, in speed order."""
        return [row for v in sorted(self._records) for row in self._records[v]["rows"]]

    @property
    def runs(self) -> list[RunResult | PassageMaxima]:
        """The finished runs (reused ones too), in speed order: with their histories where
        they are held, else their maxima; vehicles as their summary."""
        out = []
        for v in sorted(self._runs):
            r = self._runs[v]
            if r.vehicles is not None and r.vehicles.summarize() is not r.vehicles:  # a one-speed run's histories
                r = dataclasses.replace(r, vehicles=r.vehicles.summarize())
            out.append(r)
        return out

    @property
    def vehicle_runs(self) -> list[dict]:
        """Per finished speed with vehicles: ``speed_kmh`` and the vehicle summary."""
        return [{"speed_kmh": r.speed_kmh, **r.vehicles.summary()} for r in self.runs if r.vehicles is not None]

    def _write_summary(self, complete: bool, extra: dict | None = None):
        write_json(self.out / "summary.json", {**self.summary, "complete": complete, **(extra or {})})

    def _kept(self) -> set[float]:
        """The speeds whose histories ``histories.nc`` keeps, of those finished so far."""
        if self.histories == "none" or not self.prepared.method.histories:  # (an estimate has none)
            return set()
        if self.histories == "all" or self._one_speed:
            return set(self._records)
        return set(self._governing.speeds)

    def _hold(self, v: float, run: RunResult | PassageMaxima) -> None:
        self._runs[v] = run
        if isinstance(run, RunResult):
            self._held.add(v)
        else:
            self._held.discard(v)

    def _release(self) -> None:
        """Drop the histories of the speeds that can no longer be kept."""
        drop = self._held - self._kept()
        for v in drop:
            self._hold(v, record_maxima(self._records[v]))

    def add(self, run: RunResult | PassageMaxima) -> None:
        """Record one finished speed (replacing a reused one of the same speed): its record,
        its histories while they may be kept, and (incremental) the record, histories and
        envelope on disk within :data:`FLUSH_SECONDS`."""
        record = speed_record(run, self.digest)
        v = float(run.speed_kmh)
        self._records[v] = record
        self._texts.pop(v, None)
        self._governing.add(record["rows"])
        self._fresh.add(v)
        if isinstance(run, RunResult) and run.vehicles is not None and not self._one_speed:
            # keep the per-axle extremes, not the histories
            run = dataclasses.replace(run, vehicles=run.vehicles.summarize())
        self._hold(v, run if isinstance(run, RunResult) else record_maxima(record))
        self._release()
        if self.incremental:
            if v not in self._unwritten:
                self._unwritten.append(v)
            if time.monotonic() - self._last_write >= FLUSH_SECONDS:
                self.flush()

    def flush(self) -> None:
        """Write the records (and with ``histories = "all"`` the histories) of the speeds
        finished since the last write as one batch in ``runs/``, then the envelope."""
        self._last_write = time.monotonic()
        if not self.incremental or not self._unwritten:
            return
        speeds, self._unwritten = sorted(self._unwritten), []
        held = [self._runs[v] for v in speeds if v in self._held]
        self._batch = max(self._batch, batch_number(self.out / "runs")) + 1
        # histories first, records second: a speed counts as finished once its record exists;
        # the histories are those held now (every speed's with "all"; with "governing" those
        # that may govern: a resumed sweep then need not compute them again)
        write_batch(self.out / "runs", self._batch, self.digest, [self._records[v] for v in speeds], held,
                    [self._text(v) for v in speeds])
        write_envelope_csv(self.out / "envelope.csv", envelope_of(self.rows))

    def _text(self, v: float) -> str:
        """The JSON text of speed ``v``'s record (encoded at the first need)."""
        text = self._texts.get(v)
        if text is None:
            text = self._texts[v] = json_text(self._records[v])
        return text

    def histories_wanted(self) -> list[float]:
        """The finished speeds whose histories ``histories.nc`` is to keep but the writer
        does not hold (to be computed again: :meth:`finish`'s ``histories_of``), sorted."""
        if self._single is not None:
            return []
        return sorted(self._kept() - self._held)

    def finish(self, compute_seconds: float, wall_seconds: float | None = None,
               histories_of: Callable[[list[float]], list[RunResult]] | None = None, *,
               started: float | None = None) -> dict:
        """Write the kept histories, the records and the final summary; returns the
        governing values per output point (and ``"vehicles_governing"`` for sprung-mass
        trains).  ``compute_seconds`` is the integration time of this session's speeds;
        ``histories_of(speeds)`` computes the runs of speeds whose histories are kept but
        not held (:meth:`histories_wanted`; without it, those are left out of ``histories.nc``).
        ``started``: the ``time.perf_counter()`` at which the sweep started; the wall time is
        then taken when every result file but ``summary.json`` is written (instead of
        ``wall_seconds``)."""
        want = self.histories_wanted()
        again = 0
        if want and histories_of is not None:
            for r in histories_of(want):
                if float(r.speed_kmh) in self._runs:
                    compute_seconds += r.compute_seconds
                    again += 1
                    if r.vehicles is not None and not self._one_speed:
                        r = dataclasses.replace(r, vehicles=r.vehicles.summarize())
                    self._hold(float(r.speed_kmh), r)
        elif want:
            log.info("%s: no histories of %s km/h (not held)", self.out, ", ".join(f"{v:g}" for v in want))
        env = envelope_of(self.rows)
        write_envelope_csv(self.out / "envelope.csv", env)
        # speeds that loaded nothing (a braking train that stopped short of the bridge) and
        # deflections no bridge has: flagged on the terminal and in summary.json, once (the
        # former is a guard of the case that prepare may already have reported)
        for note in passage_warnings(self.prepared.case, refuse=False) + deflection_warnings(self.prepared.case, self.rows):
            if note not in self.summary["warnings"]:
                log.warning("%s", note)
                self.summary["warnings"] = [*self.summary["warnings"], note]
        records = [self._records[v] for v in sorted(self._records)]
        if records and all(r.get("sections") for r in records):
            write_deck_forces_csv(self.out / "deck_forces.csv", records)
        else:
            (self.out / "deck_forces.csv").unlink(missing_ok=True)
        governing = point_governing(env)
        runs = self.runs
        extra = {}
        if runs and runs[0].vehicles is not None:
            extra["vehicles_governing"] = vehicle_governing(runs)
            extra["vehicle_runs"] = self.vehicle_runs
        spans = span_summary(self.prepared, self.rows, self.vehicle_runs)  # a chain of decks: span by span
        if spans is not None:
            extra["spans"] = spans
            write_spans_csv(self.out / "spans.csv", spans)
        keep = self._kept()
        kept = [self._runs[v] for v in sorted(self._held & keep)]  # vehicle histories as held
        if self._single is not None and self._single.exists() and self.histories != "none":
            self._single.replace(self.out / "histories.nc")  # one speed: keep its vehicle histories
        elif kept:
            write_histories(self.out / "histories.nc", kept, {"title": self.summary["title"],
                                                              "histories": self.histories})
        else:
            (self.out / "histories.nc").unlink(missing_ok=True)
        # the records stay: a later sweep with the same settings reuses these speeds
        write_text_atomic(self.out / RECORDS_FILE, json_list_text({"settings_digest": self.digest}, "speeds",
                                                                 [self._text(v) for v in sorted(self._records)]) + "\n")
        n_steps = sum(r.n_steps for r in runs if r.speed_kmh in self._fresh)
        if started is not None:
            wall_seconds = time.perf_counter() - started
        timing = {
            "compute_seconds": compute_seconds,
            "wall_seconds": wall_seconds,
            "steps": n_steps,
            "us_per_step": 1e6 * compute_seconds / max(n_steps, 1),
            "reused_speeds": len(runs) - len(self._fresh & set(self._runs)),
            "histories_recomputed": again,
        }
        self._write_summary(True, {"governing": governing, **extra, "timing": timing})
        shutil.rmtree(self.out / "runs", ignore_errors=True)
        return {**governing, **({"vehicles_governing": extra["vehicles_governing"]} if "vehicles_governing" in extra
                                else {})}
