"""What ``-o`` names decides how it is written (issue 12): a symlink's target, straight
into a FIFO or a device, a descriptor by name, stdout for ``-``; and the format follows
the suffix unless ``--format`` says otherwise."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from kartcli.inputs.karts import SHIPPED_DIR
from tests.conftest import read_csv

KARTCLI = [sys.executable, "-m", "kartcli"]
CSV_HEADER = "config,model,critical_speed,neutral_steer_speed,characteristic_speed"


def _files(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_a_symlink_is_followed_and_its_target_written(cli, tmp_path: Path) -> None:
    elsewhere = tmp_path / "results"
    elsewhere.mkdir()
    target = elsewhere / "speeds.csv"
    target.write_text("old\n")
    target.chmod(0o640)
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    run = cli("critical-speed", "reference", "-o", str(link))
    assert run.exit_code == 0, run.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text().splitlines()[0] == CSV_HEADER
    assert target.stat().st_mode & 0o777 == 0o640  # the target keeps its mode
    # written beside the target and renamed over it: nothing else left anywhere
    assert _files(elsewhere) == ["speeds.csv"] and _files(tmp_path) == ["link.csv", "results"]


def test_a_dangling_symlink_gets_its_target_created(cli, tmp_path: Path) -> None:
    (tmp_path / "out").mkdir()
    link = tmp_path / "latest.json"
    link.symlink_to("out/today.json")
    run = cli("critical-speed", "reference", "-o", str(link))
    assert run.exit_code == 0, run.stderr
    assert link.is_symlink()
    assert json.loads((tmp_path / "out" / "today.json").read_text())[0]["config"] == "reference"


def test_a_symlink_into_a_missing_directory_is_refused_before_work(cli, tmp_path) -> None:
    link = tmp_path / "x.csv"
    link.symlink_to(tmp_path / "nowhere" / "x.csv")
    run = cli("critical-speed", "reference", "-o", str(link))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        f"kartcli: error: -o {link} (a link to {tmp_path / 'nowhere' / 'x.csv'}): directory "
        f"'{tmp_path / 'nowhere'}' does not exist\n"
    )


def test_a_fifo_is_written_through_and_stays_a_fifo(cli, tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []

    def reader() -> None:
        with open(fifo, "rb") as pipe:  # blocks until kartcli opens the FIFO
            received.append(pipe.read())

    thread = threading.Thread(target=reader, daemon=True)
    thread.start()
    run = cli("critical-speed", "reference", "-f", "csv", "-o", str(fifo))
    thread.join(timeout=30)
    assert run.exit_code == 0, run.stderr
    assert not thread.is_alive() and received
    assert received[0].decode().splitlines()[0] == CSV_HEADER
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    assert _files(tmp_path) == ["pipe"]


def _device(tmp_path: Path, name: str, minor: int) -> Path:
    """A character device like /dev/null (minor 3) or /dev/full (7): made in ``tmp_path``
    when the tests run as root (who could replace the real one), else the real one."""
    if os.geteuid() != 0:
        return Path(f"/dev/{name}")
    device = tmp_path / name
    os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    return device


def test_a_full_device_is_a_failed_write_and_stays_a_device(cli, tmp_path: Path) -> None:
    full = _device(tmp_path, "full", 7)
    run = cli("critical-speed", "reference", "-f", "csv", "-o", str(full))
    assert run.exit_code == 3 and run.stdout == ""
    assert run.stderr == f"kartcli: error: -o {full}: writing failed: No space left on device\n"
    assert stat.S_ISCHR(full.lstat().st_mode)


def test_the_null_device_takes_the_output_and_stays_a_device(cli, tmp_path: Path) -> None:
    null = _device(tmp_path, "null", 3)
    run = cli("sweep", "reference", "--vary", "speed=1:100:1", "-o", str(null), "-f", "csv")
    assert run.exit_code == 0 and run.stdout == "" and run.stderr == ""
    assert stat.S_ISCHR(null.lstat().st_mode)
    assert [p.name for p in null.parent.iterdir() if p.name.endswith(".part")] == []


def test_a_directory_is_a_usage_error(cli, tmp_path: Path) -> None:
    run = cli("critical-speed", "reference", "-o", str(tmp_path))
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == f"kartcli: error: -o {tmp_path}: is a directory; expected a file name\n"


def test_dash_is_stdout(cli) -> None:
    run = cli("critical-speed", "reference", "-f", "csv", "-o", "-")
    assert run.exit_code == 0
    assert run.stdout.splitlines()[0] == CSV_HEADER


def test_dev_stdout_is_written_through_the_descriptor(tmp_path: Path) -> None:
    """``-o /dev/stdout`` appends to what stdout is, as a shell redirect does; it neither
    replaces /dev/stdout (a symlink) nor truncates the file stdout was opened on."""
    log = tmp_path / "log.txt"
    log.write_text("earlier\n")
    with log.open("ab") as appended:
        result = subprocess.run(
            [*KARTCLI, "critical-speed", "reference", "-f", "csv", "-o", "/dev/stdout"],
            stdout=appended,
            stderr=subprocess.PIPE,
            timeout=60,
        )
    assert result.returncode == 0 and result.stderr == b""
    assert log.read_text().splitlines()[:2] == ["earlier", CSV_HEADER]
    assert os.path.islink("/dev/stdout")


def test_a_descriptor_by_name_is_written_through(tmp_path: Path) -> None:
    read_end, write_end = os.pipe()
    with subprocess.Popen(
        [*KARTCLI, "critical-speed", "reference", "-f", "csv", "-o", f"/dev/fd/{write_end}"],
        pass_fds=[write_end],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as process:
        os.close(write_end)
        with os.fdopen(read_end, "rb") as pipe:
            received = pipe.read()
        stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 0 and stdout == b"" and stderr == b""
    assert received.decode().splitlines()[0] == CSV_HEADER


# ---- the format follows the suffix -------------------------------------------------


@pytest.mark.parametrize(
    ("command", "first_key"),
    [
        (["stability", "oversteer"], "config"),
        (["critical-speed", "reference"], "config"),
        (["compare", "reference", "oversteer"], "setup"),
        (["sensitivity", "reference"], "parameter"),
        (["diagram", "reference"], "config"),
        (["sweep", "reference", "--vary", "speed=5:40:5"], "config"),
        (["check", str(SHIPPED_DIR / "requirements.yaml")], "config"),
    ],
)
def test_json_suffix_writes_json(cli, tmp_path: Path, command: list[str], first_key: str) -> None:
    target = tmp_path / "out.json"
    run = cli(*command, "-o", str(target))
    assert run.exit_code == 0, run.stderr
    rows = json.loads(target.read_text())
    assert next(iter(rows[0])) == first_key


def test_a_big_sweep_to_a_csv_file_is_csv_not_a_refused_table(cli, tmp_path: Path) -> None:
    target = tmp_path / "big.csv"
    run = cli("sweep", "reference", "--vary", "speed=1:20000:1", "-o", str(target))
    assert run.exit_code == 0, run.stderr
    header, rows = read_csv(target.read_text())
    assert header[:3] == ["config", "speed", "model"] and len(rows) == 40_000


def test_a_long_step_steer_history_to_a_csv_file_is_csv(cli, tmp_path: Path) -> None:
    target = tmp_path / "history.csv"
    run = cli(
        "step-steer", "reference", "--speed", "80km/h", "--history",
        "--time-step", "0.1ms", "--duration", "2s", "-o", str(target),
    )  # fmt: skip
    assert run.exit_code == 0, run.stderr
    assert len(read_csv(target.read_text())[1]) == 40_002  # too many for a table


def test_parquet_suffix_writes_parquet(cli, tmp_path: Path) -> None:
    target = tmp_path / "grid.parquet"
    run = cli("sweep", "reference", "--vary", "speed=5:40:5", "-o", str(target))
    assert run.exit_code == 0, run.stderr
    data = target.read_bytes()
    assert data[:4] == b"PAR1" and data[-4:] == b"PAR1"


def test_a_diagram_to_csv_writes_its_points(cli, tmp_path: Path) -> None:
    target = tmp_path / "points.csv"
    run = cli("diagram", "reference", "-o", str(target))
    assert run.exit_code == 0, run.stderr
    assert read_csv(target.read_text())[0][:4] == ["config", "model", "manoeuvre", "held_value"]


def test_an_unknown_suffix_keeps_the_default_format(cli, tmp_path: Path) -> None:
    target = tmp_path / "speeds.txt"
    assert cli("critical-speed", "reference", "-o", str(target)).exit_code == 0
    assert target.read_text().startswith("Critical speed")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["stability", "reference", "-f", "csv", "-o", "out.json"],
            "-o out.json: the suffix .json says json, but --format is csv; drop --format or "
            "name the file for it",
        ),
        (
            ["stability", "reference", "-f", "table", "-o", "out.csv"],
            "-o out.csv: the suffix .csv says csv, but --format is table; drop --format or "
            "name the file for it",
        ),
        (
            ["stability", "reference", "-o", "out.parquet"],
            "-o out.parquet: stability does not write parquet (it writes table, csv, json); "
            "use another suffix or --format",
        ),
        (
            ["diagram", "reference", "-f", "csv", "-o", "plot.png"],
            "-o plot.png: the suffix .png says png, but --format is csv; drop --format or "
            "name the file for it",
        ),
        (
            ["sweep", "reference", "--vary", "speed=1", "-f", "json", "-o", "x.parquet"],
            "-o x.parquet: the suffix .parquet says parquet, but --format is json; drop "
            "--format or name the file for it",
        ),
    ],
)
def test_a_format_contradicting_the_suffix_is_refused_before_work(
    cli, tmp_path: Path, monkeypatch, args: list[str], message: str
) -> None:
    monkeypatch.chdir(tmp_path)
    run = cli(*args)
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == f"kartcli: error: {message}\n"
    assert _files(tmp_path) == []


def test_an_explicit_format_agreeing_with_the_suffix_is_fine(cli, tmp_path: Path) -> None:
    target = tmp_path / "out.CSV"
    assert cli("critical-speed", "reference", "-f", "csv", "-o", str(target)).exit_code == 0
    assert target.read_text().splitlines()[0] == CSV_HEADER


# One output path: every command resolves its output once, and one writer writes it.

COMMAND_MODULES = sorted(
    (Path(__file__).parent.parent / "kartcli" / "cli" / "commands").glob("[a-z]*.py")
)


def _command_function(path: Path):
    import ast

    tree = ast.parse(path.read_text())
    return next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "command")


def _calls(node) -> list[str]:
    import ast

    return [
        c.func.id if isinstance(c.func, ast.Name) else getattr(c.func, "attr", "")
        for c in ast.walk(node)
        if isinstance(c, ast.Call)
    ]


@pytest.mark.parametrize("path", COMMAND_MODULES, ids=lambda p: p.stem)
def test_every_command_resolves_its_output_once_and_takes_the_shared_options(path) -> None:
    function = _command_function(path)
    assert _calls(function).count("destination") == 1
    names = [a.arg for a in function.args.args]
    assert names[-1] == "strict"  # the shared options are parameters, last
    if "fmt" in names:
        assert names[-2] == "columns"


@pytest.mark.parametrize("path", COMMAND_MODULES, ids=lambda p: p.stem)
def test_no_command_renders_opens_or_warns_by_itself(path) -> None:
    text = path.read_text()
    for private in ("ctx.meta", 'sys.stderr.write(f"kartcli: warning', "open_output", "savefig"):
        assert private not in text, private
    calls = _calls(_command_function(path))
    assert "emit" in calls or "emit_sweep" in calls or path.stem == "import_"


def _resolve(fmt, path, **kwargs):
    from kartcli.cli.options import destination

    return destination("cmd", fmt, None if path is None else Path(path), **kwargs)


@pytest.mark.parametrize(
    ("fmt", "path", "kwargs", "written", "rows_to"),
    [
        (None, None, {}, "table", None),
        (None, "-", {}, "table", "-"),
        ("json", None, {}, "json", None),
        (None, "a.csv", {}, "csv", "a.csv"),
        (None, "A.JSON", {}, "json", "A.JSON"),
        (None, "a.txt", {}, "table", "a.txt"),  # an unknown suffix keeps the default
        ("csv", "a.txt", {}, "csv", "a.txt"),
        ("csv", "a.csv", {}, "csv", "a.csv"),
        (None, "a.parquet", {"formats": ("table", "parquet")}, "parquet", "a.parquet"),
        (None, "a.png", {"plots": "instead"}, "png", "a.png"),
        (None, "a.png", {"plots": "beside"}, "table", None),  # the rows to stdout
        ("csv", "a.svg", {"plots": "beside"}, "csv", None),
        (None, "a.yaml.csv", {"named_by_suffix": False, "default": "yaml"}, "yaml", "a.yaml.csv"),
    ],
)
def test_the_output_is_resolved_from_format_suffix_and_plot_rules(
    fmt, path, kwargs, written, rows_to, tmp_path, monkeypatch
) -> None:
    from kartcli.cli.options import Plots

    monkeypatch.chdir(tmp_path)
    if "plots" in kwargs:
        kwargs["plots"] = Plots(kwargs["plots"])
    out = _resolve(fmt, path, **kwargs)
    assert out.format == written
    assert (None if out.path is None else str(out.path)) == rows_to
    if path is not None and path.endswith((".png", ".svg")):
        assert out.plot is not None and str(out.plot.path) == path
        assert out.plot.format == path[-3:]
    else:
        assert out.plot is None


@pytest.mark.parametrize(
    ("fmt", "path", "kwargs", "message"),
    [
        ("json", "a.csv", {}, "-o a.csv: the suffix .csv says csv, but --format is json"),
        (None, "a.png", {}, "-o a.png: cmd does not write png (it writes table, csv, json)"),
        (None, "a.parquet", {}, "-o a.parquet: cmd does not write parquet"),
        ("csv", "a.png", {"plots": "instead"}, "-o a.png is a plot; --format csv is for data"),
        ("parquet", "-", {"formats": ("parquet",)}, "--format parquet needs -o FILE"),
        (None, None, {"default": None}, "cmd needs -o FILE.png|svg|pdf for a plot"),
        (None, "a.txt", {"default": None}, "-o a.txt: a plot is written as .png, .svg, .pdf"),
        ("csv", None, {"dpi": 200}, "--dpi and --size apply to a plot, not to --format csv"),
        (None, "a.png", {"plots": "instead", "columns": ["speed"]}, "--columns: a png plot has"),
        (None, None, {"columns": ["sped"]}, "--columns sped: no such column"),
        (None, None, {"columns": ["speed,speed"]}, "--columns: a column is listed twice"),
        (None, "missing/a.csv", {}, "-o missing/a.csv: directory"),
    ],
)
def test_an_output_that_cannot_be_written_as_asked_is_refused_when_resolved(
    fmt, path, kwargs, message, tmp_path, monkeypatch
) -> None:
    from kartcli.cli.options import Plots
    from kartcli.errors import InputError

    monkeypatch.chdir(tmp_path)
    if "plots" in kwargs:
        kwargs["plots"] = Plots(kwargs["plots"])
    with pytest.raises(InputError, match="^" + __import__("re").escape(message)):
        _resolve(fmt, path, **kwargs)


def test_strict_refuses_a_plot_options_warning_when_resolved(tmp_path, monkeypatch) -> None:
    from kartcli.cli.options import Plots
    from kartcli.errors import InputError

    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    relaxed = _resolve(None, "a.svg", plots=Plots.instead, dpi=300)
    assert relaxed.plot_warnings == ("--dpi applies to .png output; a .svg is drawn without one",)
    with pytest.raises(InputError, match=r"^--strict: --dpi applies to \.png"):
        _resolve(None, "a.svg", plots=Plots.instead, dpi=300, strict=True)


def test_csv_and_json_of_a_result_are_the_bytes_kartcli_has_always_written() -> None:
    from kartcli.analysis.result import Result, Value
    from kartcli.cli.writers import to_csv, to_json

    rows: list[dict[str, Value]] = [
        {"config": 'a,"b"\nc', "speed": 0.1, "stable": True, "note": None},
        {"config": "", "speed": 1e-05, "stable": False, "note": "x"},
    ]
    result = Result("t", ("config", "speed", "stable", "note"), rows)
    assert to_csv(result) == ('config,speed,stable,note\n"a,""b""\nc",0.1,true,\n,1e-05,false,x\n')
    assert to_json(result) == (
        '[\n{"config": "a,\\"b\\"\\nc", "speed": 0.1, "stable": true, "note": null},\n'
        '{"config": "", "speed": 1e-05, "stable": false, "note": "x"}\n]\n'
    )
    # a lone missing value is an empty line, as polars writes it for a sweep
    assert to_csv(Result("t", ("speed",), [{"speed": None}, {"speed": 2.0}])) == "speed\n\n2.0\n"
    assert to_json(Result("t", ("speed",), [])) == "[\n]\n"


def test_a_sweeps_json_list_is_framed_as_before() -> None:
    from kartcli.cli.writers import json_list

    written: list[bytes] = []
    json_list([b'{"a":1}\n{"a":2}\n', b"", b'{"a":3}\n'], written.append)
    assert b"".join(written) == b'[\n{"a":1},\n{"a":2},\n{"a":3}\n]\n'
    written.clear()
    json_list([b""], written.append)
    assert b"".join(written) == b"[]\n"
