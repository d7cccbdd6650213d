"""``kartcli show``: the parsed parameters in SI and engineering units."""

from __future__ import annotations

from typing import TYPE_CHECKING

from kartcli.analysis.result import Result, Value, clean
from kartcli.cli.options import (
    Columns,
    Configs,
    FormatOption,
    Output,
    Sets,
    Strict,
    destination,
    load,
)
from kartcli.inputs.columns import COLUMNS, Column

if TYPE_CHECKING:
    from kartcli.inputs.karts import KartConfig

SHOW_COLUMNS = ("config", "parameter", "value", "unit", "engineering", "source")
#: What a narrow terminal keeps of a show table: the value read, in SI with its unit, before
#: the same in engineering units and where it came from; a long text (the description)
#: wraps in its column.
SHOW_RANKS = {"value": 2, "unit": 2, "engineering": 1, "source": 0}


def command(
    configs: Configs,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """The parsed parameters in SI and engineering units, with derived a, b and weight split."""
    from kartcli.cli.writers import emit

    out = destination("show", fmt, output, columns, strict)
    karts = load(configs, sets, warn=out.warn)
    emit(rows(karts), out, configs=karts)


def rows(configs: list[KartConfig]) -> Result:
    """Every key given (from the file or ``--set``), then the derived placement of G and the
    stiffnesses of one tyre and of the axle, however they were given, with the loads a Magic
    Formula tyre was linearised at."""
    from kartcli.inputs.karts import geometry
    from kartcli.inputs.keys import KEYS

    found: list[dict[str, Value]] = []
    for config in configs:
        for key in KEYS:
            if key in config.text:
                said = "--set" if config.origins[key].override else "file"
                found.append(_row(config, key, config.text[key], "", said))
            elif key in config.tyres:
                found += _block_rows(config, key)
            elif key in config.values:
                given = config.origins[key].override
                origin = "--set" if given else config.sources.get(key, "file")
                unused = " (unused by the model)" if config.unused(key) else ""
                unused = unused or ("" if KEYS[key].linear else " (nonlinear model)")
                si_unit = KEYS[key].si_unit
                found.append(_row(config, key, config.values[key], si_unit, origin + unused))
        derived = geometry(config.kart)
        for key, value in derived.items():
            if key not in config.values:
                found.append(_row(config, key, value, KEYS[key].si_unit, "derived"))
        front = 1 - derived["rear_weight_fraction"]  # shown in % like the rear fraction
        percent = COLUMNS["rear_weight_fraction"]
        found.append(_row(config, "front_weight_fraction", front, "", "derived", percent))
        found += _stiffness_rows(config)
    result = Result("Kart parameters", SHOW_COLUMNS, found)
    result.layout = lambda colour: _table(result, colour)
    return result


def _table(result: Result, colour: bool) -> str:
    """The rows as a table fitted to the terminal with :data:`SHOW_RANKS`."""
    from kartcli.cli.render import WIDTH, to_table

    return to_table(result, colour=colour, width=WIDTH.get(), ranks=SHOW_RANKS)


_NEWTON = Column("N", "N")
_NUMBER = Column("", "")


def _block_rows(config: KartConfig, key: str) -> list[dict[str, Value]]:
    """A tyre block's coefficients, one row each (``front_tyre.pKy1``)."""
    given = config.origins[key].raw
    found = []
    for name, value in config.tyres[key].coefficients.items():
        source = "file" if isinstance(given, dict) and name in given else "default"
        source = "--set" if f"{key}.{name}" in config.origins else source
        column, unit = (_NEWTON, "N") if name == "nominal_load" else (_NUMBER, "")
        found.append(_row(config, f"{key}.{name}", value, unit, source, column))
    return found


def _stiffness_rows(config: KartConfig) -> list[dict[str, Value]]:
    """Each axle stiffness and one tyre's: the one not given derived from the one given, and
    the static load of each tyre whose stiffness came from its Magic Formula coefficients."""
    from kartcli.inputs.fastest_lap import FASTEST_LAP_GRAVITY
    from kartcli.inputs.karts import stiffnesses
    from kartcli.inputs.keys import KEYS
    from kartcli.inputs.tyre_keys import BLOCKS, GRAVITY, TYRE_KEY

    axles = stiffnesses(config.kart)
    linear = {s.key: s for s in config.linearised}
    found: list[dict[str, Value]] = []
    loads: set[str] = set()
    for axle, value in axles.items():
        tyre_key = TYRE_KEY[axle]
        unit = KEYS[axle].si_unit
        if axle in linear:
            s = linear[axle]
            end = "front" if axle.startswith("front") else "rear"
            if end not in loads:
                loads.add(end)
                share = "m g b / 2l" if end == "front" else "m g a / 2l"
                load_source = (
                    f"derived: {share}, g = {GRAVITY:g} m/s²"
                    if s.tyre in BLOCKS
                    else f"{s.tyre}: {share} of the file, g = {FASTEST_LAP_GRAVITY:g} m/s²"
                )
                found.append(_row(config, f"{end}_tyre_load", s.load, "N", load_source, _NEWTON))
            if s.tyre in BLOCKS:
                at = f"derived: {s.tyre} at {s.load:.1f} N"
                found.append(_row(config, tyre_key, s.per_tyre, unit, at))
                found.append(_row(config, axle, value, unit, f"derived: 2 × {tyre_key}"))
                continue
        if axle in config.values:
            found.append(_row(config, tyre_key, value / 2, unit, f"derived: {axle} / 2"))
        elif tyre_key in config.values:
            found.append(_row(config, axle, value, unit, f"derived: 2 × {tyre_key}"))
    return found


def _row(
    config: KartConfig,
    key: str,
    value: object,
    unit: str,
    source: str,
    column: Column | None = None,
) -> dict[str, Value]:
    if isinstance(value, str):
        shown: Value = value
        engineering = value  # text is shown as it is, also where a table has no room for value
    else:
        shown = clean(value)
        column = column or COLUMNS[key]
        number = float(value) * column.scale  # type: ignore[arg-type]
        engineering = f"{number:.6g} {column.table_unit}".rstrip()
    return {
        "config": config.label,
        "parameter": key,
        "value": shown,
        "unit": unit,
        "engineering": engineering,
        "source": source,
    }
