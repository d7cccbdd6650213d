"""The Figure registry: every declaration checked against an evaluation, and no module
outside it that picks a figure out by its name."""

from __future__ import annotations

import ast
import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

import kartcli
from kartcli import dynamics
from kartcli.analysis.figure_points import figure_at
from kartcli.analysis.figures import (
    ALIASES,
    DEFAULT_TEST,
    FIGURES,
    Evaluation,
    Figure,
    column_of,
    named,
    row_name,
)
from kartcli.inputs.columns import COLUMNS
from kartcli.inputs.karts import load_kart
from kartcli.manoeuvre import Manoeuvre

PACKAGE = Path(kartcli.__file__).parent
#: A kart of each differential: locked, viscous coupling, clutch.
KARTS = {name: load_kart(name).kart for name in ("reference", "formula-viscous", "formula-clutch")}
#: An operating point (SI) inside every shipped kart's steady range.
POINT = {"speed": 12.0, "radius": 25.0, "steer_angle": 0.03, "lateral_acceleration": 3.0}
#: Each figure under each manoeuvre.
CASES = [(name, m) for name in FIGURES for m in Manoeuvre]


def _grid(figure: Figure, manoeuvre: Manoeuvre, kart: dynamics.Kart) -> dict[str, np.ndarray]:
    """What the figure needs, and, for a figure of a line a differential bends, the point
    on that line (a lateral acceleration with the manoeuvre's held variable)."""
    wanted = set(figure.needs(manoeuvre))
    if figure.on_line and kart.differential not in (
        dynamics.Differential.LOCKED,
        dynamics.Differential.OPEN,
    ):
        wanted |= {"lateral_acceleration", manoeuvre.held}
    return {v: np.array([POINT[v]]) for v in POINT if v in wanted}


def _value(name: str, kart: dynamics.Kart, manoeuvre: Manoeuvre, grid, test=DEFAULT_TEST):
    with np.errstate(all="ignore"):
        return np.asarray(FIGURES[name].compute(Evaluation(kart, grid, manoeuvre, test)))


# ---- the declarations, against evaluations -------------------------------------------------


@pytest.mark.parametrize(("name", "manoeuvre"), CASES)
def test_a_figure_is_boolean_exactly_when_it_says_so(name, manoeuvre) -> None:
    figure = FIGURES[name]
    for kart in KARTS.values():
        value = _value(name, kart, manoeuvre, _grid(figure, manoeuvre, kart))
        assert (value.dtype == bool) is figure.boolean, (name, kart.differential)


@pytest.mark.parametrize(("name", "manoeuvre"), CASES)
def test_a_figure_needs_what_it_declares_and_nothing_more(name, manoeuvre) -> None:
    figure = FIGURES[name]
    kart = KARTS["reference"]  # a locked axle: straight lines, no point on them needed
    grid = _grid(figure, manoeuvre, kart)
    assert set(grid) == set(figure.needs(manoeuvre))
    assert np.shape(_value(name, kart, manoeuvre, grid)) in ((), (1,))
    for variable in grid:
        fewer = {k: v for k, v in grid.items() if k != variable}
        with pytest.raises((KeyError, ValueError, dynamics.OperatingPointError)):
            _value(name, kart, manoeuvre, fewer)


@pytest.mark.parametrize("name", list(FIGURES))
def test_a_figure_needs_a_point_on_a_bent_line_exactly_when_it_lies_on_one(name) -> None:
    figure = FIGURES[name]
    raised = []
    for kart_name in ("formula-viscous", "formula-clutch"):
        kart = KARTS[kart_name]
        for m in Manoeuvre:
            grid = {v: np.array([POINT[v]]) for v in figure.needs(m)}
            try:
                _value(name, kart, m, grid)
            except dynamics.OperatingPointError:
                raised.append((kart_name, m))
            # with a point on the line, every figure has a value
            _value(name, kart, m, _grid(figure, m, kart))
    assert bool(raised) is figure.on_line, raised


_BASE = {"m": (1, 0, 0), "kg": (0, 1, 0), "s": (0, 0, 1), "rad": (0, 0, 0), "Hz": (0, 0, -1)}
_BASE["N"] = (1, 1, -2)


def _dimension(unit: str) -> tuple[int, ...]:
    """The exponents of length, mass and time of an SI unit as columns write it
    (``rad/(m/s²)``, ``s·rad``, ``1/s²``)."""
    tokens = re.findall(r"[A-Za-z]+|[²³]|[()/·1]", unit)
    assert "".join(tokens) == unit.replace(" ", ""), unit

    def expression(i: int) -> tuple[tuple[int, ...], int]:
        found, i = factor(i)
        while i < len(tokens) and tokens[i] in "/·":
            sign = -1 if tokens[i] == "/" else 1
            right, i = factor(i + 1)
            found = tuple(a + sign * b for a, b in zip(found, right, strict=True))
        return found, i

    def factor(i: int) -> tuple[tuple[int, ...], int]:
        if tokens[i] == "(":
            found, i = expression(i + 1)
            assert tokens[i] == ")"
        else:
            found = (0, 0, 0) if tokens[i] == "1" else _BASE[tokens[i]]
        i += 1
        if i < len(tokens) and tokens[i] in "²³":
            power = 2 if tokens[i] == "²" else 3
            found, i = tuple(power * e for e in found), i + 1
        return found, i

    if not unit:
        return (0, 0, 0)
    found, end = expression(0)
    assert end == len(tokens), unit
    return found


#: The dimensions of the kart's symbols (length, mass, time), as kartcli.dynamics.Kart has them.
_KART = {
    "m": (0, 1, 0),
    "J": (2, 1, 0),
    "a": (1, 0, 0),
    "b": (1, 0, 0),
    "t2": (1, 0, 0),
    "R0": (1, 0, 0),
    "C1": (1, 1, -2),
    "C2": (1, 1, -2),
    "Cx2": (1, 1, -2),
    "c": (2, 1, -1),
    "Tp": (2, 1, -2),
    "steering_ratio": (0, 0, 0),
}
_OPERATING = {
    "speed": (1, 0, -1),
    "radius": (1, 0, 0),
    "steer_angle": (0, 0, 0),
    "lateral_acceleration": (1, 0, -2),
}


def _factor(scales: tuple[float, ...], dimension: tuple[int, ...]) -> float:
    return math.prod(s**e for s, e in zip(scales, dimension, strict=True))


@pytest.mark.parametrize(("name", "manoeuvre"), CASES)
def test_a_figure_has_the_unit_it_declares(name, manoeuvre) -> None:
    """Rescaling length, mass and time rescales every input by its dimension: a figure in
    its declared SI unit rescales by that unit's dimension, whatever the kart."""
    figure = FIGURES[name]
    assert figure.si_unit == COLUMNS[name].si_unit == figure.column.si_unit
    assert figure.table_unit == COLUMNS[name].table_unit
    # the phase at 1 Hz is taken at a fixed frequency: only length and mass may change
    scales = (1.7, 2.3, 1.0 if name.endswith("_1hz") else 1.3)
    test = DEFAULT_TEST._replace(
        ramp_time=DEFAULT_TEST.ramp_time * _factor(scales, (0, 0, 1)),
        lateral_acceleration=DEFAULT_TEST.lateral_acceleration * _factor(scales, (1, 0, -2)),
    )
    for kart in KARTS.values():
        grid = _grid(figure, manoeuvre, kart)
        scaled_kart = dataclasses.replace(
            kart,
            **{k: np.asarray(getattr(kart, k)) * _factor(scales, d) for k, d in _KART.items()},
        )
        scaled_grid = {k: v * _factor(scales, _OPERATING[k]) for k, v in grid.items()}
        value = _value(name, kart, manoeuvre, grid)
        scaled = _value(name, scaled_kart, manoeuvre, scaled_grid, test)
        if figure.boolean:
            assert np.array_equal(value, scaled)
            continue
        expected = value.astype(float) * _factor(scales, _dimension(figure.si_unit))
        np.testing.assert_allclose(scaled, expected, rtol=1e-6, err_msg=f"{name} {kart}")


@pytest.mark.parametrize("name", [n for n, f in FIGURES.items() if f.absent])
def test_an_absence_rule_holds_only_where_the_figure_is_missing(name) -> None:
    figure = FIGURES[name]
    # karts from understeer to oversteer: G from the front to the rear axle, two rear tracks
    base = KARTS["reference"]
    l = float(base.a) + float(base.b)  # noqa: E741 - the wheelbase is l in docs/model.md
    a = np.linspace(0.05, 0.95, 37)[:, np.newaxis] * l
    tracks = np.array([0.9, 1.3])[:, np.newaxis, np.newaxis]
    kart = dataclasses.replace(base, a=a, b=l - a, t2=tracks * np.ones_like(a))
    speeds = np.array([3.0, 12.0, 30.0, 60.0])
    hits = 0
    for m in Manoeuvre:
        grid = {v: speeds if v == "speed" else np.array([POINT[v]]) for v in figure.needs(m)}
        evaluation = Evaluation(kart, grid, m)
        with np.errstate(all="ignore"):
            value = np.asarray(figure.compute(evaluation), dtype=float)
            for absence in figure.absent:
                where = np.broadcast_to(absence.where(evaluation), value.shape)
                assert np.isnan(value[where]).all(), absence.reason
                hits += int(where.sum())
    if name != "steering_wheel_angle_gradient":  # the reference kart gives its steering ratio
        assert hits, "no kart of the family lacks the figure: the rules went unchecked"


@pytest.mark.parametrize("name", list(FIGURES))
def test_a_figure_describes_itself_in_one_line(name) -> None:
    figure = FIGURES[name]
    assert figure.name == name
    assert figure.description.strip() and "\n" not in figure.description
    for alias in figure.aliases:
        assert alias.description.strip() and "\n" not in alias.description


def test_an_alias_has_its_own_value_and_names_no_figure() -> None:
    for alias_name, (name, alias) in ALIASES.items():
        assert alias_name not in FIGURES
        assert named(alias_name, Manoeuvre.CONSTANT_SPEED) == (name, alias.manoeuvre)
        assert FIGURES[name].shown(alias.manoeuvre) == alias_name
        for kart in KARTS.values():
            at = figure_at(alias_name, Manoeuvre.CONSTANT_SPEED, {}, "--figure")
            assert np.array_equal(at.compute(kart), alias.compute(kart), equal_nan=True)


@pytest.mark.parametrize(("name", "manoeuvre"), CASES)
def test_a_label_reads_back_as_the_figure_it_names(name, manoeuvre) -> None:
    figure = FIGURES[name]
    point = {v: POINT[v] for v in figure.needs(manoeuvre)}
    label = figure.label(manoeuvre, point)
    assert row_name(name, manoeuvre, POINT) == label
    assert column_of(label) == name
    # a point names no manoeuvre (intercept@R=25 is read at the manoeuvre given); a
    # manoeuvre's suffix or an alias does (understeer_gradient_constant_steer)
    given = manoeuvre if figure.needs(manoeuvre) else Manoeuvre.CONSTANT_SPEED
    at = figure_at(label, given, {}, "--figure")
    assert at.label == label and at.name == name
    assert at.boolean is figure.boolean
    assert figure.needs(at.manoeuvre) == figure.needs(manoeuvre)
    if figure.depends_on_manoeuvre:
        assert at.manoeuvre is manoeuvre


def test_compare_takes_the_default_ramp_time_of_its_analysis() -> None:
    from kartcli.analysis import compare as analysis
    from kartcli.cli.commands import compare as command

    assert command.DEFAULT_RAMP_TIME == analysis.DEFAULT_RAMP_TIME


# ---- no figure picked out by its name ------------------------------------------------------

#: The registry, which declares what the others ask of a figure.
REGISTRY = PACKAGE / "analysis" / "figures.py"
#: The closed forms of the model: the numeric layer lies below the registry (it cannot
#: import it) and keeps one rational form per figure name for ``target``.
BELOW = PACKAGE / "dynamics" / "rational.py"
#: Every name a row or an option may give a figure: the registry's and its aliases'.
NAMES = frozenset(FIGURES) | frozenset(ALIASES)


def by_name(source: str) -> list[tuple[int, str]]:
    """The comparisons of ``source`` that test something against a figure's name written
    as a literal: ``name == "stable"``, ``r["figure"] != "intercept"``,
    ``name in ("stable", "trace")``, ``match name: case "stable"``. Each is a special case
    by name that belongs in a declaration of the registry."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Compare):
            for side in (node.left, *node.comparators):
                items = side.elts if isinstance(side, ast.Tuple | ast.List | ast.Set) else [side]
                if any(isinstance(i, ast.Constant) and i.value in NAMES for i in items):
                    found.append((node.lineno, ast.unparse(node)))
                    break
        elif isinstance(node, ast.MatchValue):
            value = node.value
            if isinstance(value, ast.Constant) and value.value in NAMES:
                found.append((node.lineno, ast.unparse(node)))
    return found


def test_the_scan_finds_a_comparison_with_a_figure_name() -> None:
    source = (
        'if name == "stable" or "intercept" != row["figure"]:\n    pass\n'
        'ok = x in ("trace", "other")\n'
        'match name:\n    case "understeer_gradient_ordinary":\n        pass\n'
        'fine = name == "speed" or kind == "negative"\n'
    )
    assert sorted({line for line, _ in by_name(source)}) == [1, 3, 5]


def test_no_module_outside_the_registry_picks_a_figure_out_by_its_name() -> None:
    """A command or analysis that asks ``name == "stable"`` keeps knowledge of a figure the
    registry should declare (``Figure.boolean``, ``small_angle``, ``aliases``); every module
    of the package is scanned but the registry itself and the model's closed forms, below
    it (:data:`BELOW`)."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        if path in (REGISTRY, BELOW):
            continue
        hits = by_name(path.read_text(encoding="utf-8"))
        if hits:
            found[str(path.relative_to(PACKAGE))] = hits
    assert found == {}
