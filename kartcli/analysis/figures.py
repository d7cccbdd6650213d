"""The figures kartcli evaluates, by name: one registry for every command that names them.

Each :class:`Figure` declares what it is (a one-line description), its SI
unit (its column of :data:`kartcli.inputs.columns.COLUMNS` gives the table
unit), whether it is yes or no, the operating variables it needs per
manoeuvre (:class:`Needs`), whether it lies on a handling line that a
differential bends, what its absence means to ``kartcli check``
(:class:`Absence`), and how rows name it (:meth:`Figure.label`,
:func:`named`). ``tests/test_figures.py`` checks these declarations against
evaluations, and that no other module picks a figure out by its name.

A figure is computed from an :class:`Evaluation`, a kart over a set of
operating points (speed, radius, steer angle, lateral acceleration as numpy
arrays, SI). A differential can need more: where it bends or kinks the
handling line, a gradient needs the point on it (docs/model.md, "Gradients
along a curved line"), and the core raises
:class:`kartcli.dynamics.OperatingPointError` naming what would place it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, NamedTuple, TypeAlias

import numpy as np

from kartcli import dynamics
from kartcli.dynamics import transient
from kartcli.dynamics.turn import OPERATING
from kartcli.inputs.columns import COLUMNS, Column
from kartcli.inputs.units import DIMENSIONS, FACTORS, Factor, factor
from kartcli.inputs.values import in_unit
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

if TYPE_CHECKING:
    import numpy.typing as npt

    from kartcli.dynamics.nonlinear import Limit, NonlinearKart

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
        nonlinear: NonlinearKart | None = None,
    ) -> None:
        self.kart = kart
        self.grid = grid
        self.manoeuvre = Manoeuvre.parse(manoeuvre)
        self.test = test
        #: The nonlinear model's kart of the same keys, for the limit figures; None for
        #: the ordinary counterpart, which has none.
        self.nonlinear = nonlinear

    @functools.cached_property
    def limit(self) -> Limit:
        """The grip limit at the grid's speeds (:func:`kartcli.dynamics.nonlinear.limit`).

        Raises
        ------
        NotComputableError
            Without a nonlinear kart, or where the nonlinear solver does not converge.
        """
        from kartcli.dynamics import nonlinear
        from kartcli.errors import NotComputableError

        speed = np.asarray(self.grid["speed"], dtype=float)
        if self.nonlinear is None:
            raise NotComputableError("the limit figures need the nonlinear model's kart")
        found = _limit_of(self.nonlinear, speed)
        stalled = np.asarray(found.status) == nonlinear.Status.NO_CONVERGENCE
        if stalled.any():
            at = float(np.broadcast_to(speed, stalled.shape)[stalled].flat[0])
            raise NotComputableError(
                f"the nonlinear steady state did not converge at speed {at:g} m/s (away from "
                "the grip limit); kartcli gives no value rather than a wrong one"
            )
        return found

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


def _limit_of(kart: NonlinearKart, speed: Array) -> Limit:
    """:func:`kartcli.dynamics.nonlinear.limit` of a kart whose fields (and its tyres')
    broadcast against ``speed`` in any number of dimensions (``check`` stacks configs
    along the first): solved flat, one lane per point, and shaped back."""
    import dataclasses

    from kartcli.dynamics import nonlinear

    def leaves(obj: Any) -> Iterator[Any]:
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            yield from leaves(value) if dataclasses.is_dataclass(value) else (value,)

    shape = np.broadcast_shapes(np.shape(speed), *(np.shape(v) for v in leaves(kart)))

    def flat(obj: Any) -> Any:
        if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
            return dataclasses.replace(
                obj, **{f.name: flat(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
            )
        return np.broadcast_to(np.asarray(obj, dtype=float), shape).ravel()

    found = nonlinear.limit(flat(kart), np.broadcast_to(speed, shape).ravel())

    def shaped(value: Any) -> Any:
        if isinstance(value, tuple):  # the equilibrium at the limit
            named: Any = type(value)
            return named._make(shaped(v) for v in value)
        array = np.asarray(value)
        return array.reshape(shape + array.shape[1:])

    limit: Limit = shaped(found)
    return limit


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
class Needs:
    """The operating variables a figure needs, per manoeuvre (SI names of
    :data:`kartcli.manoeuvre.OPERATING_DIMENSIONS`): ``speed`` for a property of
    straight running at a speed, the held variable for a point on a handling line."""

    constant_speed: tuple[str, ...] = ()
    constant_radius: tuple[str, ...] = ()
    constant_steer: tuple[str, ...] = ()

    def __call__(self, manoeuvre: Manoeuvre) -> tuple[str, ...]:
        """What the figure needs for ``manoeuvre``."""
        return {
            Manoeuvre.CONSTANT_SPEED: self.constant_speed,
            Manoeuvre.CONSTANT_RADIUS: self.constant_radius,
            Manoeuvre.CONSTANT_STEER: self.constant_steer,
        }[manoeuvre]


#: A figure of the kart alone, at no operating point.
NOTHING = Needs()
#: A figure of straight running at a speed, whatever the manoeuvre.
SPEED = Needs(("speed",), ("speed",), ("speed",))
#: A gradient of a handling line: the constant-speed line is at a speed, the others are one
#: line each (docs/model.md, "Steady state").
SPEED_AT_CONSTANT_SPEED = Needs(constant_speed=("speed",))


@dataclass(frozen=True)
class Alias:
    """Another name of a figure under one manoeuvre, with its own value where no point is
    written into the name: ``understeer_gradient_ordinary`` is K0, the constant-radius
    gradient of a locked axle (a viscous coupling's constant-radius gradient is not K0)."""

    name: str
    manoeuvre: Manoeuvre
    compute: Callable[[dynamics.Kart], Any]
    description: str


@dataclass(frozen=True)
class Figure:
    """A registry figure: what it is, how to compute it (SI) and what it needs.

    Attributes
    ----------
    name : str
        The registry name, also its column of :data:`kartcli.inputs.columns.COLUMNS`,
        which gives the table unit and scale.
    description : str
        One line: what the figure is.
    si_unit : str
        Its unit in rows (CSV, JSON, Parquet); the column's SI unit.
    compute : callable
        The figure of an :class:`Evaluation`, SI; NaN where it does not exist.
    needs : Needs
        The operating variables it needs, per manoeuvre.
    steady : bool
        A property of the steady turn at the point's speed, which does not exist to
        be held at or above the critical speed.
    boolean : bool
        A yes/no figure (its values are numpy booleans).
    on_line : bool
        A figure of the handling line: where a viscous coupling or a clutch bends
        the line, it needs a point on it (docs/model.md, "Gradients along a
        curved line"), a lateral acceleration with the manoeuvre's held variable.
    small_angle : bool
        An angle that the model's small-angle range bounds (the handling-line
        intercept α1 − α2), warned of beyond it as the steer angle is.
    absent : tuple of Absence
        What the figure's absence (NaN) means, first match first; where none
        matches, it simply does not exist.
    transient : bool
        A transient metric: missing at or above the critical speed, and swept only
        when asked for by name (each point solves a step-steer test).
    aliases : tuple of Alias
        Other names of the figure under a manoeuvre.
    nonlinear : bool
        A figure of the nonlinear steady state (the grip limit): its evaluation needs the
        kart's nonlinear model (:attr:`Evaluation.nonlinear`), which the kart file must
        give the keys of.
    """

    name: str
    description: str
    si_unit: str
    compute: Callable[[Evaluation], Any]
    needs: Needs = NOTHING
    steady: bool = False
    boolean: bool = False
    on_line: bool = False
    small_angle: bool = False
    absent: tuple[Absence, ...] = ()
    transient: bool = False
    aliases: tuple[Alias, ...] = ()
    nonlinear: bool = False

    @property
    def column(self) -> Column:
        """Its column of :data:`kartcli.inputs.columns.COLUMNS`: table unit and scale."""
        return COLUMNS[self.name]

    @property
    def table_unit(self) -> str:
        """Its unit in tables (SI × the column's scale), e.g. ``deg/g``."""
        return self.column.table_unit

    @property
    def depends_on_manoeuvre(self) -> bool:
        """Whether what it needs differs between manoeuvres (so rows name the manoeuvre)."""
        return len({self.needs(m) for m in Manoeuvre}) > 1

    def of_steady_turn(self, manoeuvre: Manoeuvre) -> bool:
        """Whether the figure describes the steady turn at each point's speed."""
        return self.steady and "speed" in self.needs(manoeuvre)

    def shown(self, manoeuvre: Manoeuvre) -> str:
        """The row name, before any operating point: a figure that depends on the manoeuvre
        names it (``understeer_gradient_constant_steer``), but for constant speed, for a
        manoeuvre whose point names it (``intercept@R=20`` at constant radius) and for one
        an alias names."""
        if manoeuvre is Manoeuvre.CONSTANT_SPEED or not self.depends_on_manoeuvre:
            return self.name
        if self.needs(manoeuvre):
            return self.name
        alias = self.alias(manoeuvre)
        return alias.name if alias is not None else f"{self.name}_{_suffix(manoeuvre)}"

    def alias(self, manoeuvre: Manoeuvre) -> Alias | None:
        """Its alias under ``manoeuvre``, if it has one."""
        return next((a for a in self.aliases if a.manoeuvre is manoeuvre), None)

    def label(
        self, manoeuvre: Manoeuvre, point: Mapping[str, float], units: Units | None = None
    ) -> str:
        """The row name at an operating point (SI), its values in ``units`` where given
        (:func:`label`): ``understeer_gradient_constant_steer@u=15``."""
        return label(self.shown(manoeuvre), point, units)

    def explained(self, evaluation: Evaluation, missing: Array) -> Iterator[tuple[Array, Absence]]:
        """Each absence rule with the points of ``missing`` (a boolean array, NaN values of
        the figure) it explains, first match first; what no rule explains is left out."""
        left = np.array(missing, dtype=bool)
        for absence in self.absent:
            if not left.any():
                return
            hit = left & np.broadcast_to(absence.where(evaluation), left.shape)
            left &= ~hit
            yield hit, absence


def _ordinary_gradient(kart: dynamics.Kart) -> Array:
    """K0, the understeer gradient of the ordinary vehicle, rad/(m/s²)."""
    return np.asarray(dynamics.understeer_gradient_ordinary(kart))


def _K0(e: Evaluation) -> Array:
    return _ordinary_gradient(e.kart)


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


_OUTPUTS = {"yaw_rate": "yaw-rate", "lateral_acceleration": "lateral-acceleration"}
#: The step-steer metrics (docs/model.md, "Step-steer metrics"): description and SI unit.
_STEP_METRICS = {
    "response_time": ("time from half the steer ramp to 90 % of the steady response", "s"),
    "peak_time": ("time from half the steer ramp to the peak of the response", "s"),
    "overshoot": ("overshoot of the step-steer response over its steady value", ""),
}
#: The frequency-response metrics (docs/model.md, "Frequency response"): description, SI unit.
_FREQUENCY_METRICS = {
    "resonance_frequency": ("frequency of the resonance peak of the response", "Hz"),
    "peak_ratio": ("resonance peak ratio of the response", ""),
    "phase_1hz": ("phase of the response at 1 Hz", "rad"),
    "bandwidth": ("frequency at which the response falls to 1/√2 of its steady value", "Hz"),
}


def _of_step(output: str, metric: str) -> Figure:
    """A step-steer metric of yaw rate or lateral acceleration (docs/model.md, "Step-steer
    metrics")."""
    absent = (_NO_STEADY_STATE, _no_peak(output)) if metric == "peak_time" else (_NO_STEADY_STATE,)
    words, si_unit = _STEP_METRICS[metric]
    return Figure(
        f"{output}_{metric}",
        f"{_OUTPUTS[output]} {words}",
        si_unit,
        lambda e: getattr(getattr(e.step_steer, output), metric),
        SPEED,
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
    words, si_unit = _FREQUENCY_METRICS[metric]
    return Figure(
        f"{output}_{metric}",
        f"{_OUTPUTS[output]} {words}",
        si_unit,
        lambda e: getattr(getattr(e.frequency_response, output), metric),
        SPEED,
        absent=absent,
        transient=True,
    )


def _no_nonlinear(e: Evaluation) -> Array:
    return np.full(np.shape(e.grid["speed"]), e.nonlinear is None)


#: The ordinary counterpart (an open differential) has no nonlinear model, and only a
#: sweep builds the kart's so far.
_NO_NONLINEAR = Absence(
    "no nonlinear model: the ordinary counterpart has none, and of the commands that take "
    "figures only sweep evaluates the limit figures so far",
    _no_nonlinear,
)


def _not_lifted(wheel: str) -> Absence:
    """A wheel that does not lift before the limit lifts at no a_y a turn can hold: +inf,
    above every minimum."""

    def where(e: Evaluation) -> Array:
        if e.nonlinear is None:
            return np.zeros(np.shape(e.grid["speed"]), dtype=bool)
        lift = np.asarray(getattr(e.limit, f"{wheel}_lift_lateral_acceleration"), dtype=float)
        reached = np.asarray(e.limit.status) == 0  # a limit, and no lift before it
        missing: Array = np.isnan(lift) & reached
        return missing

    return Absence(f"the inner {wheel} wheel does not lift before the grip limit", where, math.inf)


def _of_limit(name: str, description: str, si_unit: str, *absent: Absence) -> Figure:
    """A figure of the grip limit at a speed (docs/model.md, "The limit"): the nonlinear
    steady state of the kart; NaN for the ordinary counterpart."""

    def compute(e: Evaluation) -> Any:
        if e.nonlinear is None:
            return np.full(np.shape(e.grid["speed"]), np.nan)
        return getattr(e.limit, name)

    return Figure(
        name, description, si_unit, compute, SPEED, absent=(_NO_NONLINEAR, *absent), nonlinear=True
    )


def _of_modes(name: str, description: str, si_unit: str, **declared: Any) -> Figure:
    """A property of the state matrix of straight running at a speed (docs/model.md,
    "Stability of straight running")."""
    return Figure(name, description, si_unit, lambda e: getattr(e.modes, name), SPEED, **declared)


_REGISTRY = (
    Figure(
        "understeer_gradient",
        "understeer gradient K = d(α1 − α2)/d a_y along the handling line",
        "rad/(m/s²)",
        lambda e: dynamics.understeer_gradient(e.kart, e.manoeuvre, **e.point),
        SPEED_AT_CONSTANT_SPEED,
        steady=True,
        on_line=True,
        aliases=(
            Alias(
                "understeer_gradient_ordinary",
                Manoeuvre.CONSTANT_RADIUS,
                _ordinary_gradient,
                "K0, the understeer gradient of the ordinary vehicle (constant radius)",
            ),
        ),
    ),
    Figure(
        "intercept",
        "α1 − α2 at a_y = 0 of the handling line",
        "rad",
        lambda e: dynamics.handling_line_intercept(e.kart, e.manoeuvre, **e.point),
        Needs(constant_radius=("radius",), constant_steer=("steer_angle",)),
        on_line=True,
        small_angle=True,
    ),
    Figure(
        "sideslip_gradient",
        "sideslip gradient dβ/d a_y along the handling line",
        "rad/(m/s²)",
        lambda e: dynamics.sideslip_gradient(e.kart, e.manoeuvre, **e.point),
        SPEED_AT_CONSTANT_SPEED,
        steady=True,
        on_line=True,
    ),
    Figure(
        "steering_wheel_angle_gradient",
        "steering-wheel angle gradient along the handling line",
        "rad/(m/s²)",
        lambda e: dynamics.steering_wheel_angle_gradient(e.kart, e.manoeuvre, **e.point),
        SPEED_AT_CONSTANT_SPEED,
        steady=True,
        on_line=True,
        absent=(
            Absence(
                "no steering_ratio in the kart file",
                lambda e: np.isnan(np.asarray(e.kart.steering_ratio, dtype=float)),
            ),
        ),
    ),
    Figure(
        "locked_axle_coefficient",
        "locked-axle coefficient KR, as much as the differential passes on",
        "m",
        lambda e: dynamics.locked_axle_coefficient(e.kart, **e.point),
        on_line=True,
    ),
    Figure(
        "locking_factor",
        "share of the locked axle's moment the differential passes on",
        "",
        lambda e: dynamics.locking_factor(e.kart, e.grid["speed"]),
        SPEED,
    ),
    Figure(
        "lock_radius",
        "turn radius below which a clutch differential slips",
        "m",
        lambda e: dynamics.lock_radius(e.kart),
    ),
    Figure(
        "critical_speed",
        "speed above which running straight is unstable",
        "m/s",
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
    Figure(
        "neutral_steer_speed",
        "speed below which the kart understeers",
        "m/s",
        lambda e: dynamics.neutral_steer_speed(e.kart),
        absent=_NEUTRAL_STEER_ABSENT,
    ),
    Figure(
        "characteristic_speed",
        "speed of the largest yaw-rate gain",
        "m/s",
        lambda e: dynamics.characteristic_speed(e.kart),
        absent=(
            Absence("the ordinary vehicle does not understeer (K0 <= 0)", lambda e: _K0(e) <= 0),
        ),
    ),
    _of_modes("trace", "trace of the state matrix of straight running", "1/s"),
    _of_modes("determinant", "determinant of the state matrix of straight running", "1/s²"),
    _of_modes(
        "natural_frequency",
        "natural frequency of straight running",
        "rad/s",
        absent=_NOT_OSCILLATING,
    ),
    _of_modes("damping_ratio", "damping ratio of straight running", "", absent=_NOT_OSCILLATING),
    _of_modes("stable", "whether straight running is stable", "", boolean=True),
    Figure(
        "yaw_rate_gain",
        "steady yaw-rate gain r/δ",
        "1/s",
        lambda e: dynamics.yaw_rate_gain(e.kart, e.grid["speed"]),
        SPEED,
        steady=True,
    ),
    Figure(
        "lateral_acceleration_gain",
        "steady lateral-acceleration gain a_y/δ",
        "m/s²/rad",
        lambda e: dynamics.lateral_acceleration_gain(e.kart, e.grid["speed"]),
        SPEED,
        steady=True,
    ),
    *(_of_step(output, metric) for output in _OUTPUTS for metric in _STEP_METRICS),
    Figure(
        "tb_factor",
        "TB factor: yaw-rate peak time times the steady sideslip",
        "s·rad",
        lambda e: e.step_steer.tb_factor,
        SPEED,
        absent=(_NO_STEADY_STATE, _no_peak("yaw_rate")),
        transient=True,
    ),
    *(_of_frequency(output, metric) for output in _OUTPUTS for metric in _FREQUENCY_METRICS),
    _of_limit(
        "max_lateral_acceleration", "the grip limit: the largest a_y with a steady turn", "m/s²"
    ),
    _of_limit("steer_at_limit", "steer angle of the steady turn at the grip limit", "rad"),
    _of_limit(
        "rear_lift_lateral_acceleration",
        "a_y at which the inner rear wheel lifts",
        "m/s²",
        _not_lifted("rear"),
    ),
    _of_limit(
        "front_lift_lateral_acceleration",
        "a_y at which the inner front wheel lifts",
        "m/s²",
        _not_lifted("front"),
    ),
)
#: Where a message that cuts the list of figures sends the reader for all of them.
FIGURE_LIST = "`kartcli figures`"
#: Every figure by name, in the order sweeps give them.
FIGURES: dict[str, Figure] = {figure.name: figure for figure in _REGISTRY}
#: The aliases by name, each with the name of its figure.
ALIASES: dict[str, tuple[str, Alias]] = {
    alias.name: (figure.name, alias) for figure in _REGISTRY for alias in figure.aliases
}


# ---- the figures of a logged lap (kartcli replay), for kartcli check -----------------------


@dataclass(frozen=True)
class LapFigure:
    """A figure of a logged lap replayed through a kart (kartcli.analysis.replay): what
    it is (its column's meaning), its SI unit, and whether the nonlinear replay gives it
    (the kart file must then give what the nonlinear model needs). A lap's time and
    distance are the log's, the same for every kart: they are no requirement's figure."""

    name: str
    nonlinear: bool = False

    @property
    def column(self) -> Column:
        """Its column of :data:`kartcli.inputs.columns.COLUMNS`: unit, scale, meaning."""
        return COLUMNS[self.name]

    @property
    def si_unit(self) -> str:
        """Its unit in rows (CSV, JSON)."""
        return self.column.si_unit

    @property
    def description(self) -> str:
        """One line: what the figure is."""
        return self.column.meaning


#: The figures of a logged lap a requirement may name (``log: FILE``, ``lap: best|N``).
LAP_FIGURES: dict[str, LapFigure] = {
    figure.name: figure
    for figure in (
        *(
            LapFigure(name)
            for name in (
                "rear_scrub_energy",
                "mean_scrub_power",
                "peak_scrub_power",
                "cornering_drag_energy",
                "peak_steer_angle",
                "beyond_linear_share",
            )
        ),
        *(
            LapFigure(name, nonlinear=True)
            for name in (
                "rear_slip_energy",
                "mean_slip_power",
                "peak_slip_power",
                "grip_limit_share",
                "inner_rear_lift_share",
            )
        ),
    )
}


# ---- the label grammar: how rows name a figure at a point ---------------------------------

#: Row names of the operating variables: ``damping_ratio@u=15``, ``intercept@R=20``,
#: ``intercept@delta=0.02``; the lateral acceleration places a point along a line that a
#: differential bends (``understeer_gradient@u=15@ay=4``). A value is SI when bare, or in
#: the unit it was given in (``understeer_gradient@u=60km/h``), which reads back the same.
SUFFIXES = {"speed": "u", "radius": "R", "steer_angle": "delta", "lateral_acceleration": "ay"}
#: Significant digits of an operating value in a row name.
DIGITS = 6
#: The units the operating values of a row name are given in, by variable (``speed``:
#: ``km/h``), as written; a variable without one is named in SI.
Units: TypeAlias = Mapping[str, str]


def label(name: str, point: Mapping[str, float], units: Units | None = None) -> str:
    """``damping_ratio@u=15``: the row name of a figure at an operating point (SI), the
    variables in the order of :data:`SUFFIXES` (``@u=15@ay=4``), each to :data:`DIGITS`
    significant digits in its unit of ``units`` (``@u=60km/h``), else in SI."""
    units = units or {}
    return name + "".join(at_text(k, point[k], units.get(k, "")) for k in SUFFIXES if k in point)


def at_text(variable: str, value: float, unit: str = "") -> str:
    """``@u=15``, ``@u=60km/h``: an operating variable's part of a row name, its SI
    ``value`` shown in ``unit`` (:func:`spelled`)."""
    spelling, to_si = spelled(variable, unit)
    shown = in_unit(value, to_si)
    return f"@{SUFFIXES[variable]}={shown:.{DIGITS}g}{spelling}"


def spelled(variable: str, unit: str) -> tuple[str, Factor]:
    """How a row name spells ``unit`` (any accepted spelling: ``kph``, ``km/h``) of an
    operating variable, with its factor to SI: the unit's own spelling (``km/h``), and
    nothing for the SI unit, an empty one or one that is no unit of the variable, whose
    values are bare numbers, SI."""
    dimension = OPERATING_DIMENSIONS[variable]
    to_si = factor(unit, dimension) if unit else None
    own = [u for u, f in FACTORS[dimension].items() if to_si is not None and f == to_si]
    if not own or own[0] == DIMENSIONS[dimension].si_unit:
        return "", (1, 1)
    return own[0], FACTORS[dimension][own[0]]


def named(name: str, manoeuvre: Manoeuvre) -> tuple[str, Manoeuvre]:
    """The registry name and manoeuvre of a row name without its point: an alias
    (``understeer_gradient_ordinary``), a figure that depends on the manoeuvre named with
    one (``understeer_gradient_constant_steer``), or else ``name`` under ``manoeuvre``."""
    if name in ALIASES:
        figure, alias = ALIASES[name]
        return figure, alias.manoeuvre
    for m in Manoeuvre:
        stem = name.removesuffix("_" + _suffix(m))
        if stem != name and stem in FIGURES and FIGURES[stem].depends_on_manoeuvre:
            return stem, m
    return name, manoeuvre


def row_name(
    name: str, manoeuvre: Manoeuvre, point: Mapping[str, float], units: Units | None = None
) -> str:
    """The row name of a figure or alias (``understeer_gradient_ordinary``) under
    ``manoeuvre``, at the variables of ``point`` (SI) it needs, in their ``units``:
    ``damping_ratio@u=15``, ``damping_ratio@u=54km/h``, ``critical_speed``."""
    figure_name, manoeuvre = named(name, manoeuvre)
    figure = FIGURES[figure_name]
    needed = figure.needs(manoeuvre)
    return figure.label(manoeuvre, {k: v for k, v in point.items() if k in needed}, units)


def column_of(row_name: str) -> str:
    """The :data:`kartcli.inputs.columns.COLUMNS` entry of a row name: ``understeer_gradient``
    for ``understeer_gradient_constant_steer@u=15``, and for K0."""
    return named(row_name.split("@")[0].strip(), Manoeuvre.CONSTANT_SPEED)[0]


def _suffix(manoeuvre: Manoeuvre) -> str:
    return manoeuvre.value.replace("-", "_")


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
