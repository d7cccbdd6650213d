"""``kartcli limit``: the grip limit of the nonlinear steady state at each speed.

The steady turns of the Magic Formula kart with load transfer, the locked axle and
inner-wheel lift (docs/model.md, "Nonlinear steady state") are followed from straight
running to the largest lateral acceleration that has one; the rows say how much, with
what steer, what ends it, where the inner wheels lift, and how stable the kart is there.
"""

from __future__ import annotations

from typing import Annotated

import typer

from kartcli.cli.options import (
    Columns,
    Configs,
    FormatOption,
    Output,
    Sets,
    Strict,
    destination,
    load,
    values,
)

#: The speeds of the rows unless --speed says.
DEFAULT_SPEEDS = "20,40,60,80km/h"


def command(
    configs: Configs,
    speed: Annotated[
        str, typer.Option(help="Speed(s), e.g. 60km/h, 40,60,80km/h or 10:40:10.")
    ] = DEFAULT_SPEEDS,
    sets: Sets = None,
    fmt: FormatOption = None,
    output: Output = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """The grip limit at each --speed (nonlinear steady state: Magic Formula tyres, load
    transfer, the locked axle, inner-wheel lift): the largest lateral acceleration with a
    steady turn, its steer, what ends it (tip, unstable, understeer or oversteer), where an
    inner wheel lifts, and the stability there."""
    from kartcli.analysis.nonlinear import limit_rows
    from kartcli.cli.writers import emit

    out = destination("limit", fmt, output, columns, strict)
    speeds = values(speed, "speed", "--speed", warn=out.warn)
    karts = load(configs, sets, warn=out.warn)
    result, _ = limit_rows(karts, speeds)
    emit(result, out, configs=karts)
