"""Calibrating λμy from a log: the time beyond start-up (issue 25's target: the SSKC log,
all 15 laps, the default 200-resample bootstrap, within 10 s on the project's 2-core
machine), and where the time goes.

Timings, each the median of ``--runs`` runs after one untimed warm-up:

- ``command``: ``kartcli calibrate lot-kart-2016 --log LOG -f csv`` in a new process,
  less ``kartcli --version``'s time (start-up), both medians;
- ``fit``: :func:`kartcli.analysis.calibrate.calibrate` of the log's samples in this
  process, with the default bootstrap and with none;
- ``limit solves``: the share of ``fit`` spent in
  :func:`kartcli.dynamics.nonlinear.limit` (counted by wrapping it), call by call.

Beside each wall time the CPU time (user + system) is printed: on a machine shared with
other work the wall time is the CPU time plus the waiting.

    python benchmarks/calibrate.py [--log FILE] [--runs N]

The log defaults to ``../shared/data/logs/aim-kart-sskc-2022-06-19.csv`` beside the
checkout (not shipped: 3 MB); ``sskc-laps.csv``, the shipped excerpt, is the fallback.
The interpreter running this script must be the one kartcli is installed in.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
REAL_LOG = ROOT.parent / "shared" / "data" / "logs" / "aim-kart-sskc-2022-06-19.csv"


def cpu() -> float:
    """CPU time so far of this process and its waited-for children, s."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def timed(work: object, runs: int) -> tuple[float, float]:
    """The median wall and CPU times of ``work()`` over ``runs`` runs after one warm-up, s."""
    assert callable(work)
    work()
    times, used = [], []
    for _ in range(runs):
        start, spent = time.perf_counter(), cpu()
        work()
        times.append(time.perf_counter() - start)
        used.append(cpu() - spent)
    return statistics.median(times), statistics.median(used)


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

    calls: list[tuple[int, float]] = []
    original = nonlinear.limit

    def counted(kart: Any, speed: Any, *given: Any, **named: Any) -> Any:
        start = time.process_time()
        try:
            return original(kart, speed, *given, **named)
        finally:
            calls.append((int(np.size(speed)), time.process_time() - start))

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
        start = time.process_time()
        fit()
        profiled = time.process_time() - start
    finally:
        nonlinear.limit = original  # type: ignore[assignment]
    solving = sum(t for _, t in calls)
    print(f"log: {log_path.name}, {len(log.laps)} laps, {speed.size:,} samples")
    print(
        f"command: {total[0]:6.2f} s wall ({total[1]:.2f} s CPU), start-up {started[0]:.2f} s "
        f"({started[1]:.2f} s CPU); beyond start-up {total[0] - started[0]:.2f} s wall, "
        f"{total[1] - started[1]:.2f} s CPU (median of {args.runs})"
    )
    print(
        f"fit:     {in_process[0]:6.2f} s wall ({in_process[1]:.2f} s CPU) with 200 resamples, "
        f"{without[0]:.2f} s ({without[1]:.2f} s CPU) without"
    )
    print(f"limit solves: {solving:.2f} s of {profiled:.2f} s CPU ({solving / profiled:.0%})")
    for size, seconds in calls:
        print(f"  {size:5d} speeds: {seconds:.3f} s")


if __name__ == "__main__":
    main()
