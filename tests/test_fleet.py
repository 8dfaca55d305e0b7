"""`railbridge fleet`: inventories validated row by row, every bridge checked by the machinery of
`railbridge check` (the same numbers on the equivalent case file), resumable, and the same
files whichever executor runs the bridges.

Fast: five bridges, two HSLM trains, a 10 km/h speed step and peaks refined to 2 km/h.
"""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import pytest

import railbridge
import railbridge.fleet as fleet
from railbridge.cli import main
from railbridge.errors import CaseError
from railbridge.io.fleet_files import record_stem
from railbridge.io.inventory_file import parse_inventory, read_inventory

ROOT = Path(__file__).resolve().parents[1]
HEADER = "id,spans_m,EI_Nm2,mass_kg_per_m,damping_ratio,bridge_type,track,line_speed_kmh,support_stiffness_N_per_m"
GOOD = [
    "F1,12,8e9,12000,0.02,,direct-fastening,250,",            # 250 km/h: dynamic analysis required
    "F2,15,1.4e10,15000,,prestressed-concrete,ballasted,160,",  # n0 6.7 Hz inside the band: none needed
    "F3,20,5e7,1e4,0.01,,ballasted,200,",                       # sags 3 m under LM71: the check refuses it
    "F4,10+12+10,5e9,10000,0.015,,ballasted,160,",              # continuous: required
    "F5,20,1.2e10,14000,,steel-composite,ballasted,200,",       # n0 below the band: required
]
BAD = [
    "B1,18,abc,12000,0.01,,ballasted,200,",       # row 7: EI_Nm2 not a number
    "B2,18,2e10,12000,0.01,,slab,200,",          # row 8: unknown track form
    "F1,18,2e10,12000,0.01,,ballasted,200,",     # row 9: duplicate id
    "B4,18,2e10,12000,1.5,,ballasted,200,",      # row 10: damping in per cent
]
TRAINS = ["--trains", "HSLM-A1,HSLM-A2", "--step-kmh", "10", "--refine-kmh", "2"]


def _inventory(tmp_path: Path, rows=GOOD + BAD, name="inventory.csv") -> Path:
    tmp_path.mkdir(parents=True, exist_ok=True)
    p = tmp_path / name
    p.write_text("\n".join([HEADER, *rows]) + "\n", encoding="utf-8")
    return p


def _rows(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The inventory run in this process: (inventory, out, stderr)."""
    d = tmp_path_factory.mktemp("fleet")
    inv = _inventory(d)
    out = d / "serial"
    return inv, out, _run(inv, out, "--workers", "1")


def _run(inv, out, *extra, expect=0):
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["fleet", str(inv), "--out", str(out), *TRAINS, *extra])
    assert rc == expect, err.getvalue()
    return err.getvalue()


# --- the inventory file -------------------------------------------------------------------------------------------


def test_bad_rows_are_reported_with_row_and_column_and_skipped(serial):
    inv, out, err = serial
    for row, col in ((7, "EI_Nm2"), (8, "track"), (9, "id"), (10, "damping_ratio")):
        assert f"{inv}, row {row}" in err and f"column {col}" in err
    assert "did you mean 0.015" in err and "already used in row 2" in err
    rejected = _rows(out / "rejected.csv")
    assert [(r["row"], r["column"]) for r in rejected] == [
        ("4", ""), ("7", "EI_Nm2"), ("8", "track"), ("9", "id"), ("10", "damping_ratio")]
    # F3 is a valid row the check refuses (railbridge.guards: LM71 deflection over L/10): reported, no verdict
    assert rejected[0]["id"] == "F3" and "over a tenth of the 20 m span" in rejected[0]["reason"]
    bridges = {r["id"]: r for r in _rows(out / "bridges.csv")}
    assert list(bridges) == ["F1", "F2", "F3", "F4", "F5"]
    assert bridges["F3"]["verdict"] == "not checked"
    assert {r["id"] for r in _rows(out / "fleet.csv")} == {"F1", "F2", "F4", "F5"}


def test_verdicts_decisions_and_bands(serial):
    _, out, _ = serial
    b = {r["id"]: r for r in _rows(out / "bridges.csv")}
    assert b["F2"]["dynamic_analysis"] == "not required" and b["F2"]["n0_band"] == "within"
    assert b["F2"]["verdict"] == "pass" and b["F2"]["governing_train"] == ""
    assert b["F5"]["n0_band"] == "below" and b["F5"]["dynamic_analysis"] == "required"
    assert b["F4"]["continuous"] == "yes" and b["F4"]["dynamic_analysis"] == "required"
    rows = _rows(out / "fleet.csv")
    assert list(rows[0])[:6] == ["id", "train", "max_acceleration_ms2", "speed_kmh", "utilisation", "verdict"]
    f2 = [r for r in rows if r["id"] == "F2"]
    assert [r["train"] for r in f2] == ["HSLM-A1", "HSLM-A2"]
    assert all(r["verdict"] == "no dynamic analysis needed" and r["max_acceleration_ms2"] == "" for r in f2)
    for r in rows:
        if r["max_acceleration_ms2"]:
            a, lim = float(r["max_acceleration_ms2"]), float(r["acceleration_limit_ms2"])
            assert float(r["utilisation"]) == a / lim
            assert r["verdict"] == ("pass" if a <= lim else "fail")
            assert 144.0 <= float(r["speed_kmh"]) <= 1.2 * float(b[r["id"]]["line_speed_kmh"]) + 1e-9
    # the bridge's governing train is the one of the largest acceleration
    f1 = [r for r in rows if r["id"] == "F1"]
    top = max(f1, key=lambda r: float(r["max_acceleration_ms2"]))
    assert b["F1"]["governing_train"] == top["train"] and b["F1"]["max_acceleration_ms2"] == top["max_acceleration_ms2"]
    html = (out / "fleet.html").read_text(encoding="utf-8")
    assert html.count("data:image/png;base64,") == 2 and "Failing bridges" in html
    assert html.index('id="failing"') < html.index('id="figures"') < html.index('id="others"')


@pytest.mark.parametrize("header, words", [
    ("id,spans_m,EI_Nm2,mass_kg_per_m,damping_ratio,track", ["missing column line_speed_kmh"]),
    ("id,spans_m,EI_Nm2,mass_kg_per_m,track,line_speed_kmh", ["damping_ratio or bridge_type"]),
    ("id,spans_m,EI_Nm2,mass_kg_per_m,damping_ratio,track,line_speed_kmh,speed",
     ["unknown column 'speed'", "allowed columns: id, spans_m", "support_stiffness_N_per_m"]),
    ("id,span_m,EI_Nm2,mass_kg_per_m,damping_ratio,track,line_speed_kmh", ["'span_m'", "did you mean 'spans_m'"]),
])
def test_column_errors_before_anything_runs(tmp_path, capsys, header, words):
    inv = tmp_path / "inv.csv"
    inv.write_text(header + "\nX,10,1e10,1e4,0.01,ballasted,200\n", encoding="utf-8")
    out = tmp_path / "out"
    assert main(["fleet", str(inv), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(inv) in err and all(w in err for w in words), err
    assert not out.exists()


def test_row_parsing(tmp_path):
    text = "\ufeff" + "\n".join([
        "# a comment row", HEADER, "", "A,20+25+20,1e11,15000,,prestressed-concrete,ballasted,300,5e9",
        "# another", "B,10,1e10,1e4,0.01,,direct-fastening,200,,extra", "C,10,1e10,1e4,0.01,,ballasted,100,",
        "D,10,1e10,1e4,,,ballasted,200,", "E,10,\"1,5e10\",1e4,0.01,,ballasted,200,", "F,10,1e3,1e4,0.01,,ballasted,200,",
        "G,10,1e10,1e4,0.2,,ballasted,200,1e6"])
    p = tmp_path / "x.csv"
    p.write_text(text, encoding="utf-8")  # with a spreadsheet's byte-order mark
    inv = read_inventory(p)
    a = inv.bridges[0]
    assert a.row == 4 and a.spans == (20.0, 25.0, 20.0) and a.continuous and a.support_stiffness == 5e9
    errs = {e.id: e for e in inv.rejected}
    assert errs["B"].row == 6 and "more than the 9 columns" in errs["B"].message
    assert errs["C"].column == "line_speed_kmh" and "exceed 120" in errs["C"].message
    assert errs["D"].column == "damping_ratio" and "bridge_type" in errs["D"].message
    assert errs["E"].column == "EI_Nm2" and "thousands" in errs["E"].message
    assert errs["F"].column == "EI_Nm2" and "far below any railway bridge" in errs["F"].message
    g = next(b for b in inv.bridges if b.id == "G")  # accepted with warnings
    assert any("per cent" in w for w in g.warnings) and any("MN/m" in w for w in g.warnings)
    assert str(errs["C"]).startswith(f"{p}, row 7 (id C), column line_speed_kmh: ")
    with pytest.raises(CaseError, match="no bridge rows"):
        parse_inventory(HEADER + "\n", source="x.csv")


def test_hslm_is_hslm_b_below_7_m():
    """EN 1991-2 6.4.6.1.1: "HSLM" on a simply supported span below 7 m is HSLM-B (issue 22;
    it was left out while HSLM-B was not implemented); continuous decks and 7 m keep HSLM-A."""
    from railbridge.checks.design import design_trains

    inv = parse_inventory("\n".join([HEADER, "S,6,1e9,8000,0.02,,ballasted,250,", "C,6+6,1e9,8000,0.02,,ballasted,250,",
                                      "L,7,1e9,8000,0.02,,ballasted,250,"]), source="x.csv")
    s, c, l = inv.bridges
    both = fleet.FleetSettings(("HSLM", "ICE2"))
    trains, notes = fleet.bridge_trains(s, both)
    assert trains == ("HSLM", "ICE2") and "HSLM-B" in notes[0]
    assert fleet.bridge_trains(c, both) == (("HSLM", "ICE2"), ())  # continuous: HSLM-A applies
    assert fleet.bridge_trains(l, both) == (("HSLM", "ICE2"), ())
    case = fleet.bridge_case(s, both)
    names = [t.name for t in design_trains(case.design, Path("."), bridge=case.bridge)]
    # 6 m lies between the tabulated 5.8 m (N 15, d 3.5) and 6.5 m (N 10, d 3.5): both run
    assert names == ["HSLM-B (N = 15, d = 3.5 m)", "HSLM-B (N = 10, d = 3.5 m)", "ICE2"]
    long = fleet.bridge_case(l, both)
    assert len(design_trains(long.design, Path("."), bridge=long.bridge)) == 11


def test_record_names_are_safe_file_names():
    assert record_stem("BR-0001") == "BR-0001"
    a, b = record_stem("A/B 1"), record_stem("A:B 1")
    assert a != b and "/" not in a and a.startswith("A_B_1-")


# --- executors and resuming ---------------------------------------------------------------------------------------


def test_worker_processes_give_identical_files(serial, tmp_path):
    inv, out, _ = serial
    two = tmp_path / "two"
    _run(inv, two, "--workers", "2")
    for name in ("fleet.csv", "bridges.csv", "rejected.csv"):
        assert (two / name).read_bytes() == (out / name).read_bytes(), name


def test_dask_local_cluster_gives_identical_files(serial, tmp_path):
    distributed = pytest.importorskip("distributed")
    inv, out, _ = serial
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        _run(inv, tmp_path / "dask", "--scheduler", cluster.scheduler_address)
    assert (tmp_path / "dask" / "fleet.csv").read_bytes() == (out / "fleet.csv").read_bytes()


def test_interrupted_fleet_resumes_and_gives_identical_files(serial, tmp_path, monkeypatch):
    inv, out, _ = serial
    calls = []
    original = fleet.check_bridge

    def counted(case, *a):
        if len(calls) == 2 and interrupt:
            raise KeyboardInterrupt  # Ctrl-C while the third bridge runs
        calls.append(case.title)
        return original(case, *a)

    monkeypatch.setattr(fleet, "check_bridge", counted)
    d = tmp_path / "resumed"
    interrupt = True
    _run(inv, d, "--workers", "1", expect=130)
    assert sorted(p.stem for p in (d / "bridges").glob("*.json")) == sorted(calls) and len(calls) == 2
    assert not (d / "fleet.csv").exists()
    interrupt, calls[:] = False, []
    _run(inv, d, "--workers", "1")
    assert calls == ["F3", "F4", "F5"]  # the two finished bridges were not checked again
    for name in ("fleet.csv", "bridges.csv", "rejected.csv"):
        assert (d / name).read_bytes() == (out / name).read_bytes(), name
    # interrupted after k bridges = their records alone: those deleted are checked again
    (d / "bridges" / "F1.json").unlink()
    (d / "bridges" / "F4.json").unlink()
    calls[:] = []
    _run(inv, d, "--workers", "1")
    assert calls == ["F1", "F4"] and (d / "fleet.csv").read_bytes() == (out / "fleet.csv").read_bytes()
    # the same bridges moved in the file (and the file moved): nothing to redo
    moved = _inventory(tmp_path / "elsewhere", rows=[*reversed(GOOD), *BAD])
    settings = fleet.FleetSettings(("HSLM-A1", "HSLM-A2"), 10.0, 2.0)
    assert fleet.plan_fleet(read_inventory(moved), d, settings).todo == ()
    # other settings: every bridge again
    calls[:] = []
    _run(inv, d, "--workers", "1", "--refine-kmh", "4")
    assert calls == ["F1", "F2", "F3", "F4", "F5"]


# --- item 5: fleet and check give the same governing values ------------------------------------------------------


CASE_F1 = """
title = "F1 by hand"

[bridge]
spans = [12.0]
E = 8e9
I = 1.0
mass = 12000.0

[bridge.damping]
ratio = 0.02

[train]
name = "HSLM-A1"

[design]
line_speed_kmh = 250.0
track = "direct-fastening"
trains = ["HSLM-A1", "HSLM-A2"]
step_kmh = 10.0
refine_kmh = 2.0

[analysis]
integrator = "newmark"
dt = 0.001
speeds_kmh = { start = 144, stop = 300, step = 10 }
free_vibration = 1.0
"""


def _check(case: Path, out: Path, capsys) -> dict:
    rc = main(["check", str(case), "--out", str(out)])
    capsys.readouterr()
    assert rc in (0, 1)
    return json.loads((out / "check.json").read_text(encoding="utf-8"))


def test_fleet_and_check_give_the_same_governing_values(serial, tmp_path, capsys):
    """Bridge F1 written by hand as a case file: `railbridge check` gives the fleet's maximum
    acceleration, its speed and the utilisation of every train, and the bridge's, exactly."""
    _, out, _ = serial
    case = tmp_path / "f1.toml"
    case.write_text(CASE_F1, encoding="utf-8")
    r = _check(case, tmp_path / "check", capsys)
    rows = {row["train"]: row for row in _rows(out / "fleet.csv") if row["id"] == "F1"}
    assert set(rows) == {run["train"] for run in r["runs"]} == {"HSLM-A1", "HSLM-A2"}
    for run in r["runs"]:
        row = rows[run["train"]]
        assert float(row["max_acceleration_ms2"]) == run["max_acceleration_ms2"]
        assert float(row["speed_kmh"]) == run["speed_max_acceleration_kmh"]
        assert float(row["max_displacement_m"]) == run["max_displacement_m"]
    acc = next(c for c in r["checks"] if c["clause"] == "EN 1990 A2.4.4.2.1")
    b = next(row for row in _rows(out / "bridges.csv") if row["id"] == "F1")
    assert float(b["max_acceleration_ms2"]) == acc["value"]
    assert float(b["acceleration_utilisation"]) == acc["utilisation"]
    assert float(b["utilisation"]) == max(c["utilisation"] for c in r["checks"] if c["status"] in ("pass", "fail"))
    assert b["verdict"] == ("pass" if r["passed"] else "fail")
    assert float(b["n0_hz"]) == r["bridge"]["f1_hz"]
    # the case file the fleet wrote beside the record reads to the same check
    r2 = _check(out / "bridges" / "F1.toml", tmp_path / "check2", capsys)
    assert [(x["max_acceleration_ms2"], x["speed_max_acceleration_kmh"]) for x in r2["runs"]] == \
        [(x["max_acceleration_ms2"], x["speed_max_acceleration_kmh"]) for x in r["runs"]]
    # the same checks, but for the moment and shear comparison with LM71: the fleet screens
    # without internal forces (a second modal pass), and its case file says so
    forces = lambda c: c["id"] in ("sagging-moment", "shear")  # noqa: E731
    assert [c for c in r2["checks"] if not forces(c)] == [c for c in r["checks"] if not forces(c)]
    assert [(c["id"], c["note"]) for c in r2["checks"] if forces(c)] == \
        [(i, "not checked: [analysis] internal_forces = false") for i in ("sagging-moment", "shear")]
    assert [c["quantity"].split(":")[0] for c in r["checks"] if forces(c)] == ["sagging moment", "shear"]


def test_written_case_files_read_back_to_the_fleet_case(serial):
    """Every bridge's case file loads to the case the fleet checked: equal but for the damping's
    note of where it came from."""
    import dataclasses

    from railbridge.io.case_file import load_case

    inv, out, _ = serial
    settings = fleet.FleetSettings(("HSLM-A1", "HSLM-A2"), 10.0, 2.0)
    for b in read_inventory(inv).bridges:
        case = fleet.bridge_case(b, settings)
        back = load_case(out / "bridges" / f"{b.id}.toml")
        damping = dataclasses.replace(back.bridge.damping, source=case.bridge.damping.source)
        assert dataclasses.replace(back, bridge=dataclasses.replace(back.bridge, damping=damping)) == case, b.id


# --- the bundled example inventory --------------------------------------------------------------------------------


def test_example_inventory_is_bundled_valid_and_reproducible(tmp_path, capsys):
    assert main(["example", "inventory", "--out", str(tmp_path)]) == 0
    path = tmp_path / "inventory.csv"
    assert capsys.readouterr().out.strip() == str(path)
    bundled = Path(railbridge.__path__[0]) / "examples" / "inventory.csv"
    assert path.read_bytes() == bundled.read_bytes()
    inv = read_inventory(path)
    assert len(inv.bridges) == 300 and not inv.rejected
    spans = [b.span for b in inv.bridges]
    assert min(spans) == 5.0 and max(spans) <= 50.0
    assert {b.track for b in inv.bridges} == {"ballasted", "direct-fastening"}
    assert sum(b.continuous for b in inv.bridges) > 10
    assert {160.0, 350.0} <= {b.line_speed_kmh for b in inv.bridges}
    spec = importlib.util.spec_from_file_location("make_inventory", ROOT / "benchmarks" / "make_inventory.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.inventory_text(300) == bundled.read_text(encoding="utf-8")  # the committed file is the script's


def test_screening_gives_the_verdicts_of_the_full_check(serial, tmp_path):
    """`--screen`: every bridge's verdict is the full check's; the trains run (the likeliest
    to fail first) until one fails, and each train run has the full check's verdict: a failing
    one stops at its first passage above the limit (fewer speeds), a passing one runs every
    speed of the full check and has its acceleration bit for bit; the trains after the one that
    fails a bridge are not run; no dynamic factors."""
    inv, out, _ = serial
    scr = tmp_path / "screen"
    _run(inv, scr, "--screen")
    b_full, b_scr = _rows(out / "bridges.csv"), _rows(scr / "bridges.csv")
    assert [(r["id"], r["verdict"]) for r in b_scr] == [(r["id"], r["verdict"]) for r in b_full]
    full, screened = _rows(out / "fleet.csv"), _rows(scr / "fleet.csv")
    assert [(r["id"], r["train"]) for r in screened] == [(r["id"], r["train"]) for r in full]
    ran = [(f, s) for f, s in zip(full, screened) if not s["verdict"].startswith("not run")]
    skipped = [(f, s) for f, s in zip(full, screened) if s["verdict"].startswith("not run")]
    assert all(f["verdict"] == s["verdict"] for f, s in ran)
    fails = [(f, s) for f, s in ran if f["verdict"] == "fail"]
    passes = [(f, s) for f, s in ran if f["verdict"] == "pass"]
    assert fails and passes and skipped
    for f, s in fails:  # the first exceedance found: above the limit, at most the full maximum
        assert float(s["acceleration_limit_ms2"]) < float(s["max_acceleration_ms2"]) <= float(f["max_acceleration_ms2"])
        assert int(s["n_speeds"]) < int(f["n_speeds"])
    for f, s in passes:
        assert s["max_acceleration_ms2"] == f["max_acceleration_ms2"] and s["n_speeds"] == f["n_speeds"]
        assert s["phi_dyn"] == ""
    for f, s in skipped:  # only on failing bridges, after the train that failed them
        assert next(b for b in b_full if b["id"] == s["id"])["verdict"] == "fail"
        assert s["max_acceleration_ms2"] == "" and "fails on" in s["verdict"]
    assert json.loads((scr / "fleet.json").read_text())["settings"]["screen"] is True
    assert "screen" not in json.loads((out / "fleet.json").read_text())["settings"]
    # a screened folder's records are not those of a full check: rerun without --screen recomputes
    again = tmp_path / "again"
    import shutil

    shutil.copytree(scr, again)
    _run(inv, again)
    assert (again / "fleet.csv").read_bytes() == (out / "fleet.csv").read_bytes()


def test_screening_of_a_bridge_a_static_check_fails_runs_no_train(tmp_path):
    """A bridge whose L/600 deflection check fails: the screening runs no train (the bridge
    fails whatever they give), says so on each train's row and in the acceleration row, and
    gives the full check's bridge verdict and deflection check."""
    # 12 m, EI 1e9 N m^2: LM71 x Phi sags about 0.1 m, five times L/600 (the check does not
    # refuse it: far below span/10), f1 3.2 Hz at 250 km/h: a dynamic analysis is required
    inv = _inventory(tmp_path, ["S1,12,1e9,12000,0.02,,direct-fastening,250,"])
    full, scr = tmp_path / "full", tmp_path / "screen"
    _run(inv, full, "--workers", "1")
    _run(inv, scr, "--workers", "1", "--screen")
    (bf,), (bs,) = _rows(full / "bridges.csv"), _rows(scr / "bridges.csv")
    assert bf["verdict"] == bs["verdict"] == "fail"
    assert float(bs["deflection_utilisation"]) > 1.0 and bs["deflection_utilisation"] == bf["deflection_utilisation"]
    assert bs["acceleration_utilisation"] == "" and bs["governing_train"] == ""
    rows = _rows(scr / "fleet.csv")
    assert [r["train"] for r in rows] == ["HSLM-A1", "HSLM-A2"]
    assert all(r["verdict"] == "not run: the bridge fails on EN 1990 A2.4.4.2.3 (vertical deflection, LM71 × Φ)"
               and r["max_acceleration_ms2"] == "" for r in rows)
    rec = json.loads(next((scr / "bridges").glob("*.json")).read_text(encoding="utf-8"))
    acc = next(c for c in rec["result"]["checks"] if c["id"] == "deck-acceleration")
    assert acc["status"] == "not checked" and "fails on EN 1990 A2.4.4.2.3" in acc["note"]
    assert rec["result"]["runs"] == [] and rec["result"]["screened"]["not_run"] == ["HSLM-A1", "HSLM-A2"]
