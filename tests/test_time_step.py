"""The automatic time step (``[analysis] dt = "auto"``, railbridge.model.time_step): the rule,
its resolution by each method when a run is prepared, and the convergence it buys (issue 22
item 6: deck accelerations within 0.5 % of the converged value, "fe" and "modal" checks of
one deck within 1 %).  The full study is benchmarks/timestep_study.py."""

from __future__ import annotations

import dataclasses

import pytest
import tomllib

from conftest import example_text
from railbridge import library
from railbridge.errors import CaseError
from railbridge.io.case_file import parse_case
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RatioDamping
from railbridge.model.case import Case
from railbridge.model.time_step import FE_STEPS_PER_CUTOFF, MODAL_STEPS_PER_CUTOFF, auto_time_step
from railbridge.solve import maxima, prepare


def test_rule_halves_1_ms_until_the_cut_off_has_its_steps():
    assert auto_time_step(30.0) == 5e-4 and auto_time_step(25.0) == 1e-3  # 40 steps a period at 25 Hz exactly
    assert auto_time_step(84.8) == 2.5e-4 and auto_time_step(200.0) == 1.25e-4
    assert auto_time_step(30.0, MODAL_STEPS_PER_CUTOFF) == 1e-3 and auto_time_step(101.0, MODAL_STEPS_PER_CUTOFF) == 5e-4
    for fc in (30.0, 48.7, 84.8, 150.0):
        dt = auto_time_step(fc)
        assert FE_STEPS_PER_CUTOFF <= 1 / (dt * fc) < 2 * FE_STEPS_PER_CUTOFF or dt == 1e-3
    with pytest.raises(ValueError, match="cut-off"):
        auto_time_step(0.0)


def _data(dt="absent"):
    data = tomllib.loads(example_text())
    if dt == "absent":
        del data["analysis"]["dt"]
    else:
        data["analysis"]["dt"] = dt
    return data


def test_case_file_takes_auto_or_no_dt_and_refuses_other_words():
    assert parse_case(_data()).analysis.dt is None
    assert parse_case(_data("auto")).analysis.dt is None
    assert parse_case(_data(0.002)).analysis.dt == 0.002
    with pytest.raises(CaseError, match="analysis.dt.*\"auto\".*'fine'"):
        parse_case(_data("fine"))


def test_each_method_resolves_its_own_step_when_prepared():
    """The reference viaduct (cut-off 30 Hz): 0.5 ms for the time integration, 1 ms for the
    modal recursion; the prepared case carries it, a given dt is kept."""
    case = parse_case(_data())
    fe = prepare(case)
    modal = prepare(dataclasses.replace(case, analysis=dataclasses.replace(case.analysis, solver="modal")))
    assert fe.case.analysis.dt == 5e-4 and modal.case.analysis.dt == 1e-3
    assert prepare(parse_case(_data(0.001))).case.analysis.dt == 0.001


def test_a_coarse_given_step_is_warned_about():
    """1 ms on a 10 m span whose cut-off is 85 Hz: 11.8 steps a period, warned with the
    automatic step as the remedy (the study: the FE peak deck acceleration then 0.85 % off)."""
    case = _stiff(1e-3, "fe")
    notes = prepare(case).warnings
    assert any("steps per period of the 84.8 Hz acceleration cut-off" in n and "0.00025 s" in n for n in notes)
    assert not any("acceleration cut-off" in n for n in prepare(_stiff(None, "fe")).warnings)


def _stiff(dt, solver, speeds=(396.0, 398.0, 400.0)):
    bridge = Bridge(spans=(10.0,), E=36e9, I=0.12, mass=12000.0, damping=RatioDamping(0.0175, None))
    outs = tuple(OutputPoint(f"x{k}", 10.0 * k / 8) for k in range(1, 8))
    return Case("stiff 10 m", bridge, library.get_train("HSLM-A4"),
                Analysis("newmark", {}, dt, speeds, 0.5, None, solver, internal_forces=False), outs)


def _peak(case) -> float:
    return max(r["max_acceleration_ms2"] for m in maxima(case, case.analysis.speeds_kmh) for r in m.rows)


def test_automatic_step_converges_the_deck_acceleration():
    """On the stiff 10 m span near its HSLM-A4 resonance the automatic FE step (0.25 ms) is
    within 0.5 % of dt = 1/16 ms (measured 0.055 %), where 1 ms was 0.85 % off; the automatic
    modal step (1 ms) within 0.5 % too; and the two methods within 1 % of each other."""
    fine = _peak(_stiff(6.25e-5, "fe"))
    auto_fe, auto_modal = _peak(_stiff(None, "fe")), _peak(_stiff(None, "modal"))
    assert abs(auto_fe / fine - 1) < 0.005
    assert abs(_peak(_stiff(1e-3, "fe")) / fine - 1) > 0.005  # what the rule is for
    assert abs(auto_modal / fine - 1) < 0.005
    assert auto_modal == pytest.approx(auto_fe, rel=0.01)
