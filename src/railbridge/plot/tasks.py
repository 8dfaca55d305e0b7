"""Which figures an output folder gets (:func:`figure_tasks`), without matplotlib: the command
line plans them in the process that computes, and draws them elsewhere
(:mod:`railbridge.plot.background`, :func:`railbridge.plot.files.draw_figure`)."""

from __future__ import annotations

from pathlib import Path

from ..io.results import read_envelope_csv, read_json

__all__ = ["EARLY_FIGURES", "figure_tasks"]


#: Figures that need only what a sweep writes before it integrates (``summary.json``'s
#: model, ``influence_lines.csv``): drawn while it runs.
EARLY_FIGURES = ("model", "modes", "influence")


def figure_tasks(out: str | Path, early: bool | None = None) -> list[tuple]:
    """The figures of the folder ``out`` as tasks for :func:`draw_figure`: ``("model",)``,
    ``("modes",)``, ``("influence",)`` (the :data:`EARLY_FIGURES`), then per output point
    ``("envelope", point)`` (several speeds), ``("history", point)``, ``("spectrum", point)``
    (with histories), ``("vehicles",)``, ``("deck_forces",)``, ``("spans",)`` (a chain of
    decks).  ``early``: only the early ones (True, from ``summary.json`` alone), only the
    others (False), or all (None)."""
    out = Path(out)
    tasks: list[tuple] = []
    if early is not False:
        summary = read_json(out / "summary.json")
        if summary.get("geometry"):
            tasks.append(("model",))
        if summary.get("mode_shapes"):
            tasks.append(("modes",))
        if (out / "influence_lines.csv").is_file():
            tasks.append(("influence",))
    if early is True:
        return tasks
    env = read_envelope_csv(out / "envelope.csv")
    histories = (out / "histories.nc").exists()
    for point in env.points:
        if env.of_point(point)["speed_kmh"].size > 1:
            tasks.append(("envelope", point))
        if histories:
            tasks += [("history", point), ("spectrum", point)]
    if histories and read_json(out / "summary.json").get("vehicles"):
        tasks.append(("vehicles",))
    if (out / "deck_forces.csv").is_file():
        tasks.append(("deck_forces",))
    if read_json(out / "summary.json").get("spans"):  # written when the sweep ends
        tasks.append(("spans",))
    return tasks


