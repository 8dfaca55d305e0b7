"""Validation of the ballasted-track models (Models I, II, III of the reference study).

Every test asserts numbers, with the tolerance justified where it is set; measured values
are attached with ``record_property`` and are the numbers quoted in docs/track-validation.md.

References: /work/shared/reference/benchmarks.md (B3: Winkler beam, equivalent modulus of
Model II), track.md (the models and the interpretation adopted), reference-study.txt (the
23.5 m viaduct and what the study reports for moving loads).  The independent solutions are
written here (a discretely supported rail) or in tests/analytic.py (the Winkler beam).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path

import numpy as np
import pytest

import analytic as A
from railbridge.fe.reactions import vertical_reactions
from railbridge.fe.static import static_displacement
from railbridge.fe.structure import build_structure
from railbridge.integrate.banded import band_to_sparse
from railbridge.integrate.base import LinearSystem
from railbridge.io.case_file import load_case
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.track import Track
from railbridge.post.spectral import amplitude_spectrum
from railbridge.solve import prepare, run
from railbridge.sweep import sweep

EXAMPLE = Path(__file__).resolve().parents[1] / "src" / "railbridge" / "examples" / "reference-viaduct.toml"

#: The reference viaduct (reference-study.txt): 23.5 m, E = 40 GPa, I = 0.4835 m^4, 21 080 kg/m.
BRIDGE = Bridge((23.5,), 40e9, 0.4835, 21080.0, RayleighDamping(0.235, 3.64e-4))
L = BRIDGE.length
RAIL_EI = 2 * 210e9 * 3055e-8  # two UIC60 rails lumped (track.md interpretation 1) [N m^2]
P = 100e3  # N
MODELS = ("I", "II", "III")


@functools.lru_cache(maxsize=None)
def _build(bridge: Bridge, track: Track | None):
    return build_structure(bridge, track)


def structure(model=None, bridge=BRIDGE, **track_kw):
    """The (cached) structure of ``bridge`` with track ``model`` (None: no track)."""
    return _build(bridge, None if model is None else Track.from_parameters(model, **track_kw))


def rail_deflection(s, u, x):
    idx, w = s.observe("rail", x)
    return np.sum(w * u[idx], axis=1)


# --- B3: Model I on the embankment = infinite Winkler beam ----------------------------------

def test_model_I_embankment_is_a_winkler_beam(record_property):
    # 100 kN in the middle of a 30 m approach: the clamped far end and the bridge are 15 m
    # away, beta * 15 = 18, and a boundary's effect on the response at the load goes there and
    # back, exp(-2 * 18) ~ 1e-16: the approach is an infinite beam on k = K_bv.
    k = 104e6
    beta = A.winkler_beta(k, RAIL_EI)
    x0 = -15.0
    dist = np.array([0.0, 0.5, 1.0, 2.0, math.pi / beta, 3.0, 4.0])  # pi/beta: w < 0 (uplift)
    errors = {}
    for h in (0.25, 0.125):  # 0.25 m is the default rail element of Model I
        s = structure("I", approach_length=30.0, rail_element_length=h)
        u = static_displacement(s, [x0], [P])
        ref = A.winkler_deflection(dist, P, k, RAIL_EI)
        ahead, behind = rail_deflection(s, u, x0 + dist), rail_deflection(s, u, x0 - dist)
        errors[h] = max(np.max(np.abs(ahead - ref)), np.max(np.abs(behind - ref))) / ref[0]
        if h == 0.25:
            w0 = float(ahead[0])
            record_property("w0_mm", w0 * 1e3)
            record_property("w0_ref_mm", float(ref[0]) * 1e3)
            record_property("shape_error_over_w0", float(errors[h]))
            # benchmarks.md B3 check value 0.5736 mm, within 1 %
            assert w0 == pytest.approx(0.5736e-3, rel=0.01)
    record_property("shape_error_over_w0_h0125", float(errors[0.125]))
    # Shape e^(-beta x)(cos + sin) on both sides: cubic elements converge as (beta h)^4;
    # at beta h = 0.30 that is 0.8 % times a small constant -- we allow 0.1 % of w(0)
    # (measured 3.3e-5) and require the 4th-order rate (16x per halving; > 8x asserted).
    assert errors[0.25] < 1e-3
    assert errors[0.25] / errors[0.125] > 8.0


# --- B3: Model II on the embankment = rail on discrete springs ------------------------------

def discrete_rail_deflection(d, k_support, load_offset, n_bays=100, sub=2):
    """Independent solution: an Euler-Bernoulli beam (RAIL_EI) on springs ``k_support`` [N/m]
    every ``d`` [m] (at x = j d, |j| <= n_bays, free ends), P at ``load_offset`` (a multiple of
    d / sub).  Nodes every d / sub, so supports and load sit on nodes and the cubic elements
    are exact.  Returns (x, w)."""
    h = d / sub
    x = np.arange(-n_bays * sub, n_bays * sub + 1) * h
    n = x.size
    ke = RAIL_EI / h**3 * np.array(
        [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
         [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]
    )
    K = np.zeros((2 * n, 2 * n))
    for e in range(n - 1):
        K[2 * e:2 * e + 4, 2 * e:2 * e + 4] += ke
    K[2 * np.arange(0, n, sub), 2 * np.arange(0, n, sub)] += k_support
    F = np.zeros(2 * n)
    F[2 * int(np.argmin(np.abs(x - load_offset)))] = P
    return x, np.linalg.solve(K, F)[0::2]


@pytest.mark.parametrize("where", ["on-sleeper", "mid-bay"])
def test_model_II_embankment_is_a_discretely_supported_rail(where, record_property):
    t = Track.from_parameters("II", approach_length=30.0)
    sup = t.support
    d = sup.d_s
    k_eq = sup.K_rp * sup.K_b / (sup.K_rp + sup.K_b)  # pad and ballast in series [N/m]
    s = structure("II", approach_length=30.0)
    xs = s.point_layers["sleeper"][0]
    x_sl = float(xs[np.argmin(np.abs(xs + 15.0))])  # the sleeper nearest x = -15 m
    off = 0.0 if where == "on-sleeper" else 0.5 * d
    x0 = x_sl + off
    xr, wr = discrete_rail_deflection(d, k_eq, off)
    probe = d * np.arange(-6, 7)  # sleepers around the load, relative to x_sl
    w_ref_sleepers = np.interp(probe, xr, wr)
    w_ref_load = float(np.interp(off, xr, wr))

    u = static_displacement(s, [x0], [P])
    w_sleepers = rail_deflection(s, u, x_sl + probe)
    w_load = float(rail_deflection(s, u, [x0])[0])
    # Tight: both are exact solutions of the same discrete problem (cubic elements are exact
    # for a beam loaded only at its nodes; the sleeper DOF condenses exactly to the series
    # spring), and the model's boundaries 15 m away act through exp(-2 beta 15) ~ 1e-17.
    # What is left is round-off: 1e-9 of the deflection.
    err_sl = float(np.max(np.abs(w_sleepers - w_ref_sleepers))) / w_ref_load
    record_property("w_load_ref_mm", w_ref_load * 1e3)
    record_property("max_error_at_sleepers", err_sl)
    assert err_sl < 1e-9
    # the sleeper under the rail moves by K_rp / (K_rp + K_b) of the rail (series springs)
    sl_idx = int(np.argmin(np.abs(xs - x_sl)))
    w_sleeper_mass = u[s.point_layers["sleeper"][1][sl_idx]]
    w_rail_at_sleeper = float(rail_deflection(s, u, [x_sl])[0])
    assert w_sleeper_mass == pytest.approx(w_rail_at_sleeper * sup.K_rp / (sup.K_rp + sup.K_b), rel=1e-9)
    if where == "mid-bay":
        # One rail element per bay: nodal values exact, but under a load inside the element
        # the Hermite interpolation misses the element's own (fixed-fixed) deflection,
        # P d^3 / (192 EI) at mid-element -- exactly.
        miss = P * d**3 / (192.0 * RAIL_EI)
        record_property("interpolation_miss_mm", miss * 1e3)
        assert w_load + miss == pytest.approx(w_ref_load, rel=1e-9)
        fine = structure("II", approach_length=30.0, rail_element_length=d / 2)  # node under the load
        w_load = float(rail_deflection(fine, static_displacement(fine, [x0], [P]), [x0])[0])
    assert w_load == pytest.approx(w_ref_load, rel=1e-9)
    record_property("w_load_mm", w_load * 1e3)

    # Winkler approximation (benchmarks.md B3): k = k_eq / d_s = 142.9e6 N/m^2, beta d = 0.775.
    # The independent solver above shows the error of the continuous approximation at the
    # load scales as (beta d)^4: -(beta d)^4 / 140 on a sleeper, +(beta d)^4 / 71 mid-bay as
    # beta d -> 0 (coefficients 20-30 % larger at beta d = 0.775): -0.34 % and +0.62 % here.
    # We allow 1 %, i.e. beta d up to ~0.85 -- Timoshenko's rule that the continuous model
    # holds for d < pi / (4 beta) = 0.61 m.  The order on-sleeper < Winkler < mid-bay (a
    # load between supports sees a softer rail) is asserted too.
    k = k_eq / d
    assert k == pytest.approx(142.9e6, rel=5e-4)
    beta = A.winkler_beta(k, RAIL_EI)
    w_wink = float(A.winkler_deflection(0.0, P, k, RAIL_EI))
    rel = w_load / w_wink - 1
    record_property("beta_d", beta * d)
    record_property("w_winkler_mm", w_wink * 1e3)
    record_property("winkler_error", rel)
    assert abs(rel) < 0.01
    assert (rel < 0) if where == "on-sleeper" else (rel > 0)


def test_sleeper_mass_does_not_enter_statics():
    # Statics: K u = F has no mass; a tenfold sleeper mass must give the same u exactly
    # (to round-off of the identical factorisation).
    a = structure("II", approach_length=30.0)
    b = structure("II", approach_length=30.0, params={"M_s": 3000.0})
    ua, ub = (static_displacement(s, [-15.0, 5.0], [P, P]) for s in (a, b))
    assert np.max(np.abs(ua - ub)) <= 1e-12 * np.max(np.abs(ua))


# --- equilibrium: reactions recomputed from the components ----------------------------------

BRIDGES = {
    "rigid": BRIDGE,
    "elastic": dataclasses.replace(BRIDGE, support_stiffness=(2e9, 3e9)),
    "two-span": Bridge((23.5, 17.0), 40e9, 0.4835, 21080.0, RayleighDamping(0.235, 3.64e-4)),
}
LOAD_SETS = {
    "midspan": [11.75],
    "near-supports": [0.3, 23.2],
    "at-supports": [0.0, 23.5],
    "approaches": [-5.0, -14.9, 38.4],  # -14.9: 0.1 m from the clamped rail end
    "straddling-ends": [-0.3, 0.2, 23.3, 23.8],
    "whole-line": [-14.0, -1.0, 7.3, 15.1, 22.9, 30.0],
}


@pytest.mark.parametrize("bridge", list(BRIDGES))
@pytest.mark.parametrize("model", [None, *MODELS])
def test_reactions_balance_the_load(model, bridge, record_property):
    s = structure(model, bridge=BRIDGES[bridge])
    worst = 0.0
    for name, pos in LOAD_SETS.items():
        pos = np.array(pos)
        loads = P * (1.0 + 0.25 * np.arange(pos.size))  # unequal, so a swapped share shows
        u = static_displacement(s, pos, loads)
        R = vertical_reactions(s, u, pos, loads)
        on = (pos >= s.running_x[0]) & (pos <= s.running_x[-1])  # loads off the model are ignored
        applied = float(loads[on].sum())
        if applied == 0.0:
            continue
        err = abs(sum(R.values()) - applied) / applied
        worst = max(worst, err)
        # the solve's residual is ~1e-13 of the load (condition number of K ~ 1e7 x eps);
        # 1e-9 leaves room and still catches any wrong connection (cf. the sensitivity test)
        assert err < 1e-9, (name, R)
    record_property("worst_relative_imbalance", worst)
    if model is None and bridge == "rigid":
        # statically determinate: the lever rule, including the share of a load standing on
        # a support's element (0.3 m: it does not enter u, only the element's shear)
        for x in (11.75, 0.3, 0.0):
            u = static_displacement(s, [x], [P])
            R = vertical_reactions(s, u, [x], [P])
            assert R["deck_support_0"] == pytest.approx(P * (1 - x / L), rel=1e-9)
            assert R["deck_support_1"] == pytest.approx(P * x / L, rel=1e-9, abs=1e-9 * P)
    if model is not None:
        # a load far out on the embankment is carried by the embankment
        u = static_displacement(s, [-7.5], [P])
        R = vertical_reactions(s, u, [-7.5], [P])
        assert R["approach_left"] > 0.999 * P


def test_reaction_balance_detects_a_wrong_stiffness():
    # The check is only worth something if a wrong K breaks it: add a ground spring of
    # 10 MN/m that is not in the component data to one rail DOF on the left approach.
    s = structure("III")
    K = s.system.stiffness.copy()
    u_b = K.shape[0] - 1
    dof = int(s.running_dofs[np.argmin(np.abs(s.running_x + 2.0)), 0])
    K[u_b, dof] += 10e6
    bad = dataclasses.replace(s, system=LinearSystem(s.system.mass, s.system.damping, K))
    u = static_displacement(bad, [-2.0], [P])
    imbalance = (P - sum(vertical_reactions(bad, u, [-2.0], [P]).values())) / P
    # the spurious spring carries 10e6 * w (w ~ 0.4 mm): about 4 % of the load
    assert imbalance == pytest.approx(10e6 * u[dof] / P, rel=1e-6)
    assert imbalance > 1e-2


# --- mass bookkeeping and f1 for both readings of the deck mass ------------------------------

def vertical_mass(s):
    """Translational mass [kg] the assembled M carries: r^T M r with r = 1 on every vertical
    DOF (deck, rail, sleepers, ballast), 0 on rotations and axial DOFs, plus the share of
    the beam elements' consistent mass that sits on fixed w DOFs (rigid deck supports,
    clamped rail ends) and so is not in M: for an element with one fixed end only
    int N^2 = 13 h / 35 of its m h is left on the free end."""
    r = np.zeros(s.n_dof)
    lines = [(s.mesh.x, s.deck_dofs, s.deck_mass_per_m)]
    if s.track is not None:
        lines.append((s.running_x, s.running_dofs, s.track.rail.mass))
    for _, dofs, _ in lines:
        r[dofs[dofs[:, 0] >= 0, 0]] = 1.0
    for _, dofs in s.point_layers.values():
        r[dofs] = 1.0
    free = float(r @ (band_to_sparse(s.system.mass) @ r))
    fixed = 0.0
    for x, dofs, m in lines:
        h = np.diff(x)
        n_fixed = (dofs[:-1, 0] < 0).astype(int) + (dofs[1:, 0] < 0).astype(int)
        fixed += float(np.sum(m * h * np.select([n_fixed == 1, n_fixed == 2], [1 - 13 / 35, 1.0], 0.0)))
    return free + fixed


def track_mass_split(s):
    """(track mass on the bridge, on the approaches) [kg] from the component data."""
    t = s.track
    rail_total = t.rail.mass * (s.running_x[-1] - s.running_x[0])
    on_b, off_b = t.rail.mass * L, rail_total - t.rail.mass * L
    if s.point_layers:
        xs = s.point_layers["sleeper"][0]
        pm = t.support.M_s + (t.support.M_b or 0.0)
        n_b = int(np.sum((xs >= 0) & (xs <= L)))
        on_b += n_b * pm
        off_b += (xs.size - n_b) * pm
    return on_b, off_b


@pytest.mark.parametrize("model", MODELS)
def test_mass_bookkeeping_and_f1(model, record_property):
    s0 = structure(None)
    m0 = vertical_mass(s0)
    assert m0 == pytest.approx(BRIDGE.mass * L, rel=1e-12)
    f1_none = float(s0.frequencies[0])
    record_property("f1_none_Hz", f1_none)
    record_property("v_res_none_kmh", 26.40 * f1_none * 3.6)
    f1 = {}
    for includes in (True, False):
        s = structure(model, deck_mass_includes_track=includes)
        t = s.track
        on_b, off_b = track_mass_split(s)
        m = vertical_mass(s)
        # the assembled M carries exactly the components (deck beam, rail beam, point masses)
        assert m == pytest.approx(s.deck_mass_per_m * L + on_b + off_b, rel=1e-12)
        pm = 0.0 if model == "I" else t.support.M_s + (t.support.M_b or 0.0)
        if includes:
            # unchanged against no track, apart from the track on the embankments -- up to
            # the sleepers' discreteness: the deck gives up m_track per metre (L / d_s = 39.17
            # sleepers' worth), the bridge holds a whole number of them (39 here).  At most
            # one sleeper (+ ballast) mass.
            excess = m - (m0 + off_b)
            assert abs(excess) <= pm + 1e-9 * m0
        else:
            # the whole modelled track adds, on the bridge too
            excess = m - (m0 + off_b)
            assert excess == pytest.approx(t.mass_per_metre * L, abs=pm + 1e-9 * m0)
        key = "included" if includes else "added"
        f1[includes] = float(s.frequencies[0])
        record_property(f"mass_excess_on_bridge_{key}_kg", excess)
        record_property(f"f1_{key}_Hz", f1[includes])
        record_property(f"v_res_{key}_kmh", 26.40 * f1[includes] * 3.6)
    # Included: same mass, so f1 stays at the deck's 2.7244 Hz but for the rail, which runs
    # on over the deck joints onto the ballast of the embankments and restrains the deck's
    # end rotations like a spring of order EI_rail beta: Rayleigh quotient
    # d(omega^2)/omega^2 ~ 4 EI_r beta L / (pi^2 EI_deck) = 0.75 %, d f / f ~ 0.4 % (measured
    # 0.22-0.25 %).  1 % tolerance.
    assert f1[True] == pytest.approx(f1_none, rel=0.01)
    assert f1[True] > f1_none
    # Added: at f1 the track moves with the deck (its own modes are above 50 Hz), so the extra
    # m_track per metre divides f1 by sqrt(1 + m_track / m).  The discrete sleepers' modal
    # weighting and count (39 against 39.17) differ from the smeared m_track by < 1 % of the
    # track mass, i.e. < 3e-4 of the total: 5e-4.
    m_track = Track.from_parameters(model).mass_per_metre
    assert f1[False] / f1[True] == pytest.approx(math.sqrt(BRIDGE.mass / (BRIDGE.mass + m_track)), rel=5e-4)


# --- the reference viaduct with the ICE2 --------------------------------------------------------

@functools.lru_cache(maxsize=None)
def viaduct_case(track: Track | None):
    case = load_case(EXAMPLE)
    return dataclasses.replace(case, track=track)


@functools.lru_cache(maxsize=None)
def peaks(track: Track | None, speed_kmh: float):
    """(max |w|, max |a| filtered) at mid-span for one passage."""
    case = viaduct_case(track)
    r = run(case, speed_kmh, _prepared(track))
    return float(np.max(np.abs(r.displacement[:, 0]))), float(np.max(np.abs(r.acceleration[:, 0])))


@functools.lru_cache(maxsize=None)
def _prepared(track: Track | None):
    return prepare(viaduct_case(track))


@pytest.mark.parametrize("speed", [260.0, 140.0])
@pytest.mark.parametrize("model", ["III", "I"])
def test_convergence_rail_mesh_and_approach_length(model, speed, record_property):
    base = Track.from_parameters(model)
    variants = {
        "rail_mesh_halved": dataclasses.replace(base, rail_element_length=base.element_length / 2),
        "approach_doubled": dataclasses.replace(base, approach_length=2 * base.approach_length),
    }
    d0, a0 = peaks(base, speed)
    record_property("max_displacement_mm", d0 * 1e3)
    record_property("max_acceleration_ms2", a0)
    for name, tr in variants.items():
        d, a = peaks(tr, speed)
        record_property(f"{name}_displacement_change", d / d0 - 1)
        record_property(f"{name}_acceleration_change", a / a0 - 1)
        # < 1 % on the peak deck displacement (measured <= 2e-5); acceleration reported
        assert abs(d / d0 - 1) < 0.01, name


def _zeta1(structure):
    """Damping ratio of the first mode, phi^T C phi / (2 omega) (phi mass-normalised)."""
    phi = structure.modes.vectors[:, 0]
    w = 2 * math.pi * structure.frequencies[0]
    return float(phi @ (band_to_sparse(structure.system.damping) @ phi) / (2 * w))


SPECTRUM_SPEED = 140.0


@functools.lru_cache(maxsize=None)
def speed_sweep(model: str | None, step: float):
    """Max mid-span displacement and filtered acceleration over 140-300 km/h, and the raw
    mid-span acceleration at 140 km/h aligned in time with the no-track run."""
    track = None if model is None else Track.from_parameters(model)
    case = viaduct_case(track)
    speeds = np.arange(140.0, 300.0 + 1e-9, step)
    kept = {}
    sw = sweep(case, speeds, keep_histories=False, prepared=_prepared(track),
               on_result=lambda r: kept.update({r.speed_kmh: r}) if r.speed_kmh == SPECTRUM_SPEED else None)
    env = sw.envelope.of_point("midspan")
    r = kept[SPECTRUM_SPEED]
    # t = 0 when the leading axle enters the model: a / v earlier with a track.  Drop that
    # lead-in so that every record starts with the leading axle at the left support.
    lead = 0 if track is None else int(round(track.approach_length / (SPECTRUM_SPEED / 3.6) / r.dt))
    return {
        "speeds": speeds,
        "disp": env["max_displacement_m"],
        "acc": env["max_acceleration_ms2"],
        "acc140": r.acceleration_raw[lead:, 0],
        "dt": r.dt,
        "zeta1": _zeta1(sw.prepared.structure),
        "f1": float(sw.prepared.structure.frequencies[0]),
    }


def band_rms(acc, dt, lo, hi):
    """RMS of the amplitude spectrum over lo <= f <= hi [Hz] (sqrt of the summed squares)."""
    f, amp = amplitude_spectrum(acc, dt)
    sel = (f >= lo) & (f <= hi)
    return float(np.sqrt(np.sum(amp[sel] ** 2)))


def check_against_no_track(model, step, record_property):
    ref, res = speed_sweep(None, step), speed_sweep(model, step)
    v = res["speeds"]
    kd, ka = int(np.argmax(res["disp"])), int(np.argmax(res["acc"]))
    kd0, ka0 = int(np.argmax(ref["disp"])), int(np.argmax(ref["acc"]))
    d_ratio = res["disp"][kd] / ref["disp"][kd0]
    a_ratio = res["acc"][ka] / ref["acc"][ka0]
    dzeta = 1 - res["zeta1"] / ref["zeta1"]
    for name, val in {
        "max_displacement_mm": res["disp"][kd] * 1e3, "speed_max_displacement_kmh": v[kd],
        "max_acceleration_ms2": res["acc"][ka], "speed_max_acceleration_kmh": v[ka],
        "none_max_displacement_mm": ref["disp"][kd0] * 1e3, "none_speed_max_displacement_kmh": v[kd0],
        "none_max_acceleration_ms2": ref["acc"][ka0], "none_speed_max_acceleration_kmh": v[ka0],
        "displacement_ratio": d_ratio, "acceleration_ratio": a_ratio,
        "zeta1": res["zeta1"], "zeta1_none": ref["zeta1"], "f1_Hz": res["f1"],
        "displacement_ratio_by_speed": np.round(res["disp"] / ref["disp"], 4).tolist(),
        "acceleration_ratio_by_speed": np.round(res["acc"] / ref["acc"], 4).tolist(),
    }.items():
        record_property(name, float(val) if np.isscalar(val) else val)
    # The study: with moving loads the track models hardly change the maxima.  Here the
    # resonance (ICE2, 26.40 m coaches, ~260 km/h) dominates, i.e. mode 1, which the track
    # barely touches; what does change is mode 1's damping: the deck's Rayleigh alpha M acts
    # on the deck's mass only (track.md interpretation 4), and with the track mass taken off
    # the deck zeta_1 falls by dzeta (0.6 / 2.2 / 4.4 % for I / II / III; the dashpots add
    # little at 2.7 Hz).  A resonant peak grows at most like 1 / zeta, so we allow dzeta +
    # 1 % (for f1's 0.2 % shift on the 5 km/h grid and the load spreading); measured: within
    # half of that.
    tol = dzeta + 0.01
    assert abs(d_ratio - 1) < tol
    assert abs(a_ratio - 1) < tol
    # the resonance stays where it was (f1 moves by 0.25 %, 0.6 km/h: less than a step)
    assert abs(v[kd] - v[kd0]) <= step + 1e-9 and abs(v[ka] - v[ka0]) <= step + 1e-9

    # Spectrum of the raw mid-span acceleration at 140 km/h (study Fig. 10), records aligned
    # on the leading axle's arrival on the deck and cut to the same length.
    n = ref["acc140"].size
    a0, a1 = ref["acc140"], res["acc140"][:n]
    ratios = {band: band_rms(a1, res["dt"], *band) / band_rms(a0, ref["dt"], *band)
              for band in ((10.0, 30.0), (0.0, 10.0), (30.0, 100.0))}
    record_property("rms_10_30Hz_ratio", ratios[(10.0, 30.0)])
    record_property("rms_0_10Hz_ratio", ratios[(0.0, 10.0)])
    record_property("rms_30_100Hz_ratio", ratios[(30.0, 100.0)])
    # The study: the track filters 10-30 Hz.  Measured: it cuts that band's RMS to 0.16-0.23
    # of the no-track value; we assert it at least halves it (a factor 2 margin).
    assert ratios[(10.0, 30.0)] < 0.5
    # ... while the quasi-static / first-mode content below 10 Hz is untouched (measured
    # within 1.2 %; 5 % allows for the first mode's damping change above).
    assert ratios[(0.0, 10.0)] == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("model", MODELS)
def test_reference_viaduct_ice2_step10(model, record_property):
    check_against_no_track(model, 10.0, record_property)


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_reference_viaduct_ice2_full_sweep(model, record_property):
    # the study's sweep: 140-300 km/h every 5 km/h
    check_against_no_track(model, 5.0, record_property)


def test_reactions_refuse_eccentric_longitudinal_springs():
    # With eccentricity > 0 the longitudinal springs of Model I act on the deck's w DOFs
    # through its axial DOFs, which Structure does not expose: refuse rather than be wrong.
    s = structure("I", eccentricity=0.5)
    with pytest.raises(NotImplementedError):
        vertical_reactions(s, np.zeros(s.n_dof))
