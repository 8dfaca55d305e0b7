"""Bridge inventories (CSV) in: one bridge a row, every row validated on its own.

An inventory is what ``railbridge fleet`` checks (:mod:`railbridge.fleet`).  Columns carry
their unit in the name (:data:`COLUMNS`); a row is either a valid :class:`InventoryBridge`
(SI units) or a :class:`RowError` naming the file, the row and the column, so that one bad
row is reported and skipped while the others run.  What is wrong with the file as a whole
(unknown or missing columns, no rows, not a CSV) raises :class:`~railbridge.errors.CaseError`
before anything runs.

Row numbers are those a spreadsheet shows: the header is row 1.  Blank rows and rows whose
first cell starts with ``#`` (comments) are skipped.

Only the standard library here (and the light model modules): a bad header is refused
before any numerical library loads.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import CaseError
from ..model.design import START_SPEED_KMH, TRACK_FORMS
from ..model.eurocode import BRIDGE_TYPES
from ..model.limits import MAX_SPEED_KMH, check_speed
from ..tables import did_you_mean

__all__ = ["COLUMNS", "REQUIRED_COLUMNS", "InventoryBridge", "RowError", "Inventory", "read_inventory",
           "parse_inventory", "format_spans"]

#: Every column an inventory may have, with its meaning (README "Inventory checks").
COLUMNS: dict[str, str] = {
    "id": "bridge identifier, unique in the file",
    "spans_m": "span lengths [m]: 23.5, or 20+25+20 for a continuous deck",
    "EI_Nm2": "flexural stiffness of the deck [N m^2]",
    "mass_kg_per_m": "mass of the deck per unit length, superimposed dead load included [kg/m]",
    "damping_ratio": "damping ratio [-] (0.01 = 1 %); or give bridge_type",
    "bridge_type": f"EN 1991-2 Table 6.6 type for the damping ({', '.join(BRIDGE_TYPES)})",
    "track": f"track form ({', '.join(TRACK_FORMS)}): the deck acceleration limit",
    "line_speed_kmh": "maximum line speed [km/h]; speeds are checked up to 1.2 x it",
    "support_stiffness_N_per_m": "vertical stiffness of every support [N/m]; empty: rigid",
}
#: Columns without which nothing runs (and one of ``damping_ratio`` / ``bridge_type``).
REQUIRED_COLUMNS = ("id", "spans_m", "EI_Nm2", "mass_kg_per_m", "track", "line_speed_kmh")
DAMPING_COLUMNS = ("damping_ratio", "bridge_type")

#: Longest span accepted [m]: three times the longest railway beam spans; a longer one is a
#: unit slip (mm for m).  Spans outside Figure 6.10's 4-100 m are accepted (EN 1991-2 then
#: requires a dynamic analysis).
MAX_SPAN_M = 300.0
#: Most spans of one deck: continuous railway decks of more spans are rare, and a long list
#: is more likely a misplaced separator.
MAX_SPANS = 20
#: Support stiffness below this [N/m] is warned about (as in :mod:`railbridge.guards`): real
#: bearings are 1e8-1e10 N/m; a value in MN/m given as N/m looks like this.
WARN_SUPPORT_STIFFNESS = 1e7
#: Bridges run the series of speeds from 40 m/s (EN 1991-2 6.4.6.2(3)) to 1.2 x the line
#: speed, so the line speed must exceed this [km/h].
MIN_LINE_SPEED_KMH = START_SPEED_KMH / 1.2


@dataclass(frozen=True)
class InventoryBridge:
    """One valid row of an inventory, in SI units.

    Attributes
    ----------
    id : str
    row : int
        Row number in the file (the header is row 1).
    spans : tuple of float
        Span lengths [m]; more than one: continuous over the intermediate supports.
    EI : float
        Flexural stiffness [N m^2].
    mass : float
        Mass per unit length [kg/m].
    damping_ratio : float or None
        Damping ratio [-]; None: from ``bridge_type`` (EN 1991-2 Table 6.6).
    bridge_type : str or None
    track : str
        ``"ballasted"`` or ``"direct-fastening"``.
    line_speed_kmh : float
    support_stiffness : float or None
        Vertical stiffness of every support [N/m]; None: rigid.
    warnings : tuple of str
        What is suspicious but accepted (reported, the bridge still runs).
    """

    id: str
    row: int
    spans: tuple[float, ...]
    EI: float
    mass: float
    damping_ratio: float | None
    bridge_type: str | None
    track: str
    line_speed_kmh: float
    support_stiffness: float | None = None
    warnings: tuple[str, ...] = ()

    @property
    def continuous(self) -> bool:
        return len(self.spans) > 1

    @property
    def span(self) -> float:
        """The longest span [m]."""
        return max(self.spans)

    def values(self) -> dict[str, str]:
        """The row as it would be written back (canonical text of every column)."""
        return {
            "id": self.id, "spans_m": format_spans(self.spans), "EI_Nm2": repr(self.EI),
            "mass_kg_per_m": repr(self.mass),
            "damping_ratio": "" if self.damping_ratio is None else repr(self.damping_ratio),
            "bridge_type": self.bridge_type or "", "track": self.track, "line_speed_kmh": repr(self.line_speed_kmh),
            "support_stiffness_N_per_m": "" if self.support_stiffness is None else repr(self.support_stiffness),
        }


@dataclass(frozen=True)
class RowError:
    """A row that cannot be checked, and why.

    Attributes
    ----------
    source : str
        The inventory file.
    row : int
        Row number (the header is row 1).
    id : str
        The row's id ("" when it has none).
    column : str or None
        The column at fault (None: the row as a whole).
    message : str
    """

    source: str
    row: int
    id: str
    column: str | None
    message: str

    def __str__(self) -> str:
        where = f"{self.source}, row {self.row}" + (f" (id {self.id})" if self.id else "")
        return where + (f", column {self.column}" if self.column else "") + f": {self.message}"


@dataclass(frozen=True)
class Inventory:
    """A read inventory: the valid bridges (file order) and the rejected rows.

    Attributes
    ----------
    source : str
    columns : tuple of str
        The file's columns, in file order.
    bridges : tuple of InventoryBridge
    rejected : tuple of RowError
    """

    source: str
    columns: tuple[str, ...]
    bridges: tuple[InventoryBridge, ...]
    rejected: tuple[RowError, ...]


def format_spans(spans) -> str:
    """``"23.5"`` or ``"20+25+20"`` (shortest exact text of every span)."""
    return "+".join(f"{s:g}" if float(f"{s:g}") == s else repr(float(s)) for s in spans)


class _Bad(Exception):
    def __init__(self, column: str | None, message: str):
        super().__init__(message)
        self.column, self.message = column, message


def _number(cells: dict, col: str, unit: str, *, required: bool = True) -> float | None:
    text = cells.get(col, "").strip()
    if not text:
        if required:
            raise _Bad(col, f"a value is required ({unit})")
        return None
    try:
        v = float(text)
    except ValueError:
        raise _Bad(col, f"expected a number in {unit}, got {text!r}"
                   + (" (no thousands separators; a decimal point, not a comma)" if "," in text else "")) from None
    if not math.isfinite(v):
        raise _Bad(col, f"expected a finite number in {unit}, got {text!r}")
    return v


def _positive(cells, col, unit, *, required=True):
    v = _number(cells, col, unit, required=required)
    if v is not None and not v > 0:
        raise _Bad(col, f"must be > 0 {unit}, got {v:g}")
    return v


def _choice(cells, col, choices) -> str | None:
    text = cells.get(col, "").strip()
    if not text:
        return None
    if text not in choices:
        raise _Bad(col, f"unknown value {text!r}{did_you_mean(text, choices)}; expected one of {', '.join(choices)}")
    return text


def _spans(cells) -> tuple[float, ...]:
    text = cells.get("spans_m", "").strip()
    if not text:
        raise _Bad("spans_m", "a value is required: a span in m (23.5) or spans joined by + (20+25+20)")
    out = []
    for part in text.split("+"):
        try:
            v = float(part)
        except ValueError:
            raise _Bad("spans_m", f"expected a span in m (23.5) or spans joined by + (20+25+20), got {text!r}") from None
        if not (math.isfinite(v) and v > 0):
            raise _Bad("spans_m", f"every span must be a length > 0 m, got {part.strip()!r} in {text!r}")
        if v > MAX_SPAN_M:
            raise _Bad("spans_m", f"a span of {v:g} m is longer than any railway beam span (accepted up to "
                       f"{MAX_SPAN_M:g} m): is it in m (not mm)?")
        out.append(v)
    if len(out) > MAX_SPANS:
        raise _Bad("spans_m", f"{len(out)} spans, more than {MAX_SPANS}: is + the separator meant?")
    return tuple(out)


def _bridge(cells: dict, row: int) -> InventoryBridge:
    from .. import guards  # the damping and frequency thresholds of the case files

    spans = _spans(cells)
    EI = _positive(cells, "EI_Nm2", "N m^2")
    mass = _positive(cells, "mass_kg_per_m", "kg/m")
    warnings = []
    ratio = _number(cells, "damping_ratio", "(a fraction: 0.01 = 1 %)", required=False)
    bridge_type = _choice(cells, "bridge_type", BRIDGE_TYPES)
    if ratio is None and bridge_type is None:
        raise _Bad("damping_ratio", "give damping_ratio or bridge_type (EN 1991-2 Table 6.6 damping)")
    if ratio is not None:
        if ratio < 0:
            raise _Bad("damping_ratio", f"must be >= 0, got {ratio:g}")
        if ratio >= guards.MAX_DAMPING_RATIO:
            raise _Bad("damping_ratio", f"a damping ratio is a fraction of critical damping (0.01 = 1 %; railway "
                       f"bridges have 0.5-4 %, EN 1991-2 Table 6.6) and must be below 1, got {ratio:g}; did you "
                       f"mean {ratio / 100:g}?")
        if ratio > guards.WARN_DAMPING_RATIO:
            warnings.append(f"damping_ratio = {ratio:g} is {100 * ratio:g} %, far above railway bridges (0.5-4 %): "
                            "is it given in per cent (0.01 = 1 %)?")
    track = _choice(cells, "track", TRACK_FORMS)
    if track is None:
        raise _Bad("track", f"a value is required ({' or '.join(TRACK_FORMS)})")
    V = check_speed(_number(cells, "line_speed_kmh", "km/h"), lambda key, msg: _Bad(key, msg), "line_speed_kmh")
    if 1.2 * V > MAX_SPEED_KMH:
        raise _Bad("line_speed_kmh", f"the maximum design speed 1.2 x {V:g} km/h is above the {MAX_SPEED_KMH:g} km/h "
                   "where speeds are refused: is the line speed in km/h?")
    if not V > MIN_LINE_SPEED_KMH:
        raise _Bad("line_speed_kmh", f"the speeds checked run from 40 m/s ({START_SPEED_KMH:g} km/h, EN 1991-2 "
                   f"6.4.6.2(3)) to 1.2 x the line speed, so the line speed must exceed {MIN_LINE_SPEED_KMH:g} km/h; "
                   f"got {V:g} km/h")
    k = _positive(cells, "support_stiffness_N_per_m", "N/m", required=False)
    if k is not None and k < WARN_SUPPORT_STIFFNESS:
        warnings.append(f"support_stiffness_N_per_m = {k:g} is softer than real bearings (1e8-1e10 N/m): is it "
                        f"in N/m (e.g. {k * 1e6:g}, not {k:g} as in MN/m)?")
    # the first frequency of the longest span, simply supported (a continuous deck is stiffer):
    # refused and warned as railbridge.guards does for a case, with the inventory's units
    L = max(spans)
    f = math.pi / (2 * L * L) * math.sqrt(EI / mass)
    lo = 80.0 / L if L <= 20.0 else 23.58 * L**-0.592
    hi = 94.76 * L**-0.748
    hint = (f"are EI_Nm2 in N m^2 (not kN m^2 or MN m^2) and mass_kg_per_m in kg/m (not t/m)? "
            f"f1 = pi / (2 L^2) sqrt(EI / m) = {f:.3g} Hz for the {L:g} m span")
    if f < guards.MIN_F1_HZ:
        raise _Bad("EI_Nm2", f"the first frequency is far below any railway bridge (refused below "
                   f"{guards.MIN_F1_HZ:g} Hz): {hint}")
    if f < lo / guards.F1_BAND_FACTOR or f > guards.F1_BAND_FACTOR * hi:
        side = "below" if f < lo else "above"
        warnings.append(f"the first frequency is far {side} the range of real bridges of {L:g} m span (EN 1991-2 "
                        f"Figure 6.10: {lo:.3g}-{hi:.3g} Hz): {hint}")
    return InventoryBridge(cells["id"].strip(), row, spans, EI, mass, ratio, bridge_type, track, V, k, tuple(warnings))


def _check_header(header: list[str], source: str) -> tuple[str, ...]:
    cols = tuple(h.strip() for h in header)
    seen = set()
    for c in cols:
        if not c:
            raise CaseError("the header has an empty column name; allowed columns: " + ", ".join(COLUMNS), source=source)
        if c in seen:
            raise CaseError(f"column {c!r} appears twice in the header", source=source)
        seen.add(c)
        if c not in COLUMNS:
            raise CaseError(f"unknown column {c!r}{did_you_mean(c, COLUMNS)}; allowed columns: {', '.join(COLUMNS)} "
                            "(units in the names)", source=source)
    missing = [c for c in REQUIRED_COLUMNS if c not in seen]
    if missing:
        raise CaseError(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)}; required: "
                        f"{', '.join(REQUIRED_COLUMNS)} and one of {' or '.join(DAMPING_COLUMNS)}", source=source)
    if not seen & set(DAMPING_COLUMNS):
        raise CaseError("missing column damping_ratio or bridge_type (EN 1991-2 Table 6.6 damping): one of them is "
                        "required", source=source)
    return cols


def parse_inventory(text: str, source: str = "inventory") -> Inventory:
    """Validate the CSV ``text`` of an inventory (see the module docstring).

    Raises
    ------
    CaseError
        For the file as a whole: no header, unknown, duplicate or missing columns, no rows.
    """
    reader = csv.reader(text.splitlines(keepends=True))
    header: list[str] | None = None
    cols: tuple[str, ...] = ()
    bridges: list[InventoryBridge] = []
    rejected: list[RowError] = []
    ids: dict[str, int] = {}  # id -> the row that has it
    try:
        for cells in reader:
            row = reader.line_num
            if not cells or all(not c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
                continue
            if header is None:
                header = cells
                cols = _check_header(cells, source)
                continue
            if len(cells) > len(cols):
                rejected.append(RowError(source, row, cells[0].strip() if cells else "", None,
                                         f"{len(cells)} cells, more than the {len(cols)} columns of the header "
                                         "(a comma inside a value? quote it)"))
                continue
            values = dict(zip(cols, cells))
            rid = values.get("id", "").strip()
            try:
                if not rid:
                    raise _Bad("id", "a value is required (an identifier unique in the file)")
                if rid in ids:
                    raise _Bad("id", f"id {rid!r} is already used in row {ids[rid]}")
                ids[rid] = row
                bridges.append(_bridge(values, row))
            except _Bad as bad:
                rejected.append(RowError(source, row, rid, bad.column, bad.message))
    except csv.Error as exc:
        raise CaseError(f"not a valid CSV file (row {reader.line_num}): {exc}", source=source) from None
    if header is None:
        raise CaseError("the file is empty: expected a header row naming the columns "
                        f"({', '.join(REQUIRED_COLUMNS)}, ...) and one bridge a row", source=source)
    if not bridges and not rejected:
        raise CaseError("the file has a header but no bridge rows", source=source)
    return Inventory(source, cols, tuple(bridges), tuple(rejected))


def read_inventory(path: str | Path) -> Inventory:
    """Read and validate an inventory file (:func:`parse_inventory`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's byte-order mark is no column name
    except FileNotFoundError:
        raise CaseError("file not found", source=str(path)) from None
    except IsADirectoryError:
        raise CaseError("is a folder; give the inventory's CSV file", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(f"cannot read the file ({exc})", source=str(path)) from None
    if path.suffix.lower() == ".toml":
        raise CaseError("a TOML file (a case or study file), not an inventory: give the CSV file of the bridges "
                        "(`railbridge example inventory` writes one); `railbridge check` checks one case file",
                        source=str(path))
    return parse_inventory(text, source=str(path))
