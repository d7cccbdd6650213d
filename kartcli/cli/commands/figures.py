"""``kartcli figures``: every figure of the registry, with its units, what it needs and what
it is.

The rows come from the declarations of :data:`kartcli.analysis.figures.FIGURES` (and
its aliases), so that a figure added there is listed here with nothing else to change,
then those of a logged lap (:data:`kartcli.analysis.figures.LAP_FIGURES`), which
``check`` takes with a log and a lap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from kartcli.analysis.result import Result, Value
from kartcli.cli.options import Columns, FormatOption, Output, Strict, destination

if TYPE_CHECKING:
    from kartcli.analysis.figures import Figure, Needs

FIGURES_COLUMNS = ("figure", "si_unit", "table_unit", "needs", "on_line", "meaning")


def command(
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Every figure other commands take by name: its units, what it needs, what it is."""
    from kartcli.cli.writers import emit

    out = destination("figures", fmt, output, columns, strict)
    emit(rows(), out)


def rows() -> Result:
    """A row per figure of the registry, in its order, each alias after its figure; then
    a row per figure of a logged lap."""
    from kartcli.analysis.figures import FIGURES, LAP_FIGURES, NOTHING

    found: list[dict[str, Value]] = []
    for figure in FIGURES.values():
        found.append(_row(figure.name, figure, needs(figure.needs), figure.on_line))
        for alias in figure.aliases:  # an alias has its own value, at no point
            found.append(_row(alias.name, figure, needs(NOTHING), False, alias.description))
    for lap_figure in LAP_FIGURES.values():
        found.append(
            {
                "figure": lap_figure.name,
                "si_unit": lap_figure.si_unit,
                "table_unit": lap_figure.column.table_unit,
                "needs": "a logged lap (log, lap)"
                + ("; the nonlinear model" if lap_figure.nonlinear else ""),
                "on_line": False,
                "meaning": lap_figure.description,
            }
        )
    notes = [
        "A figure at a point is named as the rows of compare, sensitivity, target and "
        "montecarlo name it: its name, then @u= for the speed, @R= the radius, @delta= the "
        "steer angle, @ay= the lateral acceleration, each a bare number (SI) or with a unit "
        "(damping_ratio@u=60km/h). A figure on the handling line (on_line) also needs a "
        "lateral acceleration (@ay=) where a viscous or clutch differential bends the line.",
        "A figure of a logged lap is each config's replay of it (kartcli replay; with "
        "--model nonlinear for those of the nonlinear model): check takes it with log and lap.",
    ]
    return Result("Figures", FIGURES_COLUMNS, found, notes)


def _row(
    name: str, figure: Figure, needed: str, on_line: bool, description: str = ""
) -> dict[str, Value]:
    return {
        "figure": name,
        "si_unit": figure.si_unit,
        "table_unit": figure.table_unit,
        "needs": needed,
        "on_line": on_line,
        "meaning": description or figure.description,
    }


def needs(declared: Needs) -> str:
    """What a figure needs (its :class:`~kartcli.analysis.figures.Needs`), in words:
    ``speed``, ``nothing``, or per manoeuvre (``speed at constant-speed; nothing at
    constant-radius or constant-steer``)."""
    from kartcli.manoeuvre import Manoeuvre

    by_needs: dict[tuple[str, ...], list[str]] = {}
    for manoeuvre in Manoeuvre:
        by_needs.setdefault(declared(manoeuvre), []).append(manoeuvre.value)
    parts = [", ".join(variables) or "nothing" for variables in by_needs]
    if len(by_needs) > 1:
        parts = [
            f"{part} at {' or '.join(manoeuvres)}"
            for part, manoeuvres in zip(parts, by_needs.values(), strict=True)
        ]
    return "; ".join(parts)
