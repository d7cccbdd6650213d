"""``python -m kartcli``: the command line, as the ``kartcli`` script runs it."""

from kartcli.cli.app import main

main()
