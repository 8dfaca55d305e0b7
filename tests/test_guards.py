"""Plausibility, resource and buildability guards (README "Plausibility checks"): each refuses
with a CaseError naming the key, or warns into Prepared.warnings."""

from __future__ import annotations

import copy
import logging

import pytest

from railbridge.errors import CaseError
from railbridge.io.case_file import parse_case, parse_speeds
from railbridge.library.train_file import train_from_dict
from railbridge.solve import prepare
from railbridge.io.study_file import parse_study
from railbridge.tables import did_you_mean

# the reference viaduct (f1 = 2.72 Hz, 17 elements of 1.38 m), one speed
BASE = {
    "title": "guards",
    "bridge": {"spans": [23.5], "E": 40e9, "I": 0.4835, "mass": 21080.0, "damping": {"alpha": 0.235, "beta": 3.64e-4}},
    "train": {"name": "ICE2"},
    "analysis": {"dt": 0.001, "speeds_kmh": [300.0], "free_vibration": 0.5},
    "output": [{"name": "midspan", "x": 11.75}],
}
TRACK = {"model": "III", "approach_length": 15.0}


def case(**edits):
    """BASE with ``section={key: value}`` merged in (``track=...`` adds a track)."""
    d = copy.deepcopy(BASE)
    for section, values in edits.items():
        if isinstance(values, dict) and isinstance(d.get(section), dict):
            d[section].update(values)
        else:
            d[section] = values
    return parse_case(d)


def refused(key, *words, **edits):
    with pytest.raises(CaseError) as exc:
        prepare(case(**edits))
    assert exc.value.key == key, (exc.value.key, str(exc.value))
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))
    return str(exc.value)


def warned(*words, **edits):
    w = prepare(case(**edits)).warnings
    assert any(all(x in n for x in words) for n in w), w
    return w


def test_reference_case_has_no_warnings():
    assert prepare(case()).warnings == ()
    assert prepare(case(track=TRACK)).warnings == ()


# --- 1. time step -----------------------------------------------------------------------------
def test_dt_longer_than_quarter_period_is_refused():
    refused("analysis.dt", "T1", "quarter", analysis={"dt": 10.0})
    refused("analysis.dt", "T1", analysis={"dt": 0.1})  # T1/4 = 0.092 s


def test_dt_above_twentieth_of_period_warns(caplog):
    with caplog.at_level(logging.WARNING):
        warned("steps per first period", "T1", analysis={"dt": 0.05})
    assert "steps per first period" in caplog.text


def test_load_travel_over_an_element_warns():
    # 83.3 m/s x 0.01 s = 0.83 m per step over elements of 0.5 m (dt is T1/37: no period warning)
    warned("per step", "element", bridge={"element_length": 0.5}, analysis={"dt": 0.01})


def test_load_crossing_span_in_few_steps_is_refused():
    # a 2 m span of a plausible section (f1 = 50 Hz, inside EN 1991-2 Fig. 6.10's 40-56 Hz;
    # T1/4 = 5 ms > dt), but the rule on travel: 139 m/s x 0.004 s = 0.56 m > 2 / 4
    d = {"spans": [2.0], "I": 0.0086, "element_length": 0.2}
    with pytest.raises(CaseError) as exc:
        prepare(case(bridge=d, analysis={"dt": 0.004, "speeds_kmh": [500.0]}, output=[{"name": "m", "x": 1.0}]))
    assert exc.value.key == "analysis.dt" and "travels" in str(exc.value) and "T1" not in str(exc.value)


# --- 2. mesh ------------------------------------------------------------------------------------
def test_tiny_element_length_is_refused_with_the_minimum():
    with pytest.raises(CaseError) as exc:
        case(bridge={"element_length": 0.001})
    assert exc.value.key == "bridge.element_length"
    assert "0.01175" in str(exc.value) and "2000" in str(exc.value)


def test_element_length_over_span_is_refused():
    with pytest.raises(CaseError) as exc:
        case(bridge={"element_length": 50.0})
    assert exc.value.key == "bridge.element_length" and "longer than the longest span" in str(exc.value)


def test_element_length_ignored_warns():
    warned("ignored", bridge={"element_length": 5.0})


def test_span_far_shorter_than_the_others_is_refused():
    d = copy.deepcopy(BASE)
    d["bridge"]["spans"] = [23.5, 0.01]
    with pytest.raises(CaseError) as exc:
        prepare(parse_case(d))
    assert exc.value.key == "bridge.spans"


def test_tiny_rail_element_is_refused():
    with pytest.raises(CaseError) as exc:
        case(track={**TRACK, "rail_element_length": 0.001})
    assert exc.value.key == "track.rail_element_length"


# --- 3. unit slips ------------------------------------------------------------------------------
def test_E_in_gpa_is_refused_naming_the_slip():
    # refused from the closed form before the model is built, naming the key of the slip
    msg = refused("bridge.E", "first frequency", "far below", "bridge.E in Pa", bridge={"E": 40.0})
    assert "40e+09" in msg or "4e+10" in msg


def test_mass_in_tonnes_warns():
    w = warned("f1 =", "above", "t/m", bridge={"mass": 21.08}, analysis={"dt": 0.0005})
    assert any("bridge.mass in kg/m" in n for n in w)


def test_support_stiffness_in_mn_is_refused():
    refused("bridge.support_stiffness", "f1 =", "support_stiffness in N/m", bridge={"support_stiffness": 2000.0})


def test_overdamped_bridge_is_refused_and_heavy_damping_warns():
    refused("bridge.damping", "overdamped", bridge={"damping": {"alpha": 235.0, "beta": 0.0}})
    warned("damping ratio", "per cent", bridge={"damping": {"ratio": 0.5}})


def test_ratio_of_one_or_more_is_refused_with_the_fraction():
    with pytest.raises(CaseError) as exc:
        case(bridge={"damping": {"ratio": 1.5}})
    assert exc.value.key == "bridge.damping.ratio" and "0.015" in str(exc.value) and "<= 0.999" in str(exc.value)


def test_lm71_deflection_warns_when_far_too_soft():
    # EI / 50: f1 stays above 0.1 Hz (0.38 Hz) and the deflection is L/20
    warned("LM71", bridge={"E": 40e9 / 50})


def test_lm71_deflection_over_a_tenth_of_the_span_is_refused():
    refused("bridge", "LM71", "tenth", bridge={"E": 40e9 / 200, "mass": 21080.0 / 1000})


# --- 4. speeds ----------------------------------------------------------------------------------
def err(key, msg):
    return CaseError(msg, key=key)


@pytest.mark.parametrize("text, words", [
    ("inf", ["finite"]), ("nan", ["finite"]), ("1e400", ["finite"]), ("-5", ["> 0"]), ("0", ["> 0"]),
    ("100000", ["100000 km/h", "1000"]), ("140:300:0", ["step"]), ("300:140:5", ["below start"]),
    ("140:300:1e-9", ["speeds", "step"]), ("140:inf:5", ["finite"]), ("fast", ["'fast'"]),
])
def test_bad_speeds_are_refused(text, words):
    with pytest.raises(CaseError) as exc:
        parse_speeds(text, err, "--speeds-kmh")
    for w in words:
        assert w in str(exc.value), str(exc.value)


def test_speed_list_with_inf_names_the_key():
    d = copy.deepcopy(BASE)
    d["analysis"]["speeds_kmh"] = [float("inf")]
    with pytest.raises(CaseError) as exc:
        parse_case(d)
    assert exc.value.key.startswith("analysis.speeds_kmh")


def test_many_speeds_need_force(monkeypatch):
    monkeypatch.delenv("RAILBRIDGE_FORCE", raising=False)
    with pytest.raises(CaseError, match="--force"):
        parse_speeds("140:300:0.01", err)
    monkeypatch.setenv("RAILBRIDGE_FORCE", "1")
    assert len(parse_speeds("140:300:0.01", err)) == 16001


def test_speed_above_record_warns():
    warned("record", analysis={"speeds_kmh": [700.0], "dt": 0.0005})


def test_speed_above_limit_is_refused_in_python_cases():
    c = case().with_speeds([2000.0])
    with pytest.raises(CaseError) as exc:
        prepare(c)
    assert exc.value.key.startswith("analysis.speeds_kmh")


# --- 5. train files -----------------------------------------------------------------------------
def test_coincident_axles_are_refused():
    with pytest.raises(CaseError) as exc:
        train_from_dict({"name": "t", "axles": [{"x": 0.0, "load": 1e5}, {"x": 0.0, "load": 1e5}]})
    assert exc.value.key == "axles[1].x" and "same position" in str(exc.value)


def test_close_axles_in_groups_are_refused():
    data = {"name": "t", "axles": [{"x": 0.0, "load": 1e5}],
            "groups": [{"x0": 3.0, "offsets": [0.0, 0.3], "load": 1e5}]}
    with pytest.raises(CaseError) as exc:
        train_from_dict(data)
    assert "0.3 m apart" in str(exc.value) and exc.value.key.startswith("groups[0]")


def test_non_positive_axle_load_is_refused():
    with pytest.raises(CaseError) as exc:
        train_from_dict({"name": "t", "axles": [{"x": 0.0, "load": -1e5}]})
    assert exc.value.key == "axles[0].load"


# --- 6. resources -------------------------------------------------------------------------------
def test_huge_free_vibration_needs_force(monkeypatch):
    monkeypatch.delenv("RAILBRIDGE_FORCE", raising=False)
    refused("analysis.free_vibration", "--force", "RAILBRIDGE_FORCE", analysis={"free_vibration": 1e6})


def test_histories_beyond_memory_are_refused(monkeypatch):
    from railbridge import resource_guards

    monkeypatch.delenv("RAILBRIDGE_FORCE", raising=False)
    monkeypatch.setattr(resource_guards, "available_memory", lambda: 1 << 20)  # 1 MiB
    refused("analysis.dt", "GiB", "--force", analysis={"speeds_kmh": [140.0, 200.0]})


def test_force_lifts_the_resource_limits(monkeypatch):
    from railbridge import resource_guards

    monkeypatch.setattr(resource_guards, "available_memory", lambda: 1 << 20)
    assert prepare(case(), force=True).warnings == ()
    monkeypatch.setenv("RAILBRIDGE_FORCE", "1")
    assert prepare(case()).warnings == ()


def test_model_size_is_refused_before_building(monkeypatch):
    monkeypatch.delenv("RAILBRIDGE_FORCE", raising=False)
    refused("track.approach_length", "DOFs", "--force", track={**TRACK, "approach_length": 1e5})


# --- 7. buildability ----------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["II", "III"])
def test_discrete_track_without_approach_is_refused(model):
    with pytest.raises(CaseError) as exc:
        case(track={"model": model, "approach_length": 0.0})
    assert exc.value.key == "track.approach_length" and "sleeper" in str(exc.value)


def test_model_I_without_approach_builds():
    assert prepare(case(track={"model": "I", "approach_length": 0.0})).structure.n_dof > 0


def test_rail_element_longer_than_sleeper_bay_warns():
    warned("no effect", track={**TRACK, "rail_element_length": 1.5})


def test_cutoff_below_f1_warns():
    warned("cut-off", "below f1", analysis={"cutoff_frequency": 0.001})


# --- 8. typos -----------------------------------------------------------------------------------
def test_did_you_mean():
    assert did_you_mean("spanz", ["spans", "E", "I"]) == " — did you mean 'spans'?"
    assert did_you_mean("zzz", ["spans"]) == ""


def test_case_key_typo_suggests():
    d = copy.deepcopy(BASE)
    d["bridge"]["spanz"] = d["bridge"].pop("spans")
    with pytest.raises(CaseError, match="unknown key 'spanz' — did you mean 'spans'"):
        parse_case(d)


def test_case_value_typo_suggests():
    with pytest.raises(CaseError, match="did you mean 'newmark'"):
        case(analysis={"integrator": "newmak"})


def test_train_key_typo_suggests():
    with pytest.raises(CaseError, match="did you mean 'load'"):
        train_from_dict({"name": "t", "axles": [{"x": 0.0, "lod": 1e5}]})


def test_study_key_typo_suggests():
    study = {"title": "s", "case": copy.deepcopy(BASE), "axis": [{"name": "E", "key": "bridge.E", "values": [40e9]}],
             "refien": {"tolerance_kmh": 0.5}}
    with pytest.raises(CaseError, match="did you mean 'refine'"):
        parse_study(study)
