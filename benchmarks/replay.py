"""Reading a data-logger export and replaying its laps through setups: the time of the
work, beyond start-up (issue 23's target: the 3 MB SSKC log, all 15 laps through 5
configs, under 1.5 s on the project's 2-core machine).

Three timings, each the median of ``--runs`` runs after one untimed warm-up:

- ``read``: :func:`kartcli.inputs.logs.read_log` of the log, in this process;
- ``replay``: its 15 laps through 5 shipped configs (path, turns, lap figures);
- ``command``: ``kartcli replay ... --lap all -f csv`` in a new process, less
  ``kartcli --version``'s time (start-up), both medians.

    python benchmarks/replay.py [--log FILE] [--runs N]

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

ROOT = Path(__file__).resolve().parent.parent
REAL_LOG = ROOT.parent / "shared" / "data" / "logs" / "aim-kart-sskc-2022-06-19.csv"
CONFIGS = ["reference", "oversteer", "narrow-rear", "seat-forward", "formula-viscous"]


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
    parser.add_argument("--log", type=Path, default=None, help="the log to read")
    parser.add_argument("--runs", type=int, default=5, help="timed runs of each")
    args = parser.parse_args()
    from kartcli.analysis import replay
    from kartcli.inputs.karts import load_kart
    from kartcli.inputs.logs import read_log
    from kartcli.inputs.shipped import EXAMPLES_DIR

    log_path = args.log or (REAL_LOG if REAL_LOG.exists() else EXAMPLES_DIR / "sskc-laps.csv")
    karts = [load_kart(name).kart for name in CONFIGS]
    log = read_log(log_path)

    def replay_all() -> None:
        samples = replay.path(log, log.laps)
        for kart in karts:
            replay.lap_figures(samples, replay.replay(kart, samples))

    command = [sys.executable, "-m", "kartcli"]
    whole = [*command, "replay", *CONFIGS, "--log", str(log_path), "--lap", "all", "-f", "csv"]

    def run(args: list[str]) -> None:
        subprocess.run(args, check=True, capture_output=True)

    read = timed(lambda: read_log(log_path), args.runs)
    through = timed(replay_all, args.runs)
    started = timed(lambda: run([*command, "--version"]), args.runs)
    total = timed(lambda: run(whole), args.runs)
    size = log_path.stat().st_size
    print(
        f"log: {log_path.name}, {size / 1e6:.2f} MB, {len(log.laps)} laps, {len(CONFIGS)} configs"
    )
    print(f"read:    {read * 1e3:7.1f} ms (median of {args.runs})")
    print(f"replay:  {through * 1e3:7.1f} ms")
    print(
        f"command: {total * 1e3:7.1f} ms, start-up {started * 1e3:.1f} ms, "
        f"beyond start-up {(total - started) * 1e3:.1f} ms"
    )


if __name__ == "__main__":
    main()
