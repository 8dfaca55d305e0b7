"""Shared pieces of the HTML report: the study folder as cases, and HTML building blocks."""

from __future__ import annotations

import csv
import functools
import html
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..io.results import read_envelope_csv, read_histories, read_json, write_text_atomic
from ..post.envelopes import Envelope
from ..post.spectral import amplitude_spectrum, band_rms



_LONG_TABLE = 15  # rows; longer tables of figure data go to a CSV file only (linked), not into the page


@dataclass
class _Case:
    meta: dict  # the case's entry of study.json
    dir: Path
    label: str
    found_summary: dict | None  # summary.json of a finished case, else None
    found_envelope: Envelope | None  # its envelope.csv, else None

    @property
    def ok(self) -> bool:
        return self.found_summary is not None and self.found_envelope is not None

    @property
    def summary(self) -> dict:
        """summary.json of a finished case (:attr:`ok`); ValueError for another."""
        if self.found_summary is None:
            raise ValueError(f"case {self.meta.get('id')!r} has no results")
        return self.found_summary

    @property
    def envelope(self) -> Envelope:
        """The envelope of a finished case (:attr:`ok`); ValueError for another."""
        if self.found_envelope is None:
            raise ValueError(f"case {self.meta.get('id')!r} has no results")
        return self.found_envelope

    @functools.cached_property
    def histories(self):
        p = self.dir / "histories.nc"
        return read_histories(p) if p.exists() else None

    @property
    def point(self) -> str:
        """The first output point (the one the governing table reports)."""
        return self.envelope.points[0]

    @property
    def deck_points(self) -> list[str]:
        names = [e["point"] for e in self.summary.get("lm71", [])]
        return [p for p in self.envelope.points if p in names] or list(self.envelope.points)

    def midspan_point(self) -> str:
        """The deck point nearest to the middle of the first span."""
        x_mid = self.summary["bridge"]["spans_m"][0] / 2
        env = self.envelope
        deck = self.deck_points
        return min(deck, key=lambda p: abs(float(env.of_point(p)["x_m"][0]) - x_mid))


def _load_cases(out: Path, study: dict) -> list[_Case]:
    axes = [a["name"] for a in study.get("axes", [])]
    cases = []
    for c in study.get("cases", []):
        d = out / c["dir"]
        labels = c.get("labels") or {}
        label = " / ".join(str(labels.get(a, c.get("coords", {}).get(a, ""))) for a in axes) or c["id"]
        summary = envelope = None  # results of finished cases only (a running one's are partial)
        if c.get("status") == "done" and (d / "summary.json").exists() and (d / "envelope.csv").exists():
            summary = read_json(d / "summary.json")
            envelope = read_envelope_csv(d / "envelope.csv")
        cases.append(_Case(c, d, label, summary, envelope))
    return cases


def _figure_index(out: Path) -> list[dict]:
    """The study figures of plot.study's index that were drawn, plus any other PNG."""
    from ..plot.study import study_figure_index  # here: matplotlib only when a report is written

    index = []
    for e in map(dict, study_figure_index(out)):
        for k in ("png", "svg"):  # paths may be given relative to the study folder
            if e.get(k) and not Path(e[k]).is_absolute() and not Path(e[k]).exists():
                e[k] = out / e[k]
        if Path(e["png"]).exists():  # the index lists the figures planned, drawn or not
            index.append(e)
    known = {Path(e["png"]).resolve() for e in index}
    for png in sorted((out / "figures").glob("*.png")):
        if png.resolve() not in known:
            svg = png.with_suffix(".svg")
            index.append({"png": png, "svg": svg if svg.exists() else None, "kind": None, "fixed": None,
                          "varied": None, "caption": png.stem.replace("__", " — ").replace("_", " ")})
    return index


def _e(x) -> str:
    return html.escape(str(x), quote=True)


@dataclass(frozen=True)
class _Num:
    """A numeric table cell: shown as ``text``, full precision in ``data-value`` (SI)."""

    value: float
    text: str


class _Raw(str):
    """Already-escaped HTML."""


def _num(value, scale=1.0, digits=2) -> _Num | None:
    if value is None or not np.isfinite(value):
        return None
    return _Num(float(value), f"{float(value) * scale:.{digits}f}")


def _cell(c, tag="td") -> str:
    if c is None:
        return f"<{tag}>–</{tag}>"
    if isinstance(c, _Num):
        return f'<{tag} class="num" data-value="{c.value!r}">{_e(c.text)}</{tag}>'
    if isinstance(c, _Raw):
        return f"<{tag}>{c}</{tag}>"
    return f"<{tag}>{_e(c)}</{tag}>"


def _table(headers, rows, *, cls: str, fold_title: str | None = None) -> str:
    head = "".join(_cell(h, "th") for h in headers)
    body = "\n".join("<tr>" + "".join(_cell(c) for c in r) + "</tr>" for r in rows)
    t = f'<table class="{_e(cls)}"><thead><tr>{head}</tr></thead>\n<tbody>\n{body}\n</tbody></table>'
    if fold_title is not None and len(rows) > _LONG_TABLE:
        return f"<details><summary>{_e(fold_title)} ({len(rows)} rows)</summary>\n{t}\n</details>"
    return t


def _section(sid: str, title: str, body: str) -> str:
    return f'<section id="{_e(sid)}">\n<h2>{_e(title)}</h2>\n{body}\n</section>'


def _p(text: str, cls: str | None = None) -> str:
    c = f' class="{_e(cls)}"' if cls else ""
    return f"<p{c}>{_e(text)}</p>"


def _kmh(v) -> str:
    """A speed [km/h] as printed: to 0.5 km/h (the refinement's tolerance), e.g. 259.5, 260
    ("–" for None: a value the run's model does not have)."""
    return "–" if v is None else f"{round(float(v) * 2.0) / 2.0:g}"


class _SpeedNum(_Num):
    """A speed cell [km/h]: printed to 0.5 km/h; data files get the full value."""


def _speed_num(v) -> _SpeedNum | None:
    """A speed cell: printed to 0.5 km/h, the full value in ``data-value``."""
    return None if v is None or not np.isfinite(float(v)) else _SpeedNum(float(v), _kmh(v))


#: The title block's fields (the [report] table of a case or study file), in print order.
TITLE_FIELDS = (("project", "Project"), ("bridge", "Bridge"), ("engineer", "Engineer"), ("checker", "Checker"),
                ("revision", "Revision"), ("date", "Date"))


def _title_block(report: dict | None, inputs: list[dict] | None, generated: str, version: str = __version__) -> str:
    """The title block: the [report] fields ("–" when not given), the railbridge version, when
    the report was written and the SHA-256 of every input file as written."""
    report = report or {}
    rows = [f'<tr><th>{_e(label)}</th><td data-key="{key}">{_e(report.get(key) or "–")}</td></tr>'
            for key, label in TITLE_FIELDS]
    rows.append(f'<tr><th>railbridge</th><td data-key="version">{_e(version)}</td></tr>')
    rows.append(f'<tr><th>Generated</th><td data-key="generated">{_e(generated)}</td></tr>')
    for i in inputs or []:
        rows.append(f'<tr><th>Input file</th><td data-key="input"><code>{_e(i.get("file", "?"))}</code>, SHA-256 '
                    f'<code class="digest">{_e(i.get("sha256", "–"))}</code></td></tr>')
    if not inputs:
        rows.append('<tr><th>Input file</th><td data-key="input">– (not recorded)</td></tr>')
    return '<table class="title-block">\n' + "\n".join(rows) + "\n</table>"


def _csv_value(c):
    if c is None:
        return ""
    if isinstance(c, _SpeedNum):
        return f"{c.value:.4f}".rstrip("0").rstrip(".")  # refined speeds differ by less than 0.5 km/h
    if isinstance(c, _Num):
        return c.text
    return str(c)


def _data_file(folder: Path, rel: str, headers, rows, *, cls: str, title: str) -> str:
    """Write the data behind a figure to ``folder/rel`` (CSV, the cells as printed) and return
    the HTML: a link to the file, and the table itself when it is short (at most
    ``_LONG_TABLE`` rows), so that the printed report stays short."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([_csv_value(h) for h in headers])
    w.writerows([[_csv_value(c) for c in r] for r in rows])
    write_text_atomic(folder / rel, buf.getvalue())
    link = (f'<p class="data-link">{_e(title)}: <a class="csv" href="{_e(rel)}">{_e(rel)}</a> '
            f"(CSV, {len(rows)} rows, next to this report)</p>")
    if len(rows) > _LONG_TABLE:
        return link
    return _table(headers, rows, cls=cls) + "\n" + link


def _nearest_speed(c: _Case, target: float) -> float:
    avail = c.histories["speed_kmh"].values.astype(float)
    return float(avail[int(np.argmin(np.abs(avail - target)))])


def _aligned_records(sel: list[_Case], speeds: list[float], points: list[str]) -> tuple[list[np.ndarray], float | None]:
    """Raw acceleration records, each aligned on the leading axle's arrival on the deck (a
    track run starts approach_length / v earlier) and, at one common speed, cut to a common
    length, as in docs/track-validation.md, so that band RMS values compare like with like;
    and their time step [s] (None without cases)."""
    recs: list[np.ndarray] = []
    dt = None
    for c, v, p in zip(sel, speeds, points):
        ds = c.histories
        dt = float(ds.attrs["dt"])
        n = int(ds["n_steps"].sel(speed_kmh=v)) + 1
        acc = ds["acceleration_raw"].sel(speed_kmh=v, point=p).values[:n]
        approach = c.summary["track"].get("approach_length_m") or 0.0
        recs.append(acc[int(round(approach / (v / 3.6) / dt)):])
    if len(set(speeds)) == 1:
        m = min(r.size for r in recs)
        recs = [r[:m] for r in recs]
    return recs, dt


def _band_rms_values(sel, speeds, points, bands) -> list[list[float]]:
    """Per case, the RMS [m/s^2] in each band: amplitude spectrum and band_rms as
    ``railbridge compare`` computes them, on aligned records."""
    recs, dt = _aligned_records(sel, speeds, points)
    if dt is None:  # no cases
        return []
    out = []
    for r in recs:
        f, a = amplitude_spectrum(r, dt)
        out.append([float(band_rms(f, a, lo, hi)) for lo, hi in bands])
    return out


def _spectrum_speed(sel: list[_Case], wanted: float | None) -> float | None:
    """The speed run by every case nearest to ``wanted`` (default the lowest common one)."""
    common = None
    for c in sel:
        if c.histories is None:
            return None
        have = set(c.histories["speed_kmh"].values.astype(float).tolist())
        common = have if common is None else common & have
    if not common:
        return None
    target = min(common) if wanted is None else float(wanted)
    return min(common, key=lambda v: abs(v - target))
