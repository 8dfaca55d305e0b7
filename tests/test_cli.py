"""The command-line interface, in-process (``railbridge.cli.main``) and as the installed script.

Reference values, each computed independently here or taken from the data's source:
- f1 of the reference viaduct, simply supported Euler-Bernoulli beam:
  f1 = pi / (2 L^2) sqrt(EI / m) = 2.7244 Hz (printed with 3 decimals);
- LM71 (alpha = 1) midspan deflection by hand (superposition of the closed-form point-load
  deflection): 80 kN/m over the span outside the 6.4 m zone plus 4 x 250 kN at L/2 +- 0.8,
  +- 2.4 m gives 23.04 mm (printed with 2 decimals);
- ICE2: 56 axles, 350.52 m first to last, 4 x 4 x 195 kN + 12 x 4 x 112 kN = 6936 kN;
  HSLM-A1: 50 axles of 170 kN = 8500 kN over 397.525 m (EN 1991-2 Table 6.3).
The sweep is kept to three speeds around the first resonance (v = f1 D = 258.9 km/h with
D = 26.4 m), so the whole file runs in well under a minute.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import railbridge
from conftest import example_text
from railbridge import library
from railbridge.cli import main
from railbridge.io.sweep_files import SweepWriter

# README "Output files": the columns of envelope.csv, in order
ENVELOPE_COLUMNS = [
    "speed_kmh", "point", "x_m", "max_displacement_m", "t_max_displacement_s",
    "max_acceleration_ms2", "t_max_acceleration_s", "max_acceleration_raw_ms2", "cutoff_hz",
]
# then, on a deck without a track model, the bending moments and shears
FORCE_COLUMNS = ["max_moment_Nm", "min_moment_Nm", "max_shear_N", "dynamic_factor_moment", "dynamic_factor_shear"]
L, EI, MASS = 23.5, 40e9 * 0.4835, 21080.0
F1 = math.pi / (2 * L * L) * math.sqrt(EI / MASS)  # 2.7244 Hz


def call(*argv):
    """Run ``main(argv)`` in-process; returns (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return rows[0], [dict(zip(rows[0], r)) for r in rows[1:]]


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def assert_real_figure(path: Path):
    """A PNG of a reasonable size whose pixels are not all one colour."""
    import matplotlib.image

    w, h = png_size(path)
    assert w >= 300 and h >= 200
    assert path.stat().st_size > 10_000
    img = matplotlib.image.imread(path)[..., :3]
    assert img.std() > 0.02  # not blank
    # many distinct colours: axes, text and curves are drawn
    rgb = (img * 255).astype(np.uint32)
    assert np.unique(rgb[..., 0] << 16 | rgb[..., 1] << 8 | rgb[..., 2]).size > 20


def expected_n_steps(speed_kmh: float, dt: float = 0.001, free: float = 1.0) -> int:
    # the leading axle enters at t = 0; the run ends `free` s after the last axle leaves
    t_end = (L + library.get_train("ICE2").length) / (speed_kmh / 3.6) + free
    return math.ceil(t_end / dt - 1e-9)


# --- shared results (computed once per module) -------------------------------------------------


@pytest.fixture(scope="module")
def case_path(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("case")
    rc, out, err = call("example", "reference-viaduct", "--out", d)
    assert rc == 0, err
    return d / "reference-viaduct.toml"


@pytest.fixture(scope="module")
def run_260(case_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("run") / "out"
    rc, out, err = call("run", case_path, "--speed-kmh", 260, "--out", d)
    assert rc == 0, err
    return d, out, err


@pytest.fixture(scope="module")
def sweep_250_260(case_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep") / "out"
    rc, out, err = call("sweep", case_path, "--speeds-kmh", "250:260:5", "--out", d)
    assert rc == 0, err
    return d, out, err


def script() -> list[str]:
    """The installed console script of this interpreter's environment."""
    exe = Path(sys.executable).with_name("railbridge")
    if not exe.is_file():
        found = shutil.which("railbridge")
        assert found, "the console script 'railbridge' is not installed"
        exe = Path(found)
    return [str(exe)]


# --- version, example ----------------------------------------------------------------------------


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"railbridge {railbridge.__version__}\n"


BUNDLED = ["reference-viaduct", "reference-viaduct-interaction", "reference-viaduct-track", "reference-viaduct-two-track"]
BUNDLED_CHECKS = ["reference-viaduct-check", "stiff-15m-check"]  # run in tests/test_design_check.py
BUNDLED_STUDIES = ["ave-vehicle-models-study", "hslm-15m-study", "reference-study"]  # run in tests/test_study.py
BUNDLED_INVENTORIES = ["inventory"]  # run in tests/test_fleet.py
# max mid-span deflection at 260 km/h, the ICE2 resonance: 5-6 cm with moving loads, with or
# without track; far less with the vehicles' interaction (docs/interaction-validation.md)
PEAK_260_M = {"reference-viaduct": (0.050, 0.060), "reference-viaduct-track": (0.050, 0.060),
              "reference-viaduct-two-track": (0.050, 0.060),  # on the deck axis: the plane model's
              "reference-viaduct-interaction": (0.015, 0.030)}


def test_example_list(capsys):
    assert main(["example"]) == 0
    assert capsys.readouterr().out.split() == sorted(BUNDLED + BUNDLED_STUDIES + BUNDLED_CHECKS + BUNDLED_INVENTORIES
                                                     + ["viaduct"])  # tests/test_viaduct.py runs it


@pytest.mark.parametrize("name", BUNDLED)
def test_every_bundled_example_runs(tmp_path, capsys, name):
    """Each example is written, loads, and runs one speed to a finite, physical result."""
    assert main(["example", name, "--out", str(tmp_path)]) == 0
    out = tmp_path / "res"
    assert main(["run", str(tmp_path / f"{name}.toml"), "--speed-kmh", "260", "--out", str(out), "--no-plots"]) == 0
    rows = list(csv.DictReader(open(out / "envelope.csv")))
    mid = next(r for r in rows if r["point"] == "midspan")
    lo, hi = PEAK_260_M[name]
    assert lo < float(mid["max_displacement_m"]) < hi


def test_example_write(tmp_path, capsys):
    out = tmp_path / "new" / "dir"
    assert main(["example", "reference-viaduct", "--out", str(out)]) == 0
    target = out / "reference-viaduct.toml"
    assert capsys.readouterr().out.strip() == str(target)
    assert target.read_text(encoding="utf-8") == example_text()
    assert railbridge.load_case(target).title == "Reference viaduct, ICE2, moving loads"


def test_example_unknown(tmp_path, capsys):
    assert main(["example", "no-such-case", "--out", str(tmp_path / "x")]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert cap.err.startswith("railbridge: error: unknown example 'no-such-case'")
    assert "reference-viaduct" in cap.err and "Traceback" not in cap.err
    assert not (tmp_path / "x").exists()


# --- trains --------------------------------------------------------------------------------------


def test_trains_list(capsys):
    assert main(["trains"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["name", "axles", "length", "[m]", "total", "[kN]", "vehicle", "data"]
    table = {ln.split()[0]: ln.split()[1:4] for ln in lines[1:]}
    vehicles = {ln.split()[0]: " ".join(ln.split()[4:]) for ln in lines[1:]}
    assert list(table) == library.train_names()
    assert table["ICE2"] == ["56", "350.520", "6936"]
    assert vehicles["ICE2"] == "estimated"
    assert vehicles["HSLM-A1"] == "no (moving loads only)"
    assert table["HSLM-A1"] == ["50", "397.525", "8500"]
    assert table["HSLM-A10"] == ["36", "388.525", str(36 * 210)]
    assert table["Talgo350"] == ["40", "356.050", str(40 * 170)]


def _axle_rows(out: str):
    lines = out.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.split()[:2] == ["axle", "x"]) + 1
    return [(int(a), float(x), float(p)) for a, x, p in (ln.split() for ln in lines[start:])]


def test_trains_ice2(capsys):
    assert main(["trains", "ICE2"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "ICE2: 56 axles, 350.520 m first to last axle, total 6936 kN"
    assert "IAPF-07" in out
    # the vehicle data, with their estimate label
    assert "Mw = 2000 kg, Mv = 17878 kg, kv = 4.5e+06 N/m, cv = 3.7e+04 N s/m, f_susp = 2.53 Hz" in out
    assert "estimate: ICE2 vehicle data are ESTIMATES" in out
    rows = _axle_rows(out)
    assert [r[0] for r in rows] == list(range(1, 57))
    assert rows[0] == (1, 0.0, 195.0)
    assert rows[4] == (5, 19.31, 112.0)  # first coach axle
    assert rows[-1] == (56, 350.52, 195.0)
    assert sum(r[2] for r in rows) == pytest.approx(6936.0)
    assert sum(r[2] == 195.0 for r in rows) == 8 and sum(r[2] == 112.0 for r in rows) == 48


def test_trains_hslm_a1(capsys):
    assert main(["trains", "HSLM-A1"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "HSLM-A1: 50 axles, 397.525 m first to last axle, total 8500 kN"
    assert "EN 1991-2" in out
    rows = _axle_rows(out)
    assert len(rows) == 50 and {r[2] for r in rows} == {170.0}
    assert [r[1] for r in rows[:4]] == [0.0, 3.0, 14.0, 17.0]


def test_trains_user_file(tmp_path, capsys):
    p = tmp_path / "my.toml"
    p.write_text(
        'name = "my train"\nsource = "made up"\n'
        "axles = [ { x = 0.0, load = 150e3 }, { x = 2.5, load = 150e3 }, { x = 6.0, load = 150e3 } ]\n",
        encoding="utf-8",
    )
    assert main(["trains", str(p)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "my train: 3 axles, 6.000 m first to last axle, total 450 kN"
    assert "source: made up" in out
    assert _axle_rows(out) == [(1, 0.0, 150.0), (2, 2.5, 150.0), (3, 6.0, 150.0)]


@pytest.mark.parametrize(
    "arg, content, words",
    [
        ("ICE9", None, ["unknown train 'ICE9'", "ICE2", "Talgo350"]),
        ("nothere.toml", None, ["nothere.toml", "not found"]),
        ("bad.toml", 'name = "t"\nspeed = 3\naxles = [ { x = 0.0, load = 1e5 } ]\n',
         ["bad.toml", "key 'speed'", "unknown key"]),
    ],
)
def test_trains_bad(tmp_path, monkeypatch, capsys, arg, content, words):
    monkeypatch.chdir(tmp_path)
    if content is not None:
        (tmp_path / arg).write_text(content, encoding="utf-8")
    assert main(["trains", arg]) == 2
    err = capsys.readouterr().err
    assert err.startswith("railbridge: error: ") and err.count("\n") == 1
    assert "Traceback" not in err
    for w in words:
        assert w in err


# --- info ----------------------------------------------------------------------------------------


def test_info(case_path, capsys):
    assert main(["info", str(case_path)]) == 0
    out = capsys.readouterr().out
    assert f"{F1:.3f}" == "2.724"
    assert "frequencies [Hz]: 2.724, " in out
    assert "LM71 (alpha = 1) deflection at midspan: 23.04 mm" in out
    assert "L/1020" in out  # 23.5 m / 23.04 mm
    assert "train ICE2 (moving-loads): 56 axles, 350.52 m, 6936 kN" in out
    assert f"resonance v_1 = f1 D / 1 = {F1 * 26.4 * 3.6:.1f} km/h" in out  # 258.9
    assert "ratio at f1 0.998 %" in out
    assert "cut-off (EN 1990 A2): 30.0 Hz" in out
    assert "newmark" in out and "unconditionally stable" in out


def test_info_central_difference_reports_limit(case_path, tmp_path, capsys):
    text = case_path.read_text(encoding="utf-8")
    p = tmp_path / "cd.toml"
    p.write_text(text.replace('integrator = "newmark"', 'integrator = "central-difference"')
                 .replace("dt = 0.001 ", "dt = 5e-5 "), encoding="utf-8")
    assert main(["info", str(p)]) == 0
    out = capsys.readouterr().out
    assert "central-difference" in out and "critical dt 7.95e-05 s" in out


# --- run -----------------------------------------------------------------------------------------


def test_run_envelope(run_260):
    d, out, err = run_260
    assert "Traceback" not in err
    header, rows = read_csv(d / "envelope.csv")
    assert header == ENVELOPE_COLUMNS + FORCE_COLUMNS  # a bare deck: the bending moments and shears too
    assert len(rows) == 1  # one speed x one output point
    r = rows[0]
    assert r["speed_kmh"] == "260.0" and r["point"] == "midspan" and float(r["x_m"]) == 11.75
    assert float(r["cutoff_hz"]) == 30.0
    d_max = float(r["max_displacement_m"])
    assert 0.030 < d_max < 0.080  # resonance of the ICE2 coaches: about 2.4 x the LM71 23 mm
    assert f"max deflection {1e3 * d_max:.2f} mm at 260 km/h" in out
    # the maximum happens while the train is on the bridge or just after
    t_off = (L + library.get_train("ICE2").length) / (260 / 3.6)
    assert 0.0 < float(r["t_max_displacement_s"]) <= t_off + 1.0
    assert float(r["max_acceleration_ms2"]) > 3.5  # resonance exceeds the ballasted-track limit


def test_run_histories_match_envelope(run_260):
    d, _, _ = run_260
    _, rows = read_csv(d / "envelope.csv")
    r = rows[0]
    n = expected_n_steps(260.0)
    with xr.open_dataset(d / "histories.nc", engine="scipy") as ds:
        ds = ds.load()
    assert ds.sizes["speed_kmh"] == 1 and ds.sizes["point"] == 1 and ds.sizes["time"] == n + 1
    assert ds["speed_kmh"].values.tolist() == [260.0]
    assert ds["point"].values.tolist() == ["midspan"] and ds["x"].values.tolist() == [11.75]
    assert int(ds["n_steps"].values[0]) == n
    np.testing.assert_allclose(ds["time"].values, np.arange(n + 1) * 0.001, rtol=0, atol=1e-12)
    assert float(ds["t_last_axle_off"].values[0]) == pytest.approx(
        (L + library.get_train("ICE2").length) / (260 / 3.6), rel=1e-12
    )
    for var, col in [("displacement", "max_displacement_m"), ("acceleration", "max_acceleration_ms2"),
                     ("acceleration_raw", "max_acceleration_raw_ms2")]:
        h = ds[var].values[0, :, 0]
        assert np.all(np.isfinite(h))
        assert np.max(np.abs(h)) == pytest.approx(float(r[col]), rel=1e-12)
    k = int(np.argmax(np.abs(ds["displacement"].values[0, :, 0])))
    assert ds["time"].values[k] == pytest.approx(float(r["t_max_displacement_s"]), abs=1e-9)
    # at rest at t = 0, deflecting downward (positive) under the train
    assert ds["displacement"].values[0, 0, 0] == 0.0
    assert ds["displacement"].values[0, 2000, 0] > 0.0
    assert ds.attrs["dt"] == 0.001 and ds.attrs["cutoff_hz"] == 30.0


def test_run_summary_and_case_copy(run_260, case_path):
    d, _, _ = run_260
    s = json.loads((d / "summary.json").read_text(encoding="utf-8"))
    assert s["complete"] is True
    assert s["title"] == "Reference viaduct, ICE2, moving loads"
    assert s["model"]["frequencies_hz"][0] == pytest.approx(F1, rel=1e-3)
    assert s["model"]["n_dof"] > 0 and s["model"]["elements"] >= 10
    assert s["train"]["name"] == "ICE2" and s["train"]["n_axles"] == 56
    assert s["analysis"]["integrator"] == "newmark" and s["analysis"]["dt_s"] == 0.001
    assert s["analysis"]["speeds_kmh"] == [260.0]
    assert s["lm71"][0]["point"] == "midspan"
    assert s["lm71"][0]["deflection_m"] == pytest.approx(0.0230409, rel=1e-4)
    g = s["governing"]["midspan"]
    _, rows = read_csv(d / "envelope.csv")
    assert g["max_displacement_m"] == float(rows[0]["max_displacement_m"])
    assert g["speed_max_displacement_kmh"] == 260.0
    assert s["timing"]["steps"] == expected_n_steps(260.0)
    assert (d / "case.toml").read_text(encoding="utf-8") == case_path.read_text(encoding="utf-8")
    assert not (d / "runs").exists()  # per-speed files are removed once histories.nc exists
    assert not [p for p in d.rglob("*") if p.name.endswith(".part") or ".part." in p.name]


def test_run_figures(run_260):
    d, _, _ = run_260
    for name in ("history_midspan.png", "spectrum_midspan.png"):
        assert_real_figure(d / "figures" / name)


def test_run_no_plots(case_path, tmp_path, capsys):
    out = tmp_path / "np"
    assert main(["run", str(case_path), "--speed-kmh", "250", "--out", str(out), "--no-plots"]) == 0
    assert (out / "envelope.csv").is_file() and (out / "histories.nc").is_file()
    assert not (out / "figures").exists()


# --- sweep ---------------------------------------------------------------------------------------


def test_sweep_envelope(sweep_250_260, run_260):
    d, out, _ = sweep_250_260
    assert "3 speed(s)" in out
    header, rows = read_csv(d / "envelope.csv")
    assert header == ENVELOPE_COLUMNS + FORCE_COLUMNS
    assert [float(r["speed_kmh"]) for r in rows] == [250.0, 255.0, 260.0]
    defl = [float(r["max_displacement_m"]) for r in rows]
    assert 0.030 < defl[2] < 0.080
    # approaching the resonance at 258.9 km/h the peak grows
    assert defl[0] < defl[1] < defl[2]
    # a sweep's speed is the same computation as a single run at that speed
    _, run_rows = read_csv(run_260[0] / "envelope.csv")
    assert rows[2] == run_rows[0]
    s = json.loads((d / "summary.json").read_text(encoding="utf-8"))
    assert s["complete"] is True
    assert s["analysis"]["speeds_kmh"] == [250.0, 255.0, 260.0]
    assert s["governing"]["midspan"]["speed_max_displacement_kmh"] == 260.0
    assert s["governing"]["midspan"]["max_displacement_m"] == defl[2]


def test_sweep_histories_padding(sweep_250_260):
    d, _, _ = sweep_250_260
    with xr.open_dataset(d / "histories.nc", engine="scipy") as ds:
        ds = ds.load()
    assert ds["speed_kmh"].values.tolist() == [250.0, 255.0, 260.0]
    n = [expected_n_steps(v) for v in (250.0, 255.0, 260.0)]
    assert ds["n_steps"].values.tolist() == n
    assert ds.sizes["time"] == n[0] + 1  # the slowest passage is the longest
    for i, ni in enumerate(n):
        h = ds["displacement"].values[i, :, 0]
        assert np.all(np.isfinite(h[: ni + 1]))
        assert np.all(np.isnan(h[ni + 1:]))
    assert n[2] < n[0]  # so the 260 km/h run really is padded
    assert not (d / "runs").exists()


def test_sweep_figures(sweep_250_260):
    d, _, _ = sweep_250_260
    for name in ("envelope_midspan.png", "history_midspan.png", "spectrum_midspan.png"):
        assert_real_figure(d / "figures" / name)


def test_plot_regenerates_figures(sweep_250_260, tmp_path, capsys):
    d = tmp_path / "copy"
    shutil.copytree(sweep_250_260[0], d)
    shutil.rmtree(d / "figures")
    assert main(["plot", str(d)]) == 0
    listed = [Path(p) for p in capsys.readouterr().out.split()]
    names = {p.name for p in listed}
    assert {"envelope_midspan.png", "history_midspan.png", "spectrum_midspan.png"} <= names
    assert {p.name for p in (d / "figures").iterdir()} == names
    for p in listed:
        assert p.parent == d / "figures"
        assert_real_figure(p)


def test_plot_empty_dir(tmp_path, capsys):
    assert main(["plot", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("railbridge: error: ") and err.count("\n") == 1
    assert str(tmp_path) in err and "no complete results" in err and "summary.json" in err
    assert "Traceback" not in err
    assert not (tmp_path / "figures").exists()


def test_interrupted_sweep_exits_130_and_keeps_finished_speeds(case_path, tmp_path, monkeypatch):
    # Ctrl-C during the 3rd speed: the two finished ones are kept
    calls = []
    add = SweepWriter.add

    def add_then_interrupt(self, run):
        add(self, run)
        calls.append(run.speed_kmh)
        if len(calls) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(SweepWriter, "add", add_then_interrupt)
    out = tmp_path / "out"
    rc, _, err = call("sweep", case_path, "--speeds-kmh", "250:260:5", "--out", out)
    assert rc == 130
    assert f"interrupted: 2 finished speed(s) kept in {out}" in err
    _, rows = read_csv(out / "envelope.csv")
    assert [float(r["speed_kmh"]) for r in rows] == [250.0, 255.0]
    assert json.loads((out / "summary.json").read_text(encoding="utf-8"))["complete"] is False
    assert not (out / "histories.nc").exists()
    from railbridge.io.sweep_records import records_in

    assert sorted(r["speed_kmh"] for _, r in records_in(out / "runs")) == [250.0, 255.0]
    # an incomplete folder is not plotted
    assert call("plot", out)[0] == 2


# --- bad input: exit 2, one paragraph on stderr, no traceback, nothing written ----------------


def _bad_case(case_path: Path, tmp_path: Path, old: str, new: str) -> Path:
    text = case_path.read_text(encoding="utf-8")
    assert old in text
    p = tmp_path / "bad.toml"
    p.write_text(text.replace(old, new), encoding="utf-8")
    return p


BAD_INPUT = [
    # id, (old, new) edit of the example or None, extra argv, words expected on stderr
    ("missing file", None, [], ["nothere.toml", "file not found"]),
    ("unknown key", ("[bridge]\n", "[bridge]\ncolour = \"red\"\n"), [],
     ["bad.toml", "key 'bridge.colour'", "unknown key 'colour'", "allowed keys here"]),
    ("unknown train", ('name = "ICE2"', 'name = "ICE9"'), [],
     ["bad.toml", "key 'train.name'", "unknown train 'ICE9'", "HSLM-A1"]),
    ("dt = 0", ("dt = 0.001 ", "dt = 0 "), [], ["bad.toml", "key 'analysis.dt'", "must be > 0 s"]),
    ("speeds wrong order", ("{ start = 140, stop = 300, step = 5 }", "[260, 250]"), [],
     ["bad.toml", "key 'analysis.speeds_kmh'", "strictly increasing"]),
    ("start above stop", ("{ start = 140, stop = 300, step = 5 }", "{ start = 300, stop = 140, step = 5 }"), [],
     ["bad.toml", "key 'analysis.speeds_kmh'", "below start"]),
    ("--speeds-kmh wrong order", ("", ""), ["--speeds-kmh", "260:250:5"], ["'--speeds-kmh'", "below start"]),
    ("--speeds-kmh zero step", ("", ""), ["--speeds-kmh", "250:260:0"], ["'--speeds-kmh'", "> 0 km/h"]),
    ("--speeds-kmh garbage", ("", ""), ["--speeds-kmh", "fast"], ["'--speeds-kmh'", "start:stop:step"]),
    ("central difference unstable", ('integrator = "newmark"', 'integrator = "central-difference"'), [],
     ["central-difference", "critical dt = 7.95e-05 s", "dt = 0.001 s"]),
    ("sprung mass without vehicle data", ('name = "ICE2"\nmodel = "moving-loads"', 'name = "HSLM-A1"\nmodel = "sprung-mass"'), [],
     ["bad.toml", "key 'train.model'", "no vehicle data"]),
    ("irregularity of unknown kind", ('[track]\nmodel = "none"', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "wavy"'), [],
     ["bad.toml", "track.irregularity.kind", "wavy"]),
]


@pytest.mark.parametrize(
    "command, edit, extra, words",
    [pytest.param(cmd, *b[1:], id=f"{cmd}-{b[0]}") for cmd in ("sweep", "run", "info") for b in BAD_INPUT
     if cmd == "sweep" or not b[2]],  # --speeds-kmh belongs to sweep
)
def test_bad_input(case_path, tmp_path, command, edit, extra, words):
    path = tmp_path / "nothere.toml" if edit is None else _bad_case(case_path, tmp_path, *edit)
    out = tmp_path / "out"
    argv = {"sweep": ["sweep", path, "--out", out, *extra],
            "run": ["run", path, "--speed-kmh", "260", "--out", out],
            "info": ["info", path]}[command]
    rc, stdout, err = call(*argv)
    assert rc == 2
    assert "Traceback" not in err
    assert err.startswith("railbridge: error: ")
    assert err.count("\n") == 1 and err.endswith("\n")  # one paragraph
    for w in words:
        assert w in err
    assert not out.exists()  # bad input writes nothing


def test_missing_argument_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run"])
    assert info.value.code == 2
    assert "usage: railbridge run" in capsys.readouterr().err


# --- the installed console script ----------------------------------------------------------------


def test_console_script_version():
    p = subprocess.run([*script(), "--version"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout == f"railbridge {railbridge.__version__}\n"


def test_console_script_info(case_path):
    p = subprocess.run([*script(), "info", str(case_path)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "frequencies [Hz]: 2.724, " in p.stdout
    assert "LM71 (alpha = 1) deflection at midspan: 23.04 mm" in p.stdout
    assert p.stderr == ""  # quiet in a pipe


def test_console_script_bad_input(case_path, tmp_path):
    bad = _bad_case(case_path, tmp_path, "[analysis]\n", "[analysis]\nsteps = 3\n")
    p = subprocess.run([*script(), "run", str(bad), "--speed-kmh", "260", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert p.stderr.startswith(f"railbridge: error: {bad}, key 'analysis.steps': unknown key 'steps'")
    assert p.stderr.count("\n") == 1


def test_module_entry_point(tmp_path):
    # ``python -m railbridge.cli`` is the same program
    p = subprocess.run([sys.executable, "-m", "railbridge.cli", "trains"], capture_output=True, text=True,
                       timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert any(ln.split()[:2] == ["ICE2", "56"] for ln in p.stdout.splitlines())

