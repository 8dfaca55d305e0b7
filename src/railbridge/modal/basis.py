"""The modal model of a bare deck: which modes, their damping, and the exact step recursion.

The modes are those of the finite-element deck model itself (:mod:`railbridge.fe.structure`:
the same mesh, consistent mass, support springs), mass-normalised, so the modal solver
converges to the finite-element model's exact response as modes are added -- not to a
different beam.  Without a track the damping ``C = alpha M + beta K`` is proportional, so the
modes are uncoupled and mode ``n`` is the oscillator

    q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = p_n(t),   p_n = phi_n^T F(t)

with ``zeta_n`` from :func:`~railbridge.fe.structure.modal_damping_ratios`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ..errors import CaseError
from ..fe.eigen import Modes, eigenmodes
from ..fe.shape import compact_line
from ..fe.structure import N_BENDING, Structure, modal_damping_ratios
from ..integrate.banded import band_to_sparse

__all__ = ["ModalBasis", "modal_basis", "recursion_coefficients", "auto_max_frequency", "hermite_cubics",
           "eccentric_cubics", "AUTO_CUTOFF_MULTIPLE"]

log = logging.getLogger(__name__)

#: ``modes = "auto"`` keeps every mode up to this multiple of the acceleration cut-off f_c
#: (EN 1990 A2: max(30 Hz, 1.5 f1, f3)), and at least three.  The cut-off alone is not
#: enough: the low-pass (:mod:`railbridge.post.filters`) is flat to f_c but still passes 35 %
#: at 1.5 f_c, and every mode, however high, adds a quasi-static part to the deck
#: acceleration at the axle-passing frequencies, which lie inside the pass band.  Measured
#: against the finite-element model at dt = 0.25 ms (ICE2, 140-300 km/h,
#: tests/test_modal_solver.py::test_mode_count_convergence), the largest error of the peak
#: filtered acceleration on the reference viaduct's deck / at the mid-spans of a 20 + 25 +
#: 20 m continuous deck: modes up to f_c 2.2 % / 13 %, to 2 f_c 0.54 % / 1.6 %, to 3 f_c
#: 0.20 % / 0.83 %, to 6 f_c 0.08 % / 0.84 % (the cost grows with the modes).
AUTO_CUTOFF_MULTIPLE = 3.0
#: ``modes = "auto"`` on a deck with torsion keeps every mode up to this multiple of the
#: cut-off.  The static twist under a point torque is a broken line with its kink under the
#: load, so at a point off the axis the quasi-static acceleration kicks as each axle passes
#: (its filtered value is a spike of the time the axle takes to cross the filter's scale): a
#: sum of torsional modes converges slowly to it.  Measured on the reference deck with GJ =
#: 5e10 N m^2, I_p = 4e5 kg m^2/m (f_T1 = 7.5 Hz), a 200 kN force at y = 2.5 m, 200 km/h,
#: the largest error of the filtered acceleration at (L/2, 6 m) against the finite-element
#: model: modes up to 3 f_c 19 %, 6 f_c 11 %, 9 f_c 1.2 %, 13 f_c 0.58 %, 22 f_c 0.42 %
#: (tests/test_torsion.py); on the axis 1.3 % to 0.3 % (bending, as without torsion).
AUTO_TORSION_CUTOFF_MULTIPLE = 13.0


def auto_max_frequency(cutoff_hz: float, torsion: bool = False) -> float:
    """Highest frequency [Hz] of ``modes = "auto"``: :data:`AUTO_CUTOFF_MULTIPLE` times the
    acceleration cut-off ``cutoff_hz`` (:data:`AUTO_TORSION_CUTOFF_MULTIPLE` on a deck with
    torsion)."""
    return (AUTO_TORSION_CUTOFF_MULTIPLE if torsion else AUTO_CUTOFF_MULTIPLE) * float(cutoff_hz)


@dataclass(frozen=True)
class ModalBasis:
    """The modes the modal solver superposes and their step recursion.

    Attributes
    ----------
    frequencies : float64 (n_modes,)
        Undamped natural frequencies [Hz], ascending.
    damping_ratios : float64 (n_modes,)
        zeta_n = phi_n^T C phi_n / (2 omega_n) [-].
    vectors : float64 (n_dof, n_modes)
        Mass-normalised mode shapes over the finite-element DOFs.
    line_x : float64 (n_nodes,)
        Nodes of the running line (the deck) [m].
    line_values : float64 (n_nodes, 2, n_modes)
        (w, theta) of each mode at every node of the running line (0 at fixed DOFs): what the
        Hermite interpolation of a moving load reads.
    element_cubics : float64 (n_nodes - 1, 4, n_modes)
        The same interpolation on each element as a cubic ``c0 + c1 xi + c2 xi^2 + c3 xi^3``
        in the local coordinate xi in [0, 1].
    coefficients : float64 (n_modes, 8)
        Exact first-order-hold recursion per mode and step (:func:`recursion_coefficients`).
    dt : float
        The step the coefficients are for [s].
    max_frequency_hz : float or None
        The frequency bound of ``modes = "auto"`` [Hz]; None for a given count.
    requested : int or None
        The case's ``modes`` (None = automatic).
    note : str
        What was chosen, for logs and summaries.
    """

    frequencies: np.ndarray
    damping_ratios: np.ndarray
    vectors: np.ndarray
    line_x: np.ndarray
    line_values: np.ndarray
    element_cubics: np.ndarray
    coefficients: np.ndarray
    dt: float
    max_frequency_hz: float | None
    requested: int | None
    note: str

    @property
    def n_modes(self) -> int:
        return int(self.frequencies.size)

    def observe(self, idx: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``H phi``, float64 (n_obs, n_modes), of an observation ``y = H u`` over the
        finite-element DOFs (:class:`~railbridge.integrate.base.Observation` rows): the
        observed quantity is then ``sum_n (H phi_n) q_n``."""
        return np.einsum("oj,ojm->om", weights, self.vectors[idx])


def recursion_coefficients(omega: np.ndarray, zeta: np.ndarray, dt: float) -> np.ndarray:
    """Exact one-step recursion of ``q'' + 2 zeta omega q' + omega^2 q = p(t)`` for a load
    linear over the step (first-order hold; Nigam and Jennings 1969, Chopra's Table 5.2.1):

        q_{i+1}  = A  q_i + B  q'_i + C  p_i + D  p_{i+1}
        q'_{i+1} = A' q_i + B' q'_i + C' p_i + D' p_{i+1}

    Returns float64 (n, 8): ``(A, B, C, D, A', B', C', D')`` per mode.  They come from the
    matrix exponential of the oscillator augmented with the load and its slope, so they hold
    for any damping (under-, critically and over-damped) and for omega = 0 alike;
    tests/test_modal_solver.py checks them against Chopra's closed forms.
    """
    import scipy.linalg

    out = np.empty((np.size(omega), 8))
    for n, (w, z) in enumerate(zip(np.atleast_1d(omega), np.atleast_1d(zeta))):
        # z = [q, q', p, p'] with p' constant over the step
        a = np.array([[0.0, 1.0, 0.0, 0.0],
                      [-w * w, -2.0 * z * w, 1.0, 0.0],
                      [0.0, 0.0, 0.0, 1.0],
                      [0.0, 0.0, 0.0, 0.0]])
        e = scipy.linalg.expm(a * dt)
        # p' = (p_{i+1} - p_i) / dt
        for r in range(2):
            out[n, 4 * r + 0] = e[r, 0]
            out[n, 4 * r + 1] = e[r, 1]
            out[n, 4 * r + 2] = e[r, 2] - e[r, 3] / dt
            out[n, 4 * r + 3] = e[r, 3] / dt
    return out


def hermite_cubics(line_x: np.ndarray, line_values: np.ndarray) -> np.ndarray:
    """Power-basis coefficients (n_el, 4, n_modes) of the Hermite interpolation of
    ``line_values`` on each element: with N1..N4 of :func:`~railbridge.fe.shape.hermite`,
    w0 N1 + t0 N2 + w1 N3 + t1 N4 = w0 + h t0 xi + (3 (w1 - w0) - h (2 t0 + t1)) xi^2
    + (2 (w0 - w1) + h (t0 + t1)) xi^3."""
    h = np.diff(line_x)[:, None]
    w0, t0 = line_values[:-1, 0, :], line_values[:-1, 1, :]
    w1, t1 = line_values[1:, 0, :], line_values[1:, 1, :]
    return np.ascontiguousarray(np.stack(
        [w0, h * t0, 3.0 * (w1 - w0) - h * (2.0 * t0 + t1), 2.0 * (w0 - w1) + h * (t0 + t1)], axis=1))


def eccentric_cubics(structure: Structure, vectors: np.ndarray, y: float) -> np.ndarray:
    """The modal line of a load at ``y`` [m] off the axis of a deck with torsion, (n_el, 4,
    n_modes): ``w + y phi`` of each mode on each element, the Hermite cubic of ``w``
    (:func:`hermite_cubics`) plus ``y`` times the linear ``phi`` (still a cubic of xi)."""
    x = np.asarray(structure.running_x, dtype=float)
    lines = np.zeros((x.size, 2, vectors.shape[1]))
    dofs = structure.running_dofs
    for j in range(2):
        ok = dofs[:, j] >= 0
        lines[ok, j, :] = vectors[dofs[ok, j], :]
    cubics = hermite_cubics(x, lines)
    if y == 0.0 or not structure.has_torsion:
        return cubics
    phi = np.zeros((x.size, vectors.shape[1]))
    ok = structure.twist_dofs >= 0
    phi[ok] = vectors[structure.twist_dofs[ok], :]
    cubics[:, 0, :] += y * phi[:-1]
    cubics[:, 1, :] += y * (phi[1:] - phi[:-1])
    return np.ascontiguousarray(cubics)


def _lowest_modes(structure: Structure, f_max: float | None, count: int | None) -> Modes:
    """The lowest ``count`` modes, or every mode up to ``f_max`` [Hz] (at least
    :data:`~railbridge.fe.structure.N_BENDING`)."""
    s = structure.system
    n_dof = s.n_dof
    if structure.blocks:  # a chain of decks: block by block, per deck
        from ..fe.chain import chain_modes

        return chain_modes(structure, f_max, count, _lowest_modes)
    if count is not None:
        if count > n_dof:
            raise CaseError(f"modes = {count}: the deck model has {n_dof} degrees of freedom, so at most {n_dof} modes",
                            key="analysis.modes")
        return eigenmodes(s.mass, s.stiffness, count)
    # a first guess from the computed modes (f_n ~ n^2 per span), doubled until f_max is passed
    f = structure.frequencies
    k = max(N_BENDING + 1, int(math.ceil(len(structure.bridge.spans) * math.sqrt(f_max / max(f[0], 1e-9)))) + 2)
    while True:
        k = min(k, n_dof)
        modes = eigenmodes(s.mass, s.stiffness, k)
        if modes.frequencies.size < k or modes.frequencies[-1] > f_max or k == n_dof:
            break
        k *= 2
    if modes.frequencies.size < k and modes.frequencies[-1] <= f_max:
        log.warning("modal solver: the eigen-solver converged %d modes, up to %.4g Hz, short of the %.4g Hz "
                    "of modes = \"auto\"; the filtered accelerations may be less accurate than validated",
                    modes.frequencies.size, modes.frequencies[-1], f_max)
    keep = max(N_BENDING, int(np.count_nonzero(modes.frequencies <= f_max)))
    keep = min(keep, modes.frequencies.size)
    return Modes(modes.frequencies[:keep], modes.vectors[:, :keep])


def modal_basis(structure: Structure, dt: float, modes: int | None = None, y: float = 0.0) -> ModalBasis:
    """The modal model of a bare-deck ``structure`` (built without track) for steps of ``dt``.

    Parameters
    ----------
    structure : Structure
        The finite-element deck (:func:`~railbridge.fe.structure.build_structure` without
        track): its mass, stiffness and damping matrices and its running line.
    dt : float
        Time step [s].
    modes : int, optional
        How many of the lowest modes; default ``"auto"``: every mode up to
        :func:`auto_max_frequency` of the structure's acceleration cut-off (without a track
        every mode is a deck bending mode), at least three.
    """
    if structure.track is not None:  # pragma: no cover - refused earlier (modal.scope)
        raise ValueError("the modal basis is that of the bare deck: build the structure without track")
    f_max = None if modes is not None else auto_max_frequency(structure.cutoff_hz, structure.has_torsion)
    m = _lowest_modes(structure, f_max, modes)
    zeta = modal_damping_ratios(structure.system, m)
    # the recursion assumes uncoupled modes: true for deck Rayleigh damping (C = alpha M + beta
    # K); measured off-diagonal terms of phi^T C phi are ~1e-16 of the diagonal
    cm = m.vectors.T @ (band_to_sparse(structure.system.damping) @ m.vectors)
    diag = np.abs(np.diag(cm))
    off = np.abs(cm - np.diag(np.diag(cm))).max(initial=0.0)
    if off > 1e-8 * max(float(diag.max(initial=0.0)), 1e-300):
        log.warning("modal solver: the damping couples the modes (largest off-diagonal %.3g of the diagonal's %.3g); "
                    "the coupling is left out", off, float(diag.max()))
    omega = 2 * np.pi * m.frequencies
    lines = np.zeros((structure.running_x.size, 2, m.frequencies.size))
    dofs = structure.running_dofs
    for j in range(2):
        ok = dofs[:, j] >= 0
        lines[ok, j, :] = m.vectors[dofs[ok, j], :]
    cubics = hermite_cubics(structure.running_x, lines) if y == 0.0 else eccentric_cubics(structure, m.vectors, y)
    line_x, cubics = compact_line(np.asarray(structure.running_x, dtype=float), cubics)  # a chain's joints
    multiple = AUTO_TORSION_CUTOFF_MULTIPLE if structure.has_torsion else AUTO_CUTOFF_MULTIPLE
    bound = (f"up to {f_max:.4g} Hz ({multiple:g} x the {structure.cutoff_hz:.4g} Hz cut-off)"
             if f_max is not None else "(given)")
    note = (f"{m.frequencies.size} modes {bound}, {m.frequencies[0]:.3f}-{m.frequencies[-1]:.2f} Hz, "
            f"damping {100 * zeta.min():.3g}-{100 * zeta.max():.3g} %")
    return ModalBasis(
        frequencies=np.asarray(m.frequencies, dtype=float),
        damping_ratios=np.asarray(zeta, dtype=float),
        vectors=np.ascontiguousarray(m.vectors),
        line_x=line_x,
        line_values=np.ascontiguousarray(lines),
        element_cubics=cubics,
        coefficients=recursion_coefficients(omega, zeta, dt),
        dt=float(dt),
        max_frequency_hz=f_max,
        requested=modes,
        note=note,
    )
