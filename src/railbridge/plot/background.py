"""Figures drawn by a worker process while a sweep runs, so that they do not hold up its
results.

Drawing a sweep's figures (seven for one output point) costs as much as the whole sweep of
the bundled viaduct, and importing matplotlib half a second more.  :class:`FigureWorkers`
forks one worker when a command starts -- before it imports numba and scipy: a fork is cheap
then, and safe (no threads that the child would inherit locked) -- which imports matplotlib
while the parent sets up and integrates.  The parent hands it the figures as their inputs
are written (:data:`~railbridge.plot.tasks.EARLY_FIGURES` once ``summary.json`` holds the
model, the others once the results are complete) and it draws them from the folder's files
(:func:`~railbridge.plot.files.draw_figure`: the figures of ``railbridge plot``).  The last
batch, which the parent waits for, is split with a sibling that the worker forks then, with
matplotlib already imported (two cores draw it; nothing is imported twice).  Without
``fork`` (Windows), the figures are drawn in this process at the end.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import sys
from pathlib import Path

__all__ = ["FigureWorkers"]

log = logging.getLogger(__name__)


def _usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _warm_up() -> None:
    """What every figure pays the first time, paid while the parent computes: matplotlib and
    the readers of the result files imported, the fonts loaded (a small figure drawn)."""
    import io

    from matplotlib.figure import Figure
    from scipy.io import netcdf_file  # noqa: F401  histories.nc

    from . import files  # noqa: F401

    # a log axis: its tick labels are mathtext, whose parser is built on first use (0.4 s)
    fig = Figure(figsize=(2, 1.5), layout="constrained")
    ax = fig.subplots()
    ax.plot([1.0, 2.0], [1e-3, 1.0], label="x")
    ax.set_yscale("log")
    ax.set_xlabel("train speed [km/h]")
    ax.annotate("$v_1$ = 1 km/h", (1.5, 0.1))
    ax.legend(fontsize=8)
    fig.suptitle("warm-up")
    fig.savefig(io.BytesIO(), format="png", dpi=40)


def _worker(tasks, writer, lock, siblings: int) -> None:
    """A worker's loop: ``(out, task, fresh)`` from ``tasks`` until ``None``; every figure's
    path (or error) through ``writer``.  After its imports the first worker forks
    ``siblings`` more (they share its imports and loaded fonts), which take tasks from the
    same queue."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops the workers

    def send(msg):
        with lock:
            writer.send(msg)

    try:
        _warm_up()
    except Exception as exc:  # pragma: no cover - a broken matplotlib
        for _ in range(siblings + 1):
            send(("failed", None, f"{type(exc).__name__}: {exc}"))
        return
    children: list[int] = []
    for _ in range(siblings):
        pid = os.fork()
        if pid == 0:
            children = []
            _die_with_parent()
            break
        children.append(pid)
    from .files import FigureFolder, draw_figure

    folders: dict = {}  # out -> (generation, FigureFolder)
    try:
        while True:
            item = tasks.get()
            if item is None:
                break
            out, task, generation = item
            if folders.get(out, (None,))[0] != generation:  # the files changed since (the results are complete now)
                folders[out] = (generation, FigureFolder(out))
            try:
                path = draw_figure(folders[out][1], task)
                send(("done", task, None if path is None else str(path)))
            except Exception as exc:
                send(("error", task, f"{type(exc).__name__}: {exc}"))
    finally:
        if not children and siblings and os.getpid() != _ROOT.get("pid"):
            os._exit(0)  # a sibling: no clean-up of the state it shares with the first worker
        for pid in children:
            os.waitpid(pid, 0)


_ROOT: dict = {}


#: How much lower than the command's the figure processes' scheduling priority is (``nice``):
#: they draw while the sweep computes, and on two cores the sweep and two drawing processes
#: shared them evenly -- the sweep stage of the 321-speed modal sweep took 1.3 s with the
#: figures against 0.5 s without them on a busy machine; yielding, the figures take what the
#: sweep leaves, and the sweep's results (which the last figures wait for) come first.
FIGURE_NICENESS = 10


def _first_worker(tasks, writer, lock, siblings: int) -> None:
    _ROOT["pid"] = os.getpid()
    _die_with_parent()
    try:
        os.nice(FIGURE_NICENESS)  # the siblings, forked from this process, inherit it
    except (AttributeError, OSError):  # pragma: no cover - no nice() here
        pass
    _worker(tasks, writer, lock, siblings)


def _die_with_parent() -> None:
    """On Linux, be killed when the process that started this one dies (a killed command
    leaves no figure process behind)."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
        except OSError:  # pragma: no cover - no glibc
            pass


class FigureWorkers:
    """A figure worker process (module docstring); its figures come back through
    :meth:`wait`."""

    def __init__(self):
        self._proc = None
        self._sent = 0
        self._generation = 0
        self._pending: list = []  # (out, task) to draw here when there is no worker
        self._n = min(2, _usable_cores())  # processes drawing (the first and its siblings)
        try:
            ctx = multiprocessing.get_context("fork")
            self._tasks = ctx.SimpleQueue()
            self._reader, self._writer = ctx.Pipe(duplex=False)
            self._lock = ctx.Lock()
            self._proc = ctx.Process(target=_first_worker, args=(self._tasks, self._writer, self._lock, self._n - 1),
                                     daemon=True)
            self._proc.start()
        except (ValueError, OSError) as exc:  # no fork here, or no process to be had
            log.info("figures drawn in this process (%s)", exc)
            self._proc = None

    def submit(self, out, tasks, *, fresh: bool = False) -> None:
        """Draw ``tasks`` (:func:`~railbridge.plot.tasks.figure_tasks`) of the folder ``out``;
        ``fresh``: its files changed since earlier tasks (re-read them)."""
        tasks = [tuple(t) for t in tasks]
        if self._proc is None:
            self._pending += [(str(out), t) for t in tasks]
            return
        self._generation += fresh
        for t in tasks:
            self._tasks.put((str(Path(out)), t, self._generation))
            self._sent += 1

    def wait(self) -> list[Path]:
        """Wait for every figure submitted; returns their paths (in completion order).

        Raises
        ------
        RuntimeError
            When a figure could not be drawn (the message names it and why).
        """
        if self._proc is None:
            from .files import FigureFolder, draw_figure

            folders: dict = {}
            written = []
            for out, t in self._pending:
                path = draw_figure(folders.setdefault(out, FigureFolder(out)), t)
                if path is not None:
                    written.append(path)
            self._pending = []
            return written
        written, errors = [], []
        while self._sent:
            if not self._reader.poll(0.5):
                if not self._proc.is_alive():  # killed, or crashed
                    errors.append(f"{self._sent} figure(s): the figure process ended before drawing them")
                    break
                continue
            status, task, value = self._reader.recv()
            if status == "failed":  # the workers could not start: nothing more comes from them
                errors.append(f"figures: {value}")
                break
            self._sent -= 1
            if status == "error":
                errors.append(f"{' '.join(task)}: {value}")
            elif value is not None:
                written.append(Path(value))
        if errors:
            raise RuntimeError("figure(s) not drawn: " + "; ".join(errors))
        return written

    def close(self, wait: bool = True) -> None:
        """Stop the worker: after :meth:`wait` (``wait``: let it finish), or at once (an
        interruption, an error: the figures it was drawing are left out)."""
        p, self._proc = self._proc, None
        if p is None:
            return
        try:
            for _ in range(self._n):  # one stop for each process drawing
                self._tasks.put(None)
        except (OSError, ValueError):  # pragma: no cover - the queue is gone
            pass
        p.join(timeout=2.0 if wait else 0.0)
        if p.is_alive():
            p.terminate()
            p.join()
