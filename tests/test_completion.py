"""Shell completion (issue 12): ``--show-completion`` and ``--install-completion``, and
what a TAB offers: commands, shipped configs and YAML files, option values, --set keys."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from kartcli.inputs.karts import shipped_configs
from tests.conftest import HEAVY, loaded_after

BIN = Path(sys.executable).parent
ENV = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
#: Typer's switch to name the shell (--show-completion bash) instead of detecting the one
#: the tests run in.
NAMED_SHELL = {**ENV, "_TYPER_COMPLETE_TEST_DISABLE_SHELL_DETECTION": "1"}


def complete(words: str, cwd: Path | None = None) -> list[str]:
    """What bash would offer for the last word of ``words`` (as typer's script asks)."""
    parts = words.split(" ")
    result = subprocess.run(
        [str(BIN / "kartcli")],
        env={
            **ENV,
            "_KARTCLI_COMPLETE": "complete_bash",
            "COMP_WORDS": words,
            "COMP_CWORD": str(len(parts) - 1),
        },
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=60,
    )
    assert result.returncode == 0 and result.stderr == ""
    return result.stdout.splitlines()


def test_commands_complete() -> None:
    assert complete("kartcli sta") == ["stability"]
    assert complete("kartcli st") == ["stability", "step-steer"]
    assert "sensitivity" in complete("kartcli s") and "check" not in complete("kartcli s")


def test_configs_complete_to_shipped_names_and_yaml_files(tmp_path: Path) -> None:
    (tmp_path / "my-kart.yaml").write_text("mass: 1\n")
    (tmp_path / "notes.txt").write_text("")
    (tmp_path / "vehicle.xml").write_text("")
    (tmp_path / "setups").mkdir()
    (tmp_path / "setups" / "monday.yml").write_text("")
    assert complete("kartcli critical-speed ", tmp_path) == [
        *shipped_configs(),
        "my-kart.yaml",
        "setups/",
        "vehicle.xml",
    ]
    assert complete("kartcli critical-speed re", tmp_path) == ["reference"]
    assert complete("kartcli stability setups/", tmp_path) == ["setups/monday.yml"]
    assert complete("kartcli compare reference n", tmp_path) == ["narrow-rear"]


def test_option_values_complete() -> None:
    assert complete("kartcli understeer reference -m constant-s") == [
        "constant-speed",
        "constant-steer",
    ]
    assert complete("kartcli stability reference --format c") == ["csv"]
    assert complete("kartcli stability reference --set rear_tr") == ["rear_track="]
    assert complete("kartcli stability reference --columns config,dam") == ["config,damping_ratio"]


def test_completing_a_config_loads_nothing_heavy(monkeypatch) -> None:
    code = (
        "import os, sys\n"
        "os.environ.update(_KARTCLI_COMPLETE='complete_bash', "
        "COMP_WORDS='kartcli stability re', COMP_CWORD='2')\n"
        "sys.argv = ['kartcli']\n"
        "from kartcli.cli.app import main\ntry:\n    main()\nexcept SystemExit:\n    pass\n"
    )
    assert loaded_after(code, HEAVY) <= {"rich"}


def test_a_tab_after_a_command_builds_that_command_alone() -> None:
    """As running a command does (kartcli.cli.app.app_for): a TAB costs its start-up."""
    code = (
        "import os, sys\n"
        "os.environ.update(_KARTCLI_COMPLETE='complete_zsh', "
        "_TYPER_COMPLETE_ARGS='kartcli compare reference n')\n"
        "sys.argv = ['kartcli']\n"
        "import atexit\n"
        "atexit.register(lambda: print(sorted(m for m in sys.modules "
        "if m.startswith('kartcli.cli.commands.')), file=sys.__stderr__))\n"
        "from kartcli.cli.app import main\ntry:\n    main()\nexcept SystemExit:\n    pass\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60
    )
    assert result.stderr.strip().splitlines()[-1] == "['kartcli.cli.commands.compare']"
    assert '"narrow-rear"' in result.stdout


def test_show_completion_prints_a_script_bash_can_source() -> None:
    bash = shutil.which("bash")
    assert bash is not None
    script = (
        "source <(kartcli --show-completion bash); "
        "COMP_WORDS=(kartcli critical-speed ov); COMP_CWORD=2; "
        '_kartcli_completion kartcli; printf "%s\\n" "${COMPREPLY[@]}"'
    )
    result = subprocess.run(
        [bash, "-c", script], env=ENV, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["oversteer"]


@pytest.mark.parametrize("shell", ["bash", "zsh", "fish"])
def test_show_completion_for_each_shell(shell: str) -> None:
    result = subprocess.run(
        [str(BIN / "kartcli"), "--show-completion", shell],
        env=NAMED_SHELL,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0
    assert f"_KARTCLI_COMPLETE=complete_{shell}" in result.stdout.replace(" ", "")


def test_install_completion_writes_the_script_and_sources_it(tmp_path: Path) -> None:
    result = subprocess.run(
        [str(BIN / "kartcli"), "--install-completion", "bash"],
        env={**NAMED_SHELL, "HOME": str(tmp_path)},
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    script = tmp_path / ".bash_completions" / "kartcli.sh"
    assert "complete -o default -F _kartcli_completion kartcli" in script.read_text()
    assert f"source '{script}'" in (tmp_path / ".bashrc").read_text()
