"""What the joints of a viaduct change against one span (issue 25): the numbers of
docs/validation.md, "Viaducts: chains of decks".

1. **Track coupling** (``--track``): the reference deck (23.5 m) with ballasted track Model III
   and 15 m approaches, as one span and as 10 simply supported decks in a row (joints, gap
   0.1 m), ICE2 as moving loads, 140-300 km/h every 5 km/h: per span the largest deck
   deflection and filtered acceleration against the single span's; and the static rail
   bending moment and railpad force under LM71 (α = 1, no Φ) with its axles over a joint of
   the chain, over the abutment of the single span and over its mid-span (the rail's
   moment from its element end forces, the pad force from the pad spring).
2. **Car-body build-up** (``--comfort``): the AVE S-103 as multibody cars on the same deck,
   bare and with Model III, one span against 10 decks: the largest b_v over the speeds and its
   speed, and on the viaduct b_v per span crossed at the governing speed.

    python benchmarks/viaduct_study.py [--track] [--comfort] [--spans 10] [--speeds 140:300:5]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np


def _cases(n: int, track: bool, model: str):
    from railbridge import library
    from railbridge.model.analysis import Analysis
    from railbridge.model.bridge import Bridge, RayleighDamping
    from railbridge.model.case import Case
    from railbridge.model.track import Track

    d = RayleighDamping(0.235, 3.64e-4)
    one = Bridge(spans=(23.5,), E=40e9, I=0.4835, mass=21080.0, damping=d)
    chain = dataclasses.replace(one, spans=(23.5,) * n, joints=(True,) * (n - 1), joint_gap=0.1, support_stiffness=())
    t = Track.from_parameters("III", approach_length=15.0) if track else None
    if model == "multibody":
        train = library.get_train("AVE-S103")
        a = Analysis(integrator="hht-alpha", integrator_parameters={"alpha": -0.05}, dt=0.001, free_vibration=1.0)
    else:
        train = library.get_train("ICE2")
        a = Analysis(integrator="newmark", dt=0.001, free_vibration=1.0)
    return (Case("one span", one, train, a, Case.midspan_outputs(one), train_model=model, track=t),
            Case("viaduct", chain, train, a, Case.midspan_outputs(chain), train_model=model, track=t))


def _rail_at(structure, u, x):
    """Rail bending moment [N m] (sagging positive) and the pad force [N] of the sleeper
    nearest x, from the rail element right of x and the pad spring."""
    from railbridge.fe.elements import beam_stiffness

    xr, d = structure.running_x, structure.running_dofs
    e = int(np.clip(np.searchsorted(xr, x, side="right") - 1, 0, xr.size - 2))
    dofs = [d[e, 0], d[e, 1], d[e + 1, 0], d[e + 1, 1]]
    ue = np.array([u[k] if k >= 0 else 0.0 for k in dofs])
    f = beam_stiffness(structure.track.rail.EI, np.array([xr[e + 1] - xr[e]]))[0] @ ue
    moment = f[1]  # the couple the left node applies to the element: minus the section's sagging moment
    cols = structure.columns
    k = int(np.argmin(np.abs(cols["x"] - x)))
    from railbridge.fe.shape import observation_matrix

    idx, w = observation_matrix(xr, d, np.array([cols["x"][k]]))
    pad = structure.track.support.K_rp * (float((w * u[idx]).sum()) - u[cols["sleeper"][k]])
    return -moment, pad


def _lm71_at(structure, x_mid):
    """Static displacement under LM71's four 250 kN axles centred on x_mid and 80 kN/m (as
    point loads every 0.25 m) over the whole running surface outside the 6.4 m zone."""
    from railbridge.fe.static import static_displacement

    axles = x_mid + np.array([-2.4, -0.8, 0.8, 2.4])
    s = np.arange(float(structure.running_x[0]) + 0.125, float(structure.running_x[-1]), 0.25)
    s = s[(s < x_mid - 3.2) | (s > x_mid + 3.2)]
    pos = np.concatenate([axles, s])
    loads = np.concatenate([np.full(4, 250e3), np.full(s.size, 80e3 * 0.25)])
    return static_displacement(structure, pos, loads)


def track_study(n: int, speeds) -> None:
    from railbridge.fe.structure import build_structure
    from railbridge.solve import prepare
    from railbridge.sweep import sweep

    one, chain = _cases(n, True, "moving-loads")
    for case in (one, chain):
        case = case.with_speeds(speeds)
        res = sweep(case, speeds, prepared=prepare(case))
        rows = list(res.envelope.rows())
        by = {}
        for r in rows:
            p = r["point"]
            d, a = by.get(p, (0.0, 0.0))
            by[p] = (max(d, r["max_displacement_m"]), max(a, r["max_acceleration_ms2"]))
        print(f"{case.title}: " + ", ".join(f"{p} {1e3 * d:.2f} mm {a:.3f} m/s²" for p, (d, a) in by.items()))
    s1 = build_structure(one.bridge, one.track)
    sn = build_structure(chain.bridge, chain.track)
    for label, s, x in (("one span, mid-span", s1, 11.75), ("one span, abutment", s1, 0.0),
                        ("viaduct, joint 5", sn, float(sn.bridge.support_positions[5])),
                        ("viaduct, mid-span 5", sn, float(sn.bridge.span_starts[4]) + 11.75)):
        u = _lm71_at(s, x)
        m, pad = _rail_at(s, u, x)
        print(f"LM71 centred on {label} (x = {x:.2f} m): rail moment {m / 1e3:.2f} kN m, pad force {pad / 1e3:.1f} kN")


def comfort_study(n: int, speeds) -> None:
    from railbridge.solve import prepare
    from railbridge.sweep import sweep

    for track in (False, True):
        one, chain = _cases(n, track, "multibody")
        for case in (one, chain):
            p = prepare(case.with_speeds(speeds))
            res = sweep(p.case, speeds, prepared=p)
            runs = [(r.speed_kmh, r.vehicles.summarize()) for r in res.runs]
            v, best = max(runs, key=lambda t: t[1].max_body_acceleration)
            line = (f"{'Model III' if track else 'bare'}, {case.title}: max b_v {best.max_body_acceleration:.3f} "
                    f"m/s² at {v:g} km/h")
            by = best.body_acceleration_by_span
            if by is not None:
                line += "; per span " + " ".join(f"{v:.2f}" for v in by.max(axis=0))
                line += "; leading car " + " ".join(f"{v:.2f}" for v in by[0])
            print(line)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--track", action="store_true")
    ap.add_argument("--comfort", action="store_true")
    ap.add_argument("--spans", type=int, default=10)
    ap.add_argument("--speeds", default="140:300:5")
    args = ap.parse_args()
    a, b, c = (float(v) for v in args.speeds.split(":"))
    speeds = list(np.round(np.arange(a, b + 1e-9, c), 6))
    if args.track:
        track_study(args.spans, speeds)
    if args.comfort:
        comfort_study(args.spans, speeds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
