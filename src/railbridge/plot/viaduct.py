"""The figure of a viaduct's response span by span (matplotlib only here)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..model.eurocode import ACCELERATION_LIMIT_BALLASTED

__all__ = ["spans_figure"]

#: EN 1990 A2.4.4.3.1 Table A2.9: b_v of the levels of comfort [m/s^2].
_COMFORT = (("very good", 1.0), ("good", 1.3), ("acceptable", 2.0))


def spans_figure(spans: dict, *, title: str = "", compare: dict | None = None) -> Figure:
    """Peak response against the span number (:func:`railbridge.post.spans.span_envelopes`):
    deck acceleration (with the ballasted-track limit), deflection, and the car-body ``b_v``
    of multibody trains while over each span (with the comfort levels) -- the build-up of
    the car bodies' response along the viaduct.  ``compare``: the same of another case (e.g.
    a single span), drawn as a horizontal reference line per panel (its largest value)."""
    rows = spans["spans"]
    n = np.array([r["span"] for r in rows])
    acc = np.array([r["max_acceleration_ms2"] for r in rows], dtype=float)
    disp = 1e3 * np.array([r["max_displacement_m"] for r in rows], dtype=float)
    body = np.array([r["max_body_acceleration_ms2"] for r in rows], dtype=float)
    panels = [("deck acceleration [m/s²]", acc, "max_acceleration_ms2", 1.0),
              ("deck deflection [mm]", disp, "max_displacement_m", 1e3)]
    if np.isfinite(body).any():
        panels.append(("car-body acceleration $b_v$ [m/s²]", body, "max_body_acceleration_ms2", 1.0))
    fig = Figure(figsize=(7.5, 2.3 * len(panels) + 0.6))
    axes = fig.subplots(len(panels), 1, sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (label, y, key, scale) in zip(axes, panels):
        ok = np.isfinite(y)
        ax.plot(n[ok], y[ok], "o-", color="C0", ms=4, lw=1.2, label="this case")
        g = int(np.nanargmax(np.where(ok, y, -np.inf)))
        ax.plot([n[g]], [y[g]], "o", ms=8, mfc="none", mec="C3", label=f"governing: span {n[g]}")
        if compare is not None:
            ref = [r[key] for r in compare["spans"] if np.isfinite(r[key])]
            if ref:
                ax.axhline(scale * max(ref), color="0.4", ls="--", lw=1, label="reference (largest)")
        if key == "max_acceleration_ms2":
            ax.axhline(ACCELERATION_LIMIT_BALLASTED, color="C3", ls=":", lw=1, label="EN limit, ballasted (3.5)")
        if key == "max_body_acceleration_ms2":
            for name, b in _COMFORT:
                if b <= 1.3 * max(float(np.nanmax(y)), 1.0):
                    ax.axhline(b, color="0.6", ls=":", lw=0.8)
                    ax.annotate(f"{name} ({b:g})", (n[-1], b), xytext=(2, 1), textcoords="offset points",
                                fontsize=7, color="0.4", ha="right", va="bottom")
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    axes[-1].set_xlabel("span number (in the direction of travel)")
    axes[-1].set_xticks(n if n.size <= 25 else n[:: max(1, n.size // 20)])
    fig.suptitle(title or "Peak response span by span", fontsize=10)
    fig.tight_layout()
    return fig
