"""The command line explains itself: a version, and help on every option."""

from __future__ import annotations

import argparse

import pytest

from vdcpin.apps.cli import build_parser, main


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("name", sorted(_commands()))
def test_every_option_of_every_command_has_help(name):
    parser = _commands()[name]
    missing = [
        action.option_strings or action.dest
        for action in parser._actions
        if not isinstance(action, argparse._HelpAction) and not (action.help or "").strip()
    ]
    assert not missing, f"vdcpin {name}: no help for {missing}"


def test_the_version_is_printed(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.startswith("vdcpin 0.")


def test_a_choice_that_does_not_exist_is_one_line_naming_the_choices(capsys):
    with pytest.raises(SystemExit) as info:
        main(["reproduce", "--plane", "diagonal"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "invalid choice: 'diagonal' (choose from 'horizontal', 'vertical')" in err


def test_the_command_reference_is_current():
    """docs/commands.md is what the parsers print (python -m vdcpin.apps.reference)."""
    from pathlib import Path

    from vdcpin.apps.reference import reference

    written = Path(__file__).parents[1] / "docs" / "commands.md"
    assert written.read_text(encoding="utf-8") == reference()
