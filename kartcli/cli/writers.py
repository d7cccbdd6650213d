"""Every row a command writes, in every format, and its plot: the one writer.

A command resolves its output once (:func:`kartcli.cli.options.destination`) and
hands what it computed to one of these, which write to where ``-o`` points,
complete or not at all (:mod:`kartcli.cli.destination`), then give the warnings
(with ``--strict`` refused before anything is written):

- :func:`emit`: a :class:`~kartcli.analysis.result.Result` (the rows of every
  command) as a table (:mod:`kartcli.cli.render`), CSV or JSON, or its drawing
  as a plot (:func:`kartcli.cli.plotting.save`), or both (montecarlo);
- :func:`emit_sweep` and :func:`write_samples`: polars frames (a sweep's
  chunks, a Monte Carlo study's samples) and the expressions that turn them
  into output rows (:func:`kartcli.analysis.sweep.finishing`), streamed a chunk
  at a time as CSV, JSON or Parquet.

Two encoders, on purpose: a command's Result (tens of rows) is written with
the standard library's ``csv`` and ``json``, because importing polars costs
about 100 ms, more than most commands take (tests/test_startup.py pins that
``critical-speed -f csv`` loads no polars); streamed rows (up to hundreds of
millions) are polars frames already, which polars writes many times faster
than Python could. Each keeps the bytes it has always written: floats as
floats, missing values empty in CSV and null in JSON.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import threading
import time
from collections.abc import Callable, Generator, Iterable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from kartcli.analysis.result import Result, Value
from kartcli.cli.destination import Stream, is_stdout, open_output, system_error, write_text
from kartcli.interrupts import stops_deferred

if TYPE_CHECKING:
    from kartcli.analysis import sweep
    from kartcli.analysis.montecarlo import Study
    from kartcli.cli.options import Destination
    from kartcli.inputs.karts import KartConfig

#: A sweep with at least this many points shows a progress bar on a terminal's stderr.
PROGRESS_POINTS = 1_000_000


def emit(result: Result, out: Destination, *, configs: Sequence[KartConfig] = ()) -> None:
    """Write ``result`` as ``out`` says: its rows (a table titled with the ``name`` of
    each of ``configs``, CSV or JSON), its drawing, or both; then its warnings, which
    with ``--strict`` are the error raised before anything is written."""
    from kartcli.cli.plotting import save

    warnings = [*out.plot_warnings, *result.warnings]
    if out.rows and out.columns is not None:
        result.columns, result.layout = out.pick(result.columns), None
    out.warn.refuse(warnings)
    if out.plot is not None:
        assert result.drawing is not None, "a command that plots gives its drawing"
        save(result.drawing(), out.plot.path or Path("-"), out.plot.format, dpi=out.plot.dpi)
    if out.rows:
        write_text(text(result, out, configs), out.path)
    out.warn(warnings)


def text(result: Result, out: Destination, configs: Sequence[KartConfig] = ()) -> str:
    """The rows of ``result`` as the text ``out`` asks for: a table, CSV or JSON."""
    if out.format == "csv":
        return to_csv(result)
    if out.format == "json":
        return to_json(result)
    assert out.format == "table", f"{out.command} writes no {out.format} here"
    from kartcli.cli.render import render

    width = terminal_width() if is_stdout(out.path) else None
    colour = width is not None and colour_allowed()
    result.title = titled(result.title, configs)
    return render(result, colour=colour, width=width, every_column=out.columns is not None)


def titled(title: str, configs: Sequence[KartConfig]) -> str:
    """``title`` with the ``name`` of each config loaded: what a table shows."""
    named = {}
    for config in configs:
        name = config.text.get("name", "").strip()
        named[config.label] = f"{name} ({config.label})" if name and name != config.label else ""
    described = [text for text in named.values() if text]
    return f"{title}: {'; '.join(described)}" if described else title


def terminal_width() -> int | None:
    """Columns of the terminal stdout is, or None when it is a pipe or a file."""
    if sys.stdout is None or not sys.stdout.isatty():
        return None
    import shutil

    return shutil.get_terminal_size().columns  # COLUMNS when set, else the terminal's


def colour_allowed() -> bool:
    """Colour on a terminal, unless NO_COLOR is set (no-color.org) or TERM is dumb."""
    return not os.environ.get("NO_COLOR") and os.environ.get("TERM") != "dumb"


def csv_cell(value: Value) -> Value:
    """A value as the ``csv`` module is to write it: true/false for a boolean; floats
    (their shortest round-trip text), strings and None (empty) as they are."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return value


def to_csv(result: Result) -> str:
    """The result as CSV (the ``csv`` module's, lines ending in a newline): a header
    row, then a row per row, SI values as :func:`csv_cell`."""
    import csv

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(result.columns)
    for row in result.rows:
        cells = [csv_cell(row[c]) for c in result.columns]
        if cells == [None]:
            # csv writes a lone empty field as "" (an empty line reads as no row);
            # kartcli has always written the empty line, as polars does for a sweep
            buffer.write("\n")
            continue
        writer.writerow(cells)
    return buffer.getvalue()


def json_value(name: str, value: Value) -> Value:
    """A value for JSON: a number of a quantity's column is written as a float (``0.0``,
    not ``0``) even when a command made it an int."""
    from kartcli.cli.render import numeric

    given: object = value  # a Value by its type, but a command may have put an int there
    if isinstance(given, int) and not isinstance(given, bool) and numeric(name):
        return float(given)
    return value


def to_json(result: Result) -> str:
    """The result as a JSON list of row objects, one per line; missing values are null."""
    import json

    rows = (
        json.dumps(
            {c: json_value(c, row[c]) for c in result.columns},
            allow_nan=False,
            ensure_ascii=False,
        ).encode()
        for row in result.rows
    )
    buffer = io.BytesIO()
    json_list(rows, buffer.write, empty=b"[\n]\n")
    return buffer.getvalue().decode()


def json_list(
    objects: Iterable[bytes], write: Callable[[bytes], object], *, empty: bytes = b"[]\n"
) -> None:
    """One JSON list, an object a line, from the lines of ``objects`` (each item may
    hold several, newline-separated): ``[``, the objects separated by commas, ``]``;
    ``empty`` when there are none (a command's ``[`` and ``]`` each on its line, a
    sweep's ``[]``)."""
    separator = b"\n"
    for lines in objects:
        lines = lines.rstrip(b"\n")
        if not lines:
            continue
        write(b"[" + separator if separator == b"\n" else separator)
        write(lines.replace(b"\n", b",\n"))
        separator = b",\n"
    write(empty if separator == b"\n" else b"\n]\n")


def emit_sweep(plan: sweep.Plan, configs: list[KartConfig], out: Destination) -> None:
    """A sweep's rows, streamed as ``out`` says (csv, json or parquet), then its warnings;
    with ``--strict`` they are found, and refused, before the first row is written."""
    from kartcli.analysis import sweep  # numpy, which --help does without

    for config in configs:  # every chunk's karts once: a bad one fails before any output
        sweep.validate(plan, config)
    plan = sweep.fit(plan, configs)  # the figures every config's differential can compute
    chosen = out.pick(plan.columns)
    if out.strict:  # the rows stream out: their warnings must be known before
        out.warn(sweep.warnings(plan, configs))
    out.warn(write_sweep(plan, configs, out.format, out.path, chosen))


def write_sweep(
    plan: sweep.Plan,
    configs: list[KartConfig],
    fmt: str,
    output: Path | None,
    columns: Sequence[str] | None = None,
) -> list[str]:
    """Evaluate a plan, validated and fitted to ``configs`` (:func:`emit_sweep`), on every
    config and stream the rows as csv, json or parquet.

    ``columns`` are those written (default: all of ``plan.columns``, in order).
    Returns warnings for results beyond the small-angle range of the model.
    """
    from kartcli.analysis import sweep  # numpy, which --help does without

    tally = sweep.Tally(plan)
    with open_output(output) as stream, _progress(plan.points * len(configs)) as advance:
        frames = sweep.frames(plan, configs, advance, tally)
        finish = sweep.finishing(plan, configs, fmt, columns)
        if fmt == "parquet":
            _parquet(plan, frames, finish, stream)
        else:
            rows = _ahead(frame.select(finish) for frame in frames)
            (write_csv if fmt == "csv" else write_json)(rows, stream, stream.regular)
    return tally.warnings()


_T = TypeVar("_T")


def _ahead(items: Iterator[_T]) -> Generator[_T, None, None]:
    """``items``, each computed in a helper thread while the caller uses the one before.

    numpy and polars release the GIL, so chunk k+1 is evaluated while polars
    writes chunk k. Closing early waits for the item in hand, then stops.
    """
    from concurrent.futures import ThreadPoolExecutor

    end = object()
    with ThreadPoolExecutor(1, thread_name_prefix="kartcli-sweep") as pool:
        pending = pool.submit(next, items, end)
        while (item := pending.result()) is not end:
            pending = pool.submit(next, items, end)
            yield item  # type: ignore[misc]


def write_csv(rows: Iterator[Any], stream: Stream, to_file: bool) -> None:
    """CSV rows. Polars writes a file itself; for stdout it writes into a buffer
    that Python then writes, so that a closed pipe is a BrokenPipeError."""
    buffer = io.BytesIO()
    for i, frame in enumerate(rows):
        if to_file:
            frame.write_csv(stream.file, include_header=i == 0)
            continue
        buffer.seek(0)
        buffer.truncate()
        frame.write_csv(buffer, include_header=i == 0)
        stream.write(buffer.getbuffer())


def write_json(rows: Iterator[Any], stream: Stream, _to_file: bool) -> None:
    """One JSON list of row objects, from polars' newline-delimited rows."""

    def lines(frame: Any) -> bytes:
        buffer = io.BytesIO()
        frame.write_ndjson(buffer)
        return buffer.getvalue()

    json_list((lines(frame) for frame in rows), stream.write)


def _parquet(plan: sweep.Plan, frames: Iterator[Any], finish: list[Any], stream: Stream) -> None:
    """The sweep's frames as Parquet, through :func:`sink_parquet`."""
    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    types: dict[str, Any] = {"config": pl.UInt32, "model": pl.UInt8}
    types |= dict.fromkeys(plan.booleans, pl.Boolean)
    schema = {name: types.get(name, pl.Float64) for name in plan.columns}
    sink_parquet(frames, schema, finish, stream)


def sink_parquet(
    frames: Iterator[Any], schema: dict[str, Any], finish: list[Any], stream: Stream
) -> None:
    """Parquet through polars' streaming sink, the one incremental Parquet writer polars has.

    ``frames`` are polars frames of ``schema``; ``finish`` the expressions
    selected from them for the file.
    """
    with stops_deferred():  # a signal there makes polars panic
        import polars as pl
        from polars.io.plugins import register_io_source

    source = _PolarsSource(frames)
    with _recorded_signals() as raised:
        try:
            register_io_source(source, schema=schema).select(finish).sink_parquet(stream.file)
        except BaseException as error:
            # Ctrl-C (or SIGTERM) while polars' engine runs may come back as an error of
            # its own (a panic, a ComputeError naming the KeyboardInterrupt): it is the signal
            if raised and not isinstance(error, type(raised[0])):
                raise type(raised[0])() from None
            if isinstance(error, pl.exceptions.ComputeError):
                # polars reports a failed write (a full disk) as a ComputeError
                raise system_error(str(error)) or error from None
            raise
        finally:
            source.close()


@contextlib.contextmanager
def _recorded_signals() -> Iterator[list[BaseException]]:
    """The exceptions the SIGINT and SIGTERM handlers raise while the block runs
    (KeyboardInterrupt, kartcli.errors.Terminated): raised as usual, and kept."""
    import signal

    raised: list[BaseException] = []
    if threading.current_thread() is not threading.main_thread():
        yield raised  # only the main thread receives signals
        return
    previous: dict[int, Any] = {}

    def record(signum: int, frame: Any) -> None:
        try:
            previous[signum](signum, frame)
        except BaseException as error:
            raised.append(error)
            raise

    for signum in (signal.SIGINT, signal.SIGTERM):
        handler = signal.getsignal(signum)
        if callable(handler):  # a default or ignored signal is left as it is
            previous[signum] = handler
            signal.signal(signum, record)
    try:
        yield raised
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


class _PolarsSource:
    """Frames for polars' streaming engine, which pulls them from its own threads.

    After a sink fails, one of those threads may still be inside the frames or
    about to call in, and a foreign thread that enters Python while the
    interpreter shuts down aborts the process ("FATAL: exception not
    rethrown"). :meth:`close` therefore ends the stream and, unless polars
    read it to the end, waits until no call has been made for :attr:`QUIET` s.
    """

    QUIET = 0.05

    def __init__(self, frames: Iterator[Any]) -> None:
        self._frames = frames
        self._lock = threading.Lock()
        self._busy = 0
        self._last = time.monotonic()
        self._closed = self._ended = False

    def __call__(self, *_args: Any) -> Iterator[Any]:
        while True:
            with self._lock:
                if self._closed:
                    return
                self._busy += 1
            try:
                frame = next(self._frames, None)
            finally:
                with self._lock:
                    self._busy -= 1
                    self._last = time.monotonic()
            if frame is None:
                self._ended = True
                return
            yield frame

    def close(self) -> None:
        with self._lock:
            self._closed = True
        while not self._ended:
            with self._lock:
                if not self._busy and time.monotonic() - self._last > self.QUIET:
                    return
            time.sleep(self.QUIET / 5)


def _progress(points: int) -> Any:
    if points < PROGRESS_POINTS or not sys.stderr.isatty():
        return contextlib.nullcontext(lambda _n: None)
    from rich.console import Console
    from rich.progress import Progress

    @contextlib.contextmanager
    def bar() -> Iterator[Callable[[int], None]]:
        with Progress(console=Console(stderr=True), transient=True) as progress:
            task = progress.add_task("sweep", total=points)
            yield lambda n: progress.advance(task, n)

    return bar()


def write_samples(study: Study, configs: list[KartConfig], path: Path, fmt: str) -> None:
    """Every sample of a Monte Carlo study (``--samples-out``) to ``path`` as ``csv`` or
    ``parquet``, written whole or not at all
    (:func:`kartcli.analysis.montecarlo.sample_frames`)."""
    from kartcli.analysis import montecarlo

    expressions = montecarlo.sample_expressions(study, configs, fmt)
    frames = montecarlo.sample_frames(study, configs)
    with open_output(path) as stream:
        if fmt == "parquet":
            sink_parquet(frames, montecarlo.sample_schema(study), expressions, stream)
        else:
            write_csv((frame.select(expressions) for frame in frames), stream, stream.regular)


def write_frame(frame: Any, path: Path, fmt: str, option: str) -> None:
    """A polars frame small enough to hold (``replay --samples-out``: a row per sample) to
    ``path`` as ``csv``, ``json`` or ``parquet``, written whole or not at all."""
    buffer = io.BytesIO()
    if fmt == "parquet":
        frame.write_parquet(buffer)
    elif fmt == "json":
        buffer.write(frame.write_json().encode())
    else:
        frame.write_csv(buffer)
    with open_output(path, option) as stream:
        stream.write(buffer.getvalue())
