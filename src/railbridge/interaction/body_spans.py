"""The car bodies' response span by span along a chain of decks (a viaduct)."""

from __future__ import annotations

import numpy as np

__all__ = ["body_acceleration_by_span", "by_span_summary"]


def body_acceleration_by_span(points_x, travelled, acceleration, spans) -> np.ndarray:
    """float64 (n_bodies, n_spans): per car body and span the largest ``|b_v|`` of its three
    recorded points (front bogie, centre, rear bogie) while the point is over that span.

    Parameters
    ----------
    points_x : float64 (3 n_bodies,)
        The points' positions at t = 0 [m].
    travelled : float64 (n_t,)
        How far the train has travelled at each time [m].
    acceleration : float64 (n_t, 3 n_bodies)
        Their vertical accelerations [m/s^2].
    spans : sequence of (float, float)
        Each span's start and end [m]; a point in a joint's gap counts for the span before it.
    """
    x = np.asarray(points_x, dtype=float).ravel()[None, :] + np.asarray(travelled, dtype=float)[:, None]
    a = np.abs(np.asarray(acceleration, dtype=float))
    starts = [s for s, _ in spans]
    ends = starts[1:] + [spans[-1][1]]
    out = np.zeros((a.shape[1] // 3, len(spans)))
    for k, (lo, hi) in enumerate(zip(starts, ends)):
        inside = (x >= lo) & ((x < hi) if k + 1 < len(spans) else (x <= hi))
        out[:, k] = np.where(inside, a, 0.0).max(axis=0).reshape(-1, 3).max(axis=1)
    return out


def by_span_summary(by_span: np.ndarray) -> dict:
    """``summary.json``'s keys of :func:`body_acceleration_by_span`'s result: per span the largest
    ``|b_v|`` of the train's bodies, and per body and span [m/s^2]."""
    return {"body_acceleration_by_span_ms2": by_span.max(axis=0).tolist(),
            "body_acceleration_by_car_and_span_ms2": by_span.tolist()}
