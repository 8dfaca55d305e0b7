"""Small command-line behaviours: options anywhere, examples that never destroy edits, errors
that are always one line."""

from __future__ import annotations

import contextlib
import io

import pytest

from conftest import example_text
from railbridge import cli
from railbridge.cli import trains as trains_commands


def _call(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("argv", [["-v", "info", "c.toml"], ["info", "c.toml", "-v"], ["info", "-v", "c.toml"],
                                  ["sweep", "c.toml", "--out", "o", "--verbose"]])
def test_verbose_before_or_after_the_command(argv):
    assert cli.build_parser().parse_args(argv).verbose is True


def test_not_verbose_by_default():
    assert getattr(cli.build_parser().parse_args(["info", "c.toml"]), "verbose", False) is False


def test_example_never_overwrites_edits(tmp_path):
    target = tmp_path / "reference-viaduct.toml"
    assert _call(["example", "reference-viaduct", "--out", tmp_path])[0] == 0
    assert target.read_text(encoding="utf-8") == example_text()
    # the same command again (README line 1 re-run): nothing to lose, succeeds
    assert _call(["example", "reference-viaduct", "--out", tmp_path])[0] == 0
    edited = example_text().replace("dt = 0.001", "dt = 0.002")
    target.write_text(edited, encoding="utf-8")
    rc, _, err = _call(["example", "reference-viaduct", "--out", tmp_path])
    assert rc == 2 and "--force" in err and str(target) in err
    assert target.read_text(encoding="utf-8") == edited
    assert _call(["example", "reference-viaduct", "--out", tmp_path, "--force"])[0] == 0
    assert target.read_text(encoding="utf-8") == example_text()


def test_internal_error_is_one_line_and_exit_1(monkeypatch, tmp_path):
    """A bug of ours is reported in one line (exit 1), not as a traceback; -v adds it."""

    def broken(args):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(trains_commands, "cmd_trains", broken)
    rc, _, err = _call(["trains"])
    assert rc == 1 and "internal error: ZeroDivisionError: boom" in err and "Traceback" not in err
    assert err.count("\n") == 1


def test_environment_errors_are_messages(monkeypatch, tmp_path):
    """An OS error met while writing (disk full, say) names the file, exit 2."""
    import errno

    def full(args):
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "histories.nc"))

    monkeypatch.setattr(trains_commands, "cmd_trains", full)
    rc, _, err = _call(["trains"])
    assert rc == 2 and "histories.nc: No space left on device" in err and "Traceback" not in err
