"""Run the README's console examples with an installed kartcli, outside the checkout.

``python readme_examples.py README.md`` runs every ``$ kartcli ...`` line of
the README's console blocks with the ``kartcli`` on PATH, in a temporary
directory holding only a copy of docs/examples/ and configs/requirements.yaml
(the inputs examples may name), and compares its stdout with the README's,
and its exit status with the ``# exits N`` comment that ends it (0 without).
It imports nothing of kartcli: it checks the installed package (the wheel),
not the source tree. Exit status 1 and a diff when an example differs.

``python readme_examples.py --plots README.md`` runs instead the plot examples
(the lines of the ``sh`` blocks that write ``-o docs/...``), which need the
``plot`` extra: each must exit 0 with nothing on stderr and write PNG files.
"""

from __future__ import annotations

import difflib
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CONSOLE = re.compile(r"```console\n(.*?)```", re.S)
SHELL = re.compile(r"```sh\n(.*?)```", re.S)
PNG = b"\x89PNG\r\n\x1a\n"
#: Inputs the examples may name besides docs/examples/: the shipped configs
#: themselves are named by their names, the requirements file by its path.
INPUTS = ("configs/requirements.yaml",)


def examples(readme: str) -> list[tuple[str, str]]:
    """Each example's command and the output the README shows for it."""
    found = []
    for block in CONSOLE.findall(readme):
        parts = re.split(r"^\$ (.*)\n", block, flags=re.M)
        found += list(zip(parts[1::2], parts[2::2], strict=True))
    return found


def plot_examples(readme: str) -> list[str]:
    """The lines of the README's shell blocks that draw a plot into docs/."""
    lines = (line for block in SHELL.findall(readme) for line in block.splitlines())
    return [line for line in lines if "-o docs/" in line]


def check_plots(readme_path: str) -> int:
    """Run the plot examples in a temporary directory; 1 when one fails or writes no PNG."""
    found = plot_examples(Path(readme_path).read_text())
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
                print(f"README plot example failed: $ {line} (exit {run.returncode})")
                print(run.stderr, end="")
    print(f"{len(found) - failed} of {len(found)} README plot examples draw their plots")
    return 1 if failed or not found else 0  # none found: the README's blocks have moved


def main(readme_path: str) -> int:
    readme = Path(readme_path)
    failed = 0
    found = examples(readme.read_text())
    with tempfile.TemporaryDirectory() as work:
        inputs = readme.parent / "docs" / "examples"
        if inputs.is_dir():
            shutil.copytree(inputs, Path(work) / "docs" / "examples")
        for name in INPUTS:
            (Path(work) / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(readme.parent / name, Path(work) / name)
        for command, expected in found:
            args = shlex.split(command, comments=True)
            declared = re.search(r"#\s*exits (\d+)\s*$", command)
            status = int(declared[1]) if declared else 0
            run = subprocess.run(args, cwd=work, capture_output=True, text=True, check=False)
            if run.returncode != status or run.stdout != expected:
                failed += 1
                print(f"README example differs: $ {command} (exit {run.returncode})")
                print(run.stderr, end="")
                diff = difflib.unified_diff(
                    expected.splitlines(), run.stdout.splitlines(), "README", "wheel", lineterm=""
                )
                print("\n".join(diff))
    print(f"{len(found) - failed} of {len(found)} README examples match the installed kartcli")
    return 1 if failed else 0


if __name__ == "__main__":
    if sys.argv[1] == "--plots":
        sys.exit(check_plots(sys.argv[2]))
    sys.exit(main(sys.argv[1]))
