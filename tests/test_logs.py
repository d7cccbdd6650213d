"""Reading data-logger exports (kartcli.inputs.logs): the real SSKC excerpt, the layouts
Race Studio writes, generic CSV files, roles, units, signs and every bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from kartcli.errors import InputError
from kartcli.inputs import logs
from kartcli.inputs.karts import load_kart
from kartcli.inputs.shipped import EXAMPLES_DIR
from tests.synthetic_logs import AIM as AIM_NAMES
from tests.synthetic_logs import aim_text, drive, write

#: The excerpt of the real log (two timed laps of the SSKC session; its licence beside it).
EXCERPT = EXAMPLES_DIR / "sskc-laps.csv"
#: The original export's Segment Times of the two laps the excerpt holds (laps 12 and 13 of
#: the session: 0:58.622 and 0:58.510, the best), as Race Studio wrote them.
SEGMENT_TIMES = (58.622, 58.510)


@pytest.fixture(scope="module")
def excerpt() -> logs.Log:
    return logs.read_log(EXCERPT)


def test_the_excerpt_is_small_and_says_what_it_is() -> None:
    assert EXCERPT.stat().st_size < 400_000
    assert "MIT" in (EXAMPLES_DIR / "sskc-laps-LICENSE.txt").read_text()
    assert "Excerpt of aim-kart-sskc-2022-06-19.csv" in EXCERPT.read_text()


def test_the_excerpt_header_and_channels(excerpt: logs.Log) -> None:
    assert excerpt.format == "AiM"
    assert excerpt.info["Venue"] == "SSKC"
    assert excerpt.info["Date"] == "Sunday, June 19, 2022"
    assert excerpt.rate == pytest.approx(20.0)
    assert len(excerpt.time) == 2801  # 0 to 140 s at 20 Hz, both ends
    roles = {c.role: c.spelled for c in excerpt.channels if c.role}
    assert roles == {
        "time": "Time",
        "speed": "GPS Speed",
        "lateral_acceleration": "-GPS LatAcc",
        "yaw_rate": "-GPS Gyro",
        "longitudinal_acceleration": "GPS LonAcc",
        "latitude": "GPS Latitude",
        "longitude": "GPS Longitude",
    }
    assert excerpt.role("steering") is None


def test_the_first_samples_in_si(excerpt: logs.Log) -> None:
    # the first sample row: 0.000,59.6788,20,0.5231,0.2600,84.5677,18.0036,...
    assert excerpt.data["speed"][0] == pytest.approx(59.6788 / 3.6, rel=1e-15)
    assert excerpt.data["lateral_acceleration"][0] == pytest.approx(-0.5231 * 9.80665)
    assert excerpt.data["yaw_rate"][0] == pytest.approx(-math.radians(18.0036))
    assert excerpt.data["latitude"][0] == pytest.approx(math.radians(50.52043357))


def test_laps_equal_the_segment_times_to_one_sample(excerpt: logs.Log) -> None:
    timed = [lap for lap in excerpt.laps if lap.timed]
    assert [lap.number for lap in excerpt.laps] == [1, 2, 3]
    assert not excerpt.laps[0].timed  # from the log's start, not a beacon
    dt = 1 / 20
    for lap, given in zip(timed, SEGMENT_TIMES, strict=True):
        assert abs(lap.time - given) <= dt
        # and from the samples themselves: first sample of the lap to the next lap's
        samples = excerpt.samples(lap)
        t = excerpt.time
        assert abs(t[samples.stop] - t[samples.start] - given) <= dt
    assert excerpt.best == timed[1]


def test_the_gps_track_turns_as_the_flipped_yaw_rate(excerpt: logs.Log) -> None:
    # the session is driven clockwise: mostly right turns, so kartcli's yaw rate (left
    # positive) integrates to about −360° a lap
    lap = excerpt.laps[2]
    r = excerpt.data["yaw_rate"][excerpt.samples(lap)]
    turned = math.degrees(float(r.sum() / 20))
    assert -400 < turned < -320


@pytest.mark.parametrize("sep", [",", ";"])
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
@pytest.mark.parametrize("bom", [False, True])
def test_both_separators_line_ends_and_a_bom_read_alike(
    tmp_path: Path, sep: str, newline: str, bom: bool
) -> None:
    channels = drive(load_kart("reference").kart, seconds=5)
    plain = logs.read_log(write(tmp_path / "plain.csv", aim_text(channels, markers=[7.0])))
    other = write(
        tmp_path / "other.csv", aim_text(channels, markers=[7.0], sep=sep, newline=newline, bom=bom)
    )
    read = logs.read_log(other)
    for role in plain.data:
        np.testing.assert_array_equal(read.data[role], plain.data[role])
    assert read.laps == plain.laps
    assert read.segment_times == pytest.approx([7.0, 8.0 - 1 / 20])


def test_the_race_studio_semicolon_export_of_the_excerpt(tmp_path: Path) -> None:
    # Race Studio's other layout, written from the excerpt: ; between cells, decimal commas
    text = EXCERPT.read_text(encoding="utf-8")
    semicolons = text.replace(",", ";").replace(".", ",")
    read = logs.read_log(write(tmp_path / "semi.csv", semicolons))
    original = logs.read_log(EXCERPT)
    for role in original.data:
        np.testing.assert_array_equal(read.data[role], original.data[role])
    assert read.laps == original.laps


UNITS = {
    "speed": {"m/s": 1.0, "km/h": 3.6, "mph": 3600 / 1609.344},
    "lateral_acceleration": {"m/s²": 1.0, "m/s2": 1.0, "g": 1 / 9.80665},
    "yaw_rate": {"rad/s": 1.0, "deg/s": 180 / math.pi, "°/s": 180 / math.pi},
}


@pytest.mark.parametrize(
    ("speed", "lateral", "yaw"),
    [("m/s", "m/s²", "rad/s"), ("km/h", "g", "deg/s"), ("mph", "m/s2", "°/s")],
)
def test_units_round_trip(tmp_path: Path, speed: str, lateral: str, yaw: str) -> None:
    channels = drive(load_kart("reference").kart, seconds=3)
    names = {
        "time": ("t", "s", 1.0),
        "speed": ("u", speed, UNITS["speed"][speed]),
        "lateral_acceleration": ("ay", lateral, UNITS["lateral_acceleration"][lateral]),
        "yaw_rate": ("r", yaw, UNITS["yaw_rate"][yaw]),
    }
    lines = [",".join(n for n, _, _ in names.values()), ",".join(u for _, u, _ in names.values())]
    table = np.column_stack([channels[role] * k for role, (_, _, k) in names.items()])
    lines += [",".join(repr(float(x)) for x in row) for row in table]
    read = logs.read_log(write(tmp_path / "generic.csv", "\n".join(lines) + "\n"))
    assert read.format == "CSV"
    for role in names:
        np.testing.assert_allclose(read.data[role], channels[role], rtol=1e-14, atol=1e-15)


def test_a_generic_csv_named_on_the_command_line_with_units_in_brackets(tmp_path: Path) -> None:
    channels = drive(load_kart("reference").kart, seconds=3)
    lines = ["stamp,vel,lat,yaw"]
    for t, u, a, r in zip(
        *(channels[k] for k in ("time", "speed", "lateral_acceleration", "yaw_rate")), strict=True
    ):
        lines.append(f"{float(t)!r},{float(u) * 3.6!r},{-float(a)!r},{float(r)!r}")
    path = write(tmp_path / "mine.csv", "\n".join(lines) + "\n")
    read = logs.read_log(
        path,
        channels={
            "time": "stamp",
            "speed": "vel[km/h]",
            "lateral_acceleration": "-lat",
            "yaw_rate": "yaw",
        },
        lap_times=[1.0, 1.5],
    )
    np.testing.assert_allclose(read.data["speed"], channels["speed"], rtol=1e-14)
    np.testing.assert_array_equal(
        read.data["lateral_acceleration"], channels["lateral_acceleration"]
    )
    assert [(lap.start, lap.end) for lap in read.laps] == [(0.0, 1.0), (1.0, 2.5)]


def test_short_blank_runs_are_filled_in_linearly(tmp_path: Path) -> None:
    channels = drive(load_kart("reference").kart, seconds=3)
    text = aim_text(channels).splitlines()
    first = next(i for i, line in enumerate(text) if line.startswith("0.000000"))
    for i in (first + 10, first + 11):  # two samples of speed left blank
        cells = text[i].split(",")
        cells[1] = ""
        text[i] = ",".join(cells)
    read = logs.read_log(write(tmp_path / "blanks.csv", "\n".join(text) + "\n"))
    u = channels["speed"]
    assert read.data["speed"][10] == pytest.approx(u[9] + (u[12] - u[9]) / 3)


def _aim(tmp_path: Path, **changes: object) -> Path:
    channels = drive(load_kart("reference").kart, seconds=3)
    channels.update(changes)  # type: ignore[arg-type]
    return write(tmp_path / "log.csv", aim_text(channels))


def _message(path: Path, **options: object) -> str:
    with pytest.raises(InputError) as error:
        logs.read_log(path, **options)  # type: ignore[arg-type]
    message = str(error.value)
    assert "\n" not in message and str(path) in message
    return message


def test_bad_logs_are_one_line_naming_the_file(tmp_path: Path) -> None:
    channels = drive(load_kart("reference").kart, seconds=3)
    t = channels["time"].copy()
    t[30] = t[29]
    assert "time repeats" in _message(_aim(tmp_path, time=t))
    t = channels["time"].copy()
    t[30] = t[28]
    assert "time goes backwards" in _message(_aim(tmp_path, time=t))
    t = channels["time"].copy()
    t[30:] += 1.0
    assert "a gap of 1.05 s" in _message(_aim(tmp_path, time=t))
    u = channels["speed"].copy()
    u[20:30] = np.nan
    assert "blank for 10 samples" in _message(_aim(tmp_path, speed=u))
    flipped = _aim(tmp_path, yaw_rate=-channels["yaw_rate"])
    assert "--channel" not in _message(flipped)
    assert "channels={'lateral_acceleration': 'GPS LatAcc'}" in _message(flipped)


def test_a_missing_channel_names_what_was_found_and_how_to_map_it(tmp_path: Path) -> None:
    path = _aim(tmp_path)
    text = path.read_text().replace("GPS Gyro", "Yaw")
    write(path, text)
    message = _message(path, spelling=logs.COMMAND_LINE)
    assert "no yaw_rate channel (looked for GPS Gyro, GyroZ, Yaw Rate, r)" in message
    assert "Time, GPS Speed, GPS LatAcc, Yaw, Steering, GPS LonAcc" in message
    assert message.endswith("map one with --channel yaw_rate=NAME")
    assert "no channel 'Yawn' (did you mean 'Yaw'?)" in _message(
        path, channels={"yaw_rate": "Yawn"}, spelling=logs.COMMAND_LINE
    )
    assert "--channel yawrate: no such role (did you mean 'yaw_rate'?)" in _message(
        path, channels={"yawrate": "Yaw"}, spelling=logs.COMMAND_LINE
    )


def test_a_unit_kartcli_cannot_read_is_named(tmp_path: Path) -> None:
    path = _aim(tmp_path)
    write(path, path.read_text().replace("km/h", "furlong/fortnight"))
    message = _message(path)
    assert "'GPS Speed' (speed) is in 'furlong/fortnight', no unit of speed" in message


def test_binary_and_oversized_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    xrk = write(tmp_path / "session.xrk", "anything")
    assert "export CSV from Race Studio" in _message(xrk)
    binary = tmp_path / "session.csv"
    binary.write_bytes(b"XRK\0\1\2\3")
    assert "a binary file" in _message(binary)
    monkeypatch.setattr("kartcli.limits.MAX_LOG_BYTES", 100)
    assert "over the limit of 100" in _message(_aim(tmp_path))


def test_too_few_samples_and_text_in_a_number(tmp_path: Path) -> None:
    channels = drive(load_kart("reference").kart, speeds=(10.0,), seconds=0.5)
    short = write(tmp_path / "short.csv", aim_text(channels))
    assert "10 samples; a log needs at least 20" in _message(short)
    path = _aim(tmp_path)
    lines = path.read_text().splitlines()
    lines[-1] = lines[-1].replace(lines[-1].split(",")[1], "fast", 1)
    write(path, "\n".join(lines) + "\n")
    assert "channel 'GPS Speed': 'fast' is not a number" in _message(path)


def test_an_export_with_every_cell_quoted(tmp_path: Path) -> None:
    # some Race Studio versions quote every cell: "Time","GPS Speed",…
    lines = EXCERPT.read_text().splitlines()
    quoted = [",".join(f'"{cell}"' for cell in line.split(",")) for line in lines[14:]]
    header = lines[:14]
    read = logs.read_log(write(tmp_path / "quoted.csv", "\n".join(header + quoted) + "\n"))
    original = logs.read_log(EXCERPT)
    for role in original.data:
        np.testing.assert_array_equal(read.data[role], original.data[role])


def test_the_gps_track_says_which_channel_to_flip() -> None:
    both = {"lateral_acceleration": "GPS LatAcc", "yaw_rate": "GPS Gyro"}
    message = _message(EXCERPT, channels=both, spelling=logs.COMMAND_LINE)
    assert message.endswith(
        "positive in right turns by the GPS track, and kartcli's in left turns: flip both with "
        "--channel lateral_acceleration=-GPS LatAcc and --channel yaw_rate=-GPS Gyro"
    )
    message = _message(EXCERPT, channels={"yaw_rate": "GPS Gyro"}, spelling=logs.COMMAND_LINE)
    assert message.endswith(
        "the GPS track turns the other way from the yaw rate: flip it with "
        "--channel yaw_rate=-GPS Gyro"
    )
    message = _message(EXCERPT, channels={"lateral_acceleration": "GPS LatAcc"})
    assert message.endswith(
        "the GPS track turns as the yaw rate says: flip it with "
        "channels={'lateral_acceleration': '-GPS LatAcc'}"
    )


def test_a_gps_without_a_fix_says_nothing_of_signs(tmp_path: Path) -> None:
    # latitude and longitude stuck at one point (no fix): the track cannot tell the signs
    channels = drive(load_kart("reference").kart, seconds=5)
    names = {
        **AIM_NAMES,
        "latitude": ("GPS Latitude", "deg", 1.0),
        "longitude": ("GPS Longitude", "deg", 1.0),
    }
    del channels["steering"]
    channels["latitude"] = np.full_like(channels["time"], 50.5)
    channels["longitude"] = np.full_like(channels["time"], -104.5)
    both = {
        "lateral_acceleration": -channels["lateral_acceleration"],
        "yaw_rate": -channels["yaw_rate"],
    }
    read = logs.read_log(write(tmp_path / "nofix.csv", aim_text({**channels, **both}, names=names)))
    assert read.role("latitude") is not None
