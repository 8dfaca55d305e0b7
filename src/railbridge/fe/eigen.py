"""Eigen-analysis of ``K phi = omega^2 M phi`` for banded symmetric matrices."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

from ..integrate.banded import band_to_sparse

__all__ = ["Modes", "eigenmodes", "modes_near", "bending_wavelength"]

#: Up to this size the dense solver is used (every bundled example: 34-714 DOFs); above it,
#: sparse shift-invert Lanczos.  A dense generalized solve costs O(n^3) whatever the number of
#: modes asked (0.04 s at 566 DOFs, 0.4 s at 1466 on the 2-core machine, 3-5 s when it is
#: shared with other jobs); shift-invert costs
#: O(n u^2) per factorisation and O(n) per Lanczos step.
_DENSE_LIMIT = 800
#: Restarts of the implicitly restarted Lanczos method (ARPACK's ``maxiter``) before the modes
#: not yet converged are given up.  Well separated modes converge in a few restarts (the six
#: lowest of Model III with 400 m approaches: 0.04 s); a wanted mode inside a dense band of
#: nearly equal eigenvalues (the embankments' own track modes, one per sleeper bay) converges
#: ever more slowly as the band fills with longer approaches -- with ARPACK's default of
#: 10 n restarts, over 100 s at 200 m.  Such a mode is an approach mode, not one of the
#: bridge's, so it is dropped instead (:func:`eigenmodes`).
_MAX_RESTARTS = 50


@dataclass(frozen=True)
class Modes:
    """Lowest eigenmodes.

    Attributes
    ----------
    frequencies : float64 (n_modes,)
        Natural frequencies [Hz], ascending.
    vectors : float64 (n_dof, n_modes)
        Mode shapes, mass-normalised (phi^T M phi = 1).
    """

    frequencies: np.ndarray
    vectors: np.ndarray


def _start_vector(n: int) -> np.ndarray:
    # a fixed pseudo-random start: every process builds the same modes to the last bit (the
    # Rayleigh coefficients matched on them enter every sweep); not all ones, which has no
    # component on the antisymmetric modes of a symmetric bridge
    return np.random.default_rng(0).standard_normal(n)


def _shift_invert(K, M, k: int, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` eigenpairs nearest ``sigma`` [rad^2/s^2] that converge within
    :data:`_MAX_RESTARTS` (possibly fewer than ``k``, possibly none)."""
    n = K.shape[0]
    try:
        return scipy.sparse.linalg.eigsh(K, k=k, M=M, sigma=sigma, which="LM", v0=_start_vector(n),
                                         maxiter=_MAX_RESTARTS)
    except scipy.sparse.linalg.ArpackNoConvergence as e:
        return e.eigenvalues, e.eigenvectors


def _modes(w2: np.ndarray, phi: np.ndarray) -> Modes:
    order = np.argsort(w2)
    w = np.sqrt(np.clip(w2[order], 0.0, None))
    return Modes(frequencies=w / (2 * np.pi), vectors=phi[:, order])


def eigenmodes(mass_band: np.ndarray, stiffness_band: np.ndarray, n_modes: int) -> Modes:
    """The ``n_modes`` lowest modes of a banded system.

    Above :data:`_DENSE_LIMIT` DOFs the modes come from shift-invert Lanczos about 0; a
    mode that does not converge within :data:`_MAX_RESTARTS` restarts (one inside a dense
    band of track modes on long approaches) is left out, so fewer than ``n_modes`` may be
    returned, never fewer than one: the lowest mode alone is always computed to convergence.

    Parameters
    ----------
    mass_band, stiffness_band : float64 (u + 1, n)
        Upper band storage.
    n_modes : int
        How many modes (clipped to the number of DOFs).
    """
    n = mass_band.shape[1]
    k = max(1, min(n_modes, n))
    M = band_to_sparse(mass_band)
    K = band_to_sparse(stiffness_band)
    if n <= _DENSE_LIMIT:
        w2, phi = scipy.linalg.eigh(K.toarray(), M.toarray(), subset_by_index=[0, k - 1])
        return _modes(w2, phi)
    K, M = K.tocsc(), M.tocsc()
    w2, phi = _shift_invert(K, M, k, 0.0)
    if w2.size == 0:
        # not even the lowest mode converged within the restarts (never seen: it is the
        # dominant eigenvalue of the inverted problem, 16 times the next on the reference
        # viaduct); compute it alone, to convergence
        w2, phi = scipy.sparse.linalg.eigsh(K, k=1, M=M, sigma=0.0, which="LM", v0=_start_vector(n))
    # Lanczos on the inverted spectrum converges its largest 1/omega^2 first, so what did
    # converge are the lowest modes, up to the first one inside a dense band
    return _modes(w2, phi)


def modes_near(mass_band: np.ndarray, stiffness_band: np.ndarray, frequency_hz: float, n_modes: int) -> Modes:
    """Up to ``n_modes`` modes nearest ``frequency_hz`` (shift-invert Lanczos about it).

    For finding one mode of known character (a deck bending mode near the bare deck's
    frequency) without computing every mode below it: the approaches' track modes below
    the wanted one, however many, cost nothing.  Modes that do not converge within
    :data:`_MAX_RESTARTS` restarts are left out (possibly all).

    Parameters
    ----------
    mass_band, stiffness_band : float64 (u + 1, n)
        Upper band storage.
    frequency_hz : float
        Centre of the search [Hz].
    n_modes : int
        How many modes at most.
    """
    n = mass_band.shape[1]
    M = band_to_sparse(mass_band)
    K = band_to_sparse(stiffness_band)
    sigma = (2 * np.pi * frequency_hz) ** 2
    if n <= max(2 * n_modes + 1, 50):  # too small for Lanczos (it needs k < n - 1): all modes
        w2, phi = scipy.linalg.eigh(K.toarray(), M.toarray())
        near = np.argsort(np.abs(w2 - sigma))[:n_modes]
        return _modes(w2[near], phi[:, near])
    w2, phi = _shift_invert(K.tocsc(), M.tocsc(), n_modes, sigma)
    return _modes(w2, phi)


def bending_wavelength(EI: float, mass: float, frequency_hz: float) -> float:
    """Free bending wavelength of a beam at ``frequency_hz`` [m]: 2 pi (EI / (m omega^2))^(1/4)."""
    w = 2 * np.pi * frequency_hz
    return float(2 * np.pi * (EI / (mass * w * w)) ** 0.25)
