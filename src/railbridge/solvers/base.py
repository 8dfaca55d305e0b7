"""The contract every solution method keeps, and what its members share.

A solution method ("solver") is an instance of a subclass of :class:`Solver`, registered by
name in :data:`railbridge.solvers.SOLVERS` and chosen by ``[analysis] solver``.  Everything
above the solvers -- :mod:`railbridge.solve`, sweeps, studies, the design check, fleets, the
output files, figures and reports -- talks to a solver through this contract only, so that a
new method is one module in :mod:`railbridge.solvers` and one entry in the registry.

The contract (in the manner of ``scipy.integrate.OdeSolver``):

1. ``name`` -- the value of ``[analysis] solver`` that selects the method.
2. ``reads`` -- the ``[analysis]`` keys the method reads beyond those every method reads
   (``dt``, ``speeds_kmh``, ``free_vibration``, ``cutoff_frequency``, ``internal_forces``):
   the case reader refuses or warns about keys the chosen method would ignore.
3. ``histories`` -- True when the method computes time histories; False for peak estimates
   (:meth:`run_many` then refuses and callers take :meth:`maxima`).  ``estimate`` -- None for
   a method that solves the model; for an estimate, what its peaks leave out (a check that
   needs what is left out says "not checked" rather than take the estimate).
4. ``scope(case) -> Refusal | None`` -- why the method cannot run ``case`` (a sentence that
   names the remedy, and the case-file key to blame), or None.  Light: the case reader calls
   it, so it imports nothing numerical.
5. ``prepare(case, structure=None, *, force=None) -> Prepared`` -- the speed-independent
   set-up (model, modes, factorisations, observation), after the plausibility and resource
   guards (:mod:`railbridge.guards`); refuses what :meth:`scope` refuses.
6. ``run_many(prepared, speeds_kmh) -> list[RunResult]`` (and ``run(prepared, speed_kmh)``
   for one) -- one passage per speed [km/h], in the given order, each on the time grid ``t_i = i dt`` from the train's entry
   (:mod:`railbridge.passage`).  A passage's result does not depend on the other speeds of
   the call (resumed sweeps are bit for bit those of uninterrupted ones).
7. ``maxima(prepared, speeds_kmh, n_full=None) -> list[PassageMaxima]`` -- the envelope rows
   of those passages without keeping their histories: every output in full, or the first
   ``n_full`` in full and of the others (a deck grid) the row of the largest filtered
   acceleration.  The same numbers as the rows of :meth:`run_many`'s results.
8. ``lockstep_width(prepared) -> int`` -- how many speeds the method integrates together;
   sweeps cut their speeds into batches of this width.
9. ``estimated_seconds(prepared, speeds_kmh) -> float`` -- a rough compute time, to decide
   whether worker processes pay.
10. ``describe(prepared) -> str`` -- one line naming the method as it ran (terminal, check.json).
11. ``summary(prepared) -> dict`` -- what ``summary.json`` says of the method beyond the
    ``analysis`` block (nothing for the time integration and the modal recursion).
12. ``fast_maxima`` -- True when :meth:`maxima` costs less than :meth:`run_many` because it
    never forms the histories (the modal kernels); False when it is :meth:`run_many`
    reduced (the default :meth:`maxima`), so that a sweep that keeps few histories takes
    :meth:`run_many` and holds the histories it keeps rather than integrate them again.
13. ``reuses_model(case, structure) -> bool`` -- whether a model a caller built (the design
    check's bare deck) is the one :meth:`prepare` would build, so that it may be shared.

Every method returns the same :class:`RunResult` (or :class:`PassageMaxima`), so post/, io/,
plot/ and report/ never ask which method ran.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..errors import CaseError, NotImplementedFeatureError
from ..model.profile import Profile
from ..model.time_step import (FE_STEPS_PER_CUTOFF, WARN_STEPS_PER_CUTOFF, auto_time_step,
                               steps_per_cutoff_period)

if TYPE_CHECKING:
    from ..fe.section_forces import InternalForces, SectionPlan
    from ..fe.structure import Structure
    from ..integrate.base import Observation
    from ..interaction.entry import EntryCorrection
    from ..interaction.response import VehicleResponse, VehicleSummary
    from ..interaction.vehicle_system import VehicleSystem
    from ..model.case import Case
    from ..passage import Passage

__all__ = ["Solver", "Refusal", "Prepared", "RunResult", "PassageMaxima", "SOLVER_KEY", "output_observation", "warm_up",
           "no_internal_forces", "section_plan", "torsion_plan", "run_result", "grid_top"]

log = logging.getLogger(__name__)

#: Case-file key of the solver choice, named by every refusal of a method.
SOLVER_KEY = "analysis.solver"


@dataclass(frozen=True)
class Refusal:
    """Why a method cannot run a case: ``reason`` (a sentence naming the remedy) and the
    case-file ``key`` to blame."""

    reason: str
    key: str = SOLVER_KEY

    def error(self, source: str | None = None) -> CaseError:
        return CaseError(self.reason, key=self.key, source=source)


@dataclass(frozen=True)
class Prepared:
    """Speed-independent part of a case, built once by a solver's ``prepare``.

    Attributes
    ----------
    case : Case
    structure : Structure
        The finite-element model of the case (every method has one: the modal recursion
        superposes its modes, the single-mode estimates report it).
    integrator : object
        How the method steps: an :class:`~railbridge.integrate.base.Integrator` (``"fe"``), the
        :class:`~railbridge.modal.solver.ModalRecursion`, a single-mode method; a frozen
        dataclass of its parameters with ``name`` (summary.json's ``integrator`` and
        ``integrator_parameters``).
    observation : Observation
        One row per output point (vertical displacement of its layer), over the structure's
        DOFs.
    critical_dt : float
        Stability limit of the stepping for this structure [s] (inf if unconditional).
    vehicles : VehicleSystem or None
        Structure + vehicle DOFs, for trains of vehicles (:mod:`railbridge.model.train_models`).
    profile : Profile
        Irregularity of the running surface (zero without one).
    warnings : tuple of str
        Everything suspicious about the case that ``prepare`` logged (time step, unit slips,
        speeds, track settings; :mod:`railbridge.guards`), for summary.json.
    entry : EntryCorrection or None
        Vehicles: the per-axle correction that lets them enter the modelled track in static
        equilibrium (:mod:`railbridge.interaction.entry`).
    setup : object
        What only the solver that prepared it reads (the modal basis; the single-mode span).
    sections : SectionPlan or None
        The sections where the deck's bending moments and shears are computed (the output
        points and the deck grid, :mod:`railbridge.fe.section_forces`) and the static
        passage of the train; None without them (:func:`no_internal_forces`).
    solver : str
        The registry name of the method that prepared it (never ``"auto"``).
    torsion : TorsionPlan or None
        A deck with torsion: the torsional moments and deck twists a run records
        (:mod:`railbridge.fe.torsion`); None otherwise.
    """

    case: Case
    structure: Structure
    integrator: Any
    observation: Observation
    critical_dt: float
    vehicles: VehicleSystem | None = None
    profile: Profile = Profile.none()
    warnings: tuple[str, ...] = ()
    entry: EntryCorrection | None = None
    setup: Any = None
    sections: SectionPlan | None = None
    solver: str = "fe"
    torsion: Any = None

    @property
    def method(self) -> "Solver":
        """The registry member that prepared this (:data:`railbridge.solvers.SOLVERS`)."""
        from . import get_solver

        return get_solver(self.solver)

    @property
    def modal(self):
        """The modal basis of a ``"modal"`` set-up (:class:`~railbridge.modal.basis.ModalBasis`),
        else None."""
        return self.method.basis(self)


@dataclass(frozen=True)
class RunResult:
    """Histories of one passage.

    Attributes
    ----------
    speed_kmh : float
    dt : float
        [s].
    t : float64 (n_steps + 1,)
        [s]; t = 0 when the leading axle enters the model (the left support, or the start
        of the left approach with a track; sprung-mass vehicles on a track, and moving loads
        onto an elastic left support, start up to one step before it,
        :func:`railbridge.passage.start_position`).
    points : tuple of str
        Output names, in column order.
    x : float64 (n_points,)
        Output positions [m].
    displacement : float64 (n_steps + 1, n_points)
        Deck deflection [m], positive downward.
    acceleration : float64 (n_steps + 1, n_points)
        Deck acceleration filtered to ``cutoff_hz`` [m/s^2].
    acceleration_raw : float64 (n_steps + 1, n_points)
        Unfiltered [m/s^2].
    cutoff_hz : float
    t_last_axle_off : float
        When the last axle leaves the bridge [s].
    compute_seconds : float
        Wall time of the time integration (set-up excluded).
    vehicles : VehicleResponse or None
        Contact forces and sprung-mass accelerations (sprung-mass vehicles only).
    forces : InternalForces or None
        Bending moments and shears of the deck (:mod:`railbridge.fe.section_forces`).
    torsion : TorsionResult or None
        A deck with torsion: torsional moments and the deck twist (:mod:`railbridge.fe.torsion`).
    """

    speed_kmh: float
    dt: float
    t: np.ndarray
    points: tuple[str, ...]
    x: np.ndarray
    displacement: np.ndarray
    acceleration: np.ndarray
    acceleration_raw: np.ndarray
    cutoff_hz: float
    t_last_axle_off: float
    compute_seconds: float
    vehicles: VehicleResponse | None = None
    forces: InternalForces | None = None
    torsion: Any = None

    @property
    def n_steps(self) -> int:
        return self.t.size - 1


@dataclass(frozen=True)
class PassageMaxima:
    """The envelope rows of one passage without its histories (:meth:`Solver.maxima`).

    Attributes
    ----------
    speed_kmh : float
    rows : tuple of dict
        :func:`railbridge.post.envelopes.run_maxima` rows of the fully reported outputs, in
        output order.
    grid : dict or None
        Of the outputs after those (a deck grid), the row of the largest filtered
        acceleration, the first of equal ones; None without such outputs.  Its displacement
        and raw acceleration are NaN where the method does not compute them there.
    compute_seconds : float
        Wall time of the method for this passage (set-up excluded) [s].
    n_steps : int
        Time steps of the passage (0 for a method without time stepping).
    vehicles : VehicleSummary or None
        The vehicle extremes (trains of vehicles).
    forces : InternalForces or None
        The deck's bending moments and shears: histories at the fully reported outputs and
        the extremes over the deck grid.
    torsion : TorsionResult or None
        A deck with torsion: its torsional moments and twist (:mod:`railbridge.fe.torsion`).
    """

    speed_kmh: float
    rows: tuple[dict, ...]
    grid: dict | None = None
    compute_seconds: float = 0.0
    n_steps: int = 0
    vehicles: VehicleSummary | None = None
    forces: InternalForces | None = None
    torsion: Any = None


class Solver:
    """Base class of the solution methods (the contract: module docstring)."""

    name: ClassVar[str] = ""
    reads: ClassVar[tuple[str, ...]] = ()
    histories: ClassVar[bool] = True
    estimate: ClassVar[str | None] = None
    fast_maxima: ClassVar[bool] = False
    #: Steps per period of the acceleration cut-off of the method's automatic time step
    #: (:mod:`railbridge.model.time_step`); 0 for a method that takes no time steps.
    steps_per_cutoff: ClassVar[int] = FE_STEPS_PER_CUTOFF
    #: A given step with fewer steps per cut-off period is warned about, with the largest
    #: error of the peak deck acceleration measured below it (benchmarks/timestep_study.py).
    warn_steps_per_cutoff: ClassVar[int] = WARN_STEPS_PER_CUTOFF
    time_step_error: ClassVar[str] = "1 % (1.5 % at 5 steps)"

    def scope(self, case: Case) -> Refusal | None:
        """Why this method cannot run ``case``, or None (item 4 of the contract)."""
        return None

    def check_scope(self, case: Case, source: str | None = None) -> None:
        """Raise the :class:`~railbridge.errors.CaseError` of :meth:`scope`, if any."""
        why = self.scope(case)
        if why is not None:
            raise why.error(source)

    def prepare(self, case: Case, structure: Structure | None = None, *, force: bool | None = None) -> Prepared:
        raise NotImplementedError

    def run(self, prepared: Prepared, speed_kmh: float) -> RunResult:
        """One passage (:meth:`run_many` of one speed, unless the method has a faster path)."""
        return self.run_many(prepared, [speed_kmh])[0]

    def run_many(self, prepared: Prepared, speeds_kmh) -> list[RunResult]:
        raise NotImplementedFeatureError(
            f"solver = {self.name!r} computes peak values, no histories: no run of it has histories.nc, spectra or "
            "history figures; use solver = \"modal\" (exact, moving loads on the bare deck) or \"fe\" for them",
            key=SOLVER_KEY)

    def maxima(self, prepared: Prepared, speeds_kmh, n_full: int | None = None) -> list[PassageMaxima]:
        """The default: the rows of :meth:`run_many`'s histories (a lockstep batch at a time,
        so that only one batch's histories are held)."""
        from ..post.envelopes import run_maxima

        n = len(prepared.case.outputs) if n_full is None else n_full
        speeds = list(speeds_kmh)
        width = self.lockstep_width(prepared)
        out = []
        for a in range(0, len(speeds), width):
            for r in self.run_many(prepared, speeds[a:a + width]):
                rows = run_maxima(r)
                summary = None if r.vehicles is None else r.vehicles.summarize()
                out.append(PassageMaxima(r.speed_kmh, tuple(rows[:n]), grid_top(rows[n:]), r.compute_seconds,
                                         r.n_steps, summary, r.forces, r.torsion))
        return out

    def lockstep_width(self, prepared: Prepared) -> int:
        return 1

    def estimated_seconds(self, prepared: Prepared, speeds_kmh) -> float:
        return 0.0

    def describe(self, prepared: Prepared) -> str:
        return self.name

    def summary(self, prepared: Prepared) -> dict:
        return {}

    def basis(self, prepared: Prepared):
        """The modal basis a set-up superposes (None unless the method is modal)."""
        return None

    def reuses_model(self, case: Case, structure: Structure) -> bool:
        """Whether ``structure``, built by a caller (the design check's bare deck of the
        case's bridge and cut-off), is the model :meth:`prepare` would build for ``case``,
        so that the caller may pass it in and every train shares it (item 13 of the
        contract).  False by default: the method builds its own."""
        return False

    def model_and_step(self, case: Case, structure: Structure | None, build) -> tuple[Case, Structure | None]:
        """``(case, structure)`` ready for the guards that need a time step: where the case
        leaves the step to the method (``dt = "auto"``) the model is built first (``build()``,
        after the unit checks, which need no step) and the case gets the method's automatic
        step (:meth:`with_time_step`); else both as given."""
        if case.analysis.dt is not None or not self.steps_per_cutoff:
            return case, structure
        from .. import guards

        guards.check_units(case)
        structure = structure or build()
        return self.with_time_step(case, structure), structure

    def with_time_step(self, case: Case, structure: Structure) -> Case:
        """``case`` with the method's automatic time step where it has none (``dt = "auto"``):
        :func:`~railbridge.model.time_step.auto_time_step` of the structure's acceleration
        cut-off."""
        if case.analysis.dt is not None or not self.steps_per_cutoff:
            return case
        dt = auto_time_step(structure.cutoff_hz, self.steps_per_cutoff)
        log.info("%s: dt = %g s (automatic: %d steps per period of the %.1f Hz cut-off)", self.name, dt,
                 self.steps_per_cutoff, structure.cutoff_hz)
        return replace(case, analysis=replace(case.analysis, dt=dt))

    def time_step_notes(self, case: Case, structure: Structure) -> list[str]:
        """A note when the case's step resolves the acceleration cut-off too coarsely for
        this method (fewer than :attr:`warn_steps_per_cutoff` steps a period)."""
        dt, fc = case.analysis.dt, structure.cutoff_hz
        n = steps_per_cutoff_period(dt, fc)
        if not self.warn_steps_per_cutoff or n >= self.warn_steps_per_cutoff:
            return []
        return [f"dt = {dt:g} s gives {n:.1f} steps per period of the {fc:.1f} Hz acceleration cut-off (fewer than "
                f"{self.warn_steps_per_cutoff}): the peak deck acceleration may be off by up to "
                f"{self.time_step_error} (benchmarks/timestep_study.py); dt = \"auto\" takes "
                f"{auto_time_step(fc, self.steps_per_cutoff):g} s"]


def warm_up() -> None:
    """Start numba: import it and make one compiled call (a cached kernel of the filter, which
    every method runs), so that the typing tables numba builds on its first call -- about
    0.5 s, once per process, whatever the kernel -- are built at a command's start-up with its
    imports, and the sweep stage after it is charged only with the kernels a run loads (each
    from numba's cache when first called, a few ms)."""
    import numpy as np

    from ..post.filter_kernels import carve

    carve(np.empty(4), 0, 2, 2)


def grid_top(rows: list[dict]) -> dict | None:
    """Of ``rows`` the one with the largest filtered acceleration (the first of equal ones),
    None when there are none."""
    return max(rows, key=lambda r: r["max_acceleration_ms2"]) if rows else None


def output_observation(structure: Structure, outputs) -> Observation:
    """The observation rows of ``outputs`` (:class:`~railbridge.model.analysis.OutputPoint`),
    one per point, over the structure's DOFs."""
    from ..integrate.base import Observation

    rows = [structure.observe(o.layer, o.x) if o.side is None and o.y == 0.0 else
            structure.observe(o.layer, o.x, o.side, o.y) for o in outputs]
    width = max(r[0].shape[1] for r in rows)
    if any(r[0].shape[1] != width for r in rows):  # a deck with torsion's rows of 6 beside track layers' of 4
        rows = [(np.pad(i, ((0, 0), (0, width - i.shape[1]))), np.pad(w, ((0, 0), (0, width - w.shape[1]))))
                for i, w in rows]
    return Observation(np.concatenate([r[0] for r in rows]), np.concatenate([r[1] for r in rows]))


def no_internal_forces(case: Case, structure: Structure) -> str | None:
    """Why a run of ``case`` has no bending moments and shears, or None when it has them."""
    if not case.analysis.internal_forces:
        return "[analysis] internal_forces = false"
    off = [o.name for o in case.outputs if not 0.0 <= o.x <= structure.bridge.length]
    if off:
        return (f"output point(s) {', '.join(off)} lie off the deck (on an approach), where the deck has no section; "
                "keep the output points on the deck for them")
    return None


def section_plan(case: Case, structure: Structure, notes: list | None = None) -> SectionPlan | None:
    """The sections of the deck (:func:`railbridge.fe.section_forces.section_plan`), None
    where :func:`no_internal_forces` gives a reason (added to ``notes`` unless the case
    asked for none)."""
    why = no_internal_forces(case, structure)
    if why is not None:
        if notes is not None and case.analysis.internal_forces:
            notes.append(f"bending moments and shears are not computed: {why}")
        return None
    from ..fe.section_forces import section_plan as plan

    return plan(structure, [o.x for o in case.outputs], case.train.offsets, case.train.loads)


def torsion_plan(case: Case, structure: Structure):
    """The :class:`~railbridge.fe.torsion.TorsionPlan` of a deck with torsion (torques at the
    output points and the deck grid, the twist of every 3 m window), None otherwise."""
    if not structure.has_torsion:
        return None
    from ..fe.torsion import torsion_plan as plan

    return plan(structure, [o.x for o in case.outputs])


def run_result(p: Prepared, passage: Passage, hist, seconds: float, vehicles=None, filtered=None,
               forces=None, torsion=None) -> RunResult:
    """``hist`` (the observed histories of ``passage``) as a :class:`RunResult`;
    ``filtered``: its acceleration already low-passed to the cut-off (the modal solver's),
    else it is filtered here.  A response that is not finite is refused (FloatingPointError)."""
    from ..post.filters import lowpass

    case = p.case
    a = case.analysis
    finite = np.all(np.isfinite(hist.displacement)) and np.all(np.isfinite(hist.acceleration))
    if vehicles is not None:
        finite = finite and np.all(np.isfinite(vehicles.contact_force))
    if not finite:
        raise FloatingPointError(
            f"the response at {passage.speed_kmh:g} km/h is not finite: the integration diverged "
            f"({p.integrator.name}, dt = {a.dt:g} s)"
        )
    return RunResult(
        speed_kmh=passage.speed_kmh,
        dt=a.dt,
        t=hist.t,
        points=tuple(o.name for o in case.outputs),
        x=np.array([o.x for o in case.outputs]),
        displacement=hist.displacement,
        acceleration=lowpass(hist.acceleration, a.dt, p.structure.cutoff_hz) if filtered is None else filtered,
        acceleration_raw=hist.acceleration,
        cutoff_hz=p.structure.cutoff_hz,
        t_last_axle_off=passage.t_last_axle_off,
        compute_seconds=seconds,
        vehicles=vehicles,
        forces=forces,
        torsion=torsion,
    )

