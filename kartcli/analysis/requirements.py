"""Requirements files for ``kartcli check``: YAML in, checked requirements out.

A requirements file names the configs to check and the requirements each
must meet::

    configs: [reference, setups/*.yaml]   # shipped names, paths and globs, relative to this file
    requirements:
      - name: stable to top speed         # optional
        figure: stable                    # any figure of kartcli.analysis.figures.FIGURES
        speed: 5:40:1                     # the operating values the figure needs
        equals: true
      - figure: critical_speed
        min: 140 km/h
      - figure: rear_scrub_energy         # a figure of a logged lap (kartcli replay) …
        log: laps.csv                     # … of this log, relative to this file
        lap: best                         # best (default) or a lap number
        max: 12 kJ

Values are read as written, the way the command line reads them: the YAML is
composed into nodes and each scalar's own text is parsed, so ``5:40:1`` is a
range (YAML 1.1 would load it as the base-60 integer 20401) and ``1_000`` is
refused as it would be on the command line. Every problem of the file is
collected and reported at once, each on its line (:class:`SpecError`).
"""

from __future__ import annotations

import glob
import os
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

from kartcli.analysis.figures import FIGURE_LIST, FIGURES, LAP_FIGURES, SUFFIXES
from kartcli.errors import InputError, ModelWarning, choices, printable, suggest
from kartcli.inputs.columns import COLUMNS, parse_value, scaled
from kartcli.inputs.karts import (
    NOT_KARTS,
    NUMERIC_KEYS,
    no_shipped_config,
    read_text,
    shipped_config,
    yaml_node,
)
from kartcli.inputs.shipped import shipped_file
from kartcli.inputs.units import UnitError
from kartcli.inputs.values import checked_values
from kartcli.limits import MAX_POINTS
from kartcli.manoeuvre import OPERATING_DIMENSIONS, Manoeuvre, ModelChoice

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli.inputs.logs import Log

#: Every field a requirement may have, with what it is.
FIELDS = {
    "name": "how results name it (default: made from its fields)",
    "figure": "a figure of kartcli sweep",
    "model": "kart (default), ordinary or both",
    "manoeuvre": "constant-speed (default), constant-radius or constant-steer",
    **{
        name: "operating values the figure needs: a value, a list or a range"
        for name in OPERATING_DIMENSIONS
    },
    "min": "the least value allowed (inclusive), units allowed",
    "max": "the greatest value allowed (inclusive), units allowed",
    "equals": "the value required: true or false for a yes/no figure",
    "log": "a data-logger export, relative to this file: a lap figure's log",
    "lap": "best (default) or a lap number: a lap figure's lap of log",
}
#: The fields a lap figure takes (its speeds and curvatures are the log's).
LAP_FIELDS = ("name", "figure", "log", "lap", *("min", "max", "equals"))
#: The top-level keys of a requirements file.
SECTIONS = ("configs", "requirements")
CONDITIONS = ("min", "max", "equals")
#: Relative tolerance of ``equals`` for a numeric figure: a value converted
#: from a unit (36 km/h) still equals its SI value.
EQUALS_RTOL = 1e-9

_TAG = "tag:yaml.org,2002:"
#: Tags a plain YAML file resolves to; anything else was written as an explicit tag.
_PLAIN_TAGS = {f"{_TAG}{t}" for t in ("str", "int", "float", "bool", "null", "timestamp")}
_SEQ, _MAP = f"{_TAG}seq", f"{_TAG}map"
_BOOLEANS = {"yes": True, "no": False, "true": True, "false": False, "on": True, "off": False}


class Problem(NamedTuple):
    """One problem of a requirements file: its line (None for the whole file) and what."""

    line: int | None
    message: str


class SpecError(InputError):
    """Every problem of a requirements file, one line each (``FILE:LINE: message``)."""

    def __init__(self, source: str, problems: list[Problem]) -> None:
        self.source = source
        self.problems = problems
        super().__init__("\n".join(self.lines()))

    def lines(self) -> list[str]:
        """Each problem as a line ``FILE:LINE: message`` (``FILE: message`` without a line)."""
        return [
            f"{self.source}:{line}: {message}" if line else f"{self.source}: {message}"
            for line, message in self.problems
        ]


@dataclass(frozen=True)
class Requirement:
    """One checked requirement, values in SI.

    ``operating`` holds the values of each operating variable the figure
    needs; the requirement is judged on their cartesian product.
    ``written`` keeps the fields as the file wrote them, for names and messages.
    """

    index: int  #: 1-based position in the file
    line: int  #: line of the requirement in the file
    name: str
    figure: str
    models: tuple[str, ...]
    manoeuvre: Manoeuvre
    operating: dict[str, npt.NDArray[np.float64]]
    minimum: float | None = None
    maximum: float | None = None
    equals: float | bool | None = None
    #: whether the manoeuvre matters to the figure or was given (the ``manoeuvre`` column)
    shows_manoeuvre: bool = False
    written: dict[str, str] = field(default_factory=dict)
    #: a lap figure's log (kartcli.analysis.figures.LAP_FIGURES), read; None for the others
    log: Log | None = field(default=None, compare=False, repr=False)
    #: the number of the lap of ``log`` (``best`` resolved)
    lap: int | None = None

    def grid(self) -> dict[str, npt.NDArray[np.float64]]:
        """The operating points: each variable flattened over the cartesian product."""
        import numpy as np

        if not self.operating:
            return {}
        mesh = np.meshgrid(*self.operating.values(), indexing="ij")
        return {name: m.reshape(-1) for name, m in zip(self.operating, mesh, strict=True)}

    @property
    def points(self) -> int:
        """The operating points it is judged at: the size of :meth:`grid`'s product."""
        count = 1
        for given in self.operating.values():
            count *= len(given)
        return count


@dataclass(frozen=True)
class Spec:
    """A checked requirements file: the configs to load and the requirements."""

    source: str  #: the file as named
    configs: tuple[str, ...]  #: arguments for kartcli.inputs.karts.load_kart
    requirements: tuple[Requirement, ...]


def read_spec(source: str, warn: Callable[[str], None] | None = None) -> Spec:
    """Read and check a requirements file; ``warn`` is told of each implausible bare value
    (``speed: 150`` read as m/s) as it is read (default: a :class:`ModelWarning`).

    Raises
    ------
    InputError
        When the file cannot be read or is not YAML (one problem).
    SpecError
        With every problem of the file, each on its line.
    """
    path = Path(source)
    if not path.exists():
        path = shipped_file(source) or path  # an example of the documentation, or the shipped one
    if not path.is_file():
        what = "is not a file" if path.exists() else "no such file"
        raise InputError(f"{source}: {what}; expected a YAML requirements file")
    node = yaml_node(source, read_text(source, path, "requirements file"))
    reader = _Reader(source, path, warn or _model_warning)
    spec = reader.spec(node)
    if reader.problems or spec is None:
        raise SpecError(source, sorted(reader.problems, key=lambda p: p.line or 0))
    return spec


def _model_warning(message: str) -> None:
    import warnings

    warnings.warn(message, ModelWarning, stacklevel=4)


class _Reader:
    """Collects a file's problems while reading it."""

    def __init__(self, source: str, path: Path, warn: Callable[[str], None]) -> None:
        self.source = source
        self.path = path
        self.warn = warn
        self.problems: list[Problem] = []
        self.logs: dict[str, Log] = {}  #: the logs read, by their real path

    def problem(self, node: Any, message: str) -> None:
        self.problems.append(Problem(_line(node) if node is not None else None, message))

    # -- the file ------------------------------------------------------------------------

    def spec(self, node: Any) -> Spec | None:
        if node is None:
            self.problem(None, "file is empty; expected 'configs' and 'requirements'")
            return None
        if self._kart_file(node):
            return None
        self._plain(node)
        if node.tag != _MAP:
            kind = "a list" if node.tag == _SEQ else "a single value"
            self.problem(node, f"top level is {kind}; expected 'configs' and 'requirements'")
            return None
        sections = self._fields(node, SECTIONS, "unknown key", "a requirements file has")
        for section in SECTIONS:
            if section not in sections:
                self.problem(
                    None, f"no '{section}'; a requirements file has {' and '.join(SECTIONS)}"
                )
        configs = self._configs(sections["configs"][1]) if "configs" in sections else []
        requirements = (
            self._requirements(sections["requirements"][1]) if "requirements" in sections else []
        )
        return Spec(self.source, tuple(configs), tuple(requirements))

    def _kart_file(self, node: Any) -> bool:
        """Whether the file is a kart file given for a requirements file (a kart's numbers,
        ``mass`` or ``wheelbase``, and no section), told in one problem that shows what a
        requirements file is."""
        if node.tag != _MAP:
            return False
        keys = {key.value for key, _value in node.value if key.tag == f"{_TAG}str"}
        if keys & set(SECTIONS) or not keys & set(NUMERIC_KEYS):
            return False
        shipped = shipped_config(self.path.stem)
        config = (
            self.path.stem if shipped is not None and shipped.samefile(self.path) else self.source
        )
        example = (
            f"{{configs: [{config}], requirements: [{{figure: critical_speed, min: 100 km/h}}]}}"
        )
        self.problem(
            None, f"a kart file, not a requirements file; check takes one such as {example}"
        )
        return True

    def _plain(self, root: Any) -> None:
        """Refuse explicit tags and repeated keys anywhere in the file."""
        seen: set[int] = set()
        pending = [root]
        while pending:
            node = pending.pop()
            if id(node) in seen:  # an alias: its node was checked where it was anchored
                continue
            seen.add(id(node))
            if node.tag == _MAP:
                keys: dict[tuple[str, str], int] = {}
                for key, value in node.value:
                    if key.tag in _PLAIN_TAGS and key.tag != f"{_TAG}null":
                        if (key.tag, key.value) in keys:
                            self.problem(key, f"key '{printable(key.value)}' appears twice")
                        keys[(key.tag, key.value)] = _line(key)
                    pending += [key, value]
            elif node.tag == _SEQ:
                pending += node.value
            elif _refused(node):
                tag = node.tag.replace(_TAG, "!!")
                self.problem(
                    node,
                    f"YAML tag {printable(tag)} is refused; requirements files are plain YAML",
                )

    def _fields(
        self, node: Any, known: tuple[str, ...] | list[str], what: str, context: str
    ) -> dict[str, tuple[Any, Any]]:
        """A mapping's (key node, value node) by key; unknown or odd keys are problems."""
        found: dict[str, tuple[Any, Any]] = {}
        for key, value in node.value:
            name = key.value if key.tag == f"{_TAG}str" else None
            if name not in known:
                shown = printable(key.value) if isinstance(key.value, str) else "(a collection)"
                hint = suggest(shown, list(known))
                self.problem(key, f"{what} '{shown}'{hint}; {context} {', '.join(known)}")
                continue
            assert name is not None
            found.setdefault(name, (key, value))
        return found

    def _text(self, node: Any, where: str) -> str | None:
        """A scalar's text as written, or a problem (None for a refused tag, already one)."""
        if _refused(node):
            return None
        if node.tag in (_SEQ, _MAP):
            kind = "a list" if node.tag == _SEQ else "a mapping"
            self.problem(node, f"{where}: expected a single value, got {kind}")
            return None
        if node.tag == f"{_TAG}null" or not str(node.value).strip():
            self.problem(node, f"{where}: no value given")
            return None
        return str(node.value).strip()

    # -- configs -------------------------------------------------------------------------

    def _configs(self, node: Any) -> list[str]:
        entries = node.value if node.tag == _SEQ else [node]
        if not entries:
            self.problem(node, "configs: the list is empty; expected config names, paths or globs")
        found: dict[str, str] = {}  # the file (or shipped name) → the argument for load_kart
        for entry in entries:
            text = self._text(entry, "configs")
            if text is None:
                continue
            for argument, identity in self._config(entry, text):
                found.setdefault(identity, argument)
        return list(found.values())

    def _config(self, node: Any, text: str) -> Iterator[tuple[str, str]]:
        """The configs an entry names, each with what makes it the same file as another."""
        base = self.path.parent
        if any(c in text for c in "*?["):
            matches = sorted(glob.glob(text, root_dir=base, recursive=True))
            files = [
                base / m for m in matches if (base / m).is_file() and not self._is_spec(base / m)
            ]
            if not files:
                self.problem(node, f"configs: '{printable(text)}' matches no file in {_dir(base)}")
            for path in files:
                yield str(path), os.path.realpath(path)
            return
        path = base / text
        if path.is_file():
            yield str(path), os.path.realpath(path)
        elif shipped_config(text) is not None:
            yield text, f"shipped:{text}"
        else:
            named = Path(text).name == text and not Path(text).suffix
            hint = no_shipped_config(text) if named and text not in NOT_KARTS else ""
            self.problem(node, f"configs: '{printable(text)}': no such file in {_dir(base)}{hint}")

    def _is_spec(self, path: Path) -> bool:
        try:
            return path.samefile(self.path)
        except OSError:
            return False

    # -- requirements --------------------------------------------------------------------

    def _requirements(self, node: Any) -> list[Requirement]:
        if node.tag != _SEQ or not node.value:
            got = "an empty list" if node.tag == _SEQ else "no list"
            self.problem(node, f"requirements: expected a list of requirements, got {got}")
            return []
        found: list[Requirement] = []
        names: dict[str, Requirement] = {}
        for index, item in enumerate(node.value, start=1):
            requirement = self._requirement(index, item)
            if requirement is None:
                continue
            earlier = names.get(requirement.name)
            if earlier is not None:
                self.problem(
                    item,
                    f"requirement {index}: named '{printable(requirement.name, 60)}' like "
                    f"requirement {earlier.index} (line {earlier.line}); names must differ",
                )
            names.setdefault(requirement.name, requirement)
            found.append(requirement)
        return found

    def _requirement(self, index: int, node: Any) -> Requirement | None:
        where = f"requirement {index}"
        if _refused(node):
            return None
        if node.tag != _MAP:
            self.problem(node, f"{where}: expected a mapping of fields ({', '.join(FIELDS)})")
            return None
        before = len(self.problems)
        fields = self._fields(node, list(FIELDS), f"{where}: unknown field", "a requirement has")
        text = {
            name: self._text(value, f"{where}: {name}")
            for name, (_key, value) in fields.items()
            if name in ("name", "figure", "model", "manoeuvre")
        }
        figure = text.get("figure")
        if "figure" not in fields:
            listed = choices([*FIGURES, *LAP_FIGURES], FIGURE_LIST)
            self.problem(node, f"{where}: no 'figure'; expected one of {listed}")
        elif figure is not None and "@" in figure and at_a_point(figure) is not None:
            # a row name of another command (damping_ratio@u=60km/h): fields give the point
            self.problem(fields["figure"][1], f"{where}: {at_a_point(figure)}")
            figure = None
        elif figure is not None and figure not in FIGURES and figure not in LAP_FIGURES:
            known = [*FIGURES, *LAP_FIGURES]
            hint = suggest(figure, known)
            self.problem(
                fields["figure"][1],
                f"{where}: unknown figure '{printable(figure)}'{hint}; expected one of "
                f"{choices(known, FIGURE_LIST)}",
            )
            figure = None
        if figure is not None:
            where = f"{where} ({figure})"
        if figure in LAP_FIGURES:
            return self._lap_requirement(index, node, fields, text, figure, where, before)
        for name in ("log", "lap"):
            if name in fields:
                self.problem(
                    fields[name][0],
                    f"{where}: {name}: only a figure of a logged lap takes a log and a lap "
                    f"({', '.join(LAP_FIGURES)})",
                )
        models = self._models(fields, text, where)
        manoeuvre = self._manoeuvre(fields, text, where)
        operating: dict[str, npt.NDArray[np.float64]] = {}
        if figure is not None and manoeuvre is not None:
            operating = self._operating(node, fields, figure, manoeuvre, where)
        else:
            # what the figure needs is unknown, but the values given can still be read,
            # so that their problems are reported with the others
            for name in OPERATING_DIMENSIONS:
                if name in fields:
                    self._values(fields[name][1], name, where)
        conditions = self._conditions(node, fields, figure, where)
        if len(self.problems) > before or figure is None or manoeuvre is None:
            return None
        assert models is not None and conditions is not None
        written = {name: self._written(value) for name, (_key, value) in fields.items()}
        shows_manoeuvre = "manoeuvre" in fields or FIGURES[figure].depends_on_manoeuvre
        requirement = Requirement(
            index,
            _line(node),
            text.get("name") or "",
            figure,
            models,
            manoeuvre,
            operating,
            *conditions,
            shows_manoeuvre=shows_manoeuvre,
            written=written,
        )
        if not requirement.name:
            requirement = _renamed(requirement, default_name(requirement))
        return requirement

    def _lap_requirement(
        self,
        index: int,
        node: Any,
        fields: dict[str, tuple[Any, Any]],
        text: dict[str, str | None],
        figure: str,
        where: str,
        before: int,
    ) -> Requirement | None:
        """A requirement on a figure of a logged lap: ``log`` and ``lap`` instead of an
        operating point, a model or a manoeuvre (the log gives the speeds and curvatures)."""
        for name in fields:
            if name not in LAP_FIELDS:
                self.problem(
                    fields[name][0],
                    f"{where}: {figure} is a figure of a logged lap, whose speeds and "
                    f"curvatures are the log's: no {name}; it takes {', '.join(LAP_FIELDS)}",
                )
        log = None
        if "log" not in fields:
            self.problem(
                node, f"{where}: {figure} is a figure of a logged lap; give log: FILE (and lap)"
            )
        else:
            log = self._log(fields["log"][1], where)
        lap = None
        if log is not None:
            lap = self._lap(fields["lap"][1] if "lap" in fields else None, log, where)
        elif "lap" in fields:
            self._text(fields["lap"][1], f"{where}: lap")
        conditions = self._conditions(node, fields, figure, where)
        if len(self.problems) > before or log is None or lap is None:
            return None
        assert conditions is not None
        written = {name: self._written(value) for name, (_key, value) in fields.items()}
        requirement = Requirement(
            index,
            _line(node),
            text.get("name") or "",
            figure,
            ("kart",),
            Manoeuvre.CONSTANT_SPEED,
            {},
            *conditions,
            written=written,
            log=log,
            lap=lap,
        )
        if not requirement.name:
            requirement = _renamed(requirement, default_name(requirement))
        return requirement

    def _log(self, node: Any, where: str) -> Log | None:
        """The log a lap figure names, relative to this file (else a shipped example), read
        as ``kartcli log FILE`` reads it; once for all the requirements naming it."""
        from kartcli.inputs.logs import read_log

        text = self._text(node, f"{where}: log")
        if text is None:
            return None
        path = self.path.parent / text
        if not path.exists():
            path = shipped_file(text) or path
        key = os.path.realpath(path)
        if key not in self.logs:
            try:
                log = read_log(path)
            except InputError as error:
                self.problem(node, f"{where}: log: {printable(str(error), 300)}")
                return None
            log.path = text
            self.logs[key] = log
        return self.logs[key]

    def _lap(self, node: Any, log: Log, where: str) -> int | None:
        """``lap``: ``best`` (also when not given) or a lap number of ``log``."""
        text = "best" if node is None else self._text(node, f"{where}: lap")
        if text is None:
            return None
        if text.lower() == "best":
            best = log.best
            if best is None:
                self.problem(node, f"{where}: lap: {log.path} has no lap")
                return None
            return best.number
        if not text.isdigit() or not 1 <= int(text) <= len(log.laps):
            self.problem(
                node,
                f"{where}: lap: '{printable(text)}': expected best or a lap number of "
                f"{log.path}, 1 to {len(log.laps)}",
            )
            return None
        return int(text)

    def _models(
        self, fields: dict[str, tuple[Any, Any]], text: dict[str, str | None], where: str
    ) -> tuple[str, ...] | None:
        if "model" not in fields:
            return ("kart",)
        model = text["model"]
        choices = [m.value for m in ModelChoice]
        if model not in choices:
            if model is not None:
                self.problem(
                    fields["model"][1],
                    f"{where}: model '{printable(model)}': expected {', '.join(choices)}",
                )
            return None
        return ("kart", "ordinary") if model == ModelChoice.both else (model,)

    def _manoeuvre(
        self, fields: dict[str, tuple[Any, Any]], text: dict[str, str | None], where: str
    ) -> Manoeuvre | None:
        if "manoeuvre" not in fields:
            return Manoeuvre.CONSTANT_SPEED
        given = text["manoeuvre"]
        if given is None:
            return None
        try:
            return Manoeuvre.parse(given)
        except ValueError as error:
            self.problem(fields["manoeuvre"][1], f"{where}: {printable(str(error), 160)}")
            return None

    def _operating(
        self,
        node: Any,
        fields: dict[str, tuple[Any, Any]],
        figure: str,
        manoeuvre: Manoeuvre,
        where: str,
    ) -> dict[str, npt.NDArray[np.float64]]:
        needs = FIGURES[figure].needs(manoeuvre)
        at = f" at {manoeuvre.value}" if FIGURES[figure].depends_on_manoeuvre else ""
        # a lateral acceleration, with the manoeuvre's held value, places the point on a
        # handling line that a viscous or clutch differential bends (docs/model.md,
        # "Gradients along a curved line"): any figure may take them
        optional = (
            ("lateral_acceleration", manoeuvre.held) if "lateral_acceleration" in fields else ()
        )
        for name in OPERATING_DIMENSIONS:
            if name in fields and name not in needs and name not in optional:
                takes = f"; it takes {', '.join(needs)}" if needs else ""
                self.problem(
                    fields[name][0], f"{where}: {figure}{at} does not depend on {name}{takes}"
                )
        found = {}
        for name in (*needs, *(n for n in optional if n in fields and n not in needs)):
            if name not in fields:
                self.problem(node, f"{where}: {figure}{at} needs '{name}' (a value, list or range)")
                continue
            parsed = self._values(fields[name][1], name, where)
            if parsed is not None:
                found[name] = parsed
        points = 1
        for parsed in found.values():
            points *= len(parsed)
        if points > MAX_POINTS:
            self.problem(
                node, f"{where}: {points:,} operating points; at most {MAX_POINTS:,} allowed"
            )
        return found

    def _values(self, node: Any, name: str, where: str) -> npt.NDArray[np.float64] | None:
        import numpy as np

        items = node.value if node.tag == _SEQ else [node]
        if not items:
            self.problem(node, f"{where}: {name}: the list is empty")
            return None
        parsed = []
        for item in items:
            text = self._text(item, f"{where}: {name}")
            if text is None:
                continue
            try:
                dimension = OPERATING_DIMENSIONS[name]
                found, warning = checked_values(
                    text, dimension, name, positive=name != "steer_angle"
                )
                if warning:
                    self.warn(warning)
                parsed.append(found)
            except InputError as error:
                self.problem(item, f"{where}: {error}")
        return np.concatenate(parsed) if len(parsed) == len(items) else None

    def _conditions(
        self, node: Any, fields: dict[str, tuple[Any, Any]], figure: str | None, where: str
    ) -> tuple[float | None, float | None, float | bool | None] | None:
        given = [c for c in CONDITIONS if c in fields]
        if not given:
            self.problem(node, f"{where}: no condition; give min, max or equals")
            return None
        if "equals" in fields and len(given) > 1:
            self.problem(fields["equals"][0], f"{where}: equals cannot go with min or max")
            return None
        if figure is None:
            return None
        boolean = figure in FIGURES and FIGURES[figure].boolean
        parsed: dict[str, float | bool] = {}
        for name in given:
            key, value = fields[name]
            if _refused(value):
                continue
            if boolean and name != "equals":
                self.problem(
                    key,
                    f"{where}: {figure} is true or false; give equals: true or equals: false, "
                    f"not {name}",
                )
            elif value.tag == f"{_TAG}bool":
                if boolean:
                    parsed[name] = _BOOLEANS[value.value.lower()]
                else:
                    self.problem(value, f"{where}: {name}: {figure} is a number, not true or false")
            elif boolean:
                self.problem(value, f"{where}: equals: expected true or false")
            else:
                text = self._text(value, f"{where}: {name}")
                if text is None:
                    continue
                try:
                    parsed[name] = parse_value(figure, text)
                except UnitError as error:
                    self.problem(value, f"{where}: {name}: {error}")
        if len(parsed) < len(given):
            return None
        low, high = parsed.get("min"), parsed.get("max")
        if low is not None and high is not None and low > high:
            self.problem(fields["max"][1], f"{where}: max is below min; nothing could pass")
        minimum = float(low) if low is not None else None
        maximum = float(high) if high is not None else None
        return minimum, maximum, parsed.get("equals")

    @staticmethod
    def _written(node: Any) -> str:
        if node.tag == _SEQ:
            return ", ".join(str(item.value).strip() for item in node.value)
        return str(node.value).strip()


def _refused(node: Any) -> bool:
    """Whether the node has an explicit tag, a problem of its own (``_Reader._plain``)."""
    return node.tag not in _PLAIN_TAGS and node.tag not in (_SEQ, _MAP)


def _line(node: Any) -> int:
    return int(node.start_mark.line) + 1


def _dir(base: Path) -> str:
    return "the current directory" if str(base) in ("", ".") else f"'{base}'"


def _renamed(requirement: Requirement, name: str) -> Requirement:
    from dataclasses import replace

    return replace(requirement, name=name)


def default_name(requirement: Requirement) -> str:
    """A readable name from the fields as written, e.g.
    ``understeer_gradient (constant-speed) between 0.2 deg/g and 1.5 deg/g at speed 15``."""
    written = requirement.written
    name = requirement.figure
    if requirement.log is not None:
        best = "best" in written.get("lap", "best").lower()
        lap = f"lap {requirement.lap}{' (the best)' if best else ''}"
        return f"{name} {condition(requirement, written=True)} on {lap} of {written['log']}"
    if requirement.shows_manoeuvre:
        name += f" ({requirement.manoeuvre.value})"
    if "model" in written and written["model"] != "kart":
        name += f" ({written['model']})"
    name += f" {condition(requirement, written=True)}"
    for variable in requirement.operating:
        si_unit = COLUMNS[variable].si_unit
        text = written[variable]
        name += f" at {variable} {text}{'' if _has_unit(text) else ' ' + si_unit}"
    return name


def _has_unit(text: str) -> bool:
    """Whether a value, list or range is written with a unit (``15:25:5 km/h``, ``2 deg``)."""
    return re.search(r"[^\d\s.,:+\-eE]", text) is not None


def condition(requirement: Requirement, *, written: bool = False) -> str:
    """``≥ 140 km/h``, ``between 0.2 and 1.5 deg/g``, ``= yes``: the condition in the
    figure's table units, or as the file wrote it (a bare number with its SI unit)."""
    if written:
        low, high, equal = (_as_written(requirement, c) for c in CONDITIONS)
    else:
        low, high, equal = (
            shown(requirement.figure, v)
            for v in (requirement.minimum, requirement.maximum, requirement.equals)
        )
    if equal is not None:
        return f"= {equal}"
    if low is not None and high is not None:
        return f"between {low} and {high}"
    return f"≥ {low}" if low is not None else f"≤ {high}"


def _as_written(requirement: Requirement, name: str) -> str | None:
    if name not in requirement.written:
        return None
    if isinstance(requirement.equals, bool) and name == "equals":
        return str(requirement.equals).lower()
    text = requirement.written[name]
    figure = requirement.figure
    si_unit = (FIGURES[figure] if figure in FIGURES else LAP_FIGURES[figure]).si_unit
    return f"{text} {si_unit}" if si_unit and not _has_unit(text) else text


def shown(name: str, value: object) -> str | None:
    """A value of column ``name`` (SI) as tables show it, with its unit: ``140 km/h``, ``yes``."""
    if value is None:
        return None
    if isinstance(value, bool):
        return "yes" if value else "no"
    if not isinstance(value, int | float):
        return str(value)
    column = COLUMNS[name]
    text = scaled(value, column.scale, column.digits)
    return f"{text} {column.table_unit}" if column.table_unit else text


def at_a_point(figure: str) -> str | None:
    """What to write instead of a figure named at its point (``damping_ratio@u=60km/h``):
    the figure, and the point as the requirement's fields (``speed: 60km/h``); None when
    the name before the point is no figure."""
    name, *written = (part.strip() for part in figure.split("@"))
    if name not in FIGURES:
        return None
    variables = {suffix: variable for variable, suffix in SUFFIXES.items()}
    point = ", ".join(
        f"{variables.get(suffix.strip(), suffix.strip())}: {value.strip()}"
        for suffix, _, value in (part.partition("=") for part in written)
    )
    return (
        f"figure '{printable(figure)}' names its point; write figure: {name} with the "
        f"point as fields ({point})"
    )
