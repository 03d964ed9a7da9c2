"""Helpers the command-line tests share: a run that must end in one error line and exit status 2."""

from __future__ import annotations

from stiffpin.cli import main


def one_line_status_2(capsys, argv, *fragments) -> str:
    """Run the CLI with ``argv``: it must exit 2 with one ``stiffpin: error:`` line on stderr
    holding every fragment; returns that line."""
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and captured.err.startswith("stiffpin: error: "), captured.err
    for fragment in fragments:
        assert fragment in captured.err, captured.err
    return captured.err
