"""``solver = "modal"``: the exact modal recursion for moving loads on the bare deck.

The modes of the finite-element deck (:mod:`railbridge.modal.basis`) superposed under the
moving axle loads, one exact discrete-time recursion per mode (:mod:`railbridge.modal.solver`,
compiled in the ``modal`` package): the same model the time integration solves, without its
time-step error, at a fraction of its cost.  Its scope (:func:`modal_refusal`):

* no track model: the loads then travel on the rail, a separate structure with its own modes
  and (for the ballast and sleeper layers) non-proportional damping;
* no vehicles (``train_model = "sprung-mass"`` or ``"multibody"``): the contact forces depend
  on the response;
* no irregularity: moving loads do not follow it (the time integration ignores it with a
  warning; the modal solver refuses it, so that a profile the user asked for is never
  dropped silently from a method chosen for speed);
* constant speed (the recursion's loads move at constant speed).

Every deck the finite-element model builds is covered: several spans, elastic, restrained or
clamped supports, a section per span, point masses and overhangs with free ends (the modes
are those of that deck; the loads enter at its left end, x = 0, as in the time integration).
Several trains, a train in reverse and delayed trains (``[[trains]]``) are superposed: each
train's modal coordinates on its own line (``w + y phi`` on a deck with torsion), summed
(:mod:`railbridge.modal.trains`; the recursion is linear in the loads).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from ..model.limits import force_requested
from ..model.time_step import MODAL_STEPS_PER_CUTOFF, MODAL_TORSION_STEPS_PER_CUTOFF
from ..passage import passages as make_passages
from ..passage import several_trains
from .base import (PassageMaxima, Prepared, Refusal, RunResult, Solver, output_observation, run_result, section_plan,
                   torsion_plan)

if TYPE_CHECKING:
    from ..fe.structure import Structure
    from ..model.case import Case

__all__ = ["ModalSolver", "modal_refusal"]

log = logging.getLogger(__name__)


def modal_refusal(case) -> str | None:
    """Why the modal solver cannot run ``case`` for its model (a sentence naming ``solver =
    "fe"``), or ``None`` when it can."""
    why = []
    if case.track is not None:
        why.append(f"a track model ({case.track.model}): the loads travel on the rail, not on the deck")
    if case.train_model != "moving-loads":
        why.append(f"vehicles (train model {case.train_model!r}): the contact forces depend on the response")
    if case.irregularity is not None:
        why.append("an irregularity, which moving loads do not follow")
    if not why:
        return None
    return ("the modal solver covers moving loads on the bare deck only; this case has "
            + "; and ".join(why) + ". Use solver = \"fe\" (time integration of the finite-element model)")


#: The modal bases of the last structures prepared, by identity: the design check and the
#: fleet prepare every train on the same deck, whose modes and recursion are the train's no
#: matter (the structure is kept with its basis, so that its id stays its own).
_BASES: dict = {}
_BASES_KEPT = 8


def _basis(structure, dt: float, modes, y: float = 0.0):
    from ..modal.basis import modal_basis

    key = (id(structure), float(dt), modes, float(y))
    hit = _BASES.get(key)
    if hit is not None and hit[0] is structure:
        return hit[1]
    basis = modal_basis(structure, dt, modes, y)
    if len(_BASES) >= _BASES_KEPT:
        _BASES.pop(next(iter(_BASES)))
    _BASES[key] = (structure, basis)
    return basis


class ModalSolver(Solver):
    """The exact modal recursion (module docstring)."""

    name = "modal"
    reads = ("analysis.modes",)
    fast_maxima = True
    # the recursion is exact between steps: its only error is the sampling of the peak
    steps_per_cutoff = MODAL_STEPS_PER_CUTOFF
    warn_steps_per_cutoff = MODAL_STEPS_PER_CUTOFF
    time_step_error = "0.4 % (at 5 steps)"

    def scope(self, case: Case) -> Refusal | None:
        if case.analysis.train_acceleration != 0.0:
            return Refusal("a train that accelerates or brakes runs with solver = \"fe\" only (the modal solver's "
                           "loads move at constant speed)", key="analysis.train_acceleration")
        why = modal_refusal(case)
        return None if why is None else Refusal(why)

    def with_time_step(self, case: Case, structure: Structure) -> Case:
        """The automatic step (:meth:`Solver.with_time_step`); on a deck with torsion
        :data:`~railbridge.model.time_step.MODAL_TORSION_STEPS_PER_CUTOFF` steps a cut-off period."""
        if not structure.has_torsion:
            return super().with_time_step(case, structure)
        return _Torsion().with_time_step(case, structure)

    def time_step_notes(self, case: Case, structure: Structure) -> list[str]:
        if not structure.has_torsion:
            return super().time_step_notes(case, structure)
        return _Torsion().time_step_notes(case, structure)

    def reuses_model(self, case: Case, structure: Structure) -> bool:
        """The modal recursion runs on the bare deck: a bare-deck model of the case's own
        bridge (mass, damping, sections) is the one it would build."""
        return structure.track is None and case.track is None and structure.bridge == case.bridge

    def prepare(self, case: Case, structure: Structure | None = None, *, force: bool | None = None) -> Prepared:
        """The modes of the deck (:func:`railbridge.modal.basis.modal_basis`), after the same
        guards as the time integration (resources, time step, unit slips)."""
        from .. import guards, resource_guards
        from ..fe.structure import build_structure
        from ..modal.solver import ModalRecursion

        self.check_scope(case)
        forced = force_requested(force)

        def build():
            resource_guards.check_model_size(case, None, force=forced)
            return build_structure(case.bridge, None, cutoff_hz=case.analysis.cutoff_frequency)

        case, structure = self.model_and_step(case, structure, build)
        a = case.analysis
        notes = guards.speed_warnings(case)
        notes += guards.train_warnings(case)
        resource_guards.check_resources(case, force=forced)
        if structure is None:
            structure = build()
        notes += guards.time_step_warnings(case, structure)
        notes += self.time_step_notes(case, structure)
        notes += guards.structure_warnings(case, structure)
        y = case.line(case.train_runs[0].line).y  # the loads' line (a deck with torsion: w + y phi)
        basis = _basis(structure, a.dt, a.modes, y)
        log.info("modal solver: %s", basis.note)
        for note in notes:
            log.warning("%s", note)
        recursion = ModalRecursion(modes=basis.n_modes, max_frequency_hz=float(basis.frequencies[-1]))
        return Prepared(case, structure, recursion, output_observation(structure, case.outputs), math.inf,
                        warnings=tuple(notes), setup=basis, sections=section_plan(case, structure), solver=self.name,
                        torsion=torsion_plan(case, structure))

    def run_many(self, prepared: Prepared, speeds_kmh) -> list[RunResult]:
        """The passages of the time integration (same start, duration and time grid), from
        the modal recursion."""
        from ..modal.solver import integrate_passages

        p = prepared
        passages = make_passages(p.case, speeds_kmh)
        t0 = time.perf_counter()
        if several_trains(p.case):
            hists, forces, torsion = _trains(p, passages)
        elif p.sections is not None and p.torsion is None and not p.structure.blocks:
            hists, forces = self.histories_and_forces(p, passages)
            torsion = [None] * len(passages)
        else:
            hists, _ = integrate_passages(p.setup, p.observation, passages, p.structure.cutoff_hz)
            forces, torsion = self._forces(p, passages)
        elapsed = time.perf_counter() - t0  # the recursion, the filter, the section forces and torques
        total = sum(q.n_steps for q in passages) or 1
        return [run_result(p, q, h, elapsed * q.n_steps / total, filtered=h.acceleration_filtered, forces=f, torsion=t)
                for q, h, f, t in zip(passages, hists, forces, torsion)]

    def maxima(self, prepared: Prepared, speeds_kmh, n_full: int | None = None) -> list[PassageMaxima]:
        """Each passage's maxima straight from the modal kernels
        (:func:`railbridge.modal.solver.passage_maxima`; the deck grid beyond ``n_full``
        reduced to its largest filtered acceleration): the same numbers as the histories'
        path, bit for bit (tests/test_modal_solver.py), without the histories.  Where the
        kernels' path does not apply (``passage_maxima`` returns None), and for several
        trains (whose maxima are those of the summed histories), through :meth:`run_many`
        as every method."""
        from ..modal.solver import maxima_may_apply, passage_maxima
        from ..post.envelopes import envelope_row, force_maxima, torsion_maxima

        p = prepared
        case = p.case
        n = len(case.outputs) if n_full is None else n_full
        speeds = list(speeds_kmh)
        # the maxima of the superposed histories (module _trains); and without the kernels'
        # path, at once (not after building every passage twice: 8 ms of a 321-speed sweep)
        if several_trains(case) or not maxima_may_apply(p.setup, p.observation):
            return super().maxima(prepared, speeds, n_full)
        passages = make_passages(case, speeds)
        t0 = time.perf_counter()
        got = passage_maxima(p.setup, p.observation, passages, p.structure.cutoff_hz, n)
        if got is None:
            return super().maxima(prepared, speeds, n_full)
        forces, torsion = self._forces(p, passages)
        elapsed = time.perf_counter() - t0  # the kernels' maxima, the section forces and torques
        dt, cutoff = case.analysis.dt, float(p.structure.cutoff_hz)
        total = sum(q.n_steps for q in passages) or 1
        out = []
        for q, r, f, tr in zip(passages, got, forces, torsion):
            extra = force_maxima(f) if f is not None else []
            extra += [{}] * (n - len(extra))  # forces are of the case's own points, not a deck grid's
            if tr is not None:
                extra = [{**e, **t} for e, t in zip(extra, torsion_maxima(tr, n))]
            rows = tuple(envelope_row(r.speed_kmh, case.outputs[j].name, float(case.outputs[j].x), float(r.max_displacement[j]),
                                      float(r.step_max_displacement[j]) * dt, float(r.max_acceleration[j]),
                                      float(r.step_max_acceleration[j]) * dt, float(r.max_acceleration_raw[j]), cutoff,
                                      **extra[j]) for j in range(n))
            grid = None
            if r.grid_output >= 0:
                # of the grid's top node the kernels compute the filtered acceleration only
                nan = math.nan
                top = case.outputs[r.grid_output]
                grid = envelope_row(r.speed_kmh, top.name, float(top.x), nan, nan, r.grid_max_acceleration,
                                    r.grid_step * dt, nan, cutoff)
            out.append(PassageMaxima(r.speed_kmh, rows, grid, elapsed * q.n_steps / total, q.n_steps, None, f, tr))
        return out

    def _forces(self, p: Prepared, passages) -> tuple[list, list]:
        """The bending moments and shears (``p.sections``) and the torsional moments and twist
        (``p.torsion``) of modal passages, None where the case has none: each from a pass of
        its own."""
        none = [None] * len(passages)
        if p.sections is None and p.torsion is None:
            return none, none
        if p.torsion is None:  # the plane deck (and a chain's deck-by-deck sections): as before torsion
            return self.section_forces(p, passages), none
        forces = self.section_forces(p, passages) if p.sections is not None else none
        return forces, self.torsion(p, passages, self._coordinates(p, passages))

    def _coordinates(self, p: Prepared, passages) -> list:
        """The modal coordinates q, q' and q'' of every passage (``ModalHistory`` whose
        displacement, velocity and acceleration are those of the modes), observed as rows of
        the identity appended to the mode shapes (virtual DOFs past the finite-element ones),
        in a pass of their own so that the outputs' histories do not depend on them."""
        from ..integrate.base import Observation
        from ..modal.solver import integrate_passages

        basis = p.setup
        m = basis.n_modes
        ext = replace(basis, vectors=np.vstack([basis.vectors, np.eye(m)]))
        hists, _ = integrate_passages(ext, Observation.of_dofs(basis.vectors.shape[0] + np.arange(m)), passages,
                                      p.structure.cutoff_hz, velocity=True, filtered=False)
        return hists

    def torsion(self, p: Prepared, passages, coords) -> list:
        """The :class:`~railbridge.fe.torsion.TorsionResult` of modal passages: the torques by
        the mode-acceleration method (the rows' static part of the current loads, exact
        whatever the modes kept, plus ``A q'' + B q'``, :func:`~railbridge.fe.section_forces.modal_maps`'
        maps of the torque rows), the twists by the same method (a static part exact at the
        twist's kinks under the axles, where a sum of a few torsional modes converges slowly)."""
        A, B = _torsion_maps(p)
        y = p.case.line(p.case.train_runs[0].line).y
        dt = p.case.analysis.dt
        out = []
        for q, h in zip(passages, coords):
            n = h.displacement.shape[0]
            pos = q.pos0[None, :] + q.speed * (np.arange(n) * dt)[:, None]
            ys = np.full(q.loads.size, y)
            out.append(_torsion_of(p, A, B, pos, q.loads, ys, h.acceleration, h.velocity))
        return out

    def section_forces(self, p: Prepared, passages) -> list:
        """The :class:`~railbridge.fe.section_forces.InternalForces` of modal passages
        (``p.sections``; mode-acceleration method, :func:`~railbridge.fe.section_forces.modal_maps`),
        in a compiled pass of their own that runs the modal recursion again, so that the
        outputs' histories do not depend on them
        (:meth:`~railbridge.fe.section_forces.SectionPlan.modal_passages`)."""
        from ..fe.section_forces import modal_maps

        basis = p.setup
        parts = _deck_parts(p) if p.structure.blocks else None
        if parts is not None:  # a chain of independent decks: each deck's sections from its own modes
            return _chain_section_forces(p, passages, parts)
        A, B = modal_maps(p.sections.sections, basis.vectors, basis.frequencies, basis.damping_ratios)
        return p.sections.modal_passages(basis, passages, A, B)

    def histories_and_forces(self, p: Prepared, passages) -> tuple[list, list]:
        """The outputs' histories (:func:`~railbridge.modal.solver.integrate_passages`) and the
        section forces (:meth:`section_forces`) of modal passages on one deck without
        torsion, from one modal recursion: the section forces' kernel observes the
        coordinates it computes for the outputs too (its ``observe``), where two passes ran
        the same recursion twice -- the same operations on the same coordinates, so the same
        bits (tests/test_modal_shared.py)."""
        from ..fe.section_forces import modal_maps
        from ..modal.solver import integrate_passages

        basis = p.setup
        A, B = modal_maps(p.sections.sections, basis.vectors, basis.frequencies, basis.damping_ratios)
        forces: list = []

        def recursion(chunk, ht, disp, acc, qdd):
            forces.extend(p.sections.modal_passages(basis, chunk, A, B, observe=(ht, disp, acc, qdd)))

        hists, _ = integrate_passages(basis, p.observation, passages, p.structure.cutoff_hz, recursion=recursion)
        return hists, forces

    def lockstep_width(self, prepared: Prepared) -> int:
        from ..integrate import BATCH_WIDTH

        return BATCH_WIDTH

    def describe(self, prepared: Prepared) -> str:
        b = prepared.setup
        return (f"modal (exact modal recursion of {b.n_modes} deck modes, {b.frequencies[0]:.3g}-"
                f"{b.frequencies[-1]:.3g} Hz, dt = {prepared.case.analysis.dt:g} s)")

    def basis(self, prepared: Prepared):
        return prepared.setup


def _torsion_maps(p: Prepared) -> tuple[np.ndarray, np.ndarray]:
    """``A``, ``B`` (rows, n_modes) of :meth:`ModalSolver.torsion`: the torque rows, then the
    twists' (whose gv, ga are 0), per unit q'' and q'."""
    plan = p.torsion
    basis = p.setup
    idx, w = plan.rows.idx, plan.rows.weights
    phi = basis.vectors[idx]  # (rows, k, modes)
    gu = np.einsum("rk,rkm->rm", w[:, 0], phi)
    gv = np.einsum("rk,rkm->rm", w[:, 1], phi)
    ga = np.einsum("rk,rkm->rm", w[:, 2], phi)
    om = 2 * np.pi * basis.frequencies
    z = basis.damping_ratios
    return ga - gu / (om * om), gv - gu * 2 * z / om


def _torsion_of(p: Prepared, A, B, pos, loads, ys, qdd, qd):
    """The :class:`~railbridge.fe.torsion.TorsionResult` of axles at ``pos`` (n_rows,
    n_axles) [m] with ``loads`` [N] on lines at ``ys`` [m] (n_axles,), modal accelerations
    ``qdd`` and velocities ``qd`` (n_rows, n_modes): the static part of the current loads,
    ``A q'' + B q'`` and the axles' local torques."""
    plan = p.torsion
    n_sec = plan.n_sec
    f = plan.static_terms(pos, loads, ys) + qdd @ A.T + qd @ B.T
    f[:, :n_sec] += plan.axle_terms(pos, loads * ys)
    return plan.of(f[:, :n_sec], f[:, n_sec:], p.case.analysis.dt)


def _trains(p: Prepared, passages) -> tuple[list, list, list]:
    """Histories, section forces and torques of passages of several trains (or of one in
    reverse or delayed, :func:`~railbridge.passage.several_trains`): the modal coordinates of
    each train on its own line summed (:func:`railbridge.modal.trains.train_coordinates`,
    superposition: exact for the linear model), the outputs, section forces and torques
    formed from the sums with every train's axles (the static parts and local terms of the
    mode-acceleration method are linear in the loads too)."""
    if len(passages) > _TRAIN_CHUNK:  # a few passages at a time: their coordinates are freed after each
        parts = [_trains(p, passages[a:a + _TRAIN_CHUNK]) for a in range(0, len(passages), _TRAIN_CHUNK)]
        return tuple([x for part in parts for x in part[k]] for k in range(3))  # type: ignore[return-value]
    from ..modal.trains import superposed_histories, train_coordinates

    basis, dt = p.setup, p.case.analysis.dt
    coords = train_coordinates(basis, p.structure, passages, p.structure.cutoff_hz)
    hists = superposed_histories(basis, p.observation, coords, dt, p.structure.cutoff_hz)
    forces = [None] * len(passages) if p.sections is None else _train_section_forces(p, passages, coords)
    torsion = [None] * len(passages)
    if p.torsion is not None:
        A, B = _torsion_maps(p)
        torsion = []
        for q, c in zip(passages, coords):
            t = np.arange(c.q.shape[0]) * dt
            pos = np.concatenate([tl.pos0[None, :] + tl.speed * t[:, None] for tl in q.trains], axis=1)
            loads = np.concatenate([tl.loads for tl in q.trains])
            ys = np.concatenate([np.full(tl.loads.size, tl.y) for tl in q.trains])
            torsion.append(_torsion_of(p, A, B, pos, loads, ys, c.qdd, c.qd))
    return hists, forces, torsion


#: Passages of several trains whose modal coordinates :func:`_trains` holds at once: q, q' and
#: q'' of every mode and step are 26 MB a passage on the two-track viaduct (50 modes, 22 000
#: steps at 140 km/h), summed over the trains, so a sweep's batch of 16 is taken 4 at a time
#: (a passage's result does not depend on its companions).
_TRAIN_CHUNK = 4


def _train_section_forces(p: Prepared, passages, coords) -> list:
    """:meth:`ModalSolver.section_forces` of several trains: ``A q'' + B q'`` of the summed
    coordinates plus every train's static forces (the influence lines' modal force,
    :func:`~railbridge.modal.trains.moving_modal_forces`, in the train's direction) and its
    axles' local terms (:func:`~railbridge.fe.section_forces.forces_from_rows`).  The bending
    of a deck with torsion does not see the line's y (bending and St Venant torsion are
    uncoupled), as for one train."""
    from ..fe.section_forces import forces_from_rows, modal_maps
    from ..fe.shape import compact_line
    from ..modal.trains import moving_modal_forces

    basis, plan, dt = p.setup, p.sections, p.case.analysis.dt
    sec = plan.sections
    A, B = modal_maps(sec, basis.vectors, basis.frequencies, basis.damping_ratios)
    line_x, cubics = compact_line(sec.line_x, sec.z_cubics)
    out = []
    for q, c in zip(passages, coords):
        n = c.q.shape[0]
        static = np.zeros((2 * sec.n, n))
        steps, xi = np.arange(n, dtype=np.float64), np.empty(n)
        for tl in q.trains:
            moving_modal_forces(line_x, cubics, dt, tl.pos0, tl.loads, tl.speed, n - 1, steps, xi, static)
        f = c.qdd @ A.T + c.qd @ B.T + static.T
        for tl in q.trains:
            M, V = forces_from_rows(sec, f, tl.pos0, tl.speed, dt, tl.loads)
            f = np.concatenate([M, V], axis=1)
        out.append(plan.of(M, V))
    return out


def _deck_parts(p: Prepared):
    """A bare chain of independent decks (one block of the model per deck): per block the
    modes living on it and the section-force columns (moments, then shears) on it; None when
    a mode or a section straddles blocks (then the whole basis serves every section)."""
    basis, s, sec = p.setup, p.structure, p.sections.sections
    starts = np.array([a for a, _ in s.blocks])
    ends = np.array([b for _, b in s.blocks])

    def block_of(lo, hi):
        k = np.searchsorted(starts, lo, side="right") - 1
        return np.where((k >= 0) & (hi < ends[np.clip(k, 0, None)]), k, -1)

    nz = np.abs(basis.vectors) > 0.0  # (n_dof, n_modes)
    rows = np.arange(nz.shape[0])[:, None]
    mode_block = block_of(np.where(nz, rows, nz.shape[0]).min(axis=0), np.where(nz, rows, -1).max(axis=0))
    w = np.abs(sec.rows.weights).sum(axis=1) > 0.0  # (2 n_sec, k)
    idx = sec.rows.idx
    col_block = block_of(np.where(w, idx, np.iinfo(np.int64).max).min(axis=1), np.where(w, idx, -1).max(axis=1))
    if np.any(mode_block < 0) or np.any(col_block < 0):
        return None
    return [(np.flatnonzero(mode_block == k), np.flatnonzero(col_block == k)) for k in range(len(s.blocks))]


def _chain_section_forces(p: Prepared, passages, parts) -> list:
    """:meth:`ModalSolver.section_forces` deck by deck (:func:`_deck_parts`): each deck's
    modal accelerations and velocities from its own modes on its own stretch of the running
    line, its sections' forces from them (the same mode-acceleration formula, the other
    decks' modes contributing exactly nothing to them) -- a chain of n decks then costs n
    decks' work, not n^2."""
    from ..fe.section_forces import modal_maps
    from ..integrate.base import Observation
    from ..modal.solver import integrate_passages

    basis, sec, st = p.setup, p.sections.sections, p.structure
    A, B = modal_maps(sec, basis.vectors, basis.frequencies, basis.damping_ratios)
    x_line = basis.line_x
    by_passage: list[list] = [[] for _ in passages]
    for modes, cols in parts:
        if not modes.size:
            continue
        # the stretch of the line where these modes are not all zero, one element beyond at each end
        vals = np.abs(basis.element_cubics[:, :, modes]).max(axis=(1, 2)) > 0.0
        els = np.flatnonzero(vals)
        e0, e1 = max(int(els[0]) - 1, 0), min(int(els[-1]) + 1, x_line.size - 2)
        sub = replace(basis, frequencies=basis.frequencies[modes], damping_ratios=basis.damping_ratios[modes],
                      vectors=np.vstack([basis.vectors[:, modes], np.eye(modes.size)]),
                      line_x=np.ascontiguousarray(x_line[e0:e1 + 2]),
                      line_values=np.ascontiguousarray(basis.line_values[e0:e1 + 2][:, :, modes]),
                      element_cubics=np.ascontiguousarray(basis.element_cubics[e0:e1 + 1][:, :, modes]),
                      coefficients=np.ascontiguousarray(basis.coefficients[modes]))
        obs = Observation.of_dofs(basis.vectors.shape[0] + np.arange(modes.size))
        hists, _ = integrate_passages(sub, obs, passages, st.cutoff_hz, velocity=True, filtered=False)
        for i, h in enumerate(hists):
            by_passage[i].append((h.acceleration, h.velocity, cols, np.ascontiguousarray(A[np.ix_(cols, modes)]),
                                  np.ascontiguousarray(B[np.ix_(cols, modes)]), (e0, e1)))
    return [p.sections.modal_forces_by_deck(parts_q, q.pos0, q.speed, p.case.analysis.dt, q.loads, x_line)
            for q, parts_q in zip(passages, by_passage)]


class _Torsion(Solver):
    """The modal recursion's time-step rules on a deck with torsion (not registered)."""

    name = "modal"
    steps_per_cutoff = MODAL_TORSION_STEPS_PER_CUTOFF
    warn_steps_per_cutoff = MODAL_TORSION_STEPS_PER_CUTOFF
    time_step_error = "2 % off the deck axis at 25 steps, 26 % at 6"
