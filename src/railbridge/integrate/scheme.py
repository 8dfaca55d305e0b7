"""The contract every time integrator fulfils.

An integrator is a small frozen dataclass of its parameters, registered by ``name`` in
:data:`railbridge.integrate.INTEGRATORS` and created by
:func:`railbridge.integrate.make_integrator`.  What a scheme declares, and what then runs it:

1. ``name`` (ClassVar str): the registry key and the case file's ``[analysis] integrator``;
   its dataclass fields are the scheme's parameters (``[analysis] <field>``), validated in
   ``__post_init__`` (a :class:`~railbridge.errors.CaseError` naming the key).
2. ``kernel_family`` (ClassVar str): which compiled step loop runs it.  A family is one time
   discretisation written once in two kernels: the structure under moving loads
   (:data:`railbridge.integrate._kernels.BATCHED_KERNELS`, lanes of members in lockstep) and
   the structure with vehicles in contact (``VEHICLE_KERNELS`` of
   :mod:`railbridge.interaction.kernels`).  Families today: ``"alpha"`` (Newmark, HHT-alpha,
   generalized-alpha, central difference), ``"wilson"``, ``"bathe"``.
3. :meth:`stages`: the effective matrix of each implicit stage of a step, as the coefficients
   ``(mass, damping, stiffness)`` of ``cm M + cc C + ck K`` (one stage for most schemes, two
   for Bathe's composite step).  Each is factored once per run (and, with vehicles, inverted
   on the contact DOFs).
4. :meth:`kernel_parameters`: the scalars the family's kernels take after the factors (e.g.
   ``(beta, gamma, alpha_m, alpha_f, dt)`` of the alpha family).
5. :meth:`critical_omega_dt`: the stability limit of a conditionally stable scheme (inf
   otherwise), used by :func:`railbridge.integrate.check_step`.

A kernel is then called as ``kernel(*csr, *factors, *kernel_parameters, ...)`` with
``factors`` = ``(chol, profile)`` per stage (with vehicles ``(chol, profile, G)`` per stage
and the contact index, see :mod:`railbridge.interaction.stepping`).  Adding a scheme of an
existing family touches one module of this package (its class) and the registry line in
:mod:`railbridge.integrate`; a new family also writes its two kernels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

from .base import History, LinearSystem, MovingForces, Observation, State, StateObservation

__all__ = ["Stage", "Integrator"]


class Stage(NamedTuple):
    """Coefficients of one stage's effective matrix ``mass M + damping C + stiffness K``
    (units such that the sum is a stiffness times the stage unknown's scale)."""

    mass: float
    damping: float
    stiffness: float


@dataclass(frozen=True)
class Integrator:
    """Base class: subclasses are frozen dataclasses whose fields are the scheme's parameters.

    Subclasses set ``name`` and ``kernel_family`` and implement :meth:`stages` and
    :meth:`kernel_parameters` (module docstring); :meth:`integrate_many` runs several members
    in lockstep through the family's compiled kernel and :meth:`integrate` is the one-member
    case.  Conditionally stable schemes override :meth:`critical_omega_dt`.
    """

    name: ClassVar[str] = ""
    kernel_family: ClassVar[str] = ""

    def stages(self, dt: float) -> tuple[Stage, ...]:  # pragma: no cover - abstract
        """The effective matrix of each stage of a step of ``dt`` [s], in the order the
        family's kernels take their factors."""
        raise NotImplementedError(f"{type(self).__name__} declares no stages")

    def kernel_parameters(self, dt: float) -> tuple[float, ...]:  # pragma: no cover - abstract
        """The scalars the family's kernels take after the stage factors."""
        raise NotImplementedError(f"{type(self).__name__} declares no kernel parameters")

    def integrate(
        self,
        system: LinearSystem,
        forces: MovingForces,
        state0: State,
        dt: float,
        n_steps: int,
        observation: Observation,
    ) -> History:
        """Integrate ``M a + C v + K u = F(t)`` from ``state0`` over ``n_steps`` steps.

        ``state0.a`` is used as given; it should satisfy equilibrium at t = 0.  This is
        :meth:`integrate_many` for one member: the same compiled kernel, one lane wide.
        """
        return self.integrate_many(system, [forces], [state0], dt, [n_steps], observation, batch_width=1)[0]

    def integrate_many(
        self,
        system: LinearSystem,
        forces: Sequence[MovingForces],
        states0: Sequence[State],
        dt: float,
        n_steps: Sequence[int],
        observation: Observation,
        *,
        batch_width: int | None = None,
        sections: StateObservation | None = None,
    ) -> list[History]:
        """:meth:`integrate` for several members of the same system, time step and
        observation, e.g. the speeds of a sweep; one :class:`History` per member, in order.

        Members differ in their loads (``pos0``, ``values``, ``speed`` of their
        :class:`MovingForces`, which must all run on the same Hermite line ``line_x`` /
        ``line_dofs``), initial state and step count; member ``i``'s history has exactly
        ``n_steps[i] + 1`` rows and its ``final`` is its state after its own last step.

        Consecutive members are integrated in lockstep, ``batch_width`` at a time (default
        :data:`railbridge.integrate.BATCH_WIDTH`; one of 1, 2, 4, 8, 16), through
        the same factored effective matrix, with the batch as the innermost dimension so
        the compiled loops run across members in SIMD lanes.  Group members of similar
        duration (a speed-sorted sweep does): a batch runs until its longest member ends.
        The results equal :meth:`integrate`'s per member up to rounding: the banded products
        and substitutions sum in another order (relative differences ~1e-15, checked to
        1e-12 in tests/test_batch.py).  ``sections`` (a :class:`StateObservation`) is
        recorded for every member into ``History.sections``.

        Raises
        ------
        ValueError
            As :meth:`integrate`, for sequences of different lengths, members on different
            Hermite lines, or an unsupported ``batch_width``.
        """
        from ._common import integrate_many  # numba: only when a run starts

        return integrate_many(
            self.batched_kernel, self.name, system, forces, states0, dt, n_steps, observation,
            batch_width=batch_width, sections=sections,
        )  # fmt: skip

    def batched_kernel(self, system: LinearSystem, dt: float):
        """``(kernel, leading_args)``: the family's batched kernel and its arguments before
        the members' (the CSR matrices, each stage's factor and profile, the
        :meth:`kernel_parameters`), factored here once for all members.

        The kernel is called as ``kernel(*leading_args, n_steps, line_x, line_dofs, pos0s,
        values_s, speeds, accels, u, v, a, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs,
        fu, fv, fa, lanes)`` on a lane-interleaved batch (see
        :func:`railbridge.integrate._common.integrate_many`).
        """
        # numba only when a run starts: building the scheme (to validate a case) stays light
        from ._common import effective_factor
        from ._kernels import BATCHED_KERNELS
        from .banded import factor_profile

        kernel = BATCHED_KERNELS.get(self.kernel_family)
        if kernel is None:
            raise NotImplementedError(f"{self.name!r}: no compiled kernel for family {self.kernel_family!r}")
        factors: list = []
        for stage in self.stages(dt):
            chol = effective_factor(system, stage.mass, stage.damping, stage.stiffness, self.name)
            factors += [chol, factor_profile(chol, system.n_dof)]
        return kernel, (*system.csr, *factors, *self.kernel_parameters(dt))

    def critical_omega_dt(self, zeta: float = 0.0) -> float:
        """Largest stable ``omega * dt`` for a mode of damping ratio ``zeta``; inf if none."""
        return math.inf

    def critical_step(self, omega_max: float, zeta: float = 0.0) -> float:
        """Largest stable time step [s] for a system whose highest circular frequency is
        ``omega_max`` [rad/s] with damping ratio ``zeta`` in that mode."""
        if omega_max <= 0.0:
            return math.inf
        return self.critical_omega_dt(zeta) / omega_max
