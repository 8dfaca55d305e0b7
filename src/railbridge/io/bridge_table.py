"""The ``[bridge]`` table of a case file: spans, sections, damping, supports, overhangs and point
masses, validated into :class:`~railbridge.model.bridge.Bridge`; the keys of a chain of decks
in :mod:`railbridge.io.bridge_joints`.
"""

from __future__ import annotations

import math
from typing import cast

from ..model.bridge import Bridge, RatioDamping, RayleighDamping
from ..model.eurocode import BRIDGE_TYPES, code_damping_ratio
from ..model.limits import MAX_ELEMENTS_PER_SPAN
from ..tables import Table, check_number
from .bridge_joints import deck_damping, deck_ratios, parse_joints
from .lines_file import parse_point_mass_y, parse_torsion

__all__ = ["parse_bridge"]


def _parse_damping(b: Table, spans: tuple[float, ...], bridge_type: str | None, joints: tuple[bool, ...] = ()):
    """``(damping, deck_damping)`` of ``[bridge]`` (the second: one per deck of a chain,
    :func:`~railbridge.io.bridge_joints.deck_damping`; empty for one deck)."""
    damping = _parse_damping_table(b, spans, bridge_type, joints)
    if isinstance(damping, tuple):  # one ratio per deck
        return damping[0], damping
    return damping, deck_damping(b, spans, joints, bridge_type, damping)


def _parse_damping_table(b: Table, spans: tuple[float, ...], bridge_type: str | None, joints: tuple[bool, ...]):
    d = b.sub("damping")
    if d is None:
        if bridge_type is None:
            raise b.error(
                "damping",
                "give [bridge.damping] (alpha and beta, or ratio) or bridge.bridge_type for the EN 1991-2 "
                "Table 6.6 default",
            )
        L = max(spans)
        return RatioDamping(
            code_damping_ratio(bridge_type, L),
            None,
            source=f"EN 1991-2 Table 6.6, {bridge_type}, L = {L:g} m",
        )
    if d.has("ratio"):
        if d.has("alpha") or d.has("beta"):
            raise d.error("ratio", "give either ratio (with optional frequencies) or alpha and beta, not both")
        if isinstance(d.raw("ratio"), list):  # one per deck of a chain
            freqs = d.numbers("frequencies", None, unit="Hz", positive=True)
            if freqs is not None and (len(freqs) != 2 or freqs[0] == freqs[1]):
                raise d.error("frequencies", f"expected two different frequencies [f_a, f_b] in Hz, got {list(freqs)}")
            out = deck_ratios(d, joints, freqs)
            d.finish()
            return out
        ratio = d.number("ratio", minimum=0.0)
        freqs = d.numbers("frequencies", None, unit="Hz", positive=True)
        d.finish()
        with d.building():  # the ratio below 1 and two different frequencies: RatioDamping's rules
            return RatioDamping(ratio, cast("tuple[float, float] | None", freqs), source="case file")
    if d.has("alpha") or d.has("beta"):
        alpha = d.number("alpha", unit="1/s", minimum=0.0)
        beta = d.number("beta", unit="s", minimum=0.0)
        d.finish()
        with d.building():
            return RayleighDamping(alpha, beta)
    d.allow("alpha", "beta", "ratio", "frequencies")
    d.finish()
    raise d.error(None, "expected alpha and beta (Rayleigh), or ratio (with optional frequencies)")


def parse_bridge(top: Table) -> Bridge:
    b = top.sub("bridge", required=True)
    spans = b.numbers("spans", unit="m", positive=True)
    # a section per span: E, I, mass each one number or one per span
    sections = {}
    for key, unit in (("E", "Pa"), ("I", "m^4"), ("mass", "kg/m")):
        if isinstance(b.raw(key, None), list):
            vals = b.numbers(key, unit=unit, positive=True)
        else:  # one number: its errors name the key itself
            vals = (b.number(key, unit=unit, positive=True),)
        if len(vals) not in (1, len(spans)):
            raise b.error(key, f"expected one value or one per span ({len(spans)}), got {len(vals)}")
        sections[key] = vals * len(spans) if len(vals) == 1 else vals
    ref = max(range(len(spans)), key=lambda j: spans[j])  # the longest span: closed forms on it stay right
    E, I, mass = (sections[k][ref] for k in ("E", "I", "mass"))
    factors = tuple((sections["E"][j] / E, sections["I"][j] / I, sections["mass"][j] / mass) for j in range(len(spans)))
    overhangs = _parse_overhangs(b, spans)
    n_free = sum(a > 0 for a in overhangs)  # free ends, which a per-support array must not count
    rotation = _per_support(b, "support_rotational_stiffness", len(spans), {"free": None, "clamped": math.inf},
                            "a rotational stiffness > 0 in N m/rad", n_free)
    chain = parse_joints(b, len(spans))  # a chain of decks
    point_masses, eccentric = _parse_point_masses(b)
    torsion = parse_torsion(b, spans, n_free)
    bridge_type = b.string("bridge_type", None, choices=BRIDGE_TYPES)
    element_length = b.number("element_length", None, unit="m", positive=True)
    area = b.number("A", None, unit="m^2", positive=True)
    support = _per_support(b, "support_stiffness", len(spans), {"rigid": None}, "a stiffness > 0 in N/m", n_free)
    damping, decks = _parse_damping(b, spans, bridge_type, chain.get("joints", ()))
    b.finish()
    if element_length is not None:
        _check_element_length(b, element_length, spans)
    with b.building():  # the physical rules (overhangs, supports, point masses on the deck, joints) are Bridge's
        return Bridge(spans, E, I, mass, damping, support, element_length, bridge_type, area, factors, rotation,
                      point_masses, overhangs, deck_damping=decks, torsion=torsion, eccentric_masses=eccentric, **chain)


def _per_support(b: Table, key: str, n_spans: int, words: dict, number: str, n_free: int = 0) -> tuple:
    """A per-support key: one value for every support, or an array of one per support; each a
    word of ``words`` (mapped to its value) or a finite number (``number`` describes it; that it
    is > 0 is :class:`~railbridge.model.bridge.Bridge`'s rule).
    ``n_free``: free overhang ends, named in the message when the array counts them too."""
    raw = b.raw(key, None)
    if raw is None:
        return ()
    items = raw if isinstance(raw, list) else [raw] * (n_spans + 1)
    if len(items) != n_spans + 1:
        hint = ""
        if n_free and len(items) == n_spans + 1 + n_free:
            hint = (f"; the free end of an overhang is no support (bridge.overhangs): give the {n_spans + 1} "
                    f"supports' values, left to right")
        raise b.error(key, f"expected {n_spans + 1} values (one per support), got {len(items)}{hint}")
    out = []
    for i, v in enumerate(items):
        if isinstance(v, str) and v in words:
            out.append(words[v])
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
            out.append(float(v))
        else:
            allowed = ", ".join(f'"{w}"' for w in words)
            raise b.error(f"{key}[{i}]" if isinstance(raw, list) else key, f"expected {allowed} or {number}, got {v!r}")
    return tuple(out)


def _parse_overhangs(b: Table, spans: tuple[float, ...]) -> tuple[float, float]:
    """``overhangs = [left, right]`` [m]: how far the deck runs on beyond its end supports."""
    raw = b.raw("overhangs", None)
    if raw is None:
        return (0.0, 0.0)
    if not isinstance(raw, list) or len(raw) != 2:
        raise b.error("overhangs", f"expected [left, right] in m (two lengths >= 0, 0 where the deck ends at its "
                                   f"support), got {raw!r}")
    out = []
    L_max = max(spans)
    for i, v in enumerate(raw):  # at most the end span long: Bridge's rule
        key = f"overhangs[{i}]"
        a = check_number(v, b.error, key, unit="m", minimum=0.0)
        if 0 < a < L_max / MAX_ELEMENTS_PER_SPAN:
            raise b.error(key, f"an overhang of {a:g} m is shorter than the longest span / {MAX_ELEMENTS_PER_SPAN} "
                               f"({L_max / MAX_ELEMENTS_PER_SPAN:.3g} m): its element would make the stiffness matrix "
                               "too ill-conditioned for the first frequencies; give 0 (the deck ends at its support) "
                               "or a length in m")
        out.append(a)
    return out[0], out[1]


def _parse_point_masses(b: Table) -> tuple:
    """``[[bridge.point_mass]]`` tables: ``x`` [m] on the deck (Bridge's rule), ``mass`` [kg]
    and ``y`` [m] off the deck axis (0 by default); ``(on the axis (x, mass), off it (x, y,
    mass))``."""
    out, off = [], []
    for t in b.tables("point_mass"):
        x = t.number("x", unit="m", minimum=0.0)
        m = t.number("mass", unit="kg", positive=True)
        y = parse_point_mass_y(t)
        t.finish()
        if y == 0.0:
            out.append((x, m))
        else:
            off.append((x, y, m))
    return tuple(out), tuple(off)


def _check_element_length(b: Table, h: float, spans: tuple[float, ...]) -> None:
    """Refuse a deck element length that is not a length of this bridge's mesh."""
    L = max(spans)
    if h > L:
        # an element longer than every span is no length of this mesh (a count of elements, or
        # a unit slip); it would silently give the minimum of 10 elements per span
        raise b.error(
            "element_length",
            f"element_length = {h:g} m is longer than the longest span ({L:g} m); give the target "
            f"element length in m (at most {L / 10:g} m has an effect: every span gets at least 10 "
            f"elements), or omit it for the automatic mesh",
        )
    h_min = L / MAX_ELEMENTS_PER_SPAN
    if h < h_min:
        raise b.error(
            "element_length",
            f"element_length = {h:g} m gives {math.ceil(L / h)} elements on the {L:g} m span: beyond "
            f"{MAX_ELEMENTS_PER_SPAN} elements per span the rounding of the stiffness matrix spoils the "
            f"frequencies (measured on the 23.5 m reference viaduct: f1 = 4.83 Hz instead of 2.72 Hz at "
            f"0.001 m); the smallest allowed here is {h_min:.4g} m (span / {MAX_ELEMENTS_PER_SPAN}); "
            f"omit the key for the automatic mesh",
        )
