"""Eigen-analysis of ``K phi = omega^2 M phi`` for banded symmetric matrices."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

from ..integrate.banded import band_to_sparse

__all__ = ["Modes", "eigenmodes", "bending_wavelength"]

#: Above this size the dense solver is replaced by sparse shift-invert Lanczos.
_DENSE_LIMIT = 1500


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


def eigenmodes(mass_band: np.ndarray, stiffness_band: np.ndarray, n_modes: int) -> Modes:
    """The ``n_modes`` lowest modes of a banded system.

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
    else:
        w2, phi = scipy.sparse.linalg.eigsh(K.tocsc(), k=k, M=M.tocsc(), sigma=0.0, which="LM")
        order = np.argsort(w2)
        w2, phi = w2[order], phi[:, order]
    w = np.sqrt(np.clip(w2, 0.0, None))
    return Modes(frequencies=w / (2 * np.pi), vectors=phi)


def bending_wavelength(EI: float, mass: float, frequency_hz: float) -> float:
    """Free bending wavelength of a beam at ``frequency_hz`` [m]: 2 pi (EI / (m omega^2))^(1/4)."""
    w = 2 * np.pi * frequency_hz
    return float(2 * np.pi * (EI / (mass * w * w)) ** 0.25)
