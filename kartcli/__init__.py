"""kartcli: handling and stability of karts and other locked-axle vehicles.

As a library::

    import kartcli
    kart = kartcli.load("reference")      # a shipped config, or a kart file
    kart.critical_speed()                 # m/s; nan when stable at every speed
    kartcli.sweep(["reference"], vary={"speed": "5:40:1"})   # a polars DataFrame
    kart.step_steer("60 km/h")            # kartcli step-steer's rows, a DataFrame too

The names below are imported on first use, so ``import kartcli`` loads
neither numpy nor yaml, rich, polars or typer. The numeric core is
:mod:`kartcli.dynamics`; the model is written out in docs/model.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from kartcli.api import (
        Kart,
        Log,
        Stability,
        check,
        load,
        montecarlo,
        read_log,
        sensitivity,
        sweep,
        target,
    )
    from kartcli.errors import InputError, KartcliError, ModelWarning, NotComputableError
    from kartcli.manoeuvre import Manoeuvre

#: Public name → the module that defines it.
_PUBLIC = {
    "Kart": "kartcli.api",
    "Stability": "kartcli.api",
    "check": "kartcli.api",
    "load": "kartcli.api",
    "montecarlo": "kartcli.api",
    "sensitivity": "kartcli.api",
    "Log": "kartcli.api",
    "read_log": "kartcli.api",
    "sweep": "kartcli.api",
    "target": "kartcli.api",
    "Manoeuvre": "kartcli.manoeuvre",
    "InputError": "kartcli.errors",
    "KartcliError": "kartcli.errors",
    "ModelWarning": "kartcli.errors",
    "NotComputableError": "kartcli.errors",
}

__all__ = [
    "InputError",
    "Kart",
    "KartcliError",
    "Log",
    "Manoeuvre",
    "ModelWarning",
    "NotComputableError",
    "Stability",
    "__version__",
    "check",
    "load",
    "montecarlo",
    "read_log",
    "sensitivity",
    "sweep",
    "target",
]


def __getattr__(name: str) -> Any:
    if name not in _PUBLIC:
        raise AttributeError(f"module 'kartcli' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(_PUBLIC[name]), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    """The public names only (not the names this module imports for itself)."""
    return sorted(__all__)
