"""Help that fits a terminal (issue 12): every option's full name at 80 columns, help
paragraphs without stray line breaks, and every default with its unit."""

from __future__ import annotations

import re
from typing import Any

import pytest
import typer.main

from kartcli.cli.app import COMMANDS, app


def _group() -> Any:
    return typer.main.get_command(app)


def _help(cli, *args: str, width: int = 80) -> str:
    run = cli(*args, "--help", env={"COLUMNS": str(width)})
    assert run.exit_code == 0, run.stderr
    return str(run.stdout)


@pytest.mark.parametrize("name", COMMANDS)
def test_every_option_is_named_in_full_at_80_columns(cli, name: str) -> None:
    shown = _help(cli, name)
    assert max(len(line) for line in shown.splitlines()) <= 80
    assert "…" not in shown
    command = _group().commands[name]
    for param in command.params:
        for opt in getattr(param, "opts", []):
            if opt.startswith("--"):
                assert re.search(rf"(?<![\w-]){re.escape(opt)}(?![\w-])", shown), (name, opt)


@pytest.mark.parametrize("width", [60, 80])
def test_the_top_level_help_names_its_options_whole(cli, width: int) -> None:
    shown = _help(cli, width=width)
    assert "…" not in shown
    for option in ("--version", "--install-completion", "--show-completion", "--help"):
        assert option in shown


def test_the_command_list_has_no_stray_line_breaks(cli) -> None:
    shown = _help(cli)
    panel = shown.split("Commands")[1]
    described: dict[str, list[str]] = {}
    current = ""
    for line in panel.splitlines():
        if not line.startswith("│"):
            continue
        if line[2] != " ":  # a command's name, in the first column
            current, *text = line.strip("│ ").split(None, 1)
            described[current] = text
        elif current:  # its description, continued
            described[current].append(line.strip("│ "))
    for name, command in _group().commands.items():
        summary = (command.help or "").split("\n\n")[0]
        assert "\n" not in summary, name
        assert " ".join(described[name]) == summary, name


def test_reflow_joins_the_lines_of_each_paragraph() -> None:
    from kartcli.cli.process import reflow

    assert reflow("One\n    two.\n\n    Three\n    four.") == "One two.\n\nThree four."
    assert reflow("\b\nkept\nas is") == "\b\nkept\nas is"


def _defaults() -> list[tuple[str, str, str]]:
    found = []
    for name, command in _group().commands.items():
        for param in command.params:
            default = param.default
            if isinstance(default, str) and re.search(r"\d", default):
                found.append((name, param.opts[0], default))
    return found


def test_every_number_default_carries_its_unit() -> None:
    defaults = _defaults()
    assert ("stability", "--speed", "5:40:5 m/s") in defaults
    for command, option, default in defaults:
        # a unit after the last number applies to all (kartcli.inputs.values)
        assert re.search(r"[a-zA-Z%°/²]\s*$", default), (command, option, default)


def test_help_shows_the_default_with_its_unit(cli) -> None:
    shown = " ".join(_help(cli, "stability", width=120).split())
    assert "[default: 5:40:5 m/s]" in shown
    # defaults that depend on the manoeuvre are said in the help text, with units
    helps = {p.opts[0]: p.help for p in _group().commands["understeer"].params if p.opts}
    assert "(default 8,12,16 m/s)" in helps["--speed"]
    assert "(default 10,20,40 m)" in helps["--radius"]
    assert "(default 1,2,3 deg)" in helps["--steer"]
