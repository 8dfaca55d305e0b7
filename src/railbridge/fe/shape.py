"""Hermite interpolation on a line of Euler-Bernoulli beam elements.

A *Hermite line* is a chain of beam elements along x with a transverse displacement ``w``
and a rotation ``theta = dw/dx`` at every node.  It is described by two arrays:

``line_x`` : float64 (n_nodes,)
    Node coordinates along the line [m], strictly increasing.
``line_dofs`` : int64 (n_nodes, 2)
    Global DOF numbers of ``(w, theta)`` at each node; ``-1`` where the DOF is fixed
    (e.g. ``w`` at a rigid support).

Sign convention (the project's, see the README): x along the track in the direction of
travel, ``w`` positive downward, forces positive downward.

These functions are used to apply moving point forces consistently (the work-equivalent
nodal forces of a point force are the shape functions evaluated at its position) and to
observe the response at arbitrary points.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["hermite", "locate", "add_moving_forces", "add_moving_torques", "observation_matrix", "compact_line"]


@nb.njit(cache=True, inline="always")
def hermite(xi: float, h: float):
    """Cubic Hermite shape functions of a beam element.

    Parameters
    ----------
    xi : float
        Local coordinate in [0, 1].
    h : float
        Element length [m].

    Returns
    -------
    tuple of 4 floats
        ``(N1, N2, N3, N4)`` multiplying ``(w_i, theta_i, w_j, theta_j)``.
    """
    xi2 = xi * xi
    xi3 = xi2 * xi
    return (
        1.0 - 3.0 * xi2 + 2.0 * xi3,
        h * (xi - 2.0 * xi2 + xi3),
        3.0 * xi2 - 2.0 * xi3,
        h * (xi3 - xi2),
    )


@nb.njit(cache=True)
def locate(line_x: np.ndarray, s: float) -> int:
    """Index ``e`` of the element ``[line_x[e], line_x[e+1]]`` containing ``s``.

    Returns ``-1`` when ``s`` lies outside the line.  The last node belongs to the last
    element.
    """
    n = line_x.size
    if s < line_x[0] or s > line_x[n - 1]:
        return -1
    e = np.searchsorted(line_x, s, side="right") - 1
    if e >= n - 1:
        e = n - 2
    return e


@nb.njit(cache=True)
def add_moving_forces(t, line_x, line_dofs, pos0, values, speed, out):
    """Add the consistent nodal forces of point forces travelling along a Hermite line.

    Force ``k`` is at ``s_k = pos0[k] + speed * t``; forces off the line contribute nothing
    (an axle not yet on, or already off, the structure).

    Parameters
    ----------
    t : float
        Time [s].
    line_x, line_dofs : ndarray
        The Hermite line (see module docstring).
    pos0 : float64 (n_forces,)
        Positions at ``t = 0`` [m].
    values : float64 (n_forces,)
        Force magnitudes [N], positive downward.
    speed : float
        Common speed [m/s].
    out : float64 (n_dof,)
        Global load vector, added to in place.
    """
    for k in range(pos0.size):
        s = pos0[k] + speed * t
        e = locate(line_x, s)
        if e < 0:
            continue
        h = line_x[e + 1] - line_x[e]
        n1, n2, n3, n4 = hermite((s - line_x[e]) / h, h)
        p = values[k]
        d = line_dofs[e, 0]
        if d >= 0:
            out[d] += p * n1
        d = line_dofs[e, 1]
        if d >= 0:
            out[d] += p * n2
        d = line_dofs[e + 1, 0]
        if d >= 0:
            out[d] += p * n3
        d = line_dofs[e + 1, 1]
        if d >= 0:
            out[d] += p * n4


@nb.njit(cache=True)
def add_moving_torques(t, line_x, twist_dofs, y, pos0, values, speed, out):
    """Add the consistent nodal torques of point forces travelling along a line at ``y`` [m]
    off the axis of a deck with torsion: force ``p`` at ``s`` on element ``e`` adds ``p y
    (1 - xi)`` and ``p y xi`` to the twist DOFs of its nodes (the linear torsion element's
    shape functions; the work of ``p`` on ``w + y phi``).  With :func:`add_moving_forces` on
    the same positions, the consistent load of an eccentric point force.

    Parameters
    ----------
    t, line_x, pos0, values, speed, out
        As :func:`add_moving_forces`.
    twist_dofs : int64 (n_nodes,)
        The twist DOF of each node, -1 where held (a fork).
    y : float
        Lateral position of the line [m].
    """
    for k in range(pos0.size):
        s = pos0[k] + speed * t
        e = locate(line_x, s)
        if e < 0:
            continue
        h = line_x[e + 1] - line_x[e]
        xi = (s - line_x[e]) / h
        py = values[k] * y
        d = twist_dofs[e]
        if d >= 0:
            out[d] += py * (1.0 - xi)
        d = twist_dofs[e + 1]
        if d >= 0:
            out[d] += py * xi


def observation_matrix(line_x: np.ndarray, line_dofs: np.ndarray, x: np.ndarray):
    """Weights that interpolate ``w`` at fixed points of a Hermite line.

    Parameters
    ----------
    line_x, line_dofs : ndarray
        The Hermite line.
    x : float64 (n_points,)
        Observation points [m], inside the line.

    Returns
    -------
    idx : int64 (n_points, 4)
        Global DOF numbers (0 where the weight is 0 because the DOF is fixed).
    weights : float64 (n_points, 4)
        ``w(x_k) = sum_j weights[k, j] * u[idx[k, j]]``.
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    idx = np.zeros((x.size, 4), dtype=np.int64)
    wts = np.zeros((x.size, 4))
    # compiled: influence lines observe thousands of points (a Python loop was 2.5 ms each)
    k = _observation_weights(np.asarray(line_x, dtype=float), np.asarray(line_dofs), x, idx, wts)
    if k >= 0:
        raise ValueError(f"point x = {x[k]} m is outside the line [{line_x[0]}, {line_x[-1]}] m")
    return idx, wts


@nb.njit(cache=True)
def _observation_weights(line_x, line_dofs, x, idx, wts) -> int:
    """:func:`observation_matrix`'s rows into ``idx`` and ``wts`` (zeroed); returns the
    index of the first point outside the line, or -1."""
    for k in range(x.size):
        s = x[k]
        e = locate(line_x, s)
        if e < 0:
            return k
        h = line_x[e + 1] - line_x[e]
        n = hermite((s - line_x[e]) / h, h)
        dofs = (line_dofs[e, 0], line_dofs[e, 1], line_dofs[e + 1, 0], line_dofs[e + 1, 1])
        for j in range(4):
            if dofs[j] >= 0:
                idx[k, j] = dofs[j]
                wts[k, j] = n[j]
    return -1


def compact_line(line_x: np.ndarray, cubics: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A Hermite line's nodes and per-element cubics without its zero-length elements.

    A chain of decks has two nodes at a deck joint without a gap (the two deck ends,
    :mod:`railbridge.fe.joints`): the element between them has zero length and is never
    located (a position belongs to the element on its right), but a kernel that walks the
    elements in turn would divide by its length.  Dropping it and the second node leaves each
    deck's elements with their own cubics, the same positions on the same elements.

    Parameters
    ----------
    line_x : float64 (n_nodes,)
    cubics : float64 (n_nodes - 1, ...)
        Per-element data (e.g. :func:`railbridge.modal.basis.hermite_cubics`).

    Returns
    -------
    line_x, cubics
        The same arrays when the line has no zero-length element.
    """
    keep = np.diff(line_x) > 0.0
    if keep.all():
        return line_x, cubics
    x = np.concatenate([line_x[:1], line_x[1:][keep]])
    return np.ascontiguousarray(x), np.ascontiguousarray(cubics[keep])
