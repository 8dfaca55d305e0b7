"""The solution methods behind one contract (:mod:`.base`) and their registry.

======================  ===========================================  ===========================
``[analysis] solver``   member                                       what it computes
======================  ===========================================  ===========================
``"fe"``                :class:`~.fe.FESolver`                       time integration of the
                                                                     finite-element model
                                                                     (any track, any train)
``"modal"``             :class:`~.modal.ModalSolver`                 exact modal recursion,
                                                                     moving loads on the bare deck
``"der"``, ``"lir"``    :class:`~.single_mode.SingleModeSolver`      single-mode peak estimates
                                                                     (EN 1991-2 Annex E)
======================  ===========================================  ===========================

``"auto"`` (a case that does not say) is resolved once, by :func:`resolve`: the time
integration for run, sweep and study; the fastest exact method that covers the case for the
design check.  Importing this package is light (the case reader asks the members' scopes);
the members import their numerics when they prepare a run.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .base import SOLVER_KEY, PassageMaxima, Prepared, Refusal, RunResult, Solver
from .fe import FESolver
from .modal import ModalSolver
from .single_mode import SingleModeSolver

if TYPE_CHECKING:
    from ..model.case import Case

__all__ = ["SOLVERS", "AUTO", "get_solver", "resolve", "Solver", "Prepared", "RunResult", "PassageMaxima", "Refusal",
           "SOLVER_KEY"]

#: The solution methods by ``[analysis] solver`` name.
SOLVERS: dict[str, Solver] = {s.name: s for s in (FESolver(), ModalSolver(), SingleModeSolver("der"),
                                                  SingleModeSolver("lir"))}
#: The case's solver when the file does not name one.
AUTO = "auto"
#: Tried in this order where the design check resolves ``"auto"``: the first whose scope
#: covers the case (exact methods only: the single-mode estimates are never chosen for it).
CHECK_PREFERENCE = ("modal", "fe")


def get_solver(name: str) -> Solver:
    """The member called ``name`` (CaseError naming the valid ones)."""
    from ..errors import CaseError

    try:
        return SOLVERS[name]
    except KeyError:
        raise CaseError(f"unknown solver {name!r}; expected one of {', '.join(map(repr, (AUTO, *SOLVERS)))}",
                        key=SOLVER_KEY) from None


def resolve(case: Case, purpose: str = "run") -> str:
    """The method that runs ``case``: its ``[analysis] solver`` when the file names one; for
    ``"auto"`` the time integration (``purpose = "run"``: run, sweep, study, so that old
    cases give old results), or for ``purpose = "check"`` the first of
    :data:`CHECK_PREFERENCE` whose scope covers the case."""
    if case.analysis.solver != AUTO:
        return case.analysis.solver
    if purpose == "check":
        # none covering it: the time integration, whose preparation then refuses it with its reason
        return next((n for n in CHECK_PREFERENCE if SOLVERS[n].scope(case) is None), "fe")
    return "fe"
