"""``railbridge plot``, ``compare`` and ``report``: figures and reports of output folders that
exist (nothing is computed again)."""

from __future__ import annotations

from pathlib import Path

from ..errors import CaseError
from .common import EXIT_OK, check_output_dir, check_output_file, require_results


def cmd_plot(args) -> int:
    out = Path(args.dir)
    if (out / "study.json").is_file():  # a study folder: its figures across the cases
        from ..plot.study import write_study_figures

        check_output_dir(out / "figures", "DIR")
        written = write_study_figures(out)
    else:
        from ..plot.files import write_figures

        require_results(args.dir, "DIR", histories=False)
        check_output_dir(out / "figures", "DIR")
        written = write_figures(out)
    for p in written:
        print(p)
    return EXIT_OK


def cmd_compare(args) -> int:
    from ..plot.files import write_comparison

    for d in args.dirs:
        require_results(d, "DIRS")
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


def cmd_report(args) -> int:
    from ..report.html import write_report

    if not (Path(args.dir) / "study.json").is_file():
        raise CaseError(f"{args.dir} holds no study.json: give the output folder of `railbridge study`", key="DIR")
    check_output_file(Path(args.dir) / "report.html", "DIR")
    print(write_report(args.dir))
    return EXIT_OK
