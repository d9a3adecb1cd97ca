"""Every command of the README and of the docs works: the ``$ ghv ...`` lines, the Python examples,
the CI commands."""
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
TEXT = README.read_text(encoding="utf-8") if README.exists() else ""
DOCS = [README, *sorted((ROOT / "docs").glob("*.md")), ROOT / "bench" / "README.md", ROOT / "ocp" / "README.md"]


def _blocks(lang, path):
    return re.findall(rf"```{lang}\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)


CONSOLE = [(p.relative_to(ROOT).as_posix(), line[2:]) for p in DOCS for b in _blocks("console", p)
           for line in b.splitlines() if line.startswith("$ ")]
PYTHON = [(p.relative_to(ROOT).as_posix(), code) for p in DOCS for code in _blocks("python", p)]


def _ghv():
    exe = Path(sys.executable).with_name("ghv")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]


def test_readme_has_the_two_fresh_machine_commands():
    setup = re.search(r"<!-- ci:setup -->\n```bash\n(.+)\n", TEXT)
    tests = re.search(r"<!-- ci:test -->\n```bash\n(.+)\n", TEXT)
    assert setup and tests
    assert "pip install ." in setup.group(1) and "ghv " in setup.group(1)
    assert "pytest" in tests.group(1)
    assert TEXT.index("ci:setup") < 2000      # near the top


def test_readme_is_a_short_front_page():
    assert len(README.read_bytes()) <= 10_000
    for link in re.findall(r"\]\(([^)#]+)\)", TEXT):
        assert (ROOT / link).exists(), link


def test_the_docs_link_to_files_that_exist():
    for page in DOCS:
        for link in re.findall(r"\]\(([^)#:]+)\)", page.read_text(encoding="utf-8")):
            assert (page.parent / link).exists(), f"{page.name}: {link}"


@pytest.mark.slow        # a process a command: about a minute for all of them
@pytest.mark.parametrize("where,command", [pytest.param(w, c, id=f"{w}: {c}") for w, c in CONSOLE])
def test_console_command_runs(where, command, tmp_path):
    args = shlex.split(command)
    assert args[0] == "ghv"
    r = subprocess.run(_ghv() + args[1:], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout


def test_setup_main_job_runs():
    """The main job of the setup line (after the install, which CI itself performs)."""
    setup = re.search(r"<!-- ci:setup -->\n```bash\n(.+)\n", TEXT).group(1)
    job = shlex.split(setup.split("&&")[-1].strip())
    assert job[0].endswith("ghv")
    r = subprocess.run(_ghv() + job[1:], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "lbf" in r.stdout and "TRIMMED" in r.stdout


@pytest.mark.slow
@pytest.mark.parametrize("where,code", PYTHON, ids=[f"{w}[{i}]" for i, (w, _) in enumerate(PYTHON)])
def test_python_example_runs(where, code, tmp_path, monkeypatch):
    """A smoke test: the example runs without an exception (the examples write files into a temporary folder)."""
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, where, "exec"), namespace)  # noqa: S102 - our own docs


def _user_code():
    """(where, text) of what users read and run: the docs, the README, the notebooks' code cells and
    the tool that writes them."""
    import json
    for path in [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md", ROOT / "tools" / "make_notebooks.py"]:
        yield path.name, path.read_text()
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        cells = json.loads(nb.read_text())["cells"]
        yield nb.name, "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")


def test_users_reach_everything_through_the_flat_api():
    """Docs, README and notebooks import nothing from a deep module, and every ``ghv.NAME`` they use
    is a name of the flat API: a user is shielded from where the package keeps things."""
    import re

    import ghv_casadi as ghv
    deep = re.compile(r"^\s*(from ghv_casadi\.[\w.]+ import|import ghv_casadi\.)", re.M)
    used = re.compile(r"(?<![\w./])ghv\.([A-Za-z_]\w*)")
    flat = set(dir(ghv)) | {"__version__", "__all__"}
    bad = []
    for where, text in _user_code():
        bad += [f"{where}: {m.group(0).strip()}" for m in deep.finditer(text)]
        bad += [f"{where}: ghv.{n} is not in the flat API" for n in set(used.findall(text)) - flat
                if n not in ("toml", "py", "md", "ipynb", "mat", "csv", "json", "png")]
    assert not bad, bad
