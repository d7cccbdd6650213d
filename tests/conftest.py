"""Shared fixtures: parameter sets and a CLI runner with stdout and stderr apart."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import strategies as st
from typer.testing import CliRunner

from kartcli.cli.app import app_for
from kartcli.dynamics import Kart
from kartcli.dynamics.derivatives import PARAMETERS
from kartcli.inputs.karts import SHIPPED_DIR, kart_from_keys, load_kart
from kartcli.inputs.keys import KEY_OF_SYMBOL

#: Parameter sets the core is checked on: the shipped karts, a kart whose
#: ordinary counterpart is exactly neutral, a heavy spool-diff formula car, and
#: a light kart with a wide rear track.
PARAMETER_SETS: dict[str, Kart] = {
    "reference": load_kart("reference").kart,
    "oversteer": load_kart("oversteer").kart,
    "neutral": kart_from_keys(
        mass=160.0,
        yaw_inertia=24.0,
        wheelbase=1.04,
        cg_to_front_axle=0.64,
        rear_track=1.2,
        front_cornering_stiffness=30000.0,
        rear_cornering_stiffness=30000.0 * 0.64 / 0.40,
        rear_slip_stiffness=20000.0,
    ),
    "formula_spool": kart_from_keys(
        mass=650.0,
        yaw_inertia=900.0,
        wheelbase=3.0,
        rear_weight_fraction=0.6,
        rear_track=1.5,
        front_cornering_stiffness=90000.0,
        rear_cornering_stiffness=110000.0,
        rear_slip_stiffness=150000.0,
    ),
    "wide_light": kart_from_keys(
        mass=140.0,
        yaw_inertia=20.0,
        wheelbase=1.01,
        cg_to_rear_axle=0.38,
        rear_track=1.40,
        front_cornering_stiffness=22000.0,
        rear_cornering_stiffness=30000.0,
        rear_slip_stiffness=30000.0,
    ),
}


#: A saloon with a welded differential (a spool): complex eigenvalues and a yaw-rate
#: resonance, where the karts are overdamped at most speeds.
SALOON_SPOOL = kart_from_keys(
    mass=1500.0,
    yaw_inertia=2500.0,
    wheelbase=2.7,
    cg_to_front_axle=1.1,
    rear_track=1.55,
    front_cornering_stiffness=120000.0,
    rear_cornering_stiffness=180000.0,
    rear_slip_stiffness=150000.0,
)


#: The reference kart as raw YAML values, for tests that write kart files of their own.
BASE = {
    "mass": "165 kg",
    "yaw_inertia": "25 kg m^2",
    "wheelbase": "1045 mm",
    "cg_to_rear_axle": "400 mm",
    "rear_track": "1200 mm",
    "front_cornering_stiffness": "25000 N/rad",
    "rear_cornering_stiffness": "42000 N/rad",
    "rear_slip_stiffness": "24000 N",
}


def kart_yaml(drop: tuple[str, ...] = (), **changes: str) -> str:
    """The reference kart as YAML text, with keys dropped or changed (raw YAML values)."""
    values = {k: v for k, v in BASE.items() if k not in drop}
    values.update(changes)
    return "".join(f"{k}: {v}\n" for k, v in values.items())


@pytest.fixture(params=sorted(PARAMETER_SETS), ids=sorted(PARAMETER_SETS))
def kart(request: pytest.FixtureRequest) -> Kart:
    return PARAMETER_SETS[request.param]


@dataclass
class Run:
    exit_code: int
    stdout: str
    stderr: str


@pytest.fixture
def cli() -> object:
    """``cli(*args, input=None, env=None)`` runs kartcli in-process and returns exit code,
    stdout and stderr; ``input`` is stdin, ``env`` environment variables for the run.

    The app is the one the entry point builds for these arguments (``app_for``: the
    command named alone, else the index of commands), as ``kartcli`` runs them; typer
    converts every registered command's signature on each call, which for the whole app
    was most of the cost of a test's run."""
    runner = CliRunner()

    def run(*args: str, input: str | None = None, env: dict[str, str] | None = None) -> Run:
        built = app_for(list(args))
        result = runner.invoke(built, list(args), input=input, env=env, catch_exceptions=False)
        return Run(result.exit_code, result.stdout, result.stderr)

    return run


def same_stem(directory: Path, *configs: str) -> list[str]:
    """Each shipped config copied to ``directory/<config>-setup/kart.yaml``: files
    whose stems coincide. Their paths, as arguments."""
    paths = []
    for config in configs:
        path = directory / f"{config}-setup" / "kart.yaml"
        path.parent.mkdir(exist_ok=True)
        path.write_text((SHIPPED_DIR / f"{config}.yaml").read_text())
        paths.append(str(path))
    return paths


def read_csv(text: str) -> tuple[list[str], list[dict[str, str]]]:
    """Header and rows of CSV output."""
    import csv
    import io

    reader = csv.DictReader(io.StringIO(text))
    rows = list(reader)
    return list(reader.fieldnames or []), rows


def number(cell: str) -> float:
    """A CSV cell that must hold a number, as the float it round-trips to."""
    assert cell != "", "expected a number, found an empty cell"
    return float(cell)


def maybe_number(cell: str) -> float | None:
    """A CSV cell as the float it round-trips to; None when empty (does not exist)."""
    return None if cell == "" else float(cell)


# fastest-lap vehicle files, in the layout of fastest-lap's database/vehicles/kart/*.xml
# (element names and nesting from its chassis, axle, engine, brake and tyre classes),
# with numbers of kartcli's own; and Magic Formula forces written from the MF 6.1 and
# MF 5.2 (PAC2002) equations, for the checks of the tyre linearisations.

G_FASTEST_LAP = 9.81  # lion/foundation/constants.h, g0: the gravity of fastest-lap's karts

#: The README's example vehicle file, kartcli's own fictional club kart with driver, in
#: fastest-lap's kart layout: the file the vehicle-file tests change element by element.
CLUB_KART = (Path(__file__).parent.parent / "docs" / "examples" / "club-kart.xml").read_text(
    encoding="utf-8"
)


def vehicle_xml(
    changes: Mapping[str, str | None] | None = None,
    attributes: Mapping[str, Mapping[str, str | None]] | None = None,
) -> str:
    """:data:`CLUB_KART` with element texts changed, elements removed (None) or added.

    Paths are relative to ``<vehicle>`` (``"chassis/mass"``); a path that does not
    exist is created. ``attributes`` sets (or, with None, removes) attributes by
    element path, ``"."`` being ``<vehicle>`` itself.
    """
    root = ET.fromstring(CLUB_KART)
    for path, text in (changes or {}).items():
        parent_path, _, name = path.rpartition("/")
        parent = root.find(parent_path) if parent_path else root
        assert parent is not None, path
        element = parent.find(name)
        if text is None:
            assert element is not None, path
            parent.remove(element)
            continue
        if element is None:
            element = ET.SubElement(parent, name)
        element.text = text
    for path, attrib in (attributes or {}).items():
        element = root if path == "." else root.find(path)
        assert element is not None, path
        for key, value in attrib.items():
            if value is None:
                del element.attrib[key]
            else:
                element.set(key, value)
    return ET.tostring(root, encoding="unicode")


def write_vehicle(directory: Path, text: str | bytes, name: str = "kart.xml") -> str:
    """``text`` written to ``directory/name``; its path as a CONFIG argument."""
    path = directory / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return str(path)


def magic_formula(slip: complex | np.ndarray, B: np.ndarray, C: float, D: np.ndarray, E: float):
    """``D sin(C atan(B s − E (B s − atan(B s))))``, complex-safe for the complex step."""
    Bs = B * slip
    return D * np.sin(C * np.arctan(Bs - E * (Bs - np.arctan(Bs))))


def lateral_force_mf61(
    alpha,
    Fz,
    *,
    pCy1,
    pDy1,
    pEy1,
    pKy1,
    pKy2,
    pKy4,
    nominal_load,
    lambda_Fz0,
    pKy3=0.0,
    pKy5=0.0,
    gamma=0.0,
):
    """Pure-slip lateral force, MF 6.1 (Pacejka 2012, eqs. 4.E19-4.E30), no shifts, ζ = λ = 1."""
    Fz0p = lambda_Fz0 * nominal_load
    Kya = pKy1 * Fz0p * np.sin(pKy4 * np.arctan(Fz / ((pKy2 + pKy5 * gamma**2) * Fz0p)))
    Kya = Kya * (1 - pKy3 * abs(gamma))
    Dy = pDy1 * Fz
    return magic_formula(alpha, Kya / (pCy1 * Dy), pCy1, Dy, pEy1)


def lateral_force_pac2002(alpha, FZ, *, PCY1, PDY1, PEY1, PKY1, PKY2, FZ0, LFZO):
    """Pure-slip lateral force as MF 5.2 (PAC2002) writes it, with FZ0 and LFZO apart."""
    KY = PKY1 * FZ0 * np.sin(2 * np.arctan(FZ / (PKY2 * FZ0 * LFZO))) * LFZO
    DY = PDY1 * FZ
    return magic_formula(alpha, KY / (PCY1 * DY), PCY1, DY, PEY1)


def longitudinal_force_pac2002(kappa, FZ, *, PCX1, PDX1, PEX1, PKX1, PKX2, PKX3, FZ0, LFZO):
    """Pure-slip longitudinal force, MF 5.2 (PAC2002), no shifts, λ = 1."""
    DFZ = (FZ - FZ0 * LFZO) / (FZ0 * LFZO)
    KX = FZ * (PKX1 + PKX2 * DFZ) * np.exp(PKX3 * DFZ)
    DX = PDX1 * FZ
    return magic_formula(kappa, KX / (PCX1 * DX), PCX1, DX, PEX1)


def complex_step_slope(force) -> npt.NDArray[np.float64]:
    """d force / d slip at zero slip, to rounding: Im f(ih) / h."""
    h = 1e-30
    return np.asarray(np.imag(force(1j * h)) / h, dtype=float)


def central_difference_slope(force) -> npt.NDArray[np.float64]:
    h = 1e-6
    return np.asarray((force(h) - force(-h)) / (2 * h), dtype=float)


def expected_stiffnesses(xml: str) -> dict[str, float]:
    """The axle stiffnesses of a vehicle file, computed here: loads from the force and
    moment balance, slopes of the Magic Formula forces by complex step."""
    root = ET.fromstring(xml)

    def value(path: str) -> float:
        element = root.find(path)
        assert element is not None and element.text is not None
        return float(element.text)

    m = value("chassis/mass")
    a = float(root.findtext("chassis/front_axle", "").split()[0])
    b = -float(root.findtext("chassis/rear_axle", "").split()[0])
    # Two tyres share each axle; front: m g b / l, rear: m g a / l.
    Fz_front = m * G_FASTEST_LAP * b / (a + b) / 2
    Fz_rear = m * G_FASTEST_LAP * a / (a + b) / 2

    def lateral(tyre: str, Fz: float) -> float:
        c = {
            p: value(f"{tyre}/lateral/pure/{p}")
            for p in ("pCy1", "pDy1", "pEy1", "pKy1", "pKy2", "pKy4")
        }
        nominal = {
            "nominal_load": value(f"{tyre}/nominal-vertical-load"),
            "lambda_Fz0": value(f"{tyre}/lambdaFz0"),
        }
        return float(
            complex_step_slope(lambda alpha: lateral_force_mf61(alpha, Fz, **c, **nominal))
        )

    def longitudinal(tyre: str, Fz: float) -> float:
        c = {
            p.upper(): value(f"{tyre}/longitudinal/pure/{p}")
            for p in ("pCx1", "pDx1", "pEx1", "pKx1", "pKx2", "pKx3")
        }
        return float(
            complex_step_slope(
                lambda kappa: longitudinal_force_pac2002(
                    kappa,
                    Fz,
                    **c,
                    FZ0=value(f"{tyre}/nominal-vertical-load"),
                    LFZO=value(f"{tyre}/lambdaFz0"),
                )
            )
        )

    return {
        "front_cornering_stiffness": 2 * lateral("front-tire", Fz_front),
        "rear_cornering_stiffness": 2 * lateral("rear-tire", Fz_rear),
        "rear_slip_stiffness": 2 * longitudinal("rear-tire", Fz_rear),
    }


#: Modules whose import start-up is watched (tests/test_startup.py).
HEAVY = ("numpy", "yaml", "rich", "polars", "scipy", "pydantic", "matplotlib")


def loaded_after(code: str, watched: tuple[str, ...] = HEAVY) -> set[str]:
    """The ``watched`` top-level modules in sys.modules after running ``code`` in a new
    interpreter."""
    probe = (
        "import sys, json, atexit\n"
        f"atexit.register(lambda: print(json.dumps(sorted({{m.split('.')[0] for m in "
        f"sys.modules}} & set({watched!r}))), file=sys.__stderr__))\n" + code
    )
    result = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=60
    )
    return set(json.loads(result.stderr.strip().splitlines()[-1]))


def _hypothesis_profiles() -> None:
    """The suite draws the same examples on every run, so that it passes or fails the same
    way everywhere and a red run can be replayed; ``KARTCLI_HYPOTHESIS=explore`` draws new
    ones, to look for counterexamples while developing. No deadline: a loaded machine is
    not a failure."""
    import os

    from hypothesis import settings

    settings.register_profile("fixed", derandomize=True, deadline=None, print_blob=True)
    settings.register_profile("explore", deadline=None, print_blob=True)
    settings.load_profile(os.environ.get("KARTCLI_HYPOTHESIS", "fixed"))


_hypothesis_profiles()


#: The coordinates of kartcli.dynamics.derivatives' sensitivities (the model's symbols),
#: and the speed.
COORDINATES = (*PARAMETERS, "speed")
#: The kart-file key of each coordinate (the speed is no key; it keeps its name).
KEY_OF_COORDINATE = {**KEY_OF_SYMBOL, "speed": "speed"}


def exact_coordinates(kart: Kart, speed: float) -> dict[str, Any]:
    """The float kart and speed, exactly, as mpmath numbers in the sensitivity coordinates:
    ``a = f l``, ``b = (1 − f) l``."""
    import mpmath

    a, b = mpmath.mpf(kart.a), mpmath.mpf(kart.b)
    return {
        "m": mpmath.mpf(kart.m),
        "J": mpmath.mpf(kart.J),
        "l": a + b,
        "rear_weight_fraction": a / (a + b),
        "t2": mpmath.mpf(kart.t2),
        "C1": mpmath.mpf(kart.C1),
        "C2": mpmath.mpf(kart.C2),
        "Cx2": mpmath.mpf(kart.Cx2),
        "speed": mpmath.mpf(speed),
    }


def exact_state_matrix(c: dict[str, Any]) -> tuple[Any, Any, Any, Any]:
    """``A11, A12, A21, A22`` at the coordinates ``c`` (:func:`exact_coordinates`), entry by
    entry as docs/model.md, "State matrix A and input B", writes them (1/s, m/s, 1/m s, 1/s)."""
    m, J, l, f, t2, C1, C2, Cx2, u = (c[name] for name in COORDINATES)  # noqa: E741
    a, b = f * l, (1 - f) * l
    A11 = -(C1 + C2) / (m * u)
    A12 = -(a * C1 - b * C2) / (m * u) - u
    A21 = -(a * C1 - b * C2) / (J * u)
    A22 = -(a**2 * C1 + b**2 * C2 + Cx2 * t2**2 / 4) / (J * u)
    return A11, A12, A21, A22


@st.composite
def kart_keys(
    draw: st.DrawFn, rear_slip_stiffness: st.SearchStrategy[float] | None = None
) -> dict[str, float]:
    """Kart-file keys of karts and spool-diff cars across class rules and beyond, SI; the
    slip stiffness from ``rear_slip_stiffness`` when given."""
    return {
        "mass": draw(st.floats(100.0, 900.0)),
        "yaw_inertia": draw(st.floats(10.0, 1500.0)),
        "wheelbase": draw(st.floats(0.9, 3.2)),
        "rear_weight_fraction": draw(st.floats(0.3, 0.75)),
        "rear_track": draw(st.floats(0.8, 1.6)),
        "front_cornering_stiffness": draw(st.floats(1e4, 2e5)),
        "rear_cornering_stiffness": draw(st.floats(1e4, 2e5)),
        "rear_slip_stiffness": draw(
            st.floats(1e3, 3e5) if rear_slip_stiffness is None else rear_slip_stiffness
        ),
    }


def table_headers(text: str) -> list[str]:
    """The column headers of a table as kartcli prints it, each header's lines joined by
    spaces: ``["config", "model", "speed km/h", ...]``."""
    lines = text.splitlines()
    top = next(i for i, line in enumerate(lines) if line.startswith("┏"))
    bottom = next(i for i, line in enumerate(lines) if line.startswith("┡"))
    columns: list[list[str]] = []
    for line in lines[top + 1 : bottom]:
        cells = line.strip().strip("┃").split("┃")
        columns += [[] for _ in range(len(cells) - len(columns))]
        for column, cell in zip(columns, cells, strict=True):
            if cell.strip():
                column.append(cell.strip())
    return [" ".join(column) for column in columns]


@pytest.fixture(autouse=True)
def _strictness_of_the_tests_own(monkeypatch: pytest.MonkeyPatch) -> None:
    """A KARTCLI_STRICT of the shell running the tests must not make their warnings errors."""
    monkeypatch.delenv("KARTCLI_STRICT", raising=False)


@pytest.fixture(autouse=True)
def _not_on_github(monkeypatch: pytest.MonkeyPatch) -> None:
    """The tests say when they run as in GitHub Actions (``::error`` annotations on
    stderr); the machine they run on does not."""
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
    monkeypatch.delenv("GITHUB_WORKSPACE", raising=False)
