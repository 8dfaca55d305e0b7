"""The ``[train]`` table of a case file: the train (a library name or a file), its model, the
wheel-rail contact and the vehicle scaling.
"""

from __future__ import annotations

from pathlib import Path

from .. import library
from ..errors import CaseError, NotImplementedFeatureError
from ..model.case import TRAIN_MODELS
from ..model.contact_law import CONTACT_LAWS, DEFAULT_WHEEL_RADIUS, HertzContact
from ..model.train_models import TRAIN_MODELS as _MODELS
from ..model.train_models import missing_data, train_model
from ..tables import Table

__all__ = ["parse_train"]


def parse_train(top: Table, base_dir: Path, lenient: bool = False, t: Table | None = None):
    """``(train, model, contact, run)`` of ``[train]`` (or of ``t``, one of ``[[trains]]``;
    ``run``: its line, direction and timing, :func:`~railbridge.io.lines_file.parse_run_keys`)."""
    from .lines_file import parse_run_keys

    t = top.sub("train", required=True) if t is None else t
    model = t.string("model", "moving-loads", choices=tuple(TRAIN_MODELS))
    if not TRAIN_MODELS[model]:
        raise NotImplementedFeatureError(
            f"train model {model!r} is not implemented in this version; use \"moving-loads\"",
            key=f"{t.path}.model", source=t.source,
        )
    has_name, has_file = t.has("name"), t.has("file")
    if has_name == has_file:
        raise t.error(None, "give exactly one of name (a library train, see `railbridge trains`) or file")
    t.allow("name", "file")  # both are allowed keys, for the unknown-key message
    if has_name:
        name = t.string("name")
        try:
            train = library.get_train(name)
        except CaseError as exc:
            raise CaseError(exc.detail, key=f"{t.path}.name", source=t.source) from None
    else:
        rel = t.string("file")
        path = Path(rel) if Path(rel).is_absolute() else base_dir / rel
        train = library.load_train_file(path)
    scale = _parse_vehicle_scale(t, model)
    contact = _parse_contact(t, model)
    run = parse_run_keys(t)
    t.finish()
    missing = missing_data(train, model)
    if missing is not None:
        if lenient:
            return train, model, contact, run  # no data for its model: parse_case's for_check decides
        raise t.error("model", missing)
    if scale is not None:
        with t.building("vehicle_scale"):  # the factors' rules are Vehicles.scaled's
            train = train.with_vehicles(train.require_vehicles().scaled(**scale))
        from ..model.train_plausibility import first_refusal  # the file was checked; the factors may spoil it

        refusal = first_refusal(train, model=model)
        if refusal is not None:
            raise CaseError(f"{refusal.message} (after [train.vehicle_scale])", key="train.vehicle_scale",
                            source=t.source)
    return train, model, contact, run


def _parse_contact(t: Table, model: str) -> HertzContact | None:
    """``contact`` ("rigid", the default, or "hertz") and ``wheel_radius`` [m] of ``[train]``."""
    law = t.string("contact", "rigid", choices=CONTACT_LAWS)
    has_radius = t.has("wheel_radius")
    radius = t.number("wheel_radius", DEFAULT_WHEEL_RADIUS, unit="m", positive=True)
    if law == "rigid":
        if has_radius:
            raise t.error("wheel_radius", "is used by contact = \"hertz\" only; remove it or set contact = \"hertz\"")
        return None
    if not train_model(model).vehicles:
        with_vehicles = " or ".join(f'"{n}"' for n, m in _MODELS.items() if m.vehicles)
        raise t.error("contact", f"a contact law needs vehicles, but model = {model!r}; set model = {with_vehicles}, "
                      "or remove contact")
    with t.building():  # a wheel's radius: HertzContact's rule
        return HertzContact(radius)


def _parse_vehicle_scale(t: Table, model: str) -> dict[str, float] | None:
    """Factors of the optional ``[train.vehicle_scale]`` (sensitivity of the vehicle data)."""
    s = t.sub("vehicle_scale")
    if s is None:
        return None
    factors = {
        "wheel_mass": s.number("wheel_mass", 1.0, positive=True),
        "stiffness": s.number("stiffness", 1.0, positive=True),
        "damping": s.number("damping", 1.0, minimum=0.0),
    }
    s.finish()
    if train_model(model).data != "vehicles":  # the per-axle data are what it scales
        raise t.error(
            "vehicle_scale",
            f"scales the vehicle data of the sprung-mass model, but model = {model!r}; "
            f"set model = \"sprung-mass\" or remove [train.vehicle_scale]",
        )
    return factors
