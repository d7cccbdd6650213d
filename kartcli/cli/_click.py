"""Click as typer 0.28 bundles it: the one place kartcli reaches into ``typer._click``.

typer 0.28 vendors Click instead of depending on it, and kartcli pins typer
below 0.29 (pyproject.toml says why), so these have no public import path:

- ``Context`` and ``HelpFormatter``, the types of the ``format_help`` that
  kartcli.cli.process overrides (typer's own classes take them);
- ``split_arg_string``, which splits a shell's ``COMP_WORDS`` as typer's
  completion does (kartcli.cli.app.completed_words), so that the command a
  TAB completes is the one built.

They are all imported here, so that a typer release that moves them breaks one
module. The shared options no longer need Click: they are typer parameters.
"""

from typer._click import Context, HelpFormatter
from typer._click.shell_completion import split_arg_string

__all__ = ["Context", "HelpFormatter", "split_arg_string"]
