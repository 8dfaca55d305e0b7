"""What to compute: integrator, time step, speeds and output points."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import FieldError

__all__ = ["OutputPoint", "Analysis", "Layer", "speed_range", "check_label", "HISTORIES"]

#: The structural layers an output point can be on (rail, sleeper and ballast with a track).
Layer = Literal["deck", "rail", "sleeper", "ballast"]

#: What a sweep keeps of its passages' time histories (``[analysis] histories``):
#: ``"governing"`` the speeds of the governing values and those the figures show
#: (:func:`railbridge.post.envelopes.history_speeds`), ``"all"`` every speed, ``"none"`` none.
HISTORIES = ("governing", "all", "none")


def speed_range(start: float, stop: float, step: float) -> tuple[float, ...]:
    """Speeds from ``start`` to ``stop`` inclusive every ``step`` (same unit in and out).

    The end point is kept when ``stop - start`` is a multiple of ``step`` up to rounding.
    """
    if not (step > 0):
        raise ValueError(f"speed step must be > 0, got {step}")
    if not (stop >= start):
        raise ValueError(f"speed stop ({stop}) must not be below start ({start})")
    n = int(math.floor((stop - start) / step + 1e-9))
    return tuple(round(start + i * step, 10) for i in range(n + 1))


@dataclass(frozen=True)
class OutputPoint:
    """A point where histories are recorded.

    Attributes
    ----------
    name : str
        Label used in result files.
    x : float
        Position from the left end of the bridge [m].
    layer : str
        Which structural layer: ``"deck"``; with a track also ``"rail"``, and
        ``"sleeper"`` (Models II, III), ``"ballast"`` (Model III).
    side : {"left", "right"} or None
        A deck point at a deck joint without a gap, where two deck ends meet at one x: the
        end of the deck to the ``"left"`` or the start of the one to the ``"right"`` (the
        default, None, is the right one, as a load at that x stands on it).
    y : float
        Lateral position on the deck from its axis [m] (:mod:`railbridge.model.torsion`):
        a deck point then moves by ``w + y phi`` (a deck with torsion; 0 otherwise); a
        track-layer point lies on the line at that ``y``.
    """

    name: str
    x: float
    layer: Layer = "deck"
    # left out of the settings digest at its default (railbridge.io.case_digest.OMIT_DEFAULT)
    side: Literal["left", "right"] | None = field(default=None, metadata={"digest_omits_default": True})
    y: float = field(default=0.0, metadata={"digest_omits_default": True})

    def __post_init__(self):
        try:
            check_label(self.name, "the output name")
        except ValueError as exc:
            raise FieldError("name", str(exc)) from None
        if not (isinstance(self.y, (int, float)) and not isinstance(self.y, bool) and math.isfinite(self.y)):
            raise FieldError("y", f"the output's y must be a lateral position in m, got {self.y!r}")
        object.__setattr__(self, "y", float(self.y))
        if self.side not in (None, "left", "right"):
            raise FieldError("side", f"the output's side must be \"left\" or \"right\" (of a deck joint), got {self.side!r}")
        if self.side is not None and self.layer != "deck":
            raise FieldError("side", f"an output's side (of a deck joint) is for deck points, not the {self.layer}")


#: Longest output name: it becomes part of file names (``figures/envelope_<name>.png``), which
#: file systems limit to 255 bytes; 64 characters is a long label.
MAX_LABEL_LENGTH = 64
#: Characters an output name may hold besides letters and digits (of any script): a label is
#: used as part of file names, so no path separator, no character Windows refuses in a file
#: name (``<>:"/\|?*``) and no control character.
LABEL_PUNCTUATION = " _-.,=+()[]'#@%&~"
#: Names Windows reserves for devices, refused whatever the case (``con``, ``com1``, ...).
RESERVED_NAMES = {"con", "prn", "aux", "nul", *(f"com{i}" for i in range(1, 10)), *(f"lpt{i}" for i in range(1, 10))}


def check_label(name, what: str) -> str:
    """``name`` as a label that is also a safe part of a file name: a non-empty string of
    letters, digits and :data:`LABEL_PUNCTUATION`, at most :data:`MAX_LABEL_LENGTH` long, not
    starting or ending with a space or a dot, without ``..``, not a reserved device name.

    Raises
    ------
    ValueError
        With what is wrong and an example of what is accepted.
    """
    hint = "a label such as \"midspan\", \"span2_mid\" or \"L_8\" (it names result files)"
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"{what} must be a non-empty string: {hint}; got {name!r}")
    bad = sorted({c for c in name if not (c.isalnum() or c in LABEL_PUNCTUATION)})
    if bad:
        seps = [c for c in bad if c in "/\\"]
        why = "a path separator: a name is a label, not a path" if seps else "characters not allowed in a file name"
        raise ValueError(f"{what} {name!r} holds {why} ({' '.join(repr(c) for c in bad)}); use {hint}")
    if ".." in name or name[0] in " ." or name[-1] in " .":
        raise ValueError(f"{what} {name!r} must not contain '..' nor start or end with a dot or a space; use {hint}")
    if len(name) > MAX_LABEL_LENGTH:
        raise ValueError(f"{what} is {len(name)} characters long, more than {MAX_LABEL_LENGTH}; use {hint}")
    if name.lower() in RESERVED_NAMES:
        raise ValueError(f"{what} {name!r} is a device name on Windows; use {hint}")
    return name


#: Largest |train acceleration| accepted [m/s^2]: emergency braking of high-speed trains is
#: about 1.2-1.5 m/s^2 and starting about 0.5-1 m/s^2; 5 m/s^2 (half of g) is far beyond
#: adhesion, so a larger value is a unit slip (km/h per s?), not a train.
MAX_TRAIN_ACCELERATION = 5.0


@dataclass(frozen=True)
class Analysis:
    """Time integration and speed sweep settings.

    Attributes
    ----------
    integrator : str
        Registry name, e.g. ``"newmark"``.
    integrator_parameters : dict
        Scheme parameters by name (``beta``, ``gamma``, ``theta``, ``alpha``, ``rho_inf``).
    dt : float or None
        Time step [s]; None (``dt = "auto"`` in a case file, or no ``dt``): the method's own
        step from the model's acceleration cut-off (:mod:`railbridge.model.time_step`),
        chosen when the run is prepared (``Prepared.case`` carries it).
    speeds_kmh : tuple of float
        Train speeds [km/h], strictly increasing.
    free_vibration : float
        Time simulated after the last axle leaves the bridge [s].
    cutoff_frequency : float or None
        Frequency cut-off for the filtered deck acceleration [Hz]; ``None`` = EN 1990 A2
        rule max(30 Hz, 1.5 f1, f3).
    solver : str
        A name of the solution methods' registry (:data:`railbridge.solvers.SOLVERS`: ``"fe"``,
        ``"modal"``, ``"der"``, ``"lir"``), or ``"auto"`` when the case does not say (see
        :attr:`resolved_solver`); an unknown name is refused by the case reader and by
        :func:`railbridge.solve.prepare`.
    modes : int or None
        Modes of the modal solver: ``None`` = automatic (every deck bending mode up to three
        times the acceleration cut-off, :func:`railbridge.modal.basis.modal_basis`), else that
        many of the lowest.
    train_acceleration : float
        Constant acceleration of the train [m/s^2] from the moment its leading axle enters
        the model (where ``speeds_kmh`` are its speeds); negative brakes it, to a stop on or
        past the bridge (it does not reverse).  0 = constant speed.
    internal_forces : bool
        Compute the deck's bending moments and shears (:mod:`railbridge.fe.section_forces`); False saves their cost (on the bundled 17-element
        viaduct about half the run time of the time integration).
    histories : str
        What a sweep keeps of the time histories in ``histories.nc`` (:data:`HISTORIES`):
        ``"governing"`` (default) those of the speeds of the governing values and of the
        figures, ``"all"`` every speed's, ``"none"`` none.  Every envelope row is computed
        from the full history of its passage whatever is kept: this changes no number, only
        what is written (the settings digest leaves it out, so a sweep resumes across it).
    """

    integrator: str = "newmark"
    integrator_parameters: dict = field(default_factory=dict)
    dt: float | None = None
    speeds_kmh: tuple[float, ...] = (140.0,)
    free_vibration: float = 1.0
    cutoff_frequency: float | None = None
    solver: str = "auto"
    modes: int | None = None
    train_acceleration: float = 0.0
    internal_forces: bool = True
    histories: str = "governing"

    @property
    def resolved_solver(self) -> str:
        """The solver of run, sweep and study: :attr:`solver`, with ``"auto"`` meaning
        ``"fe"`` (``railbridge check`` resolves ``"auto"`` itself, per design train)."""
        return "fe" if self.solver == "auto" else self.solver

    @property
    def resolved_dt(self) -> float:
        """The time step [s] of a prepared case: :attr:`dt`, which the solution method has set
        where the case left it automatic (``Solver.with_time_step``); ValueError while it is
        still None (code that steps a case it has not prepared)."""
        if self.dt is None:
            raise ValueError("analysis.dt is automatic (None) and not chosen yet: prepare the case with its "
                             "solution method first (railbridge.solve.prepare)")
        return self.dt

    def __post_init__(self):
        if self.dt is not None and not (math.isfinite(self.dt) and self.dt > 0):
            raise FieldError("dt", f"dt must be > 0 s or None (automatic), got {self.dt}")
        sp = np.asarray(self.speeds_kmh, dtype=float)
        if sp.size == 0 or np.any(~np.isfinite(sp)) or np.any(sp <= 0):
            raise FieldError("speeds_kmh", f"speeds must be positive, got {self.speeds_kmh}")
        if np.any(np.diff(sp) <= 0):
            raise FieldError("speeds_kmh", f"speeds must be strictly increasing, got {self.speeds_kmh}")
        if not (math.isfinite(self.free_vibration) and self.free_vibration >= 0):
            raise FieldError("free_vibration", f"free_vibration must be >= 0 s, got {self.free_vibration}")
        if self.cutoff_frequency is not None and not (self.cutoff_frequency > 0):
            raise FieldError("cutoff_frequency", f"cutoff_frequency must be > 0 Hz, got {self.cutoff_frequency}")
        acc = self.train_acceleration
        if not (math.isfinite(acc) and abs(acc) <= MAX_TRAIN_ACCELERATION):
            raise FieldError("train_acceleration", f"{acc:g} m/s^2 is beyond any train (emergency braking is about "
                                                   f"-1.5, starting about +1 m/s^2; at most +-{MAX_TRAIN_ACCELERATION:g} "
                                                   "accepted): is it in m/s^2?")
        if self.histories not in HISTORIES:
            raise FieldError("histories", f"histories must be one of {', '.join(map(repr, HISTORIES))}, got {self.histories!r}")
        if self.modes is not None and (isinstance(self.modes, bool) or not isinstance(self.modes, int) or self.modes < 1):
            raise FieldError("modes", f"modes must be an integer >= 1 or None (automatic), got {self.modes!r}")
