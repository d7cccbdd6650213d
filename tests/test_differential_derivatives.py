"""Analytic derivatives with a differential (kartcli.dynamics.derivatives) against differences.

The reference is the core's own figures (each checked against independent
routes in tests/test_core_differentials.py) on karts rebuilt with one
coordinate moved by ±h and ±2h, Richardson-extrapolated: truncation and
rounding near 1e-10 relative for these smooth figures, so the derivatives must
agree to 1e-7 of the figure's scale. The coordinates include the
differential's own: the rolling radius, the viscous coefficient, the preload.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from kartcli import dynamics
from kartcli.dynamics import derivatives
from kartcli.inputs.karts import kart_from_keys
from kartcli.manoeuvre import Manoeuvre
from tests.conftest import KEY_OF_COORDINATE

BASE: dict[str, Any] = {
    "mass": 570.0,
    "yaw_inertia": 850.0,
    "wheelbase": 2.75,
    "rear_weight_fraction": 0.58,
    "rear_track": 1.46,
    "front_cornering_stiffness": 58000.0,
    "rear_cornering_stiffness": 86000.0,
    "rear_slip_stiffness": 80000.0,
    "rolling_radius": 0.285,
}
#: An oversteering ordinary counterpart, so that u_cr and u* exist.
OVERSTEERING = {**BASE, "rear_weight_fraction": 0.68}

CASES: dict[str, dict[str, Any]] = {
    "viscous": ({**BASE, "differential": "viscous", "differential_viscous_coefficient": 100.0}),
    "viscous, oversteering": (
        {**OVERSTEERING, "differential": "viscous", "differential_viscous_coefficient": 40.0}
    ),
    "clutch, locked": ({**BASE, "differential": "clutch", "differential_preload": 800.0}),
    "clutch, slipping": ({**BASE, "differential": "clutch", "differential_preload": 50.0}),
    "clutch, oversteering": (
        {**OVERSTEERING, "differential": "clutch", "differential_preload": 150.0}
    ),
    "open": ({**OVERSTEERING, "differential": "open"}),
}
SPEED = 25.0
LATERAL = 5.0


def _figures(keys: dict[str, Any], speed: float) -> dict[str, Any]:
    """The figures of :func:`derivatives.sensitivities`, from the core's own functions."""
    kart = kart_from_keys(**keys)
    at = {"speed": speed, "lateral_acceleration": LATERAL}
    modes = dynamics.modes(kart, speed)
    return {
        "understeer_gradient": dynamics.understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, **at),
        "understeer_gradient_ordinary": dynamics.understeer_gradient_ordinary(kart),
        "understeer_gradient_constant_steer": dynamics.understeer_gradient(
            kart, Manoeuvre.CONSTANT_STEER, **at
        ),
        "locked_axle_coefficient": dynamics.locked_axle_coefficient(
            dynamics.linearised(kart, speed), speed
        ),
        "neutral_steer_speed": dynamics.neutral_steer_speed(kart),
        "critical_speed": dynamics.critical_speed(kart),
        "characteristic_speed": dynamics.characteristic_speed(kart),
        "trace": modes.trace,
        "determinant": modes.determinant,
        "natural_frequency": modes.natural_frequency,
        "damping_ratio": modes.damping_ratio,
        "yaw_rate_gain": dynamics.yaw_rate_gain(kart, speed),
        "lateral_acceleration_gain": dynamics.lateral_acceleration_gain(kart, speed),
    }


def _difference(keys: dict[str, Any], coordinate: str) -> dict[str, Any]:
    """dF/dp by central differences at ±h, ±2h (relative step 1e-4), Richardson-extrapolated."""
    key = KEY_OF_COORDINATE[coordinate]
    at = SPEED if coordinate == "speed" else keys[key]
    h = 1e-4 * abs(at)
    values = []
    for offset in (-2, -1, 1, 2):
        moved = at + offset * h
        if coordinate == "speed":
            values.append(_figures(keys, moved))
        else:
            values.append(_figures({**keys, key: moved}, SPEED))
    return {
        name: (
            4 * (values[2][name] - values[1][name]) / (2 * h)
            - (values[3][name] - values[0][name]) / (4 * h)
        )
        / 3
        for name in values[0]
    }


@pytest.mark.parametrize("case", sorted(CASES))
def test_derivatives_with_a_differential_match_richardson_differences(case: str) -> None:
    keys = CASES[case]
    kart = kart_from_keys(**keys)
    coordinates = (
        *derivatives.PARAMETERS,
        *derivatives.DIFFERENTIAL_PARAMETERS[kart.differential],
        "speed",
    )
    analytic = derivatives.sensitivities(kart, SPEED, coordinates, lateral_acceleration=LATERAL)
    values = _figures(keys, SPEED)
    checked = 0
    for name, partials in analytic.items():
        assert partials.value == pytest.approx(values[name], rel=1e-13, nan_ok=True), name
        if not math.isfinite(float(values[name])):
            continue
        scale = abs(float(values[name]))
        for coordinate in coordinates:
            at = SPEED if coordinate == "speed" else keys[KEY_OF_COORDINATE[coordinate]]
            numeric = _difference(keys, coordinate)[name]
            # the derivative's size: the figure per unit of the coordinate
            tolerance = 1e-7 * scale / abs(at)
            assert abs(float(partials[coordinate]) - numeric) <= tolerance, (name, coordinate)
            checked += 1
    assert checked > 60


def test_a_clutch_needs_the_point_and_an_open_axle_ignores_its_slip_stiffness() -> None:
    clutch = kart_from_keys(**CASES["clutch, locked"])
    with pytest.raises(dynamics.OperatingPointError):
        derivatives.sensitivities(clutch, SPEED)
    opened = kart_from_keys(**CASES["open"])
    found = derivatives.sensitivities(opened, SPEED)
    for name, partials in found.items():
        slope = partials["Cx2"]
        assert slope == 0 or math.isnan(slope), name
    ordinary = derivatives.sensitivities(opened.ordinary(), SPEED)
    for name in found:
        for parameter in derivatives.PARAMETERS:
            a, b = found[name][parameter], ordinary[name][parameter]
            assert a == b or (np.isnan(a) and np.isnan(b)), (name, parameter)


def test_transient_derivatives_of_a_viscous_coupling() -> None:
    """The yaw-rate response metrics of the linearised kart, chained through λ(u) Cx2: against
    Richardson differences of the transient core's own figures."""
    from dataclasses import replace

    from kartcli.dynamics import transient

    kart = kart_from_keys(**CASES["viscous"])

    def metrics(k: dynamics.Kart, u: float = 20.0) -> dict[str, float]:
        steer = transient.steer_for_lateral_acceleration(k, u, 4.0)
        step = transient.step_steer(k, u, steer, 0.1)
        response = transient.frequency_response(k, u)
        return {
            "yaw_rate_response_time": float(step.yaw_rate.response_time),
            "yaw_rate_bandwidth": float(response.yaw_rate.bandwidth),
            "tb_factor": float(step.tb_factor),
        }

    coordinates = {"c": "c", "R0": "R0", "Cx2": "Cx2", "speed": None}
    analytic = derivatives.transient_sensitivities(kart, 20.0, tuple(coordinates))
    for coordinate, symbol in coordinates.items():
        at = 20.0 if symbol is None else float(getattr(kart, symbol))
        h = 1e-4 * at
        moved = [
            metrics(kart, 20.0 + k * h)
            if symbol is None
            else metrics(replace(kart, **{symbol: at + k * h}))
            for k in (-2, -1, 1, 2)
        ]
        for name, value in metrics(kart).items():
            numeric = (
                4 * (moved[2][name] - moved[1][name]) / (2 * h)
                - (moved[3][name] - moved[0][name]) / (4 * h)
            ) / 3
            assert float(analytic[name][coordinate]) == pytest.approx(numeric, rel=1e-8), (
                name,
                coordinate,
            )
            assert float(analytic[name].value) == pytest.approx(value, rel=1e-13)
