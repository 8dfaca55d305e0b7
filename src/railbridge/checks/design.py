"""The dynamic design check of a bridge: EN 1991-2 6.4.4 / 6.4.6 and EN 1990 A2.4.4.

:func:`design_check` takes a case with a ``[design]`` table (:class:`DesignSettings`) and

1. decides whether a dynamic analysis is required (EN 1991-2 6.4.4, Figure 6.9, as far as a
   plane model and eurocode.md allow: :func:`~railbridge.checks.eurocode.dynamic_analysis_required`);
2. fixes the basis of the check (:mod:`railbridge.checks.basis`): Φ2 or Φ3
   (``dynamic_factor``, default Φ3, EN 1991-2 6.4.5.2(3)) for the determinant length, α,
   SW/0 on continuous decks, the span arrangement of Figure A2.3 (``successive_spans``);
3. does the static part over every span (:func:`~railbridge.checks.deck_rows.static_rows`):
   L/600 under α × (LM71 "+" SW/0) × Φ (EN 1990 A2.4.4.2.3) and the passenger comfort by
   the deflection under LM71 × Φ, α = 1 (A2.4.4.3.2, Figure A2.3);
4. when required (or asked for), runs every train -- ``"HSLM"``: the ten HSLM-A trains, or
   HSLM-B on a simply supported span below 7 m (:mod:`railbridge.checks.hslm_b`) -- and the
   real trains listed, from the start speed to 1.2 x the line speed, the envelope peaks
   refined, with the damping of the case (EN 1991-2 Table 6.6 from the bridge type when not
   given) plus Δζ (eq. 6.13) for moving loads when allowed, for the nominal mass and the
   lower and upper estimates when given;
5. checks the peak deck acceleration (A2.4.4.2.1, filtered to the cut-off, over every deck
   node), the dynamic factor against Φ × α × (LM71 "+" SW/0) (6.4.6.5) on the deflection at
   every deck output and on the moments and shears over the deck grid
   (:mod:`railbridge.checks.deck_rows`), the car-body acceleration of multibody trains, the
   deck twist of A2.4.4.2.2 on a deck with torsion (:mod:`railbridge.checks.twist`; Figure
   6.9's torsion test n_T > 1.2 n0 in step 1), and says what is not checked: the deck twist
   on a plane model (it has no twist) and, for
   sprung-mass trains, the car-body acceleration of A2.4.4.3 (the per-axle model has no car
   body).

Every row has a stable id (:data:`~railbridge.checks.rows.CHECK_IDS`); the result lists the
basis of the check (``"basis"``) beside the rows.

The solution method of each design train (:func:`design_solver`): the case's ``[analysis]
solver`` when the case file sets one (``solver = "fe"`` forces the time integration);
when it does not (``"auto"``), the first exact method of the registry that covers the train
(:func:`railbridge.solvers.resolve`: the modal recursion for moving loads on the bare deck,
else the finite-element time integration).  Every method gives its maxima through the same
contract (:meth:`~railbridge.solvers.base.Solver.maxima`).  Each run says which
(``"solver"``), and so does the result (``"solver"``: one line for all trains).

The result is a JSON-ready dict (its structure: :mod:`railbridge.report.check_html`).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import logging
import math
from pathlib import Path

import numpy as np


from .. import __version__
from ..errors import CaseError
from ..executors import SerialExecutor
from ..fe.structure import build_structure, modal_damping_ratios
from ..model.bridge import RatioDamping
from ..model.case import Case
from ..model.design import DesignSettings
from ..model.eurocode import ACCELERATION_LIMIT_BALLASTED, ACCELERATION_LIMIT_DIRECT_FASTENING
from ..model.train import Train
from ..model.train_models import design_model, train_model
from .. import resource_guards
from ..model.analysis import OutputPoint
from ..model.limits import force_requested
from ..solve import maxima, no_internal_forces, prepare
from ..solvers import get_solver, resolve
from ..solvers.base import output_observation
from ..sweep import refine_peaks
from .basis import basis_items, check_basis
from .comfort import span_factor
from .rows import not_checked
from .deck_rows import (
    deflection_factor_row,
    force_rows,
    static_rows,
    static_train_deflection,
    train_influence_line,
    train_summary,
)
from .eurocode import (
    acceleration_check,
    car_body_comfort_not_assessed,
    comfort_check,
    delta_zeta,
    dynamic_analysis_required,
    twist_not_checked,
)
from .load_models import point_deflections
from .trains import HSLM, design_trains
from .viaduct import chain_decision, deck_end_rows, span_bases

__all__ = ["design_check", "design_trains", "static_train_deflection", "train_influence_line", "design_solver", "HSLM"]

#: How the HSLM-B table is used (:mod:`railbridge.checks.hslm_b`), for the basis of the check.
HSLM_B_USE = ("the span's (N, d) at a tabulated span, both neighbours' between two (the worse governs), the nearest "
              "beyond the table")

log = logging.getLogger(__name__)

#: Name of the row that stands for the whole deck grid (:func:`deck_grid`) in a train's rows.
GRID_POINT = "deck (every node)"


def _variant(case: Case, train: Train, mass: float, settings: DesignSettings, line: str | None = None) -> Case:
    # each design train in the case's vehicle model where it has the data, else as the
    # model's fallback (multibody -> sprung masses -> moving loads)
    model = design_model(train, case.train_model)
    bridge = dataclasses.replace(case.bridge, mass=mass)
    if settings.interaction_damping and not train_model(model).vehicles:
        d = bridge.damping
        if not isinstance(d, RatioDamping):
            raise CaseError(
                "interaction_damping adds EN 1991-2 eq. (6.13)'s Δζ to a damping ratio: give the damping as "
                "[bridge.damping] ratio = ... or by bridge.bridge_type, not as Rayleigh alpha and beta",
                key="design.interaction_damping",
            )
        dz = delta_zeta(max(case.bridge.spans))
        bridge = dataclasses.replace(bridge, damping=dataclasses.replace(
            d, ratio=d.ratio + dz, source=f"{d.source} + Δζ = {100 * dz:.3f} % (EN 1991-2 eq. 6.13)"))
        if bridge.deck_damping:  # a chain of decks: each deck's ratio, Δζ of its own span
            bridge = dataclasses.replace(bridge, deck_damping=tuple(_with_delta_zeta(bridge, k) for k in
                                                                    range(len(bridge.decks))))
    # a case with lines: the design train runs on ``line`` (one track loaded at a time,
    # :func:`loaded_lines`) in the direction of the case's (first) train
    runs = (tuple(dataclasses.replace(r, train=train) for r in case.runs[:1]) if line is None else
            (dataclasses.replace(case.train_runs[0], train=train, line=line, delay_s=0.0, meet_at_m=None),))
    variant = dataclasses.replace(case, bridge=bridge, train=train, train_model=model,
                                  runs=runs).with_speeds(settings.speeds_kmh())
    solver = design_solver(variant)
    return dataclasses.replace(variant, analysis=dataclasses.replace(variant.analysis, solver=solver))


def _with_delta_zeta(bridge, deck: int):
    """Deck ``deck``'s damping ratio with Δζ (EN 1991-2 eq. 6.13) of its own longest span."""
    d = bridge.deck_damping[deck]
    if not isinstance(d, RatioDamping):
        raise CaseError("interaction_damping adds Δζ to a damping ratio: give each deck's damping as a ratio",
                        key="design.interaction_damping")
    a, b = bridge.decks[deck]
    dz = delta_zeta(max(bridge.spans[a:b]))
    return dataclasses.replace(d, ratio=d.ratio + dz, source=f"{d.source} + Δζ = {100 * dz:.3f} % (EN 1991-2 eq. 6.13)")


def loaded_lines(case: Case) -> list:
    """The lines the check loads, one track at a time (:class:`~railbridge.model.lines.Line`;
    ``[design] tracks_loaded``, else every line of the case); ``[None]`` for a case without
    ``[[lines]]`` (its one running surface)."""
    if not case.lines:
        return [None]
    names = case.design.tracks_loaded if case.design is not None else None
    return [ln for ln in case.lines if names is None or ln.name in names]


def design_solver(case: Case) -> str:
    """The solver the design check runs ``case`` (one design train) with: the case's own
    ``analysis.solver`` when the file sets one, else (``"auto"``) the first exact method that
    covers the case (:func:`railbridge.solvers.resolve`)."""
    return resolve(case, purpose="check")


def _solver_summary(runs: list[dict]) -> str:
    """One line for every train's method: ``"modal (...) for HSLM-A1, ...; fe (...) for ..."``."""
    if not runs:
        return "none (no dynamic analysis run)"
    groups: dict[str, list[str]] = {}
    for r in runs:
        names = groups.setdefault(r["solver"], [])
        if r["train"] not in names:
            names.append(r["train"])
    return "; ".join(f"{k} for {', '.join(v)}" for k, v in groups.items())


def deck_grid(structure, taken=()) -> dict[str, float]:
    """Output points at every deck node but those on rigid supports (no vertical motion) and
    those at an x in ``taken``, named ``"deck x = 5.875 m"``: the deck acceleration of
    EN 1990 A2.4.4.2.1 is the largest anywhere on the deck, and off mid-span it may govern
    (on the reference viaduct the ICE2 at 145 km/h gives 42 % more at L/8-L/3 than at
    mid-span; docs/validation.md)."""
    mesh = structure.mesh
    if mesh.joints.size:  # a chain of decks: every bearing with a fixed w; at a joint two nodes
        rigid = {int(i) for i in np.flatnonzero(structure.deck_dofs[:, 0] < 0)}
    else:
        rigid = {int(n) for n, k in zip(mesh.support_nodes, structure.bridge.support_stiffness) if k is None}
    out = {}
    for i, x in enumerate(mesh.x):
        if i in rigid or any(abs(x - t) < 1e-6 for t in taken):
            continue
        left = mesh.joints.size and i + 1 < mesh.x.size and mesh.joints[i] and mesh.x[i + 1] == x
        out[f"deck x = {x:.3f} m" + (" (left)" if left else "")] = float(x)
    return out


def _with_deck_grid(case: Case, prepared):
    """``case`` and ``prepared`` with :func:`deck_grid` outputs added after the case's own
    (the case as prepared: with its time step when the method chose it).  On a deck with
    torsion and lines the grid is repeated under every line (at its ``y``): EN 1990
    A2.4.4.2.1 takes the deck acceleration along each track, which the twist adds to."""
    case = prepared.case
    ys = sorted({ln.y for ln in case.lines}) if prepared.structure.has_torsion and case.lines else [0.0]
    grid: dict[str, tuple[float, float]] = {}
    for y in ys:
        taken = [o.x for o in case.outputs if o.layer == "deck" and (len(ys) == 1 or o.y == y)]
        grid.update({(n if len(ys) == 1 and y == 0.0 else f"{n}, y = {y:g} m"): (x, y)
                     for n, x in deck_grid(prepared.structure, taken).items()})
    case = dataclasses.replace(case, outputs=case.outputs + tuple(
        OutputPoint(n, x, "deck", "left" if "(left)" in n else None, y=y) for n, (x, y) in grid.items()))
    resource_guards.check_resources(case, force=force_requested(None))  # the histories grow with the points
    obs = output_observation(prepared.structure, case.outputs)
    return case, dataclasses.replace(prepared, case=case, observation=obs), grid


def _grid_row(rows: list[dict]) -> dict:
    """The row standing for the deck grid in a train's rows: the node of the largest
    acceleration (the first of equal ones), named :data:`GRID_POINT`, with the node in
    ``"node"`` and ``max_displacement_m`` 0 so that the refinement does not bisect the
    deflection twice (deflections are taken at the case's points)."""
    top = max(rows, key=lambda r: r["max_acceleration_ms2"])
    return {**top, "point": GRID_POINT, "node": top["point"], "max_displacement_m": 0.0}


def _train_setup(case: Case, structure):
    """``(case, prepared, grid)`` of one train of the check: the method's set-up (with its
    guards and refusals) and the deck grid added to the outputs."""
    # the check's own deck model (built by design_check with the case's cut-off) where it is the
    # one the method would build (the modal solver's bare deck): built once for every train
    shared = structure is not None and get_solver(case.analysis.solver).reuses_model(case, structure)
    return _with_deck_grid(case, prepare(case, structure if shared else None))


class _Exceeded(Exception):
    """A screened train's acceleration passed the limit: its verdict is known."""


def _run_train(case: Case, deck_points: dict, structure, settings: DesignSettings, influence=None,
               screen_limit: float | None = None) -> dict:
    """Sweep one train (refined), and its governing values per deck point; the acceleration
    is the largest over the whole deck (:func:`deck_grid`).  ``influence``: point ->
    :func:`train_influence_line` of ``structure`` (computed here when not given).

    ``screen_limit`` [m/s^2] (:func:`design_check`'s ``screen``): stop at the first passage
    whose deck acceleration exceeds it -- the train fails, whatever the other speeds give --
    and leave out the static train deflections (no verdict rests on them).  The speeds are
    those of the full check in the same lockstep arithmetic (a passage's maxima do not depend
    on its companions), so a train that does not stop has the full check's acceleration bit
    for bit, and one that stops has a passage of the full check above the limit: the verdict
    is the full check's either way.  The coarse speeds go first where the single-mode DER
    estimate (:func:`railbridge.single_mode.single_mode_peaks`) puts the largest response, so
    that a failing train stops after one or two passages."""
    case, prepared, grid = _train_setup(case, structure)
    n_full = len(case.outputs) - len(grid)
    deck_forces = {}

    def rows_of(speeds) -> dict:
        # the case's points, and the deck grid reduced to one row, its largest acceleration:
        # the refinement then bisects the peaks of the whole-deck acceleration envelope, not
        # those of every node; every method gives these maxima without keeping the histories
        # (the deck grid's would be most of the work: ~15 outputs x 3 histories x 8 000 steps
        # a passage)
        out = {}
        for m in maxima(case, speeds, prepared, n_full):
            if m.forces is not None:
                deck_forces[m.speed_kmh] = m.forces
            out[m.speed_kmh] = list(m.rows) + ([_grid_row([m.grid])] if m.grid is not None else [])
        return out

    zeta = float(modal_damping_ratios(prepared.structure.system, prepared.structure.modes)[0])
    acc_points = {*deck_points, GRID_POINT}
    if screen_limit is None:
        rows_by_speed = rows_of(case.analysis.speeds_kmh)  # a passage's maxima do not depend on its companions
        if settings.refine_kmh is not None:
            refine_peaks(rows_by_speed, settings.refine_kmh, rows_of)
        stopped = None
    else:
        rows_by_speed, stopped = {}, None

        def screened(speeds) -> dict:
            got = rows_of(speeds)
            rows_by_speed.update(got)
            if any(r["max_acceleration_ms2"] > screen_limit for rs in got.values() for r in rs if r["point"] in acc_points):
                raise _Exceeded
            return got

        try:
            for part in _screening_order(case, prepared, zeta):
                screened(part)
            if settings.refine_kmh is not None:
                refine_peaks(dict(rows_by_speed), settings.refine_kmh, screened)
        except _Exceeded:
            stopped = "the first passage above the acceleration limit"
    out = train_summary(case, rows_by_speed, deck_points, structure, GRID_POINT, n_grid=len(grid),
                        solver=prepared.method.describe(prepared), influence=influence, deck_forces=deck_forces,
                        damping_ratio=zeta, static=screen_limit is None)
    if screen_limit is not None:
        out["screened"] = {"exact": stopped is None, "stopped_at": stopped}
    if prepared.method.estimate is not None:
        out["estimate"] = prepared.method.estimate
    twists = [(r["max_twist_m"], v) for v, rows in rows_by_speed.items() for r in rows
              if r.get("max_twist_m") is not None and np.isfinite(r["max_twist_m"])]
    if twists:  # a deck with torsion: the largest deck twist over 3 m of the passages
        out["max_twist_m"], out["speed_max_twist_kmh"] = (float(t) for t in max(twists))
    return out


#: Coarse speeds a screened train runs first, ranked by the single-mode estimate.
SCREEN_FIRST = 2


def _der_estimates(case: Case, structure, speeds, zeta: float | None = None) -> np.ndarray:
    """The single-mode DER estimate of the deck acceleration [m/s^2] of ``case``'s train at
    ``speeds`` [km/h]: the longest span as a simple span of the model's f1 and mass, the
    model's first-mode damping (a guess at where trains fail, which orders the screening's
    passages and decides nothing); zeros where the estimate does not apply."""
    from ..single_mode import single_mode_peaks

    L, f1, m = max(case.bridge.spans), float(structure.frequencies[0]), case.bridge.mass
    EI = m * (2.0 * L * L * f1 / math.pi) ** 2  # the simple span of this f1 and mass
    if zeta is None:
        zeta = float(modal_damping_ratios(structure.system, structure.modes)[0])
    try:
        return np.asarray(single_mode_peaks(L, EI, m, min(max(zeta, 1e-4), 0.5), case.train.offsets, case.train.loads,
                                            list(speeds), "der").acceleration, dtype=float)
    except (ValueError, ZeroDivisionError):
        return np.zeros(len(speeds))


def _screening_trains(variants, structure) -> list[int]:
    """The screening's order of the design trains: by their largest DER estimate over their
    coarse speeds, the largest first (stable: design order for equal ones)."""
    zeta = float(modal_damping_ratios(structure.system, structure.modes)[0])
    top = [float(_der_estimates(v, structure, v.analysis.speeds_kmh, zeta).max(initial=0.0)) for _, _, v in variants]
    return sorted(range(len(variants)), key=lambda i: -top[i])


def _screening_order(case: Case, prepared, zeta: float) -> list[list[float]]:
    """The coarse speeds of a screened train in two parts: the :data:`SCREEN_FIRST` where the
    DER estimate of the deck's first mode (the longest span as a simple span, f1 of the model)
    is largest, then the others (the order is only a guess at where the train fails first:
    every coarse speed runs unless one exceeds the limit)."""
    speeds = list(case.analysis.speeds_kmh)
    est = _der_estimates(case, prepared.structure, speeds, zeta)
    first = [speeds[i] for i in np.argsort(-est, kind="stable")[:SCREEN_FIRST]] if est.any() else []
    return [p for p in (sorted(first), [v for v in speeds if v not in first]) if p]


def _line_name(line) -> str | None:
    return None if line is None else line.name


def _run_line(variant: Case):
    """The line a design train's case ``variant`` loads (None: a case without lines)."""
    return variant.line(variant.train_runs[0].line) if variant.lines else None


def _name_line(run: dict, variant: Case, lines: list) -> None:
    """Record the line a design train ran on in its result; with more than one line loaded
    the train's label names it too (every row and envelope then tells the tracks apart)."""
    line = _run_line(variant)
    if line is None:  # a case without lines: nothing to tell apart
        return
    run["line"] = line.name
    if len(lines) > 1:
        run["train"] = f"{run['train']} on line {line.name}"


def _reference_deflections(case: Case, structure, deck_points: dict, s: DesignSettings, basis, line) -> dict:
    """α × (LM71 "+" SW/0) at every deck output (at its ``y``) under the loads on ``line``."""
    outs = [o for o in case.outputs if o.name in deck_points]
    if line is None and all(o.y == 0.0 for o in outs):  # one running surface: one set of solves
        pairs = point_deflections(structure, [o.x for o in outs])
    else:
        pairs = [point_deflections(structure, [o.x], y=o.y, line=line)[0] for o in outs]
    return {o.name: s.classification_factor * (max(a, b) if basis.sw0 else a) for o, (a, b) in zip(outs, pairs)}


def design_check(case: Case, *, base_dir: str | Path = ".", case_file: str | None = None, on_train=None,
                 executor=None, screen: bool = False) -> dict:
    """Run the design check of ``case`` (module docstring); ``on_train(run)`` is called
    after each train, in completion order.  ``executor`` (:mod:`railbridge.executors`;
    default: this process) runs the trains, one task per train and mass estimate.

    Raises
    ------
    CaseError
        Without a ``[design]`` table, or for design settings the case cannot meet.
    """
    if case.analysis.train_acceleration != 0.0:
        raise CaseError(
            f"the design check sweeps trains at constant speeds (EN 1991-2 6.4.6.2-6.4.6.6); a train that accelerates "
            f"or brakes (train_acceleration = {case.analysis.train_acceleration:g} m/s^2) is a load case of its own: "
            "run it with railbridge sweep, and remove train_acceleration for the check",
            key="analysis.train_acceleration", source=case_file)
    s = case.design
    if s is None:
        raise CaseError("the case has no [design] table: give at least line_speed_kmh", key="design", source=case_file)
    bridge = case.bridge
    if bridge.has_overhangs:
        # the scope is decks between supports, whatever restrains them (pinned, elastic, clamped:
        # the basis states the L_phi taken); a free end is not between supports: the deck-end
        # checks it needs (its vertical movement next to the embankment, EN 1991-2 6.5.4.5.2(3))
        # are not made here, so a verdict would pass an end nobody assessed
        raise CaseError(
            f"the design check covers decks between supports (pinned, elastic or clamped; EN 1991-2 Table 6.2's "
            f"main girders, the span deflections of EN 1990 A2.4.4); this deck overhangs its end supports by "
            f"{bridge.overhangs[0]:g} m and {bridge.overhangs[1]:g} m, whose free ends (their vertical movement next "
            f"to the embankment, EN 1991-2 6.5.4.5.2(3)) the check does not assess. Run the dynamic analysis "
            f"(railbridge sweep, solver \"fe\" or \"modal\") and check the overhang ends separately, or give "
            f"overhangs = [0, 0]", key="bridge.overhangs", source=case_file)
    screened = None  # what a screening left out (the trains after the one that failed)
    chain = bridge.has_joints
    continuous = len(bridge.spans) > 1 and not (chain and all(b - a == 1 for a, b in bridge.decks))
    if continuous and s.successive_spans is not None and not chain:
        raise CaseError(
            f"successive_spans counts the simply supported spans in a row that this deck's span belongs to "
            f"(EN 1990 A2.4.4.3.2(5)); this deck is continuous over {len(bridge.spans)} spans, whose span factor "
            f"({span_factor(len(bridge.spans), True):g}) the clause fixes: remove successive_spans",
            key="design.successive_spans", source=case_file)
    deck_points = {o.name: o.x for o in case.outputs if o.layer == "deck"}
    if not deck_points:
        raise CaseError("the design check needs at least one [[output]] on the deck", key="output", source=case_file)
    structure = build_structure(bridge, case.track, cutoff_hz=case.analysis.cutoff_frequency)
    # n0 of Figure 6.9 and the basis: the first *bending* frequency (a deck with torsion may
    # twist at a lower one)
    f1 = float(structure.bending_frequencies[0] if structure.has_torsion else structure.frequencies[0])
    if chain:  # a viaduct: every deck with its own basis, f1 and decision (checks.viaduct)
        bases = span_bases(bridge, s)
        basis = dataclasses.replace(bases[0], span_bases=tuple(bases))
        f1_spans = [float(structure.deck_models[bridge.deck_of_span(j)].frequencies[0]) for j in range(len(bridge.spans))]
        decision = chain_decision(bridge, structure, s.line_speed_kmh)
    else:
        basis = check_basis(bridge, s)
        f1_spans = f1
        n_T = None
        if structure.has_torsion:  # Figure 6.9's torsion test: n_T against 1.2 n0
            from ..fe.torsion import first_torsional_frequency

            n_T = first_torsional_frequency(structure)
        decision = dynamic_analysis_required(s.line_speed_kmh, bridge.spans, f1, continuous,
                                             n_torsion=n_T if n_T is not None and np.isfinite(n_T) else None)
    lines = loaded_lines(case)
    deflection, comfort, static = static_rows(structure, basis, s, lines=lines)
    checks = [deflection, comfort]
    if chain:
        checks += deck_end_rows(structure, bases, s)
    runs, trains = [], []
    run_dynamic = decision.required or s.dynamic_analysis == "always"
    if run_dynamic:
        trains = design_trains(s, Path(base_dir), bridge=bridge)
        masses = [("nominal", bridge.mass)] + [(k, m) for k, m in (("lower", s.mass_lower), ("upper", s.mass_upper))
                                               if m is not None]
        variants = [(train, label, _variant(case, train, mass, s, None if ln is None else ln.name))
                    for train in trains for ln in lines for label, mass in masses]
        executor = executor or SerialExecutor()
        runs = [None] * len(variants)
        if screen:
            # the trains one after another, the likeliest to fail first, until one fails: the
            # bridge fails then, whatever the others give (they are not run); none when a static
            # check fails it already
            limit = ACCELERATION_LIMIT_BALLASTED if s.track == "ballasted" else ACCELERATION_LIMIT_DIRECT_FASTENING
            static_fail = next((c for c in checks if c.status == "fail"), None)
            if static_fail is not None:  # the set-ups all the same: the check's refusals are the full check's
                for _, _, v in variants:
                    _train_setup(v, structure)
            for i in _screening_trains(variants, structure) if static_fail is None else ():
                r = _run_train(variants[i][2], deck_points, structure, s, None, limit)
                r["mass"] = variants[i][1]
                _name_line(r, variants[i][2], lines)
                runs[i] = r
                if on_train is not None:
                    on_train(r)
                if not r["screened"]["exact"]:
                    break
            failed = next((r for r in runs if r is not None and not r["screened"]["exact"]), None)
            screened = {"not_run": [t.name if len(masses) == 1 else f"{t.name} ({label} mass)"
                                    for (t, label, _), r in zip(variants, runs) if r is None],
                        "decided_by": failed["train"] if failed is not None else
                        None if static_fail is None else f"{static_fail.clause} ({static_fail.quantity})"}
            runs = [r for r in runs if r is not None]
        else:
            # the influence lines of the static train deflections: the same for every train
            # (of the line loaded, at each output's y, on a case with lines)
            influence = {_line_name(ln): {o.name: train_influence_line(structure, o.x, y=o.y, line=ln)
                                          for o in case.outputs if o.name in deck_points} for ln in lines}
            tasks = [(v, deck_points, structure, s, influence[_line_name(_run_line(v))]) for _, _, v in variants]
            for i, r in executor.map_unordered(_run_train, tasks):
                if isinstance(r, BaseException):
                    raise r
                r["mass"] = variants[i][1]
                _name_line(r, variants[i][2], lines)
                runs[i] = r  # in train order, whatever order they finish in
                if on_train is not None:
                    on_train(r)
        if runs:
            worst = max(runs, key=lambda r: r["max_acceleration_ms2"])
            checks.insert(0, acceleration_check(
                worst["max_acceleration_ms2"], ballasted=s.track == "ballasted",
                speed_kmh=worst["speed_max_acceleration_kmh"],
                where=f"{worst['train']} ({worst['mass']} mass) at {worst['point_max_acceleration']}"
                + (f" ({worst['estimate']})" if worst.get("estimate") else "")))
        else:  # a screening whose static check failed the bridge
            checks.insert(0, not_checked("deck-acceleration", "EN 1990 A2.4.4.2.1", "peak deck acceleration", "m/s^2",
                                         f"not checked: the bridge fails on {screened['decided_by']} already, and the "
                                         "screening gives the verdicts only (railbridge fleet --screen)"))
        # the deflection's dynamic factor needs the total (quasi-static + resonant) deflection,
        # which an estimate does not give: its runs take no part (and none at all: not checked);
        # a screened check has no static train deflections (and its failing trains stopped early)
        exact = [r for r in runs if not r.get("estimate")] if not screen else []
        # the reference of 6.4.6.5 on the deflection at every output: alpha x (LM71 "+" SW/0)
        # on the line each run loaded
        ref = {_line_name(ln): _reference_deflections(case, structure, deck_points, s, basis, ln)
               for ln in lines} if exact else {}
        row = deflection_factor_row(exact, deck_points, ref, basis, f1_spans, bridge) if exact else not_checked(
            "dynamic-factor", "EN 1991-2 6.4.6.5(3)", "dynamic load effect on the deflection vs Φ x LM71", "m",
            "not checked: the screening gives the verdicts only (railbridge fleet --screen); check the bridge "
            "without screening for it" if screen else
            f"not checked: the design trains ran by {runs[0]['estimate']}; use solver = \"modal\" or \"fe\"")
        checks += [row] if row is not None else []
        checks += force_rows(runs, structure, basis, f1_spans, no_internal_forces(case, structure))
        for r in runs:  # arrays per section: summarised in the checks above, not for check.json
            r.pop("deck_forces", None)
        bodies = [r for r in runs if r["max_body_acceleration_ms2"] is not None]
        if bodies:
            # EN 1990 A2.4.4.3.1: b_v of the car bodies of the multibody design trains
            b = max(bodies, key=lambda r: r["max_body_acceleration_ms2"])
            checks.append(comfort_check(
                b["max_body_acceleration_ms2"], s.comfort_level,
                governing=f"{b['train']} ({b['mass']} mass) at {b['speed_max_body_acceleration_kmh']:g} km/h"
                + (f"; not checked for {', '.join(r['train'] for r in runs if r not in bodies)} (no car bodies)"
                   if len(bodies) < len(runs) else "")))
        elif any(r["max_sprung_acceleration_ms2"] is not None for r in runs):
            checks.append(car_body_comfort_not_assessed(s.comfort_level))
    if structure.has_torsion:
        from .twist import dynamic_twist, twist_check

        ys = sorted({ln.y for ln in (lines if lines != [None] else case.line_list)}, key=abs)
        checks += twist_check(structure, s, basis, ys, dynamic_twist(runs))
    else:
        checks.append(twist_not_checked())
    envelopes = {f"{r['train']}/{r['mass']}": r.pop("envelope") for r in runs}
    for r in runs:
        r.pop("points", None)
    zeta = float(modal_damping_ratios(structure.system, structure.modes)[0])
    span = max(bridge.spans)
    dz = delta_zeta(span) if s.interaction_damping else None
    damping = (f"ζ = {100 * zeta:.3f} % at f1 ({getattr(bridge.damping, 'source', 'Rayleigh alpha, beta')})"
               + (f"; + Δζ = {100 * dz:.4f} % for moving-load runs (EN 1991-2 eq. 6.13)" if dz is not None else ""))
    hslm_b = next((t.source for t in trains if t.name.startswith("HSLM-B")), None)
    if hslm_b is not None:
        hslm_b = f"HSLM-B from {hslm_b}: {HSLM_B_USE}" + (
            "" if s.hslm_b is not None else "; give [design] hslm_b, read off the standard's figure, to replace it")
    basis_rows = basis_items(basis, settings=s, trains=trains, runs=runs, solver=_solver_summary(runs),
                             dt=case.analysis.dt, damping=damping, deck_points=deck_points,
                             hslm_b=hslm_b, lines=lines)
    return {
        "title": case.title,
        "case_file": case_file or "",
        "railbridge_version": __version__,
        "generated": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "bridge": {
            "spans_m": list(bridge.spans), "continuous": continuous, "L_phi_m": basis.L_phi, "f1_hz": f1,
            "bridge_type": bridge.bridge_type, "damping_ratio": zeta, "delta_zeta": dz, "track": s.track,
            **({"decks": len(bridge.decks), "joints": list(bridge.joints), "joint_gap_m": bridge.joint_gap,
                "deck_f1_hz": [float(m.frequencies[0]) for m in structure.deck_models],
                "span_L_phi_m": [b.L_phi for b in basis.span_bases]} if chain else {}),
        },
        "line_speed_kmh": s.line_speed_kmh,
        "max_design_speed_kmh": s.max_speed_kmh,
        "speeds": {"start_kmh": s.speeds_kmh()[0], "stop_kmh": s.speeds_kmh()[-1], "step_kmh": s.step_kmh,
                   "refine_kmh": s.refine_kmh},
        "decision": {"required": decision.required, "branch": decision.branch, "reasons": list(decision.reasons),
                     "clause": decision.clause, "dynamic_analysis_run": run_dynamic},
        "basis": basis_rows,
        "static": static,
        "runs": runs,
        "solver": _solver_summary(runs),
        "checks": [c.as_dict() for c in checks],
        "passed": all(c.status != "fail" for c in checks),
        "envelopes": envelopes,
        **({"screened": screened} if screen and screened is not None else {}),
    }
