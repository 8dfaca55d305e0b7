"""The report's comparison with the reference study: its reported findings beside ours."""

from __future__ import annotations

import re

from ._html import _spectrum_speed, _Case, _e, _kmh, _Num, _Raw, _num, _table, _section, _p, _band_rms_values

#: The reference study's reported findings (reference-study.txt, "The Interaction Model" and
#: "The Moving Loads Model" sections); the only numbers of the report not computed from DIR.
#: Interaction: max mid-span deflection per track model [m], and as the study writes it.
STUDY_INTERACTION_MAX_M = {"none": (0.034, "3.4 cm"), "II": (0.0360, "3.60 cm"), "III": (0.0360, "3.60 cm")}
STUDY_INTERACTION_REDUCTION = 0.33  # "about 33 % lower" with interaction than with moving loads
STUDY_BAND_HZ = (10.0, 30.0)  # [Hz] "the frequencies in the range 10-30 Hz are suppressed" by the track
#: Moving loads: the maximum mid-span deflection, read from the study's Fig. 8 (its text gives
#: no number; "the presence of the railway track model does not influence the maximum response").
STUDY_MOVING_LOAD_MAX_M = (0.056, "about 5.6 cm (Fig. 8)")
#: Interaction: the effect of the track on the maximum, 3.60 cm (Models II, III) against 3.4 cm.
STUDY_TRACK_EFFECT_INTERACTION = 0.036 / 0.034 - 1  # +5.9 %
_STUDY = ("the reference study, “Modelling the interaction effects of the high-speed train-track-bridge system "
          "using ADINA”")


def _by_models(cases: list[_Case]) -> dict[tuple[str, str], _Case]:
    """Cases by (train model, track model), from their summaries (first one if repeated)."""
    out: dict[tuple[str, str], _Case] = {}
    for c in cases:
        if c.ok:
            out.setdefault((c.summary["train"]["model"], c.summary["track"]["model"]), c)
    return out


def _peak_w(c: _Case) -> tuple[float, float]:
    r = c.envelope.peak("max_displacement_m", c.midspan_point())
    return r["max_displacement_m"], r["speed_kmh"]


def _why_interaction(cases: list[_Case]) -> str:
    """The reasons (facts of the model and of docs/interaction-validation.md) why the
    interaction results differ from the study's."""
    sm = [c for c in cases if c.ok and c.summary["train"]["model"] == "sprung-mass"]
    if not sm:
        return ""
    veh = sm[0].summary.get("vehicles") or {}
    fs = sorted({float(x) for c in sm for x in re.findall(r"f_susp = ([0-9.]+) Hz", (c.summary.get("vehicles") or {})
                                                          .get("description", ""))})
    f1 = sm[0].summary["model"]["frequencies_hz"][0]
    susp = f"{fs[0]:.2f}–{fs[-1]:.2f} Hz" if len(fs) > 1 else (f"{fs[0]:.2f} Hz" if fs else "about 2.5 Hz")
    est = veh.get("estimate")
    text = (f"The primary suspension of the vehicles is tuned to {susp}, close to the bridge's f1 = {f1:.2f} Hz, "
            "so the sprung masses act as tuned mass dampers and reduce the resonant response more than in the study. ")
    if est:
        text += (f"The vehicle data are estimates (“{est}”); the study used ERRI D214 data that could not be "
                 "obtained. ")
    text += ("railbridge's interaction validation (docs/interaction-validation.md in the railbridge source "
             "repository) shows the sensitivity: with k_v × 0.5 (suspension 1.8 Hz) the reduction by interaction is "
             "33 % (Model III, 37.76 against 56.44 mm), as the study reports.")
    return _p(text, "why")


_VERDICTS = {"yes": ("pass", "yes"), "no": ("fail", "no"), "partly": ("partly", "qualitatively yes"),
             None: ("muted", "not computed"), "unreported": ("muted", "not compared: the study gives no value")}


def _verdict(state: str | None, detail: str = "") -> _Raw:
    cls, text = _VERDICTS[state]
    return _Raw(f'<span class="{cls}">{_e(text)}</span>' + (f" ({_e(detail)})" if detail else ""))


def _reference_section(study: dict, cases: list[_Case]) -> str:
    by = _by_models(cases)
    parts = [_p(f"The study's reported findings ({_STUDY}) beside the values computed here from this study's "
                "results. Agreement: within 10 % for a reported value (the study gives rounded values; the vehicle "
                "data are uncertain), within 10 percentage points for the reduction (qualitatively when only its "
                "sign agrees), within 3 percentage points for the effect of the track (the study's 3.4 cm is rounded "
                "to 0.1 cm, ±1.5 %), and at least a halving of the 10–30 Hz content for the filtering.")]  # fmt: skip
    parts += _moving_load_rows(by)
    disagree = False
    # (b) interaction maxima
    rows = []
    for track, (ref, reported) in STUDY_INTERACTION_MAX_M.items():
        c = by.get(("sprung-mass", track))
        if c is None:
            rows.append([f"track {track}", _Num(ref, reported), None, None, _verdict(None)])
            continue
        w, v = _peak_w(c)
        err = w / ref - 1
        disagree |= abs(err) > 0.10
        rows.append([f"track {track}", _Num(ref, reported), _Num(w, f"{w * 100:.2f} cm at {_kmh(v)} km/h"),
                     _Num(err, f"{err * 100:+.1f} %"), _verdict("yes" if abs(err) <= 0.10 else "no")])
    parts += ["<h3>(b) Interaction: maximum mid-span displacement 3.60 cm with Models II/III, 3.4 cm without "
              "track</h3>",
              _table(["track", "study", "here", "difference", "agree?"], rows, cls="reference")]
    parts += _track_effect_rows(by)
    # (d) reduction by interaction per track model
    rows = []
    for track in ("none", "I", "II", "III"):
        ml, sm = by.get(("moving-loads", track)), by.get(("sprung-mass", track))
        if ml is None and sm is None:
            continue
        if ml is None or sm is None:
            rows.append([f"track {track}", "about 33 %", None, None, _verdict(None)])
            continue
        (w_ml, v_ml), (w_sm, v_sm) = _peak_w(ml), _peak_w(sm)
        red = 1 - w_sm / w_ml
        state = "yes" if abs(red - STUDY_INTERACTION_REDUCTION) <= 0.10 else ("partly" if red > 0 else "no")
        disagree |= state != "yes"
        rows.append([f"track {track}", "about 33 %",
                     f"{w_ml * 1e3:.2f} mm ({_kmh(v_ml)} km/h) → {w_sm * 1e3:.2f} mm ({_kmh(v_sm)} km/h)",
                     _Num(red, f"{red * 100:.1f} % lower"),
                     _verdict(state, "lower, by a different amount" if state == "partly" else "")])
    parts += ["<h3>(d) Interaction against moving loads: maxima about 33 % lower</h3>",
              _table(["track", "study", "peak displacement, moving loads → interaction", "reduction", "agree?"], rows,
                     cls="reference") if rows else _p("Not computed: no case with moving loads or interaction.")]
    if disagree:
        parts += ["<h4>Why (b) and (d) differ</h4>", _why_interaction(cases)]
    # (e) the track filters 10-30 Hz (moving loads)
    none = by.get(("moving-loads", "none"))
    tracks = [by[k] for k in sorted(by) if k[0] == "moving-loads" and k[1] != "none"]
    wanted = study.get("spectrum_speed_kmh") or 140.0
    parts.append("<h3>(e) The track models filter the 10–30 Hz content of the deck acceleration (moving loads, "
                 "140 km/h)</h3>")
    group = [none, *tracks] if none is not None and tracks else []
    speed = _spectrum_speed(group, wanted) if group else None
    if speed is None:
        parts.append(_p("Not computed: needs moving-load cases with and without track, with histories at a common "
                        "speed."))  # fmt: skip
    else:
        rms = _band_rms_values(group, [speed] * len(group), [c.midspan_point() for c in group], [STUDY_BAND_HZ])
        rows = []
        for c, r in zip(tracks, rms[1:]):
            ratio = r[0] / rms[0][0] if rms[0][0] > 0 else float("nan")
            state = "yes" if ratio < 0.5 else ("partly" if ratio < 1 else "no")
            rows.append([f"track {c.summary['track']['model']}", "suppressed", _num(rms[0][0], digits=4),
                         _num(r[0], digits=4), _Num(ratio, f"{ratio:.3f}"),
                         _verdict(state, "reduced, by less than half" if state == "partly" else "")])
        if speed != float(wanted):
            parts.append(_p(f"The study's speed {_kmh(wanted)} km/h was not run in every case: compared at "
                            f"{_kmh(speed)} km/h."))
        parts.append(_p(f"RMS of the amplitude spectrum of the raw mid-span acceleration over 10–30 Hz at {_kmh(speed)} "
                        "km/h, records aligned on the leading axle's arrival on the deck and, at one speed, cut to a "
                        "common length."))
        parts.append(_table(["track", "study", "RMS without track [m/s²]", "RMS with track [m/s²]", "ratio",
                             "agree?"], rows, cls="reference"))
    return _section("reference", "Comparison with the reference study", "\n".join(parts))



def _moving_load_rows(by: dict) -> list[str]:
    """The moving-load maximum (Figs. 8, 9): about 5.6 cm, with and without track alike."""
    ref, reported = STUDY_MOVING_LOAD_MAX_M
    rows = []
    for track in ("none", "I", "II", "III"):
        c = by.get(("moving-loads", track))
        if c is None:
            continue
        w, v = _peak_w(c)
        err = w / ref - 1
        rows.append([f"track {track}", _Num(ref, reported), _Num(w, f"{w * 1e3:.1f} mm at {_kmh(v)} km/h"),
                     _Num(err, f"{err * 100:+.1f} %"), _verdict("yes" if abs(err) <= 0.10 else "no")])
    head = ("<h3>(a) Moving loads: maximum mid-span displacement about 5.6 cm, not influenced by the track "
            "(Figs. 8 and 9)</h3>")
    if not rows:
        return [head, _p("Not computed: no moving-load case.")]
    out = [head, _table(["track", "study", "here", "difference", "agree?"], rows, cls="reference")]
    if any("fail" in str(r[-1]) for r in rows):
        out.append(_p("Why not: the moving-load maximum depends only on the bridge (f1, damping, mass) and the "
                      "axle loads and spacing, all as in the study; a difference means the model's f1 or damping "
                      "differ from the study's (see the model summary).", "why"))
    return out


def _track_effect_rows(by: dict) -> list[str]:
    """The effect of the track under interaction: the study's 3.60 cm (II, III) against 3.4 cm."""
    none = by.get(("sprung-mass", "none"))
    head = ("<h3>(c) Interaction: the track raises the maximum by about 6 % (3.60 cm with Models II/III against "
            "3.4 cm without)</h3>")
    tracks = [t for t in ("I", "II", "III") if ("sprung-mass", t) in by]
    if none is None or not tracks:
        return [head, _p("Not computed: needs interaction cases with and without track.")]
    w0, _ = _peak_w(none)
    rows, effects = [], {}
    for t in tracks:
        w, v = _peak_w(by[("sprung-mass", t)])
        effects[t] = eff = w / w0 - 1
        reported = t in ("II", "III")
        state = ("yes" if abs(eff - STUDY_TRACK_EFFECT_INTERACTION) <= 0.03 else "no") if reported else "unreported"
        rows.append([f"track {t}", _Num(STUDY_TRACK_EFFECT_INTERACTION, "+5.9 %") if reported else None,
                     f"{w0 * 1e3:.2f} mm → {w * 1e3:.2f} mm ({_kmh(v)} km/h)", _Num(eff, f"{eff * 100:+.1f} %"),
                     _verdict(state)])
    out = [head, _table(["track", "study", "here: no track → track", "effect of the track", "agree?"], rows,
                        cls="reference")]
    if any(abs(e - STUDY_TRACK_EFFECT_INTERACTION) > 0.03 for t, e in effects.items() if t in ("II", "III")):
        ml0, mlt = by.get(("moving-loads", "none")), by.get(("moving-loads", tracks[-1]))
        ml = ""
        if ml0 is not None and mlt is not None:
            ml = (f" — about as much as it changes the moving-load maximum "
                  f"({(_peak_w(mlt)[0] / _peak_w(ml0)[0] - 1) * 100:+.1f} % with Model {tracks[-1]}), which the study "
                  "itself finds not influenced by the track")
        out.append(_p(
            f"Why not: here the track changes the interaction maximum by "
            f"{', '.join(f'{e * 100:+.1f} % (Model {t})' for t, e in effects.items())}{ml}. The study does not "
            "explain its increase, and its rounding explains only part of it (3.4 cm is 3.35–3.45 cm: +4.3 % to "
            "+7.5 %). The vehicle models differ (the study's ERRI D214 vehicle data could not be obtained; the "
            "estimates used here tune the suspension near f1, see (d)), which may change how the track "
            "and the vehicles interact; this is an assumption, not shown.", "why"))
    return out
