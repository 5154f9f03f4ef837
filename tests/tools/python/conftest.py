"""Shared by the Python module's tests (tests/tools/python): where things are, the CLI, and the rule
that nothing a test needs may be missing under CI=true (a skip outside CI, a failure in it)."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("JOINTSYNTH_SOURCE_DIR", Path(__file__).resolve().parents[3]))
SCENES = SOURCE_DIR / "scenes"
EXE = os.environ.get("JOINTSYNTH_EXE", "")
IN_CI = os.environ.get("CI", "") not in ("", "false")


def need(condition: bool, why: str) -> None:
    """Skips the test when `condition` is false, except under CI=true, where it fails."""
    if condition:
        return
    if IN_CI:
        pytest.fail(f"{why} (CI=true: nothing may skip; tools/install_deps.sh installs it)")
    pytest.skip(why)


def cli(*args: str, check: bool = True, **kwargs) -> subprocess.CompletedProcess:
    """Runs the `jointsynth` executable of this build (JOINTSYNTH_EXE)."""
    need(bool(EXE) and Path(EXE).exists(), "JOINTSYNTH_EXE (the CLI of this build) is not set")
    r = subprocess.run([EXE, *args], capture_output=True, text=True, **kwargs)
    if check and r.returncode != 0:
        raise AssertionError(f"jointsynth {' '.join(args)} exited {r.returncode}:\n{r.stderr}")
    return r


@pytest.fixture
def two_cubes() -> Path:
    """The worked example of docs/method.md#volume-constraint: 5 steps of the thesis method, well under a second."""
    return SCENES / "two_cubes.toml"
