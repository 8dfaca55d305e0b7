"""Every bad input a careless user gives ends in a one-paragraph message and exit code 2.

Each case drives the command line in-process (``railbridge.cli.main``) in a folder holding a
valid case, a train file, a study file, a regular file and a folder of earlier results, and
asserts: exit code 2, no traceback, a message naming the culprit (option, key or file) and
what was expected, and that nothing in the folder was created, changed or removed.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
from pathlib import Path

import pytest

from conftest import example_text
from railbridge import executors
from railbridge.cli import main

# the bundled example with a single speed, so that nothing long runs if a guard were missing
BASE = example_text().replace("speeds_kmh = { start = 140, stop = 300, step = 5 }", "speeds_kmh = [250.0]")
assert "speeds_kmh = [250.0]" in BASE

TRACK = BASE.replace('model = "none"', 'model = "III"\napproach_length = 15.0')

TRAIN = """name = "mine"
[[axles]]
x = 0.0
load = 170e3
[[axles]]
x = 3.0
load = 170e3
"""

CARS = """name = "two cars"
[[cars]]
label = "A"
x = 0.0
count = 2
pitch = 25.0
body_mass = 32000.0
body_pitch_inertia = 1.97e6
bogie_spacing = 19.0
bogie_mass = 2615.0
bogie_pitch_inertia = 1476.0
wheelbase = 2.56
wheelset_mass = 1813.0
primary_stiffness = 2.4e6
primary_damping = 8e3
secondary_stiffness = 0.86e6
secondary_damping = 40e3
"""

STUDY = """title = "s"
case = "case.toml"
speeds_kmh = [250.0]
[[axis]]
name = "E"
key = "bridge.E"
values = [40e9, 35e9]
"""


def edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new)


def sub(section: str, line: str, text: str = BASE) -> str:
    """``text`` with ``line`` added at the top of ``[section]``."""
    return edit(text, f"[{section}]\n", f"[{section}]\n{line}\n")


SWEEP = ("sweep", "{bad}", "--out", "{prev}", "--no-plots", "--workers", "1")

# (id, argv, content of {bad} (a file written before the run) or None, words the message holds)
CASES = [
    # --- output folders and files, for every command that writes
    ("run-out-is-file", ("run", "{case}", "--speed-kmh", "250", "--out", "{file}"), None, ["--out", "existing file"]),
    ("run-out-under-file", ("run", "{case}", "--speed-kmh", "250", "--out", "{file}/sub"), None, ["--out", "is a file"]),
    ("sweep-out-is-file", ("sweep", "{case}", "--out", "{file}"), None, ["--out", "existing file"]),
    ("study-out-is-file", ("study", "{study}", "--out", "{file}"), None, ["--out", "existing file"]),
    ("check-out-is-file", ("check", "{check}", "--out", "{file}"), None, ["--out", "existing file"]),
    ("example-out-is-file", ("example", "reference-viaduct", "--out", "{file}"), None, ["--out", "existing file"]),
    ("example-would-overwrite", ("example", "reference-viaduct", "--out", "{edited}"), None, ["--force", "differs"]),
    ("example-unknown", ("example", "no-such-example"), None, ["no-such-example", "reference-viaduct"]),
    ("compare-out-is-folder", ("compare", "{prev}", "--out", "{prev}"), None, ["--out", "folder"]),
    ("compare-out-not-png", ("compare", "{prev}", "--out", "{tmp}/x.txt"), None, ["--out", ".png"]),
    ("report-not-a-folder", ("report", "{file}"), None, ["study.json"]),
    ("report-no-study", ("report", "{prev}"), None, ["study.json", "railbridge study"]),
    ("plot-missing-folder", ("plot", "{tmp}/nope"), None, ["nope", "no such folder"]),
    ("plot-not-a-folder", ("plot", "{file}"), None, ["not a folder"]),
    ("plot-incomplete", ("plot", "{empty}"), None, ["DIR", "no complete results", "missing"]),
    ("compare-missing-folder", ("compare", "{tmp}/nope", "--out", "{tmp}/c.png"), None, ["nope"]),
    # --- command-line numbers
    ("run-speed-inf", ("run", "{case}", "--speed-kmh", "inf", "--out", "{prev}"), None, ["--speed-kmh", "finite"]),
    ("run-speed-nan", ("run", "{case}", "--speed-kmh", "nan", "--out", "{prev}"), None, ["--speed-kmh", "finite"]),
    ("run-speed-negative", ("run", "{case}", "--speed-kmh", "-5", "--out", "{prev}"), None, ["--speed-kmh", "> 0"]),
    ("run-speed-zero", ("run", "{case}", "--speed-kmh", "0", "--out", "{prev}"), None, ["--speed-kmh", "> 0"]),
    ("run-speed-text", ("run", "{case}", "--speed-kmh", "fast", "--out", "{prev}"), None, ["--speed-kmh", "'fast'"]),
    ("run-speed-absurd", ("run", "{case}", "--speed-kmh", "100000", "--out", "{prev}"), None, ["100000", "km/h"]),
    ("sweep-speeds-inf", ("sweep", "{case}", "--speeds-kmh", "inf", "--out", "{prev}"), None, ["--speeds-kmh", "inf"]),
    ("sweep-speeds-zero-step", ("sweep", "{case}", "--speeds-kmh", "140:300:0", "--out", "{prev}"), None,
     ["--speeds-kmh", "step"]),
    ("sweep-speeds-reversed", ("sweep", "{case}", "--speeds-kmh", "300:140:5", "--out", "{prev}"), None,
     ["--speeds-kmh"]),
    ("sweep-speeds-tiny-step", ("sweep", "{case}", "--speeds-kmh", "140:300:1e-6", "--out", "{prev}"), None,
     ["--speeds-kmh"]),
    ("sweep-speeds-garbage", ("sweep", "{case}", "--speeds-kmh", "140-300", "--out", "{prev}"), None,
     ["--speeds-kmh", "140-300"]),
    ("sweep-workers-zero", ("sweep", "{case}", "--workers", "0", "--out", "{prev}"), None, ["--workers", ">= 1"]),
    ("sweep-workers-negative", ("sweep", "{case}", "--workers", "-1", "--out", "{prev}"), None, ["--workers", ">= 1"]),
    ("sweep-workers-text", ("sweep", "{case}", "--workers", "two", "--out", "{prev}"), None, ["--workers", "'two'"]),
    ("study-workers-zero", ("study", "{study}", "--workers", "0", "--out", "{prev}"), None, ["--workers", ">= 1"]),
    ("check-line-speed-zero", ("check", "{check}", "--line-speed-kmh", "0"), None, ["--line-speed-kmh", "> 0"]),
    ("check-line-speed-negative", ("check", "{check}", "--line-speed-kmh", "-5"), None, ["--line-speed-kmh", "> 0"]),
    ("check-line-speed-inf", ("check", "{check}", "--line-speed-kmh", "inf"), None, ["--line-speed-kmh", "finite"]),
    ("check-line-speed-no-design", ("check", "{case}", "--line-speed-kmh", "250"), None, ["[design]"]),
    ("compare-band-reversed", ("compare", "{prev}", "--out", "{tmp}/c.png", "--band-hz", "30", "10"), None,
     ["--band-hz", "LO < HI"]),
    ("compare-band-nyquist", ("compare", "{prev}", "--out", "{tmp}/c.png", "--band-hz", "10", "3000"), None,
     ["--band-hz", "Nyquist"]),
    ("compare-band-negative", ("compare", "{prev}", "--out", "{tmp}/c.png", "--band-hz", "-1", "30"), None,
     ["--band-hz", ">= 0"]),
    ("compare-point-unknown", ("compare", "{prev}", "--out", "{tmp}/c.png", "--point", "nope"), None,
     ["--point", "nope", "midspan"]),
    ("compare-speed-absent", ("compare", "{prev}", "--out", "{tmp}/c.png", "--speed-kmh", "33"), None,
     ["--speed-kmh", "33", "250"]),
    # --- Dask scheduler addresses
    ("scheduler-malformed", ("sweep", "{case}", "--scheduler", "foo", "--out", "{prev}"), None, ["--scheduler", "foo"]),
    ("scheduler-bad-port", ("sweep", "{case}", "--scheduler", "tcp://127.0.0.1:99999", "--out", "{prev}"), None,
     ["--scheduler", "port"]),
    ("scheduler-protocol", ("check", "{check}", "--scheduler", "http://127.0.0.1:8786"), None,
     ["--scheduler", "protocol"]),
    ("scheduler-unreachable", ("sweep", "{case}", "--scheduler", "tcp://127.0.0.1:9", "--out", "{prev}"), None,
     ["--scheduler", "127.0.0.1:9", "no Dask scheduler"]),
    ("study-scheduler-in-file", ("study", "{bad}", "--out", "{prev}"),
     STUDY + '\n[execution]\nscheduler = "nowhere"\n', ["execution.scheduler", "nowhere"]),
    # --- files that cannot be read
    ("case-missing", ("info", "{tmp}/nope.toml"), None, ["nope.toml", "not found"]),
    ("case-is-folder", ("info", "{prev}"), None, ["cannot read"]),
    ("case-not-toml", ("info", "{bad}"), "spans = [23.5\n", ["not valid TOML"]),
    ("case-not-utf8", ("info", "{bad}"), b"title = \"\xff\xfe\"\n", ["cannot read"]),
    ("train-unknown", ("trains", "NOPE"), None, ["NOPE", "ICE2"]),
    ("train-file-missing", ("trains", "{tmp}/nope.toml"), None, ["nope.toml", "not found"]),
    ("study-missing", ("study", "{tmp}/nope.toml", "--out", "{prev}"), None, ["nope.toml", "not found"]),
    # --- keys and values of case files
    ("key-typo", SWEEP, edit(BASE, "spans =", "spanz ="), ["spanz", "did you mean", "spans"]),
    ("key-unknown-section", SWEEP, BASE + "\n[bridges]\nspans = 1\n", ["bridges"]),
    ("value-type", SWEEP, edit(BASE, "E = 40e9", 'E = "forty"'), ["bridge.E", "forty"]),
    ("value-negative", SWEEP, edit(BASE, "E = 40e9", "E = -40e9"), ["bridge.E"]),
    ("spans-empty", SWEEP, edit(BASE, "spans = [23.5]", "spans = []"), ["bridge.spans"]),
    ("span-zero", SWEEP, edit(BASE, "spans = [23.5]", "spans = [0.0]"), ["bridge.spans"]),
    ("dt-zero", SWEEP, edit(BASE, "dt = 0.001", "dt = 0.0"), ["analysis.dt"]),
    ("dt-huge", SWEEP, edit(BASE, "dt = 0.001", "dt = 10.0"), ["analysis.dt"]),
    ("dt-too-small-for-memory", SWEEP, edit(BASE, "dt = 0.001", "dt = 1e-7"), ["--force"]),
    ("free-vibration-huge", SWEEP, edit(BASE, "free_vibration = 1.0", "free_vibration = 1e6"), ["--force"]),
    ("speeds-inf-in-file", SWEEP, edit(BASE, "speeds_kmh = [250.0]", "speeds_kmh = [inf]"), ["analysis.speeds_kmh"]),
    ("speeds-tiny-step-in-file", SWEEP, edit(BASE, "speeds_kmh = [250.0]", "speeds_kmh = { start = 140, stop = 300, step = 1e-6 }"),
     ["speeds_kmh"]),
    ("integrator-unknown", SWEEP, edit(BASE, '"newmark"', '"runge-kutta"'), ["analysis.integrator", "runge-kutta"]),
    ("central-difference-unstable", SWEEP,
     edit(edit(BASE, '"newmark"', '"central-difference"'), "dt = 0.001", "dt = 0.01"),
     ["analysis.dt", "critical"]),
    ("element-length-tiny", SWEEP, sub("bridge", "element_length = 0.001"), ["bridge.element_length"]),
    ("element-length-over-span", SWEEP, sub("bridge", "element_length = 50.0"), ["bridge.element_length"]),
    ("damping-ratio-over-one", SWEEP, edit(BASE, "alpha = 0.235", "ratio = 1.5").replace("beta = 3.64e-4", ""),
     ["ratio"]),
    ("support-stiffness-negative", SWEEP, sub("bridge", "support_stiffness = -1e9"), ["support_stiffness"]),
    # the rules of the model (issue 21, item 6): the file and the full key path
    ("overhang-longer-than-span", SWEEP, sub("bridge", "overhangs = [0.0, 30.0]"),
     ["bad.toml, key 'bridge.overhangs[1]'", "longer than the end span it continues (23.5 m)", "in m?"]),
    ("point-mass-beyond-deck", SWEEP,
     BASE.replace("[bridge.damping]", "[[bridge.point_mass]]\nx = 11.75\nmass = 5e3\n\n[[bridge.point_mass]]\n"
                  "x = 30.0\nmass = 5e3\n\n[bridge.damping]"),
     ["bad.toml, key 'bridge.point_mass[1].x'", "beyond the deck (0 to 23.5 m)"]),
    ("damping-frequencies-equal", SWEEP,
     edit(BASE, "alpha = 0.235", "ratio = 0.01\nfrequencies = [2.0, 2.0]").replace("beta = 3.64e-4", ""),
     ["bad.toml, key 'bridge.damping.frequencies'", "two different frequencies"]),
    ("output-off-bridge", SWEEP, edit(BASE, "x = 11.75", "x = 40.0"), ["x", "40"]),
    ("train-name-unknown", SWEEP, edit(BASE, 'name = "ICE2"', 'name = "ICE9"'), ["train.name", "ICE9"]),
    ("train-file-absent", SWEEP, edit(BASE, 'name = "ICE2"', 'file = "no-train.toml"'), ["no-train.toml"]),
    ("train-model-unknown", SWEEP, edit(BASE, '"moving-loads"', '"magnetic"'), ["train.model", "magnetic"]),
    ("track-model-unknown", SWEEP, edit(BASE, 'model = "none"', 'model = "IV"'), ["track.model", "IV"]),
    ("track-no-approach", SWEEP, edit(TRACK, "approach_length = 15.0", "approach_length = 0.0"),
     ["track.approach_length"]),
    ("track-negative-approach", SWEEP, edit(TRACK, "approach_length = 15.0", "approach_length = -5.0"),
     ["track.approach_length"]),
    ("sprung-mass-without-vehicle-data", ("sweep", "{bad}", "--out", "{prev}"),
     edit(BASE, 'name = "ICE2"\nmodel = "moving-loads"', 'name = "HSLM-A1"\nmodel = "sprung-mass"'), ["train.model"]),
    ("sprung-mass-elastic-supports-no-track", SWEEP,
     sub("bridge", "support_stiffness = 2e8", edit(BASE, '"moving-loads"', '"sprung-mass"')),
     ["bridge.support_stiffness", "track model"]),
    ("multibody-without-car-data", SWEEP,
     edit(BASE, 'model = "moving-loads"', 'model = "multibody"'), ["train.model", "[[cars]]"]),
    ("contact-unknown", SWEEP,
     edit(BASE, 'model = "moving-loads"', 'model = "sprung-mass"\ncontact = "soft"'), ["train.contact", "soft", "hertz"]),
    ("contact-hertz-moving-loads", SWEEP,
     edit(BASE, 'model = "moving-loads"', 'model = "moving-loads"\ncontact = "hertz"'), ["train.contact", "needs vehicles"]),
    ("wheel-radius-in-mm", SWEEP,
     edit(BASE, 'model = "moving-loads"', 'model = "sprung-mass"\ncontact = "hertz"\nwheel_radius = 460'),
     ["train.wheel_radius", "0.2 and 0.8"]),
    ("wheel-radius-without-hertz", SWEEP,
     edit(BASE, 'model = "moving-loads"', 'model = "sprung-mass"\nwheel_radius = 0.46'), ["train.wheel_radius", "hertz"]),
    ("irregularity-interpolation-unknown", SWEEP,
     edit(BASE, '[track]\nmodel = "none"\n', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "points"\n'
          'x = [10.0, 11.0, 12.0]\nr = [0.0, 0.001, 0.0]\ninterpolation = "quadratic"\n'),
     ["track.irregularity.interpolation", "quadratic", "linear"]),
    # --- track layers and presets, irregularity spectra (issue 16)
    ("track-approach-sub-ballast-model-I", SWEEP,
     edit(TRACK, 'model = "III"', 'model = "I"') + '\n[track.approach]\nK_sb = 8e7\nC_sb = 3e4\n',
     ["track.approach.K_sb", "model I has no sub-ballast"]),
    ("track-approach-negative-stiffness", SWEEP, TRACK + '\n[track.approach]\nK_sb = -8e7\nC_sb = 3e4\n',
     ["track.approach.K_sb", "> 0"]),
    ("track-approach-K_bb-without-M_sb", SWEEP, TRACK + '\n[track.approach]\nK_sb = 8e7\nC_sb = 3e4\nK_bb = 2e9\n',
     ["track.approach.K_bb", "M_sb"]),
    ("track-preset-unknown", SWEEP, edit(TRACK, 'model = "III"', 'preset = "zhai-2003"'),
     ["track.preset", "zhai-2003", "zhai-2004"]),
    ("track-preset-other-model", SWEEP, edit(TRACK, 'model = "III"', 'model = "III"\npreset = "zhai-2004"'),
     ["track.model", "zhai-2004", "model II"]),
    ("track-rail-damping-negative", SWEEP, TRACK + '\n[track.rail]\nbeta = -1e-4\n', ["track.rail.beta", ">= 0"]),
    ("irregularity-psd-unknown", SWEEP,
     edit(BASE, '[track]\nmodel = "none"\n', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "random"\n'
          'psd = "fra-7"\nseed = 1\n'), ["track.irregularity.psd", "fra-7", "fra-6", "table"]),
    ("irregularity-psd-sncf", SWEEP,
     edit(BASE, '[track]\nmodel = "none"\n', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "random"\n'
          'psd = "sncf"\nseed = 1\n'), ["track.irregularity.psd", "SNCF", "not provided", "table"]),
    ("irregularity-psd-table-without-S", SWEEP,
     edit(BASE, '[track]\nmodel = "none"\n', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "random"\n'
          'psd = "table"\nseed = 1\npsd_wavelength = [100.0, 1.0]\n'), ["track.irregularity.psd_S", "needs psd_S"]),
    ("irregularity-psd-table-band-outside", SWEEP,
     edit(BASE, '[track]\nmodel = "none"\n', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "random"\n'
          'psd = "table"\nseed = 1\npsd_wavelength = [50.0, 1.0]\npsd_S = [1e-5, 1e-9]\n'),
     ["track.irregularity.wavelength_max", "outside the PSD table"]),
    ("irregularity-psd-file-missing", SWEEP,
     edit(BASE, '[track]\nmodel = "none"\n', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "random"\n'
          'psd = "file"\nseed = 1\npsd_file = "no-psd.csv"\n'), ["track.irregularity.psd_file", "no-psd.csv"]),
    ("irregularity-psd-key-of-table", SWEEP,
     edit(BASE, '[track]\nmodel = "none"\n', '[track]\nmodel = "none"\n[track.irregularity]\nkind = "random"\n'
          'psd = "german-low"\nseed = 1\npsd_S = [1e-6, 1e-8]\n'), ["track.irregularity.psd_S", 'psd = "table"']),
    # --- train files
    ("train-file-coincident-axles", ("trains", "{bad}"), edit(TRAIN, "x = 3.0", "x = 0.0"), ["axles", "x"]),
    ("train-file-negative-load", ("trains", "{bad}"), edit(TRAIN, "load = 170e3\n[[axles]]", "load = -170e3\n[[axles]]"),
     ["load"]),
    ("train-file-typo", ("trains", "{bad}"), edit(TRAIN, "load = 170e3\n[[axles]]", "lod = 170e3\n[[axles]]"),
     ["lod", "did you mean", "load"]),
    # --- train files with multibody cars ([[cars]])
    ("cars-file-with-axles", ("trains", "{bad}"), "axles = [ { x = 0.0, load = 1e5 } ]\n" + CARS,
     ["bad.toml", "key 'axles'", "not both"]),
    ("cars-file-typo", ("trains", "{bad}"), edit(CARS, "wheelset_mass", "wheelset_mas"),
     ["key 'cars[0].wheelset_mas'", "did you mean 'wheelset_mass'"]),
    ("cars-file-negative-damping", ("trains", "{bad}"), edit(CARS, "primary_damping = 8e3", "primary_damping = -8e3"),
     ["key 'cars[0].primary_damping'", ">= 0 N s/m"]),
    ("cars-file-overlap", ("trains", "{bad}"), edit(CARS, "pitch = 25.0", "pitch = 12.0"),
     ["key 'cars[0].pitch'", "'A 2'", "'A 1'", "overlap"]),
    ("cars-file-first-shared", ("trains", "{bad}"), edit(CARS, 'label = "A"', 'label = "A"\nshared_front_bogie = true'),
     ["key 'cars[0].shared_front_bogie'", "first car"]),
    ("cars-file-spacing", ("trains", "{bad}"), edit(CARS, "bogie_spacing = 19.0", "bogie_spacing = 2.0"),
     ["key 'cars[0].bogie_spacing'", "wheelbase"]),
    # --- study files
    ("study-case-missing", ("study", "{bad}", "--out", "{prev}"), edit(STUDY, '"case.toml"', '"nope.toml"'), ["nope.toml"]),
    ("study-case-after-axis", ("study", "{bad}", "--out", "{prev}"),
     edit(STUDY, 'case = "case.toml"\n', "") + 'case = "case.toml"\n', ["case", "[axis[0]]", "above the first"]),
    ("study-axis-key-unknown", ("study", "{bad}", "--out", "{prev}"), edit(STUDY, '"bridge.E"', '"bridge.Q"'),
     ["bridge.Q"]),
]


def _tree(root: Path) -> dict[str, str]:
    """Every file under ``root`` with the hash of its content (and every folder)."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "<dir>"
    return out


@pytest.fixture
def workspace(tmp_path):
    """A folder with valid inputs, a regular file and earlier results."""
    (tmp_path / "case.toml").write_text(BASE, encoding="utf-8")
    (tmp_path / "check.toml").write_text(
        (Path(__file__).parent.parent / "src/railbridge/examples/stiff-15m-check.toml").read_text(encoding="utf-8"),
        encoding="utf-8")
    (tmp_path / "study.toml").write_text(STUDY, encoding="utf-8")
    (tmp_path / "afile").write_text("not a folder\n", encoding="utf-8")
    (tmp_path / "empty").mkdir()
    edited = tmp_path / "edited"
    edited.mkdir()
    (edited / "reference-viaduct.toml").write_text(BASE + "# my edits\n", encoding="utf-8")
    return tmp_path


@pytest.fixture(scope="module")
def earlier_results(tmp_path_factory):
    """The output folder of a finished one-speed run, as a user's earlier results."""
    d = tmp_path_factory.mktemp("earlier")
    case = d / "case.toml"
    case.write_text(BASE, encoding="utf-8")
    rc = main(["run", str(case), "--speed-kmh", "250", "--out", str(d / "prev"), "--no-plots"])
    assert rc == 0
    return d / "prev"


def _call(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse's usage errors
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def sweep_refuses(workspace, content: str, words, monkeypatch, argv=("sweep", "bad.toml", "--out", "prev")):
    """``content`` as bad.toml in ``workspace``, run by ``argv``: exit 2, no traceback, every
    one of ``words`` in the message, and no file changed in the folder."""
    (workspace / "bad.toml").write_text(content, encoding="utf-8")
    (workspace / "prev").mkdir(exist_ok=True)
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT_S", 1.0)
    monkeypatch.chdir(workspace)
    before = _tree(workspace)
    rc, out, err = _call(list(argv))
    assert rc == 2, (rc, out, err)
    assert "Traceback" not in err and "Traceback" not in out
    for w in words:
        assert w in err, f"{w!r} not in {err!r}"
    assert _tree(workspace) == before, "the failing command changed files in the folder"


@pytest.mark.parametrize("name, argv, content, words", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_a_clear_error(name, argv, content, words, workspace, earlier_results, monkeypatch):
    import shutil

    shutil.copytree(earlier_results, workspace / "prev")
    if content is not None:
        bad = workspace / "bad.toml"
        (bad.write_bytes if isinstance(content, bytes) else bad.write_text)(content)
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT_S", 1.0)
    monkeypatch.delenv("RAILBRIDGE_FORCE", raising=False)
    monkeypatch.chdir(workspace)
    places = {"case": "case.toml", "check": "check.toml", "study": "study.toml", "bad": "bad.toml", "prev": "prev",
              "file": "afile", "empty": "empty", "edited": "edited", "tmp": str(workspace)}
    args = [a.format(**places) for a in argv]
    before = _tree(workspace)
    rc, out, err = _call(args)
    assert rc == 2, (rc, out, err)
    assert "Traceback" not in err and "Traceback" not in out
    message = err.strip().splitlines()[-1]
    for w in words:
        assert w in err, f"{w!r} not in {err!r}"
    assert message.startswith("railbridge"), err
    assert _tree(workspace) == before, "the failing command changed files in the folder"


def test_at_least_sixty_distinct_bad_inputs():
    assert len({c[0] for c in CASES}) == len(CASES) >= 60


@pytest.mark.skipif(os.access("/proc/sys", os.W_OK), reason="needs a read-only folder (/proc/sys)")
@pytest.mark.parametrize("command", ["run", "sweep", "example", "check"])
def test_read_only_output_folder(command, workspace, monkeypatch):
    """An output folder on a read-only file system is refused before anything is computed
    (/proc/sys is read-only even for root)."""
    monkeypatch.chdir(workspace)
    argv = {"run": ["run", "case.toml", "--speed-kmh", "250"], "sweep": ["sweep", "case.toml"],
            "example": ["example", "reference-viaduct"], "check": ["check", "check.toml"]}[command]
    rc, out, err = _call([*argv, "--out", "/proc/sys/railbridge-results"])
    assert rc == 2 and "not writable" in err and "--out" in err and "Traceback" not in err
    assert out == ""  # refused before the set-up prints anything
