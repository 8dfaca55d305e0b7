"""Figures of an output folder written by ``railbridge run`` / ``sweep``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.results import read_envelope_csv, read_histories, read_json
from ..model.eurocode import ACCELERATION_LIMIT_BALLASTED
from .figures import envelope_figure, history_figure, modes_figure, spectrum_figure

__all__ = ["write_figures"]


def _save(fig, path: Path) -> Path:
    # save to a temporary name first so a figure is never half-written
    tmp = path.with_name(f".{path.name}.part.png")
    fig.savefig(tmp, dpi=120)
    tmp.replace(path)
    return path


def write_figures(out: str | Path) -> list[Path]:
    """Mode shapes, and envelope (when several speeds), history and spectrum figures for every
    output point.

    The history and spectrum are drawn at the speed of the largest deflection.

    Returns
    -------
    list of Path
        The PNG files written into ``out/figures``.
    """
    out = Path(out)
    summary = read_json(out / "summary.json")
    env = read_envelope_csv(out / "envelope.csv")
    ds = read_histories(out / "histories.nc")
    fig_dir = out / "figures"
    fig_dir.mkdir(exist_ok=True)
    title = summary.get("title", "")
    reson = [(r["order"], r["speed_kmh"]) for r in summary.get("resonance_speeds_kmh", [])]
    written = []
    ms = summary.get("mode_shapes")
    if ms:
        supports = [0.0, *np.cumsum(summary["bridge"]["spans_m"]).tolist()]
        fig = modes_figure(np.array(ms["x_m"]), np.array(ms["shapes"]), np.array(ms["frequencies_hz"]),
                           supports=supports, title=f"{title} — mode shapes")
        written.append(_save(fig, fig_dir / "modes.png"))
    for point in env.points:
        cols = env.of_point(point)
        if cols["speed_kmh"].size > 1:
            v0, v1 = cols["speed_kmh"][0], cols["speed_kmh"][-1]
            fig = envelope_figure(
                cols, point=point, title=f"{title} — envelope at {point}",
                acceleration_limit=ACCELERATION_LIMIT_BALLASTED,
                resonances=[(i, v) for i, v in reson if v0 <= v <= v1],
            )
            written.append(_save(fig, fig_dir / f"envelope_{point}.png"))
        k = int(np.argmax(cols["max_displacement_m"]))
        v = float(cols["speed_kmh"][k])
        sel = ds.sel(speed_kmh=v, point=point)
        n = int(ds["n_steps"].sel(speed_kmh=v)) + 1
        t = sel["time"].values[:n]
        fig = history_figure(
            t, sel["displacement"].values[:n], sel["acceleration"].values[:n], sel["acceleration_raw"].values[:n],
            title=f"{title} — {point} at {v:g} km/h", t_last_axle_off=float(ds["t_last_axle_off"].sel(speed_kmh=v)),
        )
        written.append(_save(fig, fig_dir / f"history_{point}.png"))
        # spectra at the speed of the largest deflection and at the lowest speed (the study's
        # Figs. 10 and 13 look at 140 km/h, where higher-mode content is most visible)
        f = ds["frequency"].values
        speeds = dict.fromkeys([v, float(cols["speed_kmh"][0])])
        series = [
            (f"unfiltered acceleration, {u:g} km/h", f, ds["spectrum_acceleration_raw"].sel(speed_kmh=u, point=point).values)
            for u in speeds
        ]
        fig = spectrum_figure(
            series, cutoff_hz=float(ds.attrs["cutoff_hz"]),
            f_max=max(60.0, 1.5 * float(ds.attrs["cutoff_hz"])), title=f"{title} — spectrum at {point}",
        )
        written.append(_save(fig, fig_dir / f"spectrum_{point}.png"))
    return written
