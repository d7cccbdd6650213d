"""Kart parameter files: YAML in, a validated :class:`~kartcli.dynamics.Kart` out.

One kart per file, a mapping of the keys of :data:`kartcli.inputs.keys.KEYS`. Values are SI
numbers or strings with a unit. Every problem becomes an :class:`InputError`
whose message names the file (or ``--set``), the key and what was expected.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import sys
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from kartcli.dynamics import (
    MODEL_SYMBOLS,
    ArrayLike,
    Differential,
    Kart,
    ParameterError,
    Violation,
)

__all__ = [
    "CG_PLACEMENTS",
    "KEYS",
    "NOT_KARTS",
    "NUMERIC_KEYS",
    "SHIPPED_DIR",
    "KartConfig",
    "load_kart",
    "shipped_configs",
]
from kartcli.errors import PYTHON, InputError, Spelling, printable, suggest
from kartcli.inputs.keys import (
    CG_PLACEMENTS,
    KEY_OF_SYMBOL,
    KEYS,
    NUMERIC_KEYS,
    ORDINARY,
    WHEELBASE,
)
from kartcli.inputs.shipped import (
    NOT_KARTS,
    SHIPPED_DIR,
    is_vehicle_file,
    shipped_configs,
    shipped_file,
)
from kartcli.inputs.tyre_keys import (
    BLOCKS,
    COEFFICIENT_KEYS,
    COEFFICIENT_SPECS,
    GRAVITY,
    LAMBDA_MUY,
    LAMBDA_MUY_PLAUSIBLE,
    NAMES,
    PER_TYRE,
    STIFFNESS_KEYS,
    TYRE_KEY,
    WAYS,
    TyreBlock,
    TyreStiffness,
    coefficient_of,
    coefficient_rule,
    moves,
    parse_block,
    with_coefficients,
    without_other_ways,
    yielding,
)
from kartcli.inputs.units import (
    DIMENSIONS,
    UnitError,
    describe,
    parse_quantity,
    split_number,
    split_quantity,
)
from kartcli.limits import MAX_FILE_BYTES

#: Keys of which a kart gives exactly one of a group: G's placement and each stiffness.
ALTERNATIVES: dict[str, tuple[str, ...]] = {
    key: group for group in (CG_PLACEMENTS, *WAYS.values()) for key in group
}


#: The spellings of the ``differential`` key.
DIFFERENTIALS = tuple(d.value for d in Differential)

# ---- keys to the model's symbols -----------------------------------------------------------

#: The keys :func:`model_values` reads the model's symbols from.
SYMBOL_KEYS = tuple(
    key
    for key, spec in KEYS.items()
    if spec.symbol in MODEL_SYMBOLS or key == WHEELBASE or spec.places_g or spec.half_of
)


def key_violations(violations: list[Violation]) -> list[Violation]:
    """The model's violations with the keys of their symbols."""
    return [v._replace(key=KEY_OF_SYMBOL.get(v.key, v.key)) for v in violations]


def placement(values: Mapping[str, Any]) -> tuple[str, Any, Any]:
    """The key that places G and the ``a, b`` it gives, by plain arithmetic on the values
    (floats, arrays or polynomials): ``a = f l`` for the rear weight fraction f."""
    l = values[WHEELBASE]  # noqa: E741 - the wheelbase is l in docs/model.md
    key = next(k for k in CG_PLACEMENTS if values.get(k) is not None)
    given, symbol = values[key], KEYS[key].symbol
    if symbol == "b":
        return key, l - given, given
    a = given * l if symbol == "rear_weight_fraction" else given
    return key, a, l - a


def model_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """The model's symbols :data:`MODEL_SYMBOLS` from key values in SI: a one-tyre
    stiffness doubled, G placed by the key that places it. Plain arithmetic, so the
    values may be floats, arrays or polynomials (``target``'s)."""
    axles = {
        spec.half_of: 2.0 * values[key]
        for key, spec in KEYS.items()
        if spec.half_of is not None and values.get(key) is not None
    }
    given = {**values, **axles}
    _key, a, b = placement(given)
    found = {"a": a, "b": b}
    for key, spec in KEYS.items():
        if spec.symbol in MODEL_SYMBOLS and spec.symbol not in found:
            found[spec.symbol] = given[key]
    return {symbol: found[symbol] for symbol in MODEL_SYMBOLS}


def kart_from_keys(**keys: Any) -> Kart:
    """Build and validate a :class:`~kartcli.dynamics.Kart` from kart-file keys in SI
    (floats or arrays): the axle stiffnesses, exactly one of :data:`CG_PLACEMENTS`, and
    the differential (``locked`` unless given) with its own keys.

    Raises
    ------
    ParameterError
        Naming the key: G placed more or less than once, a value out of range, the
        differential unknown or a value it needs missing.
    """
    kart, violations = assemble(**keys)
    for violation in violations:
        if np.any(violation.where):
            raise ParameterError(violation.key, violation.rule)
    return kart


def assemble(**keys: Any) -> tuple[Kart, list[Violation]]:
    """The :class:`~kartcli.dynamics.Kart` of kart-file keys (as :func:`kart_from_keys`),
    unchecked, and its rules by key.

    What :func:`kart_from_keys` checks, element by element: a kart of arrays whose
    elements break a rule comes back whole, with ``where`` marking them in the
    violations (in the order :func:`kart_from_keys` reports them), so that a sampler
    can replace those elements and keep the rest.

    Raises
    ------
    ParameterError
        When G is placed more or less than once, or the differential is unknown: no
        element could be built.
    """
    differential = keys.get("differential", Differential.LOCKED)
    try:
        kind = Differential.parse(differential if isinstance(differential, str) else "")
    except ValueError:
        spellings = ", ".join(DIFFERENTIALS)
        raise ParameterError("differential", f"must be one of {spellings}") from None
    if sum(keys.get(key) is not None for key in CG_PLACEMENTS) != 1:
        raise ParameterError(
            CG_PLACEMENTS[0], f"G must be placed by exactly one of {', '.join(CG_PLACEMENTS)}"
        )
    l = np.asarray(keys[WHEELBASE], dtype=float)  # noqa: E741
    found = [
        Violation(
            WHEELBASE, "must be a finite number greater than zero", ~(np.isfinite(l) & (l > 0))
        )
    ]
    given = {
        key: np.asarray(value, dtype=float)
        for key, value in keys.items()
        if key in KEYS and KEYS[key].dimension is not None and value is not None
    }
    # elements that break a rule (an infinite wheelbase) may give NaN here; they are marked
    with np.errstate(invalid="ignore", over="ignore"):
        key, a, b = placement({**given, WHEELBASE: l})
        if KEYS[key].dimension == "fraction":
            fraction = given[key]
            found.append(
                Violation(
                    key,
                    "must lie strictly between 0 and 1 (0 % and 100 %)",
                    ~((fraction > 0) & (fraction < 1)),
                )
            )
    found.append(
        Violation(
            key, "puts G outside the wheelbase (need 0 < a < wheelbase)", ~((a > 0) & (b > 0))
        )
    )
    symbols: dict[str, Any] = {"a": _float(a), "b": _float(b)}
    for name, spec in KEYS.items():
        # the wheelbase and the weight fraction are properties of a and b, no fields
        if spec.symbol not in _NUMBER_FIELDS or spec.symbol in symbols:
            continue
        value = keys[name] if spec.symbol in MODEL_SYMBOLS else keys.get(name)
        symbols[spec.symbol] = _optional(value)
    kart = Kart(differential=kind, **symbols)
    return kart, found + key_violations(kart.violations())


#: The fields of the model's kart that hold numbers (all but the differential).
_NUMBER_FIELDS = {f.name for f in dataclasses.fields(Kart) if f.name != "differential"}


def _float(value: ArrayLike) -> ArrayLike:
    array = np.asarray(value, dtype=float)
    return float(array) if array.ndim == 0 else array


def _optional(value: ArrayLike | None) -> ArrayLike:
    """An optional parameter as a float or array; NaN when not given."""
    return math.nan if value is None else _float(value)


class Origin(NamedTuple):
    """Where a key's value came from, for messages and for ``show``."""

    where: str  #: ``kart.yaml: mass`` or ``--set mass``: how messages name it
    raw: object  #: the value as written
    override: bool = False  #: given by ``--set`` (or a library override), not the file
    line: int | None = None  #: the key's line in the file, where known


@dataclass(frozen=True)
class KartConfig:
    """A loaded kart file.

    Attributes
    ----------
    label : str
        The file's stem, used in the ``config`` column of every output (see
        :func:`distinct_labels`).
    source : str
        The file as the user named it, for messages.
    values : dict
        Every numeric key given (after ``--set``), in SI.
    text : dict
        ``name`` and ``description`` when given.
    origins : dict
        Where each key given came from.
    tyres : dict
        The tyre blocks that give a stiffness, by key (``front_tyre``).
    linearised : tuple
        Each stiffness taken from a Magic Formula tyre, with its load: from the
        tyre blocks, or from a fastest-lap vehicle file.
    sources : dict
        For a file of another tool, the element each key was read from.

    The model parameters, :attr:`kart`, are built from ``values``, ``tyres``
    and the differential, so that the two can never disagree: a changed kart
    is a config with changed keys (:func:`overridden`).
    """

    label: str
    source: str
    values: dict[str, float]
    text: dict[str, str]
    origins: dict[str, Origin] = field(default_factory=dict)
    tyres: dict[str, TyreBlock] = field(default_factory=dict)
    linearised: tuple[TyreStiffness, ...] = ()
    sources: dict[str, str] = field(default_factory=dict)

    @functools.cached_property
    def kart(self) -> Kart:
        """The validated model parameters of the keys (:func:`build` has checked them)."""
        return kart_of(self.values, self.tyres, self.differential)[0]

    def models(self) -> Iterator[tuple[str, Kart]]:
        """The kart and its ordinary counterpart, named as in the ``model`` column."""
        yield "kart", self.kart
        yield "ordinary", self.kart.ordinary()

    def ordinary(self) -> KartConfig:
        """The ordinary counterpart as a kart file gives it: the keys of :data:`ORDINARY` set
        as ``--set`` sets them, so that a rear tyre block no longer gives the slip stiffness.
        Its :attr:`kart` is ``self.kart.ordinary()``."""
        return overridden(self, ORDINARY, via="ordinary counterpart:")

    @property
    def differential(self) -> str:
        """What joins the rear wheels: ``locked`` unless the file or ``--set`` says."""
        return self.text.get("differential", Differential.LOCKED.value)

    def unused(self, key: str) -> bool:
        """Whether the model ignores ``key``'s value for this kart (its differential's
        keys for another differential; ``front_track``, ``cg_height`` always). A tyre
        coefficient is used where the file gives its block (:func:`freed` says so)."""
        if key not in KEYS:
            return False
        spec = KEYS[key]
        return not spec.used or (
            bool(spec.required_for) and self.differential not in spec.required_for
        )


def without_alternatives(
    key: str, values: dict[str, float], tyres: dict[str, TyreBlock]
) -> tuple[dict[str, float], dict[str, TyreBlock]]:
    """``values`` and ``tyres`` less the other ways of giving what ``key`` gives (G's
    placement, or a stiffness): for a ``--set``, ``--vary``, ``--tolerance`` or
    ``--adjust`` of ``key``, which replaces the way the file gives it. ``key`` itself
    stays; any other key leaves both as they are."""
    if key in CG_PLACEMENTS:
        values = {k: v for k, v in values.items() if k == key or k not in CG_PLACEMENTS}
    return without_other_ways(key, values, tyres)


def check_alternatives(keys: Iterable[str], option: str, verb: str) -> None:
    """Refuse two of ``keys`` that are alternatives (:data:`ALTERNATIVES`): two ways of
    placing G, or of giving one stiffness. ``verb`` says what to do with one of them.

    Raises
    ------
    InputError
        ``--vary: rear_weight_fraction and cg_to_rear_axle both place G; vary only one``.
    """
    groups: dict[tuple[str, ...], list[str]] = {}
    for key in keys:
        if key in ALTERNATIVES:
            groups.setdefault(ALTERNATIVES[key], []).append(key)
        for axle in moves(key) if key in COEFFICIENT_KEYS else ():
            # a block's coefficients together are one way of giving its stiffness
            given = groups.setdefault(WAYS[axle], [])
            if not any(k in COEFFICIENT_KEYS for k in given):
                given.append(key)
    for group, given in groups.items():
        if len(given) > 1:
            what = "place G" if group == CG_PLACEMENTS else f"give {group[0]}"
            raise InputError(f"{option}: {' and '.join(given)} both {what}; {verb} only one")


def given_directly(
    config: KartConfig, keys: Iterable[str]
) -> tuple[dict[str, float], dict[str, TyreBlock]]:
    """The config's values and tyre blocks with each of ``keys`` given as a value of its own.

    A key the file gives another way (G placed by another key, a stiffness per
    tyre, per axle or from a tyre block) takes the kart's value, and the other
    way is dropped, as a ``--set`` of that key would drop it: what a sampler or
    a solver then changes is the key itself.
    """
    values: dict[str, float] = dict(config.values)
    tyres: dict[str, TyreBlock] = dict(config.tyres)
    derived = geometry(config.kart) | stiffnesses(config.kart)
    derived |= {tyre: derived[axle] / 2 for tyre, axle in PER_TYRE.items()}
    for key in keys:
        if key in values:
            continue
        values, tyres = without_alternatives(key, values, tyres)
        if key in derived:
            values[key] = derived[key]
        elif key in COEFFICIENT_KEYS and COEFFICIENT_KEYS[key][0] in tyres:
            name, coefficient = COEFFICIENT_KEYS[key]
            given = tyres[name].magic_formula()  # lambda_muy is 1 unless given
            if coefficient in given:
                values[key] = given[coefficient]
    return values, tyres


def freed(
    config: KartConfig, keys: Iterable[str], argument: str, spelling: Spelling = PYTHON
) -> tuple[dict[str, float], dict[str, TyreBlock]]:
    """What a sampler or a solver changes ``keys`` in: the values the model uses, each of
    ``keys`` among them (:func:`given_directly`), and the tyre blocks.

    Raises
    ------
    InputError
        Naming ``argument`` (``tolerances``) as ``spelling`` spells it for a key the config
        does not give, and how to override it (``overrides``: ``--set`` on the command line).
    """
    values, tyres = given_directly(config, keys)
    used = {
        key: value
        for key, value in values.items()
        if (key in COEFFICIENT_KEYS and value is not None) or (key in KEYS and KEYS[key].used)
    }
    for key in keys:
        if key in COEFFICIENT_KEYS:
            coefficient_of(key, tyres, config.source, spelling(argument, key=key))
        if key not in used:
            raise InputError(
                f"{spelling(argument, key=key)}: {config.source} gives no {key}; give it there "
                f"or with {spelling.entry('overrides', key, 'VALUE')}"
            )
    return used, tyres


def geometry(kart: Kart) -> dict[str, float]:
    """Where G is, all three ways, with the wheelbase (SI): what a file may give only one of."""
    return {key: float(getattr(kart, _symbol(key))) for key in (WHEELBASE, *CG_PLACEMENTS)}


def stiffnesses(kart: Kart) -> dict[str, float]:
    """The three axle stiffnesses of a kart (SI), however its file gave them."""
    return {key: float(getattr(kart, _symbol(key))) for key in STIFFNESS_KEYS}


def _symbol(key: str) -> str:
    symbol = KEYS[key].symbol
    assert symbol is not None
    return symbol


def distinct_labels(configs: list[KartConfig]) -> list[KartConfig]:
    """``configs`` labelled by the path as given when two different paths share a stem.

    ``setups/monday/kart.yaml`` and ``setups/tuesday/kart.yaml`` would both be
    ``kart``, and their rows could not be told apart; then every config of the
    run is labelled by its path (a shipped config's is its name), so that two
    labels are equal exactly when the configs were named alike.
    """
    sources: dict[str, set[str]] = {}
    for config in configs:
        sources.setdefault(config.label, set()).add(config.source)
    if all(len(named) == 1 for named in sources.values()):
        return configs
    return [replace(config, label=config.source) for config in configs]


def implausible(config: KartConfig) -> list[str]:
    """Warnings for the values outside their key's plausible range, in file order.

    For a bare number, the accepted units that would bring it into the range
    are suggested (``wheelbase: 1045`` -> ``'1045 mm' or '1045 cm'``). An exact 0
    is 0 in every unit, so no unit mistake, and is not warned of: where the model
    takes it, it means what it says (``rear_slip_stiffness: 0``, the ordinary
    counterpart; no coupling; no preload), and where it does not, :func:`build`
    has refused it.
    """
    found = []
    for key, (where, raw, *_) in config.origins.items():
        if key not in KEYS:
            continue  # a tyre coefficient: its block's rules are checked when it is read
        spec, si = KEYS[key], config.values.get(key)
        if spec.plausible is None or spec.dimension is None or si is None:
            continue
        low, high = spec.plausible
        if low <= si <= high or si == 0:
            continue
        unit = DIMENSIONS[spec.dimension].si_unit
        quantity = f"{_number(si)} {unit}" if unit else _number(si)  # a ratio has no unit
        message = f"{where}: {quantity} is outside {plausible_range(key)}"
        number = _bare_number(raw)
        units = DIMENSIONS[spec.dimension].units.items()
        if number is not None:
            meant = [f"'{number:g} {u}'" for u, f in units if low <= number * f <= high]
            if meant:
                message += f"; did you mean {' or '.join(meant)}?"
        change = relative(raw)
        operand = _bare_number(change[1]) if change is not None and change[0] != "*=" else None
        if change is not None and operand is not None:
            # rear_track+=20 is 20 m more: which unit of the 20 would have been plausible
            sign = 1 if change[0] == "+=" else -1
            before = si - sign * operand
            meant = [
                f"'{change[0]}{operand:g} {u}'"
                for u, f in units
                if f != 1 and low <= before + sign * operand * f <= high
            ]
            if meant:
                message += f"; did you mean {' or '.join(meant)}?"
        found.append(message)
    for name, tyre in config.tyres.items():
        scale = tyre.coefficients.get(LAMBDA_MUY)
        low, high = LAMBDA_MUY_PLAUSIBLE
        if scale is not None and not low <= scale <= high:
            found.append(
                f"{config.origins[name].where}: {LAMBDA_MUY} {_number(scale)} is outside "
                f"{_number(low)} to {_number(high)}"
            )
    for linear in config.linearised:
        block = next((b for b, gives in BLOCKS.items() if linear.key in gives), "")
        low, high = KEYS[linear.key].plausible or (0.0, math.inf)
        if block in config.tyres and not low <= linear.axle <= high:
            unit = DIMENSIONS[_dim(linear.key)].si_unit
            found.append(
                f"{config.origins[block].where}: gives {linear.key} {_number(linear.axle)} {unit}, "
                f"outside {plausible_range(linear.key)} (at {linear.load:.1f} N per tyre)"
            )
    return found


def plausible_range(key: str) -> str:
    """``"0.3 to 15 m"``: a key's plausible range as people read it."""
    spec = KEYS[key]
    assert spec.plausible is not None and spec.dimension is not None
    low, high = spec.plausible
    return f"{_number(low)} to {_number(high)} {DIMENSIONS[spec.dimension].si_unit}".rstrip()


def _number(x: float) -> str:
    """``10,000,000`` rather than ``1e+07`` for the magnitudes of kart parameters."""
    return f"{x:,.0f}" if 1e3 <= abs(x) < 1e9 and float(x).is_integer() else f"{x:g}"


def _bare_number(raw: object) -> float | None:
    """The number of a value given without a unit; None when it has one."""
    if isinstance(raw, int | float) and not isinstance(raw, bool):
        return float(raw)
    parsed = split_quantity(raw) if isinstance(raw, str) else None
    return parsed[0] if parsed is not None and not parsed[1] else None


#: The CONFIG that stands for standard input, and the label it gets.
STDIN, STDIN_LABEL = "-", "stdin"


def shipped_config(name: str) -> Path | None:
    """The file of the shipped config called ``name``, if there is one."""
    path = SHIPPED_DIR / f"{name}.yaml"
    looks_like_name = Path(name).name == name and not Path(name).suffix
    return path if looks_like_name and name not in NOT_KARTS and path.is_file() else None


def resolve(spec: str) -> Path:
    """A config argument as a path: an existing file (a FIFO too, as process substitution
    gives), the file name of a shipped file (:func:`kartcli.inputs.shipped.shipped_file`), or the
    name of a shipped config."""
    path = Path(spec)
    if path.is_file():
        return path
    if path.is_dir():
        raise InputError(f"{spec}: is a directory; expected a YAML kart file")
    if path.exists():
        return path  # a FIFO or a device: read as it comes
    example = shipped_file(spec)  # an example input of the documentation, by its file name
    if example is not None:
        return example
    looks_like_name = path.name == spec and not path.suffix
    shipped_path = shipped_config(spec)
    if shipped_path is not None:
        return shipped_path
    hint = no_shipped_config(spec) if looks_like_name else ""
    raise InputError(f"{spec}: no such file{hint}")


def no_shipped_config(name: str) -> str:
    """``, and no shipped config is called that; did you mean 'reference'? (shipped: …)``:
    what a message adds for a config named like a shipped one that is none. Names are
    compared in lower case, so that ``Reference`` finds ``reference``."""
    import difflib  # only a misspelt name needs it

    names = shipped_configs()
    lower = {shipped.lower(): shipped for shipped in names}
    close = difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.6)
    meant = f"; did you mean '{lower[close[0]]}'?" if close else ""
    return f", and no shipped config is called that{meant} (shipped: {', '.join(names)})"


def read_stdin() -> bytes:
    """Standard input, for the CONFIG ``-``: at most :data:`MAX_FILE_BYTES` and one byte."""
    if sys.stdin is None:
        raise InputError("-: standard input is closed; expected a YAML kart file there")
    try:
        return sys.stdin.buffer.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise InputError(f"-: cannot read standard input: {error.strerror or error}") from None


def read_document(spec: str, data: bytes | None = None) -> tuple[Path, dict[str, Any]]:
    """Read a kart file (``-``: standard input, or ``data`` when given) and return its
    top-level mapping, refusing anything unsafe."""
    if spec == STDIN:
        path = Path(STDIN_LABEL)
        text = decoded(spec, read_stdin() if data is None else data)
    else:
        path = resolve(spec)
        text = read_text(spec, path)
    document = _parse_yaml(spec, text)
    if document is None:
        raise InputError(f"{spec}: file is empty; expected a mapping of kart parameters")
    if not isinstance(document, dict):
        kind = {list: "a list"}.get(type(document), "a single value")
        raise InputError(f"{spec}: top level is {kind}; expected a mapping of kart parameters")
    return path, document


def read_text(spec: str, path: Path, kind: str = "kart file") -> str:
    """The text of a YAML file of ``kind``, at most :data:`MAX_FILE_BYTES`, UTF-8.

    A FIFO (``<(…)``) has no size until read: it is read to one byte past the limit.
    """
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise InputError(
                f"{spec}: file is {size:,} bytes; a {kind} is at most {MAX_FILE_BYTES:,} bytes"
            )
        with path.open("rb") as file:
            raw = file.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise InputError(f"{spec}: cannot read file: {error.strerror or error}") from None
    return decoded(spec, raw, kind)


def decoded(spec: str, raw: bytes, kind: str = "kart file") -> str:
    """``raw`` as UTF-8 text, refusing more than :data:`MAX_FILE_BYTES`."""
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(
            f"{spec}: file has more than {MAX_FILE_BYTES:,} bytes; a {kind} is at most "
            f"{MAX_FILE_BYTES:,} bytes"
        )
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise InputError(
            f"{spec}: not a UTF-8 text file (byte {error.start}); expected a YAML {kind}"
        ) from None


class Document(dict[Any, Any]):
    """A kart file's top-level mapping, with the line (1-based) of each of its keys."""

    lines: dict[Any, int]


def _parse_yaml(spec: str, text: str) -> Any:
    """The document of a kart file; a mapping as a :class:`Document`, with its keys' lines."""
    with yaml_errors(spec, text):
        loader = _loader_class(core_schema=True)(text)
        try:
            node = loader.get_single_node()
            document = loader.construct_document(node) if node is not None else None
            if isinstance(document, dict):
                document = Document(document)
                # each key as constructed (``010`` the integer 10), as the document holds it
                document.lines = {
                    loader.construct_object(key): key.start_mark.line + 1 for key, _ in node.value
                }
        finally:
            loader.dispose()
    return document


def yaml_node(spec: str, text: str) -> Any:
    """The node tree of a YAML document (None when empty), read by the kart files' safe loader.

    Nodes keep what loading loses: each scalar as written (``5:40:1``, not YAML
    1.1's base-60 integer 20401), its resolved tag and its line. Nothing is
    constructed, so the caller checks tags and duplicate keys itself.
    """
    import yaml

    with yaml_errors(spec, text):
        return yaml.compose(text, Loader=_loader_class())


@contextlib.contextmanager
def yaml_errors(spec: str, text: str) -> Iterator[None]:
    """YAML's errors while reading ``text`` as one-line input errors at their mark."""
    import yaml

    try:
        yield
    except _DuplicateKey as error:
        raise InputError(
            f"{spec}:{error.line}: key {error.key!r} appears twice", line=error.line
        ) from None
    except yaml.constructor.ConstructorError as error:
        where, line = _mark(spec, error.problem_mark), _line(error.problem_mark)
        problem = str(error.problem or "")
        if "constructor for the tag" in problem:
            tag = problem.rpartition(" ")[2].strip("'").replace("tag:yaml.org,2002:", "!!")
            raise InputError(
                f"{where}: YAML tag {tag} is refused; kart files are plain YAML (safe loader)",
                line=line,
            ) from None
        raise InputError(f"{where}: YAML error: {problem}", line=line) from None
    except yaml.reader.ReaderError as error:
        line = text.count("\n", 0, error.position) + 1
        column = error.position - (text.rfind("\n", 0, error.position) + 1) + 1
        raise InputError(
            f"{spec}:{line}:{column}: YAML syntax error: character #x{error.character:04x} "
            "is not allowed in YAML",
            line=line,
        ) from None
    except yaml.MarkedYAMLError as error:
        raise InputError(
            f"{_mark(spec, error.problem_mark)}: YAML syntax error: {error.problem}",
            line=_line(error.problem_mark),
        ) from None
    except yaml.YAMLError as error:
        raise InputError(f"{spec}: YAML error: {_first_line(str(error))}") from None
    except RecursionError:
        raise InputError(f"{spec}: YAML nested too deeply; expected a flat mapping") from None


def _mark(spec: str, mark: Any) -> str:
    return f"{spec}:{mark.line + 1}:{mark.column + 1}" if mark is not None else spec


def _line(mark: Any) -> int | None:
    return mark.line + 1 if mark is not None else None


def _first_line(text: str) -> str:
    return text.strip().splitlines()[0] if text.strip() else "unreadable"


class _DuplicateKey(Exception):
    def __init__(self, key: object, line: int) -> None:
        self.key = key
        self.line = line


#: The plain scalars YAML 1.2's core schema resolves to booleans, integers and floats
#: (PyYAML resolves YAML 1.1's: ``11:1`` a base-60 integer 661, ``010`` octal 8,
#: ``yes``/``no``/``on``/``off`` booleans).
_CORE_SCHEMA = {
    "bool": (r"^(?:true|True|TRUE|false|False|FALSE)$", list("tTfF")),
    "int": (r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", list("-+0123456789")),
    "float": (
        r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
        list("-+.0123456789"),
    ),
}


@functools.cache
def _loader_class(core_schema: bool = False) -> Any:
    """A safe loader that also refuses duplicate keys (PyYAML keeps the last silently);
    with ``core_schema``, plain scalars resolve as YAML 1.2's core schema says
    (:data:`_CORE_SCHEMA`), not as YAML 1.1's: a kart file's ``steering_ratio: 11:1`` is
    the text ``11:1``, which the key reads as a ratio, not the number 661."""
    import re

    import yaml

    base: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

    class KartLoader(base):  # type: ignore[misc]
        def construct_mapping(self, node: Any, deep: bool = False) -> Any:
            seen: set[object] = set()
            for key_node, _value in node.value:
                key = self.construct_object(key_node, deep=deep)
                try:
                    duplicate = key in seen
                except TypeError:
                    continue  # unhashable: the base constructor reports it with a mark
                if duplicate:
                    raise _DuplicateKey(key, key_node.start_mark.line + 1)
                seen.add(key)
            return super().construct_mapping(node, deep)

    if core_schema:
        resolvers = {
            first: [(tag, regexp) for tag, regexp in found if not _yaml11_scalar(tag)]
            for first, found in base.yaml_implicit_resolvers.items()
        }
        KartLoader.yaml_implicit_resolvers = resolvers
        for name, (pattern, firsts) in _CORE_SCHEMA.items():
            tag = f"tag:yaml.org,2002:{name}"
            KartLoader.add_implicit_resolver(tag, re.compile(pattern), firsts)
        KartLoader.add_constructor("tag:yaml.org,2002:int", _core_int)
        KartLoader.add_constructor("tag:yaml.org,2002:float", _core_float)
    return KartLoader


def _yaml11_scalar(tag: str) -> bool:
    return tag in ("tag:yaml.org,2002:bool", "tag:yaml.org,2002:int", "tag:yaml.org,2002:float")


def _core_float(loader: Any, node: Any) -> float | str:
    """A float of YAML 1.2's core schema; one too large for a double (``1e400``) stays
    the text written, so that its key's message shows it as written."""
    text = loader.construct_scalar(node)
    special = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}
    if text.lower() in special:
        return special[text.lower()]
    value = float(text)
    return value if math.isfinite(value) else str(text)


def _core_int(loader: Any, node: Any) -> int:
    """An integer of YAML 1.2's core schema: decimal (``010`` is ten), ``0o`` or ``0x``."""
    text = loader.construct_scalar(node)
    if text[:2] in ("0o", "0x"):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text, 10)


def parse_value(key: str, value: object, where: str) -> float:
    """One numeric key's value in SI, or an :class:`InputError` saying ``where`` it was."""
    dimension = KEYS[key].dimension
    assert dimension is not None
    try:
        si = parse_quantity(value, dimension)
    except UnitError as error:
        raise InputError(f"{where}: {error}") from None
    if dimension == "fraction" and 1 < si <= 100 and not isinstance(value, str):
        raise InputError(
            f"{where}: expected {describe(dimension)}, got {value} (did you mean '{value} %'?)"
        )
    return si


#: Overrides: values by key (``--set``, a library's keywords), or (key, value) pairs applied
#: in order, so that ``--set mass=170kg --set mass*=1.05`` changes the mass set before.
Overrides = Mapping[str, object] | Sequence[tuple[str, object]]


def load_kart(
    spec: str,
    overrides: Overrides | None = None,
    *,
    via: str = "--set",
    data: bytes | None = None,
) -> KartConfig:
    """Load, check and build one kart.

    Parameters
    ----------
    spec : str
        A path to a YAML file, or the name of a shipped config.
    overrides : mapping or sequence of pairs, optional
        Values by key (``--set``), numbers in SI or text with units, applied in
        order; text starting ``+=``, ``-=`` or ``*=`` changes the value given so
        far (:func:`relative`). Setting one way of placing G replaces the way the
        file uses.
    via : str
        How messages name an override: ``--set`` names ``--set mass``.
    data : bytes, optional
        What standard input held, for ``spec`` ``-`` read before (it is read once).
    """
    if spec != STDIN and is_vehicle_file(spec):
        return _load_vehicle(spec, overrides, via)
    path, document = read_document(spec, data)
    return from_mapping(document, spec, path.stem, overrides, via=via)


def _load_vehicle(spec: str, overrides: Overrides | None, via: str) -> KartConfig:
    """A fastest-lap vehicle file as the kart file ``kartcli import`` writes from it."""
    from kartcli.inputs.fastest_lap import read_vehicle

    vehicle = read_vehicle(spec)
    config = from_mapping(vehicle.document(), spec, Path(spec).stem, overrides, via=via)
    elements = {key: i.element for key, i in vehicle.keys.items() if i.element}
    origins = {
        key: origin._replace(where=f"{spec}: {elements[key]}")
        if key in elements and not origin.override
        else origin
        for key, origin in config.origins.items()
    }
    given = [s for s in vehicle.stiffnesses if not config.origins[s.key].override]
    return replace(
        config,
        origins=origins,
        linearised=tuple(given),
        sources={k: e for k, e in elements.items() if not config.origins[k].override},
    )


def from_mapping(
    document: Mapping[Any, object],
    spec: str,
    label: str,
    overrides: Overrides | None = None,
    *,
    via: str = "--set",
) -> KartConfig:
    """Build one kart from the keys of a kart file; ``spec`` names it in messages.

    Raises
    ------
    InputError
        For an unknown key, a value of the wrong kind or unit, a missing key,
        or a value outside what the model is defined for.
    """
    values: dict[str, float] = {}
    text: dict[str, str] = {}
    origins: dict[str, Origin] = {}
    tyres: dict[str, TyreBlock] = {}
    problems: list[str] = []  # every one of the file's, a line each
    failed: list[str] = []
    lines = document.lines if isinstance(document, Document) else {}
    unknown = [key for key in document if not isinstance(key, str) or key not in KEYS]
    if unknown:
        listed = [f"'{printable(key)}'{suggest(str(key), list(KEYS))}" for key in unknown]
        problems.append(f"{spec}: unknown key{'s' if len(unknown) > 1 else ''} {', '.join(listed)}")
    for key, value in document.items():
        if not isinstance(key, str) or key not in KEYS:
            continue
        try:
            origin = Origin(f"{spec}: {key}", value, line=lines.get(key))
            _store(key, origin, values, text, origins, tyres)
        except InputError as error:
            problems.append(str(error))
            failed.append(key)
    try:
        values, tyres = _override(overrides or {}, via, values, text, origins, tyres, source=spec)
    except InputError as error:
        problems.append(str(error))
    first_unknown = lines.get(unknown[0]) if unknown else None
    with _on_lines(origins, {problems[0]: first_unknown} if first_unknown else {}):
        return build(spec, label, values, text, origins, tyres, problems=problems, failed=failed)


@contextlib.contextmanager
def _on_lines(origins: Mapping[str, Origin], known: Mapping[str, int]) -> Iterator[None]:
    """An input error raised inside, with the line in the file of each of its problems that
    ``known`` gives or that names a key the file gives (``kart.yaml: mass: …``)."""
    try:
        yield
    except InputError as error:
        for problem in str(error).splitlines():
            line = known.get(problem) or next(
                (o.line for o in origins.values() if o.line and problem.startswith(f"{o.where}: ")),
                None,
            )
            if line is not None:
                error.places.setdefault(problem, line)
        raise


def overridden(config: KartConfig, overrides: Overrides, *, via: str) -> KartConfig:
    """``config`` with ``overrides`` given as :func:`load_kart` gives them (``--set``): each
    replaces the other ways of giving its key, and the kart is checked again.

    What a file of another tool linearised, or where it gave a key, is kept for the keys
    it still gives.
    """
    values, text, origins = dict(config.values), dict(config.text), dict(config.origins)
    values, tyres = _override(
        overrides, via, values, text, origins, dict(config.tyres), source=config.source
    )
    built = build(config.source, config.label, values, text, origins, tyres)

    def kept(key: str) -> bool:
        return (key in values or key in text) and not origins[key].override

    return replace(
        built,
        linearised=built.linearised or tuple(s for s in config.linearised if kept(s.key)),
        sources={key: element for key, element in config.sources.items() if kept(key)},
    )


def _override(
    overrides: Overrides,
    via: str,
    values: dict[str, float],
    text: dict[str, str],
    origins: dict[str, Origin],
    tyres: dict[str, TyreBlock],
    *,
    source: str,
) -> tuple[dict[str, float], dict[str, TyreBlock]]:
    """The keys with ``overrides`` stored in ``text`` and ``origins`` and returned in
    ``values`` and ``tyres``, in order: a way of placing G or giving a stiffness replaces
    the file's; a relative one (:func:`relative`) changes the value ``source`` and the
    overrides before it give."""
    pairs = overrides.items() if isinstance(overrides, Mapping) else overrides
    for key, value in pairs:
        if key in COEFFICIENT_KEYS:
            tyres = _set_coefficient(key, value, via, source, tyres)
            values, tyres = without_alternatives(key, values, tyres)
            origins[key] = Origin(f"{via} {key}", value, override=True)
            continue
        if key not in KEYS:
            raise InputError(f"{via} {printable(key)}: unknown key{_suggest_key(key)}")
        if key in BLOCKS:
            raise InputError(_no_block_override(via, key))
        origin = Origin(f"{via} {key}", value, override=True)
        change = relative(value)
        if change is None:
            _refuse_plus(key, value, via)
            values, tyres = without_alternatives(key, values, tyres)
            _store(key, origin, values, text, origins, tyres)
            continue
        changed = _changed(key, *change, via, source, values, tyres, text)
        values, tyres = without_alternatives(key, values, tyres)
        values[key], origins[key] = changed, origin
    return values, tyres


def _set_coefficient(
    key: str, value: object, via: str, source: str, tyres: dict[str, TyreBlock]
) -> dict[str, TyreBlock]:
    """``tyres`` with the coefficient key ``key`` (``rear_tyre.pDy1``) set to ``value`` (a
    number, or a relative change of the block's), the block checked again.

    Raises
    ------
    InputError
        A block the kart does not give, a coefficient it does not give to change, a value
        that is no number or breaks the coefficient's rule.
    """
    name, coefficient = COEFFICIENT_KEYS[key]
    dimension = COEFFICIENT_SPECS[key].dimension
    assert dimension is not None
    change = relative(value)
    said = f"{via} {key}{''.join(change) if change else ''}"
    if name not in tyres:
        raise InputError(f"{said}: {source} gives no {name} block; give it there first")
    block = tyres[name]
    try:
        if change is None:
            _refuse_plus(key, value, via)
            number = parse_quantity(value, dimension)
        else:
            current = coefficient_of(key, tyres, source, said)
            operator, operand = change
            factor = split_quantity(operand)
            if operator == "*=":
                if factor is None or factor[1] or not math.isfinite(factor[0]):
                    raise InputError(f"{said}: expected a factor such as 1.05, got {operand!r}")
                number = current * factor[0]
            else:
                step = parse_quantity(operand, dimension)
                number = current + step if operator == "+=" else current - step
    except UnitError as error:
        raise InputError(f"{said}: {error}") from None
    try:
        checked = parse_block(name, block.coefficients | {coefficient: number}, f"{via} {name}")
    except InputError as error:  # parse_block names the block, then the coefficient
        raise InputError(
            str(error).replace(f"{via} {name}: {coefficient}: ", f"{said}: ")
        ) from None
    return {**tyres, name: replace(checked, gives=block.gives)}


def _suggest_key(key: str) -> str:
    """The hint for an unknown key: a kart-file key, or a tyre coefficient for a dotted one."""
    return suggest(key, list(COEFFICIENT_KEYS) if "." in key else list(KEYS))


#: The operators of a relative override: ``--set rear_track+=20mm``, the library's
#: ``rear_track="+=20mm"``.
RELATIVE = ("+=", "-=", "*=")


def relative(value: object) -> tuple[str, str] | None:
    """``"+=20 mm"`` → ``("+=", "20 mm")``: a relative override's operator and operand;
    None for an absolute value."""
    if not isinstance(value, str):
        return None
    written = value.strip()
    return (written[:2], written[2:].strip()) if written[:2] in RELATIVE else None


def _refuse_plus(key: str, value: object, via: str) -> None:
    """Refuse ``+20mm`` as a value: written as a change, it would set the key to 20 mm."""
    if not isinstance(value, str) or not value.strip().startswith("+"):
        return
    operand = value.strip()[1:].strip()
    wanted = f"--set {key}+={operand}" if via == "--set" else f"{key}='+={operand}'"
    raise InputError(
        f"{via} {key}: a leading + sets {key} to {operand}, it does not add it; "
        f"write {wanted} to add {operand}, or drop the + to set it"
    )


def _changed(
    key: str,
    operator: str,
    operand: str,
    via: str,
    source: str,
    values: Mapping[str, float],
    tyres: Mapping[str, TyreBlock],
    text: Mapping[str, str],
) -> float:
    """The value of ``key`` after a relative override, SI: what ``values`` give (or the kart
    gives, for a key the file gives another way) plus, less or times the operand."""
    where = f"{via} {key}{operator}{printable(operand)}"
    dimension = KEYS[key].dimension
    if dimension is None:
        raise InputError(f"{where}: {key} is text; {operator} changes a number")
    current = _current(key, values, tyres, text)
    if current is None:
        raise InputError(
            f"{where}: {source} gives no {key} to change; set it with "
            f"{'--set ' + key + '=VALUE' if via == '--set' else key + '=VALUE'}"
        )
    if operator == "*=":
        factor = split_quantity(operand)
        if factor is None or factor[1] or not math.isfinite(factor[0]):
            raise InputError(f"{where}: expected a factor such as 1.05, got {operand!r}")
        return current * factor[0]
    try:
        change = parse_quantity(operand, dimension)
    except UnitError as error:
        raise InputError(f"{where}: {error}") from None
    bare = split_quantity(operand)
    if dimension == "fraction" and bare is not None and not bare[1] and abs(change) >= 1:
        raise InputError(
            f"{where}: a bare number is a fraction ({operand} is {change:.0%}); did you "
            f"mean {operator}{operand}% (percentage points)?"
        )
    return current + change if operator == "+=" else current - change


def _current(
    key: str,
    values: Mapping[str, float],
    tyres: Mapping[str, TyreBlock],
    text: Mapping[str, str],
) -> float | None:
    """The value of ``key`` so far, SI: given, or the kart's for a key the file gives
    another way (G placed by another key, a stiffness per tyre, per axle or by a tyre
    block); None when neither."""
    if key in values:
        return values[key]
    if key not in ALTERNATIVES:
        return None
    try:
        differential = text.get("differential", Differential.LOCKED.value)
        kart, _linearised = kart_of(values, tyres, differential)
    except (ParameterError, KeyError):
        return None  # the file is incomplete or wrong; build() says how
    derived = geometry(kart) | stiffnesses(kart)
    derived |= {tyre: derived[axle] / 2 for tyre, axle in PER_TYRE.items()}
    return derived.get(key)


def assignment_label(key: str, value: str) -> str:
    """How a label shows an override: ``rear_track=1150mm``, or the change of a relative
    one, ``rear_track +20 mm``, ``rear_track -10 mm``, ``mass ×1.05``."""
    change = relative(value)
    if change is None:
        return f"{key}={value}"
    operator, operand = change
    if operator == "*=":
        return f"{key} ×{operand}"
    parts = split_number(operand)
    if parts is None:
        return f"{key} {operator[0]}{operand}"
    number, unit = parts
    negative = (operator == "-=") != number.startswith("-")
    shown = f"{'-' if negative else '+'}{number.lstrip('+-')} {unit}".rstrip()
    if key in KEYS and KEYS[key].dimension == "fraction" and unit == "%":
        shown += " points"
    return f"{key} {shown}"


def _no_block_override(via: str, key: str) -> str:
    keys = [TYRE_KEY[axle] for axle in BLOCKS[key]] + list(BLOCKS[key])
    return (
        f"{via} {key}: a tyre block is given in the kart file; set {' or '.join(keys)}, "
        f"or a coefficient as {key}.pDy1, instead"
    )


def _store(
    key: str,
    origin: Origin,
    values: dict[str, float],
    text: dict[str, str],
    origins: dict[str, Origin],
    tyres: dict[str, TyreBlock],
) -> None:
    origins[key] = origin
    value = origin.raw
    if key in BLOCKS:
        tyres[key] = parse_block(key, value, origin.where)
    elif KEYS[key].dimension is None:
        if isinstance(value, bool) or not isinstance(value, str | int | float):
            raise InputError(f"{origin.where}: expected text, got {type(value).__name__}")
        if key == "differential" and str(value).strip().lower() not in DIFFERENTIALS:
            raise InputError(
                f"{origin.where}: expected one of {', '.join(DIFFERENTIALS)}, got "
                f"{printable(value)!r}{suggest(str(value), DIFFERENTIALS)}"
            )
        text[key] = str(value).strip().lower() if key == "differential" else str(value)
    else:
        values[key] = parse_value(key, value, origin.where)


def build(
    spec: str,
    label: str,
    values: dict[str, float],
    text: dict[str, str],
    origins: dict[str, Origin],
    tyres: dict[str, TyreBlock] | None = None,
    *,
    problems: Iterable[str] = (),
    failed: Iterable[str] = (),
) -> KartConfig:
    """Check completeness and physical ranges, and make the :class:`KartConfig`.

    ``problems`` are those found reading the file, a line each; ``failed`` the keys whose
    values could not be read, which are then neither missing nor checked.

    Raises
    ------
    InputError
        With every problem, a line each: ``problems``, the keys missing, G placed or a
        stiffness given more or less than once, and every value out of range.
    """
    tyres = yielding(values, tyres or {})  # a key gives a stiffness beside a whole tyre
    found = list(problems)
    unread = set(failed)
    given = {
        axle: [way for way in WAYS[axle] if way in values or axle in _gives(tyres, way)]
        for axle in STIFFNESS_KEYS
    }
    missing = [
        f"'{k}' ({KEYS[k].meaning}, {describe(_dim(k))})"
        for k, s in KEYS.items()
        if s.required and k not in values and k not in unread
    ]
    missing += [
        f"'{axle}' ({KEYS[axle].meaning}, {describe(_dim(axle))}; or '{TYRE_KEY[axle]}' for "
        f"one tyre, or a '{WAYS[axle][2]}' block)"
        for axle, ways in given.items()
        if not ways and not unread & set(WAYS[axle])
    ]
    differential = text.get("differential", Differential.LOCKED.value)
    missing += [
        f"'{k}' ({KEYS[k].meaning}, {describe(_dim(k))}; needed for differential: {differential})"
        for k, s in KEYS.items()
        if differential in s.required_for and k not in values and k not in unread
    ]
    if missing:
        found.append(f"{spec}: missing key{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
    placements = [k for k in CG_PLACEMENTS if k in values]
    if len(placements) != 1 and not unread & set(CG_PLACEMENTS):
        placed = " and ".join(placements) if placements else "none of them"
        found.append(
            f"{spec}: G must be placed by exactly one of {', '.join(CG_PLACEMENTS)}; "
            f"the file gives {placed}"
        )
    for axle, ways in given.items():
        if len(ways) > 1:
            found.append(
                f"{spec}: {NAMES[axle]} must be given by exactly one of "
                f"{', '.join(WAYS[axle])}; the file gives {' and '.join(ways)}"
            )
    if found:
        # the values that were read are still checked, on stand-ins for the rest
        stood_in = _stand_ins(values, differential, placements)
        found += _out_of_range(spec, stood_in, {}, differential, origins, set(values))[0]
        raise InputError("\n".join(dict.fromkeys(found)))
    given_keys = set(values) | set(tyres)
    broken, built = _out_of_range(spec, values, tyres, differential, origins, given_keys)
    if built is not None and not broken:  # a rule broken on no key given: still refused
        broken = [f"{spec}: {v.key}: {v.rule}" for v in built.violations if np.any(v.where)][:1]
    if broken or built is None:
        raise InputError("\n".join(broken))
    config = KartConfig(label, spec, values, text, origins, tyres, built.linearised)
    config.__dict__["kart"] = built.kart  # the cached_property's value: this kart, just checked
    return config


def _stand_ins(
    values: Mapping[str, float],
    differential: str,
    placements: list[str],
) -> dict[str, float]:
    """``values`` completed, so that the model's rules can be checked on the values a file
    gives while others are missing or given twice: the first of the ways given, else 1 for
    each key missing (half, for G's placement, as a weight fraction) and for a stiffness from
    a tyre block, whose loads come from values that may be missing. A stand-in breaks no
    rule of its own."""
    completed = {k: v for k, v in values.items() if k not in CG_PLACEMENTS}
    fraction = next(k for k in CG_PLACEMENTS if KEYS[k].dimension == "fraction")
    completed |= {placements[0]: values[placements[0]]} if placements else {fraction: 0.5}
    for per_axle, per_tyre, _block in WAYS.values():
        if per_axle in values:
            completed.pop(per_tyre, None)
        elif per_tyre not in values:
            completed[per_axle] = 1.0
    for key, spec in KEYS.items():
        needed = spec.required or differential in spec.required_for
        if needed and spec.dimension is not None:
            completed.setdefault(key, 1.0)
    return completed


def _out_of_range(
    spec: str,
    values: Mapping[str, float],
    tyres: Mapping[str, TyreBlock],
    differential: str,
    origins: Mapping[str, Origin],
    given: set[str],
) -> tuple[list[str], Assembled | None]:
    """A line for each key of ``given`` whose value breaks a rule of the model (the first
    rule it breaks), in the order :func:`kart_of` checks them, and the kart assembled
    (None when none could be)."""
    placements = [k for k in CG_PLACEMENTS if k in values]
    try:
        built = assembled(values, tyres, differential)
    except ParameterError as refused:
        return [f"{spec}: {refused.key}: {refused.rule}"], None
    found: dict[str, str] = {}
    for violation in built.violations:
        if not np.any(violation.where):
            continue
        error = (
            _block_error(built, violation)
            if violation.key in tyres
            else ParameterError(violation.key, violation.rule)
        )
        # A rule on a derived symbol (b from a, say) is reported on the key given.
        key = error.key
        if key not in origins:
            key = TYRE_KEY.get(key, key) if TYRE_KEY.get(key) in values else placements[0]
        if key not in given or key in found:
            continue
        # where G is follows from the wheelbase: a bad or missing one says it all
        outside = error.rule.startswith("puts G outside")
        if outside and (WHEELBASE in found or not {WHEELBASE, key} <= given):
            continue
        where, raw, *_ = origins.get(key, Origin(f"{spec}: {key}", values.get(key)))
        got = "" if key in tyres else f", got {str(raw)[:40]!r}"
        if relative(raw) is not None and key in values:
            unit = DIMENSIONS[_dim(key)].si_unit
            got = f", got {f'{_number(values[key])} {unit}'.rstrip()} from {key}{raw}"
        found[key] = f"{where}: {error.rule}{got}"
    return list(found.values()), built


def _gives(tyres: Mapping[str, TyreBlock], name: str) -> tuple[str, ...]:
    block = tyres.get(name)
    return block.gives if block is not None else ()


def kart_of(
    values: Mapping[str, ArrayLike],
    tyres: Mapping[str, TyreBlock],
    differential: str = Differential.LOCKED.value,
) -> tuple[Kart, tuple[TyreStiffness, ...]]:
    """The model kart from key values in SI (arrays broadcast), with how its tyres were linearised.

    A one-tyre stiffness is half the axle's; a tyre block is linearised at its
    tyre's static load, the axle's share of the weight halved. ``differential``
    is the text of the ``differential`` key (:attr:`KartConfig.differential`).

    Raises
    ------
    ParameterError
        Naming the key (or tyre block) whose value is outside the model's range.
    """
    built = assembled(values, tyres, differential)
    for violation in built.violations:
        if np.any(violation.where):
            if violation.key in tyres:
                raise _block_error(built, violation)
            raise ParameterError(violation.key, violation.rule)
    return built.kart, built.linearised


class Assembled(NamedTuple):
    """A kart of key values, unchecked, with every rule and where its elements break it."""

    kart: Kart
    violations: list[Violation]
    linearised: tuple[TyreStiffness, ...]
    per_tyre: dict[str, Any]  #: each block-given stiffness per tyre, by axle key
    loads: dict[str, Any]  #: the static load per tyre it was taken at, N


def assembled(
    values: Mapping[str, ArrayLike],
    tyres: Mapping[str, TyreBlock],
    differential: str = Differential.LOCKED.value,
) -> Assembled:
    """What :func:`kart_of` builds, element by element: the kart whole, and the rules its
    elements break (in the order :func:`kart_of` reports them) rather than an error, so that
    a sampler can replace the elements that break one and keep the rest. ``differential``
    as for :func:`kart_of` (:attr:`KartConfig.differential`). A coefficient key's values
    (``rear_tyre.pDy1``, :data:`~kartcli.inputs.tyre_keys.COEFFICIENT_KEYS`) go into
    their block, and break its rules under that key."""
    coefficient_rules = [
        Violation(key, *broken)
        for key, value in values.items()
        if key in COEFFICIENT_KEYS
        and (broken := coefficient_rule(COEFFICIENT_KEYS[key][1], value)) is not None
    ]
    values, tyres = with_coefficients(values, tyres)
    model: dict[str, Any] = {
        k: v for k, v in values.items() if KEYS[k].linear and k not in PER_TYRE
    }
    model["differential"] = differential
    for tyre_key, axle in PER_TYRE.items():
        if tyre_key in values:
            model[axle] = 2 * values[tyre_key]
    from_blocks = {axle: block for block in tyres.values() for axle in block.gives}
    model.update(dict.fromkeys(from_blocks, 1.0))  # until the loads are known
    kart, violations = assemble(**model)
    violations = coefficient_rules + violations
    if not from_blocks:
        return Assembled(kart, violations, (), {}, {})
    from kartcli.dynamics.tyres import static_axle_loads

    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        front, rear = static_axle_loads(kart.m, kart.a, kart.b, GRAVITY)
    linearised = []
    axles: dict[str, ArrayLike] = {}
    per_tyres: dict[str, Any] = {}
    loads: dict[str, Any] = {}
    found = list(violations)  # the stand-in 1.0 of a block's stiffness breaks no rule
    for axle, block in from_blocks.items():
        load = np.divide(front if axle.startswith("front") else rear, 2)
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            per_tyre = np.asarray(block.per_tyre(axle, load), dtype=float)
        bad = ~(np.isfinite(per_tyre) & (per_tyre > 0))
        found.append(Violation(block.name, f"{block.describe(axle)} give no positive {axle}", bad))
        per_tyres[axle], loads[axle] = per_tyre, load
        axles[_symbol(axle)] = _scalar(2 * per_tyre)
        if per_tyre.ndim == 0:
            linearised.append(TyreStiffness(axle, float(per_tyre), float(load), block.name))
    kart = replace(kart, **axles)
    # the model's rules once more, on the stiffnesses the blocks gave
    found += key_violations(kart.violations())
    return Assembled(kart, found, tuple(linearised), per_tyres, loads)


def _block_error(built: Assembled, violation: Violation) -> ParameterError:
    """kart_of's error for a tyre block that gives no positive stiffness: its first such
    value and the load it was taken at."""
    block_axles = [a for a in built.per_tyre if violation.rule.endswith(f"give no positive {a}")]
    axle = block_axles[0]
    per_tyre = built.per_tyre[axle]
    bad = np.flatnonzero(np.broadcast_to(violation.where, np.shape(per_tyre)))
    worst = float(per_tyre.ravel()[bad[0]])
    at = float(np.broadcast_to(built.loads[axle], per_tyre.shape).ravel()[bad[0]])
    description = violation.rule.removesuffix(f" give no positive {axle}")
    return ParameterError(
        violation.key,
        f"{description} give a {KEYS[axle].dimension} of {worst:g} "
        f"{DIMENSIONS[_dim(axle)].si_unit} per tyre at Fz = {at:.1f} N; expected a "
        "positive one",
    )


def _scalar(array: Any) -> ArrayLike:
    return float(array) if getattr(array, "ndim", 0) == 0 else array


def _dim(key: str) -> str:
    dimension = KEYS[key].dimension
    assert dimension is not None
    return dimension


def parse_assignment(item: str, option: str = "--set") -> tuple[str, str]:
    """``"rear_track=1.15 m"`` → ``("rear_track", "1.15 m")``, checking the key; a relative
    one keeps its operator with the value, as the library writes it: ``"rear_track+=20mm"``
    → ``("rear_track", "+=20mm")`` (:func:`relative`)."""
    key, sep, value = item.partition("=")
    key = key.strip()
    operator = ""
    if key[-1:] in ("+", "-", "*"):
        operator, key = key[-1] + "=", key[:-1].strip()
    if not sep or not key:
        raise InputError(
            f"{option} {item!r}: expected KEY=VALUE (or KEY+=VALUE, KEY-=VALUE, KEY*=FACTOR), "
            f"e.g. {option} mass=170kg"
        )
    if key in COEFFICIENT_KEYS:
        return key, operator + value.strip()
    if key not in KEYS:
        raise InputError(f"{option} {printable(key)}: unknown key{_suggest_key(key)}")
    if key in BLOCKS:
        raise InputError(_no_block_override(option, key))
    if operator and KEYS[key].dimension is None:
        raise InputError(f"{option} {key}{operator}: {key} is text; {operator} changes a number")
    if operator == "*=" and split_quantity(value) is None:
        raise InputError(f"{option} {key}*=: expected a factor such as 1.05, got {value!r}")
    if not operator and KEYS[key].dimension is not None and split_quantity(value) is None:
        raise InputError(f"{option} {key}: expected {describe(_dim(key))}, got {value!r}")
    return key, operator + value.strip()
