"""Wrapper logic shared by every integrator: validation, set-up, results, amplification.

Each scheme's ``integrate`` is a thin facade: :func:`prepare` checks the inputs and builds
the flat arrays the compiled kernel works on, :func:`effective_factor` combines and factors
the effective matrix once, the kernel runs all steps, and :meth:`Run.history` packs the
result.  The kernels record observations with :func:`observe`.

:func:`amplification_matrix` drives a scheme's *real* ``integrate`` (hence its compiled
kernel) one step on a 1-DOF system, so the spectral properties tested are those of the code
that runs, not of a separate textbook formula.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from .banded import factor
from .base import History, Integrator, LinearSystem, MovingForces, Observation, State

__all__ = [
    "observe",
    "Run",
    "prepare",
    "effective_factor",
    "amplification_matrix",
    "spectral_radius",
    "unit_sdof",
]


@nb.njit(cache=True)
def observe(idx, weights, x, out, row):
    """``out[row, :] = H x`` for the sparse observation ``H`` given by (idx, weights)."""
    for i in range(idx.shape[0]):
        s = 0.0
        for j in range(idx.shape[1]):
            s += weights[i, j] * x[idx[i, j]]
        out[row, i] = s


@dataclass(frozen=True)
class Run:
    """Validated, kernel-ready arrays of one integration.

    The state vectors ``u``, ``v``, ``a`` are private copies of the initial state that the
    kernel overwrites in place with the final state; ``displacement`` and ``acceleration``
    (float64 (n_steps + 1, n_obs)) are filled by the kernel.
    """

    dt: float
    n_steps: int
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    line_x: np.ndarray
    line_dofs: np.ndarray
    pos0: np.ndarray
    values: np.ndarray
    speed: float
    obs_idx: np.ndarray
    obs_w: np.ndarray
    displacement: np.ndarray
    acceleration: np.ndarray

    def forces_args(self) -> tuple:
        """The load arguments of :func:`railbridge.fe.shape.add_moving_forces`."""
        return (self.line_x, self.line_dofs, self.pos0, self.values, self.speed)

    def history(self, name: str) -> History:
        """The result, once the kernel has run."""
        t = np.arange(self.n_steps + 1, dtype=np.float64) * self.dt
        final = State(self.u.copy(), self.v.copy(), self.a.copy())
        return History(t, self.displacement, self.acceleration, final, name)


def prepare(
    system: LinearSystem,
    forces: MovingForces,
    state0: State,
    dt: float,
    n_steps: int,
    observation: Observation,
) -> Run:
    """Validate the inputs of ``integrate`` and allocate the kernel's arrays.

    Indices are checked here because the kernels are compiled without bounds checking: a
    DOF number out of range would silently read or write foreign memory.

    Raises
    ------
    ValueError
        For ``dt <= 0`` (or not finite), ``n_steps < 0``, or arrays inconsistent with the
        system size.
    """
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"time step dt must be positive and finite, got {dt!r} s")
    if int(n_steps) != n_steps or n_steps < 0:
        raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
    n_steps = int(n_steps)
    n = system.n_dof
    for name in ("u", "v", "a"):
        vec = getattr(state0, name)
        if vec.shape != (n,):
            raise ValueError(f"initial state {name} has shape {vec.shape}, expected ({n},)")
    nodes = forces.line_x.shape
    if len(nodes) != 1 or nodes[0] < 2 or forces.line_dofs.shape != (nodes[0], 2):
        raise ValueError(
            f"Hermite line needs line_x (n_nodes >= 2,) and line_dofs (n_nodes, 2); got "
            f"{forces.line_x.shape} and {forces.line_dofs.shape}"
        )
    if forces.line_dofs.max() >= n:
        raise ValueError(f"line_dofs refers to DOF {forces.line_dofs.max()} of a {n}-DOF system")
    if forces.pos0.shape != forces.values.shape or forces.pos0.ndim != 1:
        raise ValueError("pos0 and values must be 1-D arrays of the same length")
    idx, w = observation.idx, observation.weights
    if idx.ndim != 2 or idx.shape != w.shape:
        raise ValueError(
            f"observation idx {idx.shape} and weights {w.shape} must both be (n_obs, k)"
        )
    if idx.size and (idx.min() < 0 or idx.max() >= n):
        raise ValueError(f"observation refers to DOFs outside 0..{n - 1}")
    n_obs = idx.shape[0]
    return Run(
        dt=dt,
        n_steps=n_steps,
        u=state0.u.copy(),
        v=state0.v.copy(),
        a=state0.a.copy(),
        line_x=forces.line_x,
        line_dofs=forces.line_dofs,
        pos0=forces.pos0,
        values=forces.values,
        speed=forces.speed,
        obs_idx=idx,
        obs_w=w,
        displacement=np.empty((n_steps + 1, n_obs)),
        acceleration=np.empty((n_steps + 1, n_obs)),
    )


def effective_factor(system: LinearSystem, cm: float, cc: float, ck: float, scheme: str):
    """Cholesky factor of ``cm M + cc C + ck K`` (band storage), computed once per run.

    Raises
    ------
    numpy.linalg.LinAlgError
        If that matrix is not positive definite, with a hint at the usual causes.
    """
    ab = cm * system.mass + cc * system.damping + ck * system.stiffness
    try:
        return factor(ab)
    except np.linalg.LinAlgError as exc:
        raise np.linalg.LinAlgError(
            f"{scheme}: effective matrix {cm:.3g} M + {cc:.3g} C + {ck:.3g} K is not positive "
            "definite (a mechanism, or DOFs without mass under an explicit scheme)"
        ) from exc


def unit_sdof(zeta: float = 0.0) -> LinearSystem:
    """1-DOF system with ``M = 1``, ``K = 1`` (omega = 1 rad/s) and ``C = 2 zeta``."""
    one = np.ones((1, 1))
    return LinearSystem(one, 2.0 * zeta * one, one.copy())


def amplification_matrix(integrator: Integrator, omega_dt: float, zeta: float = 0.0) -> np.ndarray:
    """Amplification matrix ``A`` of one step, ``(u, v, a)_1 = A (u, v, a)_0``, free vibration.

    Obtained by running ``integrator.integrate`` one step on :func:`unit_sdof` with
    ``dt = omega_dt`` from each unit state; the acceleration is taken as given, *not*
    recomputed from equilibrium, so ``A`` is the full 3 x 3 map the kernel applies.

    Parameters
    ----------
    integrator : Integrator
    omega_dt : float
        Non-dimensional step ``omega * dt`` [rad].
    zeta : float
        Physical damping ratio.

    Returns
    -------
    float64 (3, 3)
        Column ``j`` is the state after one step from unit vector ``j``; rows/columns are
        ``(u [m], v [m/s], a [m/s^2])`` with ``omega = 1 rad/s``.
    """
    system = unit_sdof(zeta)
    forces = MovingForces.none(1)
    obs = Observation.of_dofs([0])
    amp = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1.0
        h = integrator.integrate(system, forces, State(e[:1], e[1:2], e[2:]), omega_dt, 1, obs)
        amp[:, j] = (h.final.u[0], h.final.v[0], h.final.a[0])
    return amp


def spectral_radius(integrator: Integrator, omega_dt: float, zeta: float = 0.0) -> float:
    """Largest eigenvalue modulus of :func:`amplification_matrix`."""
    amp = amplification_matrix(integrator, omega_dt, zeta)
    return float(np.max(np.abs(np.linalg.eigvals(amp))))
