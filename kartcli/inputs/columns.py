"""Every output column, declared once: its SI unit (CSV, JSON, Parquet), its table unit.

A column's table value is its SI value times ``scale``. The column tables of
docs/output.md and of each command's page are generated from :data:`COLUMNS`. The
kart keys' columns are derived from their declaration, :data:`kartcli.inputs.keys.KEYS`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from kartcli.errors import printable
from kartcli.inputs.keys import KEYS
from kartcli.inputs.tyre_keys import COEFFICIENT_SPECS
from kartcli.inputs.units import (
    DEGREE,
    DIMENSIONS,
    KMH,
    SEPARATORS,
    STANDARD_GRAVITY,
    UnitError,
    parse_quantity,
    separated,
    split_quantity,
)


class Column(NamedTuple):
    """An output column: SI unit in machine formats, ``table_unit`` = SI × ``scale``.

    ``header`` is the table's short name for it (the name with spaces when
    empty), over the unit on a second line. ``rank`` is how much a reader
    needs it when a table must lose columns to fit a terminal: 0 goes first,
    1 next, 3 (the columns a row is identified by) never.
    """

    si_unit: str
    table_unit: str
    scale: float = 1.0
    meaning: str = ""
    digits: int = 4  #: significant digits in tables
    header: str = ""
    rank: int = 1


def _text(meaning: str, header: str = "", rank: int = 1) -> Column:
    return Column("", "", 1.0, meaning, header=header, rank=rank)


#: Rank of the columns that identify a row (kartcli.cli.render never drops them).
KEY = 3
#: Rank of the columns a narrow table drops first: derived, or the same in every row.
SECONDARY = 0

COLUMNS: dict[str, Column] = {
    "config": _text(
        "config file stem (`stdin` for `-`); the config as named when two different files "
        "share a stem",
        rank=KEY,
    ),
    "model": _text(
        "kart, or ordinary (the same kart with an open differential: no Mz2); nonlinear for "
        "the nonlinear model's kart",
        rank=KEY,
    ),
    "manoeuvre": _text("constant-speed, constant-radius or constant-steer", rank=SECONDARY),
    "behaviour": _text("understeer, neutral or oversteer (sign of the understeer gradient)"),
    "speed": Column("m/s", "km/h", KMH, "forward speed u", rank=2),
    "radius": Column("m", "m", 1.0, "turn radius R", rank=2),
    "steer_angle": Column(
        "rad", "deg", 1 / DEGREE, "front wheel steer angle δ", header="steer", rank=2
    ),
    "understeer_gradient": Column(
        "rad/(m/s²)", "deg/g", STANDARD_GRAVITY / DEGREE, "K = d(α1 − α2)/d a_y", header="K"
    ),
    "intercept": Column(
        "rad", "deg", 1 / DEGREE, "α1 − α2 at a_y = 0 of the handling line (a curved one's tangent)"
    ),
    "locked_axle_coefficient": Column(
        "m",
        "mm",
        1e3,
        "KR, the locked axle's extra wheelbase, as much as the differential passes on",
        header="KR",
        rank=SECONDARY,
    ),
    "critical_speed": Column(
        "m/s",
        "km/h",
        KMH,
        "speed above which running straight is unstable",
        header="critical speed",
    ),
    "neutral_steer_speed": Column(
        "m/s", "km/h", KMH, "u*: below it the kart understeers", header="neutral steer speed"
    ),
    "characteristic_speed": Column(
        "m/s", "km/h", KMH, "speed of maximum yaw-rate gain", header="characteristic speed"
    ),
    "trace": Column("1/s", "1/s", 1.0, "tr A", header="tr A", rank=SECONDARY),
    "determinant": Column("1/s²", "1/s²", 1.0, "det A", header="det A", rank=SECONDARY),
    "eigenvalue_1_re": Column(
        "1/s", "1/s", 1.0, "λ1 (the larger real part), real part", header="Re λ1"
    ),
    "eigenvalue_1_im": Column(
        "1/s", "1/s", 1.0, "λ1, imaginary part", header="Im λ1", rank=SECONDARY
    ),
    "eigenvalue_2_re": Column("1/s", "1/s", 1.0, "λ2, real part", header="Re λ2", rank=SECONDARY),
    "eigenvalue_2_im": Column(
        "1/s", "1/s", 1.0, "λ2, imaginary part", header="Im λ2", rank=SECONDARY
    ),
    "natural_frequency": Column(
        "rad/s", "Hz", 1 / (2 * math.pi), "ωn = √det A", header="natural frequency"
    ),
    "damping_ratio": Column(
        "", "", 1.0, "ζ = −tr A / (2 ωn); above 1 when overdamped", header="damping ratio"
    ),
    "stable": _text("true when both eigenvalues have negative real parts"),
    "yaw_rate_gain": Column(
        "1/s",
        "1/s",
        1.0,
        "steady r/δ; in frequency-response points |r/δ| at `frequency`",
        header="yaw-rate gain",
    ),
    "lateral_acceleration_gain": Column(
        "m/s²/rad",
        "g/deg",
        DEGREE / STANDARD_GRAVITY,
        "steady a_y/δ; in frequency-response points |a_y/δ| at `frequency`",
        header="a_y gain",
    ),
    "held_value": _text(
        "the manoeuvre's held speed (m/s), radius (m) or steer angle (rad)",
        header="held",
        rank=SECONDARY,
    ),
    "lateral_acceleration": Column(
        "m/s²", "g", 1 / STANDARD_GRAVITY, "a_y = v̇ + u r (u r in a steady turn)", header="a_y"
    ),
    "slip_angle_difference": Column("rad", "deg", 1 / DEGREE, "α1 − α2", header="α1−α2"),
    "ackermann_angle": Column("rad", "deg", 1 / DEGREE, "l / R", header="l/R"),
    # Transient response (step-steer, frequency-response; docs/model.md, "Transient response").
    # A step-steer table keeps the response metrics, which answer its question, before the
    # steady values (a_y's is the one asked for, and r's follows from it): speed and the
    # yaw-rate metrics and a_y's response time fit 80 columns.
    "yaw_rate_steady": Column(
        "rad/s", "deg/s", 1 / DEGREE, "yaw rate r in the steady state", rank=SECONDARY
    ),
    "lateral_acceleration_steady": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "a_y in the steady state",
        header="a_y steady",
        rank=SECONDARY,
    ),
    "sideslip_steady": Column(
        "rad", "deg", 1 / DEGREE, "sideslip β = v/u at G, steady state", rank=SECONDARY
    ),
    "yaw_rate_response_time": Column(
        "s", "s", 1.0, "t50 (steer at 50 %) to r first at 90 % of steady", rank=2
    ),
    "yaw_rate_peak_time": Column(
        "s", "s", 1.0, "t50 to the maximum of r, when it exceeds steady", rank=2
    ),
    "yaw_rate_overshoot": Column(
        "", "%", 100.0, "(maximum r − steady) / steady; 0 if none", rank=2
    ),
    "lateral_acceleration_response_time": Column(
        "s",
        "s",
        1.0,
        "t50 to a_y first at 90 % of steady; < 0 when it gets there first",
        header="a_y response time",
        rank=2,
    ),
    "lateral_acceleration_peak_time": Column(
        "s", "s", 1.0, "t50 to the maximum of a_y, when it exceeds steady", header="a_y peak time"
    ),
    "lateral_acceleration_overshoot": Column(
        "", "%", 100.0, "(maximum a_y − steady) / steady; 0 if none", header="a_y overshoot"
    ),
    "tb_factor": Column("s·rad", "s·deg", 1 / DEGREE, "yaw_rate_peak_time × |sideslip_steady|"),
    "time": Column("s", "s", 1.0, "time from the start of the steer ramp", digits=6, rank=2),
    "lateral_velocity": Column("m/s", "m/s", 1.0, "lateral velocity v of G"),
    "yaw_rate": Column("rad/s", "deg/s", 1 / DEGREE, "yaw rate r"),
    "sideslip": Column("rad", "deg", 1 / DEGREE, "sideslip angle β = v/u at G"),
    "frequency": Column("Hz", "Hz", 1.0, "steer frequency f", rank=2),
    "yaw_rate_phase": Column(
        "rad", "deg", 1 / DEGREE, "phase of r/δ at `frequency`, unwrapped; < 0: r lags"
    ),
    "lateral_acceleration_phase": Column(
        "rad", "deg", 1 / DEGREE, "phase of a_y/δ at `frequency`, unwrapped; < 0: a_y lags"
    ),
    "yaw_rate_gain_steady": Column("1/s", "1/s", 1.0, "|r/δ| at f = 0"),
    "yaw_rate_resonance_frequency": Column(
        "Hz", "Hz", 1.0, "f of the maximum of |r/δ|, when it exceeds |r/δ| at 0"
    ),
    "yaw_rate_peak_ratio": Column("", "", 1.0, "max |r/δ| over |r/δ| at 0; 1 if none"),
    "yaw_rate_phase_1hz": Column("rad", "deg", 1 / DEGREE, "phase of r/δ at 1 Hz; < 0: r lags"),
    "yaw_rate_bandwidth": Column(
        "Hz", "Hz", 1.0, "lowest f with |r/δ| at 1/√2 of its f = 0 value (not ISO 7401)"
    ),
    "lateral_acceleration_gain_steady": Column(
        "m/s²/rad", "g/deg", DEGREE / STANDARD_GRAVITY, "|a_y/δ| at f = 0"
    ),
    "lateral_acceleration_resonance_frequency": Column(
        "Hz", "Hz", 1.0, "f of the maximum of |a_y/δ|, when finite and above |a_y/δ| at 0"
    ),
    "lateral_acceleration_peak_ratio": Column(
        "", "", 1.0, "sup |a_y/δ| over |a_y/δ| at 0 (its high-frequency limit if rising)"
    ),
    "lateral_acceleration_phase_1hz": Column(
        "rad", "deg", 1 / DEGREE, "phase of a_y/δ at 1 Hz; < 0: a_y lags"
    ),
    "lateral_acceleration_bandwidth": Column(
        "Hz", "Hz", 1.0, "lowest f with |a_y/δ| at 1/√2 of its f = 0 value (not ISO 7401)"
    ),
    "parameter": _text("kart-file key, or a derived quantity", rank=KEY),
    "value": Column(
        "", "", 1.0, "in SI (the `unit` column's, or the parameter's)", digits=8, rank=SECONDARY
    ),
    "engineering": _text("the value in engineering units, as tables show it (text as it is)"),
    "unit": _text("SI unit of `value`", rank=SECONDARY),
    "source": _text("where the value came from: the file, --set, or derived"),
    "setup": _text("as `config`, made unique (#2) when a file is compared with itself", rank=KEY),
    "figure": _text(
        "parameter key or figure name; @u=, @R=, @delta=, @ay= give the point (speed, radius, "
        "steer angle, lateral acceleration), SI when bare, else in the unit given (@u=60km/h)",
        rank=KEY,
    ),
    "delta": Column("", "", 1.0, "value minus the base setup's, in the row's unit", digits=6),
    "derivative": Column("", "", 1.0, "dF/dp in SI units of the figure per SI unit of p", digits=6),
    "elasticity": Column(
        "", "", 1.0, "(p/F) dF/dp: % change of the figure per % of p", digits=4, rank=2
    ),
    "method": _text("analytic, or central difference (Richardson-extrapolated)", rank=SECONDARY),
    "requirement": _text(
        "a requirement of a `check` file: its name, or one made of its fields", rank=KEY
    ),
    "min": Column("", "", 1.0, "the requirement's minimum (inclusive), SI (`unit` column)", 8),
    "max": Column("", "", 1.0, "the requirement's maximum (inclusive), SI (`unit` column)", 8),
    "equals": _text("the value required: true or false, or a number in SI (`unit` column)"),
    "passed": _text("true when the value meets every condition of the requirement"),
    "note": _text("why a figure does not exist there, and what its absence counts as"),
    "mean": Column(
        "", "", 1.0, "over the samples where the figure exists, SI; for an event its probability"
    ),
    "std": Column("", "", 1.0, "sample standard deviation (ddof = 1), SI"),
    "p05": Column("", "", 1.0, "5 % quantile (numpy's linear interpolation), SI"),
    "p50": Column("", "", 1.0, "median, SI"),
    "p95": Column("", "", 1.0, "95 % quantile, SI"),
    "undefined_fraction": Column(
        "", "%", 100.0, "share of the samples where the figure does not exist"
    ),
    "sample": _text(
        "index of the draw, from 0; the same seed and index give the same draw", rank=KEY
    ),
    "solution": _text("1 for the solution nearest the current value(s), then 2, 3, ..."),
    "target": Column("", "", 1.0, "the value wanted of `figure`, SI", digits=10),
    "achieved": Column("", "", 1.0, "what the solution gives, SI", digits=10),
    "change": Column("", "", 1.0, "`value` minus the config's value, SI", digits=8),
    "steering_wheel_angle_gradient": Column(
        "rad/(m/s²)", "deg/g", STANDARD_GRAVITY / DEGREE, "steering ratio × dδ/d a_y along the line"
    ),
    "sideslip_gradient": Column(
        "rad/(m/s²)", "deg/g", STANDARD_GRAVITY / DEGREE, "dβ/d a_y along the line"
    ),
    "locking_factor": Column(
        "", "", 1.0, "λ: the share of the locked axle's moment the differential passes on"
    ),
    "lock_radius": Column("m", "m", 1.0, "R_lock: a clutch differential slips in tighter turns"),
    "steering_wheel_angle": Column("rad", "deg", 1 / DEGREE, "steering ratio × δ"),
    "front_slip_angle": Column("rad", "deg", 1 / DEGREE, "α1 = δ − (v + a r)/u"),
    "rear_slip_angle": Column("rad", "deg", 1 / DEGREE, "α2 = −(v − b r)/u"),
    "front_lateral_force": Column("N", "N", 1.0, "Fy1 = C1 α1"),
    "rear_lateral_force": Column("N", "N", 1.0, "Fy2 = C2 α2"),
    "locked_axle_moment": Column("N m", "N m", 1.0, "Mz2, negative in a left turn"),
    "inner_rear_longitudinal_force": Column(
        "N", "N", 1.0, "Fx2/2 + |Mz2|/t2: the inner rear tyre, positive when driving"
    ),
    "outer_rear_longitudinal_force": Column(
        "N", "N", 1.0, "Fx2/2 − |Mz2|/t2: the outer rear tyre, negative when braking"
    ),
    # what the locked axle costs in a turn: a turn table keeps them at 80 columns
    "tractive_force": Column("N", "N", 1.0, "Fx2 = Fy1 δ − m v r, to hold the speed", rank=2),
    "axle_scrub_power": Column(
        "W", "W", 1.0, "−Mz2 r: lost in rear longitudinal slip", header="scrub power", rank=2
    ),
    "si_unit": _text("a figure's unit in CSV, JSON and Parquet", header="SI unit", rank=SECONDARY),
    "table_unit": _text("a figure's unit in tables", header="table unit"),
    "needs": _text("the operating variables a figure needs, per manoeuvre"),
    "on_line": _text(
        "true for a figure of the handling line, which needs a lateral acceleration too "
        "where a viscous or clutch differential bends the line",
        header="on line",
        rank=SECONDARY,
    ),
    "meaning": _text("what a figure is, in one line"),
    "differential_state": _text(
        "locked, open, viscous or slipping (a clutch in a turn tighter than R_lock)"
    ),
    # Data-logger laps (kartcli log) and their replay through setups (kartcli replay)
    "lap": _text("lap number, from 1 (the first lap starts at the log's start)", rank=KEY),
    "lap_start": Column("s", "s", 1.0, "when the lap starts, from the log's time 0", digits=5),
    "lap_time": Column("s", "s", 1.0, "the lap's time, from beacon to beacon", digits=5),
    "best": _text("true for the fastest lap that starts at a beacon"),
    "distance": Column("m", "m", 1.0, "Σ u dt over the samples", digits=5),
    "top_speed": Column("m/s", "km/h", KMH, "the highest logged speed"),
    "peak_lateral_acceleration": Column(
        "m/s²", "g", 1 / STANDARD_GRAVITY, "the largest logged |a_y|"
    ),
    "curvature": Column("1/m", "1/m", 1.0, "κ = r / u of the path, smoothed"),
    "logged_lateral_acceleration": Column(
        "m/s²", "g", 1 / STANDARD_GRAVITY, "a_y as logged (the model's is u² κ)"
    ),
    "rear_scrub_energy": Column(
        "J", "kJ", 1e-3, "Σ P dt: energy scrubbed by the locked rear axle over the lap"
    ),
    "mean_scrub_power": Column("W", "W", 1.0, "rear_scrub_energy / lap_time"),
    "peak_scrub_power": Column("W", "W", 1.0, "the largest axle scrub power −Mz2 r of the lap"),
    "cornering_drag_energy": Column(
        "J", "kJ", 1e-3, "Σ Fx2 u dt over the corners (|a_y| ≥ 0.1 g): traction to hold them"
    ),
    "peak_steer_angle": Column("rad", "deg", 1 / DEGREE, "the largest |δ| the lap needs"),
    "beyond_linear_share": Column(
        "", "%", 100.0, "share of the lap's samples beyond the linear model's range"
    ),
    "skipped_share": Column(
        "", "%", 100.0, "share of the lap's samples skipped: below the speed floor, or no turn"
    ),
    "rear_slip_energy": Column(
        "J", "kJ", 1e-3, "Σ rear_slip_power dt over the lap: lost in rear slip (nonlinear)"
    ),
    "mean_slip_power": Column("W", "W", 1.0, "rear_slip_energy / lap_time (nonlinear model)"),
    "peak_slip_power": Column(
        "W", "W", 1.0, "the largest rear_slip_power Σ Fx (w − Vx) of the lap (nonlinear model)"
    ),
    "grip_limit_share": Column(
        "", "%", 100.0, "share of the lap's samples beyond the kart's grip limit (nonlinear model)"
    ),
    "inner_rear_lift_share": Column(
        "", "%", 100.0, "share of the lap's samples with the inner rear wheel lifted (nonlinear)"
    ),
    "measured_understeer_gradient": Column(
        "rad/(m/s²)",
        "deg/g",
        STANDARD_GRAVITY / DEGREE,
        "slope of δ − l κ against the logged a_y over the quasi-steady samples",
        header="K measured",
    ),
    "measured_understeer_interval": Column(
        "rad/(m/s²)",
        "deg/g",
        STANDARD_GRAVITY / DEGREE,
        "half-width of the measured gradient's 95 % confidence interval",
        header="± 95 %",
    ),
    # The nonlinear steady state (limit, handling, turn --model nonlinear; docs/model.md,
    # "Nonlinear steady state").
    "part": _text("band: one speed band of the log; fit: the fit over the used bands", rank=KEY),
    "band_low": Column(
        "m/s",
        "km/h",
        KMH,
        "the speed band's lower edge; a band is [low, high)",
        header="from",
        rank=KEY,
    ),
    "band_high": Column("m/s", "km/h", KMH, "the speed band's upper edge", header="to", rank=KEY),
    "median_speed": Column(
        "m/s", "km/h", KMH, "the median speed of the band's samples", header="median", rank=2
    ),
    "sample_count": Column(
        "", "", 1.0, "samples in the band; in the fit row, in the bands fitted", header="samples"
    ),
    "used": _text("true when the band is fitted: enough samples and a factor in 0.3 to 3"),
    "envelope": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "the --quantile of |a_y| over the band's samples, both turn directions",
        rank=2,
    ),
    "envelope_left": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "the --quantile of a_y over the left turns (a_y > 0)",
        header="left",
        rank=SECONDARY,
    ),
    "envelope_right": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "the --quantile of −a_y over the right turns",
        header="right",
        rank=SECONDARY,
    ),
    "grip_factor": Column(
        "",
        "",
        1.0,
        "s_b, the factor on λμy of both tyres at which the model's limit at the median speed "
        "is the envelope; in the fit row s, the median of the used bands' s_b",
        header="factor",
        rank=2,
    ),
    "grip_factor_low": Column(
        "", "", 1.0, "fit row: the 2.5 percentile of s over the bootstrap over laps", header="2.5 %"
    ),
    "grip_factor_high": Column(
        "",
        "",
        1.0,
        "fit row: the 97.5 percentile of s over the bootstrap over laps",
        header="97.5 %",
    ),
    "limit_before": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "the model's max_lateral_acceleration at the median speed, λμy as given",
        header="limit before",
    ),
    "limit_after": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "the same with λμy × s (the calibrated kart)",
        header="limit after",
    ),
    "residual_before": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "envelope − limit before; in the fit row the rms over the used bands (unweighted)",
        header="resid. before",
        rank=SECONDARY,
    ),
    "residual_after": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "envelope − limit after; in the fit row the rms over the used bands (unweighted)",
        header="resid. after",
    ),
    "share_above_limit": Column(
        "",
        "%",
        100.0,
        "fit row: the share of the used bands' samples whose |a_y| exceeds the calibrated "
        "limit at their own speed (to 1 km/h)",
        header="above limit",
    ),
    "max_lateral_acceleration": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "the largest a_y with a steady turn: the grip limit",
        header="max a_y",
    ),
    "steer_at_limit": Column(
        "rad", "deg", 1 / DEGREE, "δ of the steady turn at the grip limit", header="steer at limit"
    ),
    "limit_behaviour": _text(
        "what ends the steady turns: tip, unstable, understeer (the front axle limits) or "
        "oversteer (the rear)",
        header="at the limit",
    ),
    "rear_lift_lateral_acceleration": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "a_y at which the inner rear wheel lifts; null: not before the limit",
        header="rear lifts at",
    ),
    "front_lift_lateral_acceleration": Column(
        "m/s²",
        "g",
        1 / STANDARD_GRAVITY,
        "a_y at which the inner front wheel lifts; null: not before the limit",
        header="front lifts at",
    ),
    "understeer_gradient_linear": Column(
        "rad/(m/s²)",
        "deg/g",
        STANDARD_GRAVITY / DEGREE,
        "K at a_y → 0, constant speed: the linear model's",
        header="K linear",
        rank=0,
    ),
    "front_inner_load": Column(
        "N", "N", 1.0, "vertical load on the inner front tyre", header="Fz front in", rank=1
    ),
    "front_outer_load": Column(
        "N", "N", 1.0, "vertical load on the outer front tyre", header="Fz front out", rank=1
    ),
    "rear_inner_load": Column(
        "N", "N", 1.0, "vertical load on the inner rear tyre; 0 lifted", header="Fz rear in", rank=1
    ),
    "rear_outer_load": Column(
        "N", "N", 1.0, "vertical load on the outer rear tyre", header="Fz rear out", rank=1
    ),
    "inner_rear_slip_ratio": Column(
        "",
        "%",
        100.0,
        "κ = w / Vx − 1 of the inner rear tyre (w: the locked axle's speed)",
        header="inner κ",
    ),
    "outer_rear_slip_ratio": Column("", "%", 100.0, "κ of the outer rear tyre", header="outer κ"),
    "rear_slip_power": Column(
        "W",
        "W",
        1.0,
        "Σ Fx (w − Vx) over the rear tyres: lost in slip",
        header="slip power",
        rank=0,
    ),
    "rear_lift": _text("true when the inner rear wheel is off the ground"),
    "front_lift": _text("true when the inner front wheel is off the ground"),
    # Kart-file keys, as they appear in sweep columns: declared with the key.
    **{
        key: Column(
            spec.si_unit,
            spec.table_unit or spec.si_unit,
            spec.scale,
            header=spec.header,
            rank=spec.rank,
        )
        for key, spec in {**KEYS, **COEFFICIENT_SPECS}.items()
        if spec.is_column
    },
}


def parse_value(name: str, value: object) -> float:
    """A value of column ``name`` in SI: a bare number (SI) or a number with a unit.

    The unit may be the column's SI unit or its table unit, another unit of
    the same dimension (``mph`` for ``m/s``), or a quotient of units of the
    dimensions the SI unit is a quotient of (``deg/g`` or ``rad/g`` for
    ``rad/(m/s²)``).

    Raises
    ------
    UnitError
        For anything else, naming the units the column is in.
    """
    column = COLUMNS[name]
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        kind = "a boolean" if isinstance(value, bool) else f"a {type(value).__name__}"
        raise UnitError(f"expected {_units_of(name)}, got {kind}")
    text = str(value).strip()
    quantity = split_quantity(text)
    if quantity is None:
        raise UnitError(f"expected {_units_of(name)}, got {printable(text)!r}")
    number, unit = quantity
    factor = _factor(unit, column) if unit else 1.0
    if factor is None and separated(unit):
        raise UnitError(f"expected {_units_of(name)}, got {printable(text)!r}: {SEPARATORS}")
    if factor is None:
        raise UnitError(f"'{printable(unit)}' is not a unit of {name}; expected {_units_of(name)}")
    si = number * factor
    if not math.isfinite(si):
        raise UnitError(f"expected {_units_of(name)}, got a non-finite value {text!r}")
    return si


def _units_of(name: str) -> str:
    """``"critical_speed in m/s (a bare number), km/h or mph"``: what a value may be in."""
    column = COLUMNS[name]
    units = dict.fromkeys(u for u in (column.si_unit, column.table_unit) if u)
    for dimension in DIMENSIONS.values():
        if dimension.si_unit == column.si_unit:
            units.update(dict.fromkeys(u for u in dimension.units if u and "^" not in u))
    if not column.si_unit:
        alternatives = f"; or {', '.join(units)}" if units else ""
        return f"a number ({name} has no unit{alternatives})"
    si, *others = [u for u in units if not u[-1].isdigit()]
    listed = "".join(f", {u}" for u in others[:-1]) + (f" or {others[-1]}" if others else "")
    written = f"{name} in {si} (a bare number){listed}"
    for top, bottom in _quotients(column.si_unit):
        over, under = _dimension_of(top), _dimension_of(bottom)
        if over and under:
            written += f", or any {over} unit over any {under} unit"
    return written


def _dimension_of(si_unit: str) -> str | None:
    return next((d.name for d in DIMENSIONS.values() if d.si_unit == si_unit and si_unit), None)


def _factor(unit: str, column: Column) -> float | None:
    """The factor from ``unit`` to the column's SI unit, or None when it is not one of them."""
    spelt = unit.replace(" ", "")
    for known, factor in ((column.si_unit, 1.0), (column.table_unit, 1 / column.scale)):
        if known and spelt == known.replace(" ", ""):
            return factor
    found = _in_dimension(unit, column.si_unit)
    if found is not None:
        return found
    for top, bottom in _quotients(column.si_unit):
        for numerator, denominator in _quotients(unit):
            over = _in_dimension(numerator, top)
            under = _in_dimension(denominator, bottom)
            if over is not None and under:
                return over / under
    return None


def _in_dimension(unit: str, si_unit: str) -> float | None:
    """The factor to SI of ``unit`` in the dimension whose SI unit is ``si_unit``, if any."""
    for dimension in DIMENSIONS.values():
        if dimension.si_unit == si_unit:
            try:
                return parse_quantity(f"1 {unit}", dimension.name)
            except UnitError:
                continue
    return None


def _quotients(unit: str) -> list[tuple[str, str]]:
    """Every way of reading ``unit`` as ``A/B`` at a ``/`` outside brackets, brackets dropped."""
    found, depth = [], 0
    for i, character in enumerate(unit):
        depth += {"(": 1, ")": -1}.get(character, 0)
        if character == "/" and depth == 0:
            found.append((_unbracketed(unit[:i]), _unbracketed(unit[i + 1 :])))
    return found


def _unbracketed(text: str) -> str:
    text = text.strip()
    return text[1:-1].strip() if text.startswith("(") and text.endswith(")") else text


# ---- values as people read them -------------------------------------------------------------


def scaled(value: object, scale: float = 1.0, digits: int = 4) -> str:
    """A table cell: ``value × scale`` to ``digits`` significant digits (``0`` for either
    zero), ``—`` for a missing value, text as it is."""
    if value is None:
        return "—"
    if isinstance(value, str):
        return value
    if not isinstance(value, int | float) or isinstance(value, bool):
        return str(value)
    shown = value * scale
    return f"{shown:.{digits}g}" if shown != 0 else "0"


def significant(x: float, digits: int = 4) -> str:
    """``15000``, ``0.0001234``, ``1.235e+09``: digits significant, without an exponent
    from 1e-4 to 1e7."""
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    magnitude = math.floor(math.log10(abs(x)))
    if not -4 <= magnitude < 7:
        return f"{x:.{digits}g}"
    decimals = max(digits - 1 - magnitude, 0)
    text = f"{x:.{decimals}f}"
    return text.rstrip("0").rstrip(".") if decimals else text


def engineering(column: str, value: object, digits: int = 4) -> str:
    """``74.68 km/h``: an SI value of ``column`` in its table unit, ``digits`` significant
    (:func:`significant`); ``—`` for anything but a number. A name that is no column
    is shown in SI without a unit."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        return "—"
    found = COLUMNS.get(column)
    unit, scale = (found.table_unit, found.scale) if found is not None else ("", 1.0)
    shown = significant(value * scale, digits)
    return f"{shown} {unit}" if unit else shown
