"""Derivatives and elasticities of the key figures to each parameter, analytic.

``kartcli sensitivity`` and :func:`kartcli.sensitivity` take their rows from here. The
parameters are those a race engineer changes one at a time, with the wheelbase and the
rear weight fraction as the two coordinates of G. The elasticity is the percent change
of the figure per percent change of the parameter, ``(p / F) dF/dp``; every derivative
is analytic (:mod:`kartcli.dynamics.derivatives`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from kartcli.analysis.result import Result, Value, clean
from kartcli.errors import PYTHON, InputError, Spelling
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


def rows(
    config: KartConfig,
    speed: float,
    ramp: float = 0.1,
    lateral_acceleration: float | None = None,
    spelling: Spelling = PYTHON,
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
        Naming the lateral acceleration (as ``spelling`` spells its argument) for a clutch
        differential without it.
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
            given = spelling("lateral_acceleration")
            raise InputError(f"{config.label}: {error}; give {given}") from None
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
    return Result(
        title, SENSITIVITY_COLUMNS, found, notes, warnings=beyond.warnings() + missing.warnings()
    )


def _ranking(row: dict[str, Value]) -> float:
    """Largest |elasticity| first; rows without one last."""
    elasticity = row["elasticity"]
    return -abs(elasticity) if isinstance(elasticity, float) else 1.0
