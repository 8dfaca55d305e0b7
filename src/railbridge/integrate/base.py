"""The contract every time integrator fulfils.

An integrator advances the linear system ``M a + C v + K u = F(t)`` from an initial state
over ``n_steps`` steps of ``dt`` and records observed quantities (``H u`` and ``H a`` for a
sparse observation matrix ``H``) at every step.  It knows nothing about bridges: the load is
a set of point forces travelling along a Hermite line (:mod:`railbridge.fe.shape`), which
covers moving axle loads on a deck or on a rail.

Integrators are small frozen dataclasses holding their parameters; they are created by name
through :func:`railbridge.integrate.make_integrator`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from .banded import band_rows

__all__ = [
    "LinearSystem",
    "MovingForces",
    "Observation",
    "State",
    "History",
    "Integrator",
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
    def rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M, C, K)`` in the flat row layout the compiled kernels take
        (:func:`~railbridge.integrate.banded.band_rows`), built once per system."""
        return band_rows(self.mass), band_rows(self.damping), band_rows(self.stiffness)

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
        [m/s].
    """

    line_x: np.ndarray
    line_dofs: np.ndarray
    pos0: np.ndarray
    values: np.ndarray
    speed: float

    def __post_init__(self):
        object.__setattr__(self, "line_x", _as_f64(self.line_x))
        object.__setattr__(self, "line_dofs", np.ascontiguousarray(self.line_dofs, dtype=np.int64))
        object.__setattr__(self, "pos0", _as_f64(self.pos0))
        object.__setattr__(self, "values", _as_f64(self.values))
        object.__setattr__(self, "speed", float(self.speed))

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
    """

    t: np.ndarray
    displacement: np.ndarray
    acceleration: np.ndarray
    final: State
    integrator: str


@dataclass(frozen=True)
class Integrator:
    """Base class: subclasses are frozen dataclasses whose fields are the scheme's parameters.

    Subclasses set ``name`` and implement :meth:`integrate`; conditionally stable schemes
    override :meth:`critical_omega_dt`.
    """

    name: ClassVar[str] = ""

    def integrate(
        self,
        system: LinearSystem,
        forces: MovingForces,
        state0: State,
        dt: float,
        n_steps: int,
        observation: Observation,
    ) -> History:  # pragma: no cover - abstract
        raise NotImplementedError

    def critical_omega_dt(self, zeta: float = 0.0) -> float:
        """Largest stable ``omega * dt`` for a mode of damping ratio ``zeta``; inf if none."""
        return math.inf

    def critical_step(self, omega_max: float, zeta: float = 0.0) -> float:
        """Largest stable time step [s] for a system whose highest circular frequency is
        ``omega_max`` [rad/s] with damping ratio ``zeta`` in that mode."""
        if omega_max <= 0.0:
            return math.inf
        return self.critical_omega_dt(zeta) / omega_max
