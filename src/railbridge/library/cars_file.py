"""Reading multibody cars (``[[cars]]``) of a train file (:mod:`.train_file`).

Multibody cars (``model = "multibody"``; :mod:`railbridge.model.cars`) are given instead of
``axles`` / ``[[groups]]`` (a file with ``[[cars]]`` has neither), one table per car, or per
run of equal cars, front to back (data: ``../shared/reference/vehicles.md``)::

    [[cars]]
    label = "C1"                    # optional: a string, or a list of `count` strings
    x = 0.0                         # m: the car's first axle behind the train's first axle
    count = 1                       # optional: the car repeated at x + k * pitch, k = 0 .. count - 1
    pitch = 24.775                  # m, required when count > 1
    body_mass = 47800.0             # kg
    body_pitch_inertia = 1957888.0  # kg m^2, about the body's centre of gravity
    body_cg_offset = 0.0            # m, optional: the CG behind the midpoint of the bogie centres
    bogie_spacing = 17.375          # m between the two bogie centres
    bogie_mass = 3500.0             # kg, each bogie
    bogie_pitch_inertia = 1715.0    # kg m^2, each bogie
    wheelbase = 2.5                 # m between the two wheelsets of a bogie
    wheelset_mass = 1800.0          # kg, each wheelset
    primary_stiffness = 2.4e6       # N/m, per axle (planar value)
    primary_damping = 20e3          # N s/m, per axle
    secondary_stiffness = 0.70e6    # N/m, per bogie (planar value)
    secondary_damping = 40e3        # N s/m, per bogie

A car's front bogie centre is at ``x + wheelbase / 2``, its rear one ``bogie_spacing`` behind,
and each bogie's axles ``wheelbase / 2`` either side of its centre.

Articulation (Jacobs bogies): ``shared_front_bogie = true`` (default ``false``) makes the car's
front bogie the rear bogie of the car before it.  Its position then follows from that car, so
``x`` is not needed (if given, it must be the shared bogie's front axle, to 1e-6 m) and, with
``count`` > 1, every repeat shares its front bogie with the one before (``pitch`` is then
``bogie_spacing``; if given it must equal it).  The bogie keys (``bogie_mass``,
``bogie_pitch_inertia``, ``wheelbase``, ``wheelset_mass``, ``primary_*``) of an articulated car
describe its own, rear bogie: a shared bogie keeps the data of the car that owns it, the
earlier car (the one ahead).  Each of the two body ends on a shared bogie rests on it with half
of its own car's ``secondary_stiffness`` and ``secondary_damping`` (the convention of
:mod:`railbridge.model.cars`).  The first car cannot share its front bogie.

The axle loads follow from the masses (:meth:`~railbridge.model.cars.Cars.static_loads`: the
lever rule, body by body, g = 9.81 m/s^2); ``load`` keys do not exist here.  The train gets the
static loads as its ``loads``, the per-axle sprung-mass equivalent
(:meth:`~railbridge.model.cars.Cars.per_axle`: M_w = wheelset, M_v = P / g - M_w, k_v = k1,
c_v = c1) as its ``vehicles``, and the cars themselves: the same file runs as moving loads,
sprung masses and multibody cars.  ``estimate`` labels the cars and their per-axle equivalent.

Rules for cars: the first car's ``x`` is 0; cars are listed front to back and do not overlap
(a car's first axle at least ``MIN_AXLE_SPACING`` = 0.5 m behind the previous car's last
axle); masses, inertias and stiffnesses are > 0, dampings >= 0; ``wheelbase`` >= 0.5 m;
``bogie_spacing`` >= ``wheelbase`` + 0.5 m (with a shared front bogie: the mean of the two
wheelbases + 0.5 m), so the bogies' inner axles do not collide; ``|body_cg_offset|`` <
``bogie_spacing / 2`` (the centre of gravity between the bogies); labels are unique; at most
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import CaseError
from ..model.cars import Cars
from ..model.limits import MIN_AXLE_SPACING
from ..model.train import Train
from ..model.train_plausibility import Refusal, first_refusal
from ..tables import Table
from ._reading import position, required_number, table_list

__all__ = ["cars_train", "MAX_CARS"]

#: numeric keys of a car with their units and whether 0 is allowed (dampings)
_CAR_UNITS = {
    "body_mass": ("kg", False),
    "body_pitch_inertia": ("kg m^2", False),
    "bogie_spacing": ("m", False),
    "bogie_mass": ("kg", False),
    "bogie_pitch_inertia": ("kg m^2", False),
    "wheelbase": ("m", False),
    "wheelset_mass": ("kg", False),
    "primary_stiffness": ("N/m", False),
    "primary_damping": ("N s/m", True),
    "secondary_stiffness": ("N/m", False),
    "secondary_damping": ("N s/m", True),
}
_CAR_KEYS = ("label", "x", "count", "pitch", "shared_front_bogie", "body_cg_offset", *_CAR_UNITS)
#: Most car bodies in a train file: the longest passenger formations (two coupled 16-car sets)
#: have 32 bodies, an articulated double set (Eurostar) 20; 64 is twice the longest.  More is a
#: slip of `count`, and costly: the vehicle matrices are built dense (model/cars.py), about 4 s
#: for 64 cars (640 DOFs) and growing with the cube of the number of cars.
MAX_CARS = 64


def _flag(t: Table, key: str) -> bool:
    v = t.raw(key, False)
    if not isinstance(v, bool):
        raise t.error(key, f"must be true or false, got {v!r}")
    return v


def _car_labels(t: Table, count: int, default_start: int) -> list[str]:
    """``label``: a string (numbered "label 1", "label 2", ... when count > 1) or a list of
    ``count`` strings; default "car <n>" by position in the train."""
    if not t.has("label"):
        return [f"car {default_start + k}" for k in range(count)]
    v = t.raw("label")
    if isinstance(v, str):
        if not v.strip():
            raise t.error("label", "must not be empty")
        return [v] if count == 1 else [f"{v} {k + 1}" for k in range(count)]
    if isinstance(v, list) and len(v) == count and all(isinstance(s, str) and s.strip() for s in v):
        return list(v)
    raise t.error("label", f"must be a string or a list of count = {count} non-empty strings, got {v!r}")


def _check_gap(t: Table, key: str, car: str, first: float, prev: str, last: float, min_pitch: float | None) -> None:
    """Refuse a car whose first axle is not at least MIN_AXLE_SPACING behind the last axle of
    the car ahead (overlapping or listed out of order)."""
    gap = first - last
    if gap >= MIN_AXLE_SPACING:
        return
    where = f"is {-gap:g} m ahead of" if gap < 0 else "is at" if gap == 0 else f"is only {gap:g} m behind"
    hint = "" if min_pitch is None else f"; pitch must be >= bogie_spacing + wheelbase + {MIN_AXLE_SPACING:g} m = {min_pitch:g} m"
    raise t.error(
        key,
        f"{car}: its first axle at x = {first:g} m {where} the last axle of {prev} at {last:g} m; cars are listed "
        f"front to back and must not overlap (axles at least {MIN_AXLE_SPACING:g} m apart){hint}",
    )


def cars_train(top: Table, name: str, description: str, train_source: str, estimate: str) -> Train:
    """The train of a file with ``[[cars]]`` (module docstring)."""
    source = top.source
    tables = table_list(top, "cars")
    # per bogie: centre [m], then the _BOGIE data; per body: dict of its data
    bogie_x: list[float] = []
    bogie_data: list[tuple[float, ...]] = []
    bogie_paths: list[str] = []  # the [[cars]] table each bogie's data come from
    bodies: list[dict[str, Any]] = []

    def who(b: dict[str, Any]) -> str:
        rep = f", repeat {b['k'] + 1} of {b['count']}" if b["count"] > 1 else ""
        return f"car {b['label']!r} ({b['path']}{rep})"

    for t in tables:
        t.check_keys(_CAR_KEYS)
        shared = _flag(t, "shared_front_bogie")
        if shared and not bodies:
            raise t.error("shared_front_bogie", "the first car has no car ahead of it to share its front bogie with")
        count = t.integer("count", 1, minimum=1)
        if len(bodies) + count > MAX_CARS:
            raise t.error(
                "count",
                f"gives {len(bodies) + count} car bodies in the train, more than the {MAX_CARS} allowed (the "
                f"longest passenger formations have 32)",
            )
        labels = _car_labels(t, count, len(bodies) + 1)
        v = {}
        for key, (unit, zero_ok) in _CAR_UNITS.items():
            v[key] = required_number(t, key, unit, minimum=0.0) if zero_ok else required_number(t, key, unit, positive=True)
        wb, spacing = v["wheelbase"], v["bogie_spacing"]
        if wb < MIN_AXLE_SPACING:
            raise t.error(
                "wheelbase", f"must be >= {MIN_AXLE_SPACING:g} m (the two wheelsets of a bogie), got {wb:g} m"
            )
        # bogie centre to bogie centre minus the two half wheelbases: the inner axles' gap + this
        inner = max(0.5 * (wb + bogie_data[-1][2]), wb if count > 1 else 0.0) if shared else wb
        if spacing - inner < MIN_AXLE_SPACING:
            what = "the mean of its wheelbase and the shared bogie's" if shared else "wheelbase"
            gap = spacing - inner
            raise t.error(
                "bogie_spacing",
                f"must be at least {what} ({inner:g} m) + {MIN_AXLE_SPACING:g} m, got {spacing:g} m: the "
                f"inner axles of the car's two bogies would "
                + (f"be only {gap:g} m apart" if gap >= 0 else f"overlap by {-gap:g} m"),
            )
        cg = t.number("body_cg_offset", 0.0, unit="m")
        if not abs(cg) < 0.5 * spacing:
            raise t.error(
                "body_cg_offset",
                f"must lie between the bogie centres, |body_cg_offset| < bogie_spacing / 2 = {0.5 * spacing:g} m, "
                f"got {cg:g} m (positive: behind the midpoint of the bogie centres)",
            )
        pitch = t.number("pitch", unit="m", positive=True) if t.has("pitch") else None
        if shared:
            if pitch is not None and abs(pitch - spacing) > 1e-6:
                raise t.error(
                    "pitch",
                    f"a car with shared_front_bogie = true repeats at its bogie_spacing ({spacing:g} m), got "
                    f"pitch = {pitch:g} m; omit pitch",
                )
            if t.has("x"):
                x = t.number("x", unit="m")
                expected = bogie_x[-1] - 0.5 * bogie_data[-1][2]
                if abs(x - expected) > 1e-6:
                    raise t.error(
                        "x",
                        f"with shared_front_bogie = true the car's first axle is the front axle of the shared "
                        f"bogie, the rear bogie of {who(bodies[-1])}, at {expected:.6g} m, got x = {x:g} m; "
                        f"omit x (it follows from the car ahead) or correct it",
                    )
        else:
            if not t.has("x"):
                raise t.error(
                    "x",
                    "missing key 'x' [m]: the car's first axle behind the train's first axle (only a car with "
                    "shared_front_bogie = true may omit it)",
                )
            x = position(t, "x", t.number("x", unit="m"))
            if not bodies and x != 0.0:
                raise t.error(
                    "x",
                    f"the first car's first axle must be at x = 0 (x is measured behind the train's first axle), "
                    f"got {x:g} m; subtract {x:g} m from every x",
                )
            if count > 1 and pitch is None:
                raise t.error("pitch", f"missing key 'pitch' [m], needed because count = {count}")
        data = (v["bogie_mass"], v["bogie_pitch_inertia"], wb, v["wheelset_mass"], v["primary_stiffness"],
                v["primary_damping"])
        for k in range(count):
            body: dict[str, Any] = {"label": labels[k], "path": t.path, "k": k, "count": count, "shared": shared}
            if shared:
                front = len(bogie_x) - 1
            else:
                # rounded to 1e-9 m to drop floating-point noise of x + k * pitch
                first = round(x + k * (pitch or 0.0), 9)
                if bodies:
                    prev = bodies[-1]
                    _check_gap(t, "x" if k == 0 else "pitch", who(body), first, who(prev),
                               bogie_x[prev["rear"]] + 0.5 * bogie_data[prev["rear"]][2],
                               spacing + wb + MIN_AXLE_SPACING if k else None)
                bogie_x.append(first + 0.5 * wb)
                bogie_data.append(data)
                bogie_paths.append(t.path)
                front = len(bogie_x) - 1
            bogie_x.append(bogie_x[front] + spacing)
            bogie_data.append(data)
            bogie_paths.append(t.path)
            body.update(front=front, rear=len(bogie_x) - 1,
                        x=0.5 * (bogie_x[front] + bogie_x[-1]) + cg,
                        mass=v["body_mass"], inertia=v["body_pitch_inertia"],
                        k2=[v["secondary_stiffness"]] * 2, c2=[v["secondary_damping"]] * 2)
            if shared:  # each body end on the shared bogie carries half of its own car's k2, c2
                for b, end in ((bodies[-1], 1), (body, 0)):
                    b["k2"][end] *= 0.5
                    b["c2"][end] *= 0.5
            bodies.append(body)
    seen: dict[str, dict[str, Any]] = {}
    for b in bodies:
        if b["label"] in seen:
            raise CaseError(
                f"two cars have the label {b['label']!r} ({seen[b['label']]['path']} and {b['path']}): labels name "
                f"the cars in reports and must be unique",
                key=f"{b['path']}.label",
                source=source,
            )
        seen[b["label"]] = b
    bd = np.array(bogie_data)
    try:
        cars = Cars(
            bogie_x=np.array(bogie_x),
            bogie_mass=bd[:, 0],
            bogie_pitch_inertia=bd[:, 1],
            wheelbase=bd[:, 2],
            wheelset_mass=bd[:, 3],
            primary_stiffness=bd[:, 4],
            primary_damping=bd[:, 5],
            body_x=np.array([b["x"] for b in bodies]),
            body_mass=np.array([b["mass"] for b in bodies]),
            body_pitch_inertia=np.array([b["inertia"] for b in bodies]),
            body_bogies=np.array([(b["front"], b["rear"]) for b in bodies]),
            secondary_stiffness=np.array([b["k2"] for b in bodies]),
            secondary_damping=np.array([b["c2"] for b in bodies]),
            labels=tuple(b["label"] for b in bodies),
            estimate=estimate,
        )
        # rounded to 1e-9 m (float noise of the bogie centres +- half wheelbases; the cars'
        # own positions agree to 1e-6 m, Train's check): the first axle is then 0 exactly
        offsets = np.round(cars.axle_offsets, 9) + 0.0
        train = Train(
            name=name,
            offsets=offsets,
            loads=cars.static_loads(),
            source=train_source,
            description=description,
            vehicles=cars.per_axle(),
            cars=cars,
        )
    except ValueError as exc:  # should not happen after the checks above (e.g. overflowing values)
        raise CaseError(str(exc), key="cars", source=source) from None
    refusal = first_refusal(train)
    if refusal is not None:
        raise _refused(refusal, bodies, bogie_paths, bogie_data, source)
    return train


def _refused(refusal: Refusal, bodies: list[dict[str, Any]], bogie_paths: list[str], bogie_data, source) -> CaseError:
    """The :class:`~railbridge.model.train_plausibility.Refusal` of a train of cars, with the
    key of the culprit: the secondary stiffness of a body, the primary stiffness of a bogie's
    car, or the largest mass on an axle (a body's share, the bogie's or the wheelset's)."""
    if refusal.what == "secondary":
        b = bodies[refusal.index]
        return CaseError(refusal.message, key=f"{b['path']}.secondary_stiffness", source=source)
    j = refusal.index // 2  # the axle's bogie
    if refusal.what == "primary":
        return CaseError(refusal.message, key=f"{bogie_paths[j]}.primary_stiffness", source=source)
    carried = [b for b in bodies if j in (b["front"], b["rear"])]
    body = max(carried, key=lambda b: b["mass"])
    shares = {f"{body['path']}.body_mass": body["mass"] / 4, f"{bogie_paths[j]}.bogie_mass": bogie_data[j][0] / 2,
              f"{bogie_paths[j]}.wheelset_mass": bogie_data[j][3]}
    key = max(shares, key=lambda k: shares[k])
    labels = ", ".join(repr(b["label"]) for b in carried)
    return CaseError(f"{refusal.message} (car {labels}: body_mass {body['mass']:g} kg, bogie_mass "
                     f"{bogie_data[j][0]:g} kg, wheelset_mass {bogie_data[j][3]:g} kg)", key=key, source=source)
