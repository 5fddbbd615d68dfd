"""Helpers of the command-line tests: one-line error messages and exit statuses."""

from __future__ import annotations

from hctctrl.cli import main


def one_line(err: str) -> str:
    """The single non-blank line of ``err``, checked to be one line without a traceback."""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def exit_status(argv: list[str]) -> int:
    """Exit status of ``hctctrl ARGV`` (argparse exits, the subcommand returns)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
