"""Resource guards of a case: the memory its histories need, the steps of its longest passage
and the size of its model, checked before anything big is allocated.

Each refuses the case with a :class:`~railbridge.errors.CaseError` naming the key to change,
unless forced (``--force``, ``RAILBRIDGE_FORCE=1`` or ``prepare(..., force=True)``); the
plausibility guards of the deck and the track are in :mod:`railbridge.guards`.
"""

from __future__ import annotations

import math
import os

from .errors import CaseError
from .guards import check_units
from .model.case import Case
from .model.limits import FORCE_ENV
from .model.train_models import train_model

__all__ = ["check_resources", "check_model_size", "estimated_dofs", "available_memory", "history_bytes",
           "MAX_STEPS_PER_RUN", "MEMORY_FRACTION"]

#: Most steps in one passage (unless forced): the longest train (400 m) at a slow 20 km/h
#: takes 75 s, 75 000 steps at dt = 1 ms (already finer than any convergence needs); 1e7 is
#: 130x that, reached only by a slip (dt = 1e-7 s, free_vibration = 1e6 s).
MAX_STEPS_PER_RUN = 10_000_000
#: The histories a sweep holds may take at most this share of the available memory (the
#: rest is for the interpreter, the kernels and the netCDF writer's buffers).
MEMORY_FRACTION = 0.5
#: Bytes per time step and output point held per speed: displacement, filtered and raw
#: acceleration (float64), twice (the runs, and histories.nc being assembled from them).
_BYTES_PER_STEP_POINT = 2 * 3 * 8
#: Bytes per time step and axle of a sprung-mass run (contact force, sprung acceleration,
#: float64, and the contact state).
_BYTES_PER_STEP_AXLE = 8 + 8 + 1


def available_memory() -> int:
    """Memory available to this process now [bytes]: ``MemAvailable`` of /proc/meminfo, else
    the physical memory (``os.sysconf``), else 8 GiB."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 8 << 30


def _steps(case: Case, speed_kmh: float) -> int:
    from .passage import passage

    return passage(case, speed_kmh).n_steps


def history_bytes(case: Case) -> tuple[int, int]:
    """``(bytes, most steps of one run)`` of the histories a sweep of ``case`` holds: every
    speed's displacement and accelerations at every output point (kept for histories.nc and
    copied once into it), plus one run's contact histories with sprung-mass vehicles."""
    n_points = len(case.outputs)
    steps = [_steps(case, v) + 1 for v in case.analysis.speeds_kmh]
    total = sum(steps) * (8 + n_points * _BYTES_PER_STEP_POINT)
    if case.interaction:
        # per axle: contact force and state; per recorded vehicle row (sprung mass, or three
        # points per car body) an acceleration
        bodies = train_model(case.train_model).car_bodies  # three recorded points per car body
        rows = case.train.n_axles + (3 * case.train.require_cars().n_bodies if bodies else 0)
        total += max(steps) * rows * _BYTES_PER_STEP_AXLE
    return int(total), max(steps) - 1


#: What the culprit of a passage of too many steps is measured against: each suspect in turn
#: is set to an ordinary value (a step of 1 ms, 1 s of free vibration, the default 15 m
#: approaches, a slowest speed of 40 km/h, far below EN 1991-2's 144 km/h); the one whose
#: ordinary value alone removes most steps, and brings the passage under the limit, is named.
_ORDINARY = {"analysis.dt": 1e-3, "analysis.free_vibration": 1.0, "track.approach_length": 15.0,
             "analysis.speeds_kmh": 40.0}


def _long_passage(case: Case, n_steps: int) -> tuple[str, str]:
    """``(key, message)`` for a passage of ``n_steps`` > :data:`MAX_STEPS_PER_RUN`: the
    input that makes it long (:data:`_ORDINARY`), else ``analysis.dt``."""
    import dataclasses

    a = case.analysis
    slow = min(a.speeds_kmh)
    dt, track = a.resolved_dt, case.track
    suspects = {"analysis.dt": dt < _ORDINARY["analysis.dt"],
                "analysis.free_vibration": a.free_vibration > _ORDINARY["analysis.free_vibration"],
                "track.approach_length": track is not None
                and track.approach_length > _ORDINARY["track.approach_length"],
                "analysis.speeds_kmh": slow < _ORDINARY["analysis.speeds_kmh"]}
    fixed: dict[str, int] = {}
    for key, suspect in suspects.items():
        if not suspect:
            continue
        speed = slow
        if key == "analysis.dt":
            c = dataclasses.replace(case, analysis=dataclasses.replace(a, dt=_ORDINARY[key]))
        elif key == "analysis.free_vibration":
            c = dataclasses.replace(case, analysis=dataclasses.replace(a, free_vibration=_ORDINARY[key]))
        elif key == "track.approach_length" and track is not None:  # (only a track makes it a suspect)
            c = dataclasses.replace(case, track=dataclasses.replace(track, approach_length=_ORDINARY[key]))
        else:
            c, speed = case, _ORDINARY[key]
        n = _steps(c, speed)
        if n <= MAX_STEPS_PER_RUN:
            fixed[key] = n
    key = min(fixed, key=fixed.__getitem__) if fixed else "analysis.dt"
    what = (f"a passage at {slow:g} km/h takes {n_steps:.3g} steps of dt = {dt:g} s (free_vibration = "
            f"{a.free_vibration:g} s), more than {MAX_STEPS_PER_RUN:.0e}")
    if key == "analysis.free_vibration":
        return key, f"{what}: free_vibration = {a.free_vibration:g} s makes it so long; is it in s (typically 1 s)?"
    if key == "track.approach_length" and track is not None:
        return key, (f"{what}: the approaches of {track.approach_length:g} m make it so long (the track on "
                     "the embankments needs some tens of metres, default 15 m); is approach_length in m?")
    if key == "analysis.speeds_kmh":
        return key, (f"{what}: the train crawls at {slow:g} km/h (the response of so slow a passage is the static "
                     "one; EN 1991-2 checks speeds from 40 m/s = 144 km/h); are the speeds in km/h?")
    return key, f"{what}: are dt and free_vibration in s (typically 0.001 s and 1 s)?"


def check_resources(case: Case, *, force: bool) -> None:
    """Refuse a sweep whose histories would not fit in memory, or whose runs have more than
    :data:`MAX_STEPS_PER_RUN` steps, unless ``force``.

    The unit checks of the deck (:func:`check_units`, never lifted by ``force``) run first: a
    span in mm or a mass in g would otherwise show as a step count blamed on ``analysis.dt``."""
    check_units(case)  # an absurd deck, not dt, is then the culprit of an absurd step count
    if force:
        return
    need, n_steps = history_bytes(case)
    how = f"for a deliberate big run use --force (or set {FORCE_ENV}=1, or prepare(..., force=True))"
    if n_steps > MAX_STEPS_PER_RUN:
        key, message = _long_passage(case, n_steps)
        raise CaseError(f"{message} {how[0].upper()}{how[1:]}", key=key)
    limit = MEMORY_FRACTION * available_memory()
    if need > limit:
        raise CaseError(
            f"the histories of {len(case.analysis.speeds_kmh)} speed(s) x up to {n_steps:.3g} steps x "
            f"{len(case.outputs)} output point(s) need about {need / 2**30:.3g} GiB in memory (and as much in "
            f"histories.nc), more than {100 * MEMORY_FRACTION:g} % of the {limit / MEMORY_FRACTION / 2**30:.3g} GiB "
            f"available: use a longer dt, fewer speeds or a shorter free_vibration; {how}",
            key="analysis.dt",
        )


def estimated_dofs(case: Case, track) -> int:
    """DOFs the model of ``case`` with ``track`` will have, estimated from its geometry
    without building it (deck: 2 per node, 3 with torsion; rail: 2 per node, 3 with Model I;
    a sleeper and a ballast mass 1 each; every track line's track)."""
    from .fe.structure import default_element_length
    from .model.limits import MAX_ELEMENTS_PER_SPAN

    b = case.bridge
    h = b.element_length or max(default_element_length(b), max(b.spans) / MAX_ELEMENTS_PER_SPAN)
    n = 2 * (1 + sum(max(10, math.ceil(L / h - 1e-9)) for L in b.spans) + sum(math.ceil(a / h) for a in b.overhangs))
    if b.has_torsion:  # a twist DOF per deck node
        n += n // 2
    # the first line's track as given (the solver may refine its rail), the other lines' own
    tracks = [track] + [ln.track for ln in case.lines[1:] if ln.track is not None] if track is not None else []
    for t in tracks:
        line = b.length + 2 * t.approach_length
        n += (3 if t.model == "I" else 2) * math.ceil(line / t.element_length)
        d_s = getattr(t.support, "d_s", None)
        if d_s is not None:
            n += (2 if t.model == "III" else 1) * math.ceil(line / d_s)
    return int(n)


def check_model_size(case: Case, track, *, force: bool) -> None:
    """Refuse a model of more than :data:`~railbridge.model.limits.MAX_DOFS` DOFs unless
    ``force`` (checked before anything is assembled)."""
    from .model.limits import MAX_DOFS

    if force:
        return
    n = estimated_dofs(case, track)
    if n > MAX_DOFS:
        key = "track.approach_length" if track is not None and track.approach_length > case.bridge.length else (
            "track.rail_element_length" if track is not None else "bridge.element_length")
        raise CaseError(
            f"the model would have about {n:.3g} DOFs, more than {MAX_DOFS} (the reference viaduct with track "
            f"Model III has about 400): check bridge.element_length, track.rail_element_length and "
            f"track.approach_length [m]; for a deliberate big model use --force (or set {FORCE_ENV}=1)",
            key=key,
        )
