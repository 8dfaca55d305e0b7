"""Results out (and back in): envelope CSV, histories netCDF (:mod:`.histories_file`), summary JSON.

Every file is written atomically: to a temporary file in the same folder, then renamed
over the target, so a reader never sees a half-written file and an interrupted sweep leaves
the previous complete version (or nothing) behind.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..post.envelopes import Envelope, envelope_of
from .histories_file import histories_dataset, read_histories, write_histories

__all__ = [
    "atomic_path",
    "write_text_atomic",
    "write_envelope_csv",
    "read_envelope_csv",
    "histories_dataset",
    "write_histories",
    "read_histories",
    "write_json",
    "read_json",
]


@contextlib.contextmanager
def atomic_path(target: str | Path):
    """Yield a temporary path next to ``target``; rename it over ``target`` on success."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    # mkstemp creates the file 0600; give it the permissions a plain open() would
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield Path(tmp)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text_atomic(target: str | Path, text: str) -> Path:
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


def _fmt(v: Any) -> str:
    if isinstance(v, str):
        return v
    return repr(float(v)) if not float(v).is_integer() or abs(v) >= 1e15 else f"{float(v):.1f}"


def write_envelope_csv(target: str | Path, envelope: Envelope) -> Path:
    """``envelope.csv``: one row per speed and output point, columns :data:`ENVELOPE_COLUMNS`
    (then :data:`VEHICLE_COLUMNS` for runs with vehicles)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    names = list(envelope.columns)
    w.writerow(names)
    for row in envelope.rows():
        w.writerow([_fmt(row[k]) for k in names])
    return write_text_atomic(target, buf.getvalue())


#: Columns of ``deck_forces.csv`` (one row per speed and deck-grid section).
DECK_FORCE_COLUMNS = (
    "speed_kmh", "x_m", "side", "max_moment_Nm", "min_moment_Nm", "max_shear_N", "min_shear_N",
    "static_max_moment_Nm", "static_min_moment_Nm", "static_max_shear_N", "static_min_shear_N",
)


def write_deck_forces_csv(target: str | Path, records: Sequence[dict]) -> Path:
    """``deck_forces.csv`` from the speed records (:func:`~railbridge.io.sweep_records.speed_record`
    with ``sections``): per speed and deck-grid section the extremes of the moment [N m] and
    shear [N] of the passage and of the train's static passage; ``side`` is ``left`` or
    ``right`` of ``x_m`` (the shear jumps at supports)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(DECK_FORCE_COLUMNS)
    for rec in records:
        s = rec["sections"]
        n = len(s["x"])
        smax = np.asarray(s["static_max"])[:, -n:]
        smin = np.asarray(s["static_min"])[:, -n:]
        for j in range(n):
            w.writerow([_fmt(rec["speed_kmh"]), _fmt(s["x"][j]), "right" if s["side"][j] > 0 else "left",
                        _fmt(s["max"][0][j]), _fmt(s["min"][0][j]), _fmt(s["max"][1][j]), _fmt(s["min"][1][j]),
                        _fmt(smax[0, j]), _fmt(smin[0, j]), _fmt(smax[1, j]), _fmt(smin[1, j])])
    return write_text_atomic(target, buf.getvalue())


def read_envelope_csv(path: str | Path) -> Envelope:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k in r:
            if k != "point":
                r[k] = float(r[k])
    return envelope_of(rows)


def write_json(target: str | Path, obj: Any, indent: int | None = 2) -> Path:
    """``obj`` as JSON; ``indent=None``: on one line, for the large machine-read files
    (``speeds.json``, the sweep's batches): Python's compiled encoder then writes it, 20 times
    faster than the indenting one."""

    def default(o):
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
        raise TypeError(f"not JSON serialisable: {type(o).__name__}")

    return write_text_atomic(target, json.dumps(obj, indent=indent, default=default) + "\n")


def read_json(path: str | Path) -> Any:
    return json.loads(Path(path).read_text(encoding="utf-8"))
