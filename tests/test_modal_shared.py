"""One modal recursion for the outputs' histories and the section forces (issue 24): the
modal solver's ``run_many`` on a deck with internal forces takes both from the section
forces' kernel (``ModalSolver.histories_and_forces``, the kernel observing the coordinates
it computes), where two passes ran the same recursion twice.  The same operations on the
same coordinates: equal to the two passes to the bit (tolerance 0), which these tests
check -- histories, filtered acceleration, section-force histories and extremes, and the
rows of the sweep -- so that they fail as soon as the paths diverge."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import example_text
from railbridge.io.case_file import load_case
from railbridge.model.analysis import OutputPoint
from railbridge.modal.solver import integrate_passages
from railbridge.passage import passages as make_passages
from railbridge.post.envelopes import run_maxima
from railbridge.solve import prepare, run_many

SPEEDS = [140.0, 201.5, 255.0, 300.0]


@pytest.fixture(scope="module")
def modal_case(tmp_path_factory):
    d = tmp_path_factory.mktemp("case")
    path = d / "reference-viaduct.toml"
    path.write_text(example_text(), encoding="utf-8")
    case = load_case(path).with_speeds(SPEEDS)
    return dataclasses.replace(case, analysis=dataclasses.replace(case.analysis, solver="modal"))


def _variant(case, deck: str):
    if deck == "continuous with overhangs":
        return dataclasses.replace(case, bridge=dataclasses.replace(
            case.bridge, spans=(20.0, 25.0, 20.0), overhangs=(3.0, 2.0), support_stiffness=(None,) * 4))
    if deck == "more outputs than modes":  # the filter then takes the modal accelerations (qdd)
        points = tuple(OutputPoint(f"p{j}", 1.5 + 2.5 * j) for j in range(9))
        return dataclasses.replace(case, outputs=points)
    return case


def _same(a, b) -> bool:
    """Equal bit for bit (NaN payloads and the sign of zero included), shape too."""
    if a is None or b is None:
        return a is None and b is None
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("deck", ["simple", "continuous with overhangs", "more outputs than modes"])
def test_shared_recursion_equals_two_passes_bit_for_bit(modal_case, deck):
    """``histories_and_forces`` against ``integrate_passages`` and ``section_forces`` run
    separately (the former path, which each still is on its own): every history, the filtered
    acceleration, the section forces' histories and extremes -- tolerance 0."""
    case = _variant(modal_case, deck)
    p = prepare(case)
    assert p.sections is not None and p.torsion is None and not p.structure.blocks
    if deck == "more outputs than modes":
        assert len(p.case.outputs) > p.setup.n_modes
    passages = make_passages(p.case, SPEEDS)
    hists, forces = p.method.histories_and_forces(p, passages)
    old_h, _ = integrate_passages(p.setup, p.observation, passages, p.structure.cutoff_hz)
    old_f = p.method.section_forces(p, passages)
    assert len(hists) == len(forces) == len(passages)
    for h, g in zip(hists, old_h):
        for name in ("t", "displacement", "acceleration", "acceleration_filtered", "velocity"):
            assert _same(getattr(h, name), getattr(g, name)), name
        assert h.acceleration_filtered is not None and np.abs(h.displacement).max() > 0.0
    for f, g in zip(forces, old_f):
        for field in dataclasses.fields(f):
            assert _same(getattr(f, field.name), getattr(g, field.name)), field.name
        assert np.abs(f.moment).max() > 0.0


def test_run_many_takes_the_shared_path_and_its_rows(modal_case, monkeypatch):
    """``run_many`` of a modal case with internal forces goes through the shared recursion
    (no call of the outputs' own kernel), and its runs -- histories, forces and envelope
    rows -- are those of the two passes bit for bit."""
    import railbridge.modal._kernels as kernels
    from railbridge.solvers.base import run_result

    p = prepare(modal_case)
    calls = []
    real = kernels.modal_passages

    def spy(*args):
        calls.append(len(args))
        return real(*args)

    monkeypatch.setattr(kernels, "modal_passages", spy)
    runs = run_many(p.case, SPEEDS, p)
    assert calls == []  # the outputs' own recursion did not run
    passages = make_passages(p.case, SPEEDS)
    old_h, _ = integrate_passages(p.setup, p.observation, passages, p.structure.cutoff_hz)
    assert calls  # the spy sees the former path's kernel: the check above can fail
    monkeypatch.undo()
    old_f = p.method.section_forces(p, passages)
    for r, q, h, f in zip(runs, passages, old_h, old_f):
        ref = run_result(p, q, h, r.compute_seconds, filtered=h.acceleration_filtered, forces=f)
        for name in ("t", "displacement", "acceleration", "acceleration_raw"):
            assert _same(getattr(r, name), getattr(ref, name)), name
        for field in dataclasses.fields(f):
            assert _same(getattr(r.forces, field.name), getattr(f, field.name)), field.name
        assert run_maxima(r) == run_maxima(ref)
