"""kartcli as a Python library: karts from files or mappings, their figures in SI, sweeps.

Reached through the top-level package (``kartcli.load``, ``kartcli.Kart``,
``kartcli.sweep``), which imports this module only when one of them is used.
The numbers are those of the command line, computed by the same code:
``kart.critical_speed()`` equals the ``critical_speed`` of
``kartcli critical-speed --format json`` exactly. The equations are in
docs/model.md.

Warnings the command line prints on stderr are issued here as
:class:`kartcli.errors.ModelWarning`: implausible values by :func:`load`,
everything ``kartcli sweep`` warns of by :func:`sweep`, and by the figure
methods of :class:`Kart` (``turn`` aside) a speed given, or placed by a radius
and a lateral acceleration, at or above the critical speed, and steer angles or
lateral accelerations given beyond the linear range. Errors are
:class:`kartcli.errors.InputError`, a :class:`ValueError`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, NamedTuple, cast

import numpy as np

from kartcli import dynamics
from kartcli.dynamics import ArrayLike
from kartcli.errors import InputError, ModelWarning, printable
from kartcli.inputs.karts import KartConfig, distinct_labels, from_mapping, implausible, load_kart
from kartcli.manoeuvre import Manoeuvre

if TYPE_CHECKING:
    import numpy.typing as npt
    import polars as pl

    from kartcli.inputs import logs
    from kartcli.inputs.values import Values

__all__ = ["Kart", "Log", "Stability", "load", "read_log", "sweep"]


class Stability(NamedTuple):
    """The modes of straight running at a speed (SI; docs/model.md, "Stability of straight
    running"). Arrays when the speed is an array."""

    eigenvalues: npt.NDArray[np.complex128]  #: λ1, λ2 along the last axis, 1/s; λ1 the larger
    natural_frequency: ArrayLike  #: ωn = √det A, rad/s; NaN when det A ≤ 0
    damping_ratio: ArrayLike  #: ζ = −tr A / (2 ωn); above 1 when overdamped, NaN without ωn
    stable: bool | npt.NDArray[np.bool_]  #: both eigenvalues with negative real parts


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
        speed: ArrayLike | None = None,
        *,
        radius: ArrayLike | None = None,
        steer_angle: ArrayLike | None = None,
        lateral_acceleration: ArrayLike | None = None,
    ) -> ArrayLike:
        """K = d(α1 − α2)/d a_y of a manoeuvre, rad/(m/s²).

        Parameters
        ----------
        manoeuvre : Manoeuvre or str
            ``"constant-speed"`` (needs ``speed``), ``"constant-radius"`` or
            ``"constant-steer"``.
        speed : float or array, optional
            Forward speed, m/s.
        radius, steer_angle, lateral_acceleration : float or array, optional
            The point on the line (m, rad, m/s²), where a viscous or clutch
            differential bends or kinks it (docs/model.md, "Gradients along a
            curved line").

        Raises
        ------
        ValueError
            For an unknown manoeuvre, constant speed without a speed, or a
            differential that needs a point the values do not place
            (:class:`kartcli.dynamics.OperatingPointError`).
        """
        K = dynamics.understeer_gradient(
            self.model,
            manoeuvre,
            speed=None if speed is None else _speed(speed),
            radius=radius,
            steer_angle=steer_angle,
            lateral_acceleration=lateral_acceleration,
        )
        if speed is None and radius is not None and lateral_acceleration is not None:
            speed = _placed_speed({"radius": radius, "lateral_acceleration": lateral_acceleration})
        self._warn_beyond("understeer gradients", speed, radius)
        self._warn_nonlinear(steer_angle, lateral_acceleration)
        return _array_like(K)

    def turn(
        self,
        *,
        speed: ArrayLike | None = None,
        radius: ArrayLike | None = None,
        steer_angle: ArrayLike | None = None,
        lateral_acceleration: ArrayLike | None = None,
    ) -> dynamics.Turn:
        """The steady turn placed by two of speed (m/s), radius (m), steer angle (rad) and
        lateral acceleration (m/s²), every quantity in SI, as ``kartcli turn`` gives it;
        NaN where no steady turn can be held.

        Raises
        ------
        ValueError
            Unless exactly two are given.
        """
        return dynamics.turn(
            self.model,
            speed=None if speed is None else _speed(speed),
            radius=radius,
            steer_angle=steer_angle,
            lateral_acceleration=lateral_acceleration,
        )

    def intercept(
        self,
        manoeuvre: Manoeuvre | str,
        radius: ArrayLike | None = None,
        steer_angle: ArrayLike | None = None,
    ) -> ArrayLike:
        """α1 − α2 of the manoeuvre's handling line at zero lateral acceleration, rad.

        ``radius`` (m) for constant radius, ``steer_angle`` (rad) for constant steer.
        """
        found = dynamics.handling_line_intercept(
            self.model, manoeuvre, radius=radius, steer_angle=steer_angle
        )
        return _array_like(found)

    def yaw_rate_gain(self, speed: ArrayLike) -> ArrayLike:
        """Steady-state r/δ at ``speed`` (m/s), 1/s; nan at the critical speed."""
        gain = dynamics.yaw_rate_gain(self.model, _speed(speed))
        self._warn_beyond("yaw-rate gains", speed)
        return _array_like(gain)

    def lateral_acceleration_gain(self, speed: ArrayLike) -> ArrayLike:
        """Steady-state a_y/δ at ``speed`` (m/s), m/s² per rad; nan at the critical speed."""
        gain = dynamics.lateral_acceleration_gain(self.model, _speed(speed))
        self._warn_beyond("lateral-acceleration gains", speed)
        return _array_like(gain)

    def stability(self, speed: ArrayLike) -> Stability:
        """Eigenvalues, natural frequency, damping ratio and stability at ``speed`` (m/s)."""
        modes = dynamics.modes(self.model, _speed(speed))
        stable = modes.stable
        return Stability(
            eigenvalues=np.stack([modes.eigenvalue_1, modes.eigenvalue_2], axis=-1),
            natural_frequency=modes.natural_frequency,
            damping_ratio=modes.damping_ratio,
            stable=bool(stable) if np.ndim(stable) == 0 else stable,
        )

    def figure(
        self, name: str, manoeuvre: Manoeuvre | str = Manoeuvre.CONSTANT_SPEED, **at: ArrayLike
    ) -> Any:
        """Any figure of the sweep registry by name, at an operating point (``speed=15``).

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
        if "speed" in at:
            at = {**at, "speed": _speed(at["speed"])}
        found = _figure(evaluate(name, self.model, held, **at))
        if FIGURES[name].of_steady_turn(held):
            self._warn_beyond(values_of([name]), at["speed"], at.get("radius"))
        elif FIGURES[name].steady and {"radius", "lateral_acceleration"} <= at.keys():
            self._warn_beyond(values_of([name]), _placed_speed(at), at["radius"])
        self._warn_nonlinear(at.get("steer_angle"), at.get("lateral_acceleration"))
        return found

    def replay(
        self, log: Log, *, lap: str | int | Sequence[int] = "best", smooth: float = 0.3
    ) -> pl.DataFrame:
        """Logged laps driven by this kart, as ``kartcli replay`` does: every sample the
        steady turn at its speed and path curvature (speed and yaw rate smoothed over
        ``smooth`` s). A row per lap (``"best"``, ``"all"``, a lap number or numbers) with
        ``lap`` and the figures of :data:`kartcli.analysis.replay.LAP_FIGURES`, SI."""
        from kartcli.analysis import replay as replaying
        from kartcli.interrupts import stops_deferred

        with stops_deferred():  # a signal there makes polars panic
            import polars as pl

        laps = log.chosen(lap)
        samples = replaying.path(log.source, laps, smooth)
        figures = replaying.lap_figures(samples, replaying.replay(self.model, samples))
        beyond = max(values["beyond_linear_share"] for values in figures.values())
        if beyond > 0:
            _warn([f"up to {beyond:.0%} of a lap's samples are beyond the linear model's range"])
        return pl.DataFrame([{"lap": n, **values} for n, values in figures.items()])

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
    listed: list[str | os.PathLike[str] | Kart] = (
        [configs] if isinstance(configs, str | os.PathLike | Kart) else list(configs)
    )
    if not listed:
        raise ValueError("sweep needs at least one config")
    named = [load(c).config for c in listed if not isinstance(c, Kart)]
    labelled = iter(distinct_labels(named))
    karts = [c.config if isinstance(c, Kart) else next(labelled) for c in listed]
    frame, found = analysis_sweep.frame(plan, karts)
    _warn(found)
    return cast("pl.DataFrame", frame)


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
    """A forward speed (m/s) checked as the command line checks ``--speed``, as floats."""
    try:
        if isinstance(value, str | bytes):
            raise TypeError  # a number in SI, not text with units as overrides take
        speed = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            f"speed {printable(repr(value))}: expected a number or an array of numbers, m/s"
        ) from None
    bad = ~(np.isfinite(speed) & (speed > 0))
    if bad.any():
        first = float(speed[bad].flat[0])
        raise InputError(f"speed {first!r}: every value must be a finite number greater than zero")
    return float(speed) if speed.ndim == 0 else speed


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
