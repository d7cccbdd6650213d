"""GitHub Actions workflow commands: the ``::error`` annotations a job shows on a file's line.

When ``GITHUB_ACTIONS=true`` (as in every GitHub Actions job), ``check`` and
``stability --check`` print each problem and each failure on stderr as
``::error file=FILE,line=N,title=TITLE::MESSAGE``, besides the ``kartcli:
error:`` lines; GitHub shows it on line N of FILE (docs/ci.md).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def active() -> bool:
    """Whether kartcli runs in a GitHub Actions job."""
    return os.environ.get("GITHUB_ACTIONS") == "true"


def annotate(file: str | None, line: int | None, title: str, text: str) -> None:
    """A GitHub Actions ``::error`` workflow command on stderr, at ``line`` of ``file``
    (either may be None: the annotation is then on the file, or on the job)."""
    place = f"file={_property(in_workspace(file))}," if file else ""
    place += f"line={line}," if file and line else ""
    sys.stderr.write(f"::error {place}title={_property(title)}::{_data(text)}\n")


def in_workspace(file: str) -> str:
    """``file`` relative to the checkout (``GITHUB_WORKSPACE``), where GitHub looks for an
    annotation's file; as given when it lies outside it or the variable is unset."""
    workspace = os.environ.get("GITHUB_WORKSPACE")
    if not workspace:
        return file
    path, top = Path(file).resolve(), Path(workspace).resolve()
    return path.relative_to(top).as_posix() if path.is_relative_to(top) else file


def _data(text: str) -> str:
    """Text escaped as GitHub's workflow commands unescape it."""
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _property(text: str) -> str:
    return _data(text).replace(":", "%3A").replace(",", "%2C")
