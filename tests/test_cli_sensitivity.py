"""`kartcli sensitivity`: analytic derivatives against an independent finite difference,
and against high precision next to the critical speed."""

from __future__ import annotations

import math

import pytest

from kartcli import dynamics
from kartcli.inputs.karts import kart_from_keys, load_kart
from tests.conftest import number, read_csv

COORDINATES = (
    "mass",
    "yaw_inertia",
    "wheelbase",
    "rear_weight_fraction",
    "rear_track",
    "front_cornering_stiffness",
    "rear_cornering_stiffness",
    "rear_slip_stiffness",
)


def _figure(name: str, kart: dynamics.Kart, u: float) -> float:
    """The closed forms of docs/model.md, written out here, independent of the tool's code
    paths; the yaw-rate response from the core's step test and frequency response (the
    derivatives under test are implicit, not differences of these)."""
    if name.startswith("yaw_rate_"):
        from kartcli.dynamics import transient

        metric = name.split("@")[0].removeprefix("yaw_rate_")
        if metric in ("response_time", "overshoot"):
            delta_0 = transient.steer_for_lateral_acceleration(kart, u, 4.0)
            return float(getattr(transient.step_steer(kart, u, delta_0, 0.1).yaw_rate, metric))
        return float(getattr(transient.frequency_response(kart, u).yaw_rate, metric))
    m, J, a, b, t2, C1, C2, Cx2 = (
        float(x) for x in (kart.m, kart.J, kart.a, kart.b, kart.t2, kart.C1, kart.C2, kart.Cx2)
    )
    l = a + b  # noqa: E741
    K0 = (m / l) * (b / C1 - a / C2)
    KR = Cx2 * t2**2 / (4 * l) * (1 / C1 + 1 / C2)
    D = a * C1 - b * C2
    if name.startswith("understeer_gradient@"):
        return K0 + KR / u**2
    if name == "understeer_gradient_ordinary":
        return K0
    if name == "neutral_steer_speed":
        return math.sqrt(Cx2 * (C1 + C2) * t2**2 / (4 * m * D))
    if name == "critical_speed":
        return math.sqrt((C1 * C2 * l**2 + (C1 + C2) * Cx2 * t2**2 / 4) / (m * D))
    tr = -(C1 + C2) / (m * u) - (a**2 * C1 + b**2 * C2 + Cx2 * t2**2 / 4) / (J * u)
    det = (C1 * C2 * l**2 + (C1 + C2) * Cx2 * t2**2 / 4) / (m * J * u**2) - D / J
    return -tr / (2 * math.sqrt(det))


def _kart(values: dict[str, float]) -> dynamics.Kart:
    return kart_from_keys(**values)


@pytest.mark.parametrize("config", ["oversteer", "reference"])
def test_elasticities_match_an_independent_finite_difference(cli, config: str) -> None:
    u = 20.0
    run = cli("sensitivity", config, "--speed", "20", "-f", "csv")
    assert run.exit_code == 0
    header, rows = read_csv(run.stdout)
    assert header == ["parameter", "figure", "value", "derivative", "elasticity", "method"]
    kart = load_kart(config).kart
    base = {
        "mass": float(kart.m),
        "yaw_inertia": float(kart.J),
        "wheelbase": float(kart.l),
        "rear_weight_fraction": float(kart.rear_weight_fraction),
        "rear_track": float(kart.t2),
        "front_cornering_stiffness": float(kart.C1),
        "rear_cornering_stiffness": float(kart.C2),
        "rear_slip_stiffness": float(kart.Cx2),
    }
    checked = 0
    for row in rows:
        if row["elasticity"] == "":
            # the figure does not exist for this kart, or is zero (no overshoot)
            assert row["value"] in ("", "0.0")
            continue
        p = base[row["parameter"]]
        h = 1e-5 * p
        up = _figure(row["figure"], _kart({**base, row["parameter"]: p + h}), u)
        down = _figure(row["figure"], _kart({**base, row["parameter"]: p - h}), u)
        F = _figure(row["figure"], kart, u)
        assert number(row["value"]) == pytest.approx(F, rel=1e-12)
        expected = (up - down) / (2 * h) * p / F
        assert number(row["elasticity"]) == pytest.approx(expected, rel=1e-6, abs=1e-8)
        checked += 1
    assert checked >= (72 if config == "oversteer" else 64)


def test_sensitivity_is_ranked_and_states_its_method(cli) -> None:
    _, rows = read_csv(cli("sensitivity", "oversteer", "-f", "csv").stdout)
    by_figure: dict[str, list[dict[str, str]]] = {}
    for row in rows:
        by_figure.setdefault(row["figure"], []).append(row)
    assert list(by_figure) == [
        "understeer_gradient@u=15",
        "understeer_gradient_ordinary",
        "neutral_steer_speed",
        "critical_speed",
        "damping_ratio@u=15",
        "yaw_rate_response_time@u=15",
        "yaw_rate_overshoot@u=15",
        "yaw_rate_peak_ratio@u=15",
        "yaw_rate_phase_1hz@u=15",
        "yaw_rate_bandwidth@u=15",
    ]
    for figure, block in by_figure.items():
        assert sorted(r["parameter"] for r in block) == sorted(COORDINATES)
        magnitudes = [abs(number(r["elasticity"])) for r in block if r["elasticity"] != ""]
        assert magnitudes == sorted(magnitudes, reverse=True), figure
        assert {r["method"] for r in block} == {"analytic"}
    assert next(
        number(r["elasticity"])
        for r in by_figure["neutral_steer_speed"]
        if r["parameter"] == "rear_track"
    ) == pytest.approx(1.0, rel=1e-10)


def test_sensitivity_at_zero_slip_stiffness(cli) -> None:
    _, rows = read_csv(
        cli("sensitivity", "reference", "--set", "rear_slip_stiffness=0", "-f", "csv").stdout
    )
    cx2 = {r["figure"]: r for r in rows if r["parameter"] == "rear_slip_stiffness"}
    # a parameter at zero changes nothing in per cent, but its derivative exists:
    # dK/dCx2 = t2² (1/C1 + 1/C2) / (4 l u²) at u = 15 m/s
    assert {r["elasticity"] for r in cx2.values() if r["value"] != ""} == {"0.0"}
    kart = load_kart("reference").kart
    expected = kart.t2**2 * (1 / kart.C1 + 1 / kart.C2) / (4 * kart.l * 15.0**2)
    derivative = number(cx2["understeer_gradient@u=15"]["derivative"])
    assert derivative == pytest.approx(expected, rel=1e-14)


def test_near_the_critical_speed_every_derivative_of_the_damping_ratio_exists(cli) -> None:
    """The case of issue 11: oversteer at 36.4 m/s, 99.93 % of its critical speed, where a
    difference stencil crossed det A = 0. Against 50-digit mpmath of the closed form."""
    import mpmath

    run = cli("sensitivity", "oversteer", "--speed", "36.4", "-f", "csv")
    assert run.exit_code == 0 and run.stderr == ""
    _, rows = read_csv(run.stdout)
    zeta = {r["parameter"]: r for r in rows if r["figure"] == "damping_ratio@u=36.4"}
    assert all(r["derivative"] != "" for r in zeta.values())
    kart = load_kart("oversteer").kart
    mpmath.mp.dps = 50
    m, J, a, b, C1, C2, Cx2 = (
        mpmath.mpf(float(x)) for x in (kart.m, kart.J, kart.a, kart.b, kart.C1, kart.C2, kart.Cx2)
    )
    u = mpmath.mpf("36.4")

    def damping(t2: mpmath.mpf) -> mpmath.mpf:
        tr = -(C1 + C2) / (m * u) - (a**2 * C1 + b**2 * C2 + Cx2 * t2**2 / 4) / (J * u)
        det = (C1 * C2 * (a + b) ** 2 + (C1 + C2) * Cx2 * t2**2 / 4) / (m * J * u**2) - (
            a * C1 - b * C2
        ) / J
        return -tr / (2 * mpmath.sqrt(det))

    exact = float(mpmath.diff(damping, mpmath.mpf(float(kart.t2))))
    # -5660.884846696 when 63.16 % was read as 0.6315999999999999; so close to the critical
    # speed, the one-ulp change of the weight fraction moves it by 1.1e-12
    assert exact == pytest.approx(-5660.884846702, rel=1e-12)
    assert number(zeta["rear_track"]["derivative"]) == pytest.approx(exact, rel=1e-12)


def test_at_the_speed_of_an_unreachable_turn_sensitivity_warns(cli) -> None:
    run = cli("sensitivity", "oversteer", "--speed", "40", "-f", "csv")
    assert run.exit_code == 0
    assert run.stderr.startswith(
        "kartcli: warning: oversteer: points at or above the critical speed: 1 of 1"
    )


def test_sensitivity_takes_one_speed(cli) -> None:
    run = cli("sensitivity", "reference", "--speed", "10,20")
    assert run.exit_code == 2 and run.stderr == "kartcli: error: --speed '10,20': give one speed\n"


def test_a_differential_adds_its_own_parameters(cli) -> None:
    run = cli("sensitivity", "formula-viscous", "--speed", "20", "-f", "csv")
    assert run.exit_code == 0, run.stderr
    _, rows = read_csv(run.stdout)
    parameters = {r["parameter"] for r in rows}
    assert {"rolling_radius", "differential_viscous_coefficient"} <= parameters
    assert "differential_preload" not in parameters
    stiffer = {
        r["figure"]: number(r["derivative"])
        for r in rows
        if r["parameter"] == "differential_viscous_coefficient" and r["derivative"] != ""
    }
    # a stiffer coupling locks more: more understeer at 20 m/s
    assert stiffer["understeer_gradient@u=20"] > 0
    run = cli("sensitivity", "formula-clutch")
    assert run.exit_code == 2 and "give --lateral-acceleration" in run.stderr
    run = cli("sensitivity", "formula-clutch", "--lateral-acceleration", "3", "-f", "csv")
    assert run.exit_code == 0
    assert "differential_preload" in {r["parameter"] for r in read_csv(run.stdout)[1]}


# ---- the table in engineering units (issue 24) -----------------------------------------------


def _table_rows(text: str) -> dict[tuple[str, str], list[str]]:
    """The table's cells by (parameter, figure)."""
    rows = {}
    for line in text.splitlines():
        if line.startswith("│"):
            cells = [c.strip() for c in line.strip("│").split("│")]
            rows[cells[0], cells[1]] = cells[2:]
    return rows


#: The table unit of each (figure, parameter) pair checked, and its factor from SI, written
#: out here from the units' definitions: deg/g is (π/180) / 9.80665 rad/(m/s²), 1 mm is
#: 0.001 m, 1 % is 0.01, 1 N/deg is 180/π N/rad, 1 km/h is 1/3.6 m/s.
DEG_PER_G = 9.80665 / (math.pi / 180)
ENGINEERING = {
    ("understeer_gradient@u=60km/h", "rear_track"): ("deg/g per mm", DEG_PER_G / 1000),
    ("understeer_gradient@u=60km/h", "rear_weight_fraction"): ("deg/g per %", DEG_PER_G / 100),
    ("understeer_gradient@u=60km/h", "mass"): ("deg/g per kg", DEG_PER_G),
    ("critical_speed", "front_cornering_stiffness"): ("km/h per N/deg", 3.6 * 180 / math.pi),
    ("neutral_steer_speed", "rear_track"): ("km/h per mm", 3.6 / 1000),
    ("damping_ratio@u=60km/h", "wheelbase"): ("per mm", 1 / 1000),
    ("yaw_rate_bandwidth@u=60km/h", "front_cornering_stiffness"): ("Hz per N/deg", 180 / math.pi),
    ("yaw_rate_phase_1hz@u=60km/h", "rear_slip_stiffness"): ("deg per N", 180 / math.pi),
}


def test_the_table_shows_derivatives_in_engineering_units_and_csv_in_si(cli) -> None:
    args = ("sensitivity", "oversteer", "--speed", "60km/h")
    table = _table_rows(cli(*args).stdout)
    csv = {(r["parameter"], r["figure"]): r for r in read_csv(cli(*args, "-f", "csv").stdout)[1]}
    for (figure, parameter), (unit, factor) in ENGINEERING.items():
        value, derivative, shown_unit, elasticity, _ = table[parameter, figure]
        assert shown_unit == unit
        si = number(csv[parameter, figure]["derivative"])
        assert float(derivative) == pytest.approx(si * factor, rel=5e-4)  # 4 digits shown
        assert float(elasticity) == pytest.approx(
            number(csv[parameter, figure]["elasticity"]), 5e-4
        )
        assert si != 0  # a pair whose conversion shows
    # the values in the figure's table unit: K of oversteer at 60 km/h in deg/g, u_cr in km/h
    k_row = csv["rear_track", "understeer_gradient@u=60km/h"]
    value = table["rear_track", "understeer_gradient@u=60km/h"][0]
    assert value.endswith(" deg/g")
    assert float(value.split()[0]) == pytest.approx(number(k_row["value"]) * DEG_PER_G, rel=5e-4)
    critical = table["mass", "critical_speed"][0]
    assert critical.endswith(" km/h")
    expected = number(csv["mass", "critical_speed"]["value"]) * 3.6
    assert float(critical.split()[0]) == pytest.approx(expected, rel=5e-4)


def test_the_csv_derivative_is_si_whatever_the_speed_unit(cli) -> None:
    in_kmh = read_csv(cli("sensitivity", "oversteer", "--speed", "54km/h", "-f", "csv").stdout)[1]
    in_si = read_csv(cli("sensitivity", "oversteer", "--speed", "15", "-f", "csv").stdout)[1]
    assert [r["derivative"] for r in in_kmh] == [r["derivative"] for r in in_si]
    assert [r["value"] for r in in_kmh] == [r["value"] for r in in_si]
