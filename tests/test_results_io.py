"""Result files: atomic writes, envelope CSV and histories netCDF round trips, and a sweep
interrupted part-way that keeps what it finished.

Round trips are exact: the CSV writes ``repr`` of every float and netCDF stores float64.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from conftest import example_text
from railbridge.io.case_file import load_case
from railbridge.io.results import (
    atomic_path,
    histories_dataset,
    read_envelope_csv,
    read_histories,
    read_json,
    write_envelope_csv,
    write_histories,
    write_json,
    write_text_atomic,
)
from railbridge.io.sweep_files import SweepWriter
from railbridge.io.sweep_records import earlier_runs
from railbridge.post.envelopes import ENVELOPE_COLUMNS, envelope_of, run_maxima
from railbridge.solve import RunResult, prepare
from railbridge.sweep import sweep


def leftovers(folder: Path) -> list[str]:
    """Temporary files of atomic writes left anywhere under ``folder``."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if ".part" in p.name)


# --- atomic writes ---------------------------------------------------------------------------


@pytest.mark.parametrize("exc", [RuntimeError, KeyboardInterrupt])
def test_atomic_failure_keeps_old_file(tmp_path, exc):
    target = tmp_path / "envelope.csv"
    target.write_text("old complete content\n", encoding="utf-8")
    with pytest.raises(exc):
        with atomic_path(target) as tmp:
            # the temporary file is a hidden sibling, so the rename is atomic (same folder)
            assert tmp.parent == tmp_path and tmp.name.startswith(".envelope.csv.") and tmp.name.endswith(".part")
            tmp.write_text("half-written", encoding="utf-8")
            assert target.read_text(encoding="utf-8") == "old complete content\n"  # not yet replaced
            raise exc
    assert target.read_text(encoding="utf-8") == "old complete content\n"
    assert sorted(os.listdir(tmp_path)) == ["envelope.csv"]


def test_atomic_failure_without_old_file_leaves_nothing(tmp_path):
    with pytest.raises(OSError):
        with atomic_path(tmp_path / "sub" / "a.json") as tmp:
            tmp.write_text("{", encoding="utf-8")
            raise OSError("disk full")
    assert os.listdir(tmp_path / "sub") == []


def test_atomic_success_replaces_with_normal_permissions(tmp_path):
    target = tmp_path / "deep" / "er" / "summary.json"  # parents created
    write_text_atomic(target, "one")
    write_text_atomic(target, "two")
    assert target.read_text(encoding="utf-8") == "two"
    assert os.listdir(target.parent) == ["summary.json"]
    # same permissions as a plain open() (mkstemp alone would give 0600)
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    assert (target.stat().st_mode & 0o777) == (plain.stat().st_mode & 0o777)


def test_failing_netcdf_write_keeps_old_histories(tmp_path, monkeypatch):
    target = tmp_path / "histories.nc"
    old = [fake_run(250.0, 11)]
    write_histories(target, old)
    before = target.read_bytes()

    import scipy.io

    def broken(self, *args, **kwargs):  # the header written, then the disk is full
        self.fp.write(b"CDF\x02 truncated")
        raise OSError("no space left on device")

    monkeypatch.setattr(scipy.io.netcdf_file, "flush", broken)
    with pytest.raises(OSError, match="no space"):
        write_histories(target, [fake_run(255.0, 9)])
    assert target.read_bytes() == before
    assert leftovers(tmp_path) == []
    monkeypatch.undo()
    assert read_histories(target)["speed_kmh"].values.tolist() == [250.0]


def test_json_not_serialisable_keeps_old_file(tmp_path):
    target = tmp_path / "summary.json"
    write_json(target, {"complete": True, "n": np.int64(3), "a": np.arange(2.0)})
    assert read_json(target) == {"complete": True, "n": 3, "a": [0.0, 1.0]}
    with pytest.raises(TypeError, match="not JSON serialisable"):
        write_json(target, {"complete": False, "bad": object()})
    assert read_json(target)["complete"] is True
    assert leftovers(tmp_path) == []


# --- envelope CSV ----------------------------------------------------------------------------


def envelope_rows():
    rows = []
    for point, x in (("midspan", 11.75), ("quarter", 5.875)):
        for v in (260.0, 140.0, 255.5):  # out of order on purpose
            rows.append({
                "speed_kmh": v, "point": point, "x_m": x,
                "max_displacement_m": 0.1 + 0.2 + v * 1e-6,  # not exactly representable in decimal
                "t_max_displacement_s": 4.883, "max_acceleration_ms2": 1e-17 * v,
                "t_max_acceleration_s": 0.0, "max_acceleration_raw_ms2": 123456789.123456789 / v,
                "cutoff_hz": 30.0,
            })
    return rows


def test_envelope_csv_round_trip(tmp_path):
    env = envelope_of(envelope_rows())
    path = write_envelope_csv(tmp_path / "envelope.csv", env)
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0] == ",".join(ENVELOPE_COLUMNS)
    assert len(lines) == 1 + 6  # one row per speed and output point
    assert lines[1].startswith("140.0,midspan,11.75,")  # sorted by (point order, speed)
    back = read_envelope_csv(path)
    assert back.points == ("midspan", "quarter")
    for k in ENVELOPE_COLUMNS:
        if k == "point":
            assert back.columns[k].tolist() == env.columns[k].tolist()
        else:
            np.testing.assert_array_equal(back.columns[k], env.columns[k])  # exact
    assert back.of_point("quarter")["speed_kmh"].tolist() == [140.0, 255.5, 260.0]
    assert back.peak("max_displacement_m")["speed_kmh"] == 260.0
    assert leftovers(tmp_path) == []


# --- histories netCDF ------------------------------------------------------------------------


def fake_run(speed_kmh: float, n: int, dt: float = 0.01) -> RunResult:
    """A run of ``n`` samples with distinct, recognisable values at two points."""
    t = np.arange(n) * dt
    k = np.arange(n)[:, None]
    disp = 1e-3 * (k + 1) * np.array([1.0, -2.0]) + speed_kmh * 1e-6
    return RunResult(
        speed_kmh=speed_kmh, dt=dt, t=t, points=("a", "b"), x=np.array([1.0, 2.5]),
        displacement=disp, acceleration=np.sin(k + speed_kmh) * np.array([1.0, 3.0]),
        acceleration_raw=np.cos(k * speed_kmh) * np.array([2.0, 0.5]),
        cutoff_hz=30.0, t_last_axle_off=0.5 * t[-1], compute_seconds=0.0,
    )


def test_histories_round_trip_with_nan_padding(tmp_path):
    runs = [fake_run(250.0, 11), fake_run(260.0, 7)]  # the faster passage is shorter
    path = write_histories(tmp_path / "histories.nc", runs, {"title": "t", "speeds": [250, 260], "ok": True})
    ds = read_histories(path)
    assert dict(ds.sizes)["speed_kmh"] == 2 and ds.sizes["time"] == 11 and ds.sizes["point"] == 2
    assert ds["speed_kmh"].values.tolist() == [250.0, 260.0]
    assert ds["point"].values.tolist() == ["a", "b"]
    np.testing.assert_array_equal(ds["x"].values, [1.0, 2.5])
    np.testing.assert_array_equal(ds["time"].values, np.arange(11) * 0.01)
    assert ds["n_steps"].values.tolist() == [10, 6]
    np.testing.assert_array_equal(ds["t_last_axle_off"].values, [r.t_last_axle_off for r in runs])
    for var in ("displacement", "acceleration", "acceleration_raw"):
        assert ds[var].dims == ("speed_kmh", "time", "point")
        np.testing.assert_array_equal(ds[var].values[0], getattr(runs[0], var))  # exact float64
        np.testing.assert_array_equal(ds[var].values[1, :7], getattr(runs[1], var))
        assert np.all(np.isnan(ds[var].values[1, 7:]))  # padded after n_steps
    assert ds["displacement"].attrs["units"] == "m" and ds["acceleration"].attrs["units"] == "m/s^2"
    assert ds.attrs["dt"] == 0.01 and ds.attrs["cutoff_hz"] == 30.0 and ds.attrs["title"] == "t"
    # netCDF has no lists or booleans as attributes: they are stored as JSON
    assert json.loads(ds.attrs["speeds"]) == [250, 260] and json.loads(ds.attrs["ok"]) is True
    # read_histories loaded and closed the file: it can be replaced at once
    write_histories(path, runs[1:])
    assert read_histories(path)["speed_kmh"].values.tolist() == [260.0]
    assert leftovers(tmp_path) == []


def test_histories_need_runs():
    with pytest.raises(ValueError, match="no runs"):
        histories_dataset([])


# --- an interrupted sweep keeps what it finished ---------------------------------------------


@pytest.fixture(scope="module")
def three_speeds(tmp_path_factory):
    """The example case at 250, 255, 260 km/h and its set-up (shared: the set-up is the slow part)."""
    d = tmp_path_factory.mktemp("case")
    path = d / "reference-viaduct.toml"
    path.write_text(example_text(), encoding="utf-8")
    case = load_case(path).with_speeds([250.0, 255.0, 260.0])
    return path, case, prepare(case)


def test_interrupted_sweep_keeps_finished_speeds(tmp_path, three_speeds):
    case_file, case, prepared = three_speeds
    out = tmp_path / "out"
    # stale results of an earlier sweep in the same folder must not survive as if current
    out.mkdir()
    (out / "envelope.csv").write_text("stale\n")
    (out / "histories.nc").write_text("stale\n")
    writer = SweepWriter(out, prepared, case_file=case_file)
    assert not (out / "envelope.csv").exists() and not (out / "histories.nc").exists()
    assert read_json(out / "summary.json")["complete"] is False

    delivered = []

    def on_result(run):
        writer.add(run)
        delivered.append(run)
        if len(delivered) == 2:
            raise KeyboardInterrupt  # Ctrl-C after the 2nd speed

    with pytest.raises(KeyboardInterrupt):
        try:
            sweep(case, prepared=prepared, keep_histories=False, on_result=on_result)
        finally:
            writer.flush()  # what the command line does on Ctrl-C

    assert [r.speed_kmh for r in delivered] == [250.0, 255.0]
    env = read_envelope_csv(out / "envelope.csv")
    assert env.columns["speed_kmh"].tolist() == [250.0, 255.0]  # exactly the finished speeds
    expected = envelope_of([row for r in delivered for row in run_maxima(r)])
    for k in ENVELOPE_COLUMNS:
        if k != "point":
            np.testing.assert_array_equal(env.columns[k], expected.columns[k])
    summary = read_json(out / "summary.json")
    assert summary["complete"] is False
    assert "governing" not in summary
    assert summary["analysis"]["speeds_kmh"] == [250.0, 255.0, 260.0]  # what was asked
    assert not (out / "histories.nc").exists()
    # each finished speed's record is kept, and the histories of those that may govern (both:
    # 250 is the lowest speed, 255 the largest so far), readable bit for bit
    found, other = earlier_runs(out, writer.digest, case.analysis.speeds_kmh, prepared)
    assert sorted(found) == [250.0, 255.0] and other == 0
    for r in delivered:
        got = found[r.speed_kmh].run
        np.testing.assert_array_equal(got.displacement, r.displacement)
        np.testing.assert_array_equal(got.acceleration, r.acceleration)
        np.testing.assert_array_equal(got.forces.moment, r.forces.moment)
    assert (out / "case.toml").read_text(encoding="utf-8") == case_file.read_text(encoding="utf-8")
    assert leftovers(out) == []


def test_completed_sweep_files(tmp_path, three_speeds):
    case_file, case, prepared = three_speeds
    out = tmp_path / "out"
    writer = SweepWriter(out, prepared, case_file=case_file)
    res = sweep(case, prepared=prepared, keep_histories=True, on_result=writer.add)
    governing = writer.finish(res.compute_seconds, res.wall_seconds)
    summary = read_json(out / "summary.json")
    assert summary["complete"] is True
    assert summary["governing"] == governing
    assert governing["midspan"]["speed_max_displacement_kmh"] == 260.0
    assert not (out / "runs").exists()
    env = read_envelope_csv(out / "envelope.csv")
    np.testing.assert_array_equal(env.columns["max_displacement_m"], res.envelope.columns["max_displacement_m"])
    ds = read_histories(out / "histories.nc")
    assert ds["speed_kmh"].values.tolist() == [250.0, 255.0, 260.0]
    assert ds.sizes["time"] == res.runs[0].t.size  # the slowest passage is the longest
    for i, r in enumerate(res.runs):
        n = r.t.size
        assert int(ds["n_steps"].values[i]) == n - 1
        np.testing.assert_array_equal(ds["displacement"].values[i, :n], r.displacement)
        assert np.all(np.isnan(ds["displacement"].values[i, n:]))
    assert res.runs[2].t.size < res.runs[0].t.size  # so padding really happened
    assert summary["timing"]["steps"] == sum(r.n_steps for r in res.runs)
    assert leftovers(out) == []



def test_json_list_text_is_the_encoders_own_text():
    """``json_list_text`` (a list object from its items' texts, encoded once) gives the bytes
    ``json_text`` of the whole object gives: floats of every kind, numpy scalars and arrays,
    nested lists, non-ASCII and quoted names, an empty list and an empty head."""
    from railbridge.io.results import json_list_text, json_text

    items = [{"speed_kmh": 140.0, "point": 'mid "span" é', "x": np.float64(11.75), "n": np.int64(3),
              "a": np.array([[0.1, -0.0], [1e300, 5e-324]]), "nan": float("nan"), "inf": -float("inf"),
              "none": None, "flag": True, "rows": [{"k": 1.0000000000000002}]}, {"speed_kmh": 140.5}]
    for head in ({"settings_digest": "bb4b706d9e0b56f9"}, {}, {"a": [1, 2], "b": {"c": None}}):
        for chosen in (items, items[:1], []):
            want = json_text({**head, "speeds": chosen})
            assert json_list_text(head, "speeds", [json_text(x) for x in chosen]) == want
            assert json.loads(want)["speeds"] == json.loads(json_text(chosen))
