"""Every command of the README works: the ``$ ghv ...`` lines, the Python example, the CI commands."""
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
TEXT = README.read_text(encoding="utf-8") if README.exists() else ""


def _blocks(lang):
    return re.findall(rf"```{lang}\n(.*?)```", TEXT, flags=re.S)


CONSOLE = [line[2:] for b in _blocks("console") for line in b.splitlines() if line.startswith("$ ")]


def test_readme_has_the_two_fresh_machine_commands():
    setup = re.search(r"<!-- ci:setup -->\n```bash\n(.+)\n", TEXT)
    tests = re.search(r"<!-- ci:test -->\n```bash\n(.+)\n", TEXT)
    assert setup and tests
    assert "pip install ." in setup.group(1) and "ghv " in setup.group(1)
    assert "pytest" in tests.group(1)
    assert TEXT.index("ci:setup") < 2000      # near the top


@pytest.mark.parametrize("command", CONSOLE)
def test_console_command_runs(command, tmp_path):
    args = shlex.split(command)
    assert args[0] == "ghv"
    exe = Path(sys.executable).with_name("ghv")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]
    r = subprocess.run(cmd + args[1:], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout


def test_setup_main_job_runs():
    """The main job of the setup line (after the install, which CI itself performs)."""
    setup = re.search(r"<!-- ci:setup -->\n```bash\n(.+)\n", TEXT).group(1)
    job = shlex.split(setup.split("&&")[-1].strip())
    assert job[0].endswith("ghv")
    exe = Path(sys.executable).with_name("ghv")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]
    r = subprocess.run(cmd + job[1:], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "lbf" in r.stdout


@pytest.mark.parametrize("code", _blocks("python"))
def test_python_example_runs(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)            # the examples write files
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - our own README
