"""A complete analysis case: bridge + track + train + analysis + outputs."""

from __future__ import annotations

from dataclasses import dataclass, replace

from .analysis import Analysis, OutputPoint
from .bridge import Bridge
from .train import Train

__all__ = ["Case", "TRAIN_MODELS", "TRACK_MODELS"]

#: Train models of the case-file format, and whether this version implements them.
TRAIN_MODELS = {"moving-loads": True, "sprung-mass": False}
#: Track models of the case-file format, and whether this version implements them.
TRACK_MODELS = {"none": True, "I": False, "II": False, "III": False}


@dataclass(frozen=True)
class Case:
    """Everything one analysis needs.

    Attributes
    ----------
    title : str
    bridge : Bridge
    train : Train
    analysis : Analysis
    outputs : tuple of OutputPoint
        At least one; by default mid-span of every span.
    train_model : str
        ``"moving-loads"``.
    track_model : str
        ``"none"``.
    """

    title: str
    bridge: Bridge
    train: Train
    analysis: Analysis
    outputs: tuple[OutputPoint, ...]
    train_model: str = "moving-loads"
    track_model: str = "none"

    def __post_init__(self):
        if not self.outputs:
            raise ValueError("a case needs at least one output point")
        names = [o.name for o in self.outputs]
        if len(set(names)) != len(names):
            raise ValueError(f"output names must be unique, got {names}")
        for o in self.outputs:
            if not (0.0 <= o.x <= self.bridge.length):
                raise ValueError(f"output {o.name!r} at x = {o.x} m is outside the bridge [0, {self.bridge.length}] m")

    def with_speeds(self, speeds_kmh) -> "Case":
        """The same case with other speeds [km/h]."""
        return replace(self, analysis=replace(self.analysis, speeds_kmh=tuple(float(v) for v in speeds_kmh)))

    @staticmethod
    def midspan_outputs(bridge: Bridge) -> tuple[OutputPoint, ...]:
        """Default outputs: the middle of every span."""
        xs = bridge.support_positions
        if len(bridge.spans) == 1:
            return (OutputPoint("midspan", float(xs[0] + bridge.spans[0] / 2)),)
        return tuple(
            OutputPoint(f"span{i + 1}_mid", float(xs[i] + s / 2)) for i, s in enumerate(bridge.spans)
        )
