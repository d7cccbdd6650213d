"""Start-up cost: what each path imports, checked in fresh interpreters."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.conftest import HEAVY, loaded_after


def run_cli(*args: str) -> str:
    return (
        f"import sys; sys.argv = ['kartcli', {', '.join(map(repr, args))}]\n"
        "from kartcli.cli.app import main\ntry:\n    main()\nexcept SystemExit:\n    pass\n"
    )


def test_importing_the_cli_loads_nothing_heavy() -> None:
    assert loaded_after("import kartcli.cli.app") == set()


def test_importing_the_library_loads_nothing_heavy() -> None:
    library = (*HEAVY, "typer")
    assert loaded_after("import kartcli", library) == set()
    # names that need nothing heavy stay light when used
    light = "import kartcli\nkartcli.Manoeuvre.parse('constant-speed'), kartcli.__version__"
    assert loaded_after(light, library) == set()


def test_using_the_library_loads_what_it_needs_and_no_more() -> None:
    used = "import kartcli\nkartcli.load('reference').critical_speed()"
    assert loaded_after(used, (*HEAVY, "typer")) == {"numpy", "yaml"}


def test_version_loads_nothing_heavy() -> None:
    assert loaded_after(run_cli("--version")) == set()


def test_help_may_use_rich_but_not_numpy_or_yaml() -> None:
    assert loaded_after(run_cli("--help")) <= {"rich"}
    assert loaded_after(run_cli("sweep", "--help")) <= {"rich"}


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_machine_output_does_not_load_rich_or_polars(fmt: str) -> None:
    assert loaded_after(run_cli("critical-speed", "reference", "-f", fmt)) == {"numpy", "yaml"}


def test_a_table_loads_rich() -> None:
    assert "rich" in loaded_after(run_cli("critical-speed", "reference"))


def test_typer_is_a_release_without_pydantic() -> None:
    assert "pydantic" not in loaded_after("import typer, typer.main")


def test_the_entry_point_builds_only_the_command_asked_for() -> None:
    from kartcli.cli.app import COMMANDS, app_for

    names = {c.name for c in app_for(["stability", "reference"]).registered_commands}
    assert names == {"stability"}
    assert app_for(["critical-speed"]).registered_commands[0].name == "critical-speed"
    assert app_for(["--version"]).registered_commands == []
    for args in ([], ["--help"], ["--version", "--help"], ["critical"]):
        listed = app_for(args)
        assert [c.name for c in listed.registered_commands] == list(COMMANDS)
        assert all(c.callback.__doc__ for c in listed.registered_commands if c.callback)


@pytest.mark.parametrize(
    "args", [["--help"], [], ["critical"], ["--version", "--help"], ["--nope"]]
)
def test_the_index_of_commands_answers_as_the_whole_app(args) -> None:
    """What ``kartcli`` says with no command, a misspelt one or ``--help`` comes from the
    index of commands (no options converted): it must be what the whole app says."""
    from typer.testing import CliRunner

    from kartcli.cli.app import app, index

    runner = CliRunner()
    whole, listed = runner.invoke(app, args), runner.invoke(index(), args)
    assert (listed.exit_code, listed.stdout, listed.stderr) == (
        whole.exit_code,
        whole.stdout,
        whole.stderr,
    )


def test_a_command_imports_its_own_module_only() -> None:
    probe = (
        "import sys\nfrom kartcli.cli.app import app_for\napp_for(['stability'])\n"
        "print(' '.join(sorted(m for m in sys.modules if m.startswith('kartcli.cli.commands.'))))"
    )
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert result.stdout.split() == ["kartcli.cli.commands.stability"]


def test_entry_point_runs_a_command_end_to_end() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "kartcli", "critical-speed", "oversteer", "-f", "csv"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0 and result.stderr == ""
    assert result.stdout.splitlines()[0] == (
        "config,model,critical_speed,neutral_steer_speed,characteristic_speed"
    )
    bad = subprocess.run(
        [sys.executable, "-m", "kartcli", "critical-speed", "nope"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.startswith("kartcli: error: nope: no such file")


def test_the_numeric_core_imports_numpy_and_nothing_of_the_command_line() -> None:
    """kartcli/dynamics is pure numpy: no typer, rich, yaml, polars, matplotlib, and of kartcli
    only its own modules, the error types and the manoeuvre names."""
    probe = (
        "import importlib, pkgutil, sys, json\n"
        "import kartcli.dynamics as core\n"
        "for m in pkgutil.iter_modules(core.__path__):\n"
        "    importlib.import_module(f'kartcli.dynamics.{m.name}')\n"
        "print(json.dumps(sorted(m for m in sys.modules if m.startswith('kartcli') "
        "and not m.startswith('kartcli.dynamics'))))"
    )
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert json.loads(result.stdout) == ["kartcli", "kartcli.errors", "kartcli.manoeuvre"]
    everything = (
        "import importlib, pkgutil, kartcli.dynamics as c\n"
        "for m in pkgutil.iter_modules(c.__path__):\n"
        "    importlib.import_module(f'kartcli.dynamics.{m.name}')\n"
    )
    assert loaded_after(everything, (*HEAVY, "typer")) == {"numpy"}
