"""`kartcli stability`: eigenvalues per speed and the --check gate."""

from __future__ import annotations

import numpy as np

from kartcli import dynamics
from kartcli.inputs.karts import SHIPPED_DIR, load_kart
from tests.conftest import number, read_csv, table_headers

COLUMNS = [
    "config",
    "model",
    "speed",
    "trace",
    "determinant",
    "eigenvalue_1_re",
    "eigenvalue_1_im",
    "eigenvalue_2_re",
    "eigenvalue_2_im",
    "natural_frequency",
    "damping_ratio",
    "stable",
]


def test_csv_matches_numpy_eigenvalues_of_the_state_matrix(cli) -> None:
    run = cli("stability", "oversteer", "--speed", "5:40:5", "-f", "csv")
    assert run.exit_code == 0
    header, rows = read_csv(run.stdout)
    assert header == COLUMNS
    assert [number(r["speed"]) for r in rows[::2]] == [5.0, 10, 15, 20, 25, 30, 35, 40]
    kart = load_kart("oversteer").kart
    for row in rows:
        vehicle = kart if row["model"] == "kart" else kart.ordinary()
        A = dynamics.state_matrix(vehicle, number(row["speed"]))
        expected = sorted(np.linalg.eigvals(A), key=lambda z: -z.real)
        got = [
            complex(number(row["eigenvalue_1_re"]), number(row["eigenvalue_1_im"])),
            complex(number(row["eigenvalue_2_re"]), number(row["eigenvalue_2_im"])),
        ]
        np.testing.assert_allclose(got, expected, rtol=1e-9)
        assert row["stable"] == ("true" if max(z.real for z in expected) < 0 else "false")
        if row["stable"] == "false":
            assert row["natural_frequency"] == "" and row["damping_ratio"] == ""
    by_model = {m: [r["stable"] for r in rows if r["model"] == m] for m in ("kart", "ordinary")}
    assert by_model["kart"] == ["true"] * 7 + ["false"]  # u_cr = 36.4 m/s
    assert by_model["ordinary"] == ["true"] * 5 + ["false"] * 3  # u_cr = 29.9 m/s


def test_default_speed_range_and_table(cli) -> None:
    run = cli("stability", "reference")
    assert run.exit_code == 0
    headers = table_headers(run.stdout)
    assert "natural frequency Hz" in headers and "speed km/h" in headers
    assert run.stdout.count("│ reference │ kart ") == 8


def test_check_passes_below_and_fails_above_the_critical_speed(cli) -> None:
    ok = cli("stability", "oversteer", "--speed", "30", "--check", "-f", "csv")
    assert ok.exit_code == 0 and ok.stderr == ""
    bad = cli("stability", "oversteer", "--speed", "30,40", "--check", "-f", "csv")
    assert bad.exit_code == 4
    assert bad.stderr == "kartcli: error: --check: the kart is unstable: oversteer at 40 m/s\n"
    assert bad.stdout == ok.stdout + bad.stdout[len(ok.stdout) :]  # the data is still printed
    assert len(read_csv(bad.stdout)[1]) == 4


def test_check_annotates_each_unstable_config_on_github(cli, tmp_path, monkeypatch) -> None:
    """Each config unstable at a speed given is an ``::error`` on its own file, named
    relative to the checkout; a stable one is not, and outside GitHub Actions none is."""
    tail = tmp_path / "tail.yaml"
    tail.write_text((SHIPPED_DIR / "oversteer.yaml").read_text())
    args = ("stability", "reference", str(tail), "oversteer", "--speed", "120:150:10km/h")
    quiet = cli(*args, "--check", "-f", "csv")
    assert quiet.exit_code == 4 and "::" not in quiet.stderr
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    monkeypatch.setenv("GITHUB_WORKSPACE", str(SHIPPED_DIR.parent))
    run = cli(*args, "--check", "-f", "csv")
    # oversteer's critical speed, 131.1 km/h: unstable at the speeds given above it
    u_cr = float(dynamics.critical_speed(load_kart("oversteer").kart)) * 3.6
    assert 130 < u_cr < 140
    assert run.exit_code == 4
    assert run.stderr == (
        f"::error file={tail},title=kartcli stability --check::tail is unstable at 140, 150 km/h\n"
        f"::error file={SHIPPED_DIR.name}/oversteer.yaml,title=kartcli stability --check::"
        "oversteer is unstable at 140, 150 km/h\n"
        "kartcli: error: --check: the kart is unstable: tail at 140, 150 km/h; oversteer at 140, "
        "150 km/h\n"
    )
    assert cli(*args, "-f", "csv").stderr == ""  # no gate, nothing to annotate


def test_overdamped_roots_are_two_real_eigenvalues(cli) -> None:
    _, rows = read_csv(cli("stability", "reference", "--speed", "10", "-f", "csv").stdout)
    kart = rows[0]
    assert kart["eigenvalue_1_im"] == kart["eigenvalue_2_im"] == "0.0"
    assert number(kart["damping_ratio"]) > 1
    assert number(kart["eigenvalue_1_re"]) != number(kart["eigenvalue_2_re"])


def test_bad_speed_range(cli) -> None:
    run = cli("stability", "reference", "--speed", "40:5:5")
    assert run.exit_code == 2 and run.stdout == ""
    assert run.stderr == (
        "kartcli: error: --speed '40:5:5': the step 5 goes away from STOP; use a negative step\n"
    )
