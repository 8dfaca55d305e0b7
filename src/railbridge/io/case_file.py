"""Case files (TOML) in: parsing and validation into :class:`~railbridge.model.case.Case`.

Every key is documented in the README.  Errors name the file, the key path and what was
expected; unknown keys are refused with the list of allowed ones.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from ..errors import CaseError
from ..model.case import Case
from ..model.train_models import TRAIN_MODELS as _MODELS
from ..solvers import AUTO, SOLVERS
from ..tables import Table
from .analysis_table import parse_analysis, parse_outputs, parse_speeds
from .bridge_table import parse_bridge
from .design_table import parse_design
from .lines_file import parse_case_lines, parse_trains
from .report_table import parse_report
from .track_table import parse_track
from .train_table import parse_train

__all__ = ["load_case", "parse_case", "read_toml", "parse_speeds", "parse_report"]


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file, turning I/O and syntax problems into :class:`CaseError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError("file not found", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(f"cannot read the file ({exc})", source=str(path)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        hint = (" (a CSV file: an inventory of bridges is run by `railbridge fleet`)"
                if path.suffix.lower() == ".csv" else "")
        raise CaseError(f"not valid TOML: {exc}{hint}", source=str(path)) from None


def load_case(path: str | Path, *, for_check: bool = False) -> Case:
    """Read and validate a case file.

    Relative train-file paths are resolved against the case file's folder.  ``for_check``:
    read it for ``railbridge check``, which runs the ``[design]`` trains and not the
    ``[train]``: a ``[train]`` without the data of its vehicle model is then not refused
    (:func:`parse_case`).
    """
    path = Path(path)
    return parse_case(read_toml(path), source=str(path), base_dir=path.parent, for_check=for_check)


def parse_case(data: dict[str, Any], *, source: str | None = None, base_dir: str | Path = ".",
               for_check: bool = False) -> Case:
    """Validate a parsed case dictionary (the TOML structure) into a :class:`Case`.

    ``for_check`` (a case with a ``[design]`` table, read for ``railbridge check``): a
    ``[train]`` without the data of its model (``model = "multibody"`` without cars) is not
    refused; a design train that has the data stands in for it
    (:func:`railbridge.checks.trains.check_stand_in`), as the check runs the design trains
    only."""
    if "bridge" not in data and ("axis" in data or "case" in data):
        raise CaseError("this is a study file, not a case file (it has case = ... and [[axis]], no [bridge]): run it "
                        "with `railbridge study FILE --out DIR`", source=source)
    top = Table(data, "", source)
    title = top.string("title", "untitled case")
    bridge = parse_bridge(top)
    lenient = for_check and isinstance(data.get("design"), dict)
    parsed = parse_trains(top, lambda t: parse_train(top, Path(base_dir), lenient, t))
    train, train_model, contact, _ = parsed[0]
    track, irregularity = parse_track(top, Path(base_dir))
    lines, runs, track, irregularity = parse_case_lines(top, Path(base_dir), track, irregularity,
                                                        [(q[0], q[3]) for q in parsed])
    analysis = parse_analysis(top)
    outputs = parse_outputs(top, bridge, track, lines)
    design = parse_design(top)
    report = parse_report(top)
    from .fatigue_file import parse_fatigue
    from .uncertainty_file import parse_uncertainty

    fatigue = parse_fatigue(top, Path(base_dir), bridge, outputs, train_model)
    uncertainty = parse_uncertainty(top, irregularity, _MODELS[train_model].vehicles)
    top.finish()
    if lenient:
        from ..checks.trains import check_stand_in  # the check's trains: only when reading for it

        try:
            train, train_model = check_stand_in(train, train_model, design, Path(base_dir), bridge)
        except CaseError as exc:
            raise CaseError(exc.detail, key=exc.key, source=source) from None
        if not _MODELS[train_model].vehicles:
            contact = None  # no design train has vehicles: no contact to model
    with top.building():  # the rules across tables (outputs on their layer, each name once, ...) are Case's
        case = Case(title, bridge, train, analysis, outputs, train_model, track, irregularity, design, report, contact,
                    fatigue, uncertainty, lines, runs)
    if analysis.solver != AUTO:  # the method named must cover the case (a light check: no numerics)
        SOLVERS[analysis.solver].check_scope(case, source)
    elif not lenient:  # the time integration's scope (vehicles off the deck axis without a track, several trains)
        SOLVERS["fe"].check_scope(case, source)
    return case
