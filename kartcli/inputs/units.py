"""Quantities with units: ``"1045 mm"``, ``"220 N/deg"``, ``"45 km/h"``, ``"61.7 %"``.

A bare number is SI (a fraction for ``fraction``). Every value is converted to
SI on the way in and never leaves the core in anything else; people's units
come back only when a table is rendered.

A unit whose factor to SI is a ratio of integers (mm, %, km/h, lb, in, g) is
converted exactly from the decimal as written and rounded once, so that
``1390 mm`` is the double nearest 1.39, the one ``1.39`` gives, and not
``1390 × 0.001 = 1.3900000000000001``. Degrees, whose factor π/180 is no
ratio, are converted as a product of doubles.
"""

from __future__ import annotations

import math
import re
from typing import NamedTuple

from kartcli.errors import printable

#: One degree, rad.
DEGREE = math.pi / 180
#: km/h in one m/s: speeds are m/s inside and km/h in tables.
KMH = 3.6
#: m/s², ISO 80000-3.
STANDARD_GRAVITY = 9.80665

#: A factor to SI: a ratio of integers (numerator, denominator), or a double.
Factor = tuple[int, int] | float


class Dimension(NamedTuple):
    """A physical dimension: its name, SI unit and units with their factors to SI.

    ``units`` are the distinct units, the SI unit first and then in the order
    in which a bare number is tried against them for a "did you mean" hint;
    ``aliases`` are other spellings people type (``kph`` for ``km/h``).
    """

    name: str
    si_unit: str
    units: dict[str, float]
    aliases: dict[str, str]


#: Factors of the units, exact where the unit is defined by a ratio of integers.
FACTORS: dict[str, dict[str, Factor]] = {
    "length": {
        "m": (1, 1),
        "mm": (1, 1000),
        "cm": (1, 100),
        "km": (1000, 1),
        "in": (254, 10_000),  # the international inch, 25.4 mm
        "ft": (3048, 10_000),
    },
    "mass": {"kg": (1, 1), "g": (1, 1000), "lb": (45_359_237, 100_000_000)},
    "inertia": {"kg m²": (1, 1)},
    "cornering stiffness": {
        "N/rad": (1, 1),
        "kN/rad": (1000, 1),
        "N/deg": 1 / DEGREE,
        "kN/deg": 1e3 / DEGREE,
    },
    "slip stiffness": {"N": (1, 1), "kN": (1000, 1)},
    "force": {"N": (1, 1), "kN": (1000, 1)},
    "area": {"m²": (1, 1), "cm²": (1, 10_000)},
    "density": {"kg/m³": (1, 1), "g/cm³": (1000, 1)},
    "fraction": {"": (1, 1), "%": (1, 100)},
    "speed": {"m/s": (1, 1), "km/h": (1000, 3600), "mph": (1_609_344, 3_600_000)},
    "angle": {"rad": (1, 1), "deg": DEGREE, "mrad": (1, 1000)},
    "acceleration": {"m/s²": (1, 1), "g": (980_665, 100_000)},
    "time": {"s": (1, 1), "ms": (1, 1000)},
    # data loggers' gyros and yaw-rate channels
    "angular velocity": {"rad/s": (1, 1), "deg/s": DEGREE, "rpm": math.pi / 30},
    "frequency": {"Hz": (1, 1), "kHz": (1000, 1)},
    # 1 lbf ft = 0.45359237 kg × 9.80665 m/s² × 0.3048 m, exactly
    "torque": {
        "N m": (1, 1),
        "kN m": (1000, 1),
        "lbf ft": (45_359_237 * 980_665 * 3048, 10**8 * 10**5 * 10**4),
    },
    # a coupling's torque per speed difference; data sheets quote it per rpm
    "viscous coefficient": {"N m s/rad": (1, 1), "N m/(rad/s)": (1, 1), "N m/rpm": 30 / math.pi},
    "ratio": {"": (1, 1)},
}

_ALIASES: dict[str, dict[str, str]] = {
    "mass": {"lbs": "lb"},
    "inertia": {"kg m^2": "kg m²", "kg m2": "kg m²"},
    "speed": {"kph": "km/h", "kmh": "km/h", "km/hr": "km/h", "mi/h": "mph"},
    "angle": {"°": "deg"},
    "acceleration": {"m/s^2": "m/s²", "m/s2": "m/s²"},
    "angular velocity": {"°/s": "deg/s", "dps": "deg/s"},
    "area": {"m^2": "m²", "m2": "m²"},
    "density": {"kg/m^3": "kg/m³", "kg/m3": "kg/m³"},
    "ratio": {":1": ""},
}

_SI_UNITS = {"fraction": "", "ratio": ""}


def as_float(factor: Factor) -> float:
    """A factor as a double."""
    return factor[0] / factor[1] if isinstance(factor, tuple) else factor


DIMENSIONS: dict[str, Dimension] = {
    name: Dimension(
        name,
        _SI_UNITS.get(name, next(iter(units))),
        {unit: as_float(factor) for unit, factor in units.items()},
        _ALIASES.get(name, {}),
    )
    for name, units in FACTORS.items()
}


class UnitError(ValueError):
    """A value could not be read as a quantity of the expected dimension."""


_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_QUANTITY = re.compile(rf"\s*(?P<number>{_NUMBER})\s*(?P<unit>.*?)\s*")
#: What a unit starts with when the number goes on past a decimal comma or a thousands
#: separator (``1,04``, ``11,000 N``, ``11 000 N``, ``11_000``, ``11'000``): no unit does.
_SEPARATED = re.compile(r"[,_'\u00a0\u202f]?\d")


def _normal(unit: str) -> str:
    """Spelling-insensitive form: no spaces, dots or carets, ``²`` as ``2``, ``°`` as
    ``deg`` (so ``N/°`` is ``N/deg``), lower case."""
    return (
        unit.replace("²", "2")
        .replace("°", "deg")
        .replace("^", "")
        .replace("·", "")
        .replace("*", "")
        .replace(" ", "")
        .lower()
    )


def _lookup(name: str) -> dict[str, Factor]:
    factors = FACTORS[name]
    found = {_normal(unit): factor for unit, factor in factors.items()}
    found.update({_normal(alias): factors[unit] for alias, unit in _ALIASES.get(name, {}).items()})
    return found


_LOOKUP: dict[str, dict[str, Factor]] = {name: _lookup(name) for name in FACTORS}


def split_quantity(text: str) -> tuple[float, str] | None:
    """``"45 km/h"`` → ``(45.0, "km/h")``; None when the text does not start with a number."""
    parts = split_number(text)
    return None if parts is None else (float(parts[0]), parts[1])


def split_number(text: str) -> tuple[str, str] | None:
    """``"45 km/h"`` → ``("45", "km/h")``: the number as written and the unit."""
    match = _QUANTITY.fullmatch(text)
    if match is None:
        return None
    return match["number"], match["unit"]


#: The hint for a number written with a decimal comma or a thousands separator.
SEPARATORS = "use a decimal point and no separators"


def separated(unit: str) -> bool:
    """Whether what :func:`split_number` took for the unit is the rest of a number written
    with a decimal comma or thousands separators (``1,04``, ``11,000 N``, ``11 000 N``)."""
    return _SEPARATED.match(unit) is not None


def factor(unit: str, dimension: str) -> Factor | None:
    """The factor to SI of ``unit`` (any accepted spelling); None when it is no unit of
    ``dimension``. The empty unit is SI's."""
    return _LOOKUP[dimension].get(_normal(unit)) if unit else (1, 1)


def convert(number: str, to_si: Factor) -> float:
    """The number written as ``number`` times ``to_si``, rounded once where ``to_si`` is a
    ratio: the decimal as written is an integer times a power of ten, and the product is
    a ratio of integers, which Python divides correctly rounded."""
    if not isinstance(to_si, tuple):
        return float(number) * to_si
    numerator, denominator = to_si
    mantissa, _, exponent = number.lower().partition("e")
    whole, _, decimals = mantissa.partition(".")
    power = int(exponent or 0) - len(decimals)
    if abs(power) > 400:  # beyond any double: the product is 0 or inf as it is
        return float(number) * numerator / denominator
    digits = int(whole + decimals)  # the pattern has a digit on one side of the point
    if power >= 0:
        numerator *= 10**power
    else:
        denominator *= 10**-power
    try:
        return digits * numerator / denominator
    except OverflowError:
        return math.copysign(math.inf, digits)


def parse_quantity(value: object, dimension: str) -> float:
    """Convert a YAML or command-line value to SI.

    Parameters
    ----------
    value : int, float or str
        A bare number (taken as SI) or a string ``"<number> <unit>"``.
    dimension : str
        A key of :data:`DIMENSIONS`, e.g. ``"length"``.

    Raises
    ------
    UnitError
        For booleans, dates and other non-numbers, unknown units, units of
        another dimension, and non-finite values.
    """
    expected = describe(dimension)
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise UnitError(f"expected {expected}, got {_kind(value)}")
    if isinstance(value, str):
        parsed = split_number(value)
        if parsed is None:
            raise UnitError(f"expected {expected}, got {printable(value)!r}")
        number, unit = parsed
        to_si = factor(unit, dimension)
        if to_si is None and separated(unit):
            raise UnitError(f"expected {expected}, got {printable(value)!r}: {SEPARATORS}")
        if to_si is None:
            raise UnitError(f"{_unit_problem(unit, dimension)}; expected {expected}")
        si = convert(number, to_si)
    else:
        si = float(value)
    if not math.isfinite(si):
        raise UnitError(f"expected {expected}, got a non-finite value {printable(str(value))!r}")
    return si


def describe(dimension: str) -> str:
    """``"a length (m, mm, cm, km, in, ft)"``: what a value of this dimension looks like."""
    d = DIMENSIONS[dimension]
    if d.name == "fraction":
        return "a fraction between 0 and 1 or a percentage such as '61.7 %'"
    if d.name == "ratio":
        return "a ratio such as 12 or '12:1'"
    units = ", ".join(d.units)
    article = "an" if d.name[0] in "aeiou" else "a"
    return f"{article} {d.name} ({units}; a bare number is {d.si_unit})"


def _unit_problem(unit: str, dimension: str) -> str:
    owners = [d.name for name, d in DIMENSIONS.items() if _normal(unit) in _LOOKUP[name]]
    if owners:
        return f"'{unit}' is a unit of {' or '.join(owners)}, not of {dimension}"
    return f"unknown unit '{printable(unit)}'"


def _kind(value: object) -> str:
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if value is None:
        return "nothing (null)"
    names: dict[type, str] = {dict: "a mapping", list: "a list", str: "text"}
    return names.get(type(value), f"a {type(value).__name__}")
