"""Torsion of the deck: St Venant stiffness, polar mass, torsional restraint at the supports.

A deck with torsion (``[bridge] GJ``) has a rotation ``phi`` about its axis (x) at every
node besides its bending ``w`` and ``theta``: the cross-section is rigid in its plane, so a
point of the deck at the lateral position ``y`` [m] from the axis moves down by
``w + y phi`` (the project's sign conventions: ``w`` positive downward, ``y`` measured from
the deck axis, positive to one side -- the side the case file's ``y`` values call positive;
``phi`` positive when the side ``y > 0`` goes down).  St Venant torsion only (no warping):
the torsional moment is ``T = GJ dphi/dx``.  Bending and torsion of the deck itself are
uncoupled (its shear centre is on its axis); they couple through eccentric loads and masses
only (track lines at ``y != 0``, eccentric point masses).

Supports hold the twist by default (a *fork*: the bearings' couple resists rotation about x
and leaves warping free); a support may instead restrain it by a torsional spring [N m/rad]
or leave it free (0, e.g. a single central bearing of a continuous deck).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["DeckTorsion", "TRACK_GAUGE", "check_torsion"]

#: Track gauge [m] the deck twist is measured over (EN 1990 A2.4.4.2.2: s = 1.435 m, standard gauge).
TRACK_GAUGE = 1.435


@dataclass(frozen=True)
class DeckTorsion:
    """Torsional properties of a deck, one value per span like E, I and mass.

    Attributes
    ----------
    GJ : tuple of float
        St Venant torsional stiffness of each span [N m^2].
    polar_mass : tuple of float
        Polar mass moment of inertia per unit length of each span about the deck axis
        [kg m^2/m] (deck, superimposed dead load and ballast: ``int rho (y^2 + z^2) dA``).
    support_torsion : tuple of (float or None)
        Per support: ``None`` a fork (the twist held, the default), a torsional spring
        stiffness > 0 [N m/rad], or 0 (free: no torsional restraint); empty: forks at every
        support.
    """

    GJ: tuple[float, ...]
    polar_mass: tuple[float, ...]
    support_torsion: tuple[float | None, ...] = ()

    def __post_init__(self):
        for name in ("GJ", "polar_mass"):
            vals = tuple(float(v) for v in getattr(self, name))
            if not vals or any(not (math.isfinite(v) and v > 0) for v in vals):
                raise ValueError(f"{name} must be finite numbers > 0 (one per span), got {getattr(self, name)!r}")
            object.__setattr__(self, name, vals)
        if len(self.GJ) != len(self.polar_mass):
            raise ValueError(f"GJ and polar_mass need one value per span each, got {len(self.GJ)} and "
                             f"{len(self.polar_mass)}")
        sup = []
        for k in self.support_torsion:
            if k is not None and not (math.isfinite(k) and k >= 0):
                raise ValueError(f"a support's torsional restraint must be a fork (None), a stiffness > 0 in N m/rad or "
                                 f"0 (free), got {k!r}")
            sup.append(None if k is None else float(k))
        if sup and all(k is None for k in sup):
            sup = []  # forks everywhere: the default
        object.__setattr__(self, "support_torsion", tuple(sup))

    def restraint(self, support: int) -> float | None:
        """The restraint of support ``support``: None (fork), a stiffness [N m/rad], 0 (free)."""
        return self.support_torsion[support] if self.support_torsion else None


def check_torsion(t: DeckTorsion, n_spans: int, has_joints: bool) -> None:
    """Refuse torsional data that does not fit a deck of ``n_spans`` spans (ValueError
    naming the field)."""
    if len(t.GJ) != n_spans:
        raise ValueError(f"GJ needs one value or one per span ({n_spans}), got {len(t.GJ)}")
    if t.support_torsion and len(t.support_torsion) != n_spans + 1:
        raise ValueError(f"support_torsional_stiffness needs {n_spans + 1} values (one per support), got "
                         f"{len(t.support_torsion)}")
    if t.support_torsion and all(k == 0.0 for k in t.support_torsion):
        raise ValueError("support_torsional_stiffness: no support restrains the twist (every one free), so the deck "
                         "would turn about its axis as a rigid body; give at least one fork or torsional spring")
    if has_joints:
        raise ValueError("GJ: torsion of a chain of decks (joints) is not modelled; model one deck with torsion, or "
                         "the chain without GJ")
