"""Figures of the registry at one operating point, named as in rows: ``damping_ratio@u=15``.

``kartcli montecarlo`` and ``kartcli target`` evaluate figures of
:data:`kartcli.analysis.figures.FIGURES` at given speeds, radii or steer angles, for
the kart or its ordinary counterpart. A :class:`FigureAt` is one of them,
named as ``compare`` names its rows: the speed (m/s) after ``@u=``, the
radius (m) after ``@R=``, the steer angle (rad) after ``@delta=``.
``understeer_gradient_ordinary`` is K0, the constant-radius gradient.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from kartcli.errors import InputError, NotComputableError, printable
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

if TYPE_CHECKING:
    from kartcli import dynamics
    from kartcli.dynamics import OperatingPointError

#: Row names of the operating variables, as ``compare`` writes them (SI values); the
#: lateral acceleration places a point along a line that a differential bends.
SUFFIXES = {"speed": "u", "radius": "R", "steer_angle": "delta", "lateral_acceleration": "ay"}
#: The name under which K0 is reported: the constant-radius understeer gradient.
ORDINARY_GRADIENT = "understeer_gradient_ordinary"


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
        The operating variables of ``point`` taken from the options (``--speed``), not
        written into the name.
    """

    name: str
    manoeuvre: Manoeuvre
    point: tuple[tuple[str, float], ...]
    label: str
    taken: tuple[str, ...] = ()

    @property
    def column(self) -> str:
        """The :data:`kartcli.inputs.columns.COLUMNS` entry that gives its units."""
        return self.name

    @property
    def steady(self) -> bool:
        """Whether it describes a steady turn at its speed (none above the critical speed)."""
        from kartcli.analysis.figures import FIGURES

        return FIGURES[self.name].of_steady_turn(self.manoeuvre)

    @property
    def boolean(self) -> bool:
        """Whether it is a yes/no figure (``stable``): its value for a plain kart tells."""
        import numpy as np

        from kartcli.inputs.karts import kart_from_keys

        kart = kart_from_keys(
            mass=165.0,
            yaw_inertia=25.0,
            wheelbase=1.045,
            cg_to_rear_axle=0.4,
            rear_track=1.2,
            front_cornering_stiffness=25000.0,
            rear_cornering_stiffness=42000.0,
            rear_slip_stiffness=24000.0,
        )
        return bool(np.asarray(self.compute(kart)).dtype == bool)

    @property
    def speed(self) -> float | None:
        """The speed it is taken at, m/s; None for a figure that needs none."""
        return dict(self.point).get("speed")

    def compute(self, kart: dynamics.Kart) -> Any:
        """The figure of ``kart`` (arrays allowed), SI; NaN where it does not exist."""
        from kartcli.analysis.figures import FIGURES, Evaluation

        if self.label == ORDINARY_GRADIENT:
            # K0 itself: a viscous coupling's constant-radius gradient is not K0
            from kartcli import dynamics

            return dynamics.understeer_gradient_ordinary(kart)
        grid: dict[str, Any] = dict(self.point)
        return FIGURES[self.name].compute(Evaluation(kart, grid, self.manoeuvre))


def label(name: str, point: Mapping[str, float]) -> str:
    """``damping_ratio@u=15``: the row name of a figure at an operating point (SI), the
    variables in the order of :data:`SUFFIXES` (``@u=15@ay=4``), each to
    :data:`DIGITS` significant digits."""
    return name + "".join(_at(k, point[k]) for k in SUFFIXES if k in point)


#: Significant digits of an operating value in a row name.
DIGITS = 6


def _at(variable: str, value: float) -> str:
    return f"@{SUFFIXES[variable]}={value:.{DIGITS}g}"


def distinct(values: Sequence[float], variable: str, option: str, text: str) -> list[float]:
    """``values`` of an operating variable (SI) as given by ``option`` (``text``), refused
    when two of them would give their rows one name (:func:`label`).

    Raises
    ------
    InputError
        Naming the option, the two values and the name they share.
    """
    from kartcli.inputs.units import DIMENSIONS

    unit = DIMENSIONS[OPERATING_DIMENSIONS[variable]].si_unit
    seen: dict[str, float] = {}
    for value in values:
        shown = _at(variable, value)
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
        raise InputError(f"{option} {text!r}: {problem}")
    return list(values)


def figure_at(
    text: str,
    manoeuvre: Manoeuvre,
    given: dict[str, float | None],
    option: str,
) -> FigureAt:
    """One figure by name, at the operating point it needs.

    ``text`` is a registry name, ``understeer_gradient_ordinary`` (K0), a
    figure that depends on the manoeuvre named with one
    (``understeer_gradient_constant_steer``, overriding ``manoeuvre``), or any
    of them with its operating point written in
    (``understeer_gradient@u=54km/h``); otherwise the point comes from
    ``given`` (``--speed``, ``--radius``, ``--steer``).

    Raises
    ------
    InputError
        For an unknown figure, a figure that is not a number, a bad point.
    NotComputableError
        When the figure needs an operating variable that was not given.
    """
    from kartcli.analysis.figures import FIGURES

    name, *written = (part.strip() for part in text.split("@"))
    if name not in FIGURES:
        name, manoeuvre = _of_manoeuvre(name, manoeuvre)
    if name not in FIGURES:
        from kartcli.errors import suggest

        names = [*FIGURES, ORDINARY_GRADIENT]
        raise InputError(
            f"{option} {printable(name)}: unknown figure{suggest(name, names)}; "
            f"expected one of {', '.join(names)}"
        )
    point = {**given, **_written_point(written, text, option)}
    needed = FIGURES[name].needs(manoeuvre)
    missing = [n for n in needed if point.get(n) is None]
    if missing:
        flag = {"speed": "--speed", "radius": "--radius", "steer_angle": "--steer"}[missing[0]]
        shown = _shown(name, manoeuvre)
        raise NotComputableError(
            f"{option} {shown}: needs {missing[0]} for --manoeuvre {manoeuvre.value}; "
            f"give {flag} or write {shown}@{SUFFIXES[missing[0]]}=VALUE"
        )
    at = {n: float(v) for n in needed if (v := point.get(n)) is not None}
    # a lateral acceleration written in, with one other variable (written in, or else the
    # manoeuvre's held value), places the point on a line that a viscous or clutch
    # differential bends (see docs/model.md, "Gradients along a curved line"); what else
    # the figure does not need is left out
    extra = _written_point(written, text, option)
    if "lateral_acceleration" in extra:
        at["lateral_acceleration"] = extra["lateral_acceleration"]
        for n in (*extra, manoeuvre.held):
            if len(at) < 2 and n not in at and (v := extra.get(n, point.get(n))) is not None:
                at[n] = float(v)
    ordered = {n: at[n] for n in SUFFIXES if n in at}
    taken = tuple(n for n in ordered if n not in extra)
    return FigureAt(
        name, manoeuvre, tuple(ordered.items()), label(_shown(name, manoeuvre), at), taken
    )


def column_of(label: str) -> str:
    """The :data:`kartcli.inputs.columns.COLUMNS` entry of a row name (:attr:`FigureAt.label`):
    ``understeer_gradient`` for ``understeer_gradient_constant_steer@u=15``, and for K0."""
    name = label.split("@")[0].strip()
    return _of_manoeuvre(name, Manoeuvre.CONSTANT_SPEED)[0]


def _depends_on_manoeuvre(name: str) -> bool:
    from kartcli.analysis.figures import FIGURES

    return len({FIGURES[name].needs(m) for m in Manoeuvre}) > 1


def _shown(name: str, manoeuvre: Manoeuvre) -> str:
    """The row name: a figure that depends on the manoeuvre names it, unless at constant
    speed or when its operating point does (``intercept@R=20``):
    ``understeer_gradient_constant_steer``; K at constant radius is K0."""
    from kartcli.analysis.figures import FIGURES

    if manoeuvre is Manoeuvre.CONSTANT_SPEED or not _depends_on_manoeuvre(name):
        return name
    if FIGURES[name].needs(manoeuvre):
        return name
    if name == "understeer_gradient" and manoeuvre is Manoeuvre.CONSTANT_RADIUS:
        return ORDINARY_GRADIENT
    return f"{name}_{manoeuvre.value.replace('-', '_')}"


def missing_point(label: str, error: OperatingPointError, option: str) -> InputError:
    """The error for a figure whose point on a curved handling line is not placed, saying
    how to write it into the figure's name (``@ay=VALUE``) in ``option``."""
    written = " or ".join(f"@{SUFFIXES[n]}=VALUE" for n in error.needs)
    return InputError(f"{label}: {error}; write it into the figure's name in {option} ({written})")


def registry_name(text: str, manoeuvre: Manoeuvre) -> tuple[str, Manoeuvre]:
    """The registry name and manoeuvre of a figure as written (``K_constant_steer@u=15``)."""
    return _of_manoeuvre(text.split("@")[0].strip(), manoeuvre)


def _of_manoeuvre(name: str, manoeuvre: Manoeuvre) -> tuple[str, Manoeuvre]:
    """``understeer_gradient_constant_steer`` → the registry's name and its manoeuvre."""
    from kartcli.analysis.figures import FIGURES

    if name == ORDINARY_GRADIENT:
        return "understeer_gradient", Manoeuvre.CONSTANT_RADIUS
    for m in Manoeuvre:
        suffix = "_" + m.value.replace("-", "_")
        stem = name.removesuffix(suffix)
        if stem != name and stem in FIGURES and _depends_on_manoeuvre(stem):
            return stem, m
    return name, manoeuvre


def written_variables(text: str, option: str) -> set[str]:
    """The operating variables written into a figure's name (``speed`` of ``K@u=15``)."""
    return set(_written_point([p.strip() for p in text.split("@")[1:]], text, option))


def _written_point(parts: list[str], text: str, option: str) -> dict[str, float]:
    from kartcli.inputs.units import UnitError, parse_quantity

    by_suffix = {v: k for k, v in SUFFIXES.items()}
    point: dict[str, float] = {}
    for part in parts:
        suffix, sep, value = part.partition("=")
        variable = by_suffix.get(suffix.strip())
        if not sep or variable is None:
            raise InputError(
                f"{option} {printable(text)}: expected NAME@u=SPEED, NAME@R=RADIUS, "
                "NAME@delta=STEER or NAME@ay=LATERAL_ACCELERATION"
            )
        try:
            point[variable] = parse_quantity(value.strip(), OPERATING_DIMENSIONS[variable])
        except UnitError as error:
            raise InputError(f"{option} {printable(text)}: {error}") from None
        if variable != "steer_angle" and not point[variable] > 0:
            raise InputError(f"{option} {printable(text)}: the {variable} must be positive")
    return point
