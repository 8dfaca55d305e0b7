"""``railbridge fleet``: the design checks of every bridge of an inventory (CSV), resuming a
previous run into ``--out``."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import CaseError
from .common import EXIT_FAILURE, EXIT_OK, check_output_dir, progress


def _fleet_trains(text: str | None) -> tuple[str, ...]:
    """``--trains``: names checked against the library (HSLM, library trains, existing train
    files, made absolute so that workers find them)."""
    from ..checks.design import design_trains
    from ..fleet import DEFAULT_TRAINS
    from ..model.design import DesignSettings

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
    from ..executors import check_scheduler_address, default_workers, make_executor
    from ..io.inventory_file import read_inventory

    check_output_dir(args.out)
    if args.scheduler:
        check_scheduler_address(args.scheduler)  # its form, before anything is read
    trains = _fleet_trains(args.trains)
    inventory = read_inventory(args.inventory)
    for e in inventory.rejected:
        print(f"railbridge: rejected {e}", file=sys.stderr)
    if not inventory.bridges:
        raise CaseError(f"no valid bridge row ({len(inventory.rejected)} rejected, above)", source=args.inventory)
    from ..fleet import NO_DYNAMIC, FleetSettings, bridge_summary, counts, plan_fleet, run_fleet

    _check_speed_options(args, inventory)
    plan = plan_fleet(inventory, args.out, FleetSettings(trains, args.step_kmh, args.refine_kmh, screen=args.screen))
    print(f"{inventory.source}: {len(inventory.bridges)} bridge(s), {len(inventory.rejected)} row(s) rejected; trains "
          f"{', '.join(Path(t).name for t in trains)}, 40 m/s to 1.2 x the line speed every {args.step_kmh:g} km/h, "
          f"peaks refined to {args.refine_kmh:g} km/h"
          + ("; screening: verdicts only, each bridge stopped at its first failing train" if args.screen else ""))
    if plan.reused or plan.discarded:
        print(f"  resuming: {len(plan.reused)} bridge(s) finished before in {args.out}, {len(plan.todo)} to check"
              + (f" ({plan.discarded} computed with other settings)" if plan.discarded else ""))
    workers = args.workers or default_workers()
    executor = make_executor(None if args.scheduler else max(1, min(workers, len(plan.todo))), args.scheduler)
    if executor.workers > 1:
        print(f"  on {executor.workers} {'Dask workers' if executor.name == 'dask' else 'local processes'}")
    bar = progress(len(plan.todo), "bridges", unit="bridge")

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
    from ..report.fleet_html import write_fleet_report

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


def _check_speed_options(args, inventory) -> None:
    """``--step-kmh`` and ``--refine-kmh`` bounded before any bridge runs: at most
    :data:`~railbridge.model.limits.MAX_SPEEDS` speeds per train on the fastest line (more with
    --force), a refinement no finer than :data:`~railbridge.model.limits.MIN_REFINE_KMH`."""
    from ..model.design import START_SPEED_KMH
    from ..model.limits import FORCE_ENV, MAX_SPEEDS, MIN_REFINE_KMH, force_requested, speed_count

    if args.refine_kmh < MIN_REFINE_KMH:
        raise CaseError(f"expected at least {MIN_REFINE_KMH:g} km/h (a finer refinement changes no result), got "
                        f"{args.refine_kmh:g}", key="--refine-kmh")
    fastest = max(b.line_speed_kmh for b in inventory.bridges)
    n = speed_count(START_SPEED_KMH, 1.2 * fastest, args.step_kmh)
    if n > MAX_SPEEDS and not force_requested(None):
        raise CaseError(f"{args.step_kmh:g} km/h gives {n} speeds per train up to 1.2 x {fastest:g} km/h (the fastest "
                        f"line), more than {MAX_SPEEDS}: is it in km/h (typically 5)? For a deliberate big run use "
                        f"--force (or set {FORCE_ENV}=1)", key="--step-kmh")
