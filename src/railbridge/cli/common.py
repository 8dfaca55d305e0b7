"""What the commands share: exit codes, the progress display, the output-folder checks, and
the refusals of :func:`railbridge.solve.prepare` located in the case file."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..errors import CaseError, UnstableStepError
from ..io.output_paths import check_output_dir, check_output_file

__all__ = ["EXIT_OK", "EXIT_FAILURE", "EXIT_BAD_INPUT", "EXIT_INTERRUPTED", "PIPE_EVERY_S", "Progress",
           "check_output_dir", "check_output_file", "force_text", "prepare_case", "progress", "require_results", "dt_text"]

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2
#: Interrupted by Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130


#: Off a terminal (pipes, logs, CI) a long loop prints a progress line at most this often [s]:
#: often enough that a log shows the run alive (the bundled fleet takes minutes), rarely
#: enough that a long sweep does not fill it.
PIPE_EVERY_S = 10.0


def _duration(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s} s" if s < 120 else f"{s // 60} min {s % 60:02d} s"


class Progress:
    """Progress of a loop over ``total`` items: a bar on a terminal (tqdm, on stderr); elsewhere
    a line on stdout at most every :data:`PIPE_EVERY_S` seconds -- items done, time so far and
    the time left at the mean pace -- unless ``every_s`` is None (the caller prints a line per
    item itself).  :meth:`write` prints a line above the bar."""

    def __init__(self, total: int, desc: str, unit: str, every_s=...):
        self.total, self.desc, self.done = total, desc, 0
        self.every_s = PIPE_EVERY_S if every_s is ... else every_s
        self._t0 = self._last = time.monotonic()
        self._bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=desc, unit=unit, leave=False)

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
            return
        now = time.monotonic()
        if self.every_s is None or self.done >= self.total or now - self._last < self.every_s:
            return  # the last item is followed by the command's own closing lines
        self._last = now
        spent = now - self._t0
        left = spent / self.done * (self.total - self.done)
        print(f"  ... {self.done} of {self.total} {self.desc} done, {_duration(spent)} so far, about "
              f"{_duration(left)} left", flush=True)

    def write(self, line: str) -> None:
        if self._bar is not None:
            self._bar.write(line)
        else:
            print(line, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def force_text(value: float, unit: str) -> str:
    """A section force for the terminal: ``"N m"`` in MN·m, ``"N"`` in MN (bridge decks carry
    meganewton-metres), else the value in its unit."""
    if unit == "N m":
        return f"{value / 1e6:.3g} MN·m"
    if unit == "N":
        return f"{value / 1e6:.3g} MN"
    return f"{value:.3g} {unit.replace('^2', '²')}"


def progress(total: int, desc: str, unit: str = "speed", every_s=...) -> Progress:
    """A :class:`Progress` of ``total`` ``desc`` (e.g. 33 "speeds"); ``every_s``: seconds
    between lines off a terminal (default :data:`PIPE_EVERY_S`), None for none."""
    return Progress(total, desc, unit, every_s)


def prepare_case(case, case_path: str):
    """:func:`prepare`, with its refusals (time step, plausibility, resources) located in the
    case file."""
    from ..solve import prepare

    try:
        return prepare(case)
    except UnstableStepError as exc:
        raise CaseError(str(exc), key="analysis.dt", source=case_path) from None
    except CaseError as exc:
        if exc.source is None:
            raise CaseError(exc.detail, key=exc.key, source=case_path) from None
        raise


def require_results(folder: str, option: str, histories: bool = True) -> None:
    """``folder`` must hold the complete output of ``railbridge run`` or ``sweep`` (with its
    histories when ``histories``: not the peak values of a single-mode estimate)."""
    d = Path(folder)
    if not d.is_dir():
        raise CaseError(f"{folder} is not a folder" if d.exists() else f"{folder}: no such folder", key=option)
    for name in ("summary.json", "envelope.csv"):
        if not (d / name).is_file():
            raise CaseError(f"{folder} holds no complete results ({name} missing); run `railbridge sweep` first",
                            key=option)
    from ..io.results import read_json

    summary = read_json(d / "summary.json")
    if summary.get("complete") is not True:
        raise CaseError(f"{folder} holds the results of an unfinished sweep (summary.json says complete: false); run "
                        "the same `railbridge sweep` again to finish it", key=option)
    if histories and not (d / "histories.nc").is_file():
        method = summary.get("method")
        why = (f"its results are peak values only ({method})" if method else
               "histories.nc missing; run `railbridge sweep` first")
        raise CaseError(f"{folder} holds no histories: {why}", key=option)


def dt_text(dt: float | None) -> str:
    """``"dt = 0.0005 s"``, or what a method without time steps has."""
    return "no time step (closed forms)" if dt is None else f"dt = {dt:g} s"
