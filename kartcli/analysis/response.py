"""Responses to steer in time and frequency: the step-steer test and the frequency response.

``kartcli step-steer`` and ``kartcli frequency-response`` and the library's
:meth:`kartcli.Kart.step_steer` and :meth:`kartcli.Kart.frequency_response` take their
rows from here: the ISO 7401 ramp-step metrics and time histories, the
frequency-response metrics and Bode points, every value SI, from the closed forms of
:mod:`kartcli.dynamics.transient` (docs/model.md, "Transient response").
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

from kartcli.analysis.result import Result, Value, row_values
from kartcli.errors import PYTHON, InputError, Spelling
from kartcli.inputs.units import DEGREE, STANDARD_GRAVITY

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from kartcli.inputs.karts import KartConfig

STEP_COLUMNS = (
    "config",
    "model",
    "speed",
    "steer_angle",
    "yaw_rate_steady",
    "lateral_acceleration_steady",
    "sideslip_steady",
    "yaw_rate_response_time",
    "yaw_rate_peak_time",
    "yaw_rate_overshoot",
    "lateral_acceleration_response_time",
    "lateral_acceleration_peak_time",
    "lateral_acceleration_overshoot",
    "tb_factor",
)
HISTORY_COLUMNS = (
    "config",
    "model",
    "speed",
    "time",
    "steer_angle",
    "lateral_velocity",
    "yaw_rate",
    "lateral_acceleration",
    "sideslip",
)

#: Rows of ``--history`` one run may write: a kart and its ordinary counterpart at
#: five speeds for 30 s at 1 ms make 300,010 (310 MB, the rows being Python objects);
#: beyond this, raise the time step.
MAX_HISTORY_ROWS = 500_000
#: Time step of the histories and plots unless another is given, s.
DEFAULT_TIME_STEP = 1e-3
#: Speeds whose metrics are computed at once: the closed forms hold about 1.25 kB of
#: temporaries per speed (the peaks 1 kB), so a long range is taken in pieces of this
#: many, about 10 MB at a time.
CHUNK = 8192


#: The frequencies of the Bode points unless others are given: Hz.
DEFAULT_FREQUENCIES = "0.05:10:0.05"


class Level(NamedTuple):
    """What sets δ0: a steer angle (rad) or a steady lateral acceleration (m/s²)."""

    steer_angle: float | None
    lateral_acceleration: float | None

    def describe(self) -> str:
        """The level as people say it, for the title: ``δ0 = 2 deg`` or the a_y it gives."""
        if self.steer_angle is not None:
            return f"δ0 = {self.steer_angle / DEGREE:.4g} deg"
        a_y = self.lateral_acceleration
        assert a_y is not None
        return f"δ0 for a steady {a_y:.4g} m/s² ({a_y / STANDARD_GRAVITY:.3g} g)"


def level(
    steer_angle: float | None, lateral_acceleration: float | None, spelling: Spelling = PYTHON
) -> Level:
    """What sets δ0: a steer angle (rad) or a steady lateral acceleration (m/s²; default
    ISO 7401's usual 4 m/s²), one of them, not zero.

    Raises
    ------
    InputError
        When both are given, or either is zero or not finite.
    """
    import math

    from kartcli.dynamics.transient import DEFAULT_LATERAL_ACCELERATION

    if steer_angle is not None and lateral_acceleration is not None:
        raise InputError(
            f"{spelling('steer_angle')} and {spelling('lateral_acceleration')} both set the "
            "steer angle: give one"
        )
    for name, given in (
        ("steer_angle", steer_angle),
        ("lateral_acceleration", lateral_acceleration),
    ):
        if given is not None and not (math.isfinite(given) and given != 0):
            raise InputError(
                f"{spelling(name, value=given)}: must be a finite number, not zero (a step of "
                "nothing has no response)"
            )
    if steer_angle is not None:
        return Level(steer_angle, None)
    if lateral_acceleration is None:
        return Level(None, DEFAULT_LATERAL_ACCELERATION)
    return Level(None, lateral_acceleration)


def steer_angles(
    kart: Any, speeds: npt.NDArray[np.float64], level: Level
) -> npt.NDArray[np.float64]:
    """δ0 at each speed, rad: as given, or for the steady lateral acceleration (NaN at or above
    the critical speed, where no steady state gives it)."""
    import numpy as np

    from kartcli.dynamics import transient

    if level.steer_angle is not None:
        return np.full(speeds.shape, level.steer_angle)
    assert level.lateral_acceleration is not None
    return np.asarray(
        transient.steer_for_lateral_acceleration(kart, speeds, level.lateral_acceleration),
        dtype=float,
    )


def step_rows(
    configs: list[KartConfig], speeds: npt.NDArray[np.float64], level: Level, ramp_time: float
) -> Result:
    """The step-steer metrics of every config, speed and model (SI)."""
    from kartcli.analysis.validity import NoSteadyState, small_angle_warnings

    found: list[dict[str, Value]] = []
    missing = NoSteadyState("the step-steer metrics are empty there")
    largest = {"steer": 0.0, "slip": 0.0, "lateral": 0.0}
    listed: list[Value] = speeds.tolist()
    for config in configs:
        columns: dict[str, list[tuple[Value, ...]]] = {}
        for model, kart in config.models():
            missing.add(f"{config.label} ({model})", kart, speeds)
            columns[model] = []
            for start in range(0, speeds.size, CHUNK):
                u = speeds[start : start + CHUNK]
                delta_0 = steer_angles(kart, u, level)
                columns[model] += _metrics(kart, u, delta_0, ramp_time)
                _peaks(largest, kart, u, delta_0, ramp_time)
        for i, speed in enumerate(listed):
            for model, cells in columns.items():
                row: dict[str, Value] = {"config": config.label, "model": model, "speed": speed}
                row.update(zip(STEP_COLUMNS[3:], cells[i], strict=True))
                found.append(row)
    warnings = missing.warnings() + small_angle_warnings(
        largest["steer"], largest["slip"], largest["lateral"]
    )
    title = f"Step steer, {level.describe()}, ramp {ramp_time:g} s (times from t50 = T/2)"
    return Result(title, STEP_COLUMNS, found, warnings=warnings)


def _metrics(
    kart: Any,
    speeds: npt.NDArray[np.float64],
    delta_0: npt.NDArray[np.float64],
    ramp_time: float,
) -> list[tuple[Value, ...]]:
    """The values of ``STEP_COLUMNS[3:]`` at each speed (SI), None where they do not exist."""
    from kartcli.dynamics import transient

    test = transient.step_steer(kart, speeds, delta_0, ramp_time)
    yaw, lateral = test.yaw_rate, test.lateral_acceleration
    metrics = (
        test.steer_angle,
        yaw.steady,
        lateral.steady,
        test.sideslip_steady,
        yaw.response_time,
        yaw.peak_time,
        yaw.overshoot,
        lateral.response_time,
        lateral.peak_time,
        lateral.overshoot,
        test.tb_factor,
    )
    return list(zip(*(row_values(speeds.shape, m) for m in metrics), strict=True))


def _peaks(
    largest: dict[str, float],
    kart: Any,
    speeds: npt.NDArray[np.float64],
    delta_0: npt.NDArray[np.float64],
    ramp_time: float,
) -> None:
    """Record the largest |δ0|, |α1 − α2| and |a_y| of the responses, for the warnings.

    The peaks are the exact suprema over the whole response, from the closed
    form's extrema (:func:`kartcli.dynamics.transient.peak_magnitude`), of a_y and
    of ``α1 − α2 = δ − l r/u``. A response without a steady state (at or above
    the critical speed) has no metrics and no peak: it diverges, and is warned
    of as such.
    """
    import numpy as np

    from kartcli.dynamics import transient

    given = np.abs(delta_0[np.isfinite(delta_0)])
    if given.size:
        largest["steer"] = max(largest["steer"], float(given.max()))
    stable = transient.has_steady_state(kart, speeds)
    for key, tf in (
        ("slip", transient.slip_angle_difference(kart, speeds)),
        ("lateral", transient.transfer_functions(kart, speeds).lateral_acceleration),
    ):
        peak = np.asarray(transient.peak_magnitude(tf, delta_0, ramp_time, stable))
        finite = peak[np.isfinite(peak)]
        if finite.size:
            largest[key] = max(largest[key], float(finite.max()))


def histories(
    configs: list[KartConfig],
    speeds: npt.NDArray[np.float64],
    level: Level,
    ramp_time: float,
    duration: float | None,
    time_step: float,
    spelling: Spelling = PYTHON,
) -> Result:
    """The time histories (SI) on one time grid ``0, Δt, 2Δt, …`` up to ``duration``.

    The default duration is the longest of the vehicles' (the slowest mode
    decayed to 1 %, at most 30 s), so that every curve shares the time axis.
    A series without δ0 (a lateral acceleration at or above the critical
    speed) is left out; above the critical speed a response to a steer angle
    diverges. Both are warned of. ``spelling`` names the arguments in messages.
    """
    import numpy as np

    from kartcli.analysis.validity import NoSteadyState
    from kartcli.dynamics import transient

    series = [
        (config.label, model, kart, steer_angles(kart, speeds, level))
        for config in configs
        for model, kart in config.models()
    ]
    if duration is None:
        lengths = [
            float(np.max(np.asarray(transient.default_duration(kart, speeds[shown], ramp_time))))
            for *_, kart, delta_0 in series
            if (shown := np.isfinite(delta_0)).any()
        ]
        duration = max(lengths, default=transient.MAX_DURATION)
    count = int(np.floor(duration / time_step * (1 + 1e-12))) + 1
    total = count * sum(int(np.isfinite(delta_0).sum()) for *_, delta_0 in series)
    if total > MAX_HISTORY_ROWS:
        raise InputError(
            f"{spelling('history')}: {total:,} rows ({count:,} times per curve); at most "
            f"{MAX_HISTORY_ROWS:,}: raise {spelling('time_step')} or shorten "
            f"{spelling('duration')}"
        )
    t = time_step * np.arange(count, dtype=float)
    if level.steer_angle is None:
        beyond = NoSteadyState("no steer angle gives that steady state, so no history there")
    else:
        beyond = NoSteadyState(
            "the response diverges there; the linear model only holds near straight running"
        )
    curves: dict[tuple[str, float, str], dict[str, list[Value]]] = {}
    for label, model, kart, delta_0 in series:
        beyond.add(f"{label} ({model})", kart, speeds)
        shown = np.isfinite(delta_0)
        u = speeds[shown]
        response = transient.step_steer_history(
            kart, u[:, None], delta_0[shown][:, None], ramp_time, t
        )
        listed = {
            name: row_values((u.size, count), getattr(response, name))
            for name in HISTORY_COLUMNS[4:]
        }
        for i, speed in enumerate(u.tolist()):
            curves[(label, speed, model)] = {name: cells[i] for name, cells in listed.items()}
    found: list[dict[str, Value]] = []
    times: list[Value] = t.tolist()
    for label in dict.fromkeys(label for label, *_ in series):
        for speed in speeds:
            for model in ("kart", "ordinary"):
                cells = curves.get((label, float(speed), model))
                if cells is None:
                    continue
                head: dict[str, Value] = {"config": label, "model": model, "speed": float(speed)}
                found += [
                    head | {"time": time} | {name: cells[name][k] for name in HISTORY_COLUMNS[4:]}
                    for k, time in enumerate(times)
                ]
    title = f"Step steer histories, {level.describe()}, ramp {ramp_time:g} s"
    return Result(title, HISTORY_COLUMNS, found, warnings=beyond.warnings())


# ---- frequency response ------------------------------------------------------------------

OUTPUTS = ("yaw_rate", "lateral_acceleration")
METRICS = ("gain_steady", "resonance_frequency", "peak_ratio", "phase_1hz", "bandwidth")
FREQUENCY_COLUMNS = (
    "config",
    "model",
    "speed",
    *(f"{output}_{metric}" for output in OUTPUTS for metric in METRICS),
)
BODE_COLUMNS = (
    "config",
    "model",
    "speed",
    "frequency",
    "yaw_rate_gain",
    "yaw_rate_phase",
    "lateral_acceleration_gain",
    "lateral_acceleration_phase",
)
#: Bode points one run may write (about 1 kB of memory each).
MAX_BODE_ROWS = 500_000


def frequency_rows(configs: list[KartConfig], speeds: npt.NDArray[np.float64]) -> Result:
    """The frequency-response metrics of every config, speed and model (SI; Hz)."""
    from kartcli.analysis.validity import NoSteadyState
    from kartcli.dynamics import transient

    found: list[dict[str, Value]] = []
    missing = NoSteadyState("the frequency-response metrics are empty there")
    listed: list[Value] = speeds.tolist()
    for config in configs:
        columns: dict[str, list[tuple[Value, ...]]] = {}
        for model, kart in config.models():
            response = transient.frequency_response(kart, speeds)
            missing.add(f"{config.label} ({model})", kart, speeds)
            metrics = [
                row_values(speeds.shape, getattr(getattr(response, output), metric))
                for output in OUTPUTS
                for metric in METRICS
            ]
            columns[model] = list(zip(*metrics, strict=True))
        for i, u in enumerate(listed):
            for model, cells in columns.items():
                row: dict[str, Value] = {"config": config.label, "model": model, "speed": u}
                row.update(zip(FREQUENCY_COLUMNS[3:], cells[i], strict=True))
                found.append(row)
    return Result(
        "Frequency response to steer", FREQUENCY_COLUMNS, found, warnings=missing.warnings()
    )


def bode(
    configs: list[KartConfig],
    speeds: npt.NDArray[np.float64],
    frequencies: npt.NDArray[np.float64],
    spelling: Spelling = PYTHON,
) -> Result:
    """Gain (SI) and unwrapped phase (rad) of r/δ and a_y/δ at each frequency (Hz).

    At or above the critical speed the sinusoidal steady state does not exist:
    those points are left out, with a warning. ``spelling`` names the arguments in
    messages.
    """
    from kartcli.analysis.validity import NoSteadyState
    from kartcli.dynamics import transient

    total = 0
    missing = NoSteadyState("no sinusoidal steady state either, so no Bode points there")
    kept: list[tuple[str, str, Any, npt.NDArray[np.float64]]] = []
    for config in configs:
        for model, kart in config.models():
            missing.add(f"{config.label} ({model})", kart, speeds)
            u = speeds[transient.has_steady_state(kart, speeds)]
            kept.append((config.label, model, kart, u))
            total += u.size * frequencies.size
    if total > MAX_BODE_ROWS:
        raise InputError(
            f"{spelling('history')}: {total:,} rows; at most {MAX_BODE_ROWS:,}: fewer "
            f"{spelling('frequency')} values"
        )
    curves: dict[tuple[str, float, str], dict[str, list[Value]]] = {}
    for label, model, kart, u in kept:
        tfs = transient.transfer_functions(kart, u[:, None])
        for output in OUTPUTS:
            tf = getattr(tfs, output)
            shape = (u.size, frequencies.size)
            gain, phase = (
                row_values(shape, tf.gain(frequencies)),
                row_values(shape, tf.phase(frequencies)),
            )
            for i, speed in enumerate(u.tolist()):
                columns = curves.setdefault((label, speed, model), {})
                columns[f"{output}_gain"] = gain[i]
                columns[f"{output}_phase"] = phase[i]
    found: list[dict[str, Value]] = []
    listed: list[Value] = frequencies.tolist()
    for label in dict.fromkeys(label for label, *_ in kept):
        for speed in speeds:
            for model in ("kart", "ordinary"):
                cells = curves.get((label, float(speed), model))
                if cells is None:
                    continue
                head: dict[str, Value] = {"config": label, "model": model, "speed": float(speed)}
                found += [
                    head | {"frequency": f} | {name: cells[name][k] for name in BODE_COLUMNS[4:]}
                    for k, f in enumerate(listed)
                ]
    return Result(
        "Frequency response to steer, Bode points", BODE_COLUMNS, found, warnings=missing.warnings()
    )
