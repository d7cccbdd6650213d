"""Derivatives and elasticities of the key figures to each parameter: analytic, but for the
grip-limit figures' (central differences, :func:`limit_rows`).

``kartcli sensitivity`` and :func:`kartcli.sensitivity` take their rows from here. The
parameters are those a race engineer changes one at a time, with the wheelbase and the
rear weight fraction as the two coordinates of G. The elasticity is the percent change
of the figure per percent change of the parameter, ``(p / F) dF/dp``; every derivative
of the linear model's figures is analytic (:mod:`kartcli.dynamics.derivatives`).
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
    limit = limit_rows(config, speed, spelling, units=units)
    found += limit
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
    if limit:
        notes.append(
            f"the grip-limit figures' derivatives: {LIMIT_METHOD} of each parameter (the "
            "nonlinear limit is good to about 1e-6 relative, so each elasticity to about "
            "1e-4); a tyre stiffness moves its whole tyre."
        )
    return Result(
        title, SENSITIVITY_COLUMNS, found, notes, warnings=beyond.warnings() + missing.warnings()
    )


def _ranking(row: dict[str, Value]) -> float:
    """Largest |elasticity| first; rows without one last."""
    elasticity = row["elasticity"]
    return -abs(elasticity) if isinstance(elasticity, float) else 1.0


#: The relative step of the limit figures' central differences. The nonlinear limit is
#: good to about 1e-6 relative (its fold, docs/model.md, "The limit"): a step h gives an
#: error of about 1e-6 / h from that and h² from the stencil, least near h = 1e-2, where
#: both are about 1e-4 of the elasticity.
LIMIT_STEP = 1e-2
#: How the limit figures' rows say their derivatives were taken.
LIMIT_METHOD = "central difference ±1 %"


def limit_rows(
    config: KartConfig, speed: float, spelling: Spelling = PYTHON, *, units: Units | None = None
) -> list[dict[str, Value]]:
    """Derivative and elasticity of each grip-limit figure at ``speed`` (m/s) to each
    parameter, by central differences of step :data:`LIMIT_STEP` relative; none for a
    config without the nonlinear model's keys.

    The parameters are the linear rows' (a tyre stiffness moved by scaling the coefficients
    it is proportional to, :data:`kartcli.inputs.tyre_keys.PROPORTIONAL`, so the whole tyre
    is that much stiffer), the nonlinear model's own keys the config gives, and the tyre
    coefficients that leave the stiffnesses alone (``rear_tyre.pDy1``). Each is moved with
    the others held, G placed by wheelbase and rear weight fraction; a parameter at zero
    has no step, and no row.
    """
    import numpy as np

    from kartcli.analysis.figures import FIGURES as REGISTRY
    from kartcli.analysis.figures import Evaluation, row_name
    from kartcli.dynamics import derivatives
    from kartcli.inputs.karts import assembled, given_directly
    from kartcli.inputs.keys import KEY_OF_SYMBOL, KEYS, NONLINEAR_KEYS
    from kartcli.inputs.nonlinear_kart import missing, nonlinear_kart_of
    from kartcli.inputs.tyre_keys import COEFFICIENT_KEYS, COEFFICIENT_SPECS, PROPORTIONAL

    if missing(config.values, config.tyres):
        return []
    moved: dict[str, tuple[str, ...]] = {}  # each parameter's row name and the keys it scales
    for symbol in derivatives.PARAMETERS:
        key = KEY_OF_SYMBOL[symbol]
        moved[key] = PROPORTIONAL.get(key, (key,))
    moved |= {key: (key,) for key in NONLINEAR_KEYS.values() if key in config.values}
    moved |= {
        key: (key,)
        for key, (block, _coefficient) in COEFFICIENT_KEYS.items()
        if block in config.tyres and not COEFFICIENT_SPECS[key].linear
    }
    keys = [k for scaled in moved.values() for k in scaled]
    values, tyres = given_directly(config, keys)
    moved = {p: scaled for p, scaled in moved.items() if all(values.get(k) for k in scaled)}
    lanes = 1 + 2 * len(moved)  # the kart itself, then each parameter down and up
    scales = {key: np.ones(lanes) for key in keys}
    for i, scaled in enumerate(moved.values()):
        for key in scaled:
            scales[key][1 + 2 * i : 3 + 2 * i] = (1 - LIMIT_STEP, 1 + LIMIT_STEP)
    perturbed: dict[str, object] = {**values}
    perturbed |= {key: values[key] * scale for key, scale in scales.items() if key in values}
    built = assembled(perturbed, tyres, config.differential)  # type: ignore[arg-type]
    nonlinear = nonlinear_kart_of(built.kart, perturbed, tyres, config.source)  # type: ignore[arg-type]
    grid = {"speed": np.full(lanes, speed)}
    evaluation = Evaluation(built.kart, grid, Manoeuvre.CONSTANT_SPEED, nonlinear=nonlinear)
    p = derivatives.parameter_values(config.kart)
    found: list[dict[str, Value]] = []
    for name, figure in REGISTRY.items():
        if not figure.nonlinear:
            continue
        F = np.asarray(figure.compute(evaluation), dtype=float)
        shown = row_name(name, Manoeuvre.CONSTANT_SPEED, {"speed": speed}, units)
        block: list[dict[str, Value]] = []
        for i, (parameter, scaled) in enumerate(moved.items()):
            down, up = F[1 + 2 * i], F[2 + 2 * i]
            change = (up - down) / (2 * LIMIT_STEP)  # dF per relative change of the parameter
            own = KEYS[parameter].symbol if parameter in KEYS else None
            at = p[own] if own is not None and own in p else values[scaled[0]]
            derivative = clean(change / float(at)) if np.isfinite(change) else None
            elasticity = clean(change / F[0] + 0.0) if np.isfinite(change) and F[0] else None
            block.append(
                {
                    "parameter": parameter,
                    "figure": shown,
                    "value": clean(F[0]),
                    "derivative": derivative,
                    "elasticity": elasticity,
                    "method": LIMIT_METHOD,
                }
            )
        block.sort(key=_ranking)
        found += block
    return found
