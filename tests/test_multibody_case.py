"""Multibody trains from the command line: a case file with ``model = "multibody"``, sweeps
on worker processes and resumed, and ``railbridge check`` with car-body comfort (issue 13)."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from railbridge.cli import main
from railbridge.io.results import read_histories

CASE = """title = "Reference viaduct, AVE S-103 multibody"
[bridge]
spans = [23.5]
E = 40e9
I = 0.4835
mass = 21080.0
bridge_type = "prestressed-concrete"
[train]
name = "AVE-S103"
model = "multibody"
[analysis]
integrator = "hht-alpha"
alpha = -0.05
dt = 0.001
speeds_kmh = { start = 230, stop = 250, step = 5 }
free_vibration = 0.5
[[output]]
name = "midspan"
x = 11.75
"""

CHECK = CASE + """[design]
line_speed_kmh = 200.0
track = "ballasted"
trains = ["AVE-S103", "Talgo350"]
start_speed_kmh = 180.0
step_kmh = 10.0
refine_kmh = 5.0
"""


def call(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def case_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("mb") / "mb.toml"
    p.write_text(CASE, encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def serial(case_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "out"
    rc, printed, err = call("sweep", case_file, "--out", out, "--no-plots", "--workers", "1")
    assert rc == 0, err
    return out, printed


def test_multibody_sweep_reports_car_body_acceleration(serial):
    out, printed = serial
    assert "max car-body acceleration b_v" in printed and "comfort" in printed
    header = (out / "envelope.csv").read_text().splitlines()[0].split(",")
    assert "max_body_acceleration_ms2" in header and "max_sprung_acceleration_ms2" not in header
    s = json.loads((out / "summary.json").read_text())
    assert s["vehicles"]["model"] == "multibody" and s["vehicles"]["n_cars"] == 8
    assert s["vehicles"]["n_dof_with_vehicles"] - s["model"]["n_dof"] == 80
    g = s["vehicles_governing"]
    assert g["max_sprung_acceleration_ms2"] is None and g["max_body_acceleration_ms2"] > 0
    ds = read_histories(out / "histories.nc")
    # the histories of the governing speeds are kept (histories = "governing"), the car-body
    # acceleration's among them: its maximum is the governing one
    assert 1 <= ds.sizes["speed_kmh"] < 5 and ds["body_acceleration_max"].shape == (ds.sizes["speed_kmh"], 8, 3)
    assert float(ds["body_acceleration_max"].max()) == pytest.approx(g["max_body_acceleration_ms2"], rel=1e-12)


def test_workers_give_the_serial_result_bit_for_bit(case_file, serial, tmp_path):
    out = tmp_path / "par"
    rc, _, err = call("sweep", case_file, "--out", out, "--no-plots", "--workers", "2")
    assert rc == 0, err
    assert (out / "envelope.csv").read_bytes() == (serial[0] / "envelope.csv").read_bytes()


def test_a_resumed_multibody_sweep_reuses_its_records(case_file, serial, tmp_path):
    """The per-speed records keep the car-body maxima: a finished folder reruns nothing and
    gives the same envelope."""
    import shutil

    out = tmp_path / "again"
    shutil.copytree(serial[0], out)
    rc, printed, err = call("sweep", case_file, "--out", out, "--no-plots", "--workers", "1")
    assert rc == 0, err
    assert "(integration 0.00 s)" in printed  # nothing integrated again
    assert (out / "envelope.csv").read_bytes() == (serial[0] / "envelope.csv").read_bytes()


def test_check_assesses_car_body_comfort(tmp_path):
    """With model = "multibody" the design trains with cars run as cars and b_v is checked
    against Table A2.9; a train without cars is named as not covered."""
    p = tmp_path / "check.toml"
    p.write_text(CHECK, encoding="utf-8")
    rc, printed, err = call("check", p, "--out", tmp_path / "check")
    assert rc in (0, 1), err
    r = json.loads((tmp_path / "check" / "check.json").read_text())
    comfort = [c for c in r["checks"] if "Table A2.9" in c["clause"]]
    assert len(comfort) == 1 and comfort[0]["status"] in ("pass", "fail")
    assert np.isfinite(comfort[0]["value"]) and "AVE-S103" in comfort[0]["governing"]
    assert "Talgo350" in comfort[0]["governing"]  # not covered: no car bodies
    models = {x["train"]: x["model"] for x in r["runs"]}
    assert models["AVE-S103"] == "multibody" and models["Talgo350"] == "moving-loads"


def test_dask_cluster_gives_the_serial_result(case_file, serial, tmp_path):
    """A multibody sweep on a 2-worker Dask LocalCluster (127.0.0.1): the serial files."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  host="127.0.0.1") as cluster:
        out = tmp_path / "dask"
        rc, _, err = call("sweep", case_file, "--out", out, "--no-plots", "--scheduler", cluster.scheduler_address)
    assert rc == 0, err
    assert (out / "envelope.csv").read_bytes() == (serial[0] / "envelope.csv").read_bytes()
