"""Rows written as CSV, JSON and Parquet, streamed a chunk at a time.

The analyses hand over polars frames (a sweep's chunks, a Monte Carlo study's samples)
and the polars expressions that turn them into output rows
(:func:`kartcli.analysis.sweep.finish`); this module writes them to where ``-o``
points, complete or not at all (:mod:`kartcli.cli.destination`).
"""

from __future__ import annotations

import contextlib
import io
import sys
import threading
import time
from collections.abc import Callable, Generator, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from kartcli.analysis import sweep
from kartcli.cli.destination import Stream, open_output, system_error
from kartcli.interrupts import stops_deferred

if TYPE_CHECKING:
    from kartcli.analysis.montecarlo import Study
    from kartcli.inputs.karts import KartConfig

#: A sweep with at least this many points shows a progress bar on a terminal's stderr.
PROGRESS_POINTS = 1_000_000


def write_sweep(
    plan: sweep.Plan,
    configs: list[KartConfig],
    fmt: str,
    output: Path | None,
    columns: Sequence[str] | None = None,
) -> list[str]:
    """Evaluate the plan on every config and stream the rows as csv, json or parquet.

    ``columns`` are those written (default: all of ``plan.columns``, in order).
    Returns warnings for results beyond the small-angle range of the model.
    """
    for config in configs:
        sweep.validate(plan, config)
    plan = sweep.fit(plan, configs)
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
    stream.write(b"[")
    separator = b"\n"
    for frame in rows:
        buffer = io.BytesIO()
        frame.write_ndjson(buffer)
        lines = buffer.getvalue().rstrip(b"\n")
        if lines:
            stream.write(separator)
            stream.write(lines.replace(b"\n", b",\n"))
            separator = b",\n"
    stream.write(b"]\n" if separator == b"\n" else b"\n]\n")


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
