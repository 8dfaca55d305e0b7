"""Study for issue 24 (the fleet at 10 000 bridges): how fast could the exact screened fleet be
if the deck's observations cost nothing?

    python benchmarks/fleet_kernel_floor.py [--n 30] [--repeat 3]

Nothing here is used by railbridge.  It runs ``railbridge fleet --screen`` on the first N
bridges of the synthetic inventory (``make_inventory.py``) in this process, keeps a copy of
every call of the compiled maxima kernel (:func:`railbridge.modal._maxima.passage_maxima`),
and replays the calls (best of ``--repeat``) through

1. the kernel itself, and
2. its floor: the modal forces, the recursion and two passes of the zero-phase filter over
   the modal accelerations -- the arithmetic no exact passage can do without (the filter's
   backward pass is the forward's arithmetic again) -- with no observation at all: no
   displacement, raw or filtered acceleration at any output, no deck grid; and
3. the floor's modal forces alone.

It prints the fleet's CPU time a passage, the kernel's and the floor's, and the time 10 000
bridges would take on 2 cores if every passage cost the floor and nothing else (no set-up, no
observation) at this sample's passages a bridge (or ``--passages-per-bridge``: 274 on the
first 1000 bridges, ``bench_fleet.py --sample 1000 --screen``).  If that is above 10 min, no
work on the kernel alone reaches the goal; the passages themselves must be skipped, which for
trains that pass needs a proved bound (``fleet_bound_study.py``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numba as nb
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import make_inventory  # noqa: E402

import railbridge.modal._maxima as maxima_kernels  # noqa: E402
from railbridge.executors import SerialExecutor  # noqa: E402
from railbridge.fleet import DEFAULT_TRAINS, FleetSettings, plan_fleet, run_fleet  # noqa: E402
from railbridge.io.inventory_file import read_inventory  # noqa: E402
from railbridge.modal._kernels import _passage_scratch, modal_forces  # noqa: E402
from railbridge.post.filter_kernels import carve, sosfilt_lanes  # noqa: E402

GOAL_MIN = 10.0
FLEET = 10_000
CORES = 2


@nb.njit(cache=True, nogil=True)
def floor_kernel(line_x, element_cubics, coef, omega2, two_zeta_omega, dt, pos0s, loads, speeds, lengths, padlen,
                 sos, zi, work, forces_only):
    """What :func:`~railbridge.modal._maxima.passage_maxima` cannot leave out, on its own
    work array: each passage's modal forces and recursion (into the filter's work array, as
    there), then the filter over every column twice; ``forces_only``: the modal forces
    alone.  Returns a value of the result so that nothing is optimised away."""
    m = omega2.size
    nb_ = speeds.size
    n_max = lengths.max()
    width = nb_ * m
    ext, k = carve(work, 0, n_max + 2 * padlen, width)
    p, qs, accs, _, steps, xi, _ = _passage_scratch(work, k, m, n_max, 0)
    ext_len = np.empty(width, dtype=np.int64)
    for b in range(nb_):
        n_rows = lengths[b]
        for n in range(m):
            ext_len[b * m + n] = n_rows + 2 * padlen
        p[:, :n_rows] = 0.0
        modal_forces(line_x, element_cubics, dt, pos0s[b], loads, speeds[b], n_rows - 1, steps, xi, p)
        if forces_only:
            continue
        for n in range(m):
            maxima_kernels._recursion_ext(coef[n, 0], coef[n, 1], coef[n, 2], coef[n, 3], coef[n, 4], coef[n, 5],
                                          coef[n, 6], coef[n, 7], omega2[n], two_zeta_omega[n], p[n], n_rows, qs[n],
                                          accs[n], ext, padlen, b * m + n)
    if forces_only:
        return p[0, 0]
    sosfilt_lanes(sos, zi, ext, ext_len)
    sosfilt_lanes(sos, zi, ext, ext_len)
    return ext[padlen, 0]


def capture(n_bridges: int) -> tuple[list[tuple], float, int]:
    """The kernel calls of a screened fleet of the first ``n_bridges`` (arguments copied, the
    work array by its size), the fleet's CPU time [s] and its passages."""
    calls = []
    kernel = maxima_kernels.passage_maxima

    def keep(*args):
        out = kernel(*args)
        calls.append(tuple(np.copy(a) if isinstance(a, np.ndarray) else a for a in args[:-1]) + (args[-1].size,))
        return out

    root = Path(tempfile.mkdtemp(prefix="railbridge-floor-"))
    inventory = root / "inventory.csv"
    inventory.write_text(make_inventory.inventory_text(n_bridges), encoding="utf-8")
    plan = plan_fleet(read_inventory(inventory), root / "out", FleetSettings(tuple(DEFAULT_TRAINS), screen=True))
    run_fleet(plan, executor=SerialExecutor())  # compiles and loads every kernel first
    plan = plan_fleet(read_inventory(inventory), root / "again", FleetSettings(tuple(DEFAULT_TRAINS), screen=True))
    maxima_kernels.passage_maxima = keep
    try:
        t0 = time.process_time()
        run_fleet(plan, executor=SerialExecutor())
        cpu = time.process_time() - t0
    finally:
        maxima_kernels.passage_maxima = kernel
    return calls, cpu, sum(int(c[8].size) for c in calls)


def replay(calls: list[tuple], part: str) -> float:
    """Seconds the kernel (``part`` "kernel"), its floor ("floor") or the floor's modal forces
    ("forces") take on ``calls``, work arrays allocated outside."""
    total = 0.0
    for (line_x, cubics, coef, w2, c2, dt, pos0s, loads, speeds, lengths, ht, n_full, sos, zi, padlen, peaks, at, top,
         n_work) in calls:
        work = np.zeros(n_work)  # zeros: the floor leaves the pads and the rows below a record unset
        t0 = time.perf_counter()
        if part != "kernel":
            floor_kernel(line_x, cubics, coef, w2, c2, dt, pos0s, loads, speeds, lengths, padlen, sos, zi, work,
                         part == "forces")
        else:
            maxima_kernels.passage_maxima(line_x, cubics, coef, w2, c2, dt, pos0s, loads, speeds, lengths, ht, n_full,
                                          sos, zi, padlen, peaks, at, top, work)
        total += time.perf_counter() - t0
    return total


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=30, help="bridges of the synthetic inventory (default 30)")
    ap.add_argument("--repeat", type=int, default=3, help="replays of the calls, best taken (default 3)")
    ap.add_argument("--passages-per-bridge", type=float, default=None,
                    help="for the 10 000 bridges' time (default: this sample's; 274 on the first 1000 bridges)")
    a = ap.parse_args(argv)
    if a.n < 1 or a.repeat < 1:
        ap.error("--n and --repeat must be >= 1")
    if a.passages_per_bridge is not None and not a.passages_per_bridge > 0:
        ap.error("--passages-per-bridge must be > 0")
    calls, cpu, passages = capture(a.n)
    if not passages:
        print(f"the first {a.n} bridges need no dynamic analysis: nothing to time")
        return 1
    replay(calls[:1], "floor")  # compile the floor
    full, floor, forces = (min(replay(calls, part) for _ in range(a.repeat)) for part in ("kernel", "floor", "forces"))
    ms = 1e3 / passages
    per_bridge = passages / a.n if a.passages_per_bridge is None else a.passages_per_bridge
    minutes = floor / passages * per_bridge * FLEET / CORES / 60.0
    rest = (floor - forces) / passages * per_bridge * FLEET / CORES / 60.0
    print(f"{a.n} bridges screened: {len(calls)} kernel calls, {passages} passages, fleet CPU {cpu:.2f} s "
          f"({cpu * ms:.3f} ms a passage, set-up included)")
    print(f"kernel {full * ms:.3f} ms a passage; floor (forces, recursion, two filter passes, no observation) "
          f"{floor * ms:.3f} ms = {floor / full:.2f} of the kernel")
    print(f"{FLEET} bridges on {CORES} cores at {per_bridge:.0f} passages a bridge, every passage at the floor and "
          f"nothing else: {minutes:.1f} min (goal {GOAL_MIN:g} min: "
          f"{'within reach of the kernel' if minutes < GOAL_MIN else 'out of reach of the kernel alone'})")
    print(f"of the floor the modal forces {forces * ms:.3f} ms a passage; the recursion and the filter's two passes "
          f"{(floor - forces) * ms:.3f} ms: {rest:.1f} min with the forces free as well")
    return 0


if __name__ == "__main__":
    sys.exit(main())
