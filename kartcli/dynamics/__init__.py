"""The numeric core: the linear single-track model with a locked (or limited-slip) rear axle.

Pure numpy, SI units, every function vectorised over broadcastable arrays.
The equations are those of docs/model.md (after SAE 2002-01-2179).
"""

from kartcli.dynamics.differential import (
    coupling_speed,
    effective_slip_stiffness,
    linearised,
    lock_radius,
    locking_factor,
)
from kartcli.dynamics.errors import OperatingPointError, ParameterError
from kartcli.dynamics.parameters import (
    MODEL_SYMBOLS,
    NEEDED,
    ArrayLike,
    Differential,
    Kart,
    Violation,
    oversteer_moment,
    understeer_gradient_ordinary,
)
from kartcli.dynamics.stability import (
    Modes,
    critical_speed,
    determinant,
    input_matrix,
    modes,
    state_matrix,
    steady_state_exists,
    trace,
)
from kartcli.dynamics.steady_state import (
    SteadyTurn,
    characteristic_speed,
    handling_line_intercept,
    lateral_acceleration_gain,
    locked_axle_coefficient,
    neutral_steer_speed,
    sideslip_gradient,
    steady_turn,
    steering_wheel_angle_gradient,
    understeer_gradient,
    yaw_rate_gain,
)
from kartcli.dynamics.turn import LineSlopes, Turn, line_slopes, turn
from kartcli.manoeuvre import Manoeuvre

__all__ = [
    "MODEL_SYMBOLS",
    "NEEDED",
    "ArrayLike",
    "Differential",
    "Kart",
    "LineSlopes",
    "Manoeuvre",
    "Modes",
    "OperatingPointError",
    "ParameterError",
    "SteadyTurn",
    "Turn",
    "Violation",
    "characteristic_speed",
    "coupling_speed",
    "critical_speed",
    "determinant",
    "effective_slip_stiffness",
    "handling_line_intercept",
    "input_matrix",
    "lateral_acceleration_gain",
    "line_slopes",
    "linearised",
    "lock_radius",
    "locked_axle_coefficient",
    "locking_factor",
    "modes",
    "neutral_steer_speed",
    "oversteer_moment",
    "sideslip_gradient",
    "state_matrix",
    "steady_state_exists",
    "steady_turn",
    "steering_wheel_angle_gradient",
    "trace",
    "turn",
    "understeer_gradient",
    "understeer_gradient_ordinary",
    "yaw_rate_gain",
]
