"""Calibrating λμy from a log: the time beyond start-up (issue 25's target: the SSKC log,
all 15 laps, the default 200-resample bootstrap, within 10 s on the project's 2-core
machine), and where the time goes.

Timings, each the median of ``--runs`` runs after one untimed warm-up:

- ``command``: ``kartcli calibrate lot-kart-2016 --log LOG -f csv`` in a new process,
  less ``kartcli --version``'s time (start-up), both medians;
- ``fit``: :func:`kartcli.analysis.calibrate.calibrate` of the log's samples in this
  process, with the default bootstrap and with none;
- ``limit solves``: the share of ``fit`` spent in
  :func:`kartcli.dynamics.nonlinear.limit` (counted by wrapping it).

    python benchmarks/calibrate.py [--log FILE] [--runs N]

The log defaults to ``../shared/data/logs/aim-kart-sskc-2022-06-19.csv`` beside the
checkout (not shipped: 3 MB); ``sskc-laps.csv``, the shipped excerpt, is the fallback.
The interpreter running this script must be the one kartcli is installed in.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
REAL_LOG = ROOT.parent / "shared" / "data" / "logs" / "aim-kart-sskc-2022-06-19.csv"


def timed(work: object, runs: int) -> float:
    """The median wall time of ``work()`` over ``runs`` runs after one warm-up, s."""
    assert callable(work)
    work()
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log", type=Path, default=None, help="the log to calibrate from")
    parser.add_argument("--runs", type=int, default=3, help="timed runs of each")
    args = parser.parse_args()
    from kartcli.analysis import calibrate as calibrating
    from kartcli.dynamics import nonlinear
    from kartcli.inputs.karts import load_kart
    from kartcli.inputs.logs import read_log
    from kartcli.inputs.nonlinear_kart import nonlinear_kart
    from kartcli.inputs.shipped import EXAMPLES_DIR

    log_path = args.log or (REAL_LOG if REAL_LOG.exists() else EXAMPLES_DIR / "sskc-laps.csv")
    log = read_log(log_path)
    kart = nonlinear_kart(load_kart("lot-kart-2016"))
    speed, a_y, lap = calibrating.log_samples(log, log.laps)

    def fit(resamples: int = 200) -> None:
        calibrating.calibrate(kart, speed, a_y, lap, resamples=resamples)

    solving = [0.0, 0]
    original = nonlinear.limit

    def counted(*given: Any, **named: Any) -> Any:
        start = time.perf_counter()
        try:
            return original(*given, **named)
        finally:
            solving[0] += time.perf_counter() - start
            solving[1] += 1

    command = [sys.executable, "-m", "kartcli"]
    whole = [*command, "calibrate", "lot-kart-2016", "--log", str(log_path), "-f", "csv"]

    def run(argv: list[str]) -> None:
        subprocess.run(argv, check=True, capture_output=True)

    started = timed(lambda: run([*command, "--version"]), args.runs)
    total = timed(lambda: run(whole), args.runs)
    in_process = timed(fit, args.runs)
    without = timed(lambda: fit(0), args.runs)
    nonlinear.limit = counted  # type: ignore[assignment]
    try:
        start = time.perf_counter()
        fit()
        profiled = time.perf_counter() - start
    finally:
        nonlinear.limit = original  # type: ignore[assignment]
    print(f"log: {log_path.name}, {len(log.laps)} laps, {speed.size:,} samples")
    print(
        f"command: {total:6.2f} s, start-up {started:.2f} s, beyond start-up "
        f"{total - started:.2f} s (median of {args.runs})"
    )
    print(f"fit:     {in_process:6.2f} s with 200 resamples, {without:.2f} s without")
    print(
        f"limit solves: {solving[0]:.2f} s of {profiled:.2f} s ({solving[0] / profiled:.0%}), "
        f"{solving[1]} calls"
    )


if __name__ == "__main__":
    main()
