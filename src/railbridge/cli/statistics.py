"""``railbridge fatigue`` and ``railbridge uncertainty`` (light: the computing modules load
inside the commands).  Each command parses, calls the library and prints; nothing of mechanics here."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..errors import CaseError, UnstableStepError
from ..io.output_paths import check_output_dir

__all__ = ["cmd_fatigue", "cmd_uncertainty", "add_commands"]

from .common import EXIT_FAILURE, EXIT_OK


def _located(exc: CaseError, source: str) -> CaseError:
    return exc if exc.source is not None else CaseError(exc.detail, key=exc.key, source=source)


def _executor(workers, scheduler, default: int):
    from ..executors import check_scheduler_address, make_executor

    if scheduler:
        check_scheduler_address(scheduler)
    return make_executor(workers or (None if scheduler else default), scheduler)


def cmd_fatigue(args) -> int:
    """Fatigue of the case's details from the passages of its traffic mix."""
    from ..fatigue_run import fatigue_assessment, fatigue_scope
    from ..io.case_file import load_case

    check_output_dir(args.out)
    case = load_case(args.case)
    try:
        fatigue_scope(case)
    except CaseError as exc:
        raise _located(exc, args.case) from None
    s = case.fatigue
    print(f"{case.title}: fatigue of {len(s.details)} detail(s) under {len(s.traffic)} train(s) over "
          f"{s.design_life_years:g} years ({s.days_per_year:g} days a year), gamma_Ff = {s.gamma_Ff:g}")
    for d in s.details:
        print(f"  {d.name}: x = {d.x:g} m, {d.effect}, {d.stress_per_unit:.4g} Pa per unit, {d.curve.describe()}, "
              f"gamma_Mf = {d.gamma_Mf:g}")
    print("  assumed: Palmgren-Miner linear damage; rainflow cycles of each whole passage (ASTM E1049-85, half "
          "cycles of the residue counted); each train at one speed; no other stress (permanent, temperature) "
          "enters the ranges")
    executor = _executor(args.workers, args.scheduler, 1)

    def on_train(rows):
        r = rows[0]
        print(f"  {r['train']} at {r['speed_kmh']:g} km/h, {r['per_day']:g} a day: "
              + "; ".join(f"{x['detail']} D/passage {x['damage_per_passage']:.3g} (static {x['damage_per_passage_static']:.3g},"
                          f" max range {x['max_range_MPa']:.3g} MPa, x{x['range_ratio']:.3g} static)" for x in rows),
              flush=True)

    try:
        result = fatigue_assessment(case, executor=executor, on_train=on_train)
    except UnstableStepError as exc:
        raise CaseError(str(exc), key="analysis.dt", source=args.case) from None
    except CaseError as exc:
        raise _located(exc, args.case) from None
    except KeyboardInterrupt:
        print("interrupted: nothing written", file=sys.stderr)
        return 130
    finally:
        executor.close()
    from ..io.fatigue_files import write_fatigue_files

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = write_fatigue_files(out, result, case_file=args.case)
    if not args.no_plots:
        from ..plot.fatigue import write_fatigue_figure

        written.append(write_fatigue_figure(out / "figures" / "fatigue_damage.png", result))
    for t, c in zip(result.totals(), result.checks):
        print(f"  {c.clause}: {t['detail']}: D = {c.value:.4g} over {s.design_life_years:g} years "
              f"(EN 1991-2 D.1 method {t['life_damage_EN']:.4g}, static passages {t['life_damage_static']:.4g}), "
              f"Delta sigma_E,2 = {t['equivalent_range_MPa']:.4g} MPa: {c.status.upper()}")
    print(f"  {'PASS' if result.passed else 'FAIL'}: results in {', '.join(str(p) for p in written)}")
    return EXIT_OK if result.passed else EXIT_FAILURE


def cmd_uncertainty(args) -> int:
    """The distribution of the case's envelope peaks under its sampled inputs."""
    from ..io.case_file import load_case

    check_output_dir(args.out)
    case = load_case(args.case)
    if case.uncertainty is None:
        raise CaseError("the case has no [uncertainty] table (the sampled inputs and their distributions); see the "
                        "README, Uncertainty", key="uncertainty", source=args.case)
    from ..solvers import SOLVERS

    if not SOLVERS[case.analysis.resolved_solver].histories:  # peak estimates: nothing to sample a history of
        raise CaseError(f"solver = {case.analysis.resolved_solver!r} runs through `railbridge sweep` only; use "
                        "\"modal\" or \"fe\" for an uncertainty study", key="analysis.solver", source=args.case)
    if args.samples is not None:
        import dataclasses

        case = dataclasses.replace(case, uncertainty=dataclasses.replace(case.uncertainty, samples=args.samples))
    from .common import prepare_case as _prepare  # the nominal case's guards, located in the file, before any output

    _prepare(case, args.case)
    from ..uncertainty import run_uncertainty, summarise

    u = case.uncertainty
    print(f"{case.title}: {u.samples} samples ({u.sampler}, seed {u.seed}) of {len(case.analysis.speeds_kmh)} "
          f"speed(s), solver {case.analysis.resolved_solver}")
    for i in u.inputs:
        print(f"  {i.describe()}")
    executor = _executor(args.workers, args.scheduler, 0)
    if executor.workers > 1:
        print(f"  on {executor.workers} {'Dask workers' if executor.name == 'dask' else 'local processes'}")
    from tqdm import tqdm

    bar = tqdm(total=u.samples + 1, desc="samples", unit="sample", disable=not sys.stderr.isatty(), leave=False)
    t0 = time.perf_counter()
    try:
        outcome = run_uncertainty(case, args.out, executor=executor, on_sample=lambda r: bar.update(1))
    except KeyboardInterrupt:
        bar.close()
        print(f"interrupted: the finished samples are kept in {args.out}/samples; run the same command to resume",
              file=sys.stderr)
        return 130
    finally:
        executor.close()
    bar.close()
    if outcome.reused:
        print(f"  resumed: {outcome.reused} record(s) of {u.samples + 1} reused from {args.out}, {outcome.ran} run")
    summary = summarise(case, outcome.records, outcome.nominal)
    summary["seconds"] = time.perf_counter() - t0
    from ..io.uncertainty_files import write_uncertainty_files

    written = write_uncertainty_files(args.out, case, outcome, summary, case_file=args.case)
    if not args.no_plots and summary["finished"] >= 2:
        from ..plot.uncertainty import uncertainty_figures

        y = [r["max_acceleration_ms2"] for r in outcome.records if r["status"] == "done"]
        written += uncertainty_figures(args.out, y, summary, u.confidence)
    for key, entry in summary["peaks"].items():
        unit = entry["unit"]
        scale, shown = (1e3, "mm") if unit == "m" else (1.0, "m/s²")
        if "percentiles" not in entry:
            continue
        ps = ", ".join(f"P{p['percentile']:g} {scale * p['value']:.4g} [{_ci(p['low'], scale)}, {_ci(p['high'], scale)}]"
                       for p in entry["percentiles"])
        print(f"  {key}: nominal {scale * entry['nominal']:.4g} {shown}; mean {scale * entry['mean']:.4g}, {ps} {shown}")
        for e in entry.get("exceedance", []):
            print(f"    P(peak > {e['limit']:g} m/s²) = {e['probability']:.4g} [{e['low']:.3g}, {e['high']:.3g}]")
        sens = ", ".join(f"{k} {v:+.2f}" if v is not None else f"{k} –" for k, v in entry["sensitivity"]["spearman"].items())
        if sens:
            r2 = entry["sensitivity"]["rank_r2"]
            print(f"    rank correlation: {sens}" + (f"; explained by these: R² = {r2:.2f}" if r2 is not None else ""))
    print(f"results in {args.out} ({summary['seconds']:.1f} s)")
    if outcome.failed:
        print(f"railbridge: {len(outcome.failed)} sample(s) failed (not written: a rerun retries them): "
              f"{outcome.failed[0]['error']}", file=sys.stderr)
        return EXIT_FAILURE
    return EXIT_OK


def _ci(v, scale) -> str:
    return "–" if v is None else f"{scale * v:.4g}"


def add_commands(command, workers, force) -> None:
    """The parsers of both commands (``command(name, help, *parents)`` makes a sub-parser)."""
    f = command("fatigue", "fatigue of the details of a case's [fatigue] table from the passages of its traffic mix",
                force)
    f.add_argument("case", help="case file (TOML) with a [fatigue] table")
    f.add_argument("--out", required=True, help="output folder (fatigue.csv, fatigue.json, figures)")
    f.add_argument("--no-plots", action="store_true", help="skip the figure")
    f.add_argument("--workers", type=workers, help="local worker processes for the trains (default 1)")
    f.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port)")
    f.set_defaults(func=cmd_fatigue)
    u = command("uncertainty", "distribution of the envelope peaks under the sampled inputs of a case's "
                "[uncertainty] table; resumes a previous run into --out", force)
    u.add_argument("case", help="case file (TOML) with an [uncertainty] table")
    u.add_argument("--out", required=True, help="output folder (samples finished in it are not run again)")
    u.add_argument("--samples", type=workers, help="override uncertainty.samples")
    u.add_argument("--no-plots", action="store_true", help="skip the figures")
    u.add_argument("--workers", type=workers, help="local worker processes (default: all cores; 1: this process)")
    u.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port)")
    u.set_defaults(func=cmd_uncertainty)
