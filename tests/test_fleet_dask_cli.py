"""`railbridge fleet` on a real multi-process Dask cluster: a scheduler and two workers started
as separate processes with the ``dask`` command line (as README "Inventory checks" shows), the
fleet submitted with ``--scheduler``, and one worker killed (SIGKILL) while it runs.  Dask
reschedules the killed worker's bridge, its nanny starts a new worker, and the fleet finishes
with every bridge checked: ``fleet.csv`` and ``bridges.csv`` byte for byte those of a run in
one process (nothing lost, nothing computed differently)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from test_fleet import GOOD, TRAINS, _inventory, _run

pytestmark = pytest.mark.slow  # three processes started and stopped: ~20 s

# ten bridges that all need a dynamic analysis (each a few seconds of modal passages)
ROWS = [row for row in GOOD if not row.startswith(("F2", "F3"))] + [
    f"D{i},{10 + 2 * i},{6e9 + 1e9 * i:.3g},{11000 + 500 * i},0.015,,ballasted,250," for i in range(7)]


def _dask(*args, log: Path) -> subprocess.Popen:
    exe = Path(sys.executable).with_name("dask")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    return subprocess.Popen([*cmd, *args], stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True)


def _stop(p: subprocess.Popen) -> None:
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGTERM)
        try:
            p.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def test_fleet_on_a_dask_cli_cluster_survives_a_killed_worker(tmp_path):
    distributed = pytest.importorskip("distributed")
    if shutil.which("dask", path=str(Path(sys.executable).parent)) is None:
        pytest.skip("no `dask` command beside this Python")
    inv = _inventory(tmp_path, ROWS)
    serial = tmp_path / "serial"
    _run(inv, serial, "--workers", "1")

    sched_file = tmp_path / "scheduler.json"
    procs = [_dask("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                   "--scheduler-file", str(sched_file), log=tmp_path / "scheduler.log")]
    try:
        deadline = time.time() + 60
        while not sched_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for i in range(2):  # two worker processes, each under its nanny, one thread each
            procs.append(_dask("worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                               "--host", "127.0.0.1", log=tmp_path / f"worker{i}.log"))
        with distributed.Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
            pids = list(client.run(os.getpid).values())
            out = tmp_path / "dask"
            fleet = subprocess.Popen([sys.executable, "-m", "railbridge.cli", "fleet", str(inv), "--out", str(out), *TRAINS,
                                      "--scheduler", address], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True)
            # kill one worker once the first bridges are written (the others are then running)
            deadline = time.time() + 120
            while time.time() < deadline and len(list((out / "bridges").glob("*.json"))) < 2 \
                    and fleet.poll() is None:
                time.sleep(0.05)
            assert fleet.poll() is None, "the fleet finished before a worker could be killed"
            os.kill(pids[0], signal.SIGKILL)
            stdout, stderr = fleet.communicate(timeout=600)
            assert fleet.returncode == 0, stderr
            assert "on 2 Dask workers" in stdout
            client.wait_for_workers(2, timeout=60)
            assert pids[0] not in client.run(os.getpid).values()  # the nanny started a new worker
    finally:
        for p in reversed(procs):
            _stop(p)
    for name in ("fleet.csv", "bridges.csv", "rejected.csv"):
        assert (out / name).read_bytes() == (serial / name).read_bytes(), name
    assert len(list((out / "bridges").glob("*.json"))) == len(ROWS)
