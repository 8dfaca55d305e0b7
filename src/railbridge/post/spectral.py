"""Amplitude spectra of sampled histories."""

from __future__ import annotations

import numpy as np

__all__ = ["amplitude_spectrum", "band_rms"]


def amplitude_spectrum(signal: np.ndarray, dt: float, n_fft: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum (rectangular window) along axis 0.

    A sine of amplitude A at a bin frequency shows as A.  With ``n_fft`` larger than the
    record, the record is zero-padded (a finer, interpolated frequency grid) and still
    normalised by its own length, so amplitudes keep their meaning.

    Parameters
    ----------
    signal : float64 (n, ...)
        Sampled every ``dt`` [s].
    dt : float
        [s].
    n_fft : int, optional
        Transform length (>= record length); default the record length.

    Returns
    -------
    frequencies : float64 (n // 2 + 1,)
        [Hz].
    amplitude : float64 (n // 2 + 1, ...)
        Same unit as the signal.
    """
    signal = np.asarray(signal, dtype=float)
    n = signal.shape[0]
    m = n if n_fft is None else int(n_fft)
    if m < n:
        raise ValueError(f"n_fft ({m}) must not be shorter than the record ({n})")
    spec = np.abs(np.fft.rfft(signal, n=m, axis=0)) * (2.0 / n)
    spec[0] *= 0.5
    if m % 2 == 0:
        spec[-1] *= 0.5
    return np.fft.rfftfreq(m, dt), spec


def band_rms(frequencies: np.ndarray, amplitude: np.ndarray, f_lo: float, f_hi: float) -> np.ndarray:
    """RMS of the signal content between ``f_lo`` and ``f_hi`` [Hz] from its amplitude spectrum.

    Each bin of amplitude A is a sinusoid of mean square A^2 / 2 (Parseval, for the one-sided
    spectrum of :func:`amplitude_spectrum` without zero padding).

    Returns
    -------
    ndarray
        Shape of ``amplitude`` without its first axis; same unit as the signal.
    """
    m = (frequencies >= f_lo) & (frequencies <= f_hi)
    return np.sqrt(0.5 * np.sum(np.asarray(amplitude)[m] ** 2, axis=0))
