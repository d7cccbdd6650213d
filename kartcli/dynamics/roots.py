"""Roots of scalar equations, many at once: a safeguarded Newton iteration on arrays.

Used where a differential leaves no closed form (docs/model.md, "Differentials"):
the critical and characteristic speeds with a viscous coupling, and the speed of a
steady turn given by its radius and steer angle. Every element is iterated
together, so an array of a million karts costs a few dozen array operations,
not a million Python loops.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

#: A function and its derivative at x, elementwise.
WithSlope = Callable[
    ["npt.NDArray[np.float64]"], tuple["npt.NDArray[np.float64]", "npt.NDArray[np.float64]"]
]

#: Iterations after which the search stops even if some element has not converged:
#: bisection alone halves the bracket each time, so 1100 covers any two doubles.
MAX_ITERATIONS = 1100

_EPS = np.finfo(float).eps


def bracketed_root(
    f: WithSlope, low: npt.ArrayLike, high: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """The root of ``f`` between ``low`` and ``high``, elementwise, to the last bits.

    Newton steps ``x − f/f′`` are taken while they stay strictly inside the
    bracket, which shrinks on every evaluation; otherwise the bracket is bisected.
    An element stops when its step is within 2 ulp of x, when its bracket is
    two adjacent doubles, or when ``f`` is exactly zero.

    Parameters
    ----------
    f : callable
        ``f(x) -> (f(x), f′(x))`` on float arrays of the shape of the bracket.
    low, high : array_like
        The bracket, ``low ≤ high``, with ``f(low)`` and ``f(high)`` of opposite
        signs (or zero). Where they have the same sign, the root lies at an end
        up to rounding (a bracket from the equation's own limits, met there),
        and the end where ``|f|`` is smaller is returned. NaN in either end
        gives NaN.

    Returns
    -------
    ndarray
        The roots, the broadcast shape of ``low`` and ``high``.
    """
    lo, hi = (np.array(x, dtype=float) for x in np.broadcast_arrays(low, high))
    wanted = np.isfinite(lo) & np.isfinite(hi)
    lo, hi = np.where(wanted, lo, 0.0), np.where(wanted, hi, 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        f_lo, f_hi = f(lo)[0], f(hi)[0]
    sign_lo = np.sign(f_lo)
    unbracketed = (sign_lo == np.sign(f_hi)) & (f_lo != 0)
    end = np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)
    x = np.where(
        f_lo == 0, lo, np.where(f_hi == 0, hi, np.where(unbracketed, end, 0.5 * (lo + hi)))
    )
    done = ~wanted | (f_lo == 0) | (f_hi == 0) | unbracketed | (lo == hi)
    x = np.where(lo == hi, lo, x)
    for _ in range(MAX_ITERATIONS):
        if done.all():
            break
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            fx, slope = f(x)
            on_low_side = np.sign(fx) == sign_lo
            lo = np.where(done | ~on_low_side, lo, x)
            hi = np.where(done | on_low_side, hi, x)
            newton = x - fx / slope
        inside = np.isfinite(newton) & (newton > lo) & (newton < hi)
        step = np.where(inside, newton, 0.5 * (lo + hi))
        converged = (
            (fx == 0)
            | (np.abs(step - x) <= 2 * _EPS * np.abs(x))
            | (hi - lo <= 2 * _EPS * np.maximum(np.abs(lo), np.abs(hi)))
        )
        x = np.where(done | (fx == 0), x, step)
        done |= converged
    return np.where(wanted, x, np.nan)
