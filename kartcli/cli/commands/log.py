"""``kartcli log``: what a data-logger export holds: its session, channels and laps.

A row per lap (its start, time, distance, top speed and peak |a_y|, the best
marked); the table adds the session (venue, vehicle, date, rate, duration) and
the channels found in each role. ``-o FILE.png`` draws the track map coloured by
speed and the lateral-acceleration envelope against speed. The reading rules
(roles, units, signs, laps) are kartcli.inputs.logs's.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from kartcli.analysis.result import Result, Value
from kartcli.cli.options import (
    Columns,
    Dpi,
    FormatOption,
    Output,
    Plots,
    Size,
    Strict,
    Warnings,
    destination,
)

if TYPE_CHECKING:
    from kartcli.inputs.logs import Log

LOG_COLUMNS = (
    "lap",
    "lap_start",
    "lap_time",
    "best",
    "distance",
    "top_speed",
    "peak_lateral_acceleration",
)
#: The plot's size unless --size says, inches.
PLOT_SIZE = (11.0, 4.8)
#: Speed bins of the plotted a_y envelope, m/s (5 km/h).
ENVELOPE_BIN = 5 / 3.6

LogFile = Annotated[
    str,
    typer.Argument(
        metavar="LOG",
        help="An AiM Race Studio CSV export, or a CSV file with a row of channel names.",
        show_default=False,
    ),
]
ChannelOption = Annotated[
    list[str] | None,
    typer.Option(
        "--channel",
        metavar="ROLE=NAME",
        help="The channel in a role (time, speed, lateral_acceleration, yaw_rate, steering, "
        "longitudinal_acceleration, latitude, longitude): -NAME flips its sign, NAME[km/h] "
        "gives its unit (repeatable).",
        show_default=False,
    ),
]
LapTimesOption = Annotated[
    str | None,
    typer.Option(
        "--lap-times",
        metavar="T,...",
        help="Lap times (s or m:ss.sss), the first lap from the first sample, for a log "
        "without beacon markers.",
        show_default=False,
    ),
]
LapDistanceOption = Annotated[
    str | None,
    typer.Option(
        "--lap-distance",
        metavar="LENGTH",
        help="The length of a lap (e.g. 1094m), for a log without beacon markers: a lap "
        "ends each time the distance travelled passes a multiple of it.",
        show_default=False,
    ),
]


def command(
    log_file: LogFile,
    channel: ChannelOption = None,
    lap_times: LapTimesOption = None,
    lap_distance: LapDistanceOption = None,
    fmt: FormatOption = None,
    output: Output = None,
    dpi: Dpi = None,
    size: Size = None,
    columns: Columns = None,
    strict: Strict = False,
) -> None:
    """A data-logger export: its session, the channels in each role, the laps with their
    times (best marked), top speed and peak lateral acceleration; -o FILE.png draws the
    track map coloured by speed and the lateral-acceleration envelope."""
    from kartcli.cli.writers import emit

    out = destination(
        "log",
        fmt,
        output,
        columns,
        strict,
        plots=Plots.instead,
        dpi=dpi,
        size=size,
        plot_size=PLOT_SIZE,
    )
    log = read(log_file, channel, lap_times, lap_distance, warn=out.warn)
    found = rows(log)
    inches = out.plot.size if out.plot is not None else PLOT_SIZE
    found.drawing = lambda: plot(log, inches)
    emit(found, out)


def read(
    log_file: str,
    channel: list[str] | None,
    lap_times: str | None,
    lap_distance: str | None = None,
    *,
    warn: Warnings,
) -> Log:
    """The log a command names: a file, else one shipped with kartcli's examples."""
    from kartcli.errors import InputError, printable
    from kartcli.inputs.logs import COMMAND_LINE, parse_lap_time, read_log
    from kartcli.inputs.shipped import shipped_file

    roles: dict[str, str] = {}
    for item in channel or []:
        role, equals, name = item.partition("=")
        if not equals or not role.strip() or not name.strip():
            raise InputError(
                f"--channel {printable(item)!r}: expected ROLE=NAME, e.g. yaw_rate=GyroZ"
            )
        roles[role.strip()] = name.strip()
    times = None
    if lap_times is not None:
        try:
            times = [parse_lap_time(t) for t in lap_times.split(",")]
        except ValueError:
            raise InputError(
                f"--lap-times {printable(lap_times)!r}: expected lap times in s or m:ss.sss, "
                "separated by commas, e.g. 58.6,1:02.3"
            ) from None
    length = None
    if lap_distance is not None:
        from kartcli.cli.options import value

        length = value(lap_distance, "length", "--lap-distance", warn=warn)
    path = Path(log_file)
    if not path.exists():
        path = shipped_file(log_file) or path
    log = read_log(
        path, channels=roles, lap_times=times, lap_distance=length, spelling=COMMAND_LINE
    )
    log.path = log_file
    return log


def session(log: Log) -> list[str]:
    """The notes under a log's table: the session, the channels in their roles, what is
    missing, and what reading it filled in."""
    from kartcli.inputs.logs import ROLES

    info = log.info
    where = ", ".join(
        text
        for text in (
            info.get("Venue", ""),
            f"vehicle {info['Vehicle']}" if info.get("Vehicle") else "",
            " ".join(t for t in (info.get("Date", ""), info.get("Time", "")) if t),
        )
        if text
    )
    lines = [
        f"{where + ': ' if where else ''}{log.format} export, {log.rate:.4g} Hz, "
        f"{log.duration:.6g} s, {len(log.time):,} samples, {len(log.laps)} laps."
    ]
    roles = []
    for role in ROLES:
        channel = log.role(role)
        if channel is not None:
            unit = f" ({channel.unit})" if channel.unit else ""
            roles.append(f"{role} = {channel.spelled}{unit}")
    lines.append("Channels: " + "; ".join(roles) + ".")
    if log.role("steering") is None:
        lines.append("No steering channel: replay measures no understeer.")
    lines += [f"{note[0].upper()}{note[1:]}." for note in log.notes]
    return lines


def rows(log: Log) -> Result:
    """A row per lap, the session and channels as notes, and a warning for each lap whose
    time differs from the export's Segment Times by more than one sample."""
    import numpy as np

    best = log.best
    found: list[dict[str, Value]] = []
    u, a_y = log.data["speed"], log.data["lateral_acceleration"]
    warnings = []
    for lap in log.laps:
        pick = log.samples(lap)
        found.append(
            {
                "lap": lap.number,
                "lap_start": float(lap.start),
                "lap_time": lap.time,
                "best": lap == best,
                "distance": float(u[pick].sum() * log.interval),
                "top_speed": float(u[pick].max()),
                "peak_lateral_acceleration": float(np.abs(a_y[pick]).max()),
            }
        )
        if lap.number <= len(log.segment_times):
            given = log.segment_times[lap.number - 1]
            if abs(given - lap.time) > log.interval:
                warnings.append(
                    f"lap {lap.number}: {lap.time:.6g} s from the beacon markers, "
                    f"{given:.6g} s in the Segment Times"
                )
    return Result(f"Laps of {log.path}", LOG_COLUMNS, found, notes=session(log), warnings=warnings)


def plot(log: Log, size: tuple[float, float]) -> Any:
    """The track map coloured by speed, and |a_y| against speed with its envelope."""
    import numpy as np

    from kartcli.cli.plotting import figure
    from kartcli.inputs.logs import track
    from kartcli.inputs.units import KMH, STANDARD_GRAVITY

    fig, (where, grip) = figure(size, PLOT_SIZE, ncols=2)
    x, y, source = track(log)
    speed = log.data["speed"] * KMH
    points = where.scatter(x, y, c=speed, s=2, cmap="viridis")
    where.set_aspect("equal", adjustable="datalim")
    where.set_xlabel("east, m" if source == "GPS" else "x, m")
    where.set_ylabel("north, m" if source == "GPS" else "y, m")
    where.set_title(f"Track ({source})")
    fig.colorbar(points, ax=where, label="speed, km/h")
    a_y = np.abs(log.data["lateral_acceleration"]) / STANDARD_GRAVITY
    grip.scatter(speed, a_y, s=2, alpha=0.3, color="tab:blue", label="samples")
    bins = np.floor(log.data["speed"] / ENVELOPE_BIN).astype(int)
    edges = np.unique(bins)
    peak = np.array([a_y[bins == b].max() for b in edges])
    grip.plot((edges + 0.5) * ENVELOPE_BIN * KMH, peak, color="tab:red", label="envelope")
    grip.set_xlabel("speed, km/h")
    grip.set_ylabel("|a_y|, g")
    grip.set_title("Lateral acceleration")
    grip.legend(loc="lower left")
    return fig
