"""Start-up of two kartcli installations, side by side: before and after a change.

    python benchmarks/compare_startup.py OLD/bin/kartcli NEW/bin/kartcli [--runs 15]

For each short command, the two are run alternately (so that a slow moment of
the machine hits both) and the median wall times and their ratio printed,
then the instructions each executes under valgrind's callgrind (with a fixed
hash seed), which do not depend on the machine's load. Run from a directory
outside either checkout, so that neither imports the other's source tree.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from run import instructions, measure

COMMANDS = (
    ("--version",),
    ("--help",),
    ("critical-speed", "reference", "--format", "json"),
    ("critical-speed", "reference", "--format", "csv"),
    ("critical-speed", "reference"),
    ("stability", "oversteer", "--speed", "10,20", "--format", "csv"),
    # every other command once, small, as a shell loop calls it
    ("show", "reference", "--format", "csv"),
    ("understeer", "reference", "--speed", "15", "--format", "csv"),
    ("turn", "reference", "--speed", "15", "--radius", "20", "--format", "csv"),
    ("step-steer", "reference", "--speed", "15", "--format", "csv"),
    ("frequency-response", "reference", "--speed", "15", "--format", "csv"),
    ("sweep", "reference", "--vary", "speed=5:40:5", "--format", "csv"),
    ("diagram", "reference", "--format", "csv"),
    ("compare", "reference", "oversteer", "--format", "csv"),
    ("sensitivity", "reference", "--format", "csv"),
    (
        "target",
        "oversteer",
        "--figure",
        "understeer_gradient@u=15",
        "--value",
        "0",
        "--adjust",
        "rear_track",
        "--format",
        "csv",
    ),
    (
        "montecarlo",
        "reference",
        "--tolerance",
        "mass=±5kg",
        "--samples",
        "1000",
        "--seed",
        "1",
        "--format",
        "csv",
    ),
    ("import", "--help"),
    ("check", "--help"),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", help="the kartcli script of the installation before")
    parser.add_argument("new", help="the kartcli script of the installation after")
    parser.add_argument("--runs", type=int, default=15, help="wall-time runs of each (15)")
    args = parser.parse_args()
    print(f"{'command':<52} {'before':>9} {'after':>9} {'ratio':>6} {'instr. ratio':>13}")
    for command in COMMANDS:
        times: dict[str, list[float]] = {"old": [], "new": []}
        for _ in range(args.runs):
            for side in ("old", "new"):
                times[side].append(measure([getattr(args, side), *command])[0])
        old, new = (statistics.median(times[s]) for s in ("old", "new"))
        counted = [instructions([getattr(args, s), *command]) for s in ("old", "new")]
        ratio = f"{counted[1] / counted[0]:.3f}" if counted[0] and counted[1] else "n/a"
        shown = " ".join(command)
        print(f"{shown:<52} {old * 1e3:7.1f}ms {new * 1e3:7.1f}ms {new / old:6.2f} {ratio:>13}")


if __name__ == "__main__":
    main()
