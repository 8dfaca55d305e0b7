"""The ``[report]`` table of a case or study file: who checked what, printed on the reports.
"""

from __future__ import annotations

import datetime

from ..model.report import REPORT_KEYS, ReportInfo
from ..tables import Table

__all__ = ["parse_report"]


def parse_report(top: Table) -> ReportInfo | None:
    """The optional ``[report]`` title block (project, bridge, engineer, checker, revision,
    date): strings; ``date`` may also be a TOML date (kept as YYYY-MM-DD)."""
    r = top.sub("report")
    if r is None:
        return None
    kw = {}
    for k in REPORT_KEYS:
        v = r.raw(k, None)  # read even when absent, so finish() lists it as allowed
        if v is None:
            continue
        if k == "date" and isinstance(v, (datetime.date, datetime.datetime)):
            v = v.isoformat()
        if isinstance(v, (int, float)) and not isinstance(v, bool) and k == "revision":
            v = f"{v:g}"  # revision = 2
        if not isinstance(v, str):
            raise r.error(k, f"expected a string, got {v!r}")
        kw[k] = v
    r.finish()
    return ReportInfo(**kw)
