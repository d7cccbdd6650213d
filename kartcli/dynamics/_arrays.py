"""Small helpers that keep scalars scalar and arrays arrays."""

from __future__ import annotations

import numpy as np

from kartcli.dynamics.parameters import ArrayLike


def scalar_or_array(value: ArrayLike) -> ArrayLike:
    """A Python float for a 0-d result, the float64 array otherwise."""
    array = np.asarray(value, dtype=float)
    return float(array) if array.ndim == 0 else array


def finite_or_nan(value: ArrayLike) -> ArrayLike:
    """Replace ±inf (a quantity that diverges) by NaN (one that does not exist)."""
    array = np.asarray(value, dtype=float)
    return scalar_or_array(np.where(np.isfinite(array), array, np.nan))
