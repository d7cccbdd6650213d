"""The keys of a kart file, declared once: dimension, meaning, whether required, plausible range.

Config validation (:mod:`kartcli.inputs.karts`), ``--set`` and its completion, ``show``
and the docs' key table are derived from :data:`KEYS`.
"""

from __future__ import annotations

from typing import NamedTuple

from kartcli.dynamics.parameters import Differential


class KeySpec(NamedTuple):
    """One kart-file key: its dimension (None for text), meaning, and whether required.

    ``plausible`` is the SI range of any vehicle kartcli models, from a child's
    kart to a truck with a locked axle; a value outside it is computed but
    warned about, as it is most likely in the wrong unit (``wheelbase: 1045``
    is 1045 m). ``required_for`` names the differentials that need the key
    (and are the only ones that use it).
    """

    dimension: str | None
    meaning: str
    required: bool = True
    used: bool = True
    plausible: tuple[float, float] | None = None
    required_for: tuple[str, ...] = ()


_LENGTH = (0.3, 15.0)
_TRACK = (0.3, 4.0)
_STIFFNESS = (1e3, 1e7)
_TYRE_STIFFNESS = (5e2, 5e6)

KEYS: dict[str, KeySpec] = {
    "name": KeySpec(
        None,
        "what table titles and plot legends call the kart (`config` is the stem)",
        required=False,
    ),
    "description": KeySpec(None, "free text", required=False),
    "mass": KeySpec("mass", "kart + driver", plausible=(20.0, 60_000.0)),
    "yaw_inertia": KeySpec("inertia", "yaw moment of inertia about G", plausible=(1.0, 1e6)),
    "wheelbase": KeySpec("length", "front to rear axle", plausible=_LENGTH),
    "cg_to_front_axle": KeySpec("length", "G behind the front axle (a)", required=False),
    "cg_to_rear_axle": KeySpec("length", "G ahead of the rear axle (b)", required=False),
    "rear_weight_fraction": KeySpec("fraction", "static weight on the rear axle", required=False),
    "rear_track": KeySpec("length", "rear track (t2)", plausible=_TRACK),
    "front_cornering_stiffness": KeySpec(
        "cornering stiffness", "whole front axle (C1)", required=False, plausible=_STIFFNESS
    ),
    "front_tyre_cornering_stiffness": KeySpec(
        "cornering stiffness", "one front tyre (C1 / 2)", required=False, plausible=_TYRE_STIFFNESS
    ),
    "rear_cornering_stiffness": KeySpec(
        "cornering stiffness", "whole rear axle (C2)", required=False, plausible=_STIFFNESS
    ),
    "rear_tyre_cornering_stiffness": KeySpec(
        "cornering stiffness", "one rear tyre (C2 / 2)", required=False, plausible=_TYRE_STIFFNESS
    ),
    "rear_slip_stiffness": KeySpec(
        "slip stiffness",
        "whole rear axle, per unit slip (Cx2)",
        required=False,
        plausible=_STIFFNESS,
    ),
    "rear_tyre_slip_stiffness": KeySpec(
        "slip stiffness",
        "one rear tyre, per unit slip (Cx2 / 2)",
        required=False,
        plausible=_TYRE_STIFFNESS,
    ),
    "front_tyre": KeySpec(
        None,
        "front tyre's Magic Formula coefficients pKy1, pKy2, pKy4, nominal_load, lambda_Fz0: "
        "gives C1",
        required=False,
    ),
    "rear_tyre": KeySpec(
        None,
        "rear tyre's pKy1, pKy2, pKy4 (gives C2) and/or pKx1, pKx2, pKx3 (gives Cx2), "
        "nominal_load, lambda_Fz0",
        required=False,
    ),
    "front_track": KeySpec("length", "front track", required=False, used=False, plausible=_TRACK),
    "cg_height": KeySpec(
        "length", "height of G", required=False, used=False, plausible=(0.05, 3.0)
    ),
    "rolling_radius": KeySpec(
        "length",
        "rear tyre rolling radius (R0)",
        required=False,
        plausible=(0.05, 1.5),
        required_for=("viscous", "clutch"),
    ),
    "differential": KeySpec(
        None,
        "locked (default), open, viscous or clutch: what joins the rear wheels",
        required=False,
    ),
    "differential_viscous_coefficient": KeySpec(
        "viscous coefficient",
        "torque per wheel-speed difference of a viscous coupling (c)",
        required=False,
        plausible=(0.1, 1e5),
        required_for=("viscous",),
    ),
    "differential_preload": KeySpec(
        "torque",
        "torque difference a clutch differential carries without slipping (Tp)",
        required=False,
        plausible=(1.0, 2e4),
        required_for=("clutch",),
    ),
    "steering_ratio": KeySpec(
        "ratio",
        "steering-wheel angle per front road-wheel angle",
        required=False,
        plausible=(0.5, 40.0),
    ),
}

#: The spellings of the ``differential`` key.
DIFFERENTIALS = tuple(d.value for d in Differential)

#: Keys that take a number, i.e. that `--set` and `sweep --vary` can give a value.
NUMERIC_KEYS = tuple(key for key, spec in KEYS.items() if spec.dimension is not None)
