"""Wilson-theta method (Wilson, Farhoomand & Bathe 1973; Bathe, *FE Procedures*, 9.2.3).

Linear acceleration over the extended interval ``tau = theta dt``, equilibrium at
``t0 + tau`` with the load *extrapolated* from the two step ends,
``F_theta = F0 + theta (F1 - F0)`` (so the load is never evaluated at ``t0 + tau``, and
a force entering the structure in ``(t1, t0 + tau]`` is not seen early).  The kernel is
written in acceleration form, algebraically identical to the textbook displacement form
``(K + 6/tau^2 M + 3/tau C) x_theta = ...`` but free of the cancellation in
``(x_theta - x0) / tau^2``::

    (M + tau/2 C + tau^2/6 K) a_theta
        = F_theta - C (v0 + tau/2 a0) - K (x0 + tau v0 + tau^2/3 a0)
    a1 = a0 + (a_theta - a0) / theta
    v1 = v0 + dt/2 (a0 + a1)
    x1 = x0 + dt v0 + dt^2/6 (a1 + 2 a0)

:func:`~railbridge.integrate._kernels.wilson_kernel_many` is the same step for a
lane-interleaved batch of members (``Integrator.integrate_many``), a numba kernel in its own
module so that building the scheme to validate a case file does not import numba.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar

from ..errors import CaseError
from .scheme import Integrator, Stage

__all__ = ["WilsonTheta"]

# Unconditional stability holds for theta >= 1.366 (the literature rounds to 1.37).
THETA_UNCONDITIONAL = 1.37


@functools.lru_cache(maxsize=64)
def _wilson_critical(theta: float, zeta: float) -> float:
    """Critical ``omega dt`` of Wilson-theta by bisection on the kernel's spectral radius.

    For ``1 <= theta < 1.37`` the spectral radius exceeds 1 above a single threshold (it
    tends to a limit > 1 as ``omega dt`` grows), so a bracket found by doubling and a
    bisection locate it.  Returns inf if no instability is found up to ``omega dt = 1e6``.
    """
    from .spectrum import spectral_radius  # runs the kernel: only when a step is checked

    scheme = WilsonTheta(theta)

    def unstable(w: float) -> bool:
        # 1e-12: rounding of the 3 x 3 eigenvalues; a genuinely growing mode exceeds it
        return spectral_radius(scheme, w, zeta) > 1.0 + 1e-12

    lo, hi = 1.0, 2.0
    if unstable(lo):  # pragma: no cover - theta >= 1 is stable at omega dt = 1
        return 0.0
    while not unstable(hi):
        lo, hi = hi, 2.0 * hi
        if hi > 1e6:
            return math.inf
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if unstable(mid):
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-10 * hi:
            break
    return lo


@dataclass(frozen=True)
class WilsonTheta(Integrator):
    """Wilson-theta method.

    Parameters
    ----------
    theta : float
        ``>= 1``.  ``theta = 1`` is Newmark's linear acceleration method; ``theta >= 1.37``
        is unconditionally stable; 1.4 is the usual choice (the reference study's).

    Notes
    -----
    Second order accurate, but it overshoots in the first steps and its high-frequency
    damping is weak (``rho_inf`` about 0.78 at theta = 1.4) compared with its low-frequency
    damping.  For ``1 <= theta < 1.37`` :meth:`critical_omega_dt` is computed numerically.
    """

    name: ClassVar[str] = "wilson-theta"
    kernel_family: ClassVar[str] = "wilson"
    theta: float = 1.4

    def __post_init__(self):
        object.__setattr__(self, "theta", float(self.theta))
        if not (self.theta >= 1.0) or not math.isfinite(self.theta):
            raise CaseError(
                f"Wilson theta must be >= 1 (>= 1.37 for unconditional stability), "
                f"got {self.theta}",
                key="analysis.theta",
            )

    def critical_omega_dt(self, zeta: float = 0.0) -> float:
        """Largest stable ``omega dt``; inf for ``theta >= 1.37``, else found by bisection."""
        if self.theta >= THETA_UNCONDITIONAL:
            return math.inf
        return _wilson_critical(self.theta, float(zeta))


    def stages(self, dt: float) -> tuple[Stage, ...]:
        """One stage at ``t0 + tau``, ``tau = theta dt``: ``M + tau/2 C + tau^2/6 K``."""
        tau = self.theta * dt
        return (Stage(1.0, 0.5 * tau, tau * tau / 6.0),)

    def kernel_parameters(self, dt: float) -> tuple[float, ...]:
        return (self.theta, dt)
