"""Amplitude spectra of sampled histories."""

from __future__ import annotations

import numpy as np

__all__ = ["amplitude_spectrum"]


def amplitude_spectrum(signal: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum (rectangular window) along axis 0.

    A sine of amplitude A at a bin frequency shows as A.

    Parameters
    ----------
    signal : float64 (n, ...)
        Sampled every ``dt`` [s].
    dt : float
        [s].

    Returns
    -------
    frequencies : float64 (n // 2 + 1,)
        [Hz].
    amplitude : float64 (n // 2 + 1, ...)
        Same unit as the signal.
    """
    signal = np.asarray(signal, dtype=float)
    n = signal.shape[0]
    spec = np.abs(np.fft.rfft(signal, axis=0)) * (2.0 / n)
    spec[0] *= 0.5
    if n % 2 == 0:
        spec[-1] *= 0.5
    return np.fft.rfftfreq(n, dt), spec
