"""A digest of the settings that determine a speed's result, to judge earlier results.

A resumed sweep (:class:`railbridge.io.sweep_files.SweepWriter`) reuses the speeds an
earlier sweep finished in the same folder only when this digest is the same.  It is taken
over the *parsed* case, not the case file's text, so that what a file merely refers to (a
train file, an irregularity file, a library train) counts with its contents, while comments
and key order do not.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import math

import numpy as np

from .. import __version__

__all__ = ["canonical", "settings_digest", "OMIT_DEFAULT"]

#: Metadata key of a dataclass field that :func:`canonical` leaves out while it has its
#: default (a field added to a model later, e.g. a bridge's deck joints): the cases that do
#: not use it keep their digest, so earlier sweeps of them are still reused.
OMIT_DEFAULT = "digest_omits_default"


def canonical(obj):
    """``obj`` as plain JSON-ready data that is equal exactly when ``obj`` is.

    Dataclasses become ``{"__type__": qualified class name, field: value, ...}`` (the class
    name tells e.g. two irregularity kinds with the same fields apart); floats are written
    with :meth:`float.hex` (exact, and NaN/inf safe); arrays by dtype, shape and values.

    Raises
    ------
    TypeError
        For a type it does not know: better no digest than one that ignores a setting.
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"__type__": f"{type(obj).__module__}.{type(obj).__qualname__}"}
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            if f.metadata.get(OMIT_DEFAULT) and v == f.default:
                continue  # a field added later, at its default: the digest of the case as it was
            out[f.name] = canonical(v)
        return out
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, enum.Enum):
        return {"__enum__": f"{type(obj).__qualname__}.{obj.name}"}
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj).hex() if math.isfinite(obj) else repr(float(obj))
    if isinstance(obj, np.ndarray):
        return {"__array__": obj.dtype.str, "shape": list(obj.shape), "values": [canonical(v) for v in obj.ravel().tolist()]}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    raise TypeError(f"no canonical form for {type(obj).__name__}")


def settings_digest(case) -> str:
    """Hex digest of everything that can change the result of one speed of ``case``.

    That is the parsed case -- bridge, track, train and its vehicles, train model,
    irregularity, analysis (integrator and its parameters, dt, free vibration, cut-off) and
    output points -- and the versions of railbridge and of the numerical libraries whose
    code computes the numbers (a new numba or numpy may change the last bits).  Left out:
    the speeds (a resumed sweep may run other speeds; those in common are reused), which
    histories are kept (``[analysis] histories``: every row is computed from the full
    history whatever is kept), the title,
    the ``[design]`` table (read by ``railbridge check`` only), the ``[report]`` title
    block and the ``[fatigue]`` and ``[uncertainty]`` tables (read by ``railbridge fatigue``
    and ``railbridge uncertainty``), none of which changes a number of a sweep.
    """
    import numba
    import scipy

    data = canonical(case)
    data["analysis"].pop("speeds_kmh")
    data["analysis"].pop("histories")  # what is written, not what is computed
    for key in ("title", "design", "report", "fatigue", "uncertainty"):
        data.pop(key, None)
    versions = {"railbridge": __version__, "numpy": np.__version__, "scipy": scipy.__version__,
                "numba": numba.__version__}
    text = json.dumps({"case": data, "versions": versions}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
