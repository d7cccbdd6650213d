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

from typing import TYPE_CHECKING, Annotated

import typer

from kartcli.analysis.result import Result, Value, clean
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
from kartcli.errors import InputError
from kartcli.inputs.units import KMH
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    from kartcli.analysis.figures import Units
    from kartcli.inputs.karts import KartConfig

SENSITIVITY_COLUMNS = ("parameter", "figure", "value", "derivative", "elasticity", "method")

#: The figures reported, as named by kartcli.dynamics.derivatives.sensitivities; those
#: at the speed U carry it in their row name.
FIGURES = (
    "understeer_gradient",
    "understeer_gradient_ordinary",
    "neutral_steer_speed",
    "critical_speed",
    "damping_ratio",
)
#: The transient figures reported, as named by kartcli.dynamics.derivatives.transient_sensitivities,
#: all at the speed U.
TRANSIENT_FIGURES = (
    "yaw_rate_response_time",
    "yaw_rate_overshoot",
    "yaw_rate_peak_ratio",
    "yaw_rate_phase_1hz",
    "yaw_rate_bandwidth",
)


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
    emit(rows(kart, at, T, along, units=units), out, configs=[kart])


def rows(
    config: KartConfig,
    speed: float,
    ramp: float = 0.1,
    lateral_acceleration: float | None = None,
    *,
    units: Units | None = None,
) -> Result:
    """Derivative and elasticity of each figure to each parameter, ranked by |elasticity|;
    a figure at the speed names it in ``units`` (``@u=60km/h``), else in SI.

    A figure that does not exist (the critical speed of an understeering kart)
    has neither; a parameter at zero (no locked axle) has elasticity zero.

    Raises
    ------
    InputError
        Naming ``--lateral-acceleration`` for a clutch differential without it.
    """
    import math

    import numpy as np

    from kartcli import dynamics
    from kartcli.analysis.figures import row_name
    from kartcli.analysis.validity import NoSteadyState, UnreachableTurns
    from kartcli.dynamics import derivatives
    from kartcli.inputs.keys import KEY_OF_SYMBOL

    p = derivatives.parameter_values(config.kart)
    parameters = (
        *derivatives.PARAMETERS,
        *derivatives.DIFFERENTIAL_PARAMETERS[config.kart.differential],
    )
    # An extreme speed (1e-200 m/s) overflows to inf and NaN, shown as missing values;
    # numpy's sums would also warn of it on stderr, from outside kartcli's modules.
    with np.errstate(all="ignore"):
        try:
            computed = derivatives.sensitivities(
                config.kart, speed, parameters, lateral_acceleration=lateral_acceleration
            )
        except dynamics.OperatingPointError as error:
            raise InputError(f"{config.label}: {error}; give --lateral-acceleration") from None
        computed.update(
            derivatives.transient_sensitivities(config.kart, speed, parameters, ramp_time=ramp)
        )
    found: list[dict[str, Value]] = []
    for figure in (*FIGURES, *TRANSIENT_FIGURES):
        partials = computed[figure]
        F = float(partials.value)
        # those at the speed U (as the registry says) carry it in their row name
        name = row_name(figure, Manoeuvre.CONSTANT_SPEED, {"speed": speed}, units)
        block: list[dict[str, Value]] = []
        for parameter in parameters:
            derivative = clean(partials[parameter]) if math.isfinite(F) else None
            elasticity: Value = None
            if isinstance(derivative, float) and F != 0:
                # + 0.0: a parameter at zero has elasticity 0, never −0
                elasticity = clean(derivative * float(p[parameter]) / F + 0.0)
            block.append(
                {
                    "parameter": KEY_OF_SYMBOL[parameter],
                    "figure": name,
                    "value": clean(F),
                    "derivative": derivative,
                    "elasticity": elasticity,
                    "method": "analytic",
                }
            )
        block.sort(key=_ranking)
        found += block
    beyond = UnreachableTurns("understeer gradients")
    with_radius = None if lateral_acceleration is None else speed**2 / lateral_acceleration
    beyond.add(config.label, config.kart, speed, radius=with_radius)
    missing = NoSteadyState("the yaw-rate response figures are empty there")
    missing.add(config.label, config.kart, speed)
    title = f"Sensitivity at {speed * KMH:g} km/h"
    notes = [
        "elasticity: % change of the figure per % change of the parameter; derivative, "
        "analytic (exact to rounding), in the table in the figure's unit per the "
        "parameter's (deg/g per mm), in CSV and JSON in SI units of the figure per SI unit "
        "of the parameter (rad/(m/s²) per m)."
    ]
    result = Result(
        title, SENSITIVITY_COLUMNS, found, notes, warnings=beyond.warnings() + missing.warnings()
    )
    result.layout = lambda colour: to_table(result, colour=colour)
    return result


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


def _ranking(row: dict[str, Value]) -> float:
    """Largest |elasticity| first; rows without one last."""
    elasticity = row["elasticity"]
    return -abs(elasticity) if isinstance(elasticity, float) else 1.0
