"""The README's first code block is what CI runs (``.ci/run``: line 1 installs and runs the
example, line 2 installs and runs the tests), and ``.gitignore`` covers what its commands
write."""

from __future__ import annotations

import fnmatch
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _first_block() -> list[str]:
    return re.search(r"```[a-z]*\n(.*?)```", README, re.S).group(1).strip().splitlines()


def test_first_block_is_two_self_contained_lines():
    lines = _first_block()
    assert len(lines) == 2
    install, tests = lines
    # each line works in a fresh shell: the environment is made, or activated, first
    assert install.startswith("python3 -m venv .venv && . .venv/bin/activate && python -m pip install . && ")
    assert "railbridge example" in install and "railbridge sweep" in install
    assert tests.startswith(". .venv/bin/activate && ") and tests.endswith("python -m pytest")
    assert (ROOT / ".ci/run").read_text(encoding="utf-8").count("sed -n 1p") == 1


def _ignored(name: str, patterns: list[str]) -> bool:
    for p in patterns:
        p = p.rstrip("/")
        if fnmatch.fnmatch(name, p.lstrip("/")):
            return True
    return False


def test_gitignore_covers_the_readme_outputs():
    patterns = [p.strip() for p in (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()
                if p.strip() and not p.startswith("#")]
    assert _ignored(".venv", patterns)
    blocks = re.findall(r"```bash\n(.*?)```", README, re.S)
    outs = {m for b in blocks for m in re.findall(r"--out ([A-Za-z0-9_.-]+)", b)}
    assert {"results", "case", "study", "fleet"} <= outs
    missing = sorted(o for o in outs if not _ignored(o, patterns))
    assert not missing, f"README commands write into {missing}, not in .gitignore"
