"""The linter and the type checker over src/ (issue 21): ``ruff check src`` and ``mypy``, with
the configuration of pyproject.toml ([tool.ruff], [tool.mypy]), must find nothing.

They run here, from the project root, so that CI -- which runs only the README's test command,
``python -m pytest`` -- runs them too; both are in the ``test`` extra.  A missing tool fails
the test (it is a dependency, not an option).  mypy takes about 11 s without its cache
(``.mypy_cache/``) on the idle 2-core test machine, 30 s when other jobs share it, under 1 s
with the cache; ruff well under a second.  The modules that mypy's baseline
still excludes are listed in pyproject.toml's ``[[tool.mypy.overrides]]``.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(tool: str, *args: str) -> subprocess.CompletedProcess:
    if importlib.util.find_spec(tool) is None:
        pytest.fail(f"{tool} is not installed: it is in the test dependencies, `pip install -e \".[test]\"`")
    return subprocess.run([sys.executable, "-m", tool, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)


def test_ruff_finds_nothing_in_src():
    r = _run("ruff", "check", "src", "--no-fix", "--output-format", "concise")
    assert r.returncode == 0, f"`ruff check src` (exit {r.returncode}) found:\n{r.stdout}{r.stderr}"


def test_mypy_finds_nothing_in_src():
    r = _run("mypy")  # files, baseline and options from pyproject.toml's [tool.mypy]
    assert r.returncode == 0, f"`mypy` (exit {r.returncode}) found:\n{r.stdout}{r.stderr}"
    assert "Success" in r.stdout, r.stdout  # it did check the files of its configuration
