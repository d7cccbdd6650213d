"""``kartcli import``: a kart file from another tool's vehicle file (fastest-lap's XML)."""

from __future__ import annotations

from typing import Annotated

import typer

from kartcli.cli.options import Output, Strict, Warnings, destination

VehicleFile = Annotated[
    str,
    typer.Argument(
        metavar="FILE.xml",
        help="A fastest-lap vehicle file of type kart-6dof.",
        show_default=False,
    ),
]


def command(file: VehicleFile, output: Output = None, strict: Strict = False) -> None:
    """A kart file from a fastest-lap vehicle file, with a comment on every key saying where
    it came from; tyre stiffnesses are its Magic Formula tyres linearised at the static loads."""
    out = destination("import", None, output, strict=strict, default="yaml", named_by_suffix=False)
    from kartcli.cli.destination import write_text

    write_text(kart_file(file, out.warn), out.path)


def kart_file(file: str, warn: Warnings) -> str:
    """The kart file's text, once the kart it gives has passed every check a kart file gets;
    what is implausible in it is handed to ``warn``."""
    from kartcli.inputs.fastest_lap import kart_yaml, read_vehicle
    from kartcli.inputs.karts import from_mapping

    vehicle = read_vehicle(file)
    config = from_mapping({k: v.value for k, v in vehicle.keys.items()}, file, "import")
    from kartcli.inputs.karts import implausible

    warn(implausible(config))
    return kart_yaml(vehicle)
