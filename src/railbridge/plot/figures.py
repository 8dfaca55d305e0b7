"""Figures of envelopes, histories and spectra (matplotlib only here).

Each function returns a :class:`matplotlib.figure.Figure` built without pyplot, so no
display or backend is needed; the caller saves it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

__all__ = ["envelope_figure", "history_figure", "spectrum_figure", "vehicle_envelope_figure", "vehicle_history_figure"]



#: The speed axis of a sweep at constant speed.
SPEED_LABEL = "train speed [km/h]"


def speed_axis(train_acceleration: float) -> tuple[str, str]:
    """``(x label, note)`` of a sweep's speed axis: the train speed, or for a train that
    accelerates or brakes (``train_acceleration`` [m/s^2] != 0) its entry speed, with a note
    that the constant-speed resonances are not marked (the speed changes over the passage,
    so no entry speed is "the" resonance speed)."""
    if train_acceleration == 0.0:
        return SPEED_LABEL, ""
    what = "braking" if train_acceleration < 0 else "accelerating"
    return (f"entry speed [km/h] (train {what} at {train_acceleration:g} m/s²)",
            f"The train {what} at {train_acceleration:g} m/s² from its entry: the speed axis is the entry speed, and "
            f"the constant-speed resonance speeds f1 D / i are not marked (the speed changes while the train crosses).")


def _mark_resonances(ax, resonances):
    """A dotted line at each predicted resonance speed, labelled with its speed and unit just
    above the panel's frame, where no curve, peak label or legend is drawn."""
    for i, v in resonances:
        ax.axvline(v, color="0.5", ls=":", lw=1)
        ax.annotate(
            f"$v_{i}$ = {round(v * 2) / 2:g} km/h", (v, 1.0), xycoords=("data", "axes fraction"),
            xytext=(0, 2), textcoords="offset points", ha="center", va="bottom", fontsize=7.5, color="0.3",
        )


def end_tapered_spectrum(acc: np.ndarray, dt: float, t_off: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of a record that may end while the deck still rings: the free
    vibration after the last axle left (``t_off`` [s]) is tapered to zero by a half cosine,
    so that the cut at the record's end does not leak a broadband floor over the spectrum;
    the forced part is left untouched (its amplitudes keep their meaning)."""
    from ..post.spectral import amplitude_spectrum

    acc = np.asarray(acc, dtype=float)
    n = acc.size
    k0 = n if t_off is None else int(np.clip(np.ceil(t_off / dt), 0, n))
    w = np.ones(n)
    if n - k0 >= 4:
        w[k0:] = 0.5 * (1.0 + np.cos(np.pi * np.arange(n - k0) / (n - k0 - 1)))
    return amplitude_spectrum(acc * w, dt)


def envelope_figure(
    columns: dict,
    *,
    point: str,
    title: str = "",
    acceleration_limit: float | None = 3.5,
    resonances: Sequence[tuple[int, float]] = (),
    speed_label: str = SPEED_LABEL,
    note: str = "",
) -> Figure:
    """Maximum deflection and acceleration against speed at one output point.

    Parameters
    ----------
    columns : dict
        Envelope columns of one point (:meth:`~railbridge.post.envelopes.Envelope.of_point`).
    point : str
        Its name, for the labels.
    acceleration_limit : float or None
        EN 1990 A2 limit line [m/s^2].
    resonances : sequence of (i, v_i)
        Predicted resonance speeds [km/h] to mark.
    speed_label : str
        The x axis (:func:`speed_axis`: "entry speed" for a train that brakes or accelerates).
    note : str
        Printed under the plots.
    """
    fig = Figure(figsize=(8, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    v = columns["speed_kmh"]
    ax1.plot(v, 1e3 * columns["max_displacement_m"], "o-", ms=3, label="max |w|")
    ax1.set_ylabel("max. deflection [mm]")
    ax2.plot(v, columns["max_acceleration_ms2"], "o-", ms=3, label=f"filtered ({columns['cutoff_hz'][0]:.0f} Hz cut-off)")
    ax2.plot(v, columns["max_acceleration_raw_ms2"], "-", lw=1, color="0.6", label="unfiltered")
    if acceleration_limit is not None:  # EN 1990 A2.4.4.2.1 limits the deck's acceleration only
        ax2.axhline(acceleration_limit, color="C3", ls="--", lw=1.2, label=f"EN 1990 A2 limit {acceleration_limit:g} m/s²")
    ax2.set_ylabel("max. acceleration [m/s²]")
    ax2.set_xlabel(speed_label)
    for ax in (ax1, ax2):
        _mark_resonances(ax, resonances)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title or f"Envelope at {point}")
    _footnote(fig, note)
    return fig


def history_figure(
    t: np.ndarray,
    displacement: np.ndarray,
    acceleration: np.ndarray,
    acceleration_raw: np.ndarray | None = None,
    *,
    title: str = "",
    t_last_axle_off: float | None = None,
    cutoff_hz: float | None = None,
) -> Figure:
    """Deflection and acceleration against time at one point.

    Parameters
    ----------
    t : float64 (n,)
        [s].
    displacement : float64 (n,)
        [m], positive downward (plotted downward positive as in the study's figures).
    acceleration, acceleration_raw : float64 (n,)
        Filtered and unfiltered [m/s^2].
    t_last_axle_off : float, optional
        Marked with a vertical line.
    cutoff_hz : float, optional
        The filter's cut-off, for the legend.
    """
    fig = Figure(figsize=(10, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(t, 1e3 * displacement, lw=1, color="C0", label="deflection (downward positive)")
    ax1.set_ylabel("deflection [mm] (down +)")
    if acceleration_raw is not None:  # underneath, wider and in another colour: it shows where it differs
        ax2.plot(t, acceleration_raw, lw=1.6, color="#f2a65a", label="unfiltered (all frequencies)")
    cut = f" (low-pass, {cutoff_hz:g} Hz cut-off, EN 1990 A2.4.4.2.1)" if cutoff_hz else ""
    ax2.plot(t, acceleration, lw=0.7, color="C0", label=f"filtered{cut}")
    ax2.set_ylabel("acceleration [m/s²]")
    ax2.set_xlabel("time [s]")
    for ax in (ax1, ax2):
        if t_last_axle_off is not None:
            ax.axvline(t_last_axle_off, color="0.4", ls=":", lw=1, label="last axle leaves the bridge: free vibration after")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    fig.suptitle(title)
    return fig


def _spectrum_axes(ax, series, *, cutoff_hz=None, f_max=60.0, band=None):
    """Draw amplitude spectra on ``ax`` (log amplitudes, cut-off and band marked)."""
    top = 0.0
    for label, f, a in series:
        m = f <= f_max
        ax.plot(f[m], a[m], lw=1, label=label)
        top = max(top, float(np.nanmax(a[m])))
    # logarithmic amplitudes: the 10-30 Hz content that track models filter is orders of
    # magnitude below the first-mode peak
    if top > 0:
        ax.set_yscale("log")
        ax.set_ylim(top * 1e-5, top * 2)
    if band:
        ax.axvspan(*band, color="0.9", zorder=0, label=f"{band[0]:g}–{band[1]:g} Hz")
    if cutoff_hz is not None:
        ax.axvline(cutoff_hz, color="C3", ls="--", lw=1.2, label=f"cut-off {cutoff_hz:.0f} Hz")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [m/s²]")
    ax.set_xlim(0, f_max)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


def spectrum_figure(
    series: Sequence[tuple[str, np.ndarray, np.ndarray]],
    *,
    cutoff_hz: float | None = None,
    f_max: float = 60.0,
    title: str = "",
) -> Figure:
    """Amplitude spectra of one or several accelerations on one axis.

    Parameters
    ----------
    series : sequence of (label, frequencies [Hz], amplitudes [m/s^2])
    cutoff_hz : float, optional
        The EN 1990 A2 cut-off, marked.
    f_max : float
        Upper end of the frequency axis [Hz].
    """
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    _spectrum_axes(ax, series, cutoff_hz=cutoff_hz, f_max=f_max)
    ax.set_title(title)
    return fig


def modes_figure(x: np.ndarray, shapes: np.ndarray, frequencies: np.ndarray, *, supports=(), n_modes: int = 4, title: str = "") -> Figure:
    """The lowest mode shapes of the deck.

    Parameters
    ----------
    x : float64 (n_x,)
        [m].
    shapes : float64 (n_modes, n_x)
        Deflection, scaled to max |w| = 1.
    frequencies : float64 (n_modes,)
        [Hz].
    supports : sequence of float
        Support positions [m], marked.
    """
    n = min(n_modes, len(shapes))
    fig = Figure(figsize=(8, 1.6 * n + 0.8), layout="constrained")
    axes = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for k, ax in enumerate(axes):
        ax.axhline(0, color="0.7", lw=0.8)
        ax.plot(x, shapes[k], lw=1.5)
        ax.plot(supports, np.zeros(len(supports)), "^", color="k", ms=7)
        ax.set_ylabel(f"mode {k + 1}\n{frequencies[k]:.2f} Hz")
        ax.set_ylim(-1.2, 1.2)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("x [m]")
    fig.suptitle(title or "Mode shapes (deflection, scaled to 1)")
    return fig


def _spring(ax, x, y0, y1, color="0.35", lw=0.7):
    """A small zig-zag spring from y0 to y1 at x."""
    n = 6
    ys = np.linspace(y0, y1, 2 * n + 3)
    xs = np.full_like(ys, x)
    amp = 0.12 * abs(y1 - y0)
    xs[2:-2] += amp * np.where(np.arange(2 * n - 1) % 2 == 0, 1, -1)
    ax.plot(xs, ys, color=color, lw=lw)


def _spiral_marker():
    """A marker in the shape of a coil: the usual symbol of a rotational spring."""
    from matplotlib.path import Path

    t = np.linspace(0.0, 2.25 * 2 * np.pi, 80)
    r = 0.25 + 0.75 * t / t[-1]
    return Path(np.column_stack([r * np.cos(t), r * np.sin(t)]))


def _deck_restraints(ax, supports, elastic, rotation, y_deck: float, deck_ends: tuple[float, float]) -> None:
    """Supports under the deck: pinned (triangle), vertical springs (open triangle on a
    spring), and the rotational restraint of each: clamped (hatched wall at a deck end, a
    filled square at an inner support) or a rotational spring (coil)."""
    rotation = list(rotation) if rotation is not None else ["free"] * supports.size
    clamped = np.array([r == "clamped" for r in rotation], dtype=bool)
    coil = np.array([not isinstance(r, str) for r in rotation], dtype=bool)
    pinned = ~elastic & ~clamped
    ax.plot(supports[pinned], np.full(pinned.sum(), y_deck - 0.25), "^", color="k", ms=10, label="supports")
    if elastic.any():
        for x in supports[elastic]:
            _spring(ax, x, y_deck - 0.55, y_deck - 0.05, color="k", lw=1.0)
        ax.plot(supports[elastic], np.full(elastic.sum(), y_deck - 0.6), "^", color="k", mfc="w", ms=10,
                label="elastic supports")
    if clamped.any():
        span = deck_ends[1] - deck_ends[0]
        inner = []
        for x, el in zip(supports[clamped], elastic[clamped]):
            end = -1 if abs(x - deck_ends[0]) < 1e-9 else 1 if abs(x - deck_ends[1]) < 1e-9 else 0
            if end and not el:  # a deck end built into an abutment: a hatched wall against it
                w = 0.02 * span
                ax.add_patch(Rectangle((x if end > 0 else x - w, y_deck - 0.45), w, 0.9, facecolor="0.9",
                                       hatch="////", edgecolor="0.35", lw=0))
                ax.plot([x, x], [y_deck - 0.45, y_deck + 0.45], color="k", lw=2)
            else:
                inner.append(x)
        ax.plot([], [], color="0.3", lw=0, marker="s", mfc="0.85", ms=9, label="clamped (no rotation)")
        if inner:
            ax.plot(inner, np.full(len(inner), y_deck - 0.25), "s", color="0.3", mfc="0.85", ms=9)
    if coil.any():
        ax.plot(supports[coil], np.full(coil.sum(), y_deck), ls="none", marker=_spiral_marker(), ms=18, mfc="none",
                mec="C4", mew=1.2, label="rotational springs")
        for x, k in zip(supports[coil], np.asarray(rotation, dtype=object)[coil]):
            ax.annotate(f"{float(k):.3g} N m/rad", (x, y_deck), xytext=(0, 16), textcoords="offset points",
                        ha="center", fontsize=7, color="C4")


def model_figure(geometry: dict, *, bridge: dict | None = None, title: str = "") -> Figure:
    """Schematic of the structural model: deck, supports (pinned, elastic, clamped, rotational
    springs), point masses and, with a track, rail, sleepers, ballast, their spring-dampers and
    the approaches on rigid ground.  (The deck is one continuous beam: the model has no
    joints to draw.)

    Parameters
    ----------
    geometry : dict
        As in ``summary.json``: ``deck_x`` (node x), ``supports`` (x), ``track_model``
        ("none", "I", "II", "III"), ``rail_x`` ([x_start, x_end]), ``sleepers`` (x),
        ``approach_length`` [m].
    bridge : dict, optional
        ``summary.json``'s ``bridge``: its ``support_rotation`` (per support "free",
        "clamped" or N m/rad) and ``point_masses`` (``x_m``, ``mass_kg``) are drawn.
    """
    model = geometry.get("track_model", "none")
    deck_x = np.asarray(geometry["deck_x"])
    supports = np.asarray(geometry["supports"])
    x0, L = float(deck_x[0]), float(deck_x[-1])
    bridge = bridge or {}
    fig = Figure(figsize=(11, 3.6 if model != "none" else 2.4), layout="constrained")
    ax = fig.subplots()
    y_deck = 0.0
    ax.plot([x0, L], [y_deck, y_deck], color="C0", lw=4, solid_capstyle="butt", label="deck (beam elements)")
    ax.plot(deck_x, np.full(deck_x.size, y_deck), "|", color="C0", ms=8)
    elastic = np.asarray(geometry.get("elastic_supports", [False] * supports.size), dtype=bool)
    _deck_restraints(ax, supports, elastic, bridge.get("support_rotation"), y_deck, (x0, L))
    masses = bridge.get("point_masses") or []
    if masses:
        xm = [m["x_m"] for m in masses]
        ax.plot(xm, np.full(len(xm), y_deck + 0.22), "o", color="C1", mec="k", ms=9, label="point masses", zorder=5)
        for m in masses:
            ax.annotate(f"{m['mass_kg'] / 1e3:.3g} t", (m["x_m"], y_deck + 0.22), xytext=(0, 8),
                        textcoords="offset points", ha="center", fontsize=7)
    levels = {"I": {"rail": 1.5}, "II": {"sleeper": 1.2, "rail": 2.2}, "III": {"ballast": 1.0, "sleeper": 1.9, "rail": 2.8}}
    if model in levels:
        lv = levels[model]
        x0, x1 = geometry["rail_x"]
        y_rail = lv["rail"]
        ground = -0.6
        ax.fill_between([x0, 0], ground - 0.15, ground, color="0.8", lw=0)
        ax.fill_between([L, x1], ground - 0.15, ground, color="0.8", lw=0, label="rigid base (approaches)")
        ax.plot([x0, x1], [y_rail, y_rail], color="C3", lw=2.5, label="rail (beam elements)")
        base = lambda x: y_deck if 0.0 <= x <= L else ground  # noqa: E731
        if model == "I":
            for x in np.arange(x0, x1 + 1e-9, max((x1 - x0) / 120, 0.3)):
                _spring(ax, x, base(x) + 0.05, y_rail - 0.05, lw=0.5)
            ax.plot([], [], color="0.35", lw=0.7, label="continuous ballast springs-dampers (vertical + longitudinal)")
        else:
            sl = np.asarray(geometry["sleepers"])
            for x in sl:
                _spring(ax, x, lv["sleeper"] + 0.08, y_rail - 0.05, color="C2", lw=0.5)
                bottom = lv.get("ballast", lv["sleeper"])
                if "ballast" in lv:
                    _spring(ax, x, bottom + 0.08, lv["sleeper"] - 0.08, color="0.35", lw=0.5)
                _spring(ax, x, base(x) + 0.05, bottom - 0.08, color="0.35", lw=0.5)
            ax.plot(sl, np.full(sl.size, lv["sleeper"]), "s", color="C1", ms=3.5, label="sleeper masses")
            if "ballast" in lv:
                ax.plot(sl, np.full(sl.size, lv["ballast"]), "o", color="C5", ms=3.5, label="ballast masses")
            ax.plot([], [], color="C2", lw=0.7, label="railpads")
            ax.plot([], [], color="0.35", lw=0.7, label="ballast spring-dampers")
        ax.axvline(0.0, color="0.6", ls=":", lw=1)
        ax.axvline(L, color="0.6", ls=":", lw=1)
    ax.set_xlabel("x [m] (left end of the deck at 0, direction of travel →)")
    ax.set_yticks([])
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=3, fontsize=8, frameon=False)
    ax.set_title(title or f"Model: track {model}")
    return fig


def comparison_figure(
    runs: Sequence[tuple[str, np.ndarray, np.ndarray]],
    envelopes: Sequence[tuple[str, dict]] = (),
    *,
    cutoff_hz: float | None = None,
    band: tuple[float, float] | None = (10.0, 30.0),
    f_max: float = 60.0,
    title: str = "",
) -> Figure:
    """Spectra of several runs on one axis, and their envelopes if given.

    Parameters
    ----------
    runs : sequence of (label, frequencies [Hz], amplitude [m/s^2])
    envelopes : sequence of (label, columns of one point)
    band : (f_lo, f_hi) or None
        Frequency band to shade (e.g. the 10-30 Hz range track models filter).
    """
    n_rows = 3 if envelopes else 1
    fig = Figure(figsize=(8, 3.6 * n_rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(n_rows, 1))
    ax = axes[0]
    _spectrum_axes(ax, runs, cutoff_hz=cutoff_hz, f_max=f_max, band=band)
    ax.set_title("amplitude spectrum of the unfiltered acceleration")
    if envelopes:
        for label, cols in envelopes:
            axes[1].plot(cols["speed_kmh"], 1e3 * cols["max_displacement_m"], "o-", ms=3, label=label)
            axes[2].plot(cols["speed_kmh"], cols["max_acceleration_ms2"], "o-", ms=3, label=label)
        axes[1].set_ylabel("max. deflection [mm]")
        axes[2].set_ylabel("max. acceleration [m/s²]")
        axes[2].axhline(3.5, color="C3", ls="--", lw=1.2, label="EN 1990 A2 limit 3.5 m/s²")
        for a_ in axes[1:]:
            a_.set_xlabel("train speed [km/h]")
            a_.grid(True, alpha=0.3)
            a_.legend(fontsize=8)
    fig.suptitle(title)
    return fig


def _footnote(fig, note: str) -> None:
    """``note`` under the plots, wrapped, as the figure's x label: the constrained layout makes
    room for it below the axes' labels, so it never collides with them."""
    if note:
        import textwrap

        fig.supxlabel(textwrap.fill(note, 150), x=0.01, ha="left", fontsize=6.5, color="0.3")


def _no_comfort_note(ax):
    # the per-axle sprung mass is no car body (no secondary suspension): its acceleration is
    # no EN 1990 A2.4.4.3 comfort measure, so no comfort levels are drawn against it
    ax.annotate("not a comfort measure (no car body); comfort: `railbridge check`", (1.0, 1.0),
                xycoords="axes fraction", xytext=(-4, -10), textcoords="offset points", ha="right",
                fontsize=7, color="0.35")


def _comfort_levels(ax):
    # EN 1990 A2.4.4.3, Table A2.9: the car-body acceleration limits of the comfort levels
    from ..checks.eurocode import COMFORT_LIMITS

    for (level, limit), c in zip(COMFORT_LIMITS.items(), ("C2", "C1", "C3")):
        ax.axhline(limit, color=c, ls=":", lw=1, label=f"b_v {level} ({limit:g} m/s²)")


def _vehicle_acceleration_axis(ax, body: bool, what: str):
    if body:
        _comfort_levels(ax)
        ax.set_ylabel(f"car-body acceleration b_v{what} [m/s²]")
    else:
        _no_comfort_note(ax)
        ax.set_ylabel(f"sprung-mass acceleration{what} [m/s²]")


def vehicle_envelope_figure(columns: dict, *, static_min: float, title: str = "", note: str = "",
                            resonances: Sequence[tuple[int, float]] = (), speed_label: str = SPEED_LABEL) -> Figure:
    """Smallest contact force (and wheel unloading) and largest sprung-mass or car-body
    acceleration (with the comfort levels of EN 1990 Table A2.9) against speed.

    Parameters
    ----------
    columns : dict
        Envelope columns of one point, with the vehicle columns.
    static_min : float
        Smallest static axle load [N], drawn for reference.
    note : str
        Printed under the plot (e.g. that the vehicle data are estimates).
    """
    fig = Figure(figsize=(8, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    v = columns["speed_kmh"]
    ax1.plot(v, columns["min_contact_force_n"] / 1e3, "o-", ms=3, label="min. contact force of the train (landing zones after kinks left out)")
    ax1.axhline(static_min / 1e3, color="0.5", ls="--", lw=1, label="smallest static axle load")
    ax1.axhline(0.0, color="C3", lw=1)
    ax1.set_ylabel("min. wheel-rail force [kN]")
    body = "max_body_acceleration_ms2" in columns
    if body:
        ax2.plot(v, columns["max_body_acceleration_ms2"], "o-", ms=3, label="max. |car-body acceleration| of the train")
    else:
        ax2.plot(v, columns["max_sprung_acceleration_ms2"], "o-", ms=3, label="max. |sprung-mass acceleration|")
    _vehicle_acceleration_axis(ax2, body, "")
    ax2.set_xlabel(speed_label)
    for ax in (ax1, ax2):
        _mark_resonances(ax, resonances)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="lower left" if ax is ax1 else "upper left", fontsize=8)
    fig.suptitle(title or "Vehicles")
    _footnote(fig, note)
    return fig


def vehicle_history_figure(t: np.ndarray, force: np.ndarray, acceleration: np.ndarray, axles: Sequence[int], *,
                           title: str = "", note: str = "", bodies: Sequence[tuple[int, str]] = ()) -> Figure:
    """Contact force histories of a few axles, and sprung-mass acceleration histories of the
    same axles or car-body accelerations of a few body points.

    Parameters
    ----------
    t : float64 (n_t,)
        [s].
    force : float64 (n_t, n_axles)
        [N].
    acceleration : float64 (n_t, n_axles) or (n_t, n_points)
        Sprung masses, or car-body points (with ``bodies``) [m/s^2].
    axles : sequence of int
        Axles to draw (0-based).
    bodies : sequence of (int, str)
        Car-body points to draw (column of ``acceleration``, label); empty: sprung masses.
    """
    fig = Figure(figsize=(9, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for k in axles:
        ax1.plot(t, force[:, k] / 1e3, lw=0.8, label=f"axle {k + 1}")
    for k, label in bodies or [(k, f"axle {k + 1}") for k in axles]:
        ax2.plot(t, acceleration[:, k], lw=0.8, label=label)
    ax1.axhline(0.0, color="C3", lw=1)
    ax1.set_ylabel("contact force [kN]")
    _vehicle_acceleration_axis(ax2, bool(bodies), "")
    ax2.set_xlabel("time [s]")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title or "Vehicles")
    _footnote(fig, note)
    return fig
