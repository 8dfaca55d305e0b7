"""The solution methods as peers behind one contract (railbridge.solvers): the registry, the
scope of each method, histories and maxima giving the same rows, "auto" resolved once, and
every method through sweep, study, resume and report alike."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from conftest import example_text
from railbridge.cli import main
from railbridge.errors import CaseError, NotImplementedFeatureError
from railbridge.io.case_file import parse_case
from railbridge.io.results import read_envelope_csv, read_json
from railbridge.io.study_file import parse_study
from railbridge.post.envelopes import ENVELOPE_COLUMNS, run_maxima
from railbridge.solve import maxima, prepare, run_many
from railbridge.solvers import SOLVERS, get_solver, resolve
from railbridge.study import run_study

import tomllib


def call(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


def _case(solver="auto", **analysis):
    data = tomllib.loads(example_text())
    data["analysis"]["solver"] = solver
    data["analysis"].update(analysis)
    return parse_case(data)


def test_registry_names_every_method_once():
    assert list(SOLVERS) == ["fe", "modal", "der", "lir"]
    assert all(s.name == n for n, s in SOLVERS.items())
    assert SOLVERS["fe"].histories and SOLVERS["modal"].histories
    assert not SOLVERS["der"].histories and not SOLVERS["lir"].histories
    with pytest.raises(CaseError, match="unknown solver 'rk4'.*'modal'"):
        get_solver("rk4")


def test_auto_is_resolved_once_by_purpose():
    """"auto" is the time integration for a run (old cases, old results) and the first exact
    method that covers the case for the design check."""
    case = _case()
    assert resolve(case) == "fe" and resolve(case, purpose="check") == "modal"
    with_track = parse_case({**tomllib.loads(example_text()), "track": {"model": "III"}})
    assert resolve(with_track, purpose="check") == "fe"
    assert prepare(case).solver == "fe"
    assert resolve(_case("lir"), purpose="check") == "lir"  # a method named in the file is kept


def test_scope_is_checked_when_the_case_is_read():
    """Every named method's scope is asked by the case reader: a two-span deck is refused for
    DER at load time, naming the key (before anything is computed)."""
    data = tomllib.loads(example_text())
    data["bridge"]["spans"] = [23.5, 23.5]
    data["analysis"]["solver"] = "der"
    with pytest.raises(CaseError, match="analysis.solver.*single-mode estimate for one simply supported span"):
        parse_case(data)
    data["analysis"]["solver"] = "modal"
    parse_case(data)  # the modal recursion covers continuous decks


@pytest.mark.parametrize("solver", ["fe", "modal"])
def test_maxima_equal_the_rows_of_the_histories(solver):
    """A method's maxima (no histories kept) are the envelope rows of its runs, bit for bit."""
    case = _case(solver)
    speeds = [250.0, 255.0, 260.0]
    p = prepare(case)
    rows = [run_maxima(r) for r in run_many(case, speeds, p)]
    got = maxima(case, speeds, p)
    assert [m.speed_kmh for m in got] == speeds
    for m, r in zip(got, rows):
        assert list(m.rows) == r and m.grid is None


def test_single_mode_methods_have_no_histories():
    case = _case("der")
    p = prepare(case)
    assert p.critical_dt == np.inf and p.integrator.name == "der"
    with pytest.raises(NotImplementedFeatureError, match="no histories"):
        run_many(case, [250.0], p)
    (m,) = maxima(case, [260.0], p)
    assert tuple(m.rows[0]) == ENVELOPE_COLUMNS and np.isnan(m.rows[0]["t_max_acceleration_s"])


def test_der_sweep_resumes_from_its_records(tmp_path):
    """DER through the common writer: records without histories, a resumed sweep reuses them
    (nothing recomputed) and writes the same envelope."""
    p = tmp_path / "der.toml"
    p.write_text(example_text().replace("[analysis]\n", '[analysis]\nsolver = "der"\n'), encoding="utf-8")
    out = tmp_path / "out"
    assert call("sweep", p, "--out", out, "--no-plots")[0] == 0
    first = (out / "envelope.csv").read_bytes()
    speeds = read_json(out / "speeds.json")["speeds"]
    assert len(speeds) == 33 and all(s["histories"] is False for s in speeds)
    rc, printed, _ = call("sweep", p, "--out", out, "--no-plots")
    assert rc == 0 and "resuming: 33 of 33 speed(s)" in printed
    assert (out / "envelope.csv").read_bytes() == first and not (out / "histories.nc").exists()
    rc, printed, err = call("plot", out)
    assert rc == 0, err
    assert (out / "figures" / "envelope_midspan.png").is_file()
    rc, _, err = call("compare", out, out, "--out", tmp_path / "c.png")
    assert rc == 2 and "no histories" in err and "single-mode estimate" in err and "Traceback" not in err


def test_a_study_over_every_solver_runs_and_reports(tmp_path):
    """Issue 21's acceptance: a study whose axis is analysis.solver over fe, modal, der and
    lir runs every case (the single-mode ones without histories) and reports."""
    case = tomllib.loads(example_text())
    del case["analysis"]["speeds_kmh"]  # the study's
    data = {"title": "every solver", "speeds_kmh": {"start": 250, "stop": 270, "step": 10},
            "refine": {"tolerance_kmh": 2.5},
            "axis": [{"name": "solver", "key": "analysis.solver", "values": ["fe", "modal", "der", "lir"]}],
            "case": case}
    study = parse_study(data, source="every.toml")
    out = tmp_path / "study"
    outcome = run_study(study, out)
    assert not outcome.failed and len(outcome.ran) == 4
    peaks = {}
    for sc in study.cases:
        d = out / "cases" / sc.id
        env = read_envelope_csv(d / "envelope.csv")
        peaks[sc.labels["solver"]] = float(env.of_point("midspan")["max_acceleration_ms2"].max())
        assert (d / "histories.nc").exists() == (sc.labels["solver"] in ("fe", "modal"))
    # fe and modal solve one model (dt = 1 ms: within 1 %); DER's resonant estimate is within
    # the single-mode method's accuracy of them (tests/test_single_mode.py: ~4 %)
    assert peaks["modal"] == pytest.approx(peaks["fe"], rel=0.01)
    assert peaks["der"] == pytest.approx(peaks["modal"], rel=0.06)
    rc, printed, err = call("report", out)
    assert rc == 0, err
    html = (out / "report.html").read_text(encoding="utf-8")
    assert all(s in html for s in ("fe", "modal", "der", "lir"))
    assert json.loads((out / "study.json").read_text())["complete"] is True


def test_check_by_a_single_mode_estimate_does_not_take_its_deflections(tmp_path):
    """DER in `railbridge check`: the acceleration row is its estimate and says so; the
    deflection's dynamic factor (6.4.6.5), which needs the total deflection that DER does not
    give, is "not checked" rather than a non-conservative number."""
    from railbridge.checks.design import design_check
    from railbridge.checks.rows import find_row

    data = tomllib.loads(example_text())
    data["analysis"]["solver"] = "der"
    data["design"] = {"line_speed_kmh": 250.0, "trains": ["ICE2"], "dynamic_analysis": "always", "refine_kmh": False}
    r = design_check(parse_case(data))
    acc = find_row(r["checks"], "deck-acceleration")
    dyn = find_row(r["checks"], "dynamic-factor")
    assert "single-mode estimate" in acc["governing"] and acc["value"] > 1.0
    assert dyn["status"] == "not checked" and "single-mode estimate" in dyn["note"]
    assert r["runs"][0]["solver"].startswith("der (single-mode estimate")


def test_keys_the_named_method_does_not_read_are_reported(caplog):
    """Issue 23 item 7: `solver = "modal"` in a file that still names an integrator (and its
    parameters) says they are ignored, instead of silently dropping them; `modes` with the
    time integration stays a refusal (it would change nothing)."""
    import logging

    data = tomllib.loads(example_text())
    data["analysis"].update(solver="modal", integrator="hht-alpha", alpha=-0.1)
    with caplog.at_level(logging.WARNING, logger="railbridge.io.case_file"):
        parse_case(data, source="m.toml")
    assert "m.toml: [analysis] integrator, alpha not read by solver = 'modal' (ignored)" in caplog.text
    data = tomllib.loads(example_text())
    data["analysis"].update(solver="fe", modes=5)
    with pytest.raises(CaseError, match="analysis.modes.*read by the modal solver only"):
        parse_case(data)


def test_a_method_says_whether_a_callers_bare_deck_is_its_model():
    """The design check builds the bare deck once and hands it to the trains' set-ups where
    the method would build that same model (contract item 13): the modal recursion on the
    case's own bridge without a track; never the time integration (it builds its own, with
    the track), nor for another bridge or a case with a track."""
    import dataclasses

    from railbridge.fe.structure import build_structure

    case = _case("modal")
    deck = build_structure(case.bridge, None, cutoff_hz=case.analysis.cutoff_frequency)
    assert get_solver("modal").reuses_model(case, deck)
    assert not get_solver("fe").reuses_model(case, deck)
    other = dataclasses.replace(case, bridge=dataclasses.replace(case.bridge, mass=1.1 * case.bridge.mass))
    assert not get_solver("modal").reuses_model(other, deck)
    from importlib import resources

    text = (resources.files("railbridge") / "examples" / "reference-viaduct-track.toml").read_text(encoding="utf-8")
    track = parse_case(tomllib.loads(text))
    assert track.track is not None
    assert not get_solver("modal").reuses_model(track, deck)
