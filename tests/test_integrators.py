"""Tests of railbridge.integrate: spectral properties, accuracy, convergence, stability.

Reference values come from /work/shared/reference/integrators.md (the table is copied
verbatim below) and from independent computations written here: the defining equations of
each scheme solved with a generic dense solve, and scipy's DOP853 at tight tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from railbridge.errors import CaseError, UnstableStepError
from railbridge.fe.shape import add_moving_forces
from railbridge.integrate import (
    INTEGRATORS,
    Bathe,
    CentralDifference,
    GeneralizedAlpha,
    HHTAlpha,
    LinearSystem,
    MovingForces,
    Newmark,
    Observation,
    State,
    WilsonTheta,
    amplification_matrix,
    check_step,
    highest_mode,
    make_integrator,
    spectral_properties,
)
from railbridge.integrate.banded import dense_to_band

# --------------------------------------------------------------------------- helpers


def banded_system(m, c, k) -> LinearSystem:
    nz = np.nonzero(np.abs(m) + np.abs(c) + np.abs(k))
    u = int(np.max(np.abs(nz[0] - nz[1])))
    return LinearSystem(dense_to_band(m, u), dense_to_band(c, u), dense_to_band(k, u))


def load(forces: MovingForces, t: float, n: int) -> np.ndarray:
    f = np.zeros(n)
    add_moving_forces(t, forces.line_x, forces.line_dofs, forces.pos0, forces.values, forces.speed, f)
    return f


def equilibrium_state(m, c, k, forces, u0, v0) -> State:
    """Initial state with the acceleration that satisfies equilibrium at t = 0."""
    a0 = np.linalg.solve(m, load(forces, 0.0, len(u0)) - c @ v0 - k @ u0)
    return State(u0, v0, a0)


def reference_solution(m, c, k, forces, u0, v0, t_end):
    """DOP853 at rtol 1e-12: errors ~1e-11, far below any scheme's error tested here."""
    mi = np.linalg.inv(m)
    n = len(u0)

    def rhs(t, y):
        return np.r_[y[n:], mi @ (load(forces, t, n) - c @ y[n:] - k @ y[:n])]

    sol = solve_ivp(rhs, (0.0, t_end), np.r_[u0, v0], method="DOP853", rtol=1e-12,
                    atol=1e-14, dense_output=True)  # fmt: skip
    assert sol.success
    return lambda t: sol.sol(t)[:n].T


def hermite_beam(n_el, length, ei, mass):
    """Simply supported Euler-Bernoulli beam of Hermite elements, DOFs ordered along x."""
    h = length / n_el
    nn = n_el + 1
    dofs = -np.ones((nn, 2), dtype=np.int64)
    c = 0
    for i in range(nn):
        if 0 < i < nn - 1:
            dofs[i, 0] = c
            c += 1
        dofs[i, 1] = c
        c += 1
    ke = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    me = mass * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                    [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])  # fmt: skip
    kk = np.zeros((c, c))
    mm = np.zeros((c, c))
    for e in range(n_el):
        d = [dofs[e, 0], dofs[e, 1], dofs[e + 1, 0], dofs[e + 1, 1]]
        for a in range(4):
            for b in range(4):
                if d[a] >= 0 and d[b] >= 0:
                    kk[d[a], d[b]] += ke[a, b]
                    mm[d[a], d[b]] += me[a, b]
    return np.linspace(0.0, length, nn), dofs, mm, kk


# ------------------------------------------------------- 1-2. table of integrators.md

TABLE = """
| Newmark avg-acc | 1 / 0 / 0.033 | 1 / 0 / 0.817 | 1 / 0 / 3.207 | 1 / 0 / 12.00 | 1 / 0 / 56.47 | 1 / 0 / 148.8 | 1 | 1.000 |
| Newmark lin-acc | 1 / 0 / 0.016 | 1 / 0 / 0.408 | 1 / 0 / 1.600 | 1 / 0 / 5.915 | 1 / 0 / 20.03 | unstable | unstable | unstable |
| Newmark γ=0.6, β=0.3025 | 0.9998 / 0.0031 / 0.034 | 0.9952 / 0.0155 / 0.841 | 0.9822 / 0.0295 / 3.295 | 0.9451 / 0.0505 / 12.26 | 0.8674 / 0.0711 / 56.98 | 0.8336 / 0.0722 / 149.3 | 0.8184 | 0.8182 |
| HHT α = −0.1 | 1.0000 / 0 / 0.041 | 0.9999 / 0.0003 / 1.020 | 0.9987 / 0.0021 / 3.951 | 0.9878 / 0.0111 / 14.24 | 0.9214 / 0.0422 / 61.83 | 0.8609 / 0.0609 / 155.5 | 0.8187 | 0.8182 |
| HHT α = −1/3 | 1.0000 / 0 / 0.049 | 0.9998 / 0.00055 / 1.216 | 0.9977 / 0.0038 / 4.672 | 0.9792 / 0.0195 / 16.54 | 0.8682 / 0.0762 / 69.49 | 0.7485 / 0.1249 / 170.9 | 0.5511 | 0.5 |
| Wilson θ = 1.4 | 1.0000 / 0.00002 / 0.072 | 0.9993 / 0.0023 / 1.711 | 0.9918 / 0.0140 / 6.146 | 0.9428 / 0.0560 / 19.37 | 0.7512 / 0.1553 / 70.55 | 0.6125 / 0.2034 / 160.8 | 0.7714 (—) | 0.778 |
| Bathe γ = 0.5 | 1.0000 / 0 / 0.016 | 1.0000 / 0.00011 / 0.410 | 0.9995 / 0.00082 / 1.618 | 0.9933 / 0.0057 / 6.187 | 0.8947 / 0.0465 / 31.30 | 0.6485 / 0.1469 / 113.1 | 0.0794 | 0 |
| Generalized-α ρ∞ = 0.8 | 1.0000 / 0 / 0.035 | 1.0000 / 0.00002 / 0.862 | 0.9999 / 0.00016 / 3.383 | 0.9989 / 0.0010 / 12.64 | 0.9860 / 0.0072 / 59.11 | 0.9563 / 0.0181 / 154.9 | 0.8464 | 0.8 |
"""
TABLE_SCHEMES = [Newmark(0.25, 0.5), Newmark(1 / 6, 0.5), Newmark(0.3025, 0.6), HHTAlpha(-0.1),
                 HHTAlpha(-1 / 3), WilsonTheta(1.4), Bathe(0.5), GeneralizedAlpha(0.8)]  # fmt: skip
# last column is rho_inf: evaluated far out, where rho has converged to ~1e-6
TABLE_DT_OVER_T = [0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 10.0, 1e6]


def table_cases():
    rows = [r for r in TABLE.strip().splitlines()]
    for row, scheme in zip(rows, TABLE_SCHEMES, strict=True):
        cells = [c.strip() for c in row.strip("|").split("|")]
        for r, cell in zip(TABLE_DT_OVER_T, cells[1:], strict=True):
            yield pytest.param(scheme, r, cell, id=f"{cells[0]}-{r:g}")


def table_tolerance(text: str) -> float:
    """Tolerance for a printed table value.

    1e-3 relative (1e-4 absolute near zero) as asked, widened to half a unit of the last
    printed digit: the table is rounded (e.g. xi = 0.0155 printed for 0.015455), so a
    tighter check would test the rounding, not the scheme.  Integer entries (1, 0) are
    exact values and get only the 1e-3 / 1e-4 tolerance.
    """
    v = float(text)
    digits = len(text.split(".")[1]) if "." in text else None
    half_unit = 0.5 * 10.0 ** (-digits) * (1 + 1e-9) if digits else 0.0
    return max(1e-3 * abs(v), 1e-4, half_unit)


@pytest.mark.parametrize("scheme, dt_over_T, cell", list(table_cases()))
def test_spectral_table(scheme, dt_over_T, cell):
    p = spectral_properties(scheme, dt_over_T)
    if cell == "unstable":
        assert p["rho"] > 1.0 + 1e-3
        return
    if "/" in cell:
        rho, xi, pe = (s.strip() for s in cell.split("/"))
        assert math.isclose(p["xi"], float(xi), rel_tol=0, abs_tol=table_tolerance(xi))
        assert math.isclose(100 * p["period_elongation"], float(pe), rel_tol=0,
                            abs_tol=table_tolerance(pe))  # fmt: skip
    else:
        rho = cell.replace("(—)", "").strip()
        if "(—)" in cell:  # principal roots real: no oscillating pair
            assert math.isnan(p["xi"]) and math.isnan(p["period_elongation"])
    assert math.isclose(p["rho"], float(rho), rel_tol=0, abs_tol=table_tolerance(rho))


@pytest.mark.parametrize("r", [0.01, 0.1, 0.5, 1.0])
def test_trapezoidal_period_elongation_closed_form(r):
    # anchor from integrators.md: PE = pi r / atan(pi r) - 1, exact for average acceleration
    pe = spectral_properties(Newmark(), r)["period_elongation"]
    assert pe == pytest.approx(math.pi * r / math.atan(math.pi * r) - 1.0, rel=1e-9)


@pytest.mark.parametrize(
    "scheme, rho_inf",
    [(HHTAlpha(-0.05), 0.95 / 1.05), (HHTAlpha(-0.1), 0.9 / 1.1), (HHTAlpha(-1 / 3), 0.5),
     (Bathe(), 0.0), (GeneralizedAlpha(0.8), 0.8), (GeneralizedAlpha(0.5), 0.5),
     (GeneralizedAlpha(0.0), 0.0), (Newmark(0.3025, 0.6), 0.9 / 1.1)],
)  # fmt: skip
def test_rho_infinity(scheme, rho_inf):
    # rho(omega dt) - rho_inf = O((omega dt)^(-2/3)): where the scheme has a triple root
    # at infinity (optimal generalized-alpha, HHT at alpha = -1/3) it splits like the cube
    # root of the perturbation 1 / (omega dt)^2; elsewhere the approach is faster
    for r in (1e4, 1e6):
        tol = 2.0 * (2 * math.pi * r) ** (-2 / 3)
        assert spectral_properties(scheme, r)["rho"] == pytest.approx(rho_inf, abs=tol)


# ----------------------------------------------------- 3. free vibration, 20 steps


def textbook_amplification(scheme, w):
    """Amplification matrix from each scheme's *defining* equations (omega = 1, dt = w),
    solved with a generic dense solve: independent of the kernels' algebra."""
    k, c = 1.0, 0.0
    amp = np.empty((3, 3))
    for j in range(3):
        x0, v0, a0 = np.eye(3)[j]
        if isinstance(scheme, WilsonTheta):
            # Bathe's displacement form (FE Procedures, table 9.2)
            th = scheme.theta
            tau = th * w
            xt = (6 / tau**2 * x0 + 6 / tau * v0 + 2 * a0 + c * (3 / tau * x0 + 2 * v0 + tau / 2 * a0)) / (
                k + 6 / tau**2 + 3 * c / tau)  # fmt: skip
            at = 6 / tau**2 * (xt - x0) - 6 / tau * v0 - 2 * a0
            a1 = a0 + (at - a0) / th
            amp[:, j] = (x0 + w * v0 + w * w / 6 * (a1 + 2 * a0), v0 + w / 2 * (a0 + a1), a1)
        elif isinstance(scheme, Bathe):
            g = scheme.gamma
            h = g * w
            c1, c2, c3 = (1 - g) / h, -1 / (g * (1 - g) * w), (2 - g) / ((1 - g) * w)
            # unknowns (xg, vg, ag, x1, v1, a1)
            A = np.array([
                [1, 0, -h * h / 4, 0, 0, 0], [0, 1, -h / 2, 0, 0, 0], [k, c, 1, 0, 0, 0],
                [-c2, 0, 0, -c3, 1, 0], [0, -c2, 0, 0, -c3, 1], [0, 0, 0, k, c, 1]])  # fmt: skip
            b = [x0 + h * v0 + h * h / 4 * a0, v0 + h / 2 * a0, 0, c1 * x0, c1 * v0, 0]
            amp[:, j] = np.linalg.solve(A, b)[3:]
        else:
            beta, gamma, am, af = scheme.coefficients()
            # unknowns (x1, v1, a1)
            A = np.array([[1, 0, -beta * w * w], [0, 1, -gamma * w],
                          [(1 - af) * k, (1 - af) * c, 1 - am]])  # fmt: skip
            b = [x0 + w * v0 + (0.5 - beta) * w * w * a0, v0 + (1 - gamma) * w * a0,
                 -am * a0 - af * (c * v0 + k * x0)]  # fmt: skip
            amp[:, j] = np.linalg.solve(A, b)
    return amp


ALL_DEFAULTS = [cls() for cls in INTEGRATORS.values()]
FREE_SCHEMES = ALL_DEFAULTS + [Newmark(1 / 6, 0.5), Newmark(0.3025, 0.6), HHTAlpha(-1 / 3), WilsonTheta(1.0)]


@pytest.mark.parametrize("scheme", FREE_SCHEMES, ids=repr)
def test_free_vibration_20_steps(scheme):
    omega, r, n = 2.0 * math.pi, 0.05, 20  # one period in 20 steps
    dt = r * 2 * math.pi / omega
    system = LinearSystem(np.ones((1, 1)), np.zeros((1, 1)), np.full((1, 1), omega**2))
    x0 = np.array([1.0, 0.0, -(omega**2)])  # u0 = 1, equilibrium acceleration
    h = scheme.integrate(system, MovingForces.none(1), State(x0[:1], x0[1:2], x0[2:]), dt, n,
                         Observation.of_dofs([0]))  # fmt: skip
    assert h.t.shape == (n + 1,) and h.t[-1] == pytest.approx(n * dt)
    # exact discrete solution: A^k x0 with A from the defining equations (dimensionless
    # with omega = 1: u unchanged, v scaled by omega, a by omega^2)
    amp = textbook_amplification(scheme, omega * dt)
    scale = np.array([1.0, omega, omega**2])
    xk = x0 / scale
    for step in range(n + 1):
        assert h.displacement[step, 0] == pytest.approx(xk[0], abs=1e-12)
        assert h.acceleration[step, 0] == pytest.approx(xk[2] * omega**2, abs=1e-10)
        xk = amp @ xk
    np.testing.assert_allclose(amplification_matrix(scheme, omega * dt), amp, atol=1e-13)
    # continuous solution cos(omega t): after n steps the discrete one is off in phase by
    # n |omega dt - Omega| (Omega = omega dt / (1 + PE)) and has lost 1 - rho_p^n of its
    # amplitude; the error must be explained by those two (plus an O(dt^2) start-up) and
    # be of their size
    p = spectral_properties(scheme, r)
    big_omega = omega * dt / (1 + p["period_elongation"])
    predicted = n * abs(omega * dt - big_omega) + (1 - math.exp(-n * p["xi"] * big_omega))
    err = np.max(np.abs(h.displacement[:, 0] - np.cos(omega * h.t)))
    assert 0.5 * predicted < err < 1.2 * predicted + 1e-3 * (omega * dt) ** 2


def test_central_difference_is_the_three_level_recurrence():
    # u_{n+1} - 2 u_n + u_{n-1} = -(omega dt)^2 u_n: the classical central difference
    w = 1.3
    system = LinearSystem(np.ones((1, 1)), np.zeros((1, 1)), np.ones((1, 1)))
    h = CentralDifference().integrate(system, MovingForces.none(1), State([1.0], [0.3], [-1.0]),
                                      w, 30, Observation.of_dofs([0]))  # fmt: skip
    u = h.displacement[:, 0]
    np.testing.assert_allclose(u[2:] - 2 * u[1:-1] + u[:-2], -(w**2) * u[1:-1], atol=1e-13)


# -------------------------------------------------------- 4. order of convergence

M2 = np.array([[2.0, 0.3], [0.3, 1.0]])
K2 = (2 * np.pi) ** 2 * np.array([[3.0, -1.0], [-1.0, 2.0]])  # f = 0.91 and 1.77 Hz
C2 = np.array([[0.4, -0.1], [-0.1, 0.3]])  # not proportional
# one force running from DOF 0 to DOF 1 (shape functions N1, N3 of one element): a smooth
# cubic load in t; it starts on the line at t = 0 (a0 includes it) and is still on at t_end
FORCE2 = MovingForces(np.array([0.0, 10.0]), np.array([[0, -1], [1, -1]]), np.array([0.0]),
                      np.array([10.0]), 4.0)  # fmt: skip


@pytest.fixture(scope="module")
def two_dof_reference():
    u0, v0 = np.array([0.01, -0.02]), np.array([0.0, 0.1])
    return u0, v0, reference_solution(M2, C2, K2, FORCE2, u0, v0, 2.0)


@pytest.mark.parametrize(
    "scheme, order",
    [(Newmark(), 2), (HHTAlpha(-0.1), 2), (Bathe(), 2), (GeneralizedAlpha(0.8), 2),
     (WilsonTheta(1.4), 2), (CentralDifference(), 2), (Newmark(0.3025, 0.6), 1)],
    ids=repr,
)  # fmt: skip
def test_order_of_convergence(scheme, order, two_dof_reference):
    u0, v0, ref = two_dof_reference
    system = banded_system(M2, C2, K2)
    state0 = equilibrium_state(M2, C2, K2, FORCE2, u0, v0)
    errs = []
    for n in (200, 400, 800):  # omega_max dt = 0.11 .. 0.028: asymptotic range
        h = scheme.integrate(system, FORCE2, state0, 2.0 / n, n, Observation.of_dofs([0, 1]))
        errs.append(np.max(np.abs(h.displacement - ref(h.t))))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - order) < 0.15), orders
    # the moving force really drives the response: without it the error would be O(1)
    h0 = scheme.integrate(system, MovingForces.none(2), state0, 2.0 / 800, 800, Observation.of_dofs([0, 1]))
    assert np.max(np.abs(h0.displacement - ref(h0.t))) > 100 * errs[-1]


def test_quasi_static_beam_under_slow_force():
    # Hermite beam, force at 0.5 m/s: load frequency pi v / L = 0.157 rad/s against
    # omega_1 = 31.2 rad/s, so dynamic effects are ~(0.157 / 31.2)^2 = 2.5e-5 of the static
    # response (measured: 2.5e-5), and the nodal static deflection of Hermite elements is
    # exact: P L^3 / (48 EI).  Checks add_moving_forces with rotational DOFs.
    length, ei, mass, p = 10.0, 1e9, 1e4, 1e5
    x, dofs, mm, kk = hermite_beam(8, length, ei, mass)
    cc = 2 * 0.05 * 31.2 * mm  # 5 % at the first mode: damps the (tiny) start-up transient
    system = banded_system(mm, cc, kk)
    forces = MovingForces(x, dofs, np.array([0.0]), np.array([p]), 0.5)
    mid = dofs[4, 0]
    n = 1000  # to the midspan: t = 10 s
    for scheme in (Newmark(), WilsonTheta(), Bathe()):
        h = scheme.integrate(system, forces, State.at_rest(system.n_dof), 10.0 / n, n, Observation.of_dofs([mid]))
        assert h.displacement[-1, 0] == pytest.approx(p * length**3 / (48 * ei), rel=1e-4)


# -------------------------------------------------------------- 5. stability check


@pytest.mark.parametrize("zeta_scale", [0.0, 1.0])
def test_central_difference_step_limit(zeta_scale):
    x, dofs, mm, kk = hermite_beam(10, 10.0, 1e9, 1e4)
    # stiffness-proportional damping: large zeta in the highest mode, which does NOT lower
    # the limit of this kernel (damping is implicit through M + dt/2 C)
    cc = zeta_scale * 2e-5 * kk
    system = banded_system(mm, cc, kk)
    omega, zeta = highest_mode(system)
    w_all = np.sqrt(scipy.linalg.eigh(kk, mm, eigvals_only=True).max())
    assert omega == pytest.approx(w_all, rel=1e-9)
    assert zeta == pytest.approx(zeta_scale * 1e-5 * omega, rel=1e-9)
    scheme = CentralDifference()
    dt_crit = 2.0 / omega
    assert check_step(scheme, system, 0.99 * dt_crit) == pytest.approx(dt_crit, rel=1e-9)
    with pytest.raises(UnstableStepError) as info:
        check_step(scheme, system, 1.01 * dt_crit)
    msg = str(info.value)
    assert f"{dt_crit:.3g}" in msg and "central-difference" in msg and "unconditionally" in msg
    # the limit is the real one: start from a non-modal state and run the kernel
    state0 = State(np.linspace(1.0, -0.5, system.n_dof), np.zeros(system.n_dof), np.zeros(system.n_dof))
    obs = Observation.of_dofs(np.arange(system.n_dof))
    ok = scheme.integrate(system, MovingForces.none(system.n_dof), state0, 0.99 * dt_crit, 3000, obs)
    # undamped, the modes beat (window peaks vary by ~5 %), but a growth factor even of
    # 1.001 per step would multiply the peak by 20 over 3000 steps
    peak = np.abs(ok.displacement)
    assert peak[-500:].max() < 2.0 * peak[:500].max()
    bad = scheme.integrate(system, MovingForces.none(system.n_dof), state0, 1.01 * dt_crit, 3000, obs)
    assert not np.all(np.abs(bad.displacement[-1]) < 1e6)  # grows (~1.3 per step) or overflows


def test_unconditional_schemes_skip_the_check():
    system = banded_system(np.eye(2), np.zeros((2, 2)), np.diag([1.0, 1e12]))
    for scheme in (Newmark(), HHTAlpha(), GeneralizedAlpha(), Bathe(), WilsonTheta(1.4)):
        assert check_step(scheme, system, 10.0) == math.inf


def test_conditional_limits():
    # linear acceleration: omega dt <= sqrt(12); Wilson theta = 1 is the same method
    assert Newmark(1 / 6, 0.5).critical_omega_dt() == pytest.approx(math.sqrt(12.0))
    assert WilsonTheta(1.0).critical_omega_dt() == pytest.approx(math.sqrt(12.0), rel=1e-8)
    for scheme, zeta in ((WilsonTheta(1.2), 0.0), (Newmark(0.1, 0.6), 0.0), (Newmark(0.1, 0.6), 0.3),
                         (WilsonTheta(1.3), 0.1)):  # fmt: skip
        w = scheme.critical_omega_dt(zeta)
        below = spectral_properties(scheme, 0.999 * w / (2 * math.pi), zeta)["rho"]
        above = spectral_properties(scheme, 1.001 * w / (2 * math.pi), zeta)["rho"]
        assert below <= 1.0 + 1e-12 < above, (scheme, zeta, w)
    assert WilsonTheta(1.37).critical_omega_dt() == math.inf


# ------------------------------------------------------------- 6. names and params


def test_make_integrator():
    assert make_integrator("wilson-theta") == WilsonTheta(1.4)
    assert make_integrator("HHT-alpha", {"alpha": -0.1}) == HHTAlpha(-0.1)
    assert make_integrator("newmark", {"beta": 0.3025, "gamma": 0.6}).coefficients()[:2] == (0.3025, 0.6)
    with pytest.raises(CaseError, match="analysis.integrator") as info:
        make_integrator("runge-kutta")
    for name in INTEGRATORS:
        assert name in str(info.value)
    with pytest.raises(CaseError, match="analysis.theta") as info:
        make_integrator("newmark", {"theta": 1.4})
    assert "beta" in str(info.value) and "gamma" in str(info.value)
    with pytest.raises(CaseError, match="analysis.alpha"):
        make_integrator("central-difference", {"alpha": 0.1})


@pytest.mark.parametrize(
    "name, params, key",
    [("newmark", {"gamma": 0.45}, "analysis.gamma"), ("newmark", {"beta": -0.1}, "analysis.beta"),
     ("hht-alpha", {"alpha": 0.1}, "analysis.alpha"), ("hht-alpha", {"alpha": -0.4}, "analysis.alpha"),
     ("generalized-alpha", {"rho_inf": 1.2}, "analysis.rho_inf"), ("wilson-theta", {"theta": 0.9}, "analysis.theta"),
     ("bathe", {"gamma": 1.0}, "analysis.gamma"), ("bathe", {"gamma": "half"}, "analysis.gamma")],
)  # fmt: skip
def test_refused_parameters(name, params, key):
    with pytest.raises(CaseError) as info:
        make_integrator(name, params)
    assert info.value.key == key and key in str(info.value)


def test_bad_step_arguments():
    system = banded_system(np.eye(2), np.zeros((2, 2)), np.eye(2))
    args = (system, MovingForces.none(2), State.at_rest(2))
    obs = Observation.of_dofs([0])
    for dt, n in ((0.0, 10), (-1.0, 10), (math.nan, 10), (0.1, -1)):
        with pytest.raises(ValueError):
            Newmark().integrate(*args, dt, n, obs)
    h = Bathe().integrate(*args, 0.1, 0, obs)
    assert h.displacement.shape == (1, 1) and h.integrator == "bathe"
    with pytest.raises(ValueError, match="outside"):
        Newmark().integrate(*args, 0.1, 1, Observation.of_dofs([2]))


# ------------------------------------------------------- 7. agreement of all schemes


def test_all_schemes_agree_on_a_chain_under_a_moving_force():
    # 4 masses of 1000 kg between 5 springs of 1e6 N/m: f = 3.1 .. 9.6 Hz; 2 % Rayleigh
    n, m, k = 4, 1000.0, 1e6
    kk = k * (2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1))
    mm = m * np.eye(n)
    w = np.sqrt(np.linalg.eigvalsh(kk / m))
    a0, a1 = np.linalg.solve([[1 / (2 * w[0]), w[0] / 2], [1 / (2 * w[-1]), w[-1] / 2]], [0.02, 0.02])
    cc = a0 * mm + a1 * kk
    system = banded_system(mm, cc, kk)
    # the masses sit at x = 1..4 m on a line fixed at 0 and 5 m: the force enters and
    # leaves smoothly; 20 kN at 4 m/s, on for 1.25 s, then 0.25 s of free vibration
    line_dofs = np.array([[-1, -1], [0, -1], [1, -1], [2, -1], [3, -1], [-1, -1]])
    forces = MovingForces(np.arange(6.0), line_dofs, np.array([0.0]), np.array([2e4]), 4.0)
    t_end, dt = 1.5, 1e-3  # omega_max dt = 0.06: 105 steps per period of the highest mode
    state0 = State.at_rest(n)
    ref = reference_solution(mm, cc, kk, forces, np.zeros(n), np.zeros(n), t_end)
    obs = Observation.of_dofs(np.arange(n))
    peak = np.abs(ref(np.linspace(0, t_end, 1501))).max()
    t1 = 2 * math.pi / w[0]
    err, const, disp = {}, {}, {}
    for scheme in ALL_DEFAULTS:
        check_step(scheme, system, dt)
        h = scheme.integrate(system, forces, state0, dt, round(t_end / dt), obs)
        err[scheme.name] = np.abs(h.displacement - ref(h.t)).max() / peak
        # error constant: the free-vibration part of each mode drifts by its period
        # elongation and numerical damping per cycle, all modes scaling as (omega dt)^2
        # for these second-order schemes, so the error should be proportional to
        # |PE| + xi at dt / T1, with the SAME factor for every scheme
        p = spectral_properties(scheme, dt / t1)
        const[scheme.name] = abs(p["period_elongation"]) + p["xi"]
        disp[scheme.name] = h.displacement
    # measured: error / (|PE| + xi) = 4.6 (Wilson) .. 5.0 (central difference)
    ratio = {name: err[name] / const[name] for name in err}
    kappa = float(np.median(list(ratio.values())))
    for name in err:
        assert err[name] < 1e-3  # well resolved: every scheme within 0.1 % of the peak
        assert 0.85 * kappa < ratio[name] < 1.15 * kappa, (name, ratio)
    names = list(disp)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            diff = np.abs(disp[a] - disp[b]).max() / peak
            assert diff < 1.15 * kappa * (const[a] + const[b]), (a, b, diff)
