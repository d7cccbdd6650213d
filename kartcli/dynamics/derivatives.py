"""Analytic derivatives of the handling and stability figures, exact up to the boundary.

Every figure comes back as :class:`Partials`: its value and its partial
derivatives with respect to the model's symbols ``m, J, a, b, t2, C1, C2,
Cx2`` and the speed ``u`` (docs/model.md, "Symbols and units"). Only a few
quantities are differentiated by hand: ``tr A``, ``det A`` and ``m J u² det A``
(docs/model.md, "Trace and determinant"), ``K0`` and ``KR`` (docs/model.md,
"The handling line") and the wheelbase ``l = a + b``; each is a polynomial or
a ratio of polynomials. Every other figure follows
from them by the chain rule; the neutral-steer and critical speeds are the
roots in u of ``K(u) = 0`` and ``m J u² det A(u) = 0`` and are differentiated
implicitly, ``du_root/dp = −(∂F/∂p) / (∂F/∂u)``. No finite difference is
taken, so ζ and ωn are as accurate next to the critical speed as det A itself,
where a difference stencil would cross ``det A = 0``.

:meth:`Partials.chain` changes variables; :func:`sensitivities` uses it to
give the derivatives in the coordinates of ``kartcli sensitivity``, where the
wheelbase and the rear weight fraction place G.

A model in which a symbol of the state matrix depends on further parameters
or on the speed (a rear slip stiffness ``λ(u) Cx2``, say) is one more
Jacobian chained into the hand-written quantities, whose ``Cx2`` partial is
then that of the effective stiffness: ``{"u": {"u": 1, "Cx2": Cx2 λ'(u)}, …}``.
The figures built on them and the implicit roots take every speed dependence
from the ``u`` partials and need no change.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Generic, TypeAlias, TypeVar, assert_never

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

from kartcli.dynamics import parameters, stability, steady_state, transient
from kartcli.dynamics.differential import axle_moment, linearised
from kartcli.dynamics.errors import OperatingPointError
from kartcli.dynamics.parameters import NEEDED, ArrayLike, Differential, Kart
from kartcli.manoeuvre import Manoeuvre

#: The variables every figure is differentiated by: the kart's symbols, its
#: differential's (rolling radius, viscous coefficient, preload) and the speed u.
SYMBOLS = ("m", "J", "a", "b", "t2", "C1", "C2", "Cx2", "R0", "c", "Tp", "u")

#: The coordinates of ``kartcli sensitivity``, as the fields and properties of
#: :class:`Kart` (kartcli.inputs.keys names their kart-file keys): G is placed by the
#: wheelbase ``l`` and the rear weight fraction ``f = a / l``.
PARAMETERS = ("m", "J", "l", "rear_weight_fraction", "t2", "C1", "C2", "Cx2")

#: A chain-rule sum whose terms cancel to within this many ulps of their summed
#: magnitudes is zero: rounding, not a derivative (dK0/dl with f held is 0, K0
#: being of degree 0 in a and b, but a ∂K0/∂a + b ∂K0/∂b rounds to ~1e-20).
_CANCELLATION_ULPS = 16

#: A scalar or an array of complex128 values: an eigenvalue, 1/s.
ComplexLike: TypeAlias = "complex | npt.NDArray[np.complex128]"

#: The value type of a figure: real, or complex for the eigenvalues.
_V = TypeVar("_V", "float | npt.NDArray[np.float64]", "complex | npt.NDArray[np.complex128]")


@dataclass(frozen=True)
class Partials(Generic[_V]):
    """A figure and its partial derivatives, in SI units.

    Attributes
    ----------
    value : float, complex or ndarray
        The figure F, in its own unit; NaN where it does not exist.
    d : Mapping[str, float, complex or ndarray]
        ``∂F/∂x`` for each variable x, in F's unit per x's unit; NaN where F
        does not exist. Every entry has the shape of ``value``.
    """

    value: _V
    d: Mapping[str, _V]

    def __getitem__(self, variable: str) -> _V:
        """``∂F/∂variable``."""
        return self.d[variable]

    def chain(self, jacobian: Mapping[str, Mapping[str, ArrayLike]]) -> Partials[_V]:
        """The same figure differentiated by new variables: the chain rule.

        Parameters
        ----------
        jacobian : Mapping[str, Mapping[str, float or ndarray]]
            For each new variable q, ``∂x/∂q`` for each old variable x that
            depends on q; the old variables not named do not depend on q.

        Returns
        -------
        Partials
            ``∂F/∂q = Σ_x (∂F/∂x)(∂x/∂q)`` for each q, in F's unit per q's unit;
            exactly 0 where the terms cancel to rounding.
        """
        d = {}
        for q, column in jacobian.items():
            terms = np.broadcast_arrays(
                *(np.asarray(self.d[x]) * np.asarray(dx) for x, dx in column.items())
            )
            total = np.sum(terms, axis=0)
            size = np.sum(np.abs(terms), axis=0)
            cancelled = np.abs(total) <= _CANCELLATION_ULPS * np.finfo(float).eps * size
            d[q] = np.where(cancelled, 0.0, total)
        return _partials(self.value, d)


def _partials(value: _V, d: Mapping[str, object]) -> Partials[_V]:
    """``Partials`` with every entry broadcast to one shape, NaN where F does not exist.

    0-d results come back as Python scalars, as elsewhere in the core.
    """
    arrays = np.broadcast_arrays(np.asarray(value), *(np.asarray(x) for x in d.values()))
    exists = ~np.isnan(arrays[0])
    value_out, *partial = (
        _scalar_or_array(np.where(exists, array, np.nan) if i else array)
        for i, array in enumerate(arrays)
    )
    return Partials(value_out, dict(zip(d, partial, strict=True)))


def _scalar_or_array(array: npt.NDArray[Any]) -> Any:
    """A Python float or complex for a 0-d array, a float64 or complex128 array otherwise."""
    kind = np.complex128 if np.iscomplexobj(array) else np.float64
    array = np.asarray(array, dtype=kind)
    return array.item() if array.ndim == 0 else array


def _by_symbol(value: ArrayLike, **nonzero: ArrayLike) -> Partials[ArrayLike]:
    """Partials over :data:`SYMBOLS`; a symbol not named has a zero partial."""
    return _partials(value, {x: nonzero.get(x, 0.0) for x in SYMBOLS})


def _combine(value: _V, *terms: tuple[object, Partials[Any]]) -> Partials[_V]:
    """The chain rule for ``F(g1, g2, …)``: ``dF = Σ (∂F/∂gi) dgi``, given ``(∂F/∂gi, gi)``."""
    variables = terms[0][1].d
    with np.errstate(divide="ignore", invalid="ignore"):
        d = {
            x: sum((np.asarray(c) * np.asarray(g.d[x]) for c, g in terms), np.zeros(()))
            for x in variables
        }
    return _partials(value, d)


def _symbols(kart: Kart) -> tuple[npt.NDArray[np.float64], ...]:
    """``m, J, a, b, t2, C1, C2, Cx2`` as float arrays."""
    return tuple(
        np.asarray(x, dtype=float)
        for x in (kart.m, kart.J, kart.a, kart.b, kart.t2, kart.C1, kart.C2, kart.Cx2)
    )


def _speed(speed: ArrayLike) -> Partials[ArrayLike]:
    """The forward speed u, m/s, as a variable: ``∂u/∂u = 1``."""
    return _by_symbol(speed, u=1.0)


# ---- the quantities differentiated by hand ----------------------------------------------


def _locked_trace(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """``tr A = −(C1 + C2)/(m u) − (a² C1 + b² C2 + Cx2 t2²/4)/(J u)``, 1/s, and its partials.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    m, J, a, b, t2, C1, C2, Cx2 = _symbols(kart)
    u = np.asarray(speed, dtype=float)
    yaw_damping = a**2 * C1 + b**2 * C2 + Cx2 * t2**2 / 4
    tr = stability.trace(kart, u)
    return _by_symbol(
        tr,
        m=(C1 + C2) / (m**2 * u),
        J=yaw_damping / (J**2 * u),
        a=-2 * a * C1 / (J * u),
        b=-2 * b * C2 / (J * u),
        t2=-Cx2 * t2 / (2 * J * u),
        C1=-1 / (m * u) - a**2 / (J * u),
        C2=-1 / (m * u) - b**2 / (J * u),
        Cx2=-(t2**2) / (4 * J * u),
        u=-np.asarray(tr) / u,
    )


def _locked_determinant(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """``det A = S / (m J u²) − (a C1 − b C2) / J``, 1/s², and its partials.

    ``S = C1 C2 l² + (C1 + C2) Cx2 t2²/4``, N². ``∂det/∂J = −det/J`` is formed
    from det itself, so that it is as accurate as det where det is small.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    m, J, a, b, t2, C1, C2, Cx2 = _symbols(kart)
    u = np.asarray(speed, dtype=float)
    l = a + b  # noqa: E741 - the wheelbase is l in docs/model.md
    S = C1 * C2 * l**2 + (C1 + C2) * Cx2 * t2**2 / 4
    mJu2 = m * J * u**2
    det = stability.determinant(kart, u)
    return _by_symbol(
        det,
        m=-S / (m * mJu2),
        J=-np.asarray(det) / J,
        a=2 * C1 * C2 * l / mJu2 - C1 / J,
        b=2 * C1 * C2 * l / mJu2 + C2 / J,
        t2=(C1 + C2) * Cx2 * t2 / (2 * mJu2),
        C1=(C2 * l**2 + Cx2 * t2**2 / 4) / mJu2 - a / J,
        C2=(C1 * l**2 + Cx2 * t2**2 / 4) / mJu2 + b / J,
        Cx2=(C1 + C2) * t2**2 / (4 * mJu2),
        u=-2 * S / (mJu2 * u),
    )


def _stability_polynomial(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """``m J u² det A = S − m (a C1 − b C2) u²``, N², whose positive root in u is u_cr.

    Free of J, so that the critical speed's J partial is exactly zero where
    ``det A``'s own, ``−det/J``, would be the rounding of det at its root.
    """
    m, _, a, b, t2, C1, C2, Cx2 = _symbols(kart)
    u = np.asarray(speed, dtype=float)
    l = a + b  # noqa: E741
    S = C1 * C2 * l**2 + (C1 + C2) * Cx2 * t2**2 / 4
    D = a * C1 - b * C2
    return _by_symbol(
        S - m * D * u**2,
        m=-D * u**2,
        a=2 * C1 * C2 * l - m * C1 * u**2,
        b=2 * C1 * C2 * l + m * C2 * u**2,
        t2=(C1 + C2) * Cx2 * t2 / 2,
        C1=C2 * l**2 + Cx2 * t2**2 / 4 - m * a * u**2,
        C2=C1 * l**2 + Cx2 * t2**2 / 4 + m * b * u**2,
        Cx2=(C1 + C2) * t2**2 / 4,
        u=-2 * m * D * u,
    )


def wheelbase(kart: Kart) -> Partials[ArrayLike]:
    """``l = a + b``, m, and its partials."""
    return _by_symbol(kart.l, a=1.0, b=1.0)


def understeer_gradient_ordinary(kart: Kart) -> Partials[ArrayLike]:
    """``K0 = (m/l)(b/C1 − a/C2)``, rad/(m/s²), and its partials (none in u)."""
    m, _, a, b, _, C1, C2, _ = _symbols(kart)
    l = a + b  # noqa: E741
    K0 = np.asarray(parameters.understeer_gradient_ordinary(kart))
    return _by_symbol(
        K0,
        m=K0 / m,
        a=-(m / C2 + K0) / l,
        b=(m / C1 - K0) / l,
        C1=-m * b / (l * C1**2),
        C2=m * a / (l * C2**2),
    )


def _locked_axle_coefficient(kart: Kart) -> Partials[ArrayLike]:
    """``KR = Cx2 t2² (1/C1 + 1/C2) / (4 l)``, rad·m, and its partials (none in u)."""
    _, _, a, b, t2, C1, C2, Cx2 = _symbols(kart)
    l = a + b  # noqa: E741
    KR = np.asarray(steady_state.locked_axle_coefficient(kart))
    return _by_symbol(
        KR,
        a=-KR / l,
        b=-KR / l,
        t2=Cx2 * t2 * (1 / C1 + 1 / C2) / (2 * l),
        C1=-Cx2 * t2**2 / (4 * l * C1**2),
        C2=-Cx2 * t2**2 / (4 * l * C2**2),
        Cx2=t2**2 * (1 / C1 + 1 / C2) / (4 * l),
    )


# ---- figures of the state matrix, by the chain rule -------------------------------------


def natural_frequency(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """``ωn = √det A``, rad/s, and its partials; NaN where ``det A ≤ 0``.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    return _natural_frequency(trace(kart, speed), determinant(kart, speed))


def _natural_frequency(tr: Partials[ArrayLike], det: Partials[ArrayLike]) -> Partials[ArrayLike]:
    omega_n = np.asarray(stability.Modes(tr.value, det.value).natural_frequency)
    return _combine(omega_n, (1 / (2 * omega_n), det))


def damping_ratio(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """``ζ = −tr A / (2 √det A)``, dimensionless, and its partials; NaN where ``det A ≤ 0``.

    ``dζ = −dtr / (2 ωn) − ζ ddet / (2 det)``: no stencil to cross ``det = 0``, so as
    accurate next to the critical speed as det itself.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    return _damping_ratio(trace(kart, speed), determinant(kart, speed))


def _damping_ratio(tr: Partials[ArrayLike], det: Partials[ArrayLike]) -> Partials[ArrayLike]:
    modes = stability.Modes(tr.value, det.value)
    omega_n = np.asarray(modes.natural_frequency)
    zeta = np.asarray(modes.damping_ratio)
    return _combine(zeta, (-1 / (2 * omega_n), tr), (-zeta / (2 * np.asarray(det.value)), det))


def eigenvalues(
    kart: Kart, speed: ArrayLike
) -> tuple[Partials[ComplexLike], Partials[ComplexLike]]:
    """The eigenvalues λ1, λ2 of A, 1/s, ordered as by :class:`stability.Modes`, and their partials.

    From ``λ1 + λ2 = tr`` and ``λ1 λ2 = det``: ``dλi = (λi dtr − ddet) / (λi − λj)``,
    NaN for the repeated root (ζ = 1), where the eigenvalues are not differentiable.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    tr, det = trace(kart, speed), determinant(kart, speed)
    modes = stability.Modes(tr.value, det.value)
    lambda_1 = np.asarray(modes.eigenvalue_1)
    lambda_2 = np.asarray(modes.eigenvalue_2)
    with np.errstate(divide="ignore", invalid="ignore"):
        split = np.where(lambda_1 != lambda_2, lambda_1 - lambda_2, np.nan)
    return (
        _combine(lambda_1, (lambda_1 / split, tr), (-1 / split, det)),
        _combine(lambda_2, (-lambda_2 / split, tr), (1 / split, det)),
    )


def _root_in_speed(root: ArrayLike, F: Partials[ArrayLike]) -> Partials[ArrayLike]:
    """The speed at which ``F(u) = 0``, differentiated implicitly.

    ``F`` is evaluated at the root; ``∂root/∂x = −(∂F/∂x) / (∂F/∂u)`` for every
    variable x but the speed, on which the root does not depend.
    """
    dF_du = np.asarray(F.d["u"])
    with np.errstate(divide="ignore", invalid="ignore"):
        d = {x: -np.asarray(dF) / dF_du for x, dF in F.d.items() if x != "u"}
    return _partials(root, {**d, "u": 0.0})


def _locked_critical_speed(kart: Kart) -> Partials[ArrayLike]:
    """Critical speed u_cr, m/s, and its partials; NaN when stable at every speed.

    The root of ``m J u² det A = 0``; the same as differentiating the closed
    form ``u_cr² = S / (m (a C1 − b C2))``.
    """
    u_cr = stability.critical_speed(kart)
    return _root_in_speed(u_cr, _stability_polynomial(kart, u_cr))


def _locked_neutral_steer_speed(kart: Kart) -> Partials[ArrayLike]:
    """Neutral-steer speed u*, m/s, and its partials; NaN where it does not exist.

    The root of the constant-speed ``K(u) = K0 + KR/u² = 0``; the same as
    differentiating the closed form ``u*² = −KR / K0``.
    """
    u_star = steady_state.neutral_steer_speed(kart)
    return _root_in_speed(
        u_star, _locked_understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, u_star)
    )


# ---- steady-state figures, by the chain rule ---------------------------------------------


def _locked_understeer_gradient(
    kart: Kart, manoeuvre: Manoeuvre | str, speed: ArrayLike | None = None
) -> Partials[ArrayLike]:
    """Understeer gradient K of a manoeuvre, rad/(m/s²), and its partials.

    Parameters
    ----------
    kart : Kart
    manoeuvre : Manoeuvre or str
        The enum or its command-line spelling: constant speed gives
        ``K0 + KR/u²``, constant radius ``K0``, constant steer ``K0 l/(KR + l)``.
    speed : float or ndarray, optional
        Forward speed u, m/s; needed for the constant-speed manoeuvre only.

    Raises
    ------
    ValueError
        For an unknown manoeuvre, or a constant-speed one without a speed.
    """
    manoeuvre = Manoeuvre.parse(manoeuvre)
    K = steady_state.understeer_gradient(kart, manoeuvre, speed)
    K0 = understeer_gradient_ordinary(kart)
    KR = _locked_axle_coefficient(kart)
    if manoeuvre is Manoeuvre.CONSTANT_SPEED:
        u = np.asarray(speed, dtype=float)
        KR_value = np.asarray(KR.value)
        return _combine(K, (1.0, K0), (1 / u**2, KR), (-2 * KR_value / u**3, _speed(u)))
    if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
        return _combine(K, (1.0, K0))
    if manoeuvre is Manoeuvre.CONSTANT_STEER:
        K0_value, KR_value = np.asarray(K0.value), np.asarray(KR.value)
        l = wheelbase(kart)  # noqa: E741
        l_value = np.asarray(l.value)
        long_wheelbase = KR_value + l_value
        return _combine(
            K,
            (l_value / long_wheelbase, K0),
            (K0_value * KR_value / long_wheelbase**2, l),
            (-K0_value * l_value / long_wheelbase**2, KR),
        )
    assert_never(manoeuvre)


def _locked_yaw_rate_gain(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """Steady-state yaw-rate gain ``r/δ = u / (l + KR + K0 u²)``, 1/s, and its partials.

    NaN at the critical speed, where the gain diverges.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    u, denominator = _steady_denominator(kart, speed)
    gain = steady_state.yaw_rate_gain(kart, u.value)
    den = np.asarray(denominator.value)
    with np.errstate(divide="ignore", invalid="ignore"):  # den = 0 at u_cr: gain NaN
        return _combine(gain, (1 / den, u), (-np.asarray(u.value) / den**2, denominator))


def _locked_lateral_acceleration_gain(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """Steady-state ``a_y/δ = u² / (l + KR + K0 u²)``, m/s² per rad, and its partials.

    NaN at the critical speed, where the gain diverges.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    u, denominator = _steady_denominator(kart, speed)
    gain = steady_state.lateral_acceleration_gain(kart, u.value)
    u_value, den = np.asarray(u.value), np.asarray(denominator.value)
    with np.errstate(divide="ignore", invalid="ignore"):  # den = 0 at u_cr: gain NaN
        return _combine(gain, (2 * u_value / den, u), (-(u_value**2) / den**2, denominator))


def _steady_denominator(
    kart: Kart, speed: ArrayLike
) -> tuple[Partials[ArrayLike], Partials[ArrayLike]]:
    """The speed and ``l + KR + K0 u²``, m, with their partials."""
    u = _speed(speed)
    l = wheelbase(kart)  # noqa: E741
    K0, KR = understeer_gradient_ordinary(kart), _locked_axle_coefficient(kart)
    u_value, K0_value = np.asarray(u.value), np.asarray(K0.value)
    denominator = _combine(
        np.asarray(l.value) + np.asarray(KR.value) + K0_value * u_value**2,
        (1.0, l),
        (1.0, KR),
        (u_value**2, K0),
        (2 * K0_value * u_value, u),
    )
    return u, denominator


def _locked_characteristic_speed(kart: Kart) -> Partials[ArrayLike]:
    """Characteristic speed ``u_ch = √((l + KR) / K0)``, m/s, and its partials; NaN unless K0 > 0.

    ``du_ch = (dl + dKR − u_ch² dK0) / (2 K0 u_ch)``.
    """
    u_ch = np.asarray(steady_state.characteristic_speed(kart))
    K0 = understeer_gradient_ordinary(kart)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = 1 / (2 * np.asarray(K0.value) * u_ch)
    return _combine(
        u_ch, (c, wheelbase(kart)), (c, _locked_axle_coefficient(kart)), (-(u_ch**2) * c, K0)
    )


# ---- transient figures: the closed forms differentiated implicitly -----------------------


def transfer_function(kart: Kart, speed: ArrayLike, output: str) -> dict[str, Partials[ArrayLike]]:
    """The coefficients of ``H(s) = (n2 s² + n1 s + n0)/(s² − tr s + det)`` (docs/model.md,
    "Transfer functions") of ``output`` (``"yaw_rate"`` or ``"lateral_acceleration"``), and
    their partials, by :data:`transient.COEFFICIENTS` name.

    With ``l = a + b``: for r, ``n2 = 0``, ``n1 = a C1/J``, ``n0 = C1 C2 l/(m J u)``; for
    a_y, ``n2 = C1/m``, ``n1 = C1 (b l C2 + Cx2 t2²/4)/(m J u)``, ``n0 = C1 C2 l/(m J)``;
    with a differential, of the linearised kart at ``speed`` (``λ(u) Cx2`` for Cx2).
    """
    if kart.differential is not Differential.LOCKED:
        jacobian = _differential_jacobian(kart, speed)
        found = transfer_function(linearised(kart, speed), speed, output)
        return {name: figure.chain(jacobian) for name, figure in found.items()}
    m, J, a, b, t2, C1, C2, Cx2 = _symbols(kart)
    u = np.asarray(speed, dtype=float)
    l = a + b  # noqa: E741
    mJu = m * J * u
    if output == "yaw_rate":
        n1 = a * C1 / J
        n0 = C1 * C2 * l / mJu
        numerator = {
            "n2": _by_symbol(0.0 * u),
            "n1": _by_symbol(n1, a=C1 / J, C1=a / J, J=-n1 / J),
            "n0": _by_symbol(
                n0, m=-n0 / m, J=-n0 / J, u=-n0 / u, a=n0 / l, b=n0 / l, C1=n0 / C1, C2=n0 / C2
            ),
        }
    elif output == "lateral_acceleration":
        n2 = C1 / m
        inner = b * l * C2 + Cx2 * t2**2 / 4
        n1 = C1 * inner / mJu
        n0 = C1 * C2 * l / (m * J)
        numerator = {
            "n2": _by_symbol(n2, C1=1 / m, m=-n2 / m),
            "n1": _by_symbol(
                n1,
                m=-n1 / m,
                J=-n1 / J,
                u=-n1 / u,
                a=C1 * b * C2 / mJu,
                b=C1 * (l + b) * C2 / mJu,
                t2=C1 * Cx2 * t2 / (2 * mJu),
                C1=n1 / C1,
                C2=C1 * b * l / mJu,
                Cx2=C1 * t2**2 / (4 * mJu),
            ),
            "n0": _by_symbol(
                n0 + 0.0 * u, m=-n0 / m, J=-n0 / J, a=n0 / l, b=n0 / l, C1=n0 / C1, C2=n0 / C2
            ),
        }
    else:
        raise ValueError(f"unknown output {output!r}; expected yaw_rate or lateral_acceleration")
    return {**numerator, "trace": trace(kart, u), "determinant": determinant(kart, u)}


def _through(
    metric: transient.CoefficientPartials, coefficients: dict[str, Partials[ArrayLike]]
) -> Partials[ArrayLike]:
    """A metric's partials by the model's symbols, from those by the coefficients (whose
    arrays are 1-D: they are put back in the shape of the coefficients)."""
    shape = np.shape(coefficients["n0"].value)

    def shaped(array: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return np.reshape(array, shape)

    terms = [(shaped(metric.d[c]), coefficients[c]) for c in transient.COEFFICIENTS]
    return _combine(shaped(metric.value), *terms)


def transient_figures(
    kart: Kart,
    speed: ArrayLike,
    ramp_time: float = transient.DEFAULT_RAMP_TIME,
    lateral_acceleration: float = transient.DEFAULT_LATERAL_ACCELERATION,
) -> dict[str, Partials[ArrayLike]]:
    """The step-steer and frequency-response figures of the registry and their partials.

    Of small perturbations, so of the linearised kart at ``speed`` for any
    differential (docs/model.md, "Differentials"), chained to the kart's own
    variables; see :func:`_locked_transient_figures`.
    """
    if kart.differential is Differential.LOCKED:
        return _locked_transient_figures(kart, speed, ramp_time, lateral_acceleration)
    jacobian = _differential_jacobian(kart, speed)
    found = _locked_transient_figures(
        linearised(kart, speed), speed, ramp_time, lateral_acceleration
    )
    return {name: figure.chain(jacobian) for name, figure in found.items()}


def _locked_transient_figures(
    kart: Kart,
    speed: ArrayLike,
    ramp_time: float = transient.DEFAULT_RAMP_TIME,
    lateral_acceleration: float = transient.DEFAULT_LATERAL_ACCELERATION,
) -> dict[str, Partials[ArrayLike]]:
    """The step-steer and frequency-response figures of the registry and their partials.

    Exact: the crossing, the peak and the roots behind each metric are differentiated
    implicitly through the transfer-function coefficients
    (:func:`transient.step_metric_partials`, :func:`transient.frequency_metric_partials`),
    which are chained to the symbols. ``tb_factor = t_peak |β_ss|`` with
    ``β_ss = a_y (n1_ay − u B2)/(u n0_ay)`` (``B2 = a C1/J``). NaN at or above the
    critical speed, where the metrics do not exist.
    """
    u = np.asarray(speed, dtype=float)
    stable = transient.has_steady_state(kart, u)
    figures: dict[str, Partials[ArrayLike]] = {}
    for output in ("yaw_rate", "lateral_acceleration"):
        coefficients = transfer_function(kart, u, output)
        tf = transient.TransferFunction(*(coefficients[c].value for c in transient.COEFFICIENTS))
        metrics = {
            **transient.step_metric_partials(tf, ramp_time),
            **transient.frequency_metric_partials(tf),
        }
        for name, metric in metrics.items():
            figure = _through(metric, coefficients)
            figures[f"{output}_{name}"] = _partials(
                np.where(stable, np.asarray(figure.value), np.nan), figure.d
            )
    # β_ss = a_y (n1_ay − u B2) / (u n0_ay): sideslip in a steady turn at a_y
    lateral = transfer_function(kart, u, "lateral_acceleration")
    yaw = transfer_function(kart, u, "yaw_rate")
    n1, n0 = np.asarray(lateral["n1"].value), np.asarray(lateral["n0"].value)
    B2 = np.asarray(yaw["n1"].value)
    beta = lateral_acceleration * (n1 - u * B2) / (u * n0)
    beta_partials = _combine(
        beta,
        (lateral_acceleration / (u * n0), lateral["n1"]),
        (-lateral_acceleration / n0, yaw["n1"]),
        (-beta / n0, lateral["n0"]),
        (-lateral_acceleration * n1 / (u**2 * n0), _speed(u)),
    )
    peak = figures["yaw_rate_peak_time"]
    peak_value = np.asarray(peak.value)
    sign = np.sign(beta)
    figures["tb_factor"] = _combine(
        peak_value * np.abs(beta), (np.abs(beta), peak), (peak_value * sign, beta_partials)
    )
    return figures


# ---- differentials: the locked kart at each speed, one Jacobian further -----------------


def _differential_jacobian(kart: Kart, speed: ArrayLike | None) -> dict[str, dict[str, ArrayLike]]:
    """``∂symbol/∂variable`` from the kart's variables to its linearised (locked) kart's at
    ``speed``, whose ``Cx2`` is the effective ``Ce = λ(u) Cx2`` (docs/model.md,
    "Differentials"); the other symbols are themselves.

    A viscous coupling: ``Ce = Cx2 u c / (u c + Q)`` with ``Q = Cx2 R0² / 4``, so
    ``∂Ce/∂Cx2 = λ²``, ``∂Ce/∂c = Cx2 u Q / (u c + Q)²``,
    ``∂Ce/∂R0 = −2 Cx2 λ (1 − λ) / R0`` and ``∂Ce/∂u = Cx2 c Q / (u c + Q)²``
    (finite at c = 0). A locked axle or a clutch with preload passes Cx2 on
    (straight running is locked), an open one nothing.
    """
    Cx2 = np.asarray(kart.Cx2, dtype=float)
    zero = 0.0 * Cx2
    d_Cx2, d_R0, d_c, d_u = zero + 1.0, zero, zero, zero
    match kart.differential:
        case Differential.OPEN:
            d_Cx2 = zero
        case Differential.CLUTCH:
            d_Cx2 = np.where(np.asarray(kart.Tp) > 0, 1.0, 0.0) + zero
        case Differential.VISCOUS:
            assert speed is not None
            u = np.asarray(speed, dtype=float)
            c, R0 = np.asarray(kart.c, dtype=float), np.asarray(kart.R0, dtype=float)
            Q = Cx2 * R0**2 / 4
            total = u * c + Q
            with np.errstate(divide="ignore", invalid="ignore"):
                factor = np.where(total > 0, u * c / total, 0.0)
                d_Cx2 = factor**2
                d_c = np.where(total > 0, Cx2 * u * Q / total**2, 0.0)
                d_R0 = -2 * Cx2 * factor * (1 - factor) / R0
                d_u = np.where(total > 0, Cx2 * c * Q / total**2, 0.0)
    jacobian: dict[str, dict[str, ArrayLike]] = {
        x: {x: 1.0} for x in ("m", "J", "a", "b", "t2", "C1", "C2")
    }
    jacobian.update(
        {
            "Cx2": {"Cx2": d_Cx2},
            "R0": {"Cx2": d_R0},
            "c": {"Cx2": d_c},
            "Tp": {"Cx2": zero},
            "u": {"u": 1.0, "Cx2": d_u},
        }
    )
    return jacobian


def _via_locked(
    kart: Kart, speed: ArrayLike | None, figure: Any, *args: Any
) -> Partials[ArrayLike]:
    """A locked kart's figure (``figure(locked, *args)``) for any differential: on the
    linearised kart at ``speed``, chained to the kart's own variables."""
    if kart.differential is Differential.LOCKED:
        return figure(kart, *args)  # type: ignore[no-any-return]
    locked = linearised(kart, speed)
    chained: Partials[ArrayLike] = figure(locked, *args).chain(_differential_jacobian(kart, speed))
    return chained


def trace(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """``tr A = −(C1 + C2)/(m u) − (a² C1 + b² C2 + Cx2 t2²/4)/(J u)``, 1/s, and its partials,
    with ``λ(u) Cx2`` for Cx2.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    return _via_locked(kart, speed, _locked_trace, speed)


def determinant(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """``det A = S / (m J u²) − (a C1 − b C2) / J``, 1/s², and its partials, with
    ``λ(u) Cx2`` for Cx2.

    ``S = C1 C2 l² + (C1 + C2) Cx2 t2²/4``, N². ``∂det/∂J = −det/J`` is formed
    from det itself, so that it is as accurate as det where det is small.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    return _via_locked(kart, speed, _locked_determinant, speed)


def locked_axle_coefficient(kart: Kart, speed: ArrayLike | None = None) -> Partials[ArrayLike]:
    """``KR = Cx2 t2² (1/C1 + 1/C2) / (4 l)``, rad·m, and its partials; of straight running at
    ``speed`` (needed for a viscous coupling, ``λ(u) KR``; a clutch is locked there)."""
    return _via_locked(kart, speed, _locked_axle_coefficient)


def yaw_rate_gain(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """Steady-state yaw-rate gain ``r/δ = u / (l + KR + K0 u²)``, 1/s, and its partials.

    NaN at the critical speed, where the gain diverges.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    return _via_locked(kart, speed, _locked_yaw_rate_gain, speed)


def lateral_acceleration_gain(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """Steady-state ``a_y/δ = u² / (l + KR + K0 u²)``, m/s² per rad, and its partials.

    NaN at the critical speed, where the gain diverges.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed u, m/s.
    """
    return _via_locked(kart, speed, _locked_lateral_acceleration_gain, speed)


def understeer_gradient(
    kart: Kart,
    manoeuvre: Manoeuvre | str,
    speed: ArrayLike | None = None,
    *,
    lateral_acceleration: ArrayLike | None = None,
) -> Partials[ArrayLike]:
    """Understeer gradient K of a manoeuvre, rad/(m/s²), and its partials.

    Parameters
    ----------
    kart : Kart
    manoeuvre : Manoeuvre or str
        The enum or its command-line spelling: constant speed gives
        ``K0 + KR/u²``, constant radius ``K0``, constant steer ``K0 l/(KR + l)``.
    speed : float or ndarray, optional
        Forward speed u, m/s; needed for the constant-speed manoeuvre, and by
        a viscous coupling in every manoeuvre (its lines bend, docs/model.md,
        "Gradients along a curved line").
    lateral_acceleration : float or ndarray, optional
        With ``speed``, the point on the line, m/s²: a clutch needs it to know
        whether the axle is locked or slipping there.

    Raises
    ------
    ValueError
        For an unknown manoeuvre, or a constant-speed one without a speed.
    OperatingPointError
        When the differential needs a point the values do not place.
    """
    manoeuvre = Manoeuvre.parse(manoeuvre)
    match kart.differential:
        case Differential.LOCKED | Differential.OPEN:
            return _via_locked(kart, None, _locked_understeer_gradient, manoeuvre, speed)
        case Differential.VISCOUS:
            if speed is None:
                why = f"of {manoeuvre.value} with a viscous differential"
                raise OperatingPointError("the understeer gradient", why, ("speed",))
            return _viscous_understeer_gradient(kart, manoeuvre, speed)
    # a clutch: the locked kart's line where it holds, the ordinary vehicle's where it slips
    if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
        return _via_locked(kart, None, _locked_understeer_gradient, manoeuvre, speed)
    if speed is None or lateral_acceleration is None:
        why = f"of {manoeuvre.value} with a clutch differential"
        raise OperatingPointError("the understeer gradient", why, ("speed", "lateral_acceleration"))
    slipping = _clutch_slips(kart, speed, lateral_acceleration)
    held = _via_locked(kart, None, _locked_understeer_gradient, manoeuvre, speed)
    free = _via_locked(kart.ordinary(), None, _locked_understeer_gradient, manoeuvre, speed)
    return _where(slipping, free, held)


def _clutch_slips(kart: Kart, speed: ArrayLike, lateral_acceleration: ArrayLike) -> Any:
    u, a_y = np.asarray(speed, dtype=float), np.asarray(lateral_acceleration, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return axle_moment(kart, u, a_y / u**2)[1]


def _where(
    condition: Any, chosen: Partials[ArrayLike], other: Partials[ArrayLike]
) -> Partials[ArrayLike]:
    """Elementwise ``chosen`` where ``condition``, else ``other``; both over the same variables."""
    return _partials(
        np.where(condition, chosen.value, other.value),
        {x: np.where(condition, chosen.d[x], other.d[x]) for x in other.d},
    )


def _locking_factor(kart: Kart, speed: ArrayLike) -> Partials[ArrayLike]:
    """A viscous coupling's ``λ = u c / (u c + Q)``, ``Q = Cx2 R0² / 4``, and its partials."""
    u = np.asarray(speed, dtype=float)
    Cx2, c, R0 = (np.asarray(x, dtype=float) for x in (kart.Cx2, kart.c, kart.R0))
    Q = Cx2 * R0**2 / 4
    total = u * c + Q
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(total > 0, u * c / total, 0.0)
        spread = np.where(total > 0, 1 / total**2, 0.0)  # ∂λ/∂(u c) = Q/total², ∂λ/∂Q = −u c/…
    return _by_symbol(
        factor,
        Cx2=-u * c * R0**2 / 4 * spread,
        R0=-u * c * Cx2 * R0 / 2 * spread,
        c=u * Q * spread,
        u=c * Q * spread,
    )


def _viscous_understeer_gradient(
    kart: Kart, manoeuvre: Manoeuvre, speed: ArrayLike
) -> Partials[ArrayLike]:
    """K of a viscous coupling's curved lines at u (docs/model.md, "Gradients along a curved
    line"): constant speed ``K0 + λ KR / u²``; constant radius ``N = K0 + KR λ′/(2u)``;
    constant steer ``l N / (l + KR (λ − u λ′/2))``; ``λ′ = λ (1 − λ) / u``; KR the spool's."""
    if manoeuvre is Manoeuvre.CONSTANT_SPEED:
        return _via_locked(kart, speed, _locked_understeer_gradient, manoeuvre, speed)
    u = _speed(speed)
    u_value = np.asarray(speed, dtype=float)
    factor = _locking_factor(kart, speed)
    lam = np.asarray(factor.value)
    slope_value = lam * (1 - lam) / u_value
    slope = _combine(slope_value, ((1 - 2 * lam) / u_value, factor), (-slope_value / u_value, u))
    K0 = understeer_gradient_ordinary(kart)
    KR = _locked_axle_coefficient(replace(kart, differential=Differential.LOCKED))
    KR_value = np.asarray(KR.value)
    N_value = np.asarray(K0.value) + KR_value * slope_value / (2 * u_value)
    N = _combine(
        N_value,
        (1.0, K0),
        (slope_value / (2 * u_value), KR),
        (KR_value / (2 * u_value), slope),
        (-KR_value * slope_value / (2 * u_value**2), u),
    )
    if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
        return N
    l = wheelbase(kart)  # noqa: E741
    l_value = np.asarray(l.value)
    share = lam - u_value * slope_value / 2
    D_value = l_value + KR_value * share
    D = _combine(
        D_value,
        (1.0, l),
        (share, KR),
        (KR_value, factor),
        (-KR_value * slope_value / 2, u),
        (-KR_value * u_value / 2, slope),
    )
    return _combine(
        l_value * N_value / D_value,
        (N_value / D_value, l),
        (l_value / D_value, N),
        (-l_value * N_value / D_value**2, D),
    )


def critical_speed(kart: Kart) -> Partials[ArrayLike]:
    """Critical speed u_cr, m/s, and its partials; NaN when stable at every speed.

    The root of ``m J u² det A = 0``; the same as differentiating the closed
    form ``u_cr² = S / (m (a C1 − b C2))``. With a viscous coupling the root
    of the same polynomial with ``λ(u) Cx2`` for Cx2, whose ``u`` partial then
    carries ``∂Ce/∂u`` too.
    """
    if kart.differential is not Differential.VISCOUS:
        return _via_locked(kart, None, _locked_critical_speed)
    u_cr = stability.critical_speed(kart)
    return _root_in_speed(u_cr, _via_locked(kart, u_cr, _stability_polynomial, u_cr))


def neutral_steer_speed(kart: Kart) -> Partials[ArrayLike]:
    """Neutral-steer speed u*, m/s, and its partials; NaN where it does not exist.

    The root of the constant-speed ``K(u) = K0 + KR/u² = 0``; the same as
    differentiating the closed form ``u*² = −KR / K0``; with a viscous
    coupling ``K0 + λ(u) KR / u²``. A clutch's is the locked kart's (small a_y).
    """
    if kart.differential is not Differential.VISCOUS:
        return _via_locked(kart, None, _locked_neutral_steer_speed)
    u_star = steady_state.neutral_steer_speed(kart)
    gradient = _via_locked(
        kart, u_star, _locked_understeer_gradient, Manoeuvre.CONSTANT_SPEED, u_star
    )
    return _root_in_speed(u_star, gradient)


def characteristic_speed(kart: Kart) -> Partials[ArrayLike]:
    """Characteristic speed ``u_ch = √((l + KR) / K0)``, m/s, and its partials; NaN unless K0 > 0.

    ``du_ch = (dl + dKR − u_ch² dK0) / (2 K0 u_ch)``. With a viscous coupling the
    root of ``H(u) = K0 u² − l − KR λ(u)²`` (KR the spool's), differentiated implicitly.
    """
    if kart.differential is not Differential.VISCOUS:
        return _via_locked(kart, None, _locked_characteristic_speed)
    u_ch = np.asarray(steady_state.characteristic_speed(kart))
    u = _speed(u_ch)
    K0 = understeer_gradient_ordinary(kart)
    KR = _locked_axle_coefficient(replace(kart, differential=Differential.LOCKED))
    factor = _locking_factor(kart, u_ch)
    lam, K0_value, KR_value = (np.asarray(x.value) for x in (factor, K0, KR))
    H = _combine(
        K0_value * u_ch**2 - np.asarray(kart.l) - KR_value * lam**2,
        (u_ch**2, K0),
        (2 * K0_value * u_ch, u),
        (-1.0, wheelbase(kart)),
        (-(lam**2), KR),
        (-2 * KR_value * lam, factor),
    )
    return _root_in_speed(u_ch, H)


# ---- the sensitivity coordinates ---------------------------------------------------------


def parameter_values(kart: Kart) -> dict[str, ArrayLike]:
    """The kart in the coordinates of :data:`PARAMETERS` and the differentials' own, SI
    (the fraction as 0–1; NaN for a differential parameter the kart has not)."""
    own = dict.fromkeys(symbol for needed in NEEDED.values() for symbol in needed)
    return {symbol: getattr(kart, symbol) for symbol in (*PARAMETERS, *own)}


#: The coordinates of each differential's own parameters, beside :data:`PARAMETERS`:
#: the symbols it needs.
DIFFERENTIAL_PARAMETERS = {kind: NEEDED.get(kind, ()) for kind in Differential}


def coordinate_jacobian(kart: Kart) -> dict[str, dict[str, ArrayLike]]:
    """``∂symbol/∂coordinate`` for :data:`PARAMETERS` and ``speed``, for :meth:`Partials.chain`.

    With ``a = f l`` and ``b = (1 − f) l``, the wheelbase with f held moves a
    and b in proportion (``∂a/∂l = a/l``, ``∂b/∂l = b/l``), and the rear weight
    fraction with l held moves G back (``∂a/∂f = l``, ``∂b/∂f = −l``).
    """
    l = kart.l  # noqa: E741
    return {
        "m": {"m": 1.0},
        "J": {"J": 1.0},
        "l": {"a": kart.a / l, "b": kart.b / l},
        "rear_weight_fraction": {"a": l, "b": -l},
        "t2": {"t2": 1.0},
        "C1": {"C1": 1.0},
        "C2": {"C2": 1.0},
        "Cx2": {"Cx2": 1.0},
        "R0": {"R0": 1.0},
        "c": {"c": 1.0},
        "Tp": {"Tp": 1.0},
        "speed": {"u": 1.0},
    }


def sensitivities(
    kart: Kart,
    speed: ArrayLike,
    parameters: tuple[str, ...] = PARAMETERS,
    *,
    lateral_acceleration: ArrayLike | None = None,
) -> dict[str, Partials[ArrayLike]]:
    """Every figure at ``speed`` with its derivatives in the sensitivity coordinates.

    Parameters
    ----------
    kart : Kart
    speed : float or ndarray
        Forward speed U, m/s, of the figures that depend on it.
    parameters : tuple of str
        Coordinates to differentiate by: any of :data:`PARAMETERS`, the
        differentials' own (:data:`DIFFERENTIAL_PARAMETERS`) and ``"speed"``.
    lateral_acceleration : float or ndarray, optional
        m/s²: with U, the point on the constant-speed and constant-steer lines,
        which a clutch differential needs (locked or slipping there).

    Returns
    -------
    dict of str to Partials
        By figure name: ``understeer_gradient`` (constant speed U),
        ``understeer_gradient_ordinary``, ``understeer_gradient_constant_steer``
        (at U for a viscous coupling), ``locked_axle_coefficient`` (of
        straight running at U), ``neutral_steer_speed``, ``critical_speed``,
        ``characteristic_speed``, ``trace``, ``determinant``,
        ``natural_frequency``, ``damping_ratio``, ``yaw_rate_gain``,
        ``lateral_acceleration_gain``; each with ``d[parameter]`` in SI units
        of the figure per SI unit of the parameter. NaN where the figure does
        not exist.

    Raises
    ------
    ValueError
        For a coordinate that is not one of the above.
    OperatingPointError
        For a clutch differential without ``lateral_acceleration``.
    """
    jacobian = coordinate_jacobian(kart)
    unknown = [p for p in parameters if p not in jacobian]
    if unknown:
        raise ValueError(
            f"unknown sensitivity parameter {unknown[0]!r}; expected one of {', '.join(jacobian)}"
        )
    tr, det = trace(kart, speed), determinant(kart, speed)
    at = {"lateral_acceleration": lateral_acceleration}
    by_symbol = {
        "understeer_gradient": understeer_gradient(kart, Manoeuvre.CONSTANT_SPEED, speed, **at),
        "understeer_gradient_ordinary": understeer_gradient_ordinary(kart),
        "understeer_gradient_constant_steer": understeer_gradient(
            kart, Manoeuvre.CONSTANT_STEER, speed, **at
        ),
        "locked_axle_coefficient": locked_axle_coefficient(kart, speed),
        "neutral_steer_speed": neutral_steer_speed(kart),
        "critical_speed": critical_speed(kart),
        "characteristic_speed": characteristic_speed(kart),
        "trace": tr,
        "determinant": det,
        "natural_frequency": _natural_frequency(tr, det),
        "damping_ratio": _damping_ratio(tr, det),
        "yaw_rate_gain": yaw_rate_gain(kart, speed),
        "lateral_acceleration_gain": lateral_acceleration_gain(kart, speed),
    }
    wanted = {p: jacobian[p] for p in parameters}
    return {name: figure.chain(wanted) for name, figure in by_symbol.items()}


def transient_sensitivities(
    kart: Kart,
    speed: ArrayLike,
    parameters: tuple[str, ...] = PARAMETERS,
    ramp_time: float = transient.DEFAULT_RAMP_TIME,
) -> dict[str, Partials[ArrayLike]]:
    """As :func:`sensitivities`, for the figures of :func:`transient_figures` at ``speed``,
    the step metrics for a steer ramp of ``ramp_time`` (s).

    Raises
    ------
    ValueError
        For a coordinate that is not one of :data:`PARAMETERS` or ``"speed"``.
    """
    jacobian = coordinate_jacobian(kart)
    unknown = [p for p in parameters if p not in jacobian]
    if unknown:
        raise ValueError(
            f"unknown sensitivity parameter {unknown[0]!r}; expected one of {', '.join(jacobian)}"
        )
    wanted = {p: jacobian[p] for p in parameters}
    figures = transient_figures(kart, speed, ramp_time)
    return {name: figure.chain(wanted) for name, figure in figures.items()}
