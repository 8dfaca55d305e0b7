"""Study for issue 24 (the fleet at 10 000 bridges): would an upper bound on a train's deck
acceleration let ``railbridge fleet --screen`` skip trains that pass?  It would have to hold
at every speed the check could run, and be tight enough to pay.

    python benchmarks/fleet_bound_study.py [--n 10]

Nothing here is used by railbridge.  The study decides whether such a bound is worth
building; it is not one.

Why a bound at all: 99 % of a screening's passages belong to trains that pass, and a pass
needs every speed of the full check below the limit.  A bound below the limit at every speed
the check could run proves the pass without running the train.

What it does: for the first N bridges of the synthetic inventory (``make_inventory.py``) it
runs the screened check and, for every design train, computes two numbers at every speed the
check could run -- the coarse speeds and their dyadic refinement down to the refinement's
finest bracket -- and sets them against the exact maxima from the modal kernels at the coarse
speeds:

1. **bound**, proved as follows.
   - The raw modal acceleration a_n = q_n''. Differentiating the modal equation twice shows it
     is the displacement response to p_n'': a = Im Z / omega_d, where
     Z(t) = int exp(lambda (t - tau)) dp''(tau) and lambda = -zeta omega + i omega_d.
   - p = sum_k F_k phi(s_k(t)) over the Hermite cubics. Its p'' is a delta F v [phi'] where
     phi' jumps (the line's ends) plus F v^2 phi'' on each element. The element an axle has
     just left adds a fixed complex weight, so Z is a sum of *events*: axle k reaching node e,
     in an order that does not depend on the speed. Between events |Z| only decays, so the
     running sum gives max |Z| exactly.
   - An element an axle is still on adds at most min(h v max|phi''|, (2 max|g| + |dg|)/omega)
     (by parts, g = v^2 phi''), times the largest load on the line.
   - The kernels' load is the samples of p, linear in between, and the recursion is exact for
     that load. At a sample time this changes Z by at most eps2 x int exp(-zeta omega (t - tau))
     d|p''|, where eps2 = (|lambda| dt)^2 / 8 exp(zeta omega dt). Interpolating
     exp(lambda s) between samples gives this; a kink's delta is shared out to its two
     samples, and the weight at the current sample is real, so Im drops it.
   - The zero-phase low-pass has the infinity norm max_i sum_j |T_ij| (1.767 for the fleet's
     30 Hz at 1 ms). Each output is sum_n h_n(x) a~_n.
2. **per-mode gain, not a bound**: the same event sum, filtered by the low-pass's gain
   |G(f_n)|^2 at each mode's frequency. This leaves out the filter's transients and the
   record's ends, and the discretization too. It shows what a bound that treats the filter
   mode by mode could reach.

Measured on 10 bridges (58 trains, 55 of them pass with 3902 passages, 71 a train):
- The bound held at every compared speed.
- The bound over the exact peak: median 13.8 (10 %: 4.4). It would skip 36 % of the passing
  trains' passages. The high modes dominate it. Above the cut-off the filter removes them,
  but its norm does not; and their discretization term is O(1), since omega dt > 1.
- The per-mode gain gave a median of 1.76 (10 %: 1.35) and stayed above the exact value at
  every compared speed. It would skip 84 % of the passing trains' passages.
- The cost is 0.52 ms a speed here, at 322 speeds a train: 167 ms, where the 71 passages it
  would save take 92 ms at 1.3 ms each. A bound that pays must cost well under 0.1 ms a
  speed, compiled whole.
- What such a bound needs: the filter mode by mode, i.e. G(mu_n) Z plus the transients that
  the events leave, sum_ev |w_ev| |tau_n(t - t_ev)|. It also needs the record's ends, where
  the odd extension and the initial states make the filter differ from a time-invariant one
  for about 1 / (2 pi f_c sin(pi / 16) dt) ~ 1000 samples at 30 Hz and 1 ms, as long as the
  free vibration. And the high modes' discretization, which is not small when omega dt > 1.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numba as nb
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import make_inventory  # noqa: E402

import railbridge.checks.design as design  # noqa: E402
from railbridge.executors import SerialExecutor  # noqa: E402
from railbridge.fleet import DEFAULT_TRAINS, FleetSettings, plan_fleet, run_fleet  # noqa: E402
from railbridge.io.inventory_file import read_inventory  # noqa: E402
from railbridge.modal.solver import _filter  # noqa: E402
from railbridge.passage import passages as make_passages  # noqa: E402
from railbridge.solve import maxima  # noqa: E402

_NORMS: dict = {}


def filter_norm(spec) -> float:
    """max_i sum_j |T_ij| of the zero-phase low-pass ``spec`` (sos, zi, padlen; odd extension)
    on a record long enough that its rows near the ends and in the middle are those of any
    longer record (the filter's memory decays as r^k, r its largest pole radius)."""
    import scipy.signal as ss

    if spec is None:
        return 1.0
    sos, _, padlen = spec
    key = (sos.tobytes(), padlen)
    if key not in _NORMS:
        r = max(abs(np.roots([1.0, s[4], s[5]])).max() for s in sos)
        n = 2 * (int(math.ceil(math.log(1e-18) / math.log(r))) + padlen) + 1
        t = ss.sosfiltfilt(sos, np.eye(n), axis=0, padlen=padlen)  # column j: the response to e_j
        _NORMS[key] = float(np.abs(t).sum(axis=1).max())
    return _NORMS[key]


def filter_gain(spec, f_hz: float, dt: float) -> float:
    """|H(exp(i 2 pi f dt))|^2: the zero-phase low-pass's gain at ``f_hz`` (1 without one)."""
    import scipy.signal as ss

    if spec is None:
        return 1.0
    _, h = ss.sosfreqz(spec[0], worN=[f_hz], fs=1.0 / dt)
    return float(abs(h[0]) ** 2)


def line_modes(basis) -> dict:
    """Per node and mode the jump of phi' (and of phi, rounding only on a line from support
    to support), per element phi'' = a2 + b2 xi, from the basis's Hermite cubics."""
    x = np.asarray(basis.line_x, dtype=float)
    c = np.asarray(basis.element_cubics, dtype=float)  # (E, 4, m): c0 + xi (c1 + xi (c2 + xi c3))
    h = np.diff(x)
    d_left, d_right = c[:, 1, :] / h[:, None], (c[:, 1, :] + 2 * c[:, 2, :] + 3 * c[:, 3, :]) / h[:, None]
    v_left, v_right = c[:, 0, :], c.sum(axis=1)
    jumps, gaps = np.zeros((x.size, c.shape[2])), np.zeros((x.size, c.shape[2]))
    jumps[0], jumps[1:-1], jumps[-1] = d_left[0], d_left[1:] - d_right[:-1], -d_right[-1]
    gaps[0], gaps[1:-1], gaps[-1] = v_left[0], v_left[1:] - v_right[:-1], -v_right[-1]
    return {"x": x, "h": h, "jumps": jumps, "gaps": gaps, "a2": 2 * c[:, 2, :] / h[:, None] ** 2,
            "b2": 6 * c[:, 3, :] / h[:, None] ** 2}


@nb.njit(cache=True)
def _event_max(dist, axle, node, loads, w_re, w_im, zeta_omega, omega_d, v):
    """max over the events (sorted distances [m] from each axle's start to the node it
    reaches, the axle, the node) of |Z| just after each; between events Z turns and decays by
    exp(lambda dt), dt = the distance step / v."""
    zr = zi = best = 0.0
    prev = dist[0]
    for j in range(dist.size):
        step = (dist[j] - prev) / v
        prev = dist[j]
        dec = math.exp(-zeta_omega * step)
        cs, sn = math.cos(omega_d * step) * dec, math.sin(omega_d * step) * dec
        zr, zi = zr * cs - zi * sn, zr * sn + zi * cs
        zr += loads[axle[j]] * w_re[node[j]]
        zi += loads[axle[j]] * w_im[node[j]]
        best = max(best, math.sqrt(zr * zr + zi * zi))
    return best


def _element_weight(lam, dur, a, b):
    """int_0^dur exp(lam (dur - u)) (a + b u / dur) du: an element's smooth part of p'' (per
    unit load), turned to the time the axle leaves it."""
    e1 = (np.exp(lam * dur) - 1.0) / lam
    e2 = dur * np.exp(lam * dur) / lam - e1 / lam
    return (a + b) * e1 - (b / dur) * e2


def train_numbers(basis, obs_h, passage_list, spec, md) -> tuple[np.ndarray, np.ndarray]:
    """``(bound, per_mode_gain)`` [m/s^2] of the largest filtered acceleration over the
    outputs of ``obs_h`` (n_obs, m) at each passage of ``passage_list`` (module docstring)."""
    omega = 2 * np.pi * np.asarray(basis.frequencies, dtype=float)
    zeta = np.asarray(basis.damping_ratios, dtype=float)
    zo, od = zeta * omega, omega * np.sqrt(1 - zeta ** 2)
    lam = -zo + 1j * od
    hmax = np.abs(obs_h).max(axis=0)
    tnorm = filter_norm(spec)
    dt = float(basis.dt)
    gains = [filter_gain(spec, f, dt) for f in basis.frequencies]
    x, h = md["x"], md["h"]
    pos0, loads = np.asarray(passage_list[0].pos0, float), np.abs(np.asarray(passage_list[0].loads, float))
    if pos0.max() > x[0]:
        raise ValueError("an axle is on the line at t = 0")
    dist = (x[None, :] - pos0[:, None]).ravel()  # axle k reaching node e: the same order at every speed
    axle, node = np.repeat(np.arange(pos0.size), x.size), np.tile(np.arange(x.size), pos0.size)
    o = np.argsort(dist, kind="stable")
    dist, axle, node = dist[o], axle[o], node[o]
    rel = np.sort(pos0.max() - pos0)
    srt = loads[np.argsort(pos0.max() - pos0, kind="stable")]
    on = max(srt[(rel >= r0) & (rel <= r0 + x[-1] - x[0])].sum() for r0 in rel)  # the most load on the line
    bound, gain = np.empty(len(passage_list)), np.empty(len(passage_list))
    for j, p in enumerate(passage_list):
        v = float(p.speed)
        b_sum = g_sum = 0.0
        for n in range(omega.size):
            jumps = md["jumps"][:, n]
            g0, g1 = v * v * md["a2"][:, n], v * v * md["b2"][:, n]  # g = v^2 phi'' = g0 + g1 xi
            w = v * jumps.astype(complex)
            w[1:] += _element_weight(lam[n], h / v, g0, g1)
            gmax = np.maximum(np.abs(g0), np.abs(g0 + g1))
            part = np.minimum(h / v * gmax, (2 * gmax + np.abs(g1)) / omega[n]).max()
            zmax = _event_max(dist, axle, node, loads, w.real.copy(), w.imag.copy(), zo[n], od[n], v)
            eps2 = (abs(lam[n]) * dt) ** 2 / 8 * math.exp(zo[n] * dt)
            tv = v * np.abs(jumps).sum() + (np.abs(g0) + np.abs(g1)).dot(h) / v  # int d|p''| per unit load
            gap = np.abs(md["gaps"][:, n]).sum() * loads.sum() * 1.2  # jumps of phi itself (rounding)
            b_sum += hmax[n] * tnorm * ((zmax + on * part + eps2 * loads.sum() * tv) / od[n] + gap)
            g_sum += hmax[n] * gains[n] * (zmax + on * part) / od[n]
        bound[j], gain[j] = b_sum * (1 + 1e-9), g_sum
    return bound, gain


def dyadic_speeds(speeds, tol: float) -> list[float]:
    """The coarse speeds and every midpoint the refinement could run: each coarse interval
    halved while a bracket's half-width exceeds ``tol``, one level further for rounding."""
    s = sorted(float(v) for v in speeds)
    out = set(s)
    for lo, hi in zip(s[:-1], s[1:]):
        level = [lo, hi]
        while (level[1] - level[0]) / 2 > tol / 2:
            level = sorted(set(level) | {(a + b) / 2 for a, b in zip(level[:-1], level[1:])})
        out.update(level)
    return sorted(out)


def _study_train(case, structure, settings, limit, stats) -> None:
    c, prepared, grid = design._train_setup(case, structure)
    basis = prepared.setup
    obs_h = basis.observe(prepared.observation.idx, prepared.observation.weights)
    spec = _filter(float(prepared.structure.cutoff_hz), float(basis.dt))
    coarse = list(c.analysis.speeds_kmh)
    every = dyadic_speeds(coarse, settings.refine_kmh or 5.0)
    t0 = time.perf_counter()
    bound, gain = train_numbers(basis, obs_h, make_passages(c, every), spec, line_modes(basis))
    seconds = time.perf_counter() - t0
    exact = {m.speed_kmh: max([r["max_acceleration_ms2"] for r in m.rows]
                              + ([m.grid["max_acceleration_ms2"]] if m.grid else []))
             for m in maxima(c, coarse, prepared, len(c.outputs) - len(grid))}
    at = {v: i for i, v in enumerate(every)}
    stats.append({"exact": max(exact.values()), "bound": float(bound.max()), "gain": float(gain.max()),
                  "bound_ok": all(bound[at[v]] >= e for v, e in exact.items()),
                  "gain_ok": all(gain[at[v]] >= e for v, e in exact.items()),
                  "limit": limit, "seconds": seconds, "n": len(every)})


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=10, help="bridges of the synthetic inventory (default 10)")
    args = p.parse_args(argv)
    stats: list[dict] = []
    run_train = design._run_train

    def studied(case, deck_points, structure, settings, influence=None, screen_limit=None):
        r = run_train(case, deck_points, structure, settings, influence, screen_limit)
        _study_train(case, structure, settings, screen_limit, stats)
        stats[-1].update(passages=r["n_speeds"], passes=r["screened"]["exact"] and r["max_acceleration_ms2"] <= screen_limit)
        return r

    design._run_train = studied
    root = Path(tempfile.mkdtemp())
    inventory = root / "inventory.csv"
    inventory.write_text(make_inventory.inventory_text(args.n), encoding="utf-8")
    run_fleet(plan_fleet(read_inventory(inventory), root / "out", FleetSettings(tuple(DEFAULT_TRAINS), screen=True)),
              executor=SerialExecutor())
    passing = [s for s in stats if s["passes"]]
    n_pass = sum(s["passages"] for s in passing)
    print(f"{len(stats)} design trains of {args.n} bridges; {len(passing)} pass ({n_pass} passages)")
    for key, label in (("bound", "bound"), ("gain", "per-mode gain (not a bound)")):
        ratios = np.array([s[key] / s["exact"] for s in stats if s["exact"] > 0])
        skip = sum(s["passages"] for s in passing if s[key] < s["limit"])
        print(f"  {label}: above the exact maximum at every compared speed for {sum(s[key + '_ok'] for s in stats)} "
              f"of {len(stats)} trains; / exact peak median {np.median(ratios):.2f} (10 % {np.percentile(ratios, 10):.2f}, "
              f"90 % {np.percentile(ratios, 90):.2f}); below the limit: {100 * skip / max(n_pass, 1):.0f} % of the "
              "passing trains' passages")
    seconds, speeds = sum(s["seconds"] for s in stats), sum(s["n"] for s in stats)
    print(f"  cost: {1e3 * seconds / speeds:.2f} ms a speed here ({speeds} speeds), against 1.3 ms a passage in the kernels")
    return 0 if all(s["bound_ok"] for s in stats) else 1


if __name__ == "__main__":
    raise SystemExit(main())
