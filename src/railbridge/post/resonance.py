"""Resonance speeds of a train on a bridge: v_i = n0 D / i (EN 1991-2 6.4.6.2)."""

from __future__ import annotations

import numpy as np

from ..model.train import Train

__all__ = ["characteristic_length", "resonance_speeds_kmh"]


def characteristic_length(train: Train, lo: float = 8.0, hi: float = 40.0) -> float | None:
    """The train's dominant regular spacing D [m] (coach length), or None if it has none.

    The most frequent axle-to-axle distance between ``lo`` and ``hi`` metres: for a train
    of repeated coaches every axle sees its counterpart one coach on, so the coach pitch
    outnumbers any spacing inside a coach.
    """
    x = np.asarray(train.offsets)
    d = np.round((x[None, :] - x[:, None])[np.triu_indices(x.size, 1)], 2)
    d = d[(d >= lo) & (d <= hi)]
    if d.size == 0:
        return None
    values, counts = np.unique(d, return_counts=True)
    if counts.max() < 3:
        return None
    return float(values[np.argmax(counts)])


def resonance_speeds_kmh(f1: float, length: float, v_min: float, v_max: float, max_order: int = 4) -> list[tuple[int, float]]:
    """``[(i, v_i)]`` with v_i = f1 D / i inside [v_min, v_max] km/h, for i = 1..max_order."""
    out = []
    for i in range(1, max_order + 1):
        v = f1 * length / i * 3.6
        if v_min <= v <= v_max:
            out.append((i, v))
    return out
