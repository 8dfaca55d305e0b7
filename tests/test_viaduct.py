"""Viaducts: chains of simply supported decks under one track (issue 25).

- Without a track a chain of n decks on rigid piers is n independent decks: each span's
  response is the single span's, shifted by the time the train takes to reach it (FE and
  modal, to 1e-9 of the peak: both are the same arithmetic on each deck's block, the FE to
  rounding and the modal solver on each deck's own modes).
- The assembly (bearings, pier heads, gaps, Models I-III across the joints) against the
  reactions recomputed from the components (:mod:`railbridge.fe.reactions`) and the closed
  forms of springs in series.
- The car bodies' response span by span against an independent modal model of the decks
  with the car's ODE (tests/modal_chain.py, scipy's DOP853).
- The per-span envelopes, the default outputs, the design-check rows of a viaduct.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import modal_chain as MC
import modal_multibody as MB
from railbridge.fe.reactions import vertical_reactions
from railbridge.fe.static import static_displacement
from railbridge.fe.structure import build_structure
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.track import Track
from railbridge.model.train import Train
from railbridge.solve import prepare
from test_multibody_validation import rb_cars

L, E, I, MASS = 23.5, 40e9, 0.4835, 21080.0
EI = E * I
RAYLEIGH = RayleighDamping(0.235, 3.64e-4)


def chain(n=3, **kw) -> Bridge:
    return Bridge(spans=(L,) * n, E=E, I=I, mass=MASS, damping=RAYLEIGH, joints=(True,) * (n - 1), **kw)


def _ice2_case(bridge, outputs, solver="fe", dt=0.001) -> Case:
    from railbridge import library

    return Case("chain", bridge, library.get_train("ICE2"),
                Analysis(integrator="newmark", dt=dt, free_vibration=0.5, solver=solver), outputs)


@pytest.mark.parametrize("solver", ["fe", "modal"])
@pytest.mark.parametrize("kw", [{}, {"joint_gap": 0.5}, {"bearing_stiffness": (2e9,) * 6, "joint_gap": 0.5}],
                         ids=["rigid", "gap", "elastic-bearings"])
def test_bare_chain_is_the_single_span_shifted(solver, kw):
    """Each deck of a bare chain (rigid piers) responds as the deck alone, shifted by the
    time to reach it: displacement and unfiltered acceleration at every mid-span to 1e-9 of
    their peaks (measured 7e-12 FE, 1e-13 modal).  The speed makes the shift a whole number of
    steps (one deck and gap in 200 steps).  On elastic bearings a gap keeps every axle off the
    left deck's end at a step (a load exactly at a deck end node stands on the deck alone but
    on the next deck, or the gap, in a chain: a one-step difference, 4e-4 of the peak, that
    rigid bearings do not feel)."""
    b = chain(3, **kw)
    gap = b.joint_gap
    one = dataclasses.replace(b, spans=(L,), joints=(), joint_gap=0.0,
                              bearing_stiffness=(), support_stiffness=b.bearing_stiffness[:2] or ())
    dt = 0.001
    v = 3.6 * (L + gap) / (200 * dt)
    p1 = prepare(_ice2_case(one, (OutputPoint("mid", L / 2),), solver))
    pn = prepare(_ice2_case(b, tuple(OutputPoint(f"m{k}", float(b.span_starts[k]) + L / 2) for k in range(3)), solver))
    r1, rn = p1.method.run(p1, v), pn.method.run(pn, v)
    for k in range(3):
        s = 200 * k
        m = min(r1.t.size, rn.t.size - s)
        for a, b_ in ((r1.displacement[:m, 0], rn.displacement[s:s + m, k]),
                      (r1.acceleration_raw[:m, 0], rn.acceleration_raw[s:s + m, k])):
            assert np.abs(a - b_).max() <= 1e-9 * np.abs(a).max()


def test_chain_modes_are_each_decks():
    """On rigid piers without track the chain's modes are each deck's (n-fold), the cut-off
    and the damping those of one deck; an elastic pier couples the decks (one block) and
    splits the n-fold first frequency."""
    one = build_structure(Bridge(spans=(L,), E=E, I=I, mass=MASS, damping=RAYLEIGH))
    s = build_structure(chain(4))
    assert len(s.blocks) == 4 and s.bandwidth == 3
    np.testing.assert_allclose(s.frequencies[:4], one.frequencies[0], rtol=1e-12)
    assert s.cutoff_hz == one.cutoff_hz and s.deck_rayleigh[0] == one.rayleigh
    c = build_structure(chain(4, pier_stiffness=(1e10,) * 3))
    assert len(c.blocks) == 1 and c.bandwidth == 4
    assert c.frequencies[0] < c.frequencies[3] < one.frequencies[0] * (1 + 1e-12)


@pytest.mark.parametrize("kw, expected_mm", [
    ({}, 0.0),
    ({"bearing_stiffness": (2e9,) * 6}, 0.25),
    ({"bearing_stiffness": (2e9,) * 6, "pier_stiffness": (1e10,) * 2}, 0.30),
    ({"bearing_stiffness": (2e9,) * 6, "pier_stiffness": (1e10,) * 2, "pier_mass": (2e5,) * 2}, 0.30),
    ({"pier_stiffness": (1e10,) * 2}, 0.05),
], ids=["rigid", "bearings", "bearings-pier", "bearings-pier-mass", "pier"])
def test_static_deflection_is_springs_in_series(kw, expected_mm):
    """A point load P at the middle deck's mid-span: the deck's P L^3 / 48 EI plus its ends'
    settlement, each end carrying P/2 through its bearing and its pier in series:
    P/2 (1/k_b + 1/k_p) (springs in series, the pier carrying nothing else)."""
    b = chain(3, element_length=L / 20, **kw)  # a node at mid-span: the Hermite beam's nodal values are exact
    s = build_structure(b)
    x, P = float(b.span_starts[1]) + L / 2, 1e6
    u = static_displacement(s, [x], [P])
    idx, w = s.observe("deck", [x])
    beam = P * L**3 / (48 * EI)
    assert float((w * u[idx]).sum()) == pytest.approx(beam + expected_mm * 1e-3, rel=1e-9)


@pytest.mark.parametrize("model", [None, "I", "II", "III"])
@pytest.mark.parametrize("gap", [0.0, 0.3])
@pytest.mark.parametrize("kw", [{}, {"bearing_stiffness": (2e9,) * 6, "pier_stiffness": (1e10,) * 2},
                                {"bearing_stiffness": (2e9,) * 6, "pier_stiffness": (1e10,) * 2,
                                 "pier_mass": (1e5,) * 2},
                                {"bearing_stiffness": (None, None, 2e9, None, 2e9, None), "pier_stiffness": (1e10,) * 2}],
                         ids=["rigid", "condensed-pier", "pier-dof", "mixed"])
def test_reactions_balance_the_loads(model, gap, kw):
    """The vertical forces to the ground, recomputed from the components (bearings, pier
    springs, the track's columns and layer, loads on a rigid pier head in a gap), sum to the
    applied loads: 1e-9 (measured 3e-12), for every track model across the joints."""
    b = chain(3, joint_gap=gap, **kw)
    t = None if model is None else Track.from_parameters(model, approach_length=10.0)
    s = build_structure(b, t)
    pos = [5.0, L + gap / 2, L + gap + L / 2, 2 * L + 2 * gap - 0.01, 60.0]
    P = [1e5, 2e5, 3e5, 4e5, 5e5]
    R = vertical_reactions(s, static_displacement(s, pos, P), pos, P)
    assert sum(R.values()) == pytest.approx(sum(P), rel=1e-9)


@pytest.mark.parametrize("speed_kmh, tol", [(90.0, 2e-4), (250.0, 1e-3)])
def test_car_body_build_up_against_modal_chain(speed_kmh, tol):
    """One AVE S-103 car over four bare decks: its body acceleration b_v per span crossed
    (the largest over its three points while over the span) against the independent modal
    model of the decks with the car's ODE (tests/modal_chain.py: 12 modes per deck, DOP853).
    At 90 km/h (V / L = 1.06 Hz, the car's bounce) b_v builds up from 0.15 to 0.32 m/s^2
    over the first four spans.  Agreement measured 6e-5 (90 km/h) and 4e-4 (250 km/h) of the
    largest value; the tolerances stand for the model difference at the joints' kinks
    (railbridge's unilateral contact flies off a deck end and lands, the reference crosses
    with an impulse: tests/test_multibody_validation.py), larger at speed."""
    car = MB.s103_intermediate_car()
    c = rb_cars([car])
    train = Train("S-103 car", c.axle_offsets, c.static_loads(), source="vehicles.md", cars=c)
    b = dataclasses.replace(chain(4), element_length=L / 80)
    case = Case("chain", b, train, Analysis(integrator="newmark", dt=2.5e-4, free_vibration=0.5),
                tuple(OutputPoint(f"m{k}", k * L + L / 2) for k in range(4)), train_model="multibody")
    p = prepare(case)
    r = p.method.run(p, speed_kmh)
    got = r.vehicles.summarize().body_acceleration_by_span[0]
    ref = MC.simulate_chain(L, 4, EI, MASS, [car], speed_kmh / 3.6, float(r.t[-1]), n_modes=12,
                            rayleigh=(RAYLEIGH.alpha, RAYLEIGH.beta), t_eval=r.t, rtol=1e-8)
    x, a = ref.body_x, np.abs(ref.body_acc)
    want = [np.where((x >= k * L) & ((x < (k + 1) * L) if k < 3 else (x <= 4 * L)), a, 0.0).max() for k in range(4)]
    assert np.abs(got - want).max() <= tol * max(want)
    if speed_kmh == 90.0:  # the build-up itself
        assert got[0] < 0.6 * got[3] and np.all(np.diff(got) > 0)


def test_default_outputs_and_span_envelopes():
    """Default outputs: every mid-span, and both deck ends at a joint where they move; the
    span-by-span envelope names each span's peak and the governing span."""
    from railbridge.post.spans import span_envelopes, span_of_output

    rigid = Case.midspan_outputs(chain(3))
    assert [o.name for o in rigid] == ["span1_mid", "span2_mid", "span3_mid"]
    b = chain(3, bearing_stiffness=(2e9,) * 6)
    outs = Case.midspan_outputs(b)
    assert [o.name for o in outs][3:] == ["joint1_left", "joint1_right", "joint2_left", "joint2_right"]
    assert [span_of_output(b, o.x, o.side) for o in outs] == [0, 1, 2, 0, 1, 1, 2]
    rows = [{"point": o.name, "speed_kmh": v, "max_displacement_m": 1e-3 * (i + v / 100),
             "max_acceleration_ms2": 1.0 + (i == 1) * v / 100} for i, o in enumerate(outs) for v in (200.0, 250.0)]
    env = span_envelopes(b, outs, rows, [{"speed_kmh": 250.0, "body_acceleration_by_span_ms2": [0.1, 0.3, 0.2]}])
    assert env["governing"] == {"displacement": 3, "acceleration": 2, "body_acceleration": 2}
    s2 = env["spans"][1]
    assert s2["point_max_displacement"] == "joint2_left" and s2["speed_max_acceleration_kmh"] == 250.0


def test_sweep_writes_the_spans(tmp_path):
    """``railbridge sweep`` of a chain writes spans.csv, summary.json's "spans" and the
    figure of the peak response against the span number."""
    from railbridge.cli import main

    case = tmp_path / "v.toml"
    case.write_text("""title = "3 decks"
[bridge]
spans = [23.5, 23.5, 23.5]
joints = true
E = 40e9
I = 0.4835
mass = 21080.0
bridge_type = "prestressed-concrete"
[train]
name = "ICE2"
[analysis]
speeds_kmh = [200.0, 250.0]
""", encoding="utf-8")
    assert main(["sweep", str(case), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    spans = summary["spans"]
    assert [r["span"] for r in spans["spans"]] == [1, 2, 3] and spans["governing"]["acceleration"] in (1, 2, 3)
    assert (tmp_path / "out" / "spans.csv").read_text().splitlines()[0].startswith("span,deck,start_m")
    assert (tmp_path / "out" / "figures" / "spans.png").stat().st_size > 10_000
    bridge = summary["bridge"]  # the chain as built: 3 decks, 4 bearings (two at each joint)
    assert bridge["joints"] == [True, True] and bridge["decks"] == [[1, 1], [2, 2], [3, 3]]
    assert bridge["span_start_x_m"] == [0.0, 23.5, 47.0] and bridge["joint_gap_m"] == 0.0
    assert [(b["support"], b["deck"]) for b in bridge["bearings"]] == [(0, 1), (1, 1), (1, 2), (2, 2), (2, 3), (3, 3)]
    assert {b["stiffness_N_per_m"] for b in bridge["bearings"]} == {"rigid"}


def _end_rotation_closed_form(span: float) -> float:
    """Largest end rotation [rad] of a simply supported span under LM71 (alpha = 1, no Phi):
    theta_A(a) = P b (L^2 - b^2) / (6 EI L), b = L - a, the influence line of a unit load at
    a, with the four 250 kN axles at 1.6 m and 80 kN/m wherever it adds (all of the span
    outside the axles' 6.4 m zone), by brute force on a 1 cm grid."""
    a = np.linspace(0.0, span, int(span / 0.01) + 1)
    eta = (span - a) * (span**2 - (span - a) ** 2) / (6 * EI * span)
    best = 0.0
    for lead in np.arange(-4.8, span + 0.01, 0.01):
        pts = lead + np.array([0.0, 1.6, 3.2, 4.8])
        inside = (pts >= 0) & (pts <= span)
        point = 250e3 * np.interp(pts[inside], a, eta).sum()
        zone = (a >= lead - 0.8) & (a <= lead + 5.6)
        q = 80e3 * np.trapezoid(np.where(zone, 0.0, eta), a)
        best = max(best, point + q)
    return best


def test_viaduct_check_rows(tmp_path):
    """The design check of a chain of three bare decks: span factor 1.0 (three successive
    simply supported spans; the issue-22 reference value 1.52 of the comfort deflection with
    Φ3), every deck's basis, the deck-end rotation against its closed form (Φ3 of 23.5 m) and
    δV = 0 on rigid bearings."""
    from railbridge.checks.design import design_check
    from railbridge.checks.dynamic_factor import phi3
    from railbridge.model.design import DesignSettings

    b = chain(3)
    case = dataclasses.replace(_ice2_case(b, Case.midspan_outputs(b)), design=DesignSettings(250.0, trains=("ICE2",)))
    res = design_check(case)
    rows = {c["id"]: c for c in res["checks"]}
    assert "span factor 1 " in rows["comfort-deflection"]["note"]
    assert rows["comfort-deflection"]["utilisation"] == pytest.approx(1.52, abs=0.01)
    # at a joint the angle between the two ends under one placement: the axles and their
    # zone on one deck (its own worst), 80 kN/m over all of the other (q L^3 / 24 EI)
    theta = (_end_rotation_closed_form(L) + 80e3 * L**3 / (24 * EI)) * phi3(L)
    r = rows["deck-end-rotation"]
    assert r["governing"].startswith("joint") and r["value"] == pytest.approx(theta, rel=2e-3)
    assert r["limit"] == 10e-3
    assert rows["deck-end-displacement"]["value"] == 0.0 and rows["deck-end-displacement"]["limit"] == 2e-3
    items = {i["item"] for i in res["basis"]}
    assert {"viaduct", "deck ends (viaduct)"} <= items
    two = dataclasses.replace(case, bridge=chain(2), outputs=Case.midspan_outputs(chain(2)))
    rows2 = {c["id"]: c for c in design_check(two)["checks"]}
    assert "span factor 0.7" in rows2["comfort-deflection"]["note"]


def test_viaduct_check_bearings_give_relative_displacement():
    """With elastic bearings the deck ends at a joint move apart under LM71 on one deck: δV,
    the larger of the joint's and the abutment's relative displacement, is that of the
    bearings (LM71's bearing force over k), within the few per cent the load's placement adds."""
    from railbridge.checks.design import design_check
    from railbridge.model.design import DesignSettings

    b = chain(3, bearing_stiffness=(1e9,) * 6)
    case = dataclasses.replace(_ice2_case(b, Case.midspan_outputs(b)), design=DesignSettings(150.0, trains=("ICE2",)))
    rows = {c["id"]: c for c in design_check(case)["checks"]}
    r = rows["deck-end-displacement"]
    assert r["limit"] == 3e-3 and 0.4e-3 < r["value"] < 3e-3


@pytest.mark.slow
def test_viaduct_example_runs(tmp_path):
    """``railbridge example viaduct``: ten decks, Model III, the AVE S-103 as multibody cars;
    one speed runs to a finite result with the spans written (each span's mid-span, b_v per
    span of the eight cars)."""
    from railbridge.cli import main

    assert main(["example", "viaduct", "--out", str(tmp_path)]) == 0
    out = tmp_path / "res"
    assert main(["run", str(tmp_path / "viaduct.toml"), "--speed-kmh", "240", "--out", str(out), "--no-plots"]) == 0
    spans = json.loads((out / "summary.json").read_text())["spans"]["spans"]
    assert len(spans) == 10
    for r in spans:
        assert 0.02 < r["max_displacement_m"] < 0.08 and 0.5 < r["max_body_acceleration_ms2"] < 3.0


@pytest.mark.parametrize("model", ["II", "III"])
def test_sleepers_stay_periodic_across_the_joints(model):
    """Models II/III over a chain with 0.3 m gaps: the sleepers keep one spacing d_s from
    approach to approach (the track does not know the joints), and a sleeper that falls into
    a gap still has its column (on the pier head)."""
    t = Track.from_parameters(model, approach_length=10.0)
    s = build_structure(chain(3, joint_gap=0.3), t)
    x = s.point_layers["sleeper"][0]
    assert np.ptp(np.diff(x)) < 1e-9 and np.diff(x)[0] == pytest.approx(t.support.d_s, rel=1e-12)
    assert x[0] < -9.0 and x[-1] > 3 * L + 0.6 + 9.0  # both approaches


def test_bare_chain_surface_kinks_are_the_deck_ends():
    """Without a track a vehicle meets a kink at both deck ends of each joint (one where the
    ends meet without a gap) besides the two abutments; with a track none at the joints."""
    from railbridge.model.profile import Profile
    from railbridge.passage import line_kinks, surface_kinks

    flat = Profile.none()
    gap = _ice2_case(chain(3, joint_gap=0.3), (OutputPoint("m", L / 2),))
    kinks = surface_kinks(gap, flat)
    assert [w for _, w in kinks].count("deck joint") == 4 and [w for _, w in kinks].count("deck end") == 2
    np.testing.assert_allclose([x for x, w in kinks if w == "deck joint"], [L, L + 0.3, 2 * L + 0.3, 2 * L + 0.6])
    np.testing.assert_allclose(line_kinks(gap, flat), [L, L + 0.3, 2 * L + 0.3, 2 * L + 0.6])
    closed = _ice2_case(chain(3), (OutputPoint("m", L / 2),))
    assert [x for x, w in surface_kinks(closed, flat) if w == "deck joint"] == [L, 2 * L]
    tracked = dataclasses.replace(closed, track=Track.from_parameters("III", approach_length=10.0))
    assert not [w for _, w in surface_kinks(tracked, flat) if w == "deck joint"] and line_kinks(tracked, flat) is None
