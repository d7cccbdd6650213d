"""Kart files are read with YAML 1.2's core schema for plain scalars, not YAML 1.1's:
``11:1`` is no base-60 integer, ``010`` no octal, ``yes``/``no``/``on``/``off`` no booleans
(docs/kart-file.md). Each case against what YAML 1.1 made of it."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from kartcli.inputs.karts import SHIPPED_DIR, load_kart

REFERENCE = (SHIPPED_DIR / "reference.yaml").read_text()


def kart_file(tmp_path: Path, **lines: str) -> str:
    """The reference kart with ``key: value`` lines written as given, in place of its own."""
    kept = [line for line in REFERENCE.splitlines() if line.split(":")[0] not in lines]
    path = tmp_path / "kart.yaml"
    path.write_text("\n".join([*kept, *(f"{k}: {v}" for k, v in lines.items())]) + "\n")
    return str(path)


@pytest.mark.parametrize(
    ("written", "read", "yaml11"),
    [
        ("11:1", 11.0, 661.0),  # base 60 in YAML 1.1
        ("1:30:0", None, 5400.0),  # no ratio: refused, not 5400
        ("010", 10.0, 8.0),  # octal in YAML 1.1
        ("0o12", 10.0, None),  # YAML 1.2's octal
        ("1_0", None, 10.0),  # YAML 1.1 drops underscores
        ("12", 12.0, 12.0),
        ("1.2e1", 12.0, None),  # text in YAML 1.1 (its exponent wants a sign)
    ],
)
def test_a_number_is_read_as_yaml_1_2_writes_it(tmp_path, written, read, yaml11) -> None:
    path = kart_file(tmp_path, steering_ratio=written)
    if read is None:
        with pytest.raises(ValueError, match="steering_ratio"):
            load_kart(path)
    else:
        assert load_kart(path).kart.steering_ratio == read
    # what YAML 1.1 (PyYAML's own safe loader) made of it, None for text
    assert yaml.safe_load(f"v: {written}")["v"] == (written if yaml11 is None else yaml11)


@pytest.mark.parametrize("word", ["yes", "no", "on", "off", "y", "n"])
def test_yes_no_on_off_are_text_not_booleans(tmp_path, word) -> None:
    """A name of ``yes`` is the text 'yes' (YAML 1.1 made it True, refused as no text)."""
    assert load_kart(kart_file(tmp_path, name=word)).text["name"] == word


@pytest.mark.parametrize("word", ["true", "True", "false"])
def test_true_and_false_are_still_booleans(tmp_path, word) -> None:
    """YAML 1.2 keeps these booleans, so a name of ``true`` is refused as no text."""
    with pytest.raises(ValueError, match="name: expected text, got bool"):
        load_kart(kart_file(tmp_path, name=word))


def test_the_requirements_reader_keeps_its_own_rules(tmp_path) -> None:
    """Requirement specs read each scalar's text themselves (tests/test_requirements.py):
    the core-schema loader is the kart files'."""
    from kartcli.inputs.karts import _loader_class

    assert _loader_class(core_schema=True) is not _loader_class()
