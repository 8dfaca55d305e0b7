"""The parser of every command and :func:`main`, the console script's entry point: options,
dispatch to the command modules, and the exit code of every kind of failure."""

from __future__ import annotations

import argparse
import logging
import math
import os
import signal
import sys

from .. import __version__
from ..errors import RailbridgeError
from . import check, figures, fleet, info, run, statistics, study, trains
from .common import EXIT_BAD_INPUT, EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK

log = logging.getLogger("railbridge")


def number(kind: str):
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
    workers = number("count")
    speed = number("speed")

    p = argparse.ArgumentParser(prog="railbridge", description="Dynamic analysis of railway bridges under high-speed "
                                "trains.", parents=[common])
    p.add_argument("--version", action="version", version=f"railbridge {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name, help, *parents):
        return sub.add_parser(name, help=help, description=help, parents=[common, *parents])

    # which histories histories.nc keeps (overrides [analysis] histories)
    keep = argparse.ArgumentParser(add_help=False)
    keep.add_argument("--histories", choices=("governing", "all", "none"),
                      help="time histories kept in histories.nc: of the governing speeds and the figures' (the "
                      "default, or [analysis] histories), of every speed, or none")

    r = command("run", "one passage at one speed", force, keep)
    r.add_argument("case", help="case file (TOML)")
    r.add_argument("--speed-kmh", type=speed, required=True, help="train speed [km/h]")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    r.set_defaults(func=run.cmd_run)

    s = command("sweep", "passages over a range of speeds, with envelopes; resumes a previous run into --out", force,
                keep)
    s.add_argument("case", help="case file (TOML)")
    s.add_argument("--out", required=True, help="output folder")
    s.add_argument("--speeds-kmh", help="override the case's speeds: START:STOP:STEP (inclusive) or one speed")
    s.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    s.add_argument("--workers", type=workers, help="local worker processes (default: all cores when the sweep is "
                   "estimated to take over 5 s, else 1)")
    s.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port)")
    s.set_defaults(func=run.cmd_sweep)

    st = command("study", "all cases of a study file (axes of varied settings), resuming a previous run", force)
    st.add_argument("study", help="study file (TOML)")
    st.add_argument("--out", required=True, help="output folder (finished cases in it are not run again)")
    st.add_argument("--no-plots", action="store_true", help="skip the study figures")
    st.add_argument("--workers", type=workers, help="local worker processes (default: all cores; 1: this process)")
    st.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port) to run the cases on")
    st.set_defaults(func=study.cmd_study)

    ck = command("check", "EN 1990 A2 / EN 1991-2 dynamic design checks of a case with a [design] table", force)
    ck.add_argument("case", help="case file (TOML) with a [design] table")
    ck.add_argument("--out", help="folder for check.json and check.html")
    ck.add_argument("--line-speed-kmh", type=speed, help="override design.line_speed_kmh")
    ck.add_argument("--workers", type=workers, help="local worker processes for the trains (default 1: a check "
                    "takes seconds, less than starting workers gains)")
    ck.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:port) to run the trains on")
    ck.set_defaults(func=check.cmd_check)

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
    fl.add_argument("--screen", action="store_true", help="verdicts only: the trains run the likeliest to fail first, "
                    "each stopped at its first passage above the acceleration limit, until one fails the bridge "
                    "(the full check's verdicts; failing trains' accelerations are lower bounds; no dynamic factors)")
    fl.set_defaults(func=fleet.cmd_fleet)

    rp = command("report", "HTML report of a study's output folder")
    rp.add_argument("dir", help="output folder of `railbridge study`")
    rp.set_defaults(func=figures.cmd_report)

    pl = command("plot", "(re)draw the figures of an output folder (run, sweep or study)")
    pl.add_argument("dir", help="output folder of run, sweep or study")
    pl.set_defaults(func=figures.cmd_plot)

    c = command("compare", "spectra and envelopes of several output folders on one figure")
    c.add_argument("dirs", nargs="+", help="output folders of run/sweep (e.g. without and with track)")
    c.add_argument("--out", required=True, help="PNG file to write")
    c.add_argument("--speed-kmh", type=speed, help="speed of the spectra (default: lowest common speed)")
    c.add_argument("--point", help="output point (default: the first)")
    c.add_argument("--band-hz", type=number("frequency"), nargs=2, default=(10.0, 30.0), metavar=("LO", "HI"),
                   help="band whose RMS content is reported (default 10 30)")
    c.set_defaults(func=figures.cmd_compare)

    i = command("info", "model summary: mesh, frequencies, damping, LM71 deflection")
    i.add_argument("case", help="case file (TOML)")
    i.set_defaults(func=info.cmd_info)

    t = command("trains", "list the train library, or show one train")
    t.add_argument("name", nargs="?", help="library name (e.g. ICE2) or a train file (.toml)")
    t.set_defaults(func=trains.cmd_trains)

    sg = command("signature", "EN 1991-2 Annex E: train signatures against the HSLM-A envelope, and whether HSLM "
                 "covers each train")
    sg.add_argument("trains", nargs="+", metavar="TRAIN", help="library name (e.g. ICE2) or a train file (.toml)")
    sg.add_argument("--damping", type=float, default=0.01, help="damping ratio of the signatures, a fraction "
                    "(default 0.01 = 1 %%)")
    sg.add_argument("--out", required=True, help="output folder (signature.csv, signature.json, signature.png)")
    sg.set_defaults(func=trains.cmd_signature)

    statistics.add_commands(command, workers, force)  # fatigue, uncertainty

    e = command("example", "write a bundled case, study or inventory file")
    e.add_argument("name", nargs="?", help="example name (omit to list them)")
    e.add_argument("--out", default=".", help="folder to write into (default: current)")
    e.add_argument("--force", action="store_true", help="overwrite an existing file of that name")
    e.set_defaults(func=trains.cmd_example)
    return p


def main(argv=None) -> int:
    """The command line ``argv`` (default: this process's own, ``sys.argv[1:]``); returns the
    exit code."""
    try:
        rc = _main(argv)
    except KeyboardInterrupt:  # a Ctrl-C between a command's own handling and here
        print("railbridge: interrupted", file=sys.stderr)
        rc = EXIT_INTERRUPTED
    if rc == EXIT_INTERRUPTED and argv is None:
        # this process ends now: a further Ctrl-C (users press it twice) must not turn the
        # orderly exit into a KeyboardInterrupt of the interpreter's shutdown
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return rc


def _main(argv) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    verbose = getattr(args, "verbose", False)
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    if getattr(args, "force", False) and args.command != "example":
        os.environ["RAILBRIDGE_FORCE"] = "1"  # read by the resource checks of railbridge.solve (and by workers)
    try:
        if args.command in ("run", "sweep", "study", "check", "fleet", "info", "fatigue", "uncertainty"):
            from ..executors import single_threaded_blas

            single_threaded_blas()  # as in the workers: same results whichever process runs a case
        return args.func(args)
    except RailbridgeError as exc:
        print(f"railbridge: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except FloatingPointError as exc:
        print(f"railbridge: computation failed: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:  # Ctrl-C outside a command's own handling (set-up, a second Ctrl-C)
        print("railbridge: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        sys.stderr.close()
        return EXIT_OK
    except OSError as exc:  # the environment: disk full, a file removed or locked meanwhile
        from ..io.output_paths import describe_os_error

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
