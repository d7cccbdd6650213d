"""``kartcli check``: setups against a requirements file, a gate for CI.

The requirements file is read and checked whole by :mod:`kartcli.analysis.requirements`
before anything is computed. Each requirement is evaluated once for all the
configs together (their karts stacked into one array kart, over all its
operating values), for each model it names. A figure that does not exist is
judged by what its absence means (:class:`kartcli.analysis.figures.Absence`).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NamedTuple

import typer

from kartcli.analysis.result import Result, Value
from kartcli.analysis.verdicts import CHECK_COLUMNS as CHECK_COLUMNS
from kartcli.analysis.verdicts import Checked, Verdict
from kartcli.cli.options import (
    Columns,
    FormatOption,
    Output,
    Sets,
    Strict,
    Warnings,
    destination,
    load,
)
from kartcli.errors import CheckFailed, InputError, OutputError
from kartcli.manoeuvre import OPERATING_DIMENSIONS

if TYPE_CHECKING:
    from kartcli.analysis.requirements import Spec
    from kartcli.inputs.karts import KartConfig

#: Failing values a one-line message lists before "and N more".
LISTED = 5


def command(
    spec: Annotated[
        str,
        typer.Argument(
            metavar="SPEC", help="Requirements file (YAML): configs and the requirements they meet."
        ),
    ],
    junit: Annotated[
        Path | None,
        typer.Option(
            "--junit",
            metavar="FILE",
            help="Also write the results as JUnit XML, a test suite per config (complete or "
            "not at all); for a bad requirements file, config or option, an error per problem.",
            show_default=False,
        ),
    ] = None,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Check configs against the requirements of SPEC: exit 0 when all hold, 4 when any fails.

    One row per config, requirement, model and operating value (SI); the
    table shows a line per requirement and config with its worst value. With
    GITHUB_ACTIONS=true, each failure is also a workflow error annotation on
    the requirement's line, and each problem of a bad requirements file or
    config on its line. Exit 2 for a bad requirements file, config or option:
    nothing was computed, and only the --junit report was written.
    """
    from kartcli.analysis.requirements import read_spec
    from kartcli.cli import github
    from kartcli.cli.destination import check_distinct, check_output_path, write_text
    from kartcli.cli.writers import emit

    if junit is not None:
        check_output_path(junit, "--junit")
    check_distinct(("-o", output), ("--junit", junit))
    try:
        out = destination("check", fmt, output, columns, strict)
        parsed = read_spec(spec, warn=lambda message: out.warn([message]))
        loaded: list[KartConfig] = []
        checked = judge(parsed, _configs(parsed, sets, out.warn, loaded))
        emit(checked.result, out, configs=loaded)
    except InputError as error:
        # a CI job's report step always has a report to publish: the problems, as errors
        problems = _problems(spec, error)
        if github.active():
            for problem in problems:
                github.annotate(problem.file, problem.line, problem.title, problem.text)
        if junit is not None:
            try:
                write_text(problems_report(spec, problems), junit, "--junit")
            except OutputError as unwritten:  # the problems are still told, then why no report
                raise OutputError(f"{error}\n{unwritten}") from None
        raise
    if junit is not None:
        write_text(junit_report(parsed, checked), junit, "--junit")
    failed = [v for v in checked.verdicts if not v.passed]
    if github.active():
        for verdict in failed:
            title = f"{verdict.config}: {verdict.requirement.name}"
            github.annotate(spec, verdict.requirement.line, title, message(verdict))
    if failed:
        listed = "; ".join(f"{v.config}: {v.requirement.name}" for v in failed[:LISTED])
        more = f"; and {len(failed) - LISTED} more" if len(failed) > LISTED else ""
        raise CheckFailed(f"check: {len(failed)} of {len(checked.verdicts)} failed: {listed}{more}")


def _configs(
    spec: Spec, sets: list[str] | None, warn: Warnings, loaded: list[KartConfig]
) -> list[KartConfig]:
    """Every config the file names, with ``--set``, each added to ``loaded`` as it is
    loaded; the problems of all of them at once (:class:`BadConfigs`)."""
    from kartcli.inputs.karts import distinct_labels

    problems: dict[str, Problem] = {}  # by the line printed: a --set problem is one for all
    for name in spec.configs:
        try:
            loaded += load([name], sets, warn=warn)
        except InputError as error:
            for problem in _located(error, name, _config_file(name), BAD_CONFIG):
                of = problem._replace(config=name) if problem.file else problem
                problems.setdefault(problem.printed, of)
    if problems:
        raise BadConfigs(list(problems.values()))
    return distinct_labels(loaded)


def _config_file(name: str) -> str | None:
    """The file of a config as the requirements file names it (a shipped one's too)."""
    from kartcli.inputs.karts import resolve

    try:
        return str(resolve(name))
    except InputError:
        return None


# -- what went wrong before anything was computed -------------------------------------------

BAD_SPEC, BAD_CONFIG, BAD_INPUT = (
    "kartcli check: bad requirements file",
    "kartcli check: bad config",
    "kartcli check: bad input",
)


class Problem(NamedTuple):
    """One problem that stopped a check, with where it is, for CI."""

    printed: str  #: the line kartcli prints for it (after ``kartcli: error:``)
    text: str  #: what is wrong, without the file and line an annotation gives apart
    file: str | None  #: the file it is in; None for an option
    line: int | None  #: its line in ``file``, where known
    title: str  #: what kind of problem: :data:`BAD_SPEC`, :data:`BAD_CONFIG` or :data:`BAD_INPUT`
    config: str | None = None  #: the config it is in, as named; None for the requirements file


class BadConfigs(InputError):
    """Every problem of the configs a requirements file names, one line each."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("\n".join(problem.printed for problem in problems))


def _problems(spec: str, error: InputError) -> list[Problem]:
    """The problems of an error that stopped ``check`` before it computed anything."""
    from kartcli.analysis.requirements import SpecError

    if isinstance(error, BadConfigs):
        return error.problems
    if isinstance(error, SpecError):
        return [
            Problem(printed, message, spec, line, BAD_SPEC)
            for printed, (line, message) in zip(error.lines(), error.problems, strict=True)
        ]
    return _located(error, spec, spec, BAD_SPEC)


def _located(error: InputError, name: str, file: str | None, title: str) -> list[Problem]:
    """The lines of an error, each a problem of ``file`` when it names it as ``name``
    (``FILE: …``, ``FILE:LINE:COLUMN: …``), on its line where the error knows it; any
    other (an option's) a problem of the command line, :data:`BAD_INPUT`."""
    lines = str(error).splitlines() or [""]
    place = re.compile(rf"{re.escape(name)}(?::\d+)*: ")
    found = []
    for printed in lines:
        named = place.match(printed)
        if named and file is not None:
            line = error.places.get(printed)
            found.append(Problem(printed, printed[named.end() :], file, line, title))
        else:
            found.append(Problem(printed, printed, None, None, BAD_INPUT))
    return found


def rows(spec: Spec, configs: list[KartConfig]) -> Result:
    """A row per config, requirement, model and operating point (SI)."""
    return judge(spec, configs).result


def judge(spec: Spec, configs: list[KartConfig]) -> Checked:
    """Every requirement on every config (:func:`kartcli.analysis.verdicts.judge`), laid out
    as a line per requirement and config."""
    from kartcli.analysis import verdicts

    checked = verdicts.judge(spec, configs)
    result = checked.result
    result.layout = lambda colour: _table(result, checked.verdicts, colour=colour)
    return checked


# -- what people read: the table, the failure messages --------------------------------------


def _table(result: Result, verdicts: list[Verdict], *, colour: bool) -> str:
    """A line per config, requirement and model: the worst value and where it is.

    The model column is left out when every requirement is of the kart alone,
    the condition column when every requirement's name is made of its fields
    (and so says it).
    """
    from rich.text import Text

    from kartcli.analysis.requirements import condition, default_name
    from kartcli.cli.render import WIDTH, fitted_text
    from kartcli.inputs.columns import KEY

    requirements = {id(v.requirement): v.requirement for v in verdicts}.values()
    models = any(r.models != ("kart",) for r in requirements)
    conditions = any(r.name != default_name(r) for r in requirements)
    # (header, shown, rank: what a narrow terminal gives up first, see kartcli.cli.render.fit)
    columns = [
        (name, rank)
        for name, shown, rank in (
            ("config", True, KEY),
            ("requirement", True, KEY),
            ("model", models, 2),
            ("condition", conditions, 0),
            ("value (worst)", True, 1),
            ("at", True, 1),
            ("result", True, KEY),
        )
        if shown
    ]
    lines: list[list[str | Text]] = []
    for verdict in verdicts:
        for model, row in verdict.worst.items():
            model_rows = [r for r in verdict.rows if r["model"] == model]
            failing = sum(not r["passed"] for r in model_rows)
            if failing:
                of = f" at {failing} of {len(model_rows)} points" if len(model_rows) > 1 else ""
                outcome = Text(f"FAILED{of}", style="bold red")
            else:
                outcome = Text("passed", style="green")
            # a yes/no figure that holds everywhere has no worst point: it holds over the span
            at = (
                _span(model_rows) if isinstance(row["value"], bool) and not failing else _point(row)
            )
            if verdict.requirement.lap is not None:
                at = f"lap {verdict.requirement.lap}"
            cells: list[str | Text] = [verdict.config, verdict.requirement.name]
            cells += [model] if models else []
            cells += [condition(verdict.requirement)] if conditions else []
            cells += [_value(row), at or "—", outcome]
            lines.append(cells)
    return fitted_text(
        result.title,
        [name for name, _ in columns],
        lines,
        names=[name for name, _ in columns],
        ranks=[rank for _, rank in columns],
        right=[False] * len(columns),
        notes=result.notes,
        colour=colour,
        width=WIDTH.get(),
    )


def _span(rows: list[dict[str, Value]]) -> str:
    """``speed 18–144 km/h``: the operating values of rows, from lowest to highest."""
    from kartcli.analysis.requirements import shown

    spans = []
    for name in OPERATING_DIMENSIONS:
        given = [v for r in rows if isinstance(v := r[name], float)]
        if given:
            low, high = shown(name, min(given)), shown(name, max(given))
            if low == high:
                spans.append(f"{name} {low}")
            else:
                unit = f" {low.rpartition(' ')[2]}" if low and " " in low else ""
                spans.append(f"{name} {str(low).removesuffix(unit)}–{high}")
    return ", ".join(spans)


def _value(row: dict[str, Value]) -> str:
    """The row's value as tables show it, with why it is missing or cannot count."""
    from kartcli.analysis.requirements import shown

    note = row["note"]
    value = row["value"]
    if value is None:
        return str(note) if note else "none"
    text = shown(str(row["figure"]), value)
    return f"{text}; {note}" if note else str(text)


def _point(row: dict[str, Value]) -> str:
    """``speed 54 km/h``: the operating point of a row in table units."""
    from kartcli.analysis.requirements import shown

    return ", ".join(
        f"{name} {shown(name, v)}"
        for name in OPERATING_DIMENSIONS
        if isinstance(v := row[name], float)
    )


def message(verdict: Verdict) -> str:
    """One line for a failed requirement: the failing values, the limits, their units."""
    from kartcli.analysis.requirements import condition

    requirement = verdict.requirement
    failed = verdict.failed
    several_models = len(requirement.models) > 1
    got = []
    lap = requirement.lap
    for row in failed[:LISTED]:
        where = _point(row)
        text = _value(row) + (f" at {where}" if where else "")
        text += f" on lap {lap}" if lap is not None else ""
        got.append(text + (f" ({row['model']})" if several_models else ""))
    points = len(verdict.rows)
    more = f", and {len(failed) - LISTED} more" if len(failed) > LISTED else ""
    of = f" of {' and '.join(requirement.models)}" if several_models else ""
    count = f" ({len(failed)} of {points} points{of})" if points > 1 else ""
    required = condition(requirement).removeprefix("= ")
    return f"{requirement.figure} must be {required}; got {', '.join(got)}{more}{count}"


def _details(spec: Spec, verdict: Verdict) -> str:
    """Where the requirement is, then every failing point on a line of its own, in table
    units and SI. (The JUnit schema CI tools validate against has no line attribute.)"""
    from kartcli.analysis.requirements import condition

    lines = [f"{spec.source}:{verdict.requirement.line}: {verdict.requirement.name}"]
    lap = verdict.requirement.lap
    for row in verdict.failed:
        where = _point(row) or (f"lap {lap}" if lap is not None else "")
        value = row["value"]
        si = f" ({value!r} {row['unit']})".replace(" )", ")") if isinstance(value, float) else ""
        lines.append(
            f"{verdict.config} ({row['model']}){' at ' + where if where else ''}: "
            f"{row['figure']} {_value(row)}{si}; required {condition(verdict.requirement)}"
        )
    return "\n".join(lines) + "\n"


# -- what CI reads: JUnit XML and GitHub annotations ----------------------------------------


def junit_report(spec: Spec, checked: Checked) -> str:
    """JUnit XML: a test suite per config, a test case per requirement."""
    from kartcli.cli.junit import Failure, TestCase, TestSuite, to_xml

    suites: dict[str, TestSuite] = {}
    for verdict in checked.verdicts:
        suite = suites.get(verdict.config)
        if suite is None:
            properties = {"config": verdict.source, "requirements": spec.source}
            suite = suites[verdict.config] = TestSuite(verdict.config, [], spec.source, properties)
        failure = None
        if not verdict.passed:
            failure = Failure(message(verdict), _details(spec, verdict), "requirement not met")
        suite.cases.append(
            TestCase(verdict.requirement.name, verdict.config, verdict.time, failure)
        )
    return to_xml(f"kartcli check {spec.source}", list(suites.values()))


def problems_report(spec: str, problems: list[Problem]) -> str:
    """JUnit XML for a check that stopped before computing anything: a test case per
    problem, with an ``error``, in a suite per config it stopped (the requirements
    file's for the rest), each with its file and line."""
    from kartcli.cli.junit import Failure, TestCase, TestSuite, to_xml

    suites: dict[str, TestSuite] = {}
    for problem in problems:
        # a config's suite is named as a passing run names it, by the file's stem
        name = Path(problem.config).stem if problem.config else spec
        suite = suites.get(name)
        if suite is None:
            properties = {"config": problem.config} if problem.config else {}
            file = problem.file if problem.config else spec
            suite = TestSuite(name, [], file, properties | {"requirements": spec})
            suites[name] = suite
        place = f"{problem.file}:{problem.line}" if problem.line else problem.file
        details = f"{place}: {problem.text}\n" if place else f"{problem.text}\n"
        kind = problem.title.removeprefix("kartcli check: ")
        error = Failure(problem.text, details, kind)
        suite.cases.append(TestCase(problem.printed, name, 0.0, error=error))
    return to_xml(f"kartcli check {spec}", list(suites.values()))
