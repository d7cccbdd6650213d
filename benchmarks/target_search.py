"""``kartcli target`` by bracketing (a step-steer figure, no closed form) against a target
solved in closed form, and, with --before, against another source tree of kartcli.

The bracketing search scans 4,097 values of the key; where the figure is flat
over part of the range (an overshoot that stays 0), every scanned point there
is a local extreme of |F − T| to be examined. Each command is run alternately,
``--runs`` times after one untimed warm-up, and its median wall time printed:

    python benchmarks/target_search.py                 # this tree
    python benchmarks/target_search.py --before DIR    # and the tree at DIR too

``DIR`` is as for ``transient_commands.py`` (``git archive COMMIT kartcli
configs | tar -x -C DIR``). The interpreter running this script must be the one
kartcli is installed in.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from transient_commands import check_tree, kartcli, run

BRACKETING = [
    "target",
    "reference",
    "--figure",
    "yaw_rate_overshoot@u=20",
    "--value",
    "0.2%",
    "--adjust",
    "yaw_inertia",
    "--within",
    "10:100",
    "-f",
    "csv",
]
CLOSED_FORM = [
    "target",
    "oversteer",
    "--figure",
    "critical_speed",
    "--value",
    "120km/h",
    "--adjust",
    "rear_track",
    "-f",
    "csv",
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="timed runs of each command")
    parser.add_argument("--before", type=Path, help="another kartcli source tree to compare")
    args = parser.parse_args()
    before = args.before.resolve() if args.before else None
    contenders: list[tuple[str, list[str], Path | None]] = [
        ("bracketing", [*kartcli(None), *BRACKETING], None),
        ("closed form", [*kartcli(None), *CLOSED_FORM], None),
    ]
    if before is not None:
        check_tree(before)
        contenders.append(("bracketing (before)", [*kartcli(before), *BRACKETING], before))
    times: dict[str, list[float]] = {label: [] for label, *_ in contenders}
    for _, command, tree in contenders:  # warm the file cache
        run(command, tree)
    for _ in range(args.runs):
        for label, command, tree in contenders:
            times[label].append(run(command, tree)[0])
    baseline = statistics.median(times["closed form"])
    for label, *_ in contenders:
        median = statistics.median(times[label])
        print(f"  {label:<22} median {median:8.3f} s   {median / baseline:7.2f} x closed form")


if __name__ == "__main__":
    main()
