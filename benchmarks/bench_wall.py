"""Benchmark: a sweep's wall time against its compute, and the whole command (issue 24).

    python benchmarks/bench_wall.py [--repeat N] [--opensees] [--rows fe33,modal321,modal321-nf]

The three runs of the issue's table, each the command a user types -- ``railbridge sweep CASE
--out DIR`` with its figures, into a fresh folder, in a fresh process -- on the reference viaduct
(the bundled example forced to 40 deck elements), ICE2 as moving loads, dt = 1 ms:

* ``fe33``: time integration (Newmark), 140-300 km/h every 5 km/h (33 speeds);
* ``modal321``: the modal solver, 140-300 km/h every 0.5 km/h (321 speeds), internal forces on;
* ``modal321-nf``: the same with ``internal_forces = false``.

Per run: *compute* and *sweep stage* from the run's ``summary.json`` (``timing.compute_seconds``:
the method's numerical work -- integration, filtering, section forces; ``timing.wall_seconds``:
from the set-up to the last result file written, imports and figures excluded) and the *whole
process* (the command's wall time, start-up and figures included); the median of N runs, and
the ratios stage / compute and whole / compute.  ``--opensees``: the same model in OpenSeesPy
(``bench_sweep.opensees_run``: 40 elasticBeamColumn elements, Newmark, BandSPD, the identical
nodal loads as Path series, one ``analyze`` call per passage) at 180, 260 and 300 km/h, its
``analyze`` time per passage against the modal sweep's stage and whole process per speed.

Nothing is asserted; run it on an idle machine (or read the ratios, which move less).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path

ROWS = {
    "fe33": ("FE, 33 speeds", 'integrator = "newmark"', "{ start = 140, stop = 300, step = 5 }"),
    "modal321": ("modal, 321 speeds, internal forces on", 'solver = "modal"', "{ start = 140, stop = 300, step = 0.5 }"),
    "modal321-nf": ("modal, 321 speeds, internal forces off", 'solver = "modal"\ninternal_forces = false',
                    "{ start = 140, stop = 300, step = 0.5 }"),
}


def case_text(row: str) -> str:
    text = (resources.files("railbridge") / "examples" / "reference-viaduct.toml").read_text(encoding="utf-8")
    _, solver, speeds = ROWS[row]
    text = text.replace("spans = [23.5]          # m", "spans = [23.5]          # m\nelement_length = 0.5875  # 40 elements")
    text = text.replace('integrator = "newmark"  # average acceleration (beta = 1/4, gamma = 1/2)', solver)
    text = text.replace("speeds_kmh = { start = 140, stop = 300, step = 5 }", f"speeds_kmh = {speeds}")
    assert "element_length" in text and solver.splitlines()[0] in text and speeds in text
    return text


def run(case: Path, out: Path) -> dict:
    shutil.rmtree(out, ignore_errors=True)
    exe = Path(sys.executable).with_name("railbridge")
    t0 = time.perf_counter()
    r = subprocess.run([str(exe), "sweep", str(case), "--out", str(out)], capture_output=True, text=True)
    whole = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"railbridge sweep {case} failed:\n{r.stderr}")
    timing = json.loads((out / "summary.json").read_text())["timing"]
    return {"compute": timing["compute_seconds"], "stage": timing["wall_seconds"], "whole": whole,
            "figures": len(list((out / "figures").glob("*.png")))}


def opensees(speeds, repeat: int):
    sys.path.insert(0, str(Path(__file__).parent))
    import bench_sweep
    from railbridge.solve import prepare

    try:
        import openseespy.opensees as ops
    except Exception as exc:  # ImportError, or openseespy's RuntimeError (libblas missing)
        print(f"OpenSeesPy: skipped ({exc}); pip install openseespy (Linux: also the system libblas3)")
        return None
    case = bench_sweep.benchmark_case()
    structure = prepare(case).structure
    per = []
    for v in speeds:
        best = min(bench_sweep.opensees_run(ops, case, structure, v)[1] for _ in range(repeat))
        per.append(best)
        print(f"  OpenSeesPy {v:g} km/h: analyze {best:.3f} s")
    return statistics.mean(per)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per row, the median reported (default 5)")
    ap.add_argument("--rows", default=",".join(ROWS), help=f"comma-separated rows (default {','.join(ROWS)})")
    ap.add_argument("--opensees", action="store_true", help="also time OpenSeesPy per passage")
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="bench_wall_"))
    results = {}
    try:
        for row in [r for r in args.rows.split(",") if r]:
            case = tmp / f"{row}.toml"
            case.write_text(case_text(row), encoding="utf-8")
            run(case, tmp / "warm")  # loads numba's cache (or compiles) and the filter design
            got = [run(case, tmp / row) for _ in range(max(1, args.repeat))]
            med = {k: statistics.median(g[k] for g in got) for k in ("compute", "stage", "whole")}
            results[row] = med
            print(f"{ROWS[row][0]}: compute {med['compute']:.3f} s, sweep stage {med['stage']:.3f} s, whole process "
                  f"{med['whole']:.3f} s ({got[0]['figures']} figures); stage / compute {med['stage'] / med['compute']:.2f}"
                  f" (goal <= 2), whole / compute {med['whole'] / med['compute']:.1f}; runs: "
                  + ", ".join(f"{g['whole']:.2f}" for g in got))
        if "fe33" in results:
            w = results["fe33"]["whole"]
            print(f"whole-process 33-speed FE sweep with figures: {w:.2f} s (goal <= 2.5 s on an idle 2-core machine)")
        if args.opensees and "modal321" in results:
            os_per = opensees((180.0, 260.0, 300.0), 3)
            if os_per is not None:
                m = results["modal321"]
                for what in ("stage", "whole"):
                    per = m[what] / 321
                    print(f"modal 321-speed sweep, {what} per speed {1e3 * per:.2f} ms: OpenSeesPy analyze per passage "
                          f"{os_per:.3f} s -> ratio {os_per / per:.0f} (goal >= 300)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
