"""Figures of envelopes, histories and spectra (matplotlib only here).

Each function returns a :class:`matplotlib.figure.Figure` built without pyplot, so no
display or backend is needed; the caller saves it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

__all__ = ["envelope_figure", "history_figure", "spectrum_figure"]


def _mark_resonances(ax, resonances):
    for i, v in resonances:
        ax.axvline(v, color="0.5", ls=":", lw=1)
        ax.annotate(
            f"$v_{i}$ = {v:.0f}", (v, 1.0), xycoords=("data", "axes fraction"),
            xytext=(2, -12), textcoords="offset points", fontsize=8, color="0.3",
        )


def envelope_figure(
    columns: dict,
    *,
    point: str,
    title: str = "",
    acceleration_limit: float | None = 3.5,
    resonances: Sequence[tuple[int, float]] = (),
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
    """
    fig = Figure(figsize=(8, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    v = columns["speed_kmh"]
    ax1.plot(v, 1e3 * columns["max_displacement_m"], "o-", ms=3, label="max |w|")
    ax1.set_ylabel("max. deflection [mm]")
    ax2.plot(v, columns["max_acceleration_ms2"], "o-", ms=3, label=f"filtered ({columns['cutoff_hz'][0]:.0f} Hz cut-off)")
    ax2.plot(v, columns["max_acceleration_raw_ms2"], "-", lw=1, color="0.6", label="unfiltered")
    if acceleration_limit is not None:
        ax2.axhline(acceleration_limit, color="C3", ls="--", lw=1.2, label=f"EN 1990 A2 limit {acceleration_limit:g} m/s²")
    ax2.set_ylabel("max. acceleration [m/s²]")
    ax2.set_xlabel("train speed [km/h]")
    for ax in (ax1, ax2):
        _mark_resonances(ax, resonances)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title or f"Envelope at {point}")
    return fig


def history_figure(
    t: np.ndarray,
    displacement: np.ndarray,
    acceleration: np.ndarray,
    acceleration_raw: np.ndarray | None = None,
    *,
    title: str = "",
    t_last_axle_off: float | None = None,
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
    """
    fig = Figure(figsize=(9, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(t, 1e3 * displacement, lw=1)
    ax1.set_ylabel("deflection [mm] (down +)")
    if acceleration_raw is not None:
        ax2.plot(t, acceleration_raw, lw=0.6, color="0.65", label="unfiltered")
    ax2.plot(t, acceleration, lw=0.9, label="filtered")
    ax2.set_ylabel("acceleration [m/s²]")
    ax2.set_xlabel("time [s]")
    ax2.legend(loc="upper right", fontsize=8)
    for ax in (ax1, ax2):
        if t_last_axle_off is not None:
            ax.axvline(t_last_axle_off, color="0.4", ls=":", lw=1)
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    return fig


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
    if cutoff_hz is not None:
        ax.axvline(cutoff_hz, color="C3", ls="--", lw=1.2, label=f"cut-off {cutoff_hz:.0f} Hz")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [m/s²]")
    ax.set_xlim(0, f_max)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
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
