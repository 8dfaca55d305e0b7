"""Quick live validation checks for the report: the real solver against closed forms and
published benchmarks (about a second in all, with a warm numba cache).

References: ``../shared/reference/benchmarks.md`` (B1 Frýba moving force, B2 Yang & Yau /
Biggs sprung mass) and the reference study (f1 and the LM71 deflection of its viaduct).
The full validation is in ``docs/validation.md``, ``docs/track-validation.md`` and
``docs/interaction-validation.md``; these few checks show that the installed code still
reproduces its headline numbers.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..fe.static import lm71_deflection
from ..fe.structure import build_structure
from ..integrate import make_integrator
from ..integrate.base import Observation
from ..interaction.stepping import integrate_vehicles
from ..interaction.vehicle_system import vehicle_system
from ..io.case_file import parse_case
from ..model.analysis import Analysis, OutputPoint
from ..model.bridge import Bridge, RayleighDamping
from ..model.case import Case
from ..model.profile import Profile
from ..model.train import Train
from ..model.vehicles import Vehicles
from ..solve import run

__all__ = ["ValidationCheck", "validation_checks", "fryba_daf"]


@dataclass(frozen=True)
class ValidationCheck:
    """One comparison of railbridge against a reference value.

    Attributes
    ----------
    check : str
        What is compared.
    reference : float
        Reference value, in ``unit``.
    railbridge : float
        Value computed now, in ``unit``.
    unit : str
    error : float
        Relative error ``railbridge / reference - 1``.
    tolerance : float
        Allowed ``|error|`` (relative), with its reason in ``source``.
    passed : bool
    source : str
        Where the reference and the tolerance come from.
    """

    check: str
    reference: float
    railbridge: float
    unit: str
    error: float
    tolerance: float
    passed: bool
    source: str


def _compare(check, reference, value, unit, tolerance, source) -> ValidationCheck:
    error = float(value) / float(reference) - 1.0
    return ValidationCheck(check, float(reference), float(value), unit, error, tolerance,
                           bool(abs(error) <= tolerance), source)


# --- B1: Frýba's moving force -----------------------------------------------------------------


def fryba_daf(alpha: float, *, n_modes: int = 61, n_t: int = 20_001, free_vibration_periods: float = 1.0) -> float:
    """Mid-span dynamic amplification of a constant force crossing an undamped simply supported
    beam, from Frýba's series (benchmarks.md B1).

    While the force is on the span, mode j's coordinate is
    w0 [sin(j ω t) − (α/j) sin(ω_j t)] / (j² (j² − α²)), w0 = 2PL³/(π⁴EI), ω = πv/L,
    ω_j = j² ω1; after it has left (t > τ = L/v) each mode vibrates freely from its state at
    τ.  The maximum of w(L/2, t) is taken over the crossing and ``free_vibration_periods``
    first-mode periods after it, and divided by PL³/(48EI).  Computed for a unit beam
    (L = EI = m = P = 1, so ω1 = π²); 61 modes truncate the series by ~1e-6 of the static
    deflection.

    Parameters
    ----------
    alpha : float
        Speed parameter α = v / (2 f1 L), not 1 exactly (the series' resonant limit).
    """
    w1 = math.pi**2
    v = alpha * w1 / math.pi  # alpha = v / (2 f1 L) with f1 = w1 / 2 pi, L = 1
    tau = 1.0 / v
    t = np.linspace(0.0, tau + free_vibration_periods * 2.0 * math.pi / w1, n_t)
    j = np.arange(1, n_modes + 1, 2, dtype=float)[:, None]  # even modes vanish at mid-span
    wj, W = j * j * w1, j * math.pi * v
    w0 = 2.0 / math.pi**4
    amp = w0 / (j * j * (j * j - alpha**2))

    def forced(s):  # q_j and q_j' while the force is on the span
        q = amp * (np.sin(W * s) - alpha / j * np.sin(wj * s))
        return q, amp * (W * np.cos(W * s) - alpha / j * wj * np.cos(wj * s))

    q_tau, qd_tau = forced(np.array([tau]))
    s = np.clip(t - tau, 0.0, None)[None, :]
    q = np.where(t[None, :] <= tau, forced(t[None, :])[0], q_tau * np.cos(wj * s) + qd_tau / wj * np.sin(wj * s))
    sign = np.where((j[:, 0] // 2) % 2 == 0, 1.0, -1.0)  # sin(j pi / 2) for odd j
    return float((sign @ q).max() / (1.0 / 48.0))


# the reference viaduct's section (any beam would do for B1)
_L, _E, _I, _MASS = 23.5, 40e9, 0.4835, 21080.0


def _b1_checks(alphas=(0.5, 0.615)) -> list[ValidationCheck]:
    n_el = 20
    bridge = Bridge((_L,), _E, _I, _MASS, RayleighDamping(0.0, 0.0), element_length=_L / n_el)
    structure = build_structure(bridge)
    f1_exact = math.pi / (2 * _L**2) * math.sqrt(_E * _I / _MASS)
    # benchmarks.md: dt <= 1/20 of the highest retained mode's period; mode 5 is the highest
    # that matters at mid-span (modes >= 7 hold 0.06 % of the response), see docs/validation.md
    dt = 1.0 / (20.0 * float(structure.frequencies[4]))
    P = 100e3
    w_static = P * _L**3 / (48 * _E * _I)
    out = []
    for alpha in alphas:
        v = alpha * 2.0 * f1_exact * _L
        case = Case("B1", bridge, Train("force", np.array([0.0]), np.array([P])),
                    Analysis(dt=dt, speeds_kmh=(v * 3.6,), free_vibration=1.0 / f1_exact),
                    (OutputPoint("mid", _L / 2),))
        r = run(case, v * 3.6)
        daf = float(np.max(r.displacement[:, 0])) / w_static
        out.append(_compare(
            f"B1 Frýba moving force: mid-span DAF at α = {alpha:g}", fryba_daf(alpha), daf, "-", 5e-3,
            "Frýba, Vibration of Solids and Structures under Moving Loads (1972), ch. 1: undamped series "
            "solution, summed here; tolerance ±0.5 % for ≥ 20 elements and dt ≤ 1/20 of the highest retained "
            "mode's period",
        ))  # fmt: skip
    return out


# --- B2: sprung mass (Yang & Yau 1997; Biggs 1964) ---------------------------------------------

_B2 = dict(L=25.0, E=2.87e9, I=2.90, m=2303.0, Mv=5750.0, kv=1595e3, v=100 / 3.6)
_B2_MAX_W, _B2_ACC_MAX, _B2_ACC_MIN = 2.4073e-3, 0.1422, -0.1480


def _b2_checks() -> list[ValidationCheck]:
    p = _B2
    bridge = Bridge((p["L"],), p["E"], p["I"], p["m"], RayleighDamping(0.0, 0.0), element_length=p["L"] / 40)
    s = build_structure(bridge)
    vehicles = Vehicles(np.array([0.0]), np.array([p["Mv"]]), np.array([p["kv"]]), np.array([0.0]))
    vs = vehicle_system(s.system, s.running_dofs, vehicles)
    idx, w = s.observe("deck", p["L"] / 2)
    dt = 1e-3
    h = integrate_vehicles(make_integrator("newmark", {}), vs, s.running_x, s.running_dofs, np.array([0.0]),
                           p["v"], Profile.none(), dt, int(round(p["L"] / p["v"] / dt)), Observation(idx, w))
    acc = h.sprung_acceleration[:, 0]
    src = ("Yang & Yau, J. Struct. Eng. 123(11), 1997; Biggs, Introduction to Structural Dynamics (1964), §8.5; "
           "reference values converged with 20 modes; tolerance ±1 % on the deflection, ±3 % on the vehicle "
           "acceleration")
    return [
        _compare("B2 sprung mass: max mid-span deflection", _B2_MAX_W, h.displacement[:, 0].max(), "m", 0.01, src),
        _compare("B2 sprung mass: max vehicle acceleration", _B2_ACC_MAX, acc.max(), "m/s^2", 0.03, src),
        _compare("B2 sprung mass: min vehicle acceleration", _B2_ACC_MIN, acc.min(), "m/s^2", 0.03, src),
    ]


# --- the reference viaduct ---------------------------------------------------------------------


def _viaduct_checks() -> list[ValidationCheck]:
    text = (resources.files("railbridge") / "examples" / "reference-viaduct.toml").read_text(encoding="utf-8")
    case = parse_case(tomllib.loads(text), source="example reference-viaduct")
    b = case.bridge
    s = build_structure(b)
    span = b.spans[0]
    f1 = math.pi / (2 * span**2) * math.sqrt(b.EI / b.mass)
    x = case.outputs[0].x
    return [
        _compare("reference viaduct: f1 against π/(2L²)·√(EI/m)", f1, s.frequencies[0], "Hz", 1e-3,
                 "closed form (Euler–Bernoulli); 0.1 % covers the default mesh's discretisation error"),
        _compare(f"reference viaduct: LM71 deflection at x = {x:g} m", 23.04e-3, lm71_deflection(s, x).deflection, "m",
                 0.05 / 23.04,
                 "reference study (23.04 mm); 0.05 mm covers its rounding and the 0.02 m placement grid"),
    ]


def validation_checks() -> list[ValidationCheck]:
    """Run the quick validation checks now and return their outcomes.

    B1 (moving force at α = 0.5 and 0.615, the peak of the DAF), B2 (sprung mass: deflection
    and vehicle accelerations) and the reference viaduct's f1 and LM71 deflection.
    """
    return [*_b1_checks(), *_b2_checks(), *_viaduct_checks()]
