"""The modal solver (``[analysis] solver = "modal"``, :mod:`railbridge.modal`): its step
recursion against closed forms, its filter against scipy's, its response against a closed-form
moving force and against the finite-element time integration ("fe") on a simply supported, a
continuous and an elastically supported deck, the mode-count convergence, the refusals, and
the paths through sweep files and ``railbridge check``.

Tolerances are justified where they are set; the measured numbers (2 cores, numba 0.68) are in
the docstrings and in the README ("Modal solver").  The "fe" references run with dt = 0.25 ms
where the time integration at the case's 1 ms is itself a few per cent off (continuous deck,
elastic supports): the modal recursion is exact for any step, so the comparison is with the
converged finite-element answer.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import analytic as A
from conftest import dump_toml, example_text
from railbridge.checks.design import deck_grid, design_check
from railbridge.cli import main
from railbridge.errors import CaseError, NotImplementedFeatureError
from railbridge.io.case_file import load_case, parse_case
from railbridge.io.results import read_json
from railbridge.modal._kernels import sosfiltfilt_flat
from railbridge.modal.basis import recursion_coefficients
from railbridge.modal.solver import ModalMaxima, _filter, integrate_passages, lowpass_compiled, passage_maxima
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RatioDamping, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.train import Train
from railbridge.post.filters import lowpass
from railbridge.passage import passages as _modal_passages
from railbridge.solve import prepare, run, run_many
from railbridge.solvers.modal import modal_refusal

import tomllib


def with_analysis(case: Case, **kw) -> Case:
    return dataclasses.replace(case, analysis=dataclasses.replace(case.analysis, **kw))


@pytest.fixture(scope="module")
def viaduct(tmp_path_factory) -> Case:
    p = tmp_path_factory.mktemp("viaduct") / "viaduct.toml"
    p.write_text(example_text(), encoding="utf-8")
    return load_case(p)


def peaks(case: Case, speeds=None, n_points: int | None = None):
    """(peak deflection, peak |filtered acceleration|), each (n_speeds, n_points)."""
    runs = run_many(case, case.analysis.speeds_kmh if speeds is None else speeds)
    d = np.array([r.displacement.max(axis=0) for r in runs])
    a = np.array([np.abs(r.acceleration).max(axis=0) for r in runs])
    return (d, a) if n_points is None else (d[:, :n_points], a[:, :n_points])


def with_deck_grid(case: Case) -> Case:
    """The case's outputs and :func:`deck_grid` (what ``railbridge check`` takes the deck
    acceleration over)."""
    grid = deck_grid(prepare(case).structure, [o.x for o in case.outputs])
    return dataclasses.replace(case, outputs=case.outputs + tuple(OutputPoint(n, x) for n, x in grid.items()))


def worst(a, b) -> float:
    """Largest relative difference of a against b."""
    return float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1.0)))


# --- the recursion and the filter ---------------------------------------------------------


def chopra_coefficients(w, z, dt):
    """Chopra, Dynamics of Structures, Table 5.2.1 (unit mass, under-damped): the exact
    recursion for a load linear over the step."""
    k = w * w
    e = math.exp(-z * w * dt)
    sq = math.sqrt(1 - z * z)
    wd = w * sq
    s, c = math.sin(wd * dt), math.cos(wd * dt)
    r = z / sq
    return np.array([
        e * (r * s + c),
        e * s / wd,
        (2 * z / (w * dt) + e * (((1 - 2 * z * z) / (wd * dt) - r) * s - (1 + 2 * z / (w * dt)) * c)) / k,
        (1 - 2 * z / (w * dt) + e * ((2 * z * z - 1) / (wd * dt) * s + 2 * z / (w * dt) * c)) / k,
        -e * (w / sq) * s,
        e * (c - r * s),
        (-1 / dt + e * ((w / sq + z / (dt * sq)) * s + c / dt)) / k,
        (1 - e * (r * s + c)) / (k * dt),
    ])


@pytest.mark.parametrize("f, zeta, dt", [(2.7, 0.01, 1e-3), (68.0, 0.078, 1e-3), (5.0, 0.3, 0.01), (300.0, 0.5, 1e-3)])
def test_recursion_coefficients_are_chopras(f, zeta, dt):
    # the matrix exponential against the closed forms; Chopra's C and D lose digits to
    # cancellation at small omega dt (2e-12 at 2.7 Hz and 1 ms), hence 1e-10
    w = 2 * math.pi * f
    got = recursion_coefficients(np.array([w]), np.array([zeta]), dt)[0]
    np.testing.assert_allclose(got, chopra_coefficients(w, zeta, dt), rtol=1e-10)


def test_recursion_coefficients_overdamped_and_static():
    # over-damped (zeta = 2) and a static load: the recursion must converge to q = p / omega^2
    w, dt = 2 * math.pi * 10, 1e-3
    for zeta in (0.05, 1.0, 2.0):
        c = recursion_coefficients(np.array([w]), np.array([zeta]), dt)[0]
        q = qd = 0.0
        for _ in range(20_000):
            q, qd = c[0] * q + c[1] * qd + (c[2] + c[3]), c[4] * q + c[5] * qd + (c[6] + c[7])
        assert q == pytest.approx(1 / w**2, rel=1e-9) and abs(qd) < 1e-9


def test_compiled_filter_is_scipys():
    # the compiled zero-phase low-pass of the modal solver does scipy's arithmetic (same
    # sections, padding and initial states), compiled with fastmath (FMA contraction): equal
    # to post.filters.lowpass to rounding, asserted to 1e-12 of the signal's largest value
    rng = np.random.default_rng(1)
    lengths = np.array([500, 9000, 7321, 60])
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    x = rng.standard_normal((int(lengths.sum()), 3)).cumsum(axis=0)
    sos, zi, padlen = _filter(30.0, 1e-3)
    out = np.full_like(x, np.nan)
    sosfiltfilt_flat(sos, zi, padlen, x, starts, lengths, out)
    for a, n in zip(starts, lengths):
        ref = lowpass(x[a:a + n], 1e-3, 30.0)
        np.testing.assert_allclose(out[a:a + n], ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    y = rng.standard_normal((800, 2))
    np.testing.assert_allclose(lowpass_compiled(y, 1e-3, 30.0), lowpass(y, 1e-3, 30.0), rtol=0, atol=1e-12)


# --- closed form: a moving force on a simply supported beam ------------------------------

L, E, I, MASS = 23.5, 40e9, 0.4835, 21080.0
EI = E * I
P = 100e3
F1 = float(A.simply_supported_frequency(1, L, EI, MASS))


def force_case(alpha: float, dt: float, modes=None) -> Case:
    bridge = Bridge((L,), E, I, MASS, RayleighDamping(0.0, 0.0), element_length=L / 20)
    v = alpha * 2 * F1 * L
    return Case("force", bridge, Train("force", [0.0], [P]),
                Analysis(dt=dt, speeds_kmh=(3.6 * v,), free_vibration=1.0 / F1, solver="modal", modes=modes),
                (OutputPoint("mid", L / 2),))


@pytest.mark.parametrize("alpha", [0.25, 0.5, 1.0, 2.0])
def test_moving_force_against_frybas_series(alpha, record_property):
    """Undamped 23.5 m beam, 20 elements, one force at alpha = v / (2 f1 L), the whole
    mid-span history (crossing and a first-mode period of free vibration) against the
    200-mode series (tests/analytic.py).  Measured: 0.074-0.086 % of the static deflection.

    Budget: the modal solver keeps the modes up to 3 x 30 Hz (1, 3, 5 count at mid-span), so
    the series' modes 7, 9, ... are left out: sum 1/j^4 over them, 0.06 % of the static
    deflection; the 20-element modes are within 1e-4 of the beam's; the force is linear over
    each 0.5 ms step.  Tolerance 0.3 %, under the finite-element test's 0.5 %."""
    dt = 5e-4
    case = force_case(alpha, dt)
    r = run(case, case.analysis.speeds_kmh[0])
    v = alpha * 2 * F1 * L
    w = r.displacement[:, 0]
    wa = A.fryba_midspan(r.t, L, EI, MASS, P, v)
    err = float(np.max(np.abs(w - wa))) / A.ss_midspan_static(P, L, EI)
    record_property("history_error_over_static", err)
    assert err < 3e-3


# --- against the finite-element time integration -----------------------------------------


def test_reference_viaduct_against_fe(viaduct, record_property):
    """The bundled viaduct, ICE2 at the 33 speeds 140-300 km/h, dt = 1 ms, against "fe" at
    the same dt: at mid-span and over the deck grid of ``railbridge check`` (the largest
    filtered acceleration of any node, as the check takes it).  Measured: peak deflection
    0.068 %, peak filtered acceleration 0.54 % at mid-span and 0.66 % over the deck (5 modes,
    2.72-68.1 Hz); the finite-element answer itself moves by 0.06 % / 0.3 % from dt = 1 to
    0.25 ms."""
    case = with_deck_grid(viaduct)
    d_fe, a_fe = peaks(case)
    d_m, a_m = peaks(with_analysis(case, solver="modal"))
    record_property("displacement", worst(d_m[:, 0], d_fe[:, 0]))
    record_property("acceleration", worst(a_m[:, 0], a_fe[:, 0]))
    record_property("deck_acceleration", worst(a_m.max(axis=1), a_fe.max(axis=1)))
    assert worst(d_m[:, 0], d_fe[:, 0]) < 5e-3  # issue 14: 0.5 %
    assert worst(a_m[:, 0], a_fe[:, 0]) < 2e-2  # issue 14: 2 %
    assert worst(a_m.max(axis=1), a_fe.max(axis=1)) < 2e-2


def continuous_case(viaduct) -> Case:
    bridge = dataclasses.replace(viaduct.bridge, spans=(20.0, 25.0, 20.0), damping=RatioDamping(0.01),
                                 support_stiffness=())
    outs = (OutputPoint("span1", 10.0), OutputPoint("span2", 32.5), OutputPoint("span3", 55.0))
    return dataclasses.replace(viaduct, bridge=bridge, outputs=outs)


@pytest.fixture(scope="module")
def continuous_fe(viaduct):
    """The continuous deck's "fe" peaks at dt = 0.25 ms (its converged answer)."""
    return peaks(with_analysis(continuous_case(viaduct), dt=2.5e-4))


def test_continuous_deck_against_fe(viaduct, continuous_fe, record_property):
    """20 + 25 + 20 m continuous deck (the viaduct's section, 1 % damping), ICE2 at 33 speeds,
    mid-span of each span, modal at dt = 1 ms against "fe" at 0.25 ms.  Measured: deflection
    0.10 %, filtered acceleration 0.83 % (13 modes, 3.05-70.3 Hz); "fe" at 1 ms is itself
    0.14 % / 2.8 % off its 0.25 ms answer (and 2.9 % off the modal one)."""
    d_fe, a_fe = continuous_fe
    d_m, a_m = peaks(with_analysis(continuous_case(viaduct), solver="modal"))
    record_property("displacement", worst(d_m, d_fe))
    record_property("acceleration", worst(a_m, a_fe))
    assert worst(d_m, d_fe) < 5e-3
    assert worst(a_m, a_fe) < 2e-2


def elastic_case(viaduct) -> Case:
    bridge = dataclasses.replace(viaduct.bridge, support_stiffness=(2e9, 2e9))
    return dataclasses.replace(viaduct, bridge=bridge, outputs=(OutputPoint("midspan", 11.75), OutputPoint("L_8", L / 8)))


def test_elastic_supports_against_fe(viaduct, record_property):
    """The viaduct on 2 GN/m bearings (f1 = 2.68 Hz), ICE2 at 17 speeds 140-300 km/h, at
    mid-span and L/8, modal at dt = 1 ms against "fe" at 0.25 ms.  Measured: deflection
    0.053 %, filtered acceleration 1.6 % (7 modes, 2.68-88.3 Hz); "fe" at 1 ms is itself
    1.3 % (mid-span) and 3.2 % (L/8) off its answer at 0.125 ms: the axle loads step onto the
    moving deck end, a load history no step resolves exactly."""
    case = elastic_case(viaduct)
    speeds = case.analysis.speeds_kmh[::2]
    d_fe, a_fe = peaks(with_analysis(case, dt=2.5e-4), speeds)
    d_m, a_m = peaks(with_analysis(case, solver="modal"), speeds)
    record_property("displacement", worst(d_m, d_fe))
    record_property("acceleration", worst(a_m, a_fe))
    assert worst(d_m, d_fe) < 5e-3
    assert worst(a_m, a_fe) < 2e-2


def test_elastic_support_acceleration_is_no_start_artefact(viaduct):
    """A load that sits on an elastic support's vertical DOF at t = 0 was an initial
    acceleration M^-1 F, kept whole by the filter's odd padding at the record's start (93.9
    m/s^2 "filtered" at the support node at 200 km/h); the passage now starts one step earlier
    (passage.start_position) and the support node's filtered acceleration is of the order of the
    deck's (1-2.5 m/s^2), by either solver."""
    case = dataclasses.replace(elastic_case(viaduct), outputs=(OutputPoint("support", 0.0), OutputPoint("midspan", 11.75)))
    for solver in ("fe", "modal"):
        r = run(with_analysis(case, solver=solver), 200.0)
        assert r.acceleration_raw[0, 0] == 0.0
        a = np.abs(r.acceleration).max(axis=0)
        assert a[0] < 2 * a[1], (solver, a)


def test_mode_count_convergence(viaduct, continuous_fe, record_property):
    """Modes up to 1, 2, 3 ("auto") and 6 times the acceleration cut-off (30 Hz) against "fe"
    at 0.25 ms, ICE2 at 140-300 km/h: on the viaduct the largest error of the peak filtered
    acceleration over the deck grid (17 speeds), on the continuous deck at the three
    mid-spans (33 speeds).

    Measured (viaduct deck / continuous): to 1 x the cut-off (the EN rule alone: 3 and 7
    modes) 2.2 % / 13 %, to 2 x (4 and 10 modes) 0.54 % / 1.6 %, to 3 x (5 and 13, "auto")
    0.20 % / 0.83 %, to 6 x (8 and 20) 0.08 % / 0.84 %; the deflection 0.11 % / 1.6 % at
    1 x, 0.11 % / 0.23 % at 2 x, 0.01 % / 0.10 % at 3 x.  Asserted: "auto" within 1 % in
    acceleration and 0.5 % in deflection on both, and the bare cut-off rule at least three
    times further off (why "auto" goes further)."""
    viaduct_grid = with_deck_grid(with_analysis(viaduct, speeds_kmh=viaduct.analysis.speeds_kmh[::2]))
    d_fe, a_fe = peaks(with_analysis(viaduct_grid, dt=2.5e-4))
    cases = {"viaduct": (viaduct_grid, d_fe[:, :1], a_fe.max(axis=1)),
             "continuous": (continuous_case(viaduct), *continuous_fe)}
    errors = {}
    for name, (case, d_ref, a_ref) in cases.items():
        p = prepare(with_analysis(case, solver="modal", modes=min(40, prepare(case).structure.n_dof)))
        f, fc = p.modal.frequencies, p.structure.cutoff_hz
        assert prepare(with_analysis(case, solver="modal")).modal.n_modes == np.count_nonzero(f <= 3 * fc)
        for multiple in (1, 2, 3, 6):
            modes = max(3, int(np.count_nonzero(f <= multiple * fc)))
            d, a = peaks(with_analysis(case, solver="modal", modes=modes))
            if name == "viaduct":
                d, a = d[:, :1], a.max(axis=1)
            errors[name, multiple] = (worst(d, d_ref), worst(a, a_ref))
            record_property(f"{name}_{multiple}x_{modes}_modes", errors[name, multiple])
    for name in cases:
        assert errors[name, 3][1] < 1e-2 and errors[name, 3][0] < 5e-3
        assert errors[name, 1][1] > 3 * errors[name, 3][1]
        assert errors[name, 2][0] < 5e-3 and errors[name, 6][1] < 1e-2


def test_batches_do_not_change_a_speed(viaduct):
    # every passage of a batch is computed on its own (the filter runs a chunk's passages side
    # by side, in SIMD lanes and a scalar remainder): run() and run_many() give the same bits,
    # so a resumed sweep's speeds equal an uninterrupted one's whatever their companions
    case = with_analysis(viaduct, solver="modal", free_vibration=0.2)
    speeds = tuple(140.0 + 5.0 * i for i in range(17))  # a chunk of 16 and one of 1
    many = dict(zip(speeds, run_many(case, speeds)))
    for v in (140.0, 175.0, 215.0, 220.0):
        r = many[v]
        one = run(case, v)
        np.testing.assert_array_equal(one.displacement, r.displacement)
        np.testing.assert_array_equal(one.acceleration, r.acceleration)
        np.testing.assert_array_equal(one.t, r.t)
        fe = run(with_analysis(case, solver="fe"), v)
        np.testing.assert_array_equal(one.t, fe.t)  # the time integration's grid
        assert one.t_last_axle_off == fe.t_last_axle_off



def test_first_step_bounds_are_exact():
    # the modal forces find when an axle crosses a node from a guess and four probes instead
    # of a search: it must be the search's answer exactly (the time integration's positions
    # s_i = x0 + v (i dt)), including nodes hit exactly and the last node (inclusive)
    from railbridge.modal._kernels import _first_step_at

    def search(x0, v, dt, x, guess, last, inclusive):
        j = guess
        while j <= last:
            s = x0 + v * (j * dt)
            if s > x or (s == x and not inclusive):
                break
            j += 1
        return min(j, last + 1)

    rng = np.random.default_rng(7)
    dt, last = 1e-3, 12_000
    for _ in range(3000):
        v = float(rng.uniform(5.0, 120.0))
        x0 = float(rng.uniform(-400.0, 0.0))
        j = int(rng.integers(0, last))
        # half the nodes on a step's position exactly, the others anywhere
        x = x0 + v * (j * dt) if rng.random() < 0.5 else float(rng.uniform(-1.0, 60.0))
        guess = int(rng.integers(0, max(1, j)))
        for inclusive in (False, True):
            assert _first_step_at(x0, v, dt, 1.0 / (v * dt), x, guess, last, inclusive) == \
                search(x0, v, dt, x, guess, last, inclusive), (x0, v, x, guess, inclusive)


def modal_histories(case: Case, speeds, velocity: bool = False, filtered: bool = True):
    """``integrate_passages`` of ``case`` (modal) at ``speeds``, as the design check builds
    the passages (the time integration's start and duration)."""
    p = prepare(case)
    hists, _ = integrate_passages(p.modal, p.observation, _modal_passages(case, speeds), p.structure.cutoff_hz,
                                  velocity=velocity, filtered=filtered)
    return p, hists


@pytest.mark.parametrize("which", ["viaduct", "continuous-elastic"])
def test_passage_maxima_are_the_histories_maxima(viaduct, which):
    # the design check's path (railbridge.modal.passage_maxima: no histories, the deck grid
    # reduced to its largest filtered acceleration, steps skipped by a bound) must give the
    # maxima of the histories bit for bit -- value, first step, first node of equal values --
    # and a passage's maxima must not depend on its companions
    case = with_deck_grid(with_analysis(viaduct, solver="modal", free_vibration=0.3))
    if which == "continuous-elastic":
        case = with_deck_grid(with_analysis(dataclasses.replace(
            continuous_case(viaduct), bridge=dataclasses.replace(continuous_case(viaduct).bridge,
                                                                 support_stiffness=(3e9,) * 4)),
            solver="modal", free_vibration=0.3))
    n_full = 1 if which == "viaduct" else 3
    speeds = tuple(140.0 + 10.0 * i for i in range(17))  # a chunk of 16 and one of 1
    p, hists = modal_histories(case, speeds)
    assert len(case.outputs) > p.modal.n_modes  # else passage_maxima declines (None)
    got = passage_maxima(p.modal, p.observation, _modal_passages(case, speeds), p.structure.cutoff_hz, n_full)
    alone = passage_maxima(p.modal, p.observation, _modal_passages(case, speeds[3:4]), p.structure.cutoff_hz, n_full)
    assert all(np.array_equal(getattr(alone[0], k), getattr(got[3], k)) for k in ModalMaxima.__dataclass_fields__)
    for h, m in zip(hists, got):
        d, a, raw = np.abs(h.displacement), np.abs(h.acceleration_filtered), np.abs(h.acceleration)
        np.testing.assert_array_equal(m.max_displacement, d[:, :n_full].max(axis=0))
        np.testing.assert_array_equal(m.step_max_displacement, d[:, :n_full].argmax(axis=0))
        np.testing.assert_array_equal(m.max_acceleration, a[:, :n_full].max(axis=0))
        np.testing.assert_array_equal(m.step_max_acceleration, a[:, :n_full].argmax(axis=0))
        np.testing.assert_array_equal(m.max_acceleration_raw, raw[:, :n_full].max(axis=0))
        grid = a[:, n_full:]
        node = int(grid.max(axis=0).argmax())  # the first node of the largest (max() of the rows)
        assert m.grid_max_acceleration == grid.max()
        assert (m.grid_output, m.grid_step) == (n_full + node, int(grid[:, node].argmax()))


def test_velocity_against_the_displacement_and_fe(viaduct, record_property):
    """``integrate_passages(..., velocity=True)``: the observed q' of the recursion at
    mid-span, ICE2 at 160 and 250 km/h.

    1. Against the central difference of the displacement history, (u_{i+1} - u_{i-1}) /
       (2 dt): its error is dt^2 u''' / 6, so it must be small and fall as dt^2.  Measured
       (largest, over the history, of |difference| / max |v|): 1.3e-4 / 6e-5 at dt = 1 ms,
       8e-6 / 4e-6 at 0.25 ms (16 x less).  Asserted: < 5e-4 at 1 ms and at least 8 x less
       at 0.25 ms (a velocity off by a step or a factor fails both).
    2. Against the time integration's velocity, Newmark's v_{i+1} = v_i + dt/2 (a_i +
       a_{i+1}) from rest applied to its recorded acceleration (the observation is linear),
       same dt: measured 0.18 % / 0.11 % of max |v| over the history, the peaks 0.04 % /
       0.05 % apart -- the displacements' own agreement (0.07 %, modal truncation and
       Newmark's period error).  Asserted: 1 % over the history, 0.5 % at the peak.
    3. Not asked for, none is returned; without the low-pass (``filtered=False``) the raw
       histories are the same bits."""
    errors = {}
    for dt in (1e-3, 2.5e-4):
        case = with_analysis(viaduct, solver="modal", dt=dt)
        for v in (160.0, 250.0):
            _, (h,) = modal_histories(case, [v], velocity=True)
            assert h.velocity.shape == h.displacement.shape and h.velocity.dtype == np.float64
            u, vel = h.displacement[:, 0], h.velocity[:, 0]
            top = np.abs(vel).max()
            errors[dt, v] = np.abs((u[2:] - u[:-2]) / (2 * dt) - vel[1:-1]).max() / top
            if dt == 1e-3:
                a = run(with_analysis(case, solver="fe"), v).acceleration_raw[:, 0]
                v_fe = np.concatenate([[0.0], np.cumsum(dt / 2 * (a[1:] + a[:-1]))])
                record_property(f"fe_{v:g}", float(np.abs(v_fe - vel).max() / top))
                assert np.abs(v_fe - vel).max() < 1e-2 * top
                assert abs(np.abs(v_fe).max() / top - 1) < 5e-3
    record_property("central_difference", {f"{k[0]:g}/{k[1]:g}": float(e) for k, e in errors.items()})
    for v in (160.0, 250.0):
        assert errors[1e-3, v] < 5e-4
        assert errors[2.5e-4, v] < errors[1e-3, v] / 8
    _, (h,) = modal_histories(with_analysis(viaduct, solver="modal"), [200.0])
    assert h.velocity is None
    _, (raw,) = modal_histories(with_analysis(viaduct, solver="modal"), [200.0], velocity=True, filtered=False)
    assert raw.acceleration_filtered is None
    np.testing.assert_array_equal(raw.displacement, h.displacement)
    np.testing.assert_array_equal(raw.acceleration, h.acceleration)

# --- the case file and the refusals -------------------------------------------------------


def parse(data) -> Case:
    return parse_case(data, source="case.toml")


def test_solver_and_modes_keys(case_data):
    assert parse(case_data).analysis.solver == "auto"
    assert parse(case_data).analysis.resolved_solver == "fe"
    case_data["analysis"]["solver"] = "modal"
    a = parse(case_data).analysis
    assert (a.solver, a.modes, a.resolved_solver) == ("modal", None, "modal")
    case_data["analysis"]["modes"] = "auto"
    assert parse(case_data).analysis.modes is None
    case_data["analysis"]["modes"] = 8
    assert parse(case_data).analysis.modes == 8
    for bad in (0, 2.5, "all", True):
        case_data["analysis"]["modes"] = bad
        with pytest.raises(CaseError, match="analysis.modes"):
            parse(case_data)
    case_data["analysis"]["solver"] = "fe"
    case_data["analysis"]["modes"] = 8
    with pytest.raises(CaseError, match="analysis.modes.*modal solver only"):
        parse(case_data)
    del case_data["analysis"]["modes"]
    case_data["analysis"]["solver"] = "modle"
    with pytest.raises(CaseError, match="analysis.solver.*'modal'"):
        parse(case_data)


@pytest.mark.parametrize("method", ["der", "lir"])
def test_single_mode_methods_have_maxima_but_no_histories(case_data, method):
    """DER and LIR are members of the solver registry: prepared like every method, with
    maxima (railbridge.solve.maxima) but no histories (run refuses, naming the key)."""
    from railbridge.solve import maxima

    case_data["analysis"]["solver"] = method
    case = parse(case_data)
    assert case.analysis.solver == method
    p = prepare(case)
    assert p.solver == method and not p.method.histories
    (m,) = maxima(case, [260.0], p)
    assert m.speed_kmh == 260.0 and m.rows[0]["max_acceleration_ms2"] > 1.0
    with pytest.raises(NotImplementedFeatureError, match="analysis.solver"):
        run(case, 260.0, p)


def test_refused_with_a_track(case_data):
    case_data["analysis"]["solver"] = "modal"
    case_data["track"] = {"model": "I"}
    with pytest.raises(CaseError) as e:
        parse(case_data)
    assert e.value.key == "analysis.solver" and e.value.source == "case.toml"
    assert "track model (I)" in str(e.value) and 'solver = "fe"' in str(e.value)


def test_refused_with_vehicles(case_data):
    case_data["analysis"]["solver"] = "modal"
    case_data["train"]["model"] = "sprung-mass"
    with pytest.raises(CaseError) as e:
        parse(case_data)
    assert e.value.key == "analysis.solver"
    assert "vehicles (train model 'sprung-mass')" in str(e.value) and 'solver = "fe"' in str(e.value)


def test_refused_for_a_case_built_in_code(viaduct):
    # the same refusal from prepare() for a Case that did not come through the file reader
    track_case = parse_case(tomllib.loads(example_text().replace('model = "none"', 'model = "II"')))
    case = with_analysis(track_case, solver="modal")
    assert modal_refusal(case) is not None
    with pytest.raises(CaseError, match="analysis.solver.*track model.*solver = \"fe\""):
        prepare(case)
    assert modal_refusal(viaduct) is None


def test_validation_stays_light():
    # reading a case with solver = "modal" imports neither numba nor scipy (tests/test_startup.py)
    code = (
        "from railbridge.io.case_file import parse_case\n"
        "import tomllib, json, sys\n"
        "from importlib import resources\n"
        "text = (resources.files('railbridge') / 'examples' / 'reference-viaduct.toml').read_text()\n"
        "text = text.replace('dt = 0.001', 'dt = 0.001\\nsolver = \"modal\"\\nmodes = 6')\n"
        "case = parse_case(tomllib.loads(text))\n"
        "assert case.analysis.solver == 'modal' and case.analysis.modes == 6\n"
        "import railbridge.modal\n"
        "print(json.dumps(sorted({m.partition('.')[0] for m in sys.modules} & {'numba', 'scipy', 'llvmlite'})))\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout.strip().splitlines()[-1]) == []


# --- through sweep files and the design check --------------------------------------------


def call(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


def test_modal_sweep_files_and_resume(tmp_path):
    text = example_text().replace("free_vibration = 1.0", "free_vibration = 0.2\nsolver = \"modal\"")
    case_file = tmp_path / "modal.toml"
    case_file.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    rc, stdout, err = call("sweep", case_file, "--speeds-kmh", "200:220:5", "--out", out, "--no-plots")
    assert rc == 0, err
    summary = read_json(out / "summary.json")
    assert summary["analysis"]["integrator"] == "modal" and summary["complete"] is True
    assert summary["analysis"]["integrator_parameters"]["modes"] == 5
    first = (out / "envelope.csv").read_bytes()
    rc, stdout, err = call("sweep", case_file, "--speeds-kmh", "200:220:5", "--out", out, "--no-plots")
    assert rc == 0, err
    assert "5 of 5 speed(s) finished before" in stdout
    assert (out / "envelope.csv").read_bytes() == first
    # another solver is another setting: the earlier results are not reused
    case_file.write_text(text.replace('solver = "modal"', 'solver = "fe"'), encoding="utf-8")
    rc, stdout, err = call("sweep", case_file, "--speeds-kmh", "200:220:5", "--out", out, "--no-plots")
    assert rc == 0, err
    assert "computed with other settings: discarded" in stdout


def design_case(solver: str | None = None) -> Case:
    data = tomllib.loads(example_text())
    data["design"] = {"line_speed_kmh": 200.0, "trains": ["ICE2", "HSLM-A1"], "start_speed_kmh": 180.0,
                      "step_kmh": 10.0, "track": "ballasted"}
    data["analysis"]["free_vibration"] = 0.5
    if solver is not None:
        data["analysis"]["solver"] = solver
    return parse_case(data)


def test_check_uses_the_modal_solver_unless_told(record_property):
    """``railbridge check`` runs its moving-load design trains with the modal solver when the
    case does not choose, and says so; ``solver = "fe"`` forces the time integration.  The
    governing values agree within the validation tolerances (measured: acceleration 0.07 %
    and 0.06 %)."""
    auto = design_check(design_case())
    assert auto["solver"].startswith("modal (exact modal recursion of 5 deck modes") and "ICE2, HSLM-A1" in auto["solver"]
    assert all(r["solver"].startswith("modal") for r in auto["runs"])
    fe = design_check(design_case("fe"))
    assert fe["solver"] == "fe (newmark, dt = 0.001 s) for ICE2, HSLM-A1"
    for a, b in zip(auto["runs"], fe["runs"]):
        record_property(f"{a['train']}_acc", a["max_acceleration_ms2"] / b["max_acceleration_ms2"] - 1)
        assert a["max_acceleration_ms2"] == pytest.approx(b["max_acceleration_ms2"], rel=2e-2)
        assert a["max_displacement_m"] == pytest.approx(b["max_displacement_m"], rel=5e-3)
    assert design_check(design_case("modal"))["solver"] == auto["solver"]


def test_check_prints_the_solver(tmp_path):
    data = tomllib.loads(example_text())
    data["design"] = {"line_speed_kmh": 200.0, "trains": ["ICE2"], "start_speed_kmh": 190.0, "step_kmh": 10.0}
    data["analysis"]["free_vibration"] = 0.5
    p = tmp_path / "check.toml"
    p.write_text(dump_toml(data), encoding="utf-8")
    rc, stdout, err = call("check", p, "--out", tmp_path / "out")
    assert "  solver: modal (exact modal recursion of 5 deck modes" in stdout, stdout + err
    assert json.loads((tmp_path / "out" / "check.json").read_text())["solver"].startswith("modal")


@pytest.mark.parametrize("n_full", [0, 2])
def test_passage_maxima_ties_of_the_grid(viaduct, n_full):
    # the deck grid's outputs twice over (the second copy reversed): every value of the grid
    # is reached at two outputs, so the kernel's pruning (a bound per block of steps and per
    # group of outputs) and its tie rule must still give the histories' choice -- the largest
    # value, then the first output, then the first step -- bit for bit
    case = with_deck_grid(with_analysis(viaduct, solver="modal", free_vibration=0.3))
    speeds = (150.0, 220.0, 300.0)
    p = prepare(case)
    obs = p.observation
    nf = n_full
    grid = np.arange(nf, obs.n_obs)
    rows = np.concatenate([np.arange(nf), grid, grid[::-1]])
    twice = type(obs)(obs.idx[rows], obs.weights[rows])
    hists, _ = integrate_passages(p.modal, twice, _modal_passages(case, speeds), p.structure.cutoff_hz)
    got = passage_maxima(p.modal, twice, _modal_passages(case, speeds), p.structure.cutoff_hz, nf)
    for h, m in zip(hists, got):
        a = np.abs(h.acceleration_filtered)
        np.testing.assert_array_equal(m.max_acceleration, a[:, :nf].max(axis=0))
        np.testing.assert_array_equal(m.step_max_acceleration, a[:, :nf].argmax(axis=0))
        g = a[:, nf:]
        node = int(g.max(axis=0).argmax())
        assert m.grid_max_acceleration == g.max()
        assert (m.grid_output, m.grid_step) == (nf + node, int(g[:, node].argmax()))
        assert node < len(grid)  # of the two equal outputs, the first
