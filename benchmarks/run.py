"""kartcli's performance targets, each as a median ratio against a baseline run here.

Runs every command and its baseline alternately (so that a slow moment of the
machine hits both), takes medians of wall time, and reads each process's peak
resident memory from ``os.wait4``; the disks are synced, untimed, before each
run. Only the standard library is needed:

    python benchmarks/run.py            # 15 runs per target (sweeps 7, csv module 5)
    python benchmarks/run.py --quick    # fewer runs, for a look

Wall times on a shared virtual machine wander by 10-20 % between runs, so the
start-up targets are also counted in instructions with valgrind's callgrind
when it is installed (with a fixed hash seed the count barely moves).

The interpreter running this script must be the one kartcli is installed in.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).parent
PY = sys.executable
#: The console script a user runs, from the same environment as this interpreter.
KARTCLI = [str(Path(PY).with_name("kartcli"))]
FIGURES = "understeer_gradient,determinant,damping_ratio,natural_frequency,yaw_rate_gain"
STEP_FIGURES = ",".join(
    [
        *(
            f"{output}_{metric}"
            for output in ("yaw_rate", "lateral_acceleration")
            for metric in ("response_time", "peak_time", "overshoot")
        ),
        "tb_factor",
    ]
)
#: A TAB after a command builds that command alone, as running it does.
COMPLETION_LIMIT = 1.2


#: As a user runs it: bytecode caches written and used (some shells here turn them off).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def measure(command: list[str], env: dict[str, str] | None = None) -> tuple[float, int]:
    """Wall time (s) and peak RSS (bytes) of one run, output discarded.

    The disks are synced first, outside the timing (hyperfine's ``--prepare
    sync``): otherwise a run that leaves 120 MB to be written back slows the
    next one, which is charged for the other's I/O. ``env`` adds to the environment.
    """
    os.sync()
    start = time.perf_counter()
    process = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env={**ENV, **(env or {})}
    )
    _, status, usage = os.wait4(process.pid, 0)
    elapsed = time.perf_counter() - start
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        assert process.stderr is not None
        raise SystemExit(f"{' '.join(command)} failed: {process.stderr.read().decode()}")
    assert process.stderr is not None
    process.stderr.close()
    return elapsed, usage.ru_maxrss * 1024


def instructions(command: list[str], env: dict[str, str] | None = None) -> int | None:
    """Instructions executed by ``command`` under callgrind; None without valgrind."""
    if shutil.which("valgrind") is None:
        return None
    result = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *command],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        # a fixed hash seed: with random ones the count moves by about 2 %
        env={**ENV, **(env or {}), "PYTHONHASHSEED": "0"},
        check=True,
    )
    return int(re.findall(r"Collected : (\d+)", result.stderr)[-1])


def compare_instructions(
    command: list[str], baseline: list[str], limit: float, env: dict[str, str] | None = None
) -> bool:
    """The same comparison in instructions executed: the same count on every run."""
    ours, theirs = instructions(command, env), instructions(baseline)
    if ours is None or theirs is None:
        print("  instructions: valgrind is not installed, not counted\n")
        return True
    ratio = ours / theirs
    held = ratio <= limit
    print(
        f"  instructions {ours:,} vs {theirs:,}: ratio {ratio:.3f}  target ≤ {limit}  "
        f"{'ok' if held else 'MISSED'}\n"
    )
    return held


def compare(
    name: str,
    command: list[str],
    baseline: list[str],
    runs: int,
    limit: float | None,
    at_least: bool = False,
    baseline_runs: int = 1,
    labels: tuple[str, str] = ("kartcli", "baseline"),
    env: dict[str, str] | None = None,
) -> bool:
    """Print median times and their ratio; True when the target holds (or there is none).

    ``baseline_runs`` runs of the baseline follow each run of the command:
    more samples of a short baseline against a long command. ``labels`` name
    the two in the report; ``env`` is added to the command's environment.
    """
    ours: list[float] = []
    theirs: list[float] = []
    measure(command, env), measure(baseline)  # warm the file cache
    for _ in range(runs):
        ours.append(measure(command, env)[0])
        theirs.extend(measure(baseline)[0] for _ in range(baseline_runs))
    a, b = statistics.median(ours), statistics.median(theirs)
    ratio = a / b
    if limit is None:
        held, verdict = True, "(not a target)"
    else:
        held = ratio >= limit if at_least else ratio <= limit
        verdict = f"target {'≥' if at_least else '≤'} {limit}  {'ok' if held else 'MISSED'}"
    width = max(map(len, labels))
    print(
        f"{name}\n  {labels[0]:{width}} median {a * 1e3:8.1f} ms   (min {min(ours) * 1e3:.1f})\n"
        f"  {labels[1]:{width}} median {b * 1e3:8.1f} ms   (min {min(theirs) * 1e3:.1f})\n"
        f"  ratio {ratio:.2f}  {verdict}\n"
    )
    return held


def compare_extra(
    name: str, command: list[str], baseline: list[str], runs: int, limit: float
) -> bool:
    """Print median times and the time ``command`` takes beyond ``baseline``; True when that
    is at most ``limit`` seconds."""
    ours: list[float] = []
    theirs: list[float] = []
    measure(command), measure(baseline)  # warm the file cache
    for _ in range(runs):
        ours.append(measure(command)[0])
        theirs.append(measure(baseline)[0])
    a, b = statistics.median(ours), statistics.median(theirs)
    held = a - b <= limit
    print(
        f"{name}\n  kartcli  median {a * 1e3:8.1f} ms   (min {min(ours) * 1e3:.1f})\n"
        f"  baseline median {b * 1e3:8.1f} ms   (min {min(theirs) * 1e3:.1f})\n"
        f"  beyond the baseline {(a - b) * 1e3:.0f} ms  target ≤ {limit * 1e3:.0f} ms  "
        f"{'ok' if held else 'MISSED'}\n"
    )
    return held


#: A requirements file of 10 requirements, every figure over its operating values.
CHECK_SPEC = """\
configs: ['setup-*.yaml']
requirements:
  - {figure: stable, speed: 5:40:1, equals: true}
  - {figure: damping_ratio, speed: 5:40:1, min: 0.5}
  - {figure: natural_frequency, speed: 5:40:1, min: 1 Hz}
  - {figure: yaw_rate_gain, speed: 5:40:1, max: 100}
  - {figure: understeer_gradient, speed: 5:40:1, min: 0, max: 15 deg/g}
  - {figure: critical_speed, model: both, min: 100 km/h}
  - {figure: neutral_steer_speed, model: both, min: 60 km/h}
  - {figure: intercept, manoeuvre: constant-radius, radius: 10:50:5, max: 5 deg}
  - {figure: lateral_acceleration_gain, speed: 10:30:10, min: 0}
  - {figure: characteristic_speed, min: 50 km/h}
"""


def check_inputs(directory: Path) -> Path:
    """20 setups (the reference kart, rear track 1100-1290 mm) and :data:`CHECK_SPEC`."""
    reference = (HERE.parent / "configs" / "reference.yaml").read_text()
    for i in range(20):
        track = f"rear_track: {1100 + 10 * i} mm"
        (directory / f"setup-{i:02d}.yaml").write_text(
            reference.replace("rear_track: 1200 mm", track)
        )
    (directory / "requirements.yaml").write_text(CHECK_SPEC)
    return directory / "requirements.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="5 runs (sweeps 3) instead of 15 (7)")
    args = parser.parse_args()
    runs, sweep_runs = (5, 3) if args.quick else (15, 7)
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.platform()}, "
        f"Python {platform.python_version()}\n"
    )
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        version, bare_typer = [*KARTCLI, "--version"], [PY, "-c", "import typer"]
        results.append(
            compare(
                "1. kartcli --version  vs  python -c 'import typer'", version, bare_typer, runs, 1.2
            )
        )
        results.append(compare_instructions(version, bare_typer, 1.2))
        # The help lists every command: typer's rich help formatting is most of it
        helped = [*KARTCLI, "--help"]
        results.append(
            compare(
                "1a. kartcli --help  vs  python -c 'import typer'", helped, bare_typer, runs, 2.5
            )
        )
        results.append(compare_instructions(helped, bare_typer, 2.5))
        # What a TAB costs: completing a config after the command is named
        complete = {
            "_KARTCLI_COMPLETE": "complete_bash",
            "COMP_WORDS": "kartcli critical-speed re",
            "COMP_CWORD": "2",
        }
        tab = "1b. completion of 'kartcli critical-speed re<TAB>'  vs  python -c 'import typer'"
        completes = subprocess.run(
            KARTCLI, env={**ENV, **complete}, capture_output=True, text=True, check=False
        )
        if completes.returncode != 0:  # an installation from before completion
            print(f"{tab}\n  not measured: this kartcli has no shell completion\n")
        else:
            results.append(compare(tab, KARTCLI, bare_typer, runs, COMPLETION_LIMIT, env=complete))
            results.append(compare_instructions(KARTCLI, bare_typer, COMPLETION_LIMIT, complete))
        imports = [PY, "-c", "import typer, numpy, yaml"]
        for fmt in ("json", "csv"):
            command = [*KARTCLI, "critical-speed", "reference", "--format", fmt]
            results.append(
                compare(
                    f"2. kartcli critical-speed reference --format {fmt}  vs  "
                    "python -c 'import typer, numpy, yaml'",
                    command,
                    imports,
                    runs,
                    1.1,
                )
            )
            results.append(compare_instructions(command, imports, 1.1))
        # Not a target: kartcli skips the interpreter's teardown at exit, so this
        # shows how it compares with a script that does the same.
        compare(
            "   for reference: critical-speed --format json  vs  the same imports, then os._exit",
            [*KARTCLI, "critical-speed", "reference", "--format", "json"],
            [PY, "-c", "import typer, numpy, yaml, os; os._exit(0)"],
            runs,
            None,
        )
        check = [*KARTCLI, "check", str(check_inputs(out)), "--format", "csv"]
        results.append(
            compare_extra(
                "5. kartcli check, 10 requirements x 20 configs to CSV  vs  "
                "kartcli critical-speed reference --format csv (start-up)",
                check,
                [*KARTCLI, "critical-speed", "reference", "--format", "csv"],
                runs,
                0.25,
            )
        )
        sweep = [
            *KARTCLI,
            "sweep",
            "reference",
            "--vary",
            "speed=0.0001:100:0.0001",
            "--model",
            "kart",
            "--figures",
            FIGURES,
            "--format",
            "csv",
            "-o",
            str(out / "sweep.csv"),
        ]
        baseline = [PY, str(HERE / "baseline_sweep.py")]
        results.append(
            compare(
                "3a. sweep, 10^6 points x 5 figures to CSV  vs  numpy + polars write_csv",
                sweep,
                [*baseline, "polars", "1000000", str(out / "polars.csv")],
                sweep_runs,
                1.5,
            )
        )
        results.append(
            compare(
                "3b. the csv module writing the same rows  vs  kartcli sweep (speed-up)",
                [*baseline, "csv", "1000000", str(out / "csv.csv")],
                sweep,
                5,
                10.0,
                at_least=True,
                baseline_runs=3,  # kartcli takes 0.5 s to the csv module's 5: sample it more
                labels=("csv module", "kartcli"),
            )
        )
        # Not a target: how far the fastest writer itself is ahead of the csv module,
        # the ceiling for any tool that writes with it.
        compare(
            "   for reference: the csv module  vs  numpy + polars write_csv (speed-up)",
            [*baseline, "csv", "1000000", str(out / "csv.csv")],
            [*baseline, "polars", "1000000", str(out / "polars.csv")],
            5,
            None,
            baseline_runs=3,
            labels=("csv module", "polars"),
        )
        step = [
            *KARTCLI,
            "sweep",
            "reference",
            "--vary",
            "speed=0.001:100:0.001",
            "--model",
            "kart",
            "--figures",
            STEP_FIGURES,
            "--format",
            "csv",
            "-o",
            str(out / "step.csv"),
        ]
        # Not a target: what the step-steer figures' guarantees (first crossings, exact
        # overshoots, every regime) cost against a short script of the same closed forms.
        compare(
            "6. step-steer sweep, 10^5 points x 7 figures to CSV  vs  bare numpy + polars",
            step,
            [PY, str(HERE / "baseline_step_steer.py"), "100000", str(out / "step-baseline.csv")],
            sweep_runs,
            None,
        )
        big = [
            *KARTCLI,
            "sweep",
            "reference",
            "--vary",
            "speed=0.00001:100:0.00001",
            "--figures",
            FIGURES,
        ]
        for fmt in ("csv", "parquet"):
            elapsed, peak = measure([*big, "--format", fmt, "-o", str(out / f"big.{fmt}")])
            size = (out / f"big.{fmt}").stat().st_size
            held = peak < 300e6
            results.append(held)
            print(
                f"4. sweep, 10^7 points x 2 models x 5 figures to {fmt}: "
                f"peak RSS {peak / 1e6:.0f} MB (target < 300 MB) "
                f"{'ok' if held else 'MISSED'}; {elapsed:.1f} s, file {size / 1e6:.0f} MB\n"
            )
            (out / f"big.{fmt}").unlink()
    print(f"{sum(results)} of {len(results)} targets met")
    sys.exit(0 if all(results) else 1)


if __name__ == "__main__":
    main()
