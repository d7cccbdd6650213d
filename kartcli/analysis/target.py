"""Inverse problems: the values of kart-file keys that give figures their target values.

One figure with one key is solved for every root in the key's range:

- in closed form where the figure, as :mod:`kartcli.dynamics.rational` writes
  it, is a ratio of polynomials in the key: ``F^k = N / Q`` becomes the
  polynomial equation ``N − T^k Q = 0`` in ``x``, the key scaled to
  ``[−1, 1]`` over the range (the quadratic formula up to degree 2, the
  eigenvalues of the companion matrix above). The form is used only after it
  has reproduced the registry figure (:data:`kartcli.analysis.figures.FIGURES`) at
  nine points of the range, so a model in which the figure is no longer that
  ratio (another differential, a new key) falls back to
- a bracketing search: the figure on :data:`SCAN` points of the range (log
  spaced over ranges of a decade or more), every sign change of ``F − T``
  refined by bisection and every local extreme of ``|F − T|`` by
  golden-section search (a root where F only touches T).

Every root is polished by Newton steps on the registry figure and kept only
if it gives the target to :data:`TOLERANCE` relative and a valid kart.

Several figures with as many keys are solved by damped Newton from the
current values and a grid of starts over the box of ranges, with central
differences of the registry figures for the Jacobian.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from kartcli import dynamics
from kartcli.analysis.figure_points import FigureAt
from kartcli.analysis.result import Result, Value, clean
from kartcli.dynamics.rational import Symbols, rational_form
from kartcli.dynamics.roots import boundary, bracketed_minimum
from kartcli.errors import PYTHON, InputError, NotComputableError, Spelling
from kartcli.inputs.columns import engineering
from kartcli.inputs.karts import (
    CG_PLACEMENTS,
    KEYS,
    SYMBOL_KEYS,
    KartConfig,
    assembled,
    check_alternatives,
    freed,
    model_values,
)
from kartcli.inputs.tyre_keys import (
    COEFFICIENT_KEYS,
    COEFFICIENT_SPECS,
    NUMERIC_SPECS,
    coefficient_rule,
)
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    import numpy.typing as npt

Array: TypeAlias = "npt.NDArray[Any]"

#: How close a root must bring the figure to its target, relative to the target.
TOLERANCE = 1e-10
#: How near T a local extreme of |F − T| must come to be polished as a root where F
#: only touches T, relative to the scale of :func:`_scale` (|T|, or the figure's size
#: for T = 0): golden-section search brings such a root to within rounding, far below.
TOUCH = 1e-6
#: Points at which the bracketing search evaluates the figure over the range.
SCAN = 4097
#: Points at which a closed form must reproduce the registry figure before it is used.
CHECKS = 9
#: Relative agreement a closed form must show at those points.
AGREEMENT = 1e-9
#: The largest scaled residual at which Newton's method for several keys stops stepping.
CONVERGED = 1e-14
#: Starts of Newton's method per axis of the box (a grid), for several keys.
STARTS_PER_AXIS = 5


@dataclass(frozen=True)
class Goal:
    """A figure and the value it should take (SI)."""

    figure: FigureAt
    target: float


@dataclass(frozen=True)
class Unknown:
    """A key to adjust, its current value and the range searched (SI)."""

    key: str
    current: float
    low: float
    high: float


@dataclass(frozen=True)
class Solution:
    """Values of the keys (SI) and the figures they give."""

    values: tuple[float, ...]
    achieved: tuple[float, ...]


@dataclass(frozen=True)
class Answer:
    """Every solution in the range, nearest the current values first, and how found.

    ``warnings`` say where every value of a stretch of the range gives the target
    (the figure flat at it), whose ends then stand among the solutions.
    """

    solutions: list[Solution]
    method: str
    warnings: list[str] = field(default_factory=list)


class Setup:
    """A config with some keys free: karts for arrays of their values."""

    def __init__(self, config: KartConfig, keys: list[str], spelling: Spelling = PYTHON) -> None:
        check_alternatives(keys, spelling("adjust"), "adjust")
        self.config = config
        self.base, self.tyres = freed(config, keys, "adjust", spelling)

    def current(self, key: str) -> float:
        """The key's value in the config, SI (:func:`kartcli.inputs.karts.given_directly`)."""
        return self.base[key]

    def kart(self, free: dict[str, Array]) -> dynamics.Kart:
        """The kart (arrays allowed) for values of the free keys, unchecked."""
        values: dict[str, Any] = {**self.base, **free}
        return assembled(values, self.tyres, self.config.differential).kart

    def figure(self, figure: FigureAt, free: dict[str, Array]) -> Array:
        """The figure for arrays of the free keys' values, NaN where the kart is invalid
        or the figure does not exist (or overflows)."""
        shape = np.broadcast_shapes(*(np.shape(v) for v in free.values()))
        values: dict[str, Any] = {**self.base, **free}
        kart, violations, *_ = assembled(values, self.tyres, self.config.differential)
        bad = np.zeros(shape, dtype=bool)
        for violation in violations:
            bad |= np.broadcast_to(violation.where, shape)
        nonlinear = None
        if figure.figure.nonlinear:  # the limit figures: the nonlinear model of the keys
            from kartcli.inputs.nonlinear_kart import lenient_nonlinear_kart_of

            nonlinear, outside = lenient_nonlinear_kart_of(
                kart, values, self.tyres, self.config.source
            )
            bad |= np.broadcast_to(outside, shape)
        with np.errstate(all="ignore"):
            computed = figure.compute(kart, nonlinear)
            found = np.broadcast_to(np.asarray(computed, dtype=float), shape)
        return np.where(bad | ~np.isfinite(found), np.nan, found)


def domain(setup: Setup, key: str, keys: list[str]) -> tuple[float, float]:
    """Where ``key`` can make a kart with the other keys held, SI: from 0 (every numeric key
    the model takes is positive or zero), to 1 for the weight fraction and to the wheelbase
    for G's distance from an axle (unless the wheelbase is adjusted too)."""
    if key in COEFFICIENT_KEYS:  # a tyre coefficient: its rule (parse_block's)
        rule = coefficient_rule(COEFFICIENT_KEYS[key][1], 1.0)
        said = rule[0] if rule is not None else ""
        if said.startswith("must be greater"):
            return 0.0, math.inf
        return -math.inf, 1.0 if said.startswith("must be at most") else math.inf
    if key == "rear_weight_fraction":
        return 0.0, 1.0
    if key in CG_PLACEMENTS and "wheelbase" not in keys:
        return 0.0, setup.current("wheelbase")
    return 0.0, math.inf


def default_range(setup: Setup, key: str, keys: list[str]) -> tuple[float, float]:
    """The key's plausible range, widened to hold its current value; its :func:`domain`
    for a key that places G (to the largest plausible wheelbase for G's distance from an
    axle when the wheelbase is adjusted too): the model bounds G's place to the wheelbase,
    and a search over all of it finds every solution."""
    current = setup.current(key)
    if key in COEFFICIENT_KEYS:  # no plausible range: from half to twice the tyre's value
        bottom, top = domain(setup, key, keys)
        low, high = sorted((current / 2, current * 2)) if current else (-1.0, 1.0)
        return max(low, bottom), min(high, top)
    plausible = None if KEYS[key].places_g else KEYS[key].plausible
    low, high = plausible or domain(setup, key, keys)
    if math.isinf(high):
        high = (KEYS["wheelbase"].plausible or (0.0, 2 * current))[1]
    return min(low, current), max(high, current)


def clipped(
    setup: Setup, key: str, keys: list[str], low: float, high: float, option: str
) -> tuple[float, float]:
    """``low`` to ``high`` (SI) within the key's :func:`domain`.

    Raises
    ------
    InputError
        Naming ``option`` when no value of the range makes a kart.
    """
    bottom, top = domain(setup, key, keys)
    if high < bottom or low > top:
        where = f"from {_key_shown(key, bottom)}"
        if math.isfinite(top):
            where += f" to {_key_shown(key, top)}"
        raise InputError(f"{option}: no {key} in it makes a kart; {key} is {where}")
    return max(low, bottom), min(high, top)


# ---- one figure, one key ----------------------------------------------------------------------


def solve_one(setup: Setup, goal: Goal, unknown: Unknown) -> Answer:
    """Every value of the key in its range that gives the figure its target.

    Raises
    ------
    NotComputableError
        When no value in the range reaches the target (saying which values the
        range reaches), or the figure does not depend on the key.
    """
    key, figure, target = unknown.key, goal.figure, goal.target

    def evaluate(p: Array) -> Array:
        return setup.figure(figure, {key: np.asarray(p, dtype=float)})

    scan = _scan(unknown)
    F = evaluate(scan)
    defined = ~np.isnan(F)
    if np.count_nonzero(defined) > 2 and _constant(F[defined]):
        value = F[defined][0]
        raise NotComputableError(
            f"{figure.label} does not depend on {key}: it is {_shown(figure, value)} for every "
            f"{key} from {_key_shown(key, unknown.low)} to {_key_shown(key, unknown.high)}"
        )
    scale = _scale(target, evaluate(np.array([unknown.current]))[0], F)
    closed = _closed_form(setup, goal, unknown)
    warnings: list[str] = []
    if closed is not None:
        candidates, degree = closed
        method = f"closed form (a polynomial of degree {degree} in {key})"
    else:
        candidates, flats = _bracketed(evaluate, scan, target, scale)
        method = f"bracketing ({SCAN:,} points, bisection)"
        warnings = [
            f"{figure.label} is {_shown(figure, target)} for every {key} from "
            f"{_key_shown(key, low)} to {_key_shown(key, high)}; the solutions are its ends"
            for low, high in flats
        ]
    found: list[tuple[float, float]] = []  # (root, |F − T|)
    polished = _polish(evaluate, np.array(candidates, dtype=float), target, unknown)
    for root in (float(x) for x in polished):
        error = abs(float(evaluate(np.array([root]))[0]) - target)
        if error <= TOLERANCE * scale and unknown.low <= root <= unknown.high:
            found.append((root, error))
    roots = _distinct(found, evaluate, target, TOLERANCE * scale, unknown)
    if not roots:
        raise NotComputableError(_unreachable(figure, target, unknown, scan, F))
    roots.sort(key=lambda r: (abs(r - unknown.current), r))
    solutions = [Solution((r,), (float(evaluate(np.array([r]))[0]),)) for r in roots]
    return Answer(solutions, method, warnings)


def _distinct(
    found: list[tuple[float, float]],
    evaluate: Callable[[Array], Array],
    target: float,
    tolerance: float,
    unknown: Unknown,
) -> list[float]:
    """One root for each place F meets T: two close candidates between which F stays
    within the tolerance of T are the same root (a double root splits into two by
    rounding); the better of them is kept."""
    roots: list[tuple[float, float]] = []
    span = unknown.high - unknown.low
    for root, error in sorted(found):
        if roots:
            last, last_error = roots[-1]
            between = np.linspace(last, root, 9)
            flat = np.all(np.abs(evaluate(between) - target) <= tolerance)
            if root - last <= 1e-6 * span and flat:
                if error < last_error:
                    roots[-1] = (root, error)
                continue
        roots.append((root, error))
    return [root for root, _error in roots]


def _scan(unknown: Unknown) -> Array:
    low, high = unknown.low, unknown.high
    if low > 0 and high / low >= 10:
        return np.geomspace(low, high, SCAN)
    return np.linspace(low, high, SCAN)


def _constant(values: Array) -> bool:
    spread = float(np.max(values) - np.min(values))
    return spread <= 1e-13 * float(np.max(np.abs(values)))


def _scale(target: float, current: float, F: Array) -> float:
    """What "relative" means for the tolerance: the target, or the figure's size if it is 0."""
    if target != 0:
        return abs(target)
    if math.isfinite(current) and current != 0:
        return abs(current)
    finite = np.abs(F[np.isfinite(F) & (F != 0)])
    return float(np.min(finite)) if finite.size else 1.0


def _closed_form(setup: Setup, goal: Goal, unknown: Unknown) -> tuple[list[float], int] | None:
    """Candidate roots from the rational form, None where no form reproduces the figure."""
    from numpy.polynomial import Polynomial

    centre = (unknown.low + unknown.high) / 2
    half = (unknown.high - unknown.low) / 2
    variable = Polynomial([centre, half])
    symbols = _symbols(setup, unknown.key, variable)
    if symbols is None:
        return None
    figure = goal.figure
    form = rational_form(figure.name, figure.manoeuvre, dict(figure.point), symbols)
    if form is None:
        return None
    numerator = _polynomial(form.numerator)
    denominator = _polynomial(form.denominator)
    # the form must give the registry figure where the figure exists
    nodes = np.cos(np.pi * (np.arange(CHECKS) + 0.5) / CHECKS)
    F = setup.figure(figure, {unknown.key: centre + half * nodes})
    with np.errstate(all="ignore"):
        ratio = numerator(nodes) / denominator(nodes)
        powered = F**form.power
    exists = ~np.isnan(F)
    if not exists.any():
        return None
    if not np.all(np.abs(powered[exists] - ratio[exists]) <= AGREEMENT * np.abs(ratio[exists])):
        return None
    equation = numerator - goal.target**form.power * denominator
    xs = real_roots(equation.coef)
    inside = [x for x in xs if -1 - 1e-9 <= x <= 1 + 1e-9]
    roots = [float(np.clip(centre + half * x, unknown.low, unknown.high)) for x in inside]
    return roots, len(_trimmed(equation.coef)) - 1


def _polynomial(term: Any) -> Any:
    from numpy.polynomial import Polynomial

    return term if isinstance(term, Polynomial) else Polynomial([float(term)])


def _symbols(setup: Setup, key: str, variable: Any) -> Symbols | None:
    """The model's symbols with ``key`` as ``variable``, as :func:`config.assembled` builds
    them; None when a stiffness comes from a tyre block (it moves with the load) or the
    key is not one the symbols are made of (:data:`kartcli.inputs.karts.SYMBOL_KEYS`)."""
    if key not in SYMBOL_KEYS or setup.tyres:
        return None
    return Symbols(**model_values({**setup.base, key: variable}))


def _trimmed(coefficients: Array) -> Array:
    """The coefficients without the highest-order ones that are rounding (below 1e-14 of
    the largest): they only move roots far outside [−1, 1]."""
    coefficients = np.asarray(coefficients, dtype=float)
    size = float(np.max(np.abs(coefficients))) if coefficients.size else 0.0
    keep = np.flatnonzero(np.abs(coefficients) > 1e-14 * size)
    return coefficients[: keep[-1] + 1] if keep.size else coefficients[:0]


def real_roots(coefficients: Array) -> list[float]:
    """The real roots of ``Σ c_i x^i`` (coefficients lowest first), a double root once.

    Degree 1 and 2 in closed form (the quadratic formula without cancellation),
    higher degrees as eigenvalues of the companion matrix, keeping those whose
    imaginary part is rounding (a double root splits into a close complex pair).
    """
    c = _trimmed(coefficients)
    degree = len(c) - 1
    if degree < 1:
        return []
    if degree == 1:
        return [-c[0] / c[1]]
    if degree == 2:
        C, B, A = c
        discriminant = B * B - 4 * A * C
        if discriminant < -1e-12 * (B * B + abs(4 * A * C)):
            return []
        root = math.sqrt(max(discriminant, 0.0))
        q = -(B + math.copysign(root, B)) / 2
        first = q / A
        second = C / q if q != 0 else first
        return sorted({first, second})
    from numpy.polynomial import polynomial

    found = polynomial.polyroots(c)
    real = found[np.abs(found.imag) <= 1e-6 * np.maximum(1.0, np.abs(found.real))].real
    return sorted(float(x) for x in real)


def _bracketed(
    evaluate: Callable[[Array], Array], scan: Array, target: float, scale: float
) -> tuple[list[float], list[tuple[float, float]]]:
    """Candidate roots of ``F − T`` over ``scan``, and the stretches where F equals T.

    Its sign changes are bisected, and its local extremes in size refined by
    golden-section search (a root where F only touches T), kept where ``|F − T|``
    falls to within ``TOUCH × scale`` there. Scanned points where F is exactly T
    are roots; a run of them is a stretch where F stays at T (an overshoot that
    stays 0), whose ends, found by bisection, stand for it.
    """

    def g(p: Array) -> Array:
        return evaluate(p) - target

    values = g(scan)
    defined = ~np.isnan(values)
    sign = np.sign(values)
    exact = (defined & (values == 0)).astype(np.int8)
    edges = np.diff(np.concatenate([[0], exact, [0]]))
    candidates: list[float] = []
    flats: list[tuple[float, float]] = []
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    single = starts == ends
    candidates += [float(x) for x in scan[starts[single]]]
    starts, ends = starts[~single], ends[~single]
    if starts.size:
        # the ends of a run of exact roots, unless it reaches an end of the scan: the
        # last values at which g is still 0, from the run outwards
        def zero(p: Array) -> Array:
            return np.asarray(g(p) == 0)

        first = np.maximum(starts - 1, 0)
        last = np.minimum(ends + 1, len(scan) - 1)
        begins = np.where(
            starts == 0, scan[starts], boundary(zero, scan[starts], scan[first]).inside
        )
        stops = np.where(
            ends == len(scan) - 1, scan[ends], boundary(zero, scan[ends], scan[last]).inside
        )
        for begin, stop in zip(begins, stops, strict=True):
            candidates += [float(begin), float(stop)]
            flats.append((float(begin), float(stop)))
    pairs = np.flatnonzero(defined[:-1] & defined[1:] & (sign[:-1] * sign[1:] < 0))
    if pairs.size:
        sign_low = sign[pairs]

        def low_side(p: Array) -> Array:
            # a NaN in between (a pole, or where F does not exist) moves the upper end
            return np.asarray(np.sign(g(p)) == sign_low)

        edge = boundary(low_side, scan[pairs], scan[pairs + 1])
        candidates += [float(x) for x in (edge.inside + edge.outside) / 2]
    size = np.abs(values)
    inner = np.arange(1, len(values) - 1)
    valleys = inner[
        defined[inner - 1]
        & defined[inner]
        & defined[inner + 1]
        & (size[inner] <= size[inner - 1])
        & (size[inner] <= size[inner + 1])
        & (sign[inner - 1] == sign[inner + 1])
        & (size[inner] > 0)  # an exact root already, taken above
    ]
    if valleys.size:
        # every point of a plateau (an overshoot that stays 0) is such an extreme: only
        # those where F comes close to T can be roots, the rest are not polished
        lowest = bracketed_minimum(lambda p: np.abs(g(p)), scan[valleys - 1], scan[valleys + 1])
        candidates += [float(x) for x in lowest.x[lowest.value <= TOUCH * scale]]
    return candidates, flats


def _polish(
    evaluate: Callable[[Array], Array], roots: Array, target: float, unknown: Unknown
) -> Array:
    """Newton steps on the registry figure from each of ``roots``, with central
    differences, while they help (at most 6, each kept only if it brings F nearer T)."""
    span = unknown.high - unknown.low

    def residual(x: Array) -> Array:
        found: Array = evaluate(x[:, 0]) - target
        return found[:, None]

    def slope(x: Array) -> Array:
        best = x[:, 0]
        h = 1e-7 * np.maximum(np.abs(best), 1e-3 * span)
        F = evaluate(np.concatenate([best - h, best + h])).reshape(2, -1)
        found: Array = (F[1] - F[0]) / (2 * h)
        return found[:, None, None]

    if not roots.size:
        return roots
    x, _ = _damped_newton(
        residual, slope, roots[:, None], (unknown.low, unknown.high), (1.0,), 6, 0.0
    )
    polished: Array = x[:, 0]
    return polished


def _damped_newton(
    residual: Callable[[Array], Array],
    jacobian: Callable[[Array], Array],
    x: Array,
    box: tuple[Any, Any],
    damping: tuple[float, ...] | Array,
    iterations: int,
    floor: float,
) -> tuple[Array, Array]:
    """Damped Newton from each row of ``x`` (points × keys) for ``residual = 0``.

    Each step ``δ = −J⁻¹ r`` is tried at the fractions ``damping`` of itself in turn,
    clipped to the ``box`` (its low and high ends, scalars or per key), and the first
    that lowers the largest ``|r|`` is taken (the line search); a point stops when none
    does, when that norm is not finite, or, after a step, when it is at most ``floor``
    (the convergence test). ``jacobian(x)`` is points × residuals × keys.

    Returns
    -------
    tuple of ndarray
        The points reached and the norm of the residual at each (inf where not finite).
    """
    x = np.array(x, dtype=float)
    n = x.shape[1]
    lambdas = np.asarray(damping, dtype=float)
    r = residual(x)
    norm = np.max(np.abs(r), axis=1)
    active = np.isfinite(norm)
    for _ in range(iterations):
        if not active.any():
            break
        J = jacobian(x[active])
        with np.errstate(all="ignore"):
            if n == 1:
                delta = -r[active] / J[..., 0]  # one key: a division, not a factorisation
            else:
                try:
                    delta = np.linalg.solve(J, -r[active][..., None])[..., 0]
                except np.linalg.LinAlgError:
                    delta = np.stack([_lstsq(j, -v) for j, v in zip(J, r[active], strict=True)])
        trial = np.clip(x[active][:, None, :] + lambdas[None, :, None] * delta[:, None, :], *box)
        trial_r = residual(trial.reshape(-1, n)).reshape(len(delta), len(lambdas), -1)
        trial_norm = np.max(np.abs(trial_r), axis=2)
        trial_norm = np.where(np.isfinite(trial_norm), trial_norm, np.inf)
        # a step of no finite length (a zero slope) is no Newton step
        better = (trial_norm < norm[active][:, None]) & np.isfinite(delta).all(axis=1)[:, None]
        choice = np.argmax(better, axis=1)
        improved = better[np.arange(len(choice)), choice]
        indices = np.flatnonzero(active)
        moved = indices[improved]
        x[moved] = trial[improved, choice[improved]]
        r[moved] = trial_r[improved, choice[improved]]
        norm[moved] = trial_norm[improved, choice[improved]]
        active[indices[~improved]] = False
        active &= norm > floor
    return x, np.where(np.isfinite(norm), norm, np.inf)


def _unreachable(figure: FigureAt, target: float, unknown: Unknown, scan: Array, F: Array) -> str:
    """The error line: which values of the figure the range reaches, and where."""
    key = unknown.key
    head = (
        f"no {key} from {_key_shown(key, unknown.low)} to {_key_shown(key, unknown.high)} "
        f"gives {figure.label} = {_shown(figure, target)}"
    )
    defined = ~np.isnan(F)
    if not defined.any():
        return f"{head}: {figure.label} does not exist anywhere in that range"
    runs = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], defined.astype(np.int8), [0]])))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        part = F[start:stop]
        runs.append(
            f"{_shown(figure, float(part.min()))} to {_shown(figure, float(part.max()))} "
            f"(for {key} {_key_shown(key, float(scan[start]))} to "
            f"{_key_shown(key, float(scan[stop - 1]))})"
        )
    missing = "" if defined.all() else f"; elsewhere {figure.label} does not exist"
    return f"{head}; it reaches {' and '.join(runs)}{missing}"


def _shown(figure: FigureAt, value: float) -> str:
    return engineering(figure.column, value)


def _key_shown(key: str, value: float) -> str:
    return engineering(key, value)


# ---- several figures, as many keys --------------------------------------------------------


def solve_many(setup: Setup, goals: list[Goal], unknowns: list[Unknown]) -> Answer:
    """The values of the keys that give every figure its target, by damped Newton.

    Raises
    ------
    NotComputableError
        For a singular system (the figures cannot be set independently with
        these keys) or when no start converges to a solution in the box.
    """
    n = len(unknowns)
    centre = np.array([(u.low + u.high) / 2 for u in unknowns])
    half = np.array([(u.high - u.low) / 2 for u in unknowns])
    targets = np.array([g.target for g in goals])
    current_x = (np.array([u.current for u in unknowns]) - centre) / half

    def values_at(x: Array) -> Array:
        """The figures (points × goals) at scaled points (points × keys)."""
        free = {u.key: centre[i] + half[i] * x[:, i] for i, u in enumerate(unknowns)}
        return np.stack([setup.figure(g.figure, free) for g in goals], axis=-1)

    current_F = values_at(current_x[None, :])[0]
    scales = np.array(
        [_scale(t, float(f), np.array([f])) for t, f in zip(targets, current_F, strict=True)]
    )

    def residual(x: Array) -> Array:
        scaled: Array = (values_at(x) - targets) / scales
        return scaled

    def jacobian(x: Array) -> Array:
        h = 1e-6
        columns = []
        for j in range(n):
            step = np.zeros(n)
            step[j] = h
            columns.append((residual(x + step) - residual(x - step)) / (2 * h))
        return np.stack(columns, axis=-1)  # points × goals × keys

    axis = np.linspace(-0.8, 0.8, STARTS_PER_AXIS)
    grid = np.stack(np.meshgrid(*[axis] * n, indexing="ij"), axis=-1).reshape(-1, n)
    starts = np.vstack([current_x[None, :], grid])
    _check_singular(jacobian(starts), goals, unknowns)
    x, norm = _damped_newton(
        residual, jacobian, starts, (-1, 1), 0.5 ** np.arange(12), 60, CONVERGED
    )
    found: list[Solution] = []
    converged = np.flatnonzero(norm <= TOLERANCE)
    for i in converged[np.argsort(norm[converged])]:
        point = x[i]
        if any(np.max(np.abs(point - other)) <= 1e-6 for other in _xs(found, centre, half)):
            continue
        J = jacobian(point[None, :])[0]
        if np.linalg.cond(J) > 1e10:
            raise NotComputableError(
                f"{_names(goals)} with {_keys(unknowns)}: the system is singular at a solution "
                "(the solutions form a line, not points); fix one of the keys"
            )
        values = centre + half * point
        found.append(Solution(tuple(float(v) for v in values), tuple(values_at(point[None])[0])))
    if not found:
        best = int(np.argmin(np.where(np.isfinite(norm), norm, np.inf)))
        reached = values_at(x[best][None])[0]
        closest = ", ".join(
            f"{g.figure.label} = {_shown(g.figure, float(v))}"
            for g, v in zip(goals, reached, strict=True)
        )
        at = ", ".join(
            f"{u.key} = {_key_shown(u.key, float(centre[i] + half[i] * x[best][i]))}"
            for i, u in enumerate(unknowns)
        )
        wanted = ", ".join(f"{g.figure.label} = {_shown(g.figure, g.target)}" for g in goals)
        raise NotComputableError(
            f"no {_keys(unknowns)} within their ranges give {wanted}; the closest found: "
            f"{closest} (at {at})"
        )
    current = np.array([u.current for u in unknowns])
    found.sort(key=lambda s: float(np.sqrt(np.sum(((np.array(s.values) - current) / half) ** 2))))
    return Answer(found, f"Newton's method from {len(starts)} starts")


def _xs(found: list[Solution], centre: Array, half: Array) -> list[Array]:
    return [(np.array(s.values) - centre) / half for s in found]


def _lstsq(J: Array, b: Array) -> Array:
    return np.asarray(np.linalg.lstsq(J, b, rcond=None)[0], dtype=float)


def _names(goals: list[Goal]) -> str:
    return " and ".join(g.figure.label for g in goals)


def _keys(unknowns: list[Unknown]) -> str:
    return " and ".join(u.key for u in unknowns)


def _check_singular(J: Array, goals: list[Goal], unknowns: list[Unknown]) -> None:
    """Refuse a system whose Jacobian is singular wherever it exists: a key that no figure
    depends on, a figure that depends on no key, figures that only move together."""
    finite = J[np.all(np.isfinite(J), axis=(1, 2))]
    if not len(finite):
        return  # nowhere defined at the starts: the search will say so
    sizes = np.linalg.svd(finite, compute_uv=False)
    regular = sizes[:, -1] > 1e-9 * sizes[:, 0]
    if regular.any():
        return
    size = np.max(np.abs(finite), axis=0)  # goals × keys
    scale = float(np.max(size)) or 1.0
    for j, unknown in enumerate(unknowns):
        if np.all(size[:, j] <= 1e-12 * scale):
            raise NotComputableError(
                f"singular system: neither {goals[0].figure.label} nor {goals[1].figure.label} "
                f"depends on {unknown.key}"
                if len(goals) == 2
                else f"singular system: no figure depends on {unknown.key}"
            )
    for i, goal in enumerate(goals):
        if np.all(size[i, :] <= 1e-12 * scale):
            raise NotComputableError(
                f"singular system: {goal.figure.label} depends on none of {_keys(unknowns)}"
            )
    raise NotComputableError(
        f"singular system: {_names(goals)} change together with {_keys(unknowns)} (their "
        "Jacobian is singular), so they cannot be set independently"
    )


# ---- a request, as the command line and the library make it ----------------------------------

#: The columns of a target's rows: one per key of each solution.
TARGET_COLUMNS = (
    "config",
    "solution",
    "parameter",
    "value",
    "figure",
    "target",
    "achieved",
    "change",
)
#: Keys solved for at once, at most.
MAX_KEYS = 3
#: The operating variables a request may give once for all its figures.
GIVEN = ("speed", "radius", "steer_angle")


def plan(
    figures: Sequence[str],
    values: Sequence[str | float],
    manoeuvre: Manoeuvre,
    given: Mapping[str, float | None],
    written: Mapping[str, object],
    spelling: Spelling = PYTHON,
    warn: Callable[[str], None] | None = None,
) -> list[Goal]:
    """The figures and their targets (SI), checked before any config is read.

    Parameters
    ----------
    figures : sequence of str
        Figures of the registry, a point maybe written in (``understeer_gradient@u=15``).
    values : sequence of str or float
        Each figure's target: a number in SI or text with units (``0.5deg/g``).
    manoeuvre : Manoeuvre
    given : mapping
        ``speed``, ``radius`` and ``steer_angle`` (SI) for the figures that need one, or None.
    written : mapping
        The same as the caller gave them (text or numbers), for messages; the labels name
        a point given as text in the unit it was written in (``@u=60km/h``).
    spelling : Spelling
        How messages name the arguments ``figure``, ``value``, ``speed``, ...
    warn : callable, optional
        Told each warning of a bare target implausible in SI (:func:`bare_target`).

    Raises
    ------
    InputError
        For a yes/no figure, a figure given twice, a bad target, or a point no figure takes.
    """
    from kartcli.analysis.figure_points import figure_at, resolved
    from kartcli.inputs.values import written_unit
    from kartcli.manoeuvre import OPERATING_DIMENSIONS

    # a label names a point in the unit it was written in (@u=60km/h)
    units = {
        variable: written_unit(text, OPERATING_DIMENSIONS[variable])[0]
        for variable in GIVEN
        if isinstance(text := written.get(variable), str)
    }
    goals = []
    for text, wanted in zip(figures, values, strict=True):
        name = text.split("@")[0].strip()
        # a yes/no figure is refused before its point is read: it has no value to reach
        figure = resolved(text, manoeuvre)
        if figure is not None and figure.boolean:
            raise InputError(
                f"{spelling('figure', value=name)}: is yes or no, not a number; target a number "
                "such as the critical_speed instead"
            )
        at = figure_at(text, manoeuvre, dict(given), "figure", spelling, units)
        goals.append(Goal(at, target_value(wanted, at, spelling)))
        warning = bare_target(wanted, at.column, goals[-1].target, spelling)
        if warning and warn is not None:
            warn(warning)
    # the same figure at the same point, whatever units name it
    same = [g.figure.identity for g in goals]
    if len(set(same)) != len(same):
        raise InputError(f"{spelling('figure')}: a figure is given twice")
    for variable in GIVEN:
        shown = written.get(variable)
        if shown is None or any(variable in g.figure.taken for g in goals):
            continue
        own = [g.figure.label for g in goals if variable in dict(g.figure.point)]
        problem = f"no {spelling('figure')} needs it"
        if own:
            has = "has" if len(own) == 1 else "have"
            problem = (
                f"no {spelling('figure')} takes it ({', '.join(own)} {has} its own); give it once"
            )
        raise InputError(f"{spelling(variable, value=shown)}: {problem}")
    return goals


def target_value(value: str | float, figure: FigureAt, spelling: Spelling = PYTHON) -> float:
    """``90km/h`` or ``0.5deg/g``: a target in SI, as a requirement of ``kartcli check``
    takes it (:func:`kartcli.inputs.columns.parse_value`); a bare number is SI."""
    from kartcli.inputs.columns import parse_value
    from kartcli.inputs.units import UnitError

    if not isinstance(value, str):
        try:
            return float(value)
        except (TypeError, ValueError):
            raise InputError(
                f"{spelling('value', value=value)}: expected a number in SI or text with units"
            ) from None
    try:
        return parse_value(figure.column, value)
    except UnitError as error:
        raise InputError(f"{spelling('value', value=value)}: {error}") from None


#: The magnitude, rad/(m/s²), that no vehicle's handling gradient (K, the sideslip and the
#: steering-wheel angle gradients) reaches: 112 deg/g. A bare target beyond it that deg/g
#: would bring within is warned of, as a bare option value in the wrong unit is.
PLAUSIBLE_GRADIENT = 0.2
#: The dimension of values.PLAUSIBLE that a column's SI unit says a bare target is judged in.
_PLAUSIBLE_BY_UNIT = {"m/s": "speed", "m/s²": "acceleration"}


def bare_target(
    text: str | float, column: str, si: float, spelling: Spelling = PYTHON
) -> str | None:
    """The warning for a bare target (text without a unit) implausible as SI but plausible
    in the column's table unit (``0.5`` for K: 0.5 rad/(m/s²) = 280.9 deg/g, meant as
    ``0.5deg/g``); None for a number, a value with a unit, or one that no unit makes
    plausible."""
    from kartcli.inputs.columns import COLUMNS
    from kartcli.inputs.units import split_quantity

    if not isinstance(text, str):
        return None
    quantity = split_quantity(text)
    if quantity is None or quantity[1]:
        return None
    spec = COLUMNS[column]
    if spec.si_unit == "rad/(m/s²)":
        if abs(si) <= PLAUSIBLE_GRADIENT or abs(si) / spec.scale > PLAUSIBLE_GRADIENT:
            return None
        written = text.strip()
        return (
            f"{spelling('value', value=written)}: read as {si:g} {spec.si_unit} = "
            f"{si * spec.scale:.1f} {spec.table_unit}, beyond any kart; did you mean "
            f"'{written}{spec.table_unit}'?"
        )
    dimension = _PLAUSIBLE_BY_UNIT.get(spec.si_unit)
    if dimension is None:
        return None
    from kartcli.inputs.values import implausible

    return implausible(text, np.array([si]), dimension, spelling("value"))


def check_keys(
    keys: Sequence[str], spelling: Spelling = PYTHON, *, nonlinear: bool = False
) -> None:
    """Refuse a key that is not a numeric key the model uses, or one given twice: one of
    the nonlinear model alone only with a limit figure among the goals (``nonlinear``)."""
    from kartcli.errors import choices, suggest
    from kartcli.inputs.keys import KEY_LIST

    numeric = [
        k
        for k, s in KEYS.items()
        if s.dimension is not None and (s.linear or (nonlinear and s.nonlinear is not None))
    ]
    numeric += [k for k, s in COEFFICIENT_SPECS.items() if s.linear or nonlinear]
    for key in keys:
        if key not in numeric:
            hint = suggest(key, numeric)
            unused = key in NUMERIC_SPECS
            reason = "the model does not use it" if unused else f"not a numeric key{hint}"
            if key in COEFFICIENT_SPECS:  # one that shapes the force beyond the linear range
                reason = "it moves only the nonlinear model's figures: ask for a limit figure"
            raise InputError(
                f"{spelling('adjust', value=key)}: {reason}; "
                f"expected one of {choices(numeric, KEY_LIST)}"
            )
    if len(set(keys)) != len(keys):
        raise InputError(f"{spelling('adjust')}: a key is given twice")


def within_range(
    given: str | Sequence[str | float], key: str, spelling: Spelling = PYTHON
) -> tuple[float, float]:
    """``1000:1400mm`` (a unit written once at the end applying to both), or LO and HI
    as numbers in SI or text with units: LO and HI in SI."""
    from kartcli.inputs.units import UnitError, parse_quantity, split_quantity

    option = spelling("within", value=given)
    dimension = NUMERIC_SPECS[key].dimension
    assert dimension is not None
    if isinstance(given, str):
        parts: list[str | float] = [p.strip() for p in given.split(":")]
        if len(parts) != 2 or not all(parts):
            raise InputError(f"{option}: expected LO:HI, e.g. 1.0:1.4 or 1000:1400mm")
        first, second = (split_quantity(str(p)) for p in parts)
        if first is not None and second is not None and not first[1] and second[1]:
            parts[0] = f"{parts[0]} {second[1]}"  # 1000:1400mm: the unit is both ends'
    else:
        parts = list(given)
        if len(parts) != 2:
            raise InputError(f"{option}: expected (LO, HI), e.g. (1.0, 1.4) or ('1000mm', '1.4m')")
    try:
        low, high = (
            parse_quantity(p, dimension) if isinstance(p, str) else float(p) for p in parts
        )
    except UnitError as error:
        raise InputError(f"{option} ({key}): {error}") from None
    except (TypeError, ValueError):
        raise InputError(f"{option}: expected numbers in SI or text with units") from None
    if not low < high:
        raise InputError(f"{option}: LO must be below HI")
    return low, high


def rows(
    config: KartConfig,
    goals: list[Goal],
    keys: list[str],
    ranges: Sequence[str | Sequence[str | float]],
    spelling: Spelling = PYTHON,
) -> Result:
    """Every solution, nearest the current values first: a row per key of each solution
    (:data:`TARGET_COLUMNS`, SI). ``ranges`` gives each key's range (:func:`within_range`),
    or is empty for the keys' plausible ranges."""
    from kartcli.analysis.validity import UnreachableTurns, values_of

    setup = Setup(config, keys, spelling)
    unknowns = []
    for i, key in enumerate(keys):
        if ranges:
            low, high = within_range(ranges[i], key, spelling)
            option = spelling("within", value=ranges[i])
            low, high = clipped(setup, key, keys, low, high, option)
        else:
            low, high = default_range(setup, key, keys)
        unknowns.append(Unknown(key, setup.current(key), low, high))
    try:
        if len(keys) == 1:
            answer = solve_one(setup, goals[0], unknowns[0])
        else:
            answer = solve_many(setup, goals, unknowns)
    except dynamics.OperatingPointError as error:
        from kartcli.analysis.figure_points import missing_point

        raise missing_point(config.label, error, spelling("figure")) from None
    found: list[dict[str, Value]] = []
    steady = [g for g in goals if g.figure.steady]
    beyond = UnreachableTurns(values_of(g.figure.label for g in steady)) if steady else None
    for number, solution in enumerate(answer.solutions, start=1):
        for unknown, goal, new, achieved in zip(
            unknowns, goals, solution.values, solution.achieved, strict=True
        ):
            found.append(
                {
                    "config": config.label,
                    "solution": number,
                    "parameter": unknown.key,
                    "value": clean(new),
                    "figure": goal.figure.label,
                    "target": clean(goal.target),
                    "achieved": clean(achieved),
                    "change": clean(new - unknown.current),
                }
            )
        if beyond is not None:
            free = {u.key: np.array([v]) for u, v in zip(unknowns, solution.values, strict=True)}
            kart = setup.kart(free)
            for goal in steady:
                speed = goal.figure.speed
                if speed is not None:
                    beyond.add(f"{config.label} (solution {number})", kart, np.array([speed]))
    ranges_text = ", ".join(
        f"{u.key} {engineering(u.key, u.low)} to {engineering(u.key, u.high)}" for u in unknowns
    )
    notes = [
        f"searched: {ranges_text}; found by {answer.method}; each solution gives its "
        f"figure{'s' if len(goals) > 1 else ''} to 1e-10 relative"
    ]
    warnings = answer.warnings + (beyond.warnings() if beyond is not None else [])
    return Result(f"Target for {config.label}", TARGET_COLUMNS, found, notes, warnings)
