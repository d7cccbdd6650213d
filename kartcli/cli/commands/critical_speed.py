"""``kartcli critical-speed``: the paper's headline result, kart against ordinary vehicle."""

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
from kartcli.inputs.units import KMH

if TYPE_CHECKING:
    from kartcli.inputs.karts import KartConfig

CRITICAL_SPEED_COLUMNS = (
    "config",
    "model",
    "critical_speed",
    "neutral_steer_speed",
    "characteristic_speed",
)


def command(
    configs: Configs,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Critical speed of the kart and of its ordinary counterpart, side by side."""
    from kartcli.cli.writers import emit

    out = destination("critical-speed", fmt, output, columns, strict)
    karts = load(configs, sets, warn=out.warn)
    emit(rows(karts), out, configs=karts)


def rows(configs: list[KartConfig]) -> Result:
    """Critical, neutral-steer and characteristic speeds, with a sentence per vehicle."""
    from kartcli import dynamics

    found: list[dict[str, Value]] = []
    notes: list[str] = []
    for config in configs:
        speeds = {}
        for model, kart in config.models():
            speeds[model] = clean(dynamics.critical_speed(kart))
            found.append(
                {
                    "config": config.label,
                    "model": model,
                    "critical_speed": speeds[model],
                    "neutral_steer_speed": clean(dynamics.neutral_steer_speed(kart)),
                    "characteristic_speed": clean(dynamics.characteristic_speed(kart)),
                }
            )
        notes.append(_sentence(config.label, speeds["kart"], speeds["ordinary"]))
    return Result("Critical speed", CRITICAL_SPEED_COLUMNS, found, notes)


def _sentence(label: str, kart: Value, ordinary: Value) -> str:
    if kart is None:
        return (
            f"{label}: the kart and the ordinary vehicle are stable at every speed "
            "(a·C1 ≤ b·C2: the ordinary vehicle does not oversteer)."
        )
    assert isinstance(kart, float) and isinstance(ordinary, float)
    return (
        f"{label}: the kart is stable up to {kart * KMH:.1f} km/h, "
        f"{(kart - ordinary) * KMH:.1f} km/h above the ordinary vehicle's "
        f"{ordinary * KMH:.1f} km/h."
    )
