"""What a scheme does to a mode: amplification matrix, spectral radius, numerical damping.

:func:`amplification_matrix` drives a scheme's *real* ``integrate`` (hence its compiled
kernel) one step on a 1-DOF system, so the spectral properties tested are those of the code
that runs, not of a separate textbook formula.  numba is imported by the first integration,
not by this module.
"""

from __future__ import annotations

import math

import numpy as np

from .base import LinearSystem, MovingForces, Observation, State
from .scheme import Integrator

__all__ = ["unit_sdof", "amplification_matrix", "spectral_radius", "spectral_properties"]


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


def spectral_properties(integrator: Integrator, dt_over_T: float, zeta: float = 0.0) -> dict:
    """Spectral radius, numerical damping and period elongation of one scheme.

    Parameters
    ----------
    integrator : Integrator
    dt_over_T : float
        Time step over the mode's period (``omega dt = 2 pi dt_over_T``).
    zeta : float
        Physical damping ratio of the mode.

    Returns
    -------
    dict
        ``rho``: spectral radius of the amplification matrix (max |eigenvalue|);
        ``xi``: numerical damping ratio ``-ln(rho_p) / Omega`` of the principal pair
        ``rho_p exp(+-i Omega)`` (it includes ``zeta`` when ``zeta > 0``);
        ``period_elongation``: ``omega dt / Omega - 1`` as a fraction (not percent).
        ``xi`` and ``period_elongation`` are NaN when no eigenvalues are complex (the
        principal roots are real: the mode is not oscillating in the discrete solution).
    """
    omega_dt = 2.0 * math.pi * float(dt_over_T)
    lam = np.linalg.eigvals(amplification_matrix(integrator, omega_dt, zeta))
    rho = float(np.max(np.abs(lam)))
    # a pair is complex if its imaginary part is not rounding noise
    cplx = [z for z in lam if z.imag > 1e-12 * max(abs(z), 1e-300)]
    if not cplx:
        return {"rho": rho, "xi": math.nan, "period_elongation": math.nan}
    z = max(cplx, key=abs)
    big_omega = math.atan2(z.imag, z.real)
    return {
        "rho": rho,
        "xi": -math.log(abs(z)) / big_omega,
        "period_elongation": omega_dt / big_omega - 1.0,
    }
