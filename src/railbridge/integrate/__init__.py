"""Time integrators behind one contract (:mod:`.scheme`) and a registry.

Create a scheme by name with :func:`make_integrator`; every scheme is a frozen dataclass of
its parameters that names its stages and its kernel family (:mod:`.scheme`), and whose
``integrate`` runs the family's compiled kernel over the data types of :mod:`.base`.  :func:`check_step` refuses a time
step above the stability limit of a conditionally stable scheme, and
:func:`spectral_properties` reports what a scheme does to a mode resolved with a given
``dt / T`` (spectral radius, numerical damping, period elongation), computed from the same
kernel that runs.

=====================  ===========================  ===================================
name                   class                        parameters (defaults)
=====================  ===========================  ===================================
``newmark``            :class:`Newmark`             beta = 0.25, gamma = 0.5
``hht-alpha``          :class:`HHTAlpha`            alpha = -0.05 (alpha in [-1/3, 0])
``generalized-alpha``  :class:`GeneralizedAlpha`    rho_inf = 0.8
``central-difference`` :class:`CentralDifference`   (none); explicit
``wilson-theta``       :class:`WilsonTheta`         theta = 1.4
``bathe``              :class:`Bathe`               gamma = 0.5
=====================  ===========================  ===================================
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

from ..errors import CaseError, UnstableStepError
from .base import History, LinearSystem, MovingForces, Observation, State, StateObservation
from .bathe import Bathe
from .newmark import CentralDifference, GeneralizedAlpha, HHTAlpha, Newmark
from .scheme import Integrator, Stage
from .spectrum import amplification_matrix, spectral_properties, spectral_radius, unit_sdof
from .wilson import WilsonTheta

__all__ = [
    "LinearSystem",
    "MovingForces",
    "Observation",
    "StateObservation",
    "State",
    "History",
    "Integrator",
    "Stage",
    "Newmark",
    "HHTAlpha",
    "GeneralizedAlpha",
    "CentralDifference",
    "WilsonTheta",
    "Bathe",
    "INTEGRATORS",
    "PARAMETERS",
    "make_integrator",
    "amplification_matrix",
    "spectral_properties",
    "spectral_radius",
    "unit_sdof",
    "highest_mode",
    "check_step",
    # the driver's names other packages build on (numba: loaded on first use)
    "BATCH_WIDTH",
    "effective_factor",
    "observe",
    "observe_uva",
]

INTEGRATORS: dict[str, type[Integrator]] = {
    cls.name: cls
    for cls in (Newmark, HHTAlpha, GeneralizedAlpha, CentralDifference, WilsonTheta, Bathe)
}

#: Every scheme's parameter names (the keys of ``[analysis]`` that tune an integrator), in the
#: registry's order; :func:`make_integrator` checks which scheme has which.
PARAMETERS: tuple[str, ...] = tuple(dict.fromkeys(f.name for cls in INTEGRATORS.values()
                                                  for f in dataclasses.fields(cls)))

# Below this size a dense generalized eigen-solution is cheap and cannot fail to converge.
_DENSE_EIG_MAX = 400


#: Names of :mod:`._common` (which imports numba) exported on first use, so that building a
#: scheme by name (to validate a case file) stays light.
_DRIVER = ("BATCH_WIDTH", "effective_factor", "observe", "observe_uva")


def __getattr__(name: str):
    if name in _DRIVER:
        from . import _common

        return getattr(_common, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make_integrator(name: str, params: Mapping[str, float] | None = None) -> Integrator:
    """The integrator called ``name`` with the given parameters (others at their defaults).

    Parameters
    ----------
    name : str
        One of :data:`INTEGRATORS` (case-insensitive).
    params : mapping of str to float, optional
        Scheme parameters, e.g. ``{"theta": 1.4}`` for ``"wilson-theta"``.

    Raises
    ------
    CaseError
        Unknown name (key ``analysis.integrator``), a parameter the scheme does not have or
        a value it refuses (key ``analysis.<param>``).
    """
    key = str(name).strip().lower()
    cls = INTEGRATORS.get(key)
    if cls is None:
        raise CaseError(
            f"unknown integrator {name!r}; valid names: {', '.join(sorted(INTEGRATORS))}",
            key="analysis.integrator",
        )
    allowed = [f.name for f in dataclasses.fields(cls)]
    kwargs = {}
    for p, value in (params or {}).items():
        if p not in allowed:
            have = ", ".join(allowed) if allowed else "none"
            raise CaseError(
                f"integrator {key!r} has no parameter {p!r}; its parameters: {have}",
                key=f"analysis.{p}",
            )
        try:
            kwargs[p] = float(value)
        except (TypeError, ValueError):
            raise CaseError(
                f"parameter {p!r} of {key!r} must be a number, got {value!r}", key=f"analysis.{p}"
            ) from None
    return cls(**kwargs)


def highest_mode(system: LinearSystem) -> tuple[float, float]:
    """Highest circular frequency of ``K phi = omega^2 M phi`` and that mode's damping ratio.

    Returns
    -------
    omega_max : float
        [rad/s].
    zeta : float
        ``phi^T C phi / (2 omega phi^T M phi)`` (exact for classical damping, the modal
        projection otherwise).

    Notes
    -----
    Dense ``scipy.linalg.eigh`` for up to 400 DOFs; above, ``scipy.sparse.linalg.eigsh``
    with ``which='LA'`` (Lanczos converges fast at the top of the spectrum, so no
    shift-invert).  ``M`` must be positive definite.
    """
    import scipy.linalg
    import scipy.sparse.linalg

    from .banded import band_to_sparse

    n = system.n_dof
    m = band_to_sparse(system.mass)
    k = band_to_sparse(system.stiffness)
    if n <= _DENSE_EIG_MAX:
        w, phi = scipy.linalg.eigh(k.toarray(), m.toarray(), subset_by_index=[n - 1, n - 1])
    else:
        w, phi = scipy.sparse.linalg.eigsh(k.tocsc(), k=1, M=m.tocsc(), which="LA")
    lam = float(w[-1])
    if lam <= 0.0:
        return 0.0, 0.0
    omega = math.sqrt(lam)
    p = phi[:, -1]
    c = band_to_sparse(system.damping)
    zeta = float(p @ (c @ p)) / (2.0 * omega * float(p @ (m @ p)))
    return omega, zeta


def check_step(integrator: Integrator, system: LinearSystem, dt: float) -> float:
    """Refuse a time step above the stability limit of ``integrator`` for ``system``.

    Returns
    -------
    float
        The critical step [s] (inf for unconditionally stable schemes, which return at
        once without an eigen-solution).

    Raises
    ------
    UnstableStepError
        ``dt`` exceeds the critical step of the system's highest mode.
    """
    if math.isinf(integrator.critical_omega_dt(0.0)):
        return math.inf
    omega, zeta = highest_mode(system)
    dt_crit = integrator.critical_step(omega, zeta)
    if dt > dt_crit:
        raise UnstableStepError(
            f"time step dt = {dt:.3g} s is above the stability limit of {integrator.name!r}: "
            f"critical dt = {dt_crit:.3g} s for the highest mode (omega_max = {omega:.4g} "
            f"rad/s, f = {omega / (2.0 * math.pi):.4g} Hz, damping ratio {zeta:.3g}); use "
            f"dt <= {dt_crit:.3g} s or an unconditionally stable scheme (e.g. 'newmark', "
            f"'hht-alpha', 'generalized-alpha', 'bathe')"
        )
    return dt_crit
