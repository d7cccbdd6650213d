"""The nonlinear commands against the issue's budgets (issue 22): ``limit`` for 100
speeds and ``handling`` with 200 points under 1 s beyond start-up, and a ``sweep`` of
``max_lateral_acceleration`` over 10^4 points under 20 s.

Each command runs ``--runs`` times after one untimed warm-up; the script prints the
median wall time and peak resident memory of each, and of ``kartcli --version`` (the
start-up the budgets leave out):

    python benchmarks/limit_commands.py [--runs 3]

The interpreter running this script must be the one kartcli is installed in.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from run import KARTCLI, measure

CASES = (
    ("start-up", ["--version"]),
    ("limit, 100 speeds", ["limit", "lot-kart-2016", "--speed", "10:109:1km/h", "-f", "csv"]),
    (
        "handling, 200 points",
        ["handling", "lot-kart-2016", "--speed", "60km/h", "--points", "200", "-f", "csv"],
    ),
    (
        "sweep, 10^4 points",
        [
            "sweep", "lot-kart-2016", "--vary", "speed=20:119:1km/h", "--vary",
            "rear_roll_share=0.5:0.99:0.005", "--figures", "max_lateral_acceleration",
            "--model", "kart", "-f", "csv",
        ],
    ),
)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    runs = parser.parse_args().runs
    for name, args in CASES:
        measure([*KARTCLI, *args])  # warm-up: imports compiled, files cached
        timings = [measure([*KARTCLI, *args]) for _ in range(runs)]
        wall = statistics.median(t for t, _ in timings)
        memory = max(m for _, m in timings)
        print(f"{name:<24} {wall:7.2f} s  {memory / 2**20:7.0f} MB")


if __name__ == "__main__":
    main()
