"""``railbridge sweep`` resumes: speeds finished before in the output folder with the same
settings are reused, and the result is bit for bit that of an uninterrupted sweep.

What is counted is what is integrated: ``railbridge.sweep.run_many`` (the one call through
which a sweep integrates, in this process) is wrapped and the speeds it receives recorded;
with worker processes, the results delivered to the writer (every integrated speed is).
Equality is exact throughout: ``envelope.csv`` byte for byte, every array of
``histories.nc`` with ``assert_array_equal`` (NaN padding in the same places).

The case is the bundled viaduct with 0.2 s of free vibration (a passage is about 7000 steps
of 34 DOFs), over 20 speeds: lockstep batches of 16 + 4.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import json
import shutil
from dataclasses import replace

import numpy as np
import pytest

from conftest import example_text
from railbridge.cli import main
from railbridge.io.case_file import load_case
from railbridge.io.case_digest import settings_digest
from railbridge.io.results import read_histories, read_json
from railbridge.io.sweep_files import SweepWriter
from railbridge.io.sweep_records import records_in
from railbridge.solve import prepare, run_many
from railbridge.sweep import pending_batches

# the module (the package's `sweep` attribute is the function)
SWEEP = importlib.import_module("railbridge.sweep")

SPEEDS = "200:247.5:2.5"  # 20 speeds: batches [200 .. 237.5] and [240 .. 247.5]
ALL = [200 + 2.5 * i for i in range(20)]


def call(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def case_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("case")
    text = example_text().replace("free_vibration = 1.0", "free_vibration = 0.2")
    assert "free_vibration = 0.2" in text
    p = d / "viaduct.toml"
    p.write_text(text, encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def vehicle_file(case_file):
    text = case_file.read_text(encoding="utf-8").replace('model = "moving-loads"', 'model = "sprung-mass"')
    p = case_file.with_name("vehicles.toml")
    p.write_text(text, encoding="utf-8")
    return p


def sweep_into(case_file, out, speeds=SPEEDS, *extra):
    rc, stdout, err = call("sweep", case_file, "--speeds-kmh", speeds, "--out", out, "--no-plots", *extra)
    assert rc == 0, err
    return stdout


@pytest.fixture(scope="module")
def reference(case_file, tmp_path_factory):
    """An uninterrupted sweep of the 20 speeds."""
    out = tmp_path_factory.mktemp("ref") / "out"
    sweep_into(case_file, out)
    return out


@pytest.fixture
def integrated(monkeypatch):
    """The speeds integrated in this process, in the batches they were integrated in."""
    batches = []

    def counting(case, speeds, prepared=None):
        batches.append(tuple(speeds))
        return run_many(case, speeds, prepared)

    monkeypatch.setattr(SWEEP, "run_many", counting)
    return batches


def interrupt_after(monkeypatch, n):
    """Ctrl-C right after the ``n``-th speed was written."""
    add, seen = SweepWriter.add, []

    def add_then_interrupt(self, run):
        add(self, run)
        seen.append(run.speed_kmh)
        if len(seen) == n:
            raise KeyboardInterrupt

    monkeypatch.setattr(SweepWriter, "add", add_then_interrupt)


def finished_in(out) -> list[float]:
    """The speeds whose records an interrupted sweep left in ``out/runs``."""
    return sorted(float(r["speed_kmh"]) for _, r in records_in(out / "runs"))


def assert_same_results(a, b):
    """Byte-identical envelope.csv; histories.nc with the same arrays, exactly."""
    assert (a / "envelope.csv").read_bytes() == (b / "envelope.csv").read_bytes()
    da, db = read_histories(a / "histories.nc"), read_histories(b / "histories.nc")
    assert sorted(da.variables) == sorted(db.variables)
    for k in da.variables:
        assert da[k].dims == db[k].dims, k
        np.testing.assert_array_equal(da[k].values, db[k].values, err_msg=k)
    assert da.attrs == db.attrs
    assert not (a / "runs").exists()
    assert read_json(a / "summary.json")["complete"] is True


# --- which batches are integrated ---------------------------------------------------------


def test_pending_batches_are_the_missing_speeds(case_file):
    p = prepare(load_case(case_file).with_speeds(ALL))
    assert pending_batches(p, ALL) == [tuple(ALL[:16]), tuple(ALL[16:])]
    assert pending_batches(p, ALL, done=ALL[:18]) == [tuple(ALL[18:])]
    assert pending_batches(p, ALL, done=ALL[:5]) == [tuple(ALL[5:])]
    assert pending_batches(p, ALL, done=ALL) == []
    assert pending_batches(p, ALL, done=ALL[:16] + ALL[17:]) == [(ALL[16],)]


def test_digest_ignores_speeds_and_title_not_settings(case_file):
    case = load_case(case_file)
    d = settings_digest(case)
    assert settings_digest(case.with_speeds([100.0, 120.0])) == d
    assert settings_digest(replace(case, title="another title")) == d
    assert settings_digest(replace(case, analysis=replace(case.analysis, dt=0.002))) != d
    out = replace(case.outputs[0], x=case.outputs[0].x + 1e-12)
    assert settings_digest(replace(case, outputs=(out,))) != d


# --- interrupted, then resumed -------------------------------------------------------------


@pytest.mark.parametrize("n_done, batches_run", [(18, [ALL[18:]]), (5, [ALL[5:]])],
                         ids=["in-2nd-batch", "in-1st-batch"])
def test_interrupted_sweep_resumes_bit_identical(case_file, reference, tmp_path, monkeypatch, n_done, batches_run):
    out = tmp_path / "out"
    with monkeypatch.context() as m:
        interrupt_after(m, n_done)
        rc, _, err = call("sweep", case_file, "--speeds-kmh", SPEEDS, "--out", out, "--no-plots")
    assert rc == 130
    assert f"interrupted: {n_done} finished speed(s) kept in {out}; run the same command to resume" in err
    assert finished_in(out) == ALL[:n_done]  # written on Ctrl-C, all of them

    batches = []

    def counting(case, speeds, prepared=None):
        batches.append(list(speeds))
        return run_many(case, speeds, prepared)

    monkeypatch.setattr(SWEEP, "run_many", counting)
    stdout = sweep_into(case_file, out)
    # only the missing speeds are integrated, with other batch companions than in the
    # uninterrupted sweep: the results are the same bits (each lane is computed on its own)
    assert batches == batches_run
    n_run = sum(map(len, batches_run))
    assert n_run == 20 - n_done
    assert f"resuming: {n_done} of 20 speed(s) finished before in {out}, {n_run} to run\n" in stdout
    assert_same_results(out, reference)
    summary = read_json(out / "summary.json")
    assert summary["timing"]["reused_speeds"] == 20 - n_run
    assert summary["governing"] == read_json(reference / "summary.json")["governing"]


def test_finished_sweep_rerun_integrates_nothing(case_file, reference, tmp_path, integrated):
    out = tmp_path / "out"
    shutil.copytree(reference, out)
    stdout = sweep_into(case_file, out)
    assert integrated == []
    assert f"resuming: 20 of 20 speed(s) finished before in {out}, 0 to run" in stdout
    assert_same_results(out, reference)
    assert (out / "speeds.json").exists()  # ... so it can be resumed again
    assert read_json(out / "summary.json")["timing"]["steps"] == 0


def test_extended_speed_list_reuses_speeds_in_common(case_file, tmp_path, monkeypatch):
    # a finished 20-speed sweep extended by 4 speeds at the top: only the 4 new speeds are
    # integrated; equal to a sweep of the 24 speeds
    ext, reference = tmp_path / "ext", tmp_path / "ref24"
    sweep_into(case_file, reference, "200:257.5:2.5")
    sweep_into(case_file, ext)
    batches = []
    monkeypatch.setattr(SWEEP, "run_many", lambda c, s, p=None: batches.append(list(s)) or run_many(c, s, p))
    stdout = sweep_into(case_file, ext, "200:257.5:2.5")
    assert batches == [[200 + 2.5 * i for i in range(20, 24)]]
    assert "resuming: 20 of 24 speed(s) finished before" in stdout
    assert_same_results(ext, reference)


def test_speeds_reused_from_other_batches_are_bit_identical(case_file, reference, tmp_path, integrated):
    # the list shifted by one speed at the bottom: only 197.5 km/h is integrated, and every
    # batch of a fresh sweep of the new list has other companions than the reused speeds had
    # -- bit for bit equal because the lockstep kernels compute each lane alone
    out = tmp_path / "out"
    shutil.copytree(reference, out)
    sweep_into(case_file, out, "197.5:247.5:2.5")
    assert integrated == [(197.5,)]
    fresh = tmp_path / "fresh"
    sweep_into(case_file, fresh, "197.5:247.5:2.5")
    assert_same_results(out, fresh)


def test_other_settings_discard_earlier_results(case_file, reference, tmp_path, integrated):
    out = tmp_path / "out"
    shutil.copytree(reference, out)
    changed = tmp_path / "changed.toml"
    changed.write_text(case_file.read_text(encoding="utf-8").replace("free_vibration = 0.2", "free_vibration = 0.25"))
    stdout = sweep_into(changed, out)
    assert "20 speed(s) in" in stdout and "other settings: discarded" in stdout
    assert "resuming" not in stdout
    assert sum(map(len, integrated)) == 20
    # 0.05 s more of free vibration: 50 more steps at every speed
    n_new = read_histories(out / "histories.nc")["n_steps"].values
    np.testing.assert_array_equal(n_new, read_histories(reference / "histories.nc")["n_steps"].values + 50)


def test_resume_with_worker_processes(case_file, reference, tmp_path, monkeypatch):
    out = tmp_path / "out"
    with monkeypatch.context() as m:
        interrupt_after(m, 18)
        assert call("sweep", case_file, "--speeds-kmh", SPEEDS, "--out", out, "--no-plots")[0] == 130
    delivered = []
    add = SweepWriter.add
    monkeypatch.setattr(SweepWriter, "add", lambda self, run: delivered.append(run.speed_kmh) or add(self, run))
    stdout = sweep_into(case_file, out, SPEEDS, "--workers", "2")
    assert "on 2 local processes" in stdout
    assert sorted(delivered) == ALL[18:]  # the workers integrated the missing speeds only
    assert_same_results(out, reference)


# --- sprung-mass vehicles: the vehicle summaries are reused exactly ----------------------------


def test_vehicle_sweep_resumes_with_identical_vehicle_summaries(vehicle_file, tmp_path, monkeypatch, integrated):
    speeds = "250:260:5"
    ref, out = tmp_path / "ref", tmp_path / "out"
    sweep_into(vehicle_file, ref, speeds)
    with monkeypatch.context() as m:
        interrupt_after(m, 2)
        assert call("sweep", vehicle_file, "--speeds-kmh", speeds, "--out", out, "--no-plots")[0] == 130
    integrated.clear()
    sweep_into(vehicle_file, out, speeds)
    assert integrated == [(260.0,)]  # vehicle runs are integrated one speed at a time
    assert_same_results(out, ref)
    a, b = read_json(out / "summary.json"), read_json(ref / "summary.json")
    assert a["vehicle_runs"] == b["vehicle_runs"]
    assert a["vehicles_governing"] == b["vehicles_governing"]
    # separations and kink events (flights at the deck ends without track) round-trip too
    assert any(r["separations"] or any(k["n_flights"] for k in r["kink_events"]) for r in a["vehicle_runs"])


def test_one_speed_vehicle_run_keeps_its_vehicle_histories(vehicle_file, tmp_path, integrated):
    out = tmp_path / "out"
    assert call("run", vehicle_file, "--speed-kmh", 255, "--out", out, "--no-plots")[0] == 0
    first = read_histories(out / "histories.nc")
    assert "contact_force" in first
    integrated.clear()
    assert call("run", vehicle_file, "--speed-kmh", 255, "--out", out, "--no-plots")[0] == 0
    assert integrated == []
    again = read_histories(out / "histories.nc")
    for k in first.variables:
        np.testing.assert_array_equal(again[k].values, first[k].values, err_msg=k)
    # a speed cut out of a sweep's histories.nc lacks the per-axle histories: run again
    sweep = tmp_path / "sweep"
    sweep_into(vehicle_file, sweep, "250:255:5")
    integrated.clear()
    assert call("run", vehicle_file, "--speed-kmh", 255, "--out", sweep, "--no-plots")[0] == 0
    assert integrated == [(255.0,)]
    assert "contact_force" in read_histories(sweep / "histories.nc")
    assert json.loads((sweep / "speeds.json").read_text())["speeds"][0]["speed_kmh"] == 255.0
