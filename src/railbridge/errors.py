"""Exceptions raised by railbridge.

Every error a user can cause derives from :class:`RailbridgeError`, so the command-line
interface can turn it into a one-paragraph message and a non-zero exit code instead of a
traceback.
"""

from __future__ import annotations

__all__ = ["RailbridgeError", "CaseError", "FieldError", "UnstableStepError", "NotImplementedFeatureError", "ResultFileError"]


class RailbridgeError(Exception):
    """Base class of all errors railbridge raises on purpose."""


class CaseError(RailbridgeError, ValueError):
    """Bad input: a case, train or study description that cannot be accepted.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    key : str, optional
        Dotted key path inside the file, e.g. ``"bridge.damping.alpha"``.
    source : str, optional
        File the value came from.
    """

    def __init__(self, message: str, *, key: str | None = None, source: str | None = None):
        self.key = key
        self.source = source
        self.detail = message
        where = []
        if source:
            where.append(str(source))
        if key:
            # command-line options and arguments are named as such, file keys as keys
            kind = "option" if key.startswith("-") else "argument" if key.isupper() else "key"
            where.append(f"{kind} '{key}'")
        prefix = (", ".join(where) + ": ") if where else ""
        super().__init__(prefix + message)


class FieldError(ValueError):
    """A model value that breaks a rule of its model: raised by the ``__post_init__`` of the
    model dataclasses (:mod:`railbridge.model`), where each physical rule is written once.

    A :class:`ValueError` (as every refusal of a model built from Python), that also says which
    value is at fault: ``key`` is its path relative to the table the model is read from, in
    case-file key names (``"overhangs[1]"``, ``"damping.ratio"``, ``"point_mass[0].x"``).  A
    case reader turns it into a :class:`CaseError` at the table's key path and file
    (:meth:`railbridge.tables.Table.building`).

    Parameters
    ----------
    key : str
        Key path of the value, relative to the model's table.
    message : str
        What is wrong and what was expected.
    """

    def __init__(self, key: str, message: str):
        # "step_kmh must be > 0" names its key already; "ratio: a damping ratio is ..." not
        super().__init__(message if message.startswith(key) else f"{key}: {message}")
        self.key, self.message = key, message

    def within(self, prefix: str) -> "FieldError":
        """The same error with ``key`` under ``prefix`` (a model that holds this one: a
        :class:`~railbridge.model.track.Rail` error under ``"rail"``)."""
        return FieldError(f"{prefix}.{self.key}", self.message)


class NotImplementedFeatureError(CaseError):
    """A valid option of the case-file format that this version does not implement yet."""


class ResultFileError(CaseError):
    """A result file railbridge reads back (``summary.json``, ``histories.nc``,
    ``envelope.csv``, ``study.json``, ...) that is truncated, corrupt or not railbridge's;
    ``source`` names it.  A :class:`ValueError` too, so that resuming treats such a file as
    missing (and computes what it held again)."""


class UnstableStepError(RailbridgeError, ValueError):
    """A time step above the stability limit of a conditionally stable integrator."""
