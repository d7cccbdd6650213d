"""Sweeps: figures over the cartesian product of ``--vary`` axes, streamed in chunks.

A grid point is addressed by its flat index; each chunk of indices is turned
into per-axis values with ``numpy.unravel_index`` and evaluated as one array
expression, so memory stays flat however many points there are. The chunks are
polars frames, which :mod:`kartcli.cli.writers` streams out (CSV, JSON, Parquet).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

    from kartcli.dynamics.nonlinear import NonlinearKart

from kartcli import dynamics
from kartcli.analysis.figures import (
    DEFAULT_TEST,
    FIGURE_LIST,
    FIGURES,
    SUFFIXES,
    Evaluation,
    Transient,
)
from kartcli.analysis.result import Result, Value, clean
from kartcli.analysis.validity import (
    NoSteadyState,
    UnreachableTurns,
    small_angle_warnings,
    values_of,
)
from kartcli.errors import PYTHON, InputError, NotComputableError, Spelling, choices, suggest
from kartcli.inputs.karts import (
    KartConfig,
    check_alternatives,
    kart_of,
    without_alternatives,
)
from kartcli.inputs.tyre_keys import (
    COEFFICIENT_KEYS,
    NUMERIC_SPECS,
    TYRE_KEY,
    TyreBlock,
    coefficient_of,
)
from kartcli.inputs.values import LinearRange, Values, unknown_variable
from kartcli.interrupts import raise_if_stopped, stops_deferred
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre

Array: TypeAlias = "npt.NDArray[Any]"

#: Grid points evaluated at once, by output format: sized so that a 10^7-point
#: sweep of every figure for both models peaks under 300 MB of memory (JSON
#: rows are four times as wide as CSV's; the Parquet sink buffers row groups).
CHUNK_POINTS = {"csv": 1 << 17, "parquet": 1 << 16, "json": 1 << 14, "table": 1 << 14}

OPERATING = OPERATING_DIMENSIONS
#: The figures of the step-steer test, which --ramp-time sets.
STEP_FIGURES = (
    *(
        f"{output}_{metric}"
        for output in ("yaw_rate", "lateral_acceleration")
        for metric in ("response_time", "peak_time", "overshoot")
    ),
    "tb_factor",
)
#: A --vary of each operating variable, for messages.
EXAMPLES = {"speed": "5:40:5", "radius": "10,20,40", "steer_angle": "1:3:1deg"}


@dataclass(frozen=True)
class Axis:
    """One ``--vary`` axis: a name and its SI values (a lazy range or a list)."""

    name: str
    values: Values


@dataclass(frozen=True)
class Plan:
    """A checked sweep request, independent of the configs it will run on."""

    axes: tuple[Axis, ...]
    figures: tuple[str, ...]
    manoeuvre: Manoeuvre
    models: tuple[str, ...]
    fmt: str = "csv"  #: output format, which sets the chunk size
    test: Transient = DEFAULT_TEST  #: the step-steer test of the step metrics
    explicit: bool = False  #: the figures were named, not taken by default
    spelling: Spelling = PYTHON  #: how messages name the arguments of :func:`plan`

    @property
    def shape(self) -> tuple[int, ...]:
        """The number of values of each axis, in ``--vary`` order."""
        return tuple(len(axis.values) for axis in self.axes)

    @property
    def points(self) -> int:
        """Grid points per config: the product of :attr:`shape` (1 without an axis)."""
        return math.prod(self.shape)

    @property
    def booleans(self) -> tuple[str, ...]:
        """The yes/no figures, written as booleans (never NaN)."""
        return tuple(name for name in self.figures if FIGURES[name].boolean)

    @property
    def columns(self) -> tuple[str, ...]:
        """The output's columns: ``config``, the varied names, ``model``, the figures."""
        return ("config", *(a.name for a in self.axes), "model", *self.figures)


def plan(
    vary: Mapping[str, Values | Sequence[float]],
    figures: Sequence[str] | None,
    manoeuvre: Manoeuvre,
    model: str,
    *,
    max_points: int,
    fmt: str = "csv",
    test: Transient = DEFAULT_TEST,
    spelling: Spelling = PYTHON,
) -> Plan:
    """Check a sweep's axes, figures and models before anything is read.

    Parameters
    ----------
    vary : mapping
        Each variable (a numeric kart-file key, ``speed``, ``radius``, ``steer_angle``
        or ``lateral_acceleration``) and its SI values, in the order of the grid's axes:
        an array, a sequence of floats or a lazy range (:func:`kartcli.inputs.values.axis`
        reads them from text).
    figures : sequence of str, optional
        Figure names; None for every figure the grid allows.
    manoeuvre : Manoeuvre
        The manoeuvre of ``understeer_gradient`` and ``intercept``.
    model : str
        ``"kart"``, ``"ordinary"`` or ``"both"``.
    max_points : int
        The most grid points allowed per config.
    fmt : str
        The output format, which sets the size of the chunks (:data:`CHUNK_POINTS`).
    test : Transient
        The step-steer test of the step metrics.
    spelling : Spelling
        How messages name the arguments (the command line passes its options).

    Raises
    ------
    InputError
        For an unknown variable, a speed or radius that is not positive, two ways of
        giving one quantity, too many points or a bad figure.
    NotComputableError
        For a figure that needs a variable the grid does not vary.
    """
    check_max_points(max_points, spelling)
    axes: list[Axis] = []
    for name, given in vary.items():
        unknown_variable(name, spelling("vary", key=name))
        values = given if isinstance(given, LinearRange) else np.asarray(given, dtype=float)
        if (isinstance(values, np.ndarray) and values.ndim != 1) or len(values) == 0:
            raise InputError(f"{spelling('vary', key=name)}: expected a list of one or more values")
        # a range is monotonic: its ends bound it
        bounds = (
            values
            if isinstance(values, np.ndarray)
            else values.take(np.array([0, len(values) - 1]))
        )
        if name in ("speed", "radius") and not (bounds > 0).all():
            raise InputError(
                f"{spelling('vary', key=name)}: every {name} must be greater than zero"
            )
        axes.append(Axis(name, values))
    check_alternatives([a.name for a in axes], spelling("vary"), "vary")
    result = Plan(tuple(axes), (), manoeuvre, _models(model), fmt, test)
    if result.points > max_points:
        raise InputError(
            f"{spelling('vary')}: the grid has {result.points:,} points; at most {max_points:,} "
            f"allowed (raise {spelling('max_points')})"
        )
    varied = {a.name for a in axes}
    chosen = _figures(figures, varied, manoeuvre, spelling)
    return Plan(
        result.axes,
        chosen,
        manoeuvre,
        result.models,
        fmt,
        test,
        explicit=figures is not None,
        spelling=spelling,
    )


def check_max_points(max_points: int, spelling: Spelling = PYTHON) -> None:
    """Refuse a limit on the grid's points below 1, before any axis is read against it."""
    if max_points < 1:
        raise InputError(f"{spelling('max_points', value=max_points)}: must be at least 1")


def _models(model: str) -> tuple[str, ...]:
    return ("kart", "ordinary") if model == "both" else (model,)


def _figures(
    names: Sequence[str] | None, varied: set[str], manoeuvre: Manoeuvre, spelling: Spelling
) -> tuple[str, ...]:
    if names is None:
        # a transient figure solves a step-steer test per point, a limit figure follows
        # the nonlinear branch to its fold: only when named
        names = [
            n
            for n, f in FIGURES.items()
            if not (f.transient or f.nonlinear) and set(f.needs(manoeuvre)) <= varied
        ]
        return tuple(names)
    if not names:
        raise InputError(f"{spelling('figures')}: expected one or more figures")
    for name in names:
        stem, *written = (part.strip() for part in name.split("@"))
        if written and stem in FIGURES:
            # a row name of another command (damping_ratio@u=60km/h): the grid gives points
            variables = {suffix: variable for variable, suffix in SUFFIXES.items()}
            vary = " and ".join(
                spelling.entry("vary", variables.get(suffix.strip(), suffix.strip()), value.strip())
                for suffix, _, value in (part.partition("=") for part in written)
            )
            raise InputError(
                f"{spelling('figures', key=name)}: a sweep takes its points from its grid; "
                f"give {stem} with {vary}"
            )
        if name not in FIGURES:
            raise InputError(
                f"{spelling('figures', key=name)}: unknown figure"
                f"{suggest(name, list(FIGURES))}; expected some of "
                f"{choices(list(FIGURES), FIGURE_LIST)}"
            )
        missing = [n for n in FIGURES[name].needs(manoeuvre) if n not in varied]
        if missing:
            needs = {FIGURES[name].needs(m) for m in Manoeuvre}
            said = f" for {spelling('manoeuvre', value=manoeuvre.value)}" if len(needs) > 1 else ""
            raise NotComputableError(
                f"{spelling('figures', key=name)}: needs {missing[0]}{said}; add "
                f"{spelling.entry('vary', missing[0], '...')}, e.g. "
                f"{spelling.entry('vary', missing[0], EXAMPLES[missing[0]])}"
            )
    if len(set(names)) != len(names):
        raise InputError(f"{spelling('figures')}: a figure is listed twice")
    return tuple(names)


def _keys(
    plan: Plan, config: KartConfig, columns: dict[str, Array]
) -> tuple[dict[str, Any], dict[str, TyreBlock]]:
    """The key values (arrays for the varied ones) and tyre blocks of one chunk."""
    values, tyres = config.values, config.tyres
    for axis in plan.axes:  # a varied key replaces the way the file gives what it gives
        values, tyres = without_alternatives(axis.name, values, tyres)
    return {**values, **{k: v for k, v in columns.items() if k in NUMERIC_SPECS}}, tyres


def _nonlinear(
    plan: Plan, config: KartConfig, columns: dict[str, Array], kart: dynamics.Kart
) -> NonlinearKart | None:
    """The nonlinear model's kart of one chunk, when a figure of the plan needs it.

    Raises
    ------
    InputError
        When the config lacks what the nonlinear model needs, naming all it lacks.
    """
    if not any(FIGURES[name].nonlinear for name in plan.figures):
        return None
    from kartcli.inputs.nonlinear_kart import nonlinear_kart_of

    used, tyres = _keys(plan, config, columns)
    where = {key: origin.where for key, origin in config.origins.items()}
    where |= {
        a.name: plan.spelling("vary", key=a.name) for a in plan.axes if a.name in NUMERIC_SPECS
    }
    return nonlinear_kart_of(kart, used, tyres, config.source, where)


def _karts(plan: Plan, config: KartConfig, columns: dict[str, Array]) -> dict[str, dynamics.Kart]:
    """The kart (and ordinary) arrays for one chunk of grid points."""
    used, tyres = _keys(plan, config, columns)
    try:
        kart, _ = kart_of(used, tyres, config.differential)
    except dynamics.ParameterError as error:
        varied = [a.name for a in plan.axes if a.name in NUMERIC_SPECS]
        if TYRE_KEY.get(error.key) in varied:
            error = dynamics.ParameterError(TYRE_KEY[error.key], error.rule)
        if error.key in varied:
            where = plan.spelling("vary", key=error.key)
        elif varied:
            where = f"{config.source} with {plan.spelling('vary')} {', '.join(varied)}: {error.key}"
        else:
            where = f"{config.source}: {error.key}"
        raise InputError(f"{where}: {error.rule}") from None
    karts = {"kart": kart, "ordinary": kart.ordinary()}
    return {m: karts[m] for m in plan.models}


class Tally:
    """What the warnings need to know of every chunk evaluated: the largest
    |steer_angle| and |intercept| (small-angle range), and the points at or
    above each vehicle's critical speed where a figure of the steady turn was
    evaluated."""

    def __init__(self, plan: Plan) -> None:
        steady = [n for n in plan.figures if FIGURES[n].of_steady_turn(plan.manoeuvre)]
        self.unreachable = UnreachableTurns(values_of(steady)) if steady else None
        transients = [n for n in plan.figures if FIGURES[n].transient]
        self.missing = (
            NoSteadyState(f"the {values_of(transients)} are empty there") if transients else None
        )
        self.largest: dict[str, float] = {}

    def peak(self, name: str, column: Array) -> None:
        """Keep the largest |value| of ``column`` (SI, NaN ignored) under ``name``."""
        if len(column):
            peak = float(np.nanmax(np.abs(column), initial=0.0))
            self.largest[name] = max(self.largest.get(name, 0.0), peak)

    def warnings(self) -> list[str]:
        """Every warning of the chunks evaluated: beyond the critical speed, then outside
        the small-angle range."""
        found = self.unreachable.warnings() if self.unreachable else []
        found += self.missing.warnings() if self.missing else []
        return found + small_angle_warnings(
            self.largest.get("steer_angle", 0.0), self.largest.get("intercept", 0.0)
        )


def chunks(plan: Plan, config: KartConfig, tally: Tally) -> Iterator[dict[str, Array]]:
    """Columns of the output rows, chunk by chunk: varied values, then figures (SI).

    Rows run point by point with the models interleaved; the ``model`` column
    holds each row's index into ``plan.models``; a missing figure is NaN.
    ``tally`` collects what the warnings need.
    """
    n_models = len(plan.models)
    for flat, grid in _grid_chunks(plan):
        karts = _karts(plan, config, grid)
        for model, kart in karts.items():
            where = f"{config.label} ({model})"
            if tally.unreachable is not None:
                tally.unreachable.add(where, kart, grid["speed"], radius=_radius(grid))
            if tally.missing is not None:
                tally.missing.add(where, kart, grid["speed"])
        columns: dict[str, Array] = {
            name: np.repeat(values, n_models) for name, values in grid.items()
        }
        columns["model"] = np.tile(np.arange(n_models, dtype=np.uint8), len(flat))
        # the ordinary counterpart has no nonlinear model
        nonlinear = _nonlinear(plan, config, grid, karts["kart"]) if "kart" in karts else None
        evaluations = [
            Evaluation(kart, grid, plan.manoeuvre, plan.test, nonlinear if m == "kart" else None)
            for m, kart in karts.items()
        ]
        for name in plan.figures:
            try:
                per_model = [
                    np.broadcast_to(FIGURES[name].compute(e), flat.shape) for e in evaluations
                ]
            except NotComputableError as error:  # the nonlinear solver stalled: say where
                raise NotComputableError(f"{config.source}: {name}: {error}") from None
            column = per_model[0] if n_models == 1 else np.stack(per_model, axis=1).reshape(-1)
            if column.dtype.kind == "f" and not np.isfinite(column).all():
                # a figure that overflows for an extreme kart is missing, like one
                # that does not exist: never inf in the output
                column = np.where(np.isfinite(column), column, np.nan)
            columns[name] = column
        for name in ("steer_angle", "intercept"):
            if name in columns:
                tally.peak(name, columns[name])
        yield columns


def _radius(grid: dict[str, Array]) -> Array | None:
    """The turn radius of each point where the grid fixes it (a clutch slips in tight turns)."""
    if "radius" in grid:
        return grid["radius"]
    if "speed" in grid and "lateral_acceleration" in grid:
        with np.errstate(divide="ignore"):
            return np.asarray(grid["speed"] ** 2 / grid["lateral_acceleration"])
    return None


def fit(plan: Plan, configs: list[KartConfig]) -> Plan:
    """The plan with the figures every config's differential can compute on its grid.

    A viscous coupling or a clutch bends or kinks the handling line, and some
    figures then need a point on it (docs/model.md, "Gradients along a curved
    line"). Each figure is tried on the first grid point of each config: a
    figure named with ``--figures`` that cannot be computed is an error naming
    the variable to vary; one taken by default is left out.

    Raises
    ------
    NotComputableError
        For a figure named with ``--figures`` that needs another ``--vary``.
    """
    _flat, grid = next(_grid_chunks(plan))
    first = {name: values[:1] for name, values in grid.items()}
    kept = []
    for name in plan.figures:
        problem = next((p for c in configs if (p := _cannot(plan, name, c, first))), None)
        if problem is None:
            kept.append(name)
        elif plan.explicit:
            raise NotComputableError(f"{plan.spelling('figures', key=name)}: {problem}")
    return replace(plan, figures=tuple(kept))


def _cannot(plan: Plan, name: str, config: KartConfig, first: dict[str, Array]) -> str | None:
    """Why a figure cannot be computed for a config on this grid; None when it can. A
    config that lacks the nonlinear model's keys for a limit figure is refused here,
    before any work."""
    karts = _karts(plan, config, first)
    if FIGURES[name].nonlinear and "kart" in karts:
        _nonlinear(plan, config, first, karts["kart"])
    for kart in karts.values():
        try:
            FIGURES[name].compute(Evaluation(kart, first, plan.manoeuvre))
        except dynamics.OperatingPointError as error:
            return (
                f"{config.label}: {error}; add {plan.spelling.entry('vary', error.needs[0], '...')}"
            )
    return None


def _grid_chunks(plan: Plan) -> Iterator[tuple[Array, dict[str, Array]]]:
    """Flat indices and the varied values at them, a chunk at a time."""
    total = plan.points
    size = CHUNK_POINTS[plan.fmt]
    for start in range(0, total, size):
        flat = np.arange(start, min(start + size, total))
        index = np.unravel_index(flat, plan.shape) if plan.axes else ()
        yield flat, {a.name: a.values.take(i) for a, i in zip(plan.axes, index, strict=True)}


def validate(plan: Plan, config: KartConfig) -> None:
    """Build every chunk's karts once, so bad combinations fail before output starts."""
    for axis in plan.axes:  # a coefficient of a block the config gives
        if axis.name in COEFFICIENT_KEYS:
            coefficient_of(
                axis.name, config.tyres, config.source, plan.spelling("vary", key=axis.name)
            )
    if any(a.name in NUMERIC_SPECS for a in plan.axes):
        for _flat, grid in _grid_chunks(plan):
            _karts(plan, config, grid)


def frame(plan: Plan, configs: list[KartConfig]) -> tuple[Any, list[str]]:
    """The whole sweep as one polars DataFrame (names as text, NaN as null), and its warnings."""
    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    for config in configs:
        validate(plan, config)
    plan = fit(plan, configs)
    tally = Tally(plan)
    finish = finishing(plan, configs, "parquet")
    parts = [part.select(finish) for part in frames(plan, configs, lambda _rows: None, tally)]
    return pl.concat(parts), tally.warnings()


def frames(
    plan: Plan,
    configs: list[KartConfig],
    advance: Callable[[int], None],
    tally: Tally,
) -> Iterator[Any]:
    """The chunks as polars frames of numbers, ``config`` and ``model`` as indices.

    ``tally`` as for :func:`chunks`.
    """
    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    n_models = len(plan.models)
    for index, config in enumerate(configs):
        for columns in chunks(plan, config, tally):
            raise_if_stopped()  # a Ctrl-C swallowed by a callback stops at the next chunk
            rows = len(columns["model"])
            yield pl.DataFrame({"config": np.full(rows, index, dtype=np.uint32), **columns})
            advance(rows // n_models)


def warnings(plan: Plan, configs: list[KartConfig]) -> list[str]:
    """The warnings :func:`run` would give, found without writing anything (for
    ``--strict``, which must refuse before the first row): the grid is walked
    once more, evaluating only what the warnings need."""
    for config in configs:
        validate(plan, config)
    tally = Tally(plan)
    needed = replace(plan, figures=tuple(n for n in plan.figures if FIGURES[n].small_angle))
    for config in configs:
        for _columns in chunks(needed, config, tally):
            pass
    return tally.warnings()


def finishing(
    plan: Plan, configs: list[KartConfig], fmt: str, columns: Sequence[str] | None = None
) -> list[Any]:
    """The expressions of :func:`finish` for the rows of a sweep's frames, in the order
    of ``columns`` (``--columns``) or the plan's."""
    names = {"config": [config.label for config in configs], "model": list(plan.models)}
    return finish(columns or plan.columns, names, fmt, exact=plan.booleans)


def finish(
    columns: Sequence[str], names: dict[str, list[str]], fmt: str, exact: Collection[str] = ()
) -> list[Any]:
    """Polars expressions turning frames of numbers into output rows of ``columns``.

    The columns in ``names`` hold indices into their list, which become the names; NaN
    becomes null (an empty CSV field, JSON null, a Parquet null) in every other column
    but those ``exact`` (booleans, integers). For CSV and JSON the names are an Enum
    column, whose text polars writes faster than a String column's (a 10^6-point CSV
    sweep: 4-8 % less CPU); Parquet keeps plain strings for its readers.
    """
    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    finished = []
    for name in columns:
        column = pl.col(name)
        if name in names:
            text = pl.String if fmt == "parquet" else pl.Enum(list(dict.fromkeys(names[name])))
            column = column.replace_strict(dict(enumerate(names[name])), return_dtype=text)
        elif name not in exact:
            column = column.fill_nan(None)
        finished.append(column.alias(name))
    return finished


def table(plan: Plan, configs: list[KartConfig]) -> Result:
    """The sweep as one :class:`Result` for a table."""
    for config in configs:
        validate(plan, config)
    plan = fit(plan, configs)
    rows: list[dict[str, Value]] = []
    tally = Tally(plan)
    for config in configs:
        for columns in chunks(plan, config, tally):
            for i in range(len(columns["model"])):
                row: dict[str, Value] = {"config": config.label}
                row.update({n: clean(columns[n][i]) for n in plan.columns[1:]})
                row["model"] = plan.models[int(columns["model"][i])]
                rows.append(row)
    return Result("Sweep", plan.columns, rows, warnings=tally.warnings())
