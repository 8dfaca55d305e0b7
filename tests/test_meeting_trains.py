"""Several trains on a deck (issue 26, item 3): each on its line, in its direction, with its
delay; moving loads.

Validation:

- a reverse train is the mirror image of a forward one (a symmetric deck: the response at x
  of the reverse run is the forward run's at L - x), a delayed train the undelayed one
  later by its delay -- both against the plain one-train run, to rounding;
- two trains meeting on a deck with torsion (one forward on the line at y = +2.5 m, one
  reverse and delayed on the line at y = -2.5 m) equal the sum of the two single-train runs
  to 1e-9 (the acceptance criterion of the issue: the model is linear), and an independent
  modal solution of the continuous deck in bending and torsion (tests/modal_torsion.py)
  superposed for the two forces, to the tolerance of the one-train comparison
  (tests/test_torsion.py);
- the trains of [[trains]] are read from the case file, bad inputs refused
  (tests/test_bad_inputs_torsion.py).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import modal_torsion as MT
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.lines import Line, TrainRun
from railbridge.model.torsion import DeckTorsion
from railbridge.model.train import Train
from railbridge.post.filters import lowpass
from railbridge.solve import prepare

L, E, I, MASS = 23.5, 40e9, 0.4835, 21080.0
GJ, IP = 5e10, 4e5
RAYLEIGH = RayleighDamping(0.235, 3.64e-4)
V_KMH = 200.0
P = 200e3
TRAIN = Train("force", np.array([0.0]), np.array([P]))
OTHER = Train("two forces", np.array([0.0, 2.5]), np.array([150e3, 120e3]))


def deck(torsion: bool = True) -> Bridge:
    t = DeckTorsion((GJ,), (IP,), ()) if torsion else None
    return Bridge((L,), E, I, MASS, RAYLEIGH, torsion=t, element_length=0.5)


def run(case: Case):
    p = prepare(case)
    return p.method.run(p, V_KMH)


def plane_case(runs=(), outputs=None, dt=5e-4) -> Case:
    outs = outputs or (OutputPoint("q", L / 4), OutputPoint("mid", L / 2), OutputPoint("3q", 0.75 * L))
    a = Analysis(dt=dt, speeds_kmh=(V_KMH,), free_vibration=0.3, solver="fe")
    train = runs[0].train if runs else TRAIN
    return Case("trains", deck(False), train, a, outs, runs=tuple(runs))


def test_a_reverse_train_is_the_mirror_of_a_forward_one():
    fwd = run(plane_case())
    rev = run(plane_case((TrainRun(TRAIN, "track", "reverse"),)))
    assert rev.t.size == fwd.t.size
    # outputs L/4, L/2, 3L/4: the reverse run at x is the forward run at L - x (the mesh of
    # 0.5 m elements is symmetric to rounding)
    for q in ("displacement", "acceleration"):
        f, r = getattr(fwd, q), getattr(rev, q)
        scale = np.abs(f).max()
        assert np.abs(r[:, 0] - f[:, 2]).max() <= 1e-9 * scale, q
        assert np.abs(r[:, 1] - f[:, 1]).max() <= 1e-9 * scale, q
    assert rev.forces is not None
    # the bending moment at mid-span likewise (its sign convention is the same both ways)
    assert np.abs(rev.forces.moment[:, 1] - fwd.forces.moment[:, 1]).max() <= 1e-9 * np.abs(fwd.forces.moment).max()


def test_a_delayed_train_is_the_same_passage_later():
    dt, k = 5e-4, 200  # a delay of 0.1 s: 200 steps
    fwd = run(plane_case(dt=dt))
    late = run(plane_case((TrainRun(TRAIN, "track", "forward", k * dt),), dt=dt))
    assert late.t.size == fwd.t.size + k  # the run lasts the delay longer
    assert np.all(late.displacement[:k] == 0.0)
    scale = np.abs(fwd.displacement).max()
    assert np.abs(late.displacement[k:] - fwd.displacement).max() <= 1e-9 * scale
    a = np.abs(fwd.acceleration_raw).max()
    assert np.abs(late.acceleration_raw[k:] - fwd.acceleration_raw).max() <= 1e-9 * a
    # (the filtered acceleration is filtered over the whole record, whose start differs: the
    # zero-phase filter's end effects, 3 % in the first steps, gone by the peak)
    peak = np.argmax(np.abs(fwd.acceleration[:, 1]))
    assert late.acceleration[k + peak, 1] == pytest.approx(fwd.acceleration[peak, 1], rel=1e-6)


def torsion_case(runs, outputs=None, dt=5e-4) -> Case:
    outs = outputs or (OutputPoint("mid", L / 2), OutputPoint("edge", L / 2, y=6.0), OutputPoint("q", L / 4, y=-3.0))
    a = Analysis(dt=dt, speeds_kmh=(V_KMH,), free_vibration=0.3, solver="fe")
    lines = (Line("up", 2.5), Line("down", -2.5))
    return Case("meeting", deck(), runs[0].train, a, outs, lines=lines, runs=tuple(runs))


DELAY = 0.05  # s: the second train enters the right end 50 ms after the first the left


def test_meeting_trains_are_the_sum_of_the_single_train_runs():
    """The issue's acceptance: two trains meeting = the superposition of the two runs alone
    (moving loads, a linear model), to 1e-9 of the peak."""
    a = TrainRun(TRAIN, "up")
    b = TrainRun(OTHER, "down", "reverse", DELAY)
    both = run(torsion_case((a, b)))
    one = run(torsion_case((a,)))
    two = run(torsion_case((b,)))
    n = min(one.t.size, two.t.size)
    assert both.t.size >= max(one.t.size, two.t.size)
    for q in ("displacement", "acceleration_raw"):
        s = getattr(one, q)[:n] + getattr(two, q)[:n]
        r = getattr(both, q)[:n]
        assert np.abs(r - s).max() <= 1e-9 * np.abs(s).max(), q
    T = one.torsion.torque[:n] + two.torsion.torque[:n]
    assert np.abs(both.torsion.torque[:n] - T).max() <= 1e-9 * np.abs(T).max()
    M = one.forces.moment[:n] + two.forces.moment[:n]
    assert np.abs(both.forces.moment[:n] - M).max() <= 1e-9 * np.abs(M).max()
    # meeting trains on opposite tracks twist the deck against each other: the twist of the
    # pair is not the larger of the two alone
    assert both.torsion.max_twist != pytest.approx(max(one.torsion.max_twist, two.torsion.max_twist), rel=1e-3)


@pytest.mark.slow
def test_meeting_forces_against_an_independent_modal_solution():
    """A 200 kN force forward on y = +2.5 m and a 150 kN force reverse on y = -2.5 m 50 ms
    later, at 200 km/h: FE (0.25 ms, 0.25 m elements) against the superposed continuous-deck
    solutions (the reverse force is the mirror image x -> L - x of a forward one) at
    (L/2, 0), (L/2, 6 m), (L/4, -3 m); the tolerances of the one-force comparison of
    tests/test_torsion.py."""
    second = Train("force 2", np.array([0.0]), np.array([150e3]))
    runs = (TrainRun(TRAIN, "up"), TrainRun(second, "down", "reverse", DELAY))
    case = torsion_case(runs, dt=2.5e-4)
    case = replace(case, bridge=replace(case.bridge, element_length=0.25))
    r = run(case)
    v = V_KMH / 3.6
    for j, (x, y) in enumerate(((L / 2, 0.0), (L / 2, 6.0), (L / 4, -3.0))):
        d1, a1, _ = MT.eccentric_passage(r.t, x, y, L, E * I, MASS, GJ, IP, P, 2.5, v, RAYLEIGH.alpha, RAYLEIGH.beta)
        late = r.t >= DELAY - 1e-12
        d2, a2, _ = MT.eccentric_passage(r.t[late] - r.t[late][0], L - x, y, L, E * I, MASS, GJ, IP, 150e3, -2.5, v,
                                         RAYLEIGH.alpha, RAYLEIGH.beta)
        d, acc = d1.copy(), a1.copy()
        d[late] += d2
        acc[late] += a2
        assert np.abs(r.displacement[:, j] - d).max() <= 1e-3 * np.abs(d).max(), j
        a_f = lowpass(acc, r.dt, r.cutoff_hz)
        assert np.abs(r.acceleration[:, j] - a_f).max() <= 1.5e-2 * np.abs(a_f).max(), j


def test_following_trains_are_one_long_train():
    """Two trains forward on the same line, the second 0.3 s later: the sum of their runs
    equals the ordinary one-train run of a single train holding both trains' axles, the
    second's 0.3 s x v further back -- all loads in one integration, no superposition."""
    delay = 0.3
    v = V_KMH / 3.6
    runs = (TrainRun(OTHER, "up"), TrainRun(TRAIN, "up", "forward", delay))
    both = run(torsion_case(runs))
    offsets = np.concatenate([OTHER.offsets, TRAIN.offsets + v * delay])
    loads = np.concatenate([OTHER.loads, TRAIN.loads])
    order = np.argsort(offsets, kind="stable")
    long = Train("both", offsets[order], loads[order])
    one = run(torsion_case((TrainRun(long, "up"),)))
    n = min(both.t.size, one.t.size)
    assert abs(both.t.size - one.t.size) <= 1
    for q in ("displacement", "acceleration_raw"):
        a, b = getattr(both, q)[:n], getattr(one, q)[:n]
        # the same loads at the same positions (to the rounding of v delay): rounding only
        assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max(), q
    T1, T2 = both.torsion.torque[:n], one.torsion.torque[:n]
    assert np.abs(T1 - T2).max() <= 1e-9 * np.abs(T2).max()
    assert both.torsion.max_twist == pytest.approx(one.torsion.max_twist, rel=1e-9)


@pytest.mark.parametrize("x_meet, first_reverse", [(8.0, False), (1.0, False), (20.0, True)])
def test_meet_at_m_brings_the_leading_axles_together_there(x_meet, first_reverse):
    """``meet_at_m``: at the moment the first train's leading axle passes x, the other's is
    there too, at every speed (the delay follows from the speed; where the other train would
    have to start before t = 0, the first one waits instead)."""
    from railbridge.passage import train_delays, train_loads

    a = TrainRun(OTHER, "up", "reverse" if first_reverse else "forward")
    b = TrainRun(TRAIN, "down", "forward" if first_reverse else "reverse", meet_at_m=x_meet)
    case = torsion_case((a, b))
    for kmh in (150.0, 300.0):
        v = kmh / 3.6
        ta, tb = train_loads(case, v)
        assert min(train_delays(case, v)) == 0.0
        t = (x_meet - ta.pos0[0]) / ta.speed  # the first train's leading axle at x
        assert t > 0.0
        assert tb.pos0[0] + tb.speed * t == pytest.approx(x_meet, abs=1e-9)


def test_the_meeting_position_changes_the_worst_case():
    """A sweep over the meeting position (here by hand; a study axis ``trains[1].meet_at_m``
    does it): two 200 kN forces meeting over mid-span double the mid-span acceleration of one
    (measured 1.61 against 0.81 m/s^2: both at the antinode at once) while their torques
    there cancel (the twist 4.04e-5 m, below the 4.57e-5 of a meeting 3 m from the support
    and the 4.15e-5 of one force alone): the worst meeting position depends on the effect."""
    res = {}
    for x in (3.0, L / 2):
        runs = (TrainRun(TRAIN, "up"), TrainRun(TRAIN, "down", "reverse", meet_at_m=x))
        res[x] = run(torsion_case(runs))
    alone = run(torsion_case((TrainRun(TRAIN, "up"),)))
    acc = {x: np.abs(r.acceleration[:, 0]).max() for x, r in res.items()}
    assert acc[L / 2] > 1.8 * np.abs(alone.acceleration[:, 0]).max()
    assert acc[L / 2] > 1.1 * acc[3.0]
    assert res[L / 2].torsion.max_twist < 0.95 * res[3.0].torsion.max_twist
    assert res[3.0].torsion.max_twist > alone.torsion.max_twist


def test_the_sweep_prints_the_trains(tmp_path, capsys):
    """`railbridge sweep` of a meeting names every train, its line, direction and timing, and
    how they were combined (the assumptions a result rests on)."""
    from railbridge.cli import main
    from test_bad_inputs_torsion import MEET

    (tmp_path / "meet.toml").write_text(MEET, encoding="utf-8")
    assert main(["sweep", str(tmp_path / "meet.toml"), "--out", str(tmp_path / "res"), "--no-plots",
                 "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "first torsional frequency 7.52" in out
    assert "train ICE2 forward on line 'up' (y = 2.5 m), from t = 0" in out
    assert "train ICE2 reverse on line 'down' (y = -2.5 m), 0.2 s after t = 0" in out
    assert "responses summed" in out
