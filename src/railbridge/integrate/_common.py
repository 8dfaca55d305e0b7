"""The driver shared by every integrator: validation, set-up, batches, results.

:func:`integrate_many` is the one mechanism behind every scheme's ``integrate_many`` (and so
``integrate``, its one-member case): :func:`prepare` checks each member's inputs and builds
the arrays the compiled kernel works on, :func:`effective_factor` combines and factors the
effective matrix once, consecutive members are grouped into batches of :data:`BATCH_WIDTH`,
packed lane-interleaved (entry ``i`` of member ``b`` at ``[i * B + b]``, see :mod:`._simd`)
and run through the scheme's kernel, which evaluates loads with :func:`loads_many` and
records with :func:`record_many`; :meth:`Run.history` packs each member's result.
:func:`observe` and :func:`observe_uva` are the observation rows the vehicle kernels
(:mod:`railbridge.interaction.kernels`) record with too.

It builds on the data types of :mod:`.base` only: the scheme hands in its
:meth:`~railbridge.integrate.scheme.Integrator.batched_kernel`, so this module does not import
the schemes (which import it when a run starts).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..fe.shape import add_moving_forces, add_moving_torques
from ..fe.travel import travelled
from .banded import factor
from .base import History, LinearSystem, MovingForces, Observation, State, StateObservation

__all__ = [
    "observe",
    "Run",
    "prepare",
    "effective_factor",
    "BATCH_WIDTH",
    "integrate_many",
    "load_windows",
    "loads_many",
    "record_many",
]


@nb.njit(cache=True)
def observe(idx, weights, x, out, row):
    """``out[row, :] = H x`` for the sparse observation ``H`` given by (idx, weights)."""
    for i in range(idx.shape[0]):
        s = 0.0
        for j in range(idx.shape[1]):
            s += weights[i, j] * x[idx[i, j]]
        out[row, i] = s


@nb.njit(cache=True, inline="always")
def observe_uva(idx, weights, u, v, a, out, row):
    """``out[row, :] = Wu u + Wv v + Wa a`` for the rows ``idx`` (n, k) with ``weights``
    (n, 3, k): one linear functional of the whole state per row (the section forces,
    :mod:`railbridge.fe.section_forces`)."""
    for i in range(idx.shape[0]):
        s = 0.0
        for j in range(idx.shape[1]):
            d = idx[i, j]
            s += weights[i, 0, j] * u[d] + weights[i, 1, j] * v[d] + weights[i, 2, j] * a[d]
        out[row, i] = s


@dataclass(frozen=True)
class Run:
    """Validated, kernel-ready arrays of one integration.

    The state vectors ``u``, ``v``, ``a`` are private copies of the initial state that the
    kernel overwrites in place with the final state; ``displacement`` and ``acceleration``
    (float64 (n_steps + 1, n_obs)) and ``sections`` (float64 (n_steps + 1, n_sec), the rows of
    ``sec_idx``, ``sec_w``) are filled by the kernel.
    """

    dt: float
    n_steps: int
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    line_x: np.ndarray
    line_dofs: np.ndarray
    line_twist: np.ndarray
    line_y: float
    pos0: np.ndarray
    values: np.ndarray
    speed: float
    train_acceleration: float
    obs_idx: np.ndarray
    obs_w: np.ndarray
    displacement: np.ndarray
    acceleration: np.ndarray
    sec_idx: np.ndarray
    sec_w: np.ndarray
    sections: np.ndarray

    def history(self, name: str) -> History:
        """The result, once the kernel has run."""
        t = np.arange(self.n_steps + 1, dtype=np.float64) * self.dt
        final = State(self.u.copy(), self.v.copy(), self.a.copy())
        return History(t, self.displacement, self.acceleration, final, name,
                       self.sections if self.sec_idx.shape[0] else None)


def prepare(
    system: LinearSystem,
    forces: MovingForces,
    state0: State,
    dt: float,
    n_steps: int,
    observation: Observation,
    sections: StateObservation | None = None,
) -> Run:
    """Validate the inputs of ``integrate`` and allocate the kernel's arrays.

    Indices are checked here because the kernels are compiled without bounds checking: a
    DOF number out of range would silently read or write foreign memory.

    Raises
    ------
    ValueError
        For ``dt <= 0`` (or not finite), ``n_steps < 0``, or arrays inconsistent with the
        system size.
    """
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"time step dt must be positive and finite, got {dt!r} s")
    if int(n_steps) != n_steps or n_steps < 0:
        raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
    n_steps = int(n_steps)
    n = system.n_dof
    for name in ("u", "v", "a"):
        vec = getattr(state0, name)
        if vec.shape != (n,):
            raise ValueError(f"initial state {name} has shape {vec.shape}, expected ({n},)")
    nodes = forces.line_x.shape
    if len(nodes) != 1 or nodes[0] < 2 or forces.line_dofs.shape != (nodes[0], 2):
        raise ValueError(
            f"Hermite line needs line_x (n_nodes >= 2,) and line_dofs (n_nodes, 2); got "
            f"{forces.line_x.shape} and {forces.line_dofs.shape}"
        )
    if forces.line_dofs.max() >= n:
        raise ValueError(f"line_dofs refers to DOF {forces.line_dofs.max()} of a {n}-DOF system")
    if forces.twist_dofs.size and (forces.twist_dofs.shape != nodes or forces.twist_dofs.max() >= n):
        raise ValueError(f"twist_dofs {forces.twist_dofs.shape} must hold one DOF (< {n}) per node of the line "
                         f"({nodes[0]})")
    if forces.pos0.shape != forces.values.shape or forces.pos0.ndim != 1:
        raise ValueError("pos0 and values must be 1-D arrays of the same length")
    idx, w = observation.idx, observation.weights
    if idx.ndim != 2 or idx.shape != w.shape:
        raise ValueError(
            f"observation idx {idx.shape} and weights {w.shape} must both be (n_obs, k)"
        )
    if idx.size and (idx.min() < 0 or idx.max() >= n):
        raise ValueError(f"observation refers to DOFs outside 0..{n - 1}")
    n_obs = idx.shape[0]
    sections = sections or StateObservation.none()
    if sections.idx.size and (sections.idx.min() < 0 or sections.idx.max() >= n):
        raise ValueError(f"section rows refer to DOFs outside 0..{n - 1}")
    return Run(
        dt=dt,
        n_steps=n_steps,
        u=state0.u.copy(),
        v=state0.v.copy(),
        a=state0.a.copy(),
        line_x=forces.line_x,
        line_dofs=forces.line_dofs,
        line_twist=forces.twist_dofs,
        line_y=forces.eccentricity,
        pos0=forces.pos0,
        values=forces.values,
        speed=forces.speed,
        train_acceleration=forces.acceleration,
        obs_idx=idx,
        obs_w=w,
        displacement=np.empty((n_steps + 1, n_obs)),
        acceleration=np.empty((n_steps + 1, n_obs)),
        sec_idx=sections.idx,
        sec_w=sections.weights,
        sections=np.empty((n_steps + 1 if sections.n else 0, sections.n)),
    )


def effective_factor(system: LinearSystem, cm: float, cc: float, ck: float, scheme: str):
    """Cholesky factor of ``cm M + cc C + ck K`` (band storage), computed once per run.

    Raises
    ------
    numpy.linalg.LinAlgError
        If that matrix is not positive definite, with a hint at the usual causes.
    """
    ab = cm * system.mass + cc * system.damping + ck * system.stiffness
    try:
        return factor(ab)
    except np.linalg.LinAlgError as exc:
        raise np.linalg.LinAlgError(
            f"{scheme}: effective matrix {cm:.3g} M + {cc:.3g} C + {ck:.3g} K is not positive "
            "definite (a mechanism, or DOFs without mass under an explicit scheme)"
        ) from exc


# ------------------------------------------------------------------------------ batches

# Members per batch.  Measured on the 2-core AMD EPYC (Zen 1, AVX2) development machine, us
# per member-step of the 33-speed benchmark sweep with Newmark (deck n = 80, u = 3 / track
# model n = 390, u = 15), idle lanes of finished members included: single-member kernel
# 2.85 / 25.3; width 1: 2.34 / 11.1, 2: 1.49 / 6.24, 4: 1.12 / 4.38, 8: 0.96 / 3.47,
# 16: 0.87 / 3.41 (a 768-DOF track model: 8: 6.05, 16: 5.52; the other schemes gain 2-6 %
# from 8 to 16 too).  Wider batches amortise the per-entry index and coefficient loads over
# more lanes; 32 would pad a 33-speed sweep to 64 lanes and spill registers.
BATCH_WIDTH = 16
_WIDTHS = (1, 2, 4, 8, 16)  # each width is compiled (and cached) once per kernel


@nb.njit(cache=True)
def load_windows(pos0s, speeds, lanes):
    """Per member ``[first, stop)`` of the forces that can be on the line, and whether that
    window may be advanced (int64 (3, B)); :func:`loads_many` keeps it up to date."""
    nl = len(lanes)
    window = np.zeros((3, nl), dtype=np.int64)
    for b in range(nl):
        pos0 = pos0s[b]
        ordered = speeds[b] >= 0.0
        for k in range(1, pos0.size):
            if pos0[k] > pos0[k - 1]:
                ordered = False
        window[2, b] = ordered
        if not ordered:
            window[1, b] = pos0.size  # every force, every time
    return window


@nb.njit(cache=True)
def loads_many(k, t, line_x, line_dofs, line_twist, line_y, pos0s, values_s, speeds, accels, n_steps, window, out, lanes):
    """``out`` = the moving loads at time ``t`` of every member still running at step ``k``
    (``n_steps[b] >= k``), zero for the others; lane-interleaved, ``B = len(lanes)``.

    A train's forces are usually listed front to back (``pos0`` non-increasing) and move
    forwards, so those that can be on the line at ``t`` form a window that only advances
    (``window``, from :func:`load_windows`; ``t`` must not decrease between calls).  Only
    the window goes to :func:`~railbridge.fe.shape.add_moving_forces`, which still checks
    every force it gets, so the loads are exactly those of the full list; other members
    pass all their forces every time.  A line off the axis of a deck with torsion
    (``line_twist`` not empty, at ``line_y`` [m]) adds the forces' torques
    (:func:`~railbridge.fe.shape.add_moving_torques`) after them.
    """
    nl = len(lanes)
    x_first = line_x[0]
    x_last = line_x[line_x.size - 1]
    for i in range(out.size):
        out[i] = 0.0
    for b in range(nl):
        if n_steps[b] < k:
            continue
        pos0 = pos0s[b]
        first = window[0, b]
        stop = window[1, b]
        # the distance travelled; at constant speed ``speed * t``, the position add_moving_forces
        # computed before there was acceleration, bit for bit (it adds it with a speed of 1)
        shift = travelled(speeds[b], accels[b], t)
        if window[2, b]:
            while first < stop and pos0[first] + shift > x_last:  # gone, and stays gone
                first += 1
            while stop < pos0.size and pos0[stop] + shift >= x_first:  # has entered
                stop += 1
            window[0, b] = first
            window[1, b] = stop
        add_moving_forces(
            shift, line_x, line_dofs, pos0[first:stop], values_s[b][first:stop], 1.0, out[b::nl]
        )
        if line_twist.size:
            add_moving_torques(
                shift, line_x, line_twist, line_y, pos0[first:stop], values_s[b][first:stop], 1.0, out[b::nl]
            )


@nb.njit(cache=True)
def record_many(step, n_steps, u, v, a, carry, obs_idx, obs_w, disps, accs, sec_idx, sec_w, secs, fu, fv, fa, lanes):
    """Record row ``step`` of every member still running; at a member's last step copy its
    state to ``fu, fv, fa`` and zero its lane (``u, v, a`` and the scheme's carried load
    ``carry``), which then stays exactly zero: its loads are no longer evaluated, so a
    finished lane can neither drift nor decay into subnormals while the batch runs on."""
    nl = len(lanes)
    n = u.size // nl
    nc = sec_idx.shape[0]
    if nc:
        # the state functionals of every lane at once, the lanes innermost (in SIMD, as the
        # kernels' own loops; lane by lane over strided views cost twice the integration)
        rows = np.zeros((nc, nl))
        for c in range(nc):
            r = rows[c]
            for j in range(sec_idx.shape[1]):
                base = sec_idx[c, j] * nl
                wu = sec_w[c, 0, j]
                wv = sec_w[c, 1, j]
                wa = sec_w[c, 2, j]
                for b in range(nl):
                    r[b] += wu * u[base + b] + wv * v[base + b] + wa * a[base + b]
    for b in range(nl):
        last = n_steps[b]
        if step <= last:
            observe(obs_idx, obs_w, u[b::nl], disps[b], step)
            observe(obs_idx, obs_w, a[b::nl], accs[b], step)
            if nc:
                out = secs[b]
                for c in range(nc):
                    out[step, c] = rows[c, b]
        if step == last:
            for i in range(n):
                p = i * nl + b
                fu[p] = u[p]
                fv[p] = v[p]
                fa[p] = a[p]
                u[p] = 0.0
                v[p] = 0.0
                a[p] = 0.0
                carry[p] = 0.0


def _lane_count(size: int, width: int) -> int:
    """Lanes compiled for a batch of ``size`` members: the smallest power of two that holds
    them (a short last batch pads less), at most ``width``."""
    lanes = 1
    while lanes < size:
        lanes *= 2
    return min(lanes, width)


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only view: the members' load arrays go to the kernel as one homogeneous tuple,
    so they must agree in numba type, writeable flag included."""
    v = a.view()
    v.flags.writeable = False
    return v


def _run_batch(kernel, prefix: tuple, runs: Sequence[Run], lanes: int) -> None:
    """Run one batch of up to ``lanes`` members; fills each member's ``Run`` in place."""
    first = runs[0]
    n = first.u.size
    n_obs = first.obs_idx.shape[0]
    pad = lanes - len(runs)
    state = np.zeros((3, n, lanes))
    for b, r in enumerate(runs):
        state[0, :, b] = r.u
        state[1, :, b] = r.v
        state[2, :, b] = r.a
    u, v, a = (np.ascontiguousarray(x).reshape(-1) for x in state)
    n_steps = np.array([r.n_steps for r in runs] + [-1] * pad, dtype=np.int64)  # -1: padding
    speeds = np.array([r.speed for r in runs] + [0.0] * pad)
    accels = np.array([r.train_acceleration for r in runs] + [0.0] * pad)
    none = _frozen(np.zeros(0))
    pos0s = tuple(_frozen(r.pos0) for r in runs) + (none,) * pad
    values_s = tuple(_frozen(r.values) for r in runs) + (none,) * pad
    no_rows = np.empty((0, n_obs))
    disps = tuple(r.displacement for r in runs) + (no_rows,) * pad
    accs = tuple(r.acceleration for r in runs) + (no_rows,) * pad
    secs = tuple(r.sections for r in runs) + (np.empty((0, first.sec_idx.shape[0])),) * pad
    fu, fv, fa = np.zeros(n * lanes), np.zeros(n * lanes), np.zeros(n * lanes)
    kernel(
        *prefix, n_steps, first.line_x, first.line_dofs, first.line_twist, first.line_y, pos0s, values_s, speeds, accels,
        u, v, a, first.obs_idx, first.obs_w, disps, accs, first.sec_idx, first.sec_w, secs, fu, fv, fa, (0,) * lanes,
    )  # fmt: skip
    for b, r in enumerate(runs):
        r.u[:] = fu[b::lanes]
        r.v[:] = fv[b::lanes]
        r.a[:] = fa[b::lanes]


def integrate_many(
    batched: Callable[[LinearSystem, float], tuple],
    name: str,
    system: LinearSystem,
    forces: Sequence[MovingForces],
    states0: Sequence[State],
    dt: float,
    n_steps: Sequence[int],
    observation: Observation,
    *,
    batch_width: int | None = None,
    sections: StateObservation | None = None,
) -> list[History]:
    """``Integrator.integrate`` for many members at once (see
    :meth:`railbridge.integrate.scheme.Integrator.integrate_many`): ``batched(system, dt)`` is
    the scheme's :meth:`~railbridge.integrate.scheme.Integrator.batched_kernel` and ``name``
    its name (for the histories and the errors).

    Members ``[0, w)``, ``[w, 2w)``, ... (``w = batch_width``, default
    :data:`BATCH_WIDTH`) are integrated in lockstep by the scheme's batched kernel; a batch
    runs until its longest member ends, and the last, short batch is compiled for the
    smallest power of two of lanes that holds it.
    """
    forces, states0, n_steps = list(forces), list(states0), list(n_steps)
    if not (len(forces) == len(states0) == len(n_steps)):
        raise ValueError(
            f"integrate_many needs one state and one step count per member: got "
            f"{len(forces)} forces, {len(states0)} states and {len(n_steps)} step counts"
        )
    width = BATCH_WIDTH if batch_width is None else batch_width
    if width not in _WIDTHS:
        raise ValueError(f"batch_width must be one of {_WIDTHS}, got {batch_width!r}")
    if not forces:
        return []
    line_x, line_dofs = forces[0].line_x, forces[0].line_dofs
    twist, y = forces[0].twist_dofs, forces[0].eccentricity
    for i, f in enumerate(forces[1:], 1):
        if not (np.array_equal(f.line_x, line_x) and np.array_equal(f.line_dofs, line_dofs)
                and np.array_equal(f.twist_dofs, twist) and f.eccentricity == y):
            raise ValueError(
                f"integrate_many: member {i} runs on another Hermite line than member 0 "
                "(line_x / line_dofs must be the same for every member)"
            )
    runs = [prepare(system, f, s, dt, n, observation, sections) for f, s, n in zip(forces, states0, n_steps)]
    kernel, prefix = batched(system, runs[0].dt)
    for start in range(0, len(runs), width):
        group = runs[start : start + width]
        _run_batch(kernel, prefix, group, _lane_count(len(group), width))
    return [r.history(name) for r in runs]
