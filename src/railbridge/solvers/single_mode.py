"""``solver = "der"`` and ``"lir"``: the single-mode estimates of EN 1991-2 Annex E (ERRI D214).

Closed forms of the first bending mode of one simply supported span under the train's axle
loads (:mod:`railbridge.single_mode`): peak values per speed, no time history.  They screen
peak accelerations and under-estimate displacements (the resonant part only, no
quasi-static part): every output of them says so (:data:`~railbridge.single_mode.SINGLE_MODE_NOTE`).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from ..model.limits import force_requested
from .base import PassageMaxima, Prepared, Refusal, Solver, grid_top, output_observation

if TYPE_CHECKING:
    from ..fe.structure import Structure
    from ..model.case import Case

__all__ = ["SingleModeSolver", "SingleModeEstimate"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SingleModeEstimate:
    """What stands in for the time integrator of a single-mode estimate
    (``Prepared.integrator``): the method and the mode it keeps.

    Attributes
    ----------
    name : str
        ``"der"`` or ``"lir"``.
    f0_hz : float
        First bending frequency of the simply supported span, ``(pi / 2 L^2) sqrt(EI / m)`` [Hz].
    damping_ratio : float
        Of that mode [-].
    """

    name: str
    f0_hz: float
    damping_ratio: float

    def critical_omega_dt(self, zeta: float = 0.0) -> float:
        """No time stepping: no stability limit."""
        return math.inf


def eccentric_refusal(case: Case, method: str) -> Refusal | None:
    """Why a single-mode estimate cannot take ``case`` off the deck axis, or None: its one
    mode is the first bending mode under loads on the axis, and an eccentric line, output or
    mass, or a second train, brings in the torsional modes and the other train's loads."""
    where = [f"line {ln.name!r} at y = {ln.y:g} m" for ln in case.line_list if ln.y != 0.0]
    where += [f"output {o.name!r} at y = {o.y:g} m" for o in case.outputs if o.y != 0.0]
    if case.bridge.eccentric_masses:
        where.append("point masses off the deck axis")
    if where:
        return Refusal(f"solver {method!r} is a single-mode estimate of the first bending mode under loads on the deck "
                       f"axis; here {', '.join(where)} twist the deck, whose torsional modes it leaves out: use "
                       "solver = \"fe\" or \"modal\" (both include torsion)")
    if len(case.train_runs) > 1:
        return Refusal(f"solver {method!r} estimates one train; here {len(case.train_runs)} trains run on the deck: "
                       "use solver = \"fe\" or \"modal\"")
    if any(r.direction != "forward" or r.delay_s != 0.0 for r in case.train_runs):
        return Refusal(f"solver {method!r} estimates one train entering at t = 0 in +x; give the train no direction "
                       "or delay_s, or use solver = \"fe\" or \"modal\"")
    return None


class SingleModeSolver(Solver):
    """DER or LIR (module docstring)."""

    histories: ClassVar[bool] = False
    steps_per_cutoff: ClassVar[int] = 0  # closed forms: no time step
    estimate: ClassVar[str | None] = ("a single-mode estimate: the resonant part of the first mode only, displacements "
                                      "under-estimated (no quasi-static part), no higher modes, no internal forces")

    def __init__(self, name: str):
        self.name = name

    def scope(self, case: Case) -> Refusal | None:
        from ..single_mode import single_mode_refusal

        if case.analysis.train_acceleration != 0.0:
            return Refusal(f"a train that accelerates or brakes runs with solver = \"fe\" only (the {self.name} "
                           "solver's loads move at constant speed)", key="analysis.train_acceleration")
        eccentric = eccentric_refusal(case, self.name)
        if eccentric is not None:
            return eccentric
        why = single_mode_refusal(case, self.name)
        return None if why is None else Refusal(why)

    def prepare(self, case: Case, structure: Structure | None = None, *, force: bool | None = None) -> Prepared:
        """The span's first mode (and the finite-element model the summary describes), after
        the speed and unit-slip guards; no time step, so none of its guards."""
        from .. import guards, resource_guards
        from ..fe.structure import build_structure
        from ..single_mode import damping_ratio_at

        self.check_scope(case)
        notes = guards.speed_warnings(case)
        notes += guards.train_warnings(case)
        if structure is None:
            resource_guards.check_model_size(case, None, force=force_requested(force))
            structure = build_structure(case.bridge, None, cutoff_hz=case.analysis.cutoff_frequency)
        notes += guards.structure_warnings(case, structure)
        for note in notes:
            log.warning("%s", note)
        b = case.bridge
        f0 = b.simply_supported_frequency(1, b.spans[0])
        method = SingleModeEstimate(self.name, f0, damping_ratio_at(b.damping, f0))
        return Prepared(case, structure, method, output_observation(structure, case.outputs), math.inf,
                        warnings=tuple(notes), solver=self.name)

    def maxima(self, prepared: Prepared, speeds_kmh, n_full: int | None = None) -> list[PassageMaxima]:
        """The estimates' rows (:func:`railbridge.single_mode.single_mode_rows`) at every
        output; beyond ``n_full`` the one of the largest acceleration."""
        from ..single_mode import single_mode_rows

        case = prepared.case
        speeds = [float(v) for v in speeds_kmh]
        if not speeds:
            return []
        n_out = len(case.outputs)
        n = n_out if n_full is None else n_full
        t0 = time.perf_counter()
        rows = single_mode_rows(case, speeds, self.name)
        each = (time.perf_counter() - t0) / len(speeds)
        out = []
        for i, v in enumerate(speeds):
            own = rows[i * n_out:(i + 1) * n_out]
            out.append(PassageMaxima(v, tuple(own[:n]), grid_top(own[n:]), each))
        return out

    def describe(self, prepared: Prepared) -> str:
        m = prepared.integrator
        return (f"{self.name} (single-mode estimate of the first mode, f0 = {m.f0_hz:.3g} Hz, damping "
                f"{100 * m.damping_ratio:.3g} %: resonant part only)")

    def summary(self, prepared: Prepared) -> dict:
        from ..single_mode import SINGLE_MODE_NOTE

        return {"solver": self.name, "method": SINGLE_MODE_NOTE}
