"""One module per command: its options and help (the function ``command``) and its rows.

Registered by name in :data:`kartcli.cli.app.COMMANDS`. A command module imports
only typer and light kartcli modules at the top (kartcli --help imports them
all); the numeric work imports numpy where it runs.

Adding a command
----------------

A command is one module here, ``NAME.py`` (``import_.py`` for a Python keyword),
whose function ``command`` is the command, and one line, its name, in
``COMMANDS`` of kartcli/cli/app.py. Its function:

1. declares its parameters with the shared types of :mod:`kartcli.cli.options`:
   ``Configs``/``Config`` and ``Sets`` for karts, ``FormatOption`` (``None`` when
   not given, so that the ``-o`` suffix can decide) and ``Output`` for ``-o``,
   and last ``columns: Columns = None`` and ``strict: Strict = False``
   (``Dpi`` and ``Size`` too if it plots). The shared options are values of
   the function like its own; nothing is kept in the click context;
2. resolves its output once, first, before any work:
   ``out = destination("NAME", fmt, output, columns, strict)``, which applies
   every ``-o`` rule (the suffix names the format, a contradicting
   ``--format`` is refused, ``-o -``, links, FIFOs, devices, directories, Parquet
   not to stdout, unknown ``--columns``) and, for a command that plots
   (``plots=Plots.instead`` or ``Plots.beside``, or plot formats among its
   ``formats``), checks ``--dpi`` and ``--size``. ``out`` is a frozen
   :class:`~kartcli.cli.options.Destination`: format, path (None: stdout),
   columns, strict, and the :class:`~kartcli.cli.options.Plot` if any;
3. parses its own options with the parsers of :mod:`kartcli.cli.options`
   (``values``, ``value``, ``held``, ``load``, ...), handing each
   ``warn=out.warn``: with ``--strict`` a warning is then the error that stops the
   run before anything is written, without it a line on stderr;
4. computes a :class:`~kartcli.analysis.result.Result` (rows of SI values under
   columns declared in :mod:`kartcli.inputs.columns`), setting its ``drawing``
   (a function that returns a matplotlib figure, started from
   :func:`kartcli.cli.plotting.figure`) when ``out.plot`` is set, and
5. hands it to :func:`kartcli.cli.writers.emit` (``emit(result, out,
   configs=karts)``), which writes the table, CSV, JSON or plot, complete or not
   at all, then the warnings. Rows too many to hold are streamed by the same
   module (:func:`kartcli.cli.writers.emit_sweep`).

It never renders a format or prints a warning itself, and writes rows and plots only
through ``emit`` (import's kart file and check's JUnit report, which are not rows,
go through :func:`kartcli.cli.destination.write_text`).
The writer is imported in the function's body, as the numeric work is:
``kartcli --help`` imports every command module and needs no writer.

Files a new command touches: 2 in the package (its module and the line in
kartcli/cli/app.py), its test file tests/test_cli_NAME.py, its docs page, its
README row and the generated CLI reference: 6 in all, plus one entry in
kartcli/inputs/columns.py for each output column no command has yet and its example
in tests/test_tables.py (CONTRIBUTING.md, "Adding a command").
"""
