"""railbridge's multibody cars (``train_model = "multibody"``) against the independent modal
reference tests/modal_multibody.py (modal superposition + DOP853 at rtol 1e-10, no railbridge
code; its own checks are tests/test_modal_multibody.py).

The reference viaduct (span 23.5 m, EI = 40e9 x 0.4835 N m^2, 21 080 kg/m, Rayleigh
alpha = 0.235 1/s, beta = 3.64e-4 s) without track, crossed by one AVE S-103 intermediate car
(shared/reference/vehicles.md) at 150, 220 and 300 km/h, and by two cars (the second with
an offset centre of gravity); the statics of a car at rest; the energy balance of an undamped
car on an undamped deck.

Model differences, and how the comparison treats them.  The reference's wheelsets follow the
deck in permanent (bilateral) contact and cross the kink at a deck end (rigid ground next to
the rotated beam end) with an instantaneous impulse that the support takes; railbridge's
contact is unilateral: there a wheelset flies for 1-2 ms and lands with a plastic impact a
few cm inside the deck, which rings the deck's high modes (not damped by Newmark's
trapezoidal rule).  That ringing reaches every wheelset on the deck (measured at 300 km/h,
160 elements, 0.25 ms: 2.3 % of the static load on the other axle of the bogie that lands)
and has decayed below
0.5 % of the contact force's dynamic range 30 ms later.  Contact forces are therefore
compared outside the 30 ms after any wheelset's entry or exit (what is left is 72-84 %
of the run); deflections and body accelerations, which the landings barely disturb, over
the whole run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import modal_multibody as MB
from railbridge.fe.static import static_displacement
from railbridge.integrate.base import Observation
from railbridge.interaction.stepping import integrate_vehicles
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.cars import GRAVITY, Cars
from railbridge.model.profile import Profile
from railbridge.model.train import Train
from railbridge.solve import prepare, run

L, E, I, MASS = 23.5, 40e9, 0.4835, 21080.0
EI = E * I
RAYLEIGH = (0.235, 3.64e-4)
S103 = MB.s103_intermediate_car()
N_MODES = 20  # tests/test_modal_multibody.py: 20 -> 40 modes changes every output < 0.05 %
# FE side: 80 elements (0.29 m) and dt = 0.25 ms.  Measured against the reference at 300 km/h
# (deflection / body acceleration / contact force, normalised as in _compare):
#   40 el., 1 ms: 3.4e-4 / 1.6e-3 / 1.2e-2;  80 el., 0.5 ms: 9.6e-5 / 1.4e-3 / 5.5e-3;
#   80 el., 0.25 ms: 1.7e-4 / 1.1e-3 / 6.5e-3;  160 el., 0.125 ms: 1.5e-4 / 1.1e-3 / 6.8e-3.
# Converged: what is left is the model difference at the kinks.  Until the third axle
# enters (the first two enter a deck at rest or barely deflected, where the kink is
# negligible) the two agree to 4e-5 in body acceleration and 9e-6 in deflection; the
# deviations appear with the landings after the later entries and exits.
ELEMENTS, DT = 80, 2.5e-4
SETTLE = 0.030  # s after every entry/exit left out of the contact-force comparison (module doc)


def rb_cars(cars: list[MB.Car]) -> Cars:
    """The reference's cars as railbridge ``Cars`` (same offsets behind the first axle)."""
    f = lambda name: [getattr(c, name) for c in cars for _ in (0, 1)]  # noqa: E731 - per bogie
    return Cars(
        bogie_x=[x for c in cars for x in (c.x_b1, c.x_b2)], bogie_mass=f("m_b"), bogie_pitch_inertia=f("I_b"),
        wheelbase=f("wheelbase"), wheelset_mass=f("m_w"), primary_stiffness=f("k1"), primary_damping=f("c1"),
        body_x=[c.x_cg for c in cars], body_mass=[c.m_c for c in cars], body_pitch_inertia=[c.I_c for c in cars],
        body_bogies=[[2 * i, 2 * i + 1] for i in range(len(cars))],
        secondary_stiffness=[[c.k2] * 2 for c in cars], secondary_damping=[[c.c2] * 2 for c in cars],
        labels=tuple(f"car {i + 1}" for i in range(len(cars))),
    )


def _case(cars: list[MB.Car], *, span=L, damping=RAYLEIGH, elements=ELEMENTS, dt=DT, integrator="newmark",
          integrator_parameters=None, free_vibration=0.5) -> Case:
    c = rb_cars(cars)
    train = Train("S-103 cars", c.axle_offsets, c.static_loads(), source="vehicles.md", cars=c)
    bridge = Bridge(spans=(span,), E=E, I=I, mass=MASS, damping=RayleighDamping(*damping),
                    element_length=span / elements)
    analysis = Analysis(integrator=integrator, integrator_parameters=integrator_parameters or {}, dt=dt,
                        free_vibration=free_vibration)
    return Case("multibody validation", bridge, train, analysis, (OutputPoint("midspan", span / 2),),
                train_model="multibody")


def _compare(cars: list[MB.Car], speed_kmh: float, record_property) -> dict:
    """Run both; the deviations (module docstring): deflection and body accelerations as the
    largest difference over the largest reference value; contact forces as the largest
    difference outside the settle windows over the reference's largest dynamic part
    max |F - P| (the static load P itself is trivially right; 1 % of max |F| would allow
    ~1.5 kN, a fifth to a half of the dynamic part), and over max |F| for the record."""
    r = run(_case(cars), speed_kmh)
    v = speed_kmh / 3.6
    ref = MB.simulate(L, EI, MASS, cars, v, float(r.t[-1]), n_modes=N_MODES, rayleigh=RAYLEIGH, t_eval=r.t)
    veh = r.vehicles
    assert veh.contact_force.shape == ref.F.shape and veh.body_acceleration.shape == ref.body_acc.shape
    np.testing.assert_allclose(veh.static_load, ref.static_loads, rtol=1e-12)
    # the recorded body points are the reference's: front bogie, centre, rear bogie (x at t = 0)
    np.testing.assert_allclose(veh.body_points_x, -np.concatenate([c.body_points for c in cars]), atol=1e-9)
    w, wr = r.displacement[:, 0], ref.w
    dev = {"deflection": np.abs(w - wr).max() / np.abs(wr).max(),
           "body_acceleration": np.abs(veh.body_acceleration - ref.body_acc).max() / np.abs(ref.body_acc).max()}
    s = np.concatenate([c.axle_offsets for c in cars])
    kinks = np.concatenate([s / v, (L + s) / v])
    keep = np.ones(r.t.size, dtype=bool)
    for te in kinks:
        keep &= ~((r.t > te - 0.5 * DT) & (r.t < te + SETTLE))
    assert keep.mean() > 0.7
    record_property("compared_fraction", float(keep.mean()))
    dF = np.abs(veh.contact_force - ref.F)[keep].max()
    dev["contact_force"] = dF / np.abs(ref.F - ref.static_loads)[keep].max()
    dev["contact_force_of_max"] = dF / np.abs(ref.F).max()
    for k, x in dev.items():
        record_property(k, float(x))
    return dev


@pytest.mark.parametrize("speed_kmh", [150.0, 220.0, 300.0])
def test_one_car_against_modal_reference(speed_kmh, record_property):
    """Mid-span deflection and body accelerations (front bogie, centre, rear bogie) within
    0.5 %, contact forces within 1 % of their dynamic part.  Measured (deflection / body
    acceleration / contact force of the dynamic part, of max |F|):
    150 km/h 1.1e-5 / 1.3e-4 / 4.5e-3, 7.3e-5; 220 km/h 7.3e-5 / 6.9e-4 / 3.0e-3, 1.3e-4;
    300 km/h 1.7e-4 / 1.1e-3 / 6.5e-3, 2.1e-4 (the largest contact-force deviation, 33 N,
    is a smooth offset on the rear axle 40 ms after its landing, the same against a 40-mode
    reference)."""
    dev = _compare([S103], speed_kmh, record_property)
    assert dev["deflection"] < 5e-3
    assert dev["body_acceleration"] < 5e-3
    assert dev["contact_force"] < 1e-2


def test_two_cars_offset_centre_of_gravity_against_modal_reference(record_property):
    """Two coupled-length cars (24.775 m apart), the second with its body CG 1.5 m behind
    mid-bogies and its own inertias, at 250 km/h: the same tolerances (measured 1.6e-4 /
    9.9e-4 / 2.3e-3)."""
    second = S103.replace(x_cg=S103.x_cg + 1.5, I_c=1.7e6, I_b=2000.0, c2=60e3).shifted(24.775)
    dev = _compare([S103, second], 250.0, record_property)
    assert dev["deflection"] < 5e-3
    assert dev["body_acceleration"] < 5e-3
    assert dev["contact_force"] < 1e-2


def test_static_axle_loads_and_held_frequencies():
    """Cars.static_loads() is the hand lever rule (centred and offset CG, two cars), and the
    frequencies with the wheelsets held are the reference's 6 x 6 eigen-analysis."""
    second = S103.replace(x_cg=S103.x_cg + 1.5, I_c=1.7e6, I_b=2000.0).shifted(24.775)
    cars = [S103, second]
    c = rb_cars(cars)
    lever = []
    for car in cars:
        lb = car.x_b2 - car.x_b1
        front = car.m_c * (car.x_b2 - car.x_cg) / lb  # body mass on the front bogie
        rear = car.m_c - front
        lever += [(front + car.m_b) / 2 + car.m_w] * 2 + [(rear + car.m_b) / 2 + car.m_w] * 2
    np.testing.assert_allclose(c.static_loads(), np.array(lever) * GRAVITY, rtol=1e-12)
    np.testing.assert_allclose(c.static_loads(), np.concatenate([x.static_loads() for x in cars]), rtol=1e-12)
    assert c.static_loads()[:4] == pytest.approx(np.full(4, (47800 + 2 * 3500 + 4 * 1800) * GRAVITY / 4), rel=1e-13)
    np.testing.assert_allclose(c.axle_offsets, np.concatenate([x.axle_offsets for x in cars]), atol=1e-12)
    expected = np.sort(np.concatenate([MB.held_frequencies_hz(x) for x in cars]))
    np.testing.assert_allclose(np.sort(c.body_frequencies_hz()), expected, rtol=1e-9)


def test_car_at_rest_on_the_deck_is_static():
    """A car (CG 2 m behind mid-bogies) standing on the deck: railbridge's static solver under
    Cars.static_loads() gives the closed-form deflection of the four point loads, and the
    multibody path, started at rest on the unloaded deck and integrated until it has settled
    (first mode critically damped, Bathe's scheme damping the unresolved FE modes, stronger
    secondary dampers), ends on that deflection with contact forces equal to the static axle
    loads: both to round-off (measured: static solver 2e-11 from the closed form, the settled
    deflection 5e-12 from it, contact forces 7e-13 from the static loads)."""
    car = S103.replace(x_cg=S103.x_cg + 2.0, c2=250e3)
    x_front = 21.5  # axles at 21.5, 19, 4.125, 1.625 m
    omega1 = (math.pi / L) ** 2 * math.sqrt(EI / MASS)
    case = _case([car], damping=(2 * omega1, 0.0), elements=40, dt=2e-3, integrator="bathe")
    p = prepare(case)
    s, vs = p.structure, p.vehicles
    pos0 = x_front - case.train.cars.axle_offsets
    loads = case.train.cars.static_loads()
    u = static_displacement(s, pos0, loads)
    # no load inside the elements of these points: the exact deflection is cubic there, and the
    # Hermite elements' nodal values exact, so the interpolated values are exact too
    idx, w = s.observe("deck", [5.0, L / 2, 18.0])
    w_static = np.sum(w * u[idx], axis=1)
    closed = MB.static_deflection(np.array([5.0, L / 2, 18.0]), L, EI, [car], x_front)
    np.testing.assert_allclose(w_static, closed, rtol=1e-9)
    # the multibody path at (practically) zero speed: 1e-9 m/s moves the car 6 nm in 6 s
    h = integrate_vehicles(p.integrator, vs, s.running_x, s.running_dofs, pos0, 1e-9, Profile.none(), 2e-3, 3000,
                           p.observation)
    assert h.displacement[-1, 0] == pytest.approx(closed[1], rel=1e-9)
    np.testing.assert_allclose(h.contact_force[-1], loads, rtol=1e-9)


def _dense(ab: np.ndarray) -> np.ndarray:
    """Full symmetric matrix of an upper band storage (ab[u + i - j, j] = A[i, j])."""
    u, n = ab.shape[0] - 1, ab.shape[1]
    A = np.zeros((n, n))
    for d in range(u + 1):
        j = np.arange(d, n)
        A[j - d, j] = ab[u - d, d:]
        A[j, j - d] = ab[u - d, d:]
    return A


def _hermite_slope(line_x, line_dofs, U, s):
    """w_x at the positions s (n_t, K) from the nodal histories U (n_t, n_dof) of a Hermite
    line (w, theta = w_x per node, -1 = fixed); 0 off the line.  Written here from the cubic
    Hermite shape functions, not railbridge's."""
    n_t = U.shape[0]
    Uz = np.concatenate([U, np.zeros((n_t, 1))], axis=1)  # DOF -1 reads 0
    rows = np.arange(n_t)
    out = np.zeros(s.shape)
    for k in range(s.shape[1]):
        x = s[:, k]
        e = np.clip(np.searchsorted(line_x, x, side="right") - 1, 0, line_x.size - 2)
        h = line_x[e + 1] - line_x[e]
        xi = (x - line_x[e]) / h
        w1, t1 = Uz[rows, line_dofs[e, 0]], Uz[rows, line_dofs[e, 1]]
        w2, t2 = Uz[rows, line_dofs[e + 1, 0]], Uz[rows, line_dofs[e + 1, 1]]
        slope = (6 * (xi * xi - xi) / h) * (w1 - w2) + (1 - 4 * xi + 3 * xi * xi) * t1 + (3 * xi * xi - 2 * xi) * t2
        out[:, k] = np.where((x >= line_x[0]) & (x <= line_x[-1]), slope, 0.0)
    return out


def test_energy_balance_undamped(record_property):
    """Undamped car (c1 = c2 = 0) on an undamped 40 m deck, started at rest on the deck (no
    deck-end kink: the unilateral landing there dissipates) and driven at 300 km/h: eq. (12)
    of modal_multibody, E_beam + E_veh - sum P r + int v sum F w_x dt = 0, with the energies
    from railbridge's final state and matrices and the drive work from its contact forces and
    deck slopes (trapezoidal rule).  Holds to 4.6e-5 of the load potential at dt = 0.25 ms
    (the residual comes from the first steps, the sudden loading: 0.034 J after 57 ms,
    0.042 J after 230 ms) and converges with dt (1.6e-5, 2.9 times smaller, at half the
    step)."""
    span, x_front = 40.0, 20.5
    car = S103.replace(c1=0.0, c2=0.0)
    v = 300 / 3.6
    residuals = []
    for dt in (2.5e-4, 1.25e-4):
        case = _case([car], span=span, damping=(0.0, 0.0), elements=80, dt=dt)
        p = prepare(case)
        s, vs = p.structure, p.vehicles
        n_s = vs.n_structure
        M, K = _dense(vs.system.mass), _dense(vs.system.stiffness)
        assert not np.any(vs.system.damping)
        pos0 = x_front - case.train.cars.axle_offsets
        n_steps = int(round((span - 0.5 - x_front) / v / dt))
        rel = []
        for n in (n_steps // 4, n_steps // 2, n_steps):
            h = integrate_vehicles(p.integrator, vs, s.running_x, s.running_dofs, pos0, v, Profile.none(), dt, n,
                                   Observation.of_dofs(np.arange(n_s)))
            u, ud = h.final.u, h.final.v
            e_mech = 0.5 * ud @ M @ ud + 0.5 * u @ K @ u - vs.gravity @ u
            slope = _hermite_slope(s.running_x, s.running_dofs, h.displacement, pos0[None, :] + v * h.t[:, None])
            work = MB.drive_work(h.t, v, h.contact_force, slope)[-1]
            scale = abs(vs.gravity @ u)  # the largest term
            rel.append((e_mech + work) / scale)
        assert abs(work) > 0.2 * scale  # at the end the drive's work is no small correction
        residuals.append(np.abs(rel).max())
    record_property("energy_residual_rel", [float(x) for x in residuals])
    assert residuals[0] < 1e-4
    assert residuals[1] < residuals[0] / 2.5
