"""What people look for (issue 23 item 8): influence lines as an output (against closed forms
and an independent static solve), bending-moment and shear envelope figures along the deck,
moments on the terminal (MN·m, MN) and in the study report, the model schematic's restraints
and point masses, titles and labels that do not clip or overlap, and the top-level API."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
from pathlib import Path

import numpy as np
import pytest

import railbridge
from conftest import example_text
from railbridge.cli import main
from railbridge.cli.common import force_text

BASE = example_text()
L = 23.5
# 20 deck elements: mid-span is a node, where the Hermite line is exact for a point load
NODAL = BASE.replace('bridge_type = "prestressed-concrete"', 'bridge_type = "prestressed-concrete"\nelement_length = 1.175')
EI = 40e9 * 0.4835


def _run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    d = tmp_path_factory.mktemp("deck")
    case = d / "case.toml"
    case.write_text(NODAL.replace("speeds_kmh = { start = 140, stop = 300, step = 5 }", "speeds_kmh = [200.0, 255.0, 300.0]"),
                    encoding="utf-8")
    rc, out, err = _run(["sweep", case, "--out", d / "out", "--workers", "1"])
    assert rc == 0, err
    return d / "out", out


def _lines(folder: Path):
    from railbridge.io.results import read_table_csv

    t = read_table_csv(folder / "influence_lines.csv", ("point",))
    m = t["point"] == "midspan"
    return t["s_m"][m], t["deflection_m_per_N"][m], t["moment_Nm_per_N"][m], t["shear_N_per_N"][m]


def test_influence_lines_against_closed_forms(swept):
    """Simply supported span, section at mid-span (a node): deflection
    w = s (3 L^2 - 4 s^2) / (48 EI) for s <= L/2 (symmetric), moment s (L - a)/L, and shear
    -s/L left of the section, (L - s)/L right of it.  Tolerance 1e-9 of each line's peak: the
    Hermite beam elements are exact for point loads at nodes and the sampled line is the FE
    solution's own interpolation (exact here, the load acting at a node), so only rounding
    remains."""
    s, w, m, v = _lines(swept[0])
    a = L / 2
    near = np.minimum(s, L - s)
    w_exact = near * (3 * L**2 - 4 * near**2) / (48 * EI)
    m_exact = np.where(s <= a, s * (L - a) / L, a * (L - s) / L)
    v_exact = np.where(s < a, -s / L, (L - s) / L)
    assert np.abs(w - w_exact).max() < 1e-9 * w_exact.max()
    assert np.abs(m - m_exact).max() < 1e-9 * m_exact.max()
    away = np.abs(s - a) > 0.06  # the jump at the section is smeared over one grid step
    assert np.abs(v - v_exact)[away].max() < 1e-9
    assert s[0] == 0.0 and s[-1] == pytest.approx(L) and np.allclose(np.diff(s), 0.05)


def test_influence_line_by_reciprocity_against_direct_solves():
    """Two continuous spans with a rotational spring and a track: the deflection line at a
    point (one solve, Maxwell's reciprocity) equals direct static solves with the unit load
    at each position (1e-9 of the peak: the same K, only rounding differs)."""
    from railbridge.fe.influence import influence_lines
    from railbridge.fe.static import static_displacement
    from railbridge.io.case_file import parse_case
    from railbridge.solve import prepare
    import tomllib

    data = tomllib.loads(BASE)
    data["bridge"].update(spans=[15.0, 20.0], support_rotational_stiffness=["free", 3e9, "free"])
    data["track"] = {"model": "II", "approach_length": 6.0}
    data["output"] = [{"name": "p", "x": 22.0}, {"name": "r", "x": 9.0, "layer": "rail"}]
    case = parse_case(data)
    p = prepare(case)
    lines = influence_lines(p.structure, case.outputs, p.sections.sections)
    s = p.structure
    for i, o in enumerate(case.outputs):
        idx, wts = s.observe(o.layer, [o.x])
        for k in range(0, lines.s.size, 97):
            u = static_displacement(s, [lines.s[k]], [1.0])
            direct = float(np.sum(wts[0] * u[idx[0]]))
            assert abs(lines.deflection[i, k] - direct) < 1e-9 * np.abs(lines.deflection[i]).max()
    assert isinstance(lines, type(lines)) and lines.points == ("p", "r") and lines.moment.shape == lines.deflection.shape


def test_static_passage_from_the_influence_line(swept):
    """The train's static passage placed on the moment influence line gives the static
    maximum of deck_forces.csv at mid-span (independent paths: 5 cm influence grid against the
    2 cm passage grid; tolerance 0.2 %, the interpolation of a line with a kink at the section
    between grid points)."""
    from railbridge.io.results import read_table_csv

    s, _, m, _ = _lines(swept[0])
    train = railbridge.library.get_train("ICE2")
    leads = np.arange(0.0, L + train.length + 0.01, 0.01)
    pos = leads[:, None] - np.asarray(train.offsets)[None, :]
    effect = np.where((pos >= 0) & (pos <= L), np.interp(pos, s, m), 0.0) @ np.asarray(train.loads)
    forces = read_table_csv(swept[0] / "deck_forces.csv", ("side",))
    at = (np.abs(forces["x_m"] - L / 2) < 1e-6) & (forces["side"] == "right")
    assert effect.max() == pytest.approx(forces["static_max_moment_Nm"][at][0], rel=2e-3)


def test_deck_force_envelope_and_figures(swept):
    from railbridge.io.results import read_table_csv
    from railbridge.plot.deck import deck_forces_envelope

    out, _ = swept
    for name in ("deck_forces.png", "influence_lines.png", "model.png"):
        assert (out / "figures" / name).stat().st_size > 10_000
    table = read_table_csv(out / "deck_forces.csv", ("side",))
    env = deck_forces_envelope(table)
    assert env["x"].size == 11  # the span's tenth points, its ends once each
    for i, (x, side) in enumerate(zip(env["x"], env["side"])):
        rows = (table["x_m"] == x) & (np.where(table["side"] == "left", -1, 1) == side)
        assert env["max_moment"][i] == table["max_moment_Nm"][rows].max()
        assert env["min_shear"][i] == table["min_shear_N"][rows].min()
        k = np.flatnonzero(rows)[np.argmax(table["max_moment_Nm"][rows])]
        assert env["speed_max_moment"][i] == table["speed_kmh"][k]
    mid = int(np.argmin(np.abs(env["x"] - L / 2)))
    summary = json.loads((out / "summary.json").read_text())["governing"]["midspan"]
    assert env["max_moment"][mid] == pytest.approx(summary["max_moment_Nm"], rel=1e-12)


def test_moments_on_the_terminal(swept):
    _, out = swept
    assert "max moment" in out and " MN·m at " in out and "max shear" in out and " MN at " in out
    assert force_text(3.15e7, "N m") == "31.5 MN·m" and force_text(4.23e6, "N") == "4.23 MN"
    assert force_text(3.5, "m/s^2") == "3.5 m/s²"


def test_study_report_has_the_moments(tmp_path):
    (tmp_path / "case.toml").write_text(BASE, encoding="utf-8")
    (tmp_path / "study.toml").write_text('title = "s"\ncase = "case.toml"\nspeeds_kmh = [250.0]\n[[axis]]\n'
                                         'name = "E"\nkey = "bridge.E"\nvalues = [40e9, 35e9]\n', encoding="utf-8")
    rc, out, err = _run(["study", tmp_path / "study.toml", "--out", tmp_path / "st", "--workers", "1", "--no-plots"])
    assert rc == 0, err
    assert "max moment" in out and "MN·m" in out  # the line per case
    rc, _, err = _run(["report", tmp_path / "st"])
    assert rc == 0, err
    html = (tmp_path / "st/report.html").read_text(encoding="utf-8")
    assert "<h3>Bending moments and shears</h3>" in html and "max sagging moment [MN·m]" in html
    assert (tmp_path / "st/cases/40000000000.0/influence_lines.csv").is_file()


def test_model_figure_draws_restraints_and_point_masses():
    from matplotlib.patches import Rectangle

    from railbridge.plot.figures import model_figure

    geometry = {"track_model": "none", "deck_x": list(np.linspace(0, 50, 21)), "supports": [0.0, 15.0, 35.0, 50.0],
                "elastic_supports": [False, False, False, True]}
    bridge = {"support_rotation": ["clamped", 2e9, "clamped", "free"],
              "point_masses": [{"x_m": 7.5, "mass_kg": 5000.0}, {"x_m": 30.0, "mass_kg": 12000.0}]}
    fig = model_figure(geometry, bridge=bridge)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for want in ("supports", "elastic supports", "clamped (no rotation)", "rotational springs", "point masses"):
        assert want in labels, labels
    walls = [p for p in ax.patches if isinstance(p, Rectangle) and p.get_hatch()]
    assert len(walls) == 1 and walls[0].get_x() < 0.0  # the clamped left end, the wall left of it
    texts = [t.get_text() for t in ax.texts]
    assert "5 t" in texts and "12 t" in texts and "2e+09 N m/rad" in texts
    # without restraints the schematic is the plain one: pinned supports only
    plain = model_figure({**geometry, "elastic_supports": [False] * 4}).axes[0]
    assert [t.get_text() for t in plain.get_legend().get_texts()] == ["deck (beam elements)", "supports"]


def test_study_titles_are_wrapped_to_the_figure():
    from railbridge.plot.study import _TITLE_CHARS_PER_INCH, _Plan, _title

    plan = _Plan(kind="spectrum", stem="s", fixed=None, varied="vehicle model", curves=(), caption="")
    long = "AVE S-103 on the reference viaduct, track Model III: moving loads, per-axle sprung masses, multibody cars"
    title = _title({"title": long}, "spectra at midspan, 140 km/h", plan, 8.0)
    assert all(len(line) <= 8 * _TITLE_CHARS_PER_INCH for line in title.splitlines())
    assert title.replace("\n", " ").startswith(long)


def test_check_speed_labels_do_not_overlap(monkeypatch):
    """The line-speed and design-speed labels (1.2 x apart) sit on two rows, each left of its
    line: their boxes do not overlap (they did on one row)."""
    from matplotlib.figure import Figure

    from railbridge.report import check_html

    figs = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: figs.append(self))
    curves = [("HSLM-A1/nominal", [100.0, 200.0, 300.0], [1.0, 5.0, 2.0])]
    check_html._envelope_figure_png(curves, limit=3.5, line_speed=250.0, design_speed=300.0)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = figs[0]
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    boxes = [t.get_window_extent(renderer) for t in fig.axes[0].texts]
    assert len(boxes) == 2 and not boxes[0].overlaps(boxes[1])


def test_public_api():
    for name in ("design_check", "read_inventory", "FleetSettings", "plan_fleet", "run_fleet", "der_signature",
                 "lir_signature", "signature_wavelengths", "hslm_envelope", "assess_train"):
        assert name in railbridge.__all__ and callable(getattr(railbridge, name)), name
    for leaked in ("sys", "types", "importlib", "annotations", "TYPE_CHECKING"):
        assert not hasattr(railbridge, leaked) and leaked not in dir(railbridge), leaked
    # the signatures as the command line computes them
    lam = railbridge.signature_wavelengths()
    env, _ = railbridge.hslm_envelope(lam, 0.01)
    ice2 = railbridge.library.get_train("ICE2")
    g = railbridge.der_signature(ice2.offsets, ice2.loads, lam, 0.01)
    assert g.shape == env.shape == lam.shape and np.all(env > 0)
    assert dataclasses.is_dataclass(railbridge.FleetSettings())
