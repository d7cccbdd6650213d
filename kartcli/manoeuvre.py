"""The steady-state manoeuvres of ISO 4138, named as on the command line.

Kept apart from the numeric core so that the CLI can offer the choices
without importing numpy.
"""

from enum import StrEnum


class Manoeuvre(StrEnum):
    """The quantity held constant while lateral acceleration grows."""

    CONSTANT_SPEED = "constant-speed"
    CONSTANT_RADIUS = "constant-radius"
    CONSTANT_STEER = "constant-steer"

    @property
    def held(self) -> str:
        """The name of the held quantity: ``speed``, ``radius`` or ``steer_angle``."""
        return {"constant-speed": "speed", "constant-radius": "radius"}.get(
            self.value, "steer_angle"
        )


#: The operating variables a manoeuvre holds, with their dimensions (kartcli.units).
OPERATING_DIMENSIONS = {"speed": "speed", "radius": "length", "steer_angle": "angle"}
