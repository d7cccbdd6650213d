"""The key figures of a setup comparison (``kartcli compare``): which registry figures,
at which points, and what a rise or a fall of each means.

Values are SI in and out: speeds in m/s, radii in m, the steer ramp in s, a
lateral acceleration in m/s². Each :class:`KeyFigure` is a figure of
:data:`kartcli.analysis.figures.FIGURES` (or its alias, K0), named as rows
name it (:meth:`kartcli.analysis.figures.Figure.label`); where a viscous
coupling or a clutch bends the handling line, the figures that lie on it
(:attr:`kartcli.analysis.figures.Figure.on_line`) are taken at the lateral
acceleration given. Where a setup has the nonlinear model's keys, the grip-limit figures
(:attr:`kartcli.analysis.figures.Figure.nonlinear`) are compared at each speed too, from
its nonlinear model's kart; a setup without them has none.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from kartcli import dynamics
from kartcli.analysis.figures import DEFAULT_TEST, FIGURES, Units, evaluate_at
from kartcli.analysis.result import Value, clean
from kartcli.inputs.units import KMH, STANDARD_GRAVITY
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    from kartcli.dynamics.nonlinear import NonlinearKart

#: The step-steer ramp of the compared response time and overshoot unless said otherwise, s.
DEFAULT_RAMP_TIME = 0.1
#: Differentials whose handling lines are straight, so that no figure needs a point on them.
STRAIGHT = (dynamics.Differential.LOCKED, dynamics.Differential.OPEN)

#: How a figure of a kart is computed, SI: from the kart, and for a limit figure from its
#: nonlinear model's kart too (None for a setup without one).
Compute = Callable[..., object]
#: What an increase and a decrease of a figure mean, in words.
Direction = tuple[str, str]

UNDERSTEER: Direction = ("towards understeer", "towards oversteer")
STABLE: Direction = ("stable up to a higher speed", "unstable from a lower speed")
QUICKER: Direction = ("quicker", "slower")

#: The figures compared at each speed: the registry name, how the table names it at the
#: speed ``{at}``, and what a rise and a fall mean (the step metrics for the ramp given).
AT_EACH_SPEED: tuple[tuple[str, str, Direction], ...] = (
    ("yaw_rate_gain", "yaw-rate gain at {at}", ("more responsive", "less responsive")),
    ("natural_frequency", "natural frequency at {at}", QUICKER),
    ("damping_ratio", "damping ratio at {at}", ("more damped", "less damped")),
    (
        "yaw_rate_response_time",
        "yaw-rate response time at {at} (step steer)",
        ("slower", "quicker"),
    ),
    (
        "yaw_rate_overshoot",
        "yaw-rate overshoot at {at} (step steer)",
        ("more overshoot", "less overshoot"),
    ),
    (
        "yaw_rate_peak_ratio",
        "yaw-rate resonance peak ratio at {at}",
        ("more resonant", "less resonant"),
    ),
    ("yaw_rate_phase_1hz", "yaw-rate phase at 1 Hz at {at}", ("less lag", "more lag")),
    ("yaw_rate_bandwidth", "yaw-rate bandwidth at {at}", QUICKER),
)
#: The figures of the kart alone, with how the table names them and what a change means;
#: the critical speed is also compared for the ordinary vehicle.
OF_THE_KART: tuple[tuple[str, str, Direction], ...] = (
    (
        "neutral_steer_speed",
        "neutral-steer speed",
        ("understeers up to a higher speed", "understeers up to a lower speed"),
    ),
    ("critical_speed", "critical speed, kart", STABLE),
)
#: The figure of the ordinary vehicle compared, and how the table names it.
OF_THE_ORDINARY = ("critical_speed", "critical speed, ordinary vehicle", STABLE)
#: The grip-limit figures compared at each speed, for setups with the nonlinear model's keys.
AT_THE_LIMIT: tuple[tuple[str, str, Direction | None], ...] = (
    ("max_lateral_acceleration", "grip limit at {at}", ("more grip", "less grip")),
    ("steer_at_limit", "steer at the grip limit at {at}", None),
    (
        "rear_lift_lateral_acceleration",
        "inner rear wheel lifts at {at}",
        ("lifts later", "lifts earlier"),
    ),
    (
        "front_lift_lateral_acceleration",
        "inner front wheel lifts at {at}",
        ("lifts later", "lifts earlier"),
    ),
)
CHARACTERISTIC = (
    "characteristic_speed",
    "characteristic speed",
    ("peak yaw-rate gain at a higher speed", "peak yaw-rate gain at a lower speed"),
)


@dataclass(frozen=True)
class KeyFigure:
    """One compared figure: its row name, the column it is an instance of, how to compute it."""

    name: str
    column: str  #: the COLUMNS entry giving units and meaning
    label: str  #: how the table names it
    compute: Compute
    direction: Direction | None = None
    nonlinear: bool = False  #: a limit figure: computed from the nonlinear model's kart


def bends_lines(kart: dynamics.Kart) -> bool:
    """Whether the kart's differential bends its handling lines (a viscous coupling, a
    clutch), so that its handling-line figures depend on the point on them."""
    return kart.differential not in STRAIGHT


def _of(
    name: str,
    label: str,
    direction: Direction | None,
    manoeuvre: Manoeuvre = Manoeuvre.CONSTANT_SPEED,
    point: Mapping[str, float] | None = None,
    *,
    lateral_acceleration: float | None = None,
    ordinary: bool = False,
    ramp: float | None = None,
    units: Units | None = None,
) -> KeyFigure:
    """A figure of the registry, for the kart or its ordinary counterpart, at one point
    (SI, named in ``units``); a figure on the handling line is also taken at
    ``lateral_acceleration`` (m/s²), and ``ramp`` (s) sets the step-steer test of the
    step metrics."""
    figure = FIGURES[name]
    at = dict(point or {})
    if lateral_acceleration is not None and figure.on_line:
        at["lateral_acceleration"] = lateral_acceleration
    test = DEFAULT_TEST if ramp is None else DEFAULT_TEST._replace(ramp_time=ramp)

    def compute(kart: dynamics.Kart, nonlinear: NonlinearKart | None = None) -> object:
        vehicle = kart.ordinary() if ordinary else kart
        if figure.nonlinear:
            import numpy as np

            from kartcli.analysis.figures import Evaluation

            grid = {k: np.asarray(v, dtype=float) for k, v in at.items()}
            return figure.compute(Evaluation(vehicle, grid, manoeuvre, test, nonlinear))
        return evaluate_at(name, vehicle, manoeuvre, at, test)

    row = figure.label(manoeuvre, at, units) + ("_ordinary" if ordinary else "")
    return KeyFigure(row, name, label, compute, direction, figure.nonlinear)


def key_figures(
    speeds: list[float],
    radii: list[float],
    ramp: float = DEFAULT_RAMP_TIME,
    *,
    lateral_acceleration: float | None = None,
    at_speeds: bool = False,
    units: Units | None = None,
    limit: bool = False,
) -> list[KeyFigure]:
    """The figures a race engineer compares, at the speeds (m/s) and radii (m) given, the
    step metrics for a steer ramp of ``ramp`` s.

    ``at_speeds`` gives the constant-steer gradient and the locked-axle
    coefficient at each speed (a viscous coupling's depend on it), and
    ``lateral_acceleration`` (m/s²) takes every handling-line figure there. Row names
    give the point in ``units`` (``understeer_gradient@u=60km/h``), else in SI. With
    ``limit``, the grip-limit figures at each speed follow (:data:`AT_THE_LIMIT`).
    """
    of = functools.partial(_of, units=units)
    steer, radius = Manoeuvre.CONSTANT_STEER, Manoeuvre.CONSTANT_RADIUS
    gradient = FIGURES["understeer_gradient"]
    at_speeds = at_speeds or lateral_acceleration is not None
    said = ""
    if lateral_acceleration is not None:
        said = f" at {lateral_acceleration / STANDARD_GRAVITY:.3g} g"
    ordinary = gradient.alias(radius)
    assert ordinary is not None
    figures = [
        KeyFigure(
            ordinary.name, gradient.name, "K0, ordinary vehicle", ordinary.compute, UNDERSTEER
        )
    ]
    figures += [
        of(
            gradient.name,
            f"K, constant speed {u * KMH:g} km/h{said}",
            UNDERSTEER,
            point={"speed": u},
            lateral_acceleration=lateral_acceleration,
        )
        for u in speeds
    ]
    if at_speeds:
        figures += [
            of(
                gradient.name,
                f"K, constant steer, at {u * KMH:g} km/h{said}",
                UNDERSTEER,
                steer,
                {"speed": u},
                lateral_acceleration=lateral_acceleration,
            )
            for u in speeds
        ]
    else:
        figures.append(of(gradient.name, "K, constant steer", UNDERSTEER, steer))
    figures += [
        of(
            "intercept",
            f"α1 − α2 at a_y = 0, radius {R:g} m{said}",
            UNDERSTEER,
            radius,
            {"radius": R},
            lateral_acceleration=lateral_acceleration,
        )
        for R in radii
    ]
    coefficient = "locked_axle_coefficient"
    if at_speeds:
        figures += [
            of(
                coefficient,
                f"locked-axle coefficient KR at {u * KMH:g} km/h{said}",
                None,
                point={"speed": u},
                lateral_acceleration=lateral_acceleration,
            )
            for u in speeds
        ]
    else:
        figures.append(of(coefficient, "locked-axle coefficient KR", None))
    figures += [of(name, words, direction) for name, words, direction in OF_THE_KART]
    name, words, direction = OF_THE_ORDINARY
    figures.append(of(name, words, direction, ordinary=True))
    figures.append(of(*CHARACTERISTIC))
    for u in speeds:
        at = f"{u * KMH:g} km/h"
        figures += [
            of(name, words.format(at=at), direction, point={"speed": u}, ramp=ramp)
            for name, words, direction in AT_EACH_SPEED
        ]
    if limit:
        for u in speeds:
            at = f"{u * KMH:g} km/h"
            figures += [
                of(name, words.format(at=at), direction, point={"speed": u})
                for name, words, direction in AT_THE_LIMIT
            ]
    return figures


def values(
    figures: list[KeyFigure], kart: dynamics.Kart, nonlinear: NonlinearKart | None = None
) -> dict[str, Value]:
    """Each key figure of ``kart`` by row name, SI, None where it does not exist; the limit
    figures from ``nonlinear``, the nonlinear model's kart (None: the setup has none).

    Raises
    ------
    kartcli.dynamics.OperatingPointError
        When the kart's differential needs a point on its handling line
        (``lateral_acceleration``) that was not given.
    """
    return {
        f.name: clean(f.compute(kart, nonlinear) if f.nonlinear else f.compute(kart))
        for f in figures
    }
