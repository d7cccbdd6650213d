"""The documentation is part of the contract: the README, CONTRIBUTING.md and every page of
docs/ (docs/commands/ among them). Their examples run, their tables match the code, the CLI
reference is kartcli's help, and every command has its page.

``python -m tests.test_readme`` rewrites the generated parts of every page (the examples'
outputs, the tables between ``<!-- name -->`` markers, docs/cli-reference.md) after a
deliberate change; the tests fail while a page is stale. The examples run as
``.ci/docs_examples.py`` runs them against the wheel: in an empty directory (the inputs they
name are shipped files), on a terminal :data:`WIDTH` columns wide, without colour.
"""

from __future__ import annotations

import contextlib
import os
import re
import shlex
import tempfile
from collections.abc import Iterator
from pathlib import Path

from typer.testing import CliRunner

from kartcli.cli.app import COMMANDS, app
from kartcli.cli.render import header
from kartcli.errors import ExitStatus
from kartcli.inputs.columns import COLUMNS
from kartcli.inputs.karts import ALTERNATIVES, KEYS, plausible_range
from kartcli.inputs.tyre_keys import BLOCKS, COEFFICIENT_KEYS
from kartcli.inputs.units import DIMENSIONS

ROOT = Path(__file__).parent.parent
README = ROOT / "README.md"
CONTRIBUTING = ROOT / "CONTRIBUTING.md"
DOCS = ROOT / "docs"
MODEL = DOCS / "model.md"
CLI_REFERENCE = DOCS / "cli-reference.md"
RUNNER = ROOT / ".ci" / "docs_examples.py"
#: Columns of the terminal the examples are shown on (the runner's ``WIDTH`` too), and of
#: the help in the CLI reference.
WIDTH, HELP_WIDTH = 100, 80
#: The README's most lines: the rest is in the pages it links to.
README_LINES = 250
#: The model document and folder outside the repository, which nothing may name: the
#: names are spelt in parts so that this file does not name them either.
OUTSIDE_MODEL, OUTSIDE_DIR = "MODEL" + ".md", "../" + "shared"
CONSOLE = re.compile(r"```console\n(.*?)```", re.S)
BOX = tuple("┏┃┡│└")


def pages() -> list[Path]:
    """Every page of the documentation with examples or generated parts: all but the model
    document and the CLI reference (generated whole)."""
    docs = [*sorted(DOCS.glob("*.md")), *sorted(DOCS.glob("commands/*.md"))]
    return [README, CONTRIBUTING, *(p for p in docs if p not in (MODEL, CLI_REFERENCE))]


def page(name: str) -> str:
    return (ROOT / name).read_text()


def expected_status(command: str) -> int:
    """The exit status an example declares in a trailing ``# exits N`` comment, else 0."""
    declared = re.search(r"#\s*exits (\d+)\s*$", command)
    return int(declared[1]) if declared else 0


@contextlib.contextmanager
def as_examples_run() -> Iterator[None]:
    """In an empty working directory, with stdout taken for a terminal :data:`WIDTH` wide."""
    from kartcli.cli import writers

    terminal_width, cwd = writers.terminal_width, os.getcwd()
    writers.terminal_width = lambda: WIDTH
    try:
        with tempfile.TemporaryDirectory() as work:
            os.chdir(work)
            try:
                yield
            finally:
                os.chdir(cwd)
    finally:
        writers.terminal_width = terminal_width


def run_example(command: str) -> str:
    args = shlex.split(command, comments=True)
    assert args[0] == "kartcli"
    with as_examples_run():
        result = CliRunner().invoke(app, args[1:], env={"NO_COLOR": "1"}, catch_exceptions=False)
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
        elif not spec.linear:
            required = "no, nonlinear model" if spec.default is not None else "nonlinear model"
        plausible = plausible_range(key) if spec.plausible else ""
        lines.append(f"| `{key}` | {spec.meaning} | {units} | {required} | {plausible} |")
    return "\n".join(lines)


def columns_table() -> str:
    lines = [
        "| column | CSV/JSON unit | table header, unit | meaning |",
        "|---|---|---|---|",
    ]
    for name, column in COLUMNS.items():
        if name in KEYS or name in COEFFICIENT_KEYS:  # the kart file's, documented there
            continue
        shown = " ".join(header(name).split("\n"))
        lines.append(f"| `{name}` | {column.si_unit} | {shown} | {column.meaning} |")
    return "\n".join(lines)


def command_columns() -> list[tuple[str, str]]:
    """Each command's output (or output option) and its columns, from the code."""
    from kartcli.analysis import calibrate, nonlinear
    from kartcli.analysis import target as target_rows
    from kartcli.cli.commands import (
        check,
        compare,
        critical_speed,
        diagram,
        figures,
        frequency_response,
        log,
        montecarlo,
        replay,
        sensitivity,
        show,
        stability,
        step_steer,
        turn,
        understeer,
    )

    def listed(columns: tuple[str, ...]) -> str:
        return f"`{', '.join(columns)}`"

    return [
        ("`understeer`", listed(understeer.UNDERSTEER_COLUMNS)),
        ("`turn`", listed(turn.TURN_COLUMNS)),
        ("`turn --model nonlinear`", listed(nonlinear.TURN_COLUMNS)),
        ("`critical-speed`", listed(critical_speed.CRITICAL_SPEED_COLUMNS)),
        ("`limit`", listed(nonlinear.LIMIT_COLUMNS)),
        ("`handling`", listed(nonlinear.HANDLING_COLUMNS)),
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
        ("`target`", listed(target_rows.TARGET_COLUMNS)),
        ("`figures`", listed(figures.FIGURES_COLUMNS)),
        ("`log`", listed(log.LOG_COLUMNS)),
        ("`replay`", listed(replay.REPLAY_COLUMNS)),
        ("`replay --samples-out`", listed(("setup", *replay.SAMPLE_COLUMNS))),
        ("`calibrate`", listed(calibrate.CALIBRATE_COLUMNS)),
    ]


def command_columns_table() -> str:
    lines = ["| command | columns |", "|---|---|"]
    lines += [f"| {command} | {columns} |" for command, columns in command_columns()]
    return "\n".join(lines)


def command_outputs() -> dict[str, list[tuple[str, tuple[str, ...]]]]:
    """Each command's outputs (the option that selects one, or ``""``) and their columns,
    from the code: what its page's columns table lists."""
    from kartcli.analysis import calibrate, nonlinear
    from kartcli.analysis import target as target_rows
    from kartcli.analysis.figures import FIGURES
    from kartcli.cli.commands import (
        check,
        compare,
        critical_speed,
        diagram,
        figures,
        frequency_response,
        log,
        montecarlo,
        replay,
        sensitivity,
        show,
        stability,
        step_steer,
        turn,
        understeer,
    )

    return {
        "show": [("", show.SHOW_COLUMNS)],
        "understeer": [("", understeer.UNDERSTEER_COLUMNS)],
        "turn": [("", turn.TURN_COLUMNS), ("--model nonlinear", nonlinear.TURN_COLUMNS)],
        "critical-speed": [("", critical_speed.CRITICAL_SPEED_COLUMNS)],
        "limit": [("", nonlinear.LIMIT_COLUMNS)],
        "handling": [("", nonlinear.HANDLING_COLUMNS)],
        "stability": [("", stability.STABILITY_COLUMNS)],
        "step-steer": [("", step_steer.STEP_COLUMNS), ("--history", step_steer.HISTORY_COLUMNS)],
        "frequency-response": [
            ("", frequency_response.FREQUENCY_COLUMNS),
            ("--history", frequency_response.BODE_COLUMNS),
        ],
        "sweep": [("", ("config", "model", *FIGURES))],
        "diagram": [
            ("", diagram.HANDLING_COLUMNS),
            ("--kind gradient-vs-speed", diagram.GRADIENT_COLUMNS),
        ],
        "compare": [("", compare.COMPARE_COLUMNS)],
        "sensitivity": [("", sensitivity.SENSITIVITY_COLUMNS)],
        "check": [("", check.CHECK_COLUMNS)],
        "montecarlo": [("", montecarlo.MONTECARLO_COLUMNS)],
        "target": [("", target_rows.TARGET_COLUMNS)],
        "figures": [("", figures.FIGURES_COLUMNS)],
        "log": [("", log.LOG_COLUMNS)],
        "replay": [
            ("", replay.REPLAY_COLUMNS),
            ("--samples-out", ("setup", *replay.SAMPLE_COLUMNS)),
        ],
        "calibrate": [("", calibrate.CALIBRATE_COLUMNS)],
    }


def columns_of(command: str) -> str:
    """The columns table of a command's page: each column's units and meaning."""
    lines: list[str] = []
    for option, columns in command_outputs()[command]:
        if lines:
            lines.append("")
        if option:
            lines += [f"With `{option}`:", ""]
        lines += ["| column | CSV/JSON unit | table header, unit | meaning |", "|---|---|---|---|"]
        for name in columns:
            column = COLUMNS[name]
            shown = " ".join(header(name).split("\n"))
            lines.append(f"| `{name}` | {column.si_unit} | {shown} | {column.meaning} |")
    return "\n".join(lines)


def generated(text: str) -> str:
    """A page with every generated part brought up to date."""
    text = CONSOLE.sub(lambda m: f"```console\n{_examples(m[1])}```", text)
    tables: tuple[tuple[str, str], ...] = (
        ("keys", keys_table()),
        ("command-columns", command_columns_table()),
        ("columns", columns_table()),
    )
    tables += tuple((f"columns:{name}", columns_of(name)) for name in command_outputs())
    for marker, table in tables:
        text = re.sub(
            rf"<!-- {marker} -->\n.*?<!-- /{marker} -->",
            f"<!-- {marker} -->\n{table}\n<!-- /{marker} -->",
            text,
            flags=re.S,
        )
    return text


def help_text(*args: str) -> str:
    """``kartcli ARGS --help`` at :data:`HELP_WIDTH` columns, without trailing blanks."""
    run = CliRunner().invoke(
        app, [*args, "--help"], env={"COLUMNS": str(HELP_WIDTH)}, catch_exceptions=False
    )
    assert run.exit_code == 0, run.stderr
    return "\n".join(line.rstrip() for line in run.stdout.splitlines()).strip("\n")


def cli_reference() -> str:
    """docs/cli-reference.md: kartcli's help and every command's, as a terminal shows it."""
    parts = [
        "# CLI reference\n",
        f"`kartcli --help` and `kartcli COMMAND --help` for every command, at {HELP_WIDTH} "
        "columns.\nGenerated by `python -m tests.test_readme`; a test fails when it is stale. "
        "Each command's\npage under [commands/](commands/) explains it, with examples.\n",
        "## `kartcli`\n",
        f"```text\n{help_text()}\n```\n",
    ]
    for name in COMMANDS:
        parts += [
            f"## `kartcli {name}`\n",
            f"[{name}](commands/{name}.md)\n",
            f"```text\n{help_text(name)}\n```\n",
        ]
    return "\n".join(parts)


def registered() -> list[str]:
    return [c.name or c.callback.__name__ for c in app.registered_commands]  # type: ignore[union-attr]


def test_examples_and_tables_are_current() -> None:
    found = 0
    for path in pages():
        text = path.read_text()
        found += len(CONSOLE.findall(text))
        assert generated(text) == text, f"{path.name} is stale: run python -m tests.test_readme"
    assert found >= 30, "the pages have lost their checked examples"


def test_every_command_page_has_examples_and_its_columns() -> None:
    for name in COMMANDS:
        text = page(f"docs/commands/{name}.md")
        assert CONSOLE.search(text), name
        assert name == "import" or f"<!-- columns:{name} -->" in text, name


def test_example_tables_fit_the_width_they_are_shown_at() -> None:
    """Every line of an example's output that is part of a table is at most WIDTH wide."""
    for path in pages():
        for block in CONSOLE.findall(path.read_text()):
            for line in block.splitlines():
                if line.startswith(BOX):
                    assert len(line) <= WIDTH, (path.name, line)


def test_the_runner_shows_the_examples_at_the_same_width() -> None:
    assert re.search(rf"^WIDTH = {WIDTH}\b", RUNNER.read_text(), re.M)


def test_the_cli_reference_is_current() -> None:
    assert CLI_REFERENCE.read_text() == cli_reference(), "run python -m tests.test_readme"


def test_the_python_api_examples_run_as_written() -> None:
    import doctest

    for path, least in ((README, 5), (DOCS / "python-api.md", 15)):
        failures, tried = doctest.testfile(str(path), module_relative=False, report=True)
        assert tried >= least and failures == 0, path.name


def test_citations_of_the_model_document_name_its_sections() -> None:
    """``docs/model.md, "Steady state"`` in code, tests and every page names a heading
    there; and nothing points to a model file outside the repository."""
    headings = set(re.findall(r"^#+ (.+)$", MODEL.read_text(), re.M))
    files = [*pages(), CLI_REFERENCE, *ROOT.glob("kartcli/**/*.py"), *ROOT.glob("tests/*.py")]
    cited: set[str] = set()
    for path in (f for f in files if f.name != "test_readme.py"):  # this file names them
        text = path.read_text()
        assert OUTSIDE_MODEL not in text and OUTSIDE_DIR not in text, path
        found = re.findall(r'docs/model\.md,?\s*\(?"([^"]+)"', text)
        found += re.findall(r'\]\((?:\.\./)?model\.md\),?\s*\(?"([^"]+)"', text)
        cited |= {" ".join(name.split()) for name in found}  # wrapped across lines
    assert cited and cited <= headings, sorted(cited - headings)


def test_every_command_has_its_page_and_a_row_in_the_readme() -> None:
    readme = README.read_text()
    table = readme.split("<!-- commands -->")[1].split("<!-- /commands -->")[0]
    rows = re.findall(r"^\| \[`([\w-]+)`\]\(docs/commands/([\w-]+)\.md\) \|", table, re.M)
    assert [name for name, _ in rows] == registered() == list(COMMANDS)
    assert all(name == target for name, target in rows)
    documented = {p.stem for p in DOCS.glob("commands/*.md")}
    assert documented == set(COMMANDS)
    for name in COMMANDS:
        assert page(f"docs/commands/{name}.md").startswith(f"# `{name}`"), name
        assert f"## `kartcli {name}`\n" in CLI_REFERENCE.read_text(), name


def test_the_readme_is_short() -> None:
    assert len(README.read_text().splitlines()) <= README_LINES


def test_links_between_the_pages_lead_somewhere() -> None:
    """Every relative link of a page names a file of the repository (and a heading of it,
    when it names one)."""
    for path in [*pages(), CLI_REFERENCE]:
        for target in re.findall(r"\]\(([^)\s]+)\)", path.read_text()):
            if re.match(r"[a-z]+:", target):
                continue  # a web address
            name, _, anchor = target.partition("#")
            linked = (path.parent / name).resolve() if name else path
            assert linked.exists(), (path.name, target)
            if anchor and linked.suffix == ".md":
                titles = re.findall(r"^#+ (.+)$", linked.read_text(), re.M)
                anchors = {re.sub(r"[^\w\- ]", "", t.lower()).replace(" ", "-") for t in titles}
                assert anchor in anchors, (path.name, target)


def test_the_commands_said_not_to_take_set_are_those_without_it() -> None:
    import typer.main

    from kartcli.cli.app import build

    said = re.search(
        r"Every command that reads a kart \(all but (.*?), which", page("docs/kart-file.md")
    )
    assert said is not None
    without = {
        f"`{name}`"
        for name, command in typer.main.get_command(build()).commands.items()  # type: ignore[attr-defined]
        if not any("--set" in parameter.opts for parameter in command.params)
    }
    assert set(re.split(r", | and ", said[1])) == without


def test_every_exit_status_is_documented() -> None:
    section = page("docs/output.md").split("<!-- exit-codes -->")[1].split("<!-- /exit-codes -->")
    documented = {int(n) for n in re.findall(r"^\| (\d+) \|", section[0], re.M)}
    assert documented == {int(s) for s in ExitStatus}


def test_ci_runs_the_quick_start_commands_as_written() -> None:
    ci = (ROOT / ".ci" / "run").read_text()
    quick_start = README.read_text().split("## Quick start")[1].split("\n## ")[0]
    commands = re.findall(r"```sh\n(.*?)\n```", quick_start, re.S)
    assert len(commands) == 2
    install, test = commands
    # the tools pinned as CI pins them (.ci/constraints.txt), so a failure reproduces
    assert test == (
        ".venv/bin/pip install -c .ci/constraints.txt '.[test]' "
        "&& .venv/bin/python -m pytest -n auto"
    )
    # CI's virtual environments are its own, in a temporary directory ($venv),
    # and the Quick start's command is run with the kartcli installed from the wheel
    assert test.replace(".venv/bin/", "$venv/bin/") in ci
    assert install.rpartition(" && ")[2].removeprefix(".venv/bin/") in ci


def test_ci_runs_every_pages_examples_against_the_wheel() -> None:
    ci = (ROOT / ".ci" / "run").read_text()
    pages_run = (
        '"$repo/README.md" "$repo/CONTRIBUTING.md" "$repo"/docs/*.md "$repo"/docs/commands/*.md'
    )
    assert f'python "$repo/.ci/docs_examples.py" {pages_run}' in ci
    assert f'python "$repo/.ci/docs_examples.py" --plots {pages_run}' in ci
    assert 'python -m doctest "$repo/README.md" "$repo/docs/python-api.md"' in ci


def test_images_the_pages_show_exist() -> None:
    images = [
        (path.parent / image).resolve()
        for path in pages()
        for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", path.read_text())
    ]
    assert len(images) == 9
    for image in images:
        data = image.read_bytes()
        assert data.startswith(b"\x89PNG") and 5_000 < len(data) < 200_000, image


def regenerate() -> None:
    """Every page's generated parts and the CLI reference, brought up to date."""
    for path in pages():
        path.write_text(generated(path.read_text()))
    CLI_REFERENCE.write_text(cli_reference())


if __name__ == "__main__":
    regenerate()
