"""Guards of the train side of a case: its data, its passage, the irregularity it runs over.

Pure functions of the case (and, for the irregularity, the structure's running line), each
refusing with a :class:`~railbridge.errors.CaseError` what cannot mean anything and returning
warnings for what is merely suspicious, as :mod:`railbridge.guards` (which re-exports them)
does for the bridge; :func:`railbridge.solve.prepare` calls them with the bridge's guards.
"""

from __future__ import annotations

import math

from .errors import CaseError
from .fe.structure import Structure
from .model.case import Case

__all__ = ["train_warnings", "passage_warnings", "irregularity_warnings", "MIN_STEPS_PER_WAVELENGTH"]

#: Fewest time steps per shortest irregularity wavelength at the highest speed, lam / (v dt),
#: before a warning.  Measured (benchmarks/irregularity_resolution.py: the ICE2's sprung masses
#: over cosine waves on the reference viaduct at 250 km/h, against dt / 16; docs/validation.md):
#: what the waves add to the filtered deck acceleration is off by factors of 3 to 36 below
#: about 6 steps (the passing frequency v / lam folds into the pass band), 61 % at 7.7, 23 % at
#: 10 and 5 % at 16 -- from 10 on an integration error of a share the cut-off filters out; the
#: sprung masses converge from about 4.  The same 10 steps per period as at the cut-off.
MIN_STEPS_PER_WAVELENGTH = 10

def train_warnings(case: Case) -> list[str]:
    """Refuse (``train``) train data no railway vehicle has, for the train model that runs
    (a train file is refused when read: this catches trains built in Python and the
    ``[train.vehicle_scale]`` factors), and warn about suspicious data: axle loads, the
    suspension frequencies, undamped suspensions (:mod:`railbridge.model.train_plausibility`)."""
    from .model.train_plausibility import first_refusal
    from .model.train_plausibility import train_warnings as warnings_of

    r = first_refusal(case.train, model=case.train_model)
    if r is not None:
        v = case.train.vehicles
        factor = v.scale[1] if r.what == "primary" and v is not None else 1.0
        raise CaseError(r.message + (f" (with [train.vehicle_scale] stiffness = {factor:g})" if factor != 1.0 else ""),
                        key="train.vehicle_scale.stiffness" if factor != 1.0 else "train")
    return warnings_of(case.train, case.train_model)


def passage_warnings(case: Case, *, refuse: bool = True) -> list[str]:
    """A braking train (``analysis.train_acceleration`` < 0) that stops before its leading
    axle reaches the bridge (x = 0) loads nothing: refused (``analysis.train_acceleration``)
    when it does so at every speed, warned for the speeds at which it does.  ``refuse=False``
    (where results are collected, after the run) warns in every case."""
    acc = case.analysis.train_acceleration
    if acc >= 0.0:
        return []
    from .passage import start_position

    short = []
    for v_kmh in case.analysis.speeds_kmh:
        v = v_kmh / 3.6
        reach = -start_position(case, v)  # from where the leading axle starts to the bridge [m]
        stop = v * v / (-2.0 * acc)
        if stop < reach:
            short.append((v_kmh, stop, reach))
    if not short:
        return []
    v_top, stop, reach = short[-1]
    why = (f"braking at {acc:g} m/s^2 from the start of the modelled line, {reach:.3g} m before the bridge, the "
           f"train stops within v^2 / 2|a| = {stop:.3g} m at {v_top:g} km/h")
    need = 3.6 * math.sqrt(-2.0 * acc * reach)
    if refuse and len(short) == len(case.analysis.speeds_kmh):
        raise CaseError(
            f"the train never reaches the bridge: {why} (and sooner at the lower speeds), so every result would be "
            f"0; brake less hard, or enter faster (the bridge is reached from {need:.3g} km/h on), or set "
            f"train_acceleration = 0",
            key="analysis.train_acceleration")
    return [f"at {', '.join(f'{v:g}' for v, _, _ in short)} km/h the braking train stops before it reaches the "
            f"bridge ({why}; it is reached from {need:.3g} km/h on): those speeds load nothing and report 0"]


def irregularity_warnings(case: Case, structure: Structure) -> list[str]:
    """What the vehicles' irregularity needs said (vehicles only; moving loads ignore it):
    waves the time step cannot resolve at the highest speed (fewer than
    :data:`MIN_STEPS_PER_WAVELENGTH` steps per shortest wavelength), a track class run above
    the speed it is kept for, and the profile's own notes (a defect no reported result sees, a
    random profile tapered inside the results window or begun before the line, a pattern
    that repeats; :meth:`~railbridge.model.irregularity.Irregularity.notes`)."""
    irr = case.irregularity
    if irr is None or not case.interaction:
        return []
    from .passage import vehicle_window

    a = case.analysis
    extent = (float(structure.running_x[0]), float(structure.running_x[-1]))
    out = list(irr.notes(extent, vehicle_window(case)))
    top = max(a.speeds_kmh)
    v = top / 3.6
    lam = irr.shortest_wavelength
    dt = a.resolved_dt
    n = lam / (v * dt)
    if n < MIN_STEPS_PER_WAVELENGTH:
        out.append(
            f"the irregularity's shortest waves ({lam:.3g} m) pass in {n:.2g} time steps at {top:g} km/h ({1e3 * v * dt:.3g} "
            f"mm a step): fewer than {MIN_STEPS_PER_WAVELENGTH} alias their passing frequency v / lambda = {v / lam:.3g} Hz "
            f"into the response (vehicle and filtered deck accelerations off by factors below about 6 steps); use dt <= "
            f"{lam / (MIN_STEPS_PER_WAVELENGTH * v):.2g} s" + (", or a longer wavelength_min" if hasattr(irr, "wavelength_min") else ""))
    speed_class = irr.speed_class
    if speed_class is not None and top > speed_class[1]:
        name, limit = speed_class
        out.append(
            f"the irregularity describes {name} track, kept for speeds up to {limit:.0f} km/h (49 CFR 213.9 / "
            f"213.307); at {top:g} km/h the line would be kept to a better class: the irregularity is then rougher than "
            f"the track such trains run on (pessimistic for contact forces and comfort)")
    return out
