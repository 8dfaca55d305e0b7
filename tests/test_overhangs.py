"""Decks that overhang their end supports (issue 16, item 2: supports at any position).

x runs from the deck's left end (x = 0, a free end when the deck overhangs) to its right
end (``Bridge.length``); the supports sit at the left overhang plus the cumulated spans.
Checked here: static deflections and reactions against the closed forms of a beam
overhanging its supports (exact for Hermite elements, so to rounding), natural frequencies
against the exact transfer-matrix solution (tests/beam_transfer.py, independent of
railbridge), moving loads over such a deck (the discrete energy balance of the undamped
passage, zero loads, the modal solver against the time integration), the case-file key and
its refusals.  Measured numbers are in docs/validation.md ("Decks with overhangs").
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import tomllib

from beam_transfer import INF, bridge_frequencies, frequencies
from railbridge.errors import CaseError
from railbridge.fe.eigen import eigenmodes
from railbridge.fe.reactions import vertical_reactions
from railbridge.fe.shape import add_moving_forces
from railbridge.fe.static import static_displacement
from railbridge.fe.structure import build_structure
from railbridge.integrate import make_integrator
from railbridge.integrate.banded import band_to_sparse
from railbridge.integrate.base import MovingForces, Observation, State, StateObservation
from railbridge.io.case_file import parse_case as _parse
from railbridge.model.analysis import OutputPoint
from railbridge.model.bridge import Bridge, RatioDamping, RayleighDamping
from railbridge.model.case import Case
from railbridge.passage import start_position
from railbridge.solve import run, run_many

E, I_, MASS = 35e9, 0.5, 15000.0
EI = E * I_
D = RatioDamping(0.01)


def deck(spans, overhangs, *, I=I_, mass=MASS, rot=(), sup=(), pm=(), h=None, damping=D):
    """A Bridge with a section per span (``I``, ``mass`` one or one per span)."""
    I, mass = np.broadcast_to(I, len(spans)), np.broadcast_to(mass, len(spans))
    ref = int(np.argmax(spans))
    f = tuple((1.0, I[j] / I[ref], mass[j] / mass[ref]) for j in range(len(spans)))
    return Bridge(tuple(spans), E, float(I[ref]), float(mass[ref]), damping, sup, h, None, None, f, rot, pm,
                  overhangs)


def deflection(s, u, x):
    idx, w = s.observe("deck", np.atleast_1d(x))
    return np.einsum("ij,ij->i", w, u[idx])


# --- statics: closed forms ------------------------------------------------------------------

@pytest.mark.parametrize("a", [2.0, 5.0, 8.0])
def test_tip_load_on_an_overhang_against_the_closed_form(a):
    """Span L = 20 m overhanging its right support by a, load P at the free end: the tip
    deflects P a^2 (L + a) / (3 EI) (Roark, beam overhanging one support), the span rises by
    P a x (L^2 - x^2) / (6 EI L) (x from the left support), the left bearing is pulled up by
    P a / L and the right one carries P (L + a) / L.  Hermite elements with consistent loads
    are exact at the nodes for point loads, so the tolerance is rounding (1e-9)."""
    L, P = 20.0, 100e3
    s = build_structure(deck([L], (0.0, a)))
    assert s.mesh.x[-1] == pytest.approx(L + a) and s.mesh.x[s.mesh.support_nodes].tolist() == [0.0, L]
    u = static_displacement(s, [L + a], [P])
    tip = P * a**2 * (L + a) / (3 * EI)
    assert deflection(s, u, L + a)[0] == pytest.approx(tip, rel=1e-9)
    x = s.mesh.x[s.mesh.x <= L]
    span = -P * a * x * (L**2 - x**2) / (6 * EI * L)  # upward: negative (w positive downward)
    assert np.abs(deflection(s, u, x) - span).max() < 1e-9 * tip
    r = vertical_reactions(s, u, [L + a], [P])
    assert r["deck_support_0"] == pytest.approx(-P * a / L, rel=1e-9)
    assert r["deck_support_1"] == pytest.approx(P * (L + a) / L, rel=1e-9)


def test_left_overhang_mirrors_the_right_one():
    """The same beam mirrored: overhang on the left, x = 0 at its free end, the supports at
    a and a + L; a load at the free end (x = 0) deflects it by the same P a^2 (L + a) / 3EI, and
    a load at mid-span lifts it by theta a = P L^2 a / (16 EI)."""
    L, a, P = 20.0, 5.0, 100e3
    s = build_structure(deck([L], (a, 0.0)))
    assert s.mesh.x[s.mesh.support_nodes].tolist() == [a, a + L]
    u = static_displacement(s, [0.0], [P])
    assert deflection(s, u, 0.0)[0] == pytest.approx(P * a**2 * (L + a) / (3 * EI), rel=1e-9)
    u = static_displacement(s, [a + L / 2], [P])
    assert deflection(s, u, 0.0)[0] == pytest.approx(-P * L**2 * a / (16 * EI), rel=1e-9)
    assert deflection(s, u, a + L / 2)[0] == pytest.approx(P * L**3 / (48 * EI), rel=1e-9)


def test_overhang_beyond_a_clamped_support_is_a_cantilever():
    """Clamped left support, 4 m overhang beyond it: w and theta are fixed at the clamp, so the
    overhang is a cantilever whatever the span does: tip load -> P a^3 / (3 EI) (load between
    nodes too), and uniform-beam frequencies that include the clamped-free beam's
    (beta a)^2 = 1.87510^2, 4.69409^2 (within 0.1 % on 0.25 m elements)."""
    a, P = 4.0, 100e3
    s = build_structure(deck([20.0], (a, 0.0), rot=(INF, None)))
    u = static_displacement(s, [0.0], [P])
    assert deflection(s, u, 0.0)[0] == pytest.approx(P * a**3 / (3 * EI), rel=1e-9)
    p = 1.3  # between nodes: the consistent load keeps the nodal values exact
    u = static_displacement(s, [p], [P])
    b = a - p  # cantilever of length a, load at b from the clamp, tip deflection
    assert deflection(s, u, 0.0)[0] == pytest.approx(P * b**2 * (3 * a - b) / (6 * EI), rel=1e-9)
    f_cant = [bl**2 / (2 * math.pi * a**2) * math.sqrt(EI / MASS) for bl in (1.875104069, 4.694091133)]
    exact = reference(s.bridge, 12, f_max=300.0)
    # the automatic mesh (3 elements on the overhang) resolves up to the cut-off, ~30 Hz; the
    # cantilever's second mode at 237 Hz needs a finer one (0.33 % off with 3 elements)
    fine = build_structure(dataclasses.replace(s.bridge, element_length=0.25))
    fe = eigenmodes(fine.system.mass, fine.system.stiffness, 12).frequencies
    for fc in f_cant:
        assert float(np.min(np.abs(exact - fc))) < 1e-9 * fc  # the reference has the cantilever's modes
        assert float(np.min(np.abs(fe - fc))) < 1e-3 * fc


# --- frequencies: the exact transfer-matrix solution -------------------------------------------

def reference(b: Bridge, n=3, f_max=60.0):
    return bridge_frequencies(b, n, f_max=f_max)


def test_reference_solver_has_the_cantilever_closed_form():
    """The transfer-matrix solver's free end, on its own: a clamped-free beam of 6 m has
    (beta a)^2 = 1.87510^2, 4.69409^2, 7.85476^2."""
    a = 6.0
    f = frequencies([(a, EI, MASS)], [{"k": INF, "kr": INF}, {}], 3, f_max=400.0)
    bl = np.array([1.875104069, 4.694091133, 7.854757438])
    np.testing.assert_allclose(f, bl**2 / (2 * math.pi * a**2) * math.sqrt(EI / MASS), rtol=1e-9)


CASES = {
    # one span overhanging both supports
    "both-ends": deck([20.0], (3.0, 5.0)),
    # a long overhang (0.6 L): its own low cantilever mode mixes with the span's
    "long-right": deck([20.0], (0.0, 12.0)),
    # two spans with their own sections, an elastic pier, end cross-girders at the free ends
    "two-spans-masses": deck([15.0, 20.0], (4.0, 6.0), I=[0.35, 0.5], mass=[13000.0, 15000.0],
                             sup=(None, 5e9, None), pm=((0.0, 6000.0), (45.0, 8000.0))),
    # rotational springs at the end supports, elastic bearings, the overhang beyond them
    "restrained-elastic": deck([23.5], (2.0, 2.0), rot=(2e9, 2e9), sup=(2e9, 2e9)),
    # clamped left support with an overhang beyond it (a pier built into the deck)
    "clamped-overhang": deck([20.0], (4.0, 0.0), rot=(INF, None)),
}


@pytest.mark.parametrize("name", list(CASES))
def test_frequencies_match_the_transfer_matrix_solution(name, record_property):
    """FE frequencies (the automatic mesh) against the exact ones: the first three within
    0.1 % (the issue's bound for a converged mesh; measured in docs/validation.md)."""
    b = CASES[name]
    f_fe = build_structure(b).frequencies[:3]
    f_ex = reference(b, 3)
    assert f_ex.size == 3
    record_property("max_rel_error", float(np.max(np.abs(f_fe / f_ex - 1))))
    np.testing.assert_allclose(f_fe, f_ex, rtol=1e-3)


def test_no_overhangs_give_the_deck_of_before_bit_for_bit():
    """overhangs = (0, 0) is the deck without the key: the same mesh and matrices."""
    a = Bridge((20.0, 25.0), E, 0.5, 15000.0, D)
    b = Bridge((20.0, 25.0), E, 0.5, 15000.0, D, overhangs=(0.0, 0.0))
    sa, sb = build_structure(a), build_structure(b)
    assert np.array_equal(sa.mesh.x, sb.mesh.x) and np.array_equal(sa.system.stiffness, sb.system.stiffness)
    assert a.length == 45.0 and a.support_positions.tolist() == [0.0, 20.0, 45.0] and not a.has_overhangs


@pytest.mark.parametrize("side", ["right", "left"])
def test_reference_solver_has_the_tip_mass_closed_form(side):
    """The reference's massed free end (the condition an end cross-girder on an overhang
    uses): a clamped-free beam of 6 m with a tip mass M of half its own has the root of
    1 + cos cosh + (M / m a) beta a (cos sinh - sin cosh) = 0 (Blevins, Formulas for natural
    frequency, Table 8-8); before this test the end-shear sign was wrong (61.4 Hz)."""
    from scipy.optimize import brentq

    a, Mt = 6.0, 0.5 * MASS * 6.0
    r = Mt / (MASS * a)

    def eq(bl):
        return 1 + math.cos(bl) * math.cosh(bl) + r * bl * (math.cos(bl) * math.sinh(bl) - math.sin(bl) * math.cosh(bl))

    bl = brentq(eq, 0.5, 1.875)
    f_exact = bl**2 / (2 * math.pi * a**2) * math.sqrt(EI / MASS)
    clamp, tip = {"k": INF, "kr": INF}, {"mass": Mt}
    joints = [clamp, tip] if side == "right" else [tip, clamp]
    assert frequencies([(a, EI, MASS)], joints, 1, f_max=100.0)[0] == pytest.approx(f_exact, rel=1e-9)


# --- moving loads over a deck with overhangs ----------------------------------------------------

def test_undamped_passage_balances_energy_exactly():
    """A 200 kN force crossing a 3 + 20 + 5 m deck at 30 m/s, no damping, Newmark average
    acceleration: for this scheme E_{n+1} - E_n = (u_{n+1} - u_n) . (F_n + F_{n+1}) / 2
    exactly (E = v M v / 2 + u K u / 2), so the work the force does on the structure, onto a
    free end and off the other, equals its energy at every step, and the energy stays
    constant once it has left; rounding only (measured 1e-13 of the energy, tolerance 1e-9).
    No NaN anywhere, and the energy left behind is that of the structure ringing, > 0."""
    s = build_structure(deck([20.0], (3.0, 5.0), damping=RayleighDamping(0.0, 0.0)))
    n, dt, v, P = s.n_dof, 1e-3, 30.0, 200e3
    pos0 = np.array([-v * dt])  # off the deck at t = 0: the state at rest is in equilibrium
    steps = int((s.mesh.x[-1] - pos0[0]) / v / dt) + 500
    forces = MovingForces(s.running_x, s.running_dofs, pos0, np.array([P]), v)
    h = make_integrator("newmark").integrate_many(s.system, [forces], [State.at_rest(n)], dt, [steps],
                                                  Observation.of_dofs(np.arange(n)), batch_width=1,
                                                  sections=StateObservation.of_velocities(np.arange(n)))[0]
    u, vel = h.displacement, h.sections
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(vel))
    M, K = band_to_sparse(s.system.mass), band_to_sparse(s.system.stiffness)
    energy = 0.5 * np.einsum("ti,ti->t", vel, (M @ vel.T).T) + 0.5 * np.einsum("ti,ti->t", u, (K @ u.T).T)
    F = np.zeros((steps + 1, n))
    for i, t in enumerate(h.t):
        add_moving_forces(float(t), s.running_x, s.running_dofs, pos0, np.array([P]), v, F[i])
    work = np.concatenate([[0.0], np.cumsum(0.5 * np.einsum("ti,ti->t", np.diff(u, axis=0), F[1:] + F[:-1]))])
    assert np.abs(energy - work).max() < 1e-9 * energy.max()
    off = h.t > (s.mesh.x[-1] - pos0[0]) / v + dt
    assert off.sum() > 400 and np.ptp(energy[off]) < 1e-9 * energy.max() and energy[off][0] > 1e-3 * energy.max()
    # zero loads: the unloaded deck stays exactly at rest (no excitation from the free ends)
    zero = make_integrator("newmark").integrate(s.system, dataclasses.replace(forces, values=np.array([0.0])),
                                                State.at_rest(n), dt, steps, Observation.of_dofs(np.arange(n)))
    assert not np.any(zero.displacement) and not np.any(zero.acceleration)


@pytest.fixture(scope="module")
def overhang_viaduct(tmp_path_factory) -> Case:
    """The reference viaduct (23.5 m, ICE2) with 2 m and 3 m overhangs; outputs at both free
    ends and at mid-span, which the supports' shift by the left overhang puts at 13.75 m."""
    from conftest import example_text
    from railbridge.io.case_file import load_case

    p = tmp_path_factory.mktemp("overhang") / "viaduct.toml"
    p.write_text(example_text(), encoding="utf-8")
    case = load_case(p)
    bridge = dataclasses.replace(case.bridge, overhangs=(2.0, 3.0))
    assert Case.midspan_outputs(bridge) == (OutputPoint("midspan", 13.75),)
    outs = (OutputPoint("midspan", 13.75), OutputPoint("left_end", 0.0), OutputPoint("right_end", 28.5))
    return dataclasses.replace(case, bridge=bridge, outputs=outs)


def _peaks(case, speeds):
    runs = run_many(case, speeds)
    for r in runs:
        assert np.all(np.isfinite(r.displacement)) and np.all(np.isfinite(r.acceleration))
    return (np.array([np.abs(r.displacement).max(axis=0) for r in runs]),
            np.array([np.abs(r.acceleration).max(axis=0) for r in runs]))


def test_modal_solver_against_the_time_integration(overhang_viaduct, record_property):
    """The modal solver accepts decks with overhangs (its modes are the FE deck's): ICE2 at
    five speeds, peak |deflection| and |filtered acceleration| at mid-span and at both free
    ends, modal against "fe", both at dt = 0.25 ms; tolerances the modal solver's (issue 14:
    0.5 % and 2 %).  Measured: 0.06 % and 0.44 %, and both within 0.06 % / 0.44 % of "fe" at
    0.125 ms.  Not at 1 ms: an axle stepping onto or off a free end that moves is a load
    history no step resolves exactly (as onto an elastic support, tests/test_modal_solver.py),
    and there the free ends' filtered accelerations are 2.0 % ("fe") and 2.2 % (modal) off
    the converged answer (docs/validation.md)."""
    speeds = [160.0, 200.0, 230.0, 260.0, 300.0]
    fine = dataclasses.replace(overhang_viaduct.analysis, dt=2.5e-4)
    d_fe, a_fe = _peaks(dataclasses.replace(overhang_viaduct, analysis=fine), speeds)
    d_m, a_m = _peaks(dataclasses.replace(overhang_viaduct, analysis=dataclasses.replace(fine, solver="modal")), speeds)
    dd, da = float(np.max(np.abs(d_m / d_fe - 1))), float(np.max(np.abs(a_m / a_fe - 1)))
    record_property("displacement", dd)
    record_property("acceleration", da)
    assert dd < 5e-3 and da < 2e-2


def test_loads_start_before_a_free_left_end(overhang_viaduct):
    """The left end of an overhang moves, like an elastic support: the passage starts one step
    before it (passage.start_position) so that the first axle's load arrives inside the record,
    not as an initial acceleration; at t = 0 the free end is at rest, by either solver."""
    case = overhang_viaduct
    v = 200.0 / 3.6
    assert start_position(case, v) == pytest.approx(-v * case.analysis.dt)
    for solver in ("fe", "modal"):
        r = run(dataclasses.replace(case, analysis=dataclasses.replace(case.analysis, solver=solver)), 200.0)
        assert r.acceleration_raw[0, 1] == 0.0 and r.displacement[0, 1] == 0.0


# --- the case file -------------------------------------------------------------------------

CASE = """title = "overhangs"
[bridge]
spans = [15.0, 20.0]
E = 35e9
I = 0.5
mass = 15000.0
overhangs = [2.0, 4.0]
[bridge.damping]
ratio = 0.01
[[bridge.point_mass]]
x = 1.0
mass = 5000.0
[train]
name = "ICE2"
[analysis]
dt = 0.001
speeds_kmh = [200.0]
"""


def parse_case(text: str):
    return _parse(tomllib.loads(text), source="overhangs.toml")


def test_case_file_key_and_the_positions_it_moves():
    """x from the deck's left end: supports shifted by the left overhang, the default outputs
    at the middle of each span between its supports, output points and point masses allowed
    out to the free ends, the load entering at the deck's left end."""
    case = parse_case(CASE)
    b = case.bridge
    assert b.overhangs == (2.0, 4.0) and b.length == 41.0
    assert b.support_positions.tolist() == [2.0, 17.0, 37.0]
    assert [(o.name, o.x) for o in case.outputs] == [("span1_mid", 9.5), ("span2_mid", 27.0)]
    assert case.layer_extent("deck") == (0.0, 41.0)
    assert b.point_masses == ((1.0, 5000.0),)  # on the left overhang
    with_tip = parse_case(CASE + '[[output]]\nname = "tip"\nx = 41.0\n')
    assert with_tip.outputs[0].x == 41.0
    s = build_structure(b)
    assert s.mesh.x[0] == 0.0 and s.mesh.x[-1] == 41.0 and s.deck_dofs[0, 0] >= 0 and s.deck_dofs[-1, 0] >= 0
    assert parse_case(CASE.replace("overhangs = [2.0, 4.0]\n", "")).bridge.overhangs == (0.0, 0.0)


@pytest.mark.parametrize("new, words", [
    ("overhangs = 2.0", ["overhangs.toml", "bridge.overhangs", "[left, right]"]),
    ("overhangs = [2.0]", ["bridge.overhangs", "[left, right]"]),
    ("overhangs = [2.0, 4.0, 1.0]", ["bridge.overhangs", "[left, right]"]),
    ("overhangs = [-2.0, 4.0]", ["overhangs.toml", "bridge.overhangs[0]", ">= 0"]),
    ('overhangs = ["2 m", 4.0]', ["bridge.overhangs[0]", "expected a number in m"]),
    ("overhangs = [2.0, true]", ["bridge.overhangs[1]", "expected a number"]),
    ("overhangs = [2.0, nan]", ["bridge.overhangs[1]", "finite"]),
    ("overhangs = [16.0, 4.0]", ["bridge.overhangs[0]", "longer than the end span it continues (15 m)"]),
    ("overhangs = [2.0, 2000.0]", ["bridge.overhangs[1]", "longer than the end span", "in m?"]),
    ("overhangs = [0.005, 4.0]", ["bridge.overhangs[0]", "ill-conditioned"]),
    ("overhangs = [2.0, 4.0]\nsupport_stiffness = [1e9, 1e9, 1e9, 1e9, 1e9]",
     ["bridge.support_stiffness", "3 values", "free end of an overhang is no support"]),
    ('overhangs = [2.0, 4.0]\nsupport_rotational_stiffness = ["free", "clamped", "free", "free", "free"]',
     ["bridge.support_rotational_stiffness", "free end of an overhang is no support"]),
    ("overhangs = [0.0, 4.0]\nsupport_stiffness = [1e9, 1e9, 1e9, 1e9]",
     ["bridge.support_stiffness", "free end of an overhang is no support"]),
])
def test_bad_overhangs_are_clear_errors(new, words):
    text = CASE.replace("overhangs = [2.0, 4.0]", new)
    with pytest.raises(CaseError) as exc:
        parse_case(text)
    for w in words:
        assert w in str(exc.value), str(exc.value)


def test_point_mass_and_output_beyond_the_free_end_are_refused():
    with pytest.raises(CaseError, match=r"point_mass\[0\].*beyond the deck \(0 to 41 m\)"):
        parse_case(CASE.replace("x = 1.0", "x = 41.5"))
    with pytest.raises(CaseError, match=r"output\[0\]\.x.*between 0 and 41 m"):
        parse_case(CASE + '[[output]]\nname = "tip"\nx = 41.5\n')


def test_bridge_refuses_bad_overhangs_in_python():
    for bad, words in (((-1.0, 0.0), ">= 0"), ((0.0, 25.0), "longer than the end span"), ((1.0,), "two lengths"),
                       ((math.inf, 0.0), ">= 0")):
        with pytest.raises(ValueError, match=words):
            Bridge((20.0,), E, I_, MASS, D, overhangs=bad)
    with pytest.raises(CaseError, match="overhang") as exc:
        build_structure(Bridge((20.0,), E, I_, MASS, D, overhangs=(0.005, 0.0)))
    assert exc.value.key == "bridge.overhangs"


def test_single_mode_estimates_refuse_overhangs():
    """DER and LIR (EN 1991-2 Annex E) are for one simply supported span."""
    from railbridge.single_mode import single_mode_rows

    case = parse_case(CASE.replace("spans = [15.0, 20.0]", "spans = [20.0]"))
    for method in ("der", "lir"):
        with pytest.raises(CaseError, match=r"overhangs its supports \(bridge.overhangs = \[2.0, 4.0\] m\)") as exc:
            single_mode_rows(case, method=method)
        assert exc.value.key == "analysis.solver"


def test_design_check_refuses_overhangs():
    """Table 6.2's determinant length and the span deflection limits are for girders between
    supports: the check refuses rather than pass an overhang end nobody assessed."""
    from railbridge.checks.design import design_check

    case = parse_case(CASE + "[design]\nline_speed_kmh = 200.0\n")
    with pytest.raises(CaseError, match="design check covers decks between supports") as exc:
        design_check(case, case_file="overhangs.toml")
    assert exc.value.key == "bridge.overhangs" and "overhangs.toml" in str(exc.value)


def test_vehicles_on_a_free_deck_end_need_a_track():
    """A free end moves next to the rigid approach: without a rail over the gap the running
    surface steps, as at an elastic support (guards.check_running_surface)."""
    from railbridge.solve import prepare

    case = parse_case(CASE.replace('name = "ICE2"', 'name = "ICE2"\nmodel = "sprung-mass"'))
    with pytest.raises(CaseError, match="vehicles on a deck with overhangs need a track model") as exc:
        prepare(case)
    assert exc.value.key == "bridge.overhangs"


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_track_over_a_free_deck_end_is_in_equilibrium(model):
    """With a track the rail runs on over the gap between the free deck end and the approach:
    the track rests on the deck from x = 0 to its length (sleepers on the overhangs included)
    and on the ground beyond.  A load on the rail at the free right end, on the approach just
    beyond it and in the span: the deck's bearings, the approaches' ground and the rail's
    clamped far ends together carry it, to rounding (1e-9 of the load)."""
    from railbridge.solve import prepare

    case = parse_case(CASE + f'[track]\nmodel = "{model}"\n')
    s = prepare(case).structure
    L = case.bridge.length
    lo, hi = s.layer_extent("rail")
    assert lo < 0.0 and hi > L  # the approaches, beyond the free ends
    if "sleeper" in s.layers:
        xs = s.point_layers["sleeper"][0]
        on_overhang = xs[(xs >= 0.0) & (xs < case.bridge.support_positions[0])]
        assert on_overhang.size > 0  # the left overhang carries sleepers
    for x in (L - 0.3, L + 0.4, 9.5):
        u = static_displacement(s, [x], [100e3])
        assert np.all(np.isfinite(u))
        r = vertical_reactions(s, u, [x], [100e3])
        assert sum(r.values()) == pytest.approx(100e3, rel=1e-9), r
