"""What each command reports: rows of SI values computed by the core.

One function per command; each returns a :class:`~kartcli.render.Result`
with the command's column contract (README, "Output columns"). Every command
reports the kart and its ordinary counterpart, in that order.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

from kartcli import core
from kartcli.config import KEYS, KartConfig, geometry
from kartcli.core.validity import small_angle_warnings
from kartcli.manoeuvre import Manoeuvre
from kartcli.render import COLUMNS, Column, Result, Value, clean, largest_magnitude

UNDERSTEER_COLUMNS = (
    "config",
    "model",
    "manoeuvre",
    "speed",
    "radius",
    "steer_angle",
    "understeer_gradient",
    "intercept",
    "behaviour",
    "locked_axle_coefficient",
    "neutral_steer_speed",
)
CRITICAL_SPEED_COLUMNS = (
    "config",
    "model",
    "critical_speed",
    "neutral_steer_speed",
    "characteristic_speed",
)
STABILITY_COLUMNS = (
    "config",
    "model",
    "speed",
    "trace",
    "determinant",
    "eigenvalue_1_re",
    "eigenvalue_1_im",
    "eigenvalue_2_re",
    "eigenvalue_2_im",
    "natural_frequency",
    "damping_ratio",
    "stable",
)
SHOW_COLUMNS = ("config", "parameter", "value", "unit", "engineering", "source")

#: |K| below this fraction of the magnitude of its terms reads as neutral steer.
NEUTRAL_TOLERANCE = 1e-9


def models(config: KartConfig) -> Iterator[tuple[str, core.Kart]]:
    """The kart and its ordinary counterpart, labelled as in the ``model`` column."""
    yield "kart", config.kart
    yield "ordinary", config.kart.ordinary()


def behaviour(gradient: float, scale: float) -> str:
    """``understeer``, ``neutral`` or ``oversteer`` from the sign of K.

    ``scale`` is the size of the terms K is made of, so that a K that is
    zero up to rounding (at the neutral-steer speed, say) reads as neutral.
    """
    if abs(gradient) <= NEUTRAL_TOLERANCE * scale:
        return "neutral"
    return "understeer" if gradient > 0 else "oversteer"


def understeer(
    configs: list[KartConfig], manoeuvre: Manoeuvre, held: npt.NDArray[np.float64]
) -> Result:
    """Understeer gradient and handling-line intercept for one manoeuvre at held values."""
    rows: list[dict[str, Value]] = []
    for config in configs:
        for value in held:
            for model, kart in models(config):
                given = {manoeuvre.held: float(value)}
                K = float(core.understeer_gradient(kart, manoeuvre, speed=given.get("speed")))
                intercept = core.handling_line_intercept(
                    kart,
                    manoeuvre,
                    radius=given.get("radius"),
                    steer_angle=given.get("steer_angle"),
                )
                KR = float(core.locked_axle_coefficient(kart))
                scale = float(kart.m / kart.l * (kart.b / kart.C1 + kart.a / kart.C2))
                if manoeuvre is Manoeuvre.CONSTANT_SPEED:
                    scale += KR / float(value) ** 2
                rows.append(
                    {
                        "config": config.label,
                        "model": model,
                        "manoeuvre": manoeuvre.value,
                        "speed": given.get("speed"),
                        "radius": given.get("radius"),
                        "steer_angle": given.get("steer_angle"),
                        "understeer_gradient": clean(K),
                        "intercept": clean(intercept),
                        "behaviour": behaviour(K, scale),
                        "locked_axle_coefficient": clean(KR),
                        "neutral_steer_speed": clean(core.neutral_steer_speed(kart)),
                    }
                )
    return Result(
        f"Understeer gradient, {manoeuvre.value}",
        UNDERSTEER_COLUMNS,
        rows,
        warnings=small_angle_warnings(
            largest_magnitude(rows, "steer_angle"), largest_magnitude(rows, "intercept")
        ),
    )


def critical_speed(configs: list[KartConfig]) -> Result:
    """Critical, neutral-steer and characteristic speeds, with a sentence per vehicle."""
    rows: list[dict[str, Value]] = []
    notes: list[str] = []
    for config in configs:
        speeds = {}
        for model, kart in models(config):
            speeds[model] = clean(core.critical_speed(kart))
            rows.append(
                {
                    "config": config.label,
                    "model": model,
                    "critical_speed": speeds[model],
                    "neutral_steer_speed": clean(core.neutral_steer_speed(kart)),
                    "characteristic_speed": clean(core.characteristic_speed(kart)),
                }
            )
        notes.append(_stability_sentence(config.label, speeds["kart"], speeds["ordinary"]))
    return Result("Critical speed", CRITICAL_SPEED_COLUMNS, rows, notes)


def _stability_sentence(label: str, kart: Value, ordinary: Value) -> str:
    if kart is None:
        return (
            f"{label}: the kart and the ordinary vehicle are stable at every speed "
            "(a·C1 ≤ b·C2: the ordinary vehicle does not oversteer)."
        )
    assert isinstance(kart, float) and isinstance(ordinary, float)
    return (
        f"{label}: the kart is stable up to {kart * 3.6:.1f} km/h, "
        f"{(kart - ordinary) * 3.6:.1f} km/h above the ordinary vehicle's "
        f"{ordinary * 3.6:.1f} km/h."
    )


def stability(configs: list[KartConfig], speeds: npt.NDArray[np.float64]) -> Result:
    """Eigenvalues of the state matrix, ωn, ζ and stability at each speed."""
    rows: list[dict[str, Value]] = []
    for config in configs:
        by_model = {model: core.modes(kart, speeds) for model, kart in models(config)}
        for i, u in enumerate(speeds):
            for model, m in by_model.items():
                rows.append(
                    {
                        "config": config.label,
                        "model": model,
                        "speed": float(u),
                        "trace": clean(np.asarray(m.trace)[i]),
                        "determinant": clean(np.asarray(m.determinant)[i]),
                        "eigenvalue_1_re": clean(m.eigenvalue_1[i].real),
                        "eigenvalue_1_im": clean(m.eigenvalue_1[i].imag),
                        "eigenvalue_2_re": clean(m.eigenvalue_2[i].real),
                        "eigenvalue_2_im": clean(m.eigenvalue_2[i].imag),
                        "natural_frequency": clean(np.asarray(m.natural_frequency)[i]),
                        "damping_ratio": clean(np.asarray(m.damping_ratio)[i]),
                        "stable": bool(m.stable[i]),
                    }
                )
    return Result("Stability of straight running", STABILITY_COLUMNS, rows)


def show(configs: list[KartConfig]) -> Result:
    """The parsed parameters in SI, with the derived a, b and weight split."""
    rows: list[dict[str, Value]] = []
    for config in configs:
        for key, spec in KEYS.items():
            if key in config.text:
                rows.append(_show_row(config, key, config.text[key], "", "file"))
            elif key in config.values:
                source = config.origins[key][0]
                origin = "--set" if source.startswith("--set") else "file"
                unused = "" if spec.used else " (unused by the model)"
                rows.append(
                    _show_row(
                        config, key, config.values[key], COLUMNS[key].si_unit, origin + unused
                    )
                )
        derived = geometry(config.kart)
        for key, value in derived.items():
            if key not in config.values:
                rows.append(_show_row(config, key, value, COLUMNS[key].si_unit, "derived"))
        front = 1 - derived["rear_weight_fraction"]  # shown in % like the rear fraction
        rows.append(
            _show_row(
                config,
                "front_weight_fraction",
                front,
                "",
                "derived",
                COLUMNS["rear_weight_fraction"],
            )
        )
    return Result("Kart parameters", SHOW_COLUMNS, rows)


def _show_row(
    config: KartConfig,
    key: str,
    value: object,
    unit: str,
    source: str,
    column: Column | None = None,
) -> dict[str, Value]:
    if isinstance(value, str):
        shown: Value = value
        engineering = ""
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
