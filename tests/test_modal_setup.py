"""The set-up's eigen-analysis with a track (issue 15 item 3): shift-invert Lanczos for the
lowest modes and, for deck bending modes beyond them, about the bare deck's frequencies --
against a full dense eigen-solution, and on long approaches."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from railbridge.fe import eigen as modal
from railbridge.fe.eigen import Modes
from railbridge.fe.structure import (
    BENDING_SHARE, N_BENDING, build_structure, deck_bending_shares, modal_damping_ratios,
)
from railbridge.integrate.banded import band_to_sparse
from railbridge.model.bridge import Bridge, RatioDamping
from railbridge.model.eurocode import acceleration_cutoff
from railbridge.model.track import Track

#: Model III with every track stiffness / 10: the approaches' own modes form a dense band from
#: 40 Hz up, right above the deck's third bending mode (24.3 Hz); asking Lanczos for the six
#: lowest modes reached into that band (over 100 s with 200 m approaches before issue 15).
SOFT = {"K_rp": 50e6, "K_bs": 53.8e6, "K_bb": 100e6}


def _bridge(span=23.5):
    return Bridge(spans=(span,), E=40e9, I=0.4835, mass=21080.0, damping=RatioDamping(0.01))


def _dense_reference(s):
    """f1, deck bending frequencies, damping ratio at f1 and cut-off from every mode below
    200 Hz of the dense generalized problem (scipy.linalg.eigh, LAPACK's dsygvx: no iteration
    that could stop early), with the structure's own damping matrix."""
    M = band_to_sparse(s.system.mass).toarray()
    K = band_to_sparse(s.system.stiffness).toarray()
    w2, phi = scipy.linalg.eigh(K, M, subset_by_value=[-1.0, (2 * np.pi * 200.0) ** 2])
    f = np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)
    modes = Modes(f, phi)
    fb = f[deck_bending_shares(s.system.mass, modes, s.deck_dofs) >= BENDING_SHARE][:N_BENDING]
    zeta1 = modal_damping_ratios(s.system, Modes(f[:1], phi[:, :1]))[0]
    return f[0], fb, zeta1, acceleration_cutoff(fb[0], fb[2])


# Tolerances.  Lanczos (ARPACK, tol = machine precision) and LAPACK agree on well separated
# eigenvalues to round-off of the factorisation, ~1e-12 relative here (cond(K) ~ 1e10 times
# eps); 1e-9 leaves room.  The damping ratio is phi1^T C phi1 / (2 omega1), quadratic in the
# vector: its error is the square of the vector's, far below 1e-9.  The cut-off is
# max(30 Hz, 1.5 f1, f3): the same tolerance as the frequencies.
TOL = 1e-9


@pytest.mark.parametrize("span,params,approach", [
    (23.5, None, 30.0),   # the reference viaduct: its three bending modes are the lowest
    (23.5, SOFT, 30.0),   # the lowest six reach into the approaches' band of track modes
    (23.5, SOFT, 45.0),   # ... so densely that the sixth does not converge and is dropped
    (12.0, None, 15.0),   # the third bending mode (92.4 Hz) lies beyond the lowest six: found about 94.0 Hz
])
def test_sparse_path_matches_dense_solution(monkeypatch, span, params, approach):
    track = Track.from_parameters("III", params, approach_length=approach)
    # force the sparse path on a model small enough for the dense reference
    monkeypatch.setattr(modal, "_DENSE_LIMIT", 0)
    s = build_structure(_bridge(span), track)
    f1, fb, zeta1, fc = _dense_reference(s)
    assert s.frequencies[0] == pytest.approx(f1, rel=TOL)
    np.testing.assert_allclose(s.bending_frequencies[:N_BENDING], fb, rtol=TOL)
    assert modal_damping_ratios(s.system, s.modes)[0] == pytest.approx(zeta1, rel=TOL)
    assert s.cutoff_hz == pytest.approx(fc, rel=TOL)
    # every mode computed is a true eigenpair, in ascending order, from the bottom up
    n = s.modes.frequencies.size
    M = band_to_sparse(s.system.mass).toarray()
    K = band_to_sparse(s.system.stiffness).toarray()
    ref = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, n - 1])) / (2 * np.pi)
    np.testing.assert_allclose(s.frequencies, ref, rtol=TOL)


def test_dense_and_sparse_paths_agree_on_the_bundled_model():
    # the bundled Model III example (15 m approaches, 390 DOFs) stays on the dense path; the
    # sparse one gives the same numbers to round-off
    track = Track.from_parameters("III", approach_length=15.0)
    dense = build_structure(_bridge(), track)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(modal, "_DENSE_LIMIT", 0)
        sparse = build_structure(_bridge(), track)
    np.testing.assert_allclose(sparse.frequencies, dense.frequencies, rtol=TOL)
    np.testing.assert_allclose(sparse.bending_frequencies, dense.bending_frequencies, rtol=TOL)
    assert sparse.rayleigh.alpha == pytest.approx(dense.rayleigh.alpha, rel=1e-8)
    assert sparse.rayleigh.beta == pytest.approx(dense.rayleigh.beta, rel=1e-8)


@pytest.mark.parametrize("params", [None, SOFT], ids=["table-3", "soft"])
def test_long_approaches_set_up_with_the_same_deck_modes(params):
    # 200 m approaches (2854 DOFs, 670 sleepers on the embankments): the set-up completes and
    # the deck's modes are those of the 15 m model -- the rail's decay length on the ballast is
    # about a metre, so what lies beyond 15 m does not reach the deck (0.1 % is generous)
    short = build_structure(_bridge(), Track.from_parameters("III", params, approach_length=15.0))
    long = build_structure(_bridge(), Track.from_parameters("III", params, approach_length=200.0))
    assert long.n_dof > 2800
    assert long.frequencies[0] == pytest.approx(short.frequencies[0], rel=1e-3)
    np.testing.assert_allclose(long.bending_frequencies[:N_BENDING], short.bending_frequencies[:N_BENDING], rtol=1e-3)
    assert long.cutoff_hz == pytest.approx(short.cutoff_hz, rel=1e-3)
    z_short = modal_damping_ratios(short.system, short.modes)[0]
    assert modal_damping_ratios(long.system, long.modes)[0] == pytest.approx(z_short, rel=1e-3)


@pytest.mark.parametrize("approach", [15.0, 200.0])
def test_damping_ratio_matched_on_deck_bending_modes(approach):
    # a 12 m span on Model II: the cut-off (94.0 Hz, the bare deck's f3: no coupled mode near
    # it is mostly deck) lies in the band of sleeper modes (85-95 Hz).  Matched on the coupled
    # mode nearest 94 Hz -- a sleeper mode with almost no deck in it -- the ratio gave
    # beta = 5 s and zeta1 = 166 %; on the deck bending modes, zeta1 is the ratio asked for plus
    # the track dashpots' small share (0.3 % of it here), whatever the approach length
    track = Track.from_parameters("II", approach_length=approach)
    s = build_structure(_bridge(12.0), track)
    assert s.cutoff_hz == pytest.approx(94.04, rel=1e-3)
    zeta1 = modal_damping_ratios(s.system, s.modes)[0]
    assert 0.01 <= zeta1 < 0.0101
    assert s.rayleigh.beta < 1e-4
