"""The ``[analysis]`` and ``[[output]]`` tables of a case file: speeds, solution method, time
step and integrator, and the output points.
"""

from __future__ import annotations

import logging
import math
from typing import Any, Literal, cast

from ..errors import CaseError
from ..model.analysis import HISTORIES, Analysis, Layer, OutputPoint, speed_range
from ..model.bridge import Bridge
from ..model.case import Case
from ..model.limits import FORCE_ENV, HARD_MAX_SPEEDS, MAX_SPEEDS, check_speed, force_requested, speed_count
from ..model.track import Track
from ..solvers import AUTO, SOLVERS
from ..tables import Table, did_you_mean

__all__ = ["parse_speeds", "parse_analysis", "parse_outputs"]

log = logging.getLogger(__name__)


def parse_speeds(value: Any, error, key: str = "speeds_kmh") -> tuple[float, ...]:
    """Speeds [km/h] from ``{start, stop, step}``, a list, or a ``"start:stop:step"`` string.

    Every speed must be finite, > 0 and at most :data:`~railbridge.model.limits.MAX_SPEED_KMH`;
    a range may hold at most :data:`~railbridge.model.limits.MAX_SPEEDS` speeds (more with
    ``RAILBRIDGE_FORCE``), counted before the list is made.
    """
    if isinstance(value, str):
        parts = value.split(":")
        try:
            nums = [float(p) for p in parts]
        except ValueError:
            nums = []
        if len(nums) == 1:
            return (check_speed(nums[0], error, key),)
        if len(nums) != 3:
            raise error(key, f"expected a speed or 'start:stop:step' in km/h, got {value!r}")
        value = {"start": nums[0], "stop": nums[1], "step": nums[2]}
    if isinstance(value, dict):
        unknown = set(value) - {"start", "stop", "step"}
        if unknown:
            k = sorted(unknown)[0]
            raise error(f"{key}.{k}", f"unknown key '{k}'{did_you_mean(k, ('start', 'stop', 'step'))}; allowed keys here: start, step, stop")
        # through ``error``, so that messages carry the file and the full key path
        start, stop = (
            check_speed(value[k], error, f"{key}.{k}") if k in value else _missing(error, key, k) for k in ("start", "stop")
        )
        step = value["step"] if "step" in value else _missing(error, key, "step")
        if isinstance(step, bool) or not isinstance(step, (int, float)) or not math.isfinite(step) or not step > 0:
            raise error(f"{key}.step", f"the speed step must be a finite number > 0 km/h, got {step!r}")
        if stop < start:
            raise error(key, f"stop ({stop:g} km/h) is below start ({start:g} km/h): speeds must increase")
        n = speed_count(start, stop, float(step))
        if n > HARD_MAX_SPEEDS or (n > MAX_SPEEDS and not force_requested()):
            # refused before the list is made: a step of 1e-9 km/h would be 1.6e11 speeds
            limit = HARD_MAX_SPEEDS if n > HARD_MAX_SPEEDS else MAX_SPEEDS
            raise error(
                key,
                f"{start:g} to {stop:g} km/h every {step:g} km/h gives {n:.4g} speeds, more than {limit} "
                f"(a step of at least {(stop - start) / (limit - 1):.3g} km/h here; peaks are refined by "
                f"bisection, see [refine]); is the step in km/h?"
                + ("" if n > HARD_MAX_SPEEDS else f" For a deliberate big sweep use --force ({FORCE_ENV}=1)"),
            )
        return speed_range(start, stop, float(step))
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]
    if isinstance(value, list) and value:
        out = [check_speed(v, error, f"{key}[{i}]") for i, v in enumerate(value)]
        if len(out) > MAX_SPEEDS and not force_requested():
            raise error(key, f"{len(out)} speeds, more than {MAX_SPEEDS}; for a deliberate big sweep use --force ({FORCE_ENV}=1)")
        for i in range(1, len(out)):
            if out[i] <= out[i - 1]:
                raise error(key, f"speeds must be strictly increasing; {out[i]:g} follows {out[i - 1]:g} km/h")
        return tuple(out)
    raise error(key, f"expected {{start, stop, step}} in km/h, a list of speeds, or 'start:stop:step', got {value!r}")


def _missing(error, key, sub):
    raise error(f"{key}.{sub}", "this key is required")


def parse_analysis(top: Table) -> Analysis:
    a = top.sub("analysis", required=True)
    # the schemes and their parameters from the registry; which scheme owns which
    # parameter is checked by make_integrator
    from ..integrate import INTEGRATORS
    from ..integrate import PARAMETERS as parameter_keys

    integrator = a.string("integrator", "newmark", choices=tuple(INTEGRATORS))
    params = {}
    for k in parameter_keys:
        v = a.number(k, None)  # read even when absent, so finish() lists it as allowed
        if v is not None:
            params[k] = v
    # "auto" (or no dt): the method's own step from the model's acceleration cut-off
    given = a.raw("dt", "auto")
    if isinstance(given, str) and given != "auto":
        raise a.error("dt", f"expected a number (the time step in s) or \"auto\", got {given!r}")
    dt = None if given == "auto" else a.number("dt", unit="s", positive=True)
    speeds = parse_speeds(a.raw("speeds_kmh", required=True), a.error)
    free = a.number("free_vibration", 1.0, unit="s", minimum=0.0)
    cutoff = a.number("cutoff_frequency", None, unit="Hz", positive=True)
    solver = a.string("solver", AUTO, choices=(AUTO, *SOLVERS))
    modes = _parse_modes(a, solver)
    if solver != AUTO:
        unread = [k for k in ("integrator", *parameter_keys) if a.has(k) and f"analysis.{k}" not in SOLVERS[solver].reads]
        if unread:  # e.g. an integrator left in a file switched to the modal solver: harmless
            log.warning("%s: [analysis] %s not read by solver = %r (ignored)", a.source or "case",
                        ", ".join(unread), solver)
    acc = a.number("train_acceleration", 0.0, unit="m/s^2")  # at most a train's: Analysis's rule
    forces = a.raw("internal_forces", True)
    if not isinstance(forces, bool):
        raise a.error("internal_forces", f"expected true or false, got {forces!r}")
    histories = a.string("histories", "governing", choices=HISTORIES)
    a.finish()
    # validate the parameters against the chosen scheme now, so the error names the file
    from ..integrate import make_integrator

    try:
        make_integrator(integrator, params)
    except CaseError as exc:
        raise CaseError(exc.detail, key=exc.key, source=a.source) from None
    with a.building():
        return Analysis(integrator, params, dt, speeds, free, cutoff, solver, modes, acc, forces, histories)


def _parse_modes(a: Table, solver: str) -> int | None:
    """``modes``: ``"auto"`` (None) or an integer >= 1; only where a modal solver reads it."""
    v = a.raw("modes", "auto")
    if not a.has("modes"):
        return None
    if solver != AUTO and "analysis.modes" not in SOLVERS[solver].reads:
        readers = " or ".join(n for n, s in SOLVERS.items() if "analysis.modes" in s.reads)
        raise a.error("modes", f"modes is read by the {readers} solver only; with solver = {solver!r} it has no effect: "
                               f"remove it, or use solver = \"{readers}\"")
    if v == "auto":
        return None
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise a.error("modes", f"expected \"auto\" or an integer >= 1 (the number of lowest modes), got {v!r}")
    return v


def parse_outputs(top: Table, bridge: Bridge, track: Track | None, lines=()) -> tuple[OutputPoint, ...]:
    from .lines_file import output_offset

    outs = []
    for o in top.tables("output"):
        name = o.string("name")
        x = o.number("x", unit="m")
        layer = o.string("layer", "deck", choices=("deck", "rail", "sleeper", "ballast"))
        # a chain of decks: which deck end a point at a joint without a gap is (the left deck's, or the right's)
        side = o.string("side", None, choices=("left", "right")) if bridge.has_joints else None
        y = output_offset(o, layer, bridge, lines)  # a deck with torsion: the point's lateral position
        o.finish()
        with o.building():  # the name (a label that names result files), the side, the lateral position
            outs.append(OutputPoint(name, x, cast(Layer, layer), cast(Literal["left", "right"] | None, side), y))
    # on its layer (a track layer: its line's), not in a joint's gap, and each name once: the Case's rules
    return tuple(outs) or Case.midspan_outputs(bridge)
