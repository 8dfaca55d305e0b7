"""Envelopes: the maxima of each run, one row per speed and output point."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

__all__ = ["ENVELOPE_COLUMNS", "VEHICLE_COLUMNS", "FORCE_COLUMNS", "TORSION_COLUMNS", "Envelope", "run_maxima",
           "envelope_of", "dynamic_factor", "envelope_row", "force_maxima", "torsion_maxima", "GOVERNING_COLUMNS",
           "GoverningSpeeds", "history_speeds"]

#: Column order of ``envelope.csv``; units are in the names.
ENVELOPE_COLUMNS = (
    "speed_kmh",
    "point",
    "x_m",
    "max_displacement_m",
    "t_max_displacement_s",
    "max_acceleration_ms2",
    "t_max_acceleration_s",
    "max_acceleration_raw_ms2",
    "cutoff_hz",
)
#: Further columns of runs with vehicles (the same value on every point's row: they belong to
#: the train, see :class:`~railbridge.interaction.response.VehicleResponse`); a run has the
#: sprung-mass acceleration (per-axle model) or the car-body acceleration (multibody).
VEHICLE_COLUMNS = (
    "min_contact_force_n",
    "max_unloading_ratio",
    "max_sprung_acceleration_ms2",
    "max_body_acceleration_ms2",
    "kink_flights",
    "kink_flight_time_s",
    "kink_landing_impulse_ns",
)

#: Further columns of runs with internal forces (:mod:`railbridge.fe.section_forces`):
#: at the output point, the largest sagging and hogging moment, the largest |shear|, and their
#: dynamic factors against the static passage of the same train (max |dynamic| / max |static|).
FORCE_COLUMNS = (
    "max_moment_Nm",
    "min_moment_Nm",
    "max_shear_N",
    "dynamic_factor_moment",
    "dynamic_factor_shear",
)
#: Further columns of runs on a deck with torsion (:mod:`railbridge.fe.torsion`): at the output
#: point the largest and smallest torsional moment, and the largest deck twist over 3 m of the
#: whole deck (the same value on every point's row: EN 1990 A2.4.4.2.2, gauge 1.435 m).
TORSION_COLUMNS = (
    "max_torque_Nm",
    "min_torque_Nm",
    "max_twist_m",
)
#: A static effect below this share of the deck's largest of its kind counts as nil (the
#: moment at a simple support): its dynamic factor is reported as 0, not as a quotient of
#: rounding errors.
NIL_STATIC = 1e-6


def dynamic_factor(dynamic: float, static: float, scale: float) -> float:
    """``|dynamic| / |static|``, or 0 where ``|static| <= NIL_STATIC * scale``."""
    return float(abs(dynamic) / abs(static)) if abs(static) > NIL_STATIC * abs(scale) else 0.0


def envelope_row(speed_kmh: float, point: str, x_m: float, max_displacement_m: float, t_max_displacement_s: float,
                 max_acceleration_ms2: float, t_max_acceleration_s: float, max_acceleration_raw_ms2: float,
                 cutoff_hz: float, **extra) -> dict:
    """One row of ``envelope.csv`` (one speed [km/h] and output point): the
    :data:`ENVELOPE_COLUMNS` in their order, then ``extra`` (:data:`FORCE_COLUMNS`,
    :data:`VEHICLE_COLUMNS`).  Every method's rows are made here (times NaN where a method
    computes no history)."""
    return {
        "speed_kmh": speed_kmh,
        "point": point,
        "x_m": x_m,
        "max_displacement_m": max_displacement_m,
        "t_max_displacement_s": t_max_displacement_s,
        "max_acceleration_ms2": max_acceleration_ms2,
        "t_max_acceleration_s": t_max_acceleration_s,
        "max_acceleration_raw_ms2": max_acceleration_raw_ms2,
        "cutoff_hz": cutoff_hz,
        **extra,
    }


def force_maxima(f) -> list[dict]:
    """Per output point: :data:`FORCE_COLUMNS` of one run's :class:`InternalForces`."""
    n = f.moment.shape[1]
    smax, smin = f.static_max, f.static_min
    stat = np.maximum(np.abs(smax), np.abs(smin))  # (2, n_points + n_grid)
    scale = stat.max(axis=1)
    out = []
    for j in range(n):
        m_hi, m_lo = float(f.moment[:, j].max()), float(f.moment[:, j].min())
        v_abs = float(np.abs(f.shear[:, j]).max())
        out.append({
            "max_moment_Nm": m_hi,
            "min_moment_Nm": m_lo,
            "max_shear_N": v_abs,
            "dynamic_factor_moment": dynamic_factor(max(abs(m_hi), abs(m_lo)), stat[0, j], scale[0]),
            "dynamic_factor_shear": dynamic_factor(v_abs, stat[1, j], scale[1]),
        })
    return out


def torsion_maxima(t, n: int | None = None) -> list[dict]:
    """Per output point (the first ``n``): :data:`TORSION_COLUMNS` of one run's
    :class:`~railbridge.fe.torsion.TorsionResult` (NaN torques off the deck)."""
    k = t.torque.shape[1] if n is None else n
    out = []
    for j in range(k):
        col = t.torque[:, j]
        off = not np.all(np.isfinite(col))
        out.append({"max_torque_Nm": float("nan") if off else float(col.max()),
                    "min_torque_Nm": float("nan") if off else float(col.min()),
                    "max_twist_m": float(t.max_twist)})
    return out


def run_maxima(run) -> list[dict]:
    """Rows of maxima of absolute values for one :class:`~railbridge.solve.RunResult`.

    ``max_acceleration_ms2`` is of the acceleration filtered to the cut-off (the value the
    EN 1990 A2 check uses); ``max_acceleration_raw_ms2`` of the unfiltered one.  Runs with
    vehicles add :data:`VEHICLE_COLUMNS`.
    """
    rows = []
    vehicle = {}
    if run.vehicles is not None:
        vehicle = {
            "min_contact_force_n": run.vehicles.min_contact_force,
            "max_unloading_ratio": run.vehicles.max_unloading_ratio,
            # per-axle sprung masses, or multibody car bodies (b_v, EN 1990 A2.4.4.3): the column
            # of the model that ran
            **({"max_body_acceleration_ms2": run.vehicles.max_body_acceleration}
               if run.vehicles.max_body_acceleration is not None
               else {"max_sprung_acceleration_ms2": run.vehicles.max_sprung_acceleration}),
            "kink_flights": run.vehicles.summarize().kink_flights,
            "kink_flight_time_s": run.vehicles.summarize().max_kink_flight_time,
            "kink_landing_impulse_ns": run.vehicles.summarize().max_kink_landing_impulse,
        }
    d = np.abs(run.displacement)
    a = np.abs(run.acceleration)
    kd, ka = d.argmax(axis=0), a.argmax(axis=0)
    cols = np.arange(d.shape[1])
    dmax, amax = d[kd, cols], a[ka, cols]
    raw = np.abs(run.acceleration_raw).max(axis=0)
    forces = force_maxima(run.forces) if getattr(run, "forces", None) is not None else []
    # the forces are of the case's own points; a run observed at more (the design check's deck
    # grid) has none at the others
    forces += [{}] * (len(run.points) - len(forces))
    torsion = getattr(run, "torsion", None)
    if torsion is not None:
        twists = torsion_maxima(torsion)
        forces = [{**f, **t} for f, t in zip(forces, twists + [{}] * (len(forces) - len(twists)))]
    for j, name in enumerate(run.points):
        rows.append(envelope_row(run.speed_kmh, name, float(run.x[j]), float(dmax[j]), float(run.t[kd[j]]),
                                 float(amax[j]), float(run.t[ka[j]]), float(raw[j]), float(run.cutoff_hz),
                                 **forces[j], **vehicle))
    return rows


@dataclass(frozen=True)
class Envelope:
    """Column-wise envelope table.

    Attributes
    ----------
    columns : dict of str to ndarray
        One array per name in :data:`ENVELOPE_COLUMNS` (then :data:`FORCE_COLUMNS` for runs
        with internal forces, :data:`VEHICLE_COLUMNS` for runs with vehicles), rows sorted
        by (point order, speed).
    """

    columns: dict

    @property
    def points(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(self.columns["point"].tolist()))

    def rows(self) -> list[dict]:
        n = len(self.columns["speed_kmh"])
        return [{k: v[i].item() for k, v in self.columns.items()} for i in range(n)]

    def of_point(self, point: str) -> dict:
        """Columns restricted to one output point, sorted by speed."""
        m = self.columns["point"] == point
        if not np.any(m):
            raise KeyError(f"no output point {point!r}; have {', '.join(self.points)}")
        order = np.argsort(self.columns["speed_kmh"][m], kind="stable")
        return {k: v[m][order] for k, v in self.columns.items()}

    def peak(self, column: str, point: str | None = None) -> dict:
        """The row where ``column`` is largest (over all points unless ``point`` is given)."""
        cols = self.of_point(point) if point else self.columns
        k = int(np.argmax(cols[column]))
        return {c: v[k].item() for c, v in cols.items()}


def envelope_of(rows: Iterable[dict]) -> Envelope:
    """Assemble rows (from :func:`run_maxima` or a CSV file) into an :class:`Envelope`."""
    rows = list(rows)
    points = list(dict.fromkeys(r["point"] for r in rows))
    rows.sort(key=lambda r: (points.index(r["point"]), float(r["speed_kmh"])))
    cols = {}
    # optional columns that every row has (the design check's deck grid has no forces)
    names = ENVELOPE_COLUMNS + tuple(k for k in FORCE_COLUMNS + TORSION_COLUMNS + VEHICLE_COLUMNS
                                     if rows and all(k in r for r in rows))
    for k in names:
        vals = [r[k] for r in rows]
        cols[k] = np.array(vals, dtype=object if k == "point" else float)
    cols["point"] = cols["point"].astype(str)
    return Envelope(cols)


#: The envelope columns whose governing speed keeps its histories (``[analysis] histories =
#: "governing"``): the largest of each ``max_`` column and the smallest of each ``min_`` one
#: per output point (``summary.json``'s governing values, the history and spectrum figures,
#: the vehicle extremes), where the run has the column.
GOVERNING_COLUMNS = (
    "max_displacement_m", "max_acceleration_ms2", "max_moment_Nm", "min_moment_Nm",
    "max_shear_N", "min_contact_force_n", "max_unloading_ratio", "max_sprung_acceleration_ms2",
    "max_body_acceleration_ms2",
)


class GoverningSpeeds:
    """The speeds whose histories a sweep keeps by default, found as the rows arrive.

    Per output point and :data:`GOVERNING_COLUMNS` column, the speed of its largest value
    (of its smallest for a ``min_`` column); the lowest speed (the figures' second spectrum);
    and per speed in ``targets`` [km/h] the nearest speed run (a study's spectrum speed).
    Ties go to the lower speed, as ``argmax`` over rows sorted by speed chooses
    (:meth:`Envelope.peak`, the figures), so the set does not depend on the order in which
    the rows arrive.  NaN values (of methods that do not compute a column) never govern.
    """

    def __init__(self, targets=()):
        self.targets = tuple(float(t) for t in targets)
        self._best: dict = {}  # key -> (score, speed): larger score wins, then the lower speed

    def _offer(self, key, score: float, speed: float) -> None:
        if score != score:  # NaN
            return
        old = self._best.get(key)
        if old is None or score > old[0] or (score == old[0] and speed < old[1]):
            self._best[key] = (score, speed)

    def add(self, rows) -> None:
        """Take the envelope rows of one passage (:func:`run_maxima`)."""
        for r in rows:
            v = float(r["speed_kmh"])
            for c in GOVERNING_COLUMNS:
                if c in r and r[c] is not None:
                    self._offer((r["point"], c), -float(r[c]) if c.startswith("min_") else float(r[c]), v)
            self._offer(("", "lowest"), -v, v)
            for t in self.targets:
                self._offer(("", "nearest", t), -abs(v - t), v)

    @property
    def speeds(self) -> frozenset:
        """The governing speeds [km/h] of the rows taken so far."""
        return frozenset(v for _, v in self._best.values())


def history_speeds(rows: Iterable[dict], targets=()) -> list[float]:
    """The speeds [km/h] of ``rows`` (every speed's envelope rows) whose histories
    ``histories = "governing"`` keeps (:class:`GoverningSpeeds`), sorted."""
    g = GoverningSpeeds(targets)
    g.add(rows)
    return sorted(g.speeds)
