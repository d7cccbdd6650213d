"""Reading a data-logger export and replaying its laps through setups: the time of the
work, beyond start-up (issue 23's target: the 3 MB SSKC log, all 15 laps through 5
configs, under 1.5 s on the project's 2-core machine).

Three timings, each the median of ``--runs`` runs after one untimed warm-up:

- ``read``: :func:`kartcli.inputs.logs.read_log` of the log, in this process;
- ``replay``: its 15 laps through 5 shipped configs (path, turns, lap figures);
- ``command``: ``kartcli replay ... --lap all -f csv`` in a new process, less
  ``kartcli --version``'s time (start-up), both medians;
- ``nonlinear``: the best lap through the nonlinear steady state of 2 configs (the
  shipped lot-kart-2016, and it with G 0.45 m high), in this process, and as
  ``kartcli replay ... --model nonlinear -f csv`` beyond start-up. Each sample's speed
  is its own branch from straight running, followed once (no grid of speeds: a sample
  is the turn of ``kartcli turn --model nonlinear`` at its own speed).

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
import tempfile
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

    from kartcli.inputs.nonlinear_kart import nonlinear_kart
    from kartcli.inputs.shipped import SHIPPED_DIR

    folder = Path(tempfile.mkdtemp())
    tall = folder / "tall.yaml"
    text = (SHIPPED_DIR / "lot-kart-2016.yaml").read_text()
    tall.write_text(text.replace("\ncg_height: 0.25 m", "\ncg_height: 0.45 m"))
    nonlinear_configs = ["lot-kart-2016", str(tall)]
    nonlinear_karts = [nonlinear_kart(load_kart(name)) for name in nonlinear_configs]

    def replay_nonlinear() -> None:
        best = log.best
        assert best is not None
        samples = replay.path(log, [best])
        for kart in nonlinear_karts:
            replay.nonlinear_lap_figures(samples, replay.nonlinear_replay(kart, samples))

    nonlinear_command = [
        *command, "replay", *nonlinear_configs, "--log", str(log_path), "--model", "nonlinear",
        "-f", "csv",
    ]  # fmt: skip
    read = timed(lambda: read_log(log_path), args.runs)
    through = timed(replay_all, args.runs)
    started = timed(lambda: run([*command, "--version"]), args.runs)
    total = timed(lambda: run(whole), args.runs)
    nonlinear = timed(replay_nonlinear, args.runs)
    nonlinear_total = timed(lambda: run(nonlinear_command), args.runs)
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
    best = log.best
    assert best is not None
    print(
        f"nonlinear: lap {best.number} ({len(range(len(log.time))[log.samples(best)])} "
        f"samples) x 2 configs: {nonlinear * 1e3:.1f} ms; command beyond start-up "
        f"{(nonlinear_total - started) * 1e3:.1f} ms"
    )


if __name__ == "__main__":
    main()
