"""Planar multibody cars: car bodies on bogies, bogies on wheelsets (10 DOF a conventional car).

Each car body is a rigid beam with bounce ``z`` and pitch ``theta`` at its centre of gravity;
it rests on two bogies through the secondary suspension (a spring ``k2`` and a dashpot ``c2``
at each bogie centre).  Each bogie (bounce, pitch at its centre) rests on two wheelsets
through the primary suspension (``k1``, ``c1`` at each axle).  A wheelset has one DOF, its
bounce, and is in contact with the rail.  Articulated (Jacobs) formations share a bogie
between two bodies.  Data: ``../shared/reference/vehicles.md``.

Conventions: positions ``x`` [m] are distances *behind* the train's first axle (those of
:class:`~railbridge.model.train.Train`); displacements are positive downward; a pitch
``theta`` is positive nose-down, so a point ``d`` ahead of the centre of gravity moves
``z + d theta``.  Displacements are measured from the static equilibrium of the train on
level rigid track: gravity then enters only as the static axle loads on the wheelsets (the
suspensions are preloaded), which :meth:`Cars.static_loads` finds from the statics of the
whole formation (the lever rule for a conventional car, a chain for an articulated one).

The secondary suspension of a shared bogie is split equally between the two body ends that
rest on it (each end carries ``k2 / 2``, ``c2 / 2`` of its own car's values): the planar
model has no articulation joint, so the two bodies are coupled only through the bogie.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .vehicles import GRAVITY, Vehicles

__all__ = ["Cars", "CarMatrices", "BODY_POINTS"]

#: Names of the car-body points whose acceleration is recorded (EN 1990 A2.4.4.3: the
#: vertical acceleration in the coach), per body in this order.
BODY_POINTS = ("front bogie", "centre", "rear bogie")

_BOGIE_FIELDS = (  # name, unit, zero allowed
    ("bogie_x", "m", True),
    ("bogie_mass", "kg", False),
    ("bogie_pitch_inertia", "kg m^2", False),
    ("wheelbase", "m", False),
    ("wheelset_mass", "kg", False),
    ("primary_stiffness", "N/m", False),
    ("primary_damping", "N s/m", True),
)
_BODY_FIELDS = (
    ("body_x", "m", True),
    ("body_mass", "kg", False),
    ("body_pitch_inertia", "kg m^2", False),
)
_LINK_FIELDS = (("secondary_stiffness", "N/m", False), ("secondary_damping", "N s/m", True))


def _array(values, what: str, shape_ndim: int, dtype=np.float64) -> np.ndarray:
    try:
        a = np.array(values, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be numeric: {exc}") from None
    if a.ndim != shape_ndim:
        raise ValueError(f"{what} must be a {shape_ndim}-D array, got shape {a.shape}")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be finite")
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class CarMatrices:
    """The vehicles' own equations, ``M a + C v + K u = P - B lambda``.

    Attributes
    ----------
    mass, damping, stiffness : float64 (n_v, n_v)
        Symmetric matrices of the vehicle DOFs [kg, N s/m, N/m; kg m^2 ... for pitch].
    wheel_dofs : int64 (n_axles,)
        Local DOF of each wheelset, in axle order.
    kind : tuple of str (n_v,)
        ``"wheelset"``, ``"bogie z"``, ``"bogie theta"``, ``"body z"``, ``"body theta"``.
    points : int64 (n_points, 2), float64 (n_points, 2)
        ``point_idx``/``point_w``: body point ``p`` moves ``sum(point_w[p] * u[point_idx[p]])``
        (:data:`BODY_POINTS` per body).
    point_x : float64 (n_points,)
        Where those points are [m behind the train's first axle].
    rest : float64 (n_v, n_axles)
        Static displacement of every vehicle DOF per unit displacement of each wheelset (the
        suspensions at rest): how the train stands on uneven ground.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    wheel_dofs: np.ndarray
    kind: tuple[str, ...]
    point_idx: np.ndarray
    point_w: np.ndarray
    point_x: np.ndarray
    rest: np.ndarray

    @property
    def bandwidth(self) -> int:
        """Half-bandwidth of the vehicle matrices in their DOF order."""
        nz = np.nonzero((self.mass != 0) | (self.damping != 0) | (self.stiffness != 0))
        return int(np.max(np.abs(nz[0] - nz[1]))) if nz[0].size else 0

    @property
    def wheel_mass(self) -> np.ndarray:
        """float64 (n_axles,): the wheelset masses [kg]."""
        return np.diag(self.mass)[self.wheel_dofs]

    def static_loads(self) -> np.ndarray:
        """Static axle loads [N], float64 (n_axles,): the wheelset reactions of the vehicles
        standing on level rigid track under gravity (``g`` = 9.81 m/s^2 on every bounce DOF;
        pitch DOFs are at the centres of gravity)."""
        n = self.mass.shape[0]
        w = self.wheel_dofs
        other = np.setdiff1d(np.arange(n), w)
        grav = np.zeros(n)
        bounce = np.array([not k.endswith("theta") for k in self.kind])
        grav[bounce] = np.diag(self.mass)[bounce] * GRAVITY
        u = np.zeros(n)
        u[other] = np.linalg.solve(self.stiffness[np.ix_(other, other)], grav[other])
        return grav[w] - self.stiffness[w] @ u


@dataclass(frozen=True, eq=False)
class Cars:
    """The planar multibody vehicles of a train (module docstring).

    Parameters
    ----------
    bogie_x : float64 (n_bogies,)
        Bogie centres [m behind the train's first axle], increasing.
    bogie_mass, bogie_pitch_inertia : float64 (n_bogies,)
        [kg], [kg m^2], > 0.
    wheelbase : float64 (n_bogies,)
        Distance between the two wheelsets of the bogie [m], > 0.
    wheelset_mass : float64 (n_bogies,)
        Mass of each wheelset of the bogie [kg], > 0.
    primary_stiffness, primary_damping : float64 (n_bogies,)
        Primary suspension per axle [N/m] (> 0), [N s/m] (>= 0), planar values.
    body_x : float64 (n_bodies,)
        Centre of gravity of each body [m behind the train's first axle].
    body_mass, body_pitch_inertia : float64 (n_bodies,)
        [kg], [kg m^2] about the centre of gravity, > 0.
    body_bogies : int64 (n_bodies, 2)
        Front and rear bogie of each body (indices into the bogie arrays); a bogie carries one
        or two bodies (two: articulated).
    secondary_stiffness, secondary_damping : float64 (n_bodies, 2)
        Secondary suspension between each body and its front / rear bogie [N/m] (> 0),
        [N s/m] (>= 0): the connection's value (half the bogie's on a shared bogie, see the
        module docstring).
    labels : tuple of str (n_bodies,)
        Car names for reports ("C1", "power car 1", ...).
    estimate : str, optional
        Non-empty (one line) when the data are estimates; printed with every result.
    """

    bogie_x: np.ndarray
    bogie_mass: np.ndarray
    bogie_pitch_inertia: np.ndarray
    wheelbase: np.ndarray
    wheelset_mass: np.ndarray
    primary_stiffness: np.ndarray
    primary_damping: np.ndarray
    body_x: np.ndarray
    body_mass: np.ndarray
    body_pitch_inertia: np.ndarray
    body_bogies: np.ndarray
    secondary_stiffness: np.ndarray
    secondary_damping: np.ndarray
    labels: tuple[str, ...] = ()
    estimate: str = ""

    def __post_init__(self):
        nb_ = None
        for name, unit, zero_ok in _BOGIE_FIELDS:
            a = _array(getattr(self, name), f"Cars.{name}", 1)
            nb_ = a.size if nb_ is None else nb_
            if a.size != nb_:
                raise ValueError(f"Cars.{name} has {a.size} values, expected one per bogie ({nb_})")
            if name != "bogie_x":
                bad = a < 0 if zero_ok else a <= 0
                if np.any(bad):
                    i = int(np.argmax(bad))
                    raise ValueError(f"Cars.{name}[{i}] must be {'>= 0' if zero_ok else '> 0'} {unit}, got {a[i]!r}")
            object.__setattr__(self, name, a)
        if nb_ == 0:
            raise ValueError("Cars needs at least one bogie")
        if np.any(np.diff(self.bogie_x) <= 0):
            i = int(np.argmax(np.diff(self.bogie_x) <= 0)) + 1
            raise ValueError(f"Cars.bogie_x must increase: bogie_x[{i}] = {self.bogie_x[i]!r} m")
        nbody = None
        for name, unit, _zero_ok in _BODY_FIELDS:  # body_x, the one that may be 0, is not sign-checked
            a = _array(getattr(self, name), f"Cars.{name}", 1)
            nbody = a.size if nbody is None else nbody
            if a.size != nbody:
                raise ValueError(f"Cars.{name} has {a.size} values, expected one per body ({nbody})")
            if name != "body_x" and np.any(a <= 0):
                i = int(np.argmax(a <= 0))
                raise ValueError(f"Cars.{name}[{i}] must be > 0 {unit}, got {a[i]!r}")
            object.__setattr__(self, name, a)
        if nbody == 0:
            raise ValueError("Cars needs at least one body")
        bb = _array(self.body_bogies, "Cars.body_bogies", 2, dtype=np.int64)
        if bb.shape != (nbody, 2):
            raise ValueError(f"Cars.body_bogies must have shape ({nbody}, 2), got {bb.shape}")
        if np.any((bb < 0) | (bb >= nb_)):
            raise ValueError(f"Cars.body_bogies must index the {nb_} bogies, got {bb.tolist()}")
        if np.any(bb[:, 0] >= bb[:, 1]):
            i = int(np.argmax(bb[:, 0] >= bb[:, 1]))
            raise ValueError(f"body {i}: its front bogie must be ahead of its rear bogie, got bogies {bb[i].tolist()}")
        carried = np.bincount(bb.ravel(), minlength=nb_)
        if np.any(carried == 0) or np.any(carried > 2):
            j = int(np.argmax((carried == 0) | (carried > 2)))
            raise ValueError(f"bogie {j} carries {carried[j]} bodies; a bogie carries one body, or two (articulated)")
        object.__setattr__(self, "body_bogies", bb)
        for name, unit, zero_ok in _LINK_FIELDS:
            a = _array(getattr(self, name), f"Cars.{name}", 2)
            if a.shape != (nbody, 2):
                raise ValueError(f"Cars.{name} must have shape ({nbody}, 2), got {a.shape}")
            bad = a < 0 if zero_ok else a <= 0
            if np.any(bad):
                i, j = np.argwhere(bad)[0]
                raise ValueError(f"Cars.{name}[{i}, {j}] must be {'>= 0' if zero_ok else '> 0'} {unit}, got {a[i, j]!r}")
            object.__setattr__(self, name, a)
        labels = tuple(self.labels) or tuple(f"car {i + 1}" for i in range(nbody))
        if len(labels) != nbody or not all(isinstance(s, str) for s in labels):
            raise ValueError(f"Cars.labels must be {nbody} strings, got {self.labels!r}")
        object.__setattr__(self, "labels", labels)
        if not isinstance(self.estimate, str) or "\n" in self.estimate:
            raise ValueError(f"Cars.estimate must be a one-line string, got {self.estimate!r}")
        object.__setattr__(self, "estimate", self.estimate.strip())
        offs = self.axle_offsets
        if np.any(np.diff(offs) <= 0):
            i = int(np.argmax(np.diff(offs) <= 0)) + 1
            raise ValueError(
                f"axles {i} and {i + 1} of the cars overlap or are out of order ({offs[i - 1]:g} m, {offs[i]:g} m): "
                f"check the bogie positions and wheelbases"
            )

    # ---------------------------------------------------------------- geometry
    @property
    def n_bodies(self) -> int:
        return int(self.body_mass.size)

    @property
    def n_bogies(self) -> int:
        return int(self.bogie_mass.size)

    @property
    def n_axles(self) -> int:
        return 2 * self.n_bogies

    @property
    def n_dof(self) -> int:
        """Vehicle DOFs: 2 per body, 2 per bogie, 1 per wheelset."""
        return 2 * self.n_bodies + 2 * self.n_bogies + self.n_axles

    @property
    def axle_offsets(self) -> np.ndarray:
        """float64 (n_axles,): the wheelsets [m behind the train's first axle], the front one
        of each bogie first."""
        h = 0.5 * self.wheelbase
        return np.column_stack([self.bogie_x - h, self.bogie_x + h]).ravel()

    @property
    def shared_bogies(self) -> np.ndarray:
        """bool (n_bogies,): the bogies that carry two bodies (articulated)."""
        return np.bincount(self.body_bogies.ravel(), minlength=self.n_bogies) == 2

    @property
    def body_points_x(self) -> np.ndarray:
        """float64 (n_bodies, 3): where body accelerations are recorded [m] (:data:`BODY_POINTS`)."""
        f = self.bogie_x[self.body_bogies[:, 0]]
        r = self.bogie_x[self.body_bogies[:, 1]]
        return np.column_stack([f, 0.5 * (f + r), r])

    # ---------------------------------------------------------------- equations
    def matrices(self) -> CarMatrices:
        """The vehicles' matrices, DOFs ordered along the train (small bandwidth)."""
        return self._matrices

    @functools.cached_property
    def _matrices(self) -> CarMatrices:
        # DOFs sorted by their position along the train: a body's DOFs sit between its bogies',
        # a bogie's between its wheelsets' (half-bandwidth 4 for conventional and articulated cars)
        items = []  # (x, tiebreak, kind, owner)
        for j, xb in enumerate(self.bogie_x):
            items.append((xb, 1, "bogie", j))
        for k, xa in enumerate(self.axle_offsets):
            items.append((xa, 0, "wheelset", k))
        for i in range(self.n_bodies):
            xc = 0.5 * (self.bogie_x[self.body_bogies[i, 0]] + self.bogie_x[self.body_bogies[i, 1]])
            items.append((xc, 2, "body", i))
        items.sort(key=lambda it: (it[0], it[1]))
        dof: dict[tuple[str, int], int] = {}
        kind: list[str] = []
        for _, _, what, owner in items:
            dof[(what, owner)] = len(kind)
            if what == "wheelset":
                kind.append("wheelset")
            else:
                kind += [f"{what} z", f"{what} theta"]
        n = len(kind)
        M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))

        def point(what, owner, x_ref, x):
            """(dofs, weights) of the vertical displacement at ``x`` of a rigid body."""
            d = dof[(what, owner)]
            if what == "wheelset":
                return (d,), (1.0,)
            return (d, d + 1), (1.0, x_ref - x)  # d ahead of the reference: z + d theta

        def link(a, b, k, c):
            # a spring-dashpot between two points: k e e^T on the (at most 4) DOFs it joins
            (ia, wa), (ib, wb) = a, b
            e = list(zip(ia, wa)) + [(i, -w) for i, w in zip(ib, wb)]
            for i, wi in e:
                for j, wj in e:
                    K[i, j] += k * wi * wj
                    C[i, j] += c * wi * wj

        for j in range(self.n_bogies):
            d = dof[("bogie", j)]
            M[d, d], M[d + 1, d + 1] = self.bogie_mass[j], self.bogie_pitch_inertia[j]
            for k in (2 * j, 2 * j + 1):
                w = dof[("wheelset", k)]
                M[w, w] = self.wheelset_mass[j]
                link(point("bogie", j, self.bogie_x[j], self.axle_offsets[k]), point("wheelset", k, 0, 0),
                     self.primary_stiffness[j], self.primary_damping[j])
        pidx, pw = [], []
        for i in range(self.n_bodies):
            d = dof[("body", i)]
            M[d, d], M[d + 1, d + 1] = self.body_mass[i], self.body_pitch_inertia[i]
            for end in (0, 1):
                j = int(self.body_bogies[i, end])
                link(point("body", i, self.body_x[i], self.bogie_x[j]), point("bogie", j, self.bogie_x[j], self.bogie_x[j]),
                     self.secondary_stiffness[i, end], self.secondary_damping[i, end])
            for xp in self.body_points_x[i]:
                ii, ww = point("body", i, self.body_x[i], xp)
                pidx.append(ii)
                pw.append(ww)
        wheels = np.array([dof[("wheelset", k)] for k in range(self.n_axles)], dtype=np.int64)
        # at rest on uneven ground: K_oo u_o = -K_ow u_w (the rigid-body modes follow the wheels)
        other = np.setdiff1d(np.arange(n), wheels)
        rest = np.zeros((n, wheels.size))
        rest[wheels, np.arange(wheels.size)] = 1.0
        rest[other] = np.linalg.solve(K[np.ix_(other, other)], -K[np.ix_(other, wheels)])
        return CarMatrices(
            M, C, K, wheels, tuple(kind), np.array(pidx, dtype=np.int64), np.array(pw), self.body_points_x.ravel(), rest
        )

    def static_loads(self) -> np.ndarray:
        """Static axle loads [N], float64 (n_axles,): the wheelset reactions of the formation
        standing on level rigid track under gravity (``g`` = 9.81 m/s^2)."""
        return self.matrices().static_loads()

    def per_axle(self) -> Vehicles:
        """The per-axle sprung-mass equivalent (ERRI D214 simplified form, vehicles.md):
        ``M_w`` = wheelset mass, ``M_v = P / g - M_w`` (for a conventional car with a centred
        body ``(body + 2 bogies) / 4``), ``k_v = k1``, ``c_v = c1``."""
        mw = np.repeat(self.wheelset_mass, 2)
        return Vehicles(
            wheel_mass=mw,
            # rounded to 1 mg: axles of equal data stay one axle type despite the statics' rounding
            sprung_mass=np.round(self.static_loads() / GRAVITY - mw, 6),
            stiffness=np.repeat(self.primary_stiffness, 2),
            damping=np.repeat(self.primary_damping, 2),
            estimate=self.estimate,
        )

    def body_frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz] of the undamped formation with the wheelsets held, lowest
        first (body bounce and pitch, then bogie modes), float64 (n_dof - n_axles,)."""
        import scipy.linalg

        m = self.matrices()
        other = np.setdiff1d(np.arange(m.mass.shape[0]), m.wheel_dofs)
        lam = scipy.linalg.eigh(m.stiffness[np.ix_(other, other)], m.mass[np.ix_(other, other)], eigvals_only=True)
        return np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)

    def describe(self) -> str:
        """A short multi-line summary: formation, masses, suspension frequencies, estimate."""
        f = self.body_frequencies_hz()
        shared = int(self.shared_bogies.sum())
        lines = [
            f"multibody cars: {self.n_bodies} bodies, {self.n_bogies} bogies ({shared} shared), "
            f"{self.n_axles} wheelsets, {self.n_dof} DOFs; lowest frequencies with the wheelsets held: "
            + ", ".join(f"{x:.2f}" for x in f[:3]) + " Hz"
        ]
        p = self.static_loads()
        for i, lab in enumerate(self.labels):
            jf, jr = self.body_bogies[i]
            lines.append(
                f"  {lab}: body {self.body_mass[i]:g} kg, I = {self.body_pitch_inertia[i]:.4g} kg m2, "
                f"bogies at {self.bogie_x[jf]:.3f} / {self.bogie_x[jr]:.3f} m"
                f"{' (front shared)' if self.shared_bogies[jf] else ''}{' (rear shared)' if self.shared_bogies[jr] else ''}, "
                f"k2 = {self.secondary_stiffness[i, 0]:.4g} / {self.secondary_stiffness[i, 1]:.4g} N/m, "
                f"c2 = {self.secondary_damping[i, 0]:.4g} / {self.secondary_damping[i, 1]:.4g} N s/m (front / rear); "
                f"axle loads {p[2 * jf] / 1e3:.1f}, {p[2 * jf + 1] / 1e3:.1f} / {p[2 * jr] / 1e3:.1f}, "
                f"{p[2 * jr + 1] / 1e3:.1f} kN"
            )
        if self.estimate:
            lines.append(f"  estimate: {self.estimate}")
        return "\n".join(lines)

    def __eq__(self, other):
        if not isinstance(other, Cars):
            return NotImplemented
        names = [f for f, _, _ in _BOGIE_FIELDS + _BODY_FIELDS + _LINK_FIELDS] + ["body_bogies"]
        return (
            self.labels == other.labels and self.estimate == other.estimate
            and all(np.array_equal(getattr(self, n), getattr(other, n)) for n in names)
        )

    def __hash__(self):
        return hash((self.labels, self.estimate, self.bogie_x.tobytes(), self.body_mass.tobytes()))
