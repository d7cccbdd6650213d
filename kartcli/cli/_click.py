"""Click as typer 0.28 bundles it: the one place kartcli reaches into ``typer._click``.

typer 0.28 vendors Click instead of depending on it, and kartcli pins typer
below 0.29 (pyproject.toml says why), so Click's context, parameter and
completion helpers, which the shared options (kartcli.cli.options) and the
process plumbing (kartcli.cli.process) need, have no public import path. They are
all imported here, so that a typer release that moves them breaks one module.
"""

from typer._click import Context, HelpFormatter, Parameter
from typer._click.core import ParameterSource
from typer._click.globals import get_current_context
from typer._click.shell_completion import split_arg_string
from typer._click.types import STRING

__all__ = [
    "STRING",
    "Context",
    "HelpFormatter",
    "Parameter",
    "ParameterSource",
    "get_current_context",
    "split_arg_string",
]
