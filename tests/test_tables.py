"""Tables that fit (issue 12): on a terminal, at its width, with short headers over their
units and, when the numbers still do not fit, the least needed columns left out and
named; into a pipe or a file, every column at its natural width."""

from __future__ import annotations

import os
import pty
import re
import subprocess
import sys

import pytest

from kartcli.analysis.result import Result, Value
from kartcli.cli import writers
from kartcli.cli.render import render
from kartcli.inputs.karts import SHIPPED_DIR, load_kart
from tests.conftest import table_headers

TABLES = {
    "stability": ["stability", "reference", "oversteer"],
    "understeer": ["understeer", "oversteer", "--speed", "10,20,30"],
    "critical-speed": ["critical-speed", "reference", "oversteer"],
    "show": ["show", "oversteer"],
    "compare": ["compare", "reference", "narrow-rear", "seat-forward"],
    "sensitivity": ["sensitivity", "oversteer"],
    "sweep": ["sweep", "oversteer", "--vary", "rear_track=1.1,1.2", "--vary", "speed=10,20"],
    "check": ["check", str(SHIPPED_DIR / "requirements.yaml")],
    "step-steer": ["step-steer", "reference", "oversteer", "--speed", "80km/h"],
    "frequency-response": ["frequency-response", "reference", "--speed", "30,80km/h"],
    "turn": ["turn", "reference", "--radius", "10", "--lateral-acceleration", "0.5g"],
    "limit": ["limit", "lot-kart-2016", "--speed", "30,60km/h"],
    "calibrate": ["calibrate", "lot-kart-2016", "--log", "sskc-laps.csv", "--bootstrap", "0"],
    "handling": ["handling", "lot-kart-2016", "--speed", "60km/h", "--points", "4"],
    "montecarlo": [
        "montecarlo",
        "oversteer",
        "--tolerance",
        "rear_cornering_stiffness=±15%",
        "--samples",
        "2000",
        "--seed",
        "1",
    ],
    "target": [
        "target",
        "reference",
        "--figure",
        "neutral_steer_speed",
        "--value",
        "90km/h",
        "--adjust",
        "rear_weight_fraction",
    ],
    "figures": ["figures"],
    "log": ["log", "sskc-laps.csv"],
    "replay": ["replay", "reference", "narrow-rear", "--log", "sskc-laps.csv"],
    "diagram": ["diagram", "reference", "-f", "csv"],  # no table: CSV whatever the terminal
}
#: What a terminal shows a table at most.
WIDTHS = (80, 120)
#: The commands that print no table: import writes a kart file.
NO_TABLE = ("import",)


def test_every_command_that_prints_a_table_is_fitted_here() -> None:
    """A new command is in TABLES (or, printing none, in NO_TABLE), so that its table is
    measured at every width below."""
    from kartcli.cli.app import COMMANDS

    assert sorted((*TABLES, *NO_TABLE)) == sorted(COMMANDS)


def _on_terminal(cli, monkeypatch, width: int, *args: str):
    """Run as if stdout were a terminal of ``width`` columns (without colour, to measure)."""
    monkeypatch.setattr(writers, "terminal_width", lambda: width)
    monkeypatch.setenv("NO_COLOR", "1")
    return cli(*args)


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", [n for n in TABLES if n != "diagram"])
def test_a_table_fits_the_terminal_and_cuts_nothing(cli, monkeypatch, name, width) -> None:
    run = _on_terminal(cli, monkeypatch, width, *TABLES[name])
    assert run.exit_code == 0, run.stderr
    lines = run.stdout.splitlines()
    assert max(len(line) for line in lines) <= width, name
    assert "…" not in run.stdout  # no cell or header truncated
    natural = cli(*TABLES[name]).stdout
    if max(len(line) for line in natural.splitlines()) <= width:
        assert run.stdout == natural  # what fits is shown as into a pipe


def test_stability_at_80_columns_leaves_out_the_least_needed_and_says_so(cli, monkeypatch) -> None:
    run = _on_terminal(cli, monkeypatch, 80, *TABLES["stability"])
    assert table_headers(run.stdout) == [
        "config",
        "model",
        "speed km/h",
        "Re λ1 1/s",
        "natural frequency Hz",
        "damping ratio",
        "stable",
    ]
    note = " ".join(run.stdout.split("└")[-1].splitlines()[1:])
    assert note == (
        "Left out to fit 80 columns: trace, determinant, eigenvalue_1_im, eigenvalue_2_re, "
        "eigenvalue_2_im (--columns or --format csv shows them)."
    )


def test_step_steer_at_80_columns_keeps_its_response_metrics(cli, monkeypatch) -> None:
    """The metrics are what a step-steer test is for; the steady values (a_y's is the level
    asked for) go first (issue 24: every metric went, and only the steady values stayed)."""
    run = _on_terminal(cli, monkeypatch, 80, *TABLES["step-steer"])
    assert max(len(line) for line in run.stdout.splitlines()) <= 80
    headers = table_headers(run.stdout)
    assert headers[:3] == ["config", "model", "speed km/h"]
    for kept in (
        "yaw rate response time s",
        "yaw rate peak time s",
        "yaw rate overshoot %",
    ):
        assert kept in headers
    assert not any("steady" in h for h in headers)
    assert "0.06416" in run.stdout  # the reference kart's yaw-rate response time (doc page)


def test_turn_at_80_columns_keeps_tractive_force_and_scrub_power(cli, monkeypatch) -> None:
    run = _on_terminal(cli, monkeypatch, 80, *TABLES["turn"])
    assert max(len(line) for line in run.stdout.splitlines()) <= 80
    headers = table_headers(run.stdout)
    assert headers[:5] == ["config", "model", "speed km/h", "radius m", "steer deg"]
    assert "tractive force N" in headers and "scrub power W" in headers


@pytest.mark.parametrize("configs", [["oversteer"], ["reference", "formula-clutch"]])
def test_show_at_80_columns_keeps_value_and_unit_and_wraps_the_description(
    cli, monkeypatch, configs
) -> None:
    run = _on_terminal(cli, monkeypatch, 80, "show", *configs)
    assert max(len(line) for line in run.stdout.splitlines()) <= 80
    assert table_headers(run.stdout) == ["config", "parameter", "value", "unit"]
    assert "│ kg m² │" in run.stdout and "│ N/rad │" in run.stdout
    description = load_kart(configs[0]).text["description"]
    body = run.stdout.split("┡")[1]
    cells = [line.split("│")[3] for line in body.splitlines() if line.startswith("│")]
    words = [w for cell in cells for w in cell.split()]
    # the description's words, in order, wrapped over several lines of its cell
    assert " ".join(description.split()) in " ".join(words)
    assert "Left out to fit 80 columns: engineering, source" in run.stdout.replace("\n", " ")


def test_stability_at_120_columns_shows_every_column_with_wrapped_headers(cli, monkeypatch) -> None:
    run = _on_terminal(cli, monkeypatch, 120, *TABLES["stability"])
    assert len(table_headers(run.stdout)) == 12
    assert "Left out" not in run.stdout


def test_into_a_pipe_a_table_keeps_every_column_on_one_line_each(cli) -> None:
    run = cli(*TABLES["stability"])
    headers = table_headers(run.stdout)
    assert len(headers) == 12 and headers[3] == "tr A 1/s"
    assert max(len(line) for line in run.stdout.splitlines()) > 120
    header_rows = run.stdout.split("┡")[0].splitlines()[2:]
    assert len(header_rows) == 2  # the short name, then the unit


def test_compare_stacks_each_setup_on_a_narrow_terminal(cli, monkeypatch) -> None:
    run = _on_terminal(cli, monkeypatch, 80, *TABLES["compare"])
    assert table_headers(run.stdout) == [
        "figure",
        "unit",
        "reference (base)",
        "narrow-rear Δ narrow-rear",
        "seat-forward Δ seat-forward",
    ]
    assert "-0.1285" in run.stdout and "(towards" in run.stdout


def test_large_numbers_are_written_out_and_small_ones_keep_four_digits() -> None:
    rows: list[dict[str, Value]] = [
        {"config": "a", "rear_slip_stiffness": 24000.0, "understeer_gradient": 1e-9}
    ]
    text = render(Result("t", ("config", "rear_slip_stiffness", "understeer_gradient"), rows))
    assert "24000" in text and "2.4e+04" not in text
    assert "5.619e-07" in text  # 1e-9 rad/(m/s²) in deg/g


def test_columns_picks_and_orders_in_every_format(cli) -> None:
    picked = ["--columns", "speed,damping_ratio", "--columns", "config"]
    csv = cli("stability", "oversteer", "--speed", "10", *picked, "-f", "csv")
    assert csv.stdout.splitlines()[0] == "speed,damping_ratio,config"
    json = cli("stability", "oversteer", "--speed", "10", *picked, "-f", "json")
    assert list(__import__("json").loads(json.stdout)[0]) == ["speed", "damping_ratio", "config"]
    table = cli("stability", "oversteer", "--speed", "10", *picked)
    assert table_headers(table.stdout) == ["speed km/h", "damping ratio", "config"]


def test_columns_of_a_streamed_sweep(cli, tmp_path) -> None:
    target = tmp_path / "s.csv"
    run = cli(
        "sweep", "oversteer", "--vary", "speed=10,20", "--columns", "speed,model,stable",
        "-o", str(target),
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    assert target.read_text().splitlines() == [
        "speed,model,stable",
        "10.0,kart,true",
        "10.0,ordinary,true",
        "20.0,kart,true",
        "20.0,ordinary,true",
    ]


def test_columns_keeps_a_column_the_table_would_drop_as_empty(cli) -> None:
    run = cli(
        "understeer",
        "reference",
        "--speed",
        "10",
        "--columns",
        "config,radius,K".replace("K", "understeer_gradient"),
    )
    assert table_headers(run.stdout) == ["config", "radius m", "K deg/g"]
    assert "—" in run.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--columns", "sped"], "--columns sped: no such column (did you mean 'speed'?)"),
        (
            ["--columns", "yaw_rate_gain"],
            "--columns yaw_rate_gain: not a column of this output; its columns are config, "
            "model, critical_speed, neutral_steer_speed, characteristic_speed",
        ),
        (["--columns", "config,config"], "--columns: a column is listed twice"),
    ],
)
def test_bad_columns(cli, args, message) -> None:
    run = cli("critical-speed", "reference", *args)
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == f"kartcli: error: {message}\n"


def test_titles_show_the_names_and_the_config_column_the_stems(cli) -> None:
    run = cli("critical-speed", "reference", "oversteer")
    assert run.stdout.splitlines()[0] == (
        "Critical speed: Lot & Dal Bianco 2016 kart (reference); Rear-biased oversteer setup "
        "(oversteer)"
    )
    assert "│ oversteer │ kart " in run.stdout
    csv = cli("critical-speed", "oversteer", "-f", "csv")
    assert "Rear-biased" not in csv.stdout and csv.stdout.splitlines()[1].startswith("oversteer,")


def _in_a_terminal(args: list[str], env: dict[str, str]) -> str:
    """kartcli's stdout when it is a terminal (a pseudo-terminal), colours taken out."""
    leader, follower = pty.openpty()
    with subprocess.Popen(
        [sys.executable, "-m", "kartcli", *args],
        stdout=follower,
        stderr=subprocess.PIPE,
        env={**os.environ, **env},
    ) as process:
        os.close(follower)
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:  # the other end is closed: all is read
                break
            if not chunk:
                break
            chunks.append(chunk)
        assert process.wait(timeout=60) == 0
    os.close(leader)
    return re.sub(r"\x1b\[[0-9;]*m", "", b"".join(chunks).decode()).replace("\r\n", "\n")


@pytest.mark.parametrize("width", WIDTHS)
def test_a_real_terminal_of_the_width_columns_says(width: int) -> None:
    shown = _in_a_terminal(TABLES["stability"], {"COLUMNS": str(width)})
    assert max(len(line) for line in shown.splitlines()) <= width
    assert ("Left out to fit" in shown) is (width == 80)


def test_no_colour_when_no_color_is_set() -> None:
    leader, follower = pty.openpty()
    with subprocess.Popen(
        [sys.executable, "-m", "kartcli", "critical-speed", "reference"],
        stdout=follower,
        env={**os.environ, "COLUMNS": "100", "NO_COLOR": "1"},
    ) as process:
        os.close(follower)
        data = b""
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:
                break
            if not chunk:
                break
            data += chunk
        assert process.wait(timeout=60) == 0
    os.close(leader)
    assert b"\x1b[" not in data and "Critical speed" in data.decode()


def test_a_terminal_too_narrow_for_any_table_keeps_a_column() -> None:
    from kartcli.cli.render import fit

    assert fit(["a", "b"], [["12345", "1"]], [1, 0], 4) == [5, 0]
    # the identifying columns stay even when they alone are too wide, at their narrowest
    assert fit(["config", "x"], [["a-long-config-name", "1.5"]], [3, 3], 10) == [18, 3]


def test_a_table_too_long_to_read_is_refused_for_every_command(cli) -> None:
    run = cli("understeer", "reference", "--speed", "1:6000:1")
    assert (run.exit_code, run.stdout) == (2, "")
    assert run.stderr == (
        "kartcli: error: --format table: 12,000 rows is too many for a table (at most "
        "10,000); use --format csv or json\n"
    )
    csv = cli("understeer", "reference", "--speed", "1:6000:1", "-f", "csv")
    assert csv.exit_code == 0 and len(csv.stdout.splitlines()) == 1 + 12_000
