"""Where the linear model stops being trustworthy.

The model assumes small slip and steer angles and lateral acceleration well
below the grip limit (MODEL.md, "Scope"). These limits are kartcli's call,
not the paper's: results beyond them are still computed, with a warning.
"""

import math

from kartcli.units import STANDARD_GRAVITY

#: Largest slip-angle difference α1 − α2 taken as small, rad (5°).
MAX_SLIP_ANGLE = math.radians(5.0)
#: Largest steer angle taken as small, rad (10°): tan δ ≈ δ to 1 %.
MAX_STEER_ANGLE = math.radians(10.0)
#: Largest lateral acceleration taken as linear, m/s² (0.6 g).
MAX_LATERAL_ACCELERATION = 0.6 * STANDARD_GRAVITY


def small_angle_warnings(
    steer_angle: float = 0.0, slip_angle_difference: float = 0.0, lateral_acceleration: float = 0.0
) -> list[str]:
    """Messages for the largest |δ|, |α1 − α2| (rad) and a_y (m/s²) of a result, when beyond
    the limits of the linear model."""
    warnings = []
    if abs(steer_angle) > MAX_STEER_ANGLE:
        warnings.append(
            f"a steer angle of {math.degrees(abs(steer_angle)):.3g} deg is beyond the "
            f"small-angle range of the linear model (|δ| ≤ {math.degrees(MAX_STEER_ANGLE):.0f} deg)"
        )
    if abs(slip_angle_difference) > MAX_SLIP_ANGLE:
        warnings.append(
            f"α1 − α2 reaches {math.degrees(abs(slip_angle_difference)):.3g} deg, beyond the "
            f"small-slip range of the linear model (|α| ≤ {math.degrees(MAX_SLIP_ANGLE):.0f} deg)"
        )
    if lateral_acceleration > MAX_LATERAL_ACCELERATION:
        warnings.append(
            f"lateral acceleration up to {lateral_acceleration / STANDARD_GRAVITY:.2g} g is "
            "beyond the linear range of the model "
            f"(≤ {MAX_LATERAL_ACCELERATION / STANDARD_GRAVITY:.1f} g)"
        )
    return warnings
