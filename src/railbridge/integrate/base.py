"""What a time integration works on and returns: the data of the integrator contract.

An integrator (:class:`railbridge.integrate.scheme.Integrator`) advances the linear system
``M a + C v + K u = F(t)`` (:class:`LinearSystem`) from an initial :class:`State` over
``n_steps`` steps of ``dt`` and records observed quantities (``H u`` and ``H a`` for a sparse
:class:`Observation` ``H``, and optionally the :class:`StateObservation` rows of the section
forces) at every step into a :class:`History`.  It knows nothing about bridges: the load is a
set of point forces travelling along a Hermite line (:class:`MovingForces`,
:mod:`railbridge.fe.shape`), which covers moving axle loads on a deck or on a rail.

These types are kept apart from the schemes so that the driver (:mod:`._common`) and the
schemes (:mod:`.scheme`) both build on them without importing each other.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "LinearSystem",
    "MovingForces",
    "Observation",
    "StateObservation",
    "State",
    "History",
]


def _as_f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


@dataclass(frozen=True)
class LinearSystem:
    """Constant symmetric matrices in upper band storage (see :mod:`.banded`).

    Attributes
    ----------
    mass, damping, stiffness : float64 (u + 1, n)
        ``M`` [kg], ``C`` [N s/m], ``K`` [N/m] (generalised units for rotational DOFs), all
        with the same half-bandwidth ``u``.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray

    def __post_init__(self):
        for name in ("mass", "damping", "stiffness"):
            object.__setattr__(self, name, _as_f64(getattr(self, name)))
        if not (self.mass.shape == self.damping.shape == self.stiffness.shape):
            raise ValueError("M, C and K must have the same band shape")

    @property
    def n_dof(self) -> int:
        return self.mass.shape[1]

    @functools.cached_property
    def csr(self) -> tuple[np.ndarray, ...]:
        """``(indptr, indices, M, C, K)``: the three matrices in CSR form on their common
        non-zero pattern, the layout of the batched kernels
        (:func:`~railbridge.integrate.banded.band_csr`), built once per system."""
        from .banded import band_csr  # numba and scipy: not needed to describe a system

        return band_csr(self.mass, self.damping, self.stiffness)

    @property
    def bandwidth(self) -> int:
        """Half-bandwidth ``u`` (number of super-diagonals)."""
        return self.mass.shape[0] - 1


@dataclass(frozen=True)
class MovingForces:
    """Point forces moving at a common speed along a Hermite line.

    Attributes
    ----------
    line_x : float64 (n_nodes,)
        Node coordinates of the line [m], increasing.
    line_dofs : int64 (n_nodes, 2)
        Global DOFs of (w, theta) per node, -1 where fixed.
    pos0 : float64 (n_forces,)
        Position of each force at t = 0 [m].
    values : float64 (n_forces,)
        Force magnitudes [N], positive downward.
    speed : float
        [m/s] at t = 0.
    acceleration : float
        Constant acceleration [m/s^2] (negative: braking, to a stop); the forces are at
        ``pos0 + D(t)`` (:mod:`railbridge.fe.travel`).
    twist_dofs : int64 (n_nodes,)
        A line at ``eccentricity`` off the axis of a deck with torsion: the twist DOF of each
        node (-1 where held), which the forces load with their torques
        (:func:`~railbridge.fe.shape.add_moving_torques`); empty (the default): no torques.
    eccentricity : float
        The line's lateral position y [m] (read with ``twist_dofs`` only).
    """

    line_x: np.ndarray
    line_dofs: np.ndarray
    pos0: np.ndarray
    values: np.ndarray
    speed: float
    acceleration: float = 0.0
    twist_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    eccentricity: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "line_x", _as_f64(self.line_x))
        object.__setattr__(self, "line_dofs", np.ascontiguousarray(self.line_dofs, dtype=np.int64))
        object.__setattr__(self, "twist_dofs", np.ascontiguousarray(self.twist_dofs, dtype=np.int64))
        object.__setattr__(self, "eccentricity", float(self.eccentricity))
        object.__setattr__(self, "pos0", _as_f64(self.pos0))
        object.__setattr__(self, "values", _as_f64(self.values))
        object.__setattr__(self, "speed", float(self.speed))
        object.__setattr__(self, "acceleration", float(self.acceleration))

    @classmethod
    def none(cls, n_dof: int) -> "MovingForces":
        """No load at all (free vibration); ``n_dof`` is unused but documents intent."""
        return cls(np.array([0.0, 1.0]), -np.ones((2, 2), dtype=np.int64), np.zeros(0), np.zeros(0), 0.0)


@dataclass(frozen=True)
class Observation:
    """Linear observation ``y = H x`` with at most four non-zeros per row.

    Attributes
    ----------
    idx : int64 (n_obs, 4)
        DOF numbers.
    weights : float64 (n_obs, 4)
        Weights (0 for unused entries).
    """

    idx: np.ndarray
    weights: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "idx", np.ascontiguousarray(self.idx, dtype=np.int64))
        object.__setattr__(self, "weights", _as_f64(self.weights))

    @classmethod
    def of_dofs(cls, dofs) -> "Observation":
        """Observe single DOFs directly."""
        dofs = np.atleast_1d(np.asarray(dofs, dtype=np.int64))
        idx = np.zeros((dofs.size, 4), dtype=np.int64)
        w = np.zeros((dofs.size, 4))
        idx[:, 0] = dofs
        w[:, 0] = 1.0
        return cls(idx, w)

    @property
    def n_obs(self) -> int:
        return self.idx.shape[0]


@dataclass(frozen=True)
class StateObservation:
    """Linear functionals of the whole state, ``y = Wu u + Wv v + Wa a``, with a few DOFs per
    row (the section forces of a deck element: its end forces need its displacement, velocity
    and acceleration, and under a track those of the track DOFs that load it).

    Attributes
    ----------
    idx : int64 (n, k)
        DOF numbers.
    weights : float64 (n, 3, k)
        Weights on u, v and a (0 for unused entries).
    """

    idx: np.ndarray
    weights: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "idx", np.ascontiguousarray(self.idx, dtype=np.int64))
        object.__setattr__(self, "weights", _as_f64(self.weights))
        if self.idx.ndim != 2 or self.weights.shape != (self.idx.shape[0], 3, self.idx.shape[1]):
            raise ValueError(f"StateObservation needs idx (n, k) and weights (n, 3, k); got {self.idx.shape}, "
                             f"{self.weights.shape}")

    @classmethod
    def none(cls) -> "StateObservation":
        return cls(np.zeros((0, 4), dtype=np.int64), np.zeros((0, 3, 4)))

    @classmethod
    def of_velocities(cls, dofs) -> "StateObservation":
        """The velocities of single DOFs."""
        dofs = np.atleast_1d(np.asarray(dofs, dtype=np.int64))
        idx = np.zeros((dofs.size, 4), dtype=np.int64)
        w = np.zeros((dofs.size, 3, 4))
        idx[:, 0] = dofs
        w[:, 1, 0] = 1.0
        return cls(idx, w)

    @classmethod
    def stack(cls, *parts: "StateObservation") -> "StateObservation":
        """The rows of ``parts`` in turn, padded to the widest (zero weights on DOF 0)."""
        k = max(p.idx.shape[1] for p in parts)
        idx = [np.pad(p.idx, ((0, 0), (0, k - p.idx.shape[1]))) for p in parts]
        w = [np.pad(p.weights, ((0, 0), (0, 0), (0, k - p.idx.shape[1]))) for p in parts]
        return cls(np.vstack(idx), np.concatenate(w))

    @property
    def n(self) -> int:
        return self.idx.shape[0]


@dataclass(frozen=True)
class State:
    """Displacement, velocity and acceleration vectors, float64 (n_dof,) each."""

    u: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def __post_init__(self):
        for name in ("u", "v", "a"):
            object.__setattr__(self, name, _as_f64(getattr(self, name)))

    @classmethod
    def at_rest(cls, n_dof: int) -> "State":
        z = np.zeros(n_dof)
        return cls(z, z.copy(), z.copy())


@dataclass(frozen=True)
class History:
    """What an integration returns.

    Attributes
    ----------
    t : float64 (n_steps + 1,)
        Times [s], starting at 0.
    displacement, acceleration : float64 (n_steps + 1, n_obs)
        Observed ``H u`` [m] and ``H a`` [m/s^2] at every step.
    final : State
        State after the last step.
    integrator : str
        Name of the scheme.
    sections : float64 (n_steps + 1, n_sec) or None
        The rows of a :class:`StateObservation` at every step (the elastic, damping and
        inertia share of the section forces, :mod:`railbridge.fe.section_forces`), when one
        was given.
    """

    t: np.ndarray
    displacement: np.ndarray
    acceleration: np.ndarray
    final: State
    integrator: str
    sections: np.ndarray | None = None
