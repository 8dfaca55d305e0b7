"""``railbridge check``: the EN 1990 A2 / EN 1991-2 dynamic design checks of a case with a
``[design]`` table (check.json, check.html)."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from ..errors import CaseError, UnstableStepError
from .common import EXIT_FAILURE, EXIT_OK, check_output_dir, force_text


def cmd_check(args) -> int:
    from ..checks.design import design_check
    from ..executors import make_executor
    from ..io.results import write_json
    from ..io.case_file import load_case
    from ..report.check_html import speeds_to_half, write_check_report

    if args.out is not None:  # "" too: an empty name is refused, not taken for no --out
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
    from ..io.study_file import file_sha256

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
        return f"{1e3 * v:.2f} mm" if unit == "m" else force_text(v, unit)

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
