"""Vehicle–bridge interaction: sprung-mass vehicles in unilateral contact.

References: benchmarks.md B2 (Yang & Yau 1997 / Biggs 1964), an independent modal solution
(tests/modal_vehicle.py: modal superposition + tight-tolerance ODE integration, no railbridge
code), static equilibrium, the stiff- and soft-suspension limits, and free flight.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import modal_vehicle
from railbridge.fe.static import static_displacement
from railbridge.fe.structure import build_structure
from railbridge.integrate import make_integrator
from railbridge.integrate.base import MovingForces, Observation, State
from railbridge.interaction.contact import FLYING
from railbridge.interaction.stepping import integrate_vehicles
from railbridge.model.profile import Profile
from railbridge.interaction.vehicle_system import vehicle_system
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.irregularity import CosineIrregularity
from railbridge.model.vehicles import GRAVITY, Vehicles

# benchmarks.md B2
L, E, I, M = 25.0, 2.87e9, 2.90, 2303.0
MV, KV = 5750.0, 1595e3
V = 100 / 3.6
B2_MAX_W = 2.4073e-3
B2_ACC = (0.1422, -0.1480)
B2_T = np.arange(1, 9) * 0.1
B2_W = np.array([0.6971, 1.4374, 1.8499, 2.3055, 2.1097, 1.9854, 1.3039, 0.8636]) * 1e-3
B2_A = np.array([0.0790, 0.0658, -0.1011, -0.0736, -0.0323, 0.0539, -0.0939, 0.0105])

INTEGRATORS = ["newmark", "hht-alpha", "generalized-alpha", "wilson-theta", "bathe"]


def _beam(EI=E * I, mass=M, span=L, alpha=0.0, beta=0.0, elements=40):
    bridge = Bridge(spans=(span,), E=EI, I=1.0, mass=mass, damping=RayleighDamping(alpha, beta),
                    element_length=span / elements)
    return build_structure(bridge)


def _run(structure, vehicles, pos0, speed, t_end, *, dt=1e-3, integrator="newmark", profile=None, x_obs=None):
    vs = vehicle_system(structure.system, structure.running_dofs, vehicles)
    span = structure.mesh.x[-1]
    idx, w = structure.observe("deck", span / 2 if x_obs is None else x_obs)
    n = int(round(t_end / dt))
    return integrate_vehicles(
        make_integrator(integrator, {}), vs, structure.running_x, structure.running_dofs,
        np.asarray(pos0, float), speed, profile or Profile.none(), dt, n, Observation(idx, w),
    )  # fmt: skip


def _one(Mw=0.0, Mv=MV, kv=KV, cv=0.0):
    return Vehicles([Mw], [Mv], [kv], [cv])


@pytest.fixture(scope="module")
def b2_beam():
    return _beam()


@pytest.mark.parametrize("name", INTEGRATORS)
def test_b2_yang_yau(b2_beam, name):
    """B2: max deflection within 1 %, vehicle acceleration within 3 % (the suggested
    tolerances), and the tabulated histories."""
    h = _run(b2_beam, _one(), [0.0], V, L / V, integrator=name)
    w = h.displacement[:, 0]
    acc = h.sprung_acceleration[:, 0]
    assert w.max() == pytest.approx(B2_MAX_W, rel=0.01)
    assert abs(w.max() - B2_MAX_W) < 5e-4 * B2_MAX_W  # measured: 1.7e-4 (Newmark)
    assert h.t[np.argmax(w)] == pytest.approx(0.3711, abs=2e-3)
    assert acc.max() == pytest.approx(B2_ACC[0], rel=0.03)
    assert acc.min() == pytest.approx(B2_ACC[1], rel=0.03)
    # histories: 1 % of the peak deflection, 3 % of the peak acceleration at every tabulated time
    assert np.abs(np.interp(B2_T, h.t, w) - B2_W).max() < 0.01 * B2_MAX_W
    assert np.abs(np.interp(B2_T, h.t, acc) - B2_A).max() < 0.03 * 0.148
    # no wheel mass: the contact force is the weight minus the sprung mass's inertia -- exactly
    # where the scheme takes equilibrium at the step's end, to O(dt^2) for the alpha-weighted ones
    rtol = 1e-4 if name in ("hht-alpha", "generalized-alpha") else 1e-9
    np.testing.assert_allclose(h.contact_force[:, 0], MV * (GRAVITY - acc), rtol=rtol, atol=1e-6)


def test_wheel_mass_and_damping_against_modal_solution(b2_beam):
    """With a wheel mass, suspension damping and three vehicles against the modal reference
    (20 modes, DOP853 at rtol 1e-10).  Tolerances: the FE model's 40 elements and dt = 0.5 ms
    put the deflection within ~0.1 % (B2 shows the same), accelerations and forces within
    ~1 % of their ranges."""
    veh = Vehicles([1000.0] * 3, [MV] * 3, [KV] * 3, [20e3] * 3)
    pos0 = [0.0, -8.0, -16.0]
    t_end = (L + 16.0) / V
    h = _run(b2_beam, veh, pos0, V, t_end, dt=5e-4)
    ref = modal_vehicle.simulate(
        L, E * I, M, [dict(x0=x, Mw=1000.0, Mv=MV, kv=KV, cv=20e3) for x in pos0], V, t_end,
        n_modes=20, t_eval=h.t,
    )  # fmt: skip
    w, wr = h.displacement[:, 0], ref.w
    assert np.abs(w - wr).max() < 2e-3 * np.abs(wr).max()
    # away from the entry and exit instants: the deck end's slope is a kink, crossed with an
    # impulse that the reference applies at the instant and the FE model over one step
    near = np.zeros(h.contact_force.shape, dtype=bool)
    for k, x0 in enumerate(pos0):
        x = x0 + V * h.t
        near[:, k] = (np.abs(x) < 0.1) | (np.abs(x - L) < 0.1)
    ar = ref.z2_tt
    assert np.abs(h.sprung_acceleration - ar)[~near].max() < 1e-2 * np.abs(ar).max()  # measured 0.47 %
    dF = h.contact_force - ref.F
    # the wheel mass crossing element boundaries (where the Hermite curvature jumps) excites
    # the FE model's high modes, undamped by the trapezoidal rule: contact-force noise of up
    # to 1.1 % of the weight (0.5 % with Bathe / HHT), 0.17 % on average
    W = (MV + 1000.0) * GRAVITY
    assert np.abs(dF[ref.on_beam & ~near]).max() < 0.015 * W
    assert np.abs(dF[ref.on_beam & ~near]).mean() < 0.003 * W
    assert h.contact_force.min() >= 0.0


def test_vehicle_at_rest_reproduces_static_deflection():
    """A vehicle standing at x = 9 m on a heavily damped beam settles on the static deflection
    of its weight (the FE static solution and the closed form)."""
    s = _beam(alpha=2.0, beta=2e-3)
    veh = _one(Mw=800.0, cv=5e4)  # suspension damping ratio 0.26: settles within the run
    x = 9.0
    h = _run(s, veh, [x], 0.0, 12.0, dt=2e-3, x_obs=L / 2)
    W = veh.weights[0]
    u = static_displacement(s, [x], [W])
    idx, wts = s.observe("deck", L / 2)
    w_static = float((wts * u[idx]).sum())
    # w(L/2) for a load at x < L/2 (mirror of the x <= a branch of the point-load formula)
    closed = W * x * (L - L / 2) * (L**2 - x**2 - (L - L / 2) ** 2) / (6 * L * E * I)
    assert w_static == pytest.approx(closed, rel=1e-9)
    assert h.displacement[-1, 0] == pytest.approx(w_static, rel=1e-6)
    assert h.contact_force[-1, 0] == pytest.approx(W, rel=1e-5)  # decayed dynamics: 3e-6


def test_stiff_suspension_tends_to_moving_mass(b2_beam):
    """k_v -> infinity: the vehicle moves as one rigid mass; compare with the whole mass on the
    wheel (no suspension) and with the modal moving-mass reference."""
    stiff = _run(b2_beam, _one(Mw=500.0, Mv=MV, kv=1e11), [0.0], V, L / V, dt=5e-4)
    rigid = _run(b2_beam, _one(Mw=500.0 + MV, Mv=0.0, kv=0.0), [0.0], V, L / V, dt=5e-4)
    ref = modal_vehicle.moving_mass(L, E * I, M, [dict(x0=0.0, Mw=500.0, Mv=MV)], V, L / V, t_eval=rigid.t)
    w1, w2 = stiff.displacement[:, 0], rigid.displacement[:, 0]
    assert np.abs(w1 - w2).max() < 1e-4 * w2.max()
    assert np.abs(w2 - ref.w).max() < 2e-3 * ref.w.max()


def test_soft_suspension_tends_to_moving_load(b2_beam):
    """k_v -> 0: the sprung mass stays still and the wheel presses with the full weight; the
    result tends to the moving-load run of the same weight."""
    soft = _run(b2_beam, _one(kv=MV * (2 * np.pi * 0.02) ** 2), [0.0], V, L / V)
    s = b2_beam
    W = MV * GRAVITY
    idx, wts = s.observe("deck", L / 2)
    ml = make_integrator("newmark", {}).integrate(
        s.system, MovingForces(s.running_x, s.running_dofs, np.array([0.0]), np.array([W]), V),
        State.at_rest(s.n_dof), 1e-3, soft.t.size - 1, Observation(idx, wts),
    )  # fmt: skip
    w_ml = ml.displacement[:, 0]
    assert np.abs(soft.displacement[:, 0] - w_ml).max() < 2e-3 * w_ml.max()
    assert w_ml.max() == pytest.approx(2.3968e-3, rel=1e-3)  # B2's moving-force value


def test_entering_a_rigid_model_keeps_the_static_load():
    """Entering (and leaving) a practically rigid deck: the contact force stays static."""
    s = _beam(EI=1e16, mass=M)
    veh = Vehicles([1500.0, 1500.0], [9000.0, 9000.0], [2.4e6, 2.4e6], [20e3, 20e3])
    h = _run(s, veh, [0.0, -2.5], 70.0, (L + 10) / 70.0, dt=5e-4)
    W = veh.weights
    assert np.abs(h.contact_force - W).max() < 1e-3 * W.max()
    assert np.abs(h.sprung_acceleration).max() < 1e-3


def _flight_estimate(speed, amplitude, wavelength, start, mass_g=GRAVITY):
    """Free flight over a cosine bump on a rigid surface: the wheel leaves where the surface
    would need a downward acceleration above g, flies a parabola, and lands where it meets
    the surface again.  Returns (t_off, t_land) measured from the wheel at ``start``."""
    k = 2 * np.pi / wavelength

    def r(s):
        d = np.clip(s - start, 0.0, wavelength)
        return amplitude / 2 * (1 - np.cos(k * d))

    def r1(s):
        d = s - start
        return np.where((d >= 0) & (d <= wavelength), amplitude / 2 * k * np.sin(k * d), 0.0)

    def r2(s):
        return amplitude / 2 * k * k * np.cos(k * (s - start))

    # separation: speed^2 r'' = g in the crest region (bump: amplitude < 0)
    s_off = brentq(lambda s: speed**2 * r2(s) - mass_g, start + 0.25 * wavelength, start + 0.5 * wavelength)
    z0, v0 = r(s_off), speed * r1(s_off)

    def gap(tau):
        return z0 + v0 * tau + 0.5 * mass_g * tau**2 - r(s_off + speed * tau)

    tau = brentq(gap, 1e-6, 10 * wavelength / speed)
    return (s_off - start) / speed, (s_off - start) / speed + tau


@pytest.mark.parametrize("name", ["newmark", "bathe", "wilson-theta"])
def test_separation_flight_and_landing(name):
    """A light vehicle over a large bump on a stiff deck loses contact, flies and lands: the
    contact force is never negative and the flight time matches the free-flight estimate
    within 2 steps + 1 %."""
    s = _beam(EI=1e14, mass=M, beta=1e-4)  # stiff (f1 = 520 Hz), its ringing damped
    speed, amp, lam, start = 30.0, -0.01, 2.0, 8.0
    profile = CosineIrregularity(wavelength=lam, amplitude=amp, start=start).profile((0.0, L))
    veh = _one(Mw=400.0, Mv=1.0, kv=1e3, cv=0.0)  # a free wheel: the suspension barely acts
    dt = 1e-4
    h = _run(s, veh, [0.0], speed, L / speed, dt=dt, integrator=name, profile=profile)
    F = h.contact_force[:, 0]
    assert F.min() >= 0.0
    flying = h.state[:, 0] == FLYING
    starts = np.flatnonzero(np.diff(flying.astype(int)) == 1) + 1
    ends = np.flatnonzero(np.diff(flying.astype(int)) == -1) + 1
    assert starts.size >= 1 and ends.size == starts.size, "the wheel flies and lands"
    t_off, t_land = _flight_estimate(speed, amp, lam, start)
    t0 = start / speed
    assert h.t[starts[0]] - t0 == pytest.approx(t_off, abs=2 * dt + 0.01 * t_off)
    duration = (ends[0] - starts[0]) * dt
    assert duration == pytest.approx(t_land - t_off, abs=2 * dt + 0.01 * (t_land - t_off))
    # landing: a plastic impact, a large positive force for one step
    assert F[ends[0]] > 10 * veh.weights[0]
    # the rigid wheel then chatters briefly on the stiff deck it has set ringing: short
    # bounces, over within 50 ms
    later = (ends[1:] - starts[1:]) * dt
    assert np.all(later < 0.05 * duration)
    assert h.t[ends[-1]] - h.t[ends[0]] < 0.05
    assert np.all(F[flying] == 0.0)
    assert h.state[-1, 0] != FLYING
