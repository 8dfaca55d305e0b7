"""The HTML report of a study folder: one self-contained file, ``DIR/report.html``.

Everything comes from the folder written by ``railbridge study`` (``study.json``, each case's
sweep folder, ``figures/``); only the reference study's reported findings are constants here,
and they are cited.  Figures are embedded as base64 PNG data URIs and the styles are inline,
so the file needs no network and no other file to be read or printed.
"""

from __future__ import annotations

import base64
import datetime as _dt
import logging
from pathlib import Path
from typing import Literal

import numpy as np

from .. import __version__
from ..checks.eurocode import acceleration_check, deflection_check, n0_limits, phi2
from ..io.results import read_json, write_text_atomic
from .validation import validation_checks
from ._html import _spectrum_speed, _Case, _load_cases, _figure_index, _e, _Num, _Raw, _num, _table, _section, _p, _kmh, _nearest_speed, _band_rms_values
from ._html import _data_file, _speed_num, _SpeedNum, _title_block
from .comparison import STUDY_BAND_HZ, _reference_section

__all__ = ["write_report"]

log = logging.getLogger(__name__)


def _header(out: Path, study: dict, cases: list[_Case]) -> str:
    now = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    head = [f"<h1>{_e(study.get('title') or out.name)}</h1>", _title_block(study.get("report"), study.get("inputs"), now)]
    if study.get("description"):
        head.append(_p(study["description"], "description"))
    parts = []
    speeds = study.get("speeds_kmh") or []
    ref = study.get("refinement")
    meta = [
        ("study folder", out.name),
        ("study complete", "yes" if study.get("complete") else "no (results so far)"),
        ("speeds", f"{_kmh(min(speeds))}–{_kmh(max(speeds))} km/h, {len(speeds)} speeds"
                   + (f", refined around peaks to {ref['tolerance_kmh']:g} km/h" if ref else "") if speeds else "–"),
    ]
    for a in study.get("axes", []):
        meta.append((f"axis “{a['name']}” ({a['key']})", ", ".join(a.get("labels") or a["values"])))
    parts.append('<dl class="meta">' + "".join(f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in meta) + "</dl>")
    estimates: dict[str, list[str]] = {}
    for c in cases:
        est = ((c.summary if c.ok else {}).get("vehicles") or {}).get("estimate")
        if est:
            estimates.setdefault(est, []).append(c.label)
    for est, labels in estimates.items():
        parts.append(
            '<div class="warning"><strong>Estimated vehicle data.</strong> '
            f"The cases {_e(', '.join(labels))} use vehicle data that are estimates: “{_e(est)}”. "
            "Their interaction results depend on these values (see the comparison section).</div>"
        )
    rows = [[c.meta["id"], c.label, c.meta.get("status", "?"), _num(c.meta.get("seconds"), digits=1),
             c.meta.get("error") or ""] for c in cases]
    parts.append(_table(["case", "coordinates", "status", "time [s]", "error"], rows, cls="cases"))
    return "<header>\n" + "\n".join(head) + "\n</header>\n" + _section("study", "Study", "\n".join(parts))


def _model_section(cases: list[_Case]) -> str:
    rows = []
    for c in cases:
        if not c.ok:
            continue
        s = c.summary
        m, a, tr, veh = s["model"], s["analysis"], s["train"], s.get("vehicles")
        params = ", ".join(f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}"
                           for k, v in (a.get("integrator_parameters") or {}).items())
        dofs = f"{m['n_dof']}" + (f" ({veh['n_dof_with_vehicles']} with vehicles)" if veh else "")
        rows.append([
            c.label, str(m["elements"]), dofs, str(m["half_bandwidth"]), _num(a["dt_s"], 1e3, 3),
            f"{a['integrator']}" + (f" ({params})" if params else ""), m["damping"],
            _num(m["damping_ratio_f1"], 100, 3), _num(m["cutoff_hz"], digits=1), _num(m["frequencies_hz"][0], digits=3),
            s["track"]["model"], f"{tr['name']}, {tr['model']} ({tr['n_axles']} axles)",
        ])  # fmt: skip
    body = _table(["case", "elements", "DOFs", "half-bandwidth", "dt [ms]", "integrator", "damping", "ζ at f1 [%]",
                   "cut-off [Hz]", "f1 [Hz]", "track", "train"], rows, cls="model")
    return _section("model", "Model summary", body)


def _local_maxima(speeds: np.ndarray, values: np.ndarray) -> list[tuple[float, float]]:
    """Interior local maxima of an envelope over speed, largest first."""
    k = [i for i in range(1, len(values) - 1) if values[i] > values[i - 1] and values[i] >= values[i + 1]]
    return sorted(((float(speeds[i]), float(values[i])) for i in k), key=lambda p: -p[1])


def _governing_section(cases: list[_Case]) -> str:
    rows, vrows, frows = [], [], []
    for c in cases:
        if not c.ok:
            continue
        env, p = c.envelope, c.point
        d, a = env.peak("max_displacement_m", p), env.peak("max_acceleration_ms2", p)
        col = env.of_point(p)
        v = col["speed_kmh"]
        lo, hi = float(v.min()), float(v.max())
        pred = [r for r in c.summary.get("resonance_speeds_kmh", []) if lo <= r["speed_kmh"] <= hi]
        observed = _local_maxima(v, col["max_displacement_m"])
        rows.append([
            c.label, p, _num(d["max_displacement_m"], 1e3), _speed_num(d["speed_kmh"]),
            _num(a["max_acceleration_ms2"], digits=3), _speed_num(a["speed_kmh"]),
            "; ".join(f"{_kmh(r['speed_kmh'])} (i = {r['order']})" for r in pred) or "none in range",
            "; ".join(f"{_kmh(s)} ({w * 1e3:.2f} mm)" for s, w in observed) or "none (maximum at an end of the range)",
        ])  # fmt: skip
        if "max_moment_Nm" in env.columns:
            m, lo = env.peak("max_moment_Nm", p), float(np.min(col["min_moment_Nm"]))
            sh = env.peak("max_shear_N", p)
            frows.append([
                c.label, p, _num(m["max_moment_Nm"], 1e-6, 3), _speed_num(m["speed_kmh"]),
                _num(float(np.max(col["dynamic_factor_moment"])), digits=3), _num(lo, 1e-6, 3),
                _num(sh["max_shear_N"], 1e-6, 3), _speed_num(sh["speed_kmh"]),
                _num(float(np.max(col["dynamic_factor_shear"])), digits=3),
            ])  # fmt: skip
        vg = c.summary.get("vehicles_governing")
        if vg:
            vrows.append([
                c.label, _num(vg["min_contact_force_n"], 1e-3, 1), _kmh(vg["speed_min_contact_force_kmh"]),
                _num(vg["max_unloading_ratio"], digits=3), _num(vg["max_sprung_acceleration_ms2"], digits=2),
                _kmh(vg["speed_max_sprung_acceleration_kmh"]),
                _num(vg.get("max_body_acceleration_ms2"), digits=3), _kmh(vg.get("speed_max_body_acceleration_kmh")),
                vg.get("comfort_level") or "not assessed",
                ", ".join(map(_kmh, vg.get("speeds_with_separation_kmh", []))) or "none",
                "; ".join(
                    f"{k['what']} x = {k['x_m']:g} m: flights at {len(k['speeds_with_flights_kmh'])} speed(s), "
                    f"≤ {1e3 * k['max_flight_time_s']:.1f} ms, landing impulse ≤ {k['max_landing_impulse_ns']:.0f} N s"
                    + (f", contact force {1e-3 * k['min_contact_force_n']:.1f}–{1e-3 * k['max_contact_force_n']:.1f} kN"
                       if k.get("min_contact_force_n") is not None else "")  # Hertz: the kink's own extremes
                    for k in vg.get("kink_events", [])
                ) + ("; the smallest contact force lies in a kink's wake (Hertz wheels bouncing after a flight there)"
                     if vg.get("min_contact_force_in_kink_wake") else "") or "none",
            ])  # fmt: skip
    body = [
        _p("Peak displacement and acceleration (filtered to the cut-off) of the first output point over all speeds "
           "(envelope.csv), the resonance speeds predicted by v_i = n0·D/i inside the speed range (summary.json), and "
           "the speeds of the local maxima of the displacement envelope."),
        _table(["case", "point", "max displacement [mm]", "at [km/h]", "max acceleration [m/s²]", "at [km/h]",
                "predicted resonances [km/h]", "observed peaks [km/h]"], rows, cls="governing"),
    ]  # fmt: skip
    if frows:
        body += [
            "<h3>Bending moments and shears</h3>",
            _table(["case", "point", "max sagging moment [MN·m]", "at [km/h]", "dynamic factor (moment)",
                    "min moment (hogging) [MN·m]", "max |shear| [MN]", "at [km/h]", "dynamic factor (shear)"],
                   frows, cls="forces"),
            _p("Deck section at the first output point, over all speeds (envelope.csv). The dynamic factor is the "
               "largest ratio over the speeds of the dynamic extreme to that of the same train's static passage "
               "(README, \"Bending moments and shears\"); each case's deck_forces.csv and figures/deck_forces.png give "
               "them along the whole deck."),
        ]  # fmt: skip
    if vrows:
        body += [
            "<h3>Vehicles</h3>",
            _table(["case", "min contact force [kN]", "at [km/h]", "max ΔF/F", "max sprung-mass acc. [m/s²]",
                    "at [km/h]", "max car-body acc. b_v [m/s²]", "at [km/h]", "comfort (EN 1990 Table A2.9)",
                    "separations at [km/h]", "kink events (slope breaks of the running surface)"],
                   vrows, cls="vehicles"),
            _p("Contact forces and ΔF/F are taken without the landing zone after each kink of the running surface "
               "(V × (flight time + 10 ms)): without a track the deck ends are kinks next to rigid ground, where "
               "rigid wheels fly for a few ms and land with a plastic impact, reported as kink events (flight time, "
               "landing impulse) since the peak force of an impact is its impulse over one time step; a track model "
               "(continuous rail over the joint) removes them. Separations are losses of contact away from kinks. "
               "Comfort is not assessed by the per-axle sprung-mass model (no car body, no secondary suspension): "
               "see the deflection-based comfort criterion of railbridge check. Multibody cars report the vertical "
               "car-body acceleration b_v (front bogie, centre, rear bogie of every body, while the point is on the "
               "window and for 1 s of travel past it) and its comfort level."),
        ]  # fmt: skip
    return _section("governing", "Governing values", "\n".join(body))


def _span_of(spans: list[float], x: float) -> float:
    edges = np.concatenate([[0.0], np.cumsum(spans)])
    k = int(np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(spans) - 1))
    return float(spans[k])


def _checks_section(cases: list[_Case], ballasted: bool) -> str:
    rows: list[list] = []
    notes: dict[str, list[str]] = {}  # note -> the cases it is about
    for c in cases:
        if not c.ok:
            continue
        env, s = c.envelope, c.summary
        peaks = [env.peak("max_acceleration_ms2", p) for p in c.deck_points]
        best = max(peaks, key=lambda r: r["max_acceleration_ms2"])
        results = [acceleration_check(best["max_acceleration_ms2"], ballasted=ballasted,
                                      speed_kmh=round(best["speed_kmh"] * 2.0) / 2.0,  # printed to 0.5 km/h
                                      where=best["point"])]
        spans = s["bridge"]["spans_m"]
        for e in s.get("lm71", []):
            span = _span_of(spans, e["x_m"])
            r = deflection_check(e["deflection_m"], span, phi2(span), where=e["point"])
            results.append(r)
        for r in results:
            scale, unit, dg = (1e3, "mm", 2) if r.unit == "m" else (1.0, "m/s²", 3)
            rows.append([
                c.label, r.quantity, r.clause, _Num(r.value, f"{r.value * scale:.{dg}f} {unit}"),
                _Num(r.limit, f"{r.limit * scale:.{dg}f} {unit}"), _Num(r.utilisation, f"{r.utilisation:.3f}"),
                r.governing, _Raw('<span class="pass">pass</span>' if r.passed else '<span class="fail">FAIL</span>'),
                r.note,
            ])  # fmt: skip
        span0, f1 = spans[0], s["model"]["frequencies_hz"][0]
        if 4.0 <= span0 <= 100.0:
            lim = n0_limits(span0)
            inside = lim.lower <= f1 <= lim.upper
            note = (f"f1 = {f1:.3f} Hz {'within' if inside else 'outside'} the limits {lim.lower:.3f}–"
                    f"{lim.upper:.3f} Hz for L = {span0:g} m" + ("" if inside else ": a dynamic analysis is required"))
            notes.setdefault(note, []).append(c.label)
    body = [
        _p(("Deck acceleration ≤ 3.5 m/s² with ballasted track" if ballasted else
            "Deck acceleration ≤ 5.0 m/s² with direct-fastened track")
           + " (EN 1990 A2.4.4.2.1), the largest over the deck output points and speeds; vertical deflection under "
           "LM71 (α = 1, placed most unfavourably) × Φ2 (carefully maintained track, EN 1991-2 6.4.5.2, L_Φ = the "
           "span) ≤ L/600 (EN 1990 A2.4.4.2.3). Utilisation = value / limit."),
        _table(["case", "check", "clause", "value", "limit", "utilisation", "governing", "result", "note"], rows,
               cls="checks"),
    ]  # fmt: skip
    if notes:
        body.append("<h3>First natural frequency against EN 1991-2 6.4.4 (Figure 6.10)</h3>")
        body.append("<ul>" + "".join(f"<li>{_e(', '.join(cs))}: {_e(n)}.</li>" for n, cs in notes.items()) + "</ul>")
    return _section("checks", "EN 1990 A2 checks", "\n".join(body))


def _matching(cases: list[_Case], entry: dict, axes: list[dict]) -> list[_Case]:
    """The done cases drawn in a figure of the index, in the order of the varied axis."""
    fixed = entry.get("fixed") or {}
    if "axis" in fixed and "value" in fixed:  # plot.study's form {"axis", "value", "label"}
        fixed = {fixed["axis"]: fixed["value"]}
    sel = [c for c in cases if c.ok and all(
        c.meta.get("coords", {}).get(k) == v or (c.meta.get("labels") or {}).get(k) == v for k, v in fixed.items())]
    varied = entry.get("varied")
    order = next((a["values"] for a in axes if a["name"] == varied), None)
    if order:
        sel.sort(key=lambda c: order.index(c.meta["coords"][varied]) if c.meta["coords"].get(varied) in order else 99)
    return sel


def _curve_label(c: _Case, entry: dict) -> str:
    varied = entry.get("varied")
    return str((c.meta.get("labels") or {}).get(varied) or c.label)


def _envelope_table(sel: list[_Case], entry: dict, out: Path, stem: str) -> str:
    speeds = sorted({float(v) for c in sel for v in c.envelope.of_point(c.point)["speed_kmh"]})
    headers = ["speed [km/h]"]
    cols = []
    for c in sel:
        col = c.envelope.of_point(c.point)
        by = {float(v): (w, a)
              for v, w, a in zip(col["speed_kmh"], col["max_displacement_m"], col["max_acceleration_ms2"])}
        headers += [f"{_curve_label(c, entry)}: w [mm]", f"{_curve_label(c, entry)}: a [m/s²]"]
        cols.append(by)
    rows = []
    for v in speeds:
        row: list[_Num | None] = [_SpeedNum(v, _kmh(v))]
        for by in cols:
            w, a = by.get(v, (None, None))
            row += [_num(w, 1e3), _num(a, digits=3)]
        rows.append(row)
    return _data_file(out, f"report-data/{stem}.csv", headers, rows, cls="figure-data",
                      title="Values behind the figure")


def _spectrum_tables(sel: list[_Case], entry: dict, study: dict, out: Path, stem: str) -> str:
    """The values of a study spectrum figure: as plot.study draws them, each curve at the run
    nearest to the study's spectrum speed, at the histories' first point."""
    sel = [c for c in sel if c.histories is not None]
    if not sel:
        return _p("No histories: no table.", "muted")
    wanted = study.get("spectrum_speed_kmh")
    target = float(min(study.get("speeds_kmh") or [_spectrum_speed(sel, None)])) if wanted is None else float(wanted)
    speeds = [_nearest_speed(c, target) for c in sel]
    points = [str(c.histories["point"].values[0]) for c in sel]
    cut = max(float(c.histories.attrs["cutoff_hz"]) for c in sel)
    bands = [(0.0, 10.0), STUDY_BAND_HZ, (30.0, max(60.0, 1.5 * cut))]
    rms = _band_rms_values(sel, speeds, points, bands)
    names = [_curve_label(c, entry) + ("" if len(set(speeds)) == 1 else f" ({_kmh(v)} km/h)") for c, v in zip(sel, speeds)]
    parts = []
    if any(v != target for v in speeds):
        parts.append(_p(f"Not every case has a run at {_kmh(target)} km/h: each curve is at its nearest speed "
                        f"({', '.join(_kmh(v) for v in speeds)} km/h)."))
    parts.append(_table(["curve", "speed [km/h]", *[f"RMS {lo:g}–{hi:g} Hz [m/s²]" for lo, hi in bands]],
                        [[n, _speed_num(v), *[_num(x, digits=4) for x in r]] for n, v, r in zip(names, speeds, rms)],
                        cls="figure-data"))
    f_max = bands[-1][1]
    grids = []
    for c, v, p in zip(sel, speeds, points):
        f = c.histories["frequency"].values
        k = f <= f_max
        grids.append((f[k], c.histories["spectrum_acceleration_raw"].sel(speed_kmh=v, point=p).values[k]))
    if all(g[0].shape == grids[0][0].shape and np.allclose(g[0], grids[0][0]) for g in grids):
        headers = ["f [Hz]", *[f"{n} [m/s²]" for n in names]]
        rows = [[_num(fk, digits=3), *[_num(g[1][i], digits=5) for g in grids]] for i, fk in enumerate(grids[0][0])]
    else:  # records of different lengths: each curve on its own frequency grid
        headers = [h for n in names for h in (f"{n}: f [Hz]", "amplitude [m/s²]")]
        rows = [[x for g in grids for x in ((_num(g[0][i], digits=3), _num(g[1][i], digits=5)) if i < g[0].size
                                             else (None, None))] for i in range(max(g[0].size for g in grids))]
    parts.append(_data_file(out, f"report-data/{stem}.csv", headers, rows, cls="figure-data",
                            title="Amplitude spectra behind the figure (unfiltered acceleration)"))
    return "\n".join(parts)


def _figures_section(out: Path, study: dict, cases: list[_Case]) -> str:
    index = _figure_index(out)
    if not index:
        return _section("figures", "Figures", _p("No figures in figures/."))
    parts = []
    for k, e in enumerate(index, 1):
        png = Path(e["png"])
        data = base64.b64encode(png.read_bytes()).decode("ascii")
        caption = f"Figure {k}. {e.get('caption') or png.stem}"
        if study.get("reference") == "reference-study":
            caption += _study_figure(e, study)
        svg = e.get("svg")
        link = ""
        if svg and Path(svg).exists():
            svg = Path(svg).resolve()
            rel = svg.relative_to(out.resolve()).as_posix() if svg.is_relative_to(out.resolve()) else svg.name
            link = f' <a class="svg" href="{_e(rel)}">(SVG)</a>'
        parts.append(f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{data}">'
                     f"<figcaption>{_e(caption)}{link}</figcaption></figure>")
        sel = _matching(cases, e, study.get("axes", [])) if e.get("kind") else []
        try:
            if e.get("kind") == "envelope" and sel:
                parts.append(_envelope_table(sel, e, out, png.stem))
            elif e.get("kind") == "spectrum" and sel:
                parts.append(_spectrum_tables(sel, e, study, out, png.stem))
            else:
                parts.append(_p("(No table: the data behind this figure are not indexed.)", "muted"))
        except (KeyError, ValueError) as exc:  # a figure of data the folder no longer holds
            log.warning("no table for %s: %s", png.name, exc)
            parts.append(_p(f"(No table: {exc}.)", "muted"))
    return _section("figures", "Figures", "\n".join(parts))


#: The reference study's figures that a study figure corresponds to, by (kind, key of the axis
#: held fixed, its value); reference-study.txt, Figs. 8-15.
_STUDY_FIGURES: dict[tuple[str | None, str | None, str | None], str] = {
    ("envelope", "train.model", "moving-loads"): "Figs. 8 and 9 (moving loads, with and without track)",
    ("envelope", "train.model", "sprung-mass"): "Figs. 11 and 12 (interaction, with and without track)",
    ("envelope", "track.model", None): "Figs. 14 and 15 (interaction against moving loads)",
    ("spectrum", "train.model", "moving-loads"): "Fig. 10 (spectra at 140 km/h, moving loads)",
    ("spectrum", "train.model", "sprung-mass"): "Fig. 13 (spectra at 140 km/h, interaction)",
}


def _study_figure(entry: dict, study: dict) -> str:
    """" The reference study's Figs. ..." for a figure of the reference study, else ""."""
    fixed = entry.get("fixed") or {}
    key = next((a["key"] for a in study.get("axes", []) if a["name"] == fixed.get("axis")), None)
    for value in (fixed.get("value"), None):
        match = _STUDY_FIGURES.get((entry.get("kind"), key, value))
        if match:
            return f" The reference study's {match}."
    return ""


def _fmt_unit(v: float, unit: str) -> str:
    unit = unit.replace("^2", "²")
    return f"{v * 1e3:.4f} mm" if unit == "m" else f"{v:.5g}" + ("" if unit == "-" else f" {unit}")


def _validation_section() -> str:
    docs = ("docs/validation.md (beam, loads, integrators, filters, the viaduct with moving loads)",
            "docs/track-validation.md (track models I, II, III)",
            "docs/interaction-validation.md (sprung-mass vehicles, contact, interaction on the viaduct)")
    try:
        checks = validation_checks()
    except Exception as exc:  # the report still shows everything else
        log.exception("validation checks failed")
        body = _p(f"The validation checks could not run: {type(exc).__name__}: {exc}", "fail")
    else:
        rows = [[v.check, _Num(v.reference, _fmt_unit(v.reference, v.unit)),
                 _Num(v.railbridge, _fmt_unit(v.railbridge, v.unit)), _Num(v.error, f"{v.error * 100:+.3f} %"),
                 _Num(v.tolerance, f"±{v.tolerance * 100:.2g} %"),
                 _Raw('<span class="pass">pass</span>' if v.passed else '<span class="fail">FAIL</span>'), v.source]
                for v in checks]  # fmt: skip
        body = _table(["check", "reference", "railbridge", "error", "tolerance", "result", "source"], rows,
                      cls="validation")
    intro = _p(f"Quick checks of railbridge {__version__} against closed forms and benchmarks, run while this report "
               "was written. The full validation, with every test that asserts it, is in the railbridge repository:")
    lst = "<ul>" + "".join(f"<li><code>{_e(d.split(' ', 1)[0])}</code> {_e(d.split(' ', 1)[1])}</li>" for d in docs)
    return _section("validation", "Validation appendix", f"{intro}\n{lst}</ul>\n{body}")


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Helvetica, Arial, sans-serif; margin: 2em auto;
       max-width: 1150px; padding: 0 1em; color: #1a1a1a; line-height: 1.4; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 2px solid #446; padding-bottom: 0.2em; margin-top: 2em; }
dl.meta { display: grid; grid-template-columns: max-content auto; gap: 0.1em 1em; }
dl.meta dt { font-weight: 600; } dl.meta dd { margin: 0; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.88em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; vertical-align: top; text-align: left; }
th { background: #eef; } td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.warning { border: 2px solid #c60; background: #fff4e5; padding: 0.6em 1em; margin: 1em 0; }
.pass { color: #060; font-weight: 600; } .partly { color: #a60; font-weight: 600; }
.fail { color: #b00; font-weight: 600; } .muted { color: #666; }
.why { border-left: 4px solid #999; padding-left: 0.8em; }
figure { margin: 1.5em 0 0.5em; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-style: italic; margin-top: 0.3em; }
details summary { cursor: pointer; color: #335; }
table.title-block { font-size: 0.9em; margin: 0.4em 0 1em; } table.title-block th { width: 8em; }
code.digest { font-size: 0.85em; word-break: break-all; }
p.data-link { font-size: 0.85em; color: #335; margin: 0.2em 0 1em; }
@page { size: A4; margin: 12mm 11mm; }
@media print {
  body { max-width: none; margin: 0; padding: 0; font-size: 9pt; }
  table { font-size: 7.5pt; } th, td { padding: 0.15em 0.3em; }
  h2 { margin-top: 0; }
  figure { margin: 0.6em 0 0.2em; } figure img { max-height: 100mm; width: auto; max-width: 100%; }
  figcaption { font-size: 8pt; }
  * { background: transparent !important; box-shadow: none !important; }
  section { break-before: page; page-break-before: always; }
  section#study { break-before: auto; page-break-before: auto; }
  header { break-after: avoid; }
  h2, h3 { break-after: avoid; page-break-after: avoid; }
  table { page-break-inside: auto; } thead { display: table-header-group; }
  tr, figure, img { break-inside: avoid; page-break-inside: avoid; }
  a.svg, details summary { display: none; }
}
"""


# open the folded tables when printing (inline; no external script)
_JS = "window.addEventListener('beforeprint', function () { document.querySelectorAll('details')" \
      ".forEach(function (d) { d.open = true; }); });"


def write_report(out: str | Path, *, track_form: Literal["ballasted", "direct-fastening"] | None = None,
                 validate: bool = True) -> Path:
    """Write ``out/report.html`` for a study folder (atomically) and return its path.

    Parameters
    ----------
    out : path
        Folder written by ``railbridge study`` (``study.json``, ``cases/``, ``figures/``).
    track_form : {"ballasted", "direct-fastening"}, optional
        Track form of the EN 1990 A2 acceleration limit (3.5 / 5.0 m/s²); default
        ``study.json["track_form"]``, else ballasted.
    validate : bool
        Run the quick validation checks (:func:`railbridge.report.validation.validation_checks`,
        about a second) for the appendix.

    Returns
    -------
    Path
        ``out/report.html``.
    """
    out = Path(out)
    study = read_json(out / "study.json")
    form = track_form or study.get("track_form", "ballasted")
    if form not in ("ballasted", "direct-fastening"):
        raise ValueError(f"unknown track_form {form!r}; expected 'ballasted' or 'direct-fastening'")
    cases = _load_cases(out, study)
    sections = [
        _header(out, study, cases),
        _model_section(cases),
        _governing_section(cases),
        _checks_section(cases, ballasted=form == "ballasted"),
        _figures_section(out, study, cases),
    ]
    if study.get("reference") == "reference-study":
        sections.append(_reference_section(study, cases))
    sections.append(_validation_section() if validate else
                    _section("validation", "Validation appendix", _p("Validation checks not run (validate=False).")))
    title = _e(study.get("title") or out.name)
    doc = (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
           f'<meta name="viewport" content="width=device-width, initial-scale=1">\n'
           f"<meta name=\"generator\" content=\"railbridge {_e(__version__)}\">\n<title>{title}</title>\n"
           f"<style>{_CSS}</style>\n<script>{_JS}</script>\n</head>\n<body>\n"
           + "\n".join(sections) + "\n</body>\n</html>\n")
    path = write_text_atomic(out / "report.html", doc)
    log.info("report written to %s", path)
    return path

