"""The joints of a chain of decks (:attr:`railbridge.model.bridge.Bridge.joints`): their rules
and the bearings they put on the piers.

Apart from :mod:`railbridge.model.bridge` so that the deck's module stays readable; the
:class:`~railbridge.model.bridge.Bridge` validates its joint fields with :func:`check_joints`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import FieldError

if TYPE_CHECKING:
    from .bridge import Bridge

__all__ = ["Bearing", "MAX_JOINT_GAP", "check_joints"]


@dataclass(frozen=True)
class Bearing:
    """One bearing of the deck (:attr:`Bridge.bearings`).

    Attributes
    ----------
    x : float
        Position [m].
    support : int
        The support it belongs to (0 .. n_spans).
    deck : int
        The deck unit it carries (:attr:`Bridge.decks`).
    side : {"left", "right"}
        The end of the deck it carries (a bearing under a continuous support: "left", of the
        span to its right).
    stiffness : float or None
        Vertical stiffness [N/m]; None rigid.
    """

    x: float
    support: int
    deck: int
    side: str
    stiffness: float | None


#: Widest joint gap [m]: expansion joints of railway decks open by a few centimetres to a few
#: decimetres; a gap of metres is a span, and should be modelled as one.
MAX_JOINT_GAP = 2.0


def check_joints(b: Bridge, damping_types: tuple[type, ...]) -> None:
    """Validate and normalise the joint fields of ``b`` (:meth:`Bridge.__post_init__`; a
    FieldError naming the field); ``damping_types``: the classes a deck's damping may be."""
    n = len(b.spans)
    joints = tuple(b.joints)
    if joints and len(joints) != n - 1:
        raise FieldError("joints", f"joints needs one value per intermediate support ({n - 1}), got {len(joints)}")
    if any(not isinstance(j, (bool, np.bool_)) for j in joints):
        raise FieldError("joints", f"joints must be booleans (true: a deck joint at that support), got {joints!r}")
    joints = tuple(bool(j) for j in joints)
    if not any(joints):
        joints = ()  # no joint: the same bridge as without
    object.__setattr__(b, "joints", joints)
    gap = b.joint_gap
    if not (isinstance(gap, (int, float)) and math.isfinite(gap) and 0 <= gap <= MAX_JOINT_GAP):
        raise FieldError("joint_gap", f"joint_gap must be a length from 0 to {MAX_JOINT_GAP:g} m, got {gap!r}")
    object.__setattr__(b, "joint_gap", float(gap))
    extras = [name for name, v in (("joint_gap", gap), ("bearing_stiffness", b.bearing_stiffness),
                                   ("pier_stiffness", b.pier_stiffness), ("pier_mass", b.pier_mass),
                                   ("deck_damping", b.deck_damping)) if v]
    if not joints:
        if extras:
            raise FieldError(extras[0], f"{', '.join(extras)} describe(s) deck joints, but the deck has none (joints)")
        return
    if b.has_overhangs:
        raise FieldError("joints", "a chain of decks (joints) with overhangs beyond its end supports is not modelled")
    for j, cut in enumerate(joints, start=1):
        if cut and b.rotation_stiffness[j] is not None:
            raise FieldError("support_rotational_stiffness", f"support {j + 1} is a deck joint: each deck end rotates on its own bearing, so it "
                             "takes no rotational stiffness")
    n_bearings = n + 1 + sum(joints)
    kb = tuple(b.bearing_stiffness)
    if kb:
        if len(kb) != n_bearings:
            raise FieldError("bearing_stiffness", f"bearing_stiffness needs one value per bearing ({n_bearings}: one per support, two "
                             f"at each of the {sum(joints)} joints), got {len(kb)}")
        if any(k is not None for k in b.support_stiffness):
            raise FieldError("bearing_stiffness", "give the bearings' stiffness either by support_stiffness or by bearing_stiffness, "
                             "not both")
        for k in kb:
            if k is not None and not (math.isfinite(k) and k > 0):
                raise FieldError("bearing_stiffness", f"a bearing stiffness must be > 0 N/m or rigid, got {k}")
    object.__setattr__(b, "bearing_stiffness", kb)
    kp = tuple(b.pier_stiffness)
    if kp:
        if len(kp) != n - 1:
            raise FieldError("pier_stiffness", f"pier_stiffness needs one value per intermediate support ({n - 1}), got {len(kp)}")
        for j, k in enumerate(kp):
            if k is None:
                continue
            if not (math.isfinite(k) and k > 0):
                raise FieldError("pier_stiffness", f"a pier stiffness must be > 0 N/m or rigid, got {k}")
            if not joints[j]:
                raise FieldError("pier_stiffness", f"support {j + 2} is no joint: the deck is continuous over it and its spring is "
                                 "its support_stiffness; a pier_stiffness there must be rigid")
        if all(k is None for k in kp):
            kp = ()
    object.__setattr__(b, "pier_stiffness", kp)
    mp = tuple(float(m) for m in b.pier_mass)
    if mp:
        if len(mp) != n - 1:
            raise FieldError("pier_mass", f"pier_mass needs one value per intermediate support ({n - 1}), got {len(mp)}")
        for j, m in enumerate(mp):
            if not (math.isfinite(m) and m >= 0):
                raise FieldError("pier_mass", f"a pier-head mass must be >= 0 kg, got {m}")
            if m > 0 and b.pier_stiffnesses[j] is None:
                raise FieldError("pier_mass", f"a pier-head mass at support {j + 2} needs an elastic pier there (pier_stiffness): "
                                 "on a rigid pier it does not move")
        if not any(mp):
            mp = ()
    object.__setattr__(b, "pier_mass", mp)
    dd = tuple(b.deck_damping)
    n_decks = sum(joints) + 1
    if dd:
        if len(dd) != n_decks:
            raise FieldError("damping", f"deck_damping needs one damping per deck ({n_decks}), got {len(dd)}")
        if not all(isinstance(d, damping_types) for d in dd):
            raise FieldError("damping", "deck_damping must hold RayleighDamping or RatioDamping values")
        if all(d == dd[0] for d in dd) and dd[0] == b.damping:
            dd = ()
    object.__setattr__(b, "deck_damping", dd)
