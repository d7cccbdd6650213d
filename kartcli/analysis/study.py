"""What a Monte Carlo study may ask for: its default figures, its events, its limits, its
columns.

Apart from :mod:`kartcli.analysis.montecarlo`, which imports numpy, so that the command
line's help can name the defaults without loading it.
"""

from __future__ import annotations

#: The columns of a study's rows: a row per config, model and figure.
MONTECARLO_COLUMNS = (
    "config",
    "model",
    "figure",
    "mean",
    "std",
    "p05",
    "p50",
    "p95",
    "undefined_fraction",
)
#: The figures of a study unless others are asked for; ``oversteer`` and ``unstable``
#: are events, the others figures of the sweep registry.
DEFAULT_FIGURES = (
    "understeer_gradient",
    "understeer_gradient_ordinary",
    "neutral_steer_speed",
    "critical_speed",
    "damping_ratio",
    "oversteer",
    "unstable",
)
#: The named events and what they are.
EVENTS = {
    "oversteer": "K < 0 at the speed (constant speed)",
    "unstable": "critical speed at or below the speed",
}
#: Samples of one study, per config: 10^8 take minutes.
MAX_SAMPLES = 100_000_000
#: Largest seed: what numpy's SeedSequence takes without complaint, and plenty.
MAX_SEED = 2**128 - 1
