"""Linear tyre stiffnesses from Magic Formula coefficients, and the static loads they are taken at.

The single-track model takes each axle's tyres as linear springs in slip
(docs/model.md, "Linear lateral tyre forces" and "The locked-axle moment Mz2"):
``Fy = C α`` and ``Fx = Cx κ``. A Magic Formula tyre
``F = D sin(C atan(B s − E (B s − atan(B s))))`` has the slope ``B C D`` at zero
slip ``s``, and the Magic Formula writes that slope directly as a function of the
vertical load ``Fz``; this module evaluates it.

The forms are those of fastest-lap's ``Pacejka_standard_model``
(``src/core/tire/tire_pacejka.hpp``, which sets ``B = K / (C D)``):

- cornering stiffness ``Kyα = pKy1 Fz0′ sin(pKy4 atan(Fz / (pKy2 Fz0′)))``. This
  is ``Kyα0`` of Pacejka's MF 6.1 (Tyre and Vehicle Dynamics, 3rd ed., 2012,
  eq. 4.E25) at zero camber, so without ``pKy3`` and ``pKy5``, and with
  ``ζ3 = λKyα = 1``; MF 5.2 (PAC2002) has the constant 2 where ``pKy4`` stands.
- longitudinal slip stiffness ``Kxκ = Fz (pKx1 + pKx2 dfz) exp(pKx3 dfz)``, with
  ``dfz = (Fz − Fz0′) / Fz0′``: eq. 4.E15 there, as in MF 5.2, with ``λKxκ = 1``.
- ``Fz0′ = λFz0 Fz0``, the nominal load scaled by ``lambdaFz0``, in both.

Where fastest-lap differs from the Pacejka / MF-Tyre equations, and why it does
not change these slopes:

- It has no horizontal or vertical shifts (``SHy``, ``SVy``, ``SHx``, ``SVx``) and
  no camber, so the force is zero at zero slip and the slope there is ``K``.
- Its combined-slip weights ``cos(rC atan(rB s))`` are 1 at zero slip, so the
  combined forces have the same slopes as the pure-slip ones.
- Its lateral slip is ``λ = −vy / vx`` and ``pKy1`` is positive for a force
  along +y at positive ``λ`` (the vehicle files note "I have changed its sign"):
  ``Kyα`` here is the positive cornering stiffness of docs/model.md, whereas an
  ISO-signed MF-Tyre (``.tir``) file has a negative ``PKY1``.
- Its longitudinal slip is ``κ = ω R0 / vx − 1``; docs/model.md ("The locked-axle
  moment Mz2") takes ``κ = 1 − V / (ω2 R0)``. The two agree to first order at
  zero slip, so the stiffness per unit slip is the same.
- ``B = K / (C D)`` makes ``K`` the slope only when ``C D ≠ 0``; fastest-lap
  returns no longitudinal force at all when ``pDx1 = 0``. Callers check that.

Every function broadcasts over numpy arrays; loads in N, stiffnesses per tyre.
"""

from __future__ import annotations

import numpy as np

from kartcli.dynamics._arrays import scalar_or_array
from kartcli.dynamics.parameters import ArrayLike

__all__ = [
    "cornering_stiffness",
    "load_increment",
    "scaled_nominal_load",
    "slip_stiffness",
    "static_axle_loads",
]


def scaled_nominal_load(nominal_load: ArrayLike, lambda_Fz0: ArrayLike) -> ArrayLike:
    """The scaled nominal load ``Fz0′ = λFz0 Fz0``, N.

    Parameters
    ----------
    nominal_load : float or ndarray
        Nominal vertical load ``Fz0`` of the tyre, N.
    lambda_Fz0 : float or ndarray
        Its scaling factor ``λFz0``, dimensionless.
    """
    return scalar_or_array(np.multiply(lambda_Fz0, nominal_load))


def load_increment(vertical_load: ArrayLike, scaled_nominal: ArrayLike) -> ArrayLike:
    """The normalised load increment ``dfz = (Fz − Fz0′) / Fz0′``, dimensionless.

    Parameters
    ----------
    vertical_load : float or ndarray
        Vertical load ``Fz`` on the tyre, N.
    scaled_nominal : float or ndarray
        Scaled nominal load ``Fz0′``, N (see :func:`scaled_nominal_load`).
    """
    Fz = np.asarray(vertical_load, dtype=float)
    Fz0p = np.asarray(scaled_nominal, dtype=float)
    return scalar_or_array((Fz - Fz0p) / Fz0p)


def cornering_stiffness(
    vertical_load: ArrayLike,
    *,
    pKy1: ArrayLike,
    pKy2: ArrayLike,
    pKy4: ArrayLike,
    nominal_load: ArrayLike,
    lambda_Fz0: ArrayLike = 1.0,
) -> ArrayLike:
    """Cornering stiffness of one tyre at a vertical load, N/rad.

    ``Kyα = pKy1 Fz0′ sin(pKy4 atan(Fz / (pKy2 Fz0′)))``, the slope of the pure
    lateral Magic Formula force at zero slip angle (module docstring).

    Parameters
    ----------
    vertical_load : float or ndarray
        Vertical load ``Fz`` on the tyre, N.
    pKy1, pKy2, pKy4 : float or ndarray
        Lateral stiffness coefficients, dimensionless (``pKy1`` with
        fastest-lap's sign: positive for a positive stiffness).
    nominal_load : float or ndarray
        Nominal load ``Fz0``, N.
    lambda_Fz0 : float or ndarray, optional
        Nominal load scaling ``λFz0``, dimensionless; 1 by default.

    Returns
    -------
    float or ndarray
        ``Kyα``, N/rad, for the one tyre.
    """
    Fz = np.asarray(vertical_load, dtype=float)
    Fz0p = np.asarray(scaled_nominal_load(nominal_load, lambda_Fz0), dtype=float)
    return scalar_or_array(
        np.asarray(pKy1)
        * Fz0p
        * np.sin(np.asarray(pKy4) * np.arctan(Fz / (np.asarray(pKy2) * Fz0p)))
    )


def slip_stiffness(
    vertical_load: ArrayLike,
    *,
    pKx1: ArrayLike,
    pKx2: ArrayLike,
    pKx3: ArrayLike,
    nominal_load: ArrayLike,
    lambda_Fz0: ArrayLike = 1.0,
) -> ArrayLike:
    """Longitudinal slip stiffness of one tyre at a vertical load, N per unit slip.

    ``Kxκ = Fz (pKx1 + pKx2 dfz) exp(pKx3 dfz)``, ``dfz = (Fz − Fz0′) / Fz0′``:
    the slope of the pure longitudinal Magic Formula force at zero slip.

    Parameters
    ----------
    vertical_load : float or ndarray
        Vertical load ``Fz`` on the tyre, N.
    pKx1, pKx2, pKx3 : float or ndarray
        Longitudinal stiffness coefficients, dimensionless.
    nominal_load : float or ndarray
        Nominal load ``Fz0``, N.
    lambda_Fz0 : float or ndarray, optional
        Nominal load scaling ``λFz0``, dimensionless; 1 by default.

    Returns
    -------
    float or ndarray
        ``Kxκ``, N per unit longitudinal slip, for the one tyre.
    """
    Fz = np.asarray(vertical_load, dtype=float)
    dfz = np.asarray(load_increment(Fz, scaled_nominal_load(nominal_load, lambda_Fz0)))
    return scalar_or_array(
        Fz * (np.asarray(pKx1) + np.asarray(pKx2) * dfz) * np.exp(np.asarray(pKx3) * dfz)
    )


def static_axle_loads(
    m: ArrayLike, a: ArrayLike, b: ArrayLike, g: ArrayLike
) -> tuple[ArrayLike, ArrayLike]:
    """Static vertical loads on the front and rear axle, N (each shared by its two tyres).

    From the vertical force and pitch moment balances about G on level ground:
    ``Fz1 = m g b / l`` and ``Fz2 = m g a / l``, ``l = a + b``.

    Parameters
    ----------
    m : float or ndarray
        Mass of kart and driver, kg.
    a, b : float or ndarray
        Distance of G from the front and from the rear axle, m.
    g : float or ndarray
        Gravitational acceleration, m/s² (fastest-lap uses 9.81, ISO 80000-3
        9.80665).

    Returns
    -------
    tuple of float or ndarray
        ``(Fz1, Fz2)``, N per axle.
    """
    weight = np.multiply(m, g)
    l = np.add(a, b)  # noqa: E741 - the wheelbase is l in every textbook
    return scalar_or_array(weight * np.asarray(b) / l), scalar_or_array(weight * np.asarray(a) / l)
