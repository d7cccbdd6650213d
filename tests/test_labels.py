"""Config labels: two rows carry the same label exactly when their configs were named alike."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from hypothesis import example, given, settings
from hypothesis import strategies as st

from kartcli.inputs.karts import distinct_labels, load_kart

REFERENCE = load_kart("reference")

#: Names as a user types them: shipped names, and paths whose stems collide.
sources = st.lists(
    st.sampled_from(
        [
            "reference",
            "oversteer",
            "kart",
            "kart.yaml",
            "./kart.yaml",
            "a/kart.yaml",
            "b/kart.yaml",
            "kart.v2",
            "kart.v2.yaml",
            "a/reference.yaml",
        ]
    ),
    min_size=1,
    max_size=6,
)


@given(sources)
@example(["kart.v2", "kart.v2.yaml", "a/kart.yaml"])  # a path's label equal to another's stem
@settings(max_examples=500)
def test_labels_are_equal_exactly_when_the_names_are(names: list[str]) -> None:
    configs = [replace(REFERENCE, source=n, label=Path(n).stem) for n in names]
    labels = [c.label for c in distinct_labels(configs)]
    for i, first in enumerate(names):
        for j, second in enumerate(names):
            assert (labels[i] == labels[j]) is (first == second), (names, labels)


def test_stems_are_kept_while_they_tell_the_configs_apart() -> None:
    configs = [replace(REFERENCE, source=n, label=Path(n).stem) for n in ("a/kart.yaml", "b.yaml")]
    assert [c.label for c in distinct_labels(configs)] == ["kart", "b"]
