"""Whole-inventory dynamic compatibility checks: ``railbridge fleet``.

Every valid bridge of an inventory (:mod:`railbridge.io.inventory_file`) becomes a
:class:`~railbridge.model.case.Case` with a ``[design]`` table (:func:`bridge_case`), and is
checked by the very function ``railbridge check`` runs,
:func:`railbridge.checks.design.design_check`: the EN 1991-2 6.4.4 decision, the static part,
and when required every train from 40 m/s to 1.2 x the line speed with the envelope peaks
refined, the deck acceleration over the whole deck, the deflection and comfort checks.  The
same bridge written as a case file (:func:`railbridge.io.fleet_files.case_toml`, which the
fleet writes beside each record) gives the same numbers under ``railbridge check``.

One bridge is one task of an executor (:mod:`railbridge.executors`: this process, local
processes or a Dask cluster); the task is deterministic and runs with one BLAS thread, so the
records do not depend on where or in which order they ran.  Each finished bridge is written
at once, atomically, to ``DIR/bridges/`` with the digest of its settings
(:func:`fleet_digest`); a rerun into the same folder reuses every record whose digest is
unchanged and checks only the rest (:func:`plan_fleet`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from . import library
from .errors import CaseError
from .io.inventory_file import Inventory, InventoryBridge, RowError
from .model.analysis import Analysis
from .model.bridge import Bridge, RatioDamping
from .model.case import Case
from .model.design import DesignSettings
from .model.eurocode import (
    ACCELERATION_LIMIT_BALLASTED,
    ACCELERATION_LIMIT_DIRECT_FASTENING,
    code_damping_ratio,
)

__all__ = ["FleetSettings", "FleetPlan", "FleetOutcome", "bridge_case", "bridge_trains", "fleet_digest",
           "check_bridge", "plan_fleet", "run_fleet", "train_rows", "bridge_summary", "counts", "n0_band",
           "write_fleet_files", "DEFAULT_TRAINS", "HSLM_MIN_SPAN", "NO_DYNAMIC", "FLEET_COLUMNS", "BRIDGE_COLUMNS",
           "REJECTED_COLUMNS"]

log = logging.getLogger(__name__)

#: The trains of a fleet check unless ``--trains`` says otherwise: HSLM-A1..A10 and the ICE2.
DEFAULT_TRAINS = ("HSLM", "ICE2")
#: EN 1991-2 6.4.6.1.1: HSLM-A applies to simply supported spans from 7 m; below, HSLM-B
#: (:mod:`railbridge.checks.hslm_b`), which ``railbridge check`` runs for ``"HSLM"`` there.
HSLM_MIN_SPAN = 7.0
#: Bumped when a record's content changes meaning: older records are then recomputed.
#: 2: rows with ids, Φ3 by default, every row over the whole deck, HSLM-B (issue 22).
RECORD_FORMAT = "railbridge fleet record 2"


@dataclass(frozen=True)
class FleetSettings:
    """What every bridge of a fleet check shares.

    Attributes
    ----------
    trains : tuple of str
        ``"HSLM"`` (HSLM-A1..A10), library names (``railbridge trains``) or train files
        (absolute paths: workers must read them).
    step_kmh : float
        Speed step of the series of speeds [km/h] (``[design] step_kmh``).
    refine_kmh : float or None
        Envelope peaks bisected to this [km/h]; None: not refined (``[design] refine_kmh``).
    dt : float
        Time step [s] (``[analysis] dt``; 1 ms as the bundled check examples).
    free_vibration : float
        Time after the last axle [s] (``[analysis] free_vibration``).
    screen : bool
        The verdicts only (``railbridge fleet --screen``;
        :func:`railbridge.checks.design.design_check`'s ``screen``): the trains run the
        likeliest to fail first, each stopped at its first passage above the acceleration
        limit, until one fails (the bridge fails: the trains after it are not run); no static
        train deflections or dynamic factors.  Every bridge's verdict, and that of every train
        run, is the full check's; a failing train's acceleration is the first exceedance found
        (a lower bound).
    """

    trains: tuple[str, ...] = DEFAULT_TRAINS
    step_kmh: float = 5.0
    refine_kmh: float | None = 0.5
    dt: float = 0.001
    free_vibration: float = 1.0
    screen: bool = False

    def __post_init__(self):
        object.__setattr__(self, "trains", tuple(self.trains))
        for name in ("step_kmh", "refine_kmh", "dt", "free_vibration"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, bool) and isinstance(v, (int, float)):
                object.__setattr__(self, name, float(v))
        if not self.trains or not all(isinstance(t, str) and t for t in self.trains):
            raise ValueError(f"trains must list at least one train name, got {self.trains!r}")
        if len(set(self.trains)) != len(self.trains):
            raise ValueError(f"a train is listed twice: {list(self.trains)}")
        if not (math.isfinite(self.step_kmh) and self.step_kmh > 0):
            raise ValueError(f"step_kmh must be > 0 km/h, got {self.step_kmh}")
        if self.refine_kmh is not None and not (math.isfinite(self.refine_kmh) and self.refine_kmh > 0):
            raise ValueError(f"refine_kmh must be > 0 km/h or None, got {self.refine_kmh}")
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt must be > 0 s, got {self.dt}")
        if not (math.isfinite(self.free_vibration) and self.free_vibration >= 0):
            raise ValueError(f"free_vibration must be >= 0 s, got {self.free_vibration}")
        if not isinstance(self.screen, bool):
            raise ValueError(f"screen must be True or False, got {self.screen!r}")


def bridge_trains(bridge: InventoryBridge, settings: FleetSettings) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(trains, notes)``: the design trains of ``bridge`` (the fleet's), and a note where
    ``"HSLM"`` means HSLM-B: on a simply supported span below :data:`HSLM_MIN_SPAN`
    (EN 1991-2 6.4.6.1.1), whose N and d come from a single unverified tabulation of Figure
    6.14 (:mod:`railbridge.checks.hslm_b`)."""
    trains = settings.trains
    if bridge.continuous or bridge.span >= HSLM_MIN_SPAN or "HSLM" not in trains:
        return trains, ()
    return trains, (f"HSLM as HSLM-B: a simply supported span of {bridge.span:g} m < {HSLM_MIN_SPAN:g} m "
                    "(EN 1991-2 6.4.6.1.1; N and d from an unverified tabulation of Figure 6.14)",)


def _analysis(settings: FleetSettings, speeds) -> Analysis:
    """The ``[analysis]`` of every bridge: Newmark average acceleration, the solver the
    package chooses by default (``railbridge check`` picks the modal solver where it can),
    no internal forces: the screening's verdict rests on the deck acceleration and
    deflections, and the moment and shear comparison with LM71 (a second modal pass per
    passage, 4.4 times the screening's cost) belongs to the design of one bridge
    (``railbridge check`` on its case file, with ``internal_forces`` removed)."""
    return Analysis("newmark", {}, settings.dt, tuple(speeds), settings.free_vibration, None, internal_forces=False)


def bridge_case(bridge: InventoryBridge, settings: FleetSettings, *, source: str = "inventory") -> Case:
    """The case ``railbridge check`` would read for ``bridge``: the deck (``E = EI``,
    ``I = 1 m^4``: only the product enters a beam without track), damping from the row or
    EN 1991-2 Table 6.6, mid-span outputs, and the ``[design]`` table (line speed, track
    form, :func:`bridge_trains`, speeds from 40 m/s to 1.2 x the line speed).

    Raises
    ------
    CaseError
        When the row's values make no case (located by row, through ``source``).
    """
    L = bridge.span
    if bridge.damping_ratio is not None:
        # the source names no file or row: moving the file or its rows must not change the digest
        damping = RatioDamping(bridge.damping_ratio, None, source="inventory damping_ratio")
    else:
        damping = RatioDamping(code_damping_ratio(bridge.bridge_type, L), None,
                               source=f"EN 1991-2 Table 6.6, {bridge.bridge_type}, L = {L:g} m")
    k = bridge.support_stiffness
    support = () if k is None else (k,) * (len(bridge.spans) + 1)
    trains, _ = bridge_trains(bridge, settings)
    try:
        deck = Bridge(bridge.spans, bridge.EI, 1.0, bridge.mass, damping, support, None, bridge.bridge_type)
        design = DesignSettings(bridge.line_speed_kmh, bridge.track, trains, None, settings.step_kmh,
                                settings.refine_kmh)
        first = trains[0]
        train = library.load_train_file(first) if first.endswith(".toml") else library.get_train(
            "HSLM-A1" if first == "HSLM" else first)
        return Case(bridge.id, deck, train, _analysis(settings, design.speeds_kmh()), Case.midspan_outputs(deck),
                    design=design)
    except (ValueError, KeyError) as exc:
        raise CaseError(getattr(exc, "detail", str(exc)), key=f"row {bridge.row}", source=source) from None


def fleet_digest(case: Case, trains, screen: bool = False) -> str:
    """Digest of everything that decides a bridge's record: the case's
    :func:`~railbridge.io.case_digest.settings_digest` (bridge, first train, analysis, outputs,
    library versions), its ``[design]`` table, the design trains themselves (a train file's
    contents count) and :data:`RECORD_FORMAT`."""
    from .io.case_digest import canonical, settings_digest

    data = {"case": settings_digest(case), "design": canonical(case.design), "trains": canonical(list(trains)),
            "format": RECORD_FORMAT}
    if screen:  # a screened record holds the verdicts only (the full check's digest is unchanged)
        data["screen"] = True
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def _plain(obj):
    """``obj`` as it reads back from JSON (numpy scalars as Python numbers, tuples as lists),
    so a record in memory equals the record on disk."""
    def default(o):
        if hasattr(o, "item"):
            return o.item()
        if hasattr(o, "tolist"):
            return o.tolist()
        raise TypeError(f"not JSON serialisable: {type(o).__name__}")

    return json.loads(json.dumps(obj, default=default))


class _Kept(logging.Handler):
    """Keeps the messages of warnings (and worse) for the record; passes lower levels on to
    the root logger's handlers (``-v``)."""

    def __init__(self):
        super().__init__(logging.DEBUG)
        self.messages: list[str] = []

    def emit(self, record):
        if record.levelno >= logging.WARNING:
            self.messages.append(record.getMessage())
            return
        for h in logging.getLogger().handlers:
            if record.levelno >= h.level:
                h.handle(record)


@contextlib.contextmanager
def _warnings_kept():
    """The warnings railbridge logs meanwhile, kept in a list instead of printed: a fleet
    reports them per bridge (bridges.csv) instead of interleaving thousands on the terminal."""
    logger = logging.getLogger("railbridge")
    kept, propagate = _Kept(), logger.propagate
    logger.addHandler(kept)
    logger.propagate = False
    try:
        yield kept.messages
    finally:
        logger.removeHandler(kept)
        logger.propagate = propagate


def check_bridge(case: Case, bridge: InventoryBridge, digest: str, notes: tuple[str, ...] = (),
                 screen: bool = False) -> dict:
    """One bridge's record (the task an executor runs): :func:`design_check` of ``case`` in
    this process (``screen``: verdicts only, :attr:`FleetSettings.screen`), or the reason it
    could not be checked (``status = "not checked"``)."""
    from .checks.design import design_check, design_trains

    t0, c0 = time.perf_counter(), time.process_time()
    record = {"format": RECORD_FORMAT, "id": bridge.id, "row": bridge.row, "digest": digest, "status": "done",
              "reason": None, "key": None, "inventory": bridge.values(), "notes": list(notes),
              "warnings": list(bridge.warnings)}
    try:
        record["trains"] = [t.name for t in design_trains(case.design, Path("."), bridge=case.bridge)]
        with _warnings_kept() as warned:
            result = design_check(case, screen=screen)
        record["warnings"] += [w for w in dict.fromkeys(warned) if w not in record["warnings"]]
    except CaseError as exc:
        # the keys of the case-file form of the bridge: its E I is the row's EI_Nm2 (I = 1 m^4)
        reason = exc.detail if exc.key in (None, "design.trains") else \
            f"{exc.detail} (case key {exc.key}; the case has E = EI_Nm2, I = 1 m^4)"
        if bridge.warnings:  # the row's own unit hints, in its columns' names
            reason += "; the row: " + "; ".join(bridge.warnings)
        record.update(status="not checked", reason=reason, key=exc.key, result=None)
    else:
        for k in ("generated", "envelopes", "case_file"):
            result.pop(k, None)
        record["result"] = result
    record["seconds"] = time.perf_counter() - t0  # wall time of the task, and its CPU time (this process)
    record["cpu_seconds"] = time.process_time() - c0
    return _plain(record)


# --- the per-train and per-bridge rows of fleet.csv and bridges.csv --------------------------------------------------


def _limit(track: str) -> float:
    return ACCELERATION_LIMIT_BALLASTED if track == "ballasted" else ACCELERATION_LIMIT_DIRECT_FASTENING


NO_DYNAMIC = "no dynamic analysis needed"


def train_rows(record: dict) -> list[dict]:
    """The rows of ``fleet.csv`` of one checked bridge: one per train, in train order.

    ``utilisation`` and ``verdict`` are those of the EN 1990 A2.4.4.2.1 deck-acceleration
    check (:func:`~railbridge.checks.eurocode.acceleration_check`) for that train alone;
    without a dynamic analysis the train's values are empty and its verdict
    :data:`NO_DYNAMIC`."""
    from .checks.eurocode import acceleration_check

    res = record.get("result")
    if record.get("status") != "done" or res is None:
        return []
    track = record["inventory"]["track"]
    runs = {r["train"]: r for r in res["runs"]}
    dyn = "required" if res["decision"]["required"] else "not required"
    screened = res.get("screened") or {}
    rows = []
    for name in record["trains"]:
        r = runs.get(name)
        row = {"id": record["id"], "train": name, "max_acceleration_ms2": None, "speed_kmh": None, "utilisation": None,
               "verdict": f"not run: the bridge fails on {screened['decided_by']}" if name in screened.get("not_run", ())
               else NO_DYNAMIC, "acceleration_limit_ms2": _limit(track), "dynamic_analysis": dyn,
               "point_max_acceleration": None, "x_max_acceleration_m": None, "max_displacement_m": None,
               "speed_max_displacement_kmh": None, "phi_dyn": None, "damping_ratio": None, "n_speeds": None,
               "model": None, "solver": None}
        if r is not None:
            c = acceleration_check(r["max_acceleration_ms2"], ballasted=track == "ballasted",
                                   speed_kmh=r["speed_max_acceleration_kmh"])
            row.update(max_acceleration_ms2=r["max_acceleration_ms2"], speed_kmh=r["speed_max_acceleration_kmh"],
                       utilisation=c.utilisation, verdict=c.status, point_max_acceleration=r["point_max_acceleration"],
                       x_max_acceleration_m=r["x_max_acceleration_m"], max_displacement_m=r["max_displacement_m"],
                       speed_max_displacement_kmh=r["speed_max_displacement_kmh"], phi_dyn=r["phi_dyn"],
                       damping_ratio=r["damping_ratio_f1"], n_speeds=r["n_speeds"], model=r["model"],
                       solver=r.get("solver"))
        rows.append(row)
    return rows


def n0_band(n0: float | None, span: float) -> tuple[float | None, float | None, str]:
    """``(lower, upper, where)``: the EN 1991-2 Figure 6.10 limits for ``span`` [m] and where
    ``n0`` lies: ``"below"``, ``"within"``, ``"above"``, or ``"outside 4-100 m"``."""
    from .checks.eurocode import n0_limits

    if not 4.0 <= span <= 100.0:
        return None, None, "outside 4-100 m"
    lim = n0_limits(span)
    if n0 is None:
        return lim.lower, lim.upper, ""
    return lim.lower, lim.upper, "below" if n0 < lim.lower else "above" if n0 > lim.upper else "within"


def bridge_summary(record: dict) -> dict:
    """The row of ``bridges.csv`` of one bridge: n0 and its Figure 6.10 band (the longest
    span; the figure is drawn for simply supported spans), the decision, the governing train
    (largest deck acceleration), the utilisations of the acceleration, deflection and comfort
    checks, the bridge's utilisation (the largest of the checks made) and verdict."""
    from .checks.rows import find_row

    inv = record["inventory"]
    spans = [float(s) for s in inv["spans_m"].split("+")]
    res = record.get("result")
    row = {"id": record["id"], "row": record["row"], "spans_m": inv["spans_m"], "span_m": max(spans),
           "continuous": "yes" if len(spans) > 1 else "no", "n0_hz": None, "n0_lower_hz": None, "n0_upper_hz": None,
           "n0_band": "", "dynamic_analysis": None, "governing_train": None, "max_acceleration_ms2": None,
           "speed_kmh": None, "acceleration_limit_ms2": _limit(inv["track"]), "acceleration_utilisation": None,
           "deflection_utilisation": None, "comfort_utilisation": None, "utilisation": None, "governing_check": None,
           "verdict": "not checked", "track": inv["track"], "line_speed_kmh": float(inv["line_speed_kmh"]),
           "damping_ratio": None, "trains": " ".join(record.get("trains") or []),
           "notes": "; ".join([*record.get("notes", []), *record.get("warnings", [])]
                              + ([record["reason"]] if record.get("reason") else []))}
    lo, hi, band = n0_band(None, max(spans))
    row.update(n0_lower_hz=lo, n0_upper_hz=hi)
    if record.get("status") != "done" or res is None:
        return row
    n0 = res["bridge"]["f1_hz"]
    row.update(n0_hz=n0, n0_band=n0_band(n0, max(spans))[2], damping_ratio=res["bridge"]["damping_ratio"],
               dynamic_analysis="required" if res["decision"]["required"] else "not required",
               verdict="pass" if res["passed"] else "fail")
    if res["runs"]:
        worst = max(res["runs"], key=lambda r: r["max_acceleration_ms2"])
        row.update(governing_train=worst["train"], max_acceleration_ms2=worst["max_acceleration_ms2"],
                   speed_kmh=worst["speed_max_acceleration_kmh"])
    checks = res["checks"]
    for col, id in (("acceleration_utilisation", "deck-acceleration"), ("deflection_utilisation", "deflection"),
                    ("comfort_utilisation", "comfort-deflection")):
        c = find_row(checks, id)
        row[col] = None if c is None else c["utilisation"]
    made = [c for c in checks if c["kind"] == "serviceability" and c["status"] in ("pass", "fail")
            and c["utilisation"] is not None]
    if made:
        g = max(made, key=lambda c: c["utilisation"])
        row.update(utilisation=g["utilisation"], governing_check=f"{g['clause']} {g['quantity']}")
    return row


# --- the driver ------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FleetPlan:
    """What a fleet run has to do: every valid bridge's case and digest, the records reused
    from an earlier run into the same folder, and the bridges still to check.

    Attributes
    ----------
    inventory : Inventory
    settings : FleetSettings
    out : Path
    cases : tuple of Case or None
        Per bridge of ``inventory.bridges`` (None: the row makes no case, see ``rejected``).
    digests : tuple of str or None
    notes : tuple of tuple of str
    reused : dict
        Bridge id -> record finished before with the same digest.
    todo : tuple of int
        Indices into ``inventory.bridges`` of the bridges to check.
    rejected : tuple of RowError
        The inventory's rejected rows, and the bridges whose row makes no case.
    discarded : int
        Records in the folder made with other settings (recomputed).
    """

    inventory: Inventory
    settings: FleetSettings
    out: Path
    cases: tuple
    digests: tuple
    notes: tuple
    reused: dict
    todo: tuple[int, ...]
    rejected: tuple[RowError, ...]
    discarded: int = 0


def plan_fleet(inventory: Inventory, out: str | Path, settings: FleetSettings) -> FleetPlan:
    """Build every bridge's case and digest and look for its record in ``out/bridges``."""
    from .checks.design import design_trains
    from .io.fleet_files import read_record

    out = Path(out)
    cases, digests, notes, rejected = [], [], [], list(inventory.rejected)
    reused, todo, discarded = {}, [], 0
    for i, b in enumerate(inventory.bridges):
        try:
            case = bridge_case(b, settings, source=inventory.source)
        except CaseError as exc:
            cases.append(None), digests.append(None), notes.append(())
            rejected.append(RowError(inventory.source, b.row, b.id, None, exc.detail))
            continue
        digest = fleet_digest(case, design_trains(case.design, Path("."), bridge=case.bridge), settings.screen)
        cases.append(case), digests.append(digest), notes.append(bridge_trains(b, settings)[1])
        rec = read_record(out, b.id)
        if rec is not None and rec.get("digest") == digest and rec.get("format") == RECORD_FORMAT:
            reused[b.id] = rec | {"row": b.row}  # the same bridge may have moved in the file
        else:
            discarded += rec is not None
            todo.append(i)
    return FleetPlan(inventory, settings, out, tuple(cases), tuple(digests), tuple(notes), reused, tuple(todo),
                     tuple(sorted(rejected, key=lambda e: e.row)), discarded)


@dataclass(frozen=True)
class FleetOutcome:
    """A finished fleet run.

    Attributes
    ----------
    records : tuple of dict
        Every checked bridge's record, in inventory order (reused ones included).
    ran : tuple of str
        Ids checked in this run.
    reused : tuple of str
        Ids whose record was reused.
    failed : dict
        Id -> error of the bridges whose computation failed (no record written; rerun to retry).
    rejected : tuple of RowError
        Rejected rows and bridges not checked, with the reason.
    seconds : float
        Wall time of the run [s].
    files : dict
        Name -> path of the files written (fleet.csv, bridges.csv, rejected.csv, fleet.json).
    """

    records: tuple
    ran: tuple[str, ...]
    reused: tuple[str, ...]
    failed: dict
    rejected: tuple[RowError, ...]
    seconds: float
    files: dict = field(default_factory=dict)


def run_fleet(plan: FleetPlan, *, executor=None, on_bridge: Callable[[dict], None] | None = None) -> FleetOutcome:
    """Check the bridges of ``plan.todo`` on ``executor`` (default: this process), write each
    record as it arrives (and the equivalent case file beside it), then ``fleet.csv``,
    ``bridges.csv``, ``rejected.csv`` and ``fleet.json`` from all records in inventory order.
    ``on_bridge(record)`` is called after each record is written, in completion order.

    An interruption (KeyboardInterrupt) leaves the records written so far: the same call
    resumes (:func:`plan_fleet`)."""
    from .executors import SerialExecutor
    from .io.fleet_files import write_record

    t0 = time.perf_counter()
    executor = executor or SerialExecutor()
    bridges = plan.inventory.bridges
    got, failed = dict(plan.reused), {}
    tasks = [(plan.cases[i], bridges[i], plan.digests[i], plan.notes[i], plan.settings.screen) for i in plan.todo]
    for k, rec in executor.map_unordered(check_bridge, tasks):
        b = bridges[plan.todo[k]]
        if isinstance(rec, BaseException):
            failed[b.id] = f"{type(rec).__name__}: {rec}"
            log.error("bridge %s (row %d) failed: %s", b.id, b.row, failed[b.id])
            continue
        write_record(plan.out, rec, plan.cases[plan.todo[k]])
        got[b.id] = rec
        if on_bridge is not None:
            on_bridge(rec)
    records = tuple(got[b.id] for b in bridges if b.id in got)
    rejected = list(plan.rejected) + [
        RowError(plan.inventory.source, r["row"], r["id"], _column(r.get("key")), r["reason"])
        for r in records if r["status"] != "done"]
    rejected.sort(key=lambda e: e.row)
    seconds = time.perf_counter() - t0
    files = write_fleet_files(plan, records, rejected, seconds=seconds,
                              compute_seconds=sum(got[i]["seconds"] for i in got if i not in plan.reused))
    return FleetOutcome(records, tuple(bridges[i].id for i in plan.todo if bridges[i].id in got),
                        tuple(plan.reused), failed, tuple(rejected), seconds, files)


#: Case-file keys of the check's refusals, as the inventory column they come from.
_KEY_COLUMNS = {"bridge.damping": "damping_ratio", "bridge.support_stiffness": "support_stiffness_N_per_m",
                "bridge.spans": "spans_m", "bridge.mass": "mass_kg_per_m", "design.line_speed_kmh": "line_speed_kmh",
                "design.track": "track"}


def _column(key: str | None) -> str | None:
    return None if key is None else _KEY_COLUMNS.get(key)


def counts(records) -> dict[str, int]:
    """How many bridges fail, pass with a dynamic analysis, need no dynamic analysis (and
    pass the static checks), and could not be checked."""
    out = {"fail": 0, "pass": 0, NO_DYNAMIC: 0, "not checked": 0}
    for r in records:
        s = bridge_summary(r)
        if s["verdict"] == "pass" and s["dynamic_analysis"] == "not required":
            out[NO_DYNAMIC] += 1
        else:
            out[s["verdict"]] += 1
    return out


def settings_dict(settings: FleetSettings) -> dict:
    """``settings`` as JSON-ready data (fleet.json)."""
    out = dataclasses.asdict(settings) | {"trains": list(settings.trains)}
    if not settings.screen:  # said only of a screened fleet
        out.pop("screen")
    return out


#: Columns of fleet.csv (one row per bridge and train), bridges.csv and rejected.csv.
FLEET_COLUMNS = ("id", "train", "max_acceleration_ms2", "speed_kmh", "utilisation", "verdict", "acceleration_limit_ms2",
                 "dynamic_analysis", "point_max_acceleration", "x_max_acceleration_m", "max_displacement_m",
                 "speed_max_displacement_kmh", "phi_dyn", "damping_ratio", "n_speeds", "model", "solver")
BRIDGE_COLUMNS = ("id", "row", "spans_m", "span_m", "continuous", "n0_hz", "n0_lower_hz", "n0_upper_hz", "n0_band",
                  "dynamic_analysis", "governing_train", "max_acceleration_ms2", "speed_kmh", "acceleration_limit_ms2",
                  "acceleration_utilisation", "deflection_utilisation", "comfort_utilisation", "utilisation",
                  "governing_check", "verdict", "track", "line_speed_kmh", "damping_ratio", "trains", "notes")
REJECTED_COLUMNS = ("row", "id", "column", "reason")


def write_fleet_files(plan: FleetPlan, records, rejected, *, seconds: float, compute_seconds: float) -> dict:
    """fleet.csv, bridges.csv, rejected.csv and fleet.json (settings, counts, timings) of
    ``records`` (inventory order); returns name -> path."""
    from . import __version__
    from .io.fleet_files import write_table_csv
    from .io.results import write_json
    from .io.study_file import file_sha256

    out = plan.out
    files = {
        "fleet.csv": write_table_csv(out / "fleet.csv", FLEET_COLUMNS, [row for r in records for row in train_rows(r)]),
        "bridges.csv": write_table_csv(out / "bridges.csv", BRIDGE_COLUMNS, [bridge_summary(r) for r in records]),
        "rejected.csv": write_table_csv(out / "rejected.csv", REJECTED_COLUMNS,
                                        [{"row": e.row, "id": e.id, "column": e.column, "reason": e.message}
                                         for e in rejected]),
    }
    src = Path(plan.inventory.source)
    summary = {
        "railbridge_version": __version__,
        "generated": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "inventory": {"file": str(src), "sha256": file_sha256(src) if src.is_file() else None,
                      "rows": len(plan.inventory.bridges) + len(plan.inventory.rejected)},
        "settings": settings_dict(plan.settings),
        "counts": counts(records) | {"rejected rows": len(rejected) - sum(r["status"] != "done" for r in records)},
        "bridges": len(records), "ran": len(plan.todo), "reused": len(plan.reused),
        "wall_seconds": seconds, "compute_seconds": compute_seconds,
        "passages": sum(r2["n_speeds"] for r in records if r["id"] not in plan.reused and r.get("result")
                        for r2 in r["result"]["runs"]),
    }
    files["fleet.json"] = write_json(out / "fleet.json", summary)
    return files
