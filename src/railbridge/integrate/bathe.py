"""Bathe's composite scheme (Bathe & Baig 2005; Bathe 2007), ADINA's "composite" method.

Each step of ``dt`` has two sub-steps:

1. the trapezoidal rule over ``h = gamma dt`` with equilibrium (and the load) at
   ``t0 + h``, in acceleration form:
   ``(M + h/2 C + h^2/4 K) a_g = F_g - C (v0 + h/2 a0) - K (x0 + h v0 + h^2/4 a0)``;
2. the three-point backward Euler formula through ``t0``, ``t0 + h``, ``t1``:
   ``v1 = c1 x0 + c2 x_g + c3 x1``, ``a1 = c1 v0 + c2 v_g + c3 v1`` with
   ``c1 = (1 - gamma)/(gamma dt)``, ``c2 = -1/(gamma (1 - gamma) dt)``,
   ``c3 = (2 - gamma)/((1 - gamma) dt)``, and equilibrium at ``t1``.

Because ``c1 + c2 + c3 = 0`` the second sub-step is solved for the increment
``d = x1 - x0`` (``v1 = c2 (x_g - x0) + c3 d``), which keeps the right-hand side free of
the large cancelling terms ``c3^2 M x0``::

    (c3^2 M + c3 C + K) d = F1 - K x0 - c2 C dx_g - M (c2 dv_g + c3 c2 dx_g - c3 v0)

Two effective matrices, both factored once.  Second order, unconditionally stable,
``rho_inf = 0`` for ``gamma = 1/2``: strong damping of the unresolved modes with little
damping of the resolved ones.

:func:`~railbridge.integrate._kernels.bathe_kernel_many` is the same step for a
lane-interleaved batch of members (``Integrator.integrate_many``), a numba kernel in its own
module so that building the scheme to validate a case file does not import numba.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..errors import CaseError
from .scheme import Integrator, Stage

__all__ = ["Bathe"]


@dataclass(frozen=True)
class Bathe(Integrator):
    """Bathe's composite (trapezoidal + three-point backward Euler) scheme.

    Parameters
    ----------
    gamma : float
        Fraction of the step taken by the trapezoidal sub-step, in ``(0, 1)``; 1/2 is the
        standard choice (and the one with ``rho_inf = 0``).
    """

    name: ClassVar[str] = "bathe"
    kernel_family: ClassVar[str] = "bathe"
    gamma: float = 0.5

    def __post_init__(self):
        object.__setattr__(self, "gamma", float(self.gamma))
        if not (0.0 < self.gamma < 1.0):
            raise CaseError(
                f"Bathe gamma must lie strictly between 0 and 1, got {self.gamma}",
                key="analysis.gamma",
            )


    def stages(self, dt: float) -> tuple[Stage, ...]:
        """The trapezoidal sub-step over ``h = gamma dt`` (``M + h/2 C + h^2/4 K``), then the
        three-point backward Euler one (``c3^2 M + c3 C + K``)."""
        g = self.gamma
        h = g * dt
        c3 = (2.0 - g) / ((1.0 - g) * dt)
        return (Stage(1.0, 0.5 * h, 0.25 * h * h), Stage(c3 * c3, c3, 1.0))

    def kernel_parameters(self, dt: float) -> tuple[float, ...]:
        return (self.gamma, dt)
