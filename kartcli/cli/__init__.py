"""The ``kartcli`` command line: the typer app, its commands, shared options, rendering.

The top layer: it parses arguments, loads configs through :mod:`kartcli.inputs`, calls
:mod:`kartcli.analysis` and :mod:`kartcli.dynamics`, and renders what comes back
(:mod:`kartcli.cli.render`, :mod:`kartcli.cli.plotting`) to where it was asked to go
(:mod:`kartcli.cli.destination`). Nothing below it imports it.
"""
