"""Case files (TOML) in: parsing and validation into :class:`~railbridge.model.case.Case`.

Every key is documented in the README.  Errors name the file, the key path and what was
expected; unknown keys are refused with the list of allowed ones.
"""

from __future__ import annotations

import datetime
import logging
import math
import tomllib
from pathlib import Path
from typing import Any

from .. import library
from ..errors import CaseError, NotImplementedFeatureError
from ..model.analysis import HISTORIES, Analysis, OutputPoint, speed_range
from ..model.bridge import MAX_OVERHANG_RATIO, Bridge, RatioDamping, RayleighDamping
from ..model.case import TRACK_MODELS, TRAIN_MODELS, Case, layer_extent
from ..model.contact_law import CONTACT_LAWS, DEFAULT_WHEEL_RADIUS, HertzContact
from ..model.track import DEFAULT_APPROACH_LENGTH, TRACK_DEFAULTS, Rail, Track
from ..model.eurocode import BRIDGE_TYPES, code_damping_ratio
from ..model.irregularity import Irregularity
from ..model.report import REPORT_KEYS, ReportInfo
from ..model.train_models import TRAIN_MODELS as _MODELS
from ..model.train_models import missing_data, train_model
from ..model.limits import (
    FORCE_ENV, HARD_MAX_SPEEDS, MAX_ELEMENTS_PER_SPAN, MAX_SPEEDS, MIN_RAIL_ELEMENT_LENGTH, check_speed,
    force_requested, speed_count,
)
from .irregularity_file import parse_irregularity
from .design_table import parse_design
from ..solvers import AUTO, SOLVERS
from ..tables import Table, check_number, did_you_mean

__all__ = ["load_case", "parse_case", "read_toml", "parse_speeds", "parse_report"]

log = logging.getLogger(__name__)




def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file, turning I/O and syntax problems into :class:`CaseError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError("file not found", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(f"cannot read the file ({exc})", source=str(path)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        hint = (" (a CSV file: an inventory of bridges is run by `railbridge fleet`)"
                if path.suffix.lower() == ".csv" else "")
        raise CaseError(f"not valid TOML: {exc}{hint}", source=str(path)) from None


def load_case(path: str | Path, *, for_check: bool = False) -> Case:
    """Read and validate a case file.

    Relative train-file paths are resolved against the case file's folder.  ``for_check``:
    read it for ``railbridge check``, which runs the ``[design]`` trains and not the
    ``[train]``: a ``[train]`` without the data of its vehicle model is then not refused
    (:func:`parse_case`).
    """
    path = Path(path)
    return parse_case(read_toml(path), source=str(path), base_dir=path.parent, for_check=for_check)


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


def _parse_damping(b: Table, spans: tuple[float, ...], bridge_type: str | None):
    d = b.sub("damping")
    if d is None:
        if bridge_type is None:
            raise b.error(
                "damping",
                "give [bridge.damping] (alpha and beta, or ratio) or bridge.bridge_type for the EN 1991-2 "
                "Table 6.6 default",
            )
        L = max(spans)
        return RatioDamping(
            code_damping_ratio(bridge_type, L),
            None,
            source=f"EN 1991-2 Table 6.6, {bridge_type}, L = {L:g} m",
        )
    if d.has("ratio"):
        if d.has("alpha") or d.has("beta"):
            raise d.error("ratio", "give either ratio (with optional frequencies) or alpha and beta, not both")
        ratio = d.number("ratio", minimum=0.0)
        if ratio >= 1:
            # a ratio >= 1 is a critically damped or overdamped bridge, which does not vibrate
            raise d.error(
                "ratio",
                f"a damping ratio is a fraction of critical damping (0.01 = 1 %; railway bridges have "
                f"0.5-4 %, EN 1991-2 Table 6.6) and must be <= 0.999, got {ratio:g}; did you mean {ratio / 100:g}?",
            )
        freqs = d.numbers("frequencies", None, unit="Hz", positive=True)
        if freqs is not None and (len(freqs) != 2 or freqs[0] == freqs[1]):
            raise d.error("frequencies", f"expected two different frequencies [f_a, f_b] in Hz, got {list(freqs)}")
        d.finish()
        return RatioDamping(ratio, freqs, source="case file")
    if d.has("alpha") or d.has("beta"):
        alpha = d.number("alpha", unit="1/s", minimum=0.0)
        beta = d.number("beta", unit="s", minimum=0.0)
        d.finish()
        return RayleighDamping(alpha, beta)
    d.allow("alpha", "beta", "ratio", "frequencies")
    d.finish()
    raise d.error(None, "expected alpha and beta (Rayleigh), or ratio (with optional frequencies)")


def _parse_bridge(top: Table) -> Bridge:
    b = top.sub("bridge", required=True)
    spans = b.numbers("spans", unit="m", positive=True)
    # a section per span: E, I, mass each one number or one per span
    sections = {}
    for key, unit in (("E", "Pa"), ("I", "m^4"), ("mass", "kg/m")):
        if isinstance(b.raw(key, None), list):
            vals = b.numbers(key, unit=unit, positive=True)
        else:  # one number: its errors name the key itself
            vals = (b.number(key, unit=unit, positive=True),)
        if len(vals) not in (1, len(spans)):
            raise b.error(key, f"expected one value or one per span ({len(spans)}), got {len(vals)}")
        sections[key] = vals * len(spans) if len(vals) == 1 else vals
    ref = max(range(len(spans)), key=lambda j: spans[j])  # the longest span: closed forms on it stay right
    E, I, mass = (sections[k][ref] for k in ("E", "I", "mass"))
    factors = tuple((sections["E"][j] / E, sections["I"][j] / I, sections["mass"][j] / mass) for j in range(len(spans)))
    overhangs = _parse_overhangs(b, spans)
    n_free = sum(a > 0 for a in overhangs)  # free ends, which a per-support array must not count
    rotation = _per_support(b, "support_rotational_stiffness", len(spans), {"free": None, "clamped": math.inf},
                            "a rotational stiffness > 0 in N m/rad", n_free)
    point_masses = _parse_point_masses(b, overhangs[0] + sum(spans) + overhangs[1])
    bridge_type = b.string("bridge_type", None, choices=BRIDGE_TYPES)
    element_length = b.number("element_length", None, unit="m", positive=True)
    area = b.number("A", None, unit="m^2", positive=True)
    support = _per_support(b, "support_stiffness", len(spans), {"rigid": None}, "a stiffness > 0 in N/m", n_free)
    damping = _parse_damping(b, spans, bridge_type)
    b.finish()
    if element_length is not None:
        _check_element_length(b, element_length, spans)
    try:
        return Bridge(spans, E, I, mass, damping, support, element_length, bridge_type, area, factors, rotation,
                      point_masses, overhangs)
    except ValueError as exc:
        raise b.error(None, str(exc)) from None


def _per_support(b: Table, key: str, n_spans: int, words: dict, number: str, n_free: int = 0) -> tuple:
    """A per-support key: one value for every support, or an array of one per support; each a
    word of ``words`` (mapped to its value) or a finite number > 0 (``number`` describes it).
    ``n_free``: free overhang ends, named in the message when the array counts them too."""
    raw = b.raw(key, None)
    if raw is None:
        return ()
    items = raw if isinstance(raw, list) else [raw] * (n_spans + 1)
    if len(items) != n_spans + 1:
        hint = ""
        if n_free and len(items) == n_spans + 1 + n_free:
            hint = (f"; the free end of an overhang is no support (bridge.overhangs): give the {n_spans + 1} "
                    f"supports' values, left to right")
        raise b.error(key, f"expected {n_spans + 1} values (one per support), got {len(items)}{hint}")
    out = []
    for i, v in enumerate(items):
        if isinstance(v, str) and v in words:
            out.append(words[v])
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0:
            out.append(float(v))
        else:
            allowed = ", ".join(f'"{w}"' for w in words)
            raise b.error(f"{key}[{i}]" if isinstance(raw, list) else key, f"expected {allowed} or {number}, got {v!r}")
    return tuple(out)


def _parse_overhangs(b: Table, spans: tuple[float, ...]) -> tuple[float, float]:
    """``overhangs = [left, right]`` [m]: how far the deck runs on beyond its end supports."""
    raw = b.raw("overhangs", None)
    if raw is None:
        return (0.0, 0.0)
    if not isinstance(raw, list) or len(raw) != 2:
        raise b.error("overhangs", f"expected [left, right] in m (two lengths >= 0, 0 where the deck ends at its "
                                   f"support), got {raw!r}")
    out = []
    L_max = max(spans)
    for i, (v, side, L) in enumerate(zip(raw, ("left", "right"), (spans[0], spans[-1]))):
        key = f"overhangs[{i}]"
        a = check_number(v, b.error, key, unit="m", minimum=0.0)
        if a > MAX_OVERHANG_RATIO * L * (1 + 1e-12):
            raise b.error(key, f"the {side} overhang ({a:g} m) is longer than the end span it continues ({L:g} m): "
                               "the deck's own weight would then lift that span's far bearing (a cantilever bridge: "
                               "model its anchor span as a span); is it in m?")
        if 0 < a < L_max / MAX_ELEMENTS_PER_SPAN:
            raise b.error(key, f"an overhang of {a:g} m is shorter than the longest span / {MAX_ELEMENTS_PER_SPAN} "
                               f"({L_max / MAX_ELEMENTS_PER_SPAN:.3g} m): its element would make the stiffness matrix "
                               "too ill-conditioned for the first frequencies; give 0 (the deck ends at its support) "
                               "or a length in m")
        out.append(a)
    return out[0], out[1]


def _parse_point_masses(b: Table, length: float) -> tuple:
    """``[[bridge.point_mass]]`` tables: ``x`` [m] on the deck and ``mass`` [kg]."""
    out = []
    for t in b.tables("point_mass"):
        x = t.number("x", unit="m", minimum=0.0)
        m = t.number("mass", unit="kg", positive=True)
        t.finish()
        if x > length + 1e-9:
            raise t.error("x", f"x = {x:g} m is beyond the deck (0 to {length:g} m)")
        out.append((x, m))
    return tuple(out)


def _check_element_length(b: Table, h: float, spans: tuple[float, ...]) -> None:
    """Refuse a deck element length that is not a length of this bridge's mesh."""
    L = max(spans)
    if h > L:
        # an element longer than every span is no length of this mesh (a count of elements, or
        # a unit slip); it would silently give the minimum of 10 elements per span
        raise b.error(
            "element_length",
            f"element_length = {h:g} m is longer than the longest span ({L:g} m); give the target "
            f"element length in m (at most {L / 10:g} m has an effect: every span gets at least 10 "
            f"elements), or omit it for the automatic mesh",
        )
    h_min = L / MAX_ELEMENTS_PER_SPAN
    if h < h_min:
        raise b.error(
            "element_length",
            f"element_length = {h:g} m gives {math.ceil(L / h)} elements on the {L:g} m span: beyond "
            f"{MAX_ELEMENTS_PER_SPAN} elements per span the rounding of the stiffness matrix spoils the "
            f"frequencies (measured on the 23.5 m reference viaduct: f1 = 4.83 Hz instead of 2.72 Hz at "
            f"0.001 m); the smallest allowed here is {h_min:.4g} m (span / {MAX_ELEMENTS_PER_SPAN}); "
            f"omit the key for the automatic mesh",
        )


def _parse_train(top: Table, base_dir: Path, lenient: bool = False):
    t = top.sub("train", required=True)
    model = t.string("model", "moving-loads", choices=tuple(TRAIN_MODELS))
    if not TRAIN_MODELS[model]:
        raise NotImplementedFeatureError(
            f"train model {model!r} is not implemented in this version; use \"moving-loads\"",
            key="train.model", source=t.source,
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
            raise CaseError(exc.detail, key="train.name", source=t.source) from None
    else:
        rel = t.string("file")
        path = Path(rel) if Path(rel).is_absolute() else base_dir / rel
        train = library.load_train_file(path)
    scale = _parse_vehicle_scale(t, model)
    contact = _parse_contact(t, model)
    t.finish()
    missing = missing_data(train, model)
    if missing is not None:
        if lenient:
            return train, model, contact  # no data for its model: parse_case's for_check decides
        raise t.error("model", missing)
    if scale is not None:
        try:
            train = train.with_vehicles(train.vehicles.scaled(**scale))
        except ValueError as exc:
            key = "wheel_mass" if "wheel_mass factor" in str(exc) else None
            raise CaseError(str(exc), key="train.vehicle_scale" + (f".{key}" if key else ""), source=t.source) from None
        from ..model.train_plausibility import first_refusal  # the file was checked; the factors may spoil it

        refusal = first_refusal(train, model=model)
        if refusal is not None:
            raise CaseError(f"{refusal.message} (after [train.vehicle_scale])", key="train.vehicle_scale",
                            source=t.source)
    return train, model, contact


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
    try:
        return HertzContact(radius)
    except ValueError as exc:
        raise t.error("wheel_radius", str(exc)) from None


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


def _parse_track(top: Table, base_dir: Path) -> tuple[Track | None, Irregularity | None]:
    """The track (None: the wheels run on the deck) and the irregularity of the running
    surface (``[track.irregularity]``, also allowed with ``model = "none"``).

    ``preset`` (a :data:`~railbridge.model.track.TRACK_PRESETS` name) gives the model, its
    parameters, the rail and the approach layering; keys of ``[track]``, ``[track.rail]`` and
    ``[track.approach]`` override them one by one."""
    from ..model.track import TRACK_PRESETS

    t = top.sub("track")
    if t is None:
        return None, None
    preset_name = t.string("preset", None, choices=tuple(TRACK_PRESETS))
    preset = TRACK_PRESETS[preset_name] if preset_name is not None else None
    model = t.string("model", preset.model if preset else "none", choices=tuple(TRACK_MODELS))
    if preset is not None and model != preset.model:
        raise t.error("model", f"preset {preset_name!r} is a model {preset.model} track ({preset.note}); "
                               f"remove model, or set model = {preset.model!r}")
    if not TRACK_MODELS[model]:
        raise NotImplementedFeatureError(
            f"track model {model!r} is not implemented in this version", key="track.model", source=t.source,
        )
    sub = t.sub("irregularity")
    irregularity = None if sub is None else parse_irregularity(sub, base_dir)
    if model == "none":
        # accepted and ignored without a track, so that a study's base case can state Model I's
        # eccentricity for its track axis (examples/reference-study.toml)
        t.number("eccentricity", 0.0, unit="m", minimum=0.0)
        t.finish()
        return None, irregularity
    params = dict(preset.params) if preset else {}
    params.update({k: t.number(k, minimum=0.0) for k in TRACK_DEFAULTS[model] if t.has(k)})
    rail_kw = dict(preset.rail) if preset else {}
    rails_default = rail_kw.pop("rails", 2)
    r = t.sub("rail")
    if r is not None:
        for k, unit in (("E", "Pa"), ("density", "kg/m^3"), ("I", "m^4"), ("A", "m^2")):
            if r.has(k):
                rail_kw[k] = r.number(k, unit=unit, positive=True)
        # Rayleigh damping of the rail beam alone: C_r = alpha M_r + beta K_r
        for k, unit in (("alpha", "1/s"), ("beta", "s")):
            if r.has(k):
                rail_kw[k] = r.number(k, unit=unit, minimum=0.0)
        r.finish()
    rails = t.raw("rails", rails_default)
    if rails not in (1, 2) or isinstance(rails, bool):
        raise t.error("rails", f"expected 1 or 2 rails lumped into the plane model, got {rails!r}")
    kw = {
        "approach_length": t.number("approach_length", DEFAULT_APPROACH_LENGTH, unit="m", minimum=0.0),
        "deck_mass_includes_track": _boolean(t, "deck_mass_includes_track", True),
        "eccentricity": t.number("eccentricity", 0.0, unit="m", minimum=0.0),
        "rail_element_length": t.number("rail_element_length", None, unit="m", positive=True),
        "deck_damping_only": _boolean(t, "deck_damping_only", True),
    }
    per_rail_seat = _boolean(t, "per_rail_seat", False)
    if per_rail_seat and preset is not None:
        raise t.error("per_rail_seat", f"preset {preset_name!r} gives its values per sleeper for the whole track; "
                                       "per_rail_seat = true would double them: give your own values per rail seat "
                                       "without the preset, or remove per_rail_seat")
    approach = _parse_track_approach(t, model, preset, kw["approach_length"])
    try:
        t.finish()
    except CaseError as exc:
        other = sorted({k for m, p in TRACK_DEFAULTS.items() if m != model for k in p} - set(TRACK_DEFAULTS[model]))
        if exc.key and exc.key.split(".")[-1] in other:
            raise t.error(exc.key.split(".")[-1], f"is not a parameter of track model {model}; its parameters are "
                          f"{', '.join(TRACK_DEFAULTS[model])}") from None
        raise
    try:
        track = Track.from_parameters(model, params, per_rail_seat=per_rail_seat, approach=approach,
                                      rail=Rail(rails=rails, **rail_kw), preset=preset_name, **kw)
    except ValueError as exc:
        from ..model.track import ApproachError, TrackParameterError

        if isinstance(exc, ApproachError):
            raise t.error(f"approach.{exc.key}", exc.message) from None
        if isinstance(exc, TrackParameterError):
            raise t.error(exc.key, exc.message) from None
        raise t.error(None, str(exc)) from None
    _check_track_geometry(t, track)
    return track, irregularity


def _parse_track_approach(t: Table, model: str, preset, approach_length: float) -> dict | None:
    """``[track.approach]``: the approaches' own values and sub-ballast layer (key names of
    :data:`~railbridge.model.track.APPROACH_KEYS`), over those of the preset; None: the deck's
    track continues on the approaches."""
    from ..model.track import APPROACH_KEYS, approach_key_error

    base = dict(preset.approach) if preset is not None else {}
    a = t.sub("approach")
    if a is None:
        return base or None
    for key in a.data:
        why = approach_key_error(model, key)
        if why is not None:
            raise a.error(key, f"'{key}' is not allowed here: {why}")
    vals = {}
    for key in APPROACH_KEYS[model]:
        if not a.has(key):
            continue
        unit = {"K": "N/m", "C": "N s/m", "M": "kg"}[key[0]] + (" per m" if model == "I" else "")
        zero_ok = key[0] == "C" or key == "K_bh"
        vals[key] = a.number(key, unit=unit, minimum=0.0) if zero_ok else a.number(key, unit=unit, positive=True)
    a.finish()
    if approach_length == 0:
        raise a.error(None, "[track.approach] describes the track on the approaches, but approach_length = 0: "
                            "give approach_length > 0 m, or remove [track.approach]")
    return {**base, **vals} or None


def _check_track_geometry(t: Table, track: Track) -> None:
    """Refuse track geometries the model cannot build."""
    h = track.rail_element_length
    if h is not None and h < MIN_RAIL_ELEMENT_LENGTH:
        raise t.error(
            "rail_element_length",
            f"rail_element_length = {h:g} m is below {MIN_RAIL_ELEMENT_LENGTH:g} m: the contact force "
            f"is converged at half the sleeper spacing (0.3 m), and finer rail meshes only add DOFs "
            f"(over 5000 rail elements on the reference line); give at least {MIN_RAIL_ELEMENT_LENGTH:g} m",
        )
    d_s = getattr(track.support, "d_s", None)
    if d_s is not None and track.approach_length < d_s:
        # the rail is clamped half a bay beyond the outermost sleeper: with less than one bay
        # on each approach it stops short of the bridge ends, where the loads enter
        raise t.error(
            "approach_length",
            f"approach_length = {track.approach_length:g} m is shorter than the sleeper spacing "
            f"d_s = {d_s:g} m: model {track.model} needs at least one sleeper bay on each approach, "
            f"or its rail (clamped half a bay beyond the outermost sleeper) does not reach the bridge "
            f"ends; give approach_length >= {d_s:g} m (default {DEFAULT_APPROACH_LENGTH:g} m)",
        )


def _boolean(t: Table, key: str, default: bool) -> bool:
    v = t.raw(key, default)
    if not isinstance(v, bool):
        raise t.error(key, f"expected true or false, got {v!r}")
    return v


def parse_report(top: Table) -> ReportInfo | None:
    """The optional ``[report]`` title block (project, bridge, engineer, checker, revision,
    date): strings; ``date`` may also be a TOML date (kept as YYYY-MM-DD)."""
    r = top.sub("report")
    if r is None:
        return None
    kw = {}
    for k in REPORT_KEYS:
        v = r.raw(k, None)  # read even when absent, so finish() lists it as allowed
        if v is None:
            continue
        if k == "date" and isinstance(v, (datetime.date, datetime.datetime)):
            v = v.isoformat()
        if isinstance(v, (int, float)) and not isinstance(v, bool) and k == "revision":
            v = f"{v:g}"  # revision = 2
        if not isinstance(v, str):
            raise r.error(k, f"expected a string, got {v!r}")
        kw[k] = v
    r.finish()
    return ReportInfo(**kw)


def _parse_analysis(top: Table) -> Analysis:
    a = top.sub("analysis", required=True)
    # the schemes and their parameters from the registry; which scheme owns which
    # parameter is checked by make_integrator
    from ..integrate import INTEGRATORS, PARAMETERS as parameter_keys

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
    acc = a.number("train_acceleration", 0.0, unit="m/s^2")
    from ..model.analysis import MAX_TRAIN_ACCELERATION

    if abs(acc) > MAX_TRAIN_ACCELERATION:
        raise a.error("train_acceleration", f"{acc:g} m/s^2 is beyond any train (emergency braking is about -1.5, "
                                            f"starting about +1 m/s^2; at most +-{MAX_TRAIN_ACCELERATION:g} accepted): "
                                            "is it in m/s^2?")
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


def _parse_outputs(top: Table, bridge: Bridge, track: Track | None) -> tuple[OutputPoint, ...]:
    outs = []
    for o in top.tables("output"):
        name = o.string("name")
        x = o.number("x", unit="m")
        layer = o.string("layer", "deck", choices=("deck", "rail", "sleeper", "ballast"))
        o.finish()
        try:
            outs.append(OutputPoint(name, x, layer))
        except ValueError as exc:  # the name (a label that names result files)
            raise o.error("name", str(exc)) from None
    for i, p in enumerate(outs):
        try:
            lo, hi = layer_extent(bridge, track, p.layer)
        except ValueError as exc:
            raise top.error(f"output[{i}].layer", str(exc)) from None
        if not lo - 1e-9 <= p.x <= hi + 1e-9:
            raise top.error(f"output[{i}].x", f"must lie on the {p.layer}, between {lo:g} and {hi:g} m; got {p.x:g} m")
    names = [p.name for p in outs]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise top.error(f"output[{i}].name", f"duplicate output name {n!r}")
    return tuple(outs) or Case.midspan_outputs(bridge)


def parse_case(data: dict[str, Any], *, source: str | None = None, base_dir: str | Path = ".",
               for_check: bool = False) -> Case:
    """Validate a parsed case dictionary (the TOML structure) into a :class:`Case`.

    ``for_check`` (a case with a ``[design]`` table, read for ``railbridge check``): a
    ``[train]`` without the data of its model (``model = "multibody"`` without cars) is not
    refused; a design train that has the data stands in for it
    (:func:`railbridge.checks.trains.check_stand_in`), as the check runs the design trains
    only."""
    if "bridge" not in data and ("axis" in data or "case" in data):
        raise CaseError("this is a study file, not a case file (it has case = ... and [[axis]], no [bridge]): run it "
                        "with `railbridge study FILE --out DIR`", source=source)
    top = Table(data, "", source)
    title = top.string("title", "untitled case")
    bridge = _parse_bridge(top)
    lenient = for_check and isinstance(data.get("design"), dict)
    train, train_model, contact = _parse_train(top, Path(base_dir), lenient)
    track, irregularity = _parse_track(top, Path(base_dir))
    analysis = _parse_analysis(top)
    outputs = _parse_outputs(top, bridge, track)
    design = parse_design(top)
    report = parse_report(top)
    from .fatigue_file import parse_fatigue
    from .uncertainty_file import parse_uncertainty

    fatigue = parse_fatigue(top, Path(base_dir), bridge, outputs, train_model)
    uncertainty = parse_uncertainty(top, irregularity, train_model in ("sprung-mass", "multibody"))
    top.finish()
    if lenient:
        from ..checks.trains import check_stand_in  # the check's trains: only when reading for it

        try:
            train, train_model = check_stand_in(train, train_model, design, Path(base_dir), bridge)
        except CaseError as exc:
            raise CaseError(exc.detail, key=exc.key, source=source) from None
        if not _MODELS[train_model].vehicles:
            contact = None  # no design train has vehicles: no contact to model
    try:
        case = Case(title, bridge, train, analysis, outputs, train_model, track, irregularity, design, report, contact,
                    fatigue, uncertainty)
    except ValueError as exc:
        raise CaseError(str(exc), source=source) from None
    if analysis.solver != AUTO:  # the method named must cover the case (a light check: no numerics)
        SOLVERS[analysis.solver].check_scope(case, source)
    return case
