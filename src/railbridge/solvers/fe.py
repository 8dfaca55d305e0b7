"""``solver = "fe"``: time integration of the finite-element model (the default).

The structure (deck, track, approaches; :mod:`railbridge.fe`) is integrated by the scheme of
``[analysis] integrator`` (:mod:`railbridge.integrate`).  Moving loads travel as point forces
on the running line, speeds integrated in lockstep batches through one factored matrix;
trains of vehicles couple their DOFs to the structure through unilateral contact
(:mod:`railbridge.interaction`), one passage at a time (their contact states differ).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass, replace

from typing import TYPE_CHECKING

import numpy as np

from ..errors import CaseError
from ..integrate import PARAMETERS
from ..integrate.base import MovingForces, State
from ..model.limits import force_requested
from ..model.profile import Profile
from ..model.track import DiscreteSupport
from ..model.train_models import train_model
from ..passage import Passage, line_kinks, passage, surface_kinks, vehicle_window
from .base import Prepared, RunResult, Solver, output_observation, run_result, section_plan

if TYPE_CHECKING:
    from ..fe.structure import Structure
    from ..model.case import Case

# The numerical modules (numba kernels, scipy) are imported where a run is prepared: this
# module is imported by the case reader (the registry's scopes), which stays light.

__all__ = ["FESolver", "NONDISSIPATIVE"]

log = logging.getLogger(__name__)

#: Spectral radius at omega dt = 1e4 above which a scheme counts as non-dissipative (Newmark
#: average acceleration: 1; HHT alpha = -0.01: 0.98).
NONDISSIPATIVE = 0.999


@dataclass(frozen=True)
class _Loads:
    """A passage as the integrators take it: the moving forces and the initial state."""

    passage: Passage
    forces: MovingForces
    state0: State


class FESolver(Solver):
    """Time integration of the finite-element model (module docstring)."""

    name = "fe"
    # the scheme and its parameters (light: the registry's dataclasses, no kernels)
    reads = ("analysis.integrator", *(f"analysis.{k}" for k in PARAMETERS))

    def prepare(self, case: Case, structure: Structure | None = None, *, force: bool | None = None) -> Prepared:
        """Build the structural model, the integrator, the vehicles and the observation of a case.

        The plausibility and resource guards (:mod:`railbridge.guards`) run first: what is
        physically meaningless or would not fit in memory is refused before anything big is
        allocated, what is suspicious is logged and kept in ``Prepared.warnings``.

        Raises
        ------
        CaseError
            A guard refused the case (the key names the setting).
        UnstableStepError
            When ``case.analysis.dt`` exceeds the stability limit of a conditionally stable
            integrator on this structure.
        """
        from .. import guards, resource_guards
        from ..fe.structure import build_structure
        from ..integrate import check_step, make_integrator
        from ..interaction.entry import entry_correction
        from ..interaction.vehicle_system import build_vehicle_system

        track = case.track
        forced = force_requested(force)
        if case.interaction and track is not None and track.rail_element_length is None \
                and isinstance(track.support, DiscreteSupport):
            # a wheel samples the rail's curvature, which kinks at every railpad: with one element
            # per sleeper bay the contact force is off by ~5 % of the axle load at 250 km/h (Model
            # III), with two it is converged to 0.7 % (docs/interaction-validation.md)
            track = replace(track, rail_element_length=track.support.d_s / 2)

        def build():
            resource_guards.check_model_size(case, track, force=forced)
            return build_structure(case.bridge, track, cutoff_hz=case.analysis.cutoff_frequency)

        case, structure = self.model_and_step(case, structure, build)
        a = case.analysis
        notes = guards.speed_warnings(case)
        notes += guards.train_warnings(case)
        notes += guards.passage_warnings(case)
        guards.check_running_surface(case)
        resource_guards.check_resources(case, force=forced)  # before anything is built: cheap closed forms
        if structure is None:
            structure = build()
        integrator = make_integrator(a.integrator, a.integrator_parameters)
        critical = check_step(integrator, structure.system, a.dt)
        notes += guards.time_step_warnings(case, structure)
        notes += guards.structure_warnings(case, structure)
        notes += guards.track_warnings(case, structure)
        notes += guards.irregularity_warnings(case, structure)
        observation = output_observation(structure, case.outputs)
        notes += self.time_step_notes(case, structure)
        if structure.cutoff_hz < structure.frequencies[0]:
            notes.append(
                f"the acceleration cut-off {structure.cutoff_hz:.3g} Hz is below f1 = {structure.frequencies[0]:.3g} Hz: "
                "the filtered acceleration leaves out every mode (EN 1990 A2: max(30 Hz, 1.5 f1, f3)); is "
                "analysis.cutoff_frequency in Hz?"
            )
        vehicles, profile, entry = None, Profile.none(), None
        if case.interaction:
            vehicles = build_vehicle_system(structure.system, structure.running_dofs, case.train, case.train_model)
            # vehicles enter in the static equilibrium of an infinite track, not dropped from
            # rigid ground into the rail's deflection at the clamped model end (issue 15)
            entry = entry_correction(structure, track, case.train.offsets, vehicles.static_load)
            _check_vehicle_scheme(case, integrator, vehicles)
            if case.contact is not None:
                # the wheel on its Hertz spring (rail held), 187 Hz for the AVE S-103: measured on the
                # reference viaduct without track at 250 km/h against dt = 62.5 us, the smallest /
                # largest contact force at the deck end is 12 / 2.4 % off at dt = 0.5 ms (10 steps a
                # period), 2.2 / 0.8 % at 0.25 ms (21 steps), 0.5 / 0.1 % at 0.125 ms
                f_h = float(np.max(np.sqrt(case.contact.stiffness(vehicles.static_load) / vehicles.wheel_mass))) / (2 * math.pi)
                if a.dt > 1.0 / (20.0 * f_h):
                    notes.append(
                        f"dt = {a.dt:g} s gives fewer than 20 steps per period of a wheel on its Hertz spring ({f_h:.0f} Hz): "
                        f"contact forces at kinks and bumps are not converged; use dt <= {1.0 / (20.0 * f_h):.2g} s"
                    )
            if case.irregularity is not None:
                profile = case.irregularity.profile((float(structure.running_x[0]), float(structure.running_x[-1])))
        elif case.irregularity is not None:
            notes.append("the irregularity is ignored: moving loads do not follow the running surface")
        sections = section_plan(case, structure, notes)
        for note in notes:
            log.warning("%s", note)
        return Prepared(case, structure, integrator, observation, critical, vehicles, profile, tuple(notes), entry,
                        sections=sections, solver=self.name)

    def run(self, prepared: Prepared, speed_kmh: float) -> RunResult:
        """One passage, integrated alone (the one-lane case of the lockstep kernels)."""
        if prepared.vehicles is not None:
            return self._vehicle_run(prepared, speed_kmh)
        return self._integrate(prepared, [_loads(prepared, speed_kmh)], batch_width=1)[0]

    def run_many(self, prepared: Prepared, speeds_kmh) -> list[RunResult]:
        """The passages at ``speeds_kmh``: moving loads integrated together, lockstep groups
        of up to :data:`~railbridge.integrate.BATCH_WIDTH` speeds sharing every pass over
        the factored matrices (each result equals :meth:`run`'s to rounding: relative 1e-12
        in displacement, 1e-9 in acceleration; tests/test_batch.py); vehicles one at a time.
        ``compute_seconds`` of each result is its group's time shared in proportion to the
        steps."""
        if prepared.vehicles is not None:  # contact states differ between speeds: one passage at a time
            return [self._vehicle_run(prepared, v) for v in speeds_kmh]
        from ..integrate import BATCH_WIDTH

        passages = [_loads(prepared, v) for v in speeds_kmh]
        out = []
        # a lockstep batch at a time: the section forces' records are reduced to the forces at
        # the outputs and the grid's extremes before the next batch allocates its own
        for a in range(0, len(passages), BATCH_WIDTH):
            out.extend(self._integrate(prepared, passages[a:a + BATCH_WIDTH]))
        return out

    def lockstep_width(self, prepared: Prepared) -> int:
        from ..integrate import BATCH_WIDTH

        return 1 if prepared.vehicles is not None else BATCH_WIDTH

    def estimated_seconds(self, prepared: Prepared, speeds_kmh) -> float:
        """Rough integration time [s]: 1.1e-8 s per DOF and step (the lockstep kernels' cost
        on the development machine: 0.85 us/step for 80 DOFs, 3.4 us for 390), times 3.5 with
        vehicles (measured ratio of the interaction kernel)."""
        case = prepared.case
        steps = sum(passage(case, v).n_steps for v in speeds_kmh)
        per = 1.1e-8 * prepared.structure.n_dof * (3.5 if prepared.vehicles is not None else 1.0)
        return steps * per

    def describe(self, prepared: Prepared) -> str:
        return f"fe ({prepared.integrator.name}, dt = {prepared.case.analysis.dt:g} s)"

    def _integrate(self, p: Prepared, group: list[_Loads], batch_width: int | None = None) -> list[RunResult]:
        """One lockstep group of moving-load passages."""
        case = p.case
        t0 = time.perf_counter()
        kw = {} if batch_width is None else {"batch_width": batch_width}
        hists = p.integrator.integrate_many(
            p.structure.system, [q.forces for q in group], [q.state0 for q in group], case.analysis.dt,
            [q.passage.n_steps for q in group], p.observation, sections=_section_rows(p), **kw,
        )
        # the group's accelerations filtered side by side, its section forces completed: the
        # method's work, timed with the integration
        filtered = _lowpass_group(p, hists)
        forces = [_forces(p, h, q.forces, q.forces.values) for q, h in zip(group, hists)]
        elapsed = time.perf_counter() - t0
        total = sum(q.passage.n_steps for q in group) or 1
        return [run_result(p, q.passage, h, elapsed * q.passage.n_steps / total, filtered=a, forces=f)
                for q, h, a, f in zip(group, hists, filtered, forces)]

    def _vehicle_run(self, p: Prepared, speed_kmh: float) -> RunResult:
        """One passage of a train of vehicles in contact (:mod:`railbridge.interaction`)."""
        from ..interaction.stepping import integrate_vehicles
        from ..interaction.response import VehicleResponse

        case = p.case
        q = _loads(p, speed_kmh)
        f = q.forces
        t0 = time.perf_counter()
        hist = integrate_vehicles(
            p.integrator, p.vehicles, f.line_x, f.line_dofs, f.pos0, f.speed, p.profile,
            case.analysis.dt, q.passage.n_steps, p.observation, p.entry, case.contact, f.acceleration, _section_rows(p),
            line_kinks(case, p.profile),
        )  # fmt: skip
        forces = _forces(p, hist, f, hist.contact_force)
        vs = p.vehicles
        multibody = train_model(vs.model).car_bodies  # car-body points recorded, not sprung masses
        response = VehicleResponse(
            t=hist.t,
            window=vehicle_window(case),
            kinks=surface_kinks(case, p.profile),
            sprung_mass=vs.sprung_mass,
            positions0=f.pos0,
            speed=f.speed,
            static_load=vs.static_load,
            contact_force=hist.contact_force,
            sprung_acceleration=None if multibody else hist.sprung_acceleration,
            body_acceleration=hist.sprung_acceleration if multibody else None,
            body_points_x=f.pos0[0] - vs.recorded_x if multibody else None,
            hertz=case.contact is not None,
            acceleration=f.acceleration,
            state=hist.state,
            estimate=vs.estimate,
            spans=_span_edges(case) if multibody else (),
        )
        return run_result(p, q.passage, hist, time.perf_counter() - t0, response, forces=forces)


def _span_edges(case: Case) -> tuple[tuple[float, float], ...]:
    """Each span's ``(start, end)`` [m] for the car bodies' response span by span: a chain of
    decks (a viaduct, where it builds up span after span); empty otherwise."""
    b = case.bridge
    if not b.has_joints:
        return ()
    return tuple((float(a), float(e)) for a, e in zip(b.span_starts, b.span_ends))


def _check_vehicle_scheme(case: Case, integrator, vehicles) -> None:
    """Refuse an integrator that cannot carry vehicles on this case."""
    from ..integrate import spectral_radius

    if case.track is not None and spectral_radius(integrator, 1e4) > NONDISSIPATIVE:
        # measured: Newmark's average acceleration at dt = 1 ms lets the wheels chatter
        # without bound on the rail of Models I-III (a fine rail mesh has modes far above
        # 1/dt that the moving contacts pump, docs/interaction-validation.md); any
        # numerical damping of those modes (HHT alpha = -0.01 suffices) removes it
        raise CaseError(
            f"{integrator.name} {dataclasses.asdict(integrator)} does not damp unresolved high "
            "frequencies (spectral radius 1 at large omega dt): with vehicles on a track model "
            "the rail's high modes, pumped by the moving wheel contacts, then grow into contact "
            "chatter. Use a dissipative scheme: integrator = \"hht-alpha\" (alpha = -0.05), "
            "\"generalized-alpha\", \"bathe\", \"wilson-theta\", or newmark with gamma > 0.5",
            key="analysis.integrator",
        )
    if integrator.critical_omega_dt() < math.inf and not np.all(vehicles.wheel_mass > 0):
        raise CaseError(
            f"{integrator.name} is explicit: every wheel needs a mass (wheel_mass > 0) to be "
            "integrated without a solve; use an implicit integrator or give wheel masses",
            key="analysis.integrator",
        )


def _loads(p: Prepared, speed_kmh: float) -> _Loads:
    """The moving forces of a passage on the running line and the state at t = 0."""
    from ..fe.shape import add_moving_forces
    from ..integrate.banded import cholesky_solve_inplace, factor

    s = p.structure
    q = passage(p.case, speed_kmh)
    forces = MovingForces(s.running_x, s.running_dofs, q.pos0, q.loads, q.speed, q.acceleration)
    # initial acceleration from equilibrium at t = 0 (zero unless an axle sits inside an element)
    f0 = np.zeros(s.n_dof)
    add_moving_forces(0.0, forces.line_x, forces.line_dofs, forces.pos0, forces.values, q.speed, f0)
    if np.any(f0):
        cholesky_solve_inplace(factor(s.system.mass), f0)
    return _Loads(q, forces, State(np.zeros(s.n_dof), np.zeros(s.n_dof), f0))


def _lowpass_group(p: Prepared, hists) -> list:
    """The accelerations of a lockstep group low-passed to the cut-off, side by side
    (:func:`~railbridge.post.filters.lowpass_batch`: each the bits of its own
    :func:`~railbridge.post.filters.lowpass`); a response that is not finite is left to
    :func:`~railbridge.solvers.base.run_result`, which refuses it."""
    from ..post.filters import lowpass_batch

    if not all(np.all(np.isfinite(h.acceleration)) for h in hists):
        return [None] * len(hists)
    return lowpass_batch([h.acceleration for h in hists], p.case.analysis.dt, p.structure.cutoff_hz)


def _section_rows(p: Prepared):
    """The state functionals the kernels record for the section forces (None without)."""
    return None if p.sections is None else p.sections.sections.rows


def _forces(p: Prepared, hist, forces: MovingForces, values):
    """The passage's :class:`~railbridge.fe.section_forces.InternalForces` (None without
    sections): the kernel's records plus the axle terms."""
    if p.sections is None:
        return None
    return p.sections.forces(hist.sections, forces.pos0, forces.speed, p.case.analysis.dt, values, forces.acceleration)
