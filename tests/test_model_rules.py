"""Each rule once (issue 21, item 6): the physical rules live in the model dataclasses'
``__post_init__``, which raise :class:`~railbridge.errors.FieldError` (a ValueError) naming
the value at fault by its key path relative to the model's table; the case reader only adds
the table's path and the file.  Checked here: a model built from Python gives the rule and
the key, and the same value in a case file gives a CaseError at the full key path, in the
file (the command line's message is checked in tests/test_bad_inputs.py).
"""

from __future__ import annotations

import pytest
import tomllib

from railbridge.errors import CaseError, FieldError
from railbridge.io.case_file import parse_case
from railbridge.model.bridge import Bridge, RatioDamping, RayleighDamping

D = RatioDamping(0.01)


def bridge(**kw):
    return Bridge((20.0, 25.0), 35e9, 0.5, 15000.0, kw.pop("damping", D), **kw)


def field_error(build, key, *words):
    with pytest.raises(FieldError) as exc:
        build()
    assert isinstance(exc.value, ValueError)  # the Python API refuses as before
    assert exc.value.key == key, (exc.value.key, str(exc.value))
    for w in words:
        assert w in exc.value.message, (w, exc.value.message)
    assert str(exc.value).startswith(key)  # "key: message", or a message that starts with its key
    return exc.value


@pytest.mark.parametrize("kw, key, words", [
    ({"overhangs": (30.0, 0.0)}, "overhangs[0]", ["left overhang (30 m)", "longer than the end span", "(20 m)", "in m?"]),
    ({"overhangs": (0.0, 26.0)}, "overhangs[1]", ["right overhang", "(25 m)"]),
    ({"overhangs": (-1.0, 0.0)}, "overhangs[0]", [">= 0"]),
    ({"overhangs": (1.0,)}, "overhangs", ["two lengths"]),
    ({"point_masses": ((10.0, 5e3), (46.0, 5e3))}, "point_mass[1].x", ["46 m is beyond the deck (0 to 45 m)"]),
    ({"point_masses": ((10.0, -5e3),)}, "point_mass[0].mass", ["> 0 kg"]),
    ({"support_stiffness": (None, -1e9, None)}, "support_stiffness[1]", ['"rigid"', "> 0 in N/m"]),
    ({"support_stiffness": (None, None)}, "support_stiffness", ["3 values"]),
    ({"support_rotation": (0.0, None, None)}, "support_rotational_stiffness[0]", ['"clamped"', "> 0 in N m/rad"]),
    ({"A": -1.0}, "A", ["> 0 m^2"]),
    ({"bridge_type": "timber"}, "bridge_type", ["timber"]),
])
def test_bridge_rules_name_their_key(kw, key, words):
    field_error(lambda: bridge(**kw), key, *words)


def test_damping_rules_name_their_key():
    field_error(lambda: RatioDamping(1.5), "ratio", "<= 0.999", "did you mean 0.015?")
    field_error(lambda: RatioDamping(-0.01), "ratio", ">= 0")
    field_error(lambda: RatioDamping(0.01, (2.0, 2.0)), "frequencies", "two different frequencies")
    field_error(lambda: RatioDamping(0.01, (1.0, 2.0, 3.0)), "frequencies", "two different frequencies")  # type: ignore[arg-type]
    field_error(lambda: RayleighDamping(-0.1, 0.0), "alpha", ">= 0")
    field_error(lambda: RayleighDamping(0.1, -1e-4), "beta", ">= 0")


def test_field_error_within_a_holding_model():
    e = FieldError("ratio", "too big").within("damping")
    assert isinstance(e, FieldError) and e.key == "damping.ratio" and e.message == "too big"


CASE = """title = "rules"
[bridge]
spans = [20.0, 25.0]
E = 35e9
I = 0.5
mass = 15000.0
{bridge}
[bridge.damping]
{damping}
[train]
name = "ICE2"
[analysis]
dt = 0.001
speeds_kmh = [250.0]
"""


def case_error(key, *words, bridge="", damping="ratio = 0.01"):
    """The same rule in a case file: a CaseError at the full key path, in the file."""
    with pytest.raises(CaseError) as exc:
        parse_case(tomllib.loads(CASE.format(bridge=bridge, damping=damping)), source="rules.toml")
    assert exc.value.key == key, (exc.value.key, str(exc.value))
    assert exc.value.source == "rules.toml"
    assert str(exc.value).startswith(f"rules.toml, key '{key}': ")
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))


@pytest.mark.parametrize("bridge, key, words", [
    ("overhangs = [30.0, 0.0]", "bridge.overhangs[0]", ["longer than the end span", "in m?"]),
    ("[[bridge.point_mass]]\nx = 10.0\nmass = 5e3\n[[bridge.point_mass]]\nx = 46.0\nmass = 5e3",
     "bridge.point_mass[1].x", ["beyond the deck (0 to 45 m)"]),
    ("support_stiffness = [1e9, -1e9, 1e9]", "bridge.support_stiffness[1]", ['"rigid"', "> 0 in N/m"]),
    # one value for every support: the key itself
    ("support_stiffness = 0.0", "bridge.support_stiffness", ['"rigid"', "> 0 in N/m"]),
    ('support_rotational_stiffness = ["free", -5e9, "free"]', "bridge.support_rotational_stiffness[1]",
     ['"clamped"', "> 0 in N m/rad"]),
])
def test_bridge_rules_in_a_case_file_name_the_full_key(bridge, key, words):
    case_error(key, *words, bridge=bridge)


@pytest.mark.parametrize("damping, key, words", [
    ("ratio = 1.5", "bridge.damping.ratio", ["<= 0.999", "did you mean 0.015?"]),
    ("ratio = 0.01\nfrequencies = [2.0, 2.0]", "bridge.damping.frequencies", ["two different frequencies"]),
])
def test_damping_rules_in_a_case_file_name_the_full_key(damping, key, words):
    case_error(key, *words, damping=damping)


def test_track_rules_name_their_key():
    from railbridge.model.track import Rail, Track

    field_error(lambda: Rail(rails=3), "rails", "1 or 2 rails")
    field_error(lambda: Rail(rails=True), "rails", "1 or 2 rails")  # a boolean is no rail count
    field_error(lambda: Track.from_parameters("II", {"d_s": 600.0}), "d_s", "600 m is no ballasted track", "in m")
    # keys of [track.approach] are relative to [track], as for every error of the track
    field_error(lambda: Track.from_parameters("III", approach={"K_sb": 8e7}), "approach.C_sb", "K_sb and C_sb together")
    field_error(lambda: Track.from_parameters("I", approach={"K_sb": 8e7}), "approach.K_sb", "no sub-ballast")
    field_error(lambda: Track.from_parameters("II", eccentricity=-1.0), "eccentricity", ">= 0 m")


@pytest.mark.parametrize("track, key, words", [
    ('model = "II"\nrails = 3', "track.rails", ["1 or 2 rails"]),
    ('model = "II"\nd_s = 600.0', "track.d_s", ["no ballasted track", "in m"]),
    ('model = "III"\n[track.approach]\nK_sb = 8e7', "track.approach.C_sb", ["K_sb and C_sb together"]),
])
def test_track_rules_in_a_case_file_name_the_full_key(track, key, words):
    with pytest.raises(CaseError) as exc:
        parse_case(tomllib.loads(CASE.format(bridge="", damping="ratio = 0.01") + "[track]\n" + track + "\n"),
                   source="rules.toml")
    assert exc.value.key == key and exc.value.source == "rules.toml", str(exc.value)
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))


def test_analysis_train_and_case_rules_name_their_key():
    import dataclasses

    from railbridge import library
    from railbridge.model.analysis import Analysis, OutputPoint
    from railbridge.model.case import Case
    from railbridge.model.contact_law import HertzContact

    field_error(lambda: Analysis(train_acceleration=9.81), "train_acceleration", "beyond any train", "in m/s^2?")
    field_error(lambda: Analysis(speeds_kmh=(250.0, 200.0)), "speeds_kmh", "strictly increasing")
    field_error(lambda: OutputPoint("a/b", 1.0), "name", "path separator")
    field_error(lambda: HertzContact(460.0), "wheel_radius", "between 0.2 and 0.8")
    ice2 = library.get_train("ICE2")
    field_error(lambda: ice2.require_vehicles().scaled(wheel_mass=10.0), "wheel_mass", "sprung mass of axle 0 negative")
    field_error(lambda: ice2.require_vehicles().scaled(stiffness=0.0), "stiffness", "stiffness factor must be > 0")
    # the rules across tables are the Case's, at keys relative to the case file
    case = Case("c", bridge(), ice2, Analysis(dt=0.001), (OutputPoint("a", 10.0),))
    field_error(lambda: dataclasses.replace(case, outputs=(OutputPoint("a", 10.0), OutputPoint("b", 46.0))),
                "output[1].x", "must lie on the deck, between 0 and 45 m; got 46 m")
    field_error(lambda: dataclasses.replace(case, outputs=(OutputPoint("a", 10.0), OutputPoint("a", 20.0))),
                "output[1].name", "duplicate output name 'a'")
    field_error(lambda: dataclasses.replace(case, outputs=(OutputPoint("r", 10.0, "rail"),)),
                "output[0].layer", "needs a track model")


@pytest.mark.parametrize("extra, key, words", [
    ("[analysis]\ntrain_acceleration = -9.81", "analysis.train_acceleration", ["beyond any train"]),
    ('[[output]]\nname = "a"\nx = 10.0\n[[output]]\nname = "b"\nx = 46.0', "output[1].x", ["between 0 and 45 m"]),
    ('[[output]]\nname = "a"\nx = 10.0\n[[output]]\nname = "a"\nx = 20.0', "output[1].name", ["duplicate"]),
    ('[train]\nname = "ICE2"\nmodel = "sprung-mass"\ncontact = "hertz"\nwheel_radius = 460',
     "train.wheel_radius", ["0.2 and 0.8"]),
    ('[train]\nname = "ICE2"\nmodel = "sprung-mass"\n[train.vehicle_scale]\nwheel_mass = 10.0',
     "train.vehicle_scale.wheel_mass", ["sprung mass of axle 0 negative"]),
])
def test_other_rules_in_a_case_file_name_the_full_key(extra, key, words):
    data = tomllib.loads(CASE.format(bridge="", damping="ratio = 0.01"))
    for name, table in tomllib.loads(extra).items():  # replaces or adds a table
        data[name] = {**data[name], **table} if isinstance(table, dict) and name in data else table
    with pytest.raises(CaseError) as exc:
        parse_case(data, source="rules.toml")
    assert exc.value.key == key and exc.value.source == "rules.toml", str(exc.value)
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))


def test_design_rules_name_their_key():
    from railbridge.model.design import DesignSettings

    e = field_error(lambda: DesignSettings(160.0, refine_kmh=1e-6), "refine_kmh", "at least 0.01 km/h")
    assert str(e) == e.message  # the message names its key already: not twice
    field_error(lambda: DesignSettings(160.0, classification_factor=1.2), "classification_factor", "1.33")
    field_error(lambda: DesignSettings(160.0, mass_lower=2e4, mass_upper=1e4), "mass_lower", "below mass_upper")
    field_error(lambda: DesignSettings(160.0, hslm_b=[[8.0, 10, 2.0]]), "hslm_b", "row 1", "below 7 m")


def test_fatigue_rules_name_their_key():
    from railbridge import library
    from railbridge.model.fatigue import FatigueDetail, FatigueSettings, SNCurve, TrafficEntry, en1993_direct

    field_error(lambda: SNCurve(71e6, knee_cycles=1e6), "knee_cycles", "must exceed 2e+06")
    field_error(lambda: SNCurve(71e6, cutoff_cycles=3e6), "cutoff_cycles", "beyond knee_cycles")
    detail = FatigueDetail("flange", 10.0, "moment", 10.0, en1993_direct(71.0))
    traffic = TrafficEntry(library.get_train("ICE2"), 250.0, 10.0)
    field_error(lambda: FatigueSettings((detail, detail), (traffic,)), "detail[1].name", "duplicate detail name")
    field_error(lambda: FatigueSettings((detail,), ()), "traffic", "at least one [[fatigue.traffic]]")
    field_error(lambda: TrafficEntry(traffic.train, 250.0, 0.0), "per_day", "> 0")


def test_irregularity_rules_name_their_key():
    from railbridge.model.irregularity import CosineIrregularity, PointsIrregularity, RandomIrregularity
    from railbridge.model.track_spectra import TableSpectrum

    field_error(lambda: CosineIrregularity(wavelength=2.0, amplitude=0.0, start=0.0), "amplitude", "a dip")
    field_error(lambda: PointsIrregularity(x=[0.0, 1.0, 1.0], r=[0.0, 1e-3, 0.0]), "x[2]", "strictly increasing")
    field_error(lambda: PointsIrregularity(x=[0.0, 1.0, 2.0], r=[0.0, 1e-3, 2e-3]), "r[2]", "start and end at 0")
    field_error(lambda: PointsIrregularity(x=[0.0, 1.0, 2.0], r=[0.0, 0.0]), "r", "as many values as x (3)")
    field_error(lambda: RandomIrregularity("german-low", seed=1, start=10.0, end=5.0), "end", "must be > start")
    field_error(lambda: RandomIrregularity("german-low", seed=1, spacing=0.5), "spacing", "wavelength_min / 10")
    field_error(lambda: RandomIrregularity(TableSpectrum([0.05, 3.0], [1e-6, 1e-8]), seed=1), "wavelength_min",
                "outside the PSD table")


def test_uncertainty_rules_name_their_key():
    from railbridge.model.uncertainty import MAX_SAMPLES, InputDistribution, UncertaintySettings

    damping = InputDistribution("damping", "lognormal", cov=0.1)
    field_error(lambda: UncertaintySettings((damping, damping)), "input[1].name", "given twice")
    field_error(lambda: UncertaintySettings(()), "input", "at least one [[uncertainty.input]]")
    field_error(lambda: UncertaintySettings((damping,), samples=MAX_SAMPLES + 1), "samples", f"at most {MAX_SAMPLES}")
    field_error(lambda: UncertaintySettings((damping,), confidence=1.0), "confidence", "(0.95 = 95 %)")
    field_error(lambda: InputDistribution("damping", "uniform", low=1.2, high=0.8), "high", "below low (1.2)")
    field_error(lambda: InputDistribution("damping", "normal", cov=0.3), "cov", "use cov <= 0.25")


def test_case_rules_across_tables_name_their_key():
    import dataclasses

    from railbridge import library
    from railbridge.model.analysis import Analysis, OutputPoint
    from railbridge.model.case import Case
    from railbridge.model.contact_law import HertzContact
    from railbridge.model.track import Track

    case = Case("c", bridge(), library.get_train("ICE2"), Analysis(dt=0.001), (OutputPoint("a", 10.0),))
    field_error(lambda: dataclasses.replace(case, contact=HertzContact()), "train.contact", "needs vehicles")
    field_error(lambda: dataclasses.replace(case, train_model="multibody"), "train.model", "has none")
    field_error(lambda: dataclasses.replace(case, outputs=()), "output", "at least one output point")
    light = dataclasses.replace(case, bridge=dataclasses.replace(case.bridge, mass=100.0))
    field_error(lambda: dataclasses.replace(light, track=Track.from_parameters("III")),
                "track.deck_mass_includes_track", "set deck_mass_includes_track = false")
