"""``kartcli sensitivity``: derivatives and elasticities of the key figures to each parameter.

The parameters are those a race engineer changes one at a time, with the
wheelbase and the rear weight fraction as the two coordinates of G (so a
longer wheelbase keeps the weight split). The elasticity is the percent
change of the figure per percent change of the parameter, ``(p / F) dF/dp``.

Every derivative is analytic (kartcli/dynamics/derivatives.py): exact to rounding
up to the stability boundary, where a difference stencil would cross
``det A = 0``. Those of the yaw-rate response differentiate its crossing, peak
and roots implicitly through the transfer function's coefficients. A viscous
coupling or a clutch adds its own parameters (the rolling radius and the
coefficient or the preload); a clutch needs ``--lateral-acceleration`` to know
whether K is the locked or the slipping line's there.
"""

from __future__ import annotations

from typing import Annotated

import typer

from kartcli.analysis.result import Result
from kartcli.analysis.sensitivity import SENSITIVITY_COLUMNS
from kartcli.cli.options import (
    Columns,
    Config,
    FormatOption,
    Output,
    Sets,
    Strict,
    destination,
    load,
    ramp_time,
    value,
)
from kartcli.errors import Spelling

__all__ = ["SENSITIVITY_COLUMNS", "command"]

#: How messages of the analysis name this command's options.
SPELLING = Spelling({"lateral_acceleration": "--lateral-acceleration"})


def command(
    config: Config,
    speed: Annotated[
        str,
        typer.Option(help="Speed for K (constant speed), the damping ratio and the yaw response."),
    ] = "15 m/s",
    ramp: Annotated[
        str,
        typer.Option(
            "--ramp-time", help="Steer ramp of the step-steer response time and overshoot."
        ),
    ] = "0.1s",
    lateral_acceleration: Annotated[
        str | None,
        typer.Option(
            help="Where on the constant-speed line K is taken, e.g. 0.4g; needed for a clutch "
            "differential, locked or slipping there."
        ),
    ] = None,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Derivative and elasticity of K, K0, u*, u_cr, damping and yaw response to each parameter."""
    from kartcli.analysis import sensitivity
    from kartcli.cli.writers import emit
    from kartcli.inputs.values import written_unit

    out = destination("sensitivity", fmt, output, columns, strict)
    at = value(speed, "speed", "--speed", warn=out.warn)
    T = ramp_time(ramp, warn=out.warn)
    along = None
    if lateral_acceleration is not None:
        along = value(lateral_acceleration, "acceleration", "--lateral-acceleration", warn=out.warn)
    (kart,) = load([config], sets, warn=out.warn)
    # row names give the speed in the unit --speed was written in (@u=60km/h)
    units = {"speed": written_unit(speed, "speed")[0]}
    result = sensitivity.rows(kart, at, T, along, SPELLING, units=units)
    result.layout = lambda colour: to_table(result, colour=colour)
    emit(result, out, configs=[kart])


def derivative_unit(figure: str, parameter: str) -> tuple[str, float]:
    """The table unit of dF/dp, ``deg/g per mm``, and its scale from SI: the figure's
    table unit per the parameter's (docs/commands/sensitivity.md, "Columns")."""
    from kartcli.analysis.figures import column_of
    from kartcli.inputs.columns import COLUMNS

    of, per = COLUMNS[column_of(figure)], COLUMNS[parameter]
    unit = " per ".join(u for u in (of.table_unit, per.table_unit) if u)
    if per.table_unit and not of.table_unit:
        unit = f"per {per.table_unit}"
    return unit, of.scale / per.scale


def to_table(result: Result, *, colour: bool) -> str:
    """The rows with each value in its figure's engineering unit and each derivative in
    that unit per the parameter's (:func:`derivative_unit`); fitted to a terminal
    (kartcli.cli.render.fitted_text)."""
    from kartcli.analysis.figures import column_of
    from kartcli.cli.render import WIDTH, fitted_text
    from kartcli.inputs.columns import KEY, SECONDARY, engineering, scaled

    headers = ["parameter", "figure", "value", "derivative", "unit", "elasticity", "method"]
    lines = []
    for row in result.rows:
        figure, parameter = str(row["figure"]), str(row["parameter"])
        unit, scale = derivative_unit(figure, parameter)
        lines.append(
            [
                parameter,
                figure,
                engineering(column_of(figure), row["value"]),
                scaled(row["derivative"], scale),
                unit,
                scaled(row["elasticity"]),
                str(row["method"]),
            ]
        )
    return fitted_text(
        result.title,
        headers,
        lines,
        names=headers,
        ranks=[KEY, KEY, 1, 2, 2, 2, SECONDARY],
        right=[False, False, True, True, False, True, False],
        notes=result.notes,
        colour=colour,
        width=WIDTH.get(),
    )
