"""The ``[bridge]`` keys of a chain of decks (a viaduct): ``joints``, ``joint_gap``,
``bearing_stiffness``, ``pier_stiffness``, ``pier_mass`` and the damping of each deck.

Read by :func:`railbridge.io.bridge_table.parse_bridge`; every value is checked here with the
key that holds it, the rules between them by :class:`~railbridge.model.bridge.Bridge`.
"""

from __future__ import annotations

import math

from ..model.bridge import MAX_JOINT_GAP, RatioDamping
from ..model.eurocode import code_damping_ratio
from ..tables import Table, check_number

__all__ = ["JOINT_KEYS", "parse_joints", "deck_damping"]

#: The ``[bridge]`` keys this module reads.
JOINT_KEYS = ("joints", "joint_gap", "bearing_stiffness", "pier_stiffness", "pier_mass")


def _joints(b: Table, n_spans: int) -> tuple[bool, ...]:
    raw = b.raw("joints", None)
    if raw is None or raw is False:
        return ()
    n = n_spans - 1
    if raw is True:
        if n == 0:
            raise b.error("joints", "a single span has no intermediate support to cut: remove joints (a deck joint "
                                    "is an intermediate support where the deck is cut)")
        return (True,) * n
    if not isinstance(raw, list):
        raise b.error("joints", f"expected true (every intermediate support a deck joint), false, or an array of one "
                                f"boolean per intermediate support ({n}), got {raw!r}")
    if len(raw) != n:
        raise b.error("joints", f"expected one boolean per intermediate support ({n}: the spans' {n_spans} minus one), "
                                f"got {len(raw)}")
    for i, v in enumerate(raw):
        if not isinstance(v, bool):
            raise b.error(f"joints[{i}]", f"expected true (a deck joint) or false (continuous over the support), "
                                          f"got {v!r}")
    return tuple(raw)


def _stiffnesses(b: Table, key: str, count: int, what: str) -> tuple:
    """``key``: one stiffness [N/m] or "rigid" for all ``count`` places, or an array of them."""
    raw = b.raw(key, None)
    if raw is None:
        return ()
    items = raw if isinstance(raw, list) else [raw] * count
    if len(items) != count:
        raise b.error(key, f"expected {count} values (one per {what}), got {len(items)}")
    out: list[float | None] = []
    for i, v in enumerate(items):
        k = f"{key}[{i}]" if isinstance(raw, list) else key
        if v == "rigid":
            out.append(None)
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0:
            out.append(float(v))
        else:
            raise b.error(k, f"expected \"rigid\" or a stiffness > 0 in N/m, got {v!r}")
    return tuple(out)


def parse_joints(b: Table, n_spans: int) -> dict:
    """The joint keys of ``[bridge]`` as :class:`~railbridge.model.bridge.Bridge` keyword
    arguments (empty without ``joints``); a joint key without joints is refused."""
    joints = _joints(b, n_spans)
    if not any(joints):
        given = [k for k in JOINT_KEYS[1:] if b.has(k)]
        if given:
            raise b.error(given[0], "describes the deck joints of a chain of decks, but the deck has none: give "
                                    "joints = true (every intermediate support a joint) or an array per support")
        b.allow(*JOINT_KEYS)
        return {}
    n_bearings = n_spans + 1 + sum(joints)
    gap = b.raw("joint_gap", 0.0)
    gap = check_number(gap, b.error, "joint_gap", unit="m", minimum=0.0, maximum=MAX_JOINT_GAP)
    bearings = _stiffnesses(b, "bearing_stiffness", n_bearings,
                            f"bearing, left to right: {n_spans + 1} supports, two at each of the {sum(joints)} joints")
    if bearings and b.has("support_stiffness"):
        raise b.error("bearing_stiffness", "give the bearings' stiffness either by support_stiffness (per support) or "
                                           "by bearing_stiffness (per bearing), not both")
    piers = _stiffnesses(b, "pier_stiffness", n_spans - 1, "intermediate support")
    for j, k in enumerate(piers):
        if k is not None and not joints[j]:
            raise b.error(f"pier_stiffness[{j}]", f"support {j + 2} is no joint (the deck is continuous over it): its "
                                                   "spring is its support_stiffness; give \"rigid\" here")
    masses: tuple[float, ...] = ()
    raw = b.raw("pier_mass", None)
    if raw is not None:
        items = raw if isinstance(raw, list) else [raw] * (n_spans - 1)
        if len(items) != n_spans - 1:
            raise b.error("pier_mass", f"expected {n_spans - 1} values (one per intermediate support), got {len(items)}")
        masses = tuple(check_number(v, b.error, f"pier_mass[{i}]" if isinstance(raw, list) else "pier_mass",
                                    unit="kg", minimum=0.0) for i, v in enumerate(items))
        for j, mass in enumerate(masses):
            if mass > 0 and (not piers or piers[j] is None):
                raise b.error("pier_mass", f"a pier-head mass at support {j + 2} needs an elastic pier there "
                                           "(pier_stiffness): on a rigid pier head it does not move")
    return {"joints": joints, "joint_gap": gap, "bearing_stiffness": bearings, "pier_stiffness": piers,
            "pier_mass": masses}


def deck_damping(b: Table, spans: tuple[float, ...], joints: tuple[bool, ...], bridge_type: str | None,
                 damping) -> tuple:
    """The damping of every deck of a chain (``Bridge.deck_damping``): without a
    ``[bridge.damping]`` table, EN 1991-2 Table 6.6 for ``bridge_type`` at each deck's own
    (longest) span; with ``ratio`` an array, one ratio per deck; otherwise every deck has
    ``damping``."""
    if not any(joints):
        return ()
    cuts = [0] + [j + 1 for j, cut in enumerate(joints) if cut] + [len(spans)]
    decks = list(zip(cuts[:-1], cuts[1:]))
    d = b.data.get("damping")
    if d is None:
        if bridge_type is None:  # refused by the damping table's reader before this
            return ()
        out = []
        for a, c in decks:
            L = max(spans[a:c])
            out.append(RatioDamping(code_damping_ratio(bridge_type, L), None,
                                    source=f"EN 1991-2 Table 6.6, {bridge_type}, L = {L:g} m"))
        return tuple(out)
    if isinstance(d, dict) and isinstance(d.get("ratio"), list):
        return damping  # already one per deck (:func:`deck_ratios`)
    return ()


def deck_ratios(d: Table, joints: tuple[bool, ...], freqs) -> tuple:
    """``[bridge.damping] ratio = [...]``: one damping ratio per deck of a chain."""
    raw = d.raw("ratio")
    n_decks = sum(joints) + 1
    if not any(joints):
        raise d.error("ratio", "one ratio per deck needs deck joints ([bridge] joints); give one ratio")
    if len(raw) != n_decks:
        raise d.error("ratio", f"expected one damping ratio per deck ({n_decks}), got {len(raw)}")
    out = []
    for i, v in enumerate(raw):
        r = check_number(v, d.error, f"ratio[{i}]", minimum=0.0)
        if r >= 1:
            raise d.error(f"ratio[{i}]", f"a damping ratio is a fraction of critical damping (0.01 = 1 %) and must be "
                                         f"<= 0.999, got {r:g}; did you mean {r / 100:g}?")
        out.append(RatioDamping(r, freqs, source=f"case file (deck {i + 1})"))
    return tuple(out)
