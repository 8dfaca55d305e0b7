"""Speed sweeps: run a case at every speed and collect the envelope.

The set-up is shared by all speeds (:func:`railbridge.solve.prepare`), and speeds are
integrated in lockstep batches (:func:`railbridge.solve.run_many`).  Results are handed to
``on_result`` as each batch finishes, so a caller can write them durably; an exception stops
the sweep after the finished speeds were delivered.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace

from .model.case import Case
from .post.envelopes import Envelope, envelope_of, run_maxima
from .integrate._common import BATCH_WIDTH
from .solve import Prepared, RunResult, prepare, run_many

__all__ = ["SweepResult", "sweep"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SweepResult:
    """All runs of a sweep and their envelope.

    Attributes
    ----------
    prepared : Prepared
        The shared model (structure, integrator, outputs).
    runs : tuple of RunResult
        In speed order; empty when histories were not kept.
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
    keep_histories: bool = True,
    on_result: Callable[[RunResult], None] | None = None,
    prepared: Prepared | None = None,
    batch_size: int = BATCH_WIDTH,
) -> SweepResult:
    """Run ``case`` at each speed [km/h] (default: the case's speeds).

    Parameters
    ----------
    case : Case
    speeds_kmh : iterable of float, optional
        Overrides ``case.analysis.speeds_kmh``.
    keep_histories : bool
        Keep every run's histories in the result (memory grows with speeds x steps).
    on_result : callable, optional
        Called with each :class:`RunResult` as soon as it is finished (progress, durable
        writes).
    prepared : Prepared, optional
        Re-use an existing set-up of the same case (speeds may differ).
    batch_size : int
        Speeds integrated together (:func:`railbridge.solve.run_many`); their results are
        handed to ``on_result`` when the batch is finished.
    """
    t_wall = time.perf_counter()
    if speeds_kmh is not None:
        case = case.with_speeds(speeds_kmh)
    # a given set-up must come from the same case; only the speeds may differ
    p = replace(prepared, case=case) if prepared is not None else prepare(case)
    rows, runs, compute = [], [], 0.0
    speeds = case.analysis.speeds_kmh
    # batches of the integrator's lockstep width: results reach on_result batch by batch
    for k in range(0, len(speeds), batch_size):
        for r in run_many(case, speeds[k : k + batch_size], p):
            compute += r.compute_seconds
            rows.extend(run_maxima(r))
            if keep_histories:
                runs.append(r)
            if on_result is not None:
                on_result(r)
    env = envelope_of(rows)
    wall = time.perf_counter() - t_wall
    log.info("sweep of %d speeds: %.3f s integration, %.3f s wall", len(case.analysis.speeds_kmh), compute, wall)
    return SweepResult(p, tuple(runs), env, compute, wall)
