"""Setups judged against requirements: a row per config, requirement, model and point.

``kartcli check`` and :func:`kartcli.check` take their verdicts from here. Each
requirement (:mod:`kartcli.analysis.requirements`) is evaluated once for all the
configs together (their karts stacked into one array kart, over all its operating
values), for each model it names. A figure that does not exist is judged by what its
absence means (:class:`kartcli.analysis.figures.Absence`). A figure of a logged lap
(:data:`kartcli.analysis.figures.LAP_FIGURES`) is each config's replay of the lap
(:mod:`kartcli.analysis.replay`, as ``kartcli replay`` gives it), one point, each lap
replayed once per config and model however many requirements name it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from kartcli.analysis.result import Result, Value
from kartcli.errors import InputError
from kartcli.manoeuvre import OPERATING_DIMENSIONS

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli.analysis.requirements import Requirement, Spec
    from kartcli.dynamics import Kart
    from kartcli.dynamics.nonlinear import NonlinearKart
    from kartcli.inputs.karts import KartConfig

#: The operating variables come from kartcli.manoeuvre, so that one added there
#: (with its column) is a field of requirements and a column here.
CHECK_COLUMNS = (
    "config",
    "requirement",
    "figure",
    "model",
    "manoeuvre",
    *OPERATING_DIMENSIONS,
    "value",
    "unit",
    "min",
    "max",
    "equals",
    "passed",
    "note",
)


@dataclass
class Verdict:
    """One requirement for one config: its rows (every model and point) and the worst of each
    model's, the value nearest to failing or furthest past its limit."""

    config: str
    source: str  #: the config as named
    requirement: Requirement
    rows: list[dict[str, Value]]
    worst: dict[str, dict[str, Value]]  #: model → row
    time: float  #: s: this config's share of the requirement's evaluation

    @property
    def failed(self) -> list[dict[str, Value]]:
        """The rows (models and operating points) that do not meet the requirement."""
        return [row for row in self.rows if not row["passed"]]

    @property
    def passed(self) -> bool:
        """Whether every row meets the requirement."""
        return all(row["passed"] for row in self.rows)


@dataclass
class Checked:
    """What ``check`` found: the rows of every requirement, and the verdict of each on each
    config."""

    result: Result
    verdicts: list[Verdict]  #: config by config, requirements in file order


def rows(spec: Spec, configs: list[KartConfig]) -> Result:
    """A row per config, requirement, model and operating point (SI)."""
    return judge(spec, configs).result


def judge(spec: Spec, configs: list[KartConfig]) -> Checked:
    """Every requirement on every config: one array evaluation per requirement and model."""
    import time

    from kartcli.limits import MAX_CHECK_ROWS

    total = len(configs) * sum(len(r.models) * r.points for r in spec.requirements)
    if total > MAX_CHECK_ROWS:
        raise InputError(
            f"{spec.source}: {total:,} rows (configs × models × operating points); at most "
            f"{MAX_CHECK_ROWS:,} allowed: use coarser ranges, or kartcli sweep for a sweep"
        )
    # configs with one differential stack into one kart of arrays; a differential is one
    # per kart, so each is judged apart and its rows put back in the configs' order
    groups: dict[str, list[int]] = {}
    for i, config in enumerate(configs):
        groups.setdefault(config.kart.differential.value, []).append(i)
    stacks = {kind: _stacked([configs[i].kart for i in at]) for kind, at in groups.items()}
    by_config: list[list[Verdict]] = [[] for _ in configs]
    replayed: dict[tuple[int, int, bool, int], dict[str, float]] = {}
    for requirement in spec.requirements:
        started = time.perf_counter()
        if requirement.log is not None:
            judged = {"kart": _lap_points(requirement, configs, replayed)}
        else:
            judged = {
                model: _merged(
                    [
                        (
                            at,
                            _judged_group(
                                requirement, stacks[kind], model, [configs[i] for i in at]
                            ),
                        )
                        for kind, at in groups.items()
                    ],
                    len(configs),
                )
                for model in requirement.models
            }
        share = (time.perf_counter() - started) / len(configs)
        for c, config in enumerate(configs):
            found: list[dict[str, Value]] = []
            worst = {}
            for model, points in judged.items():
                model_rows = _rows(config.label, requirement, model, points, c)
                worst[model] = model_rows[int(points.margin[c].argmin())]
                found += model_rows
            by_config[c].append(
                Verdict(config.label, config.source, requirement, found, worst, share)
            )
    verdicts = [verdict for group in by_config for verdict in group]
    rows = [row for verdict in verdicts for row in verdict.rows]
    result = Result(
        f"Requirements of {spec.source}",
        CHECK_COLUMNS,
        rows,
        notes=[_summary(verdicts, len(configs), len(spec.requirements))],
        warnings=_beyond_small_angles(rows),
    )
    return Checked(result, verdicts)


def _beyond_small_angles(rows: list[dict[str, Value]]) -> list[str]:
    """The warnings of a steer angle or a slip-angle difference (the handling-line
    intercept) beyond the small-angle range of the model, as sweep gives them."""
    from kartcli.analysis.figures import FIGURES
    from kartcli.analysis.result import largest_magnitude
    from kartcli.analysis.validity import small_angle_warnings

    angles = [
        r for r in rows if str(r["figure"]) in FIGURES and FIGURES[str(r["figure"])].small_angle
    ]
    return small_angle_warnings(
        largest_magnitude(rows, "steer_angle"), largest_magnitude(angles, "value")
    )


def _stacked(karts: list[Kart]) -> Kart:
    """The karts, of one differential, as one kart of column arrays (config i in row i),
    broadcasting over points."""
    import dataclasses

    import numpy as np

    from kartcli.dynamics import Kart

    return Kart(
        **{
            f.name: np.array([float(getattr(k, f.name)) for k in karts])[:, np.newaxis]
            for f in dataclasses.fields(Kart)
            if f.name != "differential"
        },
        differential=karts[0].differential,
    )


def _judged_group(
    requirement: Requirement, kart: Kart, model: str, configs: list[KartConfig]
) -> _Points:
    """:func:`_judged` for configs of one differential; a figure their differential cannot
    give without a point on its handling line is a one-line error naming them."""
    from kartcli import dynamics
    from kartcli.analysis.figures import FIGURES

    nonlinear = None  # the limit figures' nonlinear karts: the kart's, none for the ordinary
    if model == "kart" and FIGURES[requirement.figure].nonlinear:
        from kartcli.inputs.nonlinear_kart import nonlinear_kart, stacked

        nonlinear = stacked([nonlinear_kart(config) for config in configs])
    try:
        vehicle = kart if model == "kart" else kart.ordinary()
        return _judged(requirement, vehicle, len(configs), nonlinear)
    except dynamics.OperatingPointError as error:
        names = ", ".join(c.label for c in configs)
        raise InputError(
            f"requirement {requirement.figure} on {names}: {error}; give it "
            f"lateral_acceleration and {requirement.manoeuvre.held}"
        ) from None


def _merged(parts: list[tuple[list[int], _Points]], n_configs: int) -> _Points:
    """The points of groups of configs (their indices, their points) in the configs' order."""
    import numpy as np

    if len(parts) == 1:
        return parts[0][1]
    first = parts[0][1]
    merged = {}
    for name in ("value", "passed", "margin", "notes"):
        columns = getattr(first, name).shape[1:]
        kind = np.result_type(*(getattr(points, name).dtype for _at, points in parts))
        array = np.empty((n_configs, *columns), dtype=kind)
        for at, points in parts:
            array[at] = getattr(points, name)
        merged[name] = array
    return _Points(first.grid, merged["value"], merged["passed"], merged["margin"], merged["notes"])


@dataclass
class _Points:
    """A requirement's figure for every config (rows) and operating point (columns)."""

    grid: dict[str, npt.NDArray[np.float64]]
    value: npt.NDArray[np.generic]  #: what the figure is (NaN where it does not exist)
    passed: npt.NDArray[np.bool_]
    margin: npt.NDArray[np.float64]  #: how far inside the limits; below zero when failing
    notes: npt.NDArray[np.object_]


def _judged(
    requirement: Requirement, kart: Kart, n_configs: int, nonlinear: NonlinearKart | None = None
) -> _Points:
    import numpy as np

    from kartcli import dynamics
    from kartcli.analysis.figures import FIGURES, Evaluation
    from kartcli.inputs.units import KMH

    figure = FIGURES[requirement.figure]
    grid = requirement.grid()
    evaluation = Evaluation(
        kart,
        {k: v[np.newaxis, :] for k, v in grid.items()},
        requirement.manoeuvre,
        nonlinear=nonlinear,
    )
    shape = (n_configs, requirement.points)
    computed = np.broadcast_to(np.asarray(figure.compute(evaluation)), shape)
    notes = np.full(shape, None, dtype=object)
    if figure.boolean:
        value = computed.astype(bool)
        passed = value == requirement.equals
        margin = np.where(passed, 0.0, -1.0)
    else:
        value = computed.astype(float)
        value = np.where(np.isfinite(value), value, np.nan)
        counted = value.copy()
        missing = np.isnan(value)
        if missing.any():
            for hit, absence in figure.explained(evaluation, missing):
                counted[hit] = absence.counts_as
                notes[hit] = _absent(requirement.figure, absence.reason, absence.counts_as)
                missing &= ~hit
            notes[missing] = "none (the figure does not exist here)"
        passed, margin = _within(requirement, counted)
    if figure.of_steady_turn(requirement.manoeuvre):
        # above the critical speed a steady turn exists on paper only (docs/model.md,
        # "Steady states beyond the critical speed"): nothing of it can be held to a limit
        beyond = ~np.broadcast_to(
            dynamics.steady_state_exists(kart, evaluation.grid["speed"]), shape
        )
        if beyond.any():
            u_cr = np.broadcast_to(np.asarray(dynamics.critical_speed(kart), dtype=float), shape)
            for c, p in zip(*np.nonzero(beyond), strict=True):
                notes[c, p] = (
                    f"no steady turn at or above the critical speed ({u_cr[c, p] * KMH:.4g} km/h)"
                )
            passed = passed & ~beyond
            margin = np.where(beyond, -np.inf, margin)
    return _Points(grid, value, passed, margin, notes)


def _within(
    requirement: Requirement, counted: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.float64]]:
    """Whether each value meets the requirement's min, max or equals, and by how much it is
    inside them (below zero when failing; NaN fails every condition)."""
    import numpy as np

    from kartcli.analysis.requirements import EQUALS_RTOL

    passed = np.ones(counted.shape, dtype=bool)
    margin = np.full(counted.shape, np.inf)
    with np.errstate(invalid="ignore"):
        if requirement.minimum is not None:
            passed &= counted >= requirement.minimum
            margin = np.minimum(margin, counted - requirement.minimum)
        if requirement.maximum is not None:
            passed &= counted <= requirement.maximum
            margin = np.minimum(margin, requirement.maximum - counted)
        if isinstance(requirement.equals, float):
            passed &= np.isclose(counted, requirement.equals, rtol=EQUALS_RTOL, atol=0.0)
            margin = np.where(passed, 0.0, -np.abs(counted - requirement.equals))
    margin = np.where(np.isnan(margin), np.where(passed, 0.0, -np.inf), margin)
    return np.asarray(passed), np.asarray(margin, dtype=float)


def _lap_points(
    requirement: Requirement,
    configs: list[KartConfig],
    replayed: dict[tuple[int, int, bool, int], dict[str, float]],
) -> _Points:
    """A lap figure of each config: its lap of the log replayed (kartcli.analysis.replay,
    the linear model or, for a nonlinear figure, the nonlinear steady state), one point;
    ``replayed`` keeps each config's figures of a lap for the requirements after."""
    import numpy as np

    from kartcli.analysis import replay as replaying
    from kartcli.analysis.figures import LAP_FIGURES

    log, lap = requirement.log, requirement.lap
    assert log is not None and lap is not None
    nonlinear = LAP_FIGURES[requirement.figure].nonlinear
    samples = None
    values = []
    for c, config in enumerate(configs):
        key = (id(log), lap, nonlinear, c)
        if key not in replayed:
            if samples is None:
                samples = replaying.path(log, [log.lap(lap)])
            if nonlinear:
                from kartcli.inputs.nonlinear_kart import nonlinear_kart

                equilibrium = replaying.nonlinear_replay(nonlinear_kart(config), samples)
                replayed[key] = replaying.nonlinear_lap_figures(samples, equilibrium)[lap]
            else:
                turn = replaying.replay(config.kart, samples)
                replayed[key] = replaying.lap_figures(samples, turn)[lap]
        values.append(replayed[key][requirement.figure])
    value = np.array(values, dtype=float)[:, np.newaxis]
    value = np.where(np.isfinite(value), value, np.nan)
    notes = np.full(value.shape, None, dtype=object)
    notes[np.isnan(value)] = "none (no sample of the lap has a steady turn)"
    passed, margin = _within(requirement, value)
    return _Points({}, value, passed, margin, notes)


def _absent(figure: str, reason: str, counts_as: float) -> str:
    import math

    from kartcli.analysis.requirements import shown

    if math.isnan(counts_as):
        return f"none ({reason})"
    infinite = {math.inf: "+∞", -math.inf: "−∞"}
    value = infinite.get(counts_as) or shown(figure, counts_as)
    return f"none ({reason}): counts as {value}"


def _rows(
    config: str, requirement: Requirement, model: str, points: _Points, c: int
) -> list[dict[str, Value]]:
    from kartcli.analysis.result import clean
    from kartcli.inputs.columns import COLUMNS

    fixed: dict[str, Value] = {
        "config": config,
        "requirement": requirement.name,
        "figure": requirement.figure,
        "model": model,
        "manoeuvre": requirement.manoeuvre.value if requirement.shows_manoeuvre else None,
        "unit": COLUMNS[requirement.figure].si_unit,
        "min": requirement.minimum,
        "max": requirement.maximum,
        "equals": requirement.equals,
    }
    grid = {name: values.tolist() for name, values in points.grid.items()}
    value, passed, notes = points.value[c].tolist(), points.passed[c].tolist(), points.notes[c]
    found = []
    for p in range(len(value)):
        row = dict(fixed)
        for name in OPERATING_DIMENSIONS:
            row[name] = grid[name][p] if name in grid else None
        row["value"] = clean(value[p])
        row["passed"] = bool(passed[p])
        row["note"] = notes[p]
        found.append({column: row[column] for column in CHECK_COLUMNS})
    return found


def _summary(verdicts: list[Verdict], n_configs: int, n_requirements: int) -> str:
    passed = sum(v.passed for v in verdicts)
    configs = f"{n_configs} config{'s' * (n_configs != 1)}"
    requirements = f"{n_requirements} requirement{'s' * (n_requirements != 1)}"
    return f"{passed} passed, {len(verdicts) - passed} failed ({configs} × {requirements})"
