"""Low-pass filtering of deck accelerations to the EN 1990 A2 frequency cut-off.

The filter is scipy's: a Butterworth design (``scipy.signal.butter``, second-order sections)
applied forward and backward (``scipy.signal.sosfiltfilt``: odd padding, initial states
``sosfilt_zi``).  The filtering itself runs in the compiled loop of
:mod:`railbridge.post.filter_kernels` -- the same arithmetic, bit for bit on x86-64
(tests/test_filters.py), a batch of records side by side (:func:`lowpass_batch`) -- and the
design is kept on disk per corner, rate and scipy version (:func:`design`), so that a run
imports ``scipy.signal`` (with scipy.stats and scipy.optimize behind it: 0.7-1 s, a third of
a short sweep) only the first time a cut-off and time step are met.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["lowpass", "lowpass_batch", "corner_frequency", "design", "butterworth_sos", "FilterDesign",
           "FILTER_ORDER", "PASSBAND_LOSS_DB"]

log = logging.getLogger(__name__)

#: Butterworth order of each pass.  Applied forward and backward (zero phase), the magnitude
#: response is |H|^2 = 1 / (1 + (f / f_b)^16).
FILTER_ORDER = 8
#: Attenuation allowed at the cut-off [dB].  EN 1990 A2 says frequencies *up to* the cut-off
#: are to be included, so the filter's pass band must reach it: the Butterworth corner f_b is
#: placed above f_c (f_b = 1.32 f_c) so that f_c itself loses only 0.1 dB; above, the
#: response falls to -9 dB at 1.5 f_c and -57 dB at 2 f_c.
PASSBAND_LOSS_DB = 0.1


def corner_frequency(cutoff_hz: float) -> float:
    """Butterworth corner [Hz] whose two-pass response is -PASSBAND_LOSS_DB at ``cutoff_hz``."""
    g2 = 10.0 ** (-PASSBAND_LOSS_DB / 20.0)  # two-pass amplitude gain = single-pass |H|^2
    return cutoff_hz / (1.0 / g2 - 1.0) ** (1.0 / (2 * FILTER_ORDER))


@dataclass(frozen=True)
class FilterDesign:
    """The zero-phase low-pass of one cut-off and time step.

    Attributes
    ----------
    sos : float64 (n_sections, 6)
        ``scipy.signal.butter(FILTER_ORDER, f_b, fs=1/dt, output="sos")``.
    zi : float64 (n_sections, 2)
        ``scipy.signal.sosfilt_zi(sos)``: the steady state of a unit step.
    padlen : int
        Samples of odd extension at each end (``sosfiltfilt``'s default).
    """

    sos: np.ndarray
    zi: np.ndarray
    padlen: int

    @property
    def min_samples(self) -> int:
        """Records of at most this many samples are returned unfiltered (:func:`lowpass`)."""
        return 3 * (2 * self.sos.shape[0] + 1)


def _cache_dir() -> Path | None:
    """Where filter designs are kept: numba's cache folder when set (``NUMBA_CACHE_DIR``), else
    this package's ``__pycache__`` (beside the compiled kernels) when writable, else the user's
    cache folder; None when none is writable."""
    for d in (os.environ.get("NUMBA_CACHE_DIR"), Path(__file__).parent / "__pycache__",
              Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "railbridge"):
        if not d:
            continue
        d = Path(d)
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(d, os.W_OK):
            return d
    return None


@functools.lru_cache(maxsize=64)
def _butter(fb: float, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """``(sos, zi)`` of the Butterworth low-pass of corner ``fb`` at rate ``fs`` [Hz]: from the
    disk cache, or designed by scipy (and cached).  The cache is keyed by the order, the exact
    corner and rate and the scipy version, so it gives scipy's very bits."""
    import scipy

    key = hashlib.sha256(f"{FILTER_ORDER} {float(fb).hex()} {float(fs).hex()} scipy {scipy.__version__} "
                         f"numpy {np.__version__}".encode()).hexdigest()[:20]
    folder = _cache_dir()
    path = None if folder is None else folder / f"butter-{key}.npy"
    if path is not None and path.is_file():
        try:
            both = np.load(path)
            if both.ndim == 2 and both.shape[1] == 8:
                return _frozen(both[:, :6]), _frozen(both[:, 6:])
        except (OSError, ValueError):
            pass
    import scipy.signal  # here: importing railbridge (or validating a case) does not load it

    sos = scipy.signal.butter(FILTER_ORDER, fb, btype="low", fs=fs, output="sos")
    zi = scipy.signal.sosfilt_zi(sos)
    if path is not None:
        tmp = path.with_name(f".{path.name}.{os.getpid()}.part")
        try:
            with open(tmp, "wb") as fh:
                np.save(fh, np.hstack([sos, zi]))
            os.replace(tmp, path)
        except OSError:  # a read-only or full disk: no cache, the same filter
            tmp.unlink(missing_ok=True)
    return _frozen(sos), _frozen(zi)


def butterworth_sos(fb: float, fs: float) -> np.ndarray:
    """Second-order sections (float64 (4, 6)) of the order-:data:`FILTER_ORDER` Butterworth
    low-pass with corner ``fb`` [Hz] at the sampling rate ``fs`` [Hz]: the filter
    :func:`lowpass` applies forward and backward (a copy: the design is shared)."""
    return _butter(float(fb), float(fs))[0].copy()


def _frozen(a: np.ndarray) -> np.ndarray:
    # writeable, so that the compiled kernels see one array type (a read-only array is another
    # signature, compiled and cached apart); shared between calls, which never write it
    return np.array(a, dtype=np.float64, order="C")


@functools.lru_cache(maxsize=64)
def design(cutoff_hz: float, dt: float) -> FilterDesign | None:
    """The low-pass of ``cutoff_hz`` [Hz] at time step ``dt`` [s], or None when the filter's
    corner reaches the Nyquist frequency (the signal then holds nothing to remove)."""
    fb = corner_frequency(float(cutoff_hz))
    if fb >= 0.95 * (0.5 / float(dt)):
        return None
    sos, zi = _butter(fb, 1.0 / float(dt))
    # scipy.signal.sosfiltfilt's default pad length
    ntaps = 2 * sos.shape[0] + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return FilterDesign(sos, zi, 3 * ntaps)


def _warn_nyquist(dt: float, cutoff_hz: float) -> None:
    log.warning("cut-off %.1f Hz is too close to the Nyquist frequency %.1f Hz: no filtering", cutoff_hz, 0.5 / dt)


def lowpass(signal: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0.

    Parameters
    ----------
    signal : float64 (n_steps, ...)
        Sampled every ``dt`` [s].
    dt : float
        Sampling interval [s].
    cutoff_hz : float
        Highest frequency to keep [Hz] (pass band edge, see :data:`PASSBAND_LOSS_DB`).  When
        the filter's corner reaches the Nyquist frequency the signal holds nothing to
        remove and is returned unchanged.

    Returns
    -------
    ndarray, same shape as ``signal``
    """
    signal = np.asarray(signal, dtype=float)
    spec = design(cutoff_hz, dt)
    if spec is None:
        _warn_nyquist(dt, cutoff_hz)
        return signal.copy()
    # very short records are returned unfiltered
    if signal.shape[0] <= spec.min_samples:
        return signal.copy()
    from .filter_kernels import sosfiltfilt_columns

    x = np.ascontiguousarray(signal.reshape(signal.shape[0], -1))
    out = np.empty_like(x)
    sosfiltfilt_columns(spec.sos, spec.zi, spec.padlen, x, out)
    return out.reshape(signal.shape)


def lowpass_batch(signals, dt: float, cutoff_hz: float) -> list[np.ndarray]:
    """:func:`lowpass` of each record of ``signals`` (float64 (n_i, n_cols) each, the same
    columns), the long enough ones side by side in one compiled pass
    (:func:`~railbridge.post.filter_kernels.sosfiltfilt_flat`; each record's result does not
    depend on its companions, bit for bit)."""
    signals = [np.asarray(s, dtype=float) for s in signals]
    spec = design(cutoff_hz, dt)
    if spec is None or len(signals) < 2 or any(s.ndim != 2 or s.shape[1] != signals[0].shape[1] for s in signals):
        return [lowpass(s, dt, cutoff_hz) for s in signals]
    long = [i for i, s in enumerate(signals) if s.shape[0] > spec.min_samples]
    out: list = [None] * len(signals)
    for i in set(range(len(signals))) - set(long):
        out[i] = signals[i].copy()
    if long:
        from .filter_kernels import sosfiltfilt_flat

        lengths = np.array([signals[i].shape[0] for i in long], dtype=np.int64)
        starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
        x = np.concatenate([signals[i] for i in long])
        y = np.empty_like(x)
        sosfiltfilt_flat(spec.sos, spec.zi, spec.padlen, x, starts, lengths, y)
        for i, a, n in zip(long, starts, lengths):
            out[i] = y[a:a + n]
    return out
