"""The ``[track]`` table of a case file: the track model, its layers and approaches, and the
irregularity the vehicles run over, validated into :class:`~railbridge.model.track.Track`.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import CaseError, NotImplementedFeatureError
from ..model.case import TRACK_MODELS
from ..model.irregularity import Irregularity
from ..model.limits import MIN_RAIL_ELEMENT_LENGTH
from ..model.track import DEFAULT_APPROACH_LENGTH, TRACK_DEFAULTS, Rail, Track
from ..tables import Table
from .irregularity_file import parse_irregularity

__all__ = ["parse_track"]


def parse_track(top: Table, base_dir: Path) -> tuple[Track | None, Irregularity | None]:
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
    rails = t.raw("rails", rails_default)  # 1 or 2: Rail's rule
    approach_length = t.number("approach_length", DEFAULT_APPROACH_LENGTH, unit="m", minimum=0.0)
    kw = {
        "approach_length": approach_length,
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
    approach = _parse_track_approach(t, model, preset, approach_length)
    try:
        t.finish()
    except CaseError as exc:
        other = sorted({k for m, p in TRACK_DEFAULTS.items() if m != model for k in p} - set(TRACK_DEFAULTS[model]))
        if exc.key and exc.key.split(".")[-1] in other:
            raise t.error(exc.key.split(".")[-1], f"is not a parameter of track model {model}; its parameters are "
                          f"{', '.join(TRACK_DEFAULTS[model])}") from None
        raise
    with t.building():  # the rail count, the sleeper spacing, the approach layering: the model's rules
        track = Track.from_parameters(model, params, per_rail_seat=per_rail_seat, approach=approach,
                                      rail=Rail(rails=rails, **rail_kw), preset=preset_name, **kw)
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
