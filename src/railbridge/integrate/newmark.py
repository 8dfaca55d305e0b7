"""The generalized-alpha family: Newmark, HHT-alpha, generalized-alpha, central difference.

All four are one compiled kernel in *acceleration form* (Chung & Hulbert 1993 notation).
With the predictors ``u~ = u0 + dt v0 + (1/2 - beta) dt^2 a0`` and
``v~ = v0 + (1 - gamma) dt a0``, each step solves::

    [(1 - am) M + (1 - af) gamma dt C + (1 - af) beta dt^2 K] a1
        = (1 - af) F1 + af F0 - am M a0 - C[(1 - af) v~ + af v0] - K[(1 - af) u~ + af u0]

and corrects ``u1 = u~ + beta dt^2 a1``, ``v1 = v~ + gamma dt a1``.  Acceleration form is
chosen because it stays well posed for ``beta = 0`` (the explicit central difference is the
same code, with effective matrix ``M + dt/2 C``) and because it avoids the cancellation of
``(u1 - u0) / dt^2`` that the displacement form suffers for small steps.

Sign convention of HHT's alpha: alpha in [-1/3, 0], ``af = -alpha`` (Hilber, Hughes & Taylor
1977; the convention of /work/shared/reference/integrators.md).  Some codes (e.g. OpenSees)
use ``alpha_HHT = 1 + alpha`` instead.

Loads are evaluated inside the kernel with :func:`railbridge.fe.shape.add_moving_forces`;
``F0`` is carried over from the previous step, so a step costs one load evaluation.

:func:`~railbridge.integrate._kernels.alpha_kernel_many` is the same step for a
lane-interleaved batch of members (``Integrator.integrate_many``): element-wise updates are
the same expressions, the banded products and the solve are the batched ones of
:mod:`.banded`.  It is a numba kernel in its own module, imported when a run starts, so that
building a scheme to validate a case file does not import numba.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

from ..errors import CaseError
from .scheme import Integrator, Stage

__all__ = ["AlphaCoefficients", "Newmark", "HHTAlpha", "GeneralizedAlpha", "CentralDifference"]


class AlphaCoefficients(NamedTuple):
    """Parameters of the generalized-alpha kernel (all dimensionless)."""

    beta: float
    gamma: float
    alpha_m: float
    alpha_f: float


@dataclass(frozen=True)
class _AlphaFamily(Integrator):
    """The schemes that reduce to the generalized-alpha kernel: one stage, unknown ``a1``,
    effective matrix ``(1 - alpha_m) M + (1 - alpha_f) (gamma dt C + beta dt^2 K)``."""

    kernel_family: ClassVar[str] = "alpha"

    def coefficients(self) -> AlphaCoefficients:  # pragma: no cover - abstract
        raise NotImplementedError

    def stages(self, dt: float) -> tuple[Stage, ...]:
        beta, gamma, am, af = self.coefficients()
        return (Stage(1.0 - am, (1.0 - af) * gamma * dt, (1.0 - af) * beta * dt * dt),)

    def kernel_parameters(self, dt: float) -> tuple[float, ...]:
        beta, gamma, am, af = self.coefficients()
        return (beta, gamma, am, af, dt)


def _newmark_critical(beta: float, gamma: float, zeta: float) -> float:
    """Exact stability limit of Newmark's method for a mode with viscous damping ``zeta``.

    Hughes, *The Finite Element Method* (1987), sec. 9.1:
    ``Omega_crit = [zeta (gamma - 1/2) + sqrt(gamma/2 - beta + zeta^2 (gamma - 1/2)^2)]
    / (gamma/2 - beta)``; infinite when ``2 beta >= gamma``.
    """
    d = 0.5 * gamma - beta
    if d <= 0.0:
        return math.inf
    g = gamma - 0.5
    return (zeta * g + math.sqrt(d + (zeta * g) ** 2)) / d


@dataclass(frozen=True)
class Newmark(_AlphaFamily):
    """Newmark's method (1959), equilibrium at ``t1``.

    Parameters
    ----------
    beta : float
        ``>= 0``; 1/4 = average acceleration (trapezoidal), 1/6 = linear acceleration.
    gamma : float
        ``>= 1/2``; ``gamma > 1/2`` adds numerical damping but makes the scheme first order.

    Notes
    -----
    Unconditionally stable for ``2 beta >= gamma >= 1/2``; otherwise stable for
    ``omega dt <= 1/sqrt(gamma/2 - beta)`` (undamped).  :meth:`critical_omega_dt` uses the
    exact damped limit (Hughes 1987), which equals the undamped one for ``gamma = 1/2`` and
    is larger for ``gamma > 1/2``.
    """

    name: ClassVar[str] = "newmark"
    beta: float = 0.25
    gamma: float = 0.5

    def __post_init__(self):
        object.__setattr__(self, "beta", float(self.beta))
        object.__setattr__(self, "gamma", float(self.gamma))
        if not self.gamma >= 0.5 or not math.isfinite(self.gamma):
            raise CaseError(
                f"Newmark gamma must be >= 1/2 (gamma < 1/2 is unstable: negative numerical "
                f"damping), got {self.gamma}",
                key="analysis.gamma",
            )
        if not self.beta >= 0.0 or not math.isfinite(self.beta):
            raise CaseError(f"Newmark beta must be >= 0, got {self.beta}", key="analysis.beta")

    def coefficients(self) -> AlphaCoefficients:
        return AlphaCoefficients(self.beta, self.gamma, 0.0, 0.0)

    def critical_omega_dt(self, zeta: float = 0.0) -> float:
        """Largest stable ``omega dt`` for a mode of damping ratio ``zeta``; inf if none."""
        return _newmark_critical(self.beta, self.gamma, zeta)


@dataclass(frozen=True)
class HHTAlpha(_AlphaFamily):
    """Hilber-Hughes-Taylor alpha method (1977).

    ``M a1 + (1+alpha)(C v1 + K u1) - alpha (C v0 + K u0) = (1+alpha) F1 - alpha F0`` with
    ``beta = (1 - alpha)^2 / 4``, ``gamma = (1 - 2 alpha) / 2``; unconditionally stable,
    second order, ``rho_inf = (1 + alpha) / (1 - alpha)``.

    Parameters
    ----------
    alpha : float
        In ``[-1/3, 0]`` (this sign convention: 0 is the trapezoidal rule, more negative is
        more dissipative).  Codes that use ``1 + alpha`` instead (OpenSees) differ.
    """

    name: ClassVar[str] = "hht-alpha"
    alpha: float = -0.05

    def __post_init__(self):
        object.__setattr__(self, "alpha", float(self.alpha))
        # small slack so that alpha = -1/3 typed as -0.3333333333 is accepted
        if not (-1.0 / 3.0 - 1e-9 <= self.alpha <= 0.0):
            raise CaseError(
                f"HHT alpha must lie in [-1/3, 0] (convention: alpha <= 0), got {self.alpha}",
                key="analysis.alpha",
            )

    def coefficients(self) -> AlphaCoefficients:
        al = self.alpha
        return AlphaCoefficients(0.25 * (1.0 - al) ** 2, 0.5 - al, 0.0, -al)


@dataclass(frozen=True)
class GeneralizedAlpha(_AlphaFamily):
    """Generalized-alpha method (Chung & Hulbert 1993), optimal parameters for ``rho_inf``.

    ``alpha_m = (2 rho_inf - 1)/(rho_inf + 1)``, ``alpha_f = rho_inf/(rho_inf + 1)``,
    ``gamma = 1/2 - alpha_m + alpha_f``, ``beta = (1 - alpha_m + alpha_f)^2 / 4``;
    unconditionally stable, second order.

    Parameters
    ----------
    rho_inf : float
        Spectral radius at infinite ``omega dt``, in ``[0, 1]`` (1: no numerical damping).
    """

    name: ClassVar[str] = "generalized-alpha"
    rho_inf: float = 0.8

    def __post_init__(self):
        object.__setattr__(self, "rho_inf", float(self.rho_inf))
        if not (0.0 <= self.rho_inf <= 1.0):
            raise CaseError(
                f"generalized-alpha rho_inf must lie in [0, 1], got {self.rho_inf}",
                key="analysis.rho_inf",
            )

    def coefficients(self) -> AlphaCoefficients:
        r = self.rho_inf
        am = (2.0 * r - 1.0) / (r + 1.0)
        af = r / (r + 1.0)
        return AlphaCoefficients(0.25 * (1.0 - am + af) ** 2, 0.5 - am + af, am, af)


@dataclass(frozen=True)
class CentralDifference(_AlphaFamily):
    """Explicit central difference: Newmark ``beta = 0``, ``gamma = 1/2``.

    The effective matrix is ``M + dt/2 C`` (damping is treated implicitly through the
    trapezoidal velocity), factored once; with a diagonal ``M`` and ``C`` a step is pure
    vector arithmetic, with a consistent mass it is one banded solve.

    Notes
    -----
    Stable for ``omega_max dt <= 2`` *whatever the damping*: the characteristic polynomial
    of this variant is ``(1 + zeta W) z^2 + (W^2 - 2) z + (1 - zeta W)`` with ``W = omega
    dt``, whose roots leave the unit circle only at ``W = 2``.  The often quoted reduced
    limit ``2 (sqrt(1 + zeta^2) - zeta)`` belongs to the half-step-velocity variant that
    evaluates the damping force explicitly, not to this kernel.
    """

    name: ClassVar[str] = "central-difference"

    def coefficients(self) -> AlphaCoefficients:
        return AlphaCoefficients(0.0, 0.5, 0.0, 0.0)

    def critical_omega_dt(self, zeta: float = 0.0) -> float:
        """``2``, independent of ``zeta`` (see Notes)."""
        return 2.0
