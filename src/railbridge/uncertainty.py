"""Results with their uncertainty: ``railbridge uncertainty``.

The case's ``[uncertainty]`` table names the uncertain inputs (damping, mass and stiffness
factors with their distributions, irregularity realisations), the sampler and the sample
count.  The sampling design is :mod:`railbridge.sampling`'s; each sample is the case with its
inputs applied (:func:`sample_case`), swept over the case's speeds (:func:`railbridge.sweep.sweep`,
no histories kept, no section forces), and reduced to its envelope peaks over every speed and
output point (:func:`run_sample`).  The case as written is run too (the nominal result).

A peer of :mod:`railbridge.sweep` and :mod:`railbridge.fleet`: samples run in chunks on an
executor (:mod:`railbridge.executors`: this process, local processes or a Dask cluster), and
each finished sample is written at once, atomically, as its own record
(``DIR/samples/s000123.json``) with the digest of everything that decides it
(:func:`uncertainty_digest`); a rerun into the same folder reuses every record whose digest
matches and runs only the rest, so an interrupted study resumes, with the same numbers.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import CaseError
from .model.bridge import RatioDamping, RayleighDamping
from .model.case import Case
from .model.eurocode import ACCELERATION_LIMIT_BALLASTED, ACCELERATION_LIMIT_DIRECT_FASTENING
from .model.irregularity import RandomIrregularity
from .model.uncertainty import UncertaintySettings

__all__ = ["SampleDesign", "sample_design", "sample_case", "run_sample", "uncertainty_digest", "run_uncertainty",
           "UncertaintyOutcome", "summarise", "RECORD_FORMAT", "PERCENTILES", "PEAKS"]

log = logging.getLogger(__name__)

#: Bumped when a record's content changes meaning: older records are recomputed.
RECORD_FORMAT = "railbridge uncertainty record 1"
#: Percentiles of the envelope peaks reported, with their confidence intervals.
PERCENTILES = (50.0, 95.0, 98.0)
#: The envelope peaks of a sample: (record key, unit).
PEAKS = (("max_acceleration_ms2", "m/s^2"), ("max_displacement_m", "m"))
#: Acceleration limits whose probability of exceedance is reported (EN 1990 A2.4.4.2.1).
LIMITS = (ACCELERATION_LIMIT_BALLASTED, ACCELERATION_LIMIT_DIRECT_FASTENING)


@dataclass(frozen=True)
class SampleDesign:
    """The inputs of every sample.

    Attributes
    ----------
    factors : dict of str -> float64 (n,)
        Each scalar input's factor per sample.
    seeds : int64 (n,) or None
        The irregularity seed per sample (None when the irregularity is not sampled).
    """

    factors: dict
    seeds: np.ndarray | None

    @property
    def n(self) -> int:
        if self.factors:
            return len(next(iter(self.factors.values())))
        return 0 if self.seeds is None else self.seeds.size

    def values(self, i: int) -> dict:
        """Sample ``i``'s inputs: ``{name: factor}`` and ``"irregularity_seed"``."""
        out = {k: float(v[i]) for k, v in self.factors.items()}
        if self.seeds is not None:
            out["irregularity_seed"] = int(self.seeds[i])
        return out


def _settings(case: Case) -> UncertaintySettings:
    """``case.uncertainty``; CaseError when the case has no ``[uncertainty]`` table."""
    if case.uncertainty is None:
        raise CaseError("the case has no [uncertainty] table (the sampled inputs and their distributions); see the "
                        "README, Uncertainty", key="uncertainty")
    return case.uncertainty


def sample_design(case: Case) -> SampleDesign:
    """The sampling design of ``case.uncertainty``: one uniform coordinate per scalar input
    (:func:`railbridge.sampling.unit_design`), mapped through each input's inverse CDF, and
    an independent irregularity seed per sample (:func:`railbridge.sampling.sample_seed`)."""
    from .sampling import sample_seed, to_factor, unit_design

    u = _settings(case)
    scalar = [i for i in u.inputs if i.name != "irregularity"]
    design = unit_design(u.samples, len(scalar), u.sampler, u.seed)
    factors = {spec.name: to_factor(spec, design[:, j]) for j, spec in enumerate(scalar)}
    seeds = None
    if u.input("irregularity") is not None:
        seeds = np.array([sample_seed(u.seed, i) for i in range(u.samples)], dtype=np.int64)
    return SampleDesign(factors, seeds)


def sample_case(case: Case, values: dict) -> Case:
    """``case`` with one sample's inputs: damping (ratio, or both Rayleigh coefficients),
    deck mass and Young's modulus times their factors, the irregularity's seed replaced; no
    section forces (the samples' peaks are deflections and accelerations)."""
    b = case.bridge
    kw: dict[str, Any] = {}
    if "damping" in values:
        f = values["damping"]
        d = b.damping
        if isinstance(d, RatioDamping):
            kw["damping"] = dataclasses.replace(d, ratio=d.ratio * f)
        elif isinstance(d, RayleighDamping):
            kw["damping"] = RayleighDamping(d.alpha * f, d.beta * f)
        else:  # pragma: no cover - the two damping kinds of model/bridge.py
            raise TypeError(f"unknown damping {type(d).__name__}")
    if "mass" in values:
        kw["mass"] = b.mass * values["mass"]
    if "stiffness" in values:
        kw["E"] = b.E * values["stiffness"]
    bridge = dataclasses.replace(b, **kw) if kw else b
    irregularity = case.irregularity
    if "irregularity_seed" in values:
        if not isinstance(irregularity, RandomIrregularity):  # the case reader refuses this
            raise CaseError("the irregularity input needs a random irregularity (its seed is sampled)",
                            key="uncertainty")
        irregularity = dataclasses.replace(irregularity, seed=int(values["irregularity_seed"]))
    analysis = dataclasses.replace(case.analysis, internal_forces=False)
    return dataclasses.replace(case, bridge=bridge, irregularity=irregularity, analysis=analysis, design=None,
                               fatigue=None, uncertainty=None)


def run_sample(case: Case) -> dict:
    """The envelope peaks of one sampled case over its speeds and output points: the largest
    filtered acceleration and deflection, with their speed and point."""
    from .sweep import sweep

    t0 = time.perf_counter()
    res = sweep(case, keep_histories=False)
    out: dict[str, Any] = {}
    for key, _unit in PEAKS:
        best = res.envelope.peak(key)  # maxima are of absolute values already
        name = key.removeprefix("max_").removesuffix("_ms2").removesuffix("_m")
        out[key] = float(best[key])
        out[f"speed_max_{name}_kmh"] = float(best["speed_kmh"])
        out[f"point_max_{name}"] = str(best["point"])
    out["f1_hz"] = float(res.prepared.structure.frequencies[0])
    out["seconds"] = time.perf_counter() - t0
    return out


def _run_chunk(case: Case, items) -> list[tuple[int, dict]]:
    """Samples ``items`` = ``[(index, values), ...]`` in this process (one executor task);
    a sample that fails is returned with its error, the others still run."""
    from .errors import RailbridgeError

    out = []
    for i, values in items:
        try:
            rec = {"status": "done", **run_sample(sample_case(case, values))}
        except (RailbridgeError, FloatingPointError, ValueError) as exc:
            rec = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
        out.append((i, {"index": i, "inputs": values, **rec}))
    return out


def uncertainty_digest(case: Case) -> str:
    """Digest of everything that decides a sample's record: the case's
    :func:`~railbridge.io.case_digest.settings_digest` (bridge, train, track, analysis,
    outputs, library versions), the ``[uncertainty]`` table (inputs, sampler, count, seed) and
    :data:`RECORD_FORMAT`; not the confidence level (it changes the summary only)."""
    from .io.case_digest import canonical, settings_digest

    u = dataclasses.replace(_settings(case), confidence=0.5)
    data = {"case": settings_digest(case), "uncertainty": canonical(u), "format": RECORD_FORMAT}
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def _record_path(out: Path, index: int) -> Path:
    return out / "samples" / ("nominal.json" if index < 0 else f"s{index:06d}.json")


def _plain(obj):
    return json.loads(json.dumps(obj))


@dataclass(frozen=True)
class UncertaintyOutcome:
    """What :func:`run_uncertainty` did: every record (in sample order), the nominal
    record, how many were reused, and the wall time."""

    records: tuple[dict, ...]
    nominal: dict
    reused: int
    ran: int
    seconds: float

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.records if r["status"] != "done"]


def run_uncertainty(case: Case, out: str | Path, *, executor=None, on_sample: Callable | None = None,
                    chunk: int | None = None) -> UncertaintyOutcome:
    """Run (or resume) the samples of ``case.uncertainty`` into ``out``.

    Parameters
    ----------
    case : Case
        With an ``[uncertainty]`` table.
    out : path
        Output folder; ``out/samples/`` holds one record per finished sample (and
        ``nominal.json``), each written atomically when it arrives.
    executor : optional
        :mod:`railbridge.executors` executor (default: this process).
    on_sample : callable, optional
        Called with each new record.
    chunk : int, optional
        Samples per task (default: about eight tasks per worker, at most 32 samples).
    """
    from .executors import SerialExecutor
    from .io.results import read_json, write_json

    t0 = time.perf_counter()
    out = Path(out)
    executor = executor or SerialExecutor()
    digest = uncertainty_digest(case)
    design = sample_design(case)
    n = design.n
    records: dict[int, dict] = {}
    for i in range(-1, n):
        p = _record_path(out, i)
        if not p.is_file():
            continue
        try:
            rec = read_json(p)
        except (OSError, ValueError):
            continue
        values = {} if i < 0 else _plain(design.values(i))
        if rec.get("digest") == digest and rec.get("status") == "done" and rec.get("inputs") == values:
            records[i] = rec
    reused = len(records)
    todo = [(i, {} if i < 0 else design.values(i)) for i in range(-1, n) if i not in records]
    size = chunk or max(1, min(32, -(-len(todo) // (8 * max(1, executor.workers)))))
    tasks = [(case, todo[a:a + size]) for a in range(0, len(todo), size)]
    for _, result in executor.map_unordered(_run_chunk, tasks):
        if isinstance(result, BaseException):
            raise result
        for i, rec in result:
            rec = _plain({"format": RECORD_FORMAT, "digest": digest, **rec})
            if rec["status"] == "done":  # a failed sample is not written: a rerun retries it
                write_json(_record_path(out, i), rec)
            records[i] = rec
            if on_sample is not None:
                on_sample(rec)
    nominal = records.pop(-1)
    return UncertaintyOutcome(tuple(records[i] for i in range(n)), nominal, reused, len(todo), time.perf_counter() - t0)


def summarise(case: Case, records, nominal: dict | None = None) -> dict:
    """The distribution of the envelope peaks over the finished samples: mean, standard
    deviation, the :data:`PERCENTILES` with their confidence intervals
    (:func:`railbridge.sampling.percentile_interval`), the probability that the peak deck
    acceleration exceeds 3.5 and 5 m/s^2 (:func:`~railbridge.sampling.exceedance`), and the
    sensitivity of each peak to each scalar input (Spearman rank correlation; the R^2 of the
    rank regression: the share the scalar inputs explain, the rest being the irregularity
    realisations, interactions and non-monotone effects)."""
    from .sampling import exceedance, percentile_interval, rank_sensitivity

    u = _settings(case)
    done = [r for r in records if r["status"] == "done"]
    scalar = [i.name for i in u.inputs if i.name != "irregularity"]
    X = np.array([[r["inputs"][k] for k in scalar] for r in done]) if done else np.zeros((0, len(scalar)))
    summary: dict[str, Any] = {"samples": len(records), "finished": len(done), "failed": len(records) - len(done),
               "sampler": u.sampler, "seed": u.seed, "confidence": u.confidence,
               "inputs": [i.describe() for i in u.inputs], "peaks": {}}
    for key, unit in PEAKS:
        y = np.array([r[key] for r in done])
        entry: dict[str, Any] = {"unit": unit}
        if nominal is not None:
            entry["nominal"] = nominal[key]
        if y.size:
            entry.update(mean=float(y.mean()), std=float(y.std(ddof=1)) if y.size > 1 else 0.0,
                         min=float(y.min()), max=float(y.max()))
            entry["percentiles"] = []
            for q in PERCENTILES:
                est, lo, hi = percentile_interval(y, q, u.confidence)
                entry["percentiles"].append({"percentile": q, "value": est, "low": _num(lo), "high": _num(hi)})
            srcc, r2 = rank_sensitivity(X, y) if scalar else (np.zeros(0), math.nan)
            entry["sensitivity"] = {"spearman": {k: _num(v) for k, v in zip(scalar, srcc)}, "rank_r2": _num(r2)}
            if key == "max_acceleration_ms2":
                entry["exceedance"] = []
                for limit in LIMITS:
                    p, lo, hi = exceedance(y, limit, u.confidence)
                    entry["exceedance"].append({"limit": limit, "probability": p, "low": lo, "high": hi})
        summary["peaks"][key] = entry
    return summary


def _num(v):
    return None if v is None or not math.isfinite(v) else float(v)
