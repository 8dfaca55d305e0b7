"""Reading validated values out of parsed TOML tables, with errors that say where.

Every file reader (case files, train files, study files) walks its tables with a
:class:`Table`, which records the keys it consumed so :meth:`Table.finish` can refuse the
unknown ones, naming the allowed keys.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, Literal, overload

from .errors import CaseError, FieldError, NotImplementedFeatureError

__all__ = ["Table", "check_number", "did_you_mean"]


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def did_you_mean(given: str, allowed: Iterable[str], cutoff: float = 0.6) -> str:
    """`` — did you mean 'x'?`` for the allowed name closest to ``given`` (difflib ratio >= 0.6,
    compared case-insensitively, so ``spanz``, ``Spans`` and ``lod`` find ``spans``, ``load``),
    else ``""``."""
    allowed = [str(a) for a in allowed]
    by_lower = {a.lower(): a for a in allowed}
    match = difflib.get_close_matches(str(given).lower(), list(by_lower), n=1, cutoff=cutoff)
    return f" — did you mean '{by_lower[match[0]]}'?" if match else ""


class Table:
    """A view of one TOML table at a key path.

    Parameters
    ----------
    data : dict
        The parsed table.
    path : str
        Its dotted key path ("" for the top level).
    source : str or None
        File name, for messages.
    """

    def __init__(self, data: Any, path: str = "", source: str | None = None):
        if not isinstance(data, dict):
            raise CaseError(f"expected a table, got {type(data).__name__} {data!r}", key=path or None, source=source)
        self.data = data
        self.path = path
        self.source = source
        self._used: set[str] = set()

    # -- errors ---------------------------------------------------------------------------
    def error(self, key: str | None, message: str) -> CaseError:
        """A CaseError located at ``key`` of this table."""
        return CaseError(message, key=_join(self.path, key) if key else (self.path or None), source=self.source)

    @contextmanager
    def building(self, at: str | None = None) -> Iterator[None]:
        """Build models from this table's values inside: the rules are the models' own
        (``__post_init__``); a :class:`~railbridge.errors.FieldError` becomes a
        :class:`CaseError` at this table's path plus the error's key, in this file (an item
        ``key[i]`` of a key given as one value for all items at ``key``), any other
        :class:`ValueError` (a rule without a key) one at this table.  ``at``: the keys of
        the model are those of this table's sub-table ``at``."""
        try:
            yield
        except CaseError:
            raise
        except FieldError as exc:
            key, _, rest = exc.key.partition("[")
            data = self.data.get(at, {}) if at else self.data
            if rest and isinstance(data, dict) and key in data and not isinstance(data[key], list):
                # one value for every item (``support_stiffness = 1e9``): the key names it
                key += rest.partition("]")[2]
            else:
                key = exc.key
            raise self.error(_join(at or "", key), exc.message) from None
        except ValueError as exc:
            raise self.error(at, str(exc)) from None

    # -- access ---------------------------------------------------------------------------
    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ..., *, required: bool = False) -> Any:
        self._used.add(key)
        if key in self.data:
            return self.data[key]
        if required or default is ...:
            # a typo of a required key is reported as such, not as a missing key; only a close
            # one (ratio 0.8: 'spanz', 'lod'), as another valid key may not be read yet ('track'
            # is 0.6 from 'train')
            typo = next((k for k in self.data if k not in self._used and did_you_mean(k, [key], 0.8)), None)
            if typo is not None:
                raise self.error(typo, f"unknown key '{typo}'{did_you_mean(typo, [key])}; '{key}' is required")
            raise self.error(key, "this key is required")
        return default

    @overload
    def sub(self, key: str, *, required: Literal[True]) -> "Table": ...
    @overload
    def sub(self, key: str, *, required: bool = False) -> "Table | None": ...

    def sub(self, key: str, *, required: bool = False) -> "Table | None":
        """The sub-table ``key`` (None when absent and not required)."""
        if key not in self.data and not required:
            self._used.add(key)
            return None
        return Table(self.raw(key, required=True), _join(self.path, key), self.source)

    # ``default=None`` makes a key optional: the value is then None when the key is absent
    # (the overloads say so to the type checker); any other default is returned as is.
    @overload
    def string(self, key: str, default: None, *, choices: Iterable[str] | None = None) -> str | None: ...
    @overload
    def string(self, key: str, default: str = ..., *, choices: Iterable[str] | None = None) -> str: ...

    def string(self, key: str, default: Any = ..., *, choices: Iterable[str] | None = None) -> str | None:
        v = self.raw(key, default)
        if v is None and default is None:
            return None
        if not isinstance(v, str):
            raise self.error(key, f"expected a string, got {v!r}")
        if choices is not None:
            choices = tuple(choices)
            if v not in choices:
                raise self.error(
                    key, f"unknown value {v!r}{did_you_mean(v, choices)}; expected one of {', '.join(repr(c) for c in choices)}"
                )
        return v

    @overload
    def number(self, key: str, default: None, *, unit: str = "", positive: bool = False,
               minimum: float | None = None, maximum: float | None = None) -> float | None: ...
    @overload
    def number(self, key: str, default: float = ..., *, unit: str = "", positive: bool = False,
               minimum: float | None = None, maximum: float | None = None) -> float: ...

    def number(
        self,
        key: str,
        default: Any = ...,
        *,
        unit: str = "",
        positive: bool = False,
        minimum: float | None = None,
        maximum: float | None = None,
    ) -> float | None:
        v = self.raw(key, default)
        if v is None and default is None:
            return None
        return check_number(v, self.error, key, unit=unit, positive=positive, minimum=minimum, maximum=maximum)

    @overload
    def numbers(self, key: str, default: None, *, unit: str = "", positive: bool = False) -> tuple[float, ...] | None: ...
    @overload
    def numbers(self, key: str, default: Any = ..., *, unit: str = "", positive: bool = False) -> tuple[float, ...]: ...

    def numbers(self, key: str, default: Any = ..., *, unit: str = "", positive: bool = False) -> tuple[float, ...] | None:
        """A number or a non-empty array of numbers, as a tuple."""
        v = self.raw(key, default)
        if v is None and default is None:
            return None
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            v = [v]
        if not isinstance(v, list) or not v:
            raise self.error(key, f"expected a number or a non-empty array of numbers [{unit}], got {v!r}")
        return tuple(
            check_number(x, self.error, f"{key}[{i}]", unit=unit, positive=positive) for i, x in enumerate(v)
        )

    @overload
    def integer(self, key: str, default: None, *, minimum: int | None = None) -> int | None: ...
    @overload
    def integer(self, key: str, default: int = ..., *, minimum: int | None = None) -> int: ...

    def integer(self, key: str, default: Any = ..., *, minimum: int | None = None) -> int | None:
        """An integer (``true``/``false`` and floats such as ``2.0`` are refused)."""
        v = self.raw(key, default)
        if v is None and default is None:
            return None
        if isinstance(v, bool) or not isinstance(v, int) or (minimum is not None and v < minimum):
            at_least = f" >= {minimum}" if minimum is not None else ""
            raise self.error(key, f"must be an integer{at_least}, got {v!r}")
        return v

    def tables(self, key: str) -> list["Table"]:
        """An array of tables (``[[key]]``), possibly empty."""
        v = self.raw(key, [])
        if isinstance(v, dict):
            v = [v]
        if not isinstance(v, list):
            raise self.error(key, f"expected an array of tables, got {v!r}")
        return [Table(t, f"{_join(self.path, key)}[{i}]", self.source) for i, t in enumerate(v)]

    def allow(self, *keys: str) -> None:
        """Count ``keys`` as known (listed as allowed by :meth:`finish`) without reading them."""
        self._used.update(keys)

    def check_keys(self, allowed: Iterable[str], *, not_implemented: Mapping[str, str] | None = None) -> None:
        """Refuse unknown keys up front, before any value is read.

        The table's keys are checked in file order: the first one in ``not_implemented``
        raises :class:`~railbridge.errors.NotImplementedFeatureError` with the mapped message,
        the first one outside ``allowed`` a :class:`CaseError` listing ``allowed`` in the
        order given.  The allowed keys then count as known for :meth:`finish`.
        """
        allowed = tuple(allowed)
        for key in self.data:
            if not_implemented and key in not_implemented:
                raise NotImplementedFeatureError(
                    not_implemented[key], key=_join(self.path, key), source=self.source
                )
            if key not in allowed:
                raise self.error(
                    key, f"unknown key '{key}'{did_you_mean(key, allowed)}; allowed keys here: {', '.join(allowed) or 'none'}"
                )
        self.allow(*allowed)

    def finish(self) -> None:
        """Refuse keys that were never read."""
        unknown = [k for k in self.data if k not in self._used]
        if unknown:
            allowed = ", ".join(sorted(self._used)) or "none"
            hint = did_you_mean(unknown[0], self._used)
            raise self.error(unknown[0], f"unknown key '{unknown[0]}'{hint}; allowed keys here: {allowed}")


def check_number(v, error, key, *, unit="", positive=False, minimum=None, maximum=None) -> float:
    """Validate one numeric value; ``error(key, message)`` builds the exception."""
    u = f" {unit}" if unit else ""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise error(key, f"expected a number{(' in' + u) if unit else ''}, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise error(key, f"expected a finite number, got {v}")
    if positive and not v > 0:
        raise error(key, f"must be > 0{u}, got {v:g}")
    if minimum is not None and v < minimum:
        raise error(key, f"must be >= {minimum:g}{u}, got {v:g}")
    if maximum is not None and v > maximum:
        raise error(key, f"must be <= {maximum:g}{u}, got {v:g}")
    return v
