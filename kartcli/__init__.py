"""kartcli: handling and stability of karts and other locked-axle vehicles.

The numeric core lives in :mod:`kartcli.core`; everything else reads files,
parses arguments and renders results around it.
"""

__version__ = "0.1.0"
