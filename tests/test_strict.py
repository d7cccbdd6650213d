"""``--strict`` and ``KARTCLI_STRICT=1`` (issue 12): every warning is an error, exit 2,
with nothing written: not the table, not the file, not the first rows of a sweep."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from kartcli.cli.app import app

SET_SLIP = ["--set", "wheelbase=1045"]  # 1045 m: warned of before any work
STEER_20 = ["understeer", "reference", "-m", "constant-steer", "--steer", "20deg"]
BEYOND = ["sweep", "oversteer", "--vary", "speed=30:40:1", "--figures", "yaw_rate_gain"]


def _files(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_a_warning_before_the_work_is_an_error(cli) -> None:
    warned = cli("critical-speed", "reference", *SET_SLIP, "-f", "csv")
    assert warned.exit_code == 0 and warned.stderr.startswith("kartcli: warning: --set wheelbase")
    strict = cli("critical-speed", "reference", *SET_SLIP, "-f", "csv", "--strict")
    assert strict.exit_code == 2 and strict.stdout == ""
    assert strict.stderr == (
        "kartcli: error: --strict: --set wheelbase: 1,045 m is outside 0.3 to 15 m; "
        "did you mean '1045 mm' or '1045 cm'?\n"
    )


@pytest.mark.parametrize(
    "env", [{"KARTCLI_STRICT": "1"}, {"KARTCLI_STRICT": "true"}, {"KARTCLI_STRICT": "yes"}]
)
def test_the_environment_variable_is_the_flag(cli, env) -> None:
    run = cli("stability", "reference", "--speed", "150", env=env)
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.startswith("kartcli: error: --strict: --speed 150: 150 m/s (540 km/h)")


@pytest.mark.parametrize("value", ["0", "false", ""])
def test_strictness_can_be_switched_off_in_the_environment(cli, value) -> None:
    run = cli(
        "stability", "reference", "--speed", "150", "-f", "csv", env={"KARTCLI_STRICT": value}
    )
    assert run.exit_code == 0 and run.stdout.startswith("config,")


def test_warnings_of_the_results_stop_the_output_before_it_is_written(cli, tmp_path) -> None:
    loose = cli(*STEER_20, "-f", "csv")
    assert loose.exit_code == 0 and loose.stdout and "steer angle" in loose.stderr
    target = tmp_path / "k.csv"
    for args in (["-f", "csv"], ["-o", str(target)], []):
        strict = cli(*STEER_20, *args, "--strict")
        assert strict.exit_code == 2 and strict.stdout == ""
        assert strict.stderr.startswith("kartcli: error: --strict: ")
        assert strict.stderr.count("\n") == loose.stderr.count("\n")  # a line each
    assert _files(tmp_path) == []


@pytest.mark.parametrize("fmt", ["csv", "json", "parquet"])
def test_a_streamed_sweep_is_refused_before_its_first_row(cli, tmp_path, fmt) -> None:
    loose = cli(*BEYOND, "-f", fmt, "-o", str(tmp_path / f"loose.{fmt}"))
    assert loose.exit_code == 0
    assert "points at or above the critical speed" in loose.stderr
    target = tmp_path / f"strict.{fmt}"
    strict = cli(*BEYOND, "-o", str(target), "--strict")
    assert strict.exit_code == 2 and strict.stdout == ""
    assert strict.stderr == loose.stderr.replace("kartcli: warning: ", "kartcli: error: --strict: ")
    assert not target.exists()


def test_a_streamed_sweep_to_stdout_writes_nothing(cli) -> None:
    strict = cli(*BEYOND, "-f", "csv", "--strict")
    assert strict.exit_code == 2 and strict.stdout == ""
    assert strict.stderr.startswith(
        "kartcli: error: --strict: oversteer (kart): points at or above the critical speed"
    )


def test_a_plot_with_warnings_is_not_written(cli, tmp_path) -> None:
    target = tmp_path / "k.png"
    # speeds given past the critical speed are warned of (the default range's are not)
    args = ("diagram", "oversteer", "--kind", "gradient-vs-speed", "--speed", "5:45:5")
    loose = cli(*args, "-o", str(target))
    assert loose.exit_code == 0 and "critical speed" in loose.stderr and target.exists()
    target.unlink()
    strict = cli(*args, "-o", str(target), "--strict")
    assert strict.exit_code == 2 and not target.exists()
    assert strict.stderr == loose.stderr.replace("kartcli: warning: ", "kartcli: error: --strict: ")


def test_no_warning_no_difference(cli) -> None:
    loose = cli("critical-speed", "reference", "oversteer", "-f", "csv")
    strict = cli("critical-speed", "reference", "oversteer", "-f", "csv", "--strict")
    assert (strict.exit_code, strict.stdout, strict.stderr) == (0, loose.stdout, "")


def test_every_command_takes_strict_and_those_with_a_format_columns() -> None:
    """Registered in one place (kartcli.cli.process.KartcliCommand), so a command added later
    has them too; --columns where there are columns, those of a --format."""
    import typer.main

    group: Any = typer.main.get_command(app)
    for name, command in group.commands.items():
        options = {opt for param in command.params for opt in getattr(param, "opts", [])}
        assert "--strict" in options, name
        assert ("--columns" in options) is ("--format" in options), name
    assert "--columns" not in {o for p in group.commands["import"].params for o in p.opts}
