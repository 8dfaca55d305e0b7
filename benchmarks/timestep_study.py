"""Time-step convergence of the deck acceleration: the FE time integration (Newmark average
acceleration) and the exact modal recursion at dt = 2 ... 0.125 ms, each against itself at
dt = 1/16 ms.

For each deck the largest filtered deck acceleration (mid-spans and the eighth points of
every span) over a speed range around its worst resonance, 1 km/h apart, is compared; the
study prints each step's number of steps per period of the EN 1990 A2 cut-off and its error,
and the step the automatic rule (``[analysis] dt = "auto"``,
:func:`railbridge.model.time_step.auto_time_step`) takes for each method.

Usage::

    python benchmarks/timestep_study.py [--quick]
"""

from __future__ import annotations

import argparse

import numpy as np

from railbridge import library
from railbridge.model.analysis import Analysis, OutputPoint
from railbridge.model.bridge import Bridge, RatioDamping
from railbridge.model.case import Case
from railbridge.solve import maxima, prepare

#: (name, span [m], EI [N m^2], mass [kg/m], damping ratio, train, speeds [km/h])
DECKS = [
    # the reference study's viaduct (f1 = 2.72 Hz)
    ("reference viaduct 23.5 m", [23.5], 40e9 * 0.4835, 21080.0, 0.0105, "ICE2", (250.0, 270.0, 1.0)),
    # a 38 m steel-composite deck, f1 = 3.73 Hz (the ICE2 resonance at 355 km/h), EN 1991-2
    # Table 6.6 damping 0.5 %
    ("steel-composite 38 m", [38.0], 1.29e11, 11000.0, 0.005, "ICE2", (345.0, 365.0, 1.0)),
    # a 15 m prestressed-concrete span, f1 = 5.4 Hz, HSLM-A1
    ("prestressed 15 m", [15.0], 36e9 * 0.25, 15000.0, 0.0135, "HSLM-A1", (290.0, 330.0, 1.0)),
    # a stiff 10 m span, f1 = 10.2 Hz
    ("stiff 10 m", [10.0], 36e9 * 0.12, 12000.0, 0.0175, "HSLM-A4", (360.0, 420.0, 2.0)),
    # a continuous 20 + 25 + 20 m deck
    ("continuous 20+25+20 m", [20.0, 25.0, 20.0], 40e9 * 0.6, 20000.0, 0.015, "ICE2", (240.0, 300.0, 2.0)),
]
STEPS = (2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4)


def case_of(spans, EI, mass, zeta, train, speeds, dt, solver) -> Case:
    bridge = Bridge(spans=tuple(spans), E=EI, I=1.0, mass=mass, damping=RatioDamping(zeta, None))
    edges = bridge.support_positions
    # the eighth points of every span (the deck acceleration may peak off mid-span)
    xs = [float(edges[j] + L * k / 8) for j, L in enumerate(bridge.spans) for k in range(1, 8)]
    outs = tuple(OutputPoint(f"x{x:.3f}", x) for x in xs)
    v = np.arange(speeds[0], speeds[1] + 1e-9, speeds[2])
    analysis = Analysis("newmark", {}, dt, tuple(v), 0.5, None, solver, internal_forces=False)
    return Case("dt study", bridge, library.get_train(train), analysis, outs)


def peak(case) -> float:
    p = prepare(case, force=True)  # maxima only: no histories are held
    return max(r["max_acceleration_ms2"] for m in maxima(case, case.analysis.speeds_kmh, p) for r in m.rows)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="two decks only")
    args = ap.parse_args()
    from railbridge.model.time_step import FE_STEPS_PER_CUTOFF, MODAL_STEPS_PER_CUTOFF, auto_time_step

    decks = DECKS[:2] if args.quick else DECKS
    for name, spans, EI, mass, zeta, train, speeds in decks:
        cutoff = prepare(case_of(spans, EI, mass, zeta, train, speeds, 1e-3, "modal")).structure.cutoff_hz
        print(f"{name}, {train}, cut-off {cutoff:.1f} Hz; auto dt: fe {1e3 * auto_time_step(cutoff):g} ms, "
              f"modal {1e3 * auto_time_step(cutoff, MODAL_STEPS_PER_CUTOFF):g} ms", flush=True)
        print(f"  {'dt [ms]':>8} {'steps/period':>13} {'fe error':>10} {'modal error':>12}")
        ref = {m: peak(case_of(spans, EI, mass, zeta, train, speeds, 6.25e-5, m)) for m in ("fe", "modal")}
        for dt in STEPS:
            err = {m: peak(case_of(spans, EI, mass, zeta, train, speeds, dt, m)) / ref[m] - 1 for m in ("fe", "modal")}
            print(f"  {1e3 * dt:8g} {1 / (dt * cutoff):13.1f} {100 * err['fe']:+9.3f}% {100 * err['modal']:+11.3f}%",
                  flush=True)
        print(f"  fe converged {ref['fe']:.4f} m/s^2, modal {ref['modal']:.4f} m/s^2 "
              f"({100 * (ref['modal'] / ref['fe'] - 1):+.3f} %: the modes kept); auto steps "
              f"{FE_STEPS_PER_CUTOFF} (fe) and {MODAL_STEPS_PER_CUTOFF} (modal) a cut-off period", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
