"""The integrator contract (railbridge.integrate.scheme): a scheme names its kernel family and
declares its stages; both the moving-load driver and the vehicle stepping find the family's
kernel by that name, so a scheme defined outside the package runs everywhere unchanged."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from railbridge.fe.structure import build_structure
from railbridge.integrate import INTEGRATORS, Integrator, MovingForces, Newmark, Observation, Stage, State
from railbridge.integrate._kernels import BATCHED_KERNELS
from railbridge.interaction.kernels import VEHICLE_KERNELS
from railbridge.interaction.stepping import integrate_vehicles
from railbridge.interaction.vehicle_system import vehicle_system
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.profile import Profile
from railbridge.model.vehicles import Vehicles


@dataclass(frozen=True)
class _TrapezoidalRule(Integrator):
    """Newmark beta = 1/4, gamma = 1/2 written from the contract alone (no alpha-family base)."""

    name: ClassVar[str] = "test-trapezoidal"
    kernel_family: ClassVar[str] = "alpha"

    def stages(self, dt):
        return (Stage(1.0, 0.5 * dt, 0.25 * dt * dt),)

    def kernel_parameters(self, dt):
        return (0.25, 0.5, 0.0, 0.0, dt)


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_every_registered_scheme_names_a_family_with_both_kernels(name):
    scheme = INTEGRATORS[name]()
    assert scheme.kernel_family in BATCHED_KERNELS
    assert scheme.kernel_family in VEHICLE_KERNELS
    stages = scheme.stages(1e-3)
    assert len(stages) >= 1 and all(isinstance(s, Stage) and s.mass > 0 for s in stages)


@pytest.fixture(scope="module")
def deck():
    bridge = Bridge(spans=(20.0,), E=3.5e10, I=1.0, mass=1.5e4, damping=RayleighDamping(0.1, 1e-4),
                    element_length=1.0)
    return build_structure(bridge)


def test_a_scheme_from_the_contract_alone_runs_the_family_kernels(deck):
    """The same stage coefficients and kernel parameters as Newmark's give Newmark's numbers to
    the bit, under moving loads and with a sprung mass in contact: nothing outside the scheme's
    own class had to know it."""
    idx, w = deck.observe("deck", 10.0)
    obs = Observation(idx, w)
    forces = MovingForces(deck.running_x, deck.running_dofs, np.array([0.0, -3.0]), np.array([1.5e5, 1.5e5]), 40.0)
    state0 = State.at_rest(deck.system.n_dof)
    ours = _TrapezoidalRule().integrate(deck.system, forces, state0, 1e-3, 600, obs)
    ref = Newmark().integrate(deck.system, forces, state0, 1e-3, 600, obs)
    assert np.array_equal(ours.displacement, ref.displacement)
    assert np.array_equal(ours.acceleration, ref.acceleration)
    assert ours.integrator == "test-trapezoidal"

    vs = vehicle_system(deck.system, deck.running_dofs, Vehicles([1500.0], [15000.0], [1.0e6], [1.0e4]))
    runs = [integrate_vehicles(s, vs, deck.running_x, deck.running_dofs, np.array([0.0]), 40.0, Profile.none(),
                               1e-3, 600, obs) for s in (_TrapezoidalRule(), Newmark())]
    assert np.array_equal(runs[0].contact_force, runs[1].contact_force)
    assert np.array_equal(runs[0].displacement, runs[1].displacement)
