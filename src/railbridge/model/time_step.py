"""The time step a method takes when the case leaves it to the method (``[analysis] dt =
"auto"``, or no ``dt``): from the highest frequency the results keep, the EN 1990 A2 cut-off
of the filtered deck acceleration.

Measured (``benchmarks/timestep_study.py``: the largest filtered deck acceleration over the
eighth points of every span, 1 km/h apart over a resonance, each method against itself at
dt = 1/16 ms, on five decks: the 23.5 m reference viaduct and a 38 m steel-composite deck
(cut-offs 30 and 33.5 Hz, ICE2), a 15 m prestressed span (48.7 Hz, HSLM-A1), a stiff 10 m span
(84.8 Hz, HSLM-A4) and a 20 + 25 + 20 m continuous deck (30 Hz, ICE2)):

=====================  ==================================  ================================
steps per period of    FE time integration (Newmark),      modal recursion (its only error
the cut-off            largest error                       is the sampling of the peak)
=====================  ==================================  ================================
5.9                    -1.18 %                             -0.33 %
10-17                  -0.85 % (11.8), +0.79 % (10.3)      -0.14 %
20-30                  +0.28 % (20.5), -0.23 % (23.6)      -0.05 %
41-67                  -0.10 %                             -0.02 %
82-133                 -0.03 %                             -0.003 %
=====================  ==================================  ================================

So the time integration takes :data:`FE_STEPS_PER_CUTOFF` steps a cut-off period (deck
accelerations within 0.1 % of the converged value, well inside the 0.5 % asked of them) and
the modal recursion :data:`MODAL_STEPS_PER_CUTOFF` (0.14 %); the two methods then agree to
their own difference (the modes the recursion keeps: 0.005-0.41 % on these decks).  A given
step with fewer steps than :data:`WARN_STEPS_PER_CUTOFF` (FE) or
:data:`MODAL_STEPS_PER_CUTOFF` (modal) is warned about.  Steps are 1 ms halved as often as needed, so
that the time grid of every auto step is a sub-grid of the 1 ms one (and runs stay
comparable across decks).  Pure functions, no numerics imported: the case reader may use them.
"""

from __future__ import annotations

import math

__all__ = ["FE_STEPS_PER_CUTOFF", "MODAL_STEPS_PER_CUTOFF", "MODAL_TORSION_STEPS_PER_CUTOFF", "WARN_STEPS_PER_CUTOFF",
           "BASE_STEP", "auto_time_step", "steps_per_cutoff_period"]

#: Steps per period of the acceleration cut-off of the automatic step of the time integration.
FE_STEPS_PER_CUTOFF = 40
#: Of the exact modal recursion (its only error is the sampling of the peak).
MODAL_STEPS_PER_CUTOFF = 10
#: Of the modal recursion on a deck with torsion: at a point off the deck axis the filtered
#: acceleration has a kick as each axle passes (the static twist line's kink under the load,
#: :data:`railbridge.modal.basis.AUTO_TORSION_CUTOFF_MULTIPLE`), whose high torsional modes
#: the recursion's first-order hold of their loads resolves only with short steps.  Measured
#: (tests/test_torsion.py, the eccentric force at (L/2, 6 m) against the continuous beam's
#: solution): 3.3 ms 26 %, 0.83 ms 2.1 %, 0.5 ms 1.0 %, 0.25 ms 0.6 % (the time integration:
#: 0.83 ms 0.35 %, 0.5 ms 0.11 %).
MODAL_TORSION_STEPS_PER_CUTOFF = 60
#: A given step with fewer steps per cut-off period than this is warned about (the FE peak
#: deck acceleration may then be off by up to 1 %).
WARN_STEPS_PER_CUTOFF = 20
#: The longest automatic step [s]; shorter ones are this halved.
BASE_STEP = 1e-3


def auto_time_step(cutoff_hz: float, steps_per_period: int = FE_STEPS_PER_CUTOFF) -> float:
    """The automatic time step [s]: :data:`BASE_STEP` halved until it gives at least
    ``steps_per_period`` steps per period of ``cutoff_hz`` [Hz].

    >>> auto_time_step(30.0), auto_time_step(90.0), auto_time_step(30.0, MODAL_STEPS_PER_CUTOFF)
    (0.0005, 0.00025, 0.001)
    """
    if not (math.isfinite(cutoff_hz) and cutoff_hz > 0):
        raise ValueError(f"the cut-off must be a finite frequency > 0 Hz, got {cutoff_hz!r}")
    k = max(0, math.ceil(math.log2(BASE_STEP * steps_per_period * cutoff_hz) - 1e-12))
    return BASE_STEP / 2 ** k


def steps_per_cutoff_period(dt: float, cutoff_hz: float) -> float:
    """``1 / (dt f_c)``: how many steps of ``dt`` [s] one period of the cut-off [Hz] has."""
    return 1.0 / (dt * cutoff_hz)
