"""The HSLM envelope of EN 1991-2 6.4.6: the ten HSLM-A trains as moving loads on a 20 m
simply supported prestressed-concrete span, 140-420 km/h every 5 km/h with every envelope
peak refined to 0.5 km/h, as `railbridge check` runs it (goal: under 5 s).

The reference measured in the same run is the same sweeps one speed at a time (lockstep
batch width 1), to show what integrating 16 speeds in SIMD lanes gains.
Run: ``python benchmarks/bench_hslm.py``.
"""

from __future__ import annotations

import time

from railbridge.checks.design import design_check
from railbridge.integrate import _common  # the driver reads its own BATCH_WIDTH per call: patched there
from railbridge.io.case_file import parse_case

CASE = {
    "title": "20 m prestressed-concrete span, HSLM-A1..A10",
    "bridge": {"spans": [20.0], "E": 36e9, "I": 0.30, "mass": 15000.0, "bridge_type": "prestressed-concrete"},
    "train": {"name": "HSLM-A1"},
    "design": {"line_speed_kmh": 350.0, "trains": ["HSLM"], "start_speed_kmh": 140.0, "step_kmh": 5.0,
               "refine_kmh": 0.5},
    "analysis": {"integrator": "newmark", "dt": 0.001, "speeds_kmh": [140.0], "free_vibration": 1.0},
    "output": [{"name": "midspan", "x": 10.0}],
}


def _timed(case):
    t0 = time.perf_counter()
    r = design_check(case)
    return time.perf_counter() - t0, r


def main():
    case = parse_case(CASE)
    design_check(case)  # compile / load the cached kernels
    seconds, r = min((_timed(case) for _ in range(3)), key=lambda x: x[0])
    n = sum(x["n_speeds"] for x in r["runs"])
    print(f"bridge f1 = {r['bridge']['f1_hz']:.3f} Hz, L = 20 m; 10 HSLM-A trains, {r['speeds']['start_kmh']:g}-"
          f"{r['speeds']['stop_kmh']:g} km/h, {n} runs in all (refinement included)")
    print(f"HSLM envelope: {seconds:.2f} s wall (goal < 5 s)")
    width = _common.BATCH_WIDTH
    _common.BATCH_WIDTH = 1
    try:
        single, _ = _timed(case)
    finally:
        _common.BATCH_WIDTH = width
    print(f"same, one speed at a time: {single:.2f} s; lockstep lanes gain {single / seconds:.1f}x")
    acc = next(c for c in r["checks"] if c["clause"] == "EN 1990 A2.4.4.2.1")
    print(f"peak deck acceleration {acc['value']:.2f} m/s² ({acc['governing']})")


if __name__ == "__main__":
    main()
