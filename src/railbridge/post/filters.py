"""Low-pass filtering of deck accelerations to the EN 1990 A2 frequency cut-off."""

from __future__ import annotations

import logging

import numpy as np
import scipy.signal

__all__ = ["lowpass", "FILTER_ORDER"]

log = logging.getLogger(__name__)

#: Butterworth order of each pass.  Applied forward and backward (zero phase), so the
#: magnitude response is |H|^2 of an order-4 filter: -6 dB at the cut-off, -48 dB/octave
#: above it, flat (< 0.1 dB) below 0.7 f_c where the structural modes of interest lie.
FILTER_ORDER = 4


def lowpass(signal: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0.

    Parameters
    ----------
    signal : float64 (n_steps, ...)
        Sampled every ``dt`` [s].
    dt : float
        Sampling interval [s].
    cutoff_hz : float
        Cut-off [Hz].  At or above the Nyquist frequency the signal holds nothing to remove
        and is returned unchanged.

    Returns
    -------
    ndarray, same shape as ``signal``
    """
    signal = np.asarray(signal, dtype=float)
    nyquist = 0.5 / dt
    if cutoff_hz >= nyquist:
        log.warning("cut-off %.1f Hz is at or above the Nyquist frequency %.1f Hz: no filtering", cutoff_hz, nyquist)
        return signal.copy()
    sos = scipy.signal.butter(FILTER_ORDER, cutoff_hz, btype="low", fs=1.0 / dt, output="sos")
    # padlen must be shorter than the record; very short records are returned unfiltered
    if signal.shape[0] <= 3 * (2 * sos.shape[0] + 1):
        return signal.copy()
    return scipy.signal.sosfiltfilt(sos, signal, axis=0)
