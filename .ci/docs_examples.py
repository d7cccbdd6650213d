"""Run the documentation's console examples with an installed kartcli, outside the checkout.

``python docs_examples.py PAGE.md ...`` runs every ``$ kartcli ...`` line of the pages'
console blocks with the ``kartcli`` on PATH, in an empty temporary directory (the inputs
examples name are files shipped with kartcli, taken by their file names), with stdout a
terminal ``WIDTH`` columns wide (a pseudo-terminal, ``NO_COLOR`` set) as the pages show
it, and compares its stdout with the page's, and its exit status with the ``# exits N``
comment that ends it (0 without). It imports nothing of kartcli: it checks the installed
package (the wheel), not the source tree. Exit status 1 and a diff when an example differs.

``python docs_examples.py --plots PAGE.md ...`` runs instead the plot examples (the lines
of the ``sh`` blocks that write ``-o docs/...``), which need the ``plot`` extra: each must
exit 0 with nothing on stderr and write PNG files.
"""

from __future__ import annotations

import difflib
import os
import pty
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

CONSOLE = re.compile(r"```console\n(.*?)```", re.S)
SHELL = re.compile(r"```sh\n(.*?)```", re.S)
PNG = b"\x89PNG\r\n\x1a\n"
#: Columns of the terminal the pages show the examples on (tests/test_readme.py's too).
WIDTH = 100


def examples(page: str) -> list[tuple[str, str]]:
    """Each example's command and the output the page shows for it."""
    found = []
    for block in CONSOLE.findall(page):
        parts = re.split(r"^\$ (.*)\n", block, flags=re.M)
        found += list(zip(parts[1::2], parts[2::2], strict=True))
    return found


def plot_examples(page: str) -> list[str]:
    """The lines of the page's shell blocks that draw a plot into docs/."""
    lines = (line for block in SHELL.findall(page) for line in block.splitlines())
    return [line for line in lines if "-o docs/" in line]


def on_a_terminal(args: list[str], cwd: str) -> tuple[int, str, str]:
    """Exit status, stdout and stderr of ``args`` run with stdout a terminal WIDTH wide."""
    leader, follower = pty.openpty()
    env = {**os.environ, "COLUMNS": str(WIDTH), "NO_COLOR": "1"}
    with tempfile.TemporaryFile() as stderr:
        process = subprocess.Popen(args, cwd=cwd, stdout=follower, stderr=stderr, env=env)
        os.close(follower)
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:  # the other end is closed: everything is read
                break
            if not chunk:
                break
            chunks.append(chunk)
        status = process.wait()
        os.close(leader)
        stderr.seek(0)
        errors = stderr.read().decode()
    return status, b"".join(chunks).decode().replace("\r\n", "\n"), errors


def check_plots(paths: list[str]) -> int:
    """Run the plot examples in a temporary directory; 1 when one fails or writes no PNG."""
    found = [line for path in paths for line in plot_examples(Path(path).read_text())]
    failed = 0
    with tempfile.TemporaryDirectory() as work:
        docs = Path(work) / "docs"
        docs.mkdir()
        for line in found:
            before = set(docs.iterdir())
            run = subprocess.run(
                ["bash", "-c", line], cwd=work, capture_output=True, text=True, check=False
            )
            made = sorted(set(docs.iterdir()) - before)
            pngs = [path for path in made if path.read_bytes().startswith(PNG)]
            if run.returncode != 0 or run.stderr or not made or pngs != made:
                failed += 1
                print(f"plot example failed: $ {line} (exit {run.returncode})")
                print(run.stderr, end="")
    print(f"{len(found) - failed} of {len(found)} plot examples draw their plots")
    return 1 if failed or not found else 0  # none found: the pages' blocks have moved


def main(paths: list[str]) -> int:
    failed = total = 0
    for path in paths:
        for command, expected in examples(Path(path).read_text()):
            total += 1
            args = shlex.split(command, comments=True)
            declared = re.search(r"#\s*exits (\d+)\s*$", command)
            status = int(declared[1]) if declared else 0
            with tempfile.TemporaryDirectory() as work:  # each example in an empty one
                code, stdout, stderr = on_a_terminal(args, work)
            if code != status or stdout != expected:
                failed += 1
                name = Path(path).name
                print(f"{name}: example differs: $ {command} (exit {code})")
                print(stderr, end="")
                diff = difflib.unified_diff(
                    expected.splitlines(), stdout.splitlines(), name, "wheel", lineterm=""
                )
                print("\n".join(diff))
    print(f"{total - failed} of {total} examples of {len(paths)} pages match the installed kartcli")
    return 1 if failed or not total else 0


if __name__ == "__main__":
    if sys.argv[1] == "--plots":
        sys.exit(check_plots(sys.argv[2:]))
    sys.exit(main(sys.argv[1:]))
