"""Output folders and files checked before anything is computed.

A long run must never die at the end on something knowable at the start: every command
checks its output folder (or file) up front -- that it is not an existing file, that it can
be created, and that it is writable -- and names the option and the path when it is not.
Nothing is created here (a refused case leaves no empty folder behind); the writers create
the folder when they write.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import CaseError

__all__ = ["check_output_dir", "check_output_file", "describe_os_error"]


def _nearest_existing(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _not_empty(path, option: str, what: str) -> None:
    # Path("") is ".": an empty --out (an unset shell variable) would write into the current folder
    if not str(path).strip():
        example = "--out results" if what == "folder" else "--out figure.png"
        raise CaseError(f"an empty {what} name; give the {what} for the results (e.g. {example})", key=option)


def _writable(directory: Path) -> bool:
    # os.access honours read-only file systems (EROFS) even for root, and permission bits
    # otherwise; W_OK | X_OK: a file can be created in the folder
    return os.access(directory, os.W_OK | os.X_OK)


def check_output_dir(path: str | Path, option: str = "--out") -> Path:
    """``path`` as an output folder that can be created or written into.

    Raises
    ------
    CaseError
        ``path`` (or one of its parents) is an existing file, or the folder (or the nearest
        existing parent it would be created in) is not writable.
    """
    _not_empty(path, option, "folder")
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise CaseError(f"{path} is an existing file, not a folder; give a folder for the results", key=option)
    base = _nearest_existing(path)
    if not base.is_dir():
        raise CaseError(f"cannot create the folder {path}: {base} is a file, not a folder", key=option)
    if not _writable(base):
        what = "the folder" if base == path.absolute() else f"the folder {path} in"
        raise CaseError(f"cannot write into {what} {base}: not writable (permissions or a read-only file "
                        "system); give a writable folder", key=option)
    return path


def check_output_file(path: str | Path, option: str = "--out", suffixes: tuple[str, ...] = ()) -> Path:
    """``path`` as an output file: not a folder, with a writable folder to go in, and one of
    ``suffixes`` (e.g. ``(".png",)``) when given."""
    _not_empty(path, option, "file")
    path = Path(path)
    if path.is_dir():
        raise CaseError(f"{path} is a folder; give a file name" + (f" ending in {suffixes[0]}" if suffixes else ""),
                        key=option)
    if suffixes and path.suffix.lower() not in suffixes:
        raise CaseError(f"{path}: expected a file name ending in {' or '.join(suffixes)}, got {path.suffix or 'no suffix'!r}",
                        key=option)
    if path.exists() and not os.access(path, os.W_OK):
        raise CaseError(f"{path} exists and is not writable", key=option)
    check_output_dir(path.parent if str(path.parent) else Path("."), option)
    return path


def describe_os_error(exc: OSError) -> str:
    """One line for an operating-system error met while reading or writing files (disk full,
    permission, a file removed under our feet), naming the file."""
    import errno

    reason = exc.strerror or str(exc)
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        reason += " (the disk or quota is full: free some space, or give an --out folder on another disk)"
    return f"{exc.filename}: {reason}" if exc.filename else reason
