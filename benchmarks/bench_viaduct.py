"""Benchmark: viaducts of 1, 5, 20 and 50 spans -- set-up and per-speed time (issue 25).

Chains of simply supported decks (``[bridge] joints = true``, the reference deck of 23.5 m or
the 32 m deck of ``--span``), each in a fresh process:

* bare deck, moving loads (ICE2), the time integration (``fe``) and the modal recursion;
* ballasted track Model III over every joint (15 m approaches), moving loads (ICE2);
* ``--vehicles``: Model III with the AVE S-103 as multibody cars (HHT-alpha, dt = 1 ms).

It prints the DOFs, the half-bandwidth, the set-up time (``prepare``: mesh, assembly, each
deck's model, eigen-analysis, damping) and the time per speed (the best of ``--repeat`` of
one passage at 250 km/h), and the ratio of each to the single span measured in the same run
(the reference): the cost per passage should grow about linearly with the spans (the passage
is longer in time by the train's run over the viaduct, and the model wider by the spans).

    python benchmarks/bench_viaduct.py [--spans 1,5,20,50] [--span 23.5] [--vehicles] [--repeat 2]

The scale goal (issue 25): a 20 x 32 m viaduct, Model III, AVE S-103 multibody, 33 speeds in
minutes on 2 cores -- ``--sweep 20`` runs that sweep through ``railbridge sweep`` with two
workers and prints its wall time.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_CHILD = r"""
import dataclasses, json, sys, time
from railbridge import library
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RayleighDamping
from railbridge.model.case import Case
from railbridge.model.track import Track
from railbridge.solve import prepare

n, span, variant, repeat = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3], int(sys.argv[4])
bridge = Bridge(spans=(span,) * n, E=40e9, I=0.4835 * (span / 23.5) ** 3 if span != 23.5 else 0.4835,
                mass=21080.0, damping=RayleighDamping(0.235, 3.64e-4), joints=(True,) * (n - 1))
track = Track.from_parameters("III", approach_length=15.0) if variant in ("track", "vehicles") else None
if variant == "vehicles":
    train, model = library.get_train("AVE-S103"), "multibody"
    analysis = Analysis(integrator="hht-alpha", integrator_parameters={"alpha": -0.05}, dt=0.001, free_vibration=1.0)
else:
    train, model = library.get_train("ICE2"), "moving-loads"
    analysis = Analysis(integrator="newmark", dt=0.001, free_vibration=1.0,
                        solver="modal" if variant == "modal" else "fe")
outputs = Case.midspan_outputs(bridge)
case = Case("bench", bridge, train, analysis, outputs, train_model=model, track=track)
prepare(case)  # warm: imports, numba caches
t0 = time.perf_counter()
p = prepare(case)
setup = time.perf_counter() - t0
best = float("inf")
for _ in range(repeat):
    t0 = time.perf_counter()
    r = p.method.run(p, 250.0)
    best = min(best, time.perf_counter() - t0)
print(json.dumps({"dofs": p.structure.n_dof, "bw": p.structure.bandwidth, "setup": setup, "run": best,
                  "steps": int(r.n_steps), "blocks": len(p.structure.blocks)}))
"""


def _measure(n: int, span: float, variant: str, repeat: int, cap: float) -> dict | None:
    try:
        out = subprocess.run([sys.executable, "-c", _CHILD, str(n), str(span), variant, str(repeat)],
                             capture_output=True, text=True, timeout=cap)
    except subprocess.TimeoutExpired:
        return None
    if out.returncode:
        print(out.stderr[-2000:], file=sys.stderr)
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


def _sweep(n: int, span: float) -> None:
    """``railbridge sweep`` of n x span, Model III, AVE S-103 multibody, 33 speeds, 2 workers."""
    text = f"""title = "bench {n} x {span} m"
[bridge]
spans = {[span] * n}
joints = true
E = 40e9
I = {0.4835 * (span / 23.5) ** 3}
mass = 21080.0
[bridge.damping]
alpha = 0.235
beta = 3.64e-4
[train]
name = "AVE-S103"
model = "multibody"
[track]
model = "III"
approach_length = 15.0
[analysis]
integrator = "hht-alpha"
alpha = -0.05
dt = 0.001
speeds_kmh = {{ start = 140, stop = 300, step = 5 }}
free_vibration = 1.0
"""
    with tempfile.TemporaryDirectory() as d:
        case = Path(d) / "case.toml"
        case.write_text(text, encoding="utf-8")
        t0 = time.perf_counter()
        rc = subprocess.run(["railbridge", "sweep", str(case), "--out", str(Path(d) / "out"), "--workers", "2",
                             "--no-plots"], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        summary = json.loads((Path(d) / "out" / "summary.json").read_text()) if rc.returncode == 0 else {}
    print(f"\nsweep {n} x {span:g} m, Model III, AVE S-103 multibody, 33 speeds, 2 workers: {wall:.0f} s wall "
          f"(exit {rc.returncode}); compute {summary.get('timing', {}).get('compute_seconds', float('nan')):.0f} s, "
          f"{summary.get('model', {}).get('n_dof', '?')} DOFs")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spans", default="1,5,20,50")
    ap.add_argument("--span", type=float, default=23.5)
    ap.add_argument("--vehicles", action="store_true", help="also Model III with the AVE S-103 as multibody cars")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--cap", type=float, default=900.0, help="seconds per case")
    ap.add_argument("--sweep", type=int, default=0, help="run the 33-speed multibody sweep of this many spans")
    args = ap.parse_args()
    counts = [int(v) for v in args.spans.split(",")]
    variants = ["bare-fe", "modal", "track"] + (["vehicles"] if args.vehicles else [])
    print(f"viaducts of {args.span:g} m decks, one passage at 250 km/h (best of {args.repeat}); ratios to 1 span")
    print(f"{'variant':>9} {'spans':>5} {'DOFs':>7} {'bw':>3} {'blocks':>6} {'set-up s':>9} {'x1':>6} "
          f"{'passage s':>10} {'x1':>6} {'steps':>6} {'us/step/DOF':>12}")
    for variant in variants:
        ref = None
        for n in counts:
            m = _measure(n, args.span, {"bare-fe": "bare"}.get(variant, variant), args.repeat, args.cap)
            if m is None:
                print(f"{variant:>9} {n:>5}  did not finish within {args.cap:g} s")
                continue
            ref = ref or m
            print(f"{variant:>9} {n:>5} {m['dofs']:>7} {m['bw']:>3} {m['blocks']:>6} {m['setup']:>9.2f} "
                  f"{m['setup'] / ref['setup']:>6.1f} {m['run']:>10.3f} {m['run'] / ref['run']:>6.1f} {m['steps']:>6} "
                  f"{1e6 * m['run'] / m['steps'] / m['dofs']:>12.4f}")
    if args.sweep:
        _sweep(args.sweep, 32.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
