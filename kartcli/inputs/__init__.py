"""What kartcli reads: kart files, units, fastest-lap vehicle files, requirement specs.

Text and files in, SI values and validated :class:`~kartcli.dynamics.Kart` objects out.
Imports :mod:`kartcli.dynamics` and the shared vocabulary (:mod:`kartcli.errors`,
:mod:`kartcli.manoeuvre`, :mod:`kartcli.limits`), never :mod:`kartcli.analysis` or
:mod:`kartcli.cli`.
"""
