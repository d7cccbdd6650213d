"""Kart parameters in SI units, as the symbols of docs/model.md ("Symbols and units").

Every field may be a Python float or a numpy array; arrays broadcast against
each other and against speeds, radii and steer angles, so one :class:`Kart`
can stand for a whole grid of setups.

The model names its parameters by these symbols only; its rules
(:meth:`Kart.violations`) and errors name the symbol. The kart-file keys are
declared in :mod:`kartcli.inputs.keys`, whose table refers to these symbols and
translates the model's messages: a file format is not the model's business.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import TYPE_CHECKING, Any, NamedTuple, TypeAlias

import numpy as np

if TYPE_CHECKING:  # numpy.typing costs start-up time and is only for annotations
    import numpy.typing as npt

from kartcli.dynamics.errors import ParameterError

#: A scalar or an array of float64 values.
ArrayLike: TypeAlias = "float | npt.NDArray[np.float64]"


class Differential(StrEnum):
    """What joins the rear wheels (docs/model.md, "Differentials").

    ``locked``: a solid axle or spool (the kart); ``open``: an ideal open
    differential (the ordinary vehicle); ``viscous``: an open differential
    with a viscous coupling between the half-shafts; ``clutch``: a preloaded
    clutch-pack limited-slip differential.
    """

    LOCKED = "locked"
    OPEN = "open"
    VISCOUS = "viscous"
    CLUTCH = "clutch"

    @classmethod
    def parse(cls, value: Differential | str) -> Differential:
        """The differential named by ``value``.

        Raises
        ------
        ValueError
            Naming the valid spellings.
        """
        if isinstance(value, cls):
            return value
        try:
            return cls(value)
        except ValueError:
            spellings = ", ".join(d.value for d in cls)
            message = f"unknown differential {value!r}; expected one of {spellings}"
            raise ValueError(message) from None


#: The symbols of the single-track model every kart has (the hand-differentiated ones).
MODEL_SYMBOLS = ("m", "J", "a", "b", "t2", "C1", "C2", "Cx2")


@dataclass(frozen=True)
class Kart:
    """A kart (or any vehicle with a locked or limited-slip rear axle) for the linear
    single-track model.

    Parameters
    ----------
    m : float or ndarray
        Mass of kart and driver, kg.
    J : float or ndarray
        Yaw moment of inertia about the vertical axis through G, kg m².
    a, b : float or ndarray
        Distance of G from the front and from the rear axle, m.
    t2 : float or ndarray
        Rear track, m.
    C1, C2 : float or ndarray
        Cornering stiffness of the whole front and rear axle, N/rad.
    Cx2 : float or ndarray
        Longitudinal slip stiffness of the whole rear axle, N per unit slip.
        Zero makes the kart its ordinary counterpart.
    differential : Differential or str
        What joins the rear wheels; ``locked`` unless given. One per Kart: the
        numeric fields may be arrays, the differential is not.
    R0 : float or ndarray
        Rolling radius of the rear tyres, m; needed for ``viscous`` and ``clutch``.
    c : float or ndarray
        Viscous coupling coefficient, N m s/rad: the coupling carries
        ``c (ω_outer − ω_inner)`` from the faster half-shaft to the slower.
    Tp : float or ndarray
        Preload of a clutch differential, N m: the largest torque difference
        between the half-shafts it carries without slipping.
    steering_ratio : float or ndarray
        Steering-wheel angle per road-wheel angle; NaN when not known.
    """

    m: ArrayLike
    J: ArrayLike
    a: ArrayLike
    b: ArrayLike
    t2: ArrayLike
    C1: ArrayLike
    C2: ArrayLike
    Cx2: ArrayLike
    # a Differential: typed Any so that replace(kart, **numbers) type-checks; parsed below
    differential: Any = Differential.LOCKED
    R0: ArrayLike = math.nan
    c: ArrayLike = math.nan
    Tp: ArrayLike = math.nan
    steering_ratio: ArrayLike = math.nan

    def __post_init__(self) -> None:
        # a spelling ("viscous") is kept as the member, so comparisons with `is` work
        object.__setattr__(self, "differential", Differential.parse(self.differential))

    @property
    def l(self) -> ArrayLike:  # noqa: E743 - the wheelbase is l in every textbook
        """Wheelbase ``a + b``, m."""
        return self.a + self.b

    @property
    def rear_weight_fraction(self) -> ArrayLike:
        """Static share of the weight on the rear axle, ``a / l``."""
        return self.a / self.l

    def ordinary(self) -> Kart:
        """The ordinary vehicle: the same kart with an open differential (and ``Cx2 = 0``,
        so that code reading ``Cx2`` directly sees no locked axle either)."""
        return replace(
            self,
            Cx2=np.zeros_like(self.Cx2) if np.ndim(self.Cx2) else 0.0,
            differential=Differential.OPEN,
        )

    def validate(self) -> Kart:
        """Check that every value is finite and physically meaningful.

        Returns the kart itself so that construction can be chained.

        Raises
        ------
        ParameterError
            Naming the parameter (by its symbol, ``m``) and the first rule it breaks.
        """
        _raise_first(self.violations())
        return self

    def violations(self) -> list[Violation]:
        """Every rule of the model's parameters, with where the kart's values break it.

        For a kart of arrays, ``where`` marks the elements that break the rule
        (all False for a rule kept everywhere); :meth:`validate` raises the first
        rule broken anywhere, in this order.
        """
        needed = NEEDED.get(self.differential, ())
        found = [
            Violation(symbol, "must be a finite number", ~np.isfinite(_values(self, symbol)))
            for symbol in MODEL_SYMBOLS
        ]
        for symbol in needed:
            value = _values(self, symbol)
            rule = "must be a finite number"
            if np.all(np.isnan(value)):
                rule = f"is needed for differential: {self.differential.value}"
            found.append(Violation(symbol, rule, ~np.isfinite(value)))
        ratio = _values(self, "steering_ratio")
        found.append(
            _broken(
                "steering_ratio",
                np.isnan(ratio) | (np.isfinite(ratio) & (ratio > 0)),
                "must be a finite number greater than zero",
            )
        )
        for symbol in needed:
            value = _values(self, symbol)
            if symbol == "R0":
                found.append(_broken(symbol, value > 0, "must be greater than zero"))
            else:
                found.append(_broken(symbol, value >= 0, "must not be negative"))
        for symbol in ("m", "J", "C1", "C2"):
            found.append(_broken(symbol, _values(self, symbol) > 0, "must be greater than zero"))
        for symbol in ("t2", "Cx2"):
            found.append(_broken(symbol, _values(self, symbol) >= 0, "must not be negative"))
        with np.errstate(invalid="ignore", over="ignore"):  # inf − inf: marked as not > 0
            wheelbase = np.asarray(self.l)
        found.append(_broken("l", wheelbase > 0, "must be greater than zero"))
        inside = (_values(self, "a") > 0) & (_values(self, "b") > 0)
        found.append(_broken("a", inside, "puts G outside the wheelbase (need 0 < a < l)"))
        return found


class Violation(NamedTuple):
    """A rule on a parameter and where it is broken.

    Attributes
    ----------
    key : str
        The parameter: the model's symbol (``"m"``) from :meth:`Kart.violations`; the
        kart-file key (``"mass"``) once :mod:`kartcli.inputs.keys` has translated it.
    rule : str
        What the value must satisfy, e.g. ``"must be greater than zero"``.
    where : ndarray of bool
        True where the rule is broken; broadcastable with the kart's arrays.
    """

    key: str
    rule: str
    where: npt.NDArray[np.bool_]


def _values(kart: Kart, symbol: str) -> npt.NDArray[np.float64]:
    return np.asarray(getattr(kart, symbol), dtype=float)


def _broken(symbol: str, condition: npt.NDArray[np.bool_], rule: str) -> Violation:
    return Violation(symbol, rule, ~np.asarray(condition))


def _raise_first(violations: list[Violation]) -> None:
    for violation in violations:
        if np.any(violation.where):
            raise ParameterError(violation.key, violation.rule)


#: The differentials' own symbols that each needs (and is the only one to use).
NEEDED = {Differential.VISCOUS: ("R0", "c"), Differential.CLUTCH: ("R0", "Tp")}


def oversteer_moment(kart: Kart) -> ArrayLike:
    """``a C1 − b C2``, N: positive for a vehicle whose ordinary counterpart oversteers."""
    return kart.a * kart.C1 - kart.b * kart.C2


def understeer_gradient_ordinary(kart: Kart) -> ArrayLike:
    """Understeer gradient of the ordinary vehicle, ``K0 = (m/l)(b/C1 − a/C2)``, rad/(m/s²).

    Written as ``m (b C2 − a C1) / (l C1 C2)`` so that an exactly neutral
    vehicle (``a C1 = b C2``) gives exactly zero.
    """
    return -kart.m * oversteer_moment(kart) / (kart.l * kart.C1 * kart.C2)
