"""Physics validation: railbridge against closed forms, benchmarks and the reference study.

Every test asserts numbers; each tolerance is justified where it is set.  Measured values
are attached with ``record_property`` (visible in ``--junitxml`` output) and are the numbers
quoted in docs/validation.md.

References: /work/shared/reference/benchmarks.md (B1 Frýba, regularly spaced loads, B3),
reference-study.txt (the 23.5 m viaduct), trains.md (ICE2), tests/analytic.py (closed forms,
derived there).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import analytic as A
from railbridge.fe.static import influence_line, lm71_deflection, static_displacement
from railbridge.fe.structure import build_structure, default_element_length
from railbridge.io.case_file import load_case
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.train import Train
from railbridge.post.filters import lowpass
from railbridge.post.spectral import amplitude_spectrum
from railbridge.solve import run
from railbridge.sweep import sweep

EXAMPLE = Path(__file__).resolve().parents[1] / "src" / "railbridge" / "examples" / "reference-viaduct.toml"

# The reference viaduct's section, reused for the generic benchmarks (any beam would do; this
# one gives realistic frequencies and speeds).
L = 23.5  # m
E = 40e9  # Pa
I = 0.4835  # m^4
MASS = 21080.0  # kg/m
EI = E * I
P = 100e3  # N, single moving force (the response is linear: only ratios are asserted)
UNDAMPED = RayleighDamping(0.0, 0.0)
F1 = float(A.simply_supported_frequency(1, L, EI, MASS))  # 2.7244 Hz
W_STATIC = A.ss_midspan_static(P, L, EI)  # P L^3 / 48 EI


def ss_bridge(n_elements=20, damping=UNDAMPED, **kw):
    return Bridge((L,), E, I, MASS, damping, element_length=L / n_elements, **kw)


def force_case(bridge, offsets, loads, dt, free_vibration, x=L / 2):
    return Case(
        "validation", bridge, Train("forces", offsets, loads),
        Analysis(dt=dt, speeds_kmh=(100.0,), free_vibration=free_vibration),
        (OutputPoint("mid", x),),
    )


def dt_fifth_mode(structure):
    """1/20 of the 5th mode's period.

    benchmarks.md asks for dt <= T/20 of the highest *retained* mode.  A consistent-mass
    model's highest mode (~ thousands of Hz) carries nothing: the mid-span deflection of mode
    j under a moving force scales as 1/j^4, so modes 7, 9, ... together hold
    sum_{j>=7, odd} 1/j^4 = 0.06 % of it, well under the 0.5 % tolerance.  Modes 1-5 are the
    retained ones; with dt = T5/20 the average-acceleration period error (omega dt)^2/12 is
    0.8 % on mode 5 (0.16 % of the response), 0.03 % on mode 3 and 1e-5 on mode 1.
    """
    return 1.0 / (20.0 * float(structure.frequencies[4]))


# --- analytic reference self-checks ----------------------------------------------------------

# benchmarks.md B1 table: alpha -> (max during crossing, max incl. free vibration)
FRYBA_TABLE = {
    0.10: (1.0965, 1.0965), 0.25: (1.2576, 1.2576), 0.30: (1.4105, 1.4105), 0.40: (1.6129, 1.6129),
    0.50: (1.7054, 1.7054), 0.60: (1.7311, 1.7311), 0.70: (1.7204, 1.7204), 0.80: (1.6762, 1.6787),
    0.999: (1.5487, 1.5487), 1.20: (1.3380, 1.3993), 1.50: (1.0238, 1.1671), 2.00: (0.6710, 0.9489),
}


def test_fryba_series_reproduces_benchmark_table(record_property):
    # The series (61 modes, truncation 1.4e-6) must give the table to its printed
    # 4 decimals: |error| <= 5e-5 rounding + 1e-5 for the 20 001-point time grid.
    for alpha, (during, total) in FRYBA_TABLE.items():
        assert A.fryba_daf(alpha) == pytest.approx(during, abs=6e-5), alpha
        assert A.fryba_daf(alpha, free_vibration_periods=3.0) == pytest.approx(total, abs=6e-5), alpha
    # the peak over speeds: 1.7317 at alpha ~ 0.615.  The curve is flat there (the DAF at
    # 0.615 and at the true maximiser 0.6170 differ by 1e-5), so the location is checked to
    # +-0.005 only; the value to the table's 4 decimals.
    opt = minimize_scalar(lambda a: -A.fryba_daf(a), bounds=(0.55, 0.70), method="bounded",
                          options={"xatol": 1e-5})
    record_property("peak_alpha", float(opt.x))
    record_property("peak_daf", float(-opt.fun))
    assert -opt.fun == pytest.approx(1.7317, abs=6e-5)
    assert opt.x == pytest.approx(0.615, abs=0.005)


def test_winkler_reference_values():
    # benchmarks.md B3 check values, quoted to 5 significant digits (+- half a unit).
    EIr, k = 1.2831e7, 104e6
    assert A.winkler_beta(k, EIr) == pytest.approx(1.1931, abs=5e-5)
    assert A.winkler_deflection(0.0, 100e3, k, EIr) == pytest.approx(0.5736e-3, abs=5e-8)


def test_two_span_closed_forms_are_consistent():
    # Unequal-span equation -> equal-span roots as L2 -> L1 (z = pi, 3.9266, 2 pi), and a
    # very stiff end spring -> simply supported.  Roots are bisected to 1e-12.
    r = A.two_span_frequencies(L, L, EI, MASS, 3) / F1
    assert r == pytest.approx([1.0, (3.92660231 / math.pi) ** 2, 4.0], rel=1e-7)
    r2 = A.two_span_frequencies(L, L * (1 + 1e-7), EI, MASS, 3) / F1
    assert r2 == pytest.approx(r, rel=1e-5)
    rk = A.elastic_end_frequencies(L, EI, MASS, 1e16, 3) / F1
    assert rk == pytest.approx([1.0, 4.0, 9.0], rel=1e-6)


# --- B1: Frýba moving force ------------------------------------------------------------------

# alpha -> reference DAF ("max incl. free vibration" row; 0.615 is the quoted peak; 1.00 is
# tabulated at 0.999, which is where we run it: the DAF falls by 0.66 per unit alpha there)
FRYBA_CASES = {0.25: 1.2576, 0.5: 1.7054, 0.615: 1.7317, 0.999: 1.5487, 2.0: 0.9489}


@pytest.fixture(scope="module")
def fryba_model():
    br = ss_bridge(20)
    return br, build_structure(br)


@pytest.mark.parametrize("alpha", list(FRYBA_CASES))
def test_fryba_moving_force(alpha, fryba_model, record_property):
    br, st = fryba_model
    assert st.mesh.x.size - 1 >= 20
    dt = dt_fifth_mode(st)
    v = alpha * 2.0 * F1 * L
    # one first-mode period of free vibration holds the free-vibration maximum (the analytic
    # maximum over 1 and over 3 periods agree to 1e-7 for every tabulated alpha)
    case = force_case(br, [0.0], [P], dt, free_vibration=1.0 / F1)
    r = run(case, v * 3.6)
    w = r.displacement[:, 0]
    daf = float(w.max()) / W_STATIC
    ref = FRYBA_CASES[alpha]
    record_property("daf", daf)
    record_property("daf_ref", ref)
    # benchmarks.md: +-0.5 % with >= 20 elements and dt <= T/20 of the highest retained mode
    assert daf == pytest.approx(ref, rel=5e-3)

    # Whole history against the series (same t, including the free vibration).  Error budget
    # for the worst case, alpha = 2 (t_end = 0.46 s, the largest higher-mode content): the
    # Newmark period error (omega dt)^2/12 becomes a phase drift omega t (omega dt)^2/12:
    # mode 1: 6e-5 rad; mode 3 (free amplitude 2.1 % of w_static): 0.08 rad -> 0.15 %;
    # mode 5 (amplitude 0.1 %) is fully dephased -> <= 0.2 %; modes >= 7: < 0.05 %; the
    # mesh's frequency errors (< 1.1e-4, test_simply_supported_frequencies) add little.
    # Total < 0.45 %: tolerance 0.5 % of the static deflection.
    wa = A.fryba_midspan(r.t, L, EI, MASS, P, v)
    err = float(np.max(np.abs(w - wa))) / W_STATIC
    record_property("history_error_over_static", err)
    assert err < 5e-3


def test_fryba_cancellation_single_force(fryba_model, record_property):
    # benchmarks.md B1 / Yang et al.: a single force leaving the span at alpha = 1/(2k+1)
    # (L/d = k + 1/2 at the first resonance) leaves the beam at rest, in every mode (see
    # analytic.fryba_free_amplitude).  At alpha = 1/2 the first mode keeps 1.314 w_static.
    br, st = fryba_model
    dt = dt_fifth_mode(st)
    res = {}
    for alpha in (1.0 / 3.0, 0.5):
        v = alpha * 2.0 * F1 * L
        r = run(force_case(br, [0.0], [P], dt, free_vibration=2.0 / F1), v * 3.6)
        after = r.t >= r.t_last_axle_off
        res[alpha] = float(np.max(np.abs(r.displacement[after, 0]))) / W_STATIC
        # the series' own free-vibration maximum over the same window
        wa = A.fryba_midspan(r.t[after], L, EI, MASS, P, v)
        res[(alpha, "series")] = float(np.max(np.abs(wa))) / W_STATIC
    record_property("residual_alpha_1_3", res[1 / 3])
    record_property("residual_alpha_1_2", res[0.5])
    record_property("residual_alpha_1_2_series", res[(0.5, "series")])
    # The series gives exactly 0 at alpha = 1/3; the FE departs from it only by the mode
    # frequency errors (< 3e-4) and the time-step phase error, both feeding a small
    # unbalanced free vibration: 1 % of the static deflection is a wide margin that still
    # separates cancellation (0) from no cancellation (1.31) by two orders of magnitude.
    assert res[(1 / 3, "series")] < 1e-6
    assert res[1 / 3] < 1e-2
    assert A.fryba_free_amplitude(0.5) == pytest.approx(1.3140, abs=1e-4)
    # the full series adds the higher modes' free vibration to the first mode's 1.314
    assert res[0.5] == pytest.approx(res[(0.5, "series")], rel=5e-3)
    assert res[0.5] == pytest.approx(A.fryba_free_amplitude(0.5), rel=0.03)


# --- regularly spaced loads: resonance and cancellation ---------------------------------------

N_LOADS = 20


def regular_case(d, dt, free_vibration=0.5):
    return force_case(ss_bridge(20), np.arange(N_LOADS) * d, np.full(N_LOADS, P), dt, free_vibration)


def test_resonance_of_regularly_spaced_loads(record_property):
    # 20 equal forces at d = L/2: L/d = 2 is an integer, so a single force's free vibration
    # (amplitude ~ |cos(pi i L/d)|, analytic.fryba_free_amplitude) is the largest possible
    # at every resonance order i, and the build-up v = f1 d / i is strong at i = 1 and i = 2.
    d = L / 2
    st = build_structure(ss_bridge(20))
    f1 = float(st.frequencies[0])
    dt = dt_fifth_mode(st)
    v1 = f1 * d * 3.6  # 115.24 km/h
    case = regular_case(d, dt)

    step1 = 1.0
    sw = sweep(case, np.arange(105.0, 125.0 + 0.5 * step1, step1), keep_histories=False)
    e = sw.envelope.of_point("mid")
    k = int(np.argmax(e["max_displacement_m"]))
    record_property("first_resonance_kmh", float(e["speed_kmh"][k]))
    record_property("first_resonance_expected_kmh", v1)
    # the undamped resonance peak of 20 loads is ~ v1/20 wide; its maximum is within 0.1 km/h
    # of f1 d (a fine 0.25 km/h sweep puts it at 115.35): the grid point must be the nearest
    assert abs(e["speed_kmh"][k] - v1) <= step1

    step2 = 0.5
    sw2 = sweep(case, np.arange(52.0, 63.0 + 0.5 * step2, step2), keep_histories=False)
    e2 = sw2.envelope.of_point("mid")
    w2 = e2["max_displacement_m"]
    k2 = int(np.argmax(w2))
    record_property("second_resonance_kmh", float(e2["speed_kmh"][k2]))
    record_property("second_resonance_expected_kmh", v1 / 2)
    assert abs(e2["speed_kmh"][k2] - v1 / 2) <= step2
    # a true local maximum, well above the quasi-static level on both sides (~1.6 w_static
    # at +-5 km/h against ~6 at the peak)
    assert 0 < k2 < w2.size - 1
    assert w2[k2] > 2.0 * max(w2[0], w2[-1])

    # the resonant amplitude itself against the superposed series (linear beam from rest)
    r = run(case, v1)
    wa = A.moving_forces_midspan(r.t, L, EI, MASS, case.train.offsets, case.train.loads, v1 / 3.6)
    peak, peak_ref = float(r.displacement[:, 0].max()), float(wa.max())
    record_property("resonant_peak_over_static", peak / W_STATIC)
    record_property("resonant_peak_series_over_static", peak_ref / W_STATIC)
    # 20 passages of the Frýba case each accurate to ~0.1 %, plus the mode-1 phase drift of
    # ~8 s at dt = T5/20 (omega1 t (omega1 dt)^2/12 ~ 2e-3 rad): 0.5 %
    assert peak == pytest.approx(peak_ref, rel=5e-3)


def test_cancellation_of_regularly_spaced_loads(record_property):
    # L/d = 1.5 = k + 1/2: at v = f1 d (alpha = d/2L = 1/3) each force leaves the span with no
    # free vibration, so there is no resonant build-up and the span is at rest once the last
    # force has left.  Contrast: L/d = 2 at its resonance keeps ~10 static deflections.
    st = build_structure(ss_bridge(20))
    f1 = float(st.frequencies[0])
    dt = dt_fifth_mode(st)
    out = {}
    for ratio in (1.5, 2.0):
        d = L / ratio
        r = run(regular_case(d, dt, free_vibration=1.0), f1 * d * 3.6)
        after = r.t >= r.t_last_axle_off
        out[ratio] = float(np.max(np.abs(r.displacement[after, 0]))) / W_STATIC
    record_property("residual_L_over_d_1.5", out[1.5])
    record_property("residual_L_over_d_2", out[2.0])
    # 20 single-force residuals (each < 1 % of w_static, see the single-force test) add at
    # most coherently: 5 % is a wide bound that still separates 0 from ~10.
    assert out[1.5] < 0.05
    assert out[2.0] > 5.0


# --- modal frequencies ------------------------------------------------------------------------

# Cubic Hermite elements with consistent mass converge as h^4: 20 elements per span put the
# 4th mode within 1.1e-4 (it has 5 elements per half wave).  Tolerance 0.1 % (brief).
FREQ_TOL = 1e-3


def test_simply_supported_frequencies(record_property):
    st = build_structure(ss_bridge(20))
    ref = A.simply_supported_frequency(np.arange(1, 5), L, EI, MASS)
    err = st.frequencies[:4] / ref - 1
    record_property("rel_errors", err.tolist())
    assert np.all(np.abs(err) < FREQ_TOL)
    # the package's own closed form agrees with the independent one
    assert st.frequencies[0] == pytest.approx(ss_bridge(20).simply_supported_frequency(), rel=FREQ_TOL)


@pytest.mark.parametrize("spans", [(L, L), (L, 17.0)])
def test_two_span_continuous_frequencies(spans, record_property):
    br = Bridge(spans, E, I, MASS, UNDAMPED, element_length=min(spans) / 20)
    st = build_structure(br)
    n = 4 if spans[0] == spans[1] else 3
    ref = A.two_span_frequencies(*spans, EI, MASS, n)
    err = st.frequencies[:n] / ref - 1
    record_property("frequencies_hz", st.frequencies[:n].tolist())
    record_property("rel_errors", err.tolist())
    assert np.all(np.abs(err) < FREQ_TOL)
    if spans[0] == spans[1]:
        # mode 1 is a simply supported span's; mode 2 is clamped-pinned: lambda L = 3.9266
        assert st.frequencies[0] == pytest.approx(F1, rel=FREQ_TOL)
        assert st.frequencies[1] == pytest.approx(F1 * (3.92660231 / math.pi) ** 2, rel=FREQ_TOL)


def test_elastic_support_lowers_frequency(record_property):
    # right support on a spring k = 48 EI / L^3 (the span's own mid-span stiffness, so the
    # effect is large): exact equation z^3 (sin z coth z - cos z) = 2 kappa sin z.
    k = 48.0 * EI / L**3
    br = ss_bridge(20, support_stiffness=(None, k))
    st = build_structure(br)
    ref = A.elastic_end_frequencies(L, EI, MASS, k, 3)
    err = st.frequencies[:3] / ref - 1
    record_property("frequencies_hz", st.frequencies[:3].tolist())
    record_property("rel_errors", err.tolist())
    assert np.all(np.abs(err) < FREQ_TOL)
    assert st.frequencies[0] < 0.9 * F1  # the spring lowers f1 markedly (to 0.816 f1)


# --- statics ----------------------------------------------------------------------------------

# Hermite beam elements reproduce the exact piecewise-cubic Euler-Bernoulli solution at the
# nodes (and everywhere in unloaded elements): only round-off is left, 1e-9 relative.
STATIC_TOL = 1e-9


def nodal_w(structure, u):
    dofs = structure.deck_dofs[:, 0]
    return np.where(dofs >= 0, u[np.maximum(dofs, 0)], 0.0)


@pytest.mark.parametrize("n_elements", [10, 12, 20, 40])
def test_midspan_point_load(n_elements):
    st = build_structure(ss_bridge(n_elements))
    u = static_displacement(st, [L / 2], [P])
    w = influence_line(st, L / 2, np.array([L / 2]))[0] * P
    assert w == pytest.approx(W_STATIC, rel=STATIC_TOL)
    assert np.max(nodal_w(st, u)) == pytest.approx(W_STATIC, rel=STATIC_TOL)


@pytest.mark.parametrize("n_elements", [11, 17, 23])
def test_off_node_point_load_nodally_exact(n_elements):
    a = 0.37 * L  # inside an element for every mesh here
    st = build_structure(ss_bridge(n_elements))
    u = static_displacement(st, [a], [P])
    ref = A.ss_point_load_deflection(st.mesh.x, a, L, EI, P)
    assert np.max(np.abs(nodal_w(st, u) - ref)) < STATIC_TOL * ref.max()


def test_two_span_point_load():
    br = Bridge((L, L), E, I, MASS, UNDAMPED, element_length=L / 20)
    st = build_structure(br)
    eta = influence_line(st, L / 2, np.array([L / 2, 1.5 * L]))  # unit load at mid span 1
    w1, w2 = A.two_span_point_load_midspan(1.0, L, EI)
    assert eta[0] == pytest.approx(w1, rel=STATIC_TOL)
    assert eta[1] == pytest.approx(w2, rel=STATIC_TOL)  # upward (negative)


def test_influence_line_maxwell_and_closed_form():
    # Maxwell-Betti: deflection at b under a unit load at a equals the converse; on a two-span
    # beam with points inside elements (the load vector and the observation use the same
    # Hermite functions, so the reciprocity is exact up to round-off).
    br = Bridge((L, 17.0), E, I, MASS, UNDAMPED, element_length=1.3)
    st = build_structure(br)
    pts = [3.3, 11.9, 26.05, 37.2]
    for a in pts:
        for b in pts:
            ab = influence_line(st, a, np.array([b]))[0]
            ba = influence_line(st, b, np.array([a]))[0]
            assert ab == pytest.approx(ba, rel=1e-10, abs=1e-22)
    # simply supported, unit load at a node: exact everywhere (no loaded element interior)
    st1 = build_structure(ss_bridge(20))
    x = 0.3 * L  # node 6 of 20
    s = np.linspace(0.0, L, 471)
    eta = influence_line(st1, x, s)
    ref = A.ss_point_load_deflection(s, x, L, EI, 1.0)
    assert np.max(np.abs(eta - ref)) < STATIC_TOL * ref.max()
    # and the mid-span line is symmetric
    eta_mid = influence_line(st1, L / 2, s)
    assert np.max(np.abs(eta_mid - eta_mid[::-1])) < STATIC_TOL * eta_mid.max()


# --- the reference viaduct (reference-study.txt, trains.md ICE2) --------------------------------


@pytest.fixture(scope="module")
def viaduct():
    return load_case(EXAMPLE)


@pytest.fixture(scope="module")
def viaduct_sweep(viaduct):
    # 240-280 km/h every 1 km/h around the first ICE2 resonance 26.40 f1
    return sweep(viaduct, np.arange(240.0, 280.5, 1.0), keep_histories=False)


def test_viaduct_frequency_and_lm71(viaduct, record_property):
    st = build_structure(viaduct.bridge)
    f1 = float(st.frequencies[0])
    ref = float(A.simply_supported_frequency(1, 23.5, 40e9 * 0.4835, 21080.0))
    record_property("f1_hz", f1)
    record_property("elements", int(st.mesh.x.size - 1))
    assert ref == pytest.approx(2.7244, abs=5e-5)
    assert f1 == pytest.approx(ref, rel=FREQ_TOL)
    # the study says "near to 2.70 Hz" (rounded, 0.9 % below the closed form)
    assert f1 == pytest.approx(2.70, rel=0.01)
    # LM71, alpha = 1, worst placement: the study's 23.04 mm; 0.05 mm covers the study's
    # rounding (0.005 mm) and the 0.02 m placement grid (a second-order effect at the peak)
    lm = lm71_deflection(st, 11.75)
    record_property("lm71_mm", lm.deflection * 1e3)
    assert lm.deflection == pytest.approx(23.04e-3, abs=0.05e-3)


def _peak(case, speed):
    r = run(case, speed)
    return float(np.max(np.abs(r.displacement[:, 0]))), float(np.max(np.abs(r.acceleration[:, 0]))), r


def test_viaduct_ice2_resonance(viaduct, viaduct_sweep, record_property):
    st = viaduct_sweep.prepared.structure
    f1 = float(st.frequencies[0])
    v_res = 26.40 * f1 * 3.6  # 258.9 km/h
    e = viaduct_sweep.envelope.of_point("midspan")
    kd = int(np.argmax(e["max_displacement_m"]))
    ka = int(np.argmax(e["max_acceleration_ms2"]))
    for name, val in [
        ("v_res_kmh", v_res),
        ("peak_displacement_kmh", e["speed_kmh"][kd]), ("peak_displacement_mm", e["max_displacement_m"][kd] * 1e3),
        ("peak_acceleration_kmh", e["speed_kmh"][ka]), ("peak_acceleration_ms2", e["max_acceleration_ms2"][ka]),
        ("peak_acceleration_raw_ms2", e["max_acceleration_raw_ms2"][ka]),
    ]:
        record_property(name, float(val))
    # The envelope's maximum sits slightly above 26.40 f1 (the quasi-static part of the
    # deflection grows with speed; with 1 % damping the peak is broad): 2 km/h (brief),
    # about twice the sweep step.  The study reports ~257 km/h with its rounded 2.70 Hz.
    assert abs(e["speed_kmh"][kd] - v_res) <= 2.0
    assert abs(e["speed_kmh"][ka] - v_res) <= 2.0
    # the peak is a resonance: well above the response 20 km/h away on either side
    assert e["max_displacement_m"][kd] > 2.0 * max(e["max_displacement_m"][0], e["max_displacement_m"][-1])
    # Near resonance the acceleration is dominated by f1 = 2.72 Hz, far below the 30 Hz
    # cut-off, so filtering changes its peak by little (measured 0.986-1.001 over 240-280
    # km/h).  The filtered peak may exceed the raw one slightly: a zero-phase Butterworth
    # filter reshapes the waveform (its step response overshoots), it is not a bound.
    ratio = e["max_acceleration_ms2"] / e["max_acceleration_raw_ms2"]
    record_property("filtered_over_raw_min", float(ratio.min()))
    record_property("filtered_over_raw_max", float(ratio.max()))
    assert np.all((ratio > 0.95) & (ratio < 1.01))


def test_viaduct_filtered_acceleration_is_lowpass_of_raw(viaduct):
    r = run(viaduct, 258.0)
    assert r.cutoff_hz == pytest.approx(30.0)  # max(30, 1.5 f1, f3 = 24.5) Hz
    np.testing.assert_allclose(r.acceleration, lowpass(r.acceleration_raw, r.dt, 30.0), rtol=0, atol=1e-12)


def test_viaduct_time_step_convergence(viaduct, viaduct_sweep, record_property):
    e = viaduct_sweep.envelope.of_point("midspan")
    v = float(e["speed_kmh"][int(np.argmax(e["max_displacement_m"]))])
    d1, a1, _ = _peak(viaduct, v)
    fine = dataclasses.replace(viaduct, analysis=dataclasses.replace(viaduct.analysis, dt=0.0005))
    d2, a2, _ = _peak(fine, v)
    dd, da = d2 / d1 - 1, a2 / a1 - 1
    record_property("speed_kmh", v)
    record_property("displacement_change", dd)
    record_property("acceleration_change", da)
    # at dt = 1 ms the first mode has 367 steps per period (period error 2.5e-5 per cycle,
    # ~1e-3 rad after the 17 cycles of the passage): the peak deflection must be converged
    # well within 0.5 % (DESIGN: report the convergence; the brief: assert < 0.5 %)
    assert abs(dd) < 5e-3, f"halving dt changes the peak deflection at {v} km/h by {dd:.3%}"


def test_viaduct_mesh_convergence(viaduct, viaduct_sweep, record_property):
    e = viaduct_sweep.envelope.of_point("midspan")
    v = float(e["speed_kmh"][int(np.argmax(e["max_displacement_m"]))])
    d1, a1, _ = _peak(viaduct, v)
    h = default_element_length(viaduct.bridge)
    fine = dataclasses.replace(viaduct, bridge=dataclasses.replace(viaduct.bridge, element_length=h / 2))
    n_fine = build_structure(fine.bridge).mesh.x.size - 1
    d2, a2, _ = _peak(fine, v)
    dd, da = d2 / d1 - 1, a2 / a1 - 1
    record_property("elements_fine", int(n_fine))
    record_property("displacement_change", dd)
    record_property("acceleration_change", da)
    # f1 is already within 1e-6 on the default mesh; the deflection is a low-mode quantity
    assert abs(dd) < 5e-3, f"refining the mesh changes the peak deflection at {v} km/h by {dd:.3%}"


# --- filters and spectra ----------------------------------------------------------------------


def _mid_amplitude(y, n_edge):
    return float(np.max(np.abs(y[n_edge:-n_edge])))


def test_lowpass_passband_and_stopband(record_property):
    dt, fc = 0.001, 30.0
    t = np.arange(0.0, 10.0, dt)
    edge = 1000  # 1 s away from the ends (filtfilt start-up transients)
    y5 = lowpass(np.sin(2 * np.pi * 5.0 * t), dt, fc)
    y100 = lowpass(np.sin(2 * np.pi * 100.0 * t), dt, fc)
    g5 = _mid_amplitude(y5, edge)
    att100 = -20 * math.log10(_mid_amplitude(y100, edge))
    record_property("gain_5hz", g5)
    record_property("attenuation_100hz_db", att100)
    # order-8 Butterworth forward-backward with its corner at 1.32 fc: gain 1 - 1e-9 at 5 Hz,
    # < -100 dB at 100 Hz; brief: 0.5 % and 30 dB
    assert g5 == pytest.approx(1.0, abs=5e-3)
    assert att100 > 30.0
    # documented: the pass band reaches the cut-off (EN 1990 A2 includes frequencies up to it)
    # with 0.1 dB loss there, and the response is down by > 50 dB at 2 fc
    g_fc = _mid_amplitude(lowpass(np.sin(2 * np.pi * fc * t), dt, fc), edge)
    assert g_fc == pytest.approx(10 ** (-0.1 / 20), abs=2e-3)
    g_2fc = _mid_amplitude(lowpass(np.sin(2 * np.pi * 2 * fc * t), dt, fc), edge)
    assert -20 * math.log10(g_2fc) > 50.0
    # the reference viaduct's f3 = 24.5 Hz, a mode the rule includes, passes within 0.1 %
    g_f3 = _mid_amplitude(lowpass(np.sin(2 * np.pi * 24.5 * t), dt, fc), edge)
    assert g_f3 == pytest.approx(1.0, abs=1e-3)
    record_property("gain_24.5hz", g_f3)
    # zero phase: the 5 Hz sine is not delayed
    np.testing.assert_allclose(y5[edge:-edge], np.sin(2 * np.pi * 5.0 * t)[edge:-edge], atol=5e-3)


def test_amplitude_spectrum_bin_centred_sine():
    dt, n = 0.002, 4000  # df = 0.125 Hz
    t = np.arange(n) * dt
    f0, amp, offset = 40 * 0.125, 0.7, 0.3
    f, a = amplitude_spectrum(offset + amp * np.sin(2 * np.pi * f0 * t + 0.4), dt)
    k = int(np.argmax(a[1:])) + 1
    # a bin-centred sine has no leakage: exact up to round-off
    assert f[k] == pytest.approx(f0, rel=1e-12)
    assert a[k] == pytest.approx(amp, rel=1e-10)
    assert a[0] == pytest.approx(offset, rel=1e-10)
    a_other = np.delete(a, [0, k])
    assert np.max(a_other) < 1e-10
