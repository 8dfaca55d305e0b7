"""Figures of a study folder written by ``railbridge study``.

A study varies cases along one or two named axes; its folder ``DIR`` holds ``study.json``
(axes, speeds, cases with their coordinates and status) and one sweep output folder per case
under ``DIR/cases/<id>/``.  This module draws, into ``DIR/figures/`` as PNG and SVG:

``envelope_<axis>-<value>``
    (two axes) maximum deflection and filtered acceleration against speed at the first output
    point, one figure for each value of one axis with one curve per value of the other axis,
    in both directions;
``envelope_<axis>``
    (one axis) the same with one curve per value;
``spectrum_<axis1>-<value>`` / ``spectrum_<axis>``
    amplitude spectra of the unfiltered acceleration at the study's spectrum speed, for each
    value of the first axis one curve per value of the second.

Only cases with status ``"done"`` are drawn.  A value of an axis has the same colour, line
style and marker in every figure of the study.  :func:`study_figure_index` lists the figures
with captions for the HTML report.
"""

from __future__ import annotations

import dataclasses
import logging
import re
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..io.results import atomic_path, read_envelope_csv, read_histories, read_json
from ..model.eurocode import ACCELERATION_LIMIT_BALLASTED
from .figures import _footnote, _mark_resonances, _spectrum_axes, end_tapered_spectrum

__all__ = ["write_study_figures", "study_figure_index"]

log = logging.getLogger(__name__)

#: Shaded in the spectra: the range where track models filter the deck response [Hz].
_BAND_HZ = (10.0, 30.0)
_DPI = 120
# one palette per axis so that the two axes of a study are not confused; red is kept for the
# limit and cut-off lines, grey for the resonance marks
_PALETTES = (
    ("#1f77b4", "#9467bd", "#8c564b", "#17becf", "#e377c2", "#bcbd22", "#2ca02c", "#ff7f0e"),
    ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#386cb0"),
)
_LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)), (0, (1, 1)), (0, (8, 2, 2, 2)))
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "h")


@dataclasses.dataclass(frozen=True)
class _Axis:
    name: str
    values: tuple
    labels: tuple[str, ...]

    def label_of(self, value) -> str:
        return self.labels[self.values.index(value)]

    def style(self, axis_index: int, value) -> dict:
        """Colour, line style and marker of ``value``: the same in every figure."""
        j = self.values.index(value)
        palette = _PALETTES[axis_index % len(_PALETTES)]
        return {
            "color": palette[j % len(palette)],
            "ls": _LINESTYLES[j % len(_LINESTYLES)],
            "marker": _MARKERS[j % len(_MARKERS)],
        }


@dataclasses.dataclass(frozen=True)
class _Case:
    id: str
    dir: Path
    coords: dict


@dataclasses.dataclass(frozen=True)
class _Plan:
    """One figure to draw: its curves are (case, label, style)."""

    kind: str  # "envelope" | "spectrum"
    stem: str
    fixed: dict | None  # {"axis", "value", "label"}
    varied: str
    curves: tuple
    caption: str


def _sanitize(text: Any) -> str:
    s = re.sub(r"[^A-Za-z0-9_-]+", "_", str(text)).strip("_")
    return s or "_"


def _read_study(out: Path) -> tuple[dict, list[_Axis], list[_Case]]:
    meta = read_json(out / "study.json")
    axes = []
    for a in meta.get("axes", []):
        values = tuple(a["values"])
        labels = tuple(str(x) for x in (a.get("labels") or values))
        if len(labels) != len(values):
            labels = tuple(str(v) for v in values)
        axes.append(_Axis(str(a["name"]), values, labels))
    if len(axes) not in (1, 2):
        raise ValueError(f"{out / 'study.json'}: a study has 1 or 2 axes, this one has {len(axes)}")
    cases = [
        _Case(str(c["id"]), out / c.get("dir", f"cases/{c['id']}"), dict(c.get("coords", {})))
        for c in meta.get("cases", [])
        if c.get("status") == "done"
    ]
    return meta, axes, cases


def _peaks_only(case: _Case) -> str | None:
    """What a case's method computes when it gives peak values only, else None."""
    try:
        return read_json(case.dir / "summary.json").get("method")
    except (OSError, ValueError):
        return None


def _has(case: _Case, *files: str, figures: str = "the figures") -> bool:
    missing = [f for f in files if not (case.dir / f).is_file()]
    if missing:
        log.warning("study case %s is done but has no %s; left out of %s", case.id, ", ".join(missing), figures)
    return not missing


def _find(cases: Sequence[_Case], coords: dict) -> _Case | None:
    for c in cases:
        if all(c.coords.get(k) == v for k, v in coords.items()):
            return c
    return None


def _labels_list(labels: Sequence[str]) -> str:
    labels = list(labels)
    return labels[0] if len(labels) == 1 else ", ".join(labels[:-1]) + " and " + labels[-1]


def _plan(out: Path) -> tuple[dict, list[_Plan], str]:
    """The figures of the study: their names, curves and captions (reads only the JSON files
    and the first done case's envelope for the name of its first output point)."""
    meta, axes, cases = _read_study(out)
    env_cases = [c for c in cases if _has(c, "envelope.csv", "summary.json")]
    # a method of peak values only (summary.json's "method": the single-mode estimates) has
    # no histories, hence no spectrum: left out of the spectra without a warning
    spec_cases = [c for c in env_cases if _peaks_only(c) is None and _has(c, "histories.nc", figures="the spectra")]
    if not env_cases:
        return meta, [], ""
    point = read_envelope_csv(env_cases[0].dir / "envelope.csv").points[0]
    spec_speed = meta.get("spectrum_speed_kmh")
    if spec_speed is None and meta.get("speeds_kmh"):
        spec_speed = min(meta["speeds_kmh"])
    plans: list[_Plan] = []

    def curves(pool, varied_i: int, fixed: dict):
        ax = axes[varied_i]
        found = []
        for v in ax.values:
            c = _find(pool, {**fixed, ax.name: v})
            if c is not None:
                found.append((c, ax.label_of(v), ax.style(varied_i, v)))
        return tuple(found)

    def env_caption(varied: _Axis, labels, fixed_text):
        return (
            f"Maximum deflection and maximum acceleration (filtered to the EN 1990 A2 cut-off) at {point} "
            f"against train speed{fixed_text}, one curve per {varied.name} ({_labels_list(labels)}), "
            f"with each curve's peak starred and its speed given, the EN 1990 A2 limit of "
            f"{ACCELERATION_LIMIT_BALLASTED:g} m/s² dashed red and the predicted resonance speeds dotted."
        )

    def spec_caption(varied: _Axis, labels, fixed_text):
        at = f" at {spec_speed:g} km/h" if spec_speed is not None else ""
        return (
            f"Amplitude spectrum of the unfiltered acceleration at {point}{at}{fixed_text}, one curve per "
            f"{varied.name} ({_labels_list(labels)}), with the acceleration cut-off dashed red and the "
            f"{_BAND_HZ[0]:g}–{_BAND_HZ[1]:g} Hz band shaded."
        )

    if len(axes) == 1:
        ax = axes[0]
        for kind, pool, caption in (("envelope", env_cases, env_caption), ("spectrum", spec_cases, spec_caption)):
            cs = curves(pool, 0, {})
            if cs:
                plans.append(_Plan(kind, f"{kind}_{_sanitize(ax.name)}", None, ax.name, cs,
                                   caption(ax, [c[1] for c in cs], "")))
    else:
        directions = [(0, 1, "envelope", env_cases, env_caption), (1, 0, "envelope", env_cases, env_caption),
                      (0, 1, "spectrum", spec_cases, spec_caption)]
        for fixed_i, varied_i, kind, pool, caption in directions:
            fa, va = axes[fixed_i], axes[varied_i]
            for value in fa.values:
                cs = curves(pool, varied_i, {fa.name: value})
                if not cs:
                    continue
                fixed = {"axis": fa.name, "value": value, "label": fa.label_of(value)}
                plans.append(_Plan(kind, f"{kind}_{_sanitize(fa.name)}-{_sanitize(value)}", fixed, va.name, cs,
                                   caption(va, [c[1] for c in cs], f" for {fa.name} = {fixed['label']}")))
    # distinct file names even if two values sanitise alike
    seen: dict[str, int] = {}
    unique = []
    for p in plans:
        n = seen.get(p.stem, 0)
        seen[p.stem] = n + 1
        unique.append(p if n == 0 else dataclasses.replace(p, stem=f"{p.stem}_{n + 1}"))
    return meta, unique, point


def study_figure_index(out: str | Path) -> list[dict]:
    """The figures :func:`write_study_figures` writes for the study in ``out``, in order.

    Returns
    -------
    list of dict
        Per figure: ``png`` and ``svg`` (Path in ``out/figures``), ``kind`` (``"envelope"`` or
        ``"spectrum"``), ``fixed`` (``{"axis", "value", "label"}`` of the axis held fixed, or
        None in a one-axis study), ``varied`` (name of the axis along which the curves differ)
        and ``caption`` (one sentence).  The list is built from ``study.json`` and the case
        folders; it does not check that the figures have been written.
    """
    out = Path(out)
    _, plans, _ = _plan(out)
    fig_dir = out / "figures"
    return [
        {"png": fig_dir / f"{p.stem}.png", "svg": fig_dir / f"{p.stem}.svg", "kind": p.kind,
         "fixed": None if p.fixed is None else dict(p.fixed), "varied": p.varied, "caption": p.caption}
        for p in plans
    ]


def _save_both(fig: Figure, stem: Path) -> list[Path]:
    # each file is written under a temporary name first, so a figure is never half-written
    written = []
    for fmt in ("png", "svg"):
        target = stem.with_name(f"{stem.name}.{fmt}")
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=fmt, dpi=_DPI, metadata={"Date": None} if fmt == "svg" else None)
        written.append(target)
    return written


#: Characters of a figure title per inch of figure width (the 12 pt title font, measured: 90
#: characters took 925 of a 960 px wide figure at 120 dpi); longer lines are wrapped, not clipped.
_TITLE_CHARS_PER_INCH = 11


def _title(meta: dict, what: str, plan: _Plan, width_in: float) -> str:
    held = f"{plan.fixed['axis']} = {plan.fixed['label']}, " if plan.fixed else ""
    head = textwrap.fill(meta.get("title") or "Study", int(width_in * _TITLE_CHARS_PER_INCH))
    tail = f"{held}{plan.varied} varied"
    return f"{head}\n{what}: {tail}" if len(what) + len(tail) < 70 else f"{head}\n{what}\n{tail}"


def _kmh(v: float) -> str:
    """A speed to 0.5 km/h (the refinement's tolerance)."""
    return f"{round(float(v) * 2.0) / 2.0:g}"


def _annotate_peaks(ax, peaks):
    """Star each curve's peak; its value and speed go into the legend beside the panel (text
    beside the stars overlapped when the peaks of several curves lie close together)."""
    for v, y, color in peaks:
        ax.plot([v], [y], ls="none", marker="*", ms=12, mfc=color, mec="k", mew=0.6, zorder=5)


def _envelope_figure(meta: dict, plan: _Plan, point: str) -> Figure:
    coarse = np.asarray(meta.get("speeds_kmh") or [], dtype=float)
    fig = Figure(figsize=(10.5, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    curves = []  # (label, style, speeds, on the coarse grid, {panel: values}, cut-off)
    for case, label, style in plan.curves:
        env = read_envelope_csv(case.dir / "envelope.csv")
        cols = env.of_point(env.points[0])
        v = np.asarray(cols["speed_kmh"], dtype=float)
        on_grid = (np.isclose(v[:, None], coarse[None, :], atol=1e-6).any(axis=1) if coarse.size
                   else np.ones(v.size, dtype=bool))
        values = {"w": 1e3 * np.asarray(cols["max_displacement_m"]), "a": np.asarray(cols["max_acceleration_ms2"])}
        curves.append((label, style, v, on_grid, values, float(cols["cutoff_hz"][0])))
    v_lo = min(c[2].min() for c in curves)
    v_hi = max(c[2].max() for c in curves)
    pad = 0.03 * (v_hi - v_lo or 10.0)
    limit = ACCELERATION_LIMIT_BALLASTED
    summary = read_json(plan.curves[0][0].dir / "summary.json")
    reson = [(r["order"], r["speed_kmh"]) for r in summary.get("resonance_speeds_kmh", [])
             if v_lo <= r["speed_kmh"] <= v_hi]
    # the EN 1990 A2.4.4.2.1 limit applies to the deck: drawn only when the point is on it
    on_deck = point in {e["point"] for e in summary.get("lm71", [])} or not summary.get("lm71")
    handles = {}
    for ax, key, floor, unit in ((ax1, "w", 0.0, "mm"), (ax2, "a", limit if on_deck else 0.0, "m/s²")):
        peaks, handles[key] = [], []
        for label, style, v, on_grid, values, _ in curves:
            y = values[key]
            i = int(np.nanargmax(y))
            (line,) = ax.plot(v, y, color=style["color"], ls=style["ls"], lw=1.5, marker=style["marker"], ms=4,
                              markevery=on_grid.tolist(),
                              label=f"{label}: peak {y[i]:.{1 if key == 'w' else 2}f} {unit} at {_kmh(v[i])} km/h")
            handles[key].append(line)
            peaks.append((float(v[i]), float(y[i]), style["color"]))
        top = 1.08 * max(floor, max(p[1] for p in peaks))
        ax.set_ylim(0.0, top if top > 0 else 1.0)
        ax.set_xlim(v_lo - pad, v_hi + pad)
        _annotate_peaks(ax, peaks)
        _mark_resonances(ax, reson)
        ax.grid(True, alpha=0.3)
    limit_line = (ax2.axhline(limit, color="C3", ls="--", lw=1.4, label=f"EN 1990 A2 deck limit {limit:g} m/s²")
                  if on_deck else None)
    cutoffs = sorted({c[5] for c in curves})
    cut = f"{cutoffs[0]:g} Hz" if len(cutoffs) == 1 else "the cut-off"
    ax1.set_ylabel("max. deflection [mm]")
    ax2.set_ylabel(f"max. acceleration [m/s²]\n(filtered, {cut})")
    ax2.set_xlabel("train speed [km/h]")
    outside = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize=7.5, title_fontsize=8)
    ax1.legend(handles=handles["w"], title=plan.varied, **outside)
    extra = [Line2D([], [], ls="none", marker="*", ms=10, mfc="0.6", mec="k", mew=0.6, label="peak of a curve")]
    if coarse.size and not all(c[3].all() for c in curves):
        extra.append(Line2D([], [], color="0.4", lw=1, marker="o", ms=4,
                            label="markers at the coarse speeds, lines also through the refined ones"))
    if reson:
        extra.append(Line2D([], [], color="0.5", ls=":", lw=1, label="predicted resonance speed $v_i = n_0 D / i$"))
    ax2.legend(handles=[*handles["a"], *([limit_line] if limit_line is not None else []), *extra], **outside)
    fig.suptitle(_title(meta, f"envelopes at {point}", plan, fig.get_figwidth()))
    return fig


def _spectrum_figure(meta: dict, plan: _Plan, point: str) -> Figure:
    want = meta.get("spectrum_speed_kmh")
    series, styles, cutoff, speeds = [], [], None, []
    for case, label, style in plan.curves:
        ds = read_histories(case.dir / "histories.nc")
        avail = ds["speed_kmh"].values.astype(float)
        target = float(min(meta.get("speeds_kmh") or avail)) if want is None else float(want)
        u = float(avail[int(np.argmin(np.abs(avail - target)))])
        speeds.append(u)
        p = str(ds["point"].values[0])
        n = int(ds["n_steps"].sel(speed_kmh=u)) + 1
        # the free vibration at the record's end tapered to zero: its cut does not leak
        f, a = end_tapered_spectrum(ds["acceleration_raw"].sel(speed_kmh=u, point=p).values[:n],
                                    float(ds.attrs["dt"]), float(ds["t_last_axle_off"].sel(speed_kmh=u)))
        if cutoff is None:
            cutoff = float(ds.attrs["cutoff_hz"])
        series.append((label, f, a))
        styles.append(style)
    shown = sorted(set(speeds))
    if len(shown) > 1:  # a case without the requested speed: say which one each curve shows
        series = [(f"{lab} ({u:g} km/h)", f, a) for (lab, f, a), u in zip(series, speeds)]
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    ax = fig.subplots()
    ax.set_prop_cycle(color=[s["color"] for s in styles], linestyle=[s["ls"] for s in styles])
    f_max = max(60.0, 1.5 * cutoff)
    _spectrum_axes(ax, series, cutoff_hz=cutoff, f_max=f_max, band=_BAND_HZ)
    for line in ax.get_lines()[: len(series)]:
        line.set_linewidth(1.2)
    for patch in ax.patches:  # the 10-30 Hz band, lighter than the default so the curves stand out
        patch.set_facecolor("0.94")
    ax.legend(title=plan.varied, fontsize=8, title_fontsize=8, loc="upper right")
    at = f"{shown[0]:g} km/h" if len(shown) == 1 else f"{', '.join(f'{u:g}' for u in shown)} km/h"
    fig.suptitle(_title(meta, f"spectra of the unfiltered acceleration at {point}, {at}", plan, fig.get_figwidth()))
    _footnote(fig, "The free vibration after the last axle is tapered to zero (half cosine) before the transform, "
                   "so that the end of the record does not leak a broadband floor into the spectrum.")
    return fig


def write_study_figures(out: str | Path) -> list[Path]:
    """Envelope and spectrum figures of the study in ``out``, as PNG and SVG.

    Parameters
    ----------
    out : path
        The study folder (``study.json``, ``cases/<id>/``).  Cases whose status is not
        ``"done"`` are left out.

    Returns
    -------
    list of Path
        The files written into ``out/figures``, PNG then SVG of each figure in the order of
        :func:`study_figure_index`.
    """
    out = Path(out)
    meta, plans, point = _plan(out)
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for p in plans:
        draw = _envelope_figure if p.kind == "envelope" else _spectrum_figure
        written += _save_both(draw(meta, p, point), fig_dir / p.stem)
    return written
