"""kartcli as a Python library: karts from files or mappings, their figures in SI, and the
rows of the commands as polars DataFrames.

Reached through the top-level package (``kartcli.load``, ``kartcli.Kart``,
``kartcli.sweep``, ``kartcli.target``, ``kartcli.montecarlo``, ``kartcli.sensitivity``,
``kartcli.check``), which imports this module only when one of them is used.
The numbers are those of the command line, computed by the same code
(:mod:`kartcli.analysis`): ``kart.critical_speed()`` equals the ``critical_speed`` of
``kartcli critical-speed --format json`` exactly, ``kart.step_steer(...)`` the rows of
``kartcli step-steer --format json``. Speeds, radii, steer angles and lateral
accelerations are numbers in SI or text with units (``"60 km/h"``). The equations
are in docs/model.md.

Warnings the command line prints on stderr are issued here as
:class:`kartcli.errors.ModelWarning`: implausible values by :func:`load`,
everything the commands warn of by :func:`sweep`, :func:`target`,
:func:`montecarlo`, :func:`sensitivity`, :func:`check` and the methods that give
rows, and by the figure
methods of :class:`Kart` (``turn`` aside) a speed given, or placed by a radius
and a lateral acceleration, at or above the critical speed, and steer angles or
lateral accelerations given beyond the linear range. Errors are
:class:`kartcli.errors.InputError`, a :class:`ValueError`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, TypeAlias, cast, overload

import numpy as np

from kartcli import dynamics
from kartcli.dynamics import ArrayLike
from kartcli.errors import InputError, ModelWarning, printable
from kartcli.inputs.karts import KartConfig, distinct_labels, from_mapping, implausible, load_kart
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    import numpy.typing as npt
    import polars as pl

    from kartcli.analysis.result import Result
    from kartcli.dynamics.nonlinear import Equilibrium, NonlinearKart
    from kartcli.inputs import logs
    from kartcli.inputs.values import Values

#: A speed, radius, steer angle or lateral acceleration as the library takes it: numbers in
#: SI (one, a sequence or an array) or text with units (``"60 km/h"``, ``"40,80km/h"``).
Given: TypeAlias = "float | Sequence[float] | npt.NDArray[np.float64] | str"

__all__ = [
    "Calibrated",
    "Kart",
    "Log",
    "Stability",
    "check",
    "load",
    "montecarlo",
    "read_log",
    "sensitivity",
    "sweep",
    "target",
]


class Stability(NamedTuple):
    """The modes of straight running at a speed (SI; docs/model.md, "Stability of straight
    running"). Arrays when the speed is an array."""

    eigenvalues: npt.NDArray[np.complex128]  #: λ1, λ2 along the last axis, 1/s; λ1 the larger
    natural_frequency: ArrayLike  #: ωn = √det A, rad/s; NaN when det A ≤ 0
    damping_ratio: ArrayLike  #: ζ = −tr A / (2 ωn); above 1 when overdamped, NaN without ωn
    stable: bool | npt.NDArray[np.bool_]  #: both eigenvalues with negative real parts


class Calibrated(NamedTuple):
    """:meth:`Kart.calibrate`'s fit of λμy to a log (docs/commands/calibrate.md)."""

    factor: float  #: s, the factor on λμy of both tyres
    interval: tuple[float, float] | None  #: its 95 % bootstrap interval; None with the reason
    interval_note: str  #: why there is no interval ("" when there is one)
    bands: pl.DataFrame  #: ``kartcli calibrate``'s rows, a band each then the fit's, SI
    kart: Kart  #: this kart with λμy of both tyres × s, its name marked (calibrated)


class Kart:
    """A kart, or any vehicle with a locked rear axle, and its figures in SI units.

    Made by :func:`load` (a kart file or a shipped config) or :meth:`from_dict`
    (the keys of a kart file). Every figure is a method returning a Python
    float for a scalar operating point and a numpy array for an array; a
    figure that does not exist for this kart is ``nan``.
    """

    def __init__(self, config: KartConfig) -> None:
        self._config = config

    @classmethod
    def from_dict(cls, keys: Mapping[str, object], *, name: str = "kart") -> Kart:
        """A kart from the keys of a kart file, values in SI or as text with units.

        Parameters
        ----------
        keys : mapping
            As in a kart file, e.g. ``{"mass": "165 kg", "wheelbase": 1.045, ...}``.
        name : str
            Its label (the ``config`` column of a sweep).

        Raises
        ------
        InputError
            A :class:`ValueError` naming the key and what was expected.
        TypeError
            When ``keys`` is not a mapping.
        """
        if not isinstance(keys, Mapping):
            raise TypeError(
                f"from_dict: expected a mapping of kart-file keys, got {type(keys).__name__}"
            )
        return _checked(from_mapping(keys, name, name))

    @property
    def label(self) -> str:
        """The label of the kart's rows: its file's stem, or the name given."""
        return self._config.label

    @property
    def name(self) -> str:
        """The kart file's ``name`` (what plot legends show), or the label."""
        return self._config.text.get("name", self.label)

    @property
    def parameters(self) -> dict[str, float]:
        """Every numeric key given, in SI (kg, m, N/rad, ...), after overrides."""
        return dict(self._config.values)

    @property
    def model(self) -> dynamics.Kart:
        """The model parameters as the symbols of docs/model.md (``m``, ``J``, ``a``, ...)."""
        return self._config.kart

    @property
    def config(self) -> KartConfig:
        """The loaded kart file, as the command line uses it."""
        return self._config

    def ordinary(self) -> Kart:
        """The ordinary counterpart: the same kart with an open differential, as
        ``rear_slip_stiffness=0, differential="open"`` overrides give it."""
        return Kart(self._config.ordinary())

    def critical_speed(self) -> float:
        """Speed above which straight running is unstable, m/s; nan when stable at every speed."""
        return float(dynamics.critical_speed(self.model))

    def neutral_steer_speed(self) -> float:
        """u*, m/s: below it the kart understeers at constant speed; nan when it does not exist."""
        return float(dynamics.neutral_steer_speed(self.model))

    def characteristic_speed(self) -> float:
        """Speed of the largest yaw-rate gain, m/s; nan unless the ordinary vehicle understeers."""
        return float(dynamics.characteristic_speed(self.model))

    def understeer_gradient(
        self,
        manoeuvre: Manoeuvre | str = Manoeuvre.CONSTANT_SPEED,
        speed: Given | None = None,
        *,
        radius: Given | None = None,
        steer_angle: Given | None = None,
        lateral_acceleration: Given | None = None,
    ) -> ArrayLike:
        """K = d(α1 − α2)/d a_y of a manoeuvre, rad/(m/s²).

        Parameters
        ----------
        manoeuvre : Manoeuvre or str
            ``"constant-speed"`` (needs ``speed``), ``"constant-radius"`` or
            ``"constant-steer"``.
        speed : float, array or str, optional
            Forward speed, m/s, or text with units (``"60 km/h"``, ``"40,80km/h"``).
        radius, steer_angle, lateral_acceleration : float, array or str, optional
            The point on the line (m, rad, m/s², or text with units: ``"25 m"``,
            ``"2 deg"``, ``"0.5 g"``), where a viscous or clutch differential bends or
            kinks it (docs/model.md, "Gradients along a curved line").

        Raises
        ------
        ValueError
            For an unknown manoeuvre, constant speed without a speed, or a
            differential that needs a point the values do not place
            (:class:`kartcli.dynamics.OperatingPointError`).
        """
        speed, radius, steer_angle, lateral_acceleration = _operating(
            speed, radius, steer_angle, lateral_acceleration
        )
        K = dynamics.understeer_gradient(
            self.model,
            manoeuvre,
            speed=speed,
            radius=radius,
            steer_angle=steer_angle,
            lateral_acceleration=lateral_acceleration,
        )
        if speed is None and radius is not None and lateral_acceleration is not None:
            speed = _placed_speed({"radius": radius, "lateral_acceleration": lateral_acceleration})
        self._warn_beyond("understeer gradients", speed, radius)
        self._warn_nonlinear(steer_angle, lateral_acceleration)
        return _array_like(K)

    @overload
    def turn(
        self,
        *,
        speed: Given | None = None,
        radius: Given | None = None,
        steer_angle: Given | None = None,
        lateral_acceleration: Given | None = None,
        model: Literal["linear"] = "linear",
    ) -> dynamics.Turn:
        """The linear model's steady turn."""

    @overload
    def turn(
        self,
        *,
        speed: Given | None = None,
        radius: Given | None = None,
        steer_angle: Given | None = None,
        lateral_acceleration: Given | None = None,
        model: Literal["nonlinear"],
    ) -> Equilibrium:
        """The nonlinear model's steady turn."""

    def turn(
        self,
        *,
        speed: Given | None = None,
        radius: Given | None = None,
        steer_angle: Given | None = None,
        lateral_acceleration: Given | None = None,
        model: str = "linear",
    ) -> dynamics.Turn | Equilibrium:
        """The steady turn placed by two of speed (m/s), radius (m), steer angle (rad) and
        lateral acceleration (m/s²), each a number in SI or text with units
        (``"40 km/h"``); every quantity of the turn in SI, as ``kartcli turn`` gives it;
        NaN where no steady turn can be held.

        ``model="nonlinear"`` solves the nonlinear steady state (``kartcli turn --model
        nonlinear``; docs/model.md, "Nonlinear steady state") and returns its
        :class:`~kartcli.dynamics.nonlinear.Equilibrium`, whose ``status`` says where a
        point is beyond the grip limit or the kart tips.

        Raises
        ------
        ValueError
            Unless exactly two are given, or for another ``model``.
        InputError
            For the nonlinear model, when the kart file lacks what it needs.
        """
        speed, radius, steer_angle, lateral_acceleration = _operating(
            speed, radius, steer_angle, lateral_acceleration
        )
        if model == "nonlinear":
            from kartcli.dynamics import nonlinear

            return nonlinear.steady_turn(
                self.nonlinear_model,
                speed=speed,
                radius=radius,
                steer_angle=steer_angle,
                lateral_acceleration=lateral_acceleration,
            )
        if model != "linear":
            raise ValueError(f"unknown model {model!r}; expected 'linear' or 'nonlinear'")
        return dynamics.turn(
            self.model,
            speed=speed,
            radius=radius,
            steer_angle=steer_angle,
            lateral_acceleration=lateral_acceleration,
        )

    @property
    def nonlinear_model(self) -> NonlinearKart:
        """The nonlinear model's kart (docs/model.md, "Nonlinear steady state"), SI.

        Raises
        ------
        InputError
            When the kart file lacks what the nonlinear model needs (all it lacks, named).
        """
        from kartcli.inputs.nonlinear_kart import nonlinear_kart

        return nonlinear_kart(self._config)

    def limit(self, speed: ArrayLike) -> pl.DataFrame:
        """The grip limit at each speed (m/s), as ``kartcli limit`` gives it: one row per
        speed, the columns of its output in SI, null where a figure does not exist.

        Raises
        ------
        InputError
            When the kart file lacks what the nonlinear model needs.
        NotComputableError
            Where the solver does not converge.
        """
        from kartcli.analysis.nonlinear import limit_rows

        result, _ = limit_rows([self._config], np.atleast_1d(_speed(speed)))
        return _frame(result)

    def handling(self, speed: ArrayLike, points: int = 50) -> pl.DataFrame:
        """The nonlinear handling diagram at each speed (m/s): ``points`` steady turns from
        straight running to the grip limit, as ``kartcli handling`` gives them (SI).

        Raises
        ------
        InputError
            When the kart file lacks what the nonlinear model needs.
        NotComputableError
            Where the solver does not converge.
        """
        from kartcli.analysis.nonlinear import handling_rows

        if isinstance(points, bool) or not isinstance(points, int) or points < 2:
            raise InputError(f"points {points!r}: expected a whole number of at least 2")
        result, _ = handling_rows([self._config], np.atleast_1d(_speed(speed)), points)
        return _frame(result)

    def intercept(
        self,
        manoeuvre: Manoeuvre | str,
        radius: Given | None = None,
        steer_angle: Given | None = None,
    ) -> ArrayLike:
        """α1 − α2 of the manoeuvre's handling line at zero lateral acceleration, rad.

        ``radius`` (m) for constant radius, ``steer_angle`` (rad) for constant steer,
        numbers in SI or text with units (``"25 m"``, ``"2 deg"``).
        """
        _, radius, steer_angle, _ = _operating(None, radius, steer_angle, None)
        found = dynamics.handling_line_intercept(
            self.model, manoeuvre, radius=radius, steer_angle=steer_angle
        )
        return _array_like(found)

    def yaw_rate_gain(self, speed: Given) -> ArrayLike:
        """Steady-state r/δ at ``speed`` (m/s, or text with units), 1/s; nan at the critical
        speed."""
        speed = _speed(speed)
        gain = dynamics.yaw_rate_gain(self.model, speed)
        self._warn_beyond("yaw-rate gains", speed)
        return _array_like(gain)

    def lateral_acceleration_gain(self, speed: Given) -> ArrayLike:
        """Steady-state a_y/δ at ``speed`` (m/s, or text with units), m/s² per rad; nan at the
        critical speed."""
        speed = _speed(speed)
        gain = dynamics.lateral_acceleration_gain(self.model, speed)
        self._warn_beyond("lateral-acceleration gains", speed)
        return _array_like(gain)

    def stability(self, speed: Given) -> Stability:
        """Eigenvalues, natural frequency, damping ratio and stability at ``speed`` (m/s, or
        text with units)."""
        modes = dynamics.modes(self.model, _speed(speed))
        stable = modes.stable
        return Stability(
            eigenvalues=np.stack([modes.eigenvalue_1, modes.eigenvalue_2], axis=-1),
            natural_frequency=modes.natural_frequency,
            damping_ratio=modes.damping_ratio,
            stable=bool(stable) if np.ndim(stable) == 0 else stable,
        )

    def figure(
        self, name: str, manoeuvre: Manoeuvre | str = Manoeuvre.CONSTANT_SPEED, **at: Given
    ) -> Any:
        """Any figure of the sweep registry by name, at an operating point (``speed=15``,
        ``radius="25 m"``: numbers in SI or text with units).

        Raises
        ------
        ValueError
            For an unknown figure or manoeuvre, or an operating value it needs.
        """
        from kartcli.analysis.figures import FIGURES, evaluate
        from kartcli.analysis.validity import values_of

        if name not in FIGURES:
            raise ValueError(f"unknown figure {name!r}; expected one of {', '.join(FIGURES)}")
        held = Manoeuvre.parse(manoeuvre)
        missing = [n for n in FIGURES[name].needs(held) if n not in at]
        if missing:
            raise ValueError(f"figure {name!r} needs {', '.join(missing)}")
        point: dict[str, Any] = {key: _operating_value(key, v) for key, v in at.items()}
        found = _figure(evaluate(name, self.model, held, **point))
        if FIGURES[name].of_steady_turn(held):
            self._warn_beyond(values_of([name]), point["speed"], point.get("radius"))
        elif FIGURES[name].steady and {"radius", "lateral_acceleration"} <= point.keys():
            self._warn_beyond(values_of([name]), _placed_speed(point), point["radius"])
        self._warn_nonlinear(point.get("steer_angle"), point.get("lateral_acceleration"))
        return found

    def step_steer(
        self,
        speed: Given,
        *,
        steer_angle: float | str | None = None,
        lateral_acceleration: float | str | None = None,
        ramp_time: float | str = 0.1,
        history: bool = False,
        duration: float | str | None = None,
        time_step: float | str | None = None,
    ) -> pl.DataFrame:
        """The ISO 7401 ramp-step steer test, as ``kartcli step-steer`` gives it.

        The front steer angle ramps from 0 to δ0 in ``ramp_time`` and is held
        (docs/model.md, "Transient response"); times are measured from t50 = T/2.

        Parameters
        ----------
        speed : float, sequence or str
            Speed(s), m/s, or text with units (``"80 km/h"``, ``"40,80km/h"``).
        steer_angle : float or str, optional
            δ0, rad (or ``"1.5 deg"``); instead of ``lateral_acceleration``.
        lateral_acceleration : float or str, optional
            The steady lateral acceleration that sets δ0 for each vehicle and speed,
            m/s² (or ``"0.4 g"``); default 4 m/s², ISO 7401's usual level.
        ramp_time : float or str
            Time the steer takes to reach δ0, s; 0 is an ideal step.
        history : bool
            The time histories instead of the metrics.
        duration, time_step : float or str, optional
            Length and step of the histories, s (default: until the slowest mode has
            decayed to 1 %, at most 30 s; 1 ms).

        Returns
        -------
        polars.DataFrame
            The columns of ``kartcli step-steer --format json`` (SI): a row per model and
            speed, or with ``history`` a row per model, speed and time.
        """
        from kartcli.analysis import response

        speeds = _speeds(speed)
        level = response.level(
            None
            if steer_angle is None
            else _scalar("steer_angle", steer_angle, "angle", positive=False),
            None
            if lateral_acceleration is None
            else _scalar(
                "lateral_acceleration", lateral_acceleration, "acceleration", positive=False
            ),
        )
        T = _scalar("ramp_time", ramp_time, "time", positive=False)
        if T < 0:
            raise InputError(f"ramp_time={T!r}: must not be negative (0 is an ideal step)")
        if not history:
            if duration is not None or time_step is not None:
                given = "duration" if duration is not None else "time_step"
                raise InputError(f"{given} applies to history=True")
            found = response.step_rows([self._config], speeds, level, T)
        else:
            length = None if duration is None else _scalar("duration", duration, "time")
            step = response.DEFAULT_TIME_STEP
            if time_step is not None:
                step = _scalar("time_step", time_step, "time")
            found = response.histories([self._config], speeds, level, T, length, step)
        _warn_user(found.warnings)
        return _frame(found)

    def frequency_response(
        self,
        speed: Given,
        *,
        history: bool = False,
        frequency: Given | None = None,
    ) -> pl.DataFrame:
        """Yaw rate and lateral acceleration per unit of sinusoidal steer, as
        ``kartcli frequency-response`` gives them (docs/model.md, "Transient response").

        Parameters
        ----------
        speed : float, sequence or str
            Speed(s), m/s, or text with units (``"80 km/h"``).
        history : bool
            The Bode points (gain and unwrapped phase at each frequency) instead of the
            metrics.
        frequency : float, sequence or str, optional
            Frequencies of the Bode points, Hz (default ``"0.05:10:0.05"``).

        Returns
        -------
        polars.DataFrame
            The columns of ``kartcli frequency-response --format json`` (SI, Hz): a row per
            model and speed, or with ``history`` a row per model, speed and frequency.
        """
        from kartcli.analysis import response
        from kartcli.inputs.values import checked_values

        speeds = _speeds(speed)
        if not history:
            if frequency is not None:
                raise InputError("frequency applies to history=True")
            found = response.frequency_rows([self._config], speeds)
        else:
            if frequency is None or isinstance(frequency, str):
                text = response.DEFAULT_FREQUENCIES if frequency is None else frequency
                frequencies, warning = checked_values(text, "frequency", "frequency")
                _warn_user([warning] if warning else [])
            else:
                frequencies = np.atleast_1d(np.asarray(frequency, dtype=float)).ravel()
                if not (np.isfinite(frequencies) & (frequencies > 0)).all():
                    raise InputError("frequency: every value must be a finite number above zero")
            found = response.bode([self._config], speeds, np.asarray(frequencies, dtype=float))
        _warn_user(found.warnings)
        return _frame(found)

    def replay(
        self,
        log: Log,
        *,
        lap: str | int | Sequence[int] = "best",
        smooth: float = 0.3,
        model: str = "linear",
    ) -> pl.DataFrame:
        """Logged laps driven by this kart, as ``kartcli replay`` does: every sample the
        steady turn at its speed and path curvature (speed and yaw rate smoothed over
        ``smooth`` s). A row per lap (``"best"``, ``"all"``, a lap number or numbers) with
        ``lap`` and the figures of :data:`kartcli.analysis.replay.LAP_FIGURES`, SI;
        ``model="nonlinear"`` replays through the nonlinear steady state (``kartcli
        replay --model nonlinear``), with those of
        :data:`kartcli.analysis.replay.NONLINEAR_LAP_FIGURES`.

        Raises
        ------
        ValueError
            For another ``model``.
        InputError
            For the nonlinear model, when the kart file lacks what it needs.
        """
        from kartcli.analysis import replay as replaying
        from kartcli.interrupts import stops_deferred

        with stops_deferred():  # a signal there makes polars panic
            import polars as pl

        if model not in ("linear", "nonlinear"):
            raise ValueError(f"unknown model {model!r}; expected 'linear' or 'nonlinear'")
        kart = self.nonlinear_model if model == "nonlinear" else None
        laps = log.chosen(lap)
        samples = replaying.path(log.source, laps, smooth)
        if kart is not None:
            figures = replaying.nonlinear_lap_figures(
                samples, replaying.nonlinear_replay(kart, samples)
            )
            share, said = "grip_limit_share", "beyond the grip limit"
        else:
            figures = replaying.lap_figures(samples, replaying.replay(self.model, samples))
            share, said = "beyond_linear_share", "beyond the linear model's range"
        beyond = max(values[share] for values in figures.values())
        if beyond > 0:
            _warn([f"up to {beyond:.0%} of a lap's samples are {said}"])
        return pl.DataFrame([{"lap": n, **values} for n, values in figures.items()])

    def calibrate(
        self,
        log: Log,
        *,
        lap: str | int | Sequence[int] = "all",
        min_speed: float = 20 / 3.6,
        band_width: float = 10 / 3.6,
        min_samples: int = 100,
        quantile: float = 0.99,
        bootstrap: int = 200,
        seed: int = 0,
    ) -> Calibrated:
        """Fit one factor on λμy of both tyres to the log's lateral-acceleration envelope,
        as ``kartcli calibrate`` does (its options by the same names, SI: ``min_speed`` and
        ``band_width`` in m/s; ``lap`` ``"all"``, ``"best"``, a number or numbers).

        Raises
        ------
        InputError
            When the kart file lacks the nonlinear model's tyres.
        NotComputableError
            Fewer than two used bands, or no band whose envelope a factor in 0.3 to 3
            reaches.
        """
        from dataclasses import replace

        from kartcli.analysis import calibrate as calibrating
        from kartcli.inputs.tyre_keys import LAMBDA_MUY

        model = self.nonlinear_model
        speed, a_y, laps = calibrating.log_samples(log.source, log.chosen(lap))
        fit = calibrating.calibrate(
            model,
            speed,
            a_y,
            laps,
            min_speed=min_speed,
            band_width=band_width,
            min_samples=min_samples,
            quantile=quantile,
            resamples=bootstrap,
            seed=seed,
        )
        config = self._config
        found = calibrating.lambdas(model, fit.factor)
        tyres = {
            block: replace(tyre, coefficients=tyre.coefficients | {LAMBDA_MUY: found[block]})
            if block in found
            else tyre
            for block, tyre in config.tyres.items()
        }
        name = (config.text.get("name") or config.label) + " (calibrated)"
        calibrated = Kart(replace(config, tyres=tyres, text=config.text | {"name": name}))
        result = calibrating.rows(config.label, fit, log.source.path)
        return Calibrated(fit.factor, fit.interval, fit.interval_note, _frame(result), calibrated)

    def __repr__(self) -> str:
        return f"kartcli.Kart({self.label!r})"

    def _warn_beyond(
        self, said: str, speed: ArrayLike | None, radius: ArrayLike | None = None
    ) -> None:
        """Warn of steady turns at or above the critical speed, as the command line does."""
        from kartcli.analysis.validity import UnreachableTurns

        if speed is None:
            return
        u = np.asarray(speed, dtype=float)
        r = None
        if radius is not None:
            u, r = np.broadcast_arrays(u, np.asarray(radius, dtype=float))
        placed = np.isfinite(u)
        beyond = UnreachableTurns(said)
        beyond.add(self.label, self.model, u[placed], radius=None if r is None else r[placed])
        _warn(beyond.warnings(), stacklevel=4)

    def _warn_nonlinear(
        self, steer_angle: ArrayLike | None, lateral_acceleration: ArrayLike | None
    ) -> None:
        """Warn of steer angles (rad) and lateral accelerations (m/s²) beyond the linear range."""
        from kartcli.analysis.validity import small_angle_warnings

        def largest(value: ArrayLike | None) -> float:
            """The largest finite magnitude, as the command line takes it from its rows."""
            if value is None:
                return 0.0
            magnitude = np.abs(np.asarray(value, dtype=float))
            return float(np.max(magnitude[np.isfinite(magnitude)], initial=0.0))

        found = small_angle_warnings(
            steer_angle=largest(steer_angle), lateral_acceleration=largest(lateral_acceleration)
        )
        _warn(found, stacklevel=4)


def load(config: str | os.PathLike[str], /, **overrides: object) -> Kart:
    """A kart from a kart file, or a shipped config by name (``"reference"``).

    Parameters
    ----------
    config : str or path
        A YAML kart file, or the name of a shipped config.
    **overrides
        Kart-file keys to replace, as ``--set`` does: numbers in SI or text
        with units, e.g. ``rear_track="1150 mm"``; text starting ``+=``, ``-=`` or
        ``*=`` changes the file's value, as ``--set rear_track+=20mm`` does:
        ``rear_track="+=20 mm"``, ``mass="*=1.05"`` (``+=`` on a fraction is
        percentage points).

    Raises
    ------
    InputError
        A :class:`ValueError` naming the file, the key and what was expected.
    """
    return _checked(load_kart(os.fspath(config), overrides, via="override"))


def sweep(
    configs: str | os.PathLike[str] | Kart | Iterable[str | os.PathLike[str] | Kart],
    vary: Mapping[str, str | Sequence[float] | ArrayLike],
    figures: str | Sequence[str] | None = None,
    *,
    manoeuvre: Manoeuvre | str = Manoeuvre.CONSTANT_SPEED,
    model: str = "both",
    max_points: int | None = None,
) -> pl.DataFrame:
    """Figures over the cartesian product of ``vary``, as ``kartcli sweep`` computes them.

    Parameters
    ----------
    configs : str, path, Kart or iterable of them
        A kart file, shipped config name or :class:`Kart`, or several.
    vary : mapping
        Each variable (a numeric kart-file key, ``speed``, ``radius`` or
        ``steer_angle``) and its values: a spec as on the command line
        (``"5:40:1"``, ``"20:140:20km/h"``), or SI numbers (a sequence or an array).
    figures : str or sequence of str, optional
        A figure's name, or several; default every figure the grid allows.
    manoeuvre : Manoeuvre or str
        The manoeuvre of ``understeer_gradient`` and ``intercept``.
    model : str
        ``"kart"``, ``"ordinary"`` or ``"both"``.
    max_points : int, optional
        Refuse grids with more points per config (default 50,000,000).

    Returns
    -------
    polars.DataFrame
        The columns of the command's output: ``config``, the varied names in
        order, ``model``, then the figures, in SI; null where a figure does not exist.
    """
    from kartcli.analysis import sweep as analysis_sweep
    from kartcli.limits import MAX_POINTS

    if model not in ("kart", "ordinary", "both"):
        raise ValueError(f"unknown model {model!r}; expected 'kart', 'ordinary' or 'both'")
    limit = MAX_POINTS if max_points is None else max_points
    analysis_sweep.check_max_points(limit)  # before the axes are read against it
    axes = {name: _axis(name, values, limit) for name, values in vary.items()}
    plan = analysis_sweep.plan(
        axes,
        [figures] if isinstance(figures, str) else None if figures is None else list(figures),
        Manoeuvre.parse(manoeuvre),
        model,
        max_points=limit,
        fmt="parquet",
    )
    frame, found = analysis_sweep.frame(plan, _configs(configs))
    _warn(found)
    return cast("pl.DataFrame", frame)


def target(
    config: str | os.PathLike[str] | Kart,
    figure: str | Sequence[str],
    value: float | str | Sequence[float | str],
    adjust: str | Sequence[str],
    *,
    speed: float | str | None = None,
    radius: float | str | None = None,
    steer_angle: float | str | None = None,
    manoeuvre: Manoeuvre | str = Manoeuvre.CONSTANT_SPEED,
    within: str | Sequence[Any] | None = None,
) -> pl.DataFrame:
    """The value of a kart-file key that gives a figure a target value, as ``kartcli target``
    finds it: every solution in the key's range, nearest the current value first.

    Parameters
    ----------
    config : str, path or Kart
        A kart file, shipped config name or :class:`Kart`.
    figure : str or sequence of str
        A figure of the sweep registry (or ``understeer_gradient_ordinary``), maybe at a
        point written in (``"understeer_gradient@u=90km/h"``); several, one per key.
    value : float, str or sequence of them
        The value wanted, in SI or text with units (``"0.5 deg/g"``); one per figure.
    adjust : str or sequence of str
        The kart-file key to change; one per figure, at most three.
    speed, radius, steer_angle : float or str, optional
        The operating point of figures that need one (SI or text with units).
    manoeuvre : Manoeuvre or str
        The manoeuvre of the understeer gradient and the intercept.
    within : str, (low, high) or sequence of them, optional
        The range searched, one per key: ``"1000:1400mm"`` or ``(1.0, "1.4 m")``
        (default: the key's plausible range).

    Returns
    -------
    polars.DataFrame
        The columns of ``kartcli target --format json`` (SI): a row per key of each
        solution. No solution in the range is a :class:`kartcli.NotComputableError`.
    """
    from kartcli.analysis import target as analysis_target

    figures, keys = _listed(figure), _listed(adjust)
    values: list[float | str] = [value] if isinstance(value, str | int | float) else list(value)
    if not figures or not values or not keys:
        raise InputError("target needs a figure, a value and a key to adjust")
    if not len(figures) == len(values) == len(keys):
        raise InputError(
            f"give as many figures as values and keys to adjust (got {len(figures)} figure, "
            f"{len(values)} value, {len(keys)} adjust)"
        )
    if len(keys) > analysis_target.MAX_KEYS:
        raise InputError(f"adjust: at most {analysis_target.MAX_KEYS} keys at once")
    ranges: list[Any] = []
    if within is not None:
        one = isinstance(within, str) or (
            len(within) == 2 and all(isinstance(v, str | int | float) for v in within)
        )
        ranges = [within] if one and len(keys) == 1 else list(within)
        if len(ranges) != len(keys):
            raise InputError("within: give one range per key to adjust, in the same order")
    written = {"speed": speed, "radius": radius, "steer_angle": steer_angle}
    given = {
        "speed": None if speed is None else _scalar("speed", speed, "speed"),
        "radius": None if radius is None else _scalar("radius", radius, "length"),
        "steer_angle": None
        if steer_angle is None
        else _scalar("steer_angle", steer_angle, "angle", positive=False),
    }
    goals = analysis_target.plan(
        figures,
        values,
        Manoeuvre.parse(manoeuvre),
        given,
        written,
        warn=lambda message: _warn_user([message]),
    )
    analysis_target.check_keys(keys, nonlinear=any(g.figure.figure.nonlinear for g in goals))
    found = analysis_target.rows(_config(config), goals, keys, ranges)
    _warn_user(found.warnings)
    return _frame(found)


def montecarlo(
    configs: str | os.PathLike[str] | Kart | Iterable[str | os.PathLike[str] | Kart],
    tolerances: Mapping[str, str | float],
    *,
    samples: int = 100_000,
    seed: int | None = None,
    speed: Given = 15.0,
    distribution: str = "uniform",
    figures: str | Sequence[str] | None = None,
    model: str = "both",
) -> pl.DataFrame:
    """Statistics of the figures when kart values have tolerances, as ``kartcli montecarlo``
    gives them: each toleranced key drawn independently, invalid draws redrawn.

    Parameters
    ----------
    configs : str, path, Kart or iterable of them
        A kart file, shipped config name or :class:`Kart`, or several.
    tolerances : mapping
        Each kart-file key and its tolerance: relative or absolute text (``"±20%"``,
        ``"±15mm"``), or a number, absolute in SI.
    samples : int
        Samples per config.
    seed : int, optional
        Seed of the random streams: the same seed gives the same rows, bit for bit, with
        the same numpy; default a fresh seed each call.
    speed : float, sequence or str
        Speed(s) of K, the damping ratio and the events, m/s or text with units.
    distribution : str
        ``"uniform"`` (value ± tolerance) or ``"normal"`` (the tolerance is one std).
    figures : str or sequence of str, optional
        Figures of the sweep registry and the events ``oversteer``, ``unstable``; default
        those of the command.
    model : str
        ``"kart"``, ``"ordinary"`` or ``"both"``.

    Returns
    -------
    polars.DataFrame
        The columns of ``kartcli montecarlo --format json`` (SI): a row per config, model
        and figure.
    """
    import secrets

    from kartcli.analysis import montecarlo as analysis_montecarlo

    if not isinstance(tolerances, Mapping) or not tolerances:
        raise InputError("montecarlo needs tolerances, e.g. tolerances={'mass': '±5kg'}")
    parsed = [analysis_montecarlo.tolerance(key, spec) for key, spec in tolerances.items()]
    if seed is None:
        seed = secrets.randbelow(10**12)
    names = None if figures is None else _listed(figures)
    study = analysis_montecarlo.plan(
        parsed,
        samples,
        seed,
        _speeds(speed).tolist(),
        distribution,
        names,
        model,
        units=_written_units(speed=speed),
    )
    karts = _configs(configs)
    analysis_montecarlo.check_used(study.tolerances, karts)
    found, _ = analysis_montecarlo.rows(study, karts)
    _warn_user(found.warnings)
    return _frame(found)


def sensitivity(
    config: str | os.PathLike[str] | Kart,
    speed: float | str = 15.0,
    *,
    ramp_time: float | str = 0.1,
    lateral_acceleration: float | str | None = None,
) -> pl.DataFrame:
    """Derivative and elasticity of K, K0, u*, u_cr, the damping ratio and the yaw response
    to each parameter, analytic, as ``kartcli sensitivity`` gives them.

    Parameters
    ----------
    config : str, path or Kart
    speed : float or str
        Speed of K (constant speed), the damping ratio and the yaw response, m/s or text
        with units.
    ramp_time : float or str
        Steer ramp of the step-steer response time and overshoot, s.
    lateral_acceleration : float or str, optional
        Where on the constant-speed line K is taken, m/s² (or ``"0.4 g"``); needed for a
        clutch differential.

    Returns
    -------
    polars.DataFrame
        The columns of ``kartcli sensitivity --format json`` (SI), ranked by |elasticity|
        within each figure.
    """
    from kartcli.analysis import sensitivity as analysis_sensitivity

    at = _scalar("speed", speed, "speed")
    T = _scalar("ramp_time", ramp_time, "time", positive=False)
    if T < 0:
        raise InputError(f"ramp_time={T!r}: must not be negative (0 is an ideal step)")
    along = None
    if lateral_acceleration is not None:
        along = _scalar("lateral_acceleration", lateral_acceleration, "acceleration")
    found = analysis_sensitivity.rows(
        _config(config), at, T, along, units=_written_units(speed=speed)
    )
    _warn_user(found.warnings)
    return _frame(found)


def check(spec: str | os.PathLike[str]) -> pl.DataFrame:
    """The configs of a requirements file against its requirements, as ``kartcli check``
    judges them.

    Parameters
    ----------
    spec : str or path
        A YAML requirements file (docs/commands/check.md).

    Returns
    -------
    polars.DataFrame
        The columns of ``kartcli check --format json`` (SI): a row per config,
        requirement, model and operating point; ``passed`` says whether it meets the
        requirement (``frame["passed"].all()``: whether all hold). ``value`` and
        ``equals`` hold Python objects when yes/no figures and numbers are checked
        together.

    Raises
    ------
    InputError
        For a bad file (:class:`kartcli.analysis.requirements.SpecError`, every problem on
        its line) or a config that cannot be loaded.
    """
    from kartcli.analysis import verdicts
    from kartcli.analysis.requirements import read_spec

    parsed = read_spec(os.fspath(spec), warn=lambda message: _warn_user([message]))
    problems, karts = [], []
    for name in parsed.configs:
        try:
            karts.append(load_kart(name))
        except InputError as error:
            problems.append(str(error))
    if problems:
        raise InputError("\n".join(dict.fromkeys(problems)))
    _warn_user([w for config in karts for w in implausible(config)])
    found = verdicts.judge(parsed, distinct_labels(karts)).result
    _warn_user(found.warnings)
    return _frame(found)


def _written_units(**given: object) -> dict[str, str]:
    """The unit each operating value given as text is written in (``km/h`` of
    ``"60 km/h"``), which row names name it in, as the command line's do; none for numbers
    (SI, bare)."""
    from kartcli.inputs.values import written_unit
    from kartcli.manoeuvre import OPERATING_DIMENSIONS

    return {
        name: written_unit(value, OPERATING_DIMENSIONS[name])[0]
        for name, value in given.items()
        if isinstance(value, str)
    }


def _listed(given: str | Sequence[str]) -> list[str]:
    """One name, or several."""
    return [given] if isinstance(given, str) else list(given)


def _config(config: str | os.PathLike[str] | Kart) -> KartConfig:
    """The loaded kart file of a path, a shipped config's name or a :class:`Kart`."""
    return config.config if isinstance(config, Kart) else load(config).config


def _configs(
    configs: str | os.PathLike[str] | Kart | Iterable[str | os.PathLike[str] | Kart],
) -> list[KartConfig]:
    """One config or several, those loaded here labelled apart (two files with one stem)."""
    listed: list[str | os.PathLike[str] | Kart] = (
        [configs] if isinstance(configs, str | os.PathLike | Kart) else list(configs)
    )
    if not listed:
        raise ValueError("expected at least one config")
    named = [load(c).config for c in listed if not isinstance(c, Kart)]
    labelled = iter(distinct_labels(named))
    return [c.config if isinstance(c, Kart) else next(labelled) for c in listed]


def _axis(name: str, values: str | Sequence[float] | ArrayLike, max_points: int) -> Values:
    """One ``vary`` axis in SI: a spec with units read as the command line reads it
    (``"20:140:20km/h"``, warned of when its bare numbers are implausible), or numbers."""
    from kartcli.inputs.values import grid_axis, unknown_variable

    said = f"vary[{printable(name)!r}]"
    if isinstance(values, str):
        axis, warning = grid_axis(
            name, values, said=said, max_points=max_points, limit_option="max_points"
        )
        _warn([warning] if warning else [], stacklevel=4)
        return axis
    unknown_variable(name, said)
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{said}: expected numbers in SI or a spec such as '5:40:5'") from None


def _checked(config: KartConfig) -> Kart:
    _warn(implausible(config))
    return Kart(config)


def _warn(messages: list[str], stacklevel: int = 3) -> None:
    """Each message as a :class:`ModelWarning`, pointing ``stacklevel`` frames up."""
    for message in messages:
        warnings.warn(message, ModelWarning, stacklevel=stacklevel)


def _speed(value: object) -> ArrayLike:
    """A forward speed (m/s, or text with units) checked as the command line checks
    ``--speed``, as floats."""
    return cast("ArrayLike", _operating_value("speed", value))


def _operating(
    speed: object, radius: object, steer_angle: object, lateral_acceleration: object
) -> tuple[Any, Any, Any, Any]:
    """The operating values given (None for those not given), each in SI."""
    given = (
        ("speed", speed),
        ("radius", radius),
        ("steer_angle", steer_angle),
        ("lateral_acceleration", lateral_acceleration),
    )
    found = tuple(None if v is None else _operating_value(name, v) for name, v in given)
    return found[0], found[1], found[2], found[3]


def _operating_value(name: str, value: object) -> Any:
    """An operating value in SI: text with units read as the command line reads its options
    (``"60 km/h"``, ``"40,80km/h"``, ``"20:120:20km/h"``, a bare number in SI, warned of when
    implausible); a speed also checked finite and positive. Other names pass unchanged."""
    from kartcli.inputs.values import checked_values
    from kartcli.manoeuvre import OPERATING_DIMENSIONS

    if name not in OPERATING_DIMENSIONS:
        return value
    if isinstance(value, str):
        positive = name in ("speed", "radius")
        parsed, warning = checked_values(value, OPERATING_DIMENSIONS[name], name, positive=positive)
        _warn_user([warning] if warning else [])
        array = np.asarray(parsed, dtype=float)
        return float(array[0]) if array.size == 1 else array
    if name != "speed":
        return value
    try:
        if isinstance(value, bytes):
            raise TypeError
        speed = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            f"speed {printable(repr(value))}: expected a number or an array of numbers, m/s, "
            "or text with units"
        ) from None
    bad = ~(np.isfinite(speed) & (speed > 0))
    if bad.any():
        first = float(speed[bad].flat[0])
        raise InputError(f"speed {first!r}: every value must be a finite number greater than zero")
    return float(speed) if speed.ndim == 0 else speed


def _scalar(name: str, value: object, dimension: str, *, positive: bool = True) -> float:
    """One value of ``dimension`` in SI: a number, or text with units (``"0.1 s"``)."""
    from kartcli.inputs.values import checked_values

    if isinstance(value, str):
        parsed, warning = checked_values(value, dimension, name, positive=positive)
        _warn_user([warning] if warning else [])
        if len(parsed) != 1:
            raise InputError(f"{name}={value!r}: give one {dimension}")
        number = float(parsed[0])
    else:
        try:
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise InputError(
                f"{name}={printable(repr(value))}: expected a number in SI or text with units"
            ) from None
    if not (np.isfinite(number) and (number > 0 or not positive)):
        raise InputError(f"{name}={number!r}: must be a finite number greater than zero")
    return number


def _speeds(value: object) -> npt.NDArray[np.float64]:
    """One or more speeds, m/s, as a flat array (a number, a sequence, or text with units)."""
    return np.atleast_1d(np.asarray(_speed(value), dtype=float)).ravel()


def _warn_user(messages: list[str]) -> None:
    """Each message as a :class:`ModelWarning`, pointing at the first frame outside kartcli
    (however deep inside it the message was found)."""
    import sys

    root = os.path.dirname(os.path.abspath(__file__)) + os.sep
    frame, level = sys._getframe(0), 1
    while frame.f_back is not None and os.path.abspath(frame.f_code.co_filename).startswith(root):
        frame, level = frame.f_back, level + 1
    for message in messages:
        warnings.warn(message, ModelWarning, stacklevel=level)


def _frame(result: Result) -> pl.DataFrame:
    """A command's rows as a polars DataFrame: its columns in order, the values of its JSON
    output (SI; null where a quantity does not exist)."""
    from kartcli.interrupts import stops_deferred

    with stops_deferred():  # a signal there makes polars panic
        import polars as pl

    series = []
    for name in result.columns:
        values = [row[name] for row in result.rows]
        series.append(pl.Series(name, values, dtype=_dtype(pl, name, values), strict=False))
    return pl.DataFrame(series)


def _dtype(pl: Any, name: str, values: list[Any]) -> Any:
    """The column's polars type: text, yes/no, whole numbers, or floats; a column of yes/no
    and numbers (``check``'s ``value`` over several requirements) holds Python objects."""
    given = [v for v in values if v is not None]
    if not given:
        return pl.Utf8 if name in _TEXT_COLUMNS else pl.Float64
    if all(isinstance(v, str) for v in given):
        return pl.Utf8
    if all(isinstance(v, bool) for v in given):
        return pl.Boolean
    if any(isinstance(v, bool) for v in given):
        return pl.Object
    if name in _WHOLE_COLUMNS:
        return pl.Int64
    return pl.Float64


#: Columns of text, typed so even when every row has none (``check``'s ``note``).
_TEXT_COLUMNS = (
    *("config", "model", "figure", "parameter", "method", "requirement", "manoeuvre"),
    *("unit", "note"),
)
#: Columns of whole numbers (every other numeric column holds floats, as in JSON).
_WHOLE_COLUMNS = ("solution",)


def _placed_speed(at: Mapping[str, ArrayLike]) -> ArrayLike:
    """The speed ``u = √(a_y R)`` of a point on a constant-radius line, m/s."""
    with np.errstate(invalid="ignore"):
        return np.sqrt(np.multiply(at["lateral_acceleration"], at["radius"]))


def _array_like(value: Any) -> ArrayLike:
    """A Python float for a 0-d numpy result, the float array otherwise."""
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)


def _figure(value: Any) -> Any:
    """A Python float (or bool) for a 0-d numpy result, the array otherwise."""
    if np.ndim(value) != 0:
        return value
    return bool(value) if np.asarray(value).dtype == bool else float(value)


class Log:
    """A data-logger export read into SI (:func:`read_log`).

    Attributes
    ----------
    samples : polars.DataFrame
        A column per role found (``time`` s, ``speed`` m/s, ``lateral_acceleration``
        m/s², ``yaw_rate`` rad/s, and where present ``steering`` rad,
        ``longitudinal_acceleration`` m/s², ``latitude`` and ``longitude`` rad), in
        kartcli's signs (left turns positive), and ``lap``: the lap number of each
        sample, null outside the laps.
    info : dict
        The export's header entries as written (``Venue``, ``Vehicle``, ``Date``, …).
    channels : dict
        Role → the channel read for it, ``-`` before a flipped one.
    laps : polars.DataFrame
        A row per lap: ``lap``, ``lap_start`` and ``lap_time`` (s), ``best``.
    """

    def __init__(self, source: logs.Log) -> None:
        from kartcli.interrupts import stops_deferred

        with stops_deferred():  # a signal there makes polars panic
            import polars as pl

        self.source = source
        self.info = dict(source.info)
        self.channels = {c.role: c.spelled for c in source.channels if c.role is not None}
        lap = np.full(len(source.time), None, dtype=object)
        for each in source.laps:
            lap[source.samples(each)] = each.number
        self.samples = pl.DataFrame(dict(source.data)).with_columns(
            pl.Series("lap", lap.tolist(), dtype=pl.Int64)
        )
        best = source.best
        self.laps = pl.DataFrame(
            {
                "lap": [each.number for each in source.laps],
                "lap_start": [each.start for each in source.laps],
                "lap_time": [each.time for each in source.laps],
                "best": [each == best for each in source.laps],
            }
        )

    def chosen(self, lap: str | int | Sequence[int]) -> list[logs.Lap]:
        """The laps ``lap`` names: ``"best"``, ``"all"``, a number or numbers."""
        if isinstance(lap, str):
            if lap == "all":
                return list(self.source.laps)
            best = self.source.best
            if lap != "best" or best is None:
                raise InputError(f"lap={lap!r}: expected 'best', 'all' or lap numbers")
            return [best]
        numbers = [lap] if isinstance(lap, int) else list(lap)
        return [self.source.lap(int(n)) for n in numbers]

    def __repr__(self) -> str:
        return f"kartcli.Log({self.source.path!r}, {len(self.source.laps)} laps)"


def read_log(
    path: str | os.PathLike[str],
    /,
    *,
    channels: Mapping[str, str] | None = None,
    lap_times: Sequence[float] | None = None,
    lap_distance: float | None = None,
) -> Log:
    """Read a data-logger export (an AiM Race Studio CSV, or a CSV with a row of channel
    names; a file shipped with kartcli's examples by its name) as ``kartcli log`` does:
    ``channels`` maps roles to channel names
    (``{"yaw_rate": "-GyroZ"}``), ``lap_times`` (s) or ``lap_distance`` (m) gives the
    laps of a log without beacon markers.

    Raises
    ------
    InputError
        A line naming the file and what is wrong with it.
    """
    from pathlib import Path

    from kartcli.inputs.logs import read_log as read
    from kartcli.inputs.shipped import shipped_file

    given = Path(path)
    found = given if given.exists() else shipped_file(os.fspath(path)) or given
    return Log(read(found, channels=channels, lap_times=lap_times, lap_distance=lap_distance))
