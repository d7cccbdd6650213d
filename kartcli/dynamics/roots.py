"""Roots and minima of scalar functions, many at once, each inside its own bracket.

The one root finder and the one minimiser of kartcli. The model uses them where a
differential leaves no closed form (docs/model.md, "Differentials": the critical
and characteristic speeds with a viscous coupling, the speed of a steady turn
given by its radius and steer angle), the transient metrics for the first 90 %
crossing of a response, and ``kartcli target`` for the roots of a figure minus
its target. Every element is iterated together, so an array of a million karts
costs a few dozen array operations, not a million Python loops.

- :func:`bracketed_root`: a safeguarded Newton iteration (rtsafe): Newton steps
  while they stay inside the shrinking bracket and shrink fast enough, bisection
  otherwise.
- :func:`boundary`: the edge of the set where a predicate holds, by bisection to
  two adjacent doubles: a sign change of a function without a slope, or the end
  of a stretch where a function is exactly zero.
- :func:`bracketed_minimum`: golden-section search for a minimum.

None of them returns a number that is not what it says: an element without a
bracket is NaN (or, when asked for, the end of it where ``|f|`` is smaller), and
an element that has not converged after :data:`MAX_ITERATIONS` raises
:class:`ArithmeticError` rather than passing an unconverged value on.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Literal, NamedTuple

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

#: A function and its derivative at x, elementwise.
WithSlope = Callable[
    ["npt.NDArray[np.float64]"], tuple["npt.NDArray[np.float64]", "npt.NDArray[np.float64]"]
]
#: A function at x, elementwise.
Function = Callable[["npt.NDArray[np.float64]"], "npt.NDArray[np.float64]"]

#: Iterations after which an element that has not converged is an error. Bisection
#: alone takes at most 2,100 halvings from the widest bracket to two adjacent doubles
#: (2^1024 / 2^-1074); Newton steps are taken only while each at least halves the step
#: before the last, so at most as many again lie between bisections in practice.
MAX_ITERATIONS = 4400

_EPS = float(np.finfo(float).eps)
#: ``(√5 − 1)/2``: the fraction of the bracket golden-section search keeps at each step.
_GOLDEN = (math.sqrt(5) - 1) / 2


def bracketed_root(
    f: WithSlope,
    low: npt.ArrayLike,
    high: npt.ArrayLike,
    *,
    tolerance: float = 0.0,
    unbracketed: Literal["nan", "nearer end"] = "nan",
    subset: Callable[[npt.NDArray[np.intp]], WithSlope] | None = None,
) -> npt.NDArray[np.float64]:
    """The root of ``f`` between ``low`` and ``high``, elementwise.

    Newton steps ``x − f/f′`` are taken while they land inside the
    bracket, which shrinks on every evaluation, and are at most half the step
    before the last (rtsafe, so that a slow or cycling Newton iteration gives
    way); otherwise the bracket is bisected. A NaN slope (a function without
    one) means bisection alone. A NaN value of ``f`` inside the bracket (a pole,
    or where the function does not exist) counts as the sign of ``f(high)``.

    An element stops when ``f`` is exactly zero, when its step is within
    ``tolerance + 2 ε |x|`` (``ε`` the machine epsilon), or when its bracket is
    narrower than ``tolerance + 2 ε max(|low|, |high|)``; with the default
    ``tolerance = 0`` that is the last two bits of x (a simple root then comes
    out within 2 ulp: the Newton step that small has converged quadratically).

    Parameters
    ----------
    f : callable
        ``f(x) -> (f(x), f′(x))`` on float arrays of the shape of the bracket.
    low, high : array_like
        The bracket, with ``f(low)`` and ``f(high)`` of opposite signs (or zero).
        Either may be the larger; where they are equal, the root is that value.
    tolerance : float, optional
        An absolute tolerance on x, in the unit of x (0: to the last bits).
    unbracketed : {"nan", "nearer end"}, optional
        What an element whose ends give ``f`` the same sign (not zero) is:
        NaN, or, for a bracket from the equation's own limits where the root
        lies at an end up to rounding, the end where ``|f|`` is smaller.
    subset : callable, optional
        ``subset(index)``: ``f`` for only the elements at the flat positions
        ``index`` of the bracket, taking and giving 1-D arrays. With it, elements
        that have converged leave the work (whenever half of them have), so that
        a few slow elements do not cost a whole array's evaluation each step;
        the roots are the same.

    Returns
    -------
    ndarray
        The roots, the broadcast shape of ``low`` and ``high``; NaN where an end
        is not finite or ``f`` is NaN at an end, and where the ends do not
        bracket a root (unless ``unbracketed="nearer end"``).

    Raises
    ------
    ArithmeticError
        If an element has not converged after :data:`MAX_ITERATIONS` steps.
    """
    lo, hi = (np.array(x, dtype=float) for x in np.broadcast_arrays(low, high))
    shape = lo.shape
    wanted = np.isfinite(lo) & np.isfinite(hi)
    lo, hi = np.where(wanted, np.minimum(lo, hi), 0.0), np.where(wanted, np.maximum(lo, hi), 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        f_lo, f_hi = f(lo)[0], f(hi)[0]
    # f may broadcast a scalar bracket over its own parameters' shape
    lo, hi, f_lo, f_hi, wanted = (
        np.array(np.broadcast_to(v, np.broadcast_shapes(lo.shape, np.shape(f_lo), np.shape(f_hi))))
        for v in (lo, hi, f_lo, f_hi, wanted)
    )
    shape = lo.shape
    wanted &= ~np.isnan(f_lo) & ~np.isnan(f_hi)
    sign_lo = np.sign(f_lo)
    unbracketed_here = (sign_lo == np.sign(f_hi)) & (f_lo != 0)
    if unbracketed == "nearer end":
        end = np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)
    else:
        end = np.full_like(lo, np.nan)
    x = np.where(
        f_lo == 0,
        lo,
        np.where(f_hi == 0, hi, np.where(unbracketed_here, end, 0.5 * (lo + hi))),
    )
    x = np.where(lo == hi, lo, x)
    done = ~wanted | (f_lo == 0) | (f_hi == 0) | unbracketed_here | (lo == hi)
    root = x.ravel()
    # The elements still iterating, by flat position: all of them unless ``subset`` lets
    # the converged ones leave (f is then called on those that remain, 1-D).
    if subset is None:
        index = np.arange(root.size)
    else:
        index = np.flatnonzero(~done)
        done = done.ravel()[index]
    work = f if subset is None else subset(index)
    lo, hi, x, sign_lo = (v.ravel()[index] for v in (lo, hi, x, sign_lo))
    done = done.ravel()
    step = hi - lo
    step_before = step
    for _ in range(MAX_ITERATIONS):
        if done.all():
            root[index] = x
            return np.where(wanted, root.reshape(shape), np.nan)
        if subset is not None and 2 * np.count_nonzero(~done) <= done.size:
            root[index[done]] = x[done]
            keep = ~done
            index, lo, hi, x, sign_lo = index[keep], lo[keep], hi[keep], x[keep], sign_lo[keep]
            step, step_before, done = step[keep], step_before[keep], done[keep]
            work = subset(index)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if subset is None:
                fx, slope = (np.ravel(v) for v in work(x.reshape(shape)))
            else:
                fx, slope = work(x)
            on_low_side = np.sign(fx) == sign_lo
            lo = np.where(done | ~on_low_side, lo, x)
            hi = np.where(done | on_low_side, hi, x)
            newton = x - fx / slope
            # a step onto an end of the bracket (to x itself, say) is taken only to finish
            finishing = np.abs(newton - x) < tolerance
            use_newton = (
                np.isfinite(newton)
                & (((newton > lo) & (newton < hi)) | finishing)
                & (np.abs(2 * fx) <= np.abs(step_before * slope))
            )
        following = np.where(use_newton, newton, 0.5 * (lo + hi))
        step_before, step = step, np.abs(following - x)
        converged = (
            (fx == 0)
            | (step <= tolerance + 2 * _EPS * np.abs(x))
            | (hi - lo <= tolerance + 2 * _EPS * np.maximum(np.abs(lo), np.abs(hi)))
        )
        x = np.where(done | (fx == 0), x, following)
        done |= converged
    if done.all():
        root[index] = x
        return np.where(wanted, root.reshape(shape), np.nan)
    raise ArithmeticError(f"root finding did not converge at {np.count_nonzero(~done)} points")


class Edge(NamedTuple):
    """Two adjacent doubles (or equal ones) either side of the edge of a set."""

    inside: npt.NDArray[np.float64]  #: where the predicate holds
    outside: npt.NDArray[np.float64]  #: where it does not


def boundary(
    holds: Callable[[npt.NDArray[np.float64]], npt.NDArray[np.bool_]],
    inside: npt.ArrayLike,
    outside: npt.ArrayLike,
) -> Edge:
    """The edge between where ``holds(x)`` and where not, from ``inside`` towards ``outside``.

    Bisection, elementwise, until the two ends are adjacent doubles: the one where
    ``holds`` is true and the one where it is false are both returned, so that the
    answer is exact about which side each lies on (the edge of a stretch where a
    function is exactly zero; the sign change of a function without a slope, with
    ``holds`` its sign at ``inside``). ``holds(inside)`` is taken to be true and
    ``holds(outside)`` false; where the set has several edges between them, one of
    them is found. NaN in either end gives NaN.

    Raises
    ------
    ArithmeticError
        If an element has not converged after :data:`MAX_ITERATIONS` halvings.
    """
    a, b = (np.array(x, dtype=float) for x in np.broadcast_arrays(inside, outside))
    for _ in range(MAX_ITERATIONS):
        middle = 0.5 * (a + b)
        active = (middle != a) & (middle != b)
        if not active.any():
            return Edge(a, b)
        inner = holds(middle)
        a = np.where(active & inner, middle, a)
        b = np.where(active & ~inner, middle, b)
    raise ArithmeticError("bisection did not converge")


class Minimum(NamedTuple):
    """Where a minimum lies and the function's value there."""

    x: npt.NDArray[np.float64]
    value: npt.NDArray[np.float64]


def bracketed_minimum(
    f: Function, low: npt.ArrayLike, high: npt.ArrayLike, *, tolerance: float = 0.0
) -> Minimum:
    """A local minimum of ``f`` between ``low`` and ``high``, elementwise: golden-section search.

    Two inner points divide the bracket in the golden ratio; the one with the
    larger ``f`` (or a NaN ``f``) becomes an end, the other is kept and one new
    point is evaluated per step, for all elements in one call of ``f`` (two calls
    for the first two points). An
    element stops when its four points are no longer distinct doubles or its
    bracket is narrower than ``tolerance`` (absolute, in the unit of x), and the
    middle of the bracket is returned with ``f`` there.

    Where ``f`` is unimodal on the bracket the minimum found is its minimum
    there; otherwise it is one local minimum (or an end). Near a smooth minimum
    ``f`` is flat to rounding over about ``√ε |x|``, which bounds how well x is
    known, not how small ``f(x)`` is.

    Parameters
    ----------
    f : callable
        ``f(x)`` on float arrays of the shape of the bracket.
    low, high : array_like
        The bracket, ``low ≤ high``.
    tolerance : float, optional
        An absolute tolerance on x (0: to the last bits).

    Returns
    -------
    Minimum
        ``x`` and ``f(x)``, the broadcast shape of ``low`` and ``high``; ``f(x)``
        is NaN where ``f`` is (a bracket where it does not exist).

    Raises
    ------
    ArithmeticError
        If an element has not converged after :data:`MAX_ITERATIONS` steps.
    """
    a, b = (np.array(x, dtype=float) for x in np.broadcast_arrays(low, high))
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc, fd = np.asarray(f(c), dtype=float), np.asarray(f(d), dtype=float)
    for _ in range(MAX_ITERATIONS):
        active = (a < c) & (c < d) & (d < b) & ~(b - a <= tolerance)
        if not active.any():
            middle = 0.5 * (a + b)
            return Minimum(middle, np.asarray(f(middle), dtype=float))
        # the minimum lies in [a, d] unless f(d) is the smaller
        left = (fc <= fd) | np.isnan(fd)
        shrink_b, shrink_a = active & left, active & ~left
        b = np.where(shrink_b, d, b)
        a = np.where(shrink_a, c, a)
        new = np.where(left, b - _GOLDEN * (b - a), a + _GOLDEN * (b - a))
        f_new = np.asarray(f(new), dtype=float)
        c, d, fc, fd = (
            np.where(shrink_b, new, np.where(shrink_a, d, c)),
            np.where(shrink_b, c, np.where(shrink_a, new, d)),
            np.where(shrink_b, f_new, np.where(shrink_a, fd, fc)),
            np.where(shrink_b, fc, np.where(shrink_a, f_new, fd)),
        )
    raise ArithmeticError("golden-section search did not converge")
