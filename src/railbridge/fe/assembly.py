"""Assembly of element contributions into symmetric band storage.

Contributions are given as blocks: a DOF table ``dofs`` (n_el, k) of global numbers (``-1``
for a fixed DOF, whose rows and columns are dropped) and matrices (n_el, k, k).  The result
is in LAPACK upper band storage (see :mod:`railbridge.integrate.banded`); its half-bandwidth
is the largest DOF distance inside any block, which stays small when DOFs are numbered along
the track.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["half_bandwidth", "assemble_band"]


def half_bandwidth(blocks: Sequence[np.ndarray]) -> int:
    """Largest ``|i - j|`` between free DOFs sharing a block."""
    u = 0
    for dofs in blocks:
        d = np.where(dofs >= 0, dofs, np.nan) if dofs.size else dofs
        if dofs.size:
            span = np.nanmax(d, axis=1) - np.nanmin(d, axis=1)
            span = span[np.isfinite(span)]
            if span.size:
                u = max(u, int(span.max()))
    return u


def assemble_band(n_dof: int, u: int, blocks: Sequence[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Sum element blocks into a symmetric band matrix.

    Parameters
    ----------
    n_dof : int
        Number of free DOFs.
    u : int
        Half-bandwidth of the storage (at least :func:`half_bandwidth` of the blocks).
    blocks : sequence of (dofs, mats)
        ``dofs`` int (n_el, k), ``mats`` float (n_el, k, k), symmetric.

    Returns
    -------
    float64 (u + 1, n_dof)
    """
    ab = np.zeros((u + 1, n_dof))
    for dofs, mats in blocks:
        dofs = np.asarray(dofs, dtype=np.int64)
        mats = np.asarray(mats, dtype=float)
        k = dofs.shape[1]
        for a in range(k):
            for b in range(k):
                gi, gj = dofs[:, a], dofs[:, b]
                keep = (gi >= 0) & (gj >= 0) & (gi <= gj)
                if not np.any(keep):
                    continue
                gi, gj, vals = gi[keep], gj[keep], mats[keep, a, b]
                if np.any(gj - gi > u):
                    raise ValueError("a block exceeds the band width")
                np.add.at(ab, (u + gi - gj, gj), vals)
    return ab
