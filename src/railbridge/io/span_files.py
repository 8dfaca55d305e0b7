"""``spans.csv``: the envelopes of a chain of decks span by span (:mod:`railbridge.post.spans`)."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ..post.spans import SPAN_COLUMNS, span_envelopes
from .results import write_text_atomic

__all__ = ["write_spans_csv", "span_summary"]


def span_summary(prepared, rows, vehicle_runs) -> dict | None:
    """The per-span envelopes of a sweep (:func:`~railbridge.post.spans.span_envelopes`) for
    ``summary.json``, or None for a bridge without deck joints."""
    case = prepared.case
    if not case.bridge.has_joints:
        return None
    return span_envelopes(case.bridge, case.outputs, rows, vehicle_runs)


def write_spans_csv(target: str | Path, spans: dict) -> Path:
    """``spans.csv``: one row per span, :data:`~railbridge.post.spans.SPAN_COLUMNS` (empty
    cells where a span has no deck output or the train no car bodies)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(SPAN_COLUMNS)
    for row in spans["spans"]:
        w.writerow(["" if isinstance(row[k], float) and not math.isfinite(row[k]) else
                    (repr(row[k]) if isinstance(row[k], float) else row[k]) for k in SPAN_COLUMNS])
    return write_text_atomic(target, buf.getvalue())
