"""The key table, :data:`kartcli.inputs.keys.KEYS`, is the one declaration of the kart keys:
it refers to the model's own symbols, and no other module lists keys."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path
from typing import Any

import pytest

import kartcli
from kartcli import dynamics
from kartcli.dynamics import derivatives
from kartcli.inputs.columns import COLUMNS
from kartcli.inputs.karts import model_values
from kartcli.inputs.keys import KEY_OF_SYMBOL, KEYS, ORDINARY
from tests.conftest import PARAMETER_SETS

PACKAGE = Path(kartcli.__file__).parent

#: The names the scan counts: every key that takes a number, and the tyre blocks. The
#: text keys ``name``, ``description`` and ``differential`` are words that name other
#: things too (a requirement's name, the field ``Kart.differential``).
NAMED = {key for key, spec in KEYS.items() if spec.dimension is not None} | {
    spec.tyre_block for spec in KEYS.values() if spec.tyre_block is not None
}

#: The modules allowed a listing of keys, and why. Each must still have one: an entry
#: that is no longer needed fails, so that the list only shrinks.
ALLOWED = {
    # the import of another tool's vehicle file: which of its elements gives which key
    "inputs/fastest_lap.py",
}


def _listings(tree: ast.AST) -> list[tuple[int, list[str]]]:
    """Every literal collection (tuple, list, set, dict keys) and every call's keywords
    that name two or more keys, with its line."""
    found = []
    for node in ast.walk(tree):
        names: list[object] = []
        if isinstance(node, ast.Tuple | ast.List | ast.Set):
            names = [e.value for e in node.elts if isinstance(e, ast.Constant)]
        elif isinstance(node, ast.Dict):
            names = [k.value for k in node.keys if isinstance(k, ast.Constant)]
        elif isinstance(node, ast.Call):
            names = [k.arg for k in node.keywords]
        keys = [n for n in names if isinstance(n, str) and n in NAMED]
        if len(keys) >= 2:
            found.append((getattr(node, "lineno", 0), keys))
    return found


def test_no_module_but_the_key_table_lists_kart_keys() -> None:
    """Rule: outside ``kartcli/inputs/keys.py``, no literal tuple, list, set or dict (its
    keys), and no call's keyword arguments, name two or more kart keys. One key may be
    named where its own meaning is used (``KEYS["wheelbase"]``); a list of them is
    derived from :data:`KEYS` (a flag or field of :class:`KeySpec`), so that adding a
    key, or changing what one is, is one edit."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(PACKAGE).as_posix()
        if name == "inputs/keys.py":
            continue
        listings = _listings(ast.parse(path.read_text(encoding="utf-8")))
        if listings:
            found[name] = listings
    unexpected = {name: lines for name, lines in found.items() if name not in ALLOWED}
    assert not unexpected, f"kart keys listed outside kartcli/inputs/keys.py: {unexpected}"
    assert set(found) == ALLOWED, f"no longer lists keys: {ALLOWED - set(found)}"


def test_the_scan_finds_a_listing() -> None:
    """The scan itself: each kind of listing is found, a single key is not."""
    source = (
        "a = ('mass', 'wheelbase')\nb = {'rear_track': 1, 'mass': 2}\n"
        "c = f(mass=1, rear_tyre=2)\nd = KEYS['mass']\ne = ('mass', 'name', 'differential')\n"
    )
    lines = [line for line, _keys in _listings(ast.parse(source))]
    assert lines == [1, 2, 3]


def test_every_symbol_is_the_model_s_and_every_model_field_has_a_key() -> None:
    """The table's symbols are attributes of dynamics.Kart, and each of the model's
    parameters (its fields, the sensitivity coordinates) has exactly one key."""
    kart = PARAMETER_SETS["reference"]
    for key, spec in KEYS.items():
        if spec.symbol is not None:
            assert hasattr(kart, spec.symbol), key
    fields = {f.name for f in dataclasses.fields(dynamics.Kart)}
    assert fields <= set(KEY_OF_SYMBOL)
    assert set(derivatives.PARAMETERS) <= set(KEY_OF_SYMBOL)
    symbols = [spec.symbol for spec in KEYS.values() if spec.symbol is not None]
    assert len(symbols) == len(set(symbols))


def test_what_the_table_says_of_the_model_is_the_model_s() -> None:
    """The key table names the model without importing it (``kartcli --help`` loads the
    columns, which are derived from it, and must not load numpy): the differentials each
    key is required for are those whose own symbols hold the key's, and the ordinary
    counterpart's keys make the model's ordinary counterpart."""
    for key, spec in KEYS.items():
        needed = [kind.value for kind, symbols in dynamics.NEEDED.items() if spec.symbol in symbols]
        assert list(spec.required_for) == needed, key
    kart = PARAMETER_SETS["reference"]
    ordinary = kart.ordinary()
    for key, value in ORDINARY.items():
        assert getattr(ordinary, KEYS[key].symbol or "") == value, key


def test_the_key_columns_are_the_keys() -> None:
    """Every key with a value or a symbol is an output column in its SI unit."""
    for key, spec in KEYS.items():
        assert (key in COLUMNS) == spec.is_column, key
        if spec.is_column:
            assert COLUMNS[key].si_unit == spec.si_unit, key
            assert COLUMNS[key].table_unit == (spec.table_unit or spec.si_unit), key


def test_model_values_are_the_kart_s_symbols() -> None:
    """G placed each of three ways and a stiffness per tyre give the same symbols."""
    kart = PARAMETER_SETS["reference"]
    base: dict[str, Any] = {KEY_OF_SYMBOL[s]: getattr(kart, s) for s in ("m", "J", "l", "t2", "C2")}
    base |= {"front_tyre_cornering_stiffness": kart.C1 / 2, "rear_slip_stiffness": kart.Cx2}
    for placement in ("a", "b", "rear_weight_fraction"):
        values = model_values({**base, KEY_OF_SYMBOL[placement]: getattr(kart, placement)})
        for symbol in dynamics.MODEL_SYMBOLS:
            assert values[symbol] == pytest.approx(getattr(kart, symbol)), symbol
