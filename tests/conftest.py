"""Shared helpers of the tests: the bundled example case, and writing case files.

Nothing here is autouse: fixtures act only in the tests that ask for them.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from importlib import resources
from pathlib import Path

import pytest

EXAMPLE_NAME = "reference-viaduct"


def example_text() -> str:
    """The bundled example case file, as shipped in the package."""
    return (resources.files("railbridge") / "examples" / f"{EXAMPLE_NAME}.toml").read_text(encoding="utf-8")


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(int(v))
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(float(v))  # float(): numpy scalars repr as np.float64(...)
    if isinstance(v, str):
        return json.dumps(v)  # JSON string escapes are valid TOML basic-string escapes
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def dump_toml(data: dict, _prefix: str = "") -> str:
    """TOML text of ``data`` (the subset case files use: tables, arrays of tables, values)."""
    lines, subs = [], []
    for k, v in data.items():
        if isinstance(v, dict):
            subs.append((k, v, False))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            subs.append((k, v, True))
        else:
            lines.append(f"{_key(k)} = {_value(v)}")
    out = "\n".join(lines) + ("\n" if lines else "")
    for k, v, array in subs:
        name = f"{_prefix}.{_key(k)}" if _prefix else _key(k)
        if array:
            for item in v:
                out += f"\n[[{name}]]\n" + dump_toml(item, name)
        else:
            out += f"\n[{name}]\n" + dump_toml(v, name)
    return out


@pytest.fixture(scope="session")
def example_data() -> dict:
    """The parsed bundled example (do not mutate: use ``case_data``)."""
    return tomllib.loads(example_text())


@pytest.fixture
def case_data(example_data) -> dict:
    """A fresh, mutable copy of the parsed bundled example."""
    return copy.deepcopy(example_data)


@pytest.fixture
def write_case(tmp_path):
    """``write_case(data_or_text, name="case.toml") -> Path`` inside the test's tmp folder."""

    def write(data, name: str = "case.toml") -> Path:
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(data if isinstance(data, str) else dump_toml(data), encoding="utf-8")
        return p

    return write


@pytest.fixture
def example_file(tmp_path) -> Path:
    """The bundled example copied into the test's tmp folder."""
    p = tmp_path / f"{EXAMPLE_NAME}.toml"
    p.write_text(example_text(), encoding="utf-8")
    return p
