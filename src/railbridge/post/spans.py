"""Envelopes span by span: the peak response of each span of a viaduct and the governing one.

A chain of decks (:attr:`~railbridge.model.bridge.Bridge.joints`) responds span by span: the
first spans of a viaduct under a resonant train respond less than the later ones where the
car bodies have built up their motion, the decks at the ends differently from the inner ones
(the track's coupling).  :func:`span_envelopes` reduces a sweep's envelope rows (one per speed
and output point, :func:`~railbridge.post.envelopes.run_maxima`) to one row per span: of the
deck outputs on it the largest deflection and filtered deck acceleration, with where and at
what speed, and -- trains of multibody cars -- the largest car-body acceleration ``b_v``
while a body is over it (:attr:`~railbridge.interaction.response.VehicleSummary.body_acceleration_by_span`).
"""

from __future__ import annotations

import math

__all__ = ["SPAN_COLUMNS", "span_of_output", "span_envelopes"]

#: Columns of ``spans.csv`` (one row per span), units in the names.
SPAN_COLUMNS = (
    "span", "deck", "start_m", "end_m", "n_points",
    "max_displacement_m", "point_max_displacement", "speed_max_displacement_kmh",
    "max_acceleration_ms2", "point_max_acceleration", "speed_max_acceleration_kmh",
    "max_body_acceleration_ms2", "speed_max_body_acceleration_kmh",
)


def span_of_output(bridge, x: float, side: str | None = None) -> int | None:
    """The span (0-based) a deck point at ``x`` [m] lies on: its start to its end; at a joint
    the deck on the point's ``side`` (``"left"``: the span ending there); None off the spans
    (an overhang, a joint's gap)."""
    starts, ends = bridge.span_starts, bridge.span_ends
    tol = 1e-9
    for j, (a, b) in enumerate(zip(starts, ends)):
        if a - tol <= x <= b + tol:
            if side == "left" and abs(x - a) <= tol and j > 0 and abs(ends[j - 1] - x) <= tol:
                return j - 1
            if side != "left" and abs(x - b) <= tol and j + 1 < len(starts) and abs(starts[j + 1] - x) <= tol:
                return j + 1
            return j
    return None


def span_envelopes(bridge, outputs, rows, vehicle_runs=()) -> dict:
    """Per span of ``bridge`` the peak response over ``rows`` (envelope rows of the deck
    ``outputs``, :class:`~railbridge.model.analysis.OutputPoint`) and ``vehicle_runs``
    (``{"speed_kmh", **VehicleSummary.summary()}`` per speed), and the governing span of each
    quantity.

    Returns
    -------
    dict
        ``{"spans": [row per span, :data:`SPAN_COLUMNS`], "governing": {"displacement":
        span, "acceleration": span, "body_acceleration": span or None}}``, spans numbered from
        1; a span without a deck output has NaN peaks (and is never governing).
    """
    where = {o.name: span_of_output(bridge, o.x, o.side) for o in outputs if o.layer == "deck"}
    n = len(bridge.spans)
    out = []
    for j in range(n):
        mine = [r for r in rows if where.get(r["point"]) == j]
        row = {"span": j + 1, "deck": bridge.deck_of_span(j) + 1, "start_m": float(bridge.span_starts[j]),
               "end_m": float(bridge.span_ends[j]), "n_points": len({r["point"] for r in mine})}
        for q, key in (("displacement", "max_displacement_m"), ("acceleration", "max_acceleration_ms2")):
            best = max(mine, key=lambda r: (r[key], -r["speed_kmh"]), default=None)
            row[key] = float(best[key]) if best else math.nan
            row[f"point_max_{q}"] = best["point"] if best else ""
            row[f"speed_max_{q}_kmh"] = float(best["speed_kmh"]) if best else math.nan
        body = [(float(v["body_acceleration_by_span_ms2"][j]), float(v["speed_kmh"])) for v in vehicle_runs
                if v.get("body_acceleration_by_span_ms2") is not None]
        top = max(body, key=lambda t: (t[0], -t[1]), default=None)
        row["max_body_acceleration_ms2"] = top[0] if top else math.nan
        row["speed_max_body_acceleration_kmh"] = top[1] if top else math.nan
        out.append(row)

    def governing(key):
        have = [r for r in out if math.isfinite(r[key])]
        return max(have, key=lambda r: (r[key], -r["span"]))["span"] if have else None

    return {"spans": out, "governing": {"displacement": governing("max_displacement_m"),
                                        "acceleration": governing("max_acceleration_ms2"),
                                        "body_acceleration": governing("max_body_acceleration_ms2")}}
