"""Where the linear model stops being trustworthy, and the warnings that say so.

The model assumes small slip and steer angles and lateral acceleration well
below the grip limit (docs/model.md, "Scope and limits of validity"). These
limits are kartcli's call, not the paper's: results beyond them are still
computed, with a warning. The warnings are words for people (km/h and degrees
beside SI), so they live here, outside the numeric core, which gives only the
numbers they are made from.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from kartcli.dynamics.parameters import ArrayLike, Kart
from kartcli.dynamics.stability import steady_state_exists
from kartcli.inputs.units import KMH, STANDARD_GRAVITY

if TYPE_CHECKING:
    import numpy.typing as npt

#: Largest slip angle (|α1|, |α2|, and their difference α1 − α2) taken as small, rad (5°).
MAX_SLIP_ANGLE = math.radians(5.0)
#: Largest steer angle taken as small, rad (10°): tan δ ≈ δ to 1 %.
MAX_STEER_ANGLE = math.radians(10.0)
#: Largest lateral acceleration taken as linear, m/s² (0.6 g).
MAX_LATERAL_ACCELERATION = 0.6 * STANDARD_GRAVITY


def small_angle_warnings(
    steer_angle: float = 0.0,
    slip_angle_difference: float = 0.0,
    lateral_acceleration: float = 0.0,
    *,
    slip_angle: float = 0.0,
) -> list[str]:
    """Messages for the largest |δ|, |α1 − α2| (rad), a_y (m/s²) and |α1| or |α2| (rad) of
    a result, when beyond the limits of the linear model."""
    warnings = []
    if abs(steer_angle) > MAX_STEER_ANGLE:
        warnings.append(
            f"a steer angle of {math.degrees(abs(steer_angle)):.3g} deg is beyond the "
            f"small-angle range of the linear model (|δ| ≤ {math.degrees(MAX_STEER_ANGLE):.0f} deg)"
        )
    if abs(slip_angle_difference) > MAX_SLIP_ANGLE:
        warnings.append(
            f"α1 − α2 reaches {math.degrees(abs(slip_angle_difference)):.3g} deg, beyond the "
            "small-slip range of the linear model "
            f"(|α1 − α2| ≤ {math.degrees(MAX_SLIP_ANGLE):.0f} deg)"
        )
    if abs(slip_angle) > MAX_SLIP_ANGLE:
        warnings.append(
            f"a slip angle reaches {math.degrees(abs(slip_angle)):.3g} deg, beyond the "
            "small-slip range of the linear model "
            f"(|α1|, |α2| ≤ {math.degrees(MAX_SLIP_ANGLE):.0f} deg)"
        )
    if lateral_acceleration > MAX_LATERAL_ACCELERATION:
        warnings.append(
            f"lateral acceleration up to {lateral_acceleration / STANDARD_GRAVITY:.2g} g is "
            "beyond the linear range of the model "
            f"(≤ {MAX_LATERAL_ACCELERATION / STANDARD_GRAVITY:.1f} g)"
        )
    return warnings


class _PointsBeyond(abc.ABC):
    """Points at or above each vehicle's critical speed, counted for one warning per vehicle.

    A subclass says where a point is held (:meth:`held`) and what the warning says
    (:attr:`TEMPLATE`, formatted with ``where``, ``count``, ``total``, ``lowest`` (the
    slowest such speed in words) and ``said``, the text it was made with).
    """

    TEMPLATE: ClassVar[str]

    def __init__(self, said: str) -> None:
        self.said = said
        self._counts: dict[str, tuple[int, int, float]] = {}

    @abc.abstractmethod
    def held(self, kart: Kart, speed: npt.NDArray[np.float64], radius: ArrayLike | None) -> Any:
        """Where ``kart`` holds the point at ``speed`` (m/s), of radius ``radius`` (m)."""

    def add(
        self, where: str, kart: Kart, speed: ArrayLike, *, radius: ArrayLike | None = None
    ) -> None:
        """Count the points of ``speed`` (m/s, broadcast with ``kart``) for vehicle ``where``.

        ``radius`` (m), where known, counts a clutch differential's slipping turns
        against the ordinary vehicle's critical speed (docs/model.md, "Differentials").
        """
        u = np.asarray(speed, dtype=float)
        held = np.asarray(self.held(kart, u, radius))
        shape = np.broadcast(u, held).shape
        beyond = ~np.broadcast_to(held, shape)
        count, total, lowest = self._counts.get(where, (0, 0, math.inf))
        if beyond.any():
            lowest = min(lowest, float(np.broadcast_to(u, shape)[beyond].min()))
        self._counts[where] = (count + int(beyond.sum()), total + beyond.size, lowest)

    def warnings(self) -> list[str]:
        """One line per vehicle with points at or above its critical speed."""
        return [
            self.TEMPLATE.format(
                where=where,
                count=count,
                total=total,
                lowest=f"{lowest:.4g} m/s, {lowest * KMH:.4g} km/h",
                said=self.said,
            )
            for where, (count, total, lowest) in self._counts.items()
            if count
        ]


def values_of(figures: Iterable[str]) -> str:
    """``values of a, b``: figures named so that a warning's verb agrees with one or many."""
    return "values of " + ", ".join(figures)


class UnreachableTurns(_PointsBeyond):
    """Steady turns at or above each vehicle's critical speed.

    Above the critical speed straight running is unstable, so a steady turn
    there exists on paper but can never be reached or held (docs/model.md,
    "What the output means"). The text made with names what the rows report
    of it (``understeer gradients``).
    """

    TEMPLATE = (
        "{where}: points at or above the critical speed: {count:,} of {total:,} (from "
        "{lowest}); no steady turn can be held there, so the {said} there describe turns "
        "that cannot be reached"
    )

    def held(self, kart: Kart, speed: npt.NDArray[np.float64], radius: ArrayLike | None) -> Any:
        """Below the critical speed: :func:`~kartcli.dynamics.stability.steady_state_exists`."""
        return steady_state_exists(kart, speed, radius)


class NoSteadyState(_PointsBeyond):
    """Points at or above each vehicle's critical speed, where a transient result is missing.

    The step-steer and frequency-response metrics are measured against the
    steady state the response settles to; at or above the critical speed there
    is none (docs/model.md, "Transient response"). The text made with says what
    that does to the output.
    """

    TEMPLATE = (
        "{where}: no steady state at or above the critical speed ({count:,} of {total:,} "
        "points, from {lowest}): {said}"
    )

    def held(self, kart: Kart, speed: npt.NDArray[np.float64], radius: ArrayLike | None) -> Any:
        """Where the transient core finds a steady state
        (:func:`~kartcli.dynamics.transient.has_steady_state`); ``radius`` plays no part."""
        from kartcli.dynamics.transient import has_steady_state

        return has_steady_state(kart, speed)
