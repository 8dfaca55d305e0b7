"""``railbridge info``: the model summary of a case (mesh, frequencies, damping, LM71
deflection, resonance speeds, track and integrator)."""

from __future__ import annotations

import dataclasses

from .common import EXIT_OK, dt_text, prepare_case


def cmd_info(args) -> int:
    from ..fe.structure import build_structure
    from ..io.case_file import load_case
    from ..summary import model_summary

    case = load_case(args.case)
    info = model_summary(prepare_case(case, args.case))
    m = info["model"]
    print(info["title"])
    b = info["bridge"]
    if "span_EI_Nm2" in b:
        print(f"  spans {b['spans_m']} m, EI = {', '.join(f'{v:.4g}' for v in b['span_EI_Nm2'])} N m², "
              f"m = {', '.join(f'{v:g}' for v in b['span_mass_kg_per_m'])} kg/m (per span)")
    else:
        print(f"  spans {b['spans_m']} m, EI = {b['EI_Nm2']:.4g} N m², m = {b['mass_kg_per_m']:g} kg/m")
    if "support_rotation" in b:
        print(f"  support rotation: {', '.join(str(k) if not isinstance(k, float) else f'{k:.4g} N m/rad' for k in b['support_rotation'])}")
    for p in b.get("point_masses", []):
        print(f"  point mass {p['mass_kg']:g} kg at x = {p['x_m']:g} m")
    if "overhangs_m" in b:
        print(f"  overhangs {b['overhangs_m'][0]:g} m (left), {b['overhangs_m'][1]:g} m (right): deck 0 to "
              f"{b['length_m']:g} m, supports at x = {', '.join(f'{x:g}' for x in b['support_x_m'])} m")
    print(f"  mesh: {m['elements']} elements (h = {m['element_length_m']:.3f} m), {m['n_dof']} DOFs, half-bandwidth {m['half_bandwidth']}")
    print("  frequencies [Hz]: " + ", ".join(f"{f:.3f}" for f in m["frequencies_hz"]))
    print(f"  damping: {m['damping']}; ratio at f1 {100 * m['damping_ratio_f1']:.3f} %")
    print(f"  acceleration cut-off (EN 1990 A2): {m['cutoff_hz']:.1f} Hz")
    for r in info["lm71"]:
        L = max(info["bridge"]["spans_m"])
        ratio = f"L/{L / r['deflection_m']:.0f} of the longest span" if r["deflection_m"] > 0 else "on a support"
        print(f"  LM71 (alpha = 1) deflection at {r['point']}: {1e3 * r['deflection_m']:.2f} mm ({ratio})")
    t = info["train"]
    print(f"  train {t['name']} ({t['model']}): {t['n_axles']} axles, {t['length_m']:.2f} m, {t['total_load_kN']:.0f} kN")
    if info["vehicles"] is not None:
        vh = info["vehicles"]
        print("  " + vh["description"].replace("\n", "\n  "))
        print(f"  {vh['n_dof_with_vehicles']} DOFs with the vehicles")
        if vh["irregularity"] is not None:
            print(f"  irregularity: {vh['irregularity']} (rms {1e3 * vh['irregularity_rms_m']:.2f} mm)")
    for r in info["resonance_speeds_kmh"]:
        print(f"  resonance v_{r['order']} = f1 D / {r['order']} = {r['speed_kmh']:.1f} km/h (D = {t['characteristic_length_m']} m)")
    if case.track is not None:
        # the two readings of the deck mass (track.md: superimposed dead load or not)
        D = t["characteristic_length_m"]
        for includes in (True, False):
            tr = dataclasses.replace(case.track, deck_mass_includes_track=includes)
            s = build_structure(case.bridge, tr, cutoff_hz=case.analysis.cutoff_frequency)
            v = f", v_1 = {3.6 * s.frequencies[0] * D:.1f} km/h" if D else ""
            mark = "  <- this case" if includes == case.track.deck_mass_includes_track else ""
            print(f"  deck_mass_includes_track = {str(includes).lower()}: deck {s.deck_mass_per_m:.0f} kg/m, "
                  f"f1 = {s.frequencies[0]:.4f} Hz{v}{mark}")
        tk = info["track"]
        print(f"  track model {tk['model']}: {tk['track_mass_kg_per_m']:.1f} kg/m, approaches {tk['approach_length_m']:g} m, "
              f"rail elements {tk['rail_element_length_m']:g} m")
        if tk["model"] == "I":
            e = tk["eccentricity_m"]
            print(f"  eccentricity of the longitudinal springs (track.eccentricity): {e:g} m"
                  + (" (they act on the deck's neutral axis: no effect in bending)" if e == 0 else ""))
        zeta = 100 * m["damping_ratio_f1"]
        how = ("Rayleigh on the deck only, track damped by its dashpots" if tk["deck_damping_only"]
               else "Rayleigh on the whole model (track.deck_damping_only = false), plus the dashpots")
        print(f"  first-mode damping of the coupled model: {zeta:.3f} % ({how}; README, [track])")
    a = info["analysis"]
    crit = "unconditionally stable" if a["critical_dt_s"] is None else f"critical dt {a['critical_dt_s']:.3g} s"
    print(f"  {a['integrator']} {a['integrator_parameters']}, {dt_text(a['dt_s'])} ({crit})"
          + (" (automatic: [analysis] dt = \"auto\")" if case.analysis.dt is None and a["dt_s"] is not None else ""))
    return EXIT_OK
