"""One module per command: its options and help (the function ``command``) and its rows.

Registered by name in :data:`kartcli.cli.app.COMMANDS`. A command module imports
only typer and light kartcli modules at the top (kartcli --help imports them
all); the numeric work imports numpy where it runs.
"""
