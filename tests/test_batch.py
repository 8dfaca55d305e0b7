"""Tests of the batched integration ``Integrator.integrate_many``.

The batched kernels run several members (speeds) in lockstep through the same factored
matrix; each member must get what ``integrate`` gives it alone.  Element-wise updates and
loads are the same expressions, but the banded products and substitutions sum in another
order (fastmath reassociation), so results agree to rounding, not bitwise.

How close "to rounding" is, is set by the problem, not by the batched code: the
acceleration-form step solves for ``a1`` from ``F - K u~ - C v~``, which nearly cancels,
so any change of summation order moves the recorded accelerations by ~1e-11 of their peak
on a 24-DOF beam (~3e-10 on the 80-DOF benchmark deck) and displacements by ~1e-13
(~1e-11).  :func:`test_difference_is_the_kernels_own_rounding_noise` shows that the batched
path differs from ``integrate`` by no more than ``integrate`` differs from itself when the
DOFs are merely numbered the other way round; the tolerances below are ~10x the measured
differences.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railbridge.fe.shape import add_moving_forces
from railbridge.fe.structure import build_structure
from railbridge.integrate import (
    INTEGRATORS,
    Integrator,
    LinearSystem,
    MovingForces,
    Newmark,
    Observation,
    State,
    check_step,
)
from railbridge.integrate import BATCH_WIDTH
from railbridge.integrate.banded import (
    band_csr,
    band_to_sparse,
    cholesky_solve_many,
    csr_matvec2_add_many,
    dense_to_band,
    factor,
    factor_profile,
)
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.track import Track

SCHEMES = [cls() for cls in INTEGRATORS.values()]
DT = 1e-3
# measured on the development machine, max over schemes and members, relative to the
# member's peak: displacement 1.4e-13 (beam) / 2.3e-13 (track), acceleration 2.1e-11 /
# 8.9e-11, final state 4.8e-11 / 1.0e-10
TOL_DISP = 1e-12
TOL_ACC = 1e-9
TOL_FINAL = 1e-9


def _bridge(**kw) -> Bridge:
    p = dict(spans=(12.0,), E=3.5e10, I=0.2, mass=1.0e4, damping=RayleighDamping(0.3, 4e-4),
             element_length=1.0)  # fmt: skip
    p.update(kw)
    return Bridge(**p)


@pytest.fixture(scope="module")
def beam():
    """12 m simply supported deck of 12 Hermite elements: 24 DOFs, half-bandwidth 3."""
    return build_structure(_bridge())


@pytest.fixture(scope="module")
def track():
    """The same deck under a discretely supported ballasted track (model III): the band is
    sparse inside (the layout the batched products and solve exploit)."""
    return build_structure(_bridge(), Track.from_parameters("III"))


def members(structure, with_odd_ones: bool = True, start: float | None = None):
    """Forces, initial states and step counts of 7 members: speeds 20..44 m/s, 2 to 4
    axles each, the first at ``start`` (default: the start of the line) at t = 0, own
    durations; with_odd_ones adds a member that starts displaced and moving, one whose
    axles are listed out of order (no advancing load window), one driving backwards, and
    one of 0 steps."""
    x0, x1 = structure.running_x[0], structure.running_x[-1]
    start = x0 if start is None else start
    axles = np.array([0.0, 2.5, 15.0, 17.5])
    loads = np.array([1.5e5, 1.4e5, 1.2e5, 1.1e5])
    forces, states, steps = [], [], []
    n = structure.n_dof
    for i, v in enumerate((20.0, 24.0, 28.0, 32.0, 36.0, 40.0, 44.0)):
        m = 2 + i % 3
        line = (structure.running_x, structure.running_dofs)
        forces.append(MovingForces(*line, start - axles[:m], loads[:m], v))
        states.append(State.at_rest(n))
        steps.append(int((x1 - x0 + axles[m - 1]) / v / DT) + 40 * i)
    if with_odd_ones:
        # released from the static deflection under 100 kN at the mid-point of the line,
        # moving in that shape (a smooth state: mainly the lowest modes)
        mass = band_to_sparse(structure.system.mass).toarray()
        kk = band_to_sparse(structure.system.stiffness).toarray()
        cc = band_to_sparse(structure.system.damping).toarray()
        f = MovingForces(structure.running_x, structure.running_dofs, [0.5 * (x0 + x1)], [1e5], 0.0)
        p = np.zeros(n)
        add_moving_forces(0.0, f.line_x, f.line_dofs, f.pos0, f.values, 0.0, p)
        u0 = np.linalg.solve(kk, p)
        v0 = 10.0 * u0
        states[1] = State(u0, v0, np.linalg.solve(mass, -cc @ v0 - kk @ u0))
        f = forces[2]
        forces[2] = dataclasses.replace(f, pos0=f.pos0[::-1].copy(), values=f.values[::-1].copy())
        f = forces[3]
        forces[3] = dataclasses.replace(f, pos0=x1 + (x0 - f.pos0), speed=-f.speed)
        steps[5] = 0
    return forces, states, steps


def rel(a, b) -> float:
    scale = np.abs(b).max()
    return float(np.abs(a - b).max() / scale) if scale > 0 else float(np.abs(a).max())


@pytest.mark.parametrize("scheme", SCHEMES, ids=lambda s: s.name)
@pytest.mark.parametrize("model", ["beam", "track"])
def test_batch_matches_single(scheme, model, request):
    structure = request.getfixturevalue(model)
    system = structure.system
    if scheme.name == "central-difference":
        # explicit: needs a step below its limit (stiff rotations and track springs), so a
        # short run, with the axles starting on the deck
        dt = 0.5 * check_step(scheme, system, 1e-9)
        forces, states, steps = members(structure, start=0.0)
        steps = [min(s, 1500) for s in steps]
    else:
        dt = DT
        forces, states, steps = members(structure)
    obs = Observation(*structure.observe("deck", [3.0, 6.0, 9.5]))
    # width 4: batches of 4 and 3 members (the last padded to 4 lanes)
    hist = scheme.integrate_many(system, forces, states, dt, steps, obs, batch_width=4)
    assert len(hist) == len(forces)
    for f, s, n, h in zip(forces, states, steps, hist):
        ref = scheme.integrate(system, f, s, dt, n, obs)
        assert h.integrator == scheme.name
        assert h.displacement.shape == h.acceleration.shape == (n + 1, obs.n_obs)
        np.testing.assert_array_equal(h.t, ref.t)
        if n == 0:  # nothing to integrate: the initial state, exactly
            np.testing.assert_array_equal(h.displacement, ref.displacement)
            np.testing.assert_array_equal(h.final.u, s.u)
            continue
        assert rel(h.displacement, ref.displacement) <= TOL_DISP, f.speed
        assert rel(h.acceleration, ref.acceleration) <= TOL_ACC, f.speed
        for q in ("u", "v", "a"):
            assert rel(getattr(h.final, q), getattr(ref.final, q)) <= TOL_FINAL, (f.speed, q)


@pytest.mark.parametrize("scheme", [Newmark(), INTEGRATORS["bathe"]()], ids=lambda s: s.name)
def test_lanes_are_independent(scheme, beam):
    # the same members one per batch and all in one batch (7 members: 8 lanes, one idle):
    # each lane sees only its own data, and the summation order does not depend on the width
    forces, states, steps = members(beam)
    obs = Observation(*beam.observe("deck", [6.0]))
    one = scheme.integrate_many(beam.system, forces, states, DT, steps, obs, batch_width=1)
    eight = scheme.integrate_many(beam.system, forces, states, DT, steps, obs)
    assert BATCH_WIDTH >= 8
    for a, b in zip(one, eight):
        assert rel(a.displacement, b.displacement) <= 1e-15
        assert rel(a.final.u, b.final.u) <= 1e-15


def test_member_order_and_grouping_do_not_matter(beam):
    forces, states, steps = members(beam)
    obs = Observation(*beam.observe("deck", [6.0]))
    scheme = INTEGRATORS["generalized-alpha"]()
    fwd = scheme.integrate_many(beam.system, forces, states, DT, steps, obs, batch_width=2)
    back = scheme.integrate_many(beam.system, forces[::-1], states[::-1], DT, steps[::-1], obs)
    for a, b in zip(fwd, back[::-1]):
        assert rel(a.acceleration, b.acceleration) <= 1e-15


def _reversed_numbering(system: LinearSystem, forces: MovingForces, obs: Observation):
    """The same problem with the DOFs numbered the other way round (same bandwidth)."""
    n, u = system.n_dof, system.bandwidth
    rev = np.arange(n)[::-1]
    mats = [dense_to_band(band_to_sparse(ab).toarray()[np.ix_(rev, rev)], u)
            for ab in (system.mass, system.damping, system.stiffness)]  # fmt: skip
    new = np.empty(n, dtype=np.int64)
    new[rev] = np.arange(n)
    dofs = np.where(forces.line_dofs >= 0, new[np.maximum(forces.line_dofs, 0)], -1)
    return (LinearSystem(*mats), dataclasses.replace(forces, line_dofs=dofs),
            Observation(new[obs.idx], obs.weights))  # fmt: skip


IMPLICIT = [s for s in SCHEMES if s.name != "central-difference"]


@pytest.mark.parametrize("scheme", IMPLICIT, ids=lambda s: s.name)
def test_difference_is_the_kernels_own_rounding_noise(scheme):
    # 40-element deck like the benchmark's (80 DOFs), where the cancellation in the
    # acceleration form is strongest: |batched - single| is of the size of
    # |single(renumbered) - single|, i.e. the single kernel's own reproducibility.
    # Measured ratio 0.7 .. 1.5 over the schemes; allowed: 10.
    structure = build_structure(_bridge(spans=(23.5,), element_length=23.5 / 40, mass=2.1e4))
    forces, states, steps = members(structure, with_odd_ones=False)
    f, s, n = forces[3], states[3], 2 * steps[3]
    obs = Observation(*structure.observe("deck", [11.75]))
    ref = scheme.integrate(structure.system, f, s, DT, n, obs)
    other = scheme.integrate(*_reversed_numbering(structure.system, f, obs)[:2], s, DT, n,
                             _reversed_numbering(structure.system, f, obs)[2])  # fmt: skip
    batched = scheme.integrate_many(structure.system, [f], [s], DT, [n], obs)[0]
    for q in ("displacement", "acceleration"):
        noise = rel(getattr(other, q), getattr(ref, q))
        assert noise > 0.0  # renumbering does change the rounding
        assert rel(getattr(batched, q), getattr(ref, q)) <= 10.0 * noise, q


@pytest.mark.parametrize("scheme", SCHEMES, ids=lambda s: s.name)
def test_diagonal_system(scheme):
    # half-bandwidth 0 (the solve's diagonal branch): three independent oscillators, one of
    # them driven by a force crossing it, against integrate
    m, k = np.array([1.0, 2.0, 0.5]), np.array([1.0, 3.0, 2.0])
    system = LinearSystem(m[None, :], 0.05 * k[None, :], k[None, :])
    line_dofs = np.array([[-1, -1], [1, -1], [-1, -1]])
    forces = [MovingForces(np.array([0.0, 1.0, 2.0]), line_dofs, [-0.5], [1.0], v) for v in (0.5, 1.0)]
    states = [State(np.array([1.0, 0.0, -0.5]), np.zeros(3), -k / m * np.array([1.0, 0.0, -0.5]))] * 2
    obs = Observation.of_dofs([0, 1, 2])
    dt = 0.05
    hist = scheme.integrate_many(system, forces, states, dt, [120, 80], obs)
    for h, f, s in zip(hist, forces, states):
        ref = scheme.integrate(system, f, s, dt, h.t.size - 1, obs)
        assert rel(h.displacement, ref.displacement) <= 1e-13
        assert rel(h.acceleration, ref.acceleration) <= 1e-13


def test_scheme_without_kernel_is_refused(beam):
    @dataclasses.dataclass(frozen=True)
    class Bare(Integrator):
        name = "bare"

    forces, states, steps = members(beam)
    obs = Observation(*beam.observe("deck", [6.0]))
    with pytest.raises(NotImplementedError, match="no compiled kernel"):
        Bare().integrate(beam.system, forces[0], states[0], DT, steps[0], obs)


def test_validation(beam):
    forces, states, steps = members(beam, with_odd_ones=False)
    obs = Observation(*beam.observe("deck", [6.0]))
    scheme = Newmark()
    assert scheme.integrate_many(beam.system, [], [], DT, [], obs) == []
    with pytest.raises(ValueError, match="one state"):
        scheme.integrate_many(beam.system, forces, states[:-1], DT, steps, obs)
    other_line = dataclasses.replace(forces[1], line_x=forces[1].line_x * 1.01)
    with pytest.raises(ValueError, match="Hermite line"):
        scheme.integrate_many(beam.system, [forces[0], other_line], states[:2], DT, steps[:2], obs)
    with pytest.raises(ValueError, match="batch_width"):
        scheme.integrate_many(beam.system, forces, states, DT, steps, obs, batch_width=3)
    with pytest.raises(ValueError, match="n_steps"):
        scheme.integrate_many(beam.system, forces[:2], states[:2], DT, [10, -1], obs)
    with pytest.raises(ValueError, match="outside"):
        outside = Observation.of_dofs([beam.n_dof])
        scheme.integrate_many(beam.system, forces[:1], states[:1], DT, [5], outside)
    # the inputs are left alone
    s0 = states[0].u.copy()
    scheme.integrate_many(beam.system, forces[:1], states[:1], DT, [50], obs)
    np.testing.assert_array_equal(states[0].u, s0)


def test_factor_profile_and_csr_layouts(track):

    system = track.system
    n = system.n_dof
    rng = np.random.default_rng(3)
    x, y, r = rng.standard_normal((3, n, 4))
    ptr, col, _, c, k = band_csr(system.mass, system.damping, system.stiffness)
    out = r.copy().ravel()
    csr_matvec2_add_many(ptr, col, k, x.ravel(), c, y.ravel(), -2.0, out, (0,) * 4)
    kk = band_to_sparse(system.stiffness)
    cc = band_to_sparse(system.damping)
    assert rel(out.reshape(n, 4), r - 2.0 * (kk @ x + cc @ y)) <= 1e-14
    ab = system.mass + 1e-6 * system.stiffness
    chol = factor(ab)
    b = r.copy().ravel()
    cholesky_solve_many(chol, factor_profile(chol, n), b, (0,) * 4)
    assert rel(band_to_sparse(ab) @ b.reshape(n, 4), r) <= 1e-10
