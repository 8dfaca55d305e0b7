"""Careless users, round two (issue 23 items 4-6): nothing written outside the output folder,
unreadable result files named, unbounded runs bounded up front, interruptions without
tracebacks or hangs, progress in pipes.

The bad inputs follow tests/test_bad_inputs.py: the command line in-process in a folder of
valid inputs and earlier results; exit 2, no traceback, the culprit named, every file in
the folder unchanged.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from railbridge import executors
from railbridge.cli import common, main
from railbridge.model.analysis import OutputPoint, check_label
from test_bad_inputs import BASE, STUDY, TRACK, _call, _tree, edit, workspace  # noqa: F401 (fixture)

ROOT = Path(__file__).resolve().parents[1]
CHECK = (ROOT / "src/railbridge/examples/stiff-15m-check.toml").read_text(encoding="utf-8")
INVENTORY = (ROOT / "src/railbridge/examples/inventory.csv").read_text(encoding="utf-8")
GROUPS = """name = "long"
[[groups]]
x0 = 0.0
pitch = 26.4
count = {count}
offsets = [0.0, 3.0, 20.0, 23.0]
load = 170e3
"""
SWEEP = ("sweep", "bad.toml", "--out", "prev", "--no-plots", "--workers", "1")
TWO_SPEEDS = BASE.replace("speeds_kmh = [250.0]", "speeds_kmh = [200.0, 250.0]")


def _cut(path: Path) -> bytes:
    data = path.read_bytes()
    return data[: len(data) // 2]


# (id, argv, {file: content} written before the run (bytes, text, or a function of the
# earlier results folder giving its new content), words the message holds)
CASES = [
    # --- output names are labels, never paths (nothing written outside the folder)
    ("output-name-parent", SWEEP, {"bad.toml": edit(BASE, 'name = "midspan"', 'name = "../../escaped"')},
     ["output[0].name", "path separator", "'/'"]),
    ("output-name-backslash", SWEEP, {"bad.toml": edit(BASE, 'name = "midspan"', 'name = "a\\\\b"')},
     ["output[0].name", "path separator"]),
    ("output-name-absolute", SWEEP, {"bad.toml": edit(BASE, 'name = "midspan"', 'name = "/tmp/x"')},
     ["output[0].name", "path separator"]),
    ("output-name-dots", SWEEP, {"bad.toml": edit(BASE, 'name = "midspan"', 'name = ".."')}, ["output[0].name", "'..'"]),
    ("output-name-empty", SWEEP, {"bad.toml": edit(BASE, 'name = "midspan"', 'name = ""')},
     ["output[0].name", "non-empty"]),
    ("output-name-colon", SWEEP, {"bad.toml": edit(BASE, 'name = "midspan"', 'name = "a:b"')},
     ["output[0].name", "':'"]),
    ("output-name-device", SWEEP, {"bad.toml": edit(BASE, 'name = "midspan"', 'name = "NUL"')},
     ["output[0].name", "device name"]),
    # --- empty output names on the command line (Path("") is the current folder)
    ("run-out-empty", ("run", "case.toml", "--speed-kmh", "250", "--out", ""), {}, ["--out", "empty folder name"]),
    ("sweep-out-empty", ("sweep", "case.toml", "--out", ""), {}, ["--out", "empty folder name"]),
    ("study-out-empty", ("study", "study.toml", "--out", " "), {}, ["--out", "empty folder name"]),
    ("check-out-empty", ("check", "check.toml", "--out", ""), {}, ["--out", "empty folder name"]),
    ("compare-out-empty", ("compare", "prev", "--out", ""), {}, ["--out", "empty file name"]),
    ("example-out-empty", ("example", "reference-viaduct", "--out", ""), {}, ["--out", "empty folder name"]),
    # --- unreadable result files: named, exit 2 (they were "internal error", exit 1)
    ("plot-summary-truncated", ("plot", "prev"), {"prev/summary.json": _cut}, ["prev/summary.json", "truncated"]),
    ("plot-summary-garbage", ("plot", "prev"), {"prev/summary.json": "garbage\n"}, ["prev/summary.json", "corrupt"]),
    ("plot-summary-not-object", ("plot", "prev"), {"prev/summary.json": "[1, 2]\n"},
     ["prev/summary.json", "JSON object"]),
    ("plot-summary-unfinished", ("plot", "prev"),
     {"prev/summary.json": lambda p: p.read_text().replace('"complete": true', '"complete": false').encode()},
     ["DIR", "unfinished sweep"]),
    ("plot-histories-truncated", ("plot", "prev"), {"prev/histories.nc": _cut}, ["prev/histories.nc", "truncated"]),
    ("plot-histories-garbage", ("plot", "prev"), {"prev/histories.nc": "garbage\n"}, ["prev/histories.nc", "corrupt"]),
    ("plot-envelope-cut", ("plot", "prev"), {"prev/envelope.csv": _cut}, ["prev/envelope.csv", "cut short"]),
    ("compare-histories-garbage", ("compare", "prev", "--out", "c.png"), {"prev/histories.nc": b"\x00" * 100},
     ["prev/histories.nc", "corrupt"]),
    ("compare-envelope-garbage", ("compare", "prev", "--out", "c.png"), {"prev/envelope.csv": "a,b\n1\n"},
     ["prev/envelope.csv", "corrupt"]),
    ("report-study-json-truncated", ("report", "sprev"), {"sprev/study.json": _cut}, ["sprev/study.json", "truncated"]),
    ("plot-study-json-garbage", ("plot", "sprev"), {"sprev/study.json": "garbage\n"}, ["sprev/study.json", "corrupt"]),
    ("report-case-summary-garbage", ("report", "sprev"), {"sprev/cases/40000000000.0/summary.json": "{"},
     ["summary.json", "corrupt"]),
    # --- runs bounded up front (--force where a big run is deliberate)
    ("design-step-tiny", ("check", "bad.toml"), {"bad.toml": edit(CHECK, "[design]\n", "[design]\nstep_kmh = 0.001\n")},
     ["design.step_kmh", "speeds per train", "--force"]),
    ("design-step-absurd", ("check", "bad.toml"), {"bad.toml": edit(CHECK, "[design]\n", "[design]\nstep_kmh = 1e-9\n")},
     ["design.step_kmh", "speeds per train"]),
    ("design-refine-tiny", ("check", "bad.toml"),
     {"bad.toml": edit(CHECK, "[design]\n", "[design]\nrefine_kmh = 1e-12\n")}, ["design.refine_kmh", "at least 0.01"]),
    ("design-line-speed-absurd", ("check", "bad.toml"),
     {"bad.toml": edit(CHECK, "line_speed_kmh = 160.0", "line_speed_kmh = 1e7")}, ["design", "line_speed_kmh"]),
    ("check-line-speed-option-absurd", ("check", "check.toml", "--line-speed-kmh", "1e7"), {},
     ["--line-speed-kmh", "beyond any railway"]),
    ("study-tolerance-tiny", ("study", "bad.toml", "--out", "prev"),
     {"bad.toml": STUDY + "\n[refine]\ntolerance_kmh = 1e-300\n"}, ["refine.tolerance_kmh", "at least 0.01"]),
    ("fleet-step-tiny", ("fleet", "inv.csv", "--out", "fl", "--step-kmh", "1e-5"), {"inv.csv": INVENTORY},
     ["--step-kmh", "speeds per train", "--force"]),
    ("fleet-refine-tiny", ("fleet", "inv.csv", "--out", "fl", "--refine-kmh", "1e-9"), {"inv.csv": INVENTORY},
     ["--refine-kmh", "at least 0.01"]),
    ("groups-count-huge", ("trains", "bad.toml"), {"bad.toml": GROUPS.format(count=1_000_000_000)},
     ["groups[0].count", "4000000000 axles"]),
    ("groups-count-long", ("trains", "bad.toml"), {"bad.toml": GROUPS.format(count=300)},
     ["groups[0].count", "1200 axles", "--force"]),
    # --- refused naming the culprit (they named dt, the deck mass or a missing key)
    ("crawling-speed-option", ("run", "case.toml", "--speed-kmh", "0.1", "--out", "prev"), {},
     ["--speed-kmh", "crawls at 0.1 km/h", "--force"]),
    ("crawling-speed-in-file", SWEEP, {"bad.toml": edit(BASE, "speeds_kmh = [250.0]", "speeds_kmh = [0.05, 250.0]")},
     ["analysis.speeds_kmh", "crawls"]),
    ("free-vibration-culprit", SWEEP, {"bad.toml": edit(BASE, "free_vibration = 1.0", "free_vibration = 1e5")},
     ["analysis.free_vibration", "is it in s"]),
    ("approach-length-huge", SWEEP, {"bad.toml": edit(TRACK, "approach_length = 15.0", "approach_length = 1e7")},
     ["track.approach_length", "approaches of 1e+07 m"]),
    ("sleeper-spacing-tiny", SWEEP, {"bad.toml": edit(TRACK, "approach_length = 15.0", "approach_length = 15.0\nd_s = 0.001")},
     ["track.d_s", "sleeper spacing of 0.001 m"]),
    ("sleeper-spacing-in-mm", SWEEP, {"bad.toml": edit(TRACK, "approach_length = 15.0", "approach_length = 15.0\nd_s = 600")},
     ["track.d_s", "600 mm"]),
    ("study-file-as-case", ("sweep", "study.toml", "--out", "prev"), {}, ["study.toml", "study file", "railbridge study"]),
    ("study-file-to-check", ("check", "study.toml"), {}, ["study file"]),
    ("case-file-as-study", ("study", "case.toml", "--out", "prev"), {}, ["case.toml", "case file, not a study file"]),
    ("case-file-as-inventory", ("fleet", "case.toml", "--out", "fl"), {}, ["case.toml", "not an inventory"]),
    ("inventory-as-case", ("sweep", "inv.csv", "--out", "prev"), {"inv.csv": INVENTORY}, ["inv.csv", "railbridge fleet"]),
]


@pytest.fixture(scope="module")
def earlier(tmp_path_factory):
    """A finished one-speed sweep (``prev``) and a finished two-case study (``sprev``)."""
    d = tmp_path_factory.mktemp("earlier2")
    (d / "case.toml").write_text(BASE, encoding="utf-8")
    (d / "study.toml").write_text(STUDY, encoding="utf-8")
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["run", str(d / "case.toml"), "--speed-kmh", "250", "--out", str(d / "prev"), "--no-plots"]) == 0
        assert main(["study", str(d / "study.toml"), "--out", str(d / "sprev"), "--workers", "1", "--no-plots"]) == 0
    return d


@pytest.mark.parametrize("name, argv, files, words", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_a_clear_error(name, argv, files, words, workspace, earlier, monkeypatch):  # noqa: F811
    shutil.copytree(earlier / "prev", workspace / "prev")
    shutil.copytree(earlier / "sprev", workspace / "sprev")
    for rel, content in files.items():
        p = workspace / rel
        if callable(content):
            content = content(p)
        (p.write_bytes if isinstance(content, bytes) else p.write_text)(content)
    monkeypatch.delenv("RAILBRIDGE_FORCE", raising=False)
    monkeypatch.chdir(workspace)
    before = _tree(workspace)
    outside = sorted(os.listdir(workspace.parent)), sorted(os.listdir(workspace.parent.parent))
    rc, out, err = _call(list(argv))
    assert rc == 2, (rc, out, err)
    assert "Traceback" not in err and "Traceback" not in out
    for w in words:
        assert w in err, f"{w!r} not in {err!r}"
    assert err.strip().splitlines()[-1].startswith("railbridge"), err
    assert _tree(workspace) == before, "the failing command changed files in the folder"
    assert (sorted(os.listdir(workspace.parent)), sorted(os.listdir(workspace.parent.parent))) == outside, \
        "the failing command wrote outside its folder"


def test_at_least_forty_distinct_cases():
    assert len({c[0] for c in CASES}) == len(CASES) >= 40


# --- output names -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["midspan", "span2_mid", "L_8", "deck x = 5.875 m", "Feldmitte-ü", "P(1)"])
def test_labels_accepted(name):
    assert OutputPoint(name, 1.0).name == name == check_label(name, "x")


@pytest.mark.parametrize("name", ["a/b", "a\\b", "..", ".x", "x.", " x", "", "   ", "a\x00b", "a\nb", "x" * 65,
                                  "com1", "a*b", 'a"b', "a|b", "a?b", "a<b", 3])
def test_labels_refused(name):
    with pytest.raises(ValueError):
        OutputPoint(name, 1.0)


def test_forced_long_train_is_read(workspace, monkeypatch):  # noqa: F811
    """The axle bound is lifted by RAILBRIDGE_FORCE (--force) for a deliberate long train."""
    (workspace / "long.toml").write_text(GROUPS.format(count=300), encoding="utf-8")
    monkeypatch.setenv("RAILBRIDGE_FORCE", "1")
    rc, out, err = _call(["trains", str(workspace / "long.toml")])
    assert rc == 0, err
    assert "1200 axles" in out


def test_sweep_into_a_folder_with_corrupt_results_recomputes(workspace, earlier, monkeypatch):  # noqa: F811
    """Resuming treats an unreadable file as missing: the sweep runs and rewrites it."""
    shutil.copytree(earlier / "prev", workspace / "prev")
    (workspace / "prev/histories.nc").write_bytes(b"garbage")
    (workspace / "prev/speeds.json").write_bytes(b"{")
    monkeypatch.chdir(workspace)
    rc, out, err = _call(["run", "case.toml", "--speed-kmh", "250", "--out", "prev", "--no-plots"])
    assert rc == 0, err
    from railbridge.io.results import read_histories

    assert float(read_histories(workspace / "prev/histories.nc")["speed_kmh"][0]) == 250.0


def test_full_disk_names_the_file(workspace, monkeypatch):  # noqa: F811
    """A write that fails for want of space (the OS error of write() names no file) is an
    error naming the file being written and the remedy, exit 2, no traceback."""
    import scipy.io

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    # histories.nc is written by scipy.io's netCDF writer (railbridge.io.histories_file)
    monkeypatch.setattr(scipy.io, "netcdf_file", full)
    monkeypatch.chdir(workspace)
    rc, out, err = _call(["sweep", "case.toml", "--out", "res", "--no-plots", "--workers", "1"])
    assert rc == 2 and "Traceback" not in err
    assert re.search(r"res/histories\.nc: No space left on device \(the disk or quota is full", err), err
    assert not list((workspace / "res").rglob("*.part")), "a temporary file was left behind"


def test_study_stops_on_a_full_disk(workspace, monkeypatch):  # noqa: F811
    """Every further case would meet a full disk too: the study stops at the first (not one
    failure per case)."""
    import railbridge.study as study_run

    calls = []

    def full(sc, out, tolerance, spectrum_kmh=None):
        calls.append(sc.id)
        raise OSError(errno.ENOSPC, "No space left on device", str(out / "histories.nc"))

    monkeypatch.setattr(study_run, "run_case", full)
    monkeypatch.chdir(workspace)
    rc, out, err = _call(["study", "study.toml", "--out", "st", "--workers", "1", "--no-plots"])
    assert rc == 2 and "No space left on device" in err and "Traceback" not in err
    assert len(calls) == 1


# --- interruptions ------------------------------------------------------------------------------------------------

def _sleep(seconds):
    time.sleep(seconds)
    return seconds


def _sigint_disposition(_):
    return signal.getsignal(signal.SIGINT) == signal.SIG_IGN


def test_workers_ignore_sigint():
    ex = executors.ProcessExecutor(1)
    try:
        assert dict(ex.map_unordered(_sigint_disposition, [(0,)])) == {0: True}
    finally:
        ex.close()


def test_interrupted_processes_end_at_once():
    """Ctrl-C while two workers run minute-long pieces: close() ends them at once (it waited
    for the pieces before), and the workers are gone."""
    ex = executors.ProcessExecutor(2)

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, 3.0)  # the workers have started and run by then
        with pytest.raises(KeyboardInterrupt):
            for _ in ex.map_unordered(_sleep, [(60,), (60,), (60,)]):
                pass
        procs = list(ex._pool._processes.values())
        t0 = time.monotonic()
        ex.close()
        assert time.monotonic() - t0 < 10.0
        assert procs and not any(p.is_alive() for p in procs)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)



def _large_result(_):
    import numpy as np

    return np.ones(8_000_000)  # 64 MB: a result is in the pipe most of the time


@pytest.mark.slow
def test_interrupted_maps_of_large_results_close_at_once(monkeypatch):
    """Ctrl-C while workers send large results, ten times at different moments: close()
    ends each pool within seconds, kills its workers and leaves no traceback in a thread.
    Before, a worker killed in the middle of sending left the pool's manager thread waiting
    for the rest of the message for ever (1 in 4 of these interruptions hung close()), and a
    future cancelled by the map made that thread fail with InvalidStateError."""
    import threading

    errors = []
    monkeypatch.setattr(threading, "excepthook", lambda a: errors.append(a.exc_value))

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    try:
        for trial in range(10):
            ex = executors.ProcessExecutor(2)
            signal.setitimer(signal.ITIMER_REAL, 0.8 + 0.13 * trial)
            with pytest.raises(KeyboardInterrupt):
                for _ in ex.map_unordered(_large_result, [(i,) for i in range(200)]):
                    pass
            procs = list(ex._pool._processes.values())
            closing = threading.Thread(target=ex.close, daemon=True)  # a hang fails the test
            closing.start()
            closing.join(20.0)
            assert not closing.is_alive(), f"close() hung after interruption {trial}"
            assert procs and not any(p.is_alive() for p in procs)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    time.sleep(0.5)  # a manager thread's failure would be reported by now
    assert errors == []

@pytest.mark.slow
def test_double_ctrl_c_on_a_parallel_sweep(tmp_path):
    """Two Ctrl-C (SIGINT to the process group, as a terminal sends it) while two worker
    processes integrate vehicle runs (seconds each): exit 130 within seconds, one message, no
    traceback of any process (before: every worker printed one, and the parent could wait for
    the running pieces, minutes, until a third Ctrl-C)."""
    case = tmp_path / "case.toml"
    case.write_text((ROOT / "src/railbridge/examples/reference-viaduct-interaction.toml").read_text(encoding="utf-8"),
                    encoding="utf-8")
    exe = Path(sys.executable).with_name("railbridge")
    # 81 vehicle runs: tens of seconds even on an idle machine, so it is still running at the Ctrl-C
    p = subprocess.Popen([str(exe), "sweep", str(case), "--out", str(tmp_path / "out"), "--workers", "2",
                          "--speeds-kmh", "140:300:2", "--no-plots"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, start_new_session=True)
    try:
        for line in p.stdout:
            if "local processes" in line:
                break
        time.sleep(6.0)  # the workers have started and integrate
        assert p.poll() is None, "the sweep ended before it was interrupted"
        os.killpg(p.pid, signal.SIGINT)
        time.sleep(0.2)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(p.pid, signal.SIGINT)
        t0 = time.monotonic()
        _, err = p.communicate(timeout=120)
        assert time.monotonic() - t0 < 15.0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "interrupted" in err


def test_study_interrupted_after_a_case_finished_on_disk_resumes_it(workspace, monkeypatch):  # noqa: F811
    """A case finished in its folder but not yet recorded in study.json when the study was
    interrupted (or study.json lost) is not run again, and the study says it resumes."""
    import railbridge.study as study_run

    monkeypatch.chdir(workspace)
    rc, out, err = _call(["study", "study.toml", "--out", "st", "--workers", "1", "--no-plots"])
    assert rc == 0, err
    before = {p: (workspace / "st/cases" / p / "histories.nc").read_bytes() for p in ("40000000000.0", "35000000000.0")}
    doc = json.loads((workspace / "st/study.json").read_text())
    for c in doc["cases"]:
        c["status"] = "pending"  # as written before the case's result reached the parent
    (workspace / "st/study.json").write_text(json.dumps(doc))
    ran = []
    monkeypatch.setattr(study_run, "run_case", lambda *a: ran.append(a) or {})
    rc, out, err = _call(["study", "study.toml", "--out", "st", "--workers", "1", "--no-plots"])
    assert rc == 0, err
    assert ran == []
    assert "resuming: 2 of 2 case(s) finished before in st, 0 to run" in out
    assert all(c["status"] == "done" for c in json.loads((workspace / "st/study.json").read_text())["cases"])
    for p, data in before.items():
        assert (workspace / "st/cases" / p / "histories.nc").read_bytes() == data
    # a case whose settings changed is run again
    (workspace / "study.toml").write_text(STUDY.replace("35e9", "30e9"), encoding="utf-8")
    rc, out, err = _call(["study", "study.toml", "--out", "st", "--workers", "1", "--no-plots"])
    assert len(ran) == 1 and "resuming: 1 of 2" in out


# --- progress off a terminal --------------------------------------------------------------------------------------

def test_sweep_progress_in_a_pipe(workspace, monkeypatch):  # noqa: F811
    monkeypatch.setattr(common, "PIPE_EVERY_S", 0.0)
    (workspace / "three.toml").write_text(BASE.replace("speeds_kmh = [250.0]", "speeds_kmh = [200.0, 225.0, 250.0]"),
                                          encoding="utf-8")
    monkeypatch.chdir(workspace)
    rc, out, err = _call(["sweep", "three.toml", "--out", "res", "--no-plots", "--workers", "1"])
    assert rc == 0, err
    assert re.search(r"\.\.\. 1 of 3 speeds done, \d+ s so far, about \d+ s left", out), out
    assert "2 of 3 speeds done" in out and "3 of 3" not in out  # the closing lines follow the last


def test_progress_lines_are_spaced_in_time(monkeypatch, capsys):
    clock = [0.0]
    monkeypatch.setattr(common.time, "monotonic", lambda: clock[0])
    p = common.progress(100, "bridges", unit="bridge", every_s=10.0)
    for _ in range(50):
        clock[0] += 1.0
        p.update()
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 5 and lines[0] == "  ... 10 of 100 bridges done, 10 s so far, about 90 s left"
    assert lines[-1].startswith("  ... 50 of 100 bridges done, 50 s so far, about 50 s left")


def test_fleet_progress_in_a_pipe(tmp_path, monkeypatch):
    from test_fleet import GOOD, TRAINS, _inventory

    monkeypatch.setattr(common, "PIPE_EVERY_S", 0.0)
    inv = _inventory(tmp_path, GOOD[:2])
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["fleet", str(inv), "--out", str(tmp_path / "fl"), *TRAINS, "--workers", "1"])
    assert rc == 0, err.getvalue()
    assert "... 1 of 2 bridges done" in out.getvalue()
