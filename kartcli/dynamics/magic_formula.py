"""Magic Formula tyre forces at any slip, for the nonlinear steady state.

The forms are fastest-lap's ``Pacejka_standard_model``
(``src/core/tire/tire_pacejka.hpp``), as :mod:`kartcli.dynamics.tyres` takes their
slopes at zero slip (docs/model.md, "Nonlinear steady state", "Tyres"). With
``Fz0′ = λFz0 Fz0`` and ``dfz = (Fz − Fz0′) / Fz0′``:

- pure longitudinal slip ``κ``:
  ``Fx0 = pDx1 Fz sin(pCx1 atan(Bx κ − pEx1 (Bx κ − atan(Bx κ))))``,
  ``Bx = Kxκ / (pCx1 pDx1 Fz)``, ``Kxκ = Fz (pKx1 + pKx2 dfz) exp(pKx3 dfz)``;
- pure lateral slip ``α``:
  ``Fy0 = Dy sin(pCy1 atan(By α − pEy1 (By α − atan(By α))))``,
  ``Dy = pDy1 λμy Fz``, ``By = Kyα / (pCy1 Dy)``,
  ``Kyα = pKy1 Fz0′ sin(pKy4 atan(Fz / (Fz0′ pKy2)))``;
- combined slip: ``Fx = cos(rCx1 atan(rBx1 α)) Fx0``,
  ``Fy = cos(rCy1 atan(rBy1 κ)) Fy0``;
- a tyre with ``Fz ≤ 0`` is off the ground and carries no force.

``λμy`` (``lambda_muy``) scales the peak lateral friction and leaves ``Kyα``, so
the cornering stiffness and every linear figure, alone. A tyre with
``pDx1 = 0`` (fastest-lap's front tyres, "only lateral") has no longitudinal
force, as in fastest-lap.

The functions are written with numpy's elementwise operations only, and are
analytic in the slips and the load away from ``Fz = 0``, so that they accept
complex arguments: :mod:`kartcli.dynamics.nonlinear` differentiates them by
the complex step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from kartcli.dynamics.parameters import ArrayLike

__all__ = ["MagicFormulaTyre"]


@dataclass(frozen=True)
class MagicFormulaTyre:
    """One tyre's Magic Formula coefficients (fastest-lap's signs, dimensionless but
    ``nominal_load`` in N). Every field may be a float or an array that broadcasts
    against the loads and slips, so that one tyre stands for a grid of tyres.

    Parameters
    ----------
    nominal_load : float or ndarray
        Nominal vertical load ``Fz0``, N.
    pCy1, pDy1, pEy1 : float or ndarray
        Lateral shape, peak friction and curvature factors.
    pKy1, pKy2, pKy4 : float or ndarray
        Lateral cornering stiffness coefficients (``pKy1`` positive).
    pCx1, pDx1, pEx1, pKx1, pKx2, pKx3 : float or ndarray, optional
        Longitudinal factors; ``pDx1 = 0`` (the default) means no longitudinal force.
    rBx1, rCx1, rBy1, rCy1 : float or ndarray, optional
        Combined-slip weights; zero (the default) leaves the pure-slip force.
    lambda_Fz0 : float or ndarray, optional
        Nominal load scaling ``λFz0``; 1 by default.
    lambda_muy : float or ndarray, optional
        Peak lateral friction scaling ``λμy``; 1 by default.
    """

    nominal_load: ArrayLike
    pCy1: ArrayLike
    pDy1: ArrayLike
    pEy1: ArrayLike
    pKy1: ArrayLike
    pKy2: ArrayLike
    pKy4: ArrayLike
    pCx1: ArrayLike = 0.0
    pDx1: ArrayLike = 0.0
    pEx1: ArrayLike = 0.0
    pKx1: ArrayLike = 0.0
    pKx2: ArrayLike = 0.0
    pKx3: ArrayLike = 0.0
    rBx1: ArrayLike = 0.0
    rCx1: ArrayLike = 0.0
    rBy1: ArrayLike = 0.0
    rCy1: ArrayLike = 0.0
    lambda_Fz0: ArrayLike = 1.0
    lambda_muy: ArrayLike = 1.0

    def cornering_stiffness(self, Fz: Any) -> Any:
        """``Kyα`` at the load ``Fz`` (N), N/rad: the slope of ``Fy`` at zero slip."""
        Fz0p = np.multiply(self.lambda_Fz0, self.nominal_load)
        return self.pKy1 * Fz0p * np.sin(self.pKy4 * np.arctan(Fz / (Fz0p * self.pKy2)))

    def slip_stiffness(self, Fz: Any) -> Any:
        """``Kxκ`` at the load ``Fz`` (N), N per unit slip: the slope of ``Fx`` at zero slip."""
        Fz0p = np.multiply(self.lambda_Fz0, self.nominal_load)
        dfz = (Fz - Fz0p) / Fz0p
        return Fz * (self.pKx1 + self.pKx2 * dfz) * np.exp(self.pKx3 * dfz)

    def forces(self, Fz: Any, alpha: Any, kappa: Any) -> tuple[Any, Any]:
        """The tyre's longitudinal and lateral force ``(Fx, Fy)``, N, in its own axes.

        Parameters
        ----------
        Fz : float or ndarray (real or complex)
            Vertical load, N; at or below zero the tyre carries nothing.
        alpha : float or ndarray
            Slip angle, rad; positive gives a positive (leftward) force.
        kappa : float or ndarray
            Longitudinal slip ``ω R0 / Vx − 1``; positive drives.
        """
        on_ground = np.real(Fz) > 0
        # a lifted tyre is evaluated at a nominal load, then its force is zeroed
        load = np.where(on_ground, Fz, np.multiply(self.lambda_Fz0, self.nominal_load))
        Dy = self.pDy1 * self.lambda_muy * load
        By = self.cornering_stiffness(load) / (self.pCy1 * Dy)
        Fy0 = Dy * _shape(self.pCy1, self.pEy1, By * alpha)
        has_x = np.asarray(self.pDx1 * self.pCx1) != 0
        Dx = np.where(has_x, self.pDx1 * load, 1.0)
        Cx = np.where(has_x, self.pCx1, 1.0)
        Bx = self.slip_stiffness(load) / (Cx * Dx)
        Fx0 = np.where(has_x, Dx * _shape(Cx, self.pEx1, Bx * kappa), 0.0)
        Fx = np.cos(self.rCx1 * np.arctan(self.rBx1 * alpha)) * Fx0
        Fy = np.cos(self.rCy1 * np.arctan(self.rBy1 * kappa)) * Fy0
        return np.where(on_ground, Fx, 0.0), np.where(on_ground, Fy, 0.0)


def _shape(C: Any, E: Any, Bs: Any) -> Any:
    """``sin(C atan(B s − E (B s − atan(B s))))``: the Magic Formula's curve."""
    return np.sin(C * np.arctan(Bs - E * (Bs - np.arctan(Bs))))
