"""The keys of a kart file, declared once: :data:`KEYS`.

Each key's :class:`KeySpec` says what it is in the model (its symbol, the field or
property of :class:`kartcli.dynamics.Kart` that holds its SI value), its dimension and so
its accepted units, its meaning (messages and the docs' key table), whether it is
required, its plausible range, and how an output column shows it (header, table unit).
Everything else that needs to know the keys is derived from here: config validation
(:mod:`kartcli.inputs.karts`), the ways of giving a tyre stiffness
(:mod:`kartcli.inputs.tyre_keys`), the kart-key output columns
(:mod:`kartcli.inputs.columns`), ``show``, ``--set`` and its completion, the names of
the sensitivity coordinates and of ``target``'s symbols, and the docs' key table.
``tests/test_keys.py`` pins that no other module lists keys.

The model (:mod:`kartcli.dynamics`) is below this layer and speaks only its symbols
(``m``, ``J``, ``a``, ``b``, ``l``, ``t2``, ``C1``, ``C2``, ``Cx2``, ``R0``, ``c``,
``Tp``): its rules and errors name the symbol, and :mod:`kartcli.inputs.karts` translates
them to the key the user wrote (:data:`KEY_OF_SYMBOL`). The map goes that way because
the key table is the one place that knows both, and the model must not know kart files.

This module imports neither numpy nor the model: the output columns are derived from
it, and every command's module (so ``kartcli --help``) imports those. Its references to
the model, each key's symbol, the differentials a key is required for and the
ordinary counterpart's values, are therefore names, and ``tests/test_keys.py`` pins
that they are the model's.
"""

from __future__ import annotations

from typing import NamedTuple

from kartcli.inputs.units import DIMENSIONS


class KeySpec(NamedTuple):
    """One kart-file key.

    Attributes
    ----------
    dimension : str or None
        Of :data:`kartcli.inputs.units.DIMENSIONS` (its units are the accepted ones);
        None for text and for a tyre block.
    meaning : str
        What it is, for messages and the docs' key table.
    required : bool
        Whether every kart file must give it.
    used : bool
        Whether a model uses it, the linear or the nonlinear one.
    linear : bool
        Whether the linear model (the paper's) uses it; ``front_track``, ``cg_height``,
        ``rear_roll_share``, ``drag_area`` and ``air_density`` are the nonlinear model's
        alone (docs/model.md, "Nonlinear steady state").
    plausible : tuple of float or None
        The SI range of any vehicle kartcli models, from a child's kart to a truck
        with a locked axle; a value outside it is computed but warned about, as it is
        most likely in the wrong unit (``wheelbase: 1045`` is 1045 m). Every numeric
        key has one.
    symbol : str or None
        The field or property of :class:`kartcli.dynamics.Kart` that holds the key's
        SI value (``m`` for ``mass``; ``l`` and ``rear_weight_fraction`` are
        properties); None for a key the model has no symbol for.
    places_g : bool
        One of the (alternative) ways of placing G along the wheelbase.
    half_of : str or None
        For a one-tyre stiffness, the axle key it is half of.
    tyre_block : str or None
        For an axle stiffness, the tyre block (``front_tyre``) that can give it.
    ordinary : object
        The value that makes a kart its ordinary counterpart (docs/model.md, "The
        ordinary vehicle"); None for a key the counterpart keeps.
    table_unit : str or None
        The unit tables show it in; None for the SI unit.
    header : str
        A table's short name for its column (the key with spaces when empty).
    rank : int
        Its column's rank (:class:`kartcli.inputs.columns.Column`).
    required_for : tuple of str
        The differentials that need the key (and are the only ones that use it): those
        whose own symbols (:data:`kartcli.dynamics.parameters.NEEDED`) hold its symbol.
    nonlinear : str or None
        The field of :class:`kartcli.dynamics.nonlinear.NonlinearKart` it gives, for a key
        of the nonlinear model alone (the fields it shares with the linear model's kart,
        ``m``, ``J``, ``a``, ``b``, ``t2``, are taken from that).
    default : float or None
        The nonlinear model's value of a ``nonlinear`` key the kart does not give; None
        for one it needs.
    """

    dimension: str | None
    meaning: str
    required: bool = True
    used: bool = True
    plausible: tuple[float, float] | None = None
    symbol: str | None = None
    places_g: bool = False
    half_of: str | None = None
    tyre_block: str | None = None
    ordinary: object = None
    table_unit: str | None = None
    header: str = ""
    rank: int = 2
    required_for: tuple[str, ...] = ()
    linear: bool = True
    nonlinear: str | None = None
    default: float | None = None

    @property
    def si_unit(self) -> str:
        """The SI unit of its values (CSV, JSON, Parquet): ``""`` for text and pure numbers."""
        return DIMENSIONS[self.dimension].si_unit if self.dimension is not None else ""

    @property
    def scale(self) -> float:
        """Table value per SI value: 1000 for a length shown in mm."""
        if self.dimension is None or self.table_unit is None:
            return 1.0
        return 1 / DIMENSIONS[self.dimension].units[self.table_unit]

    @property
    def is_column(self) -> bool:
        """Whether it is an output column (sweep axes, ``compare``): every key with a
        value or a model symbol, i.e. all but the free text and the tyre blocks."""
        return self.dimension is not None or self.symbol is not None


# Plausible ranges, SI. Lengths: a child's kart to a long truck. A position of G is
# of the same order, but may be close to an axle (a rear-engined vehicle); 5 cm is
# already less than any kart's. The rear weight fraction: no vehicle carries less
# than 10 % or more than 90 % of its weight on the rear axle; outside is a percentage
# written as a fraction (0.58 % for 58 %).
_LENGTH = (0.3, 15.0)
_G_POSITION = (0.05, 15.0)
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
    "mass": KeySpec("mass", "kart + driver", plausible=(20.0, 60_000.0), symbol="m"),
    "yaw_inertia": KeySpec(
        "inertia", "yaw moment of inertia about G", plausible=(1.0, 1e6), symbol="J", header="J"
    ),
    "wheelbase": KeySpec(
        "length",
        "front to rear axle",
        plausible=_LENGTH,
        symbol="l",
        table_unit="mm",
        header="l",
    ),
    "cg_to_front_axle": KeySpec(
        "length",
        "G behind the front axle (a)",
        required=False,
        plausible=_G_POSITION,
        symbol="a",
        places_g=True,
        table_unit="mm",
        header="a",
    ),
    "cg_to_rear_axle": KeySpec(
        "length",
        "G ahead of the rear axle (b)",
        required=False,
        plausible=_G_POSITION,
        symbol="b",
        places_g=True,
        table_unit="mm",
        header="b",
    ),
    "rear_weight_fraction": KeySpec(
        "fraction",
        "static weight on the rear axle",
        required=False,
        plausible=(0.1, 0.9),
        symbol="rear_weight_fraction",
        places_g=True,
        table_unit="%",
        header="rear weight",
    ),
    "rear_track": KeySpec(
        "length", "rear track (t2)", plausible=_TRACK, symbol="t2", table_unit="mm", header="t2"
    ),
    "front_cornering_stiffness": KeySpec(
        "cornering stiffness",
        "whole front axle (C1)",
        required=False,
        plausible=_STIFFNESS,
        symbol="C1",
        tyre_block="front_tyre",
        table_unit="N/deg",
        header="C1",
    ),
    "front_tyre_cornering_stiffness": KeySpec(
        "cornering stiffness",
        "one front tyre (C1 / 2)",
        required=False,
        plausible=_TYRE_STIFFNESS,
        half_of="front_cornering_stiffness",
        table_unit="N/deg",
        header="front tyre C",
    ),
    "rear_cornering_stiffness": KeySpec(
        "cornering stiffness",
        "whole rear axle (C2)",
        required=False,
        plausible=_STIFFNESS,
        symbol="C2",
        tyre_block="rear_tyre",
        table_unit="N/deg",
        header="C2",
    ),
    "rear_tyre_cornering_stiffness": KeySpec(
        "cornering stiffness",
        "one rear tyre (C2 / 2)",
        required=False,
        plausible=_TYRE_STIFFNESS,
        half_of="rear_cornering_stiffness",
        table_unit="N/deg",
        header="rear tyre C",
    ),
    "rear_slip_stiffness": KeySpec(
        "slip stiffness",
        "whole rear axle, per unit slip (Cx2)",
        required=False,
        plausible=_STIFFNESS,
        symbol="Cx2",
        tyre_block="rear_tyre",
        ordinary=0.0,
        header="Cx2",
    ),
    "rear_tyre_slip_stiffness": KeySpec(
        "slip stiffness",
        "one rear tyre, per unit slip (Cx2 / 2)",
        required=False,
        plausible=_TYRE_STIFFNESS,
        half_of="rear_slip_stiffness",
        header="rear tyre Cx",
    ),
    "front_tyre": KeySpec(
        None,
        "front tyre's Magic Formula coefficients pKy1, pKy2, pKy4, nominal_load, lambda_Fz0: "
        "gives C1; with pCy1, pDy1, pEy1 (and lambda_muy) the nonlinear model's front tyre",
        required=False,
    ),
    "rear_tyre": KeySpec(
        None,
        "rear tyre's pKy1, pKy2, pKy4 (gives C2) and/or pKx1, pKx2, pKx3 (gives Cx2), "
        "nominal_load, lambda_Fz0; with pCy1, pDy1, pEy1, pCx1, pDx1, pEx1, rBx1, rCx1, "
        "rBy1, rCy1 (and lambda_muy) the nonlinear model's rear tyre",
        required=False,
    ),
    "front_track": KeySpec(
        "length",
        "front track (t1)",
        required=False,
        plausible=_TRACK,
        table_unit="mm",
        header="front track",
        linear=False,
        nonlinear="t1",
    ),
    "cg_height": KeySpec(
        "length",
        "height of G (h)",
        required=False,
        plausible=(0.05, 3.0),
        table_unit="mm",
        header="G height",
        linear=False,
        nonlinear="h",
    ),
    # Plausible: a rigid frame on equal tyres gives t2²/(t1² + t2²), about 0.56, a kart
    # with its frame's flex about 0.75; a share outside 5 % to 95 % is most likely a
    # percentage written as a fraction.
    "rear_roll_share": KeySpec(
        "fraction",
        "share λ of the roll moment the rear axle takes (0 to 1)",
        required=False,
        plausible=(0.05, 0.95),
        table_unit="%",
        header="rear roll share",
        linear=False,
        nonlinear="roll_share",
    ),
    "drag_area": KeySpec(
        "area",
        "drag coefficient times frontal area (CdA); 0 by default",
        required=False,
        plausible=(0.05, 15.0),
        header="CdA",
        linear=False,
        nonlinear="drag_area",
        default=0.0,
    ),
    "air_density": KeySpec(
        "density",
        "density of the air (ρ); 1.2 kg/m³ by default",
        required=False,
        plausible=(0.5, 1.5),
        header="air density",
        linear=False,
        nonlinear="air_density",
        default=1.2,
    ),
    "rolling_radius": KeySpec(
        "length",
        "rear tyre rolling radius (R0)",
        required=False,
        plausible=(0.05, 1.5),
        symbol="R0",
        table_unit="mm",
        header="rolling radius",
        required_for=("viscous", "clutch"),
    ),
    # the last four columns rank 1: narrow tables drop them with the figures
    "differential": KeySpec(
        None,
        "locked (default), open, viscous or clutch: what joins the rear wheels",
        required=False,
        symbol="differential",
        ordinary="open",
        rank=1,
    ),
    "differential_viscous_coefficient": KeySpec(
        "viscous coefficient",
        "torque per wheel-speed difference of a viscous coupling (c)",
        required=False,
        plausible=(0.1, 1e5),
        symbol="c",
        rank=1,
        required_for=("viscous",),
    ),
    "differential_preload": KeySpec(
        "torque",
        "torque difference a clutch differential carries without slipping (Tp)",
        required=False,
        plausible=(1.0, 2e4),
        symbol="Tp",
        rank=1,
        required_for=("clutch",),
    ),
    "steering_ratio": KeySpec(
        "ratio",
        "steering-wheel angle per front road-wheel angle",
        required=False,
        plausible=(0.5, 40.0),
        symbol="steering_ratio",
        rank=1,
    ),
}

#: Keys that take a number, i.e. that `--set` and `sweep --vary` can give a value.
NUMERIC_KEYS = tuple(key for key, spec in KEYS.items() if spec.dimension is not None)
#: Where a message that cuts a list of keys sends the reader for all of them.
KEY_LIST = "the keys of docs/kart-file.md"

#: The key of each model symbol, so that the model's errors speak the user's language.
KEY_OF_SYMBOL = {spec.symbol: key for key, spec in KEYS.items() if spec.symbol is not None}

#: The ways of placing G along the wheelbase; a kart is given exactly one.
CG_PLACEMENTS = tuple(key for key, spec in KEYS.items() if spec.places_g)

#: The keys that make a kart its ordinary counterpart, no slip stiffness on a locked
#: axle and an open differential (docs/model.md, "The ordinary vehicle").
ORDINARY = {key: spec.ordinary for key, spec in KEYS.items() if spec.ordinary is not None}

#: The keys of the nonlinear model alone, by the field of its kart each gives.
NONLINEAR_KEYS = {spec.nonlinear: key for key, spec in KEYS.items() if spec.nonlinear is not None}

#: The key of the wheelbase, which G's placement is along.
WHEELBASE = KEY_OF_SYMBOL["l"]
