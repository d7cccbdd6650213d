"""The figures kartcli evaluates, by name: one registry for sweeps, setup comparison and checks.

Each figure is computed from an :class:`Evaluation`, a kart over a set of
operating points (speed, radius, steer angle, lateral acceleration as numpy
arrays, SI), and declares which operating variables it needs for a manoeuvre,
and what it means where it does not exist (:class:`Absence`). A differential
can need more: where it bends or kinks the handling line, a gradient needs the
point on it (docs/model.md, "Gradients along a curved line"), and the core
raises :class:`kartcli.dynamics.OperatingPointError` naming what would place it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, NamedTuple, TypeAlias

import numpy as np

from kartcli import dynamics
from kartcli.dynamics import transient
from kartcli.dynamics.turn import OPERATING
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    import numpy.typing as npt

Array: TypeAlias = "npt.NDArray[Any]"


class Transient(NamedTuple):
    """The step-steer test behind the step metrics (ISO 7401): ramp time T, s, and the
    steady lateral acceleration that sets δ0, m/s² (only the TB factor depends on it)."""

    ramp_time: float = transient.DEFAULT_RAMP_TIME
    lateral_acceleration: float = transient.DEFAULT_LATERAL_ACCELERATION


#: The step-steer test unless a command sets another: T = 0.1 s, 4 m/s².
DEFAULT_TEST = Transient()


class Evaluation:
    """One kart over one chunk of grid points; the state-matrix modes, the step-steer test
    and the frequency response are computed once, when first needed."""

    def __init__(
        self,
        kart: dynamics.Kart,
        grid: dict[str, Array],
        manoeuvre: Manoeuvre | str,
        test: Transient = DEFAULT_TEST,
    ) -> None:
        self.kart = kart
        self.grid = grid
        self.manoeuvre = Manoeuvre.parse(manoeuvre)
        self.test = test

    @functools.cached_property
    def modes(self) -> dynamics.Modes:
        """The modes of straight running at the grid's speeds (:func:`kartcli.dynamics.modes`)."""
        return dynamics.modes(self.kart, self.grid["speed"])

    @property
    def point(self) -> dict[str, Array]:
        """The operating variables of the grid: ``speed``, ``radius``, ``steer_angle``,
        ``lateral_acceleration``, those that are given."""
        return {name: self.grid[name] for name in OPERATING if name in self.grid}

    @functools.cached_property
    def step_steer(self) -> transient.StepSteer:
        """The ISO 7401 step-steer metrics at the grid's speeds, for the steer that settles
        at the test's lateral acceleration (m/s²) after its ramp (s)."""
        speed = self.grid["speed"]
        steer = transient.steer_for_lateral_acceleration(
            self.kart, speed, self.test.lateral_acceleration
        )
        return transient.step_steer(self.kart, speed, steer, self.test.ramp_time)

    @functools.cached_property
    def frequency_response(self) -> transient.FrequencyResponse:
        """The frequency-response metrics of the yaw rate and lateral acceleration at the
        grid's speeds."""
        return transient.frequency_response(self.kart, self.grid["speed"])


@dataclass(frozen=True)
class Absence:
    """Why a figure does not exist (is NaN) where ``where`` holds, and what that stands for.

    ``counts_as`` is the value its absence means to a requirement
    (``kartcli check``): a critical speed that does not exist because the
    vehicle is stable at every speed is +inf, above every minimum and no
    maximum. NaN, the default, means that nothing can be said: every
    condition fails, and ``reason`` says why.
    """

    reason: str
    where: Callable[[Evaluation], Any]  #: a boolean array, broadcast with the figure
    counts_as: float = math.nan


@dataclass(frozen=True)
class Figure:
    """A sweep figure: how to compute it (SI) and the operating variables it needs.

    ``steady`` marks a property of the steady turn at the point's speed, which
    does not exist to be held at or above the critical speed. ``boolean``
    marks a yes/no figure. ``absent`` lists what the figure's absence means,
    first match first; where none matches, it simply does not exist.
    """

    compute: Callable[[Evaluation], Any]
    needs: Callable[[Manoeuvre], tuple[str, ...]] = lambda _manoeuvre: ()
    steady: bool = False
    boolean: bool = False
    absent: tuple[Absence, ...] = ()
    #: A transient metric: missing at or above the critical speed, and swept only when
    #: asked for by name (each point solves a step-steer test).
    transient: bool = False

    def of_steady_turn(self, manoeuvre: Manoeuvre) -> bool:
        """Whether the figure describes the steady turn at each point's speed."""
        return self.steady and "speed" in self.needs(manoeuvre)


def _needs_speed(_manoeuvre: Manoeuvre) -> tuple[str, ...]:
    return ("speed",)


def _needs_speed_at_constant_speed(manoeuvre: Manoeuvre) -> tuple[str, ...]:
    return ("speed",) if manoeuvre is Manoeuvre.CONSTANT_SPEED else ()


def _of_modes(attribute: str, **declared: Any) -> Figure:
    return Figure(lambda e: getattr(e.modes, attribute), _needs_speed, **declared)


def _K0(e: Evaluation) -> Array:
    return np.asarray(dynamics.understeer_gradient_ordinary(e.kart))


def _KR(e: Evaluation) -> Array:
    """KR of straight running, of any differential: a viscous coupling passes on some of the
    locked axle's at every speed when c > 0, none when c = 0."""
    kart = e.kart
    if kart.differential is dynamics.Differential.VISCOUS:
        spool = dynamics.locked_axle_coefficient(
            replace(kart, differential=dynamics.Differential.LOCKED)
        )
        passed: Array = np.asarray(spool) * np.where(np.asarray(kart.c) > 0, 1.0, 0.0)
        return passed
    return np.asarray(dynamics.locked_axle_coefficient(dynamics.linearised(kart)))


# K(u) = K0 + KR/u² at constant speed, with KR >= 0 (Kart.validate): where it
# never changes sign there is no neutral-steer speed (docs/model.md,
# "Neutral-steer speed"), and the vehicle understeers up to +inf or from 0.
_NEUTRAL_STEER_ABSENT = (
    Absence(
        "understeers at every speed",
        lambda e: (_K0(e) >= 0) & ((_K0(e) > 0) | (_KR(e) > 0)),
        math.inf,
    ),
    Absence("oversteers at every speed", lambda e: (_K0(e) < 0) & (_KR(e) <= 0), 0.0),
    Absence("neutral at every speed", lambda e: (_K0(e) == 0) & (_KR(e) == 0)),
)
# det A <= 0 exactly at and above the critical speed (docs/model.md, "Critical speed").
_NOT_OSCILLATING = (
    Absence(
        "at or above the critical speed: det A <= 0, no oscillating mode",
        lambda e: np.asarray(e.modes.determinant) <= 0,
    ),
)


def _has_steady_state(e: Evaluation) -> Array:
    return np.asarray(transient.has_steady_state(e.kart, e.grid["speed"]))


# No steady state at or above the critical speed (docs/model.md, "Step-steer metrics").
_NO_STEADY_STATE = Absence(
    "at or above the critical speed: no steady state to respond to",
    lambda e: ~_has_steady_state(e),
)


def _no_peak(output: str) -> Absence:
    """No peak time where the response never exceeds its steady value: nothing to say."""
    return Absence(
        "the response never exceeds its steady value",
        lambda e: np.asarray(getattr(e.step_steer, output).overshoot) == 0,
    )


def _of_step(output: str, metric: str) -> Figure:
    """A step-steer metric of yaw rate or lateral acceleration (docs/model.md, "Step-steer
    metrics")."""
    absent = (_NO_STEADY_STATE, _no_peak(output)) if metric == "peak_time" else (_NO_STEADY_STATE,)
    return Figure(
        lambda e: getattr(getattr(e.step_steer, output), metric),
        _needs_speed,
        absent=absent,
        transient=True,
    )


def _of_frequency(output: str, metric: str) -> Figure:
    """A frequency-response metric of r/δ or a_y/δ (docs/model.md, "Frequency response")."""

    def missing(e: Evaluation) -> Array:
        value = np.asarray(getattr(getattr(e.frequency_response, output), metric), dtype=float)
        return np.asarray(np.isnan(value))

    absent: tuple[Absence, ...] = (_NO_STEADY_STATE,)
    if metric == "resonance_frequency":
        absent += (Absence("no maximum of |H| above |H(0)| at a finite frequency", missing),)
    if metric == "bandwidth":
        # |H| stays above |H(0)|/√2 at every frequency: wider than any limit
        absent += (Absence("|H| never falls to |H(0)|/√2", missing, math.inf),)
    return Figure(
        lambda e: getattr(getattr(e.frequency_response, output), metric),
        _needs_speed,
        absent=absent,
        transient=True,
    )


_OUTPUTS = ("yaw_rate", "lateral_acceleration")


FIGURES: dict[str, Figure] = {
    "understeer_gradient": Figure(
        lambda e: dynamics.understeer_gradient(e.kart, e.manoeuvre, **e.point),
        _needs_speed_at_constant_speed,
        steady=True,
    ),
    "intercept": Figure(
        lambda e: dynamics.handling_line_intercept(e.kart, e.manoeuvre, **e.point),
        lambda m: () if m is Manoeuvre.CONSTANT_SPEED else (m.held,),
    ),
    "sideslip_gradient": Figure(
        lambda e: dynamics.sideslip_gradient(e.kart, e.manoeuvre, **e.point),
        _needs_speed_at_constant_speed,
        steady=True,
    ),
    "steering_wheel_angle_gradient": Figure(
        lambda e: dynamics.steering_wheel_angle_gradient(e.kart, e.manoeuvre, **e.point),
        _needs_speed_at_constant_speed,
        steady=True,
        absent=(
            Absence(
                "no steering_ratio in the kart file",
                lambda e: np.isnan(np.asarray(e.kart.steering_ratio, dtype=float)),
            ),
        ),
    ),
    "locked_axle_coefficient": Figure(
        lambda e: dynamics.locked_axle_coefficient(e.kart, **e.point)
    ),
    "locking_factor": Figure(
        lambda e: dynamics.locking_factor(e.kart, e.grid["speed"]), _needs_speed
    ),
    "lock_radius": Figure(lambda e: dynamics.lock_radius(e.kart)),
    "critical_speed": Figure(
        lambda e: dynamics.critical_speed(e.kart),
        absent=(
            # a C1 <= b C2 (docs/model.md, "Critical speed")
            Absence(
                "stable at every speed",
                lambda e: np.asarray(dynamics.oversteer_moment(e.kart)) <= 0,
                math.inf,
            ),
        ),
    ),
    "neutral_steer_speed": Figure(
        lambda e: dynamics.neutral_steer_speed(e.kart), absent=_NEUTRAL_STEER_ABSENT
    ),
    "characteristic_speed": Figure(
        lambda e: dynamics.characteristic_speed(e.kart),
        absent=(
            Absence("the ordinary vehicle does not understeer (K0 <= 0)", lambda e: _K0(e) <= 0),
        ),
    ),
    "trace": _of_modes("trace"),
    "determinant": _of_modes("determinant"),
    "natural_frequency": _of_modes("natural_frequency", absent=_NOT_OSCILLATING),
    "damping_ratio": _of_modes("damping_ratio", absent=_NOT_OSCILLATING),
    "stable": _of_modes("stable", boolean=True),
    "yaw_rate_gain": Figure(
        lambda e: dynamics.yaw_rate_gain(e.kart, e.grid["speed"]), _needs_speed, steady=True
    ),
    "lateral_acceleration_gain": Figure(
        lambda e: dynamics.lateral_acceleration_gain(e.kart, e.grid["speed"]),
        _needs_speed,
        steady=True,
    ),
    **{
        f"{output}_{metric}": _of_step(output, metric)
        for output in _OUTPUTS
        for metric in ("response_time", "peak_time", "overshoot")
    },
    "tb_factor": Figure(
        lambda e: e.step_steer.tb_factor,
        _needs_speed,
        absent=(_NO_STEADY_STATE, _no_peak("yaw_rate")),
        transient=True,
    ),
    **{
        f"{output}_{metric}": _of_frequency(output, metric)
        for output in _OUTPUTS
        for metric in ("resonance_frequency", "peak_ratio", "phase_1hz", "bandwidth")
    },
}


def evaluate(
    name: str,
    kart: dynamics.Kart,
    manoeuvre: Manoeuvre | str = Manoeuvre.CONSTANT_SPEED,
    **operating_point: Any,
) -> Any:
    """One figure of one kart (or array of karts) at an operating point, e.g. ``speed=15``.

    The step metrics are those of the default step-steer test (see :func:`evaluate_at`).

    Raises
    ------
    ValueError
        For an unknown manoeuvre.
    """
    return evaluate_at(name, kart, manoeuvre, operating_point)


def evaluate_at(
    name: str,
    kart: dynamics.Kart,
    manoeuvre: Manoeuvre | str,
    operating_point: dict[str, Any],
    test: Transient = DEFAULT_TEST,
) -> Any:
    """As :func:`evaluate`, with the step-steer test of the step metrics given.

    Raises
    ------
    ValueError
        For an unknown manoeuvre.
    """
    return FIGURES[name].compute(Evaluation(kart, operating_point, manoeuvre, test))
