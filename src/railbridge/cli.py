"""Command-line interface: ``railbridge run | sweep | study | report | check | fleet | fatigue | uncertainty |
plot | compare | info | trains | example``.

The CLI only parses arguments, calls the public functions and prints; all mechanics live in
the library.  Exit codes: 0 success, 1 failure of the computation, 2 bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import math
import os
import sys
import time
from importlib import resources
from pathlib import Path

from . import __version__
from .errors import CaseError, RailbridgeError, UnstableStepError
from .io.output_paths import check_output_dir, check_output_file

# Heavy modules (numba kernels, scipy, xarray, matplotlib, dask) are imported inside the
# commands that use them: `--help`, `--version` and input validation stay instant.

log = logging.getLogger("railbridge")

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2


def _examples() -> dict[str, resources.abc.Traversable]:
    root = resources.files("railbridge") / "examples"
    # case and study files (TOML), and inventories (CSV, `railbridge fleet`)
    return {p.name.rpartition(".")[0]: p for p in root.iterdir() if p.name.endswith((".toml", ".csv"))}


def _progress(total: int, desc: str):
    from tqdm import tqdm

    # a bar only on a terminal: quiet in pipes, logs and CI
    return tqdm(total=total, desc=desc, unit="speed", disable=not sys.stderr.isatty(), leave=False)


def _prepare(case, case_path: str):
    """:func:`prepare`, with its refusals (time step, plausibility, resources) located in the
    case file."""
    from .solve import prepare

    try:
        return prepare(case)
    except UnstableStepError as exc:
        raise CaseError(str(exc), key="analysis.dt", source=case_path) from None
    except CaseError as exc:
        if exc.source is None:
            raise CaseError(exc.detail, key=exc.key, source=case_path) from None
        raise


#: A sweep goes to worker processes by default when its integration is estimated to take
#: longer than this [s]: starting a worker costs about 1 s (spawn + imports + cached kernels).
PARALLEL_ABOVE_S = 5.0


def _sweep_executor(prepared, workers: int | None, scheduler: str | None):
    from .executors import default_workers, make_executor
    from .sweep import estimated_seconds

    if workers is None and scheduler is None:
        big = estimated_seconds(prepared, prepared.case.analysis.speeds_kmh) > PARALLEL_ABOVE_S
        workers = default_workers() if big else 1
    return make_executor(workers, scheduler)


def _run_sweep(case_path: str, out: str, speeds, plots: bool, workers=None, scheduler=None, histories=None) -> int:
    from .io.case_file import load_case
    from .io.sweep_files import SweepWriter
    from .sweep import histories_of, pending_batches, sweep

    case = load_case(case_path)
    if speeds is not None:
        case = case.with_speeds(speeds)
    if histories is not None:  # --histories overrides [analysis] histories
        case = dataclasses.replace(case, analysis=dataclasses.replace(case.analysis, histories=histories))
    t0 = time.perf_counter()
    prepared = _prepare(case, case_path)
    s = prepared.structure
    print(
        f"{case.title}: {s.mesh.x.size - 1} elements, {s.n_dof} DOFs (half-bandwidth {s.bandwidth}), "
        f"f1 = {s.frequencies[0]:.3f} Hz, cut-off {s.cutoff_hz:.1f} Hz, {prepared.integrator.name}, "
        f"dt = {case.analysis.dt:g} s, {len(case.analysis.speeds_kmh)} speed(s)"
    )
    note = prepared.method.summary(prepared).get("method")
    if note:  # what a method that is not a time integration computes (and leaves out)
        print(f"  {prepared.solver.upper()}: {note}")
    # a Dask scheduler is reached before `out` is touched: an unreachable one leaves it as it was
    executor = _sweep_executor(prepared, workers, scheduler) if scheduler else None
    # speeds finished before in `out` with the same settings are reused (SweepWriter)
    writer = SweepWriter(out, prepared, case_file=case_path)
    if writer.discarded:
        print(f"  {writer.discarded} speed(s) in {out} were computed with other settings: discarded")
    todo = [v for b in pending_batches(prepared, case.analysis.speeds_kmh, writer.reused) for v in b]
    if writer.reused:
        print(f"  resuming: {len(writer.reused)} of {len(case.analysis.speeds_kmh)} speed(s) finished before in {out}, "
              f"{len(todo)} to run")
    if executor is None:
        executor = _sweep_executor(dataclasses.replace(prepared, case=case.with_speeds(todo)) if todo else prepared,
                                   workers, None)
    if executor.workers > 1:
        print(f"  on {executor.workers} {'Dask workers' if executor.name == 'dask' else 'local processes'}")
    bar = _progress(len(todo), "speeds")

    def on_result(r):
        writer.add(r)
        bar.update(1)

    try:
        result = sweep(case, prepared=prepared, keep_histories=False, with_histories=writer.histories == "all",
                       on_result=on_result, executor=executor, done=writer.reused)
    except KeyboardInterrupt:
        writer.flush()
        bar.close()
        print(f"interrupted: {len(writer.runs)} finished speed(s) kept in {out}; run the same command to resume",
              file=sys.stderr)
        return 130
    finally:
        executor.close()
    bar.close()
    governing = writer.finish(result.compute_seconds, histories_of=lambda v: histories_of(prepared, v), started=t0)
    vehicles = governing.pop("vehicles_governing", None)
    for p, g in governing.items():
        print(
            f"  {p}: max deflection {1e3 * g['max_displacement_m']:.2f} mm at {g['speed_max_displacement_kmh']:g} km/h, "
            f"max acceleration {g['max_acceleration_ms2']:.3f} m/s² at {g['speed_max_acceleration_kmh']:g} km/h"
        )
    if vehicles is not None:
        seps = vehicles["speeds_with_separation_kmh"]
        print(
            f"  vehicles: min contact force {vehicles['min_contact_force_n'] / 1e3:.1f} kN at "
            f"{vehicles['speed_min_contact_force_kmh']:g} km/h (unloading dF/F = {vehicles['max_unloading_ratio']:.3f}"
            + ("; landing zones after kinks left out), " if vehicles.get("kink_events") else "), ")
            + (f"max car-body acceleration b_v {vehicles['max_body_acceleration_ms2']:.3f} m/s² at "
               f"{vehicles['speed_max_body_acceleration_kmh']:g} km/h (comfort {vehicles['comfort_level']}); "
               if vehicles.get("max_body_acceleration_ms2") is not None else
               f"max sprung-mass acceleration {vehicles['max_sprung_acceleration_ms2']:.2f} m/s² at "
               f"{vehicles['speed_max_sprung_acceleration_kmh']:g} km/h; ")
            + (f"wheels lost contact at {', '.join(f'{v:g}' for v in seps)} km/h" if seps else "no loss of contact")
        )
        for k in vehicles.get("kink_events", []):
            if k["speeds_with_flights_kmh"]:
                print(f"    {k['what']} kink at x = {k['x_m']:g} m: wheels fly at "
                      f"{len(k['speeds_with_flights_kmh'])} speed(s), longest flight {1e3 * k['max_flight_time_s']:.1f} ms "
                      f"({k['speed_max_flight_time_kmh']:g} km/h), largest landing impulse "
                      f"{k['max_landing_impulse_ns']:.0f} N s ({k['speed_max_landing_impulse_kmh']:g} km/h)")
            else:
                print(f"    {k['what']} kink at x = {k['x_m']:g} m: no wheel flight, largest impact impulse "
                      f"{k['max_landing_impulse_ns']:.0f} N s")
        if vehicles.get("max_body_acceleration_ms2") is None:
            print(f"  {vehicles['comfort']}")  # why the per-axle model gives no comfort
        if len(writer.vehicle_runs) == 1:
            seps = writer.vehicle_runs[0]["separations"]
            for sp in seps[:5]:
                print(f"    axle {sp['axle'] + 1} in flight from x = {sp['x_start_m']:.2f} m to {sp['x_end_m']:.2f} m "
                      f"({1e3 * sp['duration_s']:.1f} ms)")
            if len(seps) > 5:
                print(f"    ... {len(seps) - 5} more separation(s) in summary.json")
        if vehicles["vehicle_data"] != "as given":
            print(f"  note: {vehicles['vehicle_data']}")
    if plots:
        from .plot.files import write_figures

        write_figures(out)
    print(f"results in {out} (integration {result.compute_seconds:.2f} s)")
    return EXIT_OK


def cmd_run(args) -> int:
    from .io.case_file import parse_speeds

    # validated like the case file's speeds, so a bad value is exit 2, not a traceback
    speeds = parse_speeds(args.speed_kmh, lambda key, msg: CaseError(msg, key="--speed-kmh"))
    check_output_dir(args.out)
    return _run_sweep(args.case, args.out, speeds, not args.no_plots, 1, histories=args.histories)


def cmd_sweep(args) -> int:
    from .io.case_file import parse_speeds

    speeds = None
    if args.speeds_kmh is not None:
        speeds = parse_speeds(args.speeds_kmh, lambda key, msg: CaseError(msg, key="--speeds-kmh"))
    check_output_dir(args.out)
    return _run_sweep(args.case, args.out, speeds, not args.no_plots, args.workers, args.scheduler,
                      histories=args.histories)


def _require_results(folder: str, option: str, histories: bool = True) -> None:
    """``folder`` must hold the complete output of ``railbridge run`` or ``sweep`` (with its
    histories when ``histories``: not the peak values of a single-mode estimate)."""
    d = Path(folder)
    if not d.is_dir():
        raise CaseError(f"{folder} is not a folder" if d.exists() else f"{folder}: no such folder", key=option)
    for name in ("summary.json", "envelope.csv"):
        if not (d / name).is_file():
            raise CaseError(f"{folder} holds no complete results ({name} missing); run `railbridge sweep` first",
                            key=option)
    from .io.results import read_json

    try:
        summary = read_json(d / "summary.json")
    except (OSError, ValueError):
        summary = {}
    if not summary.get("complete"):
        raise CaseError(f"{folder} holds no complete results (summary.json: the sweep did not finish); run the same "
                        "`railbridge sweep` again to finish it", key=option)
    if histories and not (d / "histories.nc").is_file():
        method = summary.get("method")
        why = (f"its results are peak values only ({method})" if method else
               "histories.nc missing; run `railbridge sweep` first")
        raise CaseError(f"{folder} holds no histories: {why}", key=option)


def cmd_plot(args) -> int:
    out = Path(args.dir)
    if (out / "study.json").is_file():  # a study folder: its figures across the cases
        from .plot.study import write_study_figures

        check_output_dir(out / "figures", "DIR")
        written = write_study_figures(out)
    else:
        from .plot.files import write_figures

        _require_results(args.dir, "DIR", histories=False)
        check_output_dir(out / "figures", "DIR")
        written = write_figures(out)
    for p in written:
        print(p)
    return EXIT_OK


def cmd_compare(args) -> int:
    from .plot.files import write_comparison

    for d in args.dirs:
        _require_results(d, "DIRS")
    lo, hi = args.band_hz
    if not lo < hi:
        raise CaseError(f"the band must be given low then high, with LO < HI [Hz]; got {lo:g} {hi:g}", key="--band-hz")
    check_output_file(args.out, suffixes=(".png",))
    rows = write_comparison(args.dirs, args.out, speed_kmh=args.speed_kmh, point=args.point, band=(lo, hi))
    print(f"{rows[0]['point']} at {rows[0]['speed_kmh']:g} km/h, RMS of the unfiltered acceleration in {lo:g}-{hi:g} Hz:")
    for r in rows:
        print(f"  {r['label']}: {r['band_rms_ms2']:.4g} m/s² ({100 * r['ratio_to_first']:.1f} % of the first)")
    print(args.out)
    return EXIT_OK


def cmd_info(args) -> int:
    from .fe.structure import build_structure
    from .io.case_file import load_case
    from .summary import model_summary

    case = load_case(args.case)
    info = model_summary(_prepare(case, args.case))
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
    print(f"  {a['integrator']} {a['integrator_parameters']}, dt = {a['dt_s']:g} s ({crit})")
    return EXIT_OK


def cmd_trains(args) -> int:
    from . import library

    if args.name is None:
        names = library.train_names()
        w = max(10, *map(len, names))
        print(f"{'name':<{w}} {'axles':>5} {'length [m]':>11} {'total [kN]':>11}  vehicle data")
        for name in names:
            d = library.describe(library.get_train(name))
            if d["cars"]:  # every model: the per-axle data are derived from the cars
                veh = (f"{d['cars']} multibody car{'s' * (d['cars'] != 1)}{', estimated' if d['estimate'] else ''} "
                       f"({', '.join(d['models'])})")
            else:
                veh = ("estimated" if d["estimate"] else "yes") if d["vehicles"] else "no (moving loads only)"
            print(f"{d['name']:<{w}} {d['n_axles']:>5} {d['length_m']:>11.3f} {d['total_load_kn']:>11.0f}  {veh}")
        return EXIT_OK
    train = library.load_train_file(args.name) if Path(args.name).suffix == ".toml" else library.get_train(args.name)
    d = library.describe(train)
    print(f"{d['name']}: {d['n_axles']} axles, {d['length_m']:.3f} m first to last axle, total {d['total_load_kn']:.0f} kN")
    if d.get("source"):
        print(f"source: {d['source']}")
    if d.get("description"):
        print(d["description"])
    print(f"models: {', '.join(d['models'])}")
    if d["vehicles"]:
        if d["cars"]:
            print("per-axle equivalent of the cars (sprung-mass model): M_w = wheelset, M_v = P/g - M_w, k_v = k1, c_v = c1")
        print(d["vehicles"])
    if d["cars"]:  # before the axle table, which runs to the end of the output
        print(train.cars.describe())
    print(f"{'axle':>4} {'x [m]':>10} {'load [kN]':>10}")
    for a in d["axles"]:
        print(f"{a['axle']:>4} {a['x_m']:>10.3f} {a['load_kn']:>10.1f}")
    return EXIT_OK

def _signature_train(name: str):
    """A train of ``railbridge signature``: a library name, or a train file (``.toml``)."""
    from . import library

    if Path(name).suffix == ".toml":
        return library.load_train_file(name)
    try:
        return library.get_train(name)
    except CaseError as exc:
        raise CaseError(f"{exc.detail} (or give a train file ending in .toml)", key="TRAIN") from None


def cmd_signature(args) -> int:
    """EN 1991-2 Annex E: each train's DER signature against the HSLM-A envelope, and whether
    HSLM covers it (rules, sources and assumptions: :mod:`railbridge.checks.annex_e`)."""
    import numpy as np

    from .checks.annex_e import (ASSUMPTIONS, COVERED, SOURCE_E1, SOURCE_E1_TRANSCRIPTION, assess_train,
                                 hslm_envelope, signature_wavelengths)
    from .io.results import write_json
    from .io.signature_files import write_signature_csv
    from .single_mode import der_signature

    zeta = args.damping
    if not (math.isfinite(zeta) and 0 <= zeta < 1):
        raise CaseError(f"the damping ratio must be in [0, 1) (a fraction: 0.01 for 1 %), got {zeta:g}", key="--damping")
    out = check_output_dir(args.out)
    trains = [_signature_train(n) for n in args.trains]
    seen = {}
    for given, t in zip(args.trains, trains):
        if t.name in seen:
            raise CaseError(f"{given!r} is train {t.name!r}, already given as {seen[t.name]!r}: each train once",
                            key="TRAIN")
        seen[t.name] = given
    lam = signature_wavelengths()
    envelope, governing = hslm_envelope(lam, zeta)
    sigs = {t.name: der_signature(t.offsets, t.loads, lam, zeta) for t in trains}
    results = [assess_train(t, lam, sigs[t.name], envelope, governing, zeta) for t in trains]
    print(f"train signatures (DER, damping {100 * zeta:g} %) against HSLM-A1..A10, lambda = {lam[0]:g}-{lam[-1]:g} m "
          f"every {lam[1] - lam[0]:.2g} m; EN 1991-2 Annex E:")
    w = max(len(t.name) for t in trains)
    for r in results:
        conds = {c["id"]: c for c in r["conditions"]}
        if r["hslm_train"]:
            why = "one of the HSLM-A trains (defines the envelope)"
        elif r["verdict"] == COVERED:
            why = "every condition checked passes" + (
                "; not checked: " + ", ".join(f"{i} ({conds[i]['value']})" for i in r["not_checked"])
                if r["not_checked"] else "")
        else:
            why = "; ".join(f"{i}: {conds[i]['value']} (required {conds[i]['requirement']})" for i in r["failing"])
        print(f"  {r['train']:<{w}}  {r['verdict'].upper()}: {why}")
    out.mkdir(parents=True, exist_ok=True)
    write_signature_csv(out / "signature.csv", lam, sigs, envelope, governing)
    write_json(out / "signature.json", {
        "what": "EN 1991-2 Annex E: train signatures against the HSLM-A envelope and the E.1 limits of validity",
        "damping_ratio": zeta,
        "wavelengths_m": {"start": float(lam[0]), "stop": float(lam[-1]), "step": float(np.round(lam[1] - lam[0], 10))},
        "signature": "DER train signature G(lambda) [kN/m in signature.csv], ../shared/reference/signatures.md "
                     "(railbridge.single_mode.der_signature)",
        "sources": {"E.1": SOURCE_E1, "E.1 transcription": SOURCE_E1_TRANSCRIPTION,
                    "signature formulas": "signatures.md: khanh-nguyen-gia/caldintav, functions DER and LIR"},
        "assumptions": list(ASSUMPTIONS),
        "trains": [{**r, "given_as": g} for r, g in zip(results, args.trains)],
    })
    from .plot.signature import write_signature_png

    write_signature_png(out / "signature.png", lam, sigs, envelope, zeta=zeta,
                        verdicts={r["train"]: r["verdict"] for r in results})
    print(f"  results in {out / 'signature.csv'}, {out / 'signature.json'} and {out / 'signature.png'}")
    return EXIT_OK



def cmd_study(args) -> int:
    from tqdm import tqdm

    from .executors import make_executor
    from .io.study_file import load_study
    from .study import run_study

    check_output_dir(args.out)
    study = load_study(args.study)
    n = len(study.cases)
    executor = make_executor(args.workers or study.workers, args.scheduler or study.scheduler,
                             "--scheduler" if args.scheduler else "execution.scheduler")
    where = {"serial": "in this process", "processes": f"on {executor.workers} local processes",
             "dask": f"on the Dask cluster at {args.scheduler or study.scheduler} ({executor.workers} workers)"}
    print(f"{study.title}: {n} case(s) over {len(study.speeds_kmh)} speed(s)"
          + (f", peaks refined to {study.tolerance_kmh:g} km/h" if study.tolerance_kmh else "")
          + f", {where[executor.name]}")
    bar = tqdm(total=n, desc="cases", unit="case", disable=not sys.stderr.isatty(), leave=False)
    done = 0  # counted here: a disabled bar (in a pipe) does not count

    def on_case(sc, entry):
        nonlocal done
        done += 1
        bar.update(1)
        if entry.get("skipped"):
            what = "finished before, not run again"
        elif entry["status"] == "done":
            what = f"{entry['seconds']:.1f} s, {entry.get('refined_speeds', 0)} refined speed(s)"
        else:
            what = f"FAILED: {entry['error']}"
        bar.write(f"  [{done}/{n}] {', '.join(sc.labels.values())}: {what}")

    try:
        outcome = run_study(study, args.out, study_file=args.study, on_case=on_case, executor=executor)
    except KeyboardInterrupt:
        bar.close()
        print(f"interrupted: the finished cases are kept in {args.out}; run the same command to resume", file=sys.stderr)
        return 130
    finally:
        executor.close()
    bar.close()
    if not args.no_plots:
        from .plot.study import write_study_figures

        write_study_figures(args.out)
    print(f"results in {args.out} ({outcome.seconds:.1f} s); `railbridge report {args.out}` writes the report")
    if outcome.failed:
        print(f"railbridge: {len(outcome.failed)} case(s) failed: {', '.join(outcome.failed)} (errors in study.json)",
              file=sys.stderr)
        return EXIT_FAILURE
    return EXIT_OK


def cmd_report(args) -> int:
    from .report.html import write_report

    if not (Path(args.dir) / "study.json").is_file():
        raise CaseError(f"{args.dir} holds no study.json: give the output folder of `railbridge study`", key="DIR")
    check_output_file(Path(args.dir) / "report.html", "DIR")
    print(write_report(args.dir))
    return EXIT_OK


def cmd_check(args) -> int:
    from .checks.design import design_check
    from .executors import make_executor
    from .io.results import write_json
    from .io.case_file import load_case
    from .report.check_html import speeds_to_half, write_check_report

    if args.out:
        check_output_dir(args.out)
    case = load_case(args.case, for_check=True)
    if args.line_speed_kmh is not None:
        if case.design is None:
            raise CaseError("--line-speed-kmh needs a [design] table in the case", key="design", source=args.case)
        try:
            design = dataclasses.replace(case.design, line_speed_kmh=args.line_speed_kmh)
        except ValueError as exc:  # e.g. a start speed the new line speed does not reach
            raise CaseError(str(exc), key="--line-speed-kmh", source=args.case) from None
        case = dataclasses.replace(case, design=design)
    if case.design is not None:
        print(f"{case.title}: design check at a line speed of {case.design.line_speed_kmh:g} km/h")

    def on_train(r):
        print(speeds_to_half(f"  {r['train']} ({r['mass']} mass, {r['model']}): max acceleration "
                             f"{r['max_acceleration_ms2']:.2f} m/s² at {r['speed_max_acceleration_kmh']:g} km/h, "
                             f"{r['n_speeds']} speeds"), flush=True)

    executor = make_executor(args.workers or 1, args.scheduler)
    try:
        result = design_check(case, base_dir=Path(args.case).parent, case_file=args.case, on_train=on_train,
                              executor=executor)
    except UnstableStepError as exc:
        raise CaseError(str(exc), key="analysis.dt", source=args.case) from None
    except KeyboardInterrupt:
        print("interrupted: nothing written", file=sys.stderr)
        return 130
    finally:
        executor.close()
    from .io.study_file import file_sha256

    # the report's title block: the case's [report] table and the digest of the file as written
    result = {**result, "report": case.report.as_dict() if case.report else {},
              "inputs": [{"file": Path(args.case).name, "sha256": file_sha256(args.case)}]}
    d = result["decision"]
    print(f"  dynamic analysis {'required' if d['required'] else 'not required'} ({d['clause']}): " + " ".join(d["reasons"]))
    print("  basis of the check:")
    for b in result["basis"]:
        print(f"    {b['item']}: {speeds_to_half(b['value'])}" + (f" — {b['note']}" if b["note"] else ""))
    wc = max(len(c["clause"]) for c in result["checks"])
    print(f"  {'clause':<{wc}} {'quantity':<34} {'value':>12} {'limit':>12} {'util.':>6}  {'result':<11} governing")
    def fmt(v, unit):
        if v is None:
            return "–"
        return f"{1e3 * v:.2f} mm" if unit == "m" else f"{v:.3g} {unit.replace('^2', '²')}"

    for c in result["checks"]:
        val, lim = fmt(c["value"], c["unit"]), fmt(c["limit"], c["unit"])
        util = "–" if c["utilisation"] is None else f"{c['utilisation']:.3f}"
        print(f"  {c['clause']:<{wc}} {c['quantity'][:34]:<34} {val:>12} {lim:>12} {util:>6}  {c['status'].upper():<11} "
              f"{speeds_to_half(c['governing'])}")
    verdict = "PASS" if result["passed"] else "FAIL"
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "check.json", result)
        write_check_report(result, out / "check.html")
        print(f"  {verdict}: results in {out / 'check.json'} and {out / 'check.html'}")
    else:
        print(f"  {verdict}")
    return EXIT_OK if result["passed"] else EXIT_FAILURE


def _fleet_trains(text: str | None) -> tuple[str, ...]:
    """``--trains``: names checked against the library (HSLM, library trains, existing train
    files, made absolute so that workers find them)."""
    from .checks.design import design_trains
    from .fleet import DEFAULT_TRAINS
    from .model.design import DesignSettings

    if text is None:
        return DEFAULT_TRAINS
    names = [t.strip() for t in text.split(",")]
    if not all(names):
        raise CaseError(f"expected comma-separated train names (e.g. HSLM,ICE2), got {text!r}", key="--trains")
    names = [str(Path(n).resolve()) if n.endswith(".toml") else n for n in names]
    try:
        design_trains(DesignSettings(300.0, trains=tuple(names)), Path("."))
    except CaseError as exc:
        raise CaseError(exc.detail, key="--trains") from None
    return tuple(names)


def cmd_fleet(args) -> int:
    from .executors import check_scheduler_address, default_workers, make_executor
    from .io.inventory_file import read_inventory

    check_output_dir(args.out)
    if args.scheduler:
        check_scheduler_address(args.scheduler)  # its form, before anything is read
    trains = _fleet_trains(args.trains)
    inventory = read_inventory(args.inventory)
    for e in inventory.rejected:
        print(f"railbridge: rejected {e}", file=sys.stderr)
    if not inventory.bridges:
        raise CaseError(f"no valid bridge row ({len(inventory.rejected)} rejected, above)", source=args.inventory)
    from tqdm import tqdm

    from .fleet import NO_DYNAMIC, FleetSettings, bridge_summary, counts, plan_fleet, run_fleet

    plan = plan_fleet(inventory, args.out, FleetSettings(trains, args.step_kmh, args.refine_kmh))
    print(f"{inventory.source}: {len(inventory.bridges)} bridge(s), {len(inventory.rejected)} row(s) rejected; trains "
          f"{', '.join(Path(t).name for t in trains)}, 40 m/s to 1.2 x the line speed every {args.step_kmh:g} km/h, "
          f"peaks refined to {args.refine_kmh:g} km/h")
    if plan.reused or plan.discarded:
        print(f"  resuming: {len(plan.reused)} bridge(s) finished before in {args.out}, {len(plan.todo)} to check"
              + (f" ({plan.discarded} computed with other settings)" if plan.discarded else ""))
    workers = args.workers or default_workers()
    executor = make_executor(None if args.scheduler else max(1, min(workers, len(plan.todo))), args.scheduler)
    if executor.workers > 1:
        print(f"  on {executor.workers} {'Dask workers' if executor.name == 'dask' else 'local processes'}")
    bar = tqdm(total=len(plan.todo), desc="bridges", unit="bridge", disable=not sys.stderr.isatty(), leave=False)

    def on_bridge(record):
        bar.update(1)
        if record["status"] != "done":
            bar.write(f"  {record['id']} (row {record['row']}): not checked: {record['reason']}")

    try:
        outcome = run_fleet(plan, executor=executor, on_bridge=on_bridge)
    except KeyboardInterrupt:
        bar.close()
        print(f"interrupted: the finished bridges are kept in {args.out}/bridges; run the same command to resume",
              file=sys.stderr)
        return 130
    finally:
        executor.close()
    bar.close()
    from .report.fleet_html import write_fleet_report

    summaries = [bridge_summary(r) for r in outcome.records]
    report = write_fleet_report(args.out, summaries, outcome.rejected)
    n = counts(outcome.records)
    print(f"  {n['fail']} fail, {n['pass']} pass, {n[NO_DYNAMIC]} need no dynamic analysis (static checks pass), "
          f"{n['not checked']} not checked, {len(inventory.rejected)} row(s) rejected")
    worst = sorted((s for s in summaries if s["verdict"] == "fail"), key=lambda s: -(s["utilisation"] or 0.0))
    for s in worst[:10]:
        print(f"    {s['id']}: {s['spans_m']} m, n0 = {s['n0_hz']:.2f} Hz, utilisation {s['utilisation']:.2f} "
              f"({s['governing_check']}" + (f"; {s['governing_train']}" if s["governing_train"] else "") + ")")
    if len(worst) > 10:
        print(f"    ... {len(worst) - 10} more failing bridge(s) in bridges.csv")
    ran = len(outcome.ran)
    print(f"results in {args.out}: fleet.csv, bridges.csv, rejected.csv, {Path(report).name} ({ran} bridge(s) checked "
          f"in {outcome.seconds:.1f} s)")
    if outcome.failed:
        for k, v in outcome.failed.items():
            print(f"railbridge: bridge {k} failed: {v}", file=sys.stderr)
        print(f"railbridge: {len(outcome.failed)} bridge(s) failed (not written: a rerun retries them)",
              file=sys.stderr)
        return EXIT_FAILURE
    return EXIT_OK


def cmd_example(args) -> int:
    ex = _examples()
    if args.name is None:
        for name in sorted(ex):
            print(name)
        return EXIT_OK
    if args.name not in ex:
        raise CaseError(f"unknown example {args.name!r}; available: {', '.join(sorted(ex))}")
    from .io.results import write_text_atomic

    text = ex[args.name].read_text(encoding="utf-8")
    target = check_output_dir(args.out) / ex[args.name].name
    if target.is_dir():
        raise CaseError(f"{target} is a folder; cannot write the example there", key="--out")
    if target.exists() and not args.force:
        try:
            same = target.read_text(encoding="utf-8") == text
        except (OSError, UnicodeDecodeError):
            same = False
        if not same:  # never overwrite a user's edits
            raise CaseError(f"{target} exists and differs from the bundled example (edited?); not overwritten. "
                            "Give --force to overwrite it, or another --out folder", key="--out")
    write_text_atomic(target, text)
    print(target)
    return EXIT_OK


def _number(kind: str):
    """An argparse type: a finite number, ``kind`` "speed" (> 0), "count" (integer >= 1)."""

    def parse(text: str):
        try:
            v = int(text) if kind == "count" else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {'a whole number' if kind == 'count' else 'a number'}, "
                                             f"got {text!r}") from None
        if kind == "count" and v < 1:
            raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {v}")
        if kind != "count" and not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        if kind == "speed" and v <= 0:
            raise argparse.ArgumentTypeError(f"expected a speed > 0 km/h, got {v:g}")
        if kind == "frequency" and v < 0:
            raise argparse.ArgumentTypeError(f"expected a frequency >= 0 Hz, got {v:g}")
        return v

    parse.__name__ = kind  # argparse names the type in its messages
    return parse


def build_parser() -> argparse.ArgumentParser:
    # options every command takes, before or after its name (``railbridge sweep -v ...``)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
                        help="log the model set-up and timings (with a traceback on an internal error)")
    # runs that could exceed the machine's memory or a sane number of steps are refused
    # unless forced (railbridge.solve reads RAILBRIDGE_FORCE)
    force = argparse.ArgumentParser(add_help=False)
    force.add_argument("--force", action="store_true", help="run even when the estimated memory or number of "
                       "steps exceeds the limits (deliberate big runs)")
    workers = _number("count")
    speed = _number("speed")
    # which histories histories.nc keeps (overrides [analysis] histories)
    keep = argparse.ArgumentParser(add_help=False)
    keep.add_argument("--histories", choices=("governing", "all", "none"),
                      help="time histories kept in histories.nc: of the governing speeds and the figures' "
                      "(the default, or [analysis] histories), of every speed, or none")

    p = argparse.ArgumentParser(prog="railbridge", description="Dynamic analysis of railway bridges under high-speed "
                                "trains.", parents=[common])
    p.add_argument("--version", action="version", version=f"railbridge {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name, help, *parents):
        return sub.add_parser(name, help=help, description=help, parents=[common, *parents])

    r = command("run", "one passage at one speed", force, keep)
    r.add_argument("case", help="case file (TOML)")
    r.add_argument("--speed-kmh", type=speed, required=True, help="train speed [km/h]")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    r.set_defaults(func=cmd_run)

    s = command("sweep", "passages over a range of speeds, with envelopes; resumes a previous run into --out", force,
                keep)
    s.add_argument("case", help="case file (TOML)")
    s.add_argument("--out", required=True, help="output folder")
    s.add_argument("--speeds-kmh", help="override the case's speeds: START:STOP:STEP (inclusive) or one speed")
    s.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    s.add_argument("--workers", type=workers, help="local worker processes (default: all cores when the sweep is "
                   "estimated to take over 5 s, else 1)")
    s.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port)")
    s.set_defaults(func=cmd_sweep)

    st = command("study", "all cases of a study file (axes of varied settings), resuming a previous run", force)
    st.add_argument("study", help="study file (TOML)")
    st.add_argument("--out", required=True, help="output folder (finished cases in it are not run again)")
    st.add_argument("--no-plots", action="store_true", help="skip the study figures")
    st.add_argument("--workers", type=workers, help="local worker processes (default: all cores; 1: this process)")
    st.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port) to run the cases on")
    st.set_defaults(func=cmd_study)

    ck = command("check", "EN 1990 A2 / EN 1991-2 dynamic design checks of a case with a [design] table", force)
    ck.add_argument("case", help="case file (TOML) with a [design] table")
    ck.add_argument("--out", help="folder for check.json and check.html")
    ck.add_argument("--line-speed-kmh", type=speed, help="override design.line_speed_kmh")
    ck.add_argument("--workers", type=workers, help="local worker processes for the trains (default 1: a check "
                    "takes seconds, less than starting workers gains)")
    ck.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port) to run the trains on")
    ck.set_defaults(func=cmd_check)

    fl = command("fleet", "design checks of every bridge of an inventory (CSV); resumes a previous run into --out",
                 force)
    fl.add_argument("inventory", help="inventory file (CSV, one bridge a row; `railbridge example inventory`)")
    fl.add_argument("--out", required=True, help="output folder (bridges finished in it are not checked again)")
    fl.add_argument("--trains", help="comma-separated design trains: HSLM (= HSLM-A1..A10), library names, train "
                    "files (default HSLM,ICE2)")
    fl.add_argument("--step-kmh", type=speed, default=5.0, help="speed step [km/h] (default 5)")
    fl.add_argument("--refine-kmh", type=speed, default=0.5, help="envelope peaks bisected to this [km/h] "
                    "(default 0.5)")
    fl.add_argument("--workers", type=workers, help="local worker processes (default: all cores; 1: this process)")
    fl.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port) to run the "
                    "bridges on")
    fl.set_defaults(func=cmd_fleet)

    rp = command("report", "HTML report of a study's output folder")
    rp.add_argument("dir", help="output folder of `railbridge study`")
    rp.set_defaults(func=cmd_report)

    pl = command("plot", "(re)draw the figures of an output folder (run, sweep or study)")
    pl.add_argument("dir", help="output folder of run, sweep or study")
    pl.set_defaults(func=cmd_plot)

    c = command("compare", "spectra and envelopes of several output folders on one figure")
    c.add_argument("dirs", nargs="+", help="output folders of run/sweep (e.g. without and with track)")
    c.add_argument("--out", required=True, help="PNG file to write")
    c.add_argument("--speed-kmh", type=speed, help="speed of the spectra (default: lowest common speed)")
    c.add_argument("--point", help="output point (default: the first)")
    c.add_argument("--band-hz", type=_number("frequency"), nargs=2, default=(10.0, 30.0), metavar=("LO", "HI"),
                   help="band whose RMS content is reported (default 10 30)")
    c.set_defaults(func=cmd_compare)

    i = command("info", "model summary: mesh, frequencies, damping, LM71 deflection")
    i.add_argument("case", help="case file (TOML)")
    i.set_defaults(func=cmd_info)

    t = command("trains", "list the train library, or show one train")
    t.add_argument("name", nargs="?", help="library name (e.g. ICE2) or a train file (.toml)")
    t.set_defaults(func=cmd_trains)

    sg = command("signature", "EN 1991-2 Annex E: train signatures against the HSLM-A envelope, and whether HSLM "
                 "covers each train")
    sg.add_argument("trains", nargs="+", metavar="TRAIN", help="library name (e.g. ICE2) or a train file (.toml)")
    sg.add_argument("--damping", type=float, default=0.01, help="damping ratio of the signatures, a fraction "
                    "(default 0.01 = 1 %%)")
    sg.add_argument("--out", required=True, help="output folder (signature.csv, signature.json, signature.png)")
    sg.set_defaults(func=cmd_signature)

    from .cli_statistics import add_commands  # fatigue, uncertainty

    add_commands(command, workers, force)

    e = command("example", "write a bundled case, study or inventory file")
    e.add_argument("name", nargs="?", help="example name (omit to list them)")
    e.add_argument("--out", default=".", help="folder to write into (default: current)")
    e.add_argument("--force", action="store_true", help="overwrite an existing file of that name")
    e.set_defaults(func=cmd_example)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    verbose = getattr(args, "verbose", False)
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    if getattr(args, "force", False) and args.command != "example":
        os.environ["RAILBRIDGE_FORCE"] = "1"  # read by the resource checks of railbridge.solve (and by workers)
    try:
        if args.command in ("run", "sweep", "study", "check", "fleet", "info", "fatigue", "uncertainty"):
            from .executors import single_threaded_blas

            single_threaded_blas()  # as in the workers: same results whichever process runs a case
        return args.func(args)
    except RailbridgeError as exc:
        print(f"railbridge: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except FloatingPointError as exc:
        print(f"railbridge: computation failed: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        sys.stderr.close()
        return EXIT_OK
    except OSError as exc:  # the environment: disk full, a file removed or locked meanwhile
        from .io.output_paths import describe_os_error

        print(f"railbridge: error: {describe_os_error(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:
        print("railbridge: error: out of memory; reduce the speeds, the record length (free_vibration) or the "
              "output points, or use a larger time step", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # a bug of ours: say so in one line (the traceback with -v)
        if verbose:
            log.exception("internal error")
        print(f"railbridge: internal error: {type(exc).__name__}: {exc} (please report it with the input; "
              "-v shows the traceback)", file=sys.stderr)
        return EXIT_FAILURE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
