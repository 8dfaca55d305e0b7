"""The train models of ``[train] model``: what each one is, the data it needs, what it gives.

One table, read by the case (validation), the case reader, the run set-up, the guards and
the design check; adding a vehicle model is one entry here (and its block builder in
:func:`railbridge.interaction.vehicle_system.build_vehicle_system`).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["TrainModel", "TRAIN_MODELS", "train_model", "supported_models", "missing_data", "design_model"]


@dataclass(frozen=True)
class TrainModel:
    """One train model.

    Attributes
    ----------
    name : str
        The value of ``[train] model``.
    vehicles : bool
        The axles are vehicles in contact with the running surface (interaction: a contact
        law, the irregularity followed), not given moving forces.
    data : str or None
        The :class:`~railbridge.model.train.Train` attribute holding the data the model
        needs (``"vehicles"``: per-axle data; ``"cars"``: multibody cars), None for axle
        loads alone.
    needs : str
        The data, in words (``"vehicle data"``), with ``needs_detail`` what a train without
        them is (``"moving loads only"``) or what they are: error messages.
    remedy : str
        The train data that would let a train run as this model (error messages).
    car_bodies : bool
        The vehicles have car bodies, whose accelerations are recorded (EN 1990 A2.4.4.3
        passenger comfort); otherwise per-axle sprung masses (or none).
    fallback : str or None
        What a design train without the data runs as (``railbridge check`` runs the design
        trains in the case's model where they have the data).
    """

    name: str
    vehicles: bool
    data: str | None
    needs: str
    needs_detail: str
    remedy: str
    car_bodies: bool
    fallback: str | None

    def available(self, train) -> bool:
        """Whether ``train`` has the data this model needs."""
        return self.data is None or getattr(train, self.data) is not None


#: The train models, in the order the case-file documentation lists them.
TRAIN_MODELS: dict[str, TrainModel] = {m.name: m for m in (
    TrainModel("moving-loads", vehicles=False, data=None, needs="axle loads", needs_detail="", remedy="",
               car_bodies=False, fallback=None),
    TrainModel("sprung-mass", vehicles=True, data="vehicles", needs="vehicle data", needs_detail="moving loads only",
               remedy="a train file with wheel_mass, sprung_mass, stiffness, damping per axle", car_bodies=False,
               fallback="moving-loads"),
    TrainModel("multibody", vehicles=True, data="cars", needs="car data", needs_detail="car bodies, bogies, wheelsets",
               remedy="a train file with [[cars]] (library trains with cars: see `railbridge trains`)",
               car_bodies=True, fallback="sprung-mass"),
)}


def train_model(name: str) -> TrainModel:
    """The :class:`TrainModel` called ``name``; ValueError naming the valid ones."""
    try:
        return TRAIN_MODELS[name]
    except KeyError:
        raise ValueError(f"unknown train_model {name!r}; expected one of {', '.join(map(repr, TRAIN_MODELS))}") \
            from None


def supported_models(train) -> tuple[str, ...]:
    """The ``[train] model`` values ``train`` supports, in table order."""
    return tuple(name for name, m in TRAIN_MODELS.items() if m.available(train))


def missing_data(train, name: str) -> str | None:
    """Why ``train`` cannot run as model ``name`` (a sentence with the models it can run as,
    and the data it would need), or None when it can."""
    m = train_model(name)
    if m.available(train):
        return None
    others = " or ".join(f'"{n}"' for n in supported_models(train))
    return f"{train.name} has no {m.needs} ({m.needs_detail}): use model = {others}, or {m.remedy}"


def design_model(train, wanted: str) -> str:
    """The model a design train runs as in a case of model ``wanted``: ``wanted`` where the
    train has its data, else the first of its fallbacks that it has."""
    m = train_model(wanted)
    while not m.available(train):
        if m.fallback is None:  # only "moving-loads" has none, and it needs no data
            raise ValueError(f"{train.name} cannot run as train model {m.name!r}, which has no fallback")
        m = train_model(m.fallback)
    return m.name
