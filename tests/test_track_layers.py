"""Track data of issue 16: layered approach embankments, Rayleigh damping of the rail, presets.

Closed forms and independent solutions:

- the layered approach column statically is springs in series: the rail on the approach is an
  independently solved discretely supported rail on the series stiffness (round-off), and a
  Winkler beam on it (within its discreteness error);
- dynamically the column under a sleeper is a chain of spring-dashpots and masses whose
  impedance has a closed recursion: the rail's receptance on the approach equals that of an
  independent rail on those impedances (round-off) and the Winkler beam on them (< 1 %);
- the rail's Rayleigh damping gives a rail-only mode ``alpha / (2 omega) + beta omega / 2``;
- every reaction balances the load (the ground takes the load through the new levels);
- defaults, and an approach table repeating the deck's values, give bit-for-bit the matrices
  and histories of the track without approach data.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from railbridge.errors import CaseError
from railbridge.fe.eigen import modes_near
from railbridge.fe.reactions import vertical_reactions
from railbridge.fe.static import static_displacement
from railbridge.fe.structure import build_structure, modal_damping_ratios
from railbridge.integrate.banded import band_to_sparse
from railbridge.io.case_file import load_case
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.track import TRACK_DEFAULTS, TRACK_PRESETS, DiscreteSupport, Rail, SubBallast, Track

#: A short bridge keeps the models small: 12 m, a light concrete deck.
BRIDGE = Bridge((12.0,), 35e9, 0.12, 9000.0, RayleighDamping(0.3, 2e-4))
P = 100e3  # N
A_LONG = 30.0  # m: a load at -15 m is 15 m from the clamped rail end and from the bridge

#: Approach tables of the three layerings (per sleeper, whole track).
LAYERINGS = {
    "II: M_b on K_sb": ("II", {"M_b": 500.0, "K_sb": 80e6, "C_sb": 30e3}),
    "III: M_b on K_sb": ("III", {"K_sb": 90e6, "C_sb": 40e3}),
    "III: M_b -K_bb- M_sb -K_sb-": ("III", {"M_sb": 600.0, "K_sb": 70e6, "C_sb": 25e3}),
}


@functools.lru_cache(maxsize=None)
def _build(bridge: Bridge, track: Track):
    return build_structure(bridge, track)


def layered(name: str, **kw) -> Track:
    model, approach = LAYERINGS[name]
    return Track.from_parameters(model, approach=approach, approach_length=A_LONG, **kw)


def column(track: Track) -> list[tuple[float, float, float]]:
    """The approach column under one sleeper, from the track description, top down:
    ``(K, C, M)`` = a spring-dashpot and the mass under it (M = 0: the base)."""
    a, sub = track.approach, track.sub_ballast
    levels = [(a.K_rp, a.C_rp, a.M_s)]
    if a.has_ballast_mass:
        levels += [(a.K_b, a.C_b, a.M_b), (a.K_bb, a.C_bb, 0.0)]
    else:
        levels += [(a.K_b, a.C_b, 0.0)]
    if sub is not None:
        levels[-1] = (levels[-1][0], levels[-1][1], sub.M_sb)
        levels.append((sub.K_sb, sub.C_sb, 0.0))
    return levels


def impedance(track: Track, omega: float) -> complex:
    """Dynamic stiffness [N/m] of the approach column seen from the rail, built from the base
    up: the lowest spring-dashpot ``K + i omega C``; a mass ``M`` resting on the stack below it
    adds ``-omega^2 M``; a spring-dashpot above acts in series with everything under it."""
    levels = column(track)
    z = levels[-1][0] + 1j * omega * levels[-1][1]  # the spring on the base
    for K, C, M in reversed(levels[:-1]):
        z = z - omega**2 * M  # the mass resting on z
        z = 1.0 / (1.0 / (K + 1j * omega * C) + 1.0 / z)  # the spring above that mass
    return z


def discrete_rail(EI, m, d, support, omega=0.0, n_bays=100):
    """Independent solution: an Euler-Bernoulli rail (cubic elements one per bay, consistent
    mass m [kg/m]) on supports of dynamic stiffness ``support`` [N/m] every ``d``, unit load at
    the middle support.  Returns the receptance there [m/N]."""
    h = d
    n = 2 * n_bays + 1
    ke = EI / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    me = m * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                 [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    D = np.zeros((2 * n, 2 * n), dtype=complex)
    for e in range(n - 1):
        D[2 * e:2 * e + 4, 2 * e:2 * e + 4] += ke - omega**2 * me
    D[2 * np.arange(n), 2 * np.arange(n)] += support
    F = np.zeros(2 * n)
    F[2 * n_bays] = 1.0
    return complex(np.linalg.solve(D, F)[2 * n_bays])


def winkler_receptance(EI, m, k, omega=0.0):
    """Infinite Winkler beam, point receptance w(0)/P = beta / (2 k_e), k_e = k - m omega^2,
    beta = (k_e / 4 EI)^(1/4) (principal root: decaying for the damped foundation)."""
    ke = complex(k) - m * omega**2
    beta = (ke / (4 * EI)) ** 0.25
    return beta / (2 * ke)


def sleeper_near(s, x):
    xs = s.columns["x"]
    return float(xs[np.argmin(np.abs(xs - x))])


def rail_w(s, u, x):
    idx, w = s.observe("rail", [x])
    return complex(np.sum(w[0] * u[idx[0]]))


# --- defaults: today's behaviour, bit for bit ---------------------------------------------------

def _deck_values(model):
    p = dict(TRACK_DEFAULTS[model])
    p.pop("d_s", None)
    return p


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_approach_equal_to_the_deck_changes_nothing_bit_for_bit(model):
    plain = Track.from_parameters(model, approach_length=6.0)
    assert plain.approach_support is None and plain.sub_ballast is None and not plain.rail.damped
    same = Track.from_parameters(model, approach=_deck_values(model), approach_length=6.0,
                                 rail=Rail(alpha=0.0, beta=0.0))
    assert same.approach_support == plain.support  # the same values, another code path
    a, b = build_structure(BRIDGE, plain), build_structure(BRIDGE, same)
    for x, y in ((a.system.mass, b.system.mass), (a.system.damping, b.system.damping),
                 (a.system.stiffness, b.system.stiffness)):
        assert x.shape == y.shape and np.array_equal(x, y)
    assert np.array_equal(a.frequencies, b.frequencies)


def test_case_file_defaults_and_explicit_deck_values_give_identical_runs(case_data, write_case):
    """A whole run (sprung-mass vehicles on Model III, one speed) with the approach table and
    the rail damping keys spelled out equal to the defaults: every history bit for bit."""
    from railbridge.solve import run

    axle = "load = 195e3, wheel_mass = 2000.0, sprung_mass = 17878.0, stiffness = 4.5e6, damping = 37e3"
    write_case('name = "ICE2 power car"\naxles = [\n' + "".join(
        f"  {{ x = {x}, {axle} }},\n" for x in (0.0, 3.0, 11.46, 14.46)) + "]\n", "car.toml")
    case_data["track"] = {"model": "III", "approach_length": 15.0}
    case_data["train"] = {"file": "car.toml", "model": "sprung-mass"}  # one ICE2 power car
    case_data["analysis"]["speeds_kmh"] = [250.0]
    case_data["analysis"]["integrator"] = "hht-alpha"  # vehicles on a track need a dissipative scheme
    case_data["analysis"]["alpha"] = -0.05
    case_data["analysis"]["free_vibration"] = 0.0
    a = load_case(write_case(case_data, "a.toml"))
    case_data["track"]["approach"] = _deck_values("III")
    case_data["track"]["rail"] = {"alpha": 0.0, "beta": 0.0}
    b = load_case(write_case(case_data, "b.toml"))
    assert a.track.approach_support is None and b.track.approach_support == a.track.support
    ra, rb = run(a, 250.0), run(b, 250.0)
    for name in ("displacement", "acceleration", "acceleration_raw"):
        assert np.array_equal(getattr(ra, name), getattr(rb, name)), name
    compared = 0
    for f in dataclasses.fields(ra.vehicles):
        v = getattr(ra.vehicles, f.name)
        if isinstance(v, np.ndarray):
            assert np.array_equal(v, getattr(rb.vehicles, f.name)), f.name
            compared += 1
    assert compared >= 2  # contact forces and sprung-mass accelerations at least


# --- statics: springs in series ----------------------------------------------------------------

@pytest.mark.parametrize("name", list(LAYERINGS))
def test_layered_approach_is_a_rail_on_series_springs(name, record_property):
    t = layered(name)
    s = _build(BRIDGE, t)
    levels = column(t)
    k_eq = 1.0 / sum(1.0 / K for K, _, _ in levels)
    x0 = sleeper_near(s, -15.0)
    u = static_displacement(s, [x0], [P])
    w0 = rail_w(s, u, x0).real
    ref = P * discrete_rail(t.rail.EI, t.rail.mass, t.approach.d_s, k_eq).real
    record_property("w0_mm", w0 * 1e3)
    # Both solve the same discrete problem (one cubic element per bay is exact for nodal
    # loads; the column condenses exactly to the series spring); the clamped rail end and the
    # bridge 15 m away act through exp(-2 beta 15) ~ 1e-12: round-off is what is left.
    assert w0 == pytest.approx(ref, rel=1e-9)
    # each level moves by the series share: the force P_s in the column is the same in every
    # spring, the displacement under level j is P_s * sum of the compliances below it
    i = int(np.argmin(np.abs(s.columns["x"] - x0)))
    force = levels[0][0] * (w0 - u[s.columns["sleeper"][i]])
    below = [sum(1.0 / K for K, _, _ in levels[j + 1:]) for j in range(len(levels) - 1)]
    dofs = [s.columns["sleeper"][i], s.columns["ballast"][i], s.columns["sub_ballast"][i]]
    dofs = [d for d in dofs if d >= 0]
    assert len(dofs) == len(levels) - 1
    for d, c in zip(dofs, below):
        assert u[d] == pytest.approx(force * c, rel=1e-9)
    # Winkler beam on k_eq / d_s: its error is the discreteness, (beta d)^4 / 140 on a sleeper
    # (tests/test_track.py derives it); beta d <= 0.6 here, so 1 % is a wide bound
    k = k_eq / t.approach.d_s
    wink = P * winkler_receptance(t.rail.EI, t.rail.mass, k).real
    record_property("winkler_error", w0 / wink - 1)
    assert abs(w0 / wink - 1) < 0.01


def test_zhai_embankment_deflects_about_40_percent_more(record_property):
    """track.md: with the Zhai et al. (2004) layering the rail on the embankment deflects
    about 40 % more than with the deck's track continued there; the springs in series predict
    (k_plain / k_layered)^(3/4) for the Winkler beam."""
    zhai = TRACK_PRESETS["zhai-2004"]
    layered_t = zhai.track(approach_length=A_LONG)
    plain_t = dataclasses.replace(layered_t, approach_support=None)
    w = {}
    for key, t in (("layered", layered_t), ("plain", plain_t)):
        s = _build(BRIDGE, t)
        x0 = sleeper_near(s, -15.0)
        w[key] = rail_w(s, static_displacement(s, [x0], [P]), x0).real
    ratio = w["layered"] / w["plain"]
    a = layered_t.approach
    k_layer = 1 / (1 / a.K_rp + 1 / a.K_b + 1 / a.K_bb)
    k_plain = 1 / (1 / a.K_rp + 1 / a.K_b)
    record_property("ratio", ratio)
    assert ratio == pytest.approx(1.40, abs=0.02)  # "about 40 %" (measured 1.4033)
    assert ratio == pytest.approx((k_plain / k_layer) ** 0.75, rel=2e-3)  # Winkler: 1.4025


@pytest.mark.parametrize("name", list(LAYERINGS))
def test_reactions_balance_the_load_through_the_new_levels(name):
    s = _build(BRIDGE, layered(name))
    for pos in ([-15.0], [-29.0, 3.0, 6.1], [-0.3, 12.2, 40.0]):
        pos = np.array(pos)
        loads = P * (1.0 + 0.25 * np.arange(pos.size))
        u = static_displacement(s, pos, loads)
        R = vertical_reactions(s, u, pos, loads)
        assert abs(sum(R.values()) - loads.sum()) < 1e-9 * loads.sum(), R
    u = static_displacement(s, [-15.0], [P])
    assert vertical_reactions(s, u, [-15.0], [P])["approach_left"] > 0.999 * P


def test_masses_do_not_enter_statics():
    # the approach masses are inertia only: ten times heavier, the same static deflection
    a = _build(BRIDGE, layered("III: M_b -K_bb- M_sb -K_sb-"))
    heavy = Track.from_parameters("III", approach={"M_sb": 6000.0, "K_sb": 70e6, "C_sb": 25e3, "M_b": 4120.0},
                                  approach_length=A_LONG)
    b = _build(BRIDGE, heavy)
    ua, ub = (static_displacement(s, [-15.0, 6.0], [P, P]) for s in (a, b))
    assert np.max(np.abs(ua - ub)) <= 1e-12 * np.max(np.abs(ua))


# --- dynamics: the receptance of the layered column ----------------------------------------------

@pytest.mark.parametrize("name", list(LAYERINGS))
@pytest.mark.parametrize("f_hz", [5.0, 20.0, 120.0])
def test_receptance_on_the_approach(name, f_hz, record_property):
    """(K + i omega C - omega^2 M) u = F on the model, against the rail on the column
    impedances (masses and dashpots of every level included).

    The frequencies are where waves along the rail decay within a few metres: below the
    columns' first resonance (~30-45 Hz here) and above the last (~80 Hz).  Between them waves
    propagate with little attenuation and the model's boundaries 15 m away reflect them
    (measured: up to 16 % off at 50 Hz with 30 m approaches, 0.05 % with 60 m) -- a property
    of the finite model, not an error of the column."""
    t = layered(name)
    s = _build(BRIDGE, t)
    om = 2 * math.pi * f_hz
    M, C, K = (band_to_sparse(a).tocsc() for a in (s.system.mass, s.system.damping, s.system.stiffness))
    x0 = sleeper_near(s, -15.0)
    idx, w = s.observe("rail", [x0])
    F = np.zeros(s.n_dof, dtype=complex)
    np.add.at(F, idx[0], w[0])
    u = spla.spsolve((K + 1j * om * C - om**2 * M).tocsc(), F)
    got = rail_w(s, u, x0)
    z = impedance(t, om)
    ref = discrete_rail(t.rail.EI, t.rail.mass, t.approach.d_s, z, om)
    err = abs(got / ref - 1)
    record_property("error_vs_discrete", err)
    # the same discrete problem: what is left are the boundaries' reflections (measured
    # 1e-16 .. 3e-9 at these frequencies) and round-off
    assert err < 1e-7
    if f_hz <= 20.0:  # below the track's cut-on (~45 Hz) the Winkler beam on z / d_s holds
        wink = winkler_receptance(t.rail.EI, t.rail.mass, z / t.approach.d_s, om)
        record_property("error_vs_winkler", abs(got / wink - 1))
        assert abs(got / wink - 1) < 0.01


# --- rail Rayleigh damping ---------------------------------------------------------------------

#: clamped-clamped beam eigenvalues beta_n L
_CLAMPED = (4.730040745, 7.853204624, 10.995607838, 14.137165491)


@pytest.mark.parametrize("axial", [False, True])
def test_rail_rayleigh_gives_the_modal_ratios_of_the_rail_modes(axial, record_property):
    """Model I on a near-zero foundation (1 N/m per m) and an undamped deck: the rail is a
    clamped-clamped beam of length L + 2 a, its modes are the rail's alone, and with
    C_r = alpha M_r + beta K_r each has zeta = alpha / (2 omega) + beta omega / 2."""
    alpha, beta = 3.0, 2e-5
    params = {"K_bv": 1.0, "C_bv": 0.0, "K_bh": 1.0 if axial else 0.0, "C_bh": 0.0}
    t = Track.from_parameters("I", params, approach_length=6.0, rail=Rail(alpha=alpha, beta=beta))
    s = build_structure(dataclasses.replace(BRIDGE, damping=RayleighDamping(0.0, 0.0)), t)
    Lr = float(s.running_x[-1] - s.running_x[0])
    EI, m, EA = t.rail.EI, t.rail.mass, t.rail.EA
    if axial:
        targets = [n / (2 * Lr) * math.sqrt(EA / m) for n in (1, 2)]  # clamped bar
    else:
        targets = [b**2 / (2 * math.pi * Lr**2) * math.sqrt(EI / m) for b in _CLAMPED]
    worst = 0.0
    for ft in targets:
        md = modes_near(s.system.mass, s.system.stiffness, ft, 4)
        j = int(np.argmin(np.abs(md.frequencies - ft)))
        f = float(md.frequencies[j])
        # the frequency says it is the rail's mode: the 1 N/m^2 foundation shifts omega by
        # k / (2 m omega^2) <= 3e-5, the 0.25 m elements less; linear axial elements by
        # (k h)^2 / 24 ~ 2e-4 at the second axial mode
        assert f == pytest.approx(ft, rel=5e-4)
        zeta = float(modal_damping_ratios(s.system, md)[j])
        om = 2 * math.pi * f
        expected = alpha / (2 * om) + beta * om / 2
        worst = max(worst, abs(zeta / expected - 1))
    record_property("worst_relative_error", worst)
    # what the deck and the foundation take of the mode's mass and stiffness: measured 5e-8
    assert worst < 1e-6


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_rail_damping_matrix_is_alpha_Mr_plus_beta_Kr(model):
    """The added damping is alpha M_r + beta K_r of the rail alone, shown by linearity: the
    rail's own M_r is M(2 rho) - M(rho) and K_r is K(2 E) - K(E) (deck mass kept apart)."""
    kw = {"approach_length": 6.0, "deck_mass_includes_track": False}
    if model == "I":
        kw["params"] = {"K_bh": 50e6, "C_bh": 10e3}  # the axial rail too
    base = Rail()
    S = {key: build_structure(BRIDGE, Track.from_parameters(model, rail=rail, **kw)).system
         for key, rail in (("0", base), ("damped", dataclasses.replace(base, alpha=2.0, beta=3e-5)),
                           ("rho", dataclasses.replace(base, density=2 * base.density)),
                           ("E", dataclasses.replace(base, E=2 * base.E)))}
    M_r = S["rho"].mass - S["0"].mass
    K_r = S["E"].stiffness - S["0"].stiffness
    dC = S["damped"].damping - S["0"].damping
    scale = np.max(np.abs(2.0 * M_r + 3e-5 * K_r))
    assert np.max(np.abs(dC - (2.0 * M_r + 3e-5 * K_r))) <= 1e-12 * scale


# --- presets -------------------------------------------------------------------------------------

def test_zhai_preset_is_the_documented_track(case_data, write_case):
    """track.md, Zhai, Wang & Lin (2004), planar values for both rails."""
    case_data["track"] = {"preset": "zhai-2004"}
    t = load_case(write_case(case_data)).track
    assert t.model == "II" and t.preset == "zhai-2004"
    assert t.rail.E == 2.059e11 and t.rail.I == 3.217e-5 and t.rail.rails == 2
    assert t.rail.EI == pytest.approx(2.059e11 * 2 * 3.217e-5, rel=1e-15)
    assert t.rail.mass == pytest.approx(2 * 60.64, rel=1e-12)
    s = t.support
    assert (s.K_rp, s.C_rp, s.M_s, s.d_s, s.K_b, s.C_b) == (6.5e7, 7.5e4, 2 * 125.5, 0.6, 1.3775e8, 5.88e4)
    assert not s.has_ballast_mass  # on the deck the ballast moves with the deck
    a = t.approach
    # on the embankment the ballast (531.4 kg per bay) rests on the sub-ballast
    assert (a.M_b, a.K_bb, a.C_bb) == (531.4, 7.75e7, 3.115e4)
    assert (a.K_rp, a.C_rp, a.M_s, a.K_b, a.C_b) == (s.K_rp, s.C_rp, s.M_s, s.K_b, s.C_b)
    assert t.sub_ballast is None
    assert "Zhai" in TRACK_PRESETS["zhai-2004"].source and "track.md" in TRACK_PRESETS["zhai-2004"].source


def test_preset_values_are_overridden_key_by_key(case_data, write_case):
    case_data["track"] = {"preset": "zhai-2004", "K_rp": 7e7, "rail": {"E": 2.1e11},
                          "approach": {"K_sb": 9e7}}
    t = load_case(write_case(case_data)).track
    assert t.support.K_rp == 7e7 and t.approach.K_rp == 7e7  # the approach follows the deck
    assert t.rail.E == 2.1e11 and t.rail.I == 3.217e-5
    assert t.approach.K_bb == 9e7 and t.approach.C_bb == 3.115e4 and t.approach.M_b == 531.4


def test_approach_and_rail_keys_in_the_case_file(case_data, write_case):
    case_data["track"] = {"model": "III", "per_rail_seat": True,
                          "approach": {"K_bs": 400e6, "M_sb": 700.0, "K_sb": 60e6, "C_sb": 20e3},
                          "rail": {"alpha": 1.5, "beta": 1e-5}}
    t = load_case(write_case(case_data)).track
    assert t.approach.K_b == 800e6 and t.support.K_b == 2 * 538e6  # per rail seat: doubled
    assert t.sub_ballast == SubBallast(700.0, 120e6, 40e3)
    assert t.approach.K_bb == 2 * 1000e6  # kept between the ballast and the sub-ballast mass
    assert (t.rail.alpha, t.rail.beta) == (1.5, 1e-5)
    case_data["track"] = {"model": "II", "approach": {"K_rp": 200e6, "C_rp": 50e3}}
    t = load_case(write_case(case_data)).track
    assert t.approach == DiscreteSupport(200e6, 50e3, 300.0, 0.6, 120e6, 114e3)
    case_data["track"] = {"model": "I", "approach": {"K_bv": 80e6}}
    t = load_case(write_case(case_data)).track
    assert t.approach.K_bv == 80e6 and t.support.K_bv == 104e6


@pytest.mark.parametrize(
    "track, key, words",
    [
        ({"model": "I", "approach": {"K_sb": 1e8}}, "track.approach.K_sb", "model I has no sub-ballast"),
        ({"model": "II", "approach": {"M_sb": 300.0}}, "track.approach.M_sb", "needs model III"),
        ({"model": "II", "approach": {"K_sb": 1e8, "C_sb": 1e4}}, "track.approach.M_b", "together"),
        ({"model": "II", "approach": {"K_bb": 1e8}}, "track.approach.K_bb", "not a parameter of model II"),
        ({"model": "III", "approach": {"K_sb": 1e8, "C_sb": 1e4, "K_bb": 2e9}}, "track.approach.K_bb",
         "not used there"),
        ({"model": "III", "approach": {"M_sb": 300.0, "K_sb": 1e8}}, "track.approach.C_sb", "K_sb and C_sb"),
        ({"model": "III", "approach": {"d_s": 0.65}}, "track.approach.d_s", "same on the deck"),
        ({"model": "III", "approach": {"K_sb": -1e8, "C_sb": 1e4}}, "track.approach.K_sb", "> 0"),
        ({"model": "III", "approach": {"C_sb": "soft", "K_sb": 1e8}}, "track.approach.C_sb", "expected a number"),
        ({"model": "I", "approach_length": 0.0, "approach": {"K_bv": 5e7}}, "track.approach", "approach_length = 0"),
        ({"model": "III", "rail": {"alpha": -1.0}}, "track.rail.alpha", ">= 0"),
        ({"model": "III", "rail": {"zeta": 0.01}}, "track.rail.zeta", "unknown key"),
        ({"preset": "zhai-2005"}, "track.preset", "zhai-2004"),
        ({"preset": "zhai-2004", "model": "III"}, "track.model", "model II track"),
        ({"preset": "zhai-2004", "per_rail_seat": True}, "track.per_rail_seat", "per sleeper"),
    ],
)
def test_bad_track_layer_input(case_data, write_case, track, key, words):
    case_data["track"] = track
    with pytest.raises(CaseError) as err:
        load_case(write_case(case_data))
    assert err.value.key == key, str(err.value)
    assert words in str(err.value)


def test_python_api_refuses_inconsistent_approaches():
    deck = Track.from_parameters("III").support
    with pytest.raises(ValueError, match="sleeper spacing"):
        Track("III", deck, approach_support=dataclasses.replace(deck, d_s=0.65))
    with pytest.raises(ValueError, match="ballast mass on the approaches"):
        Track("III", deck, approach_support=DiscreteSupport(500e6, 2e5, 290.0, 0.6, 538e6, 1.2e5))
    with pytest.raises(ValueError, match="sub-ballast mass level"):
        Track("II", Track.from_parameters("II").support, sub_ballast=SubBallast(500.0, 1e8, 1e4))
    with pytest.raises(ValueError, match="alpha must be >= 0"):
        Rail(alpha=-1.0)
