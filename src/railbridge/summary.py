"""What a sweep's ``summary.json`` says: the model as built and analysed
(:func:`model_summary`), and the governing values of its passages (:func:`point_governing`,
:func:`vehicle_governing`).  Pure functions of a :class:`~railbridge.solve.Prepared` and of
results; :mod:`railbridge.io.sweep_files` writes them.
"""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np

from . import __version__
from .model.eurocode import comfort_level
from .fe.static import lm71_deflection
from .fe.structure import modal_damping_ratios
from .interaction.response import BODY_SETTLE_TIME, COMFORT_NOTE, CONTACT_FORCES_OVER
from .passage import vehicle_window
from .post.resonance import characteristic_length, resonance_speeds_kmh
from .solve import Prepared

__all__ = ["model_summary", "point_governing", "vehicle_governing"]

log = logging.getLogger(__name__)


def model_summary(prepared: Prepared) -> dict:
    """What was built and how it is analysed, for ``summary.json`` and ``railbridge info``."""
    case, s = prepared.case, prepared.structure
    f = s.frequencies
    D = characteristic_length(case.train)
    speeds = case.analysis.speeds_kmh
    return {
        "title": case.title,
        "railbridge_version": __version__,
        **prepared.method.summary(prepared),
        "warnings": list(prepared.warnings),
        "bridge": {
            "spans_m": list(case.bridge.spans),
            "length_m": case.bridge.length,
            "EI_Nm2": case.bridge.EI,
            "mass_kg_per_m": case.bridge.mass,
            "bridge_type": case.bridge.bridge_type,
            "supports": ["rigid" if k is None else k for k in case.bridge.support_stiffness],
            **_deck_geometry(case.bridge),
        },
        "model": {
            "elements": int(s.mesh.x.size - 1),
            "element_length_m": s.element_length,
            "n_dof": s.n_dof,
            "half_bandwidth": s.bandwidth,
            "frequencies_hz": [float(x) for x in f],
            "damping": s.damping_note,
            "rayleigh_alpha_per_s": s.rayleigh.alpha,
            "rayleigh_beta_s": s.rayleigh.beta,
            "damping_ratio_f1": float(modal_damping_ratios(s.system, s.modes)[0]),
            "cutoff_hz": s.cutoff_hz,
        },
        "train": {
            "name": case.train.name,
            "model": case.train_model,
            "n_axles": case.train.n_axles,
            "length_m": case.train.length,
            "total_load_kN": case.train.total_load / 1e3,
            "characteristic_length_m": D,
        },
        "track": _track_summary(case, s),
        "vehicles": _vehicle_summary(prepared),
        "analysis": {
            "integrator": prepared.integrator.name,
            "integrator_parameters": dataclasses.asdict(prepared.integrator),
            "dt_s": case.analysis.dt,
            "critical_dt_s": None if not np.isfinite(prepared.critical_dt) else prepared.critical_dt,
            "speeds_kmh": list(speeds),
            "free_vibration_s": case.analysis.free_vibration,
            # the speeds are entry speeds when the train accelerates or brakes
            "train_acceleration_ms2": case.analysis.train_acceleration,
        },
        "resonance_speeds_kmh": (
            [{"order": i, "speed_kmh": v} for i, v in resonance_speeds_kmh(f[0], D, 0.0, 1e4)] if D else []
        ),
        "mode_shapes": _mode_shapes(s),
        "geometry": _geometry(s),
        "lm71": [
            {"point": o.name, "x_m": o.x, "deflection_m": lm71_deflection(s, o.x).deflection}
            for o in case.outputs
            if o.layer == "deck"
        ],
    }


def _geometry(structure) -> dict:
    """What the model schematic needs."""
    t = structure.track
    return {
        "track_model": "none" if t is None else t.model,
        "deck_x": structure.mesh.x.round(6).tolist(),
        "supports": structure.mesh.x[structure.mesh.support_nodes].tolist(),
        "elastic_supports": [k is not None for k in structure.bridge.support_stiffness],
        "rail_x": [float(structure.running_x[0]), float(structure.running_x[-1])],
        "sleepers": structure.point_layers["sleeper"][0].round(6).tolist() if "sleeper" in structure.point_layers else [],
        "approach_length": 0.0 if t is None else t.approach_length,
    }


def _track_summary(case, structure) -> dict:
    t = case.track
    if t is None:
        return {"model": "none"}
    return {
        "model": t.model,
        "parameters": dataclasses.asdict(t.support),
        "rail": {**dataclasses.asdict(t.rail), "EI_Nm2": t.rail.EI, "EA_N": t.rail.EA, "mass_kg_per_m": t.rail.mass},
        "approach_length_m": t.approach_length,
        "rail_element_length_m": t.element_length,
        "track_mass_kg_per_m": t.mass_per_metre,
        "deck_mass_includes_track": t.deck_mass_includes_track,
        "deck_mass_as_modelled_kg_per_m": structure.deck_mass_per_m,
        "eccentricity_m": t.eccentricity,
        "deck_damping_only": t.deck_damping_only,
    }


def _deck_geometry(bridge) -> dict:
    """What a deck has beyond one section on pinned supports (nothing for such a deck)."""
    out = {}
    if not bridge.uniform:
        out["span_EI_Nm2"] = bridge.span_EI.tolist()
        out["span_mass_kg_per_m"] = bridge.span_mass.tolist()
        out["section_of"] = "EI_Nm2 and mass_kg_per_m are those of the longest span"
    if bridge.support_rotation:
        out["support_rotation"] = ["free" if k is None else "clamped" if math.isinf(k) else k
                                   for k in bridge.rotation_stiffness]
    if bridge.point_masses:
        out["point_masses"] = [{"x_m": x, "mass_kg": m} for x, m in bridge.point_masses]
    if getattr(bridge, "has_overhangs", False):
        out["overhangs_m"] = list(bridge.overhangs)
        out["support_x_m"] = bridge.support_positions.tolist()
    if getattr(bridge, "has_joints", False):  # a chain of decks (a viaduct)
        out["joints"] = list(bridge.joints)
        out["joint_gap_m"] = bridge.joint_gap
        out["decks"] = [[a + 1, b] for a, b in bridge.decks]  # first and last span of each, from 1
        out["span_start_x_m"] = bridge.span_starts.tolist()
        out["bearings"] = [{"x_m": b.x, "support": b.support, "deck": b.deck + 1,
                            "stiffness_N_per_m": "rigid" if b.stiffness is None else b.stiffness}
                           for b in bridge.bearings]
        out["pier_stiffness_N_per_m"] = ["rigid" if k is None else k for k in bridge.pier_stiffnesses]
        out["pier_mass_kg"] = list(bridge.pier_masses)
    return out


def _mode_shapes(structure) -> dict:
    x = np.linspace(0.0, float(structure.mesh.x[-1]), 201)
    x, shapes = structure.mode_shapes(x)
    return {"x_m": x.round(4).tolist(), "frequencies_hz": structure.frequencies.tolist(), "shapes": shapes.round(5).tolist()}


def _vehicle_summary(prepared: Prepared) -> dict | None:
    """The vehicle model as built (trains of vehicles only)."""
    vs = prepared.vehicles
    if vs is None:
        return None
    irr = prepared.case.irregularity
    contact = prepared.case.contact
    if vs.vehicles is not None:
        v = vs.vehicles
        model: dict[str, object] = {"description": v.describe(),
                 "scale": {"wheel_mass": v.scale[0], "stiffness": v.scale[1], "damping": v.scale[2]}}
    else:
        cars = prepared.case.train.require_cars()  # a vehicle system without per-axle vehicles has cars
        model = {"description": cars.describe(), "n_cars": cars.n_bodies}
    return {
        "model": vs.model,
        "n_axles": vs.n_axles,
        **model,
        "estimate": vs.estimate,
        "contact": "rigid (unilateral constraint)" if contact is None else
        f"Hertz springs, wheel radius {contact.wheel_radius:g} m, G = {contact.wheel_constant:.4g} m/N^(2/3) a wheel",
        "n_dof_with_vehicles": vs.system.n_dof,
        "irregularity": None if irr is None else repr(irr),
        "irregularity_rms_m": None if prepared.profile.is_zero else _profile_rms(prepared.profile),
        "window_m": list(vehicle_window(prepared.case)),
        "entry": "in static equilibrium on the track (entry correction near the model ends)"
        if prepared.case.track is not None else "from rigid ground onto the deck",
    }


def _profile_rms(profile) -> float:
    s = np.linspace(profile.start, profile.end, 20001)
    return float(np.sqrt(np.mean(profile(s) ** 2)))


def vehicle_governing(runs) -> dict:
    """The worst vehicle values over the speeds of a sweep, with their speeds."""
    summ = [(r.speed_kmh, r.vehicles) for r in runs]
    v_min, s_min = min(summ, key=lambda p: p[1].min_contact_force)
    body = {}
    if summ[0][1].max_body_acceleration is not None:
        v_acc, s_acc = max(summ, key=lambda p: p[1].max_body_acceleration)
        sprung = {"max_sprung_acceleration_ms2": None, "speed_max_sprung_acceleration_kmh": None}
        body = {
            "max_body_acceleration_ms2": s_acc.max_body_acceleration,
            "speed_max_body_acceleration_kmh": v_acc,
            "body_accelerations_over": f"the window and {BODY_SETTLE_TIME:g} s of travel past it",
            "comfort_level": comfort_level(s_acc.max_body_acceleration),
        }
    else:
        v_acc, s_acc = max(summ, key=lambda p: p[1].max_sprung_acceleration)
        sprung = {"max_sprung_acceleration_ms2": s_acc.max_sprung_acceleration, "speed_max_sprung_acceleration_kmh": v_acc}
    return {
        "model": summ[0][1].model,
        "min_contact_force_n": s_min.min_contact_force,
        "speed_min_contact_force_kmh": v_min,
        "max_unloading_ratio": s_min.max_unloading_ratio,
        "contact_forces_over": CONTACT_FORCES_OVER[s_min.hertz],
        **_kink_wake(s_min, v_min, summ),
        "sprung_accelerations_and_separations_over": "the window",
        **sprung,
        **body,
        "comfort": f"car-body acceleration b_v: comfort {body['comfort_level']} (EN 1990 A2.4.4.3, Table A2.9)"
        + ("; the vehicle data are estimates: see vehicle_data" if s_acc.estimate else "")
        if body else COMFORT_NOTE,
        "speeds_with_separation_kmh": [v for v, s in summ if s.separations],
        "kink_events": _kink_governing(summ),
        "vehicle_data": s_min.estimate or "as given",
    }


def _kink_governing(summ) -> list[dict]:
    """Per kink of the running surface the worst flight and landing over the speeds."""
    out = []
    for i, e in enumerate(summ[0][1].kink_events if summ else ()):
        at = [(v, s.kink_events[i]) for v, s in summ]
        v_t, e_t = max(at, key=lambda p: p[1].max_flight_time)
        v_j, e_j = max(at, key=lambda p: p[1].max_landing_impulse)
        out.append({
            "x_m": e.x, "what": e.what, "speeds_with_flights_kmh": [v for v, k in at if k.n_flights],
            "max_flight_time_s": e_t.max_flight_time, "speed_max_flight_time_kmh": v_t,
            "max_landing_impulse_ns": e_j.max_landing_impulse, "speed_max_landing_impulse_kmh": v_j,
            "max_landing_zone_m": max(k.landing_zone for _, k in at),
            **_zone_extremes(at),
        })
    return out


def _kink_wake(s_min, v_min: float, summ) -> dict:
    """Hertz contact: whether the governing extremes lie in a kink's wake (they are then the
    kink's, :mod:`railbridge.interaction.response`), with a warning for the smallest force."""
    if not s_min.hertz:
        return {}
    v_max, s_max = max(summ, key=lambda p: p[1].max_contact_force)
    in_wake = s_min.min_contact_force_in_kink_wake
    if in_wake:
        log.warning(
            "the smallest contact force (%.1f kN at %g km/h, dF/F = %.3f) lies in the wake of a kink: the wheel "
            "flew at a kink of the running surface and bounces on its Hertz spring after landing (no contact "
            "damping), so it is the kink's, not the bridge's; each kink's own extremes are in kink_events",
            s_min.min_contact_force / 1e3, v_min, s_min.max_unloading_ratio,
        )
    return {"min_contact_force_in_kink_wake": in_wake,
            "max_contact_force_in_kink_wake": s_max.max_contact_force_in_kink_wake,
            "speed_max_contact_force_kmh": v_max}


def _zone_extremes(at) -> dict:
    """Hertz contact: the kink's own contact-force extremes over the speeds, with their speeds."""
    lo = [(v, k.min_contact_force) for v, k in at if k.min_contact_force is not None]
    hi = [(v, k.max_contact_force) for v, k in at if k.max_contact_force is not None]
    if not lo:
        return {}
    v_lo, f_lo = min(lo, key=lambda p: p[1])
    v_hi, f_hi = max(hi, key=lambda p: p[1])
    return {"min_contact_force_n": f_lo, "speed_min_contact_force_kmh": v_lo,
            "max_contact_force_n": f_hi, "speed_max_contact_force_kmh": v_hi}


def point_governing(env) -> dict:
    """Per output point of an :class:`~railbridge.post.envelopes.Envelope` the largest
    deflection and acceleration with their speeds (and moments and shears when computed)."""
    governing = {}
    for p in env.points:
        d = env.peak("max_displacement_m", p)
        a = env.peak("max_acceleration_ms2", p)
        governing[p] = {
            "max_displacement_m": d["max_displacement_m"],
            "speed_max_displacement_kmh": d["speed_kmh"],
            "max_acceleration_ms2": a["max_acceleration_ms2"],
            "speed_max_acceleration_kmh": a["speed_kmh"],
        }
        if "max_moment_Nm" in env.columns:
            m = env.peak("max_moment_Nm", p)
            v = env.peak("max_shear_N", p)
            governing[p].update({
                "max_moment_Nm": m["max_moment_Nm"], "speed_max_moment_kmh": m["speed_kmh"],
                "dynamic_factor_moment": float(env.of_point(p)["dynamic_factor_moment"].max()),
                "max_shear_N": v["max_shear_N"], "speed_max_shear_kmh": v["speed_kmh"],
                "dynamic_factor_shear": float(env.of_point(p)["dynamic_factor_shear"].max()),
            })
    return governing
