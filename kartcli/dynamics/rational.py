"""Every handling and stability figure as a ratio of polynomials in the kart's symbols.

Each figure F of docs/model.md is algebraic in ``m, J, a, b, t2, C1, C2,
Cx2`` and the operating point: a power of it is a ratio ``N / Q`` of
polynomials, ``F^k = N / Q`` (``k = 2`` for the speeds, ``ωn`` and ``ζ``,
which are square roots). Written with ``+``, ``−`` and ``×`` only, the forms
accept floats, numpy arrays or :class:`numpy.polynomial.Polynomial` symbols:
with one symbol a polynomial in a parameter, ``N − F^k Q = 0`` is a
polynomial equation whose roots are the values of the parameter that give F
(``kartcli target``'s closed form).

The rearrangements, from docs/model.md ("The handling line", "Understeer
gradient of each manoeuvre", "Neutral-steer speed", "Yaw-rate and
lateral-acceleration gains", "Characteristic speed", "Trace and
determinant", "Critical speed", "Eigenvalues, natural frequency and damping
ratio"), with ``D = a C1 − b C2``, ``Y = a² C1 + b² C2 + Cx2 t2²/4`` and
``S = C1 C2 l² + (C1 + C2) Cx2 t2²/4``, ``P = 4 l² C1 C2 + Cx2 t2² (C1 + C2)``
(the sideslip gradient: docs/model.md, "Gradients along a curved line")::

    K0 (constant radius)  k = 1   N = −m D                      Q = l C1 C2
    KR                    k = 1   N = Cx2 t2² (C1 + C2)         Q = 4 l C1 C2
    K, constant speed u   k = 1   N = Cx2 t2² (C1 + C2) − 4 u² m D
                                                                Q = 4 u² l C1 C2
    K, constant steer     k = 1   N = −4 m l D                  Q = Cx2 t2² (C1 + C2) + 4 l² C1 C2
    intercept, speed      k = 1   N = 0                         Q = 1
    intercept, radius R   k = 1   N = Cx2 t2² (C1 + C2)         Q = 4 l C1 C2 R
    intercept, steer δ    k = 1   N = Cx2 t2² (C1 + C2) δ       Q = Cx2 t2² (C1 + C2) + 4 l² C1 C2
    dβ/da_y, speed u      k = 1   N = 4 b l C2 − 4 m a u² + Cx2 t2²
                                                                Q = 4 u² l C2
    dβ/da_y, radius       k = 1   N = −m a                      Q = l C2
    dβ/da_y, steer        k = 1   N = m (4 D b l C2 + D Cx2 t2² − a P)
                                                                Q = l C2 P
    u_cr                  k = 2   N = S                         Q = m D
    u*                    k = 2   N = Cx2 t2² (C1 + C2)         Q = 4 m D
    u_ch                  k = 2   N = 4 l² C1 C2 + Cx2 t2² (C1 + C2)
                                                                Q = −4 m D
    tr A                  k = 1   N = −(J (C1 + C2) + m Y)      Q = m J u
    det A                 k = 1   N = S − m D u²                Q = m J u²
    ωn                    k = 2   N = S − m D u²                Q = m J u²
    ζ                     k = 2   N = (J (C1 + C2) + m Y)²      Q = 4 m J (S − m D u²)
    r/δ                   k = 1   N = 4 u l C1 C2
                                  Q = 4 l² C1 C2 + Cx2 t2² (C1 + C2) − 4 m D u²
    a_y/δ                 k = 1   N = 4 u² l C1 C2              Q = as for r/δ

A figure that exists only under a condition (u* where K0 < 0, ζ where
det A > 0) satisfies its form wherever it exists; a root of the equation
may therefore be one where the figure does not exist, and is checked.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from kartcli.manoeuvre import Manoeuvre

__all__ = ["RationalForm", "Symbols", "rational_form"]

#: A float, numpy array or numpy Polynomial: anything closed under + − ×.
Term = Any


class Symbols(NamedTuple):
    """The model's symbols (docs/model.md, "Symbols and units"), SI, of any :data:`Term`."""

    m: Term
    J: Term
    a: Term
    b: Term
    t2: Term
    C1: Term
    C2: Term
    Cx2: Term


class RationalForm(NamedTuple):
    """``F ** power = numerator / denominator`` wherever the figure F exists."""

    power: int
    numerator: Term
    denominator: Term


def rational_form(
    name: str, manoeuvre: Manoeuvre, point: dict[str, float], s: Symbols
) -> RationalForm | None:
    """The rational form of a figure of :data:`kartcli.analysis.figures.FIGURES` by its name.

    Parameters
    ----------
    name : str
        A registry figure, e.g. ``"critical_speed"``.
    manoeuvre : Manoeuvre
        For ``understeer_gradient`` and ``intercept``.
    point : dict
        The operating point the figure needs: ``speed`` (m/s), ``radius`` (m)
        or ``steer_angle`` (rad).
    s : Symbols

    Returns
    -------
    RationalForm or None
        None for a figure without a form here (``stable``; the steering-wheel
        angle gradient, whose steering ratio is not a symbol here; the
        differential's ``locking_factor`` and ``lock_radius``; or one this
        module does not know). The forms are those of a locked axle (``Cx2 = 0``
        for an open one): a viscous coupling's or a clutch's figures are not
        ratios of polynomials in these symbols.
    """
    l = s.a + s.b  # noqa: E741 - the wheelbase is l in docs/model.md
    D = s.a * s.C1 - s.b * s.C2
    locked = s.Cx2 * s.t2 * s.t2 * (s.C1 + s.C2)  # 4 l C1 C2 KR
    axles = s.C1 * s.C2
    S = axles * l * l + locked * 0.25
    u = point.get("speed")
    if name == "understeer_gradient":
        if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
            return RationalForm(1, -1.0 * s.m * D, l * axles)
        if manoeuvre is Manoeuvre.CONSTANT_STEER:
            return RationalForm(1, -4.0 * s.m * l * D, locked + 4.0 * l * l * axles)
        if u is None:
            return None
        return RationalForm(1, locked - 4.0 * u * u * s.m * D, 4.0 * u * u * l * axles)
    if name == "intercept":
        if manoeuvre is Manoeuvre.CONSTANT_SPEED:
            return RationalForm(1, 0.0 * locked, 1.0 + 0.0 * locked)
        if manoeuvre is Manoeuvre.CONSTANT_RADIUS and "radius" in point:
            return RationalForm(1, locked, 4.0 * l * axles * point["radius"])
        if manoeuvre is Manoeuvre.CONSTANT_STEER and "steer_angle" in point:
            return RationalForm(1, locked * point["steer_angle"], locked + 4.0 * l * l * axles)
        return None
    if name == "sideslip_gradient":
        if manoeuvre is Manoeuvre.CONSTANT_RADIUS:
            return RationalForm(1, -1.0 * s.m * s.a, l * s.C2)
        if manoeuvre is Manoeuvre.CONSTANT_STEER:
            P = 4.0 * l * l * axles + locked
            spread = s.Cx2 * s.t2 * s.t2
            return RationalForm(
                1, s.m * (4.0 * D * s.b * l * s.C2 + D * spread - s.a * P), l * s.C2 * P
            )
        if u is None:
            return None
        return RationalForm(
            1,
            4.0 * s.b * l * s.C2 - 4.0 * s.m * s.a * u * u + s.Cx2 * s.t2 * s.t2,
            4.0 * u * u * l * s.C2,
        )
    if name == "locked_axle_coefficient":
        return RationalForm(1, locked, 4.0 * l * axles)
    if name == "critical_speed":
        return RationalForm(2, S, s.m * D)
    if name == "neutral_steer_speed":
        return RationalForm(2, locked, 4.0 * s.m * D)
    if name == "characteristic_speed":
        return RationalForm(2, 4.0 * l * l * axles + locked, -4.0 * s.m * D)
    if u is None:
        return None
    damping = s.J * (s.C1 + s.C2) + s.m * (s.a * s.a * s.C1 + s.b * s.b * s.C2 + _locked_yaw(s))
    stiffness = S - s.m * D * u * u  # m J u² det A
    steady = 4.0 * l * l * axles + locked - 4.0 * s.m * D * u * u  # 4 l C1 C2 (l + KR + K0 u²)
    forms = {
        "trace": RationalForm(1, -1.0 * damping, s.m * s.J * u),
        "determinant": RationalForm(1, stiffness, s.m * s.J * u * u),
        "natural_frequency": RationalForm(2, stiffness, s.m * s.J * u * u),
        "damping_ratio": RationalForm(2, damping * damping, 4.0 * s.m * s.J * stiffness),
        "yaw_rate_gain": RationalForm(1, 4.0 * u * l * axles, steady),
        "lateral_acceleration_gain": RationalForm(1, 4.0 * u * u * l * axles, steady),
    }
    return forms.get(name)


def _locked_yaw(s: Symbols) -> Term:
    """``Cx2 t2² / 4``, N m²: the locked axle's yaw damping (docs/model.md, "Trace and
    determinant")."""
    return s.Cx2 * s.t2 * s.t2 * 0.25
