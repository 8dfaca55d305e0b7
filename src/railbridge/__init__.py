"""railbridge: dynamic analysis of railway bridges under high-speed trains.

The public API::

    load_case(path) -> Case
    run(case, speed_kmh) -> RunResult
    maxima(case, speeds_kmh) -> list[PassageMaxima] (the envelope rows without histories, every method)
    sweep(case, speeds_kmh=None) -> SweepResult
    SOLVERS (the solution methods of ``[analysis] solver``, :mod:`railbridge.solvers`)
    build_structure(bridge) -> Structure
    lm71_deflection(structure, x) -> LM71Result
    library.get_train(name), library.load_train_file(path)
    Vehicles, CosineIrregularity, PointsIrregularity, RandomIrregularity (model data)
    load_study(path) -> Study; run_study(study, out) -> StudyOutcome; write_report(out) -> Path
    design_check(case) -> dict (EN 1990 A2 / EN 1991-2 checks of a case with a [design] table)
    read_inventory(path) -> Inventory; plan_fleet(inventory, out, FleetSettings(...)) -> FleetPlan;
        run_fleet(plan) -> FleetOutcome (``railbridge fleet``)
    der_signature, lir_signature (train signatures), signature_wavelengths, hslm_envelope,
        assess_train (EN 1991-2 Annex E: is a train covered by HSLM?)

A run of sprung-mass vehicles carries ``RunResult.vehicles`` (contact forces, sprung-mass
accelerations, separations; see :mod:`railbridge.interaction.response`).

The names are loaded on first use (PEP 562 module ``__getattr__``): ``import railbridge``
costs next to nothing, and numba, scipy, xarray, dask and matplotlib are imported only by
the functions that compute or write results, so that the CLI starts at once and a case file
is validated without them.
"""

# (no ``from __future__ import annotations``: it would bind the name ``annotations`` here)
import importlib as _importlib
import sys as _sys
import types as _types
from typing import TYPE_CHECKING as _TYPE_CHECKING

from .errors import CaseError, RailbridgeError, UnstableStepError

__version__ = "0.1.0"

#: public name -> (module relative to this package, attribute; None: the module itself)
_LAZY: dict[str, tuple[str, str | None]] = {
    "library": (".library", None),
    "load_case": (".io.case_file", "load_case"),
    "parse_case": (".io.case_file", "parse_case"),
    "run": (".solve", "run"),
    "maxima": (".solve", "maxima"),
    "prepare": (".solve", "prepare"),
    "SOLVERS": (".solvers", "SOLVERS"),
    "sweep": (".sweep", "sweep"),
    "build_structure": (".fe.structure", "build_structure"),
    "lm71_deflection": (".fe.static", "lm71_deflection"),
    "Vehicles": (".model.vehicles", "Vehicles"),
    "CosineIrregularity": (".model.irregularity", "CosineIrregularity"),
    "PointsIrregularity": (".model.irregularity", "PointsIrregularity"),
    "RandomIrregularity": (".model.irregularity", "RandomIrregularity"),
    "load_study": (".io.study_file", "load_study"),
    "run_study": (".study", "run_study"),
    "write_report": (".report.html", "write_report"),
    "design_check": (".checks.design", "design_check"),
    "read_inventory": (".io.inventory_file", "read_inventory"),
    "FleetSettings": (".fleet", "FleetSettings"),
    "plan_fleet": (".fleet", "plan_fleet"),
    "run_fleet": (".fleet", "run_fleet"),
    "der_signature": (".single_mode", "der_signature"),
    "lir_signature": (".single_mode", "lir_signature"),
    "signature_wavelengths": (".checks.annex_e", "signature_wavelengths"),
    "hslm_envelope": (".checks.annex_e", "hslm_envelope"),
    "assess_train": (".checks.annex_e", "assess_train"),
}

__all__ = ["__version__", *_LAZY, "RailbridgeError", "CaseError", "UnstableStepError"]


def __getattr__(name: str):
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    obj = _importlib.import_module(module, __name__)
    if attr is not None:
        obj = getattr(obj, attr)
    globals()[name] = obj  # resolved once; later look-ups do not come back here
    return obj


def __dir__() -> list[str]:
    # the public names and the package's own subpackages, not this file's helpers
    own = {n for n, v in globals().items() if isinstance(v, _types.ModuleType) and not n.startswith("_")
           and v.__name__ == f"{__name__}.{n}"}
    return sorted(set(__all__) | own)


class _Package(_types.ModuleType):
    """This package's module type: ``railbridge.sweep`` stays the function.

    The import system binds a loaded submodule on its package (``railbridge.sweep = <module
    railbridge.sweep>``) whichever code imported it; the public name ``sweep`` is the function
    of that module, as it was when this file imported everything eagerly.
    """

    def __setattr__(self, name: str, value) -> None:
        own = isinstance(value, _types.ModuleType) and value.__name__ == f"{__name__}.{name}"
        if own and _LAZY.get(name, ("", None))[1] == name:
            value = getattr(value, name)
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package

if _TYPE_CHECKING:  # for type checkers and IDEs: the names as if imported eagerly
    from . import library
    from .checks.annex_e import assess_train, hslm_envelope, signature_wavelengths
    from .checks.design import design_check
    from .fleet import FleetSettings, plan_fleet, run_fleet
    from .io.inventory_file import read_inventory
    from .single_mode import der_signature, lir_signature
    from .fe.static import lm71_deflection
    from .fe.structure import build_structure
    from .io.case_file import load_case, parse_case
    from .io.study_file import load_study
    from .study import run_study
    from .model.irregularity import CosineIrregularity, PointsIrregularity, RandomIrregularity
    from .model.vehicles import Vehicles
    from .report.html import write_report
    from .solve import maxima, prepare, run
    from .solvers import SOLVERS
    from .sweep import sweep
