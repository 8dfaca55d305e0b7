"""Guards of issue 23 items 2 and 3: the right culprit before the step-count guards, silent or
wrong results of braking trains and irregularities, and deflections no bridge has."""

from __future__ import annotations

import copy
import dataclasses
import json
import math

import numpy as np
import pytest

from railbridge import guards, resource_guards
from railbridge.errors import CaseError
from railbridge.io.case_file import parse_case
from railbridge.model.irregularity import CosineIrregularity, PointsIrregularity, RandomIrregularity
from railbridge.solve import prepare, run

BASE = {
    "title": "guards",
    "bridge": {"spans": [23.5], "E": 40e9, "I": 0.4835, "mass": 21080.0, "damping": {"alpha": 0.235, "beta": 3.64e-4}},
    "train": {"name": "ICE2"},
    "analysis": {"dt": 0.001, "speeds_kmh": [250.0], "free_vibration": 0.5},
    "output": [{"name": "midspan", "x": 11.75}],
}
TRACK = {"model": "III", "approach_length": 15.0}


def case(**edits):
    d = copy.deepcopy(BASE)
    for section, values in edits.items():
        if isinstance(values, dict) and isinstance(d.get(section), dict):
            d[section].update(values)
        else:
            d[section] = values
    return parse_case(d)


def refused(key, *words, **edits) -> str:
    with pytest.raises(CaseError) as exc:
        prepare(case(**edits))
    assert exc.value.key == key, (exc.value.key, str(exc.value))
    for w in words:
        assert w in str(exc.value), (w, str(exc.value))
    return str(exc.value)


# --- item 3: the culprit, before the step-count and eigen-solver guards ----------------------------
def test_huge_span_names_the_span_not_dt():
    # 1e7 m: 1.4e8 steps at 250 km/h, which the step-count guard blamed on analysis.dt
    refused("bridge.spans", "in m", "far below", bridge={"spans": [1e7]}, output=[{"name": "m", "x": 5e6}])
    refused("bridge.spans", "not mm", bridge={"spans": [23500.0]}, output=[{"name": "m", "x": 11750.0}])


def test_huge_E_and_mass_name_themselves():
    refused("bridge.E", "far above", "bridge.E in Pa", bridge={"E": 40e30})  # was "use dt <= 5.8e-13 s"
    refused("bridge.mass", "far below", "not g/m", bridge={"mass": 1e300})  # was an ARPACK error


def test_unit_checks_are_not_lifted_by_force():
    with pytest.raises(CaseError) as exc:
        resource_guards.check_resources(case(bridge={"spans": [1e7]}, output=[{"name": "m", "x": 5e6}]), force=True)
    assert exc.value.key == "bridge.spans"


def test_mass_in_tonnes_with_a_coarse_dt_names_the_mass():
    # f1 = 86 Hz (31.6 x 2.72): dt = 5 ms is over T1/4, but the mass is the culprit
    msg = refused("bridge.mass", "86.15 Hz", "t/m", "were f1 right", bridge={"mass": 21.08}, analysis={"dt": 0.005})
    assert "0.00058" in msg  # the dt it would need, as a second remedy
    # with a fine dt a warning, whose dt advice points at f1 first
    w = prepare(case(bridge={"mass": 21.08})).warnings
    assert any("steps per first period" in n and "check f1 first" in n for n in w)


def test_stiff_support_springs_suggest_clamped_and_rigid():
    msg = refused("bridge.support_rotational_stiffness", '"clamped"', bridge={"support_rotational_stiffness": 1e30})
    assert "3.04e+20 times" in msg  # 1e30 / (4 EI / L), EI = 40e9 x 0.4835, L = 23.5 m
    refused("bridge.support_stiffness", '"rigid"', bridge={"support_stiffness": 1e30})
    # stiff but within 1e8 times the span's own stiffness: accepted (f1 within 2e-6 of clamped)
    p = prepare(case(bridge={"support_rotational_stiffness": 1e16}))
    clamped = prepare(case(bridge={"support_rotational_stiffness": "clamped"}))
    assert p.structure.frequencies[0] == pytest.approx(clamped.structure.frequencies[0], rel=1e-5)


def test_huge_point_mass_names_the_point_mass():
    refused("bridge.point_mass", "1e+12 kg", "times the deck", bridge={"point_mass": [{"x": 11.75, "mass": 1e12}]})
    # six times the deck: accepted, but the f1 warning names the point mass, not E, I, mass
    w = prepare(case(bridge={"point_mass": [{"x": 11.75, "mass": 3e6}]})).warnings
    assert any("point mass at x = 11.75 m" in n and "6.06 times" in n for n in w) and not any("bridge.E" in n for n in w)


# --- item 2: braking trains -------------------------------------------------------------------
def braking(speeds, acc=-1.5):
    return case(track=TRACK, analysis={"speeds_kmh": speeds, "train_acceleration": acc})


def test_braking_train_that_stops_before_the_bridge():
    # 15 m of approach: at 20 km/h the train stops within 5.56^2 / 3 = 10.3 m
    (w,) = guards.passage_warnings(braking([20.0, 100.0]))
    assert "at 20 km/h" in w and "10.3 m" in w and "24.1 km/h" in w and "report 0" in w
    assert guards.passage_warnings(braking([100.0])) == [] and guards.passage_warnings(case()) == []
    with pytest.raises(CaseError) as exc:
        guards.passage_warnings(braking([10.0, 20.0]))
    assert exc.value.key == "analysis.train_acceleration" and "never reaches the bridge" in str(exc.value)
    # where results are collected it warns only (nothing may be refused after a run)
    (w,) = guards.passage_warnings(braking([10.0, 20.0]), refuse=False)
    assert "at 10, 20 km/h" in w


def test_braking_sweep_is_flagged_and_records_the_acceleration(tmp_path):
    from railbridge.cli import main

    case_file = tmp_path / "brake.toml"
    text = "\n".join([
                'title = "braking"',
                "[bridge]", "spans = [23.5]", "E = 40e9", "I = 0.4835", "mass = 21080.0",
                "[bridge.damping]", "alpha = 0.235", "beta = 3.64e-4",
                "[train]", 'name = "HSLM-A1"',
                "[track]", 'model = "III"', "approach_length = 15.0",
                "[analysis]", "dt = 0.002", "speeds_kmh = [20.0, 100.0]", "free_vibration = 0.2",
                "train_acceleration = -1.5", "internal_forces = false",
                "[[output]]", 'name = "midspan"', "x = 11.75"])
    case_file.write_text(text + "\n", encoding="utf-8")
    assert main(["sweep", str(case_file), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["analysis"]["train_acceleration_ms2"] == -1.5
    assert any("at 20 km/h the braking train stops before it reaches the bridge" in w for w in s["warnings"])
    # the envelope figure: entry speed, no constant-speed resonances
    from railbridge.io.results import read_envelope_csv
    from railbridge.plot.figures import envelope_figure, speed_axis

    label, note = speed_axis(-1.5)
    assert label.startswith("entry speed") and "not marked" in note
    cols = read_envelope_csv(tmp_path / "out" / "envelope.csv").of_point("midspan")
    fig = envelope_figure(cols, point="midspan", speed_label=label, note=note)
    assert fig.axes[1].get_xlabel() == label
    assert speed_axis(0.0) == ("train speed [km/h]", "")


# --- item 2: irregularities -------------------------------------------------------------------
def _irr(irregularity, speeds=(250.0,), dt=0.001, track=None, model="sprung-mass"):
    c = case(train={"name": "ICE2", "model": model}, analysis={"speeds_kmh": list(speeds), "dt": dt,
                                                               "integrator": "hht-alpha", "alpha": -0.05},
             **({"track": track} if track else {}))
    c = dataclasses.replace(c, irregularity=irregularity)
    p = prepare(c)
    return guards.irregularity_warnings(c, p.structure)


def test_waves_the_time_step_cannot_resolve_are_warned():
    # 1 cm waves at 69 mm a step (250 km/h, 1 ms): 0.14 steps per wave
    (w,) = _irr(CosineIrregularity(wavelength=0.01, amplitude=1e-6, start=10.0, count=5))
    assert "0.01 m" in w and "0.14 time steps" in w and "69.4 mm a step" in w and "dt <= 1.4e-05 s" in w
    assert _irr(CosineIrregularity(wavelength=2.0, amplitude=1e-3, start=10.0)) == []  # 29 steps a wave
    # a random profile's shortest waves, and the remedy of a longer wavelength_min
    (w,) = _irr(RandomIrregularity("german-low", seed=1, wavelength_min=0.5), speeds=(360.0,), track=TRACK)
    assert "0.5 m" in w and "wavelength_min" in w
    # points: twice their closest spacing
    pts = PointsIrregularity(x=[10.0, 10.02, 10.04, 10.06], r=[0.0, 1e-4, 1e-4, 0.0])
    assert pts.shortest_wavelength == pytest.approx(0.04)
    assert any("0.04 m" in n for n in _irr(pts))
    # moving loads ignore the irregularity: nothing said here (prepare says it is ignored)
    assert _irr(CosineIrregularity(wavelength=0.01, amplitude=1e-6, start=10.0), model="moving-loads") == []


def test_fra_class_above_its_speed_is_noted():
    fra6 = RandomIrregularity("fra-6", seed=1)
    assert fra6.speed_class == ("FRA class 6 ('fra-6')", pytest.approx(110 * 1.609344))
    (w,) = _irr(fra6, speeds=(250.0,), track=TRACK)
    assert "FRA class 6 ('fra-6')" in w and "177 km/h" in w and "49 CFR" in w
    assert _irr(fra6, speeds=(160.0,), track=TRACK) == []
    (w,) = _irr(RandomIrregularity("fra-1", seed=1), speeds=(160.0,), track=TRACK)
    assert "class 1" in w and "24 km/h" in w
    assert RandomIrregularity("german-low", seed=1).speed_class is None


def test_default_random_profile_on_the_bundled_approach_gives_no_warning():
    """The "wavelength_max is not shorter than the random profile" warning fired on every
    bundled approach (issue 23): the default German profile on 15 m approaches at 300 km/h
    now says nothing, while its tapers on a bare deck (inside the results window) are named."""
    assert _irr(RandomIrregularity("german-low", seed=3), speeds=(300.0,), track=TRACK) == []
    (w,) = _irr(RandomIrregularity("german-low", seed=3), speeds=(300.0,))
    assert "tapered" in w and "[0, 23.5]" in w
    (w,) = _irr(CosineIrregularity(wavelength=2.0, amplitude=1e-3, start=100.0))
    assert "outside the running line" in w


# --- item 1: deflections over a tenth of the span ----------------------------------------------
def test_deflection_over_a_tenth_of_the_span_is_flagged():
    c = case(bridge={"spans": [20.0, 30.0]}, output=[{"name": "a", "x": 10.0}, {"name": "b", "x": 35.0}])
    rows = [{"point": "a", "x_m": 10.0, "speed_kmh": 200.0, "max_displacement_m": 2.5},  # > 20 / 10
            {"point": "b", "x_m": 35.0, "speed_kmh": 200.0, "max_displacement_m": 2.5},  # < 30 / 10
            {"point": "a", "x_m": 10.0, "speed_kmh": 250.0, "max_displacement_m": 3.0}]
    (w,) = guards.deflection_warnings(c, rows)
    assert "a: 3 m at 250 km/h (span 20 m)" in w and "b:" not in w and "not usable" in w
    assert guards.deflection_warnings(c, rows[1:2]) == []


def test_sweep_writer_flags_the_deflection(tmp_path):
    """Where a run's results are collected (io/sweep_files.SweepWriter): summary.json's
    "warnings" and the log (the terminal) carry the flag; the results stay written."""
    from railbridge.io.sweep_files import SweepWriter

    c = case()
    p = prepare(c)
    r = run(c, 250.0, p)
    huge = dataclasses.replace(r, displacement=r.displacement * 100.0)  # 5.6 m: as a 100 x load slip
    w = SweepWriter(tmp_path / "out", p)
    w.add(huge)
    w.finish(0.0, 0.0)
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert any("exceeds a tenth of the span" in n and "midspan" in n for n in s["warnings"])
    assert s["governing"]["midspan"]["max_displacement_m"] == pytest.approx(100 * np.abs(r.displacement).max())
    # a normal run: no flag
    w = SweepWriter(tmp_path / "ok", p)
    w.add(r)
    w.finish(0.0, 0.0)
    assert json.loads((tmp_path / "ok" / "summary.json").read_text())["warnings"] == []
    assert math.isclose(json.loads((tmp_path / "ok" / "summary.json").read_text())["analysis"]["train_acceleration_ms2"], 0.0)


# --- called by prepare ------------------------------------------------------------------------------

def test_prepare_reports_train_warnings():
    c = case(train={"name": "Eurostar", "model": "multibody"}, analysis={"integrator": "hht-alpha", "alpha": -0.05})
    assert any("EC1, EC1'" in n for n in prepare(c).warnings)


def test_prepare_refuses_a_train_that_never_reaches_the_bridge():
    with pytest.raises(CaseError) as exc:
        prepare(braking([10.0, 20.0]))
    assert exc.value.key == "analysis.train_acceleration"


def test_prepare_reports_irregularity_warnings():
    c = case(train={"name": "ICE2", "model": "sprung-mass"}, analysis={"integrator": "hht-alpha", "alpha": -0.05})
    c = dataclasses.replace(c, irregularity=CosineIrregularity(wavelength=0.01, amplitude=1e-6, start=10.0))
    assert any("time steps" in n for n in prepare(c).warnings)
