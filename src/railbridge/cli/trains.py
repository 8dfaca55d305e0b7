"""``railbridge trains``, ``signature`` and ``example``: the train library, EN 1991-2 Annex E
train signatures, and the bundled case, study and inventory files."""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from ..errors import CaseError
from .common import EXIT_OK, check_output_dir


def _examples() -> dict[str, resources.abc.Traversable]:
    root = resources.files("railbridge") / "examples"
    # case and study files (TOML), and inventories (CSV, `railbridge fleet`)
    return {p.name.rpartition(".")[0]: p for p in root.iterdir() if p.name.endswith((".toml", ".csv"))}


def cmd_trains(args) -> int:
    from .. import library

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
    from .. import library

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

    from ..checks.annex_e import (ASSUMPTIONS, COVERED, SOURCE_E1, SOURCE_E1_TRANSCRIPTION, assess_train,
                                 hslm_envelope, signature_wavelengths)
    from ..io.results import write_json
    from ..io.signature_files import write_signature_csv
    from ..single_mode import der_signature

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
    from ..plot.signature import write_signature_png

    write_signature_png(out / "signature.png", lam, sigs, envelope, zeta=zeta,
                        verdicts={r["train"]: r["verdict"] for r in results})
    print(f"  results in {out / 'signature.csv'}, {out / 'signature.json'} and {out / 'signature.png'}")
    return EXIT_OK


def cmd_example(args) -> int:
    ex = _examples()
    if args.name is None:
        for name in sorted(ex):
            print(name)
        return EXIT_OK
    if args.name not in ex:
        raise CaseError(f"unknown example {args.name!r}; available: {', '.join(sorted(ex))}")
    from ..io.results import write_text_atomic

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
