"""The choices every layer names: the steady-state manoeuvres of ISO 4138, and which
vehicles are reported, named as on the command line.

Kept apart from the numeric core so that the CLI can offer the choices
without importing numpy.
"""

from __future__ import annotations

from enum import StrEnum


class Manoeuvre(StrEnum):
    """The quantity held constant while lateral acceleration grows.

    ISO 4138 calls them the constant-speed, constant-radius (steering pad) and
    constant steer-angle test methods (docs/model.md, "Steady state").
    """

    CONSTANT_SPEED = "constant-speed"
    CONSTANT_RADIUS = "constant-radius"
    CONSTANT_STEER = "constant-steer"

    @classmethod
    def parse(cls, value: Manoeuvre | str) -> Manoeuvre:
        """The manoeuvre named by ``value``: a member, or its spelling (``"constant-speed"``).

        Raises
        ------
        ValueError
            For anything else, naming the valid spellings.
        """
        if isinstance(value, cls):
            return value
        try:
            return cls(value)
        except ValueError:
            spellings = ", ".join(repr(m.value) for m in cls)
            raise ValueError(f"unknown manoeuvre {value!r}; expected one of {spellings}") from None

    @property
    def held(self) -> str:
        """The name of the held quantity: ``speed``, ``radius`` or ``steer_angle``."""
        return _HELD[self]


_HELD = {
    Manoeuvre.CONSTANT_SPEED: "speed",
    Manoeuvre.CONSTANT_RADIUS: "radius",
    Manoeuvre.CONSTANT_STEER: "steer_angle",
}

#: The operating variables, with their dimensions (kartcli.inputs.units): the three a manoeuvre
#: can hold, and the lateral acceleration that places a point along its line.
OPERATING_DIMENSIONS = {
    "speed": "speed",
    "radius": "length",
    "steer_angle": "angle",
    "lateral_acceleration": "acceleration",
}


class ModelChoice(StrEnum):
    """Which vehicles to report: the kart, its ordinary counterpart, or both."""

    kart = "kart"
    ordinary = "ordinary"
    both = "both"


class TurnModel(StrEnum):
    """The model ``turn`` solves: the paper's linear one (the kart and its ordinary
    counterpart) or the nonlinear steady state (docs/model.md, "Nonlinear steady state")."""

    linear = "linear"
    nonlinear = "nonlinear"
