"""The HTML report of a design check: one self-contained file.

It renders the result dictionary of a design check (JSON-ready: bridge, the EN 1991-2
6.4.4 decision, the basis of the check, the static part, the dynamic runs, the checks of
:mod:`railbridge.checks.eurocode` as dictionaries, optional acceleration envelopes) in the
look of the study report (same CSS, print stylesheet).  Figures are embedded as base64 PNG
data URIs and the styles are inline, so the file needs no network and no other file.  Every
key but ``checks`` is optional: what is missing is shown as "–" or left out.
"""

from __future__ import annotations

import base64
import datetime as _dt
import io
import logging
import math
import re
from pathlib import Path

from .. import __version__
from ..checks.rows import find_row
from ..io.results import write_text_atomic
from ..model.eurocode import (
    ACCELERATION_LIMIT_BALLASTED,
    ACCELERATION_LIMIT_DIRECT_FASTENING,
    BRIDGE_TYPES,
    code_damping_ratio,
)
from ._html import _cell, _data_file, _e, _kmh, _Num, _p, _section, _SpeedNum, _table, _title_block
from .html import _CSS, _JS

__all__ = ["write_check_report"]

log = logging.getLogger(__name__)

_CHECK_CSS = """
.verdict { display: inline-block; font-size: 2.2em; font-weight: 700; letter-spacing: 0.05em; padding: 0.1em 0.8em;
           border: 3px solid; border-radius: 4px; margin: 0.3em 0 0.6em; }
.verdict.pass { color: #060; border-color: #060; background: #eefbea; }
.verdict.fail { color: #b00; border-color: #b00; background: #fdecec; }
.verdict.unknown { color: #666; border-color: #999; }
.decision { font-size: 1.1em; }
ul.reasons li { margin: 0.25em 0; }
tr.failed td { background: #fdecec; } tr.failed td.result { color: #b00; font-weight: 700; }
tr.governs td { background: #fff4e5; } tr.not-checked td { color: #666; }
td.note { font-size: 0.92em; color: #333; max-width: 28em; }
@media print {
  section { break-before: auto; page-break-before: auto; }
  .verdict { border-width: 2px; }
  tr.failed td { background: #fdecec !important; print-color-adjust: exact; -webkit-print-color-adjust: exact; }
  tr.governs td { background: #fff4e5 !important; print-color-adjust: exact; -webkit-print-color-adjust: exact; }
}
"""

_MASS_STYLE = {"nominal": "-", "lower": "--", "upper": ":"}
#: The deck acceleration limit [m/s^2] by the result's bridge.track (None: not given).
_LIMIT_BY_TRACK: dict[str | None, float] = {"ballasted": ACCELERATION_LIMIT_BALLASTED,
                                            "direct-fastening": ACCELERATION_LIMIT_DIRECT_FASTENING}


# --- formatting ---------------------------------------------------------------------------------------------------


def _f(x) -> float | None:
    """``x`` as a finite float, else None (missing, None, NaN, not a number)."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _n(x, scale=1.0, digits=2, suffix="") -> _Num | None:
    v = _f(x)
    return None if v is None else _Num(v, f"{v * scale:.{digits}f}{suffix}")


def _speed(x) -> _Num | None:
    v = _f(x)
    return None if v is None else _Num(v, _kmh(v))


def _text(x, scale=1.0, digits=2, unit="") -> str:
    v = _f(x)
    return "–" if v is None else f"{v * scale:.{digits}f}" + (f" {unit}" if unit else "")


def _by_unit(x, unit: str) -> _Num | None:
    """A check value in its unit's usual display: metres as mm, accelerations to 3 decimals."""
    v = _f(x)
    if v is None:
        return None
    if unit == "m":
        return _Num(v, f"{v * 1e3:.2f} mm")
    if unit in ("m/s^2", "m/s²"):
        return _Num(v, f"{v:.3f} m/s²")
    return _Num(v, f"{v:.4g}" + ("" if unit in ("", "-") else f" {unit}"))


def speeds_to_half(text):
    """``text`` with every "<number> km/h" printed to 0.5 km/h (the refinement's tolerance):
    the check's governing train and speed come with the bisected speed, e.g. 263.125 km/h."""
    if not text:
        return text
    return re.sub(r"(\d+\.\d+)(\s*km/h)", lambda m: _kmh(float(m.group(1))) + m.group(2), str(text))


def _dl(items) -> str:
    return '<dl class="meta">' + "".join(f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in items) + "</dl>"


def _status(c: dict) -> str:
    s = c.get("status")
    if s:
        return str(s)
    passed = c.get("passed")
    if passed is None:
        return "not checked"
    if c.get("kind") == "design-load":
        return "covered" if passed else "governs"
    return "pass" if passed else "fail"


def _verdict(result: dict) -> bool | None:
    passed = result.get("passed")
    if passed is not None:
        return bool(passed)
    checks = result.get("checks") or []
    return None if not checks else not any(_status(c) == "fail" for c in checks)


# --- sections ---------------------------------------------------------------------------------------------------


def _header(result: dict) -> str:
    verdict = _verdict(result)
    cls, word = {True: ("pass", "PASS"), False: ("fail", "FAIL"), None: ("unknown", "NO VERDICT")}[verdict]
    sp = result.get("speeds") or {}
    speeds = "–"
    if _f(sp.get("start_kmh")) is not None and _f(sp.get("stop_kmh")) is not None:
        speeds = f"{_f(sp['start_kmh']):g}–{_f(sp['stop_kmh']):g} km/h"
        if _f(sp.get("step_kmh")) is not None:
            speeds += f" every {_f(sp['step_kmh']):g} km/h"
        if _f(sp.get("refine_kmh")) is not None:
            speeds += f", refined to {_f(sp['refine_kmh']):g} km/h near the peaks"
    meta = [
        ("maximum line speed", _text(result.get("line_speed_kmh"), digits=0, unit="km/h")),
        ("maximum design speed", _text(result.get("max_design_speed_kmh"), digits=0, unit="km/h")
         + " (1.2 × line speed, EN 1991-2 6.4.6.2)"),
        ("speeds analysed", speeds),
        ("case file", result.get("case_file") or "–"),
    ]  # fmt: skip
    generated = result.get("generated") or _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    n_fail = sum(_status(c) == "fail" for c in result.get("checks") or [])
    sub = (f"{n_fail} check{'s' if n_fail != 1 else ''} failed" if n_fail else
           "all checks made are met" if verdict else "")
    head = [f"<h1>{_e(result.get('title') or 'Design check')}</h1>",
            _title_block(result.get("report"), result.get("inputs"), generated,
                         result.get("railbridge_version") or __version__),
            f'<div class="verdict {cls}" id="verdict">{word}</div>' + (_p(sub, "muted") if sub else ""),
            _dl(meta)]
    return "<header>\n" + "\n".join(head) + "\n</header>"


def _table_6_6(bridge_type, spans: list[float], zeta: float) -> str:
    """How ζ compares with the lower limit of EN 1991-2 Table 6.6 (one span of a known type)."""
    if bridge_type not in BRIDGE_TYPES or len(spans) != 1:
        return ""
    code = code_damping_ratio(bridge_type, spans[0])
    if math.isclose(zeta, code, rel_tol=1e-6):
        return " (the lower limit of EN 1991-2 Table 6.6)"
    side = "above" if zeta > code else "below"
    return f" ({side} the EN 1991-2 Table 6.6 lower limit {code * 100:.3f} %)"


def _bridge_section(result: dict) -> str:
    b = result.get("bridge") or {}
    spans = [s for s in (_f(x) for x in b.get("spans_m") or []) if s is not None]
    cont = b.get("continuous")
    support = "" if cont is None else (", continuous" if cont else ", simply supported")
    track = b.get("track")
    limit = _LIMIT_BY_TRACK.get(track)
    zeta, dz = _f(b.get("damping_ratio")), _f(b.get("delta_zeta"))
    damping = "–" if zeta is None else f"{zeta * 100:.3f} %" + _table_6_6(b.get("bridge_type"), spans, zeta)
    meta = [
        ("spans", (" + ".join(f"{s:g}" for s in spans) + " m" if spans else "–") + support),
        ("determinant length L_Φ", _text(b.get("L_phi_m"), digits=2, unit="m") + " (EN 1991-2 Table 6.2)"),
        ("first natural frequency n0", _text(b.get("f1_hz"), digits=3, unit="Hz")),
        ("bridge type", b.get("bridge_type") or "–"),
        ("damping ratio ζ of the first mode (the model's, track included)", damping),
        ("additional damping Δζ (eq. 6.13)",
         "not added" if dz is None else f"{dz * 100:.4f} % (moving-load runs: ζ + Δζ = "
                                        f"{((zeta or 0.0) + dz) * 100:.3f} %)"),
        ("track", "–" if not track else f"{track}" + (f" (deck acceleration limit {limit:g} m/s², EN 1990 "
                                                      "A2.4.4.2.1)" if limit else "")),
    ]  # fmt: skip
    parts = [_dl(meta)]
    d = result.get("decision")
    if d:
        req = d.get("required")
        word = "–" if req is None else ("yes" if req else "no")
        cls = "" if req is None else (' class="fail"' if req else ' class="pass"')
        parts.append("<h3>Is a dynamic analysis required?</h3>")
        parts.append(f'<p class="decision"><strong{cls}>{_e(word)}</strong>'
                     + (f" — branch <code>{_e(d['branch'])}</code>" if d.get("branch") else "")
                     + (f" ({_e(d['clause'])})" if d.get("clause") else "") + "</p>")
        reasons = d.get("reasons") or []
        if reasons:
            parts.append('<ul class="reasons">' + "".join(f"<li>{_e(r)}</li>" for r in reasons) + "</ul>")
    return _section("bridge", "Bridge and decision", "\n".join(parts))


def _row(result: dict, id: str) -> dict | None:
    """The check row ``id`` of the result (rows are found by id, never by their clause's text)."""
    return find_row(result.get("checks") or [], id)


def _deflection_limit(result: dict) -> tuple[float | None, str]:
    """L/600 [m] and what L is: from the deflection check when there is one, else the span."""
    c = _row(result, "deflection")
    if c is not None and _f(c.get("limit")) is not None:
        return _f(c["limit"]), "limit of the deflection check" + (f" ({c['governing']})" if c.get("governing") else "")
    spans = [s for s in (_f(x) for x in (result.get("bridge") or {}).get("spans_m") or []) if s is not None]
    if spans:
        return max(spans) / 600.0, f"L = {max(spans):g} m" + (" (longest span)" if len(spans) > 1 else "")
    return None, ""


def _static_section(result: dict) -> str:
    s = result.get("static")
    if not s:
        return _section("static", "Static part", _p("No static results.", "muted"))
    chosen = s.get("dynamic_factor")
    phi, w = _f(s.get("phi")), _f(s.get("deflection_m"))
    lim, lim_note = _deflection_limit(result)
    point = s.get("point") or ""
    mark = {"phi2": " (used)" if chosen == "phi2" else "", "phi3": " (used)" if chosen == "phi3" else ""}
    name = {"phi2": "Φ2", "phi3": "Φ3"}.get(chosen, "Φ")
    alpha = _f(s.get("alpha"))
    load = f"α = {alpha:.2f} × {s.get('load_model') or 'LM71'}" if alpha is not None else "LM71"
    rows = [
        ["Φ2, carefully maintained track" + mark["phi2"], _n(s.get("phi2"), digits=4), "EN 1991-2 6.4.5.2 eq. (6.4)"],
        ["Φ3, standard maintenance" + mark["phi3"], _n(s.get("phi3"), digits=4), "EN 1991-2 6.4.5.2 eq. (6.5)"],
        [f"deflection under {load}" + (f" at {point}" if point else ""), _n(w, 1e3, 2, " mm"),
         "static, placed most unfavourably; the span's largest"],
        [f"× {name}", None if phi is None or w is None else _Num(w * phi, f"{w * phi * 1e3:.2f} mm"),
         "EN 1990 A2.4.4.2.3"],
        ["limit L/600", _n(lim, 1e3, 2, " mm"), lim_note],
    ]  # fmt: skip
    return _section("static", "Static part", _table(["quantity", "value", "note"], rows, cls="static"))


def _basis_section(result: dict) -> str:
    """The basis of the check: every choice and assumption the rows rest on."""
    rows = [[b.get("item"), speeds_to_half(b.get("value")) or None, b.get("note") or None]
            for b in result.get("basis") or []]
    if not rows:
        return ""
    return _section("basis", "Basis of the check", _table(["item", "value", "why / note"], rows, cls="basis"))


_RESULT_WORD = {"pass": "pass", "fail": "FAIL", "covered": "covered", "governs": "governs",
                "not checked": "not checked"}
_RESULT_CLASS = {"pass": "pass", "fail": "fail", "covered": "pass", "governs": "partly", "not checked": "muted"}
_ROW_CLASS = {"fail": "failed", "governs": "governs", "not checked": "not-checked"}


def _checks_section(result: dict) -> str:
    checks = result.get("checks") or []
    if not checks:
        return _section("checks", "Checks", _p("No checks in the result.", "muted"))
    head = "".join(_cell(h, "th") for h in ["clause", "quantity", "value", "limit", "utilisation",
                                            "governing (train, speed)", "result", "note"])
    rows = []
    for c in checks:
        st = _status(c)
        unit = str(c.get("unit") or "")
        cls = " ".join(x for x in ("check", _ROW_CLASS.get(st, "")) if x)
        cells = [
            _cell(c.get("clause") or None), _cell(c.get("quantity") or None), _cell(_by_unit(c.get("value"), unit)),
            _cell(_by_unit(c.get("limit"), unit)), _cell(_n(c.get("utilisation"), digits=3)),
            _cell(speeds_to_half(c.get("governing")) or None),
            f'<td class="result"><span class="{_RESULT_CLASS.get(st, "")}">{_e(_RESULT_WORD.get(st, st))}</span></td>',
            f'<td class="note">{_e(speeds_to_half(c.get("note")) or "")}</td>',
        ]  # fmt: skip
        rows.append(f'<tr class="{cls}" data-status="{_e(st)}">' + "".join(cells) + "</tr>")
    table = f'<table class="checks"><thead><tr>{head}</tr></thead>\n<tbody>\n' + "\n".join(rows) + "\n</tbody></table>"
    legend = _p("“FAIL”: a serviceability limit is exceeded.  “governs” (EN 1991-2 6.4.6.5): the dynamic load effect "
                "of the train exceeds Φ × LM71 and governs the design loads; this is not a failure.  “not checked”: "
                "the model cannot make the check (see the note).", "muted")
    return _section("checks", "Checks", table + "\n" + legend)


def _runs_section(result: dict) -> str:
    runs = result.get("runs") or []
    if not runs:
        d = result.get("decision") or {}
        if d.get("required") is False:
            msg = ("No dynamic analysis was run: it is not required (see the decision above), the static analysis "
                   "with the dynamic factor Φ suffices.")
        else:
            msg = "No dynamic runs in the result."
        body = _p(msg, "muted")
        if d.get("required"):
            body = '<div class="warning"><strong>A dynamic analysis is required</strong> but the result holds no ' \
                   "runs.</div>"
        return _section("runs", "Dynamic runs", body)
    rows = [[
        r.get("train"), r.get("model"), r.get("mass"), _n(r.get("mass_kg_per_m"), digits=0),
        _n(r.get("max_displacement_m"), 1e3, 2), _speed(r.get("speed_max_displacement_kmh")),
        _n(r.get("max_acceleration_ms2"), digits=3), _speed(r.get("speed_max_acceleration_kmh")),
        r.get("point_max_displacement"), _n(r.get("static_displacement_m"), 1e3, 2), _n(r.get("phi_dyn"), digits=4),
        _n(r.get("max_sprung_acceleration_ms2"), digits=3), _n(r.get("max_body_acceleration_ms2"), digits=3),
        None if r.get("n_speeds") is None else _Num(float(r["n_speeds"]), str(r["n_speeds"])),
    ] for r in runs]  # fmt: skip
    headers = ["train", "model", "mass", "mass [kg/m]", "max w [mm]", "at [km/h]", "max a [m/s²]", "at [km/h]",
               "w at (output)", "static w [mm]", "φ′dyn", "max sprung-mass a [m/s²]", "max car-body b_v [m/s²]",
               "speeds"]
    return _section("runs", "Dynamic runs", _table(headers, rows, cls="runs"))


def _acceleration_limit(result: dict) -> float | None:
    c = _row(result, "deck-acceleration")
    if c is not None and _f(c.get("limit")) is not None:
        return _f(c["limit"])
    track = (result.get("bridge") or {}).get("track")
    return _LIMIT_BY_TRACK.get(track)


def _curves(envelopes: dict) -> list[tuple[str, list[float], list[float]]]:
    """(key, speeds, max accelerations) of each envelope, sorted by speed, without missing values."""
    out = []
    for key, env in envelopes.items():
        if not isinstance(env, dict):
            continue
        pairs: list[tuple[float, float]] = []
        for v, a in zip(env.get("speed_kmh") or [], env.get("max_acceleration_ms2") or []):
            fv, fa = _f(v), _f(a)
            if fv is not None and fa is not None:
                pairs.append((fv, fa))
        pairs.sort(key=lambda p: p[0])
        if pairs:
            out.append((str(key), [p[0] for p in pairs], [p[1] for p in pairs]))
    return out


def _envelope_figure_png(curves, *, limit: float | None, line_speed: float | None, design_speed: float | None) -> bytes:
    from matplotlib import colormaps
    from matplotlib.figure import Figure  # here: matplotlib only when there is a figure

    fig = Figure(figsize=(9, 5), layout="constrained")
    ax = fig.subplots()
    trains = list(dict.fromkeys(k.split("/", 1)[0] for k, _, _ in curves))
    cmap = colormaps["tab10" if len(trains) <= 10 else "tab20"]
    for key, v, a in curves:
        train, _, mass = key.partition("/")
        ax.plot(v, a, ls=_MASS_STYLE.get(mass, "-"), marker="o", ms=2.5, lw=1.2,
                color=cmap(trains.index(train) % cmap.N), label=key)
    if limit is not None:
        ax.axhline(limit, color="C3", ls="--", lw=1.5, label=f"EN 1990 A2 limit {limit:g} m/s²")
    for row, (v, name, ls) in enumerate(((line_speed, "line speed", ":"), (design_speed, "max. design speed", "-."))):
        if v is not None:
            # each label left of its line (the design speed is the axis' right end), on a row of
            # its own: the two lines are only 1.2 x apart, and their labels overlapped on one row
            ax.axvline(v, color="0.4", ls=ls, lw=1)
            ax.annotate(f"{name} {v:g} km/h", (v, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(-3, -12 - 12 * row), textcoords="offset points", fontsize=8, color="0.3", ha="right",
                        bbox={"boxstyle": "square,pad=0.1", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})
    ax.set_xlabel("train speed [km/h]")
    ax.set_ylabel("max. deck acceleration [m/s²]")
    top = max([a for _, _, acc in curves for a in acc] + ([limit] if limit is not None else []))
    ax.set_ylim(0.0, 1.15 * top if top > 0 else 1.0)  # room above the limit line for the labels
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=1 + len(curves) // 12, loc="upper left")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def _figure_section(result: dict, folder: Path) -> str:
    curves = _curves(result.get("envelopes") or {})
    if not curves:
        return ""
    limit = _acceleration_limit(result)
    png = _envelope_figure_png(curves, limit=limit, line_speed=_f(result.get("line_speed_kmh")),
                               design_speed=_f(result.get("max_design_speed_kmh")))
    caption = ("Figure 1. Maximum deck acceleration (filtered to the EN 1990 A2.4.4.2.1 cut-off) against speed, "
               "per train and mass (solid nominal, dashed lower, dotted upper)"
               + (f"; the limit {limit:g} m/s²." if limit is not None else "."))
    img = (f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{base64.b64encode(png).decode("ascii")}">'
           f"<figcaption>{_e(caption)}</figcaption></figure>")
    speeds = sorted({s for _, v, _ in curves for s in v})
    by = [dict(zip(v, a)) for _, v, a in curves]
    rows = [[_SpeedNum(s, _kmh(s)), *[_n(b.get(s), digits=3) for b in by]] for s in speeds]
    table = _data_file(folder, "check-data/acceleration_envelopes.csv",
                       ["speed [km/h]", *[f"{k} [m/s²]" for k, _, _ in curves]], rows, cls="figure-data",
                       title="Values behind the figure")
    return _section("envelopes", "Acceleration envelopes", img + "\n" + table)


# --- the document -----------------------------------------------------------------------------------------------


def write_check_report(result: dict, path: str | Path) -> Path:
    """Write the HTML report of a design check result to ``path`` (atomically) and return it.

    Parameters
    ----------
    result : dict
        The design check result (keys ``title``, ``case_file``, ``railbridge_version``,
        ``generated``, ``bridge``, ``line_speed_kmh``, ``max_design_speed_kmh``, ``speeds``,
        ``decision``, ``basis`` (rows ``{"item", "value", "note"}``), ``static``, ``runs``, ``checks`` (each as
        :meth:`railbridge.checks.eurocode.CheckResult.as_dict`), ``passed`` and the optional
        ``envelopes`` {"<train>/<mass>": {"speed_kmh", "max_acceleration_ms2",
        "max_displacement_m"}}).  Missing keys are shown as "–" or their section says so.
    path : path
        The HTML file to write; the values behind the figure go to
        ``check-data/acceleration_envelopes.csv`` beside it (linked from the report).

    Returns
    -------
    Path
    """
    if not isinstance(result, dict):
        raise TypeError(f"result must be a dict, got {type(result).__name__}")
    sections = [_header(result), _bridge_section(result), _basis_section(result), _static_section(result),
                _checks_section(result), _runs_section(result), _figure_section(result, Path(path).parent)]
    title = _e(result.get("title") or "Design check")
    doc = (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
           f'<meta name="viewport" content="width=device-width, initial-scale=1">\n'
           f'<meta name="generator" content="railbridge {_e(__version__)}">\n<title>{title}</title>\n'
           f"<style>{_CSS}{_CHECK_CSS}</style>\n<script>{_JS}</script>\n</head>\n<body>\n"
           + "\n".join(s for s in sections if s) + "\n</body>\n</html>\n")
    out = write_text_atomic(path, doc)
    log.info("check report written to %s", out)
    return out
