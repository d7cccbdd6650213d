"""Figures of the registry at one operating point, named as in rows: ``damping_ratio@u=15``.

``kartcli montecarlo`` and ``kartcli target`` evaluate figures of
:data:`kartcli.analysis.figures.FIGURES` at given speeds, radii or steer angles, for
the kart or its ordinary counterpart. A :class:`FigureAt` is one of them,
named as ``compare`` names its rows (the registry's label grammar,
:data:`kartcli.analysis.figures.SUFFIXES`): the speed after ``@u=``, the
radius after ``@R=``, the steer angle after ``@delta=``, each SI when bare or in
the unit it was given in (``@u=60km/h``); an alias of the registry
(``understeer_gradient_ordinary``, K0) is a name too.
This module reads such names as the arguments give them (:func:`figure_at`), naming
those arguments as the caller spells them (:class:`kartcli.errors.Spelling`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from kartcli.analysis.figures import (
    ALIASES,
    DIGITS,
    FIGURE_LIST,
    FIGURES,
    SUFFIXES,
    Evaluation,
    Figure,
    Units,
    at_text,
    column_of,
    label,
    named,
)
from kartcli.errors import PYTHON, InputError, NotComputableError, Spelling, choices, suggest
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

if TYPE_CHECKING:
    from kartcli import dynamics
    from kartcli.dynamics import OperatingPointError
    from kartcli.dynamics.nonlinear import NonlinearKart

__all__ = [
    "FigureAt",
    "column_of",
    "distinct",
    "figure_at",
    "label",
    "missing_point",
    "registry_name",
    "written_variables",
]


@dataclass(frozen=True)
class FigureAt:
    """One registry figure at one operating point, for the kart or its ordinary counterpart.

    Attributes
    ----------
    name : str
        The registry name (``understeer_gradient`` also for K0).
    manoeuvre : Manoeuvre
    point : tuple of (str, float)
        The operating variables the figure needs, SI.
    label : str
        The row name, e.g. ``understeer_gradient@u=15``.
    taken : tuple of str
        The operating variables of ``point`` taken from the arguments (``speed``), not
        written into the name.
    """

    name: str
    manoeuvre: Manoeuvre
    point: tuple[tuple[str, float], ...]
    label: str
    taken: tuple[str, ...] = ()

    @property
    def identity(self) -> tuple[str, tuple[tuple[str, float], ...]]:
        """What it is, whatever unit its label names its point in: the row name before the
        point, and the point (SI)."""
        return self.label.split("@")[0], self.point

    @property
    def figure(self) -> Figure:
        """Its figure of the registry."""
        return FIGURES[self.name]

    @property
    def column(self) -> str:
        """The :data:`kartcli.inputs.columns.COLUMNS` entry that gives its units."""
        return self.name

    @property
    def steady(self) -> bool:
        """Whether it describes a steady turn at its speed (none above the critical speed)."""
        return self.figure.of_steady_turn(self.manoeuvre)

    @property
    def boolean(self) -> bool:
        """Whether it is a yes/no figure (``stable``), as the registry declares."""
        return self.figure.boolean

    @property
    def speed(self) -> float | None:
        """The speed it is taken at, m/s; None for a figure that needs none."""
        return dict(self.point).get("speed")

    def compute(self, kart: dynamics.Kart, nonlinear: NonlinearKart | None = None) -> Any:
        """The figure of ``kart`` (arrays allowed), SI; NaN where it does not exist.
        ``nonlinear`` is the nonlinear model's kart of the same keys, for a limit figure."""
        if self.label in ALIASES:
            # an alias with no point written in has its own value (K0 itself)
            return ALIASES[self.label][1].compute(kart)
        grid: dict[str, Any] = dict(self.point)
        return self.figure.compute(Evaluation(kart, grid, self.manoeuvre, nonlinear=nonlinear))


def distinct(
    values: Sequence[float],
    variable: str,
    option: str,
    text: str | None = None,
    unit: str = "",
) -> list[float]:
    """``values`` of an operating variable (SI) as given by ``option`` (``text``, in
    ``unit``; or ``option`` alone names them when ``text`` is None), refused when two of
    them would give their rows one name (:func:`label`).

    Raises
    ------
    InputError
        Naming the option, the two values and the name they share.
    """
    from kartcli.inputs.units import DIMENSIONS

    unit = DIMENSIONS[OPERATING_DIMENSIONS[variable]].si_unit
    seen: dict[str, float] = {}
    for value in values:
        shown = at_text(variable, value, unit)
        if shown not in seen:
            seen[shown] = value
            continue
        first = seen[shown]
        if first == value:
            problem = f"{value:g} {unit} is listed twice"
        else:
            problem = (
                f"{first!r} and {value!r} {unit} would both name rows {shown}; give values "
                f"that differ in their first {DIGITS} significant digits"
            )
        raise InputError(f"{option if text is None else f'{option} {text!r}'}: {problem}")
    return list(values)


def figure_at(
    text: str,
    manoeuvre: Manoeuvre,
    given: dict[str, float | None],
    argument: str,
    spelling: Spelling = PYTHON,
    units: Units | None = None,
) -> FigureAt:
    """One figure by name, at the operating point it needs.

    ``text`` is a registry name, an alias (``understeer_gradient_ordinary``, K0), a
    figure that depends on the manoeuvre named with one
    (``understeer_gradient_constant_steer``, overriding ``manoeuvre``), or any
    of them with its operating point written in
    (``understeer_gradient@u=54km/h``); otherwise the point comes from
    ``given`` (the arguments ``speed``, ``radius``, ``steer_angle``, SI), written in
    ``units``. The label names each value in the unit it was written in (``@u=54km/h``).
    Messages name ``argument`` (the one that gave ``text``) and those as ``spelling``
    spells them.

    Raises
    ------
    InputError
        For an unknown figure, a figure that is not a number, a bad point.
    NotComputableError
        When the figure needs an operating variable that was not given.
    """
    name, *written = (part.strip() for part in text.split("@"))
    if name not in FIGURES:
        name, manoeuvre = named(name, manoeuvre)
    if name not in FIGURES:
        names = [*FIGURES, *ALIASES]
        raise InputError(
            f"{spelling(argument, value=name)}: unknown figure{suggest(name, names)}; "
            f"expected one of {choices(names, FIGURE_LIST)}"
        )
    figure = FIGURES[name]
    point = {**given, **_written_point(written, text, spelling(argument, value=text))}
    needed = figure.needs(manoeuvre)
    missing = [n for n in needed if point.get(n) is None]
    if missing:
        shown = figure.shown(manoeuvre)
        raise NotComputableError(
            f"{spelling(argument, value=shown)}: needs {missing[0]} for "
            f"{spelling('manoeuvre', value=manoeuvre.value)}; give {spelling(missing[0])} or "
            f"write {shown}@{SUFFIXES[missing[0]]}=VALUE"
        )
    at = {n: float(v) for n in needed if (v := point.get(n)) is not None}
    # a lateral acceleration written in, with one other variable (written in, or else the
    # manoeuvre's held value), places the point on a line that a viscous or clutch
    # differential bends (see docs/model.md, "Gradients along a curved line"); what else
    # the figure does not need is left out
    extra = _written_point(written, text, spelling(argument, value=text))
    if "lateral_acceleration" in extra:
        at["lateral_acceleration"] = extra["lateral_acceleration"]
        for n in (*extra, manoeuvre.held):
            if len(at) < 2 and n not in at and (v := extra.get(n, point.get(n))) is not None:
                at[n] = float(v)
    ordered = {n: at[n] for n in SUFFIXES if n in at}
    taken = tuple(n for n in ordered if n not in extra)
    row = figure.label(manoeuvre, at, {**(units or {}), **_written_units(written)})
    return FigureAt(name, manoeuvre, tuple(ordered.items()), row, taken)


def resolved(text: str, manoeuvre: Manoeuvre) -> Figure | None:
    """The registry figure a name as written stands for (``stable``,
    ``understeer_gradient_constant_steer@u=15``), its point unread; None for none."""
    return FIGURES.get(registry_name(text, manoeuvre)[0])


def missing_point(label: str, error: OperatingPointError, option: str) -> InputError:
    """The error for a figure whose point on a curved handling line is not placed, saying
    how to write it into the figure's name (``@ay=VALUE``) in ``option``."""
    written = " or ".join(f"@{SUFFIXES[n]}=VALUE" for n in error.needs)
    return InputError(f"{label}: {error}; write it into the figure's name in {option} ({written})")


def registry_name(text: str, manoeuvre: Manoeuvre) -> tuple[str, Manoeuvre]:
    """The registry name and manoeuvre of a figure as written (``K_constant_steer@u=15``)."""
    return named(text.split("@")[0].strip(), manoeuvre)


def written_variables(text: str, argument: str, spelling: Spelling = PYTHON) -> set[str]:
    """The operating variables written into a figure's name (``speed`` of ``K@u=15``)."""
    parts = [p.strip() for p in text.split("@")[1:]]
    return set(_written_point(parts, text, spelling(argument, value=text)))


def _written_units(parts: list[str]) -> dict[str, str]:
    """The unit each operating value written into a name is in (``km/h`` of ``@u=54km/h``),
    for parts :func:`_written_point` has read."""
    from kartcli.inputs.units import split_number

    by_suffix = {v: k for k, v in SUFFIXES.items()}
    units = {}
    for part in parts:
        suffix, _, value = part.partition("=")
        quantity = split_number(value.strip())
        if quantity is not None:
            units[by_suffix[suffix.strip()]] = quantity[1]
    return units


def _written_point(parts: list[str], text: str, said: str) -> dict[str, float]:
    """The point written into ``text``'s name; ``said`` names it in messages."""
    from kartcli.inputs.units import UnitError, parse_quantity

    by_suffix = {v: k for k, v in SUFFIXES.items()}
    point: dict[str, float] = {}
    for part in parts:
        suffix, sep, value = part.partition("=")
        variable = by_suffix.get(suffix.strip())
        if not sep or variable is None:
            raise InputError(
                f"{said}: expected NAME@u=SPEED, NAME@R=RADIUS, "
                "NAME@delta=STEER or NAME@ay=LATERAL_ACCELERATION"
            )
        try:
            point[variable] = parse_quantity(value.strip(), OPERATING_DIMENSIONS[variable])
        except UnitError as error:
            raise InputError(f"{said}: {error}") from None
        if variable != "steer_angle" and not point[variable] > 0:
            raise InputError(f"{said}: the {variable} must be positive")
    return point
