"""Study files (TOML): a set of cases varied along named axes, run over a speed range.

Format::

    title = "Reference study"
    description = "free text"                   # optional
    reference = "reference-study"               # optional: compare with the reference study
    speeds_kmh = { start = 140, stop = 300, step = 5 }   # optional: else the case's
    spectrum_speed_kmh = 140                    # optional: speed of the spectra (default lowest)
    case = "viaduct.toml"                       # the base case: a file (relative to the study),
                                                # a top-level key, so before the first [table];
                                                # or inline as [case.bridge], [case.train], ...

    [refine]                                    # optional: bisect around every envelope peak
    tolerance_kmh = 0.5                         # until its speed is known to this [km/h]

    [execution]                                 # optional (the command line overrides it)
    workers = 2                                 # local processes (default: all cores)
    scheduler = "tcp://host:8786"               # or a Dask distributed scheduler

    [report]                                    # optional title block of the report, all
    project = "..."                             # optional: project, bridge, engineer, checker,
                                                # revision, date (over the base case's [report])

    [[axis]]                                    # one or two axes
    name = "loading"
    key = "train.model"                         # a case-file key path
    values = ["moving-loads", "sprung-mass"]
    labels = ["moving loads", "interaction"]    # optional, default the values

Every combination of axis values is the base case with ``key = value`` set (tables are
created as needed), validated as a case file before anything runs.  The report's title block
is the base case's ``[report]`` table with the study's ``[report]`` keys over it; the study
records the SHA-256 of the study file and of the base case file as written.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import CaseError
from ..model.case import Case
from ..model.limits import MIN_REFINE_KMH
from ..tables import Table
from ..model.report import ReportInfo
from .case_file import parse_case, parse_report, parse_speeds, read_toml

__all__ = ["Axis", "StudyCase", "Study", "load_study", "parse_study"]

_ID = re.compile(r"[^A-Za-z0-9_.-]+")


@dataclass(frozen=True)
class Axis:
    """One varied setting: ``key`` (case-file key path) takes each of ``values``."""

    name: str
    key: str
    values: tuple
    labels: tuple[str, ...]


@dataclass(frozen=True)
class StudyCase:
    """One combination of axis values.

    Attributes
    ----------
    id : str
        Folder name under ``cases/``: the values joined by ``__``.
    coords, labels : dict
        Axis name -> value, and -> its label.
    data : dict
        The case-file dictionary of this combination.
    case : Case
        It, validated.
    digest : str
        Hash of ``data``, the speeds and the refinement: a finished case with the same digest
        is not run again.
    """

    id: str
    coords: dict
    labels: dict
    data: dict
    case: Case
    digest: str


@dataclass(frozen=True)
class Study:
    """A parsed study file (module docstring)."""

    title: str
    description: str
    reference: str | None
    axes: tuple[Axis, ...]
    cases: tuple[StudyCase, ...]
    speeds_kmh: tuple[float, ...]
    tolerance_kmh: float | None
    spectrum_speed_kmh: float
    source: str
    workers: int | None = None
    scheduler: str | None = None
    report: ReportInfo | None = None  # the title block: the base case's [report], the study's over it
    inputs: tuple[tuple[str, str], ...] = ()  # (file name, SHA-256 of its bytes): study file, base case file

    def manifest(self) -> dict:
        """The JSON-ready description written to ``study.json``."""
        return {
            "title": self.title,
            "description": self.description,
            "reference": self.reference,
            "axes": [{"name": a.name, "key": a.key, "values": list(a.values), "labels": list(a.labels)} for a in self.axes],
            "speeds_kmh": list(self.speeds_kmh),
            "refinement": None if self.tolerance_kmh is None else {"tolerance_kmh": self.tolerance_kmh},
            "spectrum_speed_kmh": self.spectrum_speed_kmh,
            "report": None if self.report is None else self.report.as_dict(),
            "inputs": [{"file": f, "sha256": h} for f, h in self.inputs],
        }


def load_study(path: str | Path) -> Study:
    """Read and validate a study file and every case it describes."""
    path = Path(path)
    study = parse_study(read_toml(path), source=str(path), base_dir=path.parent)
    return dataclasses.replace(study, inputs=((path.name, file_sha256(path)), *study.inputs))


def file_sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes as written (the input digest of the reports)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _set(data: dict, key: str, value: Any) -> None:
    """``data[key] = value`` for a dotted key path; a part ``name[i]`` is the i-th table of an
    array of tables (``trains[1].meet_at_m``), which must exist."""
    import re

    parts = key.split(".")
    d = data
    for p in parts[:-1]:
        m = re.fullmatch(r"(.+)\[(\d+)\]", p)
        if m:
            arr = d.get(m.group(1))
            i = int(m.group(2))
            if not isinstance(arr, list) or i >= len(arr) or not isinstance(arr[i], dict):
                n = len(arr) if isinstance(arr, list) else 0
                raise ValueError(f"'{p}': the base case has {n} [[{m.group(1)}]] table(s)")
            d = arr[i]
            continue
        d = d.setdefault(p, {})
        if not isinstance(d, dict):
            raise ValueError(f"'{p}' is not a table")
    d[parts[-1]] = value


def parse_study(data: dict, *, source: str | None = None, base_dir: str | Path = ".") -> Study:
    """Validate a parsed study dictionary (the TOML structure) into a :class:`Study`."""
    base_dir = Path(base_dir)
    top = Table(data, "", source)
    if "case" not in data and "axis" not in data and ("bridge" in data or "train" in data):
        raise CaseError("this is a case file, not a study file (it has [bridge] / [train] and no case = ... nor "
                        "[[axis]]): run it with `railbridge sweep` (or run, check, info), or write a study file "
                        "whose case = ... names it", source=source)
    title = top.string("title")
    description = top.string("description", "")
    reference = top.string("reference", None, choices=("reference-study",)) if top.has("reference") else None
    if "case" not in data:
        given = data.get("axis")
        misplaced = [f"axis[{i}]" for i, t in enumerate(given if isinstance(given, list) else [])
                     if isinstance(t, dict) and "case" in t]
        misplaced += [name for name, t in data.items() if isinstance(t, dict) and "case" in t]
        if misplaced:  # TOML puts a key written after a [table] header into that table
            raise top.error("case", f"this key is required at the top level, but it was found in "
                            f"[{misplaced[0]}]: move `case = ...` above the first [table] of the file")
    raw_case = top.raw("case", required=True)
    inputs: tuple[tuple[str, str], ...] = ()  # (file name, SHA-256) of the files read
    if isinstance(raw_case, str):
        case_path = base_dir / raw_case
        base = read_toml(case_path)
        case_base_dir = case_path.parent
        inputs = ((case_path.name, file_sha256(case_path)),)
    elif isinstance(raw_case, dict):
        base, case_base_dir = copy.deepcopy(raw_case), base_dir
    else:
        raise top.error("case", f"expected a case file path or a [case] table, got {raw_case!r}")
    axes = _axes(top)
    speeds = parse_speeds(top.raw("speeds_kmh"), top.error, "speeds_kmh") if top.has("speeds_kmh") else None
    tolerance = None
    r = top.sub("refine")
    if r is not None:
        tolerance = r.number("tolerance_kmh", 0.5, unit="km/h", positive=True)
        if tolerance < MIN_REFINE_KMH:
            raise r.error("tolerance_kmh", f"must be at least {MIN_REFINE_KMH:g} km/h (a finer refinement changes no "
                                           f"result and need not end), got {tolerance:g}")
        r.finish()
    spectrum = top.number("spectrum_speed_kmh", None, unit="km/h", positive=True) if top.has("spectrum_speed_kmh") else None
    workers = scheduler = None
    e = top.sub("execution")
    if e is not None:
        workers = e.integer("workers", None, minimum=1) if e.has("workers") else None
        scheduler = e.string("scheduler", None) if e.has("scheduler") else None
        if scheduler is not None:
            from ..executors import check_scheduler_address

            try:
                scheduler = check_scheduler_address(scheduler)
            except CaseError as exc:
                raise e.error("scheduler", exc.detail) from None
        e.finish()
    report = parse_report(top)
    top.finish()
    cases = []
    for combo in itertools.product(*[range(len(a.values)) for a in axes]):
        d = copy.deepcopy(base)
        coords, labels = {}, {}
        for a, i in zip(axes, combo):
            try:
                _set(d, a.key, a.values[i])
            except ValueError as exc:
                raise CaseError(f"cannot set {a.key!r}: {exc}", key=f"axis.{a.name}.key", source=source) from None
            coords[a.name], labels[a.name] = a.values[i], a.labels[i]
        if speeds is not None:
            _set(d, "analysis.speeds_kmh", list(speeds))
        cid = "__".join(_ID.sub("-", str(a.values[i])) for a, i in zip(axes, combo))
        where = f"{source or 'study'} (case {cid}: " + ", ".join(f"{k} = {v!r}" for k, v in coords.items()) + ")"
        case = parse_case(d, source=where, base_dir=case_base_dir)
        # the [report] title block changes no result: a new revision does not rerun the cases
        run_data = {k: v for k, v in d.items() if k != "report"}
        digest = hashlib.sha256(json.dumps([run_data, tolerance], sort_keys=True, default=str).encode()).hexdigest()[:16]
        cases.append(StudyCase(cid, coords, labels, d, case, digest))
    all_speeds = cases[0].case.analysis.speeds_kmh
    return Study(
        title=title,
        description=description,
        reference=reference,
        axes=axes,
        cases=tuple(cases),
        speeds_kmh=tuple(all_speeds),
        tolerance_kmh=tolerance,
        spectrum_speed_kmh=spectrum if spectrum is not None else float(min(all_speeds)),
        source=source or "",
        workers=workers,
        scheduler=scheduler,
        report=(cases[0].case.report or ReportInfo()).merged(report) if (report or cases[0].case.report) else None,
        inputs=inputs,
    )


def _axes(top: Table) -> tuple[Axis, ...]:
    if not top.has("axis"):
        raise top.error("axis", "give one or two [[axis]] tables (name, key, values)")
    tables = top.tables("axis")
    if not 1 <= len(tables) <= 2:
        raise top.error("axis", f"a study varies one or two axes, got {len(tables)}")
    axes = []
    for t in tables:
        name = t.string("name")
        key = t.string("key")
        values = t.raw("values", required=True)
        if not isinstance(values, list) or not values:
            raise t.error("values", f"must be a non-empty list, got {values!r}")
        if len({json.dumps(v, sort_keys=True) for v in values}) != len(values):
            raise t.error("values", f"values must be distinct, got {values!r}")
        labels = t.raw("labels", [str(v) for v in values])
        if not isinstance(labels, list) or len(labels) != len(values) or not all(isinstance(x, str) for x in labels):
            raise t.error("labels", f"must be a list of {len(values)} strings, one per value")
        t.finish()
        axes.append(Axis(name, key, tuple(values), tuple(labels)))
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise top.error("axis", f"axis names must differ, got {names}")
    return tuple(axes)
