"""What kartcli computes from karts: figures, sweeps, comparisons, targets, Monte Carlo.

Typed values in and out (karts, arrays, dataclasses, polars frames), over the numeric
model of :mod:`kartcli.dynamics` and the readers of :mod:`kartcli.inputs`. Nothing
here imports typer, click or rich, nor :mod:`kartcli.cli`.
"""
