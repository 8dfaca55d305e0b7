"""The deck twist check of EN 1990 A2.4.4.2.2 on a deck with torsion.

The clause limits the twist ``t`` of a track of gauge s = 1.435 m over a length of 3 m
(:func:`railbridge.fe.torsion.twist_windows`: the change of cant ``s (phi(a + 3) - phi(a))``)
by the line speed V: 4.5 mm for V <= 120 km/h, 3.0 mm for 120 < V <= 200 km/h, 1.5 mm above
(:func:`~railbridge.checks.eurocode.twist_limit`; eurocode.md), under the characteristic LM71
(x Φ x α) and, where a dynamic analysis is required, the HSLM and real trains, on the approach,
across the bridge and on the departure (the windows that overlap a deck end are included; the
embankments do not twist).  What this check does not include is printed with its row: SW/0
and SW/2, centrifugal effects, the track's own twist (the total ``t_T`` of 7.5 mm), and the
loading of more than one track at a time (each line is loaded alone: on the rigid
cross-section the twist of tracks loaded together is the sum of each one's, of opposite sign
for lines on opposite sides of the axis, so one track loaded is the most unfavourable for
lines on opposite sides).
"""

from __future__ import annotations

import numpy as np

from ..model.train import LoadModel71
from .eurocode import twist_limit
from .rows import CheckResult, check_row, governing_text

__all__ = ["lm71_twist", "twist_check", "dynamic_twist"]

#: Step of the LM71 placements along the deck [m] (fine against the 1.6 m axle spacing).
_GRID = 0.02


def lm71_twist(structure, ys) -> tuple[float, float, float]:
    """The largest |twist| over 3 m [m] of the characteristic LM71 on one line at a time at
    the lateral positions ``ys`` [m] (static, α = Φ = 1): ``(twist, window start [m], y [m])``."""
    from ..fe.static import lm71_effect
    from ..fe.torsion import torsion_plan

    L = float(structure.mesh.x[-1])
    plan = torsion_plan(structure, [])
    grid = np.linspace(0.0, L, int(round(L / _GRID)) + 1)
    lm71 = LoadModel71()
    best = (0.0, float("nan"), float("nan"))
    for y in ys:
        if y == 0.0:
            continue  # a line on the axis does not twist the deck
        eta = plan.static_terms(grid[:, None], np.array([1.0]), np.array([y]))[:, plan.n_sec:]
        for j in range(eta.shape[1]):
            for sign in (1.0, -1.0):
                t = float(lm71_effect(grid, sign * eta[:, j], lm71)[0].max())
                if t > best[0]:
                    best = (t, float(plan.windows[j]), float(y))
    return best


def twist_check(structure, line_speed_kmh: float, Phi: float, alpha: float, ys, dynamic=None,
                phi_name: str = "Φ") -> CheckResult:
    """The A2.4.4.2.2 row: the larger of α Φ x the LM71 twist (:func:`lm71_twist`, each line of
    ``ys`` [m] alone) and the largest twist of the design trains' runs ``dynamic``
    (``(twist [m], governing text)`` or None without a dynamic analysis), against the limit at
    the line speed."""
    static, a, y = lm71_twist(structure, ys)
    value = alpha * Phi * static
    governing = f"LM71 x α = {alpha:.2f} x {phi_name} = {Phi:.3f} on the line at y = {y:g} m, window from {a:.2f} m"
    if dynamic is not None and dynamic[0] > value:
        value, governing = dynamic
    limit = twist_limit(line_speed_kmh)
    note = (f"gauge 1.435 m over 3 m; limit for V = {line_speed_kmh:g} km/h; each line loaded alone; not included: "
            "SW/0 and SW/2, centrifugal effects, the track's own twist (total t_T = 7.5 mm not checked)"
            + ("" if dynamic is None else f"; the design trains' largest twist {dynamic[0] * 1e3:.3f} mm "
                                           f"({dynamic[1]})"))
    return check_row("twist", "EN 1990 A2.4.4.2.2", "deck twist over 3 m", value, limit, "m", governing, note)


def dynamic_twist(runs) -> tuple[float, str] | None:
    """``(twist [m], governing text)`` of the design trains' runs (their ``max_twist_m``), None
    when none recorded a twist."""
    have = [r for r in runs if r.get("max_twist_m") is not None]
    if not have:
        return None
    r = max(have, key=lambda r: r["max_twist_m"])
    return float(r["max_twist_m"]), governing_text(f"{r['train']} ({r['mass']} mass)", r.get("speed_max_twist_kmh"))
