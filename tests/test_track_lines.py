"""Track lines on a deck with torsion (issue 26, item 2): every line its own track, resting on
the deck at its lateral position (the track's deck springs act on ``w + y phi``).

Validation:

- static, Model II on a line at y = 2.5 m: the sleepers' forces on the deck, taken from the
  solution, load a fork-supported shaft and a simply supported beam; the deck's nodal twist
  and deflection are those closed forms' (linear and Hermite elements are exact at the nodes
  under point loads), and the torques the runs record equal the equilibrium torque of those
  forces;
- dynamic, Models I-III: a train on one track of a deck with two identical tracks at
  y = +-2.5 m deflects and accelerates the deck axis exactly as the same train on the plane
  model with one track of twice the stiffness, mass and damping (mirror symmetry and
  superposition, exact for a linear model; measured to rounding);
- one line at y = 0 carrying [track] is the case without lines, bit for bit.
"""

from __future__ import annotations

import dataclasses
from dataclasses import replace

import numpy as np
import pytest

from railbridge.fe.static import static_displacement
from railbridge.fe.structure import build_structure
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.lines import Line, TrainRun
from railbridge.model.torsion import DeckTorsion
from railbridge.model.track import Track
from railbridge.model.train import Train
from railbridge.solve import prepare

L, E, I, MASS = 23.5, 40e9, 0.4835, 21080.0
GJ, IP = 5e10, 4e5
RAYLEIGH = RayleighDamping(0.235, 3.64e-4)
Y = 2.5


def deck(torsion: bool = True, **kw) -> Bridge:
    t = DeckTorsion((GJ,), (IP,), ()) if torsion else None
    return Bridge((L,), E, I, MASS, RAYLEIGH, torsion=t, **kw)


def track(model: str, **kw) -> Track:
    return Track.from_parameters(model, deck_mass_includes_track=False, **kw)


def doubled(t: Track) -> Track:
    """``t`` with every stiffness, mass and damping doubled (rails of twice I and A, twice each
    spring, dashpot and mass of its support): two identical tracks moving together."""
    def twice(sup):
        if sup is None:
            return None
        keep = {"d_s"}
        return replace(sup, **{f.name: 2 * getattr(sup, f.name) for f in dataclasses.fields(sup)
                               if f.name not in keep and isinstance(getattr(sup, f.name), float)})
    return replace(t, rail=replace(t.rail, I=2 * t.rail.I, A=2 * t.rail.A), support=twice(t.support),
                   approach_support=twice(t.approach_support), sub_ballast=twice(t.sub_ballast))


def _phi_unit(x, s, GJ_=GJ):
    """Twist at x under a unit torque at s, forks at 0 and L."""
    return np.where(x <= s, (L - s) * x, s * (L - x)) / (GJ_ * L)


def _w_unit(x, s):
    """Deflection (down) at x under a unit downward force at s, simply supported beam."""
    a, b = np.minimum(x, s), np.maximum(x, s)
    return a * (L - b) * (L * L - a * a - (L - b) ** 2) / (6 * E * I * L)


def test_static_eccentric_track_against_closed_forms():
    tk = track("II")
    lines = (Line("up", Y, tk),)
    s = build_structure(deck(), tk, lines=lines)
    up = s.on_line("up")
    P, x0 = 100e3, 6.0
    u = static_displacement(up, [x0], [P])
    cols = up.columns
    xs = np.asarray(cols["x"])
    on = (xs >= 0.0) & (xs <= L)
    idx, w = s.observe("deck", xs[on], y=Y)
    deck_at = np.sum(w * u[idx], axis=1)
    F = tk.support.K_b * (u[cols["sleeper"][on]] - deck_at)  # the sleepers' forces on the deck
    # nearly all of the load reaches the deck 6 m from the abutment (the rest runs along the rail)
    assert 0.99 * P < F.sum() < 1.001 * P
    xn = s.mesh.x
    phi = np.where(s.twist_dofs >= 0, u[np.clip(s.twist_dofs, 0, None)], 0.0)
    phi_exact = np.array([np.sum(F * Y * _phi_unit(x, xs[on])) for x in xn])
    # linear torsion elements are exact at the nodes under point torques: rounding only
    assert np.abs(phi - phi_exact).max() <= 1e-9 * np.abs(phi_exact).max()
    wn = np.where(s.deck_dofs[:, 0] >= 0, u[np.clip(s.deck_dofs[:, 0], 0, None)], 0.0)
    w_exact = np.array([np.sum(F * _w_unit(x, xs[on])) for x in xn])
    assert np.abs(wn - w_exact).max() <= 1e-9 * np.abs(w_exact).max()
    # the recorded torque at the output points (the state part; with a track no axle term)
    from railbridge.fe.torsion import torsion_plan

    pts = np.array([L / 4, L / 2, 0.75 * L])
    plan = torsion_plan(s, pts)
    rows = plan.rows
    T = np.sum(rows.weights[:, 0, :] * u[rows.idx], axis=1)[:pts.size]
    R = Y * np.sum(F * (L - xs[on]) / L)  # the left fork's torque
    T_exact = np.array([R - Y * F[xs[on] <= x].sum() for x in pts])
    assert np.abs(T - T_exact).max() <= 1e-8 * P * Y


def _case(lines, tk, outputs, model="moving-loads", torsion=True, speed=250.0, runs=None):
    train = Train("two axles", np.array([0.0, 3.0]), np.array([170e3, 170e3]))
    analysis = Analysis(dt=1e-3, speeds_kmh=(speed,), free_vibration=0.2, solver="fe")
    first = lines[0].name if lines else None
    if runs is None and lines:
        runs = (TrainRun(train, first),)
    return Case("lines", deck(torsion, element_length=0.5), train, analysis, outputs, track=tk,
                lines=lines, runs=runs or ())


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_one_track_of_a_symmetric_two_track_deck_is_the_plane_doubled_track(model):
    tk = track(model)
    outs = (OutputPoint("mid", L / 2), OutputPoint("q", L / 4))
    two = _case((Line("up", Y, tk), Line("down", -Y, tk)), tk, outs)
    plane = _case((), doubled(tk), outs, torsion=False)
    a = prepare(two).method.run(prepare(two), 250.0)
    pb = prepare(plane)
    b = pb.method.run(pb, 250.0)
    assert a.t.size == b.t.size
    # exact in exact arithmetic; the two models number and sum differently: rounding
    for q in ("displacement", "acceleration"):
        ra, rb = getattr(a, q), getattr(b, q)
        assert np.abs(ra - rb).max() <= 1e-9 * np.abs(rb).max(), q  # measured 5e-11 (Model I, acceleration)
    # the loaded track twists the deck: its edge moves more than its axis
    edge = replace(two, outputs=(OutputPoint("edge", L / 2, y=6.0), *outs))
    pe = prepare(edge)
    r = pe.method.run(pe, 250.0)
    assert np.abs(r.displacement[:, 0]).max() > 1.05 * np.abs(r.displacement[:, 1]).max()
    assert r.torsion.max_twist > 0.0


def test_one_line_at_the_axis_is_the_case_without_lines():
    tk = track("III")
    outs = (OutputPoint("mid", L / 2), OutputPoint("rail", L / 2, "rail"))
    with_line = _case((Line("track", 0.0, tk),), tk, outs, torsion=False)
    without = _case((), tk, outs, torsion=False)
    pa, pb = prepare(with_line), prepare(without)
    a, b = pa.method.run(pa, 250.0), pb.method.run(pb, 250.0)
    assert np.array_equal(a.displacement, b.displacement)
    assert np.array_equal(a.acceleration, b.acceleration)


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_the_model_size_guard_counts_every_track(model):
    """The resource guard's DOF estimate (before anything is built) holds the second line's
    track and the twist DOFs: within 6 % of the assembled model, as for one track (measured
    2-5 %, both)."""
    from railbridge.resource_guards import estimated_dofs

    tk = track(model)
    outs = (OutputPoint("mid", L / 2),)
    two = _case((Line("up", Y, tk), Line("down", -Y, tk)), tk, outs)
    one = _case((), tk, outs, torsion=False)
    for case in (two, one):
        n = build_structure(case.bridge, tk, lines=case.lines or None).n_dof
        assert abs(estimated_dofs(case, tk) / n - 1) < 0.06
    assert estimated_dofs(two, tk) > 1.8 * estimated_dofs(one, tk)
