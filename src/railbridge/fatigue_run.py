"""Fatigue from real passages: ``railbridge fatigue``.

Every train of the traffic mix (``[[fatigue.traffic]]``) runs once over the bridge at its
speed, with the case's bridge, track, train model and analysis (:func:`railbridge.solve.run`;
its bending moments and shears, :mod:`railbridge.fe.section_forces`).  At each detail
(``[[fatigue.detail]]``) the stress history is the moment (or shear) history times the
detail's stress per unit, its rainflow cycles (:mod:`railbridge.fatigue`) give the damage of
one passage on the detail's S-N curve, and the passages per day over the design life the
damage ``D_d`` and the damage-equivalent stress range at 2e6 cycles.

For comparison, each passage's **static** stress history on the same time grid (the axle
loads moved over the detail's influence line, :func:`railbridge.fe.section_forces.static_influence`)
gives the damage of the quasi-static passage and, multiplied by the dynamic factor for fatigue
of EN 1991-2 Annex D, eq. (D.1), ``1 + 1/2 (phi' + 1/2 phi'')``
(:func:`railbridge.checks.fatigue.fatigue_dynamic_factor`), the damage the code's method
gives; ``phi_fat_dyn = (D_dyn / D_static)^(1/m1)`` is the dynamic factor the passages
themselves show, in the same damage-equivalent sense.

One executor task per traffic train (:mod:`railbridge.executors`); the results do not
depend on where a task ran.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import CaseError
from .model.analysis import OutputPoint
from .model.case import Case
from .model.fatigue import FatigueSettings

__all__ = ["FatigueResult", "fatigue_scope", "traffic_case", "traffic_passage", "static_history", "fatigue_assessment",
           "ROW_COLUMNS"]

log = logging.getLogger(__name__)

#: Columns of fatigue.csv (one row per detail x traffic train, then one per detail for the
#: whole mix, train = "all").
ROW_COLUMNS = ("detail", "x_m", "effect", "train", "speed_kmh", "per_day", "cycles", "max_range_MPa",
               "max_static_range_MPa", "range_ratio", "damage_per_passage", "damage_per_passage_static", "phi_prime", "phi_second", "phi_fat_EN",
               "damage_per_passage_EN", "phi_fat_dyn", "life_damage", "life_damage_static", "life_damage_EN",
               "share", "equivalent_range_MPa")


def fatigue_scope(case: Case) -> None:
    """Refuse, before anything runs, a case ``railbridge fatigue`` cannot assess.

    Raises
    ------
    CaseError
        No ``[fatigue]`` table, no bending moments (``internal_forces = false``), a
        single-mode solver (peak values only) or an accelerating train.
    """
    _settings(case)
    a = case.analysis
    if not a.internal_forces:
        raise CaseError("fatigue needs the bending moment and shear histories: remove internal_forces = false",
                        key="analysis.internal_forces")
    from .solvers import SOLVERS

    if not SOLVERS[a.resolved_solver].histories:
        raise CaseError(f"solver = {a.resolved_solver!r} gives peak values, no histories to count cycles in: use "
                        "solver = \"modal\" (moving loads on the bare deck) or \"fe\"", key="analysis.solver")
    if a.train_acceleration != 0.0:
        raise CaseError("the traffic runs at constant speed (its [[fatigue.traffic]] speed_kmh): remove "
                        "train_acceleration for the fatigue assessment", key="analysis.train_acceleration")


def _settings(case: Case) -> FatigueSettings:
    """``case.fatigue``; CaseError when the case has no ``[fatigue]`` table."""
    if case.fatigue is None:
        raise CaseError("the case has no [fatigue] table (details, S-N curves, traffic); see the README, Fatigue",
                        key="fatigue")
    return case.fatigue


def traffic_case(case: Case, index: int) -> Case:
    """The case one traffic train runs in: the case's bridge, track, train model and analysis,
    the traffic train at its speed, and the details' sections as the output points."""
    settings = _settings(case)
    entry = settings.traffic[index]
    outputs = tuple(OutputPoint(d.name, d.x, "deck") for d in settings.details)
    analysis = dataclasses.replace(case.analysis, speeds_kmh=(float(entry.speed_kmh),), internal_forces=True)
    train = entry.train
    return dataclasses.replace(case, train=train, analysis=analysis, outputs=outputs, design=None,
                               fatigue=None, uncertainty=None)


def static_history(prepared, result) -> np.ndarray:
    """The quasi-static section forces of ``result``'s passage on its time grid: float64
    (n_steps + 1, 2, n_points) -- moment [N m] (row 0) and shear [N] (row 1) at each output
    point, with the static axle loads at the positions they have at each step (constant speed)."""
    from .fe.section_forces import deck_sections, static_influence
    from .passage import passage

    case = prepared.case
    q = passage(case, result.speed_kmh)
    n = result.t.size
    sec = deck_sections(prepared.structure, np.asarray(result.x, dtype=float))
    out = np.zeros((n, 2 * sec.n))
    for x0, load in zip(q.pos0, q.loads):
        out += load * static_influence(sec, float(x0), q.speed * case.analysis.resolved_dt, n)
    return out.reshape(n, 2, sec.n)


def traffic_passage(case: Case, index: int) -> list[dict]:
    """One traffic train's passage and its fatigue at every detail (the task an executor
    runs): a dict per detail with the damage of the dynamic, the static and the code-factored
    static passage, the cycles (``ranges`` [Pa], ``counts``) and the dynamic factors."""
    from .checks.eurocode import determinant_length
    from .passage import speed_ms
    from .checks.fatigue import fatigue_dynamic_factor
    from .fatigue import passage_damage
    from .solve import prepare, run

    settings = _settings(case)
    entry = settings.traffic[index]
    tc = traffic_case(case, index)
    t0 = time.perf_counter()
    p = prepare(tc)
    if p.sections is None:  # pragma: no cover - fatigue_scope and traffic_case exclude it
        raise CaseError("no bending moments for this case", key="analysis.internal_forces")
    r = run(tc, entry.speed_kmh, p)
    forces = r.forces
    if forces is None:  # pragma: no cover - prepared with sections, the run has them
        raise CaseError("no bending moments for this case", key="analysis.internal_forces")
    static = static_history(p, r)
    spans = case.bridge.spans
    L_phi = determinant_length(spans if len(spans) > 1 else spans[0], len(spans) > 1)
    n0 = float(p.structure.frequencies[0])
    phi_fat, p1, p2 = fatigue_dynamic_factor(speed_ms(entry.speed_kmh), L_phi, n0)
    rows: list[dict[str, Any]] = []
    for k, d in enumerate(settings.details):
        which = 0 if d.effect == "moment" else 1
        dyn = (forces.moment if which == 0 else forces.shear)[:, k] * d.stress_per_unit
        sta = static[:, which, k] * d.stress_per_unit
        gamma = settings.gamma_Ff * d.gamma_Mf
        D, ranges, counts = passage_damage(d.curve, dyn, gamma)
        D_s, _, _ = passage_damage(d.curve, sta, gamma)
        D_en, _, _ = passage_damage(d.curve, phi_fat * sta, gamma)
        m = d.curve.slope_at_reference
        rows.append({
            "detail": d.name, "x_m": d.x, "effect": d.effect, "train": entry.train.name, "given_as": entry.given_as,
            "speed_kmh": float(entry.speed_kmh), "per_day": float(entry.per_day), "cycles": float(np.sum(counts)),
            "max_range_MPa": float(ranges.max() / 1e6) if ranges.size else 0.0,
            "damage_per_passage": D, "damage_per_passage_static": D_s, "phi_prime": p1, "phi_second": p2,
            "phi_fat_EN": phi_fat, "damage_per_passage_EN": D_en,
            "phi_fat_dyn": (D / D_s) ** (1.0 / m) if D_s > 0 else math.nan,
            "L_phi_m": L_phi, "n0_hz": n0, "ranges_Pa": ranges, "counts": counts,
            "max_static_range_MPa": float(np.ptp(sta) / 1e6),
        })
        rows[-1]["range_ratio"] = rows[-1]["max_range_MPa"] / rows[-1]["max_static_range_MPa"] \
            if rows[-1]["max_static_range_MPa"] > 0 else math.nan
    log.info("fatigue: %s at %g km/h in %.2f s", entry.train.name, entry.speed_kmh, time.perf_counter() - t0)
    return rows


@dataclass(frozen=True)
class FatigueResult:
    """The fatigue assessment of a case.

    Attributes
    ----------
    rows : tuple of dict
        One per detail x traffic train (:data:`ROW_COLUMNS` and the cycles), then one per
        detail for the whole mix (``train = "all"``).
    checks : tuple of CheckResult
        Per detail, the damage over the design life against 1
        (:func:`railbridge.checks.fatigue.fatigue_damage_check`).
    settings : FatigueSettings
    seconds : float
        Wall time [s].
    """

    rows: tuple[dict, ...]
    checks: tuple
    settings: FatigueSettings
    seconds: float

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def totals(self) -> list[dict]:
        return [r for r in self.rows if r["train"] == "all"]


def fatigue_assessment(case: Case, *, executor=None, on_train=None) -> FatigueResult:
    """The fatigue assessment of ``case`` (its ``[fatigue]`` table).

    Parameters
    ----------
    case : Case
    executor : optional
        :mod:`railbridge.executors` executor for the traffic trains (default: this process).
    on_train : callable, optional
        Called with each traffic train's rows as they finish.

    Raises
    ------
    CaseError
        :func:`fatigue_scope`.
    """
    from .checks.fatigue import fatigue_damage_check
    from .executors import SerialExecutor
    from .fatigue import equivalent_range

    fatigue_scope(case)
    t0 = time.perf_counter()
    settings = _settings(case)
    executor = executor or SerialExecutor()
    by_train: dict[int, list[dict]] = {}
    for i, result in executor.map_unordered(traffic_passage, [(case, j) for j in range(len(settings.traffic))]):
        if isinstance(result, BaseException):
            raise result
        by_train[i] = result
        if on_train is not None:
            on_train(result)
    days = settings.life_days
    rows, totals, checks = [], [], []
    for k, d in enumerate(settings.details):
        mine = [by_train[j][k] for j in range(len(settings.traffic))]
        for r in mine:
            r["life_damage"] = r["damage_per_passage"] * r["per_day"] * days
            r["life_damage_static"] = r["damage_per_passage_static"] * r["per_day"] * days
            r["life_damage_EN"] = r["damage_per_passage_EN"] * r["per_day"] * days
        D = sum(r["life_damage"] for r in mine)
        gamma = settings.gamma_Ff * d.gamma_Mf
        for r in mine:
            r["share"] = r["life_damage"] / D if D > 0 else 0.0
            r["equivalent_range_MPa"] = equivalent_range(d.curve, r["life_damage"], gamma) / 1e6
        rows += mine
        D_s = sum(r["life_damage_static"] for r in mine)
        D_en = sum(r["life_damage_EN"] for r in mine)
        m = d.curve.slope_at_reference
        total = {
            "detail": d.name, "x_m": d.x, "effect": d.effect, "train": "all", "speed_kmh": math.nan,
            "per_day": sum(r["per_day"] for r in mine), "cycles": sum(r["cycles"] * r["per_day"] for r in mine) * days,
            "max_range_MPa": max(r["max_range_MPa"] for r in mine),
            "max_static_range_MPa": max(r["max_static_range_MPa"] for r in mine), "range_ratio": math.nan,
            "damage_per_passage": math.nan,
            "damage_per_passage_static": math.nan, "phi_prime": math.nan, "phi_second": math.nan,
            "phi_fat_EN": math.nan, "damage_per_passage_EN": math.nan,
            "phi_fat_dyn": (D / D_s) ** (1.0 / m) if D_s > 0 else math.nan,
            "life_damage": D, "life_damage_static": D_s, "life_damage_EN": D_en, "share": 1.0,
            "equivalent_range_MPa": equivalent_range(d.curve, D, gamma) / 1e6,
        }
        totals.append(total)
        worst = max(mine, key=lambda r: r["life_damage"])
        where = f"{d.name} (x = {d.x:g} m, {d.effect})"
        note = (f"{d.curve.describe()}; EN 1991-2 Annex D method (static passages x (1 + 1/2 (phi' + 1/2 phi''))): "
                f"D = {D_en:.4g}; observed damage-equivalent dynamic factor {total['phi_fat_dyn']:.4g}")
        checks.append(fatigue_damage_check(
            D, detail=where, years=settings.design_life_years, equivalent_range_mpa=total["equivalent_range_MPa"],
            category_mpa=d.curve.reference_range / 1e6, gamma_Ff=settings.gamma_Ff, gamma_Mf=d.gamma_Mf,
            governing_train=f"{worst['train']} at {worst['speed_kmh']:g} km/h" if D > 0 else "", note=note))
    return FatigueResult(tuple(rows + totals), tuple(checks), settings, time.perf_counter() - t0)
