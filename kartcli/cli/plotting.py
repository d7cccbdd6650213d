"""Plots with matplotlib, an optional extra (``kartcli[plot]``): what every plot shares.

Rendered headless (Agg), laid out by matplotlib's constrained layout (so a
legend placed outside the axes never covers their labels); a plot is
written whole or not at all, with no creation date in it, so that the same
command makes the same file. ``--size WxH`` sets the figure in inches and
``--dpi`` the pixels per inch of a PNG.

Every plot goes one way: the command's :func:`kartcli.cli.options.destination`
checks the plot options before any work (:func:`settings`); the command draws
its own figure (kartcli/cli/commands/), starting from :func:`figure`, as the
:attr:`~kartcli.analysis.result.Result.drawing` of its result; and
:func:`kartcli.cli.writers.emit` draws it and writes it (:func:`save`).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any

from kartcli.cli.destination import is_stdout, open_output
from kartcli.errors import InputError, NotComputableError

FORMATS = (".png", ".svg", ".pdf")
#: Formats drawn in pixels, which --dpi applies to.
RASTER = ("png",)
#: Pixels per inch of a PNG when --dpi is not given.
DEFAULT_DPI = 100
#: Largest picture, in pixels: 64 Mpx takes 256 MB to draw.
MAX_PIXELS = 64_000_000
#: Sides of a figure, inches.
SIDES = (1.0, 50.0)

_SIZE = re.compile(
    r"\s*(?P<w>\d+(?:\.\d*)?|\.\d+)\s*[x×]\s*(?P<h>\d+(?:\.\d*)?|\.\d+)\s*(?P<unit>in|cm|mm)?\s*",
    re.IGNORECASE,
)
_PER_INCH = {"in": 1.0, "cm": 2.54, "mm": 25.4}


def check_plot_path(path: Path) -> str:
    """The plot format from the file suffix, refusing anything else before work starts."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(
            f"-o {path}: a plot is written as {', '.join(FORMATS)}; for the points use "
            "--format csv or json"
        )
    return suffix[1:]


def plot_size(text: str | None) -> tuple[float, float] | None:
    """``--size``: ``8x5`` (inches), ``20x12cm`` or ``200x120mm`` as (width, height) in inches."""
    if text is None:
        return None
    match = _SIZE.fullmatch(text)
    if match is None:
        raise InputError(f"--size {text!r}: expected WxH in inches, e.g. 8x5, or 20x12cm")
    per_inch = _PER_INCH[(match["unit"] or "in").lower()]
    size = (float(match["w"]) / per_inch, float(match["h"]) / per_inch)
    low, high = SIDES
    if not all(low <= side <= high for side in size):
        raise InputError(f"--size {text!r}: each side must be {low:g} to {high:g} inches")
    return size


def check(fmt: str, output: Path | None, dpi: int | None, size: tuple[float, float]) -> list[str]:
    """Refuse, before any work, a plot that cannot be written as asked; the warnings to give.

    A plot needs ``-o`` (``-o -`` is stdout, but not a terminal); ``--dpi``
    applies to raster output only, and a picture of ``size`` inches has at
    most :data:`MAX_PIXELS`.
    """
    if output is None:
        raise InputError(f"--format {fmt}: a plot needs -o FILE (or -o - for stdout)")
    _require_matplotlib()
    if is_stdout(output) and sys.stdout is not None and sys.stdout.isatty():
        raise InputError(f"-o -: a {fmt} plot is not written to a terminal; redirect stdout")
    if fmt not in RASTER:
        return [f"--dpi applies to .png output; a .{fmt} is drawn without one"] if dpi else []
    per_inch = dpi or DEFAULT_DPI
    width, height = round(size[0] * per_inch), round(size[1] * per_inch)
    if width * height > MAX_PIXELS:
        raise InputError(
            f"--dpi {per_inch}: a {size[0]:g} x {size[1]:g} inch plot would be {width} x "
            f"{height} pixels; at most {MAX_PIXELS // 1_000_000} million"
        )
    return []


def settings(
    fmt: str,
    output: Path | None,
    dpi: int | None,
    size: str | None,
    default: tuple[float, float],
) -> tuple[tuple[float, float], list[str]]:
    """``--dpi`` and ``--size`` checked for output in ``fmt`` before any work: the plot's
    size in inches (``default`` when not given) and the warnings of :func:`check`.

    ``fmt`` is what the command writes: a plot format, or a data format (``table``,
    ``csv``, ``json``), which takes neither option.
    """
    inches = plot_size(size)
    if f".{fmt}" not in FORMATS:
        if dpi is not None or size is not None:
            raise InputError(f"--dpi and --size apply to a plot, not to --format {fmt}")
        return default, []
    return inches or default, check(fmt, output, dpi, inches or default)


def _require_matplotlib() -> Any:
    """The matplotlib package, or a clear error when the optional extra is not installed."""
    try:
        import matplotlib
    except ImportError:
        raise NotComputableError(
            "plotting needs matplotlib, which is not installed: pip install 'kartcli[plot]'"
        ) from None
    return matplotlib


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend, or a clear error when matplotlib is missing."""
    _require_matplotlib().use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure(size: tuple[float, float] | None, default: tuple[float, float], **subplots: Any) -> Any:
    """``plt.subplots`` of ``size`` inches (``default`` when None), in constrained layout."""
    plt = pyplot()
    return plt.subplots(figsize=size or default, layout="constrained", **subplots)


def config_names(configs: Any) -> dict[str, str]:
    """What a plot calls each config: the file's ``name``, else its label (the file stem)."""
    return {c.label: c.text.get("name", "").strip() or c.label for c in configs}


#: Font sizes a legend below the axes tries, points, before its texts wrap.
LEGEND_FONTS = (8.0, 7.0, 6.0)


def fitted_legend(figure: Any, entries: list[tuple[Any, str]]) -> Any:
    """A legend of ``(handle, text)`` below the axes of ``figure``, never wider than it.

    The most columns (of at most four) whose legend fits the figure's width,
    at the largest font of :data:`LEGEND_FONTS` where one column does; at the
    smallest the texts wrap at spaces until one column fits. Measured, drawn
    in the figure's own renderer, so a small ``--size`` cuts nothing off.
    """
    import textwrap

    renderer = figure.canvas.get_renderer()
    room = figure.bbox.width * 0.98
    handles = [handle for handle, _ in entries]
    texts = [text for _, text in entries]
    legend = None
    for size in LEGEND_FONTS:
        for columns in range(min(4, len(entries)), 0, -1):
            if legend is not None:
                legend.remove()
            legend = figure.legend(
                handles,
                texts,
                loc="outside lower center",
                ncol=columns,
                fontsize=size,
                frameon=False,
            )
            if legend.get_window_extent(renderer).width <= room:
                return legend
    longest = max(len(text) for text in texts)
    for width in range(longest - 1, 8, -1):
        assert legend is not None
        legend.remove()
        wrapped = [textwrap.fill(text, width) for text in texts]
        legend = figure.legend(
            handles,
            wrapped,
            loc="outside lower center",
            ncol=1,
            fontsize=LEGEND_FONTS[-1],
            frameon=False,
        )
        if legend.get_window_extent(renderer).width <= room:
            break
    return legend


def save(figure: Any, path: Path, fmt: str, *, dpi: int | None = None) -> None:
    """Write the plot whole or not at all, at ``dpi`` pixels per inch for a PNG.

    A figure of :func:`figure` is laid out by matplotlib and written at its
    size; any other is cropped to what it draws (``bbox_inches="tight"``).
    """
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    plt = pyplot()
    laid_out = isinstance(figure.get_layout_engine(), ConstrainedLayoutEngine)
    try:
        with open_output(path) as stream:
            figure.savefig(
                stream,
                format=fmt,
                dpi=dpi or DEFAULT_DPI,
                metadata=_metadata(fmt),
                bbox_inches=None if laid_out else "tight",
            )
    finally:
        plt.close(figure)


def _metadata(fmt: str) -> dict[str, Any]:
    # No creation date, so that the same command makes the same file.
    return {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
