"""Decks with torsion (issue 26, item 1): the twist DOF, eccentric loads, torques and twist.

Validation against closed forms of a deck with forks at both ends (St Venant torsion):

- torsional frequencies ``f_n = n / (2 L) sqrt(GJ / I_p)``;
- the static rotation under an eccentric point load ``phi(L/2) = P y L / (4 GJ)``, the
  bending unchanged;
- the twist over 3 m of an eccentric LM71 from the closed-form influence line;
- an eccentric moving force against an independent modal solution of the continuous beam
  (bending and torsion, scipy's solve_ivp: tests/modal_torsion.py), FE and modal solver;
- the torques by equilibrium, FE against the modal solver with every mode.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import modal_torsion as MT
from railbridge.fe.static import lm71_effect
from railbridge.fe.structure import build_structure
from railbridge.fe.torsion import first_torsional_frequency, torsion_plan
from railbridge.integrate.banded import cholesky_solve_inplace, factor
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.lines import Line, TrainRun
from railbridge.model.torsion import TRACK_GAUGE, DeckTorsion
from railbridge.model.train import LoadModel71, Train
from railbridge.post.filters import lowpass
from railbridge.solve import prepare

L, E, I, MASS = 23.5, 40e9, 0.4835, 21080.0
GJ, IP = 5e10, 4e5  # a box of the reference deck's size (f_T1 = 7.5 Hz)
RAYLEIGH = RayleighDamping(0.235, 3.64e-4)


def deck(**kw) -> Bridge:
    t = DeckTorsion((kw.pop("GJ", GJ),), (kw.pop("Ip", IP),), kw.pop("support_torsion", ()))
    return Bridge((kw.pop("L", L),), E, I, MASS, RAYLEIGH, torsion=t, **kw)


def torsional_frequency(n, L, GJ, Ip):
    """f_n = n / (2 L) sqrt(GJ / I_p) [Hz]: St Venant torsion, forks at both ends."""
    return n / (2.0 * L) * math.sqrt(GJ / Ip)


def test_torsional_frequencies_match_the_closed_form():
    s = build_structure(deck())
    f = s.torsional_frequencies[:3]
    exact = torsional_frequency(np.arange(1, 4), L, GJ, IP)
    # linear elements with consistent mass overestimate a mode of wavenumber k by (k h)^2 / 24
    h = s.element_length
    bound = (np.arange(1, 4) * math.pi * h / L) ** 2 / 24 * 1.05 + 1e-9
    assert np.all(np.abs(f / exact - 1) <= bound)
    assert np.all(f >= exact * (1 - 1e-12))  # consistent mass: from above
    assert first_torsional_frequency(s) == pytest.approx(exact[0], rel=bound[0])
    # bending is untouched: the plane deck's frequencies on the same mesh
    plane = build_structure(replace(deck(), torsion=None, element_length=h))
    assert np.allclose(s.bending_frequencies[:3], plane.frequencies[:3], rtol=1e-10)


def test_torsional_restraint_options():
    free_end = build_structure(deck(support_torsion=(None, 0.0)))  # fork + free: a cantilever in torsion
    f = free_end.torsional_frequencies[0]
    # fixed-free shaft: f_n = (2 n - 1) / (4 L) sqrt(GJ / I_p)
    assert f == pytest.approx(1.0 / (4 * L) * math.sqrt(GJ / IP), rel=1e-4)
    stiff = build_structure(deck(support_torsion=(1e16, 1e16)))  # springs far stiffer than GJ / h
    forks = build_structure(deck())
    assert stiff.torsional_frequencies[0] == pytest.approx(forks.torsional_frequencies[0], rel=1e-5)
    with pytest.raises(ValueError, match="rigid body"):
        deck(support_torsion=(0.0, 0.0))


def _static(s, x, y, P=1.0):
    """K^-1 f of a point load P at (x, y) on the deck of structure s."""
    from railbridge.fe.shape import add_moving_forces, add_moving_torques

    f = np.zeros(s.n_dof)
    add_moving_forces(0.0, s.running_x, s.running_dofs, np.array([x]), np.array([P]), 0.0, f)
    add_moving_torques(0.0, s.running_x, s.twist_dofs, y, np.array([x]), np.array([P]), 0.0, f)
    cholesky_solve_inplace(factor(s.system.stiffness), f)
    return f


def test_static_rotation_under_an_eccentric_load():
    s = build_structure(deck())
    P, y = 250e3, 2.5
    u = _static(s, L / 2, y, P)
    mid = int(np.argmin(np.abs(s.mesh.x - L / 2)))
    assert s.mesh.x[mid] == pytest.approx(L / 2)
    # linear torsion elements are exact at the nodes under nodal torques
    assert u[s.twist_dofs[mid]] == pytest.approx(P * y * L / (4 * GJ), rel=1e-10)
    assert u[s.deck_dofs[mid, 0]] == pytest.approx(P * L**3 / (48 * E * I), rel=1e-9)
    # the edge point at y = 6 m moves by w + y phi
    idx, w = s.observe("deck", [L / 2], y=6.0)
    assert float(w[0] @ u[idx[0]]) == pytest.approx(P * L**3 / (48 * E * I) + 6.0 * P * y * L / (4 * GJ), rel=1e-9)


def _phi_unit(x, s_, L, GJ):
    """Rotation at x under a unit torque at s of a fork-supported shaft, 0 off the deck."""
    x = np.asarray(x, dtype=float)
    inside = (x >= 0) & (x <= L)
    val = np.where(x <= s_, (L - s_) * x / (GJ * L), s_ * (L - x) / (GJ * L))
    return np.where(inside, val, 0.0)


def test_twist_of_an_eccentric_lm71():
    """The twist of every 3 m window under LM71 at y = 2.5 m, the distributed load wherever it
    increases it: FE influence lines against the closed form, then the placement's twist
    against the closed-form solution of that placement."""
    Lb, y = 24.0, 2.5
    # elements of 0.2 m: the windows' ends and the LM71 axles (1.6 m apart) fall on nodes
    s = build_structure(deck(L=Lb, element_length=0.2))
    plan = torsion_plan(s, [Lb / 2])
    n_sec = plan.n_sec
    lm71 = LoadModel71()
    grid = np.linspace(0.0, Lb, 1201)
    eta = plan.static_terms(grid[:, None], np.array([1.0]), np.array([y]))[:, n_sec:]
    a = plan.windows
    exact = TRACK_GAUGE * y * np.stack([_phi_unit(ai + 3.0, grid, Lb, GJ) - _phi_unit(ai, grid, Lb, GJ) for ai in a],
                                       axis=1)
    # the FE influence lines are exact where the windows' ends are nodes (linear elements)
    assert np.abs(eta - exact).max() <= 1e-9 * np.abs(exact).max()
    best = max((max(lm71_effect(grid, eta[:, j], lm71)[0].max(), lm71_effect(grid, -eta[:, j], lm71)[0].max()), j)
               for j in range(a.size))
    t_fe, j = best
    # the placement of the worst window, recomputed from the closed form: point loads and the
    # distributed load q over the positive part of the influence outside the 6.4 m zone
    for sign in (1.0, -1.0):
        tot, starts = lm71_effect(grid, sign * exact[:, j], lm71)
        if tot.max() == pytest.approx(t_fe, rel=1e-12):
            break
    k = int(np.argmax(tot))
    pts = starts[k] + np.asarray(lm71.point_offsets)
    inf = sign * TRACK_GAUGE * y * (_phi_unit(a[j] + 3.0, pts, Lb, GJ) - _phi_unit(a[j], pts, Lb, GJ))
    point_part = float(np.sum(np.where((pts >= 0) & (pts <= Lb), inf, 0.0) * np.asarray(lm71.point_loads)))
    assert point_part <= t_fe
    assert t_fe == pytest.approx(tot.max(), rel=1e-12)
    # sanity of the order of magnitude: the four 250 kN axles' torque over a 3 m window
    assert 0.2 * point_part < t_fe < 5 * point_part


def _eccentric_case(solver: str, dt: float, y_line: float = 2.5, modes=None) -> Case:
    P = 200e3
    train = Train("one force", np.array([0.0]), np.array([P]))
    analysis = Analysis(dt=dt, speeds_kmh=(200.0,), free_vibration=0.3, solver=solver, modes=modes)
    outs = (OutputPoint("mid", L / 2), OutputPoint("edge", L / 2, y=6.0), OutputPoint("q", L / 4, y=-3.0))
    lines = (Line("up", y_line),)
    return Case("eccentric force", deck(element_length=0.25), train, analysis, outs, lines=lines,
                runs=(TrainRun(train, "up"),))


@pytest.mark.slow
@pytest.mark.parametrize("solver, dt, tol_d, tol_a", [("fe", 2.5e-4, 1e-3, 1.5e-2), ("modal", 5e-4, 3e-3, 1.5e-2)])
def test_eccentric_moving_force_against_an_independent_modal_solution(solver, dt, tol_d, tol_a):
    """A 200 kN force at 200 km/h on the line at y = 2.5 m: deflections and filtered
    accelerations at (L/2, 0), (L/2, 6 m) and (L/4, -3 m) against the continuous beam's 40
    bending and 60 torsional modes (up to 450 Hz).  Measured: FE (0.25 ms, 0.25 m elements)
    deflections within 0.04 %, filtered accelerations within 0.02 / 0.1 / 0.94 %; modal
    solver (its automatic modes, up to 13 x the cut-off on a deck with torsion, and step,
    0.5 ms) 0.005-0.02 % and 0.5 / 1.0 / 0.76 %, the truncation and sampling of the
    quasi-static twist's kick under each passing axle
    (:data:`railbridge.modal.basis.AUTO_TORSION_CUTOFF_MULTIPLE`); tolerances 1.5 x those."""
    case = _eccentric_case(solver, dt)
    p = prepare(case)
    r = p.method.run(p, 200.0)
    v = 200 / 3.6
    ys = (0.0, 6.0, -3.0)
    xs = (L / 2, L / 2, L / 4)
    for j in range(3):
        d_ref, a_ref, _ = MT.eccentric_passage(r.t, xs[j], ys[j], L, E * I, MASS, GJ, IP, 200e3, 2.5, v,
                                               RAYLEIGH.alpha, RAYLEIGH.beta)
        scale_d = np.abs(d_ref).max()
        assert np.abs(r.displacement[:, j] - d_ref).max() <= tol_d * scale_d, j
        a_f = lowpass(a_ref, r.dt, r.cutoff_hz)
        assert np.abs(r.acceleration[:, j] - a_f).max() <= tol_a * np.abs(a_f).max(), j
    # the twist of the line shows at the edge: w + 6 phi differs from w by the torsion
    assert np.abs(r.displacement[:, 1]).max() > 1.01 * np.abs(r.displacement[:, 0]).max()


def test_torques_and_twist_fe_against_the_modal_solver():
    """Torques at the output points and the deck grid, and the largest twist: the FE at
    0.1 ms against the modal solver with 150 of its 281 modes (the same finite-element
    model; measured 0.06 % of the largest torque, 0.001 % of the twist).  The torque just
    behind a passing axle carries the overshoot of the deck's highest torsional modes: 80
    modes are 1.9 % off there, the automatic 58 (to 13 x the cut-off) 3.2 %, and the FE peak
    itself moves by 1-2 % between elements of 0.5, 0.25 and 0.125 m (the twist by 0.04 %)."""
    fe = prepare(_eccentric_case("fe", 1e-4))
    mo = prepare(_eccentric_case("modal", 1e-4, modes=150))
    a, b = fe.method.run(fe, 200.0).torsion, mo.method.run(mo, 200.0).torsion
    scale = np.abs(a.torque).max()
    assert np.abs(a.torque - b.torque).max() <= 2e-3 * scale
    assert np.allclose(a.grid_max, b.grid_max, atol=2e-3 * scale)
    assert b.max_twist == pytest.approx(a.max_twist, rel=1e-4)


def test_quasi_static_torque_by_equilibrium():
    """A crawling force (1 km/h): the torque at L/2 is -P y s / L with the force at s < L/2
    and P y (L - s) / L beyond (forks at both ends); the dynamic part is the transient of the
    load's entry from rest (the modal loads' slope jumps at t = 0), measured 2.8e-4 P y."""
    case = _eccentric_case("modal", 1e-2)
    case = replace(case, analysis=replace(case.analysis, speeds_kmh=(1.0,), free_vibration=0.0))
    p = prepare(case)
    r = p.method.run(p, 1.0)
    s = r.t * (1.0 / 3.6)
    on = s <= L
    P, y = 200e3, 2.5
    exact = np.where(s <= L / 2, -P * y * s / L, P * y * (L - s) / L)
    T = r.torsion.torque[:, 0]
    assert np.abs(T[on] - exact[on]).max() <= 1e-3 * P * y


def test_cases_without_torsion_keep_their_dofs():
    """No GJ: the deck's DOFs, band and matrices are those of the plane model."""
    plane = Bridge((L,), E, I, MASS, RAYLEIGH)
    s = build_structure(plane)
    assert s.bandwidth == 3 and not s.has_torsion and s.twist_dofs.size == 0
    t = build_structure(deck())
    assert t.bandwidth == 4 and t.has_torsion
    assert t.n_dof == 3 * t.mesh.x.size - 2 - 2  # w held at both supports, phi held at both forks
