"""Histories on demand (``[analysis] histories``, ``--histories``): which speeds' histories a
sweep keeps, that nothing computed changes with it, that the figures and resume still work,
and the light paths it enables (histories.nc without xarray, the filter without scipy.signal).

The case is the bundled viaduct with 0.2 s of free vibration over 250-280 km/h every 5 km/h
(the resonance at 259 km/h inside), moving loads.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import example_text
from railbridge.cli import main
from railbridge.errors import CaseError
from railbridge.io.case_digest import settings_digest
from railbridge.io.case_file import load_case
from railbridge.io.results import read_envelope_csv, read_histories, read_json
from railbridge.post.envelopes import GoverningSpeeds, history_speeds, run_maxima
from railbridge.solve import run_many

SWEEP = importlib.import_module("railbridge.sweep")
SPEEDS = "250:280:5"
ALL = [250.0, 255.0, 260.0, 265.0, 270.0, 275.0, 280.0]


def call(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def case_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("case")
    p = d / "viaduct.toml"
    p.write_text(example_text().replace("free_vibration = 1.0", "free_vibration = 0.2"), encoding="utf-8")
    return p


def _sweep(case_file, out, *extra, speeds=SPEEDS, plots=False):
    rc, stdout, err = call("sweep", case_file, "--speeds-kmh", speeds, "--out", out, *([] if plots else ["--no-plots"]),
                           *extra)
    assert rc == 0, err
    return stdout


@pytest.fixture(scope="module")
def every(case_file, tmp_path_factory):
    """A sweep that keeps every speed's histories."""
    out = tmp_path_factory.mktemp("all") / "out"
    _sweep(case_file, out, "--histories", "all")
    return out


def _rows(out):
    return read_envelope_csv(out / "envelope.csv").rows()


def test_governing_keeps_the_speeds_of_the_governing_values_and_figures(case_file, every, tmp_path):
    out = tmp_path / "gov"
    _sweep(case_file, out, plots=True)
    ds = read_histories(out / "histories.nc")
    kept = ds["speed_kmh"].values.tolist()
    assert kept == history_speeds(_rows(out)) and len(kept) < len(ALL)
    s = read_json(out / "summary.json")
    g = s["governing"]["midspan"]
    # the speeds summary.json names and the figures show: the largest deflection,
    # acceleration, moment and shear, and the lowest speed (the second spectrum)
    for k in ("speed_max_displacement_kmh", "speed_max_acceleration_kmh", "speed_max_moment_kmh", "speed_max_shear_kmh"):
        assert g[k] in kept, k
    assert min(ALL) in kept
    assert ds.attrs["histories"] == "governing"
    # nothing computed changes: the same envelope as a sweep keeping every history, and the
    # kept histories are those of that sweep, array for array
    assert (out / "envelope.csv").read_bytes() == (every / "envelope.csv").read_bytes()
    assert (out / "deck_forces.csv").read_bytes() == (every / "deck_forces.csv").read_bytes()
    full = read_histories(every / "histories.nc")
    assert full["speed_kmh"].values.tolist() == ALL
    for k in ("displacement", "acceleration", "acceleration_raw", "moment", "shear"):
        n = ds.sizes["time"]
        np.testing.assert_array_equal(ds[k].values, full[k].sel(speed_kmh=kept).values[:, :n], err_msg=k)
    for name in ("envelope_midspan.png", "history_midspan.png", "spectrum_midspan.png", "model.png", "modes.png",
                 "deck_forces.png", "influence_lines.png"):
        assert (out / "figures" / name).stat().st_size > 10_000, name
    # the summary (timings apart) does not depend on what is kept
    a, b = read_json(out / "summary.json"), read_json(every / "summary.json")
    for d in (a, b):
        d.pop("timing")
    assert a == b


def test_none_keeps_no_histories_and_still_draws_the_envelopes(case_file, every, tmp_path):
    out = tmp_path / "none"
    _sweep(case_file, out, "--histories", "none", plots=True)
    assert not (out / "histories.nc").exists()
    assert (out / "envelope.csv").read_bytes() == (every / "envelope.csv").read_bytes()
    names = {p.name for p in (out / "figures").iterdir()}
    assert "envelope_midspan.png" in names and "history_midspan.png" not in names
    rc, printed, err = call("plot", out)
    assert rc == 0, err


def test_the_case_file_key_and_its_bad_values(case_file, tmp_path):
    text = case_file.read_text(encoding="utf-8").replace("dt = 0.001", "dt = 0.001\nhistories = \"all\"")
    p = tmp_path / "all.toml"
    p.write_text(text, encoding="utf-8")
    case = load_case(p)
    assert case.analysis.histories == "all"
    # what is kept changes no number: the digest (what a resumed sweep compares) ignores it
    assert settings_digest(case) == settings_digest(load_case(case_file))
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('histories = "all"', 'histories = "peaks"'), encoding="utf-8")
    with pytest.raises(CaseError) as e:
        load_case(bad)
    assert e.value.key == "analysis.histories" and "governing" in str(e.value)
    rc, _, err = call("sweep", bad, "--out", tmp_path / "o")
    assert rc == 2 and "analysis.histories" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
    err = io.StringIO()
    with pytest.raises(SystemExit) as e, contextlib.redirect_stderr(err):
        main(["sweep", str(case_file), "--out", str(tmp_path / "o2"), "--histories", "some"])
    assert e.value.code == 2 and "--histories" in err.getvalue() and "governing" in err.getvalue()


def test_resumed_with_all_computes_only_the_missing_histories(case_file, every, tmp_path, monkeypatch):
    """A finished "governing" sweep swept again with --histories all: every speed is reused
    (nothing integrated for its rows), the histories it did not keep are computed again, and
    the folder equals a fresh --histories all sweep: envelope byte for byte, histories array
    for array."""
    out = tmp_path / "out"
    _sweep(case_file, out)
    kept = read_histories(out / "histories.nc")["speed_kmh"].values.tolist()
    integrated = []
    monkeypatch.setattr(SWEEP, "run_many", lambda c, s, p=None: integrated.append(list(s)) or run_many(c, s, p))
    stdout = _sweep(case_file, out, "--histories", "all")
    assert "resuming: 7 of 7 speed(s) finished before" in stdout
    assert sorted(v for b in integrated for v in b) == sorted(set(ALL) - set(kept))
    assert (out / "envelope.csv").read_bytes() == (every / "envelope.csv").read_bytes()
    a, b = read_histories(out / "histories.nc"), read_histories(every / "histories.nc")
    assert sorted(a.variables) == sorted(b.variables)
    for k in a.variables:
        np.testing.assert_array_equal(a[k].values, b[k].values, err_msg=k)
    assert read_json(out / "summary.json")["timing"]["histories_recomputed"] == len(ALL) - len(kept)


def test_modal_sweep_keeps_histories_that_reproduce_its_rows(case_file, tmp_path):
    """With the modal solver the rows come from its maxima path; the governing speeds'
    histories are computed afterwards, and their maxima are the recorded rows bit for bit."""
    text = case_file.read_text(encoding="utf-8").replace('integrator = "newmark"', 'solver = "modal"')
    p = tmp_path / "modal.toml"
    p.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    _sweep(p, out)
    ds = read_histories(out / "histories.nc")
    records = {r["speed_kmh"]: r["rows"] for r in read_json(out / "speeds.json")["speeds"]}
    from railbridge.io.sweep_records import _run_from

    for i, v in enumerate(ds["speed_kmh"].values.tolist()):
        rec = {"compute_seconds": 0.0, "vehicles": None, "sections": None, "rows": records[v]}
        rows = run_maxima(_run_from(ds, i, rec, float(ds.attrs["dt"])))
        for got, want in zip(rows, records[v]):
            for k in ("max_displacement_m", "max_acceleration_ms2", "max_acceleration_raw_ms2",
                      "t_max_displacement_s", "t_max_acceleration_s"):
                assert got[k] == want[k], (v, k)


def test_governing_speeds_do_not_depend_on_the_order_of_the_rows():
    rng = np.random.default_rng(3)
    rows = [{"speed_kmh": v, "point": p, "max_displacement_m": float(rng.integers(0, 4)),
             "max_acceleration_ms2": float(rng.integers(0, 4)), "min_moment_Nm": float(-rng.integers(0, 4))}
            for v in np.arange(100.0, 200.0, 5.0) for p in ("a", "b")]
    want = history_speeds(rows)
    for _ in range(5):
        g = GoverningSpeeds()
        for i in rng.permutation(len(rows)):
            g.add([rows[i]])
        assert sorted(g.speeds) == want
    # ties go to the lower speed, as the figures' argmax over speed-sorted columns chooses
    tie = [{"speed_kmh": v, "point": "a", "max_displacement_m": 1.0} for v in (140.0, 150.0, 160.0)]
    assert history_speeds(tie) == [140.0]
    assert history_speeds(tie, targets=(152.0,)) == [140.0, 150.0]


def test_a_sweep_imports_neither_xarray_nor_scipy_signal(case_file, tmp_path):
    """The fixed cost of a run: histories.nc is written without xarray (and so without pandas
    and dask), the filter runs without scipy.signal once its design is cached."""
    out = tmp_path / "light"
    _sweep(case_file, out)  # the filter design is cached on disk now
    probe = (
        "import sys, json\n"
        "from railbridge.cli import main\n"
        f"rc = main(['sweep', {str(case_file)!r}, '--speeds-kmh', '250:260:5', '--out', {str(tmp_path / 'light2')!r}, "
        "'--no-plots'])\n"
        "print(json.dumps([rc, sorted(m for m in sys.modules if m.split('.')[0] in ('xarray', 'pandas', 'dask', "
        "'distributed', 'matplotlib') or m.startswith('scipy.signal'))]))\n"
    )
    p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    rc, heavy = json.loads(p.stdout.strip().splitlines()[-1])
    assert rc == 0 and heavy == []
