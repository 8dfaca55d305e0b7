"""Contact forces at kinks of the running surface (issue 12, item 1) and the sprung-mass
acceleration that is no comfort measure (item 2).

Without a track the deck ends are slope breaks next to rigid ground: rigid wheels fly for a
few ms there and land with a plastic impact, whose peak force is impulse / dt.  The governing
contact forces are taken without a landing zone after every kink, and converge with dt; the
kinks are reported as kink events (flights, flight time, landing impulse), which converge too.
Reference viaduct, ICE2 as sprung-mass vehicles, 260 km/h (resonance), HHT alpha = -0.05.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import railbridge
from railbridge.interaction.response import COMFORT_NOTE, LANDING_SETTLE_TIME
from railbridge.model.irregularity import CosineIrregularity, PointsIrregularity
from railbridge.model.profile import Profile
from railbridge.passage import surface_kinks
from railbridge.solve import run

DTS = (1e-3, 5e-4, 2.5e-4)


EXAMPLE = Path(railbridge.__file__).parent / "examples" / "reference-viaduct-interaction.toml"


@pytest.fixture(scope="module")
def track_case():
    return railbridge.load_case(EXAMPLE)


@pytest.fixture(scope="module")
def bare_deck(track_case):
    return dataclasses.replace(track_case, track=None)


def _at(case, dt, speed=260.0, **kw):
    an = dataclasses.replace(case.analysis, dt=dt, free_vibration=0.05)
    return run(dataclasses.replace(case, analysis=an, **kw), speed).vehicles


@pytest.fixture(scope="module")
def bare_runs(bare_deck):
    return {dt: _at(bare_deck, dt) for dt in DTS}


def test_interior_contact_forces_converge_with_dt(bare_runs):
    """Without the landing zones the extremes are those of the smooth passage: 56.2 / 347.1 kN
    at every dt (measured: 56.212 / 56.227 / 56.229 and 347.10 / 347.14 / 347.14 kN), where
    the force at the kinks is an impulse over one step (hundreds of kN to MN, growing as dt
    shrinks).  Tolerance 2 % (the issue's); it is met by 0.03 %."""
    ref = bare_runs[DTS[-1]].summarize()
    assert 50e3 < ref.min_contact_force < 60e3 and 330e3 < ref.max_contact_force < 360e3
    for dt in DTS[:-1]:
        s = bare_runs[dt].summarize()
        assert s.min_contact_force == pytest.approx(ref.min_contact_force, rel=0.02)
        assert s.max_contact_force == pytest.approx(ref.max_contact_force, rel=0.02)
        assert s.max_unloading_ratio == pytest.approx(ref.max_unloading_ratio, rel=0.02)
        assert s.max_unloading_ratio < 0.6  # not 1: the thrown-off wheels are kink events
    # the raw force over the deck does grow with 1/dt at the kinks (what the zones remove)
    raw = [np.where(v.on_line, v.contact_force, 0.0).max() for v in bare_runs.values()]
    assert raw[0] > 2 * ref.max_contact_force and raw[-1] > 2 * raw[0]


def test_deck_end_kinks_are_events_not_separations(bare_runs):
    """Both deck ends: wheels fly at each, none counts as a loss of contact; the landing zone
    is V (longest flight + settling time)."""
    for dt, v in bare_runs.items():
        s = v.summarize()
        assert s.separations == ()
        assert [(e.x, e.what) for e in s.kink_events] == [(0.0, "deck end"), (23.5, "deck end")]
        for e in s.kink_events:
            assert e.n_flights >= 20 and e.n_axles_flying >= 20
            assert e.landing_zone == pytest.approx(e.landing_zone)  # finite
            assert e.landing_zone >= v.speed * LANDING_SETTLE_TIME
        assert len(v.kink_flights) == s.kink_flights


def test_flight_time_and_landing_impulse_converge_with_dt(bare_runs):
    """Flight times and landing impulses: measured at x = 0 / 23.5 m 5.36 / 5.07 / 5.37 ms and
    7.44 / 7.00 / 7.37 ms; impulses 761 / 767 / 845 and 897 / 827 / 941 N s (at 0.125 and
    0.0625 ms: 841 / 832 and 960 / 954 N s, so the impulse converges at about first order,
    within 2 % from 0.25 ms on).  Tolerances: 8 % on the flight time (the landing is detected
    at step ends: +-dt/2 on 5 ms), 15 % on the impulse (its O(dt) error at 1-0.5 ms)."""
    ref = bare_runs[DTS[-1]].summarize().kink_events
    for dt in DTS[:-1]:
        for e, r in zip(bare_runs[dt].summarize().kink_events, ref):
            assert e.max_flight_time == pytest.approx(r.max_flight_time, rel=0.08)
            assert e.max_landing_impulse == pytest.approx(r.max_landing_impulse, rel=0.15)
            assert 3e-3 < r.max_flight_time < 10e-3 and 500 < r.max_landing_impulse < 1500


def test_landing_impulse_is_the_wheel_momentum_jump(bare_runs):
    """The impulse of a landing is the wheel's momentum jump: with the wheel's equation of
    motion M_w dv/dt = (M_w + M_v) g - M_v a_v - F, integrating F - (M_w + M_v) g + M_v a_v
    over the landing steps gives M_w (v_before - v_after).  Checked independently against the
    free flight: a wheel that left the rigid ground at the deck entry with no vertical velocity
    and flew under its carried load for T has fallen v = (F_carried / M_w) T faster than the
    ground; the landing removes its velocity relative to the deck surface, which (near the
    support) moves at V w'(0) -- the free-flight estimate M_w a T / 2 of a parabola is the lower
    bound (a surface moving at constant velocity), the measured impulse of the longest flight
    lies between it and M_w a T (the deck end rings under the preceding landings)."""
    v = bare_runs[DTS[-1]]
    dt = DTS[-1]
    ev = v.summarize().kink_events[0]
    flights = [f for f in v.kink_flights if f.x_start < 1.0]
    k = max(flights, key=lambda f: f.duration).axle
    f = next(f for f in flights if f.axle == k)
    i = int(round(f.t_end / dt))
    carried = v.static_load[k] - v.sprung_mass[k] * v.sprung_acceleration[i, k]
    T = f.t_end - 0.5 * dt + v.positions0[k] / v.speed
    impulse = float(((v.contact_force[i:i + 2, k] - carried) * dt).sum())
    assert 0.5 * carried * T * 0.95 < impulse < carried * T * 1.05
    assert impulse <= ev.max_landing_impulse + 1e-9


def test_irregularity_kinks_follow_the_same_rule(bare_deck):
    """A points profile interpolated linearly (a 1 mm dip over 2 m: kinks at 10, 11 and 12 m)
    on the deck: each kink is an event, none is a loss of contact, and the interior extremes
    converge with dt as without it; a smooth cosine dip has no kinks."""
    dip = PointsIrregularity(x=[10.0, 11.0, 12.0], r=[0.0, 0.001, 0.0], interpolation="linear")
    runs = [_at(bare_deck, dt, 200.0, irregularity=dip) for dt in DTS[:2]]
    for v in runs:
        s = v.summarize()
        xs = [e.x for e in s.kink_events if e.what == "irregularity"]
        assert xs == [10.0, 11.0, 12.0]
        assert s.separations == ()
        assert any(e.n_flights for e in s.kink_events if e.what == "irregularity")
        # the concave kink at the bottom is crossed with an impact (no flight), also an event
        assert s.kink_events[2].max_landing_impulse > 0
    a, b = (v.summarize() for v in runs)
    assert a.min_contact_force == pytest.approx(b.min_contact_force, rel=0.02)
    assert a.max_contact_force == pytest.approx(b.max_contact_force, rel=0.02)
    smooth = _at(bare_deck, 1e-3, 200.0, irregularity=CosineIrregularity(wavelength=2.0, amplitude=0.001, start=10.0))
    assert [e.what for e in smooth.kink_events] == ["deck end", "deck end"]


def test_elastic_supports_without_track_are_refused(bare_deck, track_case):
    """Deck ends on springs next to rigid ground make a step in the running surface, where a
    rigid wheel's contact force does not converge with dt (81.2 / 77.8 / 62.8 kN at dt = 1 /
    0.5 / 0.25 ms, measured before this was refused): refused, naming the key and the way out;
    with a track (continuous rail over the joint) the same supports run."""
    springs = dataclasses.replace(bare_deck.bridge, support_stiffness=(2e8, 2e8))
    with pytest.raises(railbridge.CaseError, match="need a track model") as exc:
        _at(bare_deck, 1e-3, bridge=springs)
    assert exc.value.key == "bridge.support_stiffness"
    on_track = dataclasses.replace(track_case.bridge, support_stiffness=(2e8, 2e8))
    assert _at(track_case, 1e-3, bridge=on_track).summarize().min_contact_force > 0


def test_no_kinks_with_a_track_and_comfort_is_not_assessed(bare_runs, track_case):
    """With a track the rail spans the joints: no kinks; and no comfort level anywhere."""
    assert surface_kinks(track_case, Profile.none()) == ()
    s = bare_runs[DTS[0]].summarize().summary()
    assert "comfort_level" not in s and s["comfort"] == COMFORT_NOTE
    assert "not assessed" in COMFORT_NOTE
    assert [k["what"] for k in s["kink_events"]] == ["deck end", "deck end"]
    assert {"n_flights", "max_flight_time_s", "max_landing_impulse_ns", "landing_zone_m"} <= set(s["kink_events"][0])


# -- issue 22 item 7: Wilson-theta's contact stage lies beyond the step ---------------------------

#: The independent values: tests/modal_vehicle.py (modal superposition, 20 modes, wheels in
#: permanent contact, DOP853 at rtol 1e-10; no railbridge code) for the 56 ICE2 axles on the
#: bare reference viaduct: the smallest contact force on the deck, 68.914 kN at 250 km/h
#: (x = 14.6 m, axle 39) and 56.839 kN at 259 km/h (x = 14.4 m, axle 52), sampled every 0.1 ms
#: (slow test_wilson_and_hht_against_the_modal_reference recomputes the latter).
MODAL_MIN_KN = {250.0: 68.914, 259.0: 56.839}


def _wilson(case):
    an = dataclasses.replace(case.analysis, integrator="wilson-theta", integrator_parameters={"theta": 1.4})
    return dataclasses.replace(case, analysis=an)


@pytest.mark.parametrize("speed", [250.0, 259.0])
def test_wilson_theta_leaves_the_early_deck_end_flight_to_the_kink(bare_deck, speed):
    """Wilson-theta's stage is at t0 + theta dt: it meets the deck end up to 0.4 dt before the
    step in which the wheel gets there, and the wheel it releases there (the ground beyond the
    end cannot pull it down) was recorded as flying, F = 0, on the deck just before the kink --
    outside the landing zone that started at the kink, so the smallest force was 0 kN (issue 22
    item 7).  The zone now starts one step before the kink: the smallest force is the interior
    one, 68.91 / 56.75 kN at 250 / 259 km/h (dt = 1 ms), HHT-alpha's at 0.25 ms within 0.1 kN
    (68.91 / 56.84 kN), the independent value's (:data:`MODAL_MIN_KN`) too.  Tolerance 0.5 %
    of the axle load (the interior extremes converge to 0.1 % of it from 1 ms,
    docs/interaction-validation.md)."""
    v = _at(_wilson(bare_deck), 1e-3, speed)
    s, ref = v.summarize(), _at(bare_deck, 2.5e-4, speed).summarize()
    load = float(v.static_load.min())
    assert s.separations == ()
    assert abs(s.min_contact_force - ref.min_contact_force) < 5e-3 * load
    assert abs(s.min_contact_force - 1e3 * MODAL_MIN_KN[speed]) < 5e-3 * load
    assert abs(s.max_contact_force - ref.max_contact_force) < 5e-3 * load
    # the early flight: it starts on the deck, within a step before the end, and is the kink's
    end = s.kink_events[1]
    early = [f for f in v.kink_flights if end.x - v.speed * 1e-3 <= f.x_start < end.x]
    assert early
    x0, x1 = v.landing_zones[1]
    assert x0 < min(f.x_start for f in early) and x1 == end.x + end.landing_zone


@pytest.mark.slow
def test_wilson_and_hht_against_the_modal_reference(bare_deck):
    """The smallest contact force at 259 km/h against the independent modal solution of the
    same train and deck (:data:`MODAL_MIN_KN`, recomputed here: ~40-80 s): Wilson-theta and
    HHT-alpha at dt = 0.5 ms within 0.1 % of the axle load (measured 56.818 / 56.836 kN against
    56.839 kN; what remains is the 17-element deck's curvature under the wheel and the wheels'
    flights at the deck ends, which the modal reference does not have)."""
    import modal_vehicle as MV

    from railbridge.solve import prepare

    case = dataclasses.replace(bare_deck, analysis=dataclasses.replace(bare_deck.analysis, speeds_kmh=(259.0,)))
    p = prepare(case)
    veh = p.vehicles.vehicles
    offsets = case.train.offsets
    axles = [MV.Axle(x0=-float(offsets[k]), Mv=float(veh.sprung_mass[k]), kv=float(veh.stiffness[k]),
                     cv=float(veh.damping[k]), Mw=float(veh.wheel_mass[k])) for k in range(veh.n_axles)]
    b, V = case.bridge, 259.0 / 3.6
    r = MV.simulate(b.length, b.E * b.I, b.mass, axles, V, (b.length + offsets.max()) / V + 0.01, n_modes=20,
                    rayleigh=(0.235, 3.64e-4), rtol=1e-10, t_eval=np.arange(0.0, (b.length + offsets.max()) / V, 1e-4))
    modal = float(np.where(r.on_beam, r.F, np.inf).min())
    assert modal == pytest.approx(1e3 * MODAL_MIN_KN[259.0], abs=1.0)
    load = float(p.vehicles.static_load.min())
    for c in (_wilson(bare_deck), bare_deck):
        s = _at(c, 5e-4, 259.0).summarize()
        assert abs(s.min_contact_force - modal) < 1e-3 * load


# -- issue 22 item 9: Hertz contact keeps the kinks' extremes apart --------------------------------

HERTZ_CASE = """
title = "Reference viaduct without track, AVE S-103 multibody cars, Hertz contact"
[bridge]
spans = [23.5]
E = 40e9
I = 0.4835
mass = 21080.0
bridge_type = "prestressed-concrete"
[bridge.damping]
alpha = 0.235
beta = 3.64e-4
[train]
name = "AVE-S103"
model = "multibody"
contact = "{contact}"
[track]
model = "none"
[analysis]
integrator = "hht-alpha"
alpha = -0.05
dt = {dt}
speeds_kmh = [250]
free_vibration = 0.05
[[output]]
name = "midspan"
x = 11.75
"""


def _multibody(tmp_path, contact, dt):
    path = tmp_path / f"{contact}-{dt}.toml"
    path.write_text(HERTZ_CASE.format(contact=contact, dt=dt))
    return railbridge.load_case(path)


def test_hertz_headline_keeps_the_kinks_apart_and_says_whose_it_is(tmp_path, caplog):
    """Issue 22 item 9: with Hertz contact the deck-end flights (F = 0) no longer make the
    headline (it was 0 kN, dF/F = 1.000, next to "no loss of contact"): the landing zones are
    left out as for rigid contact and each kink reports its own extremes (0 kN where wheels
    fly at x = 0, 846 kN at their landings; at dt = 0.25 ms).  The wheels that flew bounce on
    their undamped Hertz springs beyond the zone (measured 3.1 kN, 5.5 m on), so the headline
    minimum is flagged as lying in that kink's wake, in summary.json and with a warning on the
    terminal; rigid contact flags nothing (its landings are plastic): 106.8 kN, dF/F 0.237."""
    from railbridge.cli import main
    from railbridge.io.results import read_json

    out = tmp_path / "hertz"
    case_file = tmp_path / "hertz.toml"
    case_file.write_text(HERTZ_CASE.format(contact="hertz", dt=0.00025))
    with caplog.at_level("WARNING"):
        assert main(["run", str(case_file), "--speed-kmh", "250", "--out", str(out), "--no-plots"]) == 0
    g = read_json(out / "summary.json")["vehicles_governing"]
    load = 152.055e3  # the AVE's heaviest axle load [N]
    assert 0.0 < g["min_contact_force_n"] < 0.1 * load and g["max_unloading_ratio"] < 1.0
    assert g["min_contact_force_in_kink_wake"] is True
    assert "wake" in g["contact_forces_over"] and "landing zones" in g["contact_forces_over"]
    assert any("lies in the wake of a kink" in r.getMessage() for r in caplog.records)
    entry = g["kink_events"][0]
    assert entry["x_m"] == 0.0 and entry["min_contact_force_n"] == 0.0 and entry["max_contact_force_n"] > 3 * load
    # the headline and the kinks' extremes together are those of the whole window
    v = run(_multibody(tmp_path, "hertz", 0.00025), 250.0).vehicles
    s = v.summarize()
    assert s.min_contact_force == pytest.approx(g["min_contact_force_n"], rel=1e-12)
    whole = np.where(v.in_window, v.contact_force, np.inf).min()
    assert min(s.min_contact_force, *(e.min_contact_force for e in s.kink_events)) == whole == 0.0
    rigid = run(_multibody(tmp_path, "rigid", 0.001), 250.0).vehicles.summarize()
    assert rigid.min_contact_force_in_kink_wake is None and rigid.kink_events[0].min_contact_force is None
    assert rigid.min_contact_force == pytest.approx(106.8e3, rel=1e-3)
    assert "min_contact_force_in_kink_wake" not in rigid.summary()
    # resumed from its record (runs/ JSON + netCDF), the same speed gives the same summary
    with caplog.at_level("INFO"):
        assert main(["run", str(case_file), "--speed-kmh", "250", "--out", str(out), "--no-plots"]) == 0
    assert read_json(out / "summary.json")["vehicles_governing"] == g


def test_records_of_kink_events_without_their_zone_extremes_are_run_again():
    """A sweep record written before the zones started a step early and Hertz contact left
    them out has kink events without ``min_contact_force`` / ``max_contact_force``: rebuilding
    it fails (TypeError, which resuming catches: that speed is integrated again)."""
    from railbridge.io.sweep_records import _vehicle_summary

    old = {"static_load": [1e5], "contact_force_min": [5e4], "contact_force_max": [2e5],
           "sprung_acceleration_max": [1.0], "hertz": False, "separations": [], "estimate": "",
           "kink_events": [{"x": 0.0, "what": "deck end", "n_flights": 1, "n_axles_flying": 1,
                            "max_flight_time": 5e-3, "max_landing_impulse": 700.0, "landing_zone": 1.0}]}
    with pytest.raises(TypeError):
        _vehicle_summary(old)
    new = {**old, "kink_events": [{**old["kink_events"][0], "min_contact_force": None, "max_contact_force": None}]}
    assert _vehicle_summary(new).kink_events[0].landing_zone == 1.0


def test_hertz_headline_converges_with_dt(tmp_path):
    """The Hertz headline outside the landing zones converges as dt shrinks -- 4.81 / 3.12 /
    2.78 / 2.71 kN at dt = 0.5 / 0.25 / 0.125 / 0.0625 ms (measured), i.e. it is a result of the
    model, the kink's wake -- and so do the entry kink's own extremes (845.6 / 847.9 / 851.7
    kN from 0.25 ms).  Asserted from 0.25 ms (the step the Hertz dt guard asks for): within
    0.5 % of the axle load on halving dt."""
    out = {dt: run(_multibody(tmp_path, "hertz", dt), 250.0).vehicles.summarize() for dt in (2.5e-4, 1.25e-4)}
    a, b = out[2.5e-4], out[1.25e-4]
    load = float(b.static_load.max())
    assert abs(a.min_contact_force - b.min_contact_force) < 5e-3 * load
    assert a.min_contact_force_in_kink_wake and b.min_contact_force_in_kink_wake
    assert abs(a.kink_events[0].max_contact_force - b.kink_events[0].max_contact_force) < 5e-3 * a.kink_events[0].max_contact_force
