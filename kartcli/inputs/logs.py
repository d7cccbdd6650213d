"""Data-logger exports: AiM Race Studio CSV files and generic CSV files, read into SI.

A log is a table of samples in time. kartcli needs four of its channels, each in
a *role*: ``time``, ``speed``, ``lateral_acceleration`` and ``yaw_rate``; and uses
four more where present: ``steering`` (the steering-wheel angle),
``longitudinal_acceleration``, ``latitude`` and ``longitude``. Each role is found
by name (:data:`DEFAULTS`, AiM's names first, case-insensitive), or given
(``channels={"yaw_rate": "GyroZ"}``, on the command line ``--channel
yaw_rate=GyroZ``); a leading ``-`` flips a channel's sign (``-AccelerometerY``),
and a unit in brackets (``speed=v[km/h]``) says the unit of a file without a
units row.

Signs are kartcli's (docs/model.md, "Sign conventions"): a left turn has
``r > 0`` and ``a_y > 0``. AiM's ``GPS LatAcc``, ``GPS Gyro``, ``GyroZ`` and
``AccelerometerY`` are positive in right turns (the GPS track of the shipped log
turns the other way), so their defaults are flipped. The reader checks the signs:
``a_y`` against ``u r``, ``r`` against the rotation of the GPS track, the
steering against the path's curvature; a disagreement is an error naming the
channel to flip.

An AiM export (``Format,AiM CSV File`` in its first row) has a header block
(``Venue``, ``Vehicle``, ``Date``, ``Sample Rate``, ``Beacon Markers``,
``Segment Times``…), a blank row, the channel names, their units, a blank row
and the samples. Race Studio writes ``,`` with decimal points or ``;`` with
decimal commas; both are read, with CRLF or LF line ends, with or without a BOM.
A generic CSV has a row of channel names, optionally a row of units, then
samples. Laps come from the beacon markers (each marker ends a lap; what follows
the last one is no lap), or from ``lap_times``; without either the whole log is
one lap.

Everything that cannot be read is an :class:`~kartcli.errors.InputError` of one
line naming the file: a binary file (AiM's ``.xrk``), a file over
:data:`kartcli.limits.MAX_LOG_BYTES`, a channel missing or in a unit kartcli does
not know, a time column that goes backwards, repeats or has gaps, blank runs
longer than :data:`MAX_BLANK_RUN` samples, too few samples.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from kartcli.errors import PYTHON, InputError, Spelling, printable, suggest
from kartcli.inputs.units import DIMENSIONS, STANDARD_GRAVITY, factor

if TYPE_CHECKING:
    import numpy.typing as npt

    Array = npt.NDArray[np.float64]

#: The roles a log's channels play, with the dimension of each; the first four are needed.
ROLES: dict[str, str] = {
    "time": "time",
    "speed": "speed",
    "lateral_acceleration": "acceleration",
    "yaw_rate": "angular velocity",
    "steering": "angle",
    "longitudinal_acceleration": "acceleration",
    "latitude": "angle",
    "longitude": "angle",
}
REQUIRED = ("time", "speed", "lateral_acceleration", "yaw_rate")

#: The channel names each role is looked for under, in order (case-insensitive); a
#: leading ``-`` flips the sign (AiM's lateral channels are positive in right turns).
DEFAULTS: dict[str, tuple[str, ...]] = {
    "time": ("Time", "t", "time_s"),
    "speed": ("GPS Speed", "Speed", "Vehicle Speed", "u"),
    "lateral_acceleration": ("-GPS LatAcc", "-LatAcc", "Lateral Acceleration", "ay"),
    "yaw_rate": ("-GPS Gyro", "-GyroZ", "Yaw Rate", "r"),
    "steering": ("Steering", "Steer", "Steering Angle", "SteerAngle"),
    "longitudinal_acceleration": ("GPS LonAcc", "LonAcc", "Longitudinal Acceleration", "ax"),
    "latitude": ("GPS Latitude", "Latitude", "lat"),
    "longitude": ("GPS Longitude", "Longitude", "lon"),
}

#: Fewest samples a log must have.
MIN_SAMPLES = 20
#: Longest run of blank cells in a channel that is filled in (linearly), samples.
MAX_BLANK_RUN = 5
#: A step in time longer than this many sampling intervals is a gap.
GAP_FACTOR = 1.5
#: Below this speed a sample says nothing of signs or curvature, m/s.
SIGN_SPEED = 5.0
#: Samples are compared in sign only where |a_y| is at least this, m/s² (0.2 g).
SIGN_LATERAL = 0.2 * STANDARD_GRAVITY
#: Mean radius of the earth, m: the GPS track is drawn on a local tangent plane.
EARTH_RADIUS = 6_371_000.0
#: Suffixes of AiM's binary files.
BINARY_SUFFIXES = (".xrk", ".xrz", ".drk")

#: The command line's spelling of the reader's arguments.
COMMAND_LINE = Spelling(
    {"channels": "--channel", "lap_times": "--lap-times", "lap_distance": "--lap-distance"}
)


class Channel(NamedTuple):
    """One column of the file: its name and unit as written, and its role (None: unused)."""

    name: str
    unit: str
    role: str | None = None
    sign: float = 1.0  #: −1 where the role takes it flipped

    @property
    def spelled(self) -> str:
        """The channel as ``--channel`` takes it: ``-GPS Gyro`` when flipped."""
        return f"-{self.name}" if self.sign < 0 else self.name


class Lap(NamedTuple):
    """One lap: its number (from 1) and the times it starts and ends, s."""

    number: int
    start: float
    end: float
    #: Whether it starts at a beacon (or a lap time given), not at the log's start.
    timed: bool = True

    @property
    def time(self) -> float:
        """The lap time, s (to the nanosecond: the markers' difference without its rounding
        error, 58.51 and not 58.50999999999999)."""
        return round(self.end - self.start, 9)


@dataclass
class Log:
    """A data-logger export read into SI: the role channels as arrays, the laps, what the
    header said."""

    path: str
    format: str  #: ``AiM`` or ``CSV``
    info: dict[str, str]  #: header entries (Venue, Vehicle, Date, Time, …) as written
    channels: list[Channel]  #: every column of the file
    data: dict[str, Array]  #: role → SI samples (time s, speed m/s, …, latitude rad)
    laps: list[Lap]
    segment_times: list[float] = field(default_factory=list)  #: the header's, s
    notes: list[str] = field(default_factory=list)  #: blanks filled, channels dropped

    @property
    def time(self) -> Array:
        """Sample times, s."""
        return self.data["time"]

    @property
    def interval(self) -> float:
        """The sampling interval, s (the median step)."""
        return float(np.median(np.diff(self.time)))

    @property
    def rate(self) -> float:
        """Samples per second, Hz."""
        return 1.0 / self.interval

    @property
    def duration(self) -> float:
        """From the first sample to the last, s."""
        return float(self.time[-1] - self.time[0])

    def role(self, name: str) -> Channel | None:
        """The channel in role ``name``, None when the log has none."""
        return next((c for c in self.channels if c.role == name), None)

    @property
    def best(self) -> Lap | None:
        """The fastest timed lap (starting at a beacon), else the fastest lap."""
        timed = [lap for lap in self.laps if lap.timed] or self.laps
        return min(timed, key=lambda lap: lap.time) if timed else None

    def lap(self, number: int) -> Lap:
        """Lap ``number`` (from 1)."""
        for lap in self.laps:
            if lap.number == number:
                return lap
        raise InputError(f"{self.path}: no lap {number}; it has laps 1 to {len(self.laps)}")

    def samples(self, lap: Lap) -> slice:
        """The samples of ``lap``: from its start to before its end."""
        t = self.time
        first, last = np.searchsorted(t, [lap.start, lap.end], side="left")
        return slice(int(first), int(last))


def read_log(
    path: str | Path,
    *,
    channels: Mapping[str, str] | None = None,
    lap_times: Sequence[float] | None = None,
    lap_distance: float | None = None,
    spelling: Spelling = PYTHON,
) -> Log:
    """Read a data-logger export.

    Parameters
    ----------
    path : str or Path
        An AiM Race Studio CSV export or a generic CSV file.
    channels : mapping of str to str, optional
        Role → channel name, overriding :data:`DEFAULTS`: ``"-NAME"`` flips its sign,
        ``"NAME[km/h]"`` gives its unit.
    lap_times : sequence of float, optional
        Lap times, s, the first lap starting at the first sample, for a file without
        beacon markers.
    lap_distance : float, optional
        The length of a lap, m, instead: a lap ends each time ``∫ u dt`` from the first
        sample passes a multiple of it (the time interpolated between samples).
    spelling : Spelling
        How messages name ``channels`` and ``lap_times``.

    Raises
    ------
    InputError
        A line naming the file and what is wrong.
    """
    from kartcli.limits import MAX_LOG_BYTES

    shown = str(path)
    file = Path(path)
    if file.suffix.lower() in BINARY_SUFFIXES:
        raise InputError(
            f"{shown}: an AiM binary file ({file.suffix}); export CSV from Race Studio"
        )
    try:
        size = file.stat().st_size
        if size > MAX_LOG_BYTES:
            raise InputError(
                f"{shown}: {size:,} bytes, over the limit of {MAX_LOG_BYTES:,} for a log; "
                "export fewer channels or a shorter session"
            )
        raw = file.read_bytes()
    except OSError as error:
        raise InputError(f"{shown}: cannot read the log: {error.strerror or error}") from None
    return parse_log(
        raw,
        shown,
        channels=channels,
        lap_times=lap_times,
        lap_distance=lap_distance,
        spelling=spelling,
    )


def parse_log(
    raw: bytes,
    path: str,
    *,
    channels: Mapping[str, str] | None = None,
    lap_times: Sequence[float] | None = None,
    lap_distance: float | None = None,
    spelling: Spelling = PYTHON,
) -> Log:
    """A log from the bytes of its file (:func:`read_log`); ``path`` names it in messages."""
    if b"\0" in raw[:65536]:
        raise InputError(f"{path}: a binary file, not CSV; export CSV from Race Studio")
    text = _decode(raw)
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise InputError(f"{path}: empty; expected a CSV export with a row of channel names")
    sep = _separator(lines[0])
    head = _cells(lines[0], sep)
    aim = head[0].strip().lower() == "format" and "aim" in " ".join(head[1:]).lower()
    info: dict[str, str] = {}
    if aim:
        start, info, raw_info = _aim_header(lines, sep, path)
        names_at = start
    else:
        raw_info = {}
        names_at = 0
    names = [name.strip() for name in _cells(lines[names_at], sep)]
    while names and not names[-1]:
        names.pop()
    at = names_at + 1
    units = [""] * len(names)
    if at < len(lines) and _is_units_row(_cells(lines[at], sep)):
        units = [u.strip() for u in _cells(lines[at], sep)] + [""] * len(names)
        units = units[: len(names)]
        at += 1
    while at < len(lines) and _blank(lines[at], sep):
        at += 1
    found = [Channel(*_named_unit(name, unit)) for name, unit in zip(names, units, strict=True)]
    roles = _roles(found, channels, path, spelling)
    body = lines[at:]
    if len(body) < MIN_SAMPLES:
        raise InputError(
            f"{path}: {len(body)} samples; a log needs at least {MIN_SAMPLES} "
            "(a row of channel names, units if any, then samples)"
        )
    text = _sample_text(body, decimal_comma=sep == ";")
    fast = _parsed(text, sep, sorted({index for index, *_ in roles.values()}))
    column_cells = None if fast is not None else _by_column(text, sep)
    data: dict[str, Array] = {}
    notes: list[str] = []
    chosen: dict[str, Channel] = {}
    for role, (index, sign, unit, explicit) in roles.items():
        channel = found[index]
        if column_cells is None:
            assert fast is not None
            values = fast[index]
        else:
            values = _column(column_cells(index), path, channel.name, at + 1)
        to_si = factor(unit, ROLES[role])
        if to_si is None:
            raise InputError(
                f"{path}: channel {channel.name!r} ({role}) is in {printable(unit)!r}, "
                f"no unit of {ROLES[role]} kartcli knows "
                f"({', '.join(DIMENSIONS[ROLES[role]].units)})"
            )
        try:
            values = _filled(values, role, channel.name, path, times=data.get("time"))
        except InputError:
            if explicit or role in REQUIRED:
                raise
            notes.append(f"channel {channel.name!r} has long blank runs: not used as {role}")
            continue
        if isinstance(to_si, tuple):
            scale = to_si[0] / to_si[1] if to_si != (1, 1) else 1.0
        else:
            scale = to_si
        data[role] = values * (sign * scale)
        chosen[role] = channel._replace(role=role, sign=sign, unit=unit)
        if role == "time":
            _check_time(data["time"], path, at + 1)
    found = [
        next((c for c in chosen.values() if c.name == channel.name), channel) for channel in found
    ]
    log = Log(path, "AiM" if aim else "CSV", info, found, data, [], notes=notes)
    _check_signs(log, spelling)
    if lap_times is not None and lap_distance is not None:
        raise InputError(
            f"{spelling('lap_times')} and {spelling('lap_distance')}: give one of them"
        )
    if lap_times is not None:
        log.laps = _given_laps(log, lap_times, spelling)
    elif lap_distance is not None:
        log.laps = _distance_laps(log, lap_distance, spelling)
    else:
        log.laps, log.segment_times = _beacon_laps(log, raw_info)
    return log


def _decode(raw: bytes) -> str:
    """Text of the file: UTF-8 (its BOM dropped), else Windows-1252 (Race Studio's °C)."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("cp1252", errors="replace")


def _blank(line: str, sep: str) -> bool:
    """Whether a row has no cell with anything in it (quotes aside)."""
    return not line.strip(sep + '" \t')


def _separator(first: str) -> str:
    """``;`` when the first row has more of them than commas (Race Studio's decimal-comma
    export), else ``,``."""
    return ";" if first.count(";") > first.count(",") else ","


def _cells(line: str, sep: str) -> list[str]:
    """A header row's cells, quotes honoured (``"Sunday, June 19, 2022"``)."""
    import csv

    return next(csv.reader([line], delimiter=sep)) or [""]


_NUMERIC = re.compile(r"\s*[-+]?(\d+([.,]\d*)?|[.,]\d+)([eE][-+]?\d+)?\s*|\s*")


def _is_units_row(cells: list[str]) -> bool:
    """Whether a row is units, not samples: a cell that is no number (blank cells aside)."""
    return any(cell.strip() and not _NUMERIC.fullmatch(cell) for cell in cells)


_BRACKETED = re.compile(r"(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*")


def _named_unit(name: str, unit: str) -> tuple[str, str]:
    """A column's name and unit: the units row's, else one in brackets in its name."""
    match = _BRACKETED.fullmatch(name)
    if not unit and match is not None and factor_of_any(match["unit"]):
        return name, match["unit"].strip()
    return name, unit


def factor_of_any(unit: str) -> bool:
    """Whether ``unit`` is a unit of a role's dimension."""
    return any(factor(unit, d) is not None for d in set(ROLES.values()))


def _aim_header(
    lines: list[str], sep: str, path: str
) -> tuple[int, dict[str, str], dict[str, list[str]]]:
    """The header block of an AiM export: where the channel names are, the entries shown
    (the first value of each row), and every row's values."""
    info: dict[str, str] = {}
    raw: dict[str, list[str]] = {}
    at = 0
    while at < len(lines) and not _blank(lines[at], sep):
        cells = _cells(lines[at], sep)
        values = [v.strip() for v in cells[1:] if v.strip()]
        raw[cells[0].strip()] = values
        if values:
            info[cells[0].strip()] = values[0]
        at += 1
    while at < len(lines) and _blank(lines[at], sep):
        at += 1
    if at >= len(lines):
        raise InputError(f"{path}: an AiM header with no channel names or samples after it")
    return at, info, raw


def _roles(
    found: list[Channel],
    given: Mapping[str, str] | None,
    path: str,
    spelling: Spelling,
) -> dict[str, tuple[int, float, str, bool]]:
    """Role → (column, sign, unit, given explicitly), from the overrides and the defaults."""
    by_name: dict[str, int] = {}
    for i, channel in enumerate(found):
        by_name.setdefault(channel.name.lower(), i)
        bare = _BRACKETED.fullmatch(channel.name)
        if bare is not None:
            by_name.setdefault(bare["name"].lower(), i)
    names = [c.name for c in found if c.name]
    roles: dict[str, tuple[int, float, str, bool]] = {}
    for role, spec in (given or {}).items():
        if role not in ROLES:
            raise InputError(
                f"{path}: {spelling('channels', key=role)}: no such role"
                f"{suggest(role, list(ROLES))}; the roles are {', '.join(ROLES)}"
            )
        sign, name, unit = _spec(spec)
        index = by_name.get(name.lower())
        if index is None:
            raise InputError(
                f"{path}: {spelling('channels', key=role)}: no channel {printable(name)!r}"
                f"{suggest(name, names)}; its channels are {_listed(names)}"
            )
        roles[role] = (index, sign, unit or found[index].unit, True)
    for role, defaults in DEFAULTS.items():
        if role in roles:
            continue
        for spec in (*defaults, role):
            sign, name, _ = _spec(spec)
            index = by_name.get(name.lower())
            if index is not None:
                roles[role] = (index, sign, found[index].unit, False)
                break
        else:
            if role in REQUIRED:
                looked = ", ".join(_spec(s)[1] for s in defaults)
                raise InputError(
                    f"{path}: no {role} channel (looked for {looked}); its channels are "
                    f"{_listed(names)}: map one with {spelling.entry('channels', role, 'NAME')}"
                )
    return {role: roles[role] for role in ROLES if role in roles}


def _spec(spec: str) -> tuple[float, str, str]:
    """``-NAME[unit]`` → (sign, name, unit)."""
    text = spec.strip()
    sign = -1.0 if text.startswith("-") else 1.0
    text = text.lstrip("-").strip()
    match = re.fullmatch(r"(?P<name>.*?)\s*\[(?P<unit>[^\]]*)\]", text)
    if match is not None:
        return sign, match["name"], match["unit"].strip()
    return sign, text, ""


def _listed(names: list[str], most: int = 12) -> str:
    shown = ", ".join(printable(n) for n in names[:most])
    return shown + (f" and {len(names) - most} more" if len(names) > most else "")


def _sample_text(body: list[str], *, decimal_comma: bool) -> str:
    """The sample rows as one text, quotes dropped and decimal commas made points."""
    text = "\n".join(body)
    if '"' in text:
        text = text.replace('"', "")
    return text.replace(",", ".") if decimal_comma else text


def _parsed(text: str, sep: str, indices: list[int]) -> dict[int, Array] | None:
    """The columns ``indices`` of a well-formed sample table (every cell a number, every
    row as long), read by numpy at once; None otherwise, for :func:`_by_column` to read
    cell by cell and say what is wrong."""
    import io

    try:
        table = np.loadtxt(
            io.StringIO(text), delimiter=sep, usecols=indices, comments=None, ndmin=2
        )
    except ValueError:
        return None
    return {index: np.ascontiguousarray(table[:, i]) for i, index in enumerate(indices)}


def _by_column(text: str, sep: str) -> Callable[[int], list[str]]:
    """The cells of the sample rows, column by column: one split of the whole text when
    every row has as many cells, else row by row (short rows padded with blanks)."""
    lines = text.split("\n")
    width = lines[0].count(sep) + 1
    if all(line.count(sep) == width - 1 for line in lines):
        flat = text.replace("\n", sep).split(sep)
        return lambda i: flat[i::width] if i < width else [""] * len(lines)
    rows = [line.split(sep) for line in lines]
    return lambda i: [row[i] if i < len(row) else "" for row in rows]


def _column(cells: list[str], path: str, name: str, first: int) -> Array:
    """One column as floats, NaN for blank cells; ``first`` is the file line of ``cells[0]``."""
    strings = np.array(cells)
    try:
        strings[strings == ""] = "nan"
        return strings.astype(float)
    except ValueError:
        strings = np.char.strip(strings)
        strings[strings == ""] = "nan"
    try:
        return strings.astype(float)
    except ValueError:
        for i, cell in enumerate(cells):
            try:
                float(cell.strip() or "nan")
            except ValueError:
                raise InputError(
                    f"{path}: line {first + i}, channel {name!r}: {printable(cell)!r} is not "
                    "a number"
                ) from None
        raise  # pragma: no cover - astype and float agree


def _filled(values: Array, role: str, name: str, path: str, *, times: Array | None) -> Array:
    """``values`` with runs of up to :data:`MAX_BLANK_RUN` blank (or non-finite) samples
    filled in linearly (at the ends, with the nearest value)."""
    bad = ~np.isfinite(values)
    if not bad.any():
        return values
    if bad.all():
        raise InputError(f"{path}: channel {name!r} ({role}) is blank throughout")
    edges = np.diff(np.concatenate(([0], bad.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    longest = int(np.argmax(ends - starts))
    if ends[longest] - starts[longest] > MAX_BLANK_RUN or role == "time":
        at = "" if times is None else f" from t = {times[starts[longest]]:.3f} s"
        raise InputError(
            f"{path}: channel {name!r} ({role}) is blank for "
            f"{ends[longest] - starts[longest]} samples{at}; at most {MAX_BLANK_RUN} "
            "are filled in" + ("" if role != "time" else " (none in time)")
        )
    good = np.flatnonzero(~bad)
    filled = values.copy()
    filled[bad] = np.interp(np.flatnonzero(bad), good, values[good])
    return filled


def _check_time(t: Array, path: str, first: int) -> None:
    """Time must rise by a steady step: no step back, no repeat, no gap."""
    if len(t) < MIN_SAMPLES:
        raise InputError(f"{path}: {len(t)} samples; a log needs at least {MIN_SAMPLES}")
    steps = np.diff(t)
    back = np.flatnonzero(steps <= 0)
    if back.size:
        i = int(back[0])
        what = "repeats" if steps[i] == 0 else "goes backwards"
        raise InputError(
            f"{path}: time {what} at line {first + i + 1} ({t[i]:.6g} s, then {t[i + 1]:.6g} s); "
            "expected samples in time order, each once"
        )
    interval = float(np.median(steps))
    gaps = np.flatnonzero(steps > GAP_FACTOR * interval)
    if gaps.size:
        i = int(gaps[0])
        raise InputError(
            f"{path}: a gap of {steps[i]:.6g} s in time after {t[i]:.6g} s (line {first + i}); "
            f"the samples are every {interval:.6g} s"
        )


def _check_signs(log: Log, spelling: Spelling) -> None:
    """a_y against u r, r against the GPS track's rotation, the steering against the
    curvature: each must agree in sign over the moving samples."""
    u, a_y, r = (log.data[k] for k in ("speed", "lateral_acceleration", "yaw_rate"))
    moving = (u > SIGN_SPEED) & (np.abs(a_y) > SIGN_LATERAL)
    if moving.sum() < MIN_SAMPLES:
        return
    lateral, yaw = log.role("lateral_acceleration"), log.role("yaw_rate")
    assert lateral is not None and yaw is not None
    flip = {str(c.role): c._replace(sign=-c.sign).spelled for c in (lateral, yaw)}
    rotation = gps_rotation(log)
    yaw_agrees = _track_agrees(None if rotation is None else rotation[moving], r[moving])
    if not _agree(a_y[moving], u[moving] * r[moving]):
        if yaw_agrees is False:
            wrong = "yaw_rate"
            why = "; the GPS track turns the other way from the yaw rate"
        elif yaw_agrees:
            wrong, why = "lateral_acceleration", "; the GPS track turns as the yaw rate says"
        else:
            wrong, why = "", ""
        options = (
            f"flip it with {spelling.entry('channels', wrong, flip[wrong])}"
            if wrong
            else "flip one: "
            + " or ".join(spelling.entry("channels", k, v) for k, v in flip.items())
        )
        raise InputError(
            f"{log.path}: lateral acceleration ({lateral.spelled}) and speed × yaw rate "
            f"({yaw.spelled}) disagree in sign over the log{why}: {options}"
        )
    if yaw_agrees is False:
        raise InputError(
            f"{log.path}: lateral acceleration and yaw rate are positive in right turns by the "
            "GPS track, and kartcli's in left turns: flip both with "
            + " and ".join(spelling.entry("channels", k, v) for k, v in flip.items())
        )
    steering = log.role("steering")
    if steering is not None and not _agree(log.data["steering"][moving], r[moving]):
        raise InputError(
            f"{log.path}: the steering ({steering.spelled}) turns against the yaw rate over the "
            "log (kartcli's steering is positive to the left): flip it with "
            + spelling.entry("channels", "steering", steering._replace(sign=-steering.sign).spelled)
        )


def _agree(x: Array, y: Array) -> bool:
    """Whether two signals mostly share their sign: a positive correlation through zero."""
    return bool(np.sum(x * y) > 0)


def gps_rotation(log: Log) -> Array | None:
    """The rate of turn of the GPS track, rad/s (left positive; NaN where the track moves
    slower than :data:`SIGN_SPEED`, as without a fix), None without GPS: the heading of
    its velocity on a local plane, differentiated in time."""
    x, y = gps_track(log) or (None, None)
    if x is None or y is None:
        return None
    t = log.time
    vx, vy = np.gradient(x, t), np.gradient(y, t)
    heading = np.unwrap(np.arctan2(vy, vx))
    return np.where(np.hypot(vx, vy) >= SIGN_SPEED, np.gradient(heading, t), np.nan)


def _track_agrees(rotation: Array | None, r: Array) -> bool | None:
    """Whether the GPS track turns as the yaw rate says; None when it cannot tell (no GPS,
    too few moving samples, or the two hardly related: correlation below 0.5 in size)."""
    if rotation is None:
        return None
    moving = np.isfinite(rotation)
    if moving.sum() < MIN_SAMPLES:
        return None
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = float(np.corrcoef(rotation[moving], r[moving])[0, 1])
    if not abs(correlation) >= 0.5:
        return None
    return correlation > 0


def gps_track(log: Log) -> tuple[Array, Array] | None:
    """The GPS position on a plane tangent at the first sample, east and north, m; None
    without latitude and longitude."""
    if "latitude" not in log.data or "longitude" not in log.data:
        return None
    lat, lon = log.data["latitude"], log.data["longitude"]
    east = (lon - lon[0]) * math.cos(float(lat[0])) * EARTH_RADIUS
    north = (lat - lat[0]) * EARTH_RADIUS
    return east, north


def track(log: Log) -> tuple[Array, Array, str]:
    """The track map, x and y in m, and where it comes from: the GPS position, else speed and
    yaw rate integrated (heading ψ = ∫ r dt, position ∫ u (cos ψ, sin ψ) dt)."""
    from_gps = gps_track(log)
    if from_gps is not None:
        return from_gps[0], from_gps[1], "GPS"
    t, u, r = log.time, log.data["speed"], log.data["yaw_rate"]
    dt = np.diff(t)
    heading = np.concatenate(([0.0], np.cumsum((r[1:] + r[:-1]) / 2 * dt)))
    vx, vy = u * np.cos(heading), u * np.sin(heading)
    x = np.concatenate(([0.0], np.cumsum((vx[1:] + vx[:-1]) / 2 * dt)))
    y = np.concatenate(([0.0], np.cumsum((vy[1:] + vy[:-1]) / 2 * dt)))
    return x, y, "speed and yaw rate"


def parse_lap_time(text: str) -> float:
    """``1:02.304`` or ``62.304`` (a decimal comma read as a point) → s; ValueError
    otherwise."""
    minutes, _, seconds = text.strip().rpartition(":")
    value = float(seconds) + 60 * float(minutes or 0)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(text)
    return value


def _beacon_laps(log: Log, raw: dict[str, list[str]]) -> tuple[list[Lap], list[float]]:
    """Laps ending at each beacon marker; the whole log as one lap without markers."""
    t = log.time
    markers = []
    for cell in raw.get("Beacon Markers", []):
        try:
            markers.append(parse_lap_time(cell.replace(",", ".")))
        except ValueError:
            raise InputError(
                f"{log.path}: Beacon Markers: {printable(cell)!r} is not a time in seconds"
            ) from None
    segments = []
    for cell in raw.get("Segment Times", []):
        try:
            segments.append(parse_lap_time(cell.replace(",", ".")))
        except ValueError:
            raise InputError(
                f"{log.path}: Segment Times: {printable(cell)!r} is not a time (m:ss.sss)"
            ) from None
    half = log.interval / 2
    # a marker at the log's end (Race Studio writes the duration last) ends no lap
    beacons = [m for m in markers if t[0] + half < m < t[-1] - half]
    if not beacons:
        return [Lap(1, float(t[0]), float(t[-1]), False)], segments
    starts = [float(t[0]), *beacons[:-1]]
    laps = [
        Lap(i + 1, start, end, i > 0)
        for i, (start, end) in enumerate(zip(starts, beacons, strict=True))
    ]
    return laps, segments


def _given_laps(log: Log, lap_times: Sequence[float], spelling: Spelling) -> list[Lap]:
    """Laps of the times given, the first from the first sample."""
    t = log.time
    laps, start = [], float(t[0])
    for i, time in enumerate(lap_times):
        if not (math.isfinite(time) and time > 0):
            raise InputError(f"{spelling('lap_times')}: lap {i + 1}'s time must be positive")
        end = start + float(time)
        if end > t[-1] + log.interval:
            raise InputError(
                f"{log.path}: {spelling('lap_times')}: lap {i + 1} ends at {end:.6g} s, after "
                f"the log's last sample at {t[-1]:.6g} s"
            )
        laps.append(Lap(i + 1, start, end, True))
        start = end
    return laps


def _distance_laps(log: Log, length: float, spelling: Spelling) -> list[Lap]:
    """Laps of ``length`` m: each ends where the distance travelled (trapezoidal ∫ u dt from
    the first sample) passes the next multiple of it; what is left at the end is no lap."""
    if not (math.isfinite(length) and length > 0):
        raise InputError(f"{spelling('lap_distance')}: a lap's length must be positive")
    t, u = log.time, log.data["speed"]
    travelled = np.concatenate(([0.0], np.cumsum((u[1:] + u[:-1]) / 2 * np.diff(t))))
    count = int(travelled[-1] // length)
    if count == 0:
        raise InputError(
            f"{log.path}: {spelling('lap_distance')}: the log covers {travelled[-1]:.6g} m, "
            f"less than one lap of {length:.6g} m"
        )
    ends = np.interp(length * np.arange(1, count + 1), travelled, t)
    starts = np.concatenate(([t[0]], ends[:-1]))
    return [
        Lap(i + 1, float(start), float(end), i > 0)
        for i, (start, end) in enumerate(zip(starts, ends, strict=True))
    ]
