"""Track lines on the deck and the trains that run on them.

A *line* is a running line at a lateral position ``y`` [m] from the deck axis (the sign
convention of :mod:`railbridge.model.torsion`), with its own track model or none (the
wheels then run on the deck at ``y``).  A case without ``[[lines]]`` has one line at
``y = 0`` carrying its ``[track]``, exactly as before lines existed.

A *train run* puts a train on a line, in a direction (``"forward"``: in +x, entering at the
left end of the modelled running surface; ``"reverse"``: in -x, entering at its right end)
and with a delay: it enters the model ``delay_s`` after t = 0.  Several runs meet or follow
one another on the deck.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from .analysis import check_label
from .track import Track
from .train import Train

__all__ = ["Line", "TrainRun", "DIRECTIONS", "DEFAULT_LINE", "MAX_LINE_OFFSET"]

#: The directions a train may run in.
DIRECTIONS = ("forward", "reverse")
#: The name of the one line of a case without ``[[lines]]``.
DEFAULT_LINE = "track"
#: Largest |y| of a line or an output point [m]: the widest railway decks (four tracks) are
#: about 25 m wide; a line 30 m off the axis is a unit slip (mm?), not a deck.
MAX_LINE_OFFSET = 15.0


@dataclass(frozen=True)
class Line:
    """One running line.

    Attributes
    ----------
    name : str
        Label (names the line in ``[train] line`` and in results).
    y : float
        Lateral position of the track axis from the deck axis [m].
    track : Track or None
        Its ballasted track (Models I-III); None: the wheels run on the deck at ``y``.
    """

    name: str
    y: float = 0.0
    track: Track | None = None

    def __post_init__(self):
        check_label(self.name, "the line name")
        if not (isinstance(self.y, (int, float)) and math.isfinite(self.y) and abs(self.y) <= MAX_LINE_OFFSET):
            raise ValueError(f"a line's y must be a lateral position within +-{MAX_LINE_OFFSET:g} m of the deck axis, "
                             f"got {self.y!r}: is it in m?")
        object.__setattr__(self, "y", float(self.y))


@dataclass(frozen=True)
class TrainRun:
    """One train on one line.

    Attributes
    ----------
    train : Train
    line : str
        The :class:`Line` it runs on.
    direction : {"forward", "reverse"}
    delay_s : float
        When its leading axle enters the model, after t = 0 [s] (>= 0).
    meet_at_m : float or None
        Instead of a delay (a train after the first, running the other way): the position x
        [m] where its leading axle meets the first train's; its delay then follows from the
        speed (:func:`railbridge.passage.train_delays`).
    """

    train: Train
    line: str = DEFAULT_LINE
    direction: Literal["forward", "reverse"] = "forward"
    delay_s: float = 0.0
    meet_at_m: float | None = None

    def __post_init__(self):
        if self.direction not in DIRECTIONS:
            raise ValueError(f"direction must be \"forward\" or \"reverse\", got {self.direction!r}")
        if not (isinstance(self.delay_s, (int, float)) and math.isfinite(self.delay_s) and self.delay_s >= 0):
            raise ValueError(f"delay_s must be a time >= 0 s, got {self.delay_s!r}")
        object.__setattr__(self, "delay_s", float(self.delay_s))
        if self.meet_at_m is not None:
            if not (isinstance(self.meet_at_m, (int, float)) and math.isfinite(self.meet_at_m)):
                raise ValueError(f"meet_at_m must be a position in m, got {self.meet_at_m!r}")
            if self.delay_s != 0.0:
                raise ValueError("give delay_s or meet_at_m, not both")
            object.__setattr__(self, "meet_at_m", float(self.meet_at_m))

    @property
    def reverse(self) -> bool:
        return self.direction == "reverse"
