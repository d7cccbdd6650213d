"""Where the configs shipped with kartcli are, without importing anything heavy.

Shell completion lists them on every TAB, so this module imports nothing but
the standard library; :mod:`kartcli.inputs.karts` reads them.
"""

from __future__ import annotations

from pathlib import Path


def _shipped_dir() -> Path:
    """Where the shipped configs are: in the installed package, where the wheel puts the
    repository's ``configs/``, or in that directory itself when run from a source tree
    (an editable install imports kartcli from the checkout)."""
    package = Path(__file__).parent.parent  # kartcli/, above kartcli/inputs/
    installed = package / "configs"
    return installed if installed.is_dir() else package.parent / "configs"


SHIPPED_DIR = _shipped_dir()
#: Files of the shipped configs directory that are not karts: the example
#: requirements file of ``kartcli check``, checked against the shipped karts.
NOT_KARTS = frozenset({"requirements"})


def shipped_configs() -> list[str]:
    """Names of the configs installed with kartcli."""
    return sorted(p.stem for p in SHIPPED_DIR.glob("*.yaml") if p.stem not in NOT_KARTS)


def is_vehicle_file(spec: str) -> bool:
    """Whether a config argument names a fastest-lap vehicle file (by its ``.xml`` suffix).

    Decided without importing the XML reader, which only such a file needs.
    """
    return Path(spec).suffix.lower() == ".xml"


def _examples_dir() -> Path:
    """Where the documentation's example inputs are: in the installed package, where the
    wheel puts the repository's ``docs/examples/``, or in that directory itself when run
    from a source tree."""
    package = Path(__file__).parent.parent  # kartcli/, above kartcli/inputs/
    installed = package / "docs" / "examples"
    return installed if installed.is_dir() else package.parent / "docs" / "examples"


EXAMPLES_DIR = _examples_dir()


def shipped_file(name: str) -> Path | None:
    """The file shipped with kartcli that ``name``, a bare file name with its suffix
    (``club-kart.xml``, ``requirements.yaml``), names: one of the documentation's example
    inputs, else a file of the shipped configs directory. None when ``name`` has a
    directory part or no suffix, or nothing shipped is called that. Callers ask only once
    no file of that name exists, so a file of one's own always comes first."""
    if Path(name).name != name or not Path(name).suffix:
        return None
    for directory in (EXAMPLES_DIR, SHIPPED_DIR):
        if (directory / name).is_file():
            return directory / name
    return None
