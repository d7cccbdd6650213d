"""``kartcli stability``: eigenvalues, natural frequency and damping of straight running."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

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
    spoken,
    values,
)
from kartcli.errors import CheckFailed

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli.inputs.karts import KartConfig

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


def command(
    configs: Configs,
    speed: Annotated[
        str, typer.Option(help="Speed(s): 15, 5,10,15, or START:STOP:STEP such as 20:140:20km/h.")
    ] = "5:40:5 m/s",
    check: Annotated[
        bool,
        typer.Option(
            "--check",
            help="Exit 4 if the kart is unstable at any speed given (with GITHUB_ACTIONS=true, "
            "also an error annotation on each unstable config's file).",
        ),
    ] = False,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """Eigenvalues, natural frequency and damping of straight running at each speed."""
    from kartcli.cli.writers import emit

    out = destination("stability", fmt, output, columns, strict)
    speeds = values(speed, "speed", "--speed", warn=out.warn)
    karts = load(configs, sets, warn=out.warn)
    result = rows(karts, speeds)
    emit(result, out, configs=karts)
    if check:
        unstable: dict[str, list[float]] = {}
        for r in result.rows:
            if r["model"] == "kart" and not r["stable"]:
                unstable.setdefault(str(r["config"]), []).append(float(r["speed"]))  # type: ignore[arg-type]
        if unstable:
            listed = "; ".join(f"{c} at {_speeds(u, speed)}" for c, u in unstable.items())
            _annotate(karts, {c: _speeds(u, speed) for c, u in unstable.items()})
            raise CheckFailed(f"--check: the kart is unstable: {listed}")


def _annotate(karts: list[KartConfig], unstable: dict[str, str]) -> None:
    """Under GitHub Actions, an ``::error`` annotation on each unstable config's file."""
    from kartcli.cli import github

    if not github.active():
        return
    from kartcli.inputs.karts import STDIN, resolve

    for config in karts:
        if config.label in unstable:
            file = str(resolve(config.source)) if config.source != STDIN else None
            text = f"{config.label} is unstable at {unstable[config.label]}"
            github.annotate(file, None, "kartcli stability --check", text)


def _speeds(unstable: list[float], text: str) -> str:
    """The unstable speeds of one config, in the unit ``--speed`` gave them in."""
    if len(unstable) <= 6:
        return spoken(unstable, text, "speed")
    first, last = (spoken([u], text, "speed") for u in (unstable[0], unstable[-1]))
    return f"{len(unstable)} speeds from {first} to {last}"


def rows(configs: list[KartConfig], speeds: npt.NDArray[np.float64]) -> Result:
    """Eigenvalues of the state matrix, ωn, ζ and stability at each speed."""
    import numpy as np

    from kartcli import dynamics

    found: list[dict[str, Value]] = []
    for config in configs:
        by_model = {model: dynamics.modes(kart, speeds) for model, kart in config.models()}
        for i, u in enumerate(speeds):
            for model, m in by_model.items():
                found.append(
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
    return Result("Stability of straight running", STABILITY_COLUMNS, found)
