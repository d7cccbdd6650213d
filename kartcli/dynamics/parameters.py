"""Kart parameters in SI units, as the symbols of docs/model.md ("Symbols and units").

Every field may be a Python float or a numpy array; arrays broadcast against
each other and against speeds, radii and steer angles, so one :class:`Kart`
can stand for a whole grid of setups.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import TYPE_CHECKING, Any, NamedTuple, Required, TypeAlias, TypedDict, Unpack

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
            Naming the parameter (by its config key) and the first rule it breaks.
        """
        _raise_first(self.violations())
        return self

    def violations(self) -> list[Violation]:
        """Every rule of the model's parameters, with where the kart's values break it.

        For a kart of arrays, ``where`` marks the elements that break the rule
        (all False for a rule kept everywhere); :meth:`validate` raises the first
        rule broken anywhere, in this order.
        """
        needed = _NEEDED.get(self.differential, ())
        found = [
            Violation(
                KEY_OF_SYMBOL[symbol],
                "must be a finite number",
                ~np.isfinite(_values(self, symbol)),
            )
            for symbol in MODEL_SYMBOLS
        ]
        for symbol in needed:
            value = _values(self, symbol)
            rule = "must be a finite number"
            if np.all(np.isnan(value)):
                rule = f"is needed for differential: {self.differential.value}"
            found.append(Violation(KEY_OF_SYMBOL[symbol], rule, ~np.isfinite(value)))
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
        The parameter's config-file key, e.g. ``"mass"``.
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
    return Violation(KEY_OF_SYMBOL[symbol], rule, ~np.asarray(condition))


def _raise_first(violations: list[Violation]) -> None:
    for violation in violations:
        if np.any(violation.where):
            raise ParameterError(violation.key, violation.rule)


#: The differentials' own symbols that each needs.
_NEEDED = {Differential.VISCOUS: ("R0", "c"), Differential.CLUTCH: ("R0", "Tp")}

#: Config-file key for each symbol, so that errors speak the user's language.
KEY_OF_SYMBOL = {
    "m": "mass",
    "J": "yaw_inertia",
    "a": "cg_to_front_axle",
    "b": "cg_to_rear_axle",
    "l": "wheelbase",
    "t2": "rear_track",
    "C1": "front_cornering_stiffness",
    "C2": "rear_cornering_stiffness",
    "Cx2": "rear_slip_stiffness",
    "differential": "differential",
    "R0": "rolling_radius",
    "c": "differential_viscous_coefficient",
    "Tp": "differential_preload",
    "steering_ratio": "steering_ratio",
}

#: The ways of placing G along the wheelbase; a kart is given exactly one.
CG_PLACEMENTS = ("cg_to_front_axle", "cg_to_rear_axle", "rear_weight_fraction")


class KartKeys(TypedDict, total=False):
    """The parameters of a kart named as in a kart file, SI (floats or arrays).

    ``mass`` (kg), ``yaw_inertia`` (kg m²), ``wheelbase``, ``rear_track`` (m),
    ``front_cornering_stiffness`` and ``rear_cornering_stiffness`` (whole axles,
    N/rad) and ``rear_slip_stiffness`` (N) are required. Exactly one of
    ``cg_to_front_axle``, ``cg_to_rear_axle`` (m) and ``rear_weight_fraction``
    places G; the static rear weight fraction is ``a / l`` because the rear
    axle carries ``m g a / l``. ``differential`` (``locked`` unless given)
    needs ``rolling_radius`` (m) and ``differential_viscous_coefficient``
    (N m s/rad) when ``viscous``, ``rolling_radius`` and ``differential_preload``
    (N m) when ``clutch``; the others ignore them. ``steering_ratio`` is the
    steering-wheel angle per road-wheel angle (no unit).
    """

    mass: Required[ArrayLike]
    yaw_inertia: Required[ArrayLike]
    wheelbase: Required[ArrayLike]
    rear_track: Required[ArrayLike]
    front_cornering_stiffness: Required[ArrayLike]
    rear_cornering_stiffness: Required[ArrayLike]
    rear_slip_stiffness: Required[ArrayLike]
    cg_to_front_axle: ArrayLike | None
    cg_to_rear_axle: ArrayLike | None
    rear_weight_fraction: ArrayLike | None
    # typed as object so that a mapping of numbers (`**values`) type-checks as keywords
    differential: object
    rolling_radius: ArrayLike | None
    differential_viscous_coefficient: ArrayLike | None
    differential_preload: ArrayLike | None
    steering_ratio: ArrayLike | None


def kart_from_keys(**keys: Unpack[KartKeys]) -> Kart:
    """Build and validate a :class:`Kart` from the parameters of :class:`KartKeys`.

    Raises
    ------
    ParameterError
        When G is placed more or less than once, a value is out of range, the
        differential is unknown or a value it needs is missing.
    """
    kart, violations = assemble(**keys)
    _raise_first(violations)
    return kart


def assemble(**keys: Unpack[KartKeys]) -> tuple[Kart, list[Violation]]:
    """The :class:`Kart` of the parameters of :class:`KartKeys`, unchecked, and its rules.

    What :func:`kart_from_keys` checks, element by element: a kart of arrays
    whose elements break a rule comes back whole, with ``where`` marking them
    in the violations (in the order :func:`kart_from_keys` reports them), so
    that a sampler can replace those elements and keep the rest.

    Raises
    ------
    ParameterError
        When G is placed more or less than once, or the differential is
        unknown: no element could be built.
    """
    differential = keys.get("differential", Differential.LOCKED)
    try:
        kind = Differential.parse(differential if isinstance(differential, str) else "")
    except ValueError:
        spellings = ", ".join(d.value for d in Differential)
        raise ParameterError("differential", f"must be one of {spellings}") from None
    given = {key: value for key in CG_PLACEMENTS if (value := keys.get(key)) is not None}
    if len(given) != 1:
        raise ParameterError(
            "cg_to_front_axle", f"G must be placed by exactly one of {', '.join(CG_PLACEMENTS)}"
        )
    ((key, value),) = given.items()
    l = np.asarray(keys["wheelbase"], dtype=float)  # noqa: E741
    found = [
        Violation(
            "wheelbase", "must be a finite number greater than zero", ~(np.isfinite(l) & (l > 0))
        )
    ]
    # elements that break a rule (an infinite wheelbase) may give NaN here; they are marked
    with np.errstate(invalid="ignore", over="ignore"):
        if key == "rear_weight_fraction":
            fraction = np.asarray(value, dtype=float)
            found.append(
                Violation(
                    key,
                    "must lie strictly between 0 and 1 (0 % and 100 %)",
                    ~((fraction > 0) & (fraction < 1)),
                )
            )
            a = fraction * l
            b = l - a
        elif key == "cg_to_front_axle":
            a = np.asarray(value, dtype=float)
            b = l - a
        else:
            b = np.asarray(value, dtype=float)
            a = l - b
    found.append(
        Violation(
            key, "puts G outside the wheelbase (need 0 < a < wheelbase)", ~((a > 0) & (b > 0))
        )
    )
    kart = Kart(
        m=_float(keys["mass"]),
        J=_float(keys["yaw_inertia"]),
        a=_float(a),
        b=_float(b),
        t2=_float(keys["rear_track"]),
        C1=_float(keys["front_cornering_stiffness"]),
        C2=_float(keys["rear_cornering_stiffness"]),
        Cx2=_float(keys["rear_slip_stiffness"]),
        differential=kind,
        R0=_optional(keys.get("rolling_radius")),
        c=_optional(keys.get("differential_viscous_coefficient")),
        Tp=_optional(keys.get("differential_preload")),
        steering_ratio=_optional(keys.get("steering_ratio")),
    )
    return kart, found + kart.violations()


def _float(value: ArrayLike) -> ArrayLike:
    array = np.asarray(value, dtype=float)
    return float(array) if array.ndim == 0 else array


def _optional(value: ArrayLike | None) -> ArrayLike:
    """An optional parameter as a float or array; NaN when not given."""
    return math.nan if value is None else _float(value)


def oversteer_moment(kart: Kart) -> ArrayLike:
    """``a C1 − b C2``, N: positive for a vehicle whose ordinary counterpart oversteers."""
    return kart.a * kart.C1 - kart.b * kart.C2
