"""Vehicle-track-bridge interaction: cost of one run and of a sweep, and how a step splits.

The reference viaduct with track Model III and the ICE2 as 56 sprung-mass vehicles (HHT
alpha = -0.05, dt = 1 ms).  Measured in the same run:

- one interaction run at 250 km/h (goal: < 1 s of compute) and the 33-speed sweep
  140-300 km/h (goal: < 30 s);
- the same passage with moving loads through the same scheme (the reference: what the
  interaction adds);
- the split of an interaction step: right-hand side (banded products and predictors), the
  two banded solves, and the contact solve (constraint rows, the small dense system, the
  active set, the projection), timed by running the first two alone on the same arrays.

Run: ``python benchmarks/bench_interaction.py``.
"""

from __future__ import annotations

import dataclasses
import time
from importlib import resources

import numba as nb
import numpy as np

from railbridge.integrate import effective_factor
from railbridge.integrate.banded import cholesky_solve_many, csr_matvec2_add_many, factor_profile
from railbridge.io.case_file import load_case
from railbridge.solve import prepare, run
from railbridge.sweep import sweep

SPEEDS = np.arange(140.0, 300.1, 5.0)


@nb.njit(cache=True)
def _products(ptr, col, kval, cval, u, v, rhs, reps):
    lanes = (0,)
    for _ in range(reps):
        for i in range(u.size):
            rhs[i] = 0.0
        csr_matvec2_add_many(ptr, col, kval, u, cval, v, -1.0, rhs, lanes)


@nb.njit(cache=True)
def _solves(chol, prof, b, reps):
    lanes = (0,)
    for _ in range(reps):
        cholesky_solve_many(chol, prof, b, lanes)
        b[:] = 1.0


def _best(f, n=3):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return min(out)


def main():
    with resources.as_file(resources.files("railbridge") / "examples" / "reference-viaduct-interaction.toml") as p:
        case = load_case(p)
    prep = prepare(case)
    vs = prep.vehicles
    n = vs.system.n_dof
    print(f"model: {prep.structure.n_dof} structural DOFs + {n - prep.structure.n_dof} vehicle DOFs, "
          f"half-bandwidth {vs.system.bandwidth}, {case.analysis.integrator}, dt = {case.analysis.dt} s")
    run(case, 250.0, prep)  # compile / load the cached kernels
    r = min((run(case, 250.0, prep) for _ in range(3)), key=lambda x: x.compute_seconds)
    us = 1e6 * r.compute_seconds / r.n_steps
    print(f"one run at 250 km/h: {r.compute_seconds:.3f} s compute, {r.n_steps} steps, {us:.1f} us/step (goal < 1 s)")

    ml_case = dataclasses.replace(case, train_model="moving-loads")
    ml_prep = prepare(ml_case)
    run(ml_case, 250.0, ml_prep)
    ml = min((run(ml_case, 250.0, ml_prep) for _ in range(3)), key=lambda x: x.compute_seconds)
    ml_us = 1e6 * ml.compute_seconds / ml.n_steps
    print(f"same passage, moving loads, same scheme: {ml_us:.1f} us/step; interaction / moving loads = {us / ml_us:.1f}")

    # split of a step: products and solves alone, on the augmented system
    beta, gamma, am, af = prep.integrator.coefficients()
    dt = case.analysis.dt
    chol = effective_factor(vs.system, 1 - am, (1 - af) * gamma * dt, (1 - af) * beta * dt * dt, "hht")
    prof = factor_profile(chol, n)
    ptr, col, mval, cval, kval = vs.system.csr
    u, v, rhs, b = np.ones(n), np.ones(n), np.empty(n), np.ones(n)
    reps = 20000
    _products(ptr, col, kval, cval, u, v, rhs, 10)
    _solves(chol, prof, b, 10)
    t_prod = _best(lambda: _products(ptr, col, kval, cval, u, v, rhs, reps)) / reps * 1e6
    t_solve = _best(lambda: _solves(chol, prof, b, reps)) / reps * 1e6
    contact = us - t_prod - 2 * t_solve
    print(f"split of an interaction step ({us:.1f} us): right-hand side {t_prod:.1f} us "
          f"({100 * t_prod / us:.0f} %), two banded solves {2 * t_solve:.1f} us ({100 * 2 * t_solve / us:.0f} %), "
          f"contact solve, projection and recording {contact:.1f} us ({100 * contact / us:.0f} %)")

    t0 = time.perf_counter()
    res = sweep(case.with_speeds(SPEEDS), prepared=prep, keep_histories=False)
    wall = time.perf_counter() - t0
    steps = sum(x.n_steps for x in res.runs) if res.runs else None
    print(f"33-speed interaction sweep 140-300 km/h: {res.compute_seconds:.2f} s compute, {wall:.2f} s wall "
          f"(goal < 30 s)" + (f", {1e6 * res.compute_seconds / steps:.1f} us/step" if steps else ""))
    t0 = time.perf_counter()
    ml_res = sweep(ml_case.with_speeds(SPEEDS), prepared=ml_prep, keep_histories=False)
    print(f"same sweep, moving loads (lockstep lanes): {ml_res.compute_seconds:.2f} s compute; "
          f"ratio {res.compute_seconds / ml_res.compute_seconds:.1f}")


if __name__ == "__main__":
    main()
