"""The ``[fatigue]`` table of a case file: details, S-N curves, traffic mix, design life
(:class:`~railbridge.model.fatigue.FatigueSettings`; every key in the README, "Fatigue")."""

from __future__ import annotations

from pathlib import Path

from .. import library
from ..errors import CaseError
from ..model.analysis import OutputPoint
from ..model.bridge import Bridge
from ..model.train_models import missing_data
from ..model.fatigue import (
    EFFECTS, SN_CURVES, FatigueDetail, FatigueSettings, SNCurve, TrafficEntry, en1993_direct, en1993_shear,
)
from ..tables import Table

__all__ = ["parse_fatigue"]


def parse_fatigue(top: Table, base_dir: Path, bridge: Bridge, outputs: tuple[OutputPoint, ...],
                  train_model: str) -> FatigueSettings | None:
    """``[fatigue]`` of the case (None when absent)."""
    f = top.sub("fatigue")
    if f is None:
        return None
    years = f.number("design_life_years", 100.0, unit="years", positive=True)
    days = f.number("days_per_year", 365.0, unit="days", positive=True, maximum=366.0)
    gamma_Ff = f.number("gamma_Ff", 1.0, minimum=1.0)
    details = tuple(_detail(t, bridge, outputs) for t in f.tables("detail"))
    traffic = tuple(_traffic(t, base_dir, train_model) for t in f.tables("traffic"))
    f.finish()
    with f.building():  # at least one detail and one train, each detail name once: FatigueSettings' rules
        return FatigueSettings(details, traffic, years, days, gamma_Ff)


def _detail(t: Table, bridge: Bridge, outputs) -> FatigueDetail:
    name = t.string("name")
    effect = t.string("effect", "moment", choices=EFFECTS)
    has_point, has_x = t.has("point"), t.has("x")
    t.allow("point", "x")
    if has_point == has_x:
        raise t.error(None, "give exactly one of point (an output point's name) or x (a deck section, m)")
    point = None
    if has_point:
        point = t.string("point")
        found = next((o for o in outputs if o.name == point), None)
        if found is None:
            raise t.error("point", f"no output point {point!r}; the case's points: {', '.join(o.name for o in outputs)}")
        if found.layer != "deck" or not 0.0 <= found.x <= bridge.length:
            raise t.error("point", f"output point {point!r} is not on the deck (layer {found.layer!r}, x = "
                                   f"{found.x:g} m): a detail needs a deck section; give x instead")
        x = found.x
    else:
        x = t.number("x", unit="m")
        if not -1e-9 <= x <= bridge.length + 1e-9:
            raise t.error("x", f"must lie on the deck, between 0 and {bridge.length:g} m; got {x:g} m")
        x = min(max(x, 0.0), bridge.length)
    stress = _stress_per_unit(t, effect)
    curve = _curve(t, effect)
    gamma_Mf = t.number("gamma_Mf", 1.35, minimum=1.0)
    t.finish()
    with t.building():
        return FatigueDetail(name, x, effect, stress, curve, gamma_Mf, point)


def _stress_per_unit(t: Table, effect: str) -> float:
    """Stress [Pa] per unit section force: ``stress_per_unit``, or ``section_modulus`` [m^3]
    (moment: sigma = M / W), or ``shear_area`` [m^2] (shear: tau = V / A_v)."""
    own = "section_modulus" if effect == "moment" else "shear_area"
    other = "shear_area" if effect == "moment" else "section_modulus"
    t.allow("stress_per_unit", own)
    if t.has(other):
        raise t.error(other, f"{other} is for effect = \"{'shear' if effect == 'moment' else 'moment'}\"; with "
                             f"effect = \"{effect}\" give {own} or stress_per_unit")
    given = [k for k in ("stress_per_unit", own) if t.has(k)]
    if len(given) != 1:
        unit = "Pa per N m" if effect == "moment" else "Pa per N"
        raise t.error(None, f"give exactly one of {own} ({'m^3' if effect == 'moment' else 'm^2'}) or "
                            f"stress_per_unit ({unit}) for the stress at the detail")
    if given[0] == "stress_per_unit":
        return t.number("stress_per_unit", unit="Pa per N m" if effect == "moment" else "Pa per N", positive=True)
    value = t.number(own, unit="m^3" if effect == "moment" else "m^2", positive=True)
    return 1.0 / value


def _curve(t: Table, effect: str) -> SNCurve:
    kind = t.string("curve", "direct" if effect == "moment" else "shear", choices=SN_CURVES)
    category = t.number("category", unit="MPa (N/mm^2)", positive=True)
    if category > 1000:
        raise t.error("category", f"the detail category is Delta sigma_C in N/mm^2 (MPa), 36-160 for steel details; "
                                  f"got {category:g}: is it in Pa?")
    user_keys = ("m1", "m2", "knee_cycles", "cutoff_cycles")
    if kind != "user":
        for k in user_keys:
            if t.has(k):
                raise t.error(k, f"{k} shapes a user curve (curve = \"user\"); the {kind!r} curve of EN 1993-1-9 has "
                                 "its own")
        t.allow(*user_keys)
        return en1993_direct(category) if kind == "direct" else en1993_shear(category)
    m1 = t.number("m1", unit="", positive=True)
    m2 = t.number("m2", None, positive=True)
    knee = t.number("knee_cycles", 5.0e6, unit="cycles", positive=True)
    if t.raw("cutoff_cycles", 1.0e8) is False:
        cutoff = None
    else:
        cutoff = t.number("cutoff_cycles", 1.0e8, unit="cycles (or false)", positive=True)
    with t.building():  # the knee and the cut-off beyond the category's cycles: SNCurve's rules
        return SNCurve(category * 1e6, m1, m2, knee, cutoff, f"user curve, {category:g} MPa at 2e6 cycles")


def _traffic(t: Table, base_dir: Path, train_model: str) -> TrafficEntry:
    name = t.string("train")
    path = Path(name) if Path(name).is_absolute() else base_dir / name
    try:
        if name.endswith(".toml"):
            train = library.load_train_file(path)
        else:
            train = library.get_train(name)
    except CaseError as exc:
        raise CaseError(exc.detail + (f" ({path})" if name.endswith(".toml") else " (or give a train file ending in .toml)"),
                        key=t.path + ".train", source=t.source) from None
    missing = missing_data(train, train_model)  # the traffic runs with the case's train model
    if missing is not None:
        raise t.error("train", f"[train] model = {train_model!r}, which the traffic runs with: {missing}")
    from ..model.limits import check_speed

    speed = check_speed(t.raw("speed_kmh", required=True), t.error, "speed_kmh")
    per_day = t.number("per_day", unit="passages per day", positive=True)
    t.finish()
    with t.building():
        return TrafficEntry(train, speed, per_day, name)
