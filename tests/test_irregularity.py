"""Track irregularity profiles: representation, kinds, spectrum, case-file parsing.

Sign convention: r(s) positive downward (a dip is r > 0), see railbridge.model.irregularity.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.signal import welch

from railbridge.errors import CaseError
from railbridge.model.profile import Profile
from railbridge.model.profile_kernel import profile_at
from railbridge.io.irregularity_file import parse_irregularity, read_points
from railbridge.model.irregularity import (
    COSINE_PIECES_PER_WAVELENGTH,
    SPECTRA,
    CosineIrregularity,
    PointsIrregularity,
    RandomIrregularity,
    profile_of,
)
from railbridge.tables import Table


def at(profile: Profile, s) -> np.ndarray:
    """profile_at at each s: (n, 3) array of (r, r', r'')."""
    return np.array([profile_at(profile.breaks, profile.coefs, float(v)) for v in np.ravel(s)])


# -- the representation ---------------------------------------------------------------------------
def test_none_profile_is_zero_everywhere():
    p = Profile.none()
    assert p.is_zero and p.n_pieces == 1
    s = np.array([-1e3, -1.0, 0.0, 0.3, 1.0, 2.0, 1e6])
    assert np.all(at(p, s) == 0.0)
    assert np.all(p(s) == 0.0) and np.all(p(s, 2) == 0.0)
    assert profile_of(None, (0.0, 100.0)) == p


def test_profile_validates_its_arrays():
    with pytest.raises(ValueError, match="strictly increasing"):
        Profile(np.array([0.0, 1.0, 1.0]), np.zeros((2, 4)))
    with pytest.raises(ValueError, match=r"shape \(2, 4\)"):
        Profile(np.array([0.0, 1.0, 2.0]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="at least 2"):
        Profile(np.array([0.0]), np.zeros((0, 4)))
    p = Profile(np.array([0.0, 1.0]), np.array([[1.0, 2.0, 3.0, 4.0]]))
    assert not p.breaks.flags.writeable and not p.coefs.flags.writeable


def test_profile_at_horner_and_piece_search():
    # two pieces with known polynomials; inner break belongs to the right piece
    coefs = np.array([[1.0, -2.0, 0.5, 0.1], [-3.0, 0.0, 2.0, -1.0]])
    p = Profile(np.array([1.0, 2.0, 4.0]), coefs)
    for s, i, b in ((1.0, 0, 1.0), (1.7, 0, 1.0), (2.0, 1, 2.0), (3.9, 1, 2.0), (4.0, 1, 2.0)):
        d = s - b
        c3, c2, c1, c0 = coefs[i]
        expect = (c3 * d**3 + c2 * d**2 + c1 * d + c0, 3 * c3 * d**2 + 2 * c2 * d + c1, 6 * c3 * d + 2 * c2)
        assert profile_at(p.breaks, p.coefs, s) == pytest.approx(expect, rel=1e-14, abs=1e-14)
        assert [p(s, nu) for nu in range(3)] == pytest.approx(expect, rel=1e-14, abs=1e-14)
    assert profile_at(p.breaks, p.coefs, 0.999) == (0.0, 0.0, 0.0)
    assert profile_at(p.breaks, p.coefs, 4.001) == (0.0, 0.0, 0.0)
    assert profile_at(p.breaks, p.coefs, math.nan) == (0.0, 0.0, 0.0)


# -- cosine -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("amplitude,count", [(-0.002, 1), (0.0015, 3)])
def test_cosine_matches_closed_form(amplitude, count):
    c = CosineIrregularity(wavelength=2.0, amplitude=amplitude, start=10.0, count=count)
    p = c.profile((0.0, 50.0))
    assert p.start == 10.0 and p.end == pytest.approx(10.0 + 2.0 * count, abs=1e-12)
    assert p.n_pieces == COSINE_PIECES_PER_WAVELENGTH * count
    k = 2 * math.pi / 2.0
    s = np.linspace(9.0, 11.0 + 2.0 * count, 4001)
    got = at(p, s)
    # scales of r, r', r'' and the errors of a clamped spline with 128 pieces per wavelength
    # (measured 8e-9, 1e-6, 2e-4 relative): the brief asks r'' to be within 1e-3.
    for nu, scale, tol in ((0, abs(amplitude), 2e-8), (1, abs(amplitude) / 2 * k, 2e-6), (2, abs(amplitude) / 2 * k**2, 1e-3)):
        err = np.max(np.abs(got[:, nu] - c.exact(s, nu))) / scale
        assert err < tol, (nu, err)
        assert np.max(np.abs(p(s, nu) - c.exact(s, nu))) / scale < tol
    # a dip is r > 0 (positive downward), a bump r < 0: the peak has the amplitude's sign
    assert p(11.0) == pytest.approx(amplitude, rel=1e-8)


def test_cosine_is_c1_at_its_ends_and_r2_jumps():
    A, lam = -0.002, 2.0
    c = CosineIrregularity(wavelength=lam, amplitude=A, start=10.0)
    p = c.profile((0.0, 50.0))
    jump = A / 2 * (2 * math.pi / lam) ** 2
    eps = 1e-9
    for edge in (10.0, 12.0):
        before, on, after = at(p, [edge - eps, edge, edge + eps])
        assert abs(before[0] - after[0]) < 1e-15 and abs(on[0]) < 1e-15  # r continuous, 0
        # r' continuous and 0 (it changes by r'' eps over eps)
        assert abs(before[1] - after[1]) < 2 * abs(jump) * eps and abs(on[1]) < 1e-15
        inside = before if edge == 12.0 else after
        outside = after if edge == 12.0 else before
        assert outside[2] == 0.0
        assert inside[2] == pytest.approx(jump, rel=1e-3)  # r'' jumps by A/2 k^2


def test_cosine_validation():
    with pytest.raises(ValueError, match="wavelength must be > 0"):
        CosineIrregularity(wavelength=-1.0, amplitude=0.001, start=0.0)
    with pytest.raises(ValueError, match="count must be an integer >= 1"):
        CosineIrregularity(wavelength=1.0, amplitude=0.001, start=0.0, count=0)
    with pytest.raises(ValueError, match="amplitude must not be 0"):
        CosineIrregularity(wavelength=1.0, amplitude=0.0, start=0.0)


# -- profile_at against __call__ and its own finite differences --------------------------------------
@pytest.fixture(scope="module")
def short_random() -> Profile:
    return RandomIrregularity("german-high", seed=7, n_waves=500).profile((-20.0, 130.0))


def test_profile_at_agrees_with_call_and_finite_differences(short_random):
    cos = CosineIrregularity(wavelength=3.0, amplitude=0.001, start=5.0, count=2).profile((0.0, 20.0))
    rng = np.random.default_rng(0)
    for p in (cos, short_random):
        s = np.concatenate([rng.uniform(p.start - 5, p.end + 5, 400), p.breaks[::37]])
        got = at(p, s)
        for nu in range(3):
            np.testing.assert_allclose(got[:, nu], p(s, nu), rtol=1e-12, atol=1e-15)
        # central differences over [s - h, s + h]: r is C2 with a piecewise-constant r''' (a
        # cubic spline), so the difference quotient of r is within h^2 max|r'''| / 6 of r' and
        # that of r' within h max|r'''| / 2 of r'' (a kink of r'' may lie in the interval);
        # roundoff eps |r| / h ~ 1e-15 is negligible
        h = 1e-4
        r3 = 6.0 * np.max(np.abs(p.coefs[:, 0]))
        inner = s[(s > p.start + 2 * h) & (s < p.end - 2 * h)]
        plus, minus = at(p, inner + h), at(p, inner - h)
        mid = at(p, inner)
        np.testing.assert_allclose((plus[:, 0] - minus[:, 0]) / (2 * h), mid[:, 1], rtol=0, atol=h**2 * r3 / 6 + 1e-12)
        np.testing.assert_allclose((plus[:, 1] - minus[:, 1]) / (2 * h), mid[:, 2], rtol=0, atol=h * r3 / 2 + 1e-12)
        # and the bound is not vacuous: it is far below the size of r'' itself
        assert h * r3 / 2 < 1e-2 * np.max(np.abs(mid[:, 2]))


# -- points -------------------------------------------------------------------------------------------
def test_points_profile_reproduces_points_with_clamped_ends():
    x = [0.0, 0.5, 1.2, 2.0, 3.5, 4.0]
    r = [0.0, 0.4e-3, 1.0e-3, -0.3e-3, 0.2e-3, 0.0]
    p = PointsIrregularity(x=x, r=r).profile((-10.0, 10.0))
    vals = at(p, x)
    np.testing.assert_allclose(vals[:, 0], r, rtol=0, atol=1e-18)
    assert abs(vals[0, 1]) < 1e-15 and abs(vals[-1, 1]) < 1e-15  # clamped: r' = 0 at both ends
    assert np.all(at(p, [-0.1, 4.1]) == 0.0)
    # the spline is scipy's clamped CubicSpline
    ref = CubicSpline(x, r, bc_type="clamped")
    s = np.linspace(0.0, 4.0, 333)
    np.testing.assert_allclose(p(s, 2), ref(s, 2), rtol=1e-12, atol=1e-15)
    # scale multiplies r
    p2 = PointsIrregularity(x=x, r=r, scale=2.0).profile((-10.0, 10.0))
    np.testing.assert_allclose(p2(s), 2 * p(s), rtol=1e-13, atol=1e-18)


def test_points_refuses_steps_and_bad_x():
    with pytest.raises(ValueError, match="must start and end at 0 so that wheels do not meet a step"):
        PointsIrregularity(x=[0.0, 1.0, 2.0], r=[0.0, 1e-3, 2e-3])
    with pytest.raises(ValueError, match="must start and end at 0"):
        PointsIrregularity(x=[0.0, 1.0, 2.0], r=[1e-6, 1e-3, 0.0])
    with pytest.raises(ValueError, match="strictly increasing"):
        PointsIrregularity(x=[0.0, 1.0, 1.0, 2.0], r=[0.0, 1e-3, 1e-3, 0.0])
    with pytest.raises(ValueError, match="at least 2 points"):
        PointsIrregularity(x=[0.0], r=[0.0])
    # within END_TOLERANCE (1e-9 m) the ends are accepted and set to exactly 0
    p = PointsIrregularity(x=[0.0, 1.0, 2.0], r=[5e-10, 1e-3, -5e-10]).profile((0.0, 2.0))
    assert p(0.0) == 0.0 and p(2.0) == 0.0


# -- random -------------------------------------------------------------------------------------------
def test_psd_constants_and_closed_form_variance():
    low, high = SPECTRA["german-low"], SPECTRA["german-high"]
    assert (low.A_v, low.omega_c, low.omega_r) == (4.032e-7, 0.8246, 0.0206)
    assert (high.A_v, high.omega_c, high.omega_r) == (10.80e-7, 0.8246, 0.0206)
    w0, w1 = 2 * math.pi / 80.0, 2 * math.pi / 1.0
    numeric = quad(low.density, w0, w1, limit=200, epsabs=0, epsrel=1e-12)[0]
    assert low.variance(w0, w1) == pytest.approx(numeric, rel=1e-10)
    # rms of the low-disturbance profile in the 1-80 m band: 2.07 mm
    assert math.sqrt(low.variance(w0, w1)) == pytest.approx(2.074e-3, rel=1e-3)


def test_random_is_reproducible_and_seeded(short_random):
    again = RandomIrregularity("german-high", seed=7, n_waves=500).profile((-20.0, 130.0))
    other = RandomIrregularity("german-high", seed=8, n_waves=500).profile((-20.0, 130.0))
    assert again == short_random
    assert np.array_equal(again.coefs, short_random.coefs)
    assert other != short_random
    s = np.linspace(0.0, 100.0, 1001)
    assert np.max(np.abs(other(s) - short_random(s))) > 1e-3
    # defaults from the extent; r and r' vanish at both ends (cosine taper + clamped spline)
    assert (short_random.start, short_random.end) == (-20.0, 130.0)
    ends = at(short_random, [-20.0, 130.0])
    assert np.all(np.abs(ends[:, :2]) < 1e-15)


def test_random_depends_on_absolute_coordinate():
    a = RandomIrregularity("german-low", seed=3, n_waves=400, spacing=0.05).profile((0.0, 200.0))
    b = RandomIrregularity("german-low", seed=3, n_waves=400, spacing=0.05).profile((-50.0, 200.0))
    s = np.linspace(10.0, 190.0, 777)  # away from the 5 m tapers
    np.testing.assert_allclose(a(s), b(s), rtol=0, atol=1e-12)


def test_random_validation():
    with pytest.raises(ValueError, match="unknown psd"):
        RandomIrregularity("german-medium", seed=1)
    with pytest.raises(ValueError, match="seed must be an integer"):
        RandomIrregularity("german-low", seed=1.5)
    with pytest.raises(ValueError, match="wavelength_max"):
        RandomIrregularity("german-low", seed=1, wavelength_min=10.0, wavelength_max=5.0)
    with pytest.raises(ValueError, match="spacing"):
        RandomIrregularity("german-low", seed=1, spacing=0.2)
    with pytest.raises(ValueError, match="twice the taper"):
        RandomIrregularity("german-low", seed=1).profile((0.0, 8.0))


@pytest.fixture(scope="module")
def long_random():
    """A 5 km low-disturbance profile; n_waves such that its period (5063 m) exceeds it."""
    irr = RandomIrregularity("german-low", seed=2024, start=0.0, end=5000.0, spacing=0.1, n_waves=5000)
    p = irr.profile((0.0, 5000.0))
    ds = 0.1
    s = np.arange(10.0, 4990.0, ds) + 0.03  # off the sample grid (tests the spline), off the tapers
    return irr, p, s, p(s)


def test_random_sample_variance_matches_spectrum(long_random):
    irr, p, s, r = long_random
    target = SPECTRA["german-low"].variance(2 * math.pi / 80.0, 2 * math.pi / 1.0)
    assert irr.variance() == target
    ratio = np.mean(r**2) / target
    # Tolerance.  For a Gaussian process the relative standard deviation of the sample
    # variance over L would be sqrt(2 pi int S^2 dW / L) / int S dW = 8 % at L = 5 km (the
    # 80 m waves dominate).  The spectral representation has deterministic amplitudes a_k;
    # only the phases are random, so its sample variance differs from sum a_k^2 / 2 only by
    # the beat terms a_j a_k cos((W_j -+ W_k) s + phi_j -+ phi_k), each of which averages over
    # the n samples to a random-phase term of variance (a_j a_k)^2 |D(W_j -+ W_k)|^2 / 2,
    # D(d) = mean over s of exp(i d s).  That standard deviation is computed below (~1 %),
    # plus the midpoint-rule bias of sum S dW against the integral (1e-4).  10 % is > 5 sigma.
    omega, amp, _ = irr.harmonics()
    n, ds = s.size, s[1] - s[0]
    dw = omega[1] - omega[0]
    a2 = amp**2

    def D2(d):  # |mean of exp(i d s_j)|^2 over the uniform grid
        x = 0.5 * d * ds
        with np.errstate(invalid="ignore", divide="ignore"):
            v = (np.sin(n * x) / (n * np.sin(x))) ** 2
        return np.where(np.abs(np.sin(x)) < 1e-300, 1.0, v)

    c = np.correlate(a2, a2, mode="full")[a2.size:]  # c[m-1] = sum_j a2_j a2_{j+m}, m >= 1
    m = np.arange(1, a2.size)
    var_beats = np.sum(c * 0.5 * D2(m * dw))
    # sum-frequency terms W_j + W_k >= 2 W_min: bounded by |D| <= 1/(n sin(W ds)) ~ 3e-3
    var_sums = 0.5 * np.sum(a2) ** 2 * float(D2(2 * omega[0]))
    sigma = math.sqrt(var_beats + var_sums) / target
    assert sigma < 0.02, sigma
    assert abs(ratio - 1.0) < 0.10, (ratio, sigma)
    assert abs(ratio - 1.0) < 5 * sigma + 1e-3, (ratio, sigma)


def test_random_welch_psd_matches_spectrum(long_random):
    irr, p, s, r = long_random
    ds = s[1] - s[0]
    # Welch in cycles/m: f [1/m], P [m^2/(1/m)], one-sided. S(Omega) dOmega = P(f) df with
    # Omega = 2 pi f, so S(Omega) = P(f) / (2 pi).  Segments of 409.6 m: resolution
    # 2.4e-3 1/m (0.015 rad/m), 23 half-overlapping segments; each octave band then averages
    # >= 6 bins x 23 segments, a relative standard error below 10 %, so a factor 1.3 is ~3 sigma.
    f, P = welch(r, fs=1.0 / ds, nperseg=4096)
    omega = 2 * math.pi * f
    S_est = P / (2 * math.pi)
    S_ref = SPECTRA["german-low"].density(omega)
    for lo in (0.1, 0.2, 0.4, 0.8, 1.6, 3.0):
        band = (omega >= lo) & (omega < 2 * lo)
        assert band.sum() >= 6
        ratio = S_est[band].mean() / S_ref[band].mean()
        assert 1 / 1.3 < ratio < 1.3, (lo, ratio)
    # and nothing outside the band (below 2 pi / 80 and above 2 pi / 1 rad/m)
    outside = (omega > 2 * math.pi / 1.0 * 1.3) & (omega < 15.0)
    assert S_est[outside].max() < 1e-3 * SPECTRA["german-low"].density(2 * math.pi)


# -- parsing ------------------------------------------------------------------------------------------
def table(text: str, source: str = "case.toml") -> Table:
    data = tomllib.loads(text)
    return Table(data["track"]["irregularity"], "track.irregularity", source)


def test_parse_cosine():
    irr = parse_irregularity(
        table('[track.irregularity]\nkind = "cosine"\nwavelength = 2.0\namplitude = -0.002\nstart = 10.0\n'),
        Path("."),
    )
    assert irr == CosineIrregularity(wavelength=2.0, amplitude=-0.002, start=10.0, count=1)
    assert parse_irregularity(table('[track.irregularity]\nkind = "none"\n'), Path(".")) is None


@pytest.mark.parametrize(
    "body,key,match",
    [
        ('kind = "cosine"\nwavelength = 2.0\namplitude = 0.001\nstart = 0.0\nfoo = 1', "track.irregularity.foo",
         "unknown key 'foo'"),
        ('kind = "cosine"\nwavelength = 2.0\namplitude = 0.001\nstart = 0.0\nseed = 1', "track.irregularity.seed",
         "not a key of kind 'cosine'"),
        ('kind = "sine"', "track.irregularity.kind", "unknown value 'sine'"),
        ('wavelength = 2.0', "track.irregularity.kind", "required"),
        ('kind = "cosine"\nwavelength = -2.0\namplitude = 0.001\nstart = 0.0', "track.irregularity.wavelength",
         "must be > 0"),
        ('kind = "cosine"\nwavelength = 2.0\namplitude = 0\nstart = 0.0', "track.irregularity.amplitude",
         "must not be 0"),
        ('kind = "cosine"\nwavelength = 2.0\namplitude = 0.001', "track.irregularity.start", "required"),
        ('kind = "cosine"\nwavelength = 2.0\namplitude = 0.001\nstart = 0.0\ncount = 1.5',
         "track.irregularity.count", "integer"),
        ('kind = "random"\npsd = "german-low"', "track.irregularity.seed", "required"),
        ('kind = "random"\npsd = "german-low"\nseed = -1', "track.irregularity.seed", "integer >= 0"),
        ('kind = "random"\npsd = "us-6"\nseed = 1', "track.irregularity.psd", "unknown value"),
        ('kind = "random"\npsd = "german-low"\nseed = 1\nspacing = 0.5', "track.irregularity.spacing",
         "wavelength_min / 10"),
        ('kind = "random"\npsd = "german-low"\nseed = 1\nstart = 10.0\nend = 5.0', "track.irregularity.end",
         "must be > start"),
        ('kind = "points"\nx = [0.0, 1.0, 2.0]\nr = [0.0, 0.001, 0.002]', "track.irregularity.r[2]",
         "start and end at 0"),
        ('kind = "points"\nx = [0.0, 1.0, 1.0]\nr = [0.0, 0.001, 0.0]', "track.irregularity.x[2]",
         "strictly increasing"),
        ('kind = "points"\nx = [0.0, 1.0]', "track.irregularity", "needs file, or both x and r"),
        ('kind = "points"\nfile = "nowhere.csv"', "track.irregularity.file", "not found"),
    ],
)
def test_parse_errors_name_the_key_and_file(body, key, match, tmp_path):
    with pytest.raises(CaseError, match=match) as info:
        parse_irregularity(table("[track.irregularity]\n" + body), tmp_path)
    assert info.value.key == key
    assert info.value.source == "case.toml"


def test_parse_points_file(tmp_path):
    (tmp_path / "data").mkdir()
    f = tmp_path / "data" / "dip.csv"
    f.write_text("# measured dip\nx, r\n0.0, 0.0\n1.0, 0.0005  # deepest\n\n2.0;0.0\n", encoding="utf-8")
    irr = parse_irregularity(table('[track.irregularity]\nkind = "points"\nfile = "data/dip.csv"\n'), tmp_path)
    assert isinstance(irr, PointsIrregularity)
    assert irr.x == (0.0, 1.0, 2.0) and irr.r == (0.0, 0.0005, 0.0)
    assert irr.source == str(tmp_path / "data" / "dip.csv")
    # whitespace columns and scale (a file in mm)
    g = tmp_path / "mm.txt"
    g.write_text("0 0\n1.5   -0.8\n3 0\n", encoding="utf-8")
    irr = parse_irregularity(
        table(f'[track.irregularity]\nkind = "points"\nfile = "{g.as_posix()}"\nscale = 0.001\n'), tmp_path
    )
    assert irr.profile((0.0, 3.0))(1.5) == pytest.approx(-0.8e-3, rel=1e-12)


def test_points_file_errors_give_file_and_line(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("0.0, 0.0\n1.0, 0.001\n2.0 oops\n", encoding="utf-8")
    with pytest.raises(CaseError, match="line 3: expected two numbers") as info:
        parse_irregularity(table('[track.irregularity]\nkind = "points"\nfile = "bad.csv"\n'), tmp_path)
    assert info.value.source == str(f) and info.value.key == "track.irregularity.file"
    f.write_text("0.0, 0.0\n1.0, 0.001\n2.0, 0.002\n", encoding="utf-8")
    with pytest.raises(CaseError, match="start and end at 0") as info:
        parse_irregularity(table('[track.irregularity]\nkind = "points"\nfile = "bad.csv"\n'), tmp_path)
    assert info.value.key == "track.irregularity.file" and str(f) in str(info.value)
    f.write_text("# nothing\n", encoding="utf-8")
    with pytest.raises(CaseError, match="no points"):
        read_points(f)


def test_parse_random_defaults():
    irr = parse_irregularity(table('[track.irregularity]\nkind = "random"\npsd = "german-high"\nseed = 42\n'), Path("."))
    assert irr == RandomIrregularity(psd="german-high", seed=42)
    assert (irr.start, irr.end, irr.wavelength_min, irr.wavelength_max) == (None, None, 1.0, 80.0)
    assert (irr.spacing, irr.taper, irr.n_waves, irr.scale) == (None, 5.0, 2000, 1.0)


def test_random_profile_shorter_than_its_longest_wave_is_no_note(caplog):
    """A profile shorter than wavelength_max is a window of the same stationary process (the
    realisation is a function of the absolute coordinate): no note -- it fired on every bundled
    approach (issue 23).  The notes name what is wrong instead: a repeating pattern, tapers
    inside the results window, a profile begun before the running line."""
    irr = RandomIrregularity("german-low", seed=1, n_waves=200)
    with caplog.at_level("WARNING"):
        irr.profile((0.0, 60.0))
    assert not caplog.records  # the model logs nothing: railbridge.guards reports
    assert irr.notes((-15.0, 38.5), (-7.5, 31.0)) == []  # the bundled 15 m approaches of a 23.5 m deck
    # the pattern of 200 waves over 1-80 m repeats after 2 pi 200 / (2 pi - 2 pi / 80) = 202.5 m
    assert irr.period == pytest.approx(2 * np.pi * 200 / (2 * np.pi - 2 * np.pi / 80))
    (note,) = irr.notes((0.0, 300.0), (7.5, 292.5))
    assert "repeats" in note and "202.532 m" in note
    # on a bare deck the tapers lie in the window (the deck), named with the remedy
    (note,) = irr.notes((0.0, 23.5), (0.0, 23.5))
    assert "tapered" in note and "taper = 5 m" in note and "[0, 23.5]" in note
    # begun before the running line: the wheels meet r != 0 where it begins
    notes = RandomIrregularity("german-low", seed=1, start=-30.0).notes((-15.0, 38.5), (-7.5, 31.0))
    assert any("beyond the running line" in n and "step" in n for n in notes)
