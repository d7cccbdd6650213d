"""The documentation's example inputs are shipped (issue 21): commands take them by their file
names from any directory, as they take the shipped configs by their names, so that every
example of the docs runs for a user who installed only the wheel. A file of one's own of
that name always comes first."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from kartcli.inputs.shipped import EXAMPLES_DIR, SHIPPED_DIR, shipped_configs, shipped_file
from tests.conftest import read_csv

ROOT = Path(__file__).parent.parent
EXAMPLES = sorted(p.name for p in (ROOT / "docs" / "examples").iterdir())


def test_every_example_input_is_shipped_in_the_wheel() -> None:
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    included = pyproject["tool"]["hatch"]["build"]["targets"]["wheel"]["force-include"]
    assert included["docs/examples"] == "kartcli/docs/examples"
    assert EXAMPLES_DIR.resolve() == (ROOT / "docs" / "examples").resolve()  # the source tree
    assert EXAMPLES


@pytest.mark.parametrize("name", EXAMPLES)
def test_shipped_file_finds_each_example_by_its_file_name(name: str) -> None:
    assert shipped_file(name) == EXAMPLES_DIR / name


@pytest.mark.parametrize(
    "name", ["club-kart", "./club-kart.xml", "docs/club-kart.xml", "nothing.xml", "", "..", "."]
)
def test_shipped_file_takes_bare_file_names_only(name: str) -> None:
    assert shipped_file(name) is None


def test_the_shipped_configs_directory_is_searched_too() -> None:
    assert shipped_file("requirements.yaml") == SHIPPED_DIR / "requirements.yaml"
    assert shipped_file("reference.yaml") == SHIPPED_DIR / "reference.yaml"


def test_the_shipped_configs_are_what_they_were() -> None:
    """The examples are not shipped configs: completion and messages list the same names."""
    assert not {Path(name).stem for name in EXAMPLES} & set(shipped_configs())


@pytest.fixture
def elsewhere(tmp_path, monkeypatch) -> Path:
    """An empty working directory, as a user's who installed only the wheel."""
    monkeypatch.chdir(tmp_path)
    return Path(tmp_path)


def test_a_kart_file_by_its_file_name(cli, elsewhere) -> None:
    run = cli("show", "club-kart-tyres.yaml", "-f", "csv", "--columns", "config,parameter,value")
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    assert {r["config"] for r in rows} == {"club-kart-tyres"}
    assert {"parameter": "mass", "value": "172.0", "config": "club-kart-tyres"} in rows


def test_a_vehicle_file_by_its_file_name(cli, elsewhere) -> None:
    imported = cli("import", "club-kart.xml")
    assert imported.exit_code == 0, imported.stderr
    assert imported.stdout.startswith(
        "# Kart file written by kartcli import from the fastest-lap vehicle club-kart.xml."
    )
    compared = cli("compare", "reference", "club-kart.xml", "-f", "csv")
    assert compared.exit_code == 0, compared.stderr
    assert {r["setup"] for r in read_csv(compared.stdout)[1]} == {"reference", "club-kart"}


def test_a_requirements_file_by_its_file_name(cli, elsewhere) -> None:
    shipped = cli("check", "requirements.yaml", "-f", "csv")
    assert shipped.exit_code == 0, shipped.stderr
    failing = cli("check", "top-speed.yaml", "-f", "csv")
    assert failing.exit_code == 4
    assert {r["config"] for r in read_csv(failing.stdout)[1]} == {"reference", "oversteer"}


def test_a_file_of_ones_own_comes_first(cli, elsewhere) -> None:
    (elsewhere / "club-kart-tyres.yaml").write_text(
        (SHIPPED_DIR / "oversteer.yaml").read_text().replace("name:", "name: Mine,", 1)
    )
    run = cli("show", "club-kart-tyres.yaml", "-f", "csv", "--columns", "parameter,value")
    assert run.exit_code == 0, run.stderr
    assert {"parameter": "mass", "value": "165.0"} in read_csv(run.stdout)[1]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["show", "sub/club-kart-tyres.yaml"], "sub/club-kart-tyres.yaml: no such file"),
        (
            ["import", "./club-kart.xml"],
            "./club-kart.xml: no such file; expected a fastest-lap vehicle file (XML)",
        ),
        (
            ["check", "docs/top-speed.yaml"],
            "docs/top-speed.yaml: no such file; expected a YAML requirements file",
        ),
    ],
)
def test_a_path_with_a_directory_is_never_a_shipped_file(cli, elsewhere, args, message) -> None:
    run = cli(*args)
    assert run.exit_code == 2
    assert run.stderr == f"kartcli: error: {message}\n"
