"""The modal solver for moving loads: every passage of a batch from the modal recursion.

:func:`integrate_passages` is to the modal model what ``Integrator.integrate_many`` is to the
finite-element system: it takes the passages (:class:`railbridge.passage.Passage`: axle
positions, loads, speed, steps) and an
observation over the finite-element DOFs, and returns the observed displacement and
acceleration histories on the same time grid t_i = i dt.  :mod:`railbridge.solvers.modal` wraps
them into :class:`~railbridge.solve.RunResult` like any other run.

Per mode and step the work is the modal force of the axles on the deck (the Hermite
interpolation of the mode shape, a cubic per element) and the recursion's few multiply-adds;
no matrix is solved (:mod:`railbridge.modal._kernels`).  The outputs ``y = sum_n (H phi_n)
q_n`` are formed in the same compiled loop; the filtered acceleration is the low-pass of the
outputs, or of the modal accelerations when there are fewer modes than outputs (the design
check's deck grid: the filter is linear, so both are the same to rounding), all the passages
of a chunk filtered side by side.  :func:`passage_maxima` gives the maxima of those histories
without them (:mod:`railbridge.modal._maxima`): what the design check reads.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .basis import ModalBasis

if TYPE_CHECKING:
    from ..passage import Passage

__all__ = ["ModalRecursion", "ModalHistory", "ModalMaxima", "integrate_passages", "passage_maxima",
           "maxima_may_apply", "lowpass_compiled"]


@dataclass(frozen=True)
class ModalRecursion:
    """What stands in for the time integrator of a modal run (``Prepared.integrator``): its
    name and parameters go where a summary reports the integrator.

    Attributes
    ----------
    modes : int
        Modes superposed.
    max_frequency_hz : float
        Highest of their frequencies [Hz].
    """

    name: ClassVar[str] = "modal"
    modes: int
    max_frequency_hz: float

    def critical_omega_dt(self, zeta: float = 0.0) -> float:
        """The recursion is exact for any step: no stability limit."""
        return math.inf


@dataclass(frozen=True)
class ModalHistory:
    """Observed histories of one passage (:class:`~railbridge.integrate.base.History`'s
    ``t``, ``displacement``, ``acceleration``, the filtered acceleration, and on request the
    velocity).

    Attributes
    ----------
    t : float64 (n_steps + 1,)
        t_i = i dt [s].
    displacement : float64 (n_steps + 1, n_obs)
        ``sum_n (H phi_n) q_n(t_i)`` [m].
    acceleration : float64 (n_steps + 1, n_obs)
        ``sum_n (H phi_n) q_n''(t_i)`` [m/s^2], unfiltered.
    acceleration_filtered : float64 (n_steps + 1, n_obs) or None
        The same low-passed to the cut-off [m/s^2]; None from
        ``integrate_passages(..., filtered=False)``.
    velocity : float64 (n_steps + 1, n_obs) or None
        ``sum_n (H phi_n) q_n'(t_i)`` [m/s], the recursion's own q' (exact for the
        piecewise-linear load, like q); None unless ``integrate_passages(..., velocity=True)``.
    """

    t: np.ndarray
    displacement: np.ndarray
    acceleration: np.ndarray
    acceleration_filtered: np.ndarray | None
    velocity: np.ndarray | None = None


@dataclass(frozen=True)
class ModalMaxima:
    """Maxima of one passage's observed response (:func:`passage_maxima`): what
    :func:`railbridge.post.envelopes.run_maxima` takes from a run's histories, without them.
    The first ``n_full`` outputs in full; of the others (a deck grid) the largest filtered
    acceleration and where.

    Attributes
    ----------
    speed_kmh : float
    n_steps : int
    max_displacement : float64 (n_full,)
        max_i |u(t_i)| [m].
    step_max_displacement : int64 (n_full,)
        The first step i of that maximum (t = i dt).
    max_acceleration : float64 (n_full,)
        max_i |a(t_i)| of the acceleration low-passed to the cut-off [m/s^2].
    step_max_acceleration : int64 (n_full,)
    max_acceleration_raw : float64 (n_full,)
        Of the unfiltered acceleration [m/s^2].
    grid_max_acceleration : float
        max over the outputs beyond ``n_full`` and the steps of |a| filtered [m/s^2]; NaN
        without such outputs.
    grid_output : int
        The output (index among all) of that maximum, the first of equal ones; -1 without.
    grid_step : int
        Its first step there.
    """

    speed_kmh: float
    n_steps: int
    max_displacement: np.ndarray
    step_max_displacement: np.ndarray
    max_acceleration: np.ndarray
    step_max_acceleration: np.ndarray
    max_acceleration_raw: np.ndarray
    grid_max_acceleration: float
    grid_output: int
    grid_step: int


def _filter(cutoff_hz: float, dt: float):
    """``(sos, zi, padlen)`` of :func:`railbridge.post.filters.lowpass`
    (:func:`~railbridge.post.filters.design`), or None where it does not filter (corner
    near Nyquist)."""
    from ..post.filters import design

    spec = design(float(cutoff_hz), float(dt))
    return None if spec is None else (spec.sos, spec.zi, spec.padlen)


def lowpass_compiled(signal: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """:func:`railbridge.post.filters.lowpass`, which now runs the compiled loop itself (kept
    for callers of the modal package)."""
    from ..post.filters import lowpass

    return lowpass(signal, dt, cutoff_hz)


_scratch = threading.local()


def _work(n: int) -> np.ndarray:
    """This thread's flat float64 scratch of at least ``n`` doubles for the kernels' work
    arrays, kept between calls (the kernels overwrite what they read).  Fresh arrays of a few
    MB per call were fresh pages each time, and their page faults cost 6 of the 15 ms of the
    33-speed sweep on the 2-core virtual machine (less only where glibc's malloc happened to
    serve them from its heap); per thread, because the kernels release the GIL."""
    buf = getattr(_scratch, "buf", None)
    if buf is None or buf.size < n:
        buf = np.empty(int(n * 1.25) + 1024)  # a little slack: the next chunk may be longer
        _scratch.buf = buf
    return buf


#: Filtered columns side by side in one call of the filter at most: a chunk holds
#: ``FILTER_WIDTH // columns`` passages (64 single-output passages, 12 of five modes), so that
#: the SIMD lanes of the filter are full and its work array stays a few MB.
FILTER_WIDTH = 64
#: The largest chunk of passages, whatever its width.
LANES = 64


def _chunks(n: int, columns: int = 1) -> list[tuple[int, int]]:
    """``[a, b)`` ranges of ``n`` passages of ``columns`` filtered columns each, in as few
    chunks of at most ``FILTER_WIDTH // columns`` (and :data:`LANES`) passages as can be, of
    even sizes (the 33 speeds of a sweep in one chunk; 33 five-column passages as 11 + 11 +
    11, not 12 + 12 + 9 or a lone one: a passage alone fills one SIMD lane of the filter, and
    the call costs as much as a full one).  A passage's result does not depend on its
    companions, so the cut changes no result."""
    per = max(1, min(LANES, FILTER_WIDTH // max(columns, 1)))
    k = -(-n // per)
    edges = [round(j * n / k) for j in range(k + 1)] if n else [0]
    return list(zip(edges[:-1], edges[1:]))


def integrate_passages(basis: ModalBasis, observation, passages: list[Passage], cutoff_hz: float, *,
                       velocity: bool = False, filtered: bool = True,
                       recursion=None) -> tuple[list[ModalHistory], float]:
    """The histories of ``passages`` observed through ``observation`` (rows over the
    finite-element DOFs the basis' vectors span), and the wall time [s] of the whole call.

    Every passage starts at rest and runs on ``basis.line_x`` with steps of ``basis.dt``;
    consecutive passages go through the kernels in chunks of up to :data:`FILTER_WIDTH`
    filtered columns (pass them speed-sorted: the filter's work array is as long as the
    longest).  A passage's result does not depend on its companions
    (tests/test_modal_solver.py, bit for bit).  With ``velocity=True`` each history also
    carries the observed velocity (``ModalHistory.velocity``, [m/s]); otherwise it is
    neither stored nor observed.  With ``filtered=False`` the acceleration is not low-passed
    (``ModalHistory.acceleration_filtered`` None): for callers that use the raw histories
    only (internal forces), the filter is a third of the call.

    ``recursion(chunk, ht, disp, acc, qdd)``, when given, stands in for
    :func:`~railbridge.modal._kernels.modal_passages` on each chunk of passages: it fills the
    observed displacement and acceleration ``disp``, ``acc`` (and, when it has rows, ``qdd``)
    of ``chunk`` through ``ht`` (n_modes, n_obs) as that kernel does -- a kernel that runs
    the same recursion for another purpose (the section forces,
    :func:`railbridge.modal._forces.passage_forces`) and observes its coordinates too, so that
    the recursion runs once.  Not with ``velocity=True``.
    """
    if not passages:
        return [], 0.0
    if recursion is not None and velocity:
        raise ValueError("a recursion given by the caller observes no velocity")
    t0 = time.perf_counter()
    h = basis.observe(observation.idx, observation.weights)  # (n_obs, n_modes)
    out = []
    # the filter takes the outputs, or the modal accelerations when there are fewer (_lanes)
    for a, b in _chunks(len(passages), min(h.shape[0], basis.n_modes)):
        out.extend(_lanes(basis, h, passages[a:b], cutoff_hz, velocity, filtered, recursion))
    return out, time.perf_counter() - t0


def _batch_arrays(basis: ModalBasis, passages: list[Passage]):
    """The kernels' per-passage arguments: ``(lengths, pos0s, loads, speeds, omega^2,
    2 zeta omega)``; the passages of a batch must share their axle loads."""
    loads = passages[0].loads
    if any(p.loads.shape != loads.shape or np.any(p.loads != loads) for p in passages):
        raise ValueError("the passages of a batch must have the same axle loads")
    lengths = np.array([p.n_steps + 1 for p in passages], dtype=np.int64)
    omega = 2 * np.pi * basis.frequencies
    return (lengths, np.ascontiguousarray(np.stack([p.pos0 for p in passages])),
            np.ascontiguousarray(loads, dtype=float), np.array([p.speed for p in passages]), omega * omega,
            2 * basis.damping_ratios * omega)


def _lanes(basis: ModalBasis, h: np.ndarray, passages: list[Passage], cutoff_hz: float,
           velocity: bool = False, filtered: bool = True, recursion=None) -> list[ModalHistory]:
    """One chunk of :func:`integrate_passages` (``h``: the observation, (n_obs, n_modes);
    ``recursion``: see there)."""
    from ._kernels import modal_passages, observe_rows

    dt = basis.dt
    lengths, pos0s, loads, speeds, w2, c2 = _batch_arrays(basis, passages)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    m, total, n_obs = basis.n_modes, int(lengths.sum()), h.shape[0]
    spec = _filter(float(cutoff_hz), float(dt)) if filtered else None
    filtering = spec is not None and int(lengths.min()) > 3 * (2 * spec[0].shape[0] + 1)
    # filter the fewer columns: the outputs, or the modal accelerations (the filter is linear)
    modal_filter = filtering and n_obs > m
    ht = np.ascontiguousarray(h.T)  # (n_modes, n_obs)
    # the histories in one block: freed together, they go back to malloc's heap as one chunk
    # that serves the next call, where separate arrays were unmapped and their pages faulted
    # in again (glibc trims the heap above twice its largest freed chunk; measured 4 of 13 ms
    # of the 33-speed sweep)
    block = np.empty((2 + (filtering and filtered) + velocity, total, n_obs))
    disp, acc = block[0], block[1]
    qdd = np.empty((total if modal_filter else 0, m))
    vel = block[-1] if velocity else np.empty((0, n_obs))
    n_max = int(lengths.max())
    # the kernel's p, q, q'', (q'), steps and xi, then (reused) the filter's work array
    need = max((3 + velocity) * m * n_max + 2 * n_max,
               (n_max + 2 * (spec[2] if filtering else 0)) * len(passages) * (m if modal_filter else n_obs))
    work = _work(need)
    if recursion is not None:
        recursion(passages, ht, disp, acc, qdd)
    else:
        modal_passages(basis.line_x, basis.element_cubics, basis.coefficients, w2, c2, dt, pos0s, loads, speeds,
                       starts, lengths, ht, disp, acc, qdd, vel, work)
    if not filtered:
        low = [None] * len(passages)
    elif not filtering:  # lowpass() returns such records as they are (or refuses them)
        low = [lowpass_compiled(acc[a:a + n], dt, cutoff_hz) for a, n in zip(starts, lengths)]
    elif not modal_filter:
        filt = block[2]
        _filtfilt(spec, acc, starts, lengths, filt, work)
        low = [filt[a:a + n] for a, n in zip(starts, lengths)]
    else:
        modal_filtered = np.empty_like(qdd)
        _filtfilt(spec, qdd, starts, lengths, modal_filtered, work)
        filt = block[2]
        observe_rows(modal_filtered, ht, filt)
        low = [filt[a:a + n] for a, n in zip(starts, lengths)]
    t = np.arange(int(lengths.max()), dtype=np.float64) * dt  # every passage's t is a prefix of it
    return [ModalHistory(t[:n], disp[a:a + n], acc[a:a + n], f, vel[a:a + n] if velocity else None)
            for a, n, f in zip(starts, lengths, low)]


def _filtfilt(spec, x: np.ndarray, starts: np.ndarray, lengths: np.ndarray, out: np.ndarray,
              work: np.ndarray) -> None:
    """The zero-phase low-pass ``spec`` (:func:`_filter`) of each passage's rows of ``x``
    into ``out``: side by side (:func:`~railbridge.modal._kernels.sosfiltfilt_flat`), or for a
    lone passage of few columns column by column (``sosfiltfilt_columns``: the same
    arithmetic, measured bit for bit, without the side-by-side work array that one or two
    columns cannot fill); ``work``: scratch for the work array."""
    from ._kernels import sosfiltfilt_columns, sosfiltfilt_flat

    sos, zi, padlen = spec
    if lengths.size == 1 and x.shape[1] <= 2:
        sosfiltfilt_columns(sos, zi, padlen, x, out)
    else:
        sosfiltfilt_flat(sos, zi, padlen, x, starts, lengths, out, work)


def maxima_may_apply(basis: ModalBasis, observation) -> bool:
    """Whether :func:`passage_maxima` may take the maxima of passages observed through
    ``observation`` without their histories: only with more outputs than modes (else the
    histories' path filters the outputs, not the modal accelerations); it may still refuse
    for the passages' records (see there)."""
    return observation.idx.shape[0] > basis.n_modes


def passage_maxima(basis: ModalBasis, observation, passages: list[Passage], cutoff_hz: float,
                   n_full: int) -> list[ModalMaxima] | None:
    """The maxima of :func:`integrate_passages`' histories (:class:`ModalMaxima`) without
    the histories: displacement, filtered and raw acceleration at the first ``n_full``
    outputs of ``observation``, and the largest filtered acceleration over the others.  None
    where this path does not apply and the caller takes the histories: when the filter
    leaves a record unfiltered (corner near Nyquist, records no longer than its padding) or
    there are no more outputs than modes (the histories' path then filters the outputs,
    not the modal accelerations).

    Equal to the maxima of the histories bit for bit (same arithmetic,
    tests/test_modal_solver.py); a passage's maxima do not depend on its companions.
    Raises FloatingPointError, as :func:`railbridge.solve.run`, for a response that is not
    finite.
    """
    from ._maxima import passage_maxima as kernel

    if not passages:
        return []
    dt = basis.dt
    h = basis.observe(observation.idx, observation.weights)  # (n_obs, n_modes)
    n_obs = h.shape[0]
    if not 0 <= n_full <= n_obs:
        raise ValueError(f"n_full = {n_full} outside 0..{n_obs} outputs")
    spec = _filter(float(cutoff_hz), float(dt))
    lengths = np.array([p.n_steps + 1 for p in passages], dtype=np.int64)
    if spec is None or int(lengths.min()) <= 3 * (2 * spec[0].shape[0] + 1) or not maxima_may_apply(basis, observation):
        return None
    sos, zi, padlen = spec
    ht = np.ascontiguousarray(h.T)
    out = []
    for a, b in _chunks(len(passages), basis.n_modes):  # the modal accelerations are filtered
        chunk = passages[a:b]
        lengths, pos0s, loads, speeds, w2, c2 = _batch_arrays(basis, chunk)
        peaks = np.empty((len(chunk), n_full, 3))
        at = np.empty((len(chunk), n_full, 2), dtype=np.int64)
        top = np.empty((len(chunk), 3))
        n_max = int(lengths.max())
        work = _work((n_max + 2 * padlen) * len(chunk) * basis.n_modes + 3 * basis.n_modes * n_max + 2 * n_max)
        finite = kernel(basis.line_x, basis.element_cubics, basis.coefficients, w2, c2, dt, pos0s, loads, speeds,
                        lengths, ht, int(n_full), sos, zi, padlen, peaks, at, top, work)
        if not finite:
            speeds_kmh = ", ".join(f"{p.speed_kmh:g}" for p in chunk)
            raise FloatingPointError(f"the modal response of a passage at {speeds_kmh} km/h is not finite")
        grid = n_obs > n_full
        out.extend(ModalMaxima(q.speed_kmh, q.n_steps, peaks[j, :, 0], at[j, :, 0], peaks[j, :, 1], at[j, :, 1],
                               peaks[j, :, 2], float(top[j, 0]) if grid else math.nan,
                               int(top[j, 1]) if grid else -1, int(top[j, 2]) if grid else -1)
                   for j, q in enumerate(chunk))
    return out
