"""`kartcli check` on the figures of a logged lap: a requirement with `log` and `lap`,
its value each config's replay of the lap (`kartcli replay`), its problems one line each."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from kartcli.analysis import replay as replaying
from kartcli.analysis.figures import FIGURES, LAP_FIGURES
from kartcli.inputs.shipped import EXAMPLES_DIR
from tests.conftest import number, read_csv
from tests.test_cli_check import COLUMNS, JUNIT_XSD, line_of, spec
from tests.test_logs import EXCERPT

LAP_SPEC = EXAMPLES_DIR / "lap-requirements.yaml"


def _spec(directory: Path, body: str, configs: str = "[reference, narrow-rear]") -> str:
    """A requirements file beside a copy of the SSKC excerpt (``laps.csv``)."""
    shutil.copy(EXCERPT, directory / "laps.csv")
    return spec(directory, body, configs)


def _replayed(cli, *args: str) -> dict[tuple[str, int, str], float]:
    run = cli("replay", *args, "--log", str(EXCERPT), "--lap", "all", "-f", "json")
    assert run.exit_code == 0, run.stderr
    return {(r["setup"], r["lap"], r["figure"]): r["value"] for r in json.loads(run.stdout)}


def test_the_lap_figures_are_replays_and_none_of_the_registrys() -> None:
    assert set(LAP_FIGURES).isdisjoint(FIGURES)
    linear = {n for n, f in LAP_FIGURES.items() if not f.nonlinear}
    nonlinear = set(LAP_FIGURES) - linear
    assert linear <= set(replaying.LAP_FIGURES) - {"lap_time", "distance", "skipped_share"}
    assert nonlinear <= set(replaying.NONLINEAR_LAP_FIGURES) - set(replaying.LAP_FIGURES)


def test_a_lap_requirement_is_judged_on_each_configs_replay_of_the_lap(cli, tmp_path) -> None:
    path = _spec(
        tmp_path,
        """\
        - figure: rear_scrub_energy
          log: laps.csv
          max: 13 kJ
        - figure: peak_steer_angle
          log: laps.csv
          lap: 2
          min: 0.2 rad
        """,
    )
    run = cli("check", path, "-f", "csv")
    assert run.exit_code == 4, run.stderr
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS
    replayed = _replayed(cli, "reference", "narrow-rear")
    assert [(r["config"], r["requirement"], r["figure"]) for r in rows] == [
        (config, name, figure)
        for config in ("reference", "narrow-rear")
        for name, figure in (
            ("rear_scrub_energy ≤ 13 kJ on lap 3 (the best) of laps.csv", "rear_scrub_energy"),
            ("peak_steer_angle ≥ 0.2 rad on lap 2 of laps.csv", "peak_steer_angle"),
        )
    ]
    for row in rows:
        lap = 3 if row["figure"] == "rear_scrub_energy" else 2
        assert number(row["value"]) == replayed[(row["config"], lap, row["figure"])]
        assert row["model"] == "kart"
        assert all(row[c] == "" for c in ("manoeuvre", "speed", "radius", "note"))
    scrub = {r["config"]: r for r in rows if r["figure"] == "rear_scrub_energy"}
    # the limit in SI, and a narrower rear axle scrubs (1.14 / 1.2)² of the energy (Mz2 ∝ t2²)
    assert scrub["reference"]["max"] == "13000.0" and scrub["reference"]["unit"] == "J"
    assert number(scrub["narrow-rear"]["value"]) == pytest.approx(
        number(scrub["reference"]["value"]) * (1.14 / 1.2) ** 2, rel=1e-9
    )
    verdicts = {(r["config"], r["figure"]): r["passed"] for r in rows}
    # 13.6 kJ and 12.3 kJ (docs/commands/replay.md): above and below the 13 kJ
    assert verdicts[("reference", "rear_scrub_energy")] == "false"
    assert verdicts[("narrow-rear", "rear_scrub_energy")] == "true"
    assert run.stderr.splitlines()[-1].startswith(
        "kartcli: error: check: 1 of 4 failed: reference:"
    )


def test_a_nonlinear_lap_figure_is_the_nonlinear_replays(cli, tmp_path) -> None:
    path = _spec(
        tmp_path,
        """\
        - figure: grip_limit_share
          log: laps.csv
          lap: 3
          max: 30 %
        """,
        configs="[lot-kart-2016]",
    )
    run = cli("check", path, "-f", "json")
    assert run.exit_code == 0, run.stderr
    (row,) = json.loads(run.stdout)
    expected = _replayed(cli, "lot-kart-2016", "--model", "nonlinear")
    assert row["value"] == expected[("lot-kart-2016", 3, "grip_limit_share")]
    assert 0 < row["value"] <= 0.3 and row["max"] == 0.3 and row["passed"] is True
    # a config without what the nonlinear model needs: one line, exit 2, no rows
    path = _spec(tmp_path, "- {figure: grip_limit_share, log: laps.csv, max: 0.3}\n")
    run = cli("check", path, "-f", "json")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr.startswith("kartcli: error: reference: the nonlinear model needs")
    assert len(run.stderr.splitlines()) == 1


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            "- {figure: rear_scrub_energy, max: 12 kJ}",
            "requirement 1 (rear_scrub_energy): rear_scrub_energy is a figure of a logged lap; "
            "give log: FILE (and lap)",
        ),
        (
            "- {figure: rear_scrub_energy, log: laps.csv, speed: 15, max: 12 kJ}",
            "requirement 1 (rear_scrub_energy): rear_scrub_energy is a figure of a logged lap, "
            "whose speeds and curvatures are the log's: no speed; it takes name, figure, log, "
            "lap, min, max, equals",
        ),
        (
            "- {figure: critical_speed, log: laps.csv, min: 100 km/h}",
            "requirement 1 (critical_speed): log: only a figure of a logged lap takes a log and "
            "a lap (" + ", ".join(LAP_FIGURES) + ")",
        ),
        (
            "- {figure: rear_scrub_energy, log: laps.csv, lap: 9, max: 12 kJ}",
            "requirement 1 (rear_scrub_energy): lap: '9': expected best or a lap number of "
            "laps.csv, 1 to 3",
        ),
        (
            "- {figure: rear_scrub_energy, log: laps.csv, max: 12 deg}",
            "requirement 1 (rear_scrub_energy): max:",
        ),
        (
            "- {figure: rear_scrub_energy, log: none.csv, max: 12 kJ}",
            "requirement 1 (rear_scrub_energy): log: ",
        ),
    ],
)
def test_a_bad_lap_requirement_is_one_line_on_its_line(cli, tmp_path, body, message) -> None:
    path = _spec(tmp_path, body + "\n")
    run = cli("check", path)
    assert run.exit_code == 2
    assert run.stdout == ""
    (line,) = run.stderr.splitlines()
    assert line.startswith(f"kartcli: error: {path}:3: {message}"), line


def test_the_docs_example_in_junit_and_annotations(cli, tmp_path, monkeypatch) -> None:
    import xmlschema

    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    report = tmp_path / "report.xml"
    run = cli("check", str(LAP_SPEC), "--junit", str(report), "-f", "csv")
    assert run.exit_code == 4
    xmlschema.XMLSchema(JUNIT_XSD).validate(report)
    root = ET.parse(report).getroot()
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("4", "2", "0")
    failures = [
        (case.get("classname"), case.get("name"), case.find("failure"))
        for case in root.iter("testcase")
        if case.find("failure") is not None
    ]
    assert [(c, n) for c, n, _ in failures] == [
        ("reference", "scrub on the reference lap"),
        ("reference", "peak_steer_angle ≤ 12 deg on lap 2 of sskc-laps.csv"),
    ]
    _, rows = read_csv(run.stdout)
    value = number(rows[0]["value"])
    first = failures[0][2]
    assert first is not None
    assert (
        first.get("message")
        == f"rear_scrub_energy must be ≤ 13 kJ; got {value / 1e3:.4g} kJ on lap 3"
    )
    annotations = [line for line in run.stderr.splitlines() if line.startswith("::error")]
    assert [a.split(",")[1] for a in annotations] == [
        f"line={line_of(LAP_SPEC, '- name: scrub')}",
        f"line={line_of(LAP_SPEC, '- figure: peak_steer_angle')}",
    ]


def test_the_docs_show_the_shipped_lap_requirements_as_they_are() -> None:
    page = (Path(__file__).parent.parent / "docs" / "commands" / "check.md").read_text()
    shown = page.split("<!-- lap-requirements.yaml -->\n")[1].split("<!-- /lap-requirements")[0]
    assert shown.removeprefix("```yaml\n").removesuffix("```\n") == LAP_SPEC.read_text()
