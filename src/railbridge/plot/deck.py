"""Figures along the deck: the envelopes of bending moment and shear over all speeds (with the
static passage's and the governing speed), and the influence lines of the output points."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

__all__ = ["deck_forces_envelope", "deck_forces_figure", "influence_figure"]


def deck_forces_envelope(table: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per deck-grid section (``x``, ``side``, in deck order) the extremes over every speed of
    ``deck_forces.csv`` (:func:`railbridge.io.results.read_table_csv`): for each of
    ``max_moment``, ``min_moment``, ``max_shear``, ``min_shear`` the dynamic extreme [N m, N],
    the speed giving it (``speed_<name>`` [km/h]) and the static passage's (``static_<name>``)."""
    x, side = table["x_m"], np.where(table["side"] == "left", -1, 1)
    keys = sorted(set(zip(x.tolist(), side.tolist())), key=lambda k: (k[0], k[1]))
    index = {k: i for i, k in enumerate(keys)}
    sec = np.array([index[k] for k in zip(x.tolist(), side.tolist())])
    out = {"x": np.array([k[0] for k in keys]), "side": np.array([k[1] for k in keys])}
    for name, col, pick in (("max_moment", "max_moment_Nm", np.argmax), ("min_moment", "min_moment_Nm", np.argmin),
                            ("max_shear", "max_shear_N", np.argmax), ("min_shear", "min_shear_N", np.argmin)):
        val, speed, static = np.empty(len(keys)), np.empty(len(keys)), np.empty(len(keys))
        for i in range(len(keys)):
            rows = np.flatnonzero(sec == i)
            j = rows[pick(table[col][rows])]
            val[i], speed[i] = table[col][j], table["speed_kmh"][j]
            static[i] = (np.max if pick is np.argmax else np.min)(table[f"static_{col}"][rows])
        out[name], out[f"speed_{name}"], out[f"static_{name}"] = val, speed, static
    return out


def _governing(ax, x, values, speeds, static, unit_scale: float, unit: str, what: str):
    """Mark the largest |value| and say where, at which speed, and against the static value."""
    i = int(np.argmax(np.abs(values)))
    ax.plot([x[i]], [values[i] / unit_scale], "*", color="C3", ms=12, mec="k", mew=0.6, zorder=5,
            label=f"governing {what}: {values[i] / unit_scale:.3g} {unit} at x = {x[i]:g} m, {speeds[i]:g} km/h "
                  f"(static {static[i] / unit_scale:.3g} {unit})")


def deck_forces_figure(env: dict[str, np.ndarray], *, supports=(), title: str = "") -> Figure:
    """Bending moment and shear along the deck: the envelopes of the passages at every speed
    (largest and smallest, solid) and of the train's static passage (dashed), the governing
    section and speed starred.  ``env``: :func:`deck_forces_envelope`; ``supports``: x [m]."""
    fig = Figure(figsize=(10, 6.5), layout="constrained")
    ax_m, ax_v = fig.subplots(2, 1, sharex=True)
    x = env["x"]
    for ax, kind, scale, unit, ylabel in ((ax_m, "moment", 1e6, "MN·m", "bending moment M [MN·m]\n(sagging +)"),
                                          (ax_v, "shear", 1e6, "MN", "shear V = dM/dx [MN]")):
        hi, lo = env[f"max_{kind}"], env[f"min_{kind}"]
        ax.fill_between(x, lo / scale, hi / scale, color="C0", alpha=0.12, lw=0)
        ax.plot(x, hi / scale, color="C0", lw=1.6, label="dynamic: largest over all speeds")
        ax.plot(x, lo / scale, color="C0", lw=1.0, ls="-", alpha=0.7, label="dynamic: smallest over all speeds")
        ax.plot(x, env[f"static_max_{kind}"] / scale, color="k", lw=1.1, ls="--", label="static passage of the train")
        ax.plot(x, env[f"static_min_{kind}"] / scale, color="k", lw=0.8, ls="--")
        both = np.concatenate([hi, lo])
        sp = np.concatenate([env[f"speed_max_{kind}"], env[f"speed_min_{kind}"]])
        st = np.concatenate([env[f"static_max_{kind}"], env[f"static_min_{kind}"]])
        _governing(ax, np.concatenate([x, x]), both, sp, st, scale, unit, kind)
        ax.axhline(0.0, color="0.5", lw=0.6)
        for s in supports:
            ax.axvline(s, color="0.6", ls=":", lw=0.8)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    ax_v.set_xlabel("x along the deck [m] (supports dotted)")
    fig.suptitle(title or "Bending moment and shear along the deck")
    return fig


def influence_figure(s: np.ndarray, lines: dict[str, dict[str, np.ndarray]], *, supports=(), title: str = "") -> Figure:
    """Influence lines of the output points: deflection, and with section forces bending
    moment and shear of the deck section, per unit load moved along the running surface.
    ``lines``: point -> {"deflection" [m/N], "moment" [N m/N], "shear" [N/N]} (the last two
    optional)."""
    kinds = [k for k in ("deflection", "moment", "shear") if all(k in v for v in lines.values())]
    fig = Figure(figsize=(10, 2.6 + 2.2 * len(kinds)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(kinds), 1, sharex=True))
    labels = {"deflection": ("deflection [mm] per MN\n(downward +)", 1e9),
              "moment": ("moment [MN·m] per MN\n(= [m], sagging +)", 1.0),
              "shear": ("shear [MN] per MN\n(= [–])", 1.0)}
    for ax, kind in zip(axes, kinds):
        for point, v in lines.items():
            ax.plot(s, v[kind] * labels[kind][1], lw=1.3, label=point)
        ax.axhline(0.0, color="0.5", lw=0.6)
        for x in supports:
            ax.axvline(x, color="0.6", ls=":", lw=0.8)
        ax.set_ylabel(labels[kind][0])
        ax.grid(True, alpha=0.3)
    axes[0].legend(title="output point", fontsize=8, title_fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                   borderaxespad=0)
    axes[-1].set_xlabel("position s of the unit load on the running surface [m] (supports dotted)")
    fig.suptitle(title or "Influence lines")
    return fig
