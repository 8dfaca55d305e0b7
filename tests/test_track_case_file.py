"""The [track] table of case files: defaults, overrides, layers, and refusals."""

from __future__ import annotations

import pytest

from railbridge.errors import CaseError
from railbridge.io.case_file import load_case
from railbridge.model.track import TRACK_DEFAULTS, ContinuousSupport, DiscreteSupport


def _with_track(case_data, **track):
    case_data["track"] = {"model": "III", **track}
    return case_data


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_defaults_are_the_study_tables(case_data, write_case, model):
    case = load_case(write_case(_with_track(case_data, model=model)))
    t = case.track
    assert t.model == model and t.approach_length == 15.0 and t.deck_mass_includes_track
    s = t.support
    expected = dict(TRACK_DEFAULTS[model])
    if model == "III":  # Table 3 names the spring under the sleeper K_bs, C_bs
        expected["K_b"], expected["C_b"] = expected.pop("K_bs"), expected.pop("C_bs")
    assert {k: getattr(s, k) for k in expected} == expected
    assert isinstance(s, ContinuousSupport if model == "I" else DiscreteSupport)
    # two UIC60 rails: EI = 2 * 210e9 * 3055e-8, mass = 2 * 7850 * 76.9e-4 kg/m
    assert t.rail.EI == pytest.approx(1.2831e7, rel=1e-12)
    assert t.rail.mass == pytest.approx(120.733, rel=1e-12)


def test_overrides_and_options(case_data, write_case):
    data = _with_track(case_data, K_rp=600e6, M_b=400.0, approach_length=20.0, per_rail_seat=True,
                       deck_mass_includes_track=False, rails=1, rail={"E": 200e9}, deck_damping_only=False)
    t = load_case(write_case(data)).track
    # per rail seat: stiffness and damping doubled, masses not
    assert t.support.K_rp == 1200e6 and t.support.K_b == 2 * 538e6 and t.support.C_bb == 2 * 50e3
    assert t.support.M_b == 400.0 and t.support.M_s == 290.0
    assert t.approach_length == 20.0 and not t.deck_mass_includes_track
    assert t.rail.rails == 1 and t.rail.EI == pytest.approx(200e9 * 3055e-8)
    assert t.deck_damping_only is False


def test_mass_per_metre_of_model_iii(case_data, write_case):
    t = load_case(write_case(_with_track(case_data))).track
    # rail 120.733 + sleeper 290/0.6 + ballast 412/0.6 kg/m
    assert t.mass_per_metre == pytest.approx(120.733 + 290 / 0.6 + 412 / 0.6, rel=1e-6)


@pytest.mark.parametrize(
    "track, key, words",
    [
        ({"model": "II", "K_bv": 1e6}, "track.K_bv", "not a parameter of track model II"),
        ({"model": "I", "M_s": 300.0}, "track.M_s", "not a parameter of track model I"),
        ({"model": "III", "K_typo": 1.0}, "track.K_typo", "unknown key"),
        ({"model": "IV"}, "track.model", "expected one of"),
        ({"model": "III", "rails": 3}, "track.rails", "1 or 2"),
        ({"model": "III", "deck_mass_includes_track": "yes"}, "track.deck_mass_includes_track", "true or false"),
        ({"model": "III", "approach_length": -1.0}, "track.approach_length", ">= 0"),
        ({"model": "III", "K_rp": "stiff"}, "track.K_rp", "expected a number"),
        ({"model": "III", "rail": {"E": -1.0}}, "track.rail.E", "> 0"),
        ({"model": "III", "rail": {"mass": 60.0}}, "track.rail.mass", "unknown key"),
    ],
)
def test_bad_track_input(case_data, write_case, track, key, words):
    case_data["track"] = track
    path = write_case(case_data)
    with pytest.raises(CaseError) as err:
        load_case(path)
    msg = str(err.value)
    assert str(path) in msg and f"key '{key}'" in msg and words in msg


def test_deck_lighter_than_track_is_refused(case_data, write_case):
    case_data["bridge"]["mass"] = 1000.0
    path = write_case(_with_track(case_data))
    with pytest.raises(CaseError, match="deck_mass_includes_track = false") as err:
        load_case(path)
    assert str(path) in str(err.value)


@pytest.mark.parametrize(
    "model, layer, x, ok",
    [
        ("III", "rail", -10.0, True),  # on the left approach
        ("III", "ballast", 30.0, True),
        ("III", "rail", -16.0, False),  # beyond the 15 m approach
        ("I", "sleeper", 5.0, False),  # Model I has no sleepers
        ("II", "ballast", 5.0, False),  # Model II has no ballast masses
        ("III", "deck", -1.0, False),  # the deck ends at its supports
    ],
)
def test_output_layers(case_data, write_case, model, layer, x, ok):
    case_data["output"] = [{"name": "p", "x": x, "layer": layer}]
    path = write_case(_with_track(case_data, model=model))
    if ok:
        assert load_case(path).outputs[0].layer == layer
    else:
        with pytest.raises(CaseError) as err:
            load_case(path)
        assert "output[0]" in str(err.value)


def test_rail_layer_without_track_is_refused(case_data, write_case):
    case_data["output"] = [{"name": "p", "x": 5.0, "layer": "rail"}]
    with pytest.raises(CaseError, match="needs a track model"):
        load_case(write_case(case_data))
