"""Plausibility limits of the input: what railway bridges, trains and analyses can be.

Values past a *refusal* limit are physically meaningless (or would silently give wrong or
unaffordable results) and are refused with a :class:`~railbridge.errors.CaseError`; values
past a *warning* limit are merely suspicious and are logged and recorded in
``Prepared.warnings`` (:mod:`railbridge.guards`).  The numbers are justified where they are
defined; README "Plausibility checks" lists them.

Only the standard library here: the case-file validation imports this module and must stay
light.
"""

from __future__ import annotations

import math
import os

__all__ = [
    "FORCE_ENV",
    "force_requested",
    "MAX_SPEED_KMH",
    "WARN_SPEED_KMH",
    "MAX_SPEEDS",
    "HARD_MAX_SPEEDS",
    "MIN_AXLE_SPACING",
    "MAX_ELEMENTS_PER_SPAN",
    "MIN_RAIL_ELEMENT_LENGTH",
    "MAX_DOFS",
    "MAX_AXLE_LOAD",
    "WARN_AXLE_LOAD",
    "WARN_MIN_AXLE_LOAD",
    "MIN_SUSPENSION_HZ",
    "WARN_PRIMARY_HZ",
    "WARN_BODY_BOUNCE_HZ",
    "MIN_REFINE_KMH",
    "check_speed",
    "speed_count",
]

#: Environment variable that lifts the resource limits (memory, steps, speeds, DOFs) for a
#: deliberate big run; the command line's ``--force`` sets it.  Limits on physically
#: meaningless input are not lifted.
FORCE_ENV = "RAILBRIDGE_FORCE"

#: Above this speed [km/h] a case is refused: the wheeled-train record is 574.8 km/h (TGV,
#: 2007) and EN 1991-2 6.4.6.2 asks for speeds up to 1.2 x the line speed (about 420 km/h for
#: the fastest lines); 1000 km/h is nearly twice the record and near the speed of sound, where
#: neither the moving-load model nor the track models mean anything.
MAX_SPEED_KMH = 1000.0
#: Above this speed [km/h] a warning: beyond the wheeled-train record (574.8 km/h).
WARN_SPEED_KMH = 600.0
#: Most speeds in one sweep (unless forced): 10 000 speeds are a 0.05 km/h grid over
#: 140-640 km/h, 10x finer than the 0.5 km/h the peak refinement reaches by bisection; more
#: is a slip of the step (e.g. 1e-6 km/h).
MAX_SPEEDS = 10_000
#: Most speeds even when forced: the list itself would be too long to be meant.
HARD_MAX_SPEEDS = 1_000_000
#: Shortest axle spacing [m] in a train file: the closest axles of railway vehicles (freight
#: bogies, light rail) are about 1.4-1.8 m apart, and two wheels of 0.8-1 m diameter cannot
#: be closer than about 0.9 m; two axles within 0.5 m are a typing slip (often a duplicate).
MIN_AXLE_SPACING = 0.5
#: Most deck elements on the longest span.  The assembled stiffness carries a rounding of
#: about eps |K| (eps = 2.2e-16), which shifts omega_1^2 by about 3 eps (L/h)^4 / pi^4
#: relative: measured on the 23.5 m reference viaduct f1 = 2.7244 Hz is off by 0.008 % at
#: 2350 elements, 0.2 % at 4700, 1.7 % at 11 750 and 77 % at 23 500 (4.83 Hz).  No eigen
#: solver can repair rounding in K itself (static and dynamic solves suffer the same), so
#: the mesh is bounded: 2000 elements per span keep f1 within about 0.005 %, and are 50x the
#: ~40 elements that converge the reference viaduct.
MAX_ELEMENTS_PER_SPAN = 2000
#: Shortest rail element [m]: the contact force is converged to 0.7 % at half the 0.6 m
#: sleeper spacing (docs/interaction-validation.md); 0.01 m is 30x finer and already gives
#: over 5000 rail elements on the reference line (53.5 m).  Finer meshes only cost time.
MIN_RAIL_ELEMENT_LENGTH = 0.01
#: Most DOFs of a model (unless forced): the reference viaduct with Model III has about 400;
#: 200 000 DOFs at 1.1e-8 s per DOF and step integrate one 10 s passage at dt = 1 ms in about
#: 20 s per speed, which is the most a railway bridge model plausibly needs.
MAX_DOFS = 200_000

# --- train data (railbridge.model.train_plausibility) ------------------------------------------
#: An axle load above this [N] is refused: four times LM71's 250 kN point load and 2.5 times
#: the heaviest axles in service (40 t heavy haul, 392 kN); no railway vehicle has a 100 t
#: axle.  The slips it catches: masses in g or loads typed 1000x (a 1000x [[cars]] mass gave
#: 120 MN axles and 7.5 m of deflection, issue 23).
MAX_AXLE_LOAD = 1000e3
#: ... warned above this [N]: heavier than any axle in service (heavy haul 40 t = 392 kN;
#: European freight 22.5-25 t, TSI high-speed trains at most 17 t = 167 kN).
WARN_AXLE_LOAD = 400e3
#: ... and warned below this [N]: the lightest railway axles (light rail, empty wagons) carry
#: 50-60 kN; 20 kN is a load given in kN where N is meant (170 for 170e3).
WARN_MIN_AXLE_LOAD = 20e3
#: A suspension frequency f below this [Hz] is refused: its static deflection under the load
#: it carries, g / (2 pi f)^2, would be 25 m -- no spring carries a vehicle like that; a
#: primary suspension of 2.4 N/m (an MN/m slip) gives 0.002 Hz.
MIN_SUSPENSION_HZ = 0.1
#: Band [Hz] of the sprung mass of an axle on its primary suspension (the per-axle model, and
#: the per-axle equivalent of a multibody car: k1 against the load P/g - M_w it carries):
#: railway vehicles lie at 1.5-8 Hz (the ICE2 estimate 2.5 Hz, the AVE S-103 2.1 Hz); outside
#: 0.5-10 Hz a warning (0.5 Hz: 1 m of static deflection).
WARN_PRIMARY_HZ = (0.5, 10.0)
#: Band [Hz] of a car body's bounce on its secondary suspension (bogies held,
#: sqrt(sum k2 / body mass) / 2 pi): railway coaches are built for about 0.7-1.5 Hz (the
#: library cars 0.6-1.8 Hz); outside 0.5-2 Hz a warning.  The Eurostar's EC1 (k2 = 90 kN/m as
#: published) bounces at 0.31 Hz.
WARN_BODY_BOUNCE_HZ = (0.5, 2.0)


#: Finest peak refinement [km/h] (``[design] refine_kmh``, a study's ``tolerance_kmh``,
#: ``fleet --refine-kmh``): 50x finer than the default 0.5 km/h, and far finer than the
#: speed of a real train is known; bisecting further only adds runs (and below about 1e-12
#: km/h the midpoints stop changing in floating point, so the bisection would never end).
MIN_REFINE_KMH = 0.01


def force_requested(force: bool | None = None) -> bool:
    """Whether resource limits are lifted: ``force`` if given, else ``RAILBRIDGE_FORCE`` set to
    anything but ``""``, ``"0"``, ``"false"``, ``"no"``."""
    if force is not None:
        return bool(force)
    return os.environ.get(FORCE_ENV, "").strip().lower() not in ("", "0", "false", "no")


def check_speed(v, error, key: str) -> float:
    """One train speed [km/h]: a finite number in (0, :data:`MAX_SPEED_KMH`].

    ``error(key, message)`` builds the exception.
    """
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise error(key, f"expected a positive speed in km/h, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise error(key, f"expected a finite, positive speed in km/h, got {v}")
    if not v > 0:
        raise error(key, f"expected a positive speed in km/h (> 0), got {v:g}")
    if v > MAX_SPEED_KMH:
        raise error(
            key,
            f"{v:g} km/h is far outside railway practice (wheeled-train record 574.8 km/h; EN 1991-2 "
            f"checks up to 1.2 x the line speed, about 420 km/h): speeds above {MAX_SPEED_KMH:g} km/h "
            f"are refused; is the value in km/h (not m/h or m/s x 1000)?",
        )
    return v


def speed_count(start: float, stop: float, step: float) -> int:
    """How many speeds ``start:stop:step`` gives (as :func:`~railbridge.model.analysis.speed_range`)."""
    return int(math.floor((stop - start) / step + 1e-9)) + 1
