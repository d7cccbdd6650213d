"""A kart file's text with its tyres' λμy set: what ``calibrate --write-config`` writes.

The file is edited as text, not dumped again, so that every other value, its unit as
written and every comment stay as they were: the ``lambda_muy`` scalar of each tyre
block is replaced (or a line added at the block's first key), the ``name`` gets its
new text, and the comment lines go first. Each λμy is written as Python's ``repr`` of
the float, the shortest text that reads back as the same float, so that a command
reading the file computes with exactly the values the calibration used.

:func:`check_calibrated` reads the result back and refuses it unless it gives the same
kart with only λμy and the name changed (a file whose blocks are YAML aliases, say).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from kartcli.errors import InputError
from kartcli.inputs.tyre_keys import LAMBDA_MUY

if TYPE_CHECKING:
    from kartcli.inputs.karts import KartConfig

__all__ = ["calibrated_text", "check_calibrated"]


def _entry(mapping: Any, key: str) -> tuple[Any, Any] | None:
    """The (key node, value node) of ``key`` in a mapping node, None when absent."""
    for k, v in mapping.value:
        if getattr(k, "value", None) == key:
            return k, v
    return None


def _insertion(mapping: Any, text: str, key: str, value: str) -> tuple[int, int, str]:
    """The edit that adds ``key: value`` to a mapping node: a line before its first key in
    block style, an entry after the ``{`` in flow style."""
    if mapping.flow_style or not mapping.value:
        at = mapping.start_mark.index + 1
        return at, at, f" {key}: {value},"
    first = mapping.value[0][0].start_mark
    line_start = first.index - first.column
    return line_start, line_start, " " * first.column + f"{key}: {value}\n"


def calibrated_text(
    spec: str,
    text: str,
    lambdas: Mapping[str, float],
    name: str,
    comment: Sequence[str],
) -> str:
    """``text`` (a kart file's) with ``lambda_muy`` of each block in ``lambdas`` set, its
    ``name`` set to ``name``, and ``comment`` (lines without ``#``) first.

    Raises
    ------
    InputError
        Naming ``spec``, when the file is not a mapping or lacks a block of ``lambdas``.
    """
    from kartcli.inputs.karts import yaml_node

    root = yaml_node(spec, text)
    if root is None or not hasattr(root, "value") or not isinstance(root.value, list):
        raise InputError(f"{spec}: expected a mapping of kart parameters")
    edits: list[tuple[int, int, str]] = []
    for block, factor in lambdas.items():
        found = _entry(root, block)
        if found is None or not isinstance(found[1].value, list):
            raise InputError(f"{spec}: no '{block}' block to write {LAMBDA_MUY} into")
        mapping = found[1]
        written = repr(float(factor))
        scalar = _entry(mapping, LAMBDA_MUY)
        if scalar is None:
            edits.append(_insertion(mapping, text, LAMBDA_MUY, written))
        else:
            node = scalar[1]
            edits.append((node.start_mark.index, node.end_mark.index, written))
    quoted = json.dumps(name, ensure_ascii=False)
    named = _entry(root, "name")
    if named is None:
        edits.append(_insertion(root, text, "name", quoted))
    else:
        edits.append((named[1].start_mark.index, named[1].end_mark.index, quoted))
    for start, end, new in sorted(edits, reverse=True):
        text = text[:start] + new + text[end:]
    header = "".join(f"# {line}\n" if line else "#\n" for line in comment)
    return header + text


def check_calibrated(
    spec: str, config: KartConfig, text: str, lambdas: Mapping[str, float]
) -> None:
    """Refuse ``text`` unless it reads as ``config`` with only λμy (``lambdas``) and the name
    changed.

    Raises
    ------
    InputError
        Naming ``spec`` and the first value that differs.
    """
    from kartcli.inputs.karts import _parse_yaml, from_mapping

    document = _parse_yaml(spec, text)
    written = from_mapping(document, spec, config.label)
    why = ""
    if written.values != config.values:
        why = "its values"
    elif {k: v for k, v in written.text.items() if k != "name"} != {
        k: v for k, v in config.text.items() if k != "name"
    }:
        why = "its text keys"
    elif set(written.tyres) != set(config.tyres):
        why = "its tyre blocks"
    else:
        for block, tyre in config.tyres.items():
            expected = {LAMBDA_MUY: 1.0} | tyre.coefficients
            if block in lambdas:
                expected[LAMBDA_MUY] = float(lambdas[block])
            if {LAMBDA_MUY: 1.0} | written.tyres[block].coefficients != expected:
                why = f"its {block}"
    if why:
        raise InputError(
            f"{spec}: cannot write the calibrated config by editing the file ({why} would "
            "change); write its tyre blocks without YAML anchors or aliases"
        )
