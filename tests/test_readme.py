"""The README is part of the contract: its examples run, its tables match the code.

``python -m tests.test_readme`` rewrites the generated parts after a deliberate
change; the tests fail while the README is stale.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

from typer.testing import CliRunner

from kartcli.cli.app import app
from kartcli.cli.render import header
from kartcli.errors import ExitStatus
from kartcli.inputs.columns import COLUMNS
from kartcli.inputs.karts import ALTERNATIVES, KEYS, plausible_range
from kartcli.inputs.tyre_keys import BLOCKS
from kartcli.inputs.units import DIMENSIONS

README = Path(__file__).parent.parent / "README.md"
#: The model document and folder outside the repository, which nothing may name: the
#: names are spelt in parts so that this file does not name them either.
OUTSIDE_MODEL, OUTSIDE_DIR = "MODEL" + ".md", "../" + "shared"
CONSOLE = re.compile(r"```console\n(.*?)```", re.S)


def expected_status(command: str) -> int:
    """The exit status an example declares in a trailing ``# exits N`` comment, else 0."""
    declared = re.search(r"#\s*exits (\d+)\s*$", command)
    return int(declared[1]) if declared else 0


def run_example(command: str) -> str:
    args = shlex.split(command, comments=True)
    assert args[0] == "kartcli"
    result = CliRunner().invoke(app, args[1:], catch_exceptions=False)
    assert result.exit_code == expected_status(command), (command, result.stderr)
    return result.stdout


def _examples(block: str) -> str:
    commands = [line[2:] for line in block.splitlines() if line.startswith("$ ")]
    return "".join(f"$ {c}\n{run_example(c)}" for c in commands)


def keys_table() -> str:
    lines = [
        "| key | meaning | units accepted (bare number: first) | required | plausible (SI) |",
        "|---|---|---|---|---|",
    ]
    for key, spec in KEYS.items():
        if key in BLOCKS:
            units = "a mapping (see below)"
        elif spec.dimension is None:
            units = "text"
        elif spec.dimension == "fraction":
            units = "0–1, %"
        elif spec.dimension == "ratio":
            units = "a number, or N:1"
        else:
            units = ", ".join(DIMENSIONS[spec.dimension].units)
        alternatives = {2: "two", 3: "three"}
        required = (
            "yes"
            if spec.required
            else (f"one of {alternatives[len(ALTERNATIVES[key])]}" if key in ALTERNATIVES else "no")
        )
        if spec.required_for:
            required = f"for differential {' and '.join(spec.required_for)}"
        if not spec.used:
            required += ", unused by the model"
        plausible = plausible_range(key) if spec.plausible else ""
        lines.append(f"| `{key}` | {spec.meaning} | {units} | {required} | {plausible} |")
    return "\n".join(lines)


def columns_table() -> str:
    lines = [
        "| column | CSV/JSON unit | table header, unit | meaning |",
        "|---|---|---|---|",
    ]
    for name, column in COLUMNS.items():
        if name in KEYS:
            continue
        shown = " ".join(header(name).split("\n"))
        lines.append(f"| `{name}` | {column.si_unit} | {shown} | {column.meaning} |")
    return "\n".join(lines)


def command_columns() -> list[tuple[str, str]]:
    """Each command's output (or output option) and its columns, from the code."""
    from kartcli.cli.commands import (
        check,
        compare,
        critical_speed,
        diagram,
        frequency_response,
        montecarlo,
        sensitivity,
        show,
        stability,
        step_steer,
        target,
        turn,
        understeer,
    )

    def listed(columns: tuple[str, ...]) -> str:
        return f"`{', '.join(columns)}`"

    return [
        ("`understeer`", listed(understeer.UNDERSTEER_COLUMNS)),
        ("`turn`", listed(turn.TURN_COLUMNS)),
        ("`critical-speed`", listed(critical_speed.CRITICAL_SPEED_COLUMNS)),
        ("`stability`", listed(stability.STABILITY_COLUMNS)),
        ("`step-steer`", listed(step_steer.STEP_COLUMNS)),
        ("`step-steer --history`", listed(step_steer.HISTORY_COLUMNS)),
        ("`frequency-response`", listed(frequency_response.FREQUENCY_COLUMNS)),
        ("`frequency-response --history`", listed(frequency_response.BODE_COLUMNS)),
        ("`sweep`", "`config`, the varied names in `--vary` order, `model`, then the figures"),
        ("`show`", listed(show.SHOW_COLUMNS)),
        ("`compare`", listed(compare.COMPARE_COLUMNS)),
        ("`sensitivity`", listed(sensitivity.SENSITIVITY_COLUMNS)),
        ("`diagram`", listed(diagram.HANDLING_COLUMNS)),
        ("`diagram --kind gradient-vs-speed`", listed(diagram.GRADIENT_COLUMNS)),
        ("`check`", listed(check.CHECK_COLUMNS)),
        (
            "`montecarlo`",
            f"{listed(montecarlo.MONTECARLO_COLUMNS)}; `--samples-out`: `config, sample, "
            "model`, the toleranced keys, the figures and events",
        ),
        ("`target`", listed(target.TARGET_COLUMNS)),
    ]


def command_columns_table() -> str:
    lines = ["| command | columns |", "|---|---|"]
    lines += [f"| {command} | {columns} |" for command, columns in command_columns()]
    return "\n".join(lines)


def generated(text: str) -> str:
    """The README with every generated part brought up to date."""
    text = CONSOLE.sub(lambda m: f"```console\n{_examples(m[1])}```", text)
    tables = (
        ("keys", keys_table()),
        ("command-columns", command_columns_table()),
        ("columns", columns_table()),
    )
    for marker, table in tables:
        text = re.sub(
            rf"<!-- {marker} -->\n.*?<!-- /{marker} -->",
            f"<!-- {marker} -->\n{table}\n<!-- /{marker} -->",
            text,
            flags=re.S,
        )
    return text


def test_readme_examples_and_tables_are_current() -> None:
    text = README.read_text()
    assert CONSOLE.findall(text), "the README has no checked examples"
    assert generated(text) == text, "README is stale: run python -m tests.test_readme"


def test_the_python_api_example_runs_as_written() -> None:
    import doctest

    failures, tried = doctest.testfile(str(README), module_relative=False, report=True)
    assert tried > 10 and failures == 0


def test_citations_of_the_model_document_name_its_sections() -> None:
    """``docs/model.md, "Steady state"`` in code, tests and README names a heading
    there; and nothing points to a model file outside the repository."""
    root = README.parent
    headings = set(re.findall(r"^#+ (.+)$", (root / "docs" / "model.md").read_text(), re.M))
    files = [README, *root.glob("kartcli/**/*.py"), *root.glob("tests/*.py")]
    cited: set[str] = set()
    for path in (f for f in files if f.name != "test_readme.py"):  # this file names them
        text = path.read_text()
        assert OUTSIDE_MODEL not in text and OUTSIDE_DIR not in text, path
        found = re.findall(r'docs/model\.md,?\s*\(?"([^"]+)"', text)
        cited |= {" ".join(name.split()) for name in found}  # wrapped across lines
    assert cited and cited <= headings, sorted(cited - headings)


def test_every_command_is_documented() -> None:
    text = README.read_text()
    for command in app.registered_commands:
        name = command.name or command.callback.__name__  # type: ignore[union-attr]
        assert f"### `{name}`" in text or f"`kartcli {name}" in text, name


def test_the_commands_said_not_to_take_set_are_those_without_it() -> None:
    import typer.main

    from kartcli.cli.app import build

    said = re.search(r"Every command that reads a kart \(all but (.*?), which", README.read_text())
    assert said is not None
    without = {
        f"`{name}`"
        for name, command in typer.main.get_command(build()).commands.items()  # type: ignore[attr-defined]
        if not any("--set" in parameter.opts for parameter in command.params)
    }
    assert set(said[1].split(" and ")) == without


def test_every_exit_status_is_documented() -> None:
    section = README.read_text().split("<!-- exit-codes -->")[1].split("<!-- /exit-codes -->")[0]
    documented = {int(n) for n in re.findall(r"^\| (\d+) \|", section, re.M)}
    assert documented == {int(s) for s in ExitStatus}


def test_ci_runs_the_quick_start_commands_as_written() -> None:
    ci = (Path(__file__).parent.parent / ".ci" / "run").read_text()
    quick_start = README.read_text().split("## Quick start")[1].split("\n## ")[0]
    commands = re.findall(r"```sh\n(.*?)\n```", quick_start, re.S)
    assert len(commands) == 2
    install, test = commands
    # CI's virtual environments are its own, in a temporary directory ($venv),
    # and the Quick start's command is run with the kartcli installed from the wheel
    assert test.replace(".venv/bin/", "$venv/bin/") in ci
    assert install.rpartition(" && ")[2].removeprefix(".venv/bin/") in ci


def test_images_the_readme_shows_exist() -> None:
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README.read_text())
    assert len(images) == 6
    for image in images:
        data = (README.parent / image).read_bytes()
        assert data.startswith(b"\x89PNG") and 5_000 < len(data) < 200_000, image


if __name__ == "__main__":
    README.write_text(generated(README.read_text()))
