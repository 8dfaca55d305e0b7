"""Element matrices (local, vectorised over elements).

Beam DOF order per element: ``(w_i, theta_i, w_j, theta_j)`` with ``theta = dw/dx`` and ``w``
positive downward (the sign does not enter the symmetric matrices).
"""

from __future__ import annotations

import numpy as np

__all__ = ["beam_stiffness", "beam_consistent_mass", "beam_shape_functions"]


def beam_stiffness(EI: float, h: np.ndarray) -> np.ndarray:
    """Euler-Bernoulli bending stiffness matrices.

    Parameters
    ----------
    EI : float or float64 (n_el, 1, 1)
        Flexural stiffness [N m^2], of all elements or of each.
    h : float64 (n_el,)
        Element lengths [m].

    Returns
    -------
    float64 (n_el, 4, 4)
    """
    h = np.asarray(h, dtype=float)[:, None, None]
    k = np.array(
        [[12.0, 6.0, -12.0, 6.0], [6.0, 4.0, -6.0, 2.0], [-12.0, -6.0, 12.0, -6.0], [6.0, 2.0, -6.0, 4.0]]
    )
    # powers of h that make every entry dimensionally consistent: rows/cols of rotations carry h
    p = np.array([[3, 2, 3, 2], [2, 1, 2, 1], [3, 2, 3, 2], [2, 1, 2, 1]])
    return EI * k / h**p


def beam_consistent_mass(m: float, h: np.ndarray) -> np.ndarray:
    """Consistent (cubic Hermite) mass matrices.

    Parameters
    ----------
    m : float or float64 (n_el, 1, 1)
        Mass per unit length [kg/m], of all elements or of each.
    h : float64 (n_el,)
        Element lengths [m].

    Returns
    -------
    float64 (n_el, 4, 4)
    """
    h = np.asarray(h, dtype=float)[:, None, None]
    c = np.array(
        [[156.0, 22.0, 54.0, -13.0], [22.0, 4.0, 13.0, -3.0], [54.0, 13.0, 156.0, -22.0], [-13.0, -3.0, -22.0, 4.0]]
    )
    p = np.array([[0, 1, 0, 1], [1, 2, 1, 2], [0, 1, 0, 1], [1, 2, 1, 2]])
    return m * h / 420.0 * c * h**p


def beam_shape_functions(xi: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Hermite functions (N1..N4) at local coordinates ``xi`` in [0, 1], shape (..., 4)."""
    xi = np.asarray(xi, dtype=float)
    h = np.broadcast_to(h, xi.shape)
    x2, x3 = xi * xi, xi * xi * xi
    return np.stack([1 - 3 * x2 + 2 * x3, h * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, h * (x3 - x2)], axis=-1)
