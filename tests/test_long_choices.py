"""One-line errors stay readable (issue 24): a list of valid choices longer than about ten
is cut, with where the whole list is (``kartcli figures`` for figures)."""

from __future__ import annotations

import pytest

from kartcli.analysis.figures import ALIASES, FIGURES
from kartcli.errors import choices

FIGURE_POINTER = "; see `kartcli figures`"


def test_a_short_list_is_shown_whole_and_a_long_one_cut_after_ten() -> None:
    names = [f"n{i}" for i in range(1, 14)]
    assert choices(names[:12], "X") == ", ".join(names[:12])
    assert choices(names, "X") == "n1, n2, n3, n4, n5, n6, n7, n8, n9, n10, … (13 in all); see X"


def _one_line(run, *, pointer: str = FIGURE_POINTER, hint: str = "") -> str:
    assert run.exit_code == 2 and run.stdout == ""
    lines = run.stderr.splitlines()
    assert len(lines) == 1, run.stderr
    line: str = lines[0]
    assert line.endswith(pointer), line
    assert hint in line
    # ten names and the pointer, not the whole registry
    assert "lateral_acceleration_bandwidth" not in line
    assert len(line) < 500, len(line)  # the whole list made lines of 900 characters and more
    return line


UNKNOWN_FIGURE = [
    ("target", "reference", "--figure", "stabel", "--value", "1", "--adjust", "mass"),
    ("montecarlo", "reference", "--tolerance", "mass=±1kg", "--figures", "stabel"),
    ("sweep", "reference", "--vary", "speed=10,20", "--figures", "stabel"),
]


@pytest.mark.parametrize("args", UNKNOWN_FIGURE, ids=lambda a: a[0])
def test_an_unknown_figure_lists_ten_and_points_to_kartcli_figures(cli, args) -> None:
    line = _one_line(cli(*args), hint="(did you mean 'stable'?)")
    total = len(FIGURES) + (len(ALIASES) if args[0] != "sweep" else 0)
    assert f"({total} in all)" in line


def test_a_requirement_with_an_unknown_figure_points_to_kartcli_figures(cli, tmp_path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text("configs: [reference]\nrequirements:\n  - figure: stabel\n    equals: true\n")
    line = _one_line(cli("check", str(spec)), hint="(did you mean 'stable'?)")
    assert ":3: requirement 1: unknown figure 'stabel'" in line


@pytest.mark.parametrize(
    "args",
    [
        ("target", "reference", "--figure", "critical_speed", "--value", "1", "--adjust", "mas"),
        ("montecarlo", "reference", "--tolerance", "mas=±1"),
    ],
    ids=lambda a: a[0],
)
def test_an_unknown_key_lists_ten_and_points_to_the_key_table(cli, args) -> None:
    _one_line(cli(*args), pointer="; see the keys of docs/kart-file.md", hint="'mass'")


def test_an_unknown_column_of_a_wide_output_points_to_the_csv_header(cli) -> None:
    run = cli("step-steer", "reference", "--columns", "config,critical_speed")
    line = _one_line(run, pointer="; see the header of --format csv without --columns")
    assert "(14 in all)" in line
    # a short list stays whole
    run = cli("critical-speed", "reference", "--columns", "config,damping_ratio")
    assert run.stderr == (
        "kartcli: error: --columns damping_ratio: not a column of this output; its columns are "
        "config, model, critical_speed, neutral_steer_speed, characteristic_speed\n"
    )


def test_a_sweep_of_a_figure_at_a_point_says_which_vary_gives_it(cli) -> None:
    run = cli("sweep", "reference", "--vary", "rear_track=1.1,1.2", "--figures", "K@u=60km/h")
    assert run.exit_code == 2  # not a figure: unknown
    run = cli(
        "sweep", "reference", "--vary", "rear_track=1.1,1.2",
        "--figures", "understeer_gradient@u=60km/h@ay=0.4g",
    )  # fmt: skip
    assert run.exit_code == 2
    assert run.stderr == (
        "kartcli: error: --figures understeer_gradient@u=60km/h@ay=0.4g: a sweep takes its "
        "points from its grid; give understeer_gradient with --vary speed=60km/h and "
        "--vary lateral_acceleration=0.4g\n"
    )
