"""Case files: every documented key and default, and the refusal of bad input.

Every refusal is checked for its exception type, for the file and the key path in the message,
and for what the message says was expected (README "Case files": errors name the file, the
key and what was expected; unknown keys are refused with the list of allowed ones).

Tolerances: parsed values are compared exactly (they are copied from the file); Rayleigh
ratios computed from fitted coefficients are compared at 1e-12 relative (a few roundings).
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from conftest import dump_toml, example_text
from railbridge import library
from railbridge.errors import CaseError, NotImplementedFeatureError, UnstableStepError
from railbridge.fe.structure import build_structure
from railbridge.integrate import INTEGRATORS, make_integrator
from railbridge.integrate.banded import band_to_sparse
from railbridge.io.case_file import load_case, parse_case
from railbridge.model import case as case_module
from railbridge.model.analysis import OutputPoint
from railbridge.model.bridge import RatioDamping, RayleighDamping
from railbridge.solve import prepare

README = Path(__file__).resolve().parents[1] / "README.md"


def minimal(**bridge_extra) -> dict:
    """The smallest valid case: everything optional left out."""
    return {
        "bridge": {"spans": [23.5], "E": 40e9, "I": 0.4835, "mass": 21080.0,
                   "bridge_type": "prestressed-concrete", **bridge_extra},
        "train": {"name": "ICE2"},
        "analysis": {"dt": 0.001, "speeds_kmh": [250.0]},
    }


# --- the bundled example ---------------------------------------------------------------------


def test_dump_toml_helper_round_trips(example_data):
    # the tests below write cases with conftest.dump_toml; it must not alter them
    assert tomllib.loads(dump_toml(example_data)) == example_data


def test_bundled_example_values(example_file):
    case = load_case(example_file)
    assert case.title == "Reference viaduct, ICE2, moving loads"
    b = case.bridge
    assert b.spans == (23.5,)
    assert (b.E, b.I, b.mass) == (40e9, 0.4835, 21080.0)
    assert b.bridge_type == "prestressed-concrete"
    # the study's Rayleigh coefficients, used as given (not the Table 6.6 default)
    assert b.damping == RayleighDamping(alpha=0.235, beta=3.64e-4)
    assert b.support_stiffness == (None, None)
    assert b.element_length is None
    assert case.train == library.get_train("ICE2")
    assert case.train.n_axles == 56
    assert case.train_model == "moving-loads"
    assert case.track_model == "none"
    a = case.analysis
    assert a.integrator == "newmark"
    assert a.integrator_parameters == {}
    assert a.dt == 0.001
    assert a.speeds_kmh == tuple(float(v) for v in range(140, 301, 5))
    assert len(a.speeds_kmh) == 33 and a.speeds_kmh[-1] == 300.0  # inclusive end
    assert a.free_vibration == 1.0
    assert a.cutoff_frequency is None
    assert case.outputs == (OutputPoint("midspan", 11.75, "deck"),)


def test_readme_case_block_is_the_bundled_example():
    # the README shows the example; it must parse, and agree with the bundled file on every key
    # it shows (the bundled file adds only bridge_type)
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Case files"):]
    block = re.search(r"```toml\n(.*?)```", section, re.S).group(1)
    shown = tomllib.loads(block)
    bundled = tomllib.loads(example_text())
    assert bundled["bridge"].pop("bridge_type") == "prestressed-concrete"
    assert shown == bundled
    case = parse_case(shown, source="README.md")
    assert isinstance(case.bridge.damping, RayleighDamping)


# --- defaults ----------------------------------------------------------------------------------


def test_defaults_of_a_minimal_case(write_case):
    case = load_case(write_case(minimal()))
    assert case.title == "untitled case"
    assert case.train_model == "moving-loads" and case.track_model == "none"
    assert case.bridge.support_stiffness == (None, None)
    a = case.analysis
    assert a.integrator == "newmark" and a.integrator_parameters == {}
    assert a.free_vibration == 1.0
    assert a.cutoff_frequency is None
    assert a.speeds_kmh == (250.0,)
    # without [[output]]: the middle of the span
    assert case.outputs == (OutputPoint("midspan", 11.75, "deck"),)
    # without [bridge.damping]: EN 1991-2 Table 6.6 lower limit, matched at [f1, cut-off]
    assert case.bridge.damping == RatioDamping(0.01, None, source=case.bridge.damping.source)
    assert "Table 6.6" in case.bridge.damping.source


def test_default_outputs_are_the_midspans(write_case):
    data = minimal()
    data["bridge"]["spans"] = [20.0, 30.0, 25.0]
    case = load_case(write_case(data))
    assert case.outputs == (
        OutputPoint("span1_mid", 10.0),
        OutputPoint("span2_mid", 35.0),
        OutputPoint("span3_mid", 62.5),
    )


def test_outputs_as_given(write_case):
    data = minimal()
    data["output"] = [{"name": "left", "x": 0.0}, {"name": "quarter", "x": 5.875, "layer": "deck"},
                      {"name": "end", "x": 23.5}]
    case = load_case(write_case(data))
    assert case.outputs == (OutputPoint("left", 0.0), OutputPoint("quarter", 5.875), OutputPoint("end", 23.5))


# EN 1991-2 Table 6.6 lower limits, zeta [%] for L < 20 m and L >= 20 m:
# steel-composite 0.5 + 0.125 (20 - L) | 0.5; prestressed 1.0 + 0.07 (20 - L) | 1.0;
# reinforced concrete and filler beam 1.5 + 0.07 (20 - L) | 1.5.
@pytest.mark.parametrize(
    "bridge_type, spans, percent",
    [
        ("prestressed-concrete", [23.5], 1.0),
        ("prestressed-concrete", [15.0], 1.35),
        ("steel-composite", [10.0], 1.75),
        ("steel-composite", [30.0], 0.5),
        ("reinforced-concrete", [12.0], 2.06),
        ("filler-beam", [8.0], 2.34),
        ("filler-beam", [25.0], 1.5),
        # continuous: the longest span gives the ratio (the lower one, conservative)
        ("prestressed-concrete", [15.0, 18.0, 15.0], 1.14),
    ],
)
def test_default_damping_from_bridge_type(write_case, bridge_type, spans, percent):
    data = minimal(bridge_type=bridge_type, spans=spans)
    case = load_case(write_case(data))
    d = case.bridge.damping
    assert isinstance(d, RatioDamping)
    assert d.ratio == pytest.approx(percent / 100, rel=1e-12)
    assert d.frequencies is None
    # matched at f1 and at the cut-off: both modes get exactly the ratio, modes between less
    s = build_structure(case.bridge)
    f1, fc = s.frequencies[0], s.cutoff_hz
    assert s.rayleigh.ratio_at(f1) == pytest.approx(d.ratio, rel=1e-8)
    assert s.rayleigh.ratio_at(fc) == pytest.approx(d.ratio, rel=1e-8)
    assert s.rayleigh.ratio_at(np.sqrt(f1 * fc)) < d.ratio


def test_damping_ratio_with_frequencies(write_case):
    data = minimal()
    data["bridge"]["damping"] = {"ratio": 0.02, "frequencies": [2.0, 30.0]}
    case = load_case(write_case(data))
    assert case.bridge.damping == RatioDamping(0.02, (2.0, 30.0), source="case file")
    r = build_structure(case.bridge).rayleigh
    # the fit uses the deck's modal mass/stiffness shares (1 without track) from an
    # eigen-solution: exact to its round-off, 1e-8
    assert r.ratio_at(2.0) == pytest.approx(0.02, rel=1e-8)
    assert r.ratio_at(30.0) == pytest.approx(0.02, rel=1e-8)


def test_damping_ratio_default_frequencies(write_case):
    data = minimal()
    del data["bridge"]["bridge_type"]
    data["bridge"]["damping"] = {"ratio": 0.015}
    case = load_case(write_case(data))
    assert case.bridge.damping.ratio == 0.015 and case.bridge.damping.frequencies is None
    s = build_structure(case.bridge)
    assert s.rayleigh.ratio_at(s.frequencies[0]) == pytest.approx(0.015, rel=1e-8)
    assert s.rayleigh.ratio_at(s.cutoff_hz) == pytest.approx(0.015, rel=1e-8)


def test_damping_alpha_beta_wins_over_bridge_type(write_case):
    data = minimal()
    data["bridge"]["damping"] = {"alpha": 0.235, "beta": 3.64e-4}
    case = load_case(write_case(data))
    assert case.bridge.damping == RayleighDamping(0.235, 3.64e-4)
    s = build_structure(case.bridge)
    # alpha / (2 w1) + beta w1 / 2 at f1 = 2.724 Hz: about 1 % (the study's value)
    w1 = 2 * np.pi * s.frequencies[0]
    assert s.rayleigh.ratio_at(s.frequencies[0]) == pytest.approx(0.235 / (2 * w1) + 3.64e-4 * w1 / 2, rel=1e-12)
    assert s.rayleigh.ratio_at(s.frequencies[0]) == pytest.approx(0.00998, abs=1e-5)


@pytest.mark.parametrize(
    "spans, value, expected",
    [
        ([23.5], "rigid", (None, None)),
        ([23.5], 5e8, (5e8, 5e8)),
        ([23.5], 2, (2.0, 2.0)),
        ([23.5], [1e9, "rigid"], (1e9, None)),
        ([20.0, 20.0], ["rigid", 3e9, "rigid"], (None, 3e9, None)),
    ],
)
def test_support_stiffness_forms(write_case, spans, value, expected):
    case = load_case(write_case(minimal(spans=spans, support_stiffness=value)))
    assert case.bridge.support_stiffness == expected


def test_elastic_supports_lower_the_frequency(write_case):
    rigid = build_structure(load_case(write_case(minimal())).bridge).frequencies[0]
    soft = build_structure(load_case(write_case(minimal(support_stiffness=1e9))).bridge).frequencies[0]
    # 1e9 N/m per support against a deck of k = 48 EI / L^3 = 7.1e7 N/m: a small but clear drop
    assert soft < rigid
    assert soft > 0.95 * rigid


@pytest.mark.parametrize(
    "speeds, expected",
    [
        ({"start": 140, "stop": 300, "step": 5}, tuple(float(v) for v in range(140, 301, 5))),
        ({"start": 250, "stop": 262, "step": 5}, (250.0, 255.0, 260.0)),  # stop not on the grid
        ({"start": 100, "stop": 101, "step": 0.1}, tuple(round(100 + 0.1 * i, 10) for i in range(11))),
        ({"start": 250, "stop": 250, "step": 5}, (250.0,)),
        ([250, 255.5, 261], (250.0, 255.5, 261.0)),
        ([300], (300.0,)),
        (300, (300.0,)),
        ("250:260:5", (250.0, 255.0, 260.0)),
        ("140:300:5", tuple(float(v) for v in range(140, 301, 5))),
        ("250", (250.0,)),
    ],
)
def test_speeds_forms(write_case, case_data, speeds, expected):
    case_data["analysis"]["speeds_kmh"] = speeds
    case = load_case(write_case(case_data))
    assert case.analysis.speeds_kmh == expected
    assert case.analysis.speeds_kmh[-1] == expected[-1]  # the inclusive end


@pytest.mark.parametrize(
    "integrator, params, expected",
    [
        ("newmark", {}, {"beta": 0.25, "gamma": 0.5}),
        ("newmark", {"beta": 1 / 6, "gamma": 0.5}, {"beta": 1 / 6, "gamma": 0.5}),
        ("hht-alpha", {}, {"alpha": -0.05}),
        ("hht-alpha", {"alpha": -1 / 3}, {"alpha": -1 / 3}),
        ("hht-alpha", {"alpha": 0}, {"alpha": 0.0}),
        ("generalized-alpha", {}, {"rho_inf": 0.8}),
        ("generalized-alpha", {"rho_inf": 0.5}, {"rho_inf": 0.5}),
        ("wilson-theta", {}, {"theta": 1.4}),
        ("wilson-theta", {"theta": 1.5}, {"theta": 1.5}),
        ("bathe", {}, {"gamma": 0.5}),
        ("bathe", {"gamma": 0.6}, {"gamma": 0.6}),
        ("central-difference", {}, {}),
    ],
)
def test_integrator_parameters(write_case, case_data, integrator, params, expected):
    case_data["analysis"].update(integrator=integrator, **params)
    case = load_case(write_case(case_data))
    a = case.analysis
    assert a.integrator == integrator
    assert a.integrator_parameters == {k: float(v) for k, v in params.items()}
    scheme = make_integrator(a.integrator, a.integrator_parameters)
    assert type(scheme) is INTEGRATORS[integrator]
    for k, v in expected.items():
        assert getattr(scheme, k) == pytest.approx(v, rel=1e-15)


def test_other_analysis_keys(write_case, case_data):
    case_data["analysis"].update(free_vibration=0.5, cutoff_frequency=40.0)
    case_data["bridge"]["element_length"] = 0.5
    case = load_case(write_case(case_data))
    assert case.analysis.free_vibration == 0.5
    assert case.analysis.cutoff_frequency == 40.0
    assert case.bridge.element_length == 0.5
    s = build_structure(case.bridge, cutoff_hz=case.analysis.cutoff_frequency)
    assert s.cutoff_hz == 40.0
    assert s.element_length <= 0.5 + 1e-12


def test_train_file_relative_to_the_case(write_case, case_data, tmp_path):
    (tmp_path / "trains").mkdir()
    (tmp_path / "trains" / "two.toml").write_text(
        'name = "two axles"\naxles = [ { x = 0.0, load = 195e3 }, { x = 3.0, load = 195e3 } ]\n',
        encoding="utf-8",
    )
    case_data["train"] = {"file": "trains/two.toml"}
    # written in a sub-folder's parent; loaded from another working directory
    case = load_case(write_case(case_data))
    assert case.train.name == "two axles"
    np.testing.assert_array_equal(case.train.offsets, [0.0, 3.0])
    assert case.train_model == "moving-loads"


def test_missing_train_file_names_it(write_case, case_data, tmp_path):
    case_data["train"] = {"file": "nothere.toml"}
    with pytest.raises(CaseError) as info:
        load_case(write_case(case_data))
    assert str(tmp_path / "nothere.toml") in str(info.value)
    assert "not found" in str(info.value)


# --- refusals ----------------------------------------------------------------------------------


def _set(path: str, value):
    """Mutation setting the value at a dotted path (``output.0.x`` indexes arrays)."""

    def f(d):
        *head, last = path.split(".")
        for k in head:
            d = d[int(k)] if k.isdigit() else d[k]
        d[int(last) if last.isdigit() else last] = value

    return f


def _del(path: str):
    def f(d):
        *head, last = path.split(".")
        for k in head:
            d = d[int(k)] if k.isdigit() else d[k]
        del d[last]

    return f


def _all(*fs):
    def f(d):
        for g in fs:
            g(d)

    return f


BAD = [
    # missing required keys
    ("missing bridge.E", _del("bridge.E"), "bridge.E", ["required"]),
    ("missing bridge.I", _del("bridge.I"), "bridge.I", ["required"]),
    ("missing bridge.mass", _del("bridge.mass"), "bridge.mass", ["required"]),
    ("missing bridge.spans", _del("bridge.spans"), "bridge.spans", ["required"]),
    ("missing analysis.speeds_kmh", _del("analysis.speeds_kmh"), "analysis.speeds_kmh", ["required"]),
    ("missing [bridge]", _del("bridge"), "bridge", ["required"]),
    ("missing [train]", _del("train"), "train", ["required"]),
    ("missing [analysis]", _del("analysis"), "analysis", ["required"]),
    ("missing output name", _del("output.0.name"), "output[0].name", ["required"]),
    ("missing output x", _del("output.0.x"), "output[0].x", ["required"]),
    ("missing speeds step", _set("analysis.speeds_kmh", {"start": 250, "stop": 260}),
     "analysis.speeds_kmh.step", ["required"]),
    ("no damping at all", _all(_del("bridge.damping"), _del("bridge.bridge_type")), "bridge.damping",
     ["bridge_type", "Table 6.6"]),
    ("beta missing", _del("bridge.damping.beta"), "bridge.damping.beta", ["required"]),
    # values out of range
    ("negative mass", _set("bridge.mass", -21080.0), "bridge.mass", ["> 0", "kg/m"]),
    ("zero E", _set("bridge.E", 0), "bridge.E", ["> 0", "Pa"]),
    ("negative span", _set("bridge.spans", [10.0, -5.0]), "bridge.spans[1]", ["> 0", "m"]),
    ("dt = 0", _set("analysis.dt", 0.0), "analysis.dt", ["> 0 s"]),
    ("dt < 0", _set("analysis.dt", -0.001), "analysis.dt", ["> 0 s"]),
    ("negative free vibration", _set("analysis.free_vibration", -1.0), "analysis.free_vibration", [">= 0 s"]),
    ("negative alpha", _set("bridge.damping.alpha", -0.1), "bridge.damping.alpha", [">= 0"]),
    ("ratio >= 1", _set("bridge.damping", {"ratio": 1.5}), "bridge.damping.ratio", ["<= 0.999"]),
    ("three frequencies", _set("bridge.damping", {"ratio": 0.01, "frequencies": [1.0, 2.0, 3.0]}),
     "bridge.damping.frequencies", ["two different frequencies"]),
    ("ratio and alpha", _set("bridge.damping.ratio", 0.01), "bridge.damping.ratio", ["either", "not both"]),
    ("support count", _set("bridge.support_stiffness", [1e9]), "bridge.support_stiffness",
     ["expected 2 values", "one per support"]),
    ("support negative", _set("bridge.support_stiffness", -1e9), "bridge.support_stiffness",
     ["\"rigid\"", "> 0 in N/m"]),
    ("support word", _set("bridge.support_stiffness", [1e9, "soft"]), "bridge.support_stiffness[1]",
     ["\"rigid\""]),
    ("unknown bridge type", _set("bridge.bridge_type", "timber"), "bridge.bridge_type",
     ["'timber'", "steel-composite", "prestressed-concrete", "reinforced-concrete", "filler-beam"]),
    # speeds
    ("speeds decreasing", _set("analysis.speeds_kmh", [260, 250]), "analysis.speeds_kmh",
     ["strictly increasing", "250 follows 260"]),
    ("speeds repeated", _set("analysis.speeds_kmh", [250, 255, 255]), "analysis.speeds_kmh",
     ["strictly increasing"]),
    ("start > stop", _set("analysis.speeds_kmh", {"start": 300, "stop": 200, "step": 5}), "analysis.speeds_kmh",
     ["below start", "must increase"]),
    ("start > stop string", _set("analysis.speeds_kmh", "300:200:5"), "analysis.speeds_kmh", ["below start"]),
    ("step 0", _set("analysis.speeds_kmh", {"start": 200, "stop": 300, "step": 0}), "analysis.speeds_kmh.step",
     ["> 0 km/h"]),
    ("step 0 string", _set("analysis.speeds_kmh", "200:300:0"), "analysis.speeds_kmh.step", ["> 0 km/h"]),
    ("two-part string", _set("analysis.speeds_kmh", "200:300"), "analysis.speeds_kmh", ["start:stop:step"]),
    ("zero speed", _set("analysis.speeds_kmh", [0, 250]), "analysis.speeds_kmh[0]", ["positive speed"]),
    ("empty speeds", _set("analysis.speeds_kmh", []), "analysis.speeds_kmh", ["a list of speeds"]),
    # unknown keys, anywhere
    ("unknown top key", _set("speed", 250), "speed", ["unknown key 'speed'", "analysis", "bridge", "title"]),
    ("unknown bridge key", _set("bridge.EI", 1e10), "bridge.EI",
     ["unknown key 'EI'", "E", "I", "mass", "spans", "support_stiffness"]),
    ("unknown damping key", _set("bridge.damping.zeta", 0.01), "bridge.damping.zeta",
     ["unknown key 'zeta'", "alpha", "beta"]),
    ("typo damping key", _set("bridge.damping", {"ratoi": 0.01}), "bridge.damping.ratoi",
     ["unknown key 'ratoi'", "ratio", "frequencies", "alpha", "beta"]),
    ("unknown analysis key", _set("analysis.steps", 100), "analysis.steps",
     ["unknown key 'steps'", "dt", "speeds_kmh", "integrator", "theta", "rho_inf"]),
    ("unknown output key", _set("output.0.z", 1.0), "output[0].z", ["unknown key 'z'", "name", "x", "layer", "y"]),
    ("unknown train key", _set("train.speed", 1.0), "train.speed", ["unknown key 'speed'", "name", "file", "model"]),
    ("unknown track key", _set("track.ballast", 1.0), "track.ballast", ["unknown key 'ballast'", "model"]),
    ("unknown speeds key", _set("analysis.speeds_kmh", {"start": 1, "stop": 2, "step": 1, "n": 3}),
     "analysis.speeds_kmh.n", ["unknown key", "start", "step", "stop"]),
    # wrong types
    ("E as string", _set("bridge.E", "40e9"), "bridge.E", ["expected a number", "'40e9'"]),
    ("E as bool", _set("bridge.E", True), "bridge.E", ["expected a number", "True"]),
    ("dt as string", _set("analysis.dt", "0.001"), "analysis.dt", ["expected a number", "'0.001'"]),
    ("mass array of the wrong length", _set("bridge.mass", [21080.0, 1000.0]), "bridge.mass", ["one per span (1)"]),
    ("spans as string", _set("bridge.spans", "23.5"), "bridge.spans", ["array of numbers"]),
    ("title as number", _set("title", 3), "title", ["expected a string"]),
    ("integrator as number", _set("analysis.integrator", 3), "analysis.integrator", ["expected a string"]),
    ("theta as string", _all(_set("analysis.integrator", "wilson-theta"), _set("analysis.theta", "1.4")),
     "analysis.theta", ["expected a number"]),
    ("speed as bool", _set("analysis.speeds_kmh", [True, 250]), "analysis.speeds_kmh[0]", ["positive speed"]),
    ("speeds as bool", _set("analysis.speeds_kmh", True), "analysis.speeds_kmh", ["a list of speeds"]),
    ("train name as number", _set("train.name", 2), "train.name", ["expected a string"]),
    ("output x as string", _set("output.0.x", "11.75"), "output[0].x", ["expected a number"]),
    ("bridge as value", _set("bridge", 3), "bridge", ["expected a table"]),
    # outputs
    ("output beyond the end", _set("output.0.x", 30.0), "output[0].x", ["deck", "between 0 and 23.5 m", "30"]),
    ("output before the start", _set("output.0.x", -1.0), "output[0].x", ["deck", "between 0 and 23.5 m", "-1"]),
    ("duplicate output", _set("output", [{"name": "a", "x": 1.0}, {"name": "a", "x": 2.0}]), "output[1].name",
     ["duplicate output name 'a'"]),
    ("output layer", _set("output.0.layer", "rail"), "output[0].layer", ["'rail'", "'deck'"]),
    # train
    ("unknown train", _set("train.name", "ICE9"), "train.name",
     ["unknown train 'ICE9'", *library.train_names()]),
    ("name and file", _set("train.file", "my.toml"), "train", ["exactly one of name", "or file"]),
    ("neither name nor file", _del("train.name"), "train", ["exactly one of name", "or file"]),
    ("unknown train model", _set("train.model", "rigid-body"), "train.model", ["moving-loads", "sprung-mass"]),
    # integrators
    ("unknown integrator", _set("analysis.integrator", "runge-kutta"), "analysis.integrator",
     ["'runge-kutta'", *INTEGRATORS]),
    ("theta with newmark", _set("analysis.theta", 1.4), "analysis.theta",
     ["'newmark' has no parameter 'theta'", "beta, gamma"]),
    ("alpha with newmark", _set("analysis.alpha", -0.1), "analysis.alpha", ["no parameter 'alpha'"]),
    ("beta with central difference", _all(_set("analysis.integrator", "central-difference"), _set("analysis.beta", 0.0)),
     "analysis.beta", ["no parameter 'beta'", "none"]),
    ("HHT alpha below -1/3", _all(_set("analysis.integrator", "hht-alpha"), _set("analysis.alpha", -0.5)),
     "analysis.alpha", ["[-1/3, 0]", "-0.5"]),
    ("HHT alpha above 0", _all(_set("analysis.integrator", "hht-alpha"), _set("analysis.alpha", 0.1)),
     "analysis.alpha", ["[-1/3, 0]", "0.1"]),
    ("rho_inf above 1", _all(_set("analysis.integrator", "generalized-alpha"), _set("analysis.rho_inf", 1.5)),
     "analysis.rho_inf", ["[0, 1]"]),
    ("Newmark gamma < 1/2", _set("analysis.gamma", 0.4), "analysis.gamma", [">= 1/2"]),
    # track
    ("unknown track model", _set("track.model", "IV"), "track.model", ["'none'", "'I'", "'II'", "'III'"]),
]


@pytest.mark.parametrize("mutate, key, words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_case(write_case, case_data, mutate, key, words):
    mutate(case_data)
    path = write_case(case_data)
    with pytest.raises(CaseError) as info:
        load_case(path)
    err = info.value
    msg = str(err)
    assert err.source == str(path)
    assert err.key == key
    assert msg.startswith(f"{path}, key '{key}': ")
    for w in words:
        assert w in msg
    assert "\n" not in msg  # one paragraph


def _check_not_implemented(write_case, case_data, mutate, key, words):
    mutate(case_data)
    path = write_case(case_data)
    with pytest.raises(NotImplementedFeatureError) as info:
        load_case(path)
    msg = str(info.value)
    assert isinstance(info.value, CaseError)
    assert info.value.key == key and info.value.source == str(path)
    assert msg.startswith(f"{path}, key '{key}': ")
    assert "not implemented" in msg
    for w in words:
        assert w in msg


def test_sprung_mass_with_ice2(write_case, case_data):
    # the bundled example's train (ICE2) has vehicle data; tests/test_vehicles.py has the rest
    _set("train.model", "sprung-mass")(case_data)
    case = load_case(write_case(case_data))
    assert case.train_model == "sprung-mass"
    assert case.train == library.get_train("ICE2") and case.train.vehicles is not None


def test_train_model_flagged_not_implemented_is_refused(write_case, case_data, monkeypatch):
    # a train model flagged False in TRAIN_MODELS must be refused as not implemented (forced
    # here, so the refusal stays tested now that both models are implemented)
    monkeypatch.setitem(case_module.TRAIN_MODELS, "sprung-mass", False)
    _check_not_implemented(
        write_case, case_data, _set("train.model", "sprung-mass"), "train.model",
        ["train model 'sprung-mass'", "\"moving-loads\""],
    )


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_track_model_flagged_not_implemented_is_refused(write_case, case_data, monkeypatch, model):
    # The track models are documented keys whose implementation arrives model by model;
    # TRACK_MODELS says which ones this version has.  A model flagged False must be refused as
    # not implemented (forced here, so the refusal stays tested once all are implemented).
    monkeypatch.setitem(case_module.TRACK_MODELS, model, False)
    _check_not_implemented(write_case, case_data, _set("track.model", model), "track.model",
                           [f"track model '{model}'"])


@pytest.mark.parametrize("model", sorted(case_module.TRACK_MODELS))
def test_track_models_follow_their_flag(write_case, case_data, model):
    case_data["track"] = {"model": model}
    path = write_case(case_data)
    if case_module.TRACK_MODELS[model]:
        assert load_case(path).track_model == model
    else:
        with pytest.raises(NotImplementedFeatureError, match="not implemented"):
            load_case(path)


def test_unknown_key_is_refused_even_when_the_rest_is_valid(write_case):
    # the same case without the stray key is accepted: the key alone makes the difference
    data = minimal()
    load_case(write_case(data))
    data["bridge"]["damping"] = {"alpha": 0.2, "beta": 3e-4, "gamma": 1.0}
    with pytest.raises(CaseError, match=r"bridge\.damping\.gamma.*unknown key 'gamma'"):
        load_case(write_case(data))


def test_invalid_toml_syntax(write_case):
    path = write_case(example_text().replace("dt = 0.001", "dt == 0.001"))
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert info.value.source == str(path)
    assert msg.startswith(f"{path}: not valid TOML")
    assert "line" in msg


def test_missing_file(tmp_path):
    path = tmp_path / "nothere.toml"
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert info.value.source == str(path)
    assert str(info.value) == f"{path}: file not found"


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(example_text().replace("Reference", "R\xe9f\xe9rence").encode("latin-1"))
    with pytest.raises(CaseError, match="cannot read") as info:
        load_case(path)
    assert str(path) in str(info.value)


# --- stability of the explicit scheme ----------------------------------------------------------


def _central_difference_case(write_case, case_data, dt):
    case_data["analysis"].update(integrator="central-difference", dt=dt)
    return load_case(write_case(case_data))


def test_central_difference_unstable_step(write_case, case_data):
    case = _central_difference_case(write_case, case_data, 0.001)  # the file itself is valid
    # independent limit: omega_max from a dense generalized eigen-solution, dt_crit = 2 / omega_max
    # (the central-difference kernel's limit, independent of damping)
    sys_ = build_structure(case.bridge).system
    lam = scipy.linalg.eigh(
        band_to_sparse(sys_.stiffness).toarray(), band_to_sparse(sys_.mass).toarray(), eigvals_only=True
    )
    dt_crit = 2.0 / np.sqrt(lam.max())
    assert 5e-5 < dt_crit < 1e-4  # a 4 kHz top mode of the 17-element deck
    with pytest.raises(UnstableStepError) as info:
        prepare(case)
    msg = str(info.value)
    assert f"critical dt = {dt_crit:.3g} s" in msg
    assert "dt = 0.001 s" in msg and "central-difference" in msg
    # just above the limit is refused, below it accepted, with the same limit reported
    with pytest.raises(UnstableStepError):
        prepare(_central_difference_case(write_case, case_data, 1.02 * dt_crit))
    p = prepare(_central_difference_case(write_case, case_data, 0.98 * dt_crit))
    assert p.critical_dt == pytest.approx(dt_crit, rel=1e-8)
    assert p.integrator.name == "central-difference"


def test_unconditionally_stable_scheme_reports_no_limit(example_file):
    assert prepare(load_case(example_file)).critical_dt == np.inf
