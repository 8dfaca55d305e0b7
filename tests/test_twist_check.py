"""The EN checks of a deck with torsion (issue 26, item 5): the torsion test of EN 1991-2
Figure 6.9 (n_T against 1.2 n0) and the deck twist of EN 1990 A2.4.4.2.2 (LM71 x Φ x α and
the design trains' runs against the limit at the line speed).

The LM71 twist is checked against the closed-form influence line of a fork-supported shaft
(the worst placement of every 3 m window, both senses); the design check's row against it.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from railbridge.checks.eurocode import dynamic_analysis_required, twist_limit
from railbridge.checks.twist import lm71_twist
from railbridge.fe.static import lm71_effect
from railbridge.fe.structure import build_structure
from railbridge.fe.torsion import twist_windows
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.torsion import TRACK_GAUGE, DeckTorsion
from railbridge.model.train import LoadModel71

GJ, IP = 5e10, 4e5
EXAMPLE = Path(__file__).resolve().parents[1] / "src" / "railbridge" / "examples" / "stiff-15m-check.toml"


def test_figure_6_9_torsion_test():
    # L = 15 m, n0 = 7 Hz inside the Figure 6.10 band (5.33-12.49 Hz), V = 160 km/h
    plane = dynamic_analysis_required(160.0, [15.0], 7.0, False)
    assert not plane.required and any("Assumed, not checked by this plane" in r for r in plane.reasons)
    close = dynamic_analysis_required(160.0, [15.0], 7.0, False, n_torsion=1.2 * 7.0)
    assert close.required and close.branch == "torsion-close-to-bending"
    assert "n_T = 8.4 Hz does not exceed 1.2 n0 = 8.4 Hz" in close.reasons[-1]
    apart = dynamic_analysis_required(160.0, [15.0], 7.0, False, n_torsion=8.5)
    assert not apart.required and apart.branch == "n0-within-limits"
    assert any(r.startswith("Checked: the first torsional frequency n_T = 8.5 Hz") for r in apart.reasons)
    assert not any("Assumed, not checked by this plane" in r for r in apart.reasons)
    # the earlier branches do not depend on the torsion
    assert dynamic_analysis_required(250.0, [15.0], 7.0, False, n_torsion=1.0).branch == "speed-above-200"


def _phi_unit(x, s, L):
    x = np.asarray(x, dtype=float)
    inside = (x >= 0) & (x <= L)
    return np.where(inside, np.where(x <= s, (L - s) * x, s * (L - x)) / (GJ * L), 0.0)


def test_lm71_twist_against_the_closed_form():
    """Elements of 0.2 m: the windows' ends and the LM71 axles fall on nodes, where the linear
    torsion elements are exact; the worst window and placement from the closed-form
    influence lines."""
    L, y = 24.0, -2.5
    s = build_structure(Bridge((L,), 40e9, 0.4835, 21080.0, RayleighDamping(0.235, 3.64e-4),
                               torsion=DeckTorsion((GJ,), (IP,), ()), element_length=0.2))
    got, a, at = lm71_twist(s, [0.0, y])
    assert at == y
    grid = np.linspace(0.0, L, 1201)
    lm71 = LoadModel71()
    best = 0.0
    for w in twist_windows(s.mesh.x):
        exact = TRACK_GAUGE * y * (_phi_unit(w + 3.0, grid, L) - _phi_unit(w, grid, L))
        best = max(best, lm71_effect(grid, exact, lm71)[0].max(), lm71_effect(grid, -exact, lm71)[0].max())
    assert got == pytest.approx(best, rel=1e-9)
    # a line on the axis does not twist the deck
    assert lm71_twist(s, [0.0])[0] == 0.0


def _case(GJ_: float, trains: str = '["HSLM"]'):
    from railbridge.io.case_file import parse_case

    txt = EXAMPLE.read_text(encoding="utf-8")
    txt = txt.replace("mass = 15000.0          # kg/m", f"mass = 15000.0\nGJ = {GJ_:g}\npolar_mass = 2e5")
    txt = txt.replace("[train]", '[[lines]]\nname = "up"\ny = 2.5\n\n[train]').replace('trains = ["HSLM"]',
                                                                                     f"trains = {trains}")
    return parse_case(tomllib.loads(txt))


def test_design_check_of_a_deck_with_torsion_static():
    """n_T = 12.9 Hz > 1.2 n0 (6.84 Hz): no dynamic analysis; the twist row is α Φ x the LM71
    twist on the line at 2.5 m against 3.0 mm (V = 160 km/h)."""
    from railbridge.checks.design import design_check

    case = _case(3e10)
    r = design_check(case)
    assert not r["decision"]["required"]
    n_T = 1.0 / (2 * 15.0) * math.sqrt(3e10 / 2e5)  # fork shaft, 12.91 Hz (the mesh: from above)
    assert any(f"n_T = {n_T:.4g} Hz exceeds" in x for x in r["decision"]["reasons"])
    row = next(c for c in r["checks"] if c["id"] == "twist")
    assert row["status"] == "pass" and row["limit"] == twist_limit(160.0) == 3.0e-3
    s = build_structure(case.bridge)
    static, _, y = lm71_twist(s, [2.5])
    basis = r["static"]
    assert row["value"] == pytest.approx(basis["alpha"] * basis["phi"] * static, rel=1e-9)
    assert "each line loaded alone" in row["note"] and "t_T" in row["note"]


@pytest.mark.slow
def test_design_check_of_a_deck_with_torsion_dynamic():
    """n_T = 6.67 Hz <= 1.2 n0: the dynamic analysis runs (HSLM-A1 on the line at 2.5 m) and
    its twist enters the row; the row's value is the larger of it and α Φ x LM71."""
    from railbridge.checks.design import design_check

    r = design_check(_case(8e9, '["HSLM-A1"]'))
    assert r["decision"]["required"] and r["decision"]["branch"] == "torsion-close-to-bending"
    run = r["runs"][0]
    assert run["max_twist_m"] > 0.0
    row = next(c for c in r["checks"] if c["id"] == "twist")
    assert row["value"] >= run["max_twist_m"] and "design trains' largest twist" in row["note"]
