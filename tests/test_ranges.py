"""Value lists and ranges from the command line (kartcli/inputs/values.py): lazy and exact."""

from __future__ import annotations

import numpy as np

from kartcli.inputs.values import LinearRange, parse_spec, parse_values


def test_a_range_stays_lazy_and_equals_its_array() -> None:
    spec = parse_spec("0.00001:100:0.00001", "speed", "--speed")
    assert isinstance(spec, LinearRange) and len(spec) == 10_000_000
    index = np.array([0, 1, 4_999_999, 9_999_999])
    assert spec.take(index).tolist() == [0.00001, 0.00002, 50.0, 100.0]


def test_written_decimals_are_kept() -> None:
    assert parse_values("0.1:0.5:0.1", "length", "x").tolist() == [0.1, 0.2, 0.3, 0.4, 0.5]
    assert parse_values("55:65:5 %", "fraction", "x").tolist() == [0.55, 0.6, 0.65]
    assert parse_values("10:0:-2.5", "length", "x").tolist() == [10, 7.5, 5, 2.5, 0]


def test_stop_off_the_grid_is_left_out() -> None:
    assert parse_values("1:10:4", "length", "x").tolist() == [1.0, 5.0, 9.0]


def test_a_single_point_range_is_its_start() -> None:
    assert parse_values("0:1e-300:1", "length", "x").tolist() == [0.0]
    assert parse_values("3:3:1", "length", "x").tolist() == [3.0]


def test_units_per_value_and_shared() -> None:
    assert parse_values("1m:3m:500mm", "length", "x").tolist() == [1, 1.5, 2, 2.5, 3]
    kmh = parse_values("36:108:36km/h", "speed", "x")
    np.testing.assert_allclose(kmh, [10, 20, 30], rtol=1e-15)
    degrees = parse_values("1,2,3 deg", "angle", "x")
    np.testing.assert_allclose(degrees, np.radians([1, 2, 3]), rtol=1e-15)
