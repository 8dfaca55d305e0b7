"""Multibody cars in the interaction path: the quarter-car limit against the per-axle model,
the static axle loads, and the Hertz contact law (issue 13).

The independent modal reference (modal superposition + DOP853) is in
tests/test_multibody_validation.py.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import railbridge
from railbridge.interaction.vehicle_system import multibody_system
from railbridge.model.cars import GRAVITY, CarMatrices, Cars
from railbridge.model.contact_law import HertzContact
from railbridge.model.train import Train
from railbridge.model.vehicles import Vehicles
from railbridge.solve import prepare, run

L_B, WB = 17.375, 2.5  # AVE S-103 bogie centres and wheelbase [m] (vehicles.md)


def ave_car(cg_offset=0.0) -> Cars:
    """One AVE S-103 intermediate car (vehicles.md), first axle at 0."""
    return Cars(
        bogie_x=[WB / 2, WB / 2 + L_B], bogie_mass=[3500.0] * 2, bogie_pitch_inertia=[1715.0] * 2,
        wheelbase=[WB] * 2, wheelset_mass=[1800.0] * 2, primary_stiffness=[2.4e6] * 2, primary_damping=[20e3] * 2,
        body_x=[WB / 2 + L_B / 2 + cg_offset], body_mass=[47800.0], body_pitch_inertia=[1957888.0],
        body_bogies=[[0, 1]], secondary_stiffness=[[0.7e6] * 2], secondary_damping=[[40e3] * 2],
    )


@pytest.fixture(scope="module")
def base_case():
    return railbridge.load_case(railbridge.examples_dir() / "reference-viaduct-interaction.toml") \
        if hasattr(railbridge, "examples_dir") else _example()


def _example():
    from pathlib import Path

    return railbridge.load_case(Path(railbridge.__file__).parent / "examples" / "reference-viaduct-interaction.toml")


def _with(case, cars: Cars, **kw):
    train = Train("car", cars.axle_offsets, cars.static_loads(), vehicles=cars.per_axle(), cars=cars)
    return dataclasses.replace(case, train=train, **kw)


def test_static_axle_loads_follow_the_lever_rule():
    """Centred body: a quarter of the car on each axle; a body centre of gravity 2 m behind
    mid-bogies moves (2 / 17.375) of the body weight to the rear bogie (lever rule)."""
    mb, mg, mw = 47800.0, 3500.0, 1800.0
    np.testing.assert_allclose(ave_car().static_loads(), (mb + 2 * mg + 4 * mw) * GRAVITY / 4, rtol=1e-13)
    p = ave_car(2.0).static_loads()
    front = (mb * (L_B / 2 - 2.0) / L_B / 2 + mg / 2 + mw) * GRAVITY
    rear = (mb * (L_B / 2 + 2.0) / L_B / 2 + mg / 2 + mw) * GRAVITY
    np.testing.assert_allclose(p, [front, front, rear, rear], rtol=1e-12)
    assert ave_car().matrices().bandwidth == 4


def test_articulated_pair_shares_a_bogie():
    """Two bodies on three bogies (Jacobs): each body end carries half its body's weight, the
    shared bogie two halves."""
    cars = Cars(
        bogie_x=[1.5, 20.2, 38.9], bogie_mass=[2900.0] * 3, bogie_pitch_inertia=[2508.0] * 3, wheelbase=[3.0] * 3,
        wheelset_mass=[1900.0] * 3, primary_stiffness=[2.0e6] * 3, primary_damping=[12e3] * 3,
        body_x=[10.85, 29.55], body_mass=[22525.0, 22525.0], body_pitch_inertia=[8.1e5] * 2,
        body_bogies=[[0, 1], [1, 2]], secondary_stiffness=[[5.8e5, 2.9e5], [2.9e5, 5.8e5]],
        secondary_damping=[[0.0, 0.0], [0.0, 0.0]],
    )
    p = cars.static_loads() / GRAVITY
    end = 22525.0 / 2 / 2 + 2900.0 / 2 + 1900.0
    mid = 22525.0 / 2 + 2900.0 / 2 + 1900.0
    np.testing.assert_allclose(p, [end, end, mid, mid, end, end], rtol=1e-12)
    assert cars.shared_bogies.tolist() == [False, True, False]


def _quarter_cars(v: Vehicles) -> CarMatrices:
    """The per-axle model as a multibody system: per axle a wheel and a body (bounce only,
    "pinned" to one axle: no pitch, no bogie), in the DOF order of the per-axle system."""
    n = 2 * v.n_axles
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    for k in range(v.n_axles):
        w, b = 2 * k, 2 * k + 1
        M[w, w], M[b, b] = v.wheel_mass[k], v.sprung_mass[k]
        for A, c in ((K, v.stiffness[k]), (C, v.damping[k])):
            A[w, w] += c
            A[b, b] += c
            A[w, b] -= c
            A[b, w] -= c
    rest = np.zeros((n, v.n_axles))
    rest[0::2, :] = np.eye(v.n_axles)
    rest[1::2, :] = np.eye(v.n_axles)
    return CarMatrices(M, C, K, np.arange(0, n, 2), ("wheelset", "body z") * v.n_axles,
                       np.column_stack([np.arange(1, n, 2), np.arange(1, n, 2)]), np.column_stack([np.ones(n // 2), np.zeros(n // 2)]),
                       np.zeros(n // 2), rest)


@pytest.mark.parametrize("track", [False, True])
def test_quarter_car_limit_equals_the_sprung_mass_model(base_case, track):
    """A multibody system of rigid bodies each pinned to one axle runs through the multibody
    path (statics, band insertion, recorded points, initial state) and gives the per-axle
    sprung-mass model's results to round-off."""
    case = base_case if track else dataclasses.replace(base_case, track=None)
    case = dataclasses.replace(case, train_model="sprung-mass")
    per_axle = prepare(case)
    m = _quarter_cars(case.train.vehicles)
    np.testing.assert_allclose(m.static_loads(), case.train.vehicles.weights, rtol=1e-14)
    quarter = dataclasses.replace(per_axle, vehicles=multibody_system(
        per_axle.structure.system, per_axle.structure.running_dofs, m))
    a, b = run(case, 230.0, per_axle), run(case, 230.0, quarter)
    assert b.vehicles.sprung_acceleration is None
    scale = np.abs(a.displacement).max()
    assert np.abs(a.displacement - b.displacement).max() < 1e-11 * scale
    np.testing.assert_allclose(b.vehicles.contact_force, a.vehicles.contact_force, rtol=0, atol=1e-9 * a.vehicles.static_load.max())
    np.testing.assert_allclose(b.vehicles.body_acceleration, a.vehicles.sprung_acceleration, rtol=0,
                               atol=1e-9 * np.abs(a.vehicles.sprung_acceleration).max())


def test_a_car_at_rest_on_the_deck_deflects_it_statically(base_case):
    """A car standing on the bare deck, its wheelsets tied to the deck (the rigid contact):
    the static solve of the assembled structure + car system gives the axle loads as contact
    forces and the closed-form mid-span deflection of four point loads on a simply supported
    beam, ``P a (3 L^2 - 4 a^2) / (48 EI)`` (exact at the nodes for Hermite beam elements)."""
    import scipy.linalg

    from railbridge.integrate.banded import band_to_sparse

    case = _with(dataclasses.replace(base_case, track=None), ave_car(0.7), train_model="multibody")
    p = prepare(case)
    vs, st = p.vehicles, p.structure
    L, EI = case.bridge.length, case.bridge.EI
    offs = case.train.cars.axle_offsets
    x = L / 2 + offs[-1] / 2 + 0.37 - offs  # the car near mid-span, axles off the nodes
    K = band_to_sparse(vs.system.stiffness).toarray()
    idx, w = st.observe("deck", x)
    B = np.zeros((x.size, K.shape[0]))
    for k in range(x.size):
        B[k, vs.wheel_dofs[k]] = 1.0
        np.add.at(B[k], idx[k], -w[k])
    n = K.shape[0]
    A = np.block([[K, B.T], [B, np.zeros((x.size, x.size))]])
    sol = scipy.linalg.solve(A, np.concatenate([vs.gravity, np.zeros(x.size)]))
    lam = sol[n:]
    np.testing.assert_allclose(lam, case.train.cars.static_loads(), rtol=1e-9)
    a = np.minimum(x, L - x)
    w_mid = float(np.sum(lam * a * (3 * L**2 - 4 * a**2) / (48 * EI)))
    mid = st.observe("deck", [L / 2])
    w_fe = float(np.sum(mid[1][0] * sol[mid[0][0]]))
    assert w_fe == pytest.approx(w_mid, rel=1e-9)


def test_hertz_agrees_with_rigid_contact_on_smooth_track(base_case):
    """On smooth track (Model of the interaction example, no irregularity) a Hertz contact
    changes the deck response by the compliance of a ~3e9 N/m spring: measured 0.0005 % at
    dt = 0.5 ms; asserted within 0.5 % (issue 13) for deflection and car-body acceleration."""
    base = dataclasses.replace(base_case, analysis=dataclasses.replace(base_case.analysis, dt=5e-4))
    rigid = run(_with(base, ave_car(), train_model="multibody"), 250.0)
    hertz = run(_with(base, ave_car(), train_model="multibody", contact=HertzContact()), 250.0)
    w_r, w_h = np.abs(rigid.displacement[:, 0]).max(), np.abs(hertz.displacement[:, 0]).max()
    assert w_h == pytest.approx(w_r, rel=5e-3)
    assert hertz.vehicles.max_body_acceleration == pytest.approx(rigid.vehicles.max_body_acceleration, rel=5e-3)
    assert hertz.vehicles.min_contact_force == pytest.approx(rigid.vehicles.min_contact_force, rel=0.01)


def test_hertz_deck_end_forces_converge_with_dt(base_case):
    """Without track the deck end is a kink next to rigid ground: a rigid wheel flies and
    lands with an impulse whose peak force grows as dt shrinks (507 / 635 / 828 kN at dt = 1 /
    0.5 / 0.25 ms); a Hertz wheel's forces are physical and converge, so they are reported
    as the kinks' own extremes (each kink's zone, kept apart from the headline as with rigid
    contact: issue 22 item 9).  Measured at 250 km/h, dt = 0.5 / 0.25 / 0.125 ms: largest
    force 276.5 / 281.0 / 282.9 kN, smallest 43.8 / 39.8 / 39.2 kN (62.5 us: 283.3, 39.0).
    Asserted: the peak within 5 % on halving dt from 0.5 ms (issue 13), the smallest within
    5 % on halving from 0.25 ms (the step the dt guard asks for)."""
    base = dataclasses.replace(base_case, track=None)
    out = {}
    for dt in (5e-4, 2.5e-4, 1.25e-4):
        c = _with(dataclasses.replace(base, analysis=dataclasses.replace(base.analysis, dt=dt)), ave_car(),
                  train_model="multibody", contact=HertzContact())
        v = run(c, 250.0).vehicles
        s = v.summarize()
        kinks = s.kink_events
        out[dt] = (min(e.min_contact_force for e in kinks), max(e.max_contact_force for e in kinks))
        # the deck-end impact is the kinks': their extremes and the headline's together are
        # those of the whole window
        assert max(out[dt][1], s.max_contact_force) == np.where(v.in_window, v.contact_force, 0.0).max()
        assert min(out[dt][0], s.min_contact_force) == np.where(v.in_window, v.contact_force, np.inf).min()
    assert out[2.5e-4][1] > 1.5 * ave_car().static_loads().max()  # a real dynamic increment at the joint
    assert abs(out[2.5e-4][1] / out[5e-4][1] - 1) < 0.05
    assert abs(out[1.25e-4][0] / out[2.5e-4][0] - 1) < 0.05


def test_hertz_constants():
    """vehicles.md: G = 4.57e-8 R^-0.149; k_H = 1.5 P^(1/3) / G per wheel, 1.3-1.6e9 N/m for
    70-100 kN a wheel; an axle is two wheels in parallel."""
    h = HertzContact(0.46)
    assert h.wheel_constant == pytest.approx(4.57e-8 * 0.46 ** -0.149, rel=1e-14)
    k_wheel = 1.5 * 100e3 ** (1 / 3) / h.wheel_constant
    assert 1.3e9 < k_wheel < 1.6e9
    assert h.stiffness(200e3) == pytest.approx(2 * k_wheel, rel=1e-12)
    assert h.static_compression(200e3) == pytest.approx(h.wheel_constant * 100e3 ** (2 / 3), rel=1e-12)
    with pytest.raises(ValueError, match="wheel_radius"):
        HertzContact(46.0)


@pytest.mark.slow
def test_bundled_vehicle_model_study(tmp_path, capsys):
    """The AVE S-103 study end to end (README "Vehicle models compared"): multibody cars lower
    the resonant deflection far less than per-axle sprung masses (measured 43.3 / 26.0 / 37.1 mm
    at 240-245 km/h), the multibody envelope carries the car-body acceleration and the report
    is written."""
    import json

    from railbridge.cli import main

    assert main(["example", "ave-vehicle-models-study", "--out", str(tmp_path)]) == 0
    out = tmp_path / "ave"
    assert main(["study", str(tmp_path / "ave-vehicle-models-study.toml"), "--out", str(out)]) == 0
    peak = {}
    for m in ("moving-loads", "sprung-mass", "multibody"):
        s = json.loads((out / "cases" / m / "summary.json").read_text())
        peak[m] = s["governing"]["midspan"]["max_displacement_m"]
    assert peak["moving-loads"] == pytest.approx(43.3e-3, rel=0.01)
    assert peak["sprung-mass"] == pytest.approx(26.0e-3, rel=0.01)
    assert peak["multibody"] == pytest.approx(37.1e-3, rel=0.01)
    vg = json.loads((out / "cases" / "multibody" / "summary.json").read_text())["vehicles_governing"]
    assert vg["max_body_acceleration_ms2"] == pytest.approx(2.32, rel=0.02)
    assert vg["comfort_level"] == "not acceptable" and vg["max_sprung_acceleration_ms2"] is None
    header = (out / "cases" / "multibody" / "envelope.csv").read_text().splitlines()[0].split(",")
    assert "max_body_acceleration_ms2" in header and "max_sprung_acceleration_ms2" not in header
    assert main(["report", str(out)]) == 0
    assert "car-body acc" in (out / "report.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("integrator", ["newmark", "hht-alpha", "generalized-alpha", "central-difference",
                                        "wilson-theta", "bathe"])
@pytest.mark.parametrize("contact", [None, HertzContact()], ids=["rigid", "hertz"])
def test_every_integrator_carries_multibody_cars(base_case, integrator, contact):
    """Each scheme's contact kernel with a multibody car on the bare deck (central difference
    with its critical step): deck deflection and car-body acceleration within 0.5 % of HHT-alpha
    at dt = 0.25 ms (measured: within 0.05 %)."""
    from railbridge.errors import UnstableStepError

    def case(name, dt):
        a = dataclasses.replace(base_case.analysis, integrator=name, integrator_parameters={}, dt=dt)
        return _with(dataclasses.replace(base_case, track=None, analysis=a), ave_car(), train_model="multibody",
                     contact=contact)

    ref = run(case("hht-alpha", 2.5e-4), 250.0)
    try:
        r = run(case(integrator, 2.5e-4), 250.0)
    except UnstableStepError as exc:  # an explicit scheme refused above its critical step (80 us)
        assert integrator == "central-difference" and "critical dt" in str(exc)
        r = run(case(integrator, 7.5e-5), 250.0)
    w, w0 = np.abs(r.displacement[:, 0]).max(), np.abs(ref.displacement[:, 0]).max()
    assert w == pytest.approx(w0, rel=5e-3)
    assert r.vehicles.max_body_acceleration == pytest.approx(ref.vehicles.max_body_acceleration, rel=5e-3)


@pytest.mark.parametrize("track_model", ["I", "II", "III"])
def test_multibody_cars_on_every_track_model_over_an_irregular_rail(tmp_path, track_model):
    """An AVE car on each track model over a 6 m, 2 mm cosine dip on the bridge: rigid and
    Hertz contact give the same deck deflection and car-body acceleration (within 0.5 %), and
    the wheelsets follow the running surface: the dip (11.6 Hz at 250 km/h) unloads them (the
    bodies, isolated by the secondary suspension, hardly feel it)."""
    from pathlib import Path

    text = (Path(railbridge.__file__).parent / "examples" / "reference-viaduct-interaction.toml").read_text()
    text = text.replace('model = "III"', f'model = "{track_model}"').replace("dt = 0.001 ", "dt = 0.00025 ")
    dip = text.replace("[analysis]", '[track.irregularity]\nkind = "cosine"\nwavelength = 6.0\namplitude = 0.002\n'
                       "start = 8.0\n\n[analysis]")
    cases = {}
    for name, t in (("smooth", text), ("dip", dip)):
        (tmp_path / f"{name}.toml").write_text(t)
        cases[name] = railbridge.load_case(tmp_path / f"{name}.toml")
    assert cases["dip"].irregularity is not None and cases["dip"].analysis.dt == 2.5e-4
    smooth = run(_with(cases["smooth"], ave_car(), train_model="multibody"), 250.0)
    out = {k: run(_with(cases["dip"], ave_car(), train_model="multibody", contact=c), 250.0)
           for k, c in (("rigid", None), ("hertz", HertzContact()))}
    w = {k: np.abs(r.displacement[:, 0]).max() for k, r in out.items()}
    assert w["hertz"] == pytest.approx(w["rigid"], rel=5e-3)
    bv = {k: r.vehicles.max_body_acceleration for k, r in out.items()}
    assert bv["hertz"] == pytest.approx(bv["rigid"], rel=5e-3)
    assert out["rigid"].vehicles.min_contact_force < 0.95 * smooth.vehicles.min_contact_force
    assert out["hertz"].vehicles.min_contact_force == pytest.approx(out["rigid"].vehicles.min_contact_force, rel=0.02)
