"""Plausibility guards of a prepared case, run by every solver's ``prepare``.

The train's side (its data, its passage, the irregularity it runs over) is in
:mod:`railbridge.train_guards`, re-exported here; :func:`deflection_warnings` checks a run's
results where they are collected; the memory, step and model-size guards are in
:mod:`railbridge.resource_guards`.

Each guard either refuses the case with a :class:`~railbridge.errors.CaseError` (physically
meaningless) or returns warnings (merely suspicious).
They are cheap (a few closed forms and one static solve for LM71) and run before anything
big is allocated.  Thresholds are justified where they are defined; README "Plausibility
checks" lists them.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import CaseError
from .fe.static import lm71_deflection
from .fe.structure import Structure, modal_damping_ratios
from .model.case import Case
from .model.track import ContinuousSupport
from .model.limits import MAX_SPEED_KMH, WARN_SPEED_KMH, check_speed
from .train_guards import MIN_STEPS_PER_WAVELENGTH, irregularity_warnings, passage_warnings, train_warnings

__all__ = [
    "check_running_surface",
    "time_step_warnings",
    "speed_warnings",
    "structure_warnings",
    "track_warnings",
    "train_warnings",
    "passage_warnings",
    "irregularity_warnings",
    "deflection_warnings",
    "MIN_STEPS_PER_WAVELENGTH",
    "check_units",
]

#: Refused above T1 / this: with fewer than 4 steps per first period the mode that carries
#: the deflection is not represented (measured on the reference viaduct, 140-300 km/h: the
#: peak deflection is 23 % low at dt = T1/4 = 0.092 s, 12 % low at dt = 0.05 s; dt = 10 s
#: reported 0.00 mm).
MIN_STEPS_PER_PERIOD = 4
#: Warned above T1 / this: at dt = T1/20 (0.018 s) the peak deflection is 2.8 % low, at
#: T1/37 (0.01 s) 0.6 %, at 1 ms (the bundled examples) converged (docs/validation.md).
WARN_STEPS_PER_PERIOD = 20
#: Refused when an axle crosses the shortest span in fewer steps than this at the highest
#: speed: the load pulse of one axle (duration L / v) is then not resolved at all.
MIN_STEPS_PER_SPAN = 4

#: f1 below this [Hz] is refused: a period over 10 s is no bridge carrying trains (the most
#: flexible long-span railway bridges are above 0.3 Hz); it is the signature of a unit slip
#: (E = 40 instead of 40e9 Pa gives 8.6e-5 Hz on the reference viaduct).
MIN_F1_HZ = 0.1
#: f1 is warned outside [lower / 3, 3 x upper] of the EN 1991-2 Figure 6.10 band (lower
#: 80/L for L <= 20 m, 23.58 L^-0.592 above; upper 94.76 L^-0.748; L the longest span, the
#: formulas extended beyond 4-100 m): real bridges lie in or near the band (the reference
#: viaduct, 2.72 Hz at 23.5 m, is 25 % below its lower limit).
F1_BAND_FACTOR = 3.0
#: The first mode's damping ratio is refused from this on (a critically damped bridge does
#: not vibrate: alpha = 235 instead of 0.235 1/s gives 6.9) ...
MAX_DAMPING_RATIO = 1.0
#: ... and warned above this: twice the largest EN 1991-2 Table 6.6 value (filler beams and
#: reinforced concrete of short span, up to about 4 %) with margin; measured bridges are
#: at 0.5-5 %.
WARN_DAMPING_RATIO = 0.10
#: The closed-form first frequency of the longest span (simply supported, from its E, I and
#: mass) is refused before anything is built above this many times the upper limit of EN
#: 1991-2 Figure 6.10 (ten times beyond the warning band: 261 Hz on 23.5 m, where the reference
#: viaduct has 2.7 Hz; a mass in t/m gives 31.6 times the frequency, an E 1e20 too large 1e10).
MAX_F1_BAND_FACTOR = 10 * F1_BAND_FACTOR
#: Clamping both ends raises a span's first frequency by (4.730 / pi)^2 = 2.267 at most: a
#: simply supported frequency below MIN_F1_HZ / this gives an f1 below MIN_F1_HZ whatever the
#: supports.
CLAMPED_FACTOR = (4.730040745 / math.pi) ** 2
#: Spans [m] outside these are named as a likely unit slip: the longest railway beam spans are
#: about 100-300 m (inventory_file.MAX_SPAN_M), the shortest bridges about 2 m.
MAX_SPAN_M = 300.0
MIN_SPAN_M = 1.0
#: A point mass over this many times the deck's own mass is refused (an end cross-girder or
#: equipment weighs a fraction of the deck; a 1e12 kg slip gave f1 = 0.001 Hz).
MAX_POINT_MASS_RATIO = 100.0
#: A support spring over this many times the adjacent span's own stiffness is refused (see
#: :func:`check_units`): "clamped" / "rigid" say it exactly.
MAX_SPRING_RATIO = 1e8
#: LM71 deflection above span / this is refused: a bridge sagging a tenth of its span under
#: its design load is outside linear beam theory (and a unit slip: a support stiffness in
#: MN/m given as N/m gives metres).
LM71_REFUSE_SPAN_RATIO = 10.0
#: ... and warned above span / this: four times the loosest EN 1990 A2 (A2.4.4.3, Fig.
#: A2.3) comfort limit, L/600; the reference viaduct deflects L/1020.
LM71_WARN_SPAN_RATIO = 150.0

#: A run whose deflection exceeds span / this is flagged (summary.json "warnings" and the
#: terminal): the LM71 refusal's ratio, a deflection no bridge survives and far outside the
#: linear beam theory the results rest on.
DEFLECTION_SPAN_RATIO = LM71_REFUSE_SPAN_RATIO


def _f1(structure: Structure) -> float:
    return float(structure.frequencies[0])


def time_step_warnings(case: Case, structure: Structure) -> list[str]:
    """Refuse (``analysis.dt``) or warn about a time step too long for the first period, or
    for the load travel per step at the highest speed."""
    a = case.analysis
    dt, f1 = a.resolved_dt, _f1(structure)
    out = []
    L = max(case.bridge.spans)
    lo, hi = _en_band(L)
    # an f1 no bridge of this span has is a unit slip: it, not dt, is then the culprit
    odd = "" if lo / F1_BAND_FACTOR <= f1 <= F1_BAND_FACTOR * hi else "below" if f1 < lo else "above"
    if f1 > 0:
        T1 = 1.0 / f1
        if dt > T1 / MIN_STEPS_PER_PERIOD and odd:
            hints, key = _slips(case)
            raise CaseError(
                f"f1 = {f1:.4g} Hz is far {odd} the range of real railway bridges of {L:g} m span (EN 1991-2 Figure "
                f"6.10: {lo:.3g}-{hi:.3g} Hz): {hints} (were f1 right, dt = {dt:g} s would be too long for it: dt <= "
                f"{T1 / WARN_STEPS_PER_PERIOD:.3g} s)",
                key=key,
            )
        if dt > T1 / MIN_STEPS_PER_PERIOD:
            raise CaseError(
                f"dt = {dt:g} s is longer than a quarter of the first period (T1 = 1/f1 = {T1:.4g} s, "
                f"f1 = {f1:.4g} Hz): fewer than {MIN_STEPS_PER_PERIOD} steps per period do not represent the "
                f"mode that carries the deflection (dt = T1/4 gives a peak 23 % low on the reference viaduct); "
                f"use dt <= {T1 / WARN_STEPS_PER_PERIOD:.3g} s (T1/{WARN_STEPS_PER_PERIOD}), typically 0.001 s",
                key="analysis.dt",
            )
        if dt > T1 / WARN_STEPS_PER_PERIOD:
            out.append(
                f"dt = {dt:g} s gives only {T1 / dt:.1f} steps per first period (T1 = {T1:.4g} s, f1 = {f1:.4g} Hz); "
                f"peak deflections are then a few per cent low (2.8 % at T1/20, 12 % at T1/7 on the reference "
                f"viaduct): use dt <= {T1 / WARN_STEPS_PER_PERIOD:.3g} s"
                + (f" -- but check f1 first: it is far {odd} real bridges of this span (see the f1 warning)" if odd else "")
            )
    v = max(a.speeds_kmh) / 3.6
    travel = v * dt
    span = min(case.bridge.spans)
    if travel > span / MIN_STEPS_PER_SPAN:
        raise CaseError(
            f"dt = {dt:g} s: at {max(a.speeds_kmh):g} km/h an axle travels {travel:.3g} m per step, over a "
            f"quarter of the {span:g} m span, so its passage over the span is not resolved; use dt <= "
            f"{structure_element(structure) / v:.3g} s (one element of {structure_element(structure):.3g} m per step)",
            key="analysis.dt",
        )
    h = structure_element(structure)
    if travel > h:
        out.append(
            f"dt = {dt:g} s: at {max(a.speeds_kmh):g} km/h an axle travels {travel:.3g} m per step, more than "
            f"one element ({h:.3g} m) of the running surface; use dt <= {h / v:.3g} s"
        )
    return out


def structure_element(structure: Structure) -> float:
    """Longest element of the running surface on the bridge [m] (rail or deck)."""
    x = structure.running_x
    L = float(structure.mesh.x[-1])
    on = (x >= -1e-9) & (x <= L + 1e-9)
    d = np.diff(x[on]) if on.sum() > 1 else np.diff(x)
    return float(d.max()) if d.size else structure.element_length


def speed_warnings(case: Case) -> list[str]:
    """Refuse speeds above :data:`MAX_SPEED_KMH` (for cases built in Python; files are checked
    when read), warn above :data:`WARN_SPEED_KMH`."""
    for i, v in enumerate(case.analysis.speeds_kmh):
        check_speed(v, lambda key, msg: CaseError(msg, key=key), f"analysis.speeds_kmh[{i}]")
    top = max(case.analysis.speeds_kmh)
    if top > WARN_SPEED_KMH:
        return [
            f"{top:g} km/h is above the wheeled-train record (574.8 km/h) and EN 1991-2's 1.2 x line speed "
            f"(about 420 km/h); speeds are refused above {MAX_SPEED_KMH:g} km/h. Is analysis.speeds_kmh in km/h?"
        ]
    return []


def _en_band(L: float) -> tuple[float, float]:
    """EN 1991-2 Figure 6.10 limits of the first frequency [Hz] for span ``L`` [m]."""
    lower = 80.0 / L if L <= 20.0 else 23.58 * L**-0.592
    return lower, 94.76 * L**-0.748


def _slips(case: Case) -> tuple[str, str]:
    """``(hints, key)``: the unit slips that would explain an implausible f1 or deflection,
    from the closed forms of the case alone, and the key of the culprit (``"bridge"`` when
    it is not one key)."""
    b = case.bridge
    hints, keys = [], []

    def hint(key, text):
        hints.append(text)
        keys.append(key)

    L = max(b.spans)
    if L > MAX_SPAN_M:
        hint("bridge.spans", f"is bridge.spans in m (a {L:g} m span is longer than any railway beam span; not mm or cm)?")
    elif L < MIN_SPAN_M:
        hint("bridge.spans", f"is bridge.spans in m (a {L:g} m span is shorter than any railway bridge; not km)?")
    f_closed = b.simply_supported_frequency()  # from E, I, mass alone
    lo, hi = _en_band(L)
    section_odd = not (lo / F1_BAND_FACTOR < f_closed < F1_BAND_FACTOR * hi)
    if section_odd or not (1e9 <= b.E <= 1e12):
        if b.E < 1e9:
            hint("bridge.E", f"is bridge.E in Pa (e.g. {b.E * 1e9:g}, not {b.E:g})?")
        if b.E > 1e12 and section_odd:  # (not alone: an inventory's case has E = EI, I = 1 m^4)
            hint("bridge.E", f"is bridge.E in Pa (steel is 2.1e11, concrete 3-4e10; got {b.E:g})?")
        if b.I > 100:
            hint("bridge.I", f"is bridge.I in m^4 (not cm^4: {b.I:g} cm^4 = {b.I * 1e-8:g} m^4)?")
        if b.mass < 500:
            hint("bridge.mass", f"is bridge.mass in kg/m (not t/m: {b.mass:g} t/m = {b.mass * 1e3:g} kg/m)?")
        if b.mass > 1e6:
            hint("bridge.mass", "is bridge.mass in kg/m (not g/m)?")
        if not hints:
            hint("bridge", f"check bridge.E [Pa] = {b.E:g}, bridge.I [m^4] = {b.I:g} and bridge.mass [kg/m] = {b.mass:g}")
    deck = b.mass * b.length
    heavy = [(x, m) for x, m in b.point_masses if m > deck]
    if heavy:
        x, m = max(heavy, key=lambda p: p[1])
        hint("bridge.point_mass", f"is the point mass at x = {x:g} m in kg ({m:g} kg is {m / deck:.3g} times the deck's own "
             f"{deck:.3g} kg; cross-girders and equipment weigh a fraction of it)?")
    springs = [k for k in b.support_stiffness if k is not None]
    if springs and min(springs) < 1e7:
        hint("bridge.support_stiffness",
             f"is bridge.support_stiffness in N/m (e.g. {min(springs) * 1e6:g}, not {min(springs):g} as in MN/m)?")
    if not hints:
        hint("bridge", "check the units of bridge.E (Pa), I (m^4), mass (kg/m), support_stiffness (N/m) and the track "
                       "parameters")
    return " ".join(hints), keys[0] if len(set(keys)) == 1 else "bridge"


def check_units(case: Case) -> None:
    """Refuse, from closed forms of the case alone (before a model is built or a step counted),
    a deck no railway bridge has -- the unit slips whose symptoms the later guards would blame
    on something else (a step count on ``analysis.dt``, an eigen-solver failure):

    * the first frequency of the longest span, simply supported, from its E, I and mass, below
      ``MIN_F1_HZ / CLAMPED_FACTOR`` (clamping raises it at most this much, so f1 is below
      ``MIN_F1_HZ`` whatever the supports) or above ``MAX_F1_BAND_FACTOR`` times the upper limit
      of EN 1991-2 Figure 6.10;
    * a point mass over ``MAX_POINT_MASS_RATIO`` times the deck's own mass;
    * a rotational (vertical) support spring over ``MAX_SPRING_RATIO`` times the adjacent span's
      own end stiffness 4 EI / L (48 EI / L^3): it is then rigid for every purpose, while the
      rounding of K grows with it (measured on the reference viaduct: f1 6e-5 off the clamped
      value at 3e8 times 4 EI / L, 0.4 % at 3e10, 89 % at 3e12; a vertical spring 1.3e-4 off
      rigid at 1.4e10 times 48 EI / L^3, 67 % at 1.4e14).
    """
    b = case.bridge
    hints, key = _slips(case)
    L = max(b.spans)
    f = b.simply_supported_frequency()
    lo, hi = _en_band(L)
    if not f >= MIN_F1_HZ / CLAMPED_FACTOR:
        raise CaseError(
            f"the first frequency of the {L:g} m span from its E, I and mass, pi / (2 L^2) sqrt(EI / m) = {f:.3g} Hz, "
            f"is far below any railway bridge (1-30 Hz typical; refused below {MIN_F1_HZ:g} Hz): {hints}", key=key)
    if f > MAX_F1_BAND_FACTOR * hi:
        raise CaseError(
            f"the first frequency of the {L:g} m span from its E, I and mass, pi / (2 L^2) sqrt(EI / m) = {f:.3g} Hz, "
            f"is far above any railway bridge of that span (EN 1991-2 Figure 6.10: {lo:.3g}-{hi:.3g} Hz; refused "
            f"above {MAX_F1_BAND_FACTOR:g} x {hi:.3g} Hz): {hints}", key=key)
    deck = b.mass * b.length
    for x, m in b.point_masses:
        if m > MAX_POINT_MASS_RATIO * deck:
            raise CaseError(
                f"the point mass at x = {x:g} m, {m:g} kg, is {m / deck:.3g} times the deck's own mass ({deck:.4g} kg): "
                f"nothing placed on a bridge outweighs it {MAX_POINT_MASS_RATIO:g} times; is it in kg?",
                key="bridge.point_mass")
    xs = b.support_positions
    for i, (kv, kr) in enumerate(zip(b.support_stiffness, b.rotation_stiffness)):
        adjacent = [j for j in (i - 1, i) if 0 <= j < len(b.spans)]
        EI = max(b.span_EI[j] for j in adjacent)
        Ls = min(b.spans[j] for j in adjacent)
        if kr is not None and math.isfinite(kr) and kr > MAX_SPRING_RATIO * 4 * EI / Ls:
            raise CaseError(
                f"the rotational stiffness of support {i + 1} (x = {xs[i]:g} m), {kr:g} N m/rad, is "
                f"{kr / (4 * EI / Ls):.3g} times the span's own end stiffness 4 EI / L = {4 * EI / Ls:.3g} N m/rad: "
                f"it is clamped for every purpose, and numbers that large spoil the rounding of the stiffness matrix "
                f"(f1 89 % off at 3e12 times 4 EI / L); write \"clamped\" for a clamped support",
                key="bridge.support_rotational_stiffness")
        if kv is not None and kv > MAX_SPRING_RATIO * 48 * EI / Ls**3:
            raise CaseError(
                f"the stiffness of support {i + 1} (x = {xs[i]:g} m), {kv:g} N/m, is {kv / (48 * EI / Ls**3):.3g} times "
                f"the span's own stiffness 48 EI / L^3 = {48 * EI / Ls**3:.3g} N/m (real bearings: 1e8-1e10 N/m): it "
                f"is rigid for every purpose, and numbers that large spoil the rounding of the stiffness matrix; write "
                f"\"rigid\" for a rigid support",
                key="bridge.support_stiffness")
    for i, br in enumerate(b.bearings if b.has_joints else ()):  # a chain of decks: every bearing the same way
        L_d, EI = b.spans[min(br.support, len(b.spans) - 1) if br.side == "left" else br.support - 1], max(b.span_EI)
        if br.stiffness is not None and br.stiffness > MAX_SPRING_RATIO * 48 * EI / L_d**3:
            raise CaseError(f"the stiffness of bearing {i + 1} (x = {br.x:g} m), {br.stiffness:g} N/m, is rigid for every "
                            f"purpose ({br.stiffness / (48 * EI / L_d**3):.3g} times the span's 48 EI / L^3) and spoils the "
                            "rounding of the stiffness matrix; write \"rigid\"", key="bridge.bearing_stiffness")


def structure_warnings(case: Case, structure: Structure) -> list[str]:
    """Unit slips seen in f1, the first mode's damping ratio and the LM71 deflection."""
    out = []
    b = case.bridge
    L = max(b.spans)
    f1 = _f1(structure)
    hints, key = _slips(case)
    if f1 < MIN_F1_HZ:
        raise CaseError(
            f"f1 = {f1:.3g} Hz is far below any railway bridge (1-30 Hz typical; refused below "
            f"{MIN_F1_HZ:g} Hz): {hints}",
            key=key,
        )
    lo, hi = _en_band(L)
    if f1 < lo / F1_BAND_FACTOR or f1 > F1_BAND_FACTOR * hi:
        side = "below" if f1 < lo / F1_BAND_FACTOR else "above"
        out.append(
            f"f1 = {f1:.4g} Hz is far {side} the range of real railway bridges of {L:g} m span (EN 1991-2 "
            f"Figure 6.10: {lo:.3g}-{hi:.3g} Hz): {hints}"
        )
    zeta = float(modal_damping_ratios(structure.system, structure.modes)[0])
    if zeta >= MAX_DAMPING_RATIO:
        raise CaseError(
            f"the first mode's damping ratio is {zeta:.3g} (f1 = {f1:.3g} Hz; {structure.damping_note}): a ratio "
            f">= 1 is an overdamped bridge that does not vibrate (railway bridges: 0.5-4 %); are alpha [1/s] and "
            f"beta [s] in their units (the reference viaduct has alpha = 0.235, beta = 3.64e-4)?",
            key="bridge.damping",
        )
    if zeta > WARN_DAMPING_RATIO:
        out.append(
            f"the first mode's damping ratio is {100 * zeta:.3g} % (f1 = {f1:.3g} Hz), far above railway bridges "
            f"(0.5-4 %, EN 1991-2 Table 6.6); is a ratio given in per cent (0.01 = 1 %), or alpha/beta too large?"
        )
    xs = b.support_positions
    i = int(np.argmax(b.spans))
    x_mid = float(xs[i] + b.spans[i] / 2)
    d = lm71_deflection(structure, x_mid).deflection
    if d > L / LM71_REFUSE_SPAN_RATIO:
        raise CaseError(
            f"the LM71 deflection at mid-span ({x_mid:g} m) is {d:.3g} m, over a tenth of the {L:g} m span: no "
            f"bridge sags like that under its design load (real ones: below L/600); {hints}",
            key=key,
        )
    if d > L / LM71_WARN_SPAN_RATIO:
        out.append(
            f"the LM71 deflection at mid-span ({x_mid:g} m) is {1e3 * d:.4g} mm = L/{L / d:.0f}, far more than real "
            f"railway bridges (EN 1990 A2 comfort limits L/600 or stiffer): {hints}"
        )
    return out


def track_warnings(case: Case, structure: Structure) -> list[str]:
    """Track settings accepted but probably not meant."""
    t = case.track
    out = []
    h = structure.element_length
    if case.bridge.element_length is not None and case.bridge.element_length > min(case.bridge.spans) / 10:
        out.append(
            f"bridge.element_length = {case.bridge.element_length:g} m is ignored where it would give fewer than 10 "
            f"elements per span (the mesh uses {h:.3g} m)"
        )
    if t is None:
        return out
    d_s = getattr(t.support, "d_s", None)
    if d_s is not None and t.rail_element_length is not None and t.rail_element_length > d_s:
        out.append(
            f"track.rail_element_length = {t.rail_element_length:g} m is longer than the sleeper spacing "
            f"({d_s:g} m) and has no effect: the rail has a node at every sleeper"
        )
    if isinstance(t.support, ContinuousSupport):  # (no d_s)
        k = t.support.K_bv
        decay = (4 * t.rail.EI / k) ** 0.25  # 1/beta of a beam on an elastic foundation
        if t.element_length > decay:
            out.append(
                f"the rail element ({t.element_length:g} m) is longer than the rail's decay length on the "
                f"ballast ({decay:.3g} m): the rail's bending under an axle is not resolved"
            )
    if t.eccentricity > 10.0:
        out.append(f"track.eccentricity = {t.eccentricity:g} m: no deck is that deep; is it in m?")
    return out


def check_running_surface(case: Case) -> None:
    """Refuse sprung-mass vehicles on elastic supports without a track: the deck ends settle
    by R / k next to rigid ground, so the running surface steps there, and a rigid wheel over
    a step has no contact force that converges with dt (measured on the reference viaduct on
    200 MN/m springs, 260 km/h: interior minimum 81.2 / 77.8 / 62.8 kN at dt = 1 / 0.5 /
    0.25 ms; on rigid supports 56.2 kN at every dt).  A track's continuous rail removes the step."""
    if case.interaction and case.track is None \
            and any(k is not None for k in case.bridge.support_stiffness):
        raise CaseError(
            f"{case.train_model} vehicles on elastic supports need a track model: without one the running surface steps "
            "down by R/k where a deck end on springs meets the rigid ground, and a rigid wheel crossing a step has "
            "no contact force that converges with the time step. Add a [track] model (\"I\", \"II\" or \"III\": a "
            "continuous rail over the joint), use rigid supports, or run the train as moving loads",
            key="bridge.support_stiffness")
    if case.interaction and case.track is None and case.bridge.has_overhangs:
        # the same step, at a free deck end: it deflects (down under a wheel on the overhang, up
        # when the span next to it is loaded) next to the rigid ground of the approach
        raise CaseError(
            f"{case.train_model} vehicles on a deck with overhangs need a track model: without one the running "
            "surface steps where the overhang's free end, which moves under load, meets the rigid ground, and a rigid "
            "wheel crossing a step has no contact force that converges with the time step. Add a [track] model (\"I\", "
            "\"II\" or \"III\": a continuous rail over the gap), or run the train as moving loads",
            key="bridge.overhangs")


def deflection_warnings(case: Case, rows) -> list[str]:
    """Flag computed deflections over a tenth of the span (:data:`DEFLECTION_SPAN_RATIO`): no
    bridge deflects like that, and the linear beam theory the numbers rest on does not hold
    there -- the sign of a unit slip the input guards missed.  ``rows`` are
    :func:`~railbridge.post.envelopes.run_maxima` rows (``point``, ``x_m``, ``speed_kmh``,
    ``max_displacement_m``); the span of a point is the one it lies in (an overhang's length on
    an overhang), the longest off the deck.  One message for all rows, or none.

    This check follows the run (it needs the result), so it warns rather than refuses: the
    refusals on the input (LM71 deflection, axle loads, suspension frequencies) come first and
    a result that is written stays readable for finding the slip."""
    b = case.bridge
    edges = np.concatenate([[0.0], b.support_positions, [b.length]])
    lengths = np.diff(edges)  # overhang, spans..., overhang (zero-length ones unused)
    worst: dict[str, tuple[float, float, float]] = {}
    for row in rows:
        d, x = float(row["max_displacement_m"]), float(row["x_m"])
        if 0.0 <= x <= b.length:
            j = min(int(np.searchsorted(edges, x, side="right")) - 1, lengths.size - 1)
            L = float(lengths[j]) if lengths[j] > 0 else max(b.spans)
        else:
            L = max(b.spans)
        if d > L / DEFLECTION_SPAN_RATIO and (row["point"] not in worst or d > worst[row["point"]][0]):
            worst[row["point"]] = (d, float(row["speed_kmh"]), L)
    if not worst:
        return []
    hints, _ = _slips(case)
    text = "; ".join(f"{p}: {d:.3g} m at {v:g} km/h (span {L:g} m)" for p, (d, v, L) in worst.items())
    return [f"the computed deflection exceeds a tenth of the span ({text}): no bridge deflects like that and the "
            f"linear beam theory of these results does not hold there -- a unit slip in the bridge or the train "
            f"(axle loads and masses in N and kg?); {hints}; these results are not usable"]
