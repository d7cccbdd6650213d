"""Results as tables for people, in engineering units (rich); CSV and JSON are
:mod:`kartcli.cli.writers`'.

Missing quantities are ``—`` in tables.

A table's header is the column's short name with its unit on a second line.
Into a pipe or a file a table keeps every column at its natural width; on a
terminal of ``width`` columns the long headers wrap at their spaces and, when
the numbers alone are still too wide, the columns a reader needs least go
(see :attr:`kartcli.inputs.columns.Column.rank`), named in a note.
"""

from __future__ import annotations

import contextlib
import contextvars
import io
from collections.abc import Iterator, Mapping, Sequence
from typing import cast

from kartcli.analysis.result import Result, Value
from kartcli.inputs.columns import COLUMNS, KEY, Column

#: Width of the terminal a table is being rendered for; None for natural width.
WIDTH: contextvars.ContextVar[int | None] = contextvars.ContextVar("width", default=None)
#: Columns a table shows as natural width (a pipe, a file).
NATURAL_WIDTH = 10_000


#: Numeric columns without a unit, right-aligned like every other number.
RATIOS = ("damping_ratio", "yaw_rate_peak_ratio", "lateral_acceleration_peak_ratio")


def column(name: str) -> Column:
    """The declared column, or a plain text column for a name declared nowhere."""
    return COLUMNS.get(name) or Column("", "", 1.0, "")


def header(name: str) -> str:
    """Table header: the short name, and the engineering unit on a second line."""
    declared = column(name)
    short = declared.header or name.replace("_", " ")
    return f"{short}\n{declared.table_unit}" if declared.table_unit else short


def number(value: float, digits: int) -> str:
    """``digits`` significant digits; whole numbers up to 10⁹ without an exponent."""
    if value == 0:
        return "0"
    shown = f"{value:.{digits}g}"
    if "e+" in shown and abs(value) < 1e9:
        return f"{value:.0f}"
    return shown


def table_cell(name: str, value: Value) -> str:
    """One value as a table shows it: in the column's table unit, to its digits; ``—``
    where it does not exist, yes/no for a boolean."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    declared = column(name)
    return number(value * declared.scale, declared.digits)


def numeric(name: str) -> bool:
    """Whether the column holds a quantity (a float in SI), right-aligned in tables."""
    declared = column(name)
    return bool(declared.si_unit or declared.table_unit) or name in FLOAT_COLUMNS


#: Columns of floats without a unit.
FLOAT_COLUMNS = (*RATIOS, "value", "delta", "derivative", "elasticity")


def _narrowest(text: str) -> int:
    """The width a cell can wrap down to: its longest word (a number is one word)."""
    from rich.cells import cell_len

    return max((cell_len(word) for word in text.split()), default=0)


def fit(
    headers: Sequence[str], cells: Sequence[Sequence[str]], ranks: Sequence[int], width: int
) -> list[int] | None:
    """The width of each column of a table ``width`` characters wide, 0 for a column left
    out; None when the table fits at its natural width.

    A column can be as narrow as its longest word (of a cell or a header line),
    so that nothing is cut and numbers never wrap. Columns go, least needed
    first (the lowest rank, then the rightmost; never a rank of
    :data:`kartcli.inputs.columns.KEY`), until the rest fit at their narrowest; the
    room left widens first the columns that need least to stop wrapping, then
    the others. A table takes three characters a column, and one.
    """
    from rich.cells import cell_len

    widths = []
    for i, text in enumerate(headers):
        lines = [*text.splitlines(), *(row[i] for row in cells)]
        cell_lines = [line for cell in lines for line in cell.splitlines()]
        narrow = max((_narrowest(line) for line in cell_lines), default=0)
        natural = max((cell_len(line) for line in cell_lines), default=0)
        widths.append((narrow, natural))
    if 1 + sum(natural + 3 for _, natural in widths) <= width:
        return None
    kept = list(range(len(widths)))
    for i in sorted(kept, key=lambda i: (ranks[i], -i)):
        fits = 1 + sum(widths[k][0] + 3 for k in kept) <= width
        if fits or ranks[i] >= KEY or len(kept) == 1:
            break
        kept.remove(i)
    sizes = [widths[i][0] if i in kept else 0 for i in range(len(widths))]
    # negative when even the columns that identify a row do not fit: nothing to share
    room = max(0, width - 1 - sum(sizes[k] + 3 for k in kept))
    by_need = sorted(kept, key=lambda i: widths[i][1] - sizes[i])
    for i in by_need:
        need = widths[i][1] - sizes[i]
        if need <= room:
            sizes[i] += need
            room -= need
    for i in by_need:  # what is left shortens the cells that still wrap
        grow = min(room, widths[i][1] - sizes[i])
        sizes[i] += grow
        room -= grow
    return sizes


def fitted_text(
    title: str,
    headers: Sequence[str],
    cells: Sequence[Sequence[object]],
    *,
    names: Sequence[str],
    ranks: Sequence[int],
    right: Sequence[bool],
    notes: Sequence[str] = (),
    colour: bool,
    width: int | None,
) -> str:
    """A table of text cells (str or rich Text) as text, fitted to a terminal of
    ``width`` columns (None: natural width, every column) with a note naming the
    columns left out (``names``, as ``--columns`` takes them)."""
    from rich.table import Table

    plain = [[getattr(cell, "plain", cell) for cell in row] for row in cells]
    sizes = None if width is None else fit(headers, plain, ranks, width)  # type: ignore[arg-type]
    shown = [i for i in range(len(headers)) if sizes is None or sizes[i]]
    left_out = [names[i] for i in range(len(headers)) if i not in shown]
    if left_out:
        notes = [
            f"Left out to fit {width} columns: {', '.join(left_out)} "
            "(--columns or --format csv shows them).",
            *notes,
        ]
    # the title over the table, wrapped to the page rather than to the table's width
    table = Table(header_style="bold")
    for i in shown:
        table.add_column(
            headers[i],
            justify="right" if right[i] else "left",
            width=None if sizes is None else sizes[i],
        )
    for row in cells:
        table.add_row(*(cast("str", row[i]) for i in shown))  # a str or a rich Text
    return as_text(table, *notes, colour=colour, width=width, title=title)


def to_table(
    result: Result,
    *,
    colour: bool,
    width: int | None = None,
    every_column: bool = False,
    ranks: Mapping[str, int] | None = None,
) -> str:
    """A rich table as text, fitted to ``width`` columns when given; colour for a terminal.

    A column with no value in any row is left out unless ``every_column``
    (``--columns`` asked for it). ``ranks`` overrides the declared
    :attr:`~kartcli.inputs.columns.Column.rank` of some columns, for a command whose
    question needs them more than others do (``show``: the SI value and its unit).
    """
    ranks = ranks or {}
    shown = list(result.columns)
    if not every_column:
        # radius in a constant-speed table only takes width from people;
        # machine formats keep every column
        shown = [c for c in shown if any(row[c] is not None for row in result.rows)]
    return fitted_text(
        result.title,
        [header(c) for c in shown],
        [[table_cell(c, row[c]) for c in shown] for row in result.rows],
        names=shown,
        ranks=[ranks.get(c, column(c).rank) for c in shown],
        right=[numeric(c) for c in shown],
        notes=result.notes,
        colour=colour,
        width=width,
    )


def as_text(
    table: object, *notes: str, colour: bool, width: int | None = None, title: str = ""
) -> str:
    """A rich renderable, with a title over it and plain notes under it, as text: at
    natural width, or wrapped to ``width`` (by default the width being rendered for,
    :data:`WIDTH`); colour for a terminal."""
    from rich.console import Console

    width = width or WIDTH.get()
    buffer = io.StringIO()
    console = Console(
        file=buffer,
        force_terminal=colour,
        width=width or NATURAL_WIDTH,
        no_color=not colour,
    )
    if title:
        console.print(title, style="italic", highlight=False, markup=False)
    console.print(table, crop=False)
    for note in notes:
        console.print(note, highlight=False, markup=False)
    return "\n".join(line.rstrip() for line in buffer.getvalue().splitlines()) + "\n"


@contextlib.contextmanager
def _rendering_for(width: int | None) -> Iterator[None]:
    token = WIDTH.set(width)
    try:
        yield
    finally:
        WIDTH.reset(token)


def render(
    result: Result,
    *,
    colour: bool = False,
    width: int | None = None,
    every_column: bool = False,
) -> str:
    """The result as a table: a row per row, or the result's own :attr:`~Result.layout`.

    ``width`` is the terminal's (None: natural width, every column); a column
    with no value in any row is left out unless ``every_column``.
    """
    if result.layout is not None:
        with _rendering_for(width):
            return result.layout(colour)
    check_table_size(len(result.rows))
    return to_table(result, colour=colour, width=width, every_column=every_column)


def check_table_size(rows: int, remedy: str = "use --format csv or json") -> None:
    """Refuse a table of more rows than anyone reads (kartcli.limits.MAX_TABLE_ROWS);
    ``remedy`` says what to do instead. Commands that know the count before the work
    call it first; every row table is checked here on the way out."""
    from kartcli.errors import InputError
    from kartcli.limits import MAX_TABLE_ROWS

    if rows > MAX_TABLE_ROWS:
        raise InputError(
            f"--format table: {rows:,} rows is too many for a table (at most "
            f"{MAX_TABLE_ROWS:,}); {remedy}"
        )
