"""Case-file tables of a deck with torsion, its track lines and the trains on them.

``[bridge] GJ``, ``polar_mass`` (per span like E), ``support_torsional_stiffness``;
``[[lines]]`` (name, y, ``[lines.track]``); ``[train] line``, ``direction``, ``delay_s``
and ``[[trains]]``.  The keys are documented in the README ("Decks with torsion, track
lines and meeting trains").
"""

from __future__ import annotations

import math

from ..model.lines import DIRECTIONS, MAX_LINE_OFFSET
from ..model.torsion import DeckTorsion
from ..tables import Table, check_number

__all__ = ["parse_torsion", "TORSION_KEYS", "parse_point_mass_y", "parse_run_keys", "parse_lines", "check_offset",
           "parse_case_lines", "output_offset", "parse_trains", "MAX_TRAINS"]

#: Most trains a case may run at once: a deck carries at most a few tracks (four-track
#: decks are the widest in service), each crossed by one train at a time.
MAX_TRAINS = 4

#: The ``[bridge]`` keys of a deck's torsion.
TORSION_KEYS = ("GJ", "polar_mass", "support_torsional_stiffness")


def _per_span(b: Table, key: str, unit: str, n_spans: int) -> tuple[float, ...]:
    if isinstance(b.raw(key, None), list):
        vals = b.numbers(key, unit=unit, positive=True)
    else:
        vals = (b.number(key, unit=unit, positive=True),)
    if len(vals) not in (1, n_spans):
        raise b.error(key, f"expected one value or one per span ({n_spans}), got {len(vals)}")
    return vals * n_spans if len(vals) == 1 else vals


def parse_torsion(b: Table, spans: tuple[float, ...], n_free: int = 0) -> DeckTorsion | None:
    """The deck's torsion from ``[bridge]`` (None without ``GJ``): ``GJ`` [N m^2] and
    ``polar_mass`` [kg m^2/m], each one number or one per span; ``support_torsional_stiffness``
    per support ``"fork"`` (the default), ``"free"`` or a stiffness > 0 [N m/rad], one for
    every support or an array of one per support."""
    has = [k for k in TORSION_KEYS if b.has(k)]
    b.allow(*TORSION_KEYS)
    if not has:
        return None
    for k in ("GJ", "polar_mass"):
        if k not in has:
            raise b.error(k, f"a deck with torsion needs both GJ (N m^2) and polar_mass (kg m^2/m); {k} is missing "
                             f"(given: {', '.join(has)})")
    n = len(spans)
    GJ = _per_span(b, "GJ", "N m^2", n)
    Ip = _per_span(b, "polar_mass", "kg m^2/m", n)
    restraint = _support_torsion(b, n, n_free)
    try:
        return DeckTorsion(GJ, Ip, restraint)
    except ValueError as exc:
        raise b.error("support_torsional_stiffness", str(exc)) from None


def _support_torsion(b: Table, n_spans: int, n_free: int) -> tuple:
    key = "support_torsional_stiffness"
    raw = b.raw(key, None)
    if raw is None:
        return ()
    items = raw if isinstance(raw, list) else [raw] * (n_spans + 1)
    if len(items) != n_spans + 1:
        hint = (f"; the free end of an overhang is no support: give the {n_spans + 1} supports' values"
                if n_free and len(items) == n_spans + 1 + n_free else "")
        raise b.error(key, f"expected {n_spans + 1} values (one per support), got {len(items)}{hint}")
    out: list[float | None] = []
    for i, v in enumerate(items):
        where = f"{key}[{i}]" if isinstance(raw, list) else key
        if v == "fork":
            out.append(None)
        elif v == "free":
            out.append(0.0)
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0:
            out.append(float(v))
        else:
            raise b.error(where, f"expected \"fork\" (the twist held), \"free\" or a torsional stiffness > 0 in "
                                 f"N m/rad, got {v!r}")
    return tuple(out)


def check_offset(t: Table, key: str = "y", default: float = 0.0) -> float:
    """A lateral position [m] from the deck axis, within +-:data:`MAX_LINE_OFFSET`."""
    y = t.number(key, default, unit="m")
    if abs(y) > MAX_LINE_OFFSET:
        raise t.error(key, f"y = {y:g} m is farther than {MAX_LINE_OFFSET:g} m from the deck axis: no railway deck is "
                           "that wide; is it in m (not mm)?")
    return y


def parse_point_mass_y(t: Table) -> float:
    """``y`` [m] of a ``[[bridge.point_mass]]`` (0: on the deck axis)."""
    return check_offset(t)


def parse_run_keys(t: Table) -> tuple:
    """``(line, direction, delay_s, meet_at_m)`` of a train table (``[train]`` or
    ``[[trains]]``); ``line`` None when not given (the first line), ``meet_at_m`` None when
    not given."""
    line = t.string("line", None)
    direction = t.string("direction", "forward", choices=DIRECTIONS)
    raw = t.raw("delay_s", 0.0)
    delay = check_number(raw, t.error, "delay_s", unit="s", minimum=0.0)
    if delay > 3600.0:
        raise t.error("delay_s", f"delay_s = {delay:g} s is more than an hour: the trains would not meet on the deck; "
                                 "is it in s?")
    meet = None
    if t.has("meet_at_m"):
        meet = check_number(t.raw("meet_at_m"), t.error, "meet_at_m", unit="m")
        if t.has("delay_s"):
            raise t.error("meet_at_m", "give delay_s or meet_at_m, not both (meet_at_m sets the delay)")
    else:
        t.allow("meet_at_m")
    return line, direction, delay, meet


def parse_lines(top: Table, base_dir, parse_track) -> tuple:
    """``[[lines]]``: ``(lines, irregularities, bare)``, one :class:`~railbridge.model.lines.Line`
    per table (``name``, ``y`` [m], an optional ``[lines.track]`` read by ``parse_track``,
    the case reader's ``[track]`` reader, which returns ``(track, irregularity)``) and
    whether its ``[lines.track]`` says ``model = "none"``; empty without ``[[lines]]``."""
    from ..model.lines import Line

    out, irregularities, bare = [], [], []
    for t in top.tables("lines"):
        name = t.string("name")
        y = check_offset(t)
        track, irregularity = parse_track(t, base_dir) if t.has("track") else (None, None)
        bare.append(t.has("track") and track is None)
        t.allow("track")
        t.finish()
        try:
            out.append(Line(name, y, track))
        except ValueError as exc:
            raise t.error("name" if "name" in str(exc) else "y", str(exc)) from None
        irregularities.append(irregularity)
    names = [ln.name for ln in out]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise top.error(f"lines[{i}].name", f"duplicate line name {n!r}")
    return tuple(out), tuple(irregularities), tuple(bare)


def parse_trains(top: Table, parse_train) -> list:
    """``[train]``, or ``[[trains]]`` (one table per train, the keys of ``[train]``): the
    ``(train, model, contact, run)`` of each (``parse_train(table)``, the case reader's
    ``[train]`` reader; ``run`` of :func:`parse_run_keys`).  Every train of a case runs as
    the same model with the same contact law."""
    if not top.has("trains"):
        top.allow("trains")
        return [parse_train(None)]
    if top.has("train"):
        raise top.error("trains", "give one train as [train] or several as [[trains]], not both")
    top.allow("train")
    tables = top.tables("trains")
    if not tables:
        raise top.error("trains", "[[trains]] is empty: give at least one train (name or file)")
    if len(tables) > MAX_TRAINS:
        raise top.error("trains", f"{len(tables)} trains: at most {MAX_TRAINS} cross a deck at once (one per track)")
    out = [parse_train(t) for t in tables]
    for t, p in zip(tables, out):
        if p[1] != out[0][1]:
            raise t.error("model", f"every train of a case runs as the same model; trains[0] is {out[0][1]!r}, "
                                   f"this one {p[1]!r}")
        if p[2] != out[0][2]:
            raise t.error("contact", "every train of a case has the same contact law as trains[0]")
    return out


def parse_case_lines(top: Table, base_dir, track, irregularity, trains) -> tuple:
    """``(lines, runs, track, irregularity)`` of a case: its ``[[lines]]`` (each line without a
    ``[lines.track]`` carries ``[track]``), the train runs (``[train]``'s ``line``,
    ``direction``, ``delay_s``: the ``(train, run)`` pairs ``trains``), the first line's
    track (the case's ``track``) and the irregularity of the running surface
    (``[track.irregularity]``).  Without ``[[lines]]`` and with one forward ``[train]`` from
    t = 0: ``((), (), track, irregularity)``, the case as before lines existed."""
    from ..model.lines import DEFAULT_LINE, Line, TrainRun

    several = len(trains) > 1
    where = [f"trains[{i}].line" if several or top.has("trains") else "train.line" for i in range(len(trains))]
    if not top.has("lines"):
        top.allow("lines")
        for (_, (line, *_)), key in zip(trains, where):
            if line is not None and line != DEFAULT_LINE:
                raise top.error(key, f"line {line!r} does not exist: without [[lines]] the case has one line, "
                                     f"{DEFAULT_LINE!r}, at y = 0 (add [[lines]] with name = {line!r})")
        if not several and trains[0][1][1:] == ("forward", 0.0, None):
            return (), (), track, irregularity
        return (), tuple(TrainRun(t, DEFAULT_LINE, d, s, m) for t, (_, d, s, m) in trains), track, irregularity
    from .track_table import parse_track

    lines, irregs, bare = parse_lines(top, base_dir, parse_track)
    if not lines:
        raise top.error("lines", "[[lines]] is empty: give at least one line (name, y), or remove it")
    if any(r is not None for r in irregs):
        k = next(i for i, r in enumerate(irregs) if r is not None)
        raise top.error(f"lines[{k}].track.irregularity", "give the irregularity of the running surface once, in "
                                                          "[track.irregularity]")
    lines = tuple(ln if ln.track is not None or track is None or none else Line(ln.name, ln.y, track)
                  for ln, none in zip(lines, bare))
    tracked = [ln.track is not None for ln in lines]
    if any(tracked) and not all(tracked):
        k = tracked.index(False)
        key = f"lines[{k}].track.model" if bare[k] else f"lines[{k}].track"
        raise top.error(key, f"line {lines[k].name!r} has no track while line {lines[tracked.index(True)].name!r} has "
                             "one: ballasted track under some lines and wheels on the bare deck under others is not "
                             "modelled; give every line a track ([track] for all, or [lines.track] each), or none")
    dd = {ln.track.deck_damping_only for ln in lines if ln.track is not None}
    if len(dd) > 1:
        first = lines[0].track.deck_damping_only
        k = next(i for i, ln in enumerate(lines) if ln.track.deck_damping_only != first)
        raise top.error(f"lines[{k}].track.deck_damping_only", "the lines' tracks must agree on deck_damping_only "
                                                                "(the damping of one model)")
    names = [ln.name for ln in lines]
    for (_, (line, *_)), key in zip(trains, where):
        if line is not None and line not in names:
            raise top.error(key, f"no line {line!r}; the lines are {', '.join(repr(n) for n in names)}")
    runs = tuple(TrainRun(t, line or names[0], d, s, m) for t, (line, d, s, m) in trains)
    return lines, runs, lines[0].track, irregularity


def output_offset(o: Table, layer: str, bridge, lines) -> float:
    """``y`` [m] of an ``[[output]]``: a deck point's lateral position (0 by default; off the
    axis it needs a deck with torsion), a track-layer point's line (by default the first
    line with a track)."""
    if layer == "deck":
        y = check_offset(o)
        if y != 0.0 and not bridge.has_torsion:
            raise o.error("y", f"a deck point at y = {y:g} m off the deck axis moves by w + y phi: give the deck's "
                               "torsion ([bridge] GJ and polar_mass), or y = 0")
        return y
    tracked = [ln for ln in lines if ln.track is not None]
    if not o.has("y"):
        o.allow("y")
        return tracked[0].y if tracked else 0.0
    y = check_offset(o)
    if lines and not any(ln.y == y for ln in tracked):
        where = ", ".join(f"{ln.name!r} at y = {ln.y:g} m" for ln in tracked) or "none"
        raise o.error("y", f"a {layer} point lies on a line with a track; no such line at y = {y:g} m (lines with a "
                           f"track: {where})")
    if not lines and y != 0.0:
        raise o.error("y", f"the case's one track lies at y = 0; a {layer} point at y = {y:g} m is on no track")
    return y
