"""The Python examples of the documentation run as written: every ```python block of docs/python.md
(the quick start and the worked example: two bone files -> path -> a matplotlib plot -> OpenSim) and
of README.md, in order, in one namespace per page, in a fresh folder with the bundled scenes at
scenes/ (as in the repository root)."""
import os
import re
from pathlib import Path

import pytest

from conftest import SOURCE_DIR, need

BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def blocks(page: Path) -> list[str]:
    return BLOCK.findall(page.read_text(encoding="utf-8")) if page.exists() else []


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    (tmp_path / "scenes").symlink_to(SOURCE_DIR / "scenes")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def run_page(page: Path) -> dict:
    namespace: dict = {"__name__": "__docs__"}
    for k, code in enumerate(blocks(page)):
        exec(compile(code, f"{page.name} block {k + 1}", "exec"), namespace)
    return namespace


def test_python_page(workdir, capsys):
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        need(False, "python3-matplotlib is not installed")
    page = SOURCE_DIR / "docs" / "python.md"
    assert len(blocks(page)) >= 6
    ns = run_page(page)
    assert (workdir / "runs" / "track-py" / "path.csv").exists()
    run = ns["run"]
    assert run.feasible.sum() >= 5
    assert (workdir / "jointsynth-example" / "coupled.png").stat().st_size > 10_000
    assert ns["files"]["model"].exists()
    assert "subtalar_inversion_eversion" in ns["files"]["model"].read_text()
    out = capsys.readouterr().out
    assert "step 7/7" in out


def test_readme_python_examples(workdir):
    run_page(SOURCE_DIR / "README.md")  # none yet, or each runs
