"""Figures of an output folder written by ``railbridge run`` / ``sweep``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import CaseError
from ..io.results import read_envelope_csv, read_histories, read_json, read_table_csv
from ..model.eurocode import ACCELERATION_LIMIT_BALLASTED
from ..post.spectral import amplitude_spectrum
from .deck import deck_forces_envelope, deck_forces_figure, influence_figure
from .figures import (
    SPEED_LABEL,
    comparison_figure,
    envelope_figure,
    history_figure,
    model_figure,
    modes_figure,
    end_tapered_spectrum,
    spectrum_figure,
    speed_axis,
    vehicle_envelope_figure,
    vehicle_history_figure,
)

__all__ = ["write_figures", "write_comparison", "figure_tasks", "draw_figure", "FigureFolder", "EARLY_FIGURES"]

from .tasks import EARLY_FIGURES, figure_tasks  # noqa: E402  (re-exported: light, no matplotlib)


def _save(fig, path: Path) -> Path:
    # save to a temporary name first so a figure is never half-written
    tmp = path.with_name(f".{path.name}.part.png")
    fig.savefig(tmp, dpi=120)
    tmp.replace(path)
    return path


def write_figures(out: str | Path) -> list[Path]:
    """Mode shapes, and envelope (when several speeds), history and spectrum figures for every
    output point; with sprung-mass vehicles also ``vehicles.png``; the deck's moment and
    shear envelopes and the influence lines when the folder has their tables.

    The history and spectrum are drawn at the speed of the largest deflection; a folder
    without ``histories.nc`` (a method that computes peak values only, ``summary.json``'s
    ``method`` says which; or ``histories = "none"``) has the envelopes alone.  One figure at
    a time in this process (:func:`figure_tasks`, :func:`draw_figure`; the command line
    draws them in worker processes while the sweep runs, :mod:`railbridge.plot.background`).

    Returns
    -------
    list of Path
        The PNG files written into ``out/figures``.
    """
    folder = FigureFolder(out)
    tasks = figure_tasks(out)
    # every file read before the first figure is drawn: a broken one is an error with nothing written
    folder.summary, folder.env  # noqa: B018
    if (folder.out / "histories.nc").exists():
        folder.histories  # noqa: B018
    return [p for t in tasks if (p := draw_figure(folder, t)) is not None]


class FigureFolder:
    """The files of an output folder the figures read, each read once when first needed
    (``histories.nc`` without xarray: :class:`~railbridge.io.histories_file.HistoriesFile`)."""

    def __init__(self, out: str | Path):
        self.out = Path(out)
        self.dir = self.out / "figures"
        self._summary = self._env = self._hist = None

    @property
    def summary(self) -> dict:
        if self._summary is None:
            self._summary = read_json(self.out / "summary.json")
        return self._summary

    @property
    def env(self):
        if self._env is None:
            self._env = read_envelope_csv(self.out / "envelope.csv")
        return self._env

    @property
    def histories(self):
        if self._hist is None:
            from ..io.histories_file import HistoriesFile

            self._hist = HistoriesFile(self.out / "histories.nc")
        return self._hist

    @property
    def title(self) -> str:
        return self.summary.get("title", "")

    def speed_axis(self):
        acc = float(self.summary.get("analysis", {}).get("train_acceleration_ms2", 0.0))
        label, note = speed_axis(acc)
        # constant-speed resonances mean nothing against the entry speed of a braking train
        reson = [] if acc else [(r["order"], r["speed_kmh"]) for r in self.summary.get("resonance_speeds_kmh", [])]
        return label, note, reson


def draw_figure(folder: FigureFolder | str | Path, task: tuple) -> Path | None:
    """Draw one figure of :func:`figure_tasks` into ``out/figures``; returns its path (None
    when the folder has nothing to draw for it: a vehicle figure without vehicles, a history
    whose speed has no histories)."""
    f = folder if isinstance(folder, FigureFolder) else FigureFolder(folder)
    f.dir.mkdir(exist_ok=True)
    kind, *arg = task
    summary, title = f.summary, f.title
    if kind == "model":
        return _save(model_figure(summary["geometry"], bridge=summary.get("bridge"), title=f"{title} — model"),
                     f.dir / "model.png")
    if kind == "spans":  # a chain of decks: the peak response span by span
        from .viaduct import spans_figure

        return _save(spans_figure(summary["spans"], title=f"{title} — span by span"), f.dir / "spans.png")
    if kind == "modes":
        ms = summary["mode_shapes"]
        supports = [0.0, *np.cumsum(summary["bridge"]["spans_m"]).tolist()]
        fig = modes_figure(np.array(ms["x_m"]), np.array(ms["shapes"]), np.array(ms["frequencies_hz"]),
                           supports=supports, title=f"{title} — mode shapes")
        return _save(fig, f.dir / "modes.png")
    if kind in ("influence", "deck_forces"):
        return _deck_figure(f.out, summary, title, f.dir, kind)
    speed_label, speed_note, reson = f.speed_axis()
    env = f.env
    if kind == "envelope":
        point = arg[0]
        cols = env.of_point(point)
        # the deck points (the LM71 deflection is computed at each of them): the deck acceleration
        # limit of EN 1990 A2.4.4.2.1 is drawn on their envelopes only, not on the rail's
        deck = {e["point"] for e in summary.get("lm71", [])} or set(env.points)
        v0, v1 = cols["speed_kmh"][0], cols["speed_kmh"][-1]
        estimate = f" ({summary['solver'].upper()} estimate)" if summary.get("method") else ""
        fig = envelope_figure(
            cols, point=point, title=f"{title} — envelope at {point}{estimate}",
            acceleration_limit=ACCELERATION_LIMIT_BALLASTED if point in deck else None,
            resonances=[(i, v) for i, v in reson if v0 <= v <= v1], speed_label=speed_label, note=speed_note,
        )
        return _save(fig, f.dir / f"envelope_{point}.png")
    ds = f.histories
    if kind == "vehicles":
        return _vehicle_figure(ds, env, title, reson, f.dir, speed_label, speed_note) if "contact_force_min" in ds \
            else None
    point = arg[0]
    cols = env.of_point(point)
    v = float(cols["speed_kmh"][int(np.argmax(cols["max_displacement_m"]))])
    cutoff = float(ds.attrs["cutoff_hz"])
    if v not in ds.speeds:
        return None
    if kind == "history":
        fig = history_figure(
            ds.time(v), ds.of_speed("displacement", v, point), ds.of_speed("acceleration", v, point),
            ds.of_speed("acceleration_raw", v, point), title=f"{title} — {point} at {v:g} km/h",
            t_last_axle_off=float(ds.of_speed("t_last_axle_off", v)), cutoff_hz=cutoff,
        )
        return _save(fig, f.dir / f"history_{point}.png")
    # spectra at the speed of the largest deflection and at the lowest speed (the study's
    # Figs. 10 and 13 look at 140 km/h, where higher-mode content is most visible)
    # (the free vibration at the record's end tapered, so its cut does not leak)
    speeds = [u for u in dict.fromkeys([v, float(cols["speed_kmh"][0])]) if u in ds.speeds]
    series = [(f"unfiltered acceleration, {u:g} km/h", *_tapered(ds, u, point)) for u in speeds]
    fig = spectrum_figure(
        series, cutoff_hz=cutoff, f_max=max(60.0, 1.5 * cutoff),
        title=f"{title} — spectrum at {point}\n(free vibration after the last axle tapered to zero)",
    )
    return _save(fig, f.dir / f"spectrum_{point}.png")


def _deck_figure(out: Path, summary: dict, title: str, fig_dir: Path, kind: str) -> Path:
    """``deck_forces.png`` (moment and shear envelopes along the deck) or
    ``influence_lines.png``, from the folder's table."""
    supports = (summary.get("geometry") or {}).get("supports", [])
    if kind == "deck_forces":
        env = deck_forces_envelope(read_table_csv(out / "deck_forces.csv", ("side",)))
        fig = deck_forces_figure(env, supports=supports, title=f"{title} — bending moment and shear along the deck")
        return _save(fig, fig_dir / "deck_forces.png")
    table = read_table_csv(out / "influence_lines.csv", ("point",))
    lines = {}
    for p in dict.fromkeys(table["point"].tolist()):
        rows = table["point"] == p
        lines[p] = {k: table[c][rows] for k, c in (("deflection", "deflection_m_per_N"), ("moment", "moment_Nm_per_N"),
                                                    ("shear", "shear_N_per_N")) if c in table}
    s = table["s_m"][table["point"] == next(iter(lines))]
    fig = influence_figure(s, lines, supports=supports, title=f"{title} — influence lines (static unit load)")
    return _save(fig, fig_dir / "influence_lines.png")


def _tapered(ds, speed: float, point: str):
    """(frequencies, amplitudes) of the unfiltered acceleration of one run, its free vibration
    tapered (:func:`~railbridge.plot.figures.end_tapered_spectrum`)."""
    acc = ds.of_speed("acceleration_raw", speed, point)
    return end_tapered_spectrum(acc, float(ds.attrs["dt"]), float(ds.of_speed("t_last_axle_off", speed)))


def _vehicle_figure(ds, env, title, reson, fig_dir, speed_label=SPEED_LABEL, speed_note="") -> Path:
    """``vehicles.png``: the vehicle envelope of a sweep, or the histories of one run (the
    axle with the smallest contact force and the leading axle); ``ds`` a
    :class:`~railbridge.io.histories_file.HistoriesFile`."""
    note = "" if ds.attrs.get("vehicle_data") in (None, "as given") else str(ds.attrs["vehicle_data"])
    cols = env.of_point(env.points[0])
    if cols["speed_kmh"].size > 1:
        v0, v1 = cols["speed_kmh"][0], cols["speed_kmh"][-1]
        fig = vehicle_envelope_figure(
            cols, static_min=float(ds.values("static_axle_load").min()), title=f"{title} — vehicles",
            note=". ".join(n for n in (note, speed_note) if n),
            resonances=[(i, v) for i, v in reson if v0 <= v <= v1], speed_label=speed_label,
        )
    else:
        v = float(ds.speeds[0])
        force = ds.of_speed("contact_force", v)
        worst = int(np.argmin(ds.of_speed("contact_force_min", v)))
        bodies = ()
        if "body_acceleration" in ds:
            acc = ds.of_speed("body_acceleration", v)
            # the centre of the car body with the largest acceleration, and over its bogies
            j = int(np.argmax(np.abs(acc).max(axis=0))) // 3
            bodies = [(3 * j + i, f"car {j + 1}, {p}") for i, p in enumerate(("front bogie", "centre", "rear bogie"))]
        else:
            acc = ds.of_speed("sprung_acceleration", v)
        fig = vehicle_history_figure(
            ds.time(v), force, acc, sorted({0, worst}),
            title=f"{title} — vehicles at {v:g} km/h", note=note, bodies=bodies,
        )
    return _save(fig, fig_dir / "vehicles.png")


def write_comparison(dirs, out_png, *, speed_kmh: float | None = None, point: str | None = None,
                     band: tuple[float, float] = (10.0, 30.0)) -> list[dict]:
    """One figure comparing several output folders: spectra at one speed, and envelopes.

    Parameters
    ----------
    dirs : sequence of path
        Output folders of ``railbridge run`` / ``sweep`` (same bridge, e.g. with and without
        track).
    out_png : path
        Figure to write.
    speed_kmh : float, optional
        Speed of the spectra; default the lowest speed common to all folders.
    point : str, optional
        Output point; default the first of the first folder.
    band : (f_lo, f_hi)
        Band whose RMS content is reported [Hz].

    Returns
    -------
    list of dict
        Per folder: label, speed, point, band RMS [m/s^2] and its ratio to the first folder.
    """
    from ..post.spectral import band_rms

    data = []
    for d in map(Path, dirs):
        s = read_json(d / "summary.json")
        data.append((d, s, read_envelope_csv(d / "envelope.csv"), read_histories(d / "histories.nc")))
    point = point or data[0][2].points[0]
    for d, _, env, _ in data:
        if point not in env.points:
            raise CaseError(f"{point!r} is not an output point of {d}; its points: {', '.join(env.points)}", key="--point")
    for d, _, _, ds in data:
        nyquist = 0.5 / float(ds.attrs["dt"])
        if not (0.0 <= band[0] < band[1] <= nyquist):
            raise CaseError(f"band {band[0]:g}-{band[1]:g} Hz: expected 0 <= LO < HI <= {nyquist:g} Hz, the Nyquist "
                            f"frequency of {d} (dt = {float(ds.attrs['dt']):g} s)", key="--band-hz")
    common = set.intersection(*(set(ds["speed_kmh"].values.tolist()) for _, _, _, ds in data))
    if speed_kmh is None:
        if not common:
            raise CaseError("the folders share no speed; give one with --speed-kmh", key="--speed-kmh")
        speed_kmh = min(common)
    runs, envs, rows = [], [], []
    for d, s, env, ds in data:
        label = f"{s['title']} (track {s['track']['model']})"
        if speed_kmh not in ds["speed_kmh"].values:
            speeds = ", ".join(f"{v:g}" for v in ds["speed_kmh"].values[:12])
            raise CaseError(f"{d} has no run at {speed_kmh:g} km/h; its speeds: {speeds}"
                            + (" ..." if ds["speed_kmh"].size > 12 else ""), key="--speed-kmh")
        n = int(ds["n_steps"].sel(speed_kmh=speed_kmh)) + 1
        acc = ds["acceleration_raw"].sel(speed_kmh=speed_kmh, point=point).values[:n]
        f, a = amplitude_spectrum(acc, float(ds.attrs["dt"]))
        runs.append((label, f, a))
        if env.of_point(point)["speed_kmh"].size > 1:
            envs.append((label, env.of_point(point)))
        rows.append({"folder": str(d), "label": label, "speed_kmh": speed_kmh, "point": point,
                     "band_hz": list(band), "band_rms_ms2": float(band_rms(f, a, *band))})
    for r in rows:
        r["ratio_to_first"] = r["band_rms_ms2"] / rows[0]["band_rms_ms2"] if rows[0]["band_rms_ms2"] > 0 else float("nan")
    fig = comparison_figure(runs, envs, cutoff_hz=float(data[0][3].attrs["cutoff_hz"]), band=band,
                            title=f"{point} at {speed_kmh:g} km/h")
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    _save(fig, out_png)
    return rows
