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

from ..errors import ResultFileError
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
    "json_text",
    "json_list_text",
    "read_json",
    "write_influence_csv",
    "read_table_csv",
    "INFLUENCE_COLUMNS",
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
    except OSError as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if exc.filename is None or str(exc.filename) == tmp:
            # a failed write() (disk full, say) names no file, or the temporary one: name the target
            raise OSError(exc.errno, exc.strerror or str(exc), str(target)) from exc
        raise
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text_atomic(target: str | Path, text: str) -> Path:
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


def _fmt(v: Any) -> str:
    if type(v) is float:  # the common case first: an integral float below 1e15 too, repr(140.0) == "140.0"
        return repr(v)
    if isinstance(v, str):
        return v
    f = float(v)
    return repr(f) if not f.is_integer() or abs(f) >= 1e15 else f"{f:.1f}"


def write_envelope_csv(target: str | Path, envelope: Envelope) -> Path:
    """``envelope.csv``: one row per speed and output point, columns :data:`ENVELOPE_COLUMNS`
    (then :data:`VEHICLE_COLUMNS` for runs with vehicles)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    names = list(envelope.columns)
    w.writerow(names)
    w.writerows([_fmt(row[k]) for k in names] for row in envelope.rows())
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
    # every field is a number or left / right: no field the csv module would quote, so the
    # rows are joined here (the csv writer and a _fmt call per number were most of the time
    # of a 321-speed sweep's file, 3500 rows)
    lines = [",".join(DECK_FORCE_COLUMNS)]
    fixed: dict = {}  # the sections and the static passage: the same at every speed, formatted once
    for rec in records:
        s = rec["sections"]
        key = _values_key(s["x"], s["side"], s["static_max"], s["static_min"])
        cols = fixed.get(key)
        if cols is None:
            n = len(s["x"])
            smax = np.asarray(s["static_max"])[:, -n:]
            smin = np.asarray(s["static_min"])[:, -n:]
            cols = fixed[key] = [(f"{_fmt(s['x'][j])},{'right' if s['side'][j] > 0 else 'left'}",
                                  f"{_fmt(smax[0, j])},{_fmt(smin[0, j])},{_fmt(smax[1, j])},{_fmt(smin[1, j])}")
                                 for j in range(n)]
        speed = _fmt(rec["speed_kmh"])
        (m_hi, v_hi), (m_lo, v_lo) = s["max"], s["min"]
        lines += [f"{speed},{where},{a},{b},{c},{d},{static}" for (where, static), a, b, c, d in
                  zip(cols, _fmts(m_hi), _fmts(m_lo), _fmts(v_hi), _fmts(v_lo))]
    return write_text_atomic(target, "\n".join(lines) + "\n")


def _fmts(values) -> list[str]:
    """:func:`_fmt` of each of ``values``, a float's ``repr`` taken directly."""
    return [repr(v) if type(v) is float else _fmt(v) for v in values]


def _values_key(*values) -> tuple:
    """A key equal for equal lists of numbers bit for bit (-0.0 is not 0.0: they print
    differently), from their float64 bytes and shapes: ``repr`` of the lists, which was the
    key, cost a third of the file's time."""
    arrays = [np.asarray(v, dtype=np.float64) for v in values]
    return tuple((a.shape, a.tobytes()) for a in arrays)


def write_influence_csv(target: str | Path, lines) -> Path:
    """``influence_lines.csv`` from :class:`~railbridge.fe.influence.InfluenceLines`: one row
    per output point and load position ``s_m`` on the running surface, the deflection at the
    point per unit load [m/N] and, with section forces, its deck section's moment [N m / N]
    and shear [N / N]."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    forces = lines.moment is not None
    w.writerow(INFLUENCE_COLUMNS if forces else INFLUENCE_COLUMNS[:3])
    for i, p in enumerate(lines.points):
        for j, s in enumerate(lines.s):
            row = [p, _fmt(s), _fmt(lines.deflection[i, j])]
            if forces:
                row += [_fmt(lines.moment[i, j]), _fmt(lines.shear[i, j])]
            w.writerow(row)
    return write_text_atomic(target, buf.getvalue())


#: Columns of ``influence_lines.csv`` (the last two with section forces).
INFLUENCE_COLUMNS = ("point", "s_m", "deflection_m_per_N", "moment_Nm_per_N", "shear_N_per_N")


def read_table_csv(path: str | Path, text_columns: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """A numeric CSV result table (``deck_forces.csv``, ``influence_lines.csv``) back as
    columns: float64 arrays, ``text_columns`` as str arrays (:class:`ResultFileError` when it
    cannot be parsed)."""
    data = Path(path).read_bytes()
    try:
        if not data.endswith(b"\n"):
            raise ValueError("the last line is cut short")
        rows = list(csv.reader(io.StringIO(data.decode("utf-8"), newline="")))
        header, body = rows[0], rows[1:]
        if not body or any(len(r) != len(header) for r in body):
            raise ValueError("no rows, or a row with a missing or an extra column")
        cols = {h: [r[k] for r in body] for k, h in enumerate(header)}
        return {h: np.asarray(v, dtype=str if h in text_columns else float) for h, v in cols.items()}
    except (csv.Error, UnicodeDecodeError, ValueError, IndexError) as exc:
        raise _unreadable(path, exc) from None


def _unreadable(path: str | Path, exc: BaseException) -> ResultFileError:
    """The error for a result file that cannot be parsed (truncated, corrupt, not ours)."""
    why = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return ResultFileError(f"cannot read this result file ({why[:200]}): it is truncated, corrupt or not written by "
                           "railbridge; run the command that wrote it again (into the same folder, it is rewritten)",
                           source=str(path))


def read_envelope_csv(path: str | Path) -> Envelope:
    """An ``envelope.csv`` back (:class:`ResultFileError` when it cannot be parsed)."""
    data = Path(path).read_bytes()
    try:
        if not data.endswith(b"\n"):  # every line we write ends so: a cut file does not
            raise ValueError("the last line is cut short")
        rows = list(csv.DictReader(io.StringIO(data.decode("utf-8"), newline="")))
    except (csv.Error, UnicodeDecodeError, ValueError) as exc:
        raise _unreadable(path, exc) from None
    try:
        for r in rows:
            if None in r or any(v is None for v in r.values()):
                raise ValueError("a row with a missing or an extra column")
            for k in r:
                if k != "point":
                    r[k] = float(r[k])
        if not rows:
            raise ValueError("no rows")
        return envelope_of(rows)
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        raise _unreadable(path, exc) from None


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def json_text(obj: Any, indent: int | None = None) -> str:
    """``obj`` as the JSON text :func:`write_json` writes (without its final newline)."""
    return json.dumps(obj, indent=indent, default=_json_default)


def json_list_text(head: dict, key: str, item_texts: Sequence[str]) -> str:
    """``json_text({**head, key: items})`` from the items' own :func:`json_text` (one line,
    ``indent=None``; the same text: the encoder joins a list's items with ", " and writes
    ``key: value`` with ": "), so that items already encoded once are not encoded again."""
    lead = json_text(head)[:-1] + (", " if head else "")
    return f"{lead}{json.dumps(key)}: [{', '.join(item_texts)}]}}"


def write_json(target: str | Path, obj: Any, indent: int | None = 2) -> Path:
    """``obj`` as JSON; ``indent=None``: on one line, for the large machine-read files
    (``speeds.json``, the sweep's batches): Python's compiled encoder then writes it, 20 times
    faster than the indenting one."""
    return write_text_atomic(target, json_text(obj, indent) + "\n")


def read_json(path: str | Path) -> dict[str, Any]:
    """A JSON result file back: an object (every file railbridge writes is one), else
    :class:`ResultFileError`."""
    text = Path(path).read_bytes()
    try:
        obj = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        raise _unreadable(path, exc) from None
    if not isinstance(obj, dict):
        raise _unreadable(path, ValueError(f"a JSON object expected, got a {type(obj).__name__}"))
    return obj
