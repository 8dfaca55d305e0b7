"""Speed sweeps: run a case at every speed and collect the envelope.

The set-up is shared by all speeds (:func:`railbridge.solve.prepare`), and speeds are
integrated in lockstep batches of the method's width (:func:`railbridge.solve.run_many`; a
method without histories gives its maxima instead, :func:`railbridge.solve.maxima`).  Results are handed to
``on_result`` as each batch finishes, so a caller can write them durably; an exception stops
the sweep after the finished speeds were delivered.  A sweep resumed from such results
(``done``) integrates only the missing speeds: the lockstep kernels compute every lane on its
own, so a speed gets the same bits whatever its batch companions.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from .model.case import Case
from .post.envelopes import Envelope, GoverningSpeeds, envelope_of, run_maxima
from .solve import PassageMaxima, Prepared, RunResult, maxima, prepare, run_many

__all__ = ["SweepResult", "sweep", "evaluate", "result_rows", "lockstep_batches", "pending_batches", "refine_peaks",
           "peak_brackets", "estimated_seconds", "histories_of", "PEAK_FRACTION", "REFINED_COLUMNS"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SweepResult:
    """All runs of a sweep and their envelope.

    Attributes
    ----------
    prepared : Prepared
        The shared model (structure, integrator, outputs).
    runs : tuple of RunResult
        In speed order: every speed's, or those ``keep_histories`` asked for; empty when
        histories were not kept (or the method has none).
    envelope : Envelope
    compute_seconds : float
        Time-integration wall time summed over speeds [s].
    wall_seconds : float
        Wall time of the whole sweep, set-up included [s].
    """

    prepared: Prepared
    runs: tuple[RunResult, ...]
    envelope: Envelope
    compute_seconds: float
    wall_seconds: float

    @property
    def case(self) -> Case:
        return self.prepared.case


def sweep(
    case: Case,
    speeds_kmh: Iterable[float] | None = None,
    *,
    keep_histories: bool | str = True,
    with_histories: bool | None = None,
    on_result: Callable[[RunResult], None] | None = None,
    prepared: Prepared | None = None,
    batch_size: int | None = None,
    executor=None,
    done: Collection[float] = (),
) -> SweepResult:
    """Run ``case`` at each speed [km/h] (default: the case's speeds).

    Parameters
    ----------
    case : Case
    speeds_kmh : iterable of float, optional
        Overrides ``case.analysis.speeds_kmh``.
    keep_histories : bool or str
        Which runs' histories the result keeps: True or ``"all"`` every run's (memory grows
        with speeds x steps), ``"governing"`` those of the governing speeds
        (:func:`~railbridge.post.envelopes.history_speeds`; speeds whose passages came
        without histories are integrated again, to the same bits), False or ``"none"`` none.
    with_histories : bool, optional
        Integrate every passage with its histories (:func:`~railbridge.solve.run_many`);
        False: a method whose maxima cost less than its histories
        (:attr:`~railbridge.solvers.base.Solver.fast_maxima`) gives its maxima
        (:class:`~railbridge.solve.PassageMaxima`, the same rows) instead.  Default: True
        when every run is kept.
    on_result : callable, optional
        Called with each :class:`RunResult` (a :class:`~railbridge.solve.PassageMaxima` from a
        method without histories) as soon as it is finished (progress, durable writes).
    prepared : Prepared, optional
        Re-use an existing set-up of the same case (speeds may differ).
    executor : optional
        :mod:`railbridge.executors` executor for the speed chunks (default: this process).
        The speeds are cut into chunks of whole lockstep batches, so every speed is
        integrated in the same batch as in a serial sweep and the results are bit for bit
        the same; ``on_result`` then sees the chunks in completion order.
    batch_size : int, optional
        Speeds integrated together (at most the method's lockstep width, the default); their
        results are handed to ``on_result`` when the batch is finished.
    done : collection of float, optional
        Speeds [km/h] whose results the caller holds already (a resumed sweep): they are not
        integrated again (:func:`pending_batches`), and the result holds the integrated
        speeds only.
    """
    t_wall = time.perf_counter()
    keep = ("all" if keep_histories else "none") if isinstance(keep_histories, bool) else keep_histories
    if keep not in ("all", "governing", "none"):
        raise ValueError(f"keep_histories must be True, False, 'all', 'governing' or 'none', got {keep_histories!r}")
    full = keep == "all" if with_histories is None else bool(with_histories)
    if speeds_kmh is not None:
        case = case.with_speeds(speeds_kmh)
    # a given set-up must come from the same case; only the speeds may differ (the set-up's
    # case also has the time step its method chose, where the case left it to the method)
    p = replace(prepared, case=prepared.case.with_speeds(case.analysis.speeds_kmh)) if prepared is not None \
        else prepare(case)
    case = p.case
    rows, held, compute = [], {}, 0.0
    speeds = case.analysis.speeds_kmh
    governing = GoverningSpeeds() if keep == "governing" else None

    def take(r):
        nonlocal compute
        compute += r.compute_seconds
        new = result_rows(r)
        rows.extend(new)
        if keep != "none" and isinstance(r, RunResult):
            held[r.speed_kmh] = r
        if governing is not None:  # hold a run's histories only while it may govern
            governing.add(new)
            for v in set(held) - governing.speeds:
                del held[v]
        if on_result is not None:
            on_result(r)

    batches = pending_batches(p, speeds, done, batch_size)
    if executor is None or executor.workers == 1 or not batches:
        # batches of the method's lockstep width: results reach on_result batch by batch
        for batch in batches:
            for r in evaluate(batch, p, histories=full):
                take(r)
    else:
        # chunks of whole batches, each batch still integrated on its own on the worker
        tasks = [(case, batches[a:b], full) for a, b in _chunks(len(batches), 1, executor.workers)]
        for _, result in executor.map_unordered(_run_chunk, tasks):
            if isinstance(result, BaseException):
                raise result
            for r in result:
                take(r)
    if governing is not None:
        missing = sorted(governing.speeds - set(held))
        if missing and p.method.histories:
            for r in histories_of(p, missing):
                compute += r.compute_seconds
                held[r.speed_kmh] = r
    runs = [held[v] for v in sorted(held)]
    env = envelope_of(rows)
    wall = time.perf_counter() - t_wall
    log.info("sweep of %d speeds (%d integrated): %.3f s integration, %.3f s wall", len(speeds),
             sum(len(b) for b in batches), compute, wall)
    return SweepResult(p, tuple(runs), env, compute, wall)


#: Envelope columns whose peaks are refined.
REFINED_COLUMNS = ("max_displacement_m", "max_acceleration_ms2")
#: A local maximum counts as a peak from this fraction of the envelope's maximum.
PEAK_FRACTION = 0.5


def peak_brackets(speeds, values, fraction: float = PEAK_FRACTION) -> list[tuple[float, float, float]]:
    """``(below, at, above)`` speeds of every interior local maximum of ``values`` (sorted by
    speed) reaching ``fraction`` of the largest value."""
    v = np.asarray(speeds, dtype=float)
    y = np.asarray(values, dtype=float)
    out = []
    top = y.max() if y.size else 0.0
    for i in range(1, y.size - 1):
        if y[i] >= y[i - 1] and y[i] > y[i + 1] and y[i] >= fraction * top:
            out.append((float(v[i - 1]), float(v[i]), float(v[i + 1])))
    return out


def _chunks(n: int, batch: int, workers: int) -> list[tuple[int, int]]:
    """``[start, stop)`` index ranges of whole batches of ``batch`` speeds, about four per
    worker (so a slow chunk does not leave the others idle at the end)."""
    n_batches = -(-n // batch)
    per = max(1, -(-n_batches // (4 * workers)))
    edges = list(range(0, n_batches, per)) + [n_batches]
    return [(a * batch, min(b * batch, n)) for a, b in zip(edges[:-1], edges[1:])]


def lockstep_batches(speeds_kmh: Sequence[float], width: int) -> list[tuple[float, ...]]:
    """``speeds_kmh`` cut, in list order, into the batches a sweep integrates together:
    ``width`` consecutive speeds each, the last batch possibly shorter."""
    speeds = tuple(float(v) for v in speeds_kmh)
    return [speeds[k : k + width] for k in range(0, len(speeds), width)]


def evaluate(speeds_kmh, prepared: Prepared, histories: bool = True) -> list[RunResult] | list[PassageMaxima]:
    """The passages at ``speeds_kmh`` [km/h] by ``prepared``'s method: their histories
    (:func:`railbridge.solve.run_many`), or their maxima from a method without histories --
    and, with ``histories=False``, from a method whose maxima cost less than its histories
    (:attr:`~railbridge.solvers.base.Solver.fast_maxima`: the same rows)."""
    m = prepared.method
    if m.histories and (histories or not m.fast_maxima):
        return run_many(prepared.case, speeds_kmh, prepared)
    return maxima(prepared.case, speeds_kmh, prepared)


def histories_of(prepared: Prepared, speeds_kmh) -> list[RunResult]:
    """The runs at ``speeds_kmh`` [km/h] with their histories, in the method's lockstep
    batches (the same bits as in any other batch: ``pending_batches``); for the governing
    speeds of a sweep whose passages came without them."""
    return [r for batch in pending_batches(prepared, sorted(map(float, speeds_kmh)))
            for r in run_many(prepared.case, batch, prepared)]


def result_rows(result: RunResult | PassageMaxima) -> list[dict]:
    """The envelope rows of one passage (:func:`~railbridge.post.envelopes.run_maxima` of a
    run, the rows of a :class:`~railbridge.solve.PassageMaxima`)."""
    if isinstance(result, PassageMaxima):
        return list(result.rows)
    return run_maxima(result)


def pending_batches(prepared: Prepared, speeds_kmh: Sequence[float], done: Collection[float] = (),
                    batch_size: int | None = None) -> list[tuple[float, ...]]:
    """The speeds of ``speeds_kmh`` [km/h] not in ``done``, in list order, cut into the
    lockstep batches :func:`sweep` integrates.

    Finished speeds are never integrated again.  A missing speed may get other batch
    companions than in an uninterrupted sweep; its results are the same bits all the same,
    because the batched kernels compute every lane on its own, whatever the companions and
    the batch width (tests/test_sweep_resume.py checks it bit for bit, on every resume).
    The batches are of the method's lockstep width (:meth:`~railbridge.solvers.base.Solver.lockstep_width`:
    1 for vehicle runs), or of ``batch_size`` where that is smaller.
    """
    done = set(map(float, done))
    width = prepared.method.lockstep_width(prepared)
    width = width if batch_size is None else min(width, batch_size)
    return lockstep_batches([v for v in speeds_kmh if float(v) not in done], width)


def _run_chunk(case: Case, batches, histories: bool = True) -> list[RunResult]:
    """One chunk of a sweep on a worker (its own set-up: the structure is rebuilt there);
    each lockstep batch is integrated by itself, as in a serial sweep."""
    p = prepare(case)
    return [r for batch in batches for r in evaluate(batch, p, histories)]


def estimated_seconds(prepared: Prepared, speeds_kmh) -> float:
    """Rough compute time [s] of the passages at ``speeds_kmh`` by ``prepared``'s method
    (:meth:`~railbridge.solvers.base.Solver.estimated_seconds`)."""
    return prepared.method.estimated_seconds(prepared, speeds_kmh)


def refine_peaks(rows_by_speed: dict, tolerance: float, evaluate_rows: Callable[[list[float]], dict]) -> int:
    """Bisect every envelope peak of ``rows_by_speed`` (speed [km/h] -> envelope rows,
    updated in place) until its speed is known to ``tolerance`` km/h; ``evaluate_rows(speeds)``
    gives the rows of new speeds (``{speed: rows}``: the caller runs them, by any method, and
    keeps what it needs of each run).  Returns the number of speeds added.

    An envelope peak is an interior local maximum of the deflection or the (filtered)
    acceleration envelope at an output point that reaches at least :data:`PEAK_FRACTION` of
    that envelope's maximum (lower local maxima are the ripples between resonances).  Each
    is bracketed by its neighbours; each round runs the two midpoints (all peaks' together)
    and the best of the three interior speeds becomes the new centre, until the bracket's
    half-width is at most ``tolerance``: from a 5 km/h grid to 0.5 km/h, 4 rounds of 2 runs
    per peak.
    """
    env = envelope_of([r for rows in rows_by_speed.values() for r in rows])
    brackets = set()
    for point in env.points:
        cols = env.of_point(point)
        for column in REFINED_COLUMNS:
            for b in peak_brackets(cols["speed_kmh"], cols[column]):
                brackets.add((point, column, b))
    n_runs = 0
    while brackets:
        todo = sorted({s for _, _, (lo, mid, hi) in brackets for s in ((lo + mid) / 2, (mid + hi) / 2)} - set(rows_by_speed))
        for speed, rows in evaluate_rows(todo).items():
            rows_by_speed[speed] = rows
            n_runs += 1

        def value(point, column, speed):
            return next(row[column] for row in rows_by_speed[speed] if row["point"] == point)

        new = set()
        for point, column, (lo, mid, hi) in brackets:
            left, right = (lo + mid) / 2, (mid + hi) / 2
            best = max((left, mid, right), key=lambda s: value(point, column, s))
            b = (lo, left, mid) if best == left else (left, mid, right) if best == mid else (mid, right, hi)
            if (b[2] - b[0]) / 2 > tolerance:
                new.add((point, column, b))
        brackets = new
    return n_runs
