"""Deck damping: Rayleigh coefficients from a ratio, with and without track."""

from __future__ import annotations

import numpy as np
import pytest

from railbridge.fe.structure import build_structure, modal_damping_ratios
from railbridge.model.bridge import Bridge, RatioDamping, RayleighDamping
from railbridge.model.eurocode import code_damping_ratio
from railbridge.model.track import Track


def _bridge(damping):
    return Bridge(spans=(23.5,), E=40e9, I=0.4835, mass=21080.0, damping=damping)


def test_ratio_matched_at_two_frequencies_without_track():
    s = build_structure(_bridge(RatioDamping(0.02, (2.0, 20.0))))
    r = s.rayleigh
    # closed form: zeta(f) = alpha / (2 w) + beta w / 2 equals the ratio at both frequencies;
    # the deck's modal mass/stiffness shares (exactly 1 here) come from an eigen-solution, so
    # agreement is to its round-off (1e-8), not to machine precision
    for f in (2.0, 20.0):
        assert r.ratio_at(f) == pytest.approx(0.02, rel=1e-8)
    assert r.alpha == pytest.approx(2 * 0.02 * (4 * np.pi) * (40 * np.pi) / (44 * np.pi), rel=1e-8)


def test_default_frequencies_are_f1_and_cutoff():
    s = build_structure(_bridge(RatioDamping(0.01)))
    z = modal_damping_ratios(s.system, s.modes)
    assert z[0] == pytest.approx(0.01, rel=1e-9)
    # between f1 and the 30 Hz cut-off every mode has less than the ratio (conservative)
    inside = s.frequencies < s.cutoff_hz
    assert np.all(z[inside][1:] < 0.01)


def test_given_coefficients_reproduce_the_study():
    # the study: alpha = 0.235, beta = 3.64e-4 give about 1 % at f1
    s = build_structure(_bridge(RayleighDamping(0.235, 3.64e-4)))
    assert modal_damping_ratios(s.system, s.modes)[0] == pytest.approx(0.00998, abs=1e-5)


@pytest.mark.parametrize("model", ["I", "II", "III"])
def test_ratio_is_kept_on_the_coupled_first_mode(model):
    """With a track the deck carries only part of each mode's mass; the ratio asked for must
    still be the first coupled mode's (the track's own dashpots add < 0.1 % of it)."""
    s = build_structure(_bridge(RatioDamping(0.01)), Track.from_parameters(model))
    assert modal_damping_ratios(s.system, s.modes)[0] == pytest.approx(0.01, rel=2e-3)


def test_table_6_6_default_ratio():
    b = Bridge(spans=(15.0,), E=40e9, I=0.2, mass=15000.0, damping=RatioDamping(code_damping_ratio("prestressed-concrete", 15.0)))
    s = build_structure(b)
    # 1.0 + 0.07 (20 - 15) = 1.35 %
    assert modal_damping_ratios(s.system, s.modes)[0] == pytest.approx(0.0135, rel=1e-9)


def test_whole_model_rayleigh_option():
    """deck_damping_only = false: alpha M + beta K of the whole coupled model; with the study's
    coefficients the first mode then gets about the no-track ratio again (0.998 %), plus the
    little the track dashpots add."""
    b = _bridge(RayleighDamping(0.235, 3.64e-4))
    deck_only = build_structure(b, Track.from_parameters("III"))
    whole = build_structure(b, Track.from_parameters("III", deck_damping_only=False))
    z_deck = modal_damping_ratios(deck_only.system, deck_only.modes)[0]
    z_whole = modal_damping_ratios(whole.system, whole.modes)[0]
    assert z_deck == pytest.approx(0.00954, abs=5e-5)
    assert z_whole == pytest.approx(0.00998, abs=2e-4)
    assert z_whole > z_deck
